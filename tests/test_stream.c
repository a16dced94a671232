/* test_stream.c - the host streamer: the encoder's spans and bytes, its CRC
 * against zlib over the expected frame, and the whole path in process (engine
 * rtl -> line observer -> encoder -> virtual board) frame for frame; then the
 * CLI (env PL_CLI; skipped without it): the virtual board's PNG against
 * render's, a missing USB board, bad device strings.
 */
#include <stddef.h>
#include <stdint.h>


#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#include <zlib.h>

#include "pl_test.h"
#include "fixture.h"
#include "cli_common.h"
#include "engine_rtl.h"
#include "image.h"
#include "plb.h"
#include "runcli.h"
#include "scene.h"
#include "stream.h"
#include "transport.h"

/* ------------------------------------------------------------ helpers */

/* RGB565 as pl_proto.h defines it, written out here rather than taken from
 * pls_rgb565: top 5, 6, 5 bits. */
static uint16_t to565(const uint8_t *rgb)
{
    return (uint16_t)((rgb[0] & 0xF8u) << 8 | (rgb[1] & 0xFCu) << 3 | rgb[2] >> 3);
}

/* The frame as the board must show it, in the wire format, background 0. */
static uint8_t *expected_wire(const uint8_t *rgb, const uint8_t *cov, int w, int h, uint8_t format, size_t *len)
{
    int bpp = format == PLP_FMT_RGB565 ? 2 : 3;
    *len = (size_t)w * h * (size_t)bpp;
    uint8_t *o = calloc(1, *len);
    assert_non_null(o);
    for (size_t i = 0; i < (size_t)w * h; i++) {
        if (!cov[i])
            continue;
        if (bpp == 2) {
            uint16_t v = to565(rgb + 3 * i);
            o[2 * i] = (uint8_t)v;
            o[2 * i + 1] = (uint8_t)(v >> 8);
        } else {
            memcpy(o + 3 * i, rgb + 3 * i, 3);
        }
    }
    return o;
}

static uint32_t lcg(uint32_t *s)
{
    *s = *s * 1664525u + 1013904223u;
    return *s >> 8;
}

/* ------------------------------------------------------- encoder units */

static void test_find_spans(void **state)
{
    (void)state;
    const uint8_t row[10] = {0, 1, 1, 0, 5, 0, 0, 1, 1, 1};
    pls_span_t sp[8];
    assert_int_equal(pls_find_spans(row, 10, sp, 8), 3);
    assert_int_equal(sp[0].x, 1);
    assert_int_equal(sp[0].length, 2);
    assert_int_equal(sp[1].x, 4);
    assert_int_equal(sp[1].length, 1);
    assert_int_equal(sp[2].x, 7);
    assert_int_equal(sp[2].length, 3);
    const uint8_t none[4] = {0}, all[4] = {1, 1, 1, 1};
    assert_int_equal(pls_find_spans(none, 4, sp, 8), 0);
    assert_int_equal(pls_find_spans(all, 4, sp, 8), 1);
    assert_int_equal(sp[0].x, 0);
    assert_int_equal(sp[0].length, 4);
    /* more runs than room: the count, and only cap written */
    assert_int_equal(pls_find_spans(row, 10, sp, 1), 3);
    assert_int_equal(sp[0].x, 1);
}

static void test_rgb565(void **state)
{
    (void)state;
    assert_int_equal(pls_rgb565(255, 255, 255), 0xFFFF);
    assert_int_equal(pls_rgb565(0, 0, 0), 0);
    assert_int_equal(pls_rgb565(0xF8, 0, 0), 0xF800);
    assert_int_equal(pls_rgb565(0, 0xFC, 0), 0x07E0);
    assert_int_equal(pls_rgb565(0, 0, 0xF8), 0x001F);
    assert_int_equal(pls_rgb565(0x17, 0x2B, 0x3F), (0x17 >> 3) << 11 | (0x2B >> 2) << 5 | 0x3F >> 3);
}

static const uint8_t k_hdr_line[8] = {0x50, 0x4C, PLP_LINE, 0, 4, 0, 0, 0};

