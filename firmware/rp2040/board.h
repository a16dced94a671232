/* board.h - the display board: the portable core (firmware/core/plb.c) fed by
 * the USB driver, drawing on the ST7789 through the crop/centre window. */
#ifndef BOARD_H
#define BOARD_H

#include <stdint.h>

#include "pl_proto.h"

/* At image offset 0xC0 (after the vector table): what the image drives. Its
 * words are executed on the bootrom's way into plb_entry (startup.c): keep
 * every field a harmless instruction (small numbers are shifts). */
#define PLB_BOARD_DESC_MAGIC 0x44424C50u /* "PLBD" */
typedef struct plb_board_desc {
    uint32_t magic;
    uint16_t width, height; /* panel pixels */
    uint16_t xoff, yoff;    /* panel window in ST7789 memory (after MADCTL) */
    uint8_t madctl;
    uint8_t flags;          /* 0 */
    uint16_t reserved;
} plb_board_desc_t;

/* The largest frame the board accepts (GET_INFO width/height). */
#define PLB_MAX_FRAME 1024u
/* The bulk OUT transfer size reported in GET_INFO (the host's URB size). */
#define PLB_MAX_TRANSFER 16384u

void board_main(void) __attribute__((noreturn));
/* The USB serial number: the QSPI flash's 64-bit unique ID in hex (16
 * digits), or "EMU00000000" when the flash does not answer (as under
 * rp2040js, whose SSI model returns no data) or answers all 0x00 / all 0xFF. */
void board_serial(char *out, uint32_t cap);

#endif
