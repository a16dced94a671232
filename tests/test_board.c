/* test_board.c - the board core (firmware/core/plb.c) and RLD565
 * (firmware/core/rld565.c) on the host: streams built here byte by byte, a
 * test framebuffer behind plb_display_t, the frame's CRC against zlib's crc32
 * over the expected frame, every split of the stream giving the same result,
 * each malformed class refused and counted, the control requests' byte
 * layouts, and RLD565 round trips and sizes (a teapot scan line included).
 * Build: gcc -std=c11 ... -Iinclude -Ifirmware/core tests/test_board.c
 *        firmware/core/plb.c firmware/core/rld565.c -lcmocka -lz
 */
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

#include "pl_test.h"
#include "pl_proto.h"
#include "plb.h"
#include "plb_events.h"
#include "rld565.h"

/* Row 256 of `patchline render teapot` (512x512, engine rtl, default view),
 * the body's span x = 114..362, each RGB888 pixel truncated to RGB565. */
static const uint16_t teapot_y256[249] = {
    0xDE55, 0xDE76, 0xE696, 0xE696, 0xE6B7, 0xE6B7, 0xE6B7, 0xEED7, 0xEED7, 0xEED7,
    0xEED7, 0xEEF7, 0xEEF7, 0xEEF7, 0xEEF7, 0xEEF8, 0xEEF8, 0xEEF8, 0xF718, 0xF718,
    0xF718, 0xF718, 0xF718, 0xF718, 0xF718, 0xF718, 0xF718, 0xF718, 0xF718, 0xF718,
    0xF718, 0xF718, 0xF738, 0xF738, 0xF738, 0xF738, 0xF738, 0xF738, 0xF738, 0xF738,
    0xF738, 0xF738, 0xF738, 0xF738, 0xF738, 0xF738, 0xF738, 0xF738, 0xF738, 0xF738,
    0xF738, 0xF738, 0xF738, 0xF738, 0xF738, 0xF738, 0xF738, 0xF738, 0xF738, 0xF738,
    0xF738, 0xF738, 0xF738, 0xF738, 0xF738, 0xF738, 0xF738, 0xF738, 0xF738, 0xF738,
    0xF738, 0xF718, 0xF718, 0xF718, 0xF718, 0xF718, 0xF718, 0xF718, 0xF718, 0xF718,
    0xF718, 0xF718, 0xF718, 0xF718, 0xF718, 0xF718, 0xF718, 0xF718, 0xF718, 0xF718,
    0xF718, 0xF718, 0xEF18, 0xEF18, 0xEEF8, 0xEEF8, 0xEEF8, 0xEEF8, 0xEEF8, 0xEEF7,
    0xEEF7, 0xEEF7, 0xEEF7, 0xEEF7, 0xEEF7, 0xEEF7, 0xEEF7, 0xEEF7, 0xEED7, 0xEED7,
    0xEED7, 0xEED7, 0xEED7, 0xEED7, 0xEED7, 0xEED7, 0xEED7, 0xEED7, 0xEED7, 0xE6D7,
    0xE6D7, 0xE6B7, 0xE6B7, 0xE6B7, 0xE6B7, 0xE6B7, 0xE6B7, 0xE6B7, 0xE6B7, 0xE6B6,
    0xE6B6, 0xE6B6, 0xE6B6, 0xE696, 0xE696, 0xE696, 0xE696, 0xE696, 0xE696, 0xE696,
    0xDE96, 0xDE96, 0xDE76, 0xDE76, 0xDE76, 0xDE76, 0xDE76, 0xDE76, 0xDE76, 0xDE76,
    0xDE55, 0xDE55, 0xDE55, 0xDE55, 0xDE55, 0xD655, 0xD655, 0xD655, 0xD655, 0xD635,
    0xD635, 0xD635, 0xD635, 0xD635, 0xD635, 0xD615, 0xD615, 0xD614, 0xCE14, 0xCE14,
    0xCE14, 0xCE14, 0xCDF4, 0xCDF4, 0xCDF4, 0xCDF4, 0xCDF4, 0xCDF4, 0xCDD4, 0xC5D4,
    0xC5D4, 0xC5D3, 0xC5D3, 0xC5B3, 0xC5B3, 0xC5B3, 0xC5B3, 0xC5B3, 0xC593, 0xBD93,
    0xBD93, 0xBD93, 0xBD72, 0xBD72, 0xBD72, 0xBD72, 0xBD72, 0xB552, 0xB552, 0xB552,
    0xB552, 0xB532, 0xB531, 0xB531, 0xAD31, 0xAD11, 0xAD11, 0xAD11, 0xACF1, 0xACF1,
    0xA4F0, 0xA4D0, 0xA4D0, 0xA4D0, 0xA4B0, 0xA4B0, 0x9CB0, 0x9C8F, 0x9C8F, 0x9C8F,
    0x9C6F, 0x946F, 0x944E, 0x944E, 0x942E, 0x942E, 0x8C0E, 0x8C0D, 0x8BED, 0x83ED,
    0x83CD, 0x83CC, 0x7BAC, 0x7B8C, 0x736C, 0x736B, 0x734B, 0x6B2A, 0x6B0A, 0x62EA,
    0x5AC9, 0x5AA9, 0x5268, 0x4A27, 0x41C6, 0x3164, 0x2103, 0x10A2, 0x3164,
};

/* ---- a tiny PRNG (xorshift32), so runs are repeatable ---- */
static uint32_t rng_state = 1;
static uint32_t rng(void)
{
    uint32_t x = rng_state;
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    return rng_state = x;
}

/* ---- stream builder: little-endian, written field by field ---- */
#define SB_MAX 65536
typedef struct sb {
    uint8_t d[SB_MAX];
    size_t n;
} sb_t;

static void sb_u8(sb_t *s, unsigned v)
{
    assert_true(s->n < SB_MAX);
    s->d[s->n++] = (uint8_t)v;
}
static void sb_u16(sb_t *s, unsigned v)
{
    sb_u8(s, v & 0xFF);
    sb_u8(s, (v >> 8) & 0xFF);
}
static void sb_u32(sb_t *s, uint32_t v)
{
    sb_u16(s, v & 0xFFFF);
    sb_u16(s, v >> 16);
}
static void sb_bytes(sb_t *s, const void *p, size_t n)
{
    assert_true(s->n + n <= SB_MAX);
    if (n)
        memcpy(s->d + s->n, p, n);
    s->n += n;
}
static void sb_hdr(sb_t *s, unsigned type, uint32_t length)
{
    sb_u8(s, 'P');
    sb_u8(s, 'L');
    sb_u8(s, type);
    sb_u8(s, 0);
    sb_u32(s, length);
}
static void sb_begin(sb_t *s, uint32_t frame, unsigned w, unsigned h, unsigned fmt, unsigned comp, uint32_t bg)
{
    sb_hdr(s, PLP_FRAME_BEGIN, PLP_FRAME_BEGIN_BYTES);
    sb_u32(s, frame);
    sb_u16(s, w);
    sb_u16(s, h);
    sb_u8(s, fmt);
    sb_u8(s, comp);
    sb_u16(s, 0);
    sb_u32(s, bg);
}
static void sb_line(sb_t *s, unsigned y, unsigned count)
{
    sb_hdr(s, PLP_LINE, PLP_LINE_BYTES);
    sb_u16(s, y);
    sb_u16(s, count);
}
static void sb_end(sb_t *s, uint32_t crc)
{
    sb_hdr(s, PLP_FRAME_END, PLP_FRAME_END_BYTES);
    sb_u32(s, crc);
}
/* A SPAN with an arbitrary payload after x and length. */
static void sb_span_payload(sb_t *s, unsigned x, unsigned len, const uint8_t *p, size_t n)
{
    sb_hdr(s, PLP_SPAN, (uint32_t)(PLP_SPAN_BYTES + n));
    sb_u16(s, x);
    sb_u16(s, len);
    sb_bytes(s, p, n);
}