static void test_message_bytes(void **state)
{
    (void)state;
    pls_enc_t e;
    memset(&e, 0, sizeof e);
    pls_buf_t b = {0};
    pls_frame_t f = {0x01020304u, 4, 2, PLP_FMT_RGB565, PLP_COMP_NONE, 0};
    assert_int_equal(pls_enc_begin(&e, &f, &b), 0);
    const uint8_t begin[24] = {0x50, 0x4C, PLP_FRAME_BEGIN, 0, 16, 0, 0, 0, 4, 3, 2, 1, 4, 0, 2, 0,
                               PLP_FMT_RGB565, PLP_COMP_NONE, 0, 0, 0, 0, 0, 0};
    assert_int_equal(b.len, 24);
    assert_memory_equal(b.data, begin, 24);

    pls_buf_clear(&b);
    const uint8_t rgb[12] = {0xFF, 0, 0, 0, 0xFF, 0, 9, 9, 9, 0x10, 0x20, 0x30};
    const uint8_t cov[4] = {1, 1, 0, 1};
    assert_int_equal(pls_enc_line(&e, 1, rgb, cov, &b), 0);
    /* LINE(1, 2); SPAN(0, 2) F800 07E0; SPAN(3, 1) 0x10,0x20,0x30 -> 0x1106 */
    const uint8_t line[] = {0x50, 0x4C, PLP_LINE, 0, 4, 0, 0, 0, 1, 0, 2, 0,
                            0x50, 0x4C, PLP_SPAN, 0, 8, 0, 0, 0, 0, 0, 2, 0, 0x00, 0xF8, 0xE0, 0x07,
                            0x50, 0x4C, PLP_SPAN, 0, 6, 0, 0, 0, 3, 0, 1, 0, 0x06, 0x11};
    assert_int_equal(b.len, sizeof line);
    assert_memory_equal(b.data, line, sizeof line);
    /* out of order */
    assert_int_equal(pls_enc_line(&e, 1, rgb, cov, &b), PL_ERR_RANGE);
    assert_int_equal(pls_enc_line(&e, 2, rgb, cov, &b), PL_ERR_RANGE);

    pls_buf_clear(&b);
    uint32_t crc;
    assert_int_equal(pls_enc_end(&e, &b, &crc), 0);
    /* row 0 background, row 1 as above, row 1 pixel 2 background */
    const uint8_t frame[16] = {0, 0, 0, 0, 0, 0, 0, 0, 0x00, 0xF8, 0xE0, 0x07, 0, 0, 0x06, 0x11};
    assert_int_equal(crc, (uint32_t)crc32(0L, frame, sizeof frame));
    const uint8_t end[12] = {0x50, 0x4C, PLP_FRAME_END, 0, 4, 0, 0, 0, (uint8_t)crc, (uint8_t)(crc >> 8),
                             (uint8_t)(crc >> 16), (uint8_t)(crc >> 24)};
    assert_int_equal(b.len, 12);
    assert_memory_equal(b.data, end, 12);

    /* RGB888: the same line, 3 bytes a pixel, an empty line is LINE(y, 0) */
    f.format = PLP_FMT_RGB888;
    pls_buf_clear(&b);
    assert_int_equal(pls_enc_begin(&e, &f, &b), 0);
    pls_buf_clear(&b);
    const uint8_t zero[4] = {0};
    assert_int_equal(pls_enc_line(&e, 0, rgb, zero, &b), 0);
    assert_int_equal(b.len, 12);
    assert_memory_equal(b.data, k_hdr_line, 8);
    assert_int_equal(plp_get16(b.data + 8), 0);
    assert_int_equal(plp_get16(b.data + 10), 0);
    pls_buf_clear(&b);
    assert_int_equal(pls_enc_line(&e, 1, rgb, cov, &b), 0);
    assert_int_equal(b.len, 12 + 8 + 4 + 6 + 8 + 4 + 3);
    assert_int_equal(plp_get32(b.data + 16), 4 + 6);
    assert_memory_equal(b.data + 24, rgb, 6);
    assert_int_equal(plp_get32(b.data + 30 + 4), 4 + 3);
    assert_memory_equal(b.data + 30 + 12, rgb + 9, 3);

    /* settings refused */
    pls_frame_t bad = f;
    bad.compression = PLP_COMP_RLD565; /* with RGB888 */
    assert_int_equal(pls_enc_begin(&e, &bad, &b), PL_ERR_RANGE);
    bad = f;
    bad.width = 0;
    assert_int_equal(pls_enc_begin(&e, &bad, &b), PL_ERR_RANGE);
    pls_enc_free(&e);
    pls_buf_free(&b);
}

/* A random frame, some rows skipped (they are background), in each format:
 * the encoder's CRC is zlib's over the expected frame, and so is
 * pls_frame_crc's. */
