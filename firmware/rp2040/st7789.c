/* st7789.c - ST7789 over SPI0, polled.
 *
 * Init sequence (ST7789VW datasheet, section 9):
 *   hardware reset: RST low 10 us, high, wait 120 ms
 *   SWRESET 0x01, wait 150 ms
 *   SLPOUT 0x11, wait 120 ms (sleep-out settling before more commands)
 *   COLMOD 0x3A 0x55 (16-bit RGB565 interface and panel format)
 *   MADCTL 0x36 <orientation> (lcd_panel.h)
 *   INVON 0x21 (IPS panels of these boards need inversion for true colours)
 *   CASET/RASET to the whole panel, RAMWR of black (the panel starts black)
 *   NORON 0x13, wait 10 ms
 *   DISPON 0x29, wait 10 ms; backlight on
 *
 * A command is a byte with DC low; its parameters follow with DC high. The
 * SPI FIFO is drained (BSY clear) before DC changes. CS stays low from a
 * window to st_end(). Pixels go out as 16-bit SPI frames (MSB first: the
 * same bytes as two 8-bit frames, high byte first) to halve the FIFO writes;
 * commands and parameters as 8-bit frames. The frame size is changed with the
 * SPI disabled and idle (PL022 TRM 3.3.1).
 */
#include "st7789.h"

#include "hw.h"
#include "lcd_panel.h"

#define ST_SWRESET 0x01u
#define ST_SLPOUT 0x11u
#define ST_NORON 0x13u
#define ST_INVON 0x21u
#define ST_DISPON 0x29u
#define ST_CASET 0x2Au
#define ST_RASET 0x2Bu
#define ST_RAMWR 0x2Cu
#define ST_MADCTL 0x36u
#define ST_COLMOD 0x3Au

static uint32_t st__bits = 8; /* current SPI frame size */

static void st__drain(void)
{
    while (RP_REG(SPI_SR(SPI0_BASE)) & SPI_SR_BSY) {
    }
    /* we never read: drop what the RX FIFO caught and clear its overrun */
    while (RP_REG(SPI_SR(SPI0_BASE)) & SPI_SR_RNE)
        (void)RP_REG(SPI_DR(SPI0_BASE));
    RP_REG(SPI_ICR(SPI0_BASE)) = 1u;
}

static void st__frame_bits(uint32_t bits)
{
    if (bits == st__bits)
        return;
    st__drain();
    RP_REG(SPI_CR1(SPI0_BASE)) = 0;
    RP_REG(SPI_CR0(SPI0_BASE)) = PLB_SPI_SCR << 8 | (bits - 1u); /* mode 0, Motorola */
    RP_REG(SPI_CR1(SPI0_BASE)) = SPI_CR1_SSE;
    st__bits = bits;
}

static inline __attribute__((always_inline)) void st__byte(uint32_t v)
{
    while (!(RP_REG(SPI_SR(SPI0_BASE)) & SPI_SR_TNF)) {
    }
    RP_REG(SPI_DR(SPI0_BASE)) = v;
}

static void st__cmd(uint8_t cmd, const uint8_t *arg, uint32_t n)
{
    st__frame_bits(8);
    st__drain();
    hw_gpio_put(PLB_PIN_CS, 0);
    hw_gpio_put(PLB_PIN_DC, 0);
    st__byte(cmd);
    st__drain();
    hw_gpio_put(PLB_PIN_DC, 1);
    while (n--)
        st__byte(*arg++);
}

void st_window(uint16_t x0, uint16_t y0, uint16_t x1, uint16_t y1)
{
    uint8_t a[4];
    x0 = (uint16_t)(x0 + PLB_PANEL_XOFF);
    x1 = (uint16_t)(x1 + PLB_PANEL_XOFF);
    y0 = (uint16_t)(y0 + PLB_PANEL_YOFF);
    y1 = (uint16_t)(y1 + PLB_PANEL_YOFF);
    a[0] = (uint8_t)(x0 >> 8), a[1] = (uint8_t)x0, a[2] = (uint8_t)(x1 >> 8), a[3] = (uint8_t)x1;
    st__cmd(ST_CASET, a, 4);
    a[0] = (uint8_t)(y0 >> 8), a[1] = (uint8_t)y0, a[2] = (uint8_t)(y1 >> 8), a[3] = (uint8_t)y1;
    st__cmd(ST_RASET, a, 4);
    st__cmd(ST_RAMWR, 0, 0);
}

void st_pixels(void)
{
    st__frame_bits(16);
}

void st_put565(const uint16_t *px, uint32_t n)
{
    st__frame_bits(16);
    while (n--)
        st__byte(*px++);
}

void st_fill565(uint16_t c, uint32_t n)
{
    volatile uint32_t *dr = &RP_REG(SPI_DR(SPI0_BASE));
    st__frame_bits(16);
    /* the FIFO holds 8 frames: once it is empty (TFE), 8 writes need no check */
    for (; n >= 8; n -= 8) {
        while (!(RP_REG(SPI_SR(SPI0_BASE)) & SPI_SR_TFE)) {
        }
        dr[0] = c, dr[0] = c, dr[0] = c, dr[0] = c;
        dr[0] = c, dr[0] = c, dr[0] = c, dr[0] = c;
    }
    while (n--)
        st__byte(c);
}

void st_end(void)
{
    st__drain();
    hw_gpio_put(PLB_PIN_CS, 1);
}

void st_init(void)
{
    static const uint8_t colmod = 0x55u, madctl = PLB_PANEL_MADCTL;

    hw_gpio_sio_out(PLB_PIN_CS, 1);
    hw_gpio_sio_out(PLB_PIN_DC, 1);
    hw_gpio_sio_out(PLB_PIN_BL, 0);
    hw_gpio_sio_out(PLB_PIN_RST, 1);
    RP_REG(GPIO_CTRL(PLB_PIN_SCK)) = GPIO_FUNC_SPI;
    RP_REG(GPIO_CTRL(PLB_PIN_MOSI)) = GPIO_FUNC_SPI;

    RP_REG(SPI_CR1(SPI0_BASE)) = 0;
    RP_REG(SPI_CPSR(SPI0_BASE)) = PLB_SPI_CPSDVSR;
    RP_REG(SPI_CR0(SPI0_BASE)) = PLB_SPI_SCR << 8 | 7u; /* mode 0, Motorola, 8 bits */
    RP_REG(SPI_CR1(SPI0_BASE)) = SPI_CR1_SSE;

    hw_gpio_put(PLB_PIN_RST, 0);
    hw_delay_us(10);
    hw_gpio_put(PLB_PIN_RST, 1);
    hw_delay_us(120000);

    st__cmd(ST_SWRESET, 0, 0);
    st_end();
    hw_delay_us(150000);
    st__cmd(ST_SLPOUT, 0, 0);
    st_end();
    hw_delay_us(120000);
    st__cmd(ST_COLMOD, &colmod, 1);
    st__cmd(ST_MADCTL, &madctl, 1);
    st__cmd(ST_INVON, 0, 0);
    st_window(0, 0, PLB_PANEL_W - 1, PLB_PANEL_H - 1);
    st_fill565(0, (uint32_t)PLB_PANEL_W * PLB_PANEL_H);
    st__cmd(ST_NORON, 0, 0);
    st_end();
    hw_delay_us(10000);
    st__cmd(ST_DISPON, 0, 0);
    st_end();
    hw_delay_us(10000);
    hw_gpio_put(PLB_PIN_BL, 1);
}
