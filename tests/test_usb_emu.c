/* test_usb_emu.c - end to end through real libusb to a display board in
 * another process (docs/firmware-e2e.md):
 *
 *   patchline stream -> libusb -> umockdev preload -> bridge (tests/usb_bridge.c)
 *     -> pipe -> the device: the firmware image in rp2040js (firmware/emu/serve.mjs)
 *                            or tests/plb_linedev (the board core, native)
 *
 * PL_E2E_DEVICE says which: "emu" needs PL_NODE, PL_EMU_SERVE and PL_FW_IMAGE
 * (CONTRACT 1) and skips without them; "linedev" needs PL_LINEDEV.
 *
 * The reference is independent of the device: `patchline render --engine rtl`
 * writes the rtl framebuffer; the test converts it to RGB565 by truncation
 * and crops or centres it on the panel itself (CONTRACT 3, restated here per
 * pixel), and compares with the device's decoded panel bit for bit. The frame
 * CRC the host prints is checked against zlib's crc32 of that RGB565 frame.
 */
#include <signal.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <zlib.h>

#include "pl_test.h"
#include "fileio.h"
#include "image.h"
#include "pl_proto.h"
#include "usb_bridge.h"

#define WATCHDOG_S 300

typedef struct env {
    int skip;                 /* the device is not available here */
    char why[256];
    int emu;                  /* the firmware in rp2040js */
    ub_dev_t dev;
    ub_bridge_t br;
    const char *cli;
    const char *broken;
    const char *reset_host;
    char tmp[256];
    unsigned pw, ph;          /* the panel, from PANEL */
    int have_counters;        /* the device answers GET_COUNTERS */
    int black0;               /* the panel was all black before any frame */
} env_t;

static env_t g;
static char out[65536], err[65536];

#define SKIP_UNLESS_DEVICE()                                                                                          \
    do {                                                                                                               \
        if (g.skip) {                                                                                                  \
            print_message("SKIP: %s\n", g.why);                                                                        \
            skip();                                                                                                    \
        }                                                                                                              \
    } while (0)

/* ------------------------------------------------------------- helpers */

/* Runs the CLI with argv (argv[0] is g.cli), which must exit 0 after writing
 * the w x h PNG png; returns its pixels as RGB888 (malloc'ed) and removes it. */
static uint8_t *cli_png(const char *const *argv, const char *png, int w, int h)
{
    pid_t pid = fork();
    if (pid == 0) {
        execv(g.cli, (char *const *)(uintptr_t)argv);
        _exit(127);
    }
    int st = 0;
    waitpid(pid, &st, 0);
    assert_true(WIFEXITED(st) && WEXITSTATUS(st) == 0);
    int rw = 0, rh = 0;
    void *px = NULL;
    pl_diag_t d = {0};
    assert_int_equal(image_read_png(png, 3, &rw, &rh, &px, &d), 0);
    assert_int_equal(rw, w);
    assert_int_equal(rh, h);
    unlink(png);
    return px;
}

/* The rtl framebuffer of the teapot at w x h, as RGB888 (malloc'ed). */
static uint8_t *rtl_frame(int w, int h)
{
    char size[32], png[300];
    snprintf(size, sizeof size, "%dx%d", w, h);
    snprintf(png, sizeof png, "%s/ref_%dx%d.png", g.tmp, w, h);
    const char *argv[] = {g.cli, "render", "teapot", "--engine", "rtl", "--size", size, "-q", "-o", png, NULL};
    return cli_png(argv, png, w, h);
}

static uint16_t rgb565(const uint8_t *p) { return (uint16_t)((p[0] >> 3) << 11 | (p[1] >> 2) << 5 | (p[2] >> 3)); }

/* CRC-32 of the frame as RGB565 LE on the wire. */
static uint32_t frame_crc565(const uint8_t *rgb, int w, int h)
{
    uLong c = crc32(0L, Z_NULL, 0);
    for (int k = 0; k < w * h; k++) {
        uint16_t v = rgb565(rgb + 3 * k);
        uint8_t b[2] = {(uint8_t)v, (uint8_t)(v >> 8)};
        c = crc32(c, b, 2);
    }
    return (uint32_t)c;
}

/* CONTRACT 3, per panel pixel: the frame column it shows, or -1 (background). */
static int src_of(int p, int frame, int panel)
{
    int f = frame >= panel ? p + (frame - panel) / 2 : p - (panel - frame) / 2;
    return f >= 0 && f < frame ? f : -1;
}