/* ---- the expected frame, in wire format, and the test's own pixel rules ---- */
#define FW 32
#define FH 8
#define BOARD_W 64
#define BOARD_H 48

typedef struct model {
    unsigned w, h, fmt, comp, bpp;
    uint32_t bg;
    uint8_t px[BOARD_W * BOARD_H * 3];
} model_t;

static unsigned bpp_of(unsigned fmt)
{
    return fmt == PLP_FMT_RGB888 ? 3 : 2;
}

/* 0x00RRGGBB in the wire format: RGB565 keeps the top bits of each channel. */
static void colour_bytes(unsigned fmt, uint32_t rgb, uint8_t *o)
{
    unsigned r = (rgb >> 16) & 255, g = (rgb >> 8) & 255, b = rgb & 255;
    if (fmt == PLP_FMT_RGB888) {
        o[0] = (uint8_t)r;
        o[1] = (uint8_t)g;
        o[2] = (uint8_t)b;
    } else {
        unsigned v = (r >> 3) << 11 | (g >> 2) << 5 | (b >> 3);
        o[0] = (uint8_t)(v & 255);
        o[1] = (uint8_t)(v >> 8);
    }
}

static void model_init(model_t *m, unsigned w, unsigned h, unsigned fmt, unsigned comp, uint32_t bg)
{
    memset(m, 0, sizeof *m);
    m->w = w;
    m->h = h;
    m->fmt = fmt;
    m->comp = comp;
    m->bpp = bpp_of(fmt);
    m->bg = bg;
    for (unsigned k = 0; k < w * h; k++)
        colour_bytes(fmt, bg, m->px + k * m->bpp);
}

static uint32_t model_crc(const model_t *m)
{
    uLong c = crc32(0L, Z_NULL, 0);
    return (uint32_t)crc32(c, m->px, (uInt)(m->w * m->h * m->bpp));
}

/* A shaded-looking pixel with plateaus, small steps and jumps, so RLD565
 * needs runs, deltas and literals: 0x00RRGGBB. */
static uint32_t shade(unsigned x, unsigned y)
{
    unsigned r = (x / 3 * 9 + y * 40) & 255, g = (x * 5 + y * 17) & 255, b = (x % 7 == 3 ? 250 : 60 + x / 4);
    if (x >= 20 && x < 26)
        r = g = b = 200; /* a flat stretch */
    return (uint32_t)r << 16 | (uint32_t)g << 8 | b;
}

static uint16_t to565(uint32_t rgb)
{
    uint8_t o[2];
    colour_bytes(PLP_FMT_RGB565, rgb, o);
    return (uint16_t)(o[0] | o[1] << 8);
}

/* Appends a span of shade() pixels at (x, y) to the stream (in m's format and
 * compression) and to the model. */
static void put_span(sb_t *s, model_t *m, unsigned x, unsigned y, unsigned len)
{
    uint8_t raw[BOARD_W * 3], enc[BOARD_W * 3];
    uint16_t v[BOARD_W];
    for (unsigned k = 0; k < len; k++) {
        colour_bytes(m->fmt, shade(x + k, y), raw + k * m->bpp);
        v[k] = to565(shade(x + k, y));
        memcpy(m->px + ((size_t)y * m->w + x + k) * m->bpp, raw + k * m->bpp, m->bpp);
    }
    if (m->comp == PLP_COMP_RLD565) {
        size_t n = rld565_encode(v, (uint16_t)len, enc, sizeof enc);
        assert_true(n > 0);
        sb_span_payload(s, x, len, enc, n);
    } else {
        sb_span_payload(s, x, len, raw, len * m->bpp);
    }
}

/* The 3-line test frame: lines 1, 2 and 5 of FW x FH, spans touching the
 * left and right edges, adjacent and apart; the rest background. */
typedef struct lspec {
    unsigned y, n, x[3], len[3];
} lspec_t;
static const lspec_t three[3] = {
    {1, 2, {0, 9}, {5, 20}},
    {2, 1, {3}, {29}},
    {5, 3, {0, 1, 31}, {1, 2, 1}},
};

static uint32_t put_frame(sb_t *s, model_t *m, uint32_t frame, unsigned fmt, unsigned comp, uint32_t bg)
{
    model_init(m, FW, FH, fmt, comp, bg);
    sb_begin(s, frame, FW, FH, fmt, comp, bg);
    for (int l = 0; l < 3; l++) {
        sb_line(s, three[l].y, three[l].n);
        for (unsigned k = 0; k < three[l].n; k++)
            put_span(s, m, three[l].x[k], three[l].y, three[l].len[k]);
    }
    uint32_t crc = model_crc(m);
    sb_end(s, crc);
    return crc;
}

/* ---- the test display: a framebuffer in wire format and an event log ---- */
typedef struct tdisp {
    unsigned w, h, fmt, bpp;
    uint8_t px[BOARD_W * BOARD_H * 3];
    int begins, ends_ok, ends_bad, open;
    int lines, pixel_calls, bad_calls;
    uint32_t end_crc;
    int last_line;
    uint32_t hash; /* FNV-1a over every event and its arguments */
} tdisp_t;

static void td_begin(void *ctx, uint16_t w, uint16_t h, uint8_t format, uint32_t bg)
{
    tdisp_t *t = ctx;
    plbev_begin(&t->hash, w, h, format, bg);
    if (t->open || w > BOARD_W || h > BOARD_H)
        t->bad_calls++;
    t->open = 1;
    t->begins++;
    t->w = w;
    t->h = h;
    t->fmt = format;
    t->bpp = bpp_of(format);
    t->last_line = -1;
    for (unsigned k = 0; k < (unsigned)w * h; k++)
        colour_bytes(format, bg, t->px + k * t->bpp);
}

static void td_pixels(void *ctx, uint16_t x, uint16_t y, const uint8_t *px, uint16_t n)
{
    tdisp_t *t = ctx;
    plbev_pixels(&t->hash, x, y, px, n, t->bpp);
    t->pixel_calls++;
    /* inside the frame, on a line not yet completed */
    if (!t->open || n == 0 || y >= t->h || x + n > t->w || (int)y <= t->last_line)
        t->bad_calls++;
    if (t->open && y < t->h && x + n <= t->w)
        memcpy(t->px + ((size_t)y * t->w + x) * t->bpp, px, (size_t)n * t->bpp);
}

static void td_line_end(void *ctx, uint16_t y)
{
    tdisp_t *t = ctx;
    plbev_line_end(&t->hash, y);
    if (!t->open || (int)y <= t->last_line || y >= t->h)
        t->bad_calls++;
    t->last_line = y;
    t->lines++;
}

static void td_end(void *ctx, int ok, uint32_t crc)
{
    tdisp_t *t = ctx;
    plbev_end(&t->hash, ok, crc);
    if (!t->open)
        t->bad_calls++;
    t->open = 0;
    t->end_crc = crc;
    if (ok)
        t->ends_ok++;
    else
        t->ends_bad++;
}

static const plb_display_t td_ops = {td_begin, td_pixels, td_line_end, td_end};

typedef struct bench {
    plb_t b;
    tdisp_t t;
} bench_t;

static const plb_config_t cfg_full = {BOARD_W, BOARD_H, 3, PLP_FEAT_RLD565, 4096};

static bench_t *bench_new(const plb_config_t *cfg)
{
    bench_t *x = calloc(1, sizeof *x);
    assert_non_null(x);
    x->t.hash = 2166136261u;
    plb_init(&x->b, cfg ? cfg : &cfg_full, &td_ops, &x->t);
    return x;
}