static void test_crc_zlib(void **state)
{
    (void)state;
    const int w = 37, h = 11;
    uint8_t rgb[37 * 11 * 3], cov[37 * 11];
    uint32_t s = 12345;
    for (int i = 0; i < w * h; i++) {
        cov[i] = lcg(&s) % 3 != 0;
        for (int k = 0; k < 3; k++)
            rgb[3 * i + k] = (uint8_t)lcg(&s);
    }
    for (int row = 0; row < w; row++) /* a fully covered row and an empty one */
        cov[2 * w + row] = 1, cov[5 * w + row] = 0;
    for (int fmt = 0; fmt < 2; fmt++) {
        pls_enc_t e;
        memset(&e, 0, sizeof e);
        pls_buf_t b = {0};
        pls_frame_t f = {7, (uint16_t)w, (uint16_t)h, (uint8_t)fmt, PLP_COMP_NONE, 0};
        uint8_t cov2[37 * 11];
        memcpy(cov2, cov, sizeof cov);
        assert_int_equal(pls_enc_begin(&e, &f, &b), 0);
        for (int y = 0; y < h; y++) {
            if (y == 3 || y == 9 || y == 10) { /* skipped: shown as background */
                memset(cov2 + y * w, 0, (size_t)w);
                continue;
            }
            assert_int_equal(pls_enc_line(&e, y, rgb + 3 * w * y, cov + w * y, &b), 0);
        }
        uint32_t crc;
        assert_int_equal(pls_enc_end(&e, &b, &crc), 0);
        size_t len;
        uint8_t *want = expected_wire(rgb, cov2, w, h, (uint8_t)fmt, &len);
        assert_int_equal(crc, (uint32_t)crc32(0L, want, (uInt)len));
        assert_int_equal(pls_frame_crc(&f, rgb, cov2), crc);
        assert_int_equal(pls_crc32(0, want, len), crc);
        assert_int_equal(plb_crc32(0, want, len), crc);

        /* The board core agrees, fed in odd pieces. */
        plb_t board;
        plb_config_t bc = {64, 64, 3, PLP_FEAT_RLD565, 4096};
        plb_init(&board, &bc, NULL, NULL);
        for (size_t at = 0; at < b.len;) {
            size_t n = 1 + lcg(&s) % 29;
            if (n > b.len - at)
                n = b.len - at;
            plb_feed(&board, b.data + at, n);
            at += n;
        }
        uint8_t st[PLP_STATUS_BYTES];
        assert_int_equal(plb_control(&board, PLP_REQ_GET_STATUS, st, sizeof st), PLP_STATUS_BYTES);
        plp_status_t ps;
        assert_int_equal(pls_status_decode(st, PLP_STATUS_BYTES, &ps), 0);
        assert_int_equal(ps.frames_shown, 1);
        assert_int_equal(ps.last_crc, crc);
        free(want);
        pls_enc_free(&e);
        pls_buf_free(&b);
    }
}

/* RLD565 through the virtual board: flat runs, a ramp (deltas) and noise
 * (literals) on the widest line the protocol allows, row 1 not sent. */
static void test_rld565_virtual(void **state)
{
    (void)state;
    const int w = 16384, h = 3;
    uint8_t *rgb = calloc((size_t)w * h, 3), *cov = calloc((size_t)w * h, 1);
    assert_non_null(rgb);
    assert_non_null(cov);
    uint32_t s = 99;
    for (int x = 0; x < w; x++) {
        uint8_t *p = rgb + 3 * x;
        if (x < 100) { /* flat */
            p[0] = 200, p[1] = 100, p[2] = 50;
        } else if (x < 300) { /* a ramp */
            p[0] = (uint8_t)(x - 100), p[1] = (uint8_t)x, p[2] = 7;
        } else { /* noise */
            p[0] = (uint8_t)lcg(&s), p[1] = (uint8_t)lcg(&s), p[2] = (uint8_t)lcg(&s);
        }
        cov[x] = x % 1000 != 999;
    }
    memcpy(rgb + 3 * 2 * w, rgb, (size_t)w * 3); /* row 2: all noise row 0, fully covered */
    memset(cov + 2 * w, 1, (size_t)w);
    plt_t *t;
    char msg[PLT_MSG_MAX];
    assert_int_equal(plt_open("virtual", &t, msg), 0);
    pls_enc_t e;
    memset(&e, 0, sizeof e);
    pls_buf_t b = {0};
    pls_frame_t f = {1, (uint16_t)w, (uint16_t)h, PLP_FMT_RGB565, PLP_COMP_RLD565, 0};
    assert_int_equal(pls_enc_begin(&e, &f, &b), 0);
    assert_int_equal(pls_enc_line(&e, 0, rgb, cov, &b), 0);
    assert_int_equal(pls_enc_line(&e, 2, rgb + 6 * w, cov + 2 * w, &b), 0);
    uint32_t crc;
    assert_int_equal(pls_enc_end(&e, &b, &crc), 0);
    assert_int_equal(t->be->bulk_write(t, b.data, b.len), 0);
    plp_status_t st;
    assert_int_equal(plt_get_status(t, &st), 0);
    assert_int_equal(st.frames_shown, 1);
    assert_int_equal(st.last_crc, crc);
    int bw, bh;
    const uint8_t *wire;
    uint8_t fmt;
    assert_non_null(plt_virtual_frame(t, &bw, &bh, &wire, &fmt));
    memset(cov + w, 0, (size_t)w); /* row 1 never sent */
    size_t len;
    uint8_t *want = expected_wire(rgb, cov, w, h, PLP_FMT_RGB565, &len);
    assert_int_equal(fmt, PLP_FMT_RGB565);
    assert_memory_equal(wire, want, len);
    free(want);
    pls_enc_free(&e);
    pls_buf_free(&b);
    assert_int_equal(t->be->close(t, NULL), 0);
    free(rgb);
    free(cov);
}