/* The panel as CONTRACT 3 says it shows frame rgb (background black). */
static uint16_t *expected_panel(const uint8_t *rgb, int w, int h)
{
    uint16_t *e = calloc((size_t)g.pw * g.ph, sizeof *e);
    assert_non_null(e);
    for (int y = 0; y < (int)g.ph; y++)
        for (int x = 0; x < (int)g.pw; x++) {
            int fx = src_of(x, w, (int)g.pw), fy = src_of(y, h, (int)g.ph);
            e[(size_t)y * g.pw + x] = fx < 0 || fy < 0 ? 0 : rgb565(rgb + 3 * ((size_t)fy * w + fx));
        }
    return e;
}

/* The device's panel (malloc'ed RGB565), its CRC checked against the file. */
static uint16_t *device_panel(void)
{
    char path[300];
    snprintf(path, sizeof path, "%s/panel.raw", g.tmp);
    unsigned w, h;
    uint32_t crc;
    assert_int_equal(ub_dev_panel(&g.dev, path, &w, &h, &crc), UB_OK);
    assert_int_equal(w, g.pw);
    assert_int_equal(h, g.ph);
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    size_t n = (size_t)w * h;
    uint8_t *raw = malloc(2 * n);
    uint16_t *p = malloc(2 * n);
    assert_true(raw && p);
    assert_int_equal(fread(raw, 1, 2 * n, f), 2 * n);
    assert_int_equal(fgetc(f), EOF);
    fclose(f);
    unlink(path);
    assert_int_equal((uint32_t)crc32(crc32(0L, Z_NULL, 0), raw, (uInt)(2 * n)), crc);
    for (size_t k = 0; k < n; k++)
        p[k] = (uint16_t)(raw[2 * k] | raw[2 * k + 1] << 8);
    free(raw);
    return p;
}

/* Compare; on a difference, say where and how much. */
/* PL_E2E_KEEP_PANELS=DIR keeps each compared panel as DIR/<device>_<panel>_<what>.raw
 * (RGB565 LE; scripts/panel2png.py turns it into a PNG for the docs). */
static void keep_panel(const uint16_t *p, const char *what)
{
    const char *dir = getenv("PL_E2E_KEEP_PANELS");
    if (!dir || !*dir)
        return;
    char path[600];
    snprintf(path, sizeof path, "%s/%s_%ux%u_%s.raw", dir, g.emu ? "rp2040js" : "linedev", g.pw, g.ph, what);
    FILE *f = fopen(path, "wb");
    for (size_t k = 0; f && k < (size_t)g.pw * g.ph; k++) {
        fputc(p[k] & 0xFF, f);
        fputc(p[k] >> 8, f);
    }
    if (f)
        fclose(f);
}

static void assert_panel_equals(const uint16_t *want, const char *what)
{
    uint16_t *got = device_panel();
    keep_panel(got, what);
    size_t n = (size_t)g.pw * g.ph, bad = 0, first = 0;
    for (size_t k = 0; k < n; k++)
        if (got[k] != want[k] && !bad++)
            first = k;
    if (bad)
        print_error("%s: %zu of %zu panel pixels differ; first at (%zu, %zu): 0x%04x, want 0x%04x\n", what, bad, n,
                    first % g.pw, first / g.pw, got[first], want[first]);
    free(got);
    assert_int_equal(bad, 0);
}

/* patchline stream teapot --device usb ARGS... through the bridge. */
static int stream(const char *size, const char *const *extra)
{
    const char *argv[32] = {g.cli, "stream", "teapot", "--device", "usb", "--size", size};
    int n = 7;
    for (int k = 0; extra && extra[k] && n < 30; k++)
        argv[n++] = extra[k];
    argv[n] = NULL;
    int rc = ub_run_preloaded(&g.br, argv, out, sizeof out, err, sizeof err, WATCHDOG_S);
    if (rc)
        print_message("patchline stream --size %s: exit %d\nstdout: %s\nstderr: %s\n", size, rc, out, err);
    return rc;
}

static void get_status(plp_status_t *st)
{
    uint8_t b[PLP_STATUS_BYTES];
    size_t n = 0;
    assert_int_equal(ub_dev_vendor_in(&g.dev, PLP_REQ_GET_STATUS, b, sizeof b, &n), UB_OK);
    assert_int_equal(n, PLP_STATUS_BYTES);
    st->frames_shown = plp_get32(b);
    st->last_crc = plp_get32(b + 4);
    for (int e = 0; e < PLP_E_COUNT; e++)
        st->errors[e] = plp_get32(b + 8 + 4 * e);
    st->last_error = plp_get16(b + 8 + 4 * PLP_E_COUNT);
}