static void feed(bench_t *x, const sb_t *s)
{
    plb_feed(&x->b, s->d, s->n);
}

static uint32_t err(const bench_t *x, int code)
{
    return x->b.st.errors[code];
}

/* Sum of the error counters other than errors[0] (bytes skipped). */
static uint32_t err_total(const bench_t *x)
{
    uint32_t s = 0;
    for (int k = 1; k < PLP_E_COUNT; k++)
        s += x->b.st.errors[k];
    return s;
}

static void assert_frame_equals(const bench_t *x, const model_t *m)
{
    assert_int_equal(x->t.w, m->w);
    assert_int_equal(x->t.h, m->h);
    assert_int_equal(x->t.fmt, m->fmt);
    assert_memory_equal(x->t.px, m->px, (size_t)m->w * m->h * m->bpp);
}

/* ---- CRC ---- */

static void test_crc_matches_zlib(void **state)
{
    (void)state;
    uint8_t buf[1000];
    for (size_t i = 0; i < sizeof buf; i++)
        buf[i] = (uint8_t)rng();
    for (size_t n = 0; n <= sizeof buf; n += 37) {
        uint32_t want = (uint32_t)crc32(crc32(0L, Z_NULL, 0), buf, (uInt)n);
        assert_int_equal(plb_crc32(0, buf, n), want);
        /* incremental in two pieces */
        assert_int_equal(plb_crc32(plb_crc32(0, buf, n / 3), buf + n / 3, n - n / 3), want);
    }
    assert_int_equal(plb_crc32(0, (const uint8_t *)"123456789", 9), 0xCBF43926u);
}

/* ---- a good frame ---- */

static void check_good_frame(unsigned fmt, unsigned comp)
{
    static sb_t s;
    static model_t m;
    s.n = 0;
    uint32_t crc = put_frame(&s, &m, 7, fmt, comp, 0x203040);
    bench_t *x = bench_new(NULL);
    feed(x, &s);
    assert_int_equal(x->b.st.frames_shown, 1);
    assert_int_equal(x->b.st.last_crc, crc);
    assert_int_equal(err_total(x), 0);
    assert_int_equal(err(x, 0), 0);
    assert_int_equal(x->t.begins, 1);
    assert_int_equal(x->t.ends_ok, 1);
    assert_int_equal(x->t.ends_bad, 0);
    assert_int_equal(x->t.end_crc, crc);
    assert_int_equal(x->t.lines, 3);
    assert_int_equal(x->t.bad_calls, 0);
    assert_int_equal(x->b.in_frame, 0);
    assert_frame_equals(x, &m);
    free(x);
}

static void test_frame_rgb565(void **state)
{
    (void)state;
    check_good_frame(PLP_FMT_RGB565, PLP_COMP_NONE);
}

static void test_frame_rgb888(void **state)
{
    (void)state;
    check_good_frame(PLP_FMT_RGB888, PLP_COMP_NONE);
}

static void test_frame_rld565(void **state)
{
    (void)state;
    check_good_frame(PLP_FMT_RGB565, PLP_COMP_RLD565);
}

/* Lines with no spans, a frame of background only, and the largest frame. */
static void test_frame_edges(void **state)
{
    (void)state;
    static sb_t s;
    static model_t m;
    bench_t *x = bench_new(NULL);
    s.n = 0;
    model_init(&m, 3, 2, PLP_FMT_RGB565, PLP_COMP_NONE, 0xFFFFFF);
    sb_begin(&s, 1, 3, 2, PLP_FMT_RGB565, PLP_COMP_NONE, 0xFFFFFF);
    sb_end(&s, model_crc(&m)); /* no lines at all */
    model_init(&m, 5, 4, PLP_FMT_RGB888, PLP_COMP_NONE, 0x123456);
    sb_begin(&s, 2, 5, 4, PLP_FMT_RGB888, PLP_COMP_NONE, 0x123456);
    sb_line(&s, 0, 0);
    sb_line(&s, 3, 0);
    sb_end(&s, model_crc(&m));
    model_init(&m, BOARD_W, BOARD_H, PLP_FMT_RGB565, PLP_COMP_RLD565, 0xFF000000u);
    sb_begin(&s, 3, BOARD_W, BOARD_H, PLP_FMT_RGB565, PLP_COMP_RLD565, 0xFF000000u); /* top byte ignored */
    sb_line(&s, BOARD_H - 1, 1);
    put_span(&s, &m, 0, BOARD_H - 1, BOARD_W);
    sb_end(&s, model_crc(&m));
    feed(x, &s);
    assert_int_equal(err_total(x), 0);
    assert_int_equal(x->b.st.frames_shown, 3);
    assert_int_equal(x->t.lines, 3);
    assert_int_equal(x->t.bad_calls, 0);
    assert_frame_equals(x, &m);
    free(x);
}

/* ---- splits: byte by byte and random pieces give the same result ---- */

/* A stream with good frames in all formats, errors and resynchronisation. */
static void mixed_stream(sb_t *s)
{
    static model_t m;
    static const uint8_t junk[] = {0x00, 'P', 0x13, 'P', 'L', 0x09, 0, 0xFF, 0xFF, 0, 0, 'L', 'P'};
    s->n = 0;
    put_frame(s, &m, 1, PLP_FMT_RGB565, PLP_COMP_NONE, 0x000000);
    sb_bytes(s, junk, sizeof junk);
    put_frame(s, &m, 2, PLP_FMT_RGB565, PLP_COMP_RLD565, 0x102030);
    model_init(&m, FW, FH, PLP_FMT_RGB888, PLP_COMP_NONE, 0);
    sb_begin(s, 3, FW, FH, PLP_FMT_RGB888, PLP_COMP_NONE, 0x0);
    sb_line(s, 4, 2);
    put_span(s, &m, 2, 4, 3); /* only one of two spans: truncated by the next begin */
    put_frame(s, &m, 4, PLP_FMT_RGB888, PLP_COMP_NONE, 0xABCDEF);
    sb_hdr(s, 0x77, 3); /* unknown type, skipped by its length */
    sb_u8(s, 1);
    sb_u8(s, 2);
    sb_u8(s, 3);
    sb_end(s, 0); /* without begin */
    uint32_t crc = put_frame(s, &m, 5, PLP_FMT_RGB565, PLP_COMP_RLD565, 0x00FF00);
    s->d[s->n - 1] ^= 0x80; /* a wrong CRC */
    (void)crc;
    put_frame(s, &m, 6, PLP_FMT_RGB565, PLP_COMP_RLD565, 0x0000FF);
}

typedef struct outcome {
    uint8_t status[PLP_STATUS_BYTES];
    uint32_t hash;
    uint8_t px[BOARD_W * BOARD_H * 3];
} outcome_t;

static void run_split(const sb_t *s, int mode, uint32_t seed, outcome_t *o)
{
    bench_t *x = bench_new(NULL);
    rng_state = seed;
    for (size_t i = 0; i < s->n;) {
        size_t k;
        if (mode == 0)
            k = s->n - i;
        else if (mode == 1)
            k = 1;
        else
            k = 1 + rng() % (rng() % 4 == 0 ? 200 : 9);
        if (k > s->n - i)
            k = s->n - i;
        plb_feed(&x->b, s->d + i, k);
        if (mode == 2 && rng() % 5 == 0)
            plb_feed(&x->b, s->d + i, 0); /* empty feeds change nothing */
        i += k;
    }
    assert_int_equal(plb_control(&x->b, PLP_REQ_GET_STATUS, o->status, sizeof o->status), PLP_STATUS_BYTES);
    o->hash = x->t.hash;
    memcpy(o->px, x->t.px, sizeof o->px);
    assert_int_equal(x->t.bad_calls, 0);
    free(x);
}

