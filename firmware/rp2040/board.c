/* board.c - the display board's main loop: USB in, the portable core
 * (firmware/core/plb.c, unchanged) in the middle, the ST7789 out.
 *
 * Crop/centre rule, per dimension, for a frame of size F on a panel of size P:
 *   F > P: the panel shows the frame's centre, source offset floor((F - P) / 2);
 *   F <= P: the frame is centred, destination offset floor((P - F) / 2), and
 *           the rest of the panel shows the frame's background colour.
 * Spans are drawn as they arrive (a RAMWR window per run of pixels: a run
 * that continues the previous one on the same row reuses the open window),
 * through the DMA drawing queue of st7789.c.
 *
 * Damage-only redraw. The ST7789 keeps its frame memory, so the board keeps,
 * per panel row, the extent [x0, x1) of what the last frame drew there
 * (board_t.ext, 4 bytes a row); outside it the row shows the last frame's
 * background. A frame with the same background (in RGB565) then repaints
 * only: its own spans, and the parts of the old extent that its spans do not
 * cover (the gaps between, before and after them, cut to the old extent),
 * cleared to the background. Each row is settled when the first span of a
 * later row arrives, or at FRAME_END, and its extent becomes the new
 * frame's. The panel after FRAME_END is then the full repaint, bit for bit:
 * every pixel is either in a new span, or was background and stays so, or
 * lay in the old extent and is cleared. A frame whose background differs,
 * or one after a frame that did not end well (cut off by a bus reset,
 * dropped as malformed, or a wrong CRC: the core's frame_end with ok = 0), paints the whole panel with its background at
 * FRAME_BEGIN, as before, and starts the extents afresh.
 */
#include <stdint.h>
#include <string.h>

#include "board.h"
#include "hw.h"
#include "lcd_panel.h"
#include "panel.h" /* firmware/core: the crop/centre rule */
#include "plb.h"
#include "st7789.h"
#include "usbd.h"

typedef struct board {
    plb_t core;
    plp_counters_t cnt;   /* GET_COUNTERS */
    /* the frame being shown */
    uint8_t format;
    panel_map_t map;        /* where the frame lands (firmware/core/panel.c) */
    /* the open RAMWR window: next panel pixel it writes, -1 when closed */
    int32_t cur_x, cur_y;
    /* damage-only redraw */
    uint16_t bg;             /* the background outside the extents (RGB565) */
    uint8_t settled;         /* the panel is a whole frame: ext and bg hold */
    int32_t row;             /* the panel row being drawn, -1 before the first */
    uint16_t gap_x;          /* in it: the first column after the last span */
    uint16_t new0, new1;     /* in it: the extent of this frame's spans */
    uint16_t ext[PLB_PANEL_H][2]; /* per row: [x0, x1) the last frame drew */
    uint8_t status_pending; /* a FRAME_END to report on bulk IN 0x81 */
    char serial[20];
} board_t;

static board_t board__b;

static uint16_t board__bg565(uint32_t rgb)
{
    /* 0x00RRGGBB to RGB565 by truncation, as the protocol defines */
    return (uint16_t)(((rgb >> 19) & 0x1fu) << 11 | ((rgb >> 10) & 0x3fu) << 5 | ((rgb >> 3) & 0x1fu));
}

static void board__close(board_t *b)
{
    b->cur_x = b->cur_y = -1;
}

/* Clears [x0, x1) of row y where the old extent reaches. */
static void board__clear(board_t *b, uint16_t y, uint16_t x0, uint16_t x1)
{
    if (x0 < b->ext[y][0])
        x0 = b->ext[y][0];
    if (x1 > b->ext[y][1])
        x1 = b->ext[y][1];
    if (x0 >= x1)
        return;
    st_q_fill(x0, y, (uint16_t)(x1 - 1u), y, b->bg);
    b->cur_x = b->cur_y = -1; /* the fill used its own window */
}

/* Row `row` is complete: clear what is left of its old extent after its
 * last span, and make its extent this frame's. */
static void board__settle_row(board_t *b)
{
    uint16_t y = (uint16_t)b->row;
    board__clear(b, y, b->gap_x, PLB_PANEL_W);
    b->ext[y][0] = b->new0;
    b->ext[y][1] = b->new1;
}

/* Settles every row before y; row y becomes the current one. */
static void board__to_row(board_t *b, int32_t y)
{
    if (b->row >= 0 && b->row < y)
        board__settle_row(b);
    if (b->row >= y)
        return;
    for (b->row++; b->row < y; b->row++) {
        b->gap_x = 0, b->new0 = b->new1 = 0;
        board__settle_row(b);
    }
    b->gap_x = 0, b->new0 = b->new1 = 0;
}

static void board__frame_begin(void *ctx, uint16_t w, uint16_t h, uint8_t format, uint32_t bg)
{
    board_t *b = ctx;
    uint16_t c = board__bg565(bg);
    board__close(b);
    b->cnt.frames_begun++;
    b->format = format;
    panel_map_init(&b->map, w, h, PLB_PANEL_W, PLB_PANEL_H);
    if (!b->settled || c != b->bg) {
        st_q_fill(0, 0, PLB_PANEL_W - 1, PLB_PANEL_H - 1, c);
        memset(b->ext, 0, sizeof b->ext);
    }
    b->bg = c;
    b->settled = 0;
    b->row = -1;
}