/* The board's GET_COUNTERS reply, field k (plp_counters_t order: 4 u32 LE);
 * 0 when the board does not answer it. */
enum { PL_CNT_BYTES_RECEIVED = 0, PL_CNT_FRAMES_BEGUN = 1, PL_CNT_BUS_RESETS = 2, PL_CNT_USB_ERRORS = 3 };
static uint32_t board_counter(int k)
{
    if (!g.have_counters)
        return 0;
    uint8_t c[PLP_COUNTERS_BYTES];
    size_t n = 0;
    assert_int_equal(ub_dev_vendor_in(&g.dev, PLP_REQ_GET_COUNTERS, c, sizeof c, &n), UB_OK);
    assert_int_equal(n, PLP_COUNTERS_BYTES);
    return plp_get32(c + 4 * k);
}

/* Stream the teapot at w x h with extra options; the panel must equal the
 * reference, and the host's printed CRC and the board's status agree with
 * the reference frame's CRC in its wire format (RGB565, or RGB888 when
 * rgb888: the bytes of the render itself). */
static void stream_and_check(int w, int h, const char *const *extra, int rgb888)
{
    char size[32];
    snprintf(size, sizeof size, "%dx%d", w, h);
    uint8_t *ref = rtl_frame(w, h);
    uint16_t *want = expected_panel(ref, w, h);
    uint32_t crc = rgb888 ? (uint32_t)crc32(crc32(0L, Z_NULL, 0), ref, (uInt)((size_t)w * h * 3))
                          : frame_crc565(ref, w, h);
    uint64_t bytes0 = g.br.bulk_out_bytes;
    /* the board's bytes_received before: PLP_REQ_RESET may or may not clear it */
    uint32_t rx0 = board_counter(PL_CNT_BYTES_RECEIVED);
    assert_int_equal(stream(size, extra), 0);
    uint64_t sent = g.br.bulk_out_bytes - bytes0;
    assert_true(sent > 0);
    char line[64];
    snprintf(line, sizeof line, "board CRC 0x%08x matches", (unsigned)crc);
    if (!strstr(out, line))
        print_error("no '%s' in: %s\n", line, out);
    assert_non_null(strstr(out, line));
    plp_status_t st;
    get_status(&st);
    assert_int_equal(st.last_crc, crc);
    assert_int_equal(st.frames_shown, 1);
    /* the status lines patchline prints from the board */
    assert_non_null(strstr(out, "board: 1 frames shown"));
    if (g.have_counters) {
        const char *p = strstr(out, "board counters: ");
        if (!p)
            print_error("no board counters in: %s\n", out);
        assert_non_null(p);
        unsigned long long rx = strtoull(p + strlen("board counters: "), NULL, 10);
        if (rx != sent && rx != rx0 + sent)
            print_error("the board received %llu bytes; the bridge forwarded %llu (%u before)\n", rx,
                        (unsigned long long)sent, (unsigned)rx0);
        assert_true(rx == sent || rx == rx0 + sent);
    }
    assert_panel_equals(want, size);
    free(want);
    free(ref);
}

/* --------------------------------------------------------------- setup */