static void test_splits_identical(void **state)
{
    (void)state;
    static sb_t s;
    static outcome_t whole, one, part;
    mixed_stream(&s);
    run_split(&s, 0, 1, &whole);
    run_split(&s, 1, 1, &one);
    assert_memory_equal(&whole, &one, sizeof whole);
    for (uint32_t seed = 1; seed <= 40; seed++) {
        run_split(&s, 2, seed * 2654435761u, &part);
        assert_memory_equal(&whole, &part, sizeof whole);
    }
    /* and the stream did what it says: frames 1, 2, 4 and 6 shown */
    bench_t *x = bench_new(NULL);
    feed(x, &s);
    assert_int_equal(x->b.st.frames_shown, 4);
    assert_int_equal(err(x, PLP_E_MAGIC), 1);
    assert_int_equal(err(x, PLP_E_TRUNCATED), 1);
    assert_int_equal(err(x, PLP_E_TYPE), 1);
    assert_int_equal(err(x, PLP_E_NO_BEGIN), 1);
    assert_int_equal(err(x, PLP_E_CRC), 1);
    assert_int_equal(err_total(x), 5);
    assert_int_equal(err(x, 0), 13 + 3 + 4); /* the junk, the unknown payload, the lone end's */
    free(x);
}

/* ---- malformed streams, one class at a time ---- */

/* Feeds s, then a good frame, which must still show. */
static bench_t *feed_then_good(const sb_t *s, const plb_config_t *cfg)
{
    static sb_t g;
    static model_t m;
    bench_t *x = bench_new(cfg);
    feed(x, s);
    uint32_t shown = x->b.st.frames_shown;
    int bad = x->t.ends_bad + x->b.in_frame; /* an open frame is cut by the good one */
    g.n = 0;
    put_frame(&g, &m, 99, PLP_FMT_RGB565, PLP_COMP_NONE, 0x112233);
    plb_feed(&x->b, g.d, g.n);
    assert_int_equal(x->b.st.frames_shown, shown + 1);
    assert_int_equal(x->t.ends_bad, bad);
    assert_frame_equals(x, &m);
    assert_int_equal(x->t.bad_calls, 0);
    assert_int_equal(x->t.begins, x->t.ends_ok + x->t.ends_bad);
    return x;
}

/* A frame header and one line announcing `spans` spans: the usual start. */
static void start(sb_t *s, unsigned fmt, unsigned comp, unsigned y, unsigned spans)
{
    s->n = 0;
    sb_begin(s, 1, FW, FH, fmt, comp, 0);
    sb_line(s, y, spans);
}

static void expect_only(const bench_t *x, int code, uint32_t count)
{
    assert_int_equal(err(x, code), count);
    assert_int_equal(err_total(x), count);
    assert_int_equal(x->b.st.last_error, code);
    assert_int_equal(x->b.st.frames_shown, 1); /* only the good frame after */
}

static void test_bad_magic_resync(void **state)
{
    (void)state;
    static sb_t s;
    static model_t m;
    /* garbage before a frame, with 'P' and a 'P','L' that is no header */
    static const uint8_t junk[] = {0xAA, 'P', 'P', 0x00, 'P', 'L', 0xEE, 0x00, 0x10, 0x00, 0x00, 0x00, 0x42};
    s.n = 0;
    sb_bytes(&s, junk, sizeof junk);
    bench_t *x = feed_then_good(&s, NULL);
    expect_only(x, PLP_E_MAGIC, 1);
    assert_int_equal(err(x, 0), sizeof junk);
    free(x);

    /* garbage in the middle of a frame drops it */
    start(&s, PLP_FMT_RGB565, PLP_COMP_NONE, 0, 1);
    sb_bytes(&s, "xyz", 3);
    put_frame(&s, &m, 2, PLP_FMT_RGB565, PLP_COMP_NONE, 0);
    x = bench_new(NULL);
    feed(x, &s);
    assert_int_equal(err(x, PLP_E_MAGIC), 1);
    assert_int_equal(x->b.st.frames_shown, 1);
    assert_int_equal(x->t.ends_bad, 1);
    assert_frame_equals(x, &m);
    free(x);

    /* a stray "PLPL" just before a header: read as a header of type 'P'
     * with a length no message has, it is refused (E_TYPE) and scanned
     * through, and the real header inside it is found */
    s.n = 0;
    sb_bytes(&s, "PLPL", 4);
    x = feed_then_good(&s, NULL);
    expect_only(x, PLP_E_TYPE, 1);
    assert_int_equal(err(x, 0), 4);
    free(x);
}

static void test_bad_length(void **state)
{
    (void)state;
    static sb_t s;
    /* a LINE whose length is more than a LINE has */
    s.n = 0;
    sb_begin(&s, 1, FW, FH, PLP_FMT_RGB565, PLP_COMP_NONE, 0);
    sb_hdr(&s, PLP_LINE, 8);
    sb_u32(&s, 0x00010000);
    sb_u32(&s, 0);
    bench_t *x = feed_then_good(&s, NULL);
    expect_only(x, PLP_E_LENGTH, 1);
    assert_int_equal(err(x, 0), 8);
    assert_int_equal(x->t.ends_bad, 1);
    free(x);

    /* a raw span whose payload is not 4 + length * 2 */
    start(&s, PLP_FMT_RGB565, PLP_COMP_NONE, 0, 1);
    sb_span_payload(&s, 0, 3, (const uint8_t *)"abcdefgh", 8);
    x = feed_then_good(&s, NULL);
    expect_only(x, PLP_E_LENGTH, 1);
    free(x);

    /* a FRAME_END that is too short: 2 bytes */
    s.n = 0;
    sb_begin(&s, 1, FW, FH, PLP_FMT_RGB565, PLP_COMP_NONE, 0);
    sb_hdr(&s, PLP_FRAME_END, 2);
    sb_u16(&s, 0);
    x = feed_then_good(&s, NULL);
    expect_only(x, PLP_E_LENGTH, 1);
    free(x);

    /* a length beyond anything (the rest of the stream): not trusted, the
     * board looks for the next header instead */
    s.n = 0;
    sb_hdr(&s, PLP_FRAME_BEGIN, 0xFFFFFFF0u);
    sb_bytes(&s, "12345", 5);
    x = feed_then_good(&s, NULL);
    expect_only(x, PLP_E_LENGTH, 1);
    assert_int_equal(err(x, 0), 8 + 5);
    free(x);

    /* a compressed span with no token byte */
    start(&s, PLP_FMT_RGB565, PLP_COMP_RLD565, 0, 1);
    sb_span_payload(&s, 0, 1, NULL, 0);
    x = feed_then_good(&s, NULL);
    expect_only(x, PLP_E_LENGTH, 1);
    free(x);

    /* a span larger than PLP_MAX_PAYLOAD */
    start(&s, PLP_FMT_RGB888, PLP_COMP_NONE, 0, 1);
    sb_hdr(&s, PLP_SPAN, PLP_MAX_PAYLOAD + 1);
    x = feed_then_good(&s, NULL);
    expect_only(x, PLP_E_LENGTH, 1);
    free(x);
}

static void test_bad_type(void **state)
{
    (void)state;
    static sb_t s;
    s.n = 0;
    sb_hdr(&s, 0, 2);
    sb_u16(&s, 0);
    sb_hdr(&s, 200, 0);
    bench_t *x = feed_then_good(&s, NULL);
    expect_only(x, PLP_E_TYPE, 2);
    assert_int_equal(err(x, 0), 2);
    free(x);
}

