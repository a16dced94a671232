/* st7789.h - the ST7789 LCD controller on SPI0 (pins and panel in lcd_panel.h).
 * Writes only: commands with DC low, parameters and pixels with DC high,
 * RGB565 high byte first (COLMOD 0x55). */
#ifndef ST7789_H
#define ST7789_H

#include <stdint.h>

#include "rp2040.h"

/* SPI0 and the GPIOs, then the documented init sequence (st7789.c). */
void st_init(void);
/* Opens the window (x0..x1, y0..y1) in panel coordinates and starts RAMWR. */
void st_window(uint16_t x0, uint16_t y0, uint16_t x1, uint16_t y1);
/* Pixel data (RAMWR must be open): n RGB565 values. */
void st_put565(const uint16_t *px, uint32_t n);
/* n copies of one RGB565 value. */
void st_fill565(uint16_t c, uint32_t n);
/* Switches SPI0 to 16-bit frames for st_push565 (RAMWR must be open). */
void st_pixels(void);
/* One RGB565 pixel into the SPI FIFO (after st_pixels). */
static inline __attribute__((always_inline)) void st_push565(uint32_t c)
{
    while (!(RP_REG(SPI_SR(SPI0_BASE)) & SPI_SR_TNF)) {
    }
    RP_REG(SPI_DR(SPI0_BASE)) = c;
}
/* Ends the RAMWR (waits for the SPI to drain, raises CS). */
void st_end(void);

#endif