static int group_setup(void **state)
{
    (void)state;
    const char *which = getenv("PL_E2E_DEVICE");
    g.cli = getenv("PL_CLI");
    g.broken = getenv("PL_BROKEN_HOST");
    g.reset_host = getenv("PL_RESET_HOST");
    if (!which || !g.cli || !g.broken || !g.reset_host) {
        fprintf(stderr, "test_usb_emu: PL_E2E_DEVICE, PL_CLI, PL_BROKEN_HOST and PL_RESET_HOST must be set\n");
        return -1;
    }
    char *argv[8] = {0};
    if (!strcmp(which, "emu")) {
        const char *node = getenv("PL_NODE"), *serve = getenv("PL_EMU_SERVE"), *img = getenv("PL_FW_IMAGE");
        if (!node || !*node || !serve || !*serve || !img || !*img) {
            g.skip = 1;
            snprintf(g.why, sizeof g.why,
                     "the rp2040js runner is not available (PL_NODE, PL_EMU_SERVE, PL_FW_IMAGE unset: the firmware "
                     "is not built or firmware/emu/node_modules is missing; run scripts/setup.sh)");
            return 0;
        }
        if (access(img, R_OK) || access(serve, R_OK)) { /* set, so it should be there: a failure */
            fprintf(stderr, "test_usb_emu: %s or %s cannot be read (the firmware build did not write it?)\n", img,
                    serve);
            return -1;
        }
        g.emu = 1;
        argv[0] = (char *)(uintptr_t)node;
        argv[1] = (char *)(uintptr_t)serve;
        argv[2] = (char *)"--image";
        argv[3] = (char *)(uintptr_t)img;
    } else if (!strcmp(which, "linedev")) {
        const char *ld = getenv("PL_LINEDEV");
        if (!ld) {
            fprintf(stderr, "test_usb_emu: PL_LINEDEV must be set\n");
            return -1;
        }
        argv[0] = (char *)(uintptr_t)ld;
    } else {
        fprintf(stderr, "test_usb_emu: PL_E2E_DEVICE is emu or linedev, not '%s'\n", which);
        return -1;
    }
    if (pl_make_tmpdir("test_usb_emu", g.tmp, sizeof g.tmp))
        return -1;
    if (ub_dev_spawn(&g.dev, argv)) {
        fprintf(stderr, "test_usb_emu: %s\n", g.dev.msg);
        return -1;
    }
    if (ub_bridge_up(&g.br, &g.dev)) {
        fprintf(stderr, "test_usb_emu: %s\n", g.br.msg);
        return -1;
    }
    /* the panel size, and whether GET_COUNTERS is answered */
    char path[300];
    snprintf(path, sizeof path, "%s/panel0.raw", g.tmp);
    uint32_t crc;
    if (ub_dev_panel(&g.dev, path, &g.pw, &g.ph, &crc) || !g.pw || !g.ph) {
        fprintf(stderr, "test_usb_emu: %s\n", g.dev.msg);
        return -1;
    }
    FILE *f = fopen(path, "rb");
    int ch, nz = 0;
    long nb = 0;
    while (f && (ch = fgetc(f)) != EOF)
        nz |= ch, nb++;
    if (f)
        fclose(f);
    g.black0 = !nz && nb == 2L * g.pw * g.ph;
    unlink(path);
    uint8_t c[PLP_COUNTERS_BYTES];
    size_t n = 0;
    g.have_counters = ub_dev_vendor_in(&g.dev, PLP_REQ_GET_COUNTERS, c, sizeof c, &n) == UB_OK &&
                      n == PLP_COUNTERS_BYTES;
    printf("# device: %s, panel %ux%u, GET_COUNTERS %s\n", g.emu ? "firmware in rp2040js" : "plb_linedev", g.pw,
           g.ph, g.have_counters ? "answered" : "not answered");
    return 0;
}

static int group_teardown(void **state)
{
    (void)state;
    if (g.skip)
        return 0;
    ub_bridge_down(&g.br);
    ub_dev_close(&g.dev);
    rmdir(g.tmp);
    return 0;
}

/* --------------------------------------------------------------- cases */

/* READY's descriptors are what a host needs, and the strings and GET_INFO
 * are served over EP0. */
static void test_enumeration(void **state)
{
    (void)state;
    SKIP_UNLESS_DEVICE();
    const uint8_t *dd = g.dev.dev_desc, *cd = g.dev.cfg_desc;
    assert_int_equal(dd[8] | dd[9] << 8, PLP_DEFAULT_VID);
    assert_int_equal(dd[10] | dd[11] << 8, PLP_DEFAULT_PID);
    assert_int_equal(dd[7], 64); /* EP0 max packet */
    assert_int_equal(dd[17], 1); /* one configuration */
    assert_int_equal(cd[5], 1);  /* bConfigurationValue */
    int vendor_if = 0, out_ep = 0, in_ep = 0;
    for (size_t k = 0; k + 2 <= g.dev.cfg_len && cd[k] >= 2; k += cd[k]) {
        if (cd[k + 1] == 4 && cd[k + 2] == 0)
            vendor_if = cd[k + 5] == 0xFF;
        if (cd[k + 1] == 5 && (cd[k + 3] & 3) == 2 && (cd[k + 4] | cd[k + 5] << 8) == 64) {
            out_ep |= cd[k + 2] == 0x01;
            in_ep |= cd[k + 2] == 0x81;
        }
    }
    assert_true(vendor_if && out_ep && in_ep);
    char s[128];
    assert_int_equal(ub_dev_string(&g.dev, dd[14], s, sizeof s), UB_OK);
    assert_string_equal(s, "patchline");
    assert_int_equal(ub_dev_string(&g.dev, dd[15], s, sizeof s), UB_OK);
    assert_string_equal(s, "patchline display board");
    assert_int_equal(ub_dev_string(&g.dev, dd[16], s, sizeof s), UB_OK);
    if (g.emu)
        assert_string_equal(s, "EMU00000000");
    else
        assert_true(strlen(s) > 0);
    uint8_t info[PLP_INFO_BYTES];
    size_t n = 0;
    assert_int_equal(ub_dev_vendor_in(&g.dev, PLP_REQ_GET_INFO, info, sizeof info, &n), UB_OK);
    assert_int_equal(n, PLP_INFO_BYTES);
    assert_int_equal(plp_get32(info), PLP_INFO_MAGIC);
    assert_int_equal(plp_get16(info + 4), PLP_VERSION);
    assert_int_equal(plp_get16(info + 6), 1024); /* the largest frame taken, CONTRACT 3 */
    assert_int_equal(plp_get16(info + 8), 1024);
    assert_int_equal(info[10] & 3, 3);            /* RGB565 and RGB888 */
    assert_true(info[11] & PLP_FEAT_RLD565);
    /* an unknown vendor request is refused (a stall; rp2040js shows silence) */
    int rc = ub_dev_vendor_in(&g.dev, 0x7F, info, sizeof info, &n);
    assert_true(rc == UB_STALL || rc == UB_TIMEOUT);
}