static void test_span_beyond_width(void **state)
{
    (void)state;
    static sb_t s;
    static model_t m;
    model_init(&m, FW, FH, PLP_FMT_RGB565, PLP_COMP_NONE, 0);
    start(&s, PLP_FMT_RGB565, PLP_COMP_NONE, 0, 1);
    put_span(&s, &m, FW - 4, 0, 5);
    bench_t *x = feed_then_good(&s, NULL);
    expect_only(x, PLP_E_SPAN, 1);
    assert_int_equal(err(x, 0), 10); /* the pixels, skipped */
    free(x);

    /* x itself beyond the width (RLD565 too) */
    model_init(&m, FW, FH, PLP_FMT_RGB565, PLP_COMP_RLD565, 0);
    start(&s, PLP_FMT_RGB565, PLP_COMP_RLD565, 0, 1);
    sb_span_payload(&s, FW, 1, (const uint8_t *)"\x40", 1);
    x = feed_then_good(&s, NULL);
    expect_only(x, PLP_E_SPAN, 1);
    free(x);

    /* an empty span */
    start(&s, PLP_FMT_RGB565, PLP_COMP_NONE, 0, 1);
    sb_span_payload(&s, 0, 0, NULL, 0);
    x = feed_then_good(&s, NULL);
    expect_only(x, PLP_E_SPAN, 1);
    free(x);
}

static void test_span_overlap_order(void **state)
{
    (void)state;
    static sb_t s;
    static model_t m;
    model_init(&m, FW, FH, PLP_FMT_RGB565, PLP_COMP_NONE, 0);
    start(&s, PLP_FMT_RGB565, PLP_COMP_NONE, 3, 2);
    put_span(&s, &m, 0, 3, 5);
    put_span(&s, &m, 4, 3, 3); /* overlaps x = 4 */
    bench_t *x = feed_then_good(&s, NULL);
    expect_only(x, PLP_E_SPAN, 1);
    assert_int_equal(x->t.ends_bad, 1);
    free(x);

    start(&s, PLP_FMT_RGB565, PLP_COMP_NONE, 3, 2);
    put_span(&s, &m, 10, 3, 2);
    put_span(&s, &m, 0, 3, 2); /* before the previous one */
    x = feed_then_good(&s, NULL);
    expect_only(x, PLP_E_SPAN, 1);
    free(x);

    /* touching is fine */
    static sb_t g;
    g.n = 0;
    model_init(&m, FW, FH, PLP_FMT_RGB565, PLP_COMP_NONE, 0);
    sb_begin(&g, 1, FW, FH, PLP_FMT_RGB565, PLP_COMP_NONE, 0);
    sb_line(&g, 3, 2);
    put_span(&g, &m, 0, 3, 5);
    put_span(&g, &m, 5, 3, 3);
    sb_end(&g, model_crc(&m));
    x = bench_new(NULL);
    feed(x, &g);
    assert_int_equal(err_total(x), 0);
    assert_int_equal(x->b.st.frames_shown, 1);
    assert_frame_equals(x, &m);
    free(x);
}

static void test_line_order_range(void **state)
{
    (void)state;
    static sb_t s;
    start(&s, PLP_FMT_RGB565, PLP_COMP_NONE, 3, 0);
    sb_line(&s, 2, 0); /* y going back */
    bench_t *x = feed_then_good(&s, NULL);
    expect_only(x, PLP_E_LINE, 1);
    free(x);

    start(&s, PLP_FMT_RGB565, PLP_COMP_NONE, 3, 0);
    sb_line(&s, 3, 0); /* the same y again */
    x = feed_then_good(&s, NULL);
    expect_only(x, PLP_E_LINE, 1);
    free(x);

    start(&s, PLP_FMT_RGB565, PLP_COMP_NONE, FH, 0); /* y = height */
    x = feed_then_good(&s, NULL);
    expect_only(x, PLP_E_LINE, 1);
    free(x);

    start(&s, PLP_FMT_RGB565, PLP_COMP_NONE, 0, FW + 1); /* more spans than could fit */
    x = feed_then_good(&s, NULL);
    expect_only(x, PLP_E_LINE, 1);
    free(x);
}

static void test_spans_missing_or_extra(void **state)
{
    (void)state;
    static sb_t s;
    static model_t m;
    model_init(&m, FW, FH, PLP_FMT_RGB565, PLP_COMP_NONE, 0);
    start(&s, PLP_FMT_RGB565, PLP_COMP_NONE, 0, 2);
    put_span(&s, &m, 0, 0, 2);
    sb_line(&s, 1, 0); /* a line while a span is due */
    bench_t *x = feed_then_good(&s, NULL);
    expect_only(x, PLP_E_LINE, 1);
    free(x);

    start(&s, PLP_FMT_RGB565, PLP_COMP_NONE, 0, 2);
    put_span(&s, &m, 0, 0, 2);
    sb_end(&s, 0); /* the end while a span is due */
    x = feed_then_good(&s, NULL);
    expect_only(x, PLP_E_LINE, 1);
    free(x);

    start(&s, PLP_FMT_RGB565, PLP_COMP_NONE, 0, 1);
    put_span(&s, &m, 0, 0, 2);
    put_span(&s, &m, 4, 0, 2); /* one more than announced */
    x = feed_then_good(&s, NULL);
    expect_only(x, PLP_E_LINE, 1);
    assert_int_equal(err(x, 0), 8); /* its payload, skipped */
    free(x);

    s.n = 0;
    sb_begin(&s, 1, FW, FH, PLP_FMT_RGB565, PLP_COMP_NONE, 0);
    put_span(&s, &m, 0, 0, 2); /* a span before any line */
    x = feed_then_good(&s, NULL);
    expect_only(x, PLP_E_LINE, 1);
    free(x);
}

static void test_no_begin(void **state)
{
    (void)state;
    static sb_t s;
    static model_t m;
    model_init(&m, FW, FH, PLP_FMT_RGB565, PLP_COMP_NONE, 0);
    s.n = 0;
    sb_end(&s, 0);
    bench_t *x = feed_then_good(&s, NULL);
    expect_only(x, PLP_E_NO_BEGIN, 1);
    assert_int_equal(x->t.begins, 1);
    free(x);

    s.n = 0;
    sb_line(&s, 0, 1);
    put_span(&s, &m, 0, 0, 2);
    sb_end(&s, 0);
    x = feed_then_good(&s, NULL);
    expect_only(x, PLP_E_NO_BEGIN, 3);
    assert_int_equal(err(x, 0), 4 + 8 + 4); /* every payload skipped */
    free(x);
}

static void test_truncated_frame(void **state)
{
    (void)state;
    static sb_t s;
    static model_t m;
    model_init(&m, FW, FH, PLP_FMT_RGB565, PLP_COMP_NONE, 0);
    start(&s, PLP_FMT_RGB565, PLP_COMP_NONE, 2, 3);
    put_span(&s, &m, 1, 2, 4); /* stops half-way: 1 of 3 spans, no end */
    bench_t *x = feed_then_good(&s, NULL);
    expect_only(x, PLP_E_TRUNCATED, 1);
    assert_int_equal(x->t.begins, 2);
    assert_int_equal(x->t.ends_bad, 1);
    free(x);
}

static void test_wrong_crc(void **state)
{
    (void)state;
    static sb_t s;
    static model_t m;
    s.n = 0;
    uint32_t crc = put_frame(&s, &m, 1, PLP_FMT_RGB565, PLP_COMP_RLD565, 0x808080);
    s.d[s.n - 4] ^= 1;
    bench_t *x = feed_then_good(&s, NULL);
    expect_only(x, PLP_E_CRC, 1);
    assert_int_equal(x->t.ends_bad, 1);
    free(x);
    /* last_crc is what the board computed, even when it did not match */
    x = bench_new(NULL);
    feed(x, &s);
    assert_int_equal(x->b.st.last_crc, crc);
    assert_int_equal(x->t.end_crc, crc);
    assert_int_equal(x->b.st.frames_shown, 0);
    free(x);
}