static void test_device_spec(void **state)
{
    (void)state;
    plt_spec_t sp;
    assert_int_equal(plt_parse_spec("1209:0001", &sp), 0);
    assert_int_equal(sp.kind, PLT_SPEC_VIDPID);
    assert_int_equal(sp.vid, 0x1209);
    assert_int_equal(sp.pid, 1);
    assert_int_equal(plt_parse_spec("cafe:BABE", &sp), 0);
    assert_int_equal(sp.vid, 0xCAFE);
    assert_int_equal(sp.pid, 0xBABE);
    assert_int_equal(plt_parse_spec("usb", &sp), 0);
    assert_int_equal(sp.vid, PLP_DEFAULT_VID);
    assert_int_equal(plt_parse_spec("usb:1:2", &sp), 0);
    assert_int_equal(sp.kind, PLT_SPEC_BUSADDR);
    assert_int_equal(sp.bus, 1);
    assert_int_equal(sp.addr, 2);
    assert_int_equal(plt_parse_spec("virtual", &sp), 0);
    assert_int_equal(sp.kind, PLT_SPEC_VIRTUAL);
    assert_null(sp.png);
    assert_int_equal(plt_parse_spec("virtual:a:b.png", &sp), 0);
    assert_string_equal(sp.png, "a:b.png");
    const char *bad[] = {"", "1209", "1209:", ":0001", "12345:0001", "1209:0001:3", "12g9:0001", "usb:",
                         "usb:1", "usb:0:1", "usb:1:0", "usb:256:1", "usb:1:128", "usb:1:2:3", "usb:-1:2",
                         "virtual:", "virtualx", "1:2 ", " 1:2"};
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        if (plt_parse_spec(bad[k], &sp) != PLT_E_SPEC)
            fail_msg("'%s' was accepted", bad[k]);
    }
    char msg[PLT_MSG_MAX];
    plt_t *t = (plt_t *)1;
    assert_int_equal(plt_open("usb:1", &t, msg), PLT_E_SPEC);
    assert_null(t);
    assert_non_null(strstr(plt_strerror(PLT_E_ACCESS), "99-patchline.rules"));
    assert_non_null(strstr(plt_strerror(PLT_E_ACCESS), "udevadm control --reload"));
}

/* ------------------------------------------------- end to end, in process */

typedef struct e2e {
    scene_t scene;
    cli_view_opts_t vo;
    cli_hw_opts_t ho;
    rtl_config_t hw;
    camera_t cam0;
} e2e_t;

static void e2e_setup(e2e_t *x, int w, int h)
{
    memset(x, 0, sizeof *x);
    cli_opts_init(&x->vo, &x->ho);
    x->vo.w = w;
    x->vo.h = h;
    assert_int_equal(scene_builtin("teapot", &x->scene), 0);
    pl_diag_t d = {0};
    assert_int_equal(cli_camera(&x->scene, &x->vo, &x->cam0, &d), 0);
    rtl_config_default(&x->hw);
}