/* The strings as a user's tool reads them: through libusb, under the
 * preload, as control transfers the bridge forwards. */
static void test_strings_through_libusb(void **state)
{
    (void)state;
    SKIP_UNLESS_DEVICE();
    const char *host = getenv("PL_INFO_HOST");
    assert_non_null(host);
    const char *argv[] = {host, NULL};
    uint64_t ctrl0 = g.br.ctrl_urbs;
    int rc = ub_run_preloaded(&g.br, argv, out, sizeof out, err, sizeof err, WATCHDOG_S);
    if (rc)
        print_error("info host: exit %d: %s\n", rc, err);
    assert_int_equal(rc, 0);
    assert_true(g.br.ctrl_urbs >= ctrl0 + 3); /* they reached the device */
    assert_non_null(strstr(out, "manufacturer=patchline\n"));
    assert_non_null(strstr(out, "product=patchline display board\n"));
    assert_non_null(strstr(out, g.emu ? "serial=EMU00000000\n" : "serial=LINEDEV0001\n"));
}

static void test_black_before_any_frame(void **state)
{
    (void)state;
    SKIP_UNLESS_DEVICE();
    assert_true(g.black0);
}

typedef struct lcd {
    unsigned long long cmds, ramwr_bytes, windows, errors, inits;
} lcd_t;

static void get_lcd(lcd_t *l)
{
    assert_int_equal(ub_dev_request(&g.dev, "LCD"), 0);
    char tail;
    int n = sscanf(g.dev.line, "OK cmds=%llu ramwr_bytes=%llu windows=%llu errors=%llu inits=%llu%c", &l->cmds,
                   &l->ramwr_bytes, &l->windows, &l->errors, &l->inits, &tail);
    if (n != 5)
        print_error("LCD reply: '%s'\n", g.dev.line);
    assert_int_equal(n, 5);
}

/* The teapot on the default panel: 240x240, RGB565. The panel's decoder saw
 * its init sequence, new windows, at least the RAMWR bytes of every pixel
 * the frame covers (the firmware redraws only what changed, docs/firmware.md
 * "Damage-only redraw"; plb_linedev repaints the whole panel), and nothing
 * it would ignore or reject. */
static void test_teapot_panel_size(void **state)
{
    (void)state;
    SKIP_UNLESS_DEVICE();
    lcd_t a, b;
    get_lcd(&a);
    stream_and_check((int)g.pw, (int)g.ph, NULL, 0);
    get_lcd(&b);
    assert_true(b.inits >= 1);
    assert_int_equal(b.errors, 0);
    assert_true(b.windows > a.windows);
    assert_true(b.cmds > a.cmds);
    uint16_t *got = device_panel();
    uint64_t covered = 0;
    for (size_t i = 0; i < (size_t)g.pw * g.ph; i++)
        covered += got[i] != 0; /* the teapot's background is black */
    free(got);
    assert_true(covered > 0);
    assert_true(b.ramwr_bytes - a.ramwr_bytes >= 2ull * covered);
}

/* Frames larger than the panel: the panel shows their centre. */
static void test_larger_frames_cropped(void **state)
{
    (void)state;
    SKIP_UNLESS_DEVICE();
    stream_and_check(320, 240, NULL, 0);
    stream_and_check(401, 301, NULL, 0); /* odd differences: floor */
}

/* A smaller frame is centred on black; RGB888 is truncated to RGB565; RLD565
 * decodes to the same pixels. */