static void test_unsupported_format(void **state)
{
    (void)state;
    static sb_t s;
    static model_t m;
    const plb_config_t only565 = {BOARD_W, BOARD_H, 1u << PLP_FMT_RGB565, 0, 4096};
    struct {
        const plb_config_t *cfg;
        unsigned w, h, fmt, comp;
    } bad[] = {
        {&only565, FW, FH, PLP_FMT_RGB888, PLP_COMP_NONE},  /* format the board lacks */
        {&only565, FW, FH, PLP_FMT_RGB565, PLP_COMP_RLD565}, /* compression it lacks */
        {NULL, FW, FH, PLP_FMT_RGB888, PLP_COMP_RLD565},    /* RLD565 is for RGB565 */
        {NULL, FW, FH, 2, PLP_COMP_NONE},                   /* unknown format */
        {NULL, FW, FH, PLP_FMT_RGB565, 2},                  /* unknown compression */
        {NULL, BOARD_W + 1, FH, PLP_FMT_RGB565, PLP_COMP_NONE}, /* wider than the board */
        {NULL, FW, BOARD_H + 1, PLP_FMT_RGB565, PLP_COMP_NONE}, /* taller */
        {NULL, 0, FH, PLP_FMT_RGB565, PLP_COMP_NONE},           /* empty */
    };
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        s.n = 0;
        model_init(&m, FW, FH, PLP_FMT_RGB565, PLP_COMP_NONE, 0);
        sb_begin(&s, 1, bad[k].w, bad[k].h, bad[k].fmt, bad[k].comp, 0);
        bench_t *x = feed_then_good(&s, bad[k].cfg);
        expect_only(x, PLP_E_FORMAT, 1);
        assert_int_equal(x->t.begins, 1); /* the display never saw it */
        free(x);
    }
    /* what follows a refused begin has no frame */
    start(&s, PLP_FMT_RGB888, PLP_COMP_NONE, 0, 0);
    bench_t *x = bench_new(&only565);
    feed(x, &s);
    assert_int_equal(err(x, PLP_E_FORMAT), 1);
    assert_int_equal(err(x, PLP_E_NO_BEGIN), 1);
    free(x);
}

static void test_rld_overrun(void **state)
{
    (void)state;
    static sb_t s;
    /* a RUN of 4 in a span of 3 */
    start(&s, PLP_FMT_RGB565, PLP_COMP_RLD565, 0, 1);
    sb_span_payload(&s, 0, 3, (const uint8_t *)"\x43", 1);
    bench_t *x = feed_then_good(&s, NULL);
    expect_only(x, PLP_E_SPAN, 1);
    free(x);

    /* a LITERAL of 2 after 2 of 3 pixels */
    start(&s, PLP_FMT_RGB565, PLP_COMP_RLD565, 0, 1);
    sb_span_payload(&s, 0, 3, (const uint8_t *)"\x41\x01\x11\x22\x33\x44", 6);
    x = feed_then_good(&s, NULL);
    expect_only(x, PLP_E_SPAN, 1);
    assert_int_equal(err(x, 0), 4); /* the literal's pixel bytes, skipped */
    free(x);

    /* a byte after the last pixel */
    start(&s, PLP_FMT_RGB565, PLP_COMP_RLD565, 0, 1);
    sb_span_payload(&s, 0, 2, (const uint8_t *)"\x41\x40", 2);
    x = feed_then_good(&s, NULL);
    expect_only(x, PLP_E_SPAN, 1);
    free(x);

    /* tokens that stop short: 2 of 5 pixels; and a literal cut in half */
    start(&s, PLP_FMT_RGB565, PLP_COMP_RLD565, 0, 1);
    sb_span_payload(&s, 0, 5, (const uint8_t *)"\x41", 1);
    x = feed_then_good(&s, NULL);
    expect_only(x, PLP_E_SPAN, 1);
    free(x);
    start(&s, PLP_FMT_RGB565, PLP_COMP_RLD565, 0, 1);
    sb_span_payload(&s, 0, 1, (const uint8_t *)"\x00\x12", 2);
    x = feed_then_good(&s, NULL);
    expect_only(x, PLP_E_SPAN, 1);
    free(x);
}

static void test_rld_bad_delta(void **state)
{
    (void)state;
    static sb_t s;
    /* prev is 0x0000 at the span start: red -1 leaves the range */
    start(&s, PLP_FMT_RGB565, PLP_COMP_RLD565, 0, 1);
    sb_span_payload(&s, 0, 2, (const uint8_t *)"\x81\x00\xE0", 3);
    bench_t *x = feed_then_good(&s, NULL);
    expect_only(x, PLP_E_SPAN, 1);
    free(x);

    /* white, then green + 1 */
    start(&s, PLP_FMT_RGB565, PLP_COMP_RLD565, 0, 1);
    sb_span_payload(&s, 0, 2, (const uint8_t *)"\x00\xFF\xFF\x80\x04", 5);
    x = feed_then_good(&s, NULL);
    expect_only(x, PLP_E_SPAN, 1);
    free(x);

    /* and prev resets at every span: a delta valid after the first span's
     * last pixel is not valid at the second's start */
    start(&s, PLP_FMT_RGB565, PLP_COMP_RLD565, 0, 2);
    sb_span_payload(&s, 0, 1, (const uint8_t *)"\x00\x21\x08", 3); /* r1 g1 b1 */
    sb_span_payload(&s, 2, 1, (const uint8_t *)"\x80\xFF", 2);     /* -1 -1 -1 */
    x = feed_then_good(&s, NULL);
    expect_only(x, PLP_E_SPAN, 1);
    free(x);
}

/* ---- control requests ---- */

static void test_get_info(void **state)
{
    (void)state;
    const plb_config_t cfg = {320, 240, 3, PLP_FEAT_RLD565, 0x01020304};
    bench_t *x = bench_new(&cfg);
    uint8_t out[32];
    static const uint8_t want[PLP_INFO_BYTES] = {
        0x50, 0x4C, 0x42, 0x31, /* magic "PLB1" */
        PLP_VERSION, 0,         /* version */
        0x40, 0x01,             /* width 320 */
        0xF0, 0x00,             /* height 240 */
        0x03,                   /* formats */
        0x01,                   /* features */
        0x04, 0x03, 0x02, 0x01, /* max_transfer */
        0, 0, 0, 0,             /* reserved */
    };
    memset(out, 0xEE, sizeof out);
    assert_int_equal(plb_control(&x->b, PLP_REQ_GET_INFO, out, sizeof out), PLP_INFO_BYTES);
    assert_memory_equal(out, want, sizeof want);
    assert_int_equal(out[PLP_INFO_BYTES], 0xEE);
    /* a short wLength gets the start */
    memset(out, 0xEE, sizeof out);
    assert_int_equal(plb_control(&x->b, PLP_REQ_GET_INFO, out, 6), 6);
    assert_memory_equal(out, want, 6);
    assert_int_equal(out[6], 0xEE);
    assert_int_equal(plb_control(&x->b, PLP_REQ_GET_INFO, NULL, 20), 0);
    assert_int_equal(plb_control(&x->b, 0, out, sizeof out), -1);
    assert_int_equal(plb_control(&x->b, 99, out, sizeof out), -1);
    free(x);
    /* the board advertises only what the core implements */
    const plb_config_t odd = {16, 16, 0xFF, 0xFF, 64};
    x = bench_new(&odd);
    assert_int_equal(plb_control(&x->b, PLP_REQ_GET_INFO, out, sizeof out), PLP_INFO_BYTES);
    assert_int_equal(out[10], 3);
    assert_int_equal(out[11], PLP_FEAT_RLD565);
    free(x);
}