static void board__pixels(void *ctx, uint16_t x, uint16_t y, const uint8_t *px, uint16_t n)
{
    board_t *b = ctx;
    uint32_t bpp = b->format == PLP_FMT_RGB888 ? 3u : 2u;
    uint16_t skip, px0, py, k = panel_clip_run(&b->map, x, y, n, &skip, &px0, &py);
    const uint8_t *p, *end;

    uint16_t *q;

    if (!k)
        return;
    board__to_row(b, py);
    if (px0 > b->gap_x)
        board__clear(b, py, b->gap_x, px0);
    q = st_q_pixels(px0, py, k, (int32_t)py == b->cur_y && (int32_t)px0 == b->cur_x);
    p = px + (uint32_t)skip * bpp;
    end = p + (uint32_t)k * bpp;
    if (bpp == 2) {
        for (; p < end; p += 2)
            *q++ = (uint16_t)(p[0] | p[1] << 8);
    } else {
        for (; p < end; p += 3) /* RGB888 to RGB565 by truncation */
            *q++ = (uint16_t)((p[0] >> 3) << 11 | (p[1] >> 2) << 5 | (p[2] >> 3));
    }
    st_q_commit();
    if (b->new0 == b->new1)
        b->new0 = px0;
    b->new1 = (uint16_t)(px0 + k);
    b->gap_x = (uint16_t)(px0 + k);
    b->cur_y = py;
    b->cur_x = px0 + k;
}

static void board__frame_end(void *ctx, int ok, uint32_t crc)
{
    board_t *b = ctx;
    (void)crc;
    /* ok = 0: a frame dropped half-way (or with a wrong CRC): the next frame
     * paints the panel whole */
    if (ok)
        board__to_row(b, PLB_PANEL_H);
    b->settled = (uint8_t)(ok != 0);
    board__close(b);
    b->status_pending = 1;
}

static const plb_display_t board__disp = {
    board__frame_begin, board__pixels, 0, board__frame_end,
};

static int board__vendor(const usbd_setup_t *s, uint8_t *in, uint16_t cap)
{
    board_t *b = &board__b;
    uint8_t tmp[PLP_COUNTERS_BYTES];
    int r;
    if ((s->bmRequestType & 0x1fu) > 1u) /* recipient device or interface */
        return -1;
    if (s->bRequest == PLP_REQ_GET_COUNTERS) {
        if (!(s->bmRequestType & 0x80u))
            return -1;
        plp_put32(tmp, b->cnt.bytes_received);
        plp_put32(tmp + 4, b->cnt.frames_begun);
        plp_put32(tmp + 8, b->cnt.bus_resets);
        plp_put32(tmp + 12, b->cnt.usb_errors);
        r = cap < sizeof tmp ? cap : (int)sizeof tmp;
        memcpy(in, tmp, (size_t)r);
        return r;
    }
    if (((s->bmRequestType & 0x80u) != 0) != (s->bRequest != PLP_REQ_RESET))
        return -1; /* GET_INFO and GET_STATUS are IN, RESET is OUT */
    r = plb_control(&b->core, s->bRequest, in, cap);
    if (r >= 0 && s->bRequest == PLP_REQ_RESET) {
        board__close(b);
        memset(&b->cnt, 0, sizeof b->cnt);
    }
    return r;
}

static void board__rx(const uint8_t *p, uint32_t n)
{
    board__b.cnt.bytes_received += n;
    plb_feed(&board__b.core, p, n);
}

static void board__config(plb_config_t *cfg)
{
    cfg->width = PLB_MAX_FRAME;
    cfg->height = PLB_MAX_FRAME;
    cfg->formats = 1u << PLP_FMT_RGB565 | 1u << PLP_FMT_RGB888;
    cfg->features = PLP_FEAT_RLD565;
    cfg->max_transfer = PLB_MAX_TRANSFER;
}

/* A bus reset: the host starts over, so the stream parser starts over too
 * (a message cut by the reset would otherwise swallow the next frame's
 * first bytes). The counters and the panel are kept. */
static void board__bus_reset(void)
{
    board_t *b = &board__b;
    plb_config_t cfg;
    plp_status_t keep = b->core.st;
    board__close(b);
    board__config(&cfg);
    plb_init(&b->core, &cfg, &board__disp, b);
    b->core.st = keep;
    b->cnt.bus_resets++;
}

static void board__usb_error(void)
{
    board__b.cnt.usb_errors++;
}

static const usbd_class_t board__usb = {
    board__vendor, board__rx, board__bus_reset, board__usb_error,
};

/* Work for the main loop: a USB event, or a finished DMA job. */
static int board__ready(void)
{
    return usbd_pending() || st_q_ready();
}

void board_main(void)
{
    board_t *b = &board__b;
    plb_config_t cfg;
    uint8_t st[PLP_STATUS_BYTES];

    b->cur_x = b->cur_y = -1;
    b->settled = 1; /* st_init paints the panel black: bg 0, no extents */
    board__config(&cfg);
    plb_init(&b->core, &cfg, &board__disp, b);
    st_init();
    board_serial(b->serial, sizeof b->serial);
    usbd_init(&board__usb, b->serial);
    for (;;) {
        usbd_poll();
        usbd_rx_drain();
        st_q_pump();
        /* the status goes out once the frame is on the panel */
        if (b->status_pending && !st_q_busy() && usbd_configured()) {
            int n = plb_control(&b->core, PLP_REQ_GET_STATUS, st, sizeof st);
            if (n > 0 && usbd_in_send(st, (uint32_t)n))
                b->status_pending = 0;
        }
        hw_sleep(1u << IRQ_USBCTRL | 1u << IRQ_DMA0, board__ready);
    }
}