static void test_smaller_frames_centred(void **state)
{
    (void)state;
    SKIP_UNLESS_DEVICE();
    const char *const rgb888[] = {"--format", "rgb888", NULL};
    stream_and_check(160, 120, rgb888, 1);
    const char *const rld[] = {"--compress", "rld565", NULL};
    stream_and_check(201, 151, rld, 0); /* odd differences: floor */
}

/* A malformed stream: the status reports the errors; the next frame is right. */
static void test_malformed_then_good(void **state)
{
    (void)state;
    SKIP_UNLESS_DEVICE();
    const char *argv[] = {g.broken, NULL};
    int rc = ub_run_preloaded(&g.br, argv, out, sizeof out, err, sizeof err, WATCHDOG_S);
    if (rc)
        print_error("broken host: exit %d: %s\n", rc, err);
    assert_int_equal(rc, 0);
    plp_status_t st;
    get_status(&st);
    print_message("# after the broken host: skipped %u, magic %u, span %u, truncated %u, last %u\n",
                  (unsigned)st.errors[0], (unsigned)st.errors[PLP_E_MAGIC], (unsigned)st.errors[PLP_E_SPAN],
                  (unsigned)st.errors[PLP_E_TRUNCATED], (unsigned)st.last_error);
    /* 64 bytes without magic, then a FRAME_BEGIN of 3 bytes: while out of
     * sync the core takes that header for more garbage (plb.c) */
    assert_true(st.errors[PLP_E_MAGIC] > 0);
    assert_true(st.errors[0] >= 64);
    assert_true(st.errors[PLP_E_SPAN] > 0);      /* x 6 + 4 > width 8 */
    assert_true(st.errors[PLP_E_TRUNCATED] > 0); /* a begin inside an open frame */
    assert_int_not_equal(st.last_error, PLP_OK);
    stream_and_check((int)g.pw, (int)g.ph, NULL, 0);
}

/* A bus reset after 20000 bytes of a frame: the host's transfer fails, the
 * panel is left partly drawn; the next stream shows the whole frame. */
static void test_bus_reset_mid_frame(void **state)
{
    (void)state;
    SKIP_UNLESS_DEVICE();
    uint32_t resets0 = board_counter(PL_CNT_BUS_RESETS);
    /* first a different picture on the same (black) background: a board
     * that redraws only what changed would otherwise leave the previous
     * test's teapot, the same frame, in place */
    stream_and_check(160, 120, NULL, 0);
    uint8_t *ref = rtl_frame((int)g.pw, (int)g.ph);
    uint16_t *want = expected_panel(ref, (int)g.pw, (int)g.ph);
    g.br.fault = UB_FAULT_RESET;
    g.br.fault_after = g.br.bulk_out_bytes + 20000;
    g.br.fault_struck = 0;
    uint64_t resets_b = g.br.resets;
    char size[32];
    snprintf(size, sizeof size, "%ux%u", g.pw, g.ph);
    int rc = stream(size, NULL);
    g.br.fault = UB_FAULT_NONE;
    assert_int_equal(g.br.fault_struck, 1);
    assert_int_equal(g.br.resets, resets_b + 1);
    assert_int_equal(rc, 1);
    assert_non_null(strstr(err, "bulk OUT"));
    if (g.have_counters)
        assert_int_equal(board_counter(PL_CNT_BUS_RESETS), resets0 + 1);
    /* partly drawn: not the whole frame */
    uint16_t *got = device_panel();
    assert_memory_not_equal(got, want, (size_t)g.pw * g.ph * 2);
    free(got);
    stream_and_check((int)g.pw, (int)g.ph, NULL, 0);
    free(want);
    free(ref);
}

/* Frame `frames - 1` of an orbit, as the in-process virtual board shows it
 * (RGB888: the rtl framebuffer itself). */
static uint8_t *orbit_frame(int w, int h, int frames, const char *deg)
{
    char size[32], nf[16], dev[320], png[300];
    snprintf(size, sizeof size, "%dx%d", w, h);
    snprintf(nf, sizeof nf, "%d", frames);
    snprintf(png, sizeof png, "%s/orbit_%dx%d.png", g.tmp, w, h);
    snprintf(dev, sizeof dev, "virtual:%s", png);
    const char *argv[] = {g.cli, "stream", "teapot", "--device", dev, "--size", size, "--format", "rgb888",
                          "--frames", nf, "--orbit", deg, "-q", NULL};
    return cli_png(argv, png, w, h);
}

/* An orbiting teapot, 8 frames per stream format, through libusb: patchline
 * checks the board's CRC of every frame (it exits 1 on a difference), the
 * board counts them all shown, and the panel after the last equals that
 * frame's full repaint, bit for bit. The firmware redraws only what changed
 * between frames (docs/firmware.md), so this is its end-to-end check. */