static void test_get_status(void **state)
{
    (void)state;
    static sb_t s;
    static model_t m;
    s.n = 0;
    uint32_t crc = put_frame(&s, &m, 1, PLP_FMT_RGB565, PLP_COMP_NONE, 0);
    sb_hdr(&s, 9, 1);                  /* E_TYPE, 1 byte skipped */
    sb_u8(&s, 0);
    sb_bytes(&s, "\x01\x02", 2);      /* E_MAGIC, 2 bytes skipped */
    sb_end(&s, 0);                     /* E_NO_BEGIN, 4 bytes skipped */
    bench_t *x = bench_new(NULL);
    feed(x, &s);
    uint8_t out[PLP_STATUS_BYTES + 4];
    memset(out, 0xEE, sizeof out);
    assert_int_equal(PLP_STATUS_BYTES, 52);
    assert_int_equal(plb_control(&x->b, PLP_REQ_GET_STATUS, out, sizeof out), PLP_STATUS_BYTES);
    assert_int_equal(plp_get32(out + 0), 1);   /* frames_shown */
    assert_int_equal(plp_get32(out + 4), crc); /* last_crc */
    assert_int_equal(plp_get32(out + 8 + 4 * 0), 2 + 1 + 4);
    assert_int_equal(plp_get32(out + 8 + 4 * PLP_E_MAGIC), 1);
    assert_int_equal(plp_get32(out + 8 + 4 * PLP_E_TYPE), 1);
    assert_int_equal(plp_get32(out + 8 + 4 * PLP_E_LENGTH), 0);
    assert_int_equal(plp_get32(out + 8 + 4 * PLP_E_NO_BEGIN), 1);
    assert_int_equal(plp_get32(out + 8 + 4 * PLP_E_CRC), 0);
    assert_int_equal(out[48] | out[49] << 8, PLP_E_NO_BEGIN); /* last_error */
    assert_int_equal(out[48 - 4], 0);                          /* errors[PLP_E_COUNT - 1] */
    assert_int_equal(out[50] | out[51] << 8, 0);               /* reserved */
    assert_int_equal(out[52], 0xEE);
    free(x);
}

static void test_reset(void **state)
{
    (void)state;
    static sb_t s;
    static model_t m;
    start(&s, PLP_FMT_RGB565, PLP_COMP_NONE, 0, 1);
    sb_bytes(&s, "PL\x03", 3); /* and half a header */
    bench_t *x = bench_new(NULL);
    plb_feed(&x->b, (const uint8_t *)"zz", 2); /* some errors to clear */
    feed(x, &s);
    assert_int_equal(x->b.in_frame, 1);
    assert_int_equal(err(x, PLP_E_MAGIC), 1);
    assert_int_equal(plb_control(&x->b, PLP_REQ_RESET, NULL, 0), 0);
    assert_int_equal(x->b.in_frame, 0);
    assert_int_equal(x->t.ends_bad, 1); /* the display heard the frame go */
    uint8_t out[PLP_STATUS_BYTES], zero[PLP_STATUS_BYTES] = {0};
    assert_int_equal(plb_control(&x->b, PLP_REQ_GET_STATUS, out, sizeof out), PLP_STATUS_BYTES);
    assert_memory_equal(out, zero, sizeof out);
    /* the parser starts afresh: a good frame shows with no error */
    s.n = 0;
    put_frame(&s, &m, 5, PLP_FMT_RGB565, PLP_COMP_RLD565, 0x0F0F0F);
    feed(x, &s);
    assert_int_equal(x->b.st.frames_shown, 1);
    assert_int_equal(err_total(x), 0);
    assert_int_equal(err(x, 0), 0);
    assert_frame_equals(x, &m);
    /* RESET with no frame open and a display without callbacks */
    static const plb_display_t none = {NULL, NULL, NULL, NULL};
    plb_init(&x->b, &cfg_full, &none, NULL);
    feed(x, &s);
    assert_int_equal(x->b.st.frames_shown, 1);
    assert_int_equal(plb_control(&x->b, PLP_REQ_RESET, NULL, 0), 0);
    assert_int_equal(x->b.st.frames_shown, 0);
    plb_init(&x->b, &cfg_full, NULL, NULL);
    feed(x, &s);
    assert_int_equal(x->b.st.frames_shown, 1);
    free(x);
}

/* ---- RLD565 ---- */

/* The fewest bytes any valid token stream can take for px[0..n): a dynamic
 * programme over token boundaries (prev at i is px[i-1], as decoding is
 * lossless), to measure the greedy encoder against. */
static size_t rld_optimal(const uint16_t *px, size_t n)
{
    size_t *c = malloc((n + 1) * sizeof *c);
    assert_non_null(c);
    c[n] = 0;
    for (size_t i = n; i-- > 0;) {
        size_t best = SIZE_MAX;
        uint16_t prev = i ? px[i - 1] : 0;
        for (size_t l = 1; l <= RLD565_RUN_MAX && i + l <= n && px[i + l - 1] == prev; l++)
            if (1 + c[i + l] < best)
                best = 1 + c[i + l];
        for (size_t l = 1; l <= RLD565_DELTA_MAX && i + l <= n; l++) {
            uint8_t d;
            if (!rld565_delta_code(i + l - 1 ? px[i + l - 2] : 0, px[i + l - 1], &d))
                break;
            if (1 + l + c[i + l] < best)
                best = 1 + l + c[i + l];
        }
        for (size_t l = 1; l <= RLD565_LITERAL_MAX && i + l <= n; l++)
            if (1 + 2 * l + c[i + l] < best)
                best = 1 + 2 * l + c[i + l];
        c[i] = best;
    }
    size_t r = c[0];
    free(c);
    return r;
}

/* Encodes, checks the size against the bound and the optimum, decodes, and
 * checks every smaller cap fails. Returns the encoded size. */
static size_t round_trip(const uint16_t *px, uint16_t n)
{
    size_t cap = rld565_bound(n);
    uint8_t *enc = malloc(cap + 1);
    uint16_t *dec = malloc(((size_t)n + 1) * sizeof *dec);
    assert_non_null(enc);
    assert_non_null(dec);
    size_t len = rld565_encode(px, n, enc, cap);
    assert_true(len > 0 && len <= cap);
    if (n <= 4096)
        assert_true(len >= rld_optimal(px, n));
    assert_int_equal(rld565_decode(enc, len, dec, n), RLD565_OK);
    assert_memory_equal(dec, px, (size_t)n * sizeof *px);
    assert_int_equal(rld565_encode(px, n, enc, len), len);
    assert_int_equal(rld565_encode(px, n, enc, len - 1), 0);
    if (len > 1)
        assert_int_equal(rld565_encode(px, n, enc, len / 2), 0);
    /* the same stream through the board, split at random */
    if (n <= BOARD_W) {
        static sb_t s;
        static model_t m;
        s.n = 0;
        model_init(&m, n, 1, PLP_FMT_RGB565, PLP_COMP_RLD565, 0);
        for (unsigned k = 0; k < n; k++) {
            m.px[2 * k] = (uint8_t)(px[k] & 255);
            m.px[2 * k + 1] = (uint8_t)(px[k] >> 8);
        }
        sb_begin(&s, 1, n, 1, PLP_FMT_RGB565, PLP_COMP_RLD565, 0);
        sb_line(&s, 0, 1);
        sb_span_payload(&s, 0, n, enc, len);
        sb_end(&s, model_crc(&m));
        bench_t *x = bench_new(NULL);
        for (size_t i = 0; i < s.n;) {
            size_t k = 1 + rng() % 7;
            if (k > s.n - i)
                k = s.n - i;
            plb_feed(&x->b, s.d + i, k);
            i += k;
        }
        assert_int_equal(x->b.st.frames_shown, 1);
        assert_int_equal(err_total(x), 0);
        assert_frame_equals(x, &m);
        free(x);
    }
    free(enc);
    free(dec);
    return len;
}