/* The frame's camera orbited as patchline stream does (light following). */
static void orbit_cam(const e2e_t *x, double deg, camera_t *cam)
{
    pl_diag_t d = {0};
    view_t v = pls_orbit_view(&x->cam0.v, deg);
    v.light = v3(0, 0, 1);
    assert_int_equal(camera_init(cam, &v, &d), 0);
    v.light = v3_add(v3_add(v3_scale(cam->fwd, -1.0), v3_scale(cam->upv, 0.6)), v3_scale(cam->right, -0.5));
    assert_int_equal(camera_init(cam, &v, &d), 0);
}

/* Plain engine rtl render (no observer) of cam into fb. */
static void plain_render(const e2e_t *x, const camera_t *cam, framebuffer_t *fb)
{
    pl_diag_t d = {0};
    screen_scene_t ss;
    assert_int_equal(camera_project_scene(cam, &x->scene, &ss, &d), 0);
    render_opts_t ro;
    render_opts_default(&ro);
    rtl_opts_t rx;
    rtl_opts_init(&rx, &x->hw);
    ro.ext = &rx.ext;
    engine_stats_t st;
    memset(&st, 0, sizeof st);
    assert_int_equal(engine_rtl.render(&ss, cam, &ro, fb, &st, &d), 0);
    screen_scene_free(&ss);
}

static void stream_frames(uint8_t format, uint8_t comp, int w, int h, int frames, double orbit)
{
    e2e_t x;
    e2e_setup(&x, w, h);
    plt_t *t;
    char msg[PLT_MSG_MAX];
    assert_int_equal(plt_open("virtual", &t, msg), 0);
    framebuffer_t fb, ref;
    assert_int_equal(fb_alloc(&fb, w, h), 0);
    assert_int_equal(fb_alloc(&ref, w, h), 0);
    render_opts_t ro;
    render_opts_default(&ro);
    rtl_opts_t rx;
    rtl_opts_init(&rx, &x.hw);
    ro.ext = &rx.ext;
    uint32_t shown = 0;
    uint8_t *first = malloc((size_t)w * h * 3);
    assert_non_null(first);
    for (int i = 0; i < frames; i++) {
        camera_t cam;
        orbit_cam(&x, orbit * i, &cam);
        pl_diag_t d = {0};
        screen_scene_t ss;
        assert_int_equal(camera_project_scene(&cam, &x.scene, &ss, &d), 0);
        pls_frame_t f = {(uint32_t)i, (uint16_t)w, (uint16_t)h, format, comp, 0};
        pls_result_t res;
        int rc = pls_stream_frame(t, &f, &ss, &cam, &ro, &fb, shown, &res, &d);
        if (rc)
            fail_msg("frame %d: %s", i, d.msg);
        screen_scene_free(&ss);
        shown = res.status.frames_shown;
        assert_int_equal(shown, (uint32_t)i + 1);
        assert_int_equal(res.raw_bytes, (uint64_t)w * h * (format == PLP_FMT_RGB565 ? 2 : 3));
        assert_true(res.bytes > 0);

        plain_render(&x, &cam, &ref);
        assert_memory_equal(fb.rgb, ref.rgb, (size_t)w * h * 3); /* streaming changed nothing */
        assert_memory_equal(fb.mask, ref.mask, (size_t)w * h);
        assert_true(fb_covered(&ref) > (uint64_t)w * h / 20); /* the teapot is in view */
        int bw, bh;
        const uint8_t *wire;
        uint8_t fmt;
        const uint8_t *shown_rgb = plt_virtual_frame(t, &bw, &bh, &wire, &fmt);
        assert_non_null(shown_rgb);
        assert_int_equal(bw, w);
        assert_int_equal(bh, h);
        assert_int_equal(fmt, format);
        if (format == PLP_FMT_RGB888) {
            /* bit for bit engine rtl's framebuffer: it is 0 where not covered */
            assert_memory_equal(shown_rgb, ref.rgb, (size_t)w * h * 3);
        } else {
            size_t len;
            uint8_t *want = expected_wire(ref.rgb, ref.mask, w, h, PLP_FMT_RGB565, &len);
            assert_memory_equal(wire, want, len);
            assert_int_equal(res.crc, (uint32_t)crc32(0L, want, (uInt)len));
            free(want);
        }
        if (i == 0)
            memcpy(first, ref.rgb, (size_t)w * h * 3);
        else if (orbit != 0.0) /* the orbit moved the view */
            assert_true(memcmp(first, ref.rgb, (size_t)w * h * 3) != 0);
    }
    plp_status_t st;
    assert_int_equal(plt_get_status(t, &st), 0);
    assert_int_equal(st.frames_shown, (uint32_t)frames);
    for (int k = 1; k < PLP_E_COUNT; k++)
        assert_int_equal(st.errors[k], 0);
    free(first);
    fb_free(&fb);
    fb_free(&ref);
    scene_free(&x.scene);
    assert_int_equal(t->be->close(t, NULL), 0);
}