static void test_orbit_sequence(void **state)
{
    (void)state;
    SKIP_UNLESS_DEVICE();
    static const char *const fmts[][3] = {{"--orbit", "15", NULL}, {"--orbit", "-20", NULL}};
    static const char *const rld[] = {"--compress", "rld565"};
    for (int k = 0; k < 2; k++) {
        const char *extra[8] = {"--frames", "8", fmts[k][0], fmts[k][1], NULL};
        if (k == 1)
            extra[4] = rld[0], extra[5] = rld[1], extra[6] = NULL;
        char size[32];
        snprintf(size, sizeof size, "%ux%u", g.pw, g.ph);
        assert_int_equal(stream(size, extra), 0);
        int matches = 0;
        for (const char *p = out; (p = strstr(p, " matches")) != NULL; p++)
            matches++;
        if (matches != 8)
            print_error("%d frames with a matching board CRC, want 8: %s\n", matches, out);
        assert_int_equal(matches, 8);
        plp_status_t st;
        get_status(&st);
        assert_int_equal(st.frames_shown, 8);
        uint8_t *ref = orbit_frame((int)g.pw, (int)g.ph, 8, fmts[k][1]);
        uint16_t *want = expected_panel(ref, (int)g.pw, (int)g.ph);
        assert_int_equal(st.last_crc, frame_crc565(ref, (int)g.pw, (int)g.ph));
        assert_panel_equals(want, k ? "orbit_rld565" : "orbit_rgb565");
        free(want);
        free(ref);
    }
}

/* A host resets the board through libusb_reset_device (USBDEVFS_RESET) in
 * the middle of a frame: the reset reaches the device, the 16 pixels sent
 * before it are on the panel, and the next stream is shown correctly. */
static void test_libusb_reset_device(void **state)
{
    (void)state;
    SKIP_UNLESS_DEVICE();
    uint32_t resets0 = board_counter(PL_CNT_BUS_RESETS);
    uint64_t r0 = g.br.resets;
    const char *argv[] = {g.reset_host, NULL};
    int rc = ub_run_preloaded(&g.br, argv, out, sizeof out, err, sizeof err, WATCHDOG_S);
    if (rc)
        print_error("reset host: exit %d: %s\n", rc, err);
    assert_int_equal(rc, 0);
    assert_int_equal(g.br.resets, r0 + 1);
    if (g.have_counters)
        assert_int_equal(board_counter(PL_CNT_BUS_RESETS), resets0 + 1);
    /* the 240x240 frame's span: white at (50..65, 100), on a black panel,
     * placed per CONTRACT 3 on this panel */
    uint16_t *got = device_panel();
    for (int x = 50; x < 66; x++) {
        int px = x - (240 - (int)g.pw) / 2, py = 100 - (240 - (int)g.ph) / 2;
        if ((int)g.pw > 240)
            px = x + ((int)g.pw - 240) / 2;
        if ((int)g.ph > 240)
            py = 100 + ((int)g.ph - 240) / 2;
        if (px >= 0 && px < (int)g.pw && py >= 0 && py < (int)g.ph)
            assert_int_equal(got[(size_t)py * g.pw + px], 0xFFFF);
    }
    free(got);
    stream_and_check((int)g.pw, (int)g.ph, NULL, 0);
}

/* Other boards, on plb_linedev only (the firmware's panel is fixed when it is
 * built): a 240x135 panel (a 240x240 frame loses 52 rows top and bottom,
 * floor(105 / 2)), and a board without GET_COUNTERS, which `patchline stream`
 * must take without an error and without a counters line. */
static void swap_device(char *const argv[], ub_dev_t *keep)
{
    ub_bridge_down(&g.br);
    *keep = g.dev;
    assert_int_equal(ub_dev_spawn(&g.dev, argv), 0);
    assert_int_equal(ub_bridge_up(&g.br, &g.dev), 0);
}

static void restore_device(ub_dev_t *keep)
{
    ub_bridge_down(&g.br);
    ub_dev_close(&g.dev);
    g.dev = *keep;
    assert_int_equal(ub_bridge_up(&g.br, &g.dev), 0);
}