/* A Gouraud-shaded span: intensity interpolated linearly between vertices
 * 12..47 pixels apart (the polygon edges a scan line crosses), times a
 * surface colour, rounded to 8 bits, truncated to RGB565. */
static void gouraud(uint16_t *px, unsigned n, uint32_t seed)
{
    rng_state = seed;
    unsigned x = 0, i0 = 60 + rng() % 160;
    while (x < n) {
        unsigned len = 12 + rng() % 36, i1 = 40 + rng() % 200;
        for (unsigned k = 0; k < len && x < n; k++, x++) {
            unsigned i = (i0 * (len - k) + i1 * k + len / 2) / len; /* 0..255 */
            unsigned r = (i * 255 + 127) / 255, g = (i * 230 + 127) / 255, b = (i * 190 + 127) / 255;
            px[x] = to565((uint32_t)r << 16 | (uint32_t)g << 8 | b);
        }
        i0 = i1;
    }
}

static void test_rld_round_trip(void **state)
{
    (void)state;
    static uint16_t px[65535];
    static const uint16_t lens[] = {1, 2, 3, 63, 64, 65, 127, 128, 129, 200, 1000};
    rng_state = 12345;
    for (size_t t = 0; t < sizeof lens / sizeof lens[0]; t++) {
        uint16_t n = lens[t];
        for (int kind = 0; kind < 5; kind++) {
            uint16_t v = (uint16_t)rng();
            for (unsigned k = 0; k < n; k++) {
                switch (kind) {
                case 0: /* noise: literals */
                    px[k] = (uint16_t)rng();
                    break;
                case 1: { /* a random walk within delta reach, clamped */
                    int r = (v >> 11) + (int)(rng() % 8) - 4, g = ((v >> 5) & 63) + (int)(rng() % 8) - 4;
                    int b = (v & 31) + (int)(rng() % 4) - 2;
                    r = r < 0 ? 0 : r > 31 ? 31 : r;
                    g = g < 0 ? 0 : g > 63 ? 63 : g;
                    b = b < 0 ? 0 : b > 31 ? 31 : b;
                    px[k] = v = (uint16_t)(r << 11 | g << 5 | b);
                    break;
                }
                case 2: /* runs of random length and value, zeros too */
                    if (rng() % 6 == 0)
                        v = rng() % 3 ? (uint16_t)rng() : 0;
                    px[k] = v;
                    break;
                case 3: /* everything mixed */
                    if (rng() % 3 == 0)
                        v = (uint16_t)rng();
                    else if (rng() % 2)
                        v = (uint16_t)(v ^ (rng() % 2 ? 0x0821 : 0));
                    px[k] = v;
                    break;
                default: /* the extremes: 0x0000 and 0xFFFF */
                    px[k] = rng() % 2 ? 0xFFFF : 0;
                    break;
                }
            }
            round_trip(px, n);
        }
    }
    gouraud(px, 65535, 7); /* the longest span */
    round_trip(px, 65535);
    assert_int_equal(rld565_encode(px, 0, (uint8_t *)px, 10), 0);
}

static void test_rld_decode_errors(void **state)
{
    (void)state;
    uint16_t px[8];
    assert_int_equal(rld565_decode((const uint8_t *)"\x43", 1, px, 3), RLD565_E_OVERRUN);
    assert_int_equal(rld565_decode((const uint8_t *)"\x42\x40", 2, px, 3), RLD565_E_OVERRUN);
    assert_int_equal(rld565_decode((const uint8_t *)"\x41", 1, px, 3), RLD565_E_SHORT);
    assert_int_equal(rld565_decode((const uint8_t *)"\x01\x00\x00\x00", 4, px, 2), RLD565_E_SHORT);
    assert_int_equal(rld565_decode((const uint8_t *)"\x81\x00", 2, px, 2), RLD565_E_SHORT);
    assert_int_equal(rld565_decode((const uint8_t *)"", 0, px, 1), RLD565_E_SHORT);
    assert_int_equal(rld565_decode((const uint8_t *)"\x80\xE0", 2, px, 1), RLD565_E_DELTA); /* r 0 - 1 */
    assert_int_equal(rld565_decode((const uint8_t *)"\x80\x10", 2, px, 1), RLD565_E_DELTA); /* g 0 - 4 */
    assert_int_equal(rld565_decode((const uint8_t *)"\x80\x03", 2, px, 1), RLD565_E_DELTA); /* b 0 - 1 */
    assert_int_equal(rld565_decode((const uint8_t *)"\x00\xFF\xFF\x80\x01", 5, px, 2), RLD565_E_DELTA);
    /* every token kind, by hand: literal 0x8410 (16, 32, 16), run 2, deltas
     * +1/+1/+1 then -4/-4/-2 */
    assert_int_equal(rld565_decode((const uint8_t *)"\x00\x10\x84\x41\x81\x25\x92", 7, px, 5), RLD565_OK);
    assert_int_equal(px[0], 0x8410);
    assert_int_equal(px[1], 0x8410);
    assert_int_equal(px[2], 0x8410);
    assert_int_equal(px[3], 17 << 11 | 33 << 5 | 17);
    assert_int_equal(px[4], 13 << 11 | 29 << 5 | 15);
    /* and the encoder picks the same tokens for those pixels */
    uint8_t enc[16];
    assert_int_equal(rld565_encode(px, 5, enc, sizeof enc), 7);
    assert_memory_equal(enc, "\x00\x10\x84\x41\x81\x25\x92", 7);
    assert_int_equal(rld565_token_pixels(0x3F), 64);
    assert_int_equal(rld565_token_pixels(0x7F), 64);
    assert_int_equal(rld565_token_pixels(0xFF), 128);
}

static void test_rld_gouraud_size(void **state)
{
    (void)state;
    static uint16_t px[512];
    size_t raw = 0, enc = 0, opt = 0;
    for (uint32_t seed = 1; seed <= 20; seed++) {
        uint16_t n = (uint16_t)(64 + seed * 20);
        gouraud(px, n, seed);
        enc += round_trip(px, n);
        opt += rld_optimal(px, n);
        raw += 2u * n;
    }
    printf("RLD565 Gouraud gradients: %zu of %zu raw bytes = %.1f%% (optimal token choice %.1f%%)\n", enc, raw,
           100.0 * (double)enc / (double)raw, 100.0 * (double)opt / (double)raw);
    assert_true(enc * 100 < raw * 60);

    size_t t = round_trip(teapot_y256, 249), t_opt = rld_optimal(teapot_y256, 249);
    printf("RLD565 teapot row 256, x 114..362: %zu of %u raw bytes = %.1f%% (optimal %zu)\n", t, 2 * 249,
           100.0 * (double)t / (2.0 * 249), t_opt);
    assert_true(t * 100 < 2 * 249 * 60);
}

PL_TEST_MAIN(NULL, NULL, test_crc_matches_zlib, test_frame_rgb565, test_frame_rgb888, test_frame_rld565,
             test_frame_edges, test_splits_identical, test_bad_magic_resync, test_bad_length, test_bad_type,
             test_span_beyond_width, test_span_overlap_order, test_line_order_range, test_spans_missing_or_extra,
             test_no_begin, test_truncated_frame, test_wrong_crc, test_unsupported_format, test_rld_overrun,
             test_rld_bad_delta, test_get_info, test_get_status, test_reset, test_rld_round_trip,
             test_rld_decode_errors, test_rld_gouraud_size)