static void test_e2e_rgb888_orbit(void **state)
{
    (void)state;
    stream_frames(PLP_FMT_RGB888, PLP_COMP_NONE, 160, 120, 3, 20.0);
}

static void test_e2e_rgb565_rld565(void **state)
{
    (void)state;
    stream_frames(PLP_FMT_RGB565, PLP_COMP_RLD565, 160, 120, 2, 45.0);
}

static void test_e2e_rgb565_none(void **state)
{
    (void)state;
    stream_frames(PLP_FMT_RGB565, PLP_COMP_NONE, 96, 72, 1, 0.0);
}

/* A transport that flips the last byte of the first write carrying a span
 * (a pixel byte, in RGB888 without compression) before the virtual board
 * sees it: the board's CRC differs and the driver says so. */
typedef struct corrupt {
    plt_t base;
    plt_t *inner;
    int done;
} corrupt_t;

static int cr_write(plt_t *t, const uint8_t *data, size_t n)
{
    corrupt_t *c = (corrupt_t *)t;
    if (c->done || n < 12 + 12 + 3)
        return c->inner->be->bulk_write(c->inner, data, n);
    uint8_t *copy = malloc(n);
    assert_non_null(copy);
    memcpy(copy, data, n);
    copy[n - 1] ^= 0x01;
    c->done = 1;
    int rc = c->inner->be->bulk_write(c->inner, copy, n);
    free(copy);
    return rc;
}
static int cr_flush(plt_t *t, int ms) { return ((corrupt_t *)t)->inner->be->flush(((corrupt_t *)t)->inner, ms); }
static int cr_in(plt_t *t, uint8_t r, uint8_t *b, uint16_t n)
{
    return ((corrupt_t *)t)->inner->be->control_in(((corrupt_t *)t)->inner, r, b, n);
}

static void test_crc_mismatch(void **state)
{
    (void)state;
    plt_backend_t be = {"corrupt", NULL, NULL, cr_write, cr_flush, cr_in, NULL, NULL};
    corrupt_t c;
    memset(&c, 0, sizeof c);
    c.base.be = &be;
    char msg[PLT_MSG_MAX];
    assert_int_equal(plt_open("virtual", &c.inner, msg), 0);
    e2e_t x;
    e2e_setup(&x, 48, 36);
    framebuffer_t fb;
    assert_int_equal(fb_alloc(&fb, 48, 36), 0);
    render_opts_t ro;
    render_opts_default(&ro);
    rtl_opts_t rx;
    rtl_opts_init(&rx, &x.hw);
    ro.ext = &rx.ext;
    pl_diag_t d = {0};
    screen_scene_t ss;
    assert_int_equal(camera_project_scene(&x.cam0, &x.scene, &ss, &d), 0);
    pls_frame_t f = {0, 48, 36, PLP_FMT_RGB888, PLP_COMP_NONE, 0};
    pls_result_t res;
    assert_int_equal(pls_stream_frame(&c.base, &f, &ss, &x.cam0, &ro, &fb, 0, &res, &d), PL_ERR_RANGE);
    assert_true(c.done);
    if (!strstr(d.msg, "the board's CRC 0x") || !strstr(d.msg, "differs from the host's 0x"))
        fail_msg("message: %s", d.msg);
    assert_int_equal(res.status.frames_shown, 0);
    assert_int_equal(res.status.errors[PLP_E_CRC], 1);
    screen_scene_free(&ss);
    fb_free(&fb);
    scene_free(&x.scene);
    assert_int_equal(c.inner->be->close(c.inner, NULL), 0);
}

/* The orbit: a full turn is the start, a quarter turn keeps the distance and
 * the height above the look-at point. */
static void test_orbit(void **state)
{
    (void)state;
    view_t v = {0};
    v.eye = v3(3, -10, 4);
    v.look_at = v3(1, 1, 1);
    v.up = v3(0, 0, 2);
    view_t q = pls_orbit_view(&v, 90.0), full = pls_orbit_view(&v, 360.0), z = pls_orbit_view(&v, 0.0);
    assert_memory_equal(&z, &v, sizeof v);
    assert_true(fabs(full.eye.x - v.eye.x) < 1e-9 && fabs(full.eye.y - v.eye.y) < 1e-9);
    /* r = (2, -11, 3) -> about z by +90 deg: (11, 2, 3) */
    assert_true(fabs(q.eye.x - 12.0) < 1e-9);
    assert_true(fabs(q.eye.y - 3.0) < 1e-9);
    assert_true(fabs(q.eye.z - 4.0) < 1e-9);
}