static void test_other_linedev_boards(void **state)
{
    (void)state;
    SKIP_UNLESS_DEVICE();
    if (g.emu) {
        print_message("SKIP: the firmware's panel and requests are fixed at build time (meson option fw_panel)\n");
        skip();
    }
    ub_dev_t keep;
    const char *ld = getenv("PL_LINEDEV");
    char *small[] = {(char *)(uintptr_t)ld, (char *)"--panel", (char *)"240x135", NULL};
    swap_device(small, &keep);
    unsigned pw = g.pw, ph = g.ph;
    int hc = g.have_counters;
    g.pw = 240;
    g.ph = 135;
    stream_and_check(240, 240, NULL, 0);
    stream_and_check(100, 200, NULL, 0); /* centred across, cropped down */
    restore_device(&keep);
    g.pw = pw;
    g.ph = ph;

    char *old[] = {(char *)(uintptr_t)ld, (char *)"--no-counters", NULL};
    swap_device(old, &keep);
    g.have_counters = 0;
    stream_and_check((int)g.pw, (int)g.ph, NULL, 0);
    assert_null(strstr(out, "board counters"));
    assert_null(strstr(err, "GET_COUNTERS")); /* a stall is no error, and no note */
    assert_int_equal(g.br.stalls, 1);
    restore_device(&keep);
    g.have_counters = hc;
}

/* The device process dies mid-session: the bridge reports it, the URBs fail
 * with an I/O error, and patchline exits 1 at once instead of hanging. */
static void test_device_process_dies(void **state)
{
    (void)state;
    SKIP_UNLESS_DEVICE();
    if (g.emu) {
        print_message("SKIP: shown with plb_linedev (one runner per test process)\n");
        skip();
    }
    ub_dev_t keep;
    char *argv[] = {(char *)(uintptr_t)getenv("PL_LINEDEV"), NULL};
    swap_device(argv, &keep);
    assert_int_equal(kill(g.dev.pid, SIGKILL), 0); /* the process this test started */
    time_t t0 = time(NULL);
    int rc = stream("240x240", NULL);
    assert_int_equal(rc, 1);
    assert_true(time(NULL) - t0 < 60);
    assert_true(g.br.dev_failed);
    assert_non_null(strstr(g.br.msg, "device process"));
    assert_non_null(strstr(err, "input/output error"));
    restore_device(&keep);
}

/* plb_linedev refuses bad arguments and bad request lines with a message and
 * keeps serving; the bridge reports a device that does not start. */
static void test_linedev_bad_input(void **state)
{
    (void)state;
    SKIP_UNLESS_DEVICE();
    if (g.emu) {
        print_message("SKIP: plb_linedev's own input checks\n");
        skip();
    }
    const char *ld = getenv("PL_LINEDEV");
    const char *bad[][3] = {{"--panel", "0x5", NULL}, {"--panel", "2000x10", NULL}, {"--panel", "12x", NULL},
                            {"--bogus", NULL, NULL}};
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        char *argv[4] = {(char *)(uintptr_t)ld, (char *)(uintptr_t)bad[k][0], (char *)(uintptr_t)bad[k][1], NULL};
        ub_dev_t d;
        assert_int_equal(ub_dev_spawn(&d, argv), -1);
        if (!strstr(d.msg, "did not start"))
            print_error("%s\n", d.msg);
        assert_non_null(strstr(d.msg, "did not start: 'FAIL bad arguments'"));
    }
    static char longline[40000];
    memset(longline, 'a', sizeof longline - 1);
    const char *lines[] = {"BULKOUT 1 zz", "BULKOUT 1 abc", "NOPE", "CTRL 0011 -", "CTRL", "", longline,
                           "PANEL /nonexistent/dir/p.raw"};
    for (size_t k = 0; k < sizeof lines / sizeof lines[0]; k++) {
        assert_int_equal(ub_dev_request(&g.dev, lines[k]), 0);
        if (strncmp(g.dev.line, "ERR ", 4))
            print_error("request %zu: reply '%s'\n", k, g.dev.line);
        assert_memory_equal(g.dev.line, "ERR ", 4);
    }
    uint64_t cyc = 1;
    assert_int_equal(ub_dev_cycles(&g.dev, &cyc), UB_OK); /* still serving */
    assert_int_equal(cyc, 0);
}

int main(void)
{
    int failed = PL_TEST_RUN(group_setup, group_teardown, test_black_before_any_frame, test_enumeration,
                             test_strings_through_libusb, test_teapot_panel_size, test_larger_frames_cropped,
                             test_smaller_frames_centred, test_malformed_then_good, test_orbit_sequence,
                             test_bus_reset_mid_frame, test_libusb_reset_device, test_other_linedev_boards,
                             test_linedev_bad_input, test_device_process_dies);
    if (!failed && g.skip) {
        fprintf(stderr, "test_usb_emu: SKIP: %s\n", g.why);
        return 77;
    }
    return failed;
}
