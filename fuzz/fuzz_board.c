/* fuzz_board.c - libFuzzer target for the board core's stream parser
 * (firmware/core/plb.c, with RLD565 from firmware/core/rld565.c).
 * Build: clang -fsanitize=fuzzer,address,undefined -Iinclude -Ifirmware/core -Itests \
 *        fuzz/fuzz_board.c firmware/core/plb.c firmware/core/rld565.c
 *
 * Input: byte 0 chooses where to split the stream, byte 1 the board
 * (bit 0: no RLD565, bit 1: no RGB888, bit 2: a 7x5 board instead of 64x48),
 * the rest is the bulk OUT stream. Three boards read it: all at once, in two
 * pieces cut at the chosen point, and byte by byte; their status replies and
 * everything their displays saw must be identical. Each display checks the
 * calls it gets (inside the frame, lines in order, begin/end paired) and, for
 * a frame the board accepted, that the CRC it reports is the CRC of what was
 * actually drawn.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "plb.h"
#include "plb_events.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define FZ_W 64
#define FZ_H 48

typedef struct fz_disp {
    uint16_t w, h;
    uint8_t fmt, bpp;
    int open, last_line;
    uint32_t hash;
    uint32_t frames_ok;
    uint8_t px[FZ_W * FZ_H * 3];
} fz_disp_t;

static void fz_begin(void *ctx, uint16_t w, uint16_t h, uint8_t format, uint32_t bg)
{
    fz_disp_t *d = ctx;
    plbev_begin(&d->hash, w, h, format, bg);
    if (d->open || w == 0 || h == 0 || w > FZ_W || h > FZ_H || format > PLP_FMT_RGB888 || bg > 0xFFFFFFu)
        abort();
    d->open = 1;
    d->w = w;
    d->h = h;
    d->fmt = format;
    d->bpp = format == PLP_FMT_RGB888 ? 3 : 2;
    d->last_line = -1;
    uint8_t one[3];
    if (format == PLP_FMT_RGB888) {
        one[0] = (uint8_t)(bg >> 16);
        one[1] = (uint8_t)(bg >> 8);
        one[2] = (uint8_t)bg;
    } else {
        unsigned v = ((bg >> 19) & 31u) << 11 | ((bg >> 10) & 63u) << 5 | ((bg >> 3) & 31u);
        one[0] = (uint8_t)v;
        one[1] = (uint8_t)(v >> 8);
    }
    for (size_t k = 0; k < (size_t)w * h; k++)
        memcpy(d->px + k * d->bpp, one, d->bpp);
}

static void fz_pixels(void *ctx, uint16_t x, uint16_t y, const uint8_t *px, uint16_t n)
{
    fz_disp_t *d = ctx;
    if (!d->open || n == 0 || y >= d->h || (uint32_t)x + n > d->w || (int)y <= d->last_line)
        abort();
    plbev_pixels(&d->hash, x, y, px, n, d->bpp);
    memcpy(d->px + ((size_t)y * d->w + x) * d->bpp, px, (size_t)n * d->bpp);
}

static void fz_line_end(void *ctx, uint16_t y)
{
    fz_disp_t *d = ctx;
    plbev_line_end(&d->hash, y);
    if (!d->open || (int)y <= d->last_line || y >= d->h)
        abort();
    d->last_line = y;
}

static void fz_end(void *ctx, int ok, uint32_t crc)
{
    fz_disp_t *d = ctx;
    plbev_end(&d->hash, ok, crc);
    if (!d->open)
        abort();
    d->open = 0;
    if (ok) {
        if (plb_crc32(0, d->px, (size_t)d->w * d->h * d->bpp) != crc)
            abort();
        d->frames_ok++;
    }
}

static const plb_display_t fz_ops = {fz_begin, fz_pixels, fz_line_end, fz_end};

typedef struct fz_board {
    plb_t b;
    fz_disp_t d;
    uint8_t status[PLP_STATUS_BYTES];
} fz_board_t;

static void fz_check(const plb_t *b)
{
    if (b->hdr_n > PLP_HDR_BYTES || b->fixed_n > sizeof b->fixed || b->pix_n > sizeof b->pix ||
        b->st.last_error >= PLP_E_COUNT || (b->in_frame && (b->line_y >= (int32_t)b->fb.height ||
                                                             b->next_x > (int32_t)b->fb.width)))
        abort();
}

static void fz_finish(fz_board_t *f)
{
    fz_check(&f->b);
    if (plb_control(&f->b, PLP_REQ_GET_STATUS, f->status, sizeof f->status) != PLP_STATUS_BYTES)
        abort();
    if (f->b.st.frames_shown != f->d.frames_ok)
        abort();
}

static fz_board_t fz[3];

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 2)
        return 0;
    uint8_t sel = data[1];
    plb_config_t cfg = {FZ_W, FZ_H, 3, PLP_FEAT_RLD565, 4096};
    if (sel & 1)
        cfg.features = 0;
    if (sel & 2)
        cfg.formats = 1u << PLP_FMT_RGB565;
    if (sel & 4) {
        cfg.width = 7;
        cfg.height = 5;
    }
    const uint8_t *s = data + 2;
    size_t n = size - 2, cut = n * data[0] / 255;

    for (int k = 0; k < 3; k++) {
        memset(&fz[k].d, 0, sizeof fz[k].d);
        fz[k].d.hash = 2166136261u;
        plb_init(&fz[k].b, &cfg, &fz_ops, &fz[k].d);
    }
    plb_feed(&fz[0].b, s, n);
    plb_feed(&fz[1].b, s, cut);
    fz_check(&fz[1].b);
    plb_feed(&fz[1].b, s + cut, n - cut);
    for (size_t i = 0; i < n; i++) {
        plb_feed(&fz[2].b, s + i, 1);
        if ((i & 63) == 0)
            fz_check(&fz[2].b);
    }
    for (int k = 0; k < 3; k++)
        fz_finish(&fz[k]);
    for (int k = 1; k < 3; k++)
        if (memcmp(fz[0].status, fz[k].status, sizeof fz[0].status) || fz[0].d.hash != fz[k].d.hash)
            abort();

    /* control requests with any wLength, then RESET clears everything */
    uint8_t out[64];
    uint16_t cap = (uint16_t)(data[0] % sizeof out);
    int r = plb_control(&fz[0].b, PLP_REQ_GET_INFO, out, cap);
    if (r < 0 || r > cap || r > PLP_INFO_BYTES)
        abort();
    if (plb_control(&fz[0].b, (uint8_t)(sel | 0x10), out, cap) != -1)
        abort();
    if (plb_control(&fz[0].b, PLP_REQ_RESET, NULL, 0) != 0 || fz[0].b.in_frame || fz[0].b.st.frames_shown ||
        fz[0].d.open)
        abort();
    return 0;
}