/* ------------------------------------------------------------ the CLI */

static char g_cli[4096];
static char g_tmp[4096];

typedef struct cli_run {
    int status; /* exit code, -1 when killed */
    double secs;
    char err[8192];
    char out[8192];
} cli_run_t;

static void slurp_into(const char *path, char *buf, size_t cap)
{
    buf[0] = 0;
    FILE *f = fopen(path, "rb");
    if (!f)
        return;
    size_t n = fread(buf, 1, cap - 1, f);
    buf[n] = 0;
    fclose(f);
}

static void run(cli_run_t *r, const char *const *args)
{
    char outp[4200], errp[4200];
    snprintf(outp, sizeof outp, "%s/out.txt", g_tmp);
    snprintf(errp, sizeof errp, "%s/err.txt", g_tmp);
    runcli_spec_t sp = {g_tmp, NULL, outp, errp, 120000};
    int to = 0;
    struct timespec a, b;
    clock_gettime(CLOCK_MONOTONIC, &a);
    int ws = runcli_run(g_cli, args, &sp, &to);
    clock_gettime(CLOCK_MONOTONIC, &b);
    r->secs = (double)(b.tv_sec - a.tv_sec) + (double)(b.tv_nsec - a.tv_nsec) * 1e-9;
    assert_false(to);
    r->status = WIFEXITED(ws) ? WEXITSTATUS(ws) : -1;
    slurp_into(outp, r->out, sizeof r->out);
    slurp_into(errp, r->err, sizeof r->err);
}

/* run, failing the test with the CLI's stderr unless it exits 0. */
static void run_ok(cli_run_t *r, const char *const *args)
{
    run(r, args);
    if (r->status)
        fail_msg("%s: %d: %s", args[0], r->status, r->err);
}

#define SKIP_WITHOUT_CLI()                                                                                       \
    do {                                                                                                         \
        if (!g_cli[0]) {                                                                                         \
            fprintf(stderr, "test_stream: PL_CLI not set, CLI test skipped\n");                                  \
            skip();                                                                                              \
        }                                                                                                        \
    } while (0)

static void test_cli_png_equals_render(void **state)
{
    (void)state;
    SKIP_WITHOUT_CLI();
    cli_run_t r;
    run_ok(&r, (const char *const[]){"stream", "teapot", "--device", "virtual:s.png", "--size", "64x48", "--format",
                                    "rgb888", NULL});
    assert_non_null(strstr(r.out, "frames/s"));
    assert_non_null(strstr(r.out, "bytes per frame"));
    run_ok(&r, (const char *const[]){"render", "teapot", "--size", "64x48", "-o", "r.png", "-q", NULL});
    char p1[4200], p2[4200];
    snprintf(p1, sizeof p1, "%s/s.png", g_tmp);
    snprintf(p2, sizeof p2, "%s/r.png", g_tmp);
    int w1, h1, w2, h2;
    void *i1, *i2;
    pl_diag_t d = {0};
    assert_int_equal(image_read_png(p1, 3, &w1, &h1, &i1, &d), 0);
    assert_int_equal(image_read_png(p2, 3, &w2, &h2, &i2, &d), 0);
    assert_int_equal(w1, 64);
    assert_int_equal(h1, 48);
    assert_int_equal(w2, 64);
    assert_int_equal(h2, 48);
    assert_memory_equal(i1, i2, 64 * 48 * 3);
    free(i1);
    free(i2);
}

static void test_cli_frames_orbit_rld(void **state)
{
    (void)state;
    SKIP_WITHOUT_CLI();
    cli_run_t r;
    run_ok(&r, (const char *const[]){"stream", "teapot", "-d", "virtual", "--size", "80x60", "--frames", "3",
                                    "--orbit", "30", "--compress", "rld565", NULL});
    assert_non_null(strstr(r.out, "frame 3/3"));
    assert_non_null(strstr(r.out, "streamed 3 frames"));
    run_ok(&r, (const char *const[]){"stream", "teapot", "-d", "virtual", "--size", "16x12", "-q", NULL});
    assert_string_equal(r.out, "");
}

/* After streaming, the board's own counts are printed: frames shown and
 * errors from GET_STATUS, and GET_COUNTERS' bytes received, which must be the
 * sum of the bytes the host says it sent frame by frame. */
static void test_cli_board_counters(void **state)
{
    (void)state;
    SKIP_WITHOUT_CLI();
    cli_run_t r;
    run_ok(&r, (const char *const[]){"stream", "teapot", "-d", "virtual", "--size", "80x60", "--frames", "3",
                                    "--orbit", "40", NULL});
    unsigned long long sum = 0;
    for (int i = 1; i <= 3; i++) {
        char key[32];
        snprintf(key, sizeof key, "frame %d/3: ", i);
        const char *p = strstr(r.out, key);
        assert_non_null(p);
        sum += strtoull(p + strlen(key), NULL, 10);
    }
    assert_true(sum > 0);
    char want[160];
    snprintf(want, sizeof want, "board counters: %llu bytes received, 3 frames begun, 0 bus resets, 0 USB errors",
             sum);
    if (!strstr(r.out, want))
        fail_msg("no '%s' in:\n%s", want, r.out);
    assert_non_null(strstr(r.out, "board: 3 frames shown"));
    assert_non_null(strstr(r.out, "errors: none"));
}

static void test_cli_no_device(void **state)
{
    (void)state;
    SKIP_WITHOUT_CLI();
    cli_run_t r;
    const char *a[] = {"stream", "teapot", "--device", "1209:0001", NULL};
    run(&r, a);
#if PL_HAVE_USB
    assert_int_equal(r.status, 1);
    if (!strstr(r.err, "no device"))
        fail_msg("stderr: %s", r.err);
    assert_true(r.secs < 10.0);
    const char *b[] = {"stream", "teapot", "--device", "usb:3:7", NULL};
    run(&r, b);
    assert_int_equal(r.status, 1);
    assert_non_null(strstr(r.err, "no device"));
#else
    assert_int_equal(r.status, 1);
    assert_non_null(strstr(r.err, "without libusb"));
#endif
}

static void test_cli_usage(void **state)
{
    (void)state;
    SKIP_WITHOUT_CLI();
    cli_run_t r;
    const char *bad[] = {"1209", "usb:0:1", "12345:1", "virtual:", "zz:01", "usb:1"};
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        const char *a[] = {"stream", "teapot", "--device", bad[k], NULL};
        run(&r, a);
        if (r.status != 2)
            fail_msg("--device %s: status %d", bad[k], r.status);
        assert_non_null(strstr(r.err, "bad --device"));
    }
    const char *m[] = {"stream", "teapot", NULL};
    run(&r, m);
    assert_int_equal(r.status, 2);
    assert_non_null(strstr(r.err, "missing --device"));
    const char *c[] = {"stream", "teapot", "-d", "virtual", "--format", "rgb888", "--compress", "rld565", NULL};
    run(&r, c);
    assert_int_equal(r.status, 2);
    const char *f[] = {"stream", "teapot", "-d", "virtual", "--format", "bgr", NULL};
    run(&r, f);
    assert_int_equal(r.status, 2);
    const char *n[] = {"stream", "teapot", "-d", "virtual", "--frames", "0", NULL};
    run(&r, n);
    assert_int_equal(r.status, 1);
    run_ok(&r, (const char *const[]){"stream", "--help", NULL});
    assert_non_null(strstr(r.out, "usb:BUS:ADDR"));
    const char *v[] = {"stream", "teapot", "-d", "virtual:/nonexistent/dir/x.png", "--size", "8x8", NULL};
    run(&r, v);
    assert_int_equal(r.status, 1);
}

static int setup(void **state)
{
    (void)state;
    const char *cli = getenv("PL_CLI");
    if (cli && cli[0]) {
        if (cli[0] == '/')
            snprintf(g_cli, sizeof g_cli, "%s", cli);
        else {
            char cwd[2048];
            assert_non_null(getcwd(cwd, sizeof cwd));
            snprintf(g_cli, sizeof g_cli, "%s/%s", cwd, cli);
        }
    }
    return pl_make_tmpdir("test_stream", g_tmp, sizeof g_tmp);
}

static int teardown(void **state)
{
    (void)state;
    return runcli_rmtree(g_tmp);
}

PL_TEST_MAIN(setup, teardown, test_find_spans, test_rgb565, test_message_bytes, test_crc_zlib, test_rld565_virtual,
             test_device_spec, test_orbit, test_crc_mismatch, test_e2e_rgb888_orbit, test_e2e_rgb565_rld565,
             test_e2e_rgb565_none, test_cli_png_equals_render, test_cli_frames_orbit_rld, test_cli_board_counters,
             test_cli_no_device, test_cli_usage)
