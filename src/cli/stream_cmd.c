/* stream_cmd.c - `patchline stream` and the streaming driver behind it
 * (pls_stream_frame, contract in stream.h): engine rtl renders the frame, an
 * observer of its pipeline encodes each line the moment LO has written it to
 * the framebuffer and hands the bytes to the transport, so the board draws
 * while the model still renders. */
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "camera.h"
#include "cli.h"
#include "cli_common.h"
#include "engine.h"
#include "engine_rtl.h"
#include "hwcfg.h"
#include "parse_opt.h"
#include "scene.h"
#include "stream.h"
#include "transport.h"

#define PLS_FLUSH_TIMEOUT_MS 5000

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

view_t pls_orbit_view(const view_t *v, double deg)
{
    view_t o = *v;
    double ul = v3_len(v->up);
    if (deg == 0.0 || !(ul > 0.0))
        return o;
    /* Rodrigues: r' = r cos t + (k x r) sin t + k (k . r)(1 - cos t). */
    vec3 k = v3_scale(v->up, 1.0 / ul), r = v3_sub(v->eye, v->look_at);
    double t = deg * PL_PI / 180.0, c = cos(t), s = sin(t);
    vec3 rr = v3_add(v3_add(v3_scale(r, c), v3_scale(v3_cross(k, r), s)), v3_scale(k, v3_dot(k, r) * (1.0 - c)));
    o.eye = v3_add(v->look_at, rr);
    return o;
}

/* ------------------------------------------------------- the line observer */

typedef struct sobs {
    plt_t *t;
    pls_enc_t enc;
    pls_buf_t buf;
    int width, height;
    uint64_t lines_seen;  /* lo.st.lines at the last look */
    int32_t prev_line;    /* lo.line and lo.active after the previous step */
    int prev_active;
    uint64_t bytes;       /* sent this frame */
    int rc;               /* the first failure; then the observer only watches */
    pl_diag_t *d;
} sobs_t;

/* Sends what is in the buffer. */
static int sobs_send(sobs_t *o)
{
    if (!o->buf.len)
        return PL_OK;
    int rc = o->t->be->bulk_write(o->t, o->buf.data, o->buf.len);
    o->bytes += o->buf.len;
    pls_buf_clear(&o->buf);
    if (rc)
        return pl_diag_set(o->d, rc, NULL, 0, "%s", o->t->msg);
    return PL_OK;
}

/* Encodes rows enc.next_y .. last of the framebuffer. */
static int sobs_rows(sobs_t *o, const uint8_t *rgb, const uint8_t *cov, int32_t last)
{
    size_t w = (size_t)o->width;
    for (int32_t y = o->enc.next_y; y <= last; y++) {
        int rc = pls_enc_line(&o->enc, y, rgb + (size_t)y * w * 3, cov + (size_t)y * w, &o->buf);
        if (rc)
            return pl_diag_set(o->d, rc, NULL, 0, "stream: cannot encode line %d (%s)", (int)y, pl_strerror(rc));
    }
    return PL_OK;
}

static void sobs_begin(void *ctx, const rtl_pipe_t *p)
{
    sobs_t *o = ctx;
    o->prev_line = p->lo.line;
    o->prev_active = p->lo.active;
}

/* LO finishes a line in the cycle lo.st.lines grows; in the same cycle ZB may
 * hand it the next line, which replaces lo.line. A step holds at most one
 * finish (a quiet stretch changes no count) and a line cannot be accepted and
 * finished in one cycle, so the line finished is the one LO held at the end
 * of the previous step. */
static void sobs_step(void *ctx, const rtl_pipe_t *p, uint64_t cycles)
{
    (void)cycles;
    sobs_t *o = ctx;
    int32_t held = o->prev_line;
    int was_active = o->prev_active;
    o->prev_line = p->lo.line;
    o->prev_active = p->lo.active;
    if (o->rc || p->lo.st.lines == o->lines_seen)
        return;
    if (p->lo.st.lines != o->lines_seen + 1 || !was_active) {
        o->rc = pl_diag_set(o->d, PL_ERR_RANGE, NULL, 0,
                            "stream: internal error: LO finished %llu lines in one step, or one it did not hold",
                            (unsigned long long)(p->lo.st.lines - o->lines_seen));
        return;
    }
    o->lines_seen = p->lo.st.lines;
    int32_t y = held;
    if (y < 0 || y >= o->height)
        return; /* not stored: nothing to show */
    if (!p->lo.tap_cov) {
        o->rc = pl_diag_set(o->d, PL_ERR_RANGE, NULL, 0, "stream: engine rtl gives no coverage tap");
        return;
    }
    if (y < o->enc.next_y) {
        o->rc = pl_diag_set(o->d, PL_ERR_RANGE, NULL, 0, "stream: LO wrote line %d after line %d", (int)y,
                            (int)o->enc.next_y - 1);
        return;
    }
    if (!(o->rc = sobs_rows(o, p->lo.fb_rgb, p->lo.tap_cov, y)))
        o->rc = sobs_send(o);
}

int pls_stream_frame(plt_t *t, const pls_frame_t *f, const screen_scene_t *ss, const camera_t *cam,
                     const render_opts_t *ro, framebuffer_t *fb, uint32_t frames_before, pls_result_t *res,
                     pl_diag_t *d)
{
    memset(res, 0, sizeof *res);
    if (fb->width != f->width || fb->height != f->height)
        return pl_diag_set(d, PL_ERR_RANGE, NULL, 0, "stream: frame %ux%u but framebuffer %dx%d", f->width,
                           f->height, fb->width, fb->height);
    double t0 = now_s();
    sobs_t o;
    memset(&o, 0, sizeof o);
    o.t = t;
    o.width = f->width;
    o.height = f->height;
    o.d = d;
    rtl_observer_t obs = {sobs_begin, sobs_step, NULL, &o};
    render_opts_t r = *ro;
    rtl_opts_t x;
    if (rtl_opts_of(ro))
        x = *rtl_opts_of(ro);
    else
        rtl_opts_init(&x, NULL);
    r.ext = &x.ext;
    int slot = 0;
    while (slot < RENDER_MAX_OBSERVERS && x.observers[slot])
        slot++;
    if (slot == RENDER_MAX_OBSERVERS)
        return pl_diag_set(d, PL_ERR_RANGE, NULL, 0, "stream: no free observer slot");
    x.observers[slot] = &obs;

    int rc = pls_enc_begin(&o.enc, f, &o.buf);
    if (rc) {
        pl_diag_set(d, rc, NULL, 0, "stream: bad frame settings (%s)", pl_strerror(rc));
        goto done;
    }
    if ((rc = sobs_send(&o)))
        goto done;
    engine_stats_t st;
    memset(&st, 0, sizeof st);
    rc = engine_rtl.render(ss, cam, &r, fb, &st, d);
    res->render_s = now_s() - t0;
    if (o.rc) { /* the stream failed: that is the error to report */
        rc = o.rc;
        goto done;
    }
    if (rc)
        goto done;
    /* Rows LO never wrote (none, for a complete frame) and FRAME_END. */
    uint32_t crc;
    if ((rc = sobs_rows(&o, fb->rgb, fb->mask, f->height - 1)))
        goto done;
    if ((rc = pls_enc_end(&o.enc, &o.buf, &crc)))
        goto done;
    /* The lines were encoded as LO released them; the finished frame must
     * give the same CRC, or a line was sent before it was final. */
    uint32_t whole = pls_frame_crc(f, fb->rgb, fb->mask);
    if (whole != crc) {
        rc = pl_diag_set(d, PL_ERR_RANGE, NULL, 0,
                         "stream: internal error: the streamed lines' CRC 0x%08x differs from the frame's 0x%08x",
                         (unsigned)crc, (unsigned)whole);
        goto done;
    }
    if ((rc = sobs_send(&o)))
        goto done;
    if ((rc = t->be->flush(t, PLS_FLUSH_TIMEOUT_MS))) {
        pl_diag_set(d, rc, NULL, 0, "%s", t->msg);
        goto done;
    }
    if ((rc = plt_get_status(t, &res->status))) {
        pl_diag_set(d, rc, NULL, 0, "%s", t->msg);
        goto done;
    }
    res->crc = crc;
    res->bytes = o.bytes;
    res->raw_bytes = (uint64_t)f->width * f->height * (uint64_t)pls_bpp(f->format);
    res->total_s = now_s() - t0;
    const plp_status_t *s = &res->status;
    if (s->last_crc != crc)
        rc = pl_diag_set(d, PL_ERR_RANGE, NULL, 0, "frame %u: the board's CRC 0x%08x differs from the host's 0x%08x",
                         (unsigned)f->frame, (unsigned)s->last_crc, (unsigned)crc);
    else if (s->frames_shown != frames_before + 1)
        rc = pl_diag_set(d, PL_ERR_RANGE, NULL, 0,
                         "frame %u: the board has shown %u frames, expected %u (last error: %s)", (unsigned)f->frame,
                         (unsigned)s->frames_shown, (unsigned)(frames_before + 1),
                         pls_board_error_name(s->last_error));
done:
    res->bytes = o.bytes;
    pls_buf_free(&o.buf);
    pls_enc_free(&o.enc);
    return rc;
}

/* ------------------------------------------------------------------ CLI */

static void stream_help(FILE *f)
{
    fputs("Usage: patchline stream SCENE --device DEVICE [options]\n"
          "Render SCENE with engine rtl and stream each scan line, as the model's line-out\n"
          "unit writes it, to a display board (docs/stream.md).\n"
          "\n"
          "Devices:\n"
          "  VID:PID                 a USB board by vendor:product, hexadecimal (1209:0001)\n"
          "  usb                     the default board, 1209:0001\n"
          "  usb:BUS:ADDR            the USB device at bus BUS, address ADDR (decimal, as lsusb)\n"
          "  virtual[:OUT.png]       the board's core run in this process; OUT.png: the last frame\n"
          "\n"
          "Options:\n"
          "  -d, --device DEVICE     where to stream (required)\n"
          "      --frames N          frames to stream, 1..1000000 (default 1)\n"
          "      --orbit DEG         turn the eye DEG degrees per frame about the look-at point,\n"
          "                          around the up axis (default 0)\n"
          "      --format F          rgb565 (default) or rgb888\n"
          "      --compress C        none (default) or rld565 (needs rgb565)\n",
          f);
    cli_groups_help(f, CLI_G_VIEW | CLI_G_HW | CLI_G_QUIET | CLI_G_HELP);
    fputs("\n"
          "--size is the frame size here (default 320x240); it must fit the board's display.\n"
          "\n"
          "Prints a line per frame (bytes sent, the board's CRC) and a summary: frames per\n"
          "second, bytes per frame against the raw frame (W*H*bytes per pixel) and the\n"
          "share of the link's bulk capacity used; then the board's status (frames shown,\n"
          "errors by kind) and, if the board answers GET_COUNTERS, its counters (bytes\n"
          "received, frames begun, bus resets, USB errors).\n"
          "\n"
          "Exit status: 0 success, 2 usage error, 1 any other failure (no device, a\n"
          "transfer error or timeout, the board's CRC differing from the host's).\n",
          f);
}

static int usage_error(const char *what, const char *arg) { return cli_usage_error("stream", what, arg); }

enum { OPT_FRAMES = CLI_OPT_OWN, OPT_ORBIT, OPT_FORMAT, OPT_COMPRESS };

/* Frame i's camera: frame 0's view orbited; without --light the light
 * follows the viewer, from over the left shoulder as in render. */
static int orbit_camera(const camera_t *cam0, const cli_view_opts_t *vo, double deg, camera_t *cam, pl_diag_t *d)
{
    if (deg == 0.0) {
        *cam = *cam0;
        return PL_OK;
    }
    view_t v = pls_orbit_view(&cam0->v, deg);
    if (vo->have_light)
        return camera_init(cam, &v, d);
    v.light = v3(0, 0, 1);
    int rc = camera_init(cam, &v, d);
    if (rc == PL_OK) {
        v.light = v3_add(v3_add(v3_scale(cam->fwd, -1.0), v3_scale(cam->upv, 0.6)), v3_scale(cam->right, -0.5));
        rc = camera_init(cam, &v, d);
    }
    return rc;
}

/* The board's own counts after streaming: GET_STATUS's frames and errors by
 * kind, and GET_COUNTERS when the board knows it (a stall: an older board,
 * nothing printed). Never fails the command. */
static void print_board_counters(plt_t *t, const plp_status_t *s)
{
    printf("  board: %u frames shown, last CRC 0x%08x, errors:", (unsigned)s->frames_shown, (unsigned)s->last_crc);
    int any = 0;
    for (unsigned e = 0; e < PLP_E_COUNT; e++) {
        if (!s->errors[e])
            continue;
        printf("%s %s %u", any ? "," : "", e ? pls_board_error_name(e) : "malformed bytes skipped",
               (unsigned)s->errors[e]);
        any = 1;
    }
    if (any)
        printf(" (last: %s)\n", pls_board_error_name(s->last_error));
    else
        printf(" none\n");
    plt_counters_t c;
    int rc = plt_get_counters(t, &c);
    if (rc == PLT_OK)
        printf("  board counters: %u bytes received, %u frames begun, %u bus resets, %u USB errors\n",
               (unsigned)c.bytes_received, (unsigned)c.frames_begun, (unsigned)c.bus_resets, (unsigned)c.usb_errors);
    else if (rc != PLT_E_STALL)
        fprintf(stderr, "patchline: note: the board's GET_COUNTERS failed: %s\n", t->msg);
}

static const char *fmt_name(uint8_t f) { return f == PLP_FMT_RGB565 ? "RGB565" : "RGB888"; }

int cmd_stream(int argc, char **argv)
{
    static const struct option own[] = {
        {"device", required_argument, NULL, 'd'},      {"frames", required_argument, NULL, OPT_FRAMES},
        {"orbit", required_argument, NULL, OPT_ORBIT}, {"format", required_argument, NULL, OPT_FORMAT},
        {"compress", required_argument, NULL, OPT_COMPRESS}, {NULL, 0, NULL, 0},
    };
    struct option longopts[CLI_MAX_LONGOPTS];
    cli_longopts(CLI_G_VIEW | CLI_G_HW | CLI_G_QUIET | CLI_G_HELP, own, longopts, CLI_MAX_LONGOPTS);
    const char *device = NULL;
    cli_view_opts_t vo;
    cli_hw_opts_t ho;
    cli_opts_init(&vo, &ho);
    vo.w = 320; /* the ST7789 board's panel */
    vo.h = 240;
    int quiet = 0;
    double orbit = 0.0;
    long frames = 1;
    uint8_t format = PLP_FMT_RGB565, comp = PLP_COMP_NONE;
    static const char *const format_names[] = {"rgb565", "rgb888", NULL}, *const comp_names[] = {"none", "rld565", NULL};
    static const uint8_t format_ids[] = {PLP_FMT_RGB565, PLP_FMT_RGB888}, comp_ids[] = {PLP_COMP_NONE, PLP_COMP_RLD565};
    int c, k, rc;
    optind = 1;
    opterr = 0;
    while ((c = getopt_long(argc, argv, ":d:qh", longopts, NULL)) != -1) {
        switch (c) {
        case 'd': device = optarg; break;
        case 'q': quiet = 1; break;
        case 'h': stream_help(stdout); return 0;
        case OPT_FRAMES:
            if ((rc = parse_long(optarg, 1, 1000000, &frames)))
                return cli_value_error("stream", rc, "--frames", optarg, "1..1000000");
            break;
        case OPT_ORBIT:
            if ((rc = parse_double(optarg, &orbit)) || fabs(orbit) > 360.0)
                return cli_value_error("stream", rc ? rc : PL_ERR_RANGE, "--orbit", optarg, "degrees in [-360, 360]");
            break;
        case OPT_FORMAT:
            if ((k = parse_choice(optarg, format_names)) < 0)
                return usage_error("--format takes rgb565 or rgb888, not", optarg);
            format = format_ids[k];
            break;
        case OPT_COMPRESS:
            if ((k = parse_choice(optarg, comp_names)) < 0)
                return usage_error("--compress takes none or rld565, not", optarg);
            comp = comp_ids[k];
            break;
        default:
            if ((rc = cli_group_option("stream", c, argv, &vo, &ho, NULL)))
                return rc;
        }
    }
    if (optind >= argc)
        return usage_error("missing SCENE", "");
    if (optind + 1 < argc)
        return usage_error("unexpected argument", argv[optind + 1]);
    if (!device)
        return usage_error("missing --device (VID:PID, usb, usb:BUS:ADDR or virtual[:OUT.png])", "");
    plt_spec_t spec;
    if (plt_parse_spec(device, &spec))
        return usage_error("bad --device; use VID:PID (hex, e.g. 1209:0001), usb, usb:BUS:ADDR or virtual[:OUT.png]:",
                           device);
    if (comp == PLP_COMP_RLD565 && format != PLP_FMT_RGB565)
        return usage_error("--compress rld565 needs --format rgb565", "");
    rtl_config_t hw;
    if ((rc = cli_hw_build(&ho, NULL, &hw)))
        return rc;
    int w = vo.w, h = vo.h;
    const char *scene_arg = argv[optind];
    pl_diag_t d = {0};

    /* The device first: a missing board fails before any rendering. */
    char msg[PLT_MSG_MAX];
    plt_t *t = NULL;
    if ((rc = plt_open(device, &t, msg))) {
        fprintf(stderr, "patchline: %s\n", msg);
        return 1;
    }
    plp_info_t info;
    t->be->get_info(t, &info);
    int status = 1;
    scene_t scene = {0};
    screen_scene_t ss = {0};
    framebuffer_t fb = {0};
    int have_fb = 0;
    if ((unsigned)w > info.width || (unsigned)h > info.height) {
        fprintf(stderr, "patchline: %s: its display is %ux%u; a %dx%d frame does not fit (--size)\n", t->desc,
                info.width, info.height, w, h);
        goto done;
    }
    if (!(info.formats >> format & 1u)) {
        fprintf(stderr, "patchline: %s does not take %s (--format)\n", t->desc, fmt_name(format));
        goto done;
    }
    if (comp == PLP_COMP_RLD565 && !(info.features & PLP_FEAT_RLD565)) {
        fprintf(stderr, "patchline: %s does not take RLD565 compression (--compress)\n", t->desc);
        goto done;
    }
    /* A fresh start: drop any frame a previous run left half-sent. */
    plp_status_t st0;
    if ((rc = t->be->control_out(t, PLP_REQ_RESET, NULL, 0)) || (rc = plt_get_status(t, &st0))) {
        fprintf(stderr, "patchline: %s\n", t->msg);
        goto done;
    }

    camera_t cam0;
    if (cli_load_scene_camera(scene_arg, &vo, &scene, &cam0)) {
        t->be->close(t, NULL);
        return 1;
    }
    if (cli_frame_check(w, h, hw.zb_aa_samples, hw.su_flatness_px))
        goto done;
    if (fb_alloc(&fb, w, h)) {
        fprintf(stderr, "patchline: cannot allocate a %dx%d framebuffer\n", w, h);
        goto done;
    }
    have_fb = 1;
    render_opts_t ro;
    render_opts_default(&ro);
    ro.flat_tol = hw.su_flatness_px;
    rtl_opts_t rx;
    rtl_opts_init(&rx, &hw);
    ro.ext = &rx.ext;
    ro.projection = (render_proj_t)hw.su_projection; /* --projection sets both engines, as --tolerance does */

    pls_frame_t f = {0, (uint16_t)w, (uint16_t)h, format, comp, 0};
    uint64_t bytes_sum = 0;
    double t_start = now_s(), render_sum = 0.0;
    uint32_t shown = st0.frames_shown;
    plp_status_t last_st = st0;
    for (long i = 0; i < frames; i++) {
        camera_t cam;
        rc = orbit_camera(&cam0, &vo, orbit * (double)i, &cam, &d);
        if (rc || (rc = camera_project_scene(&cam, &scene, &ss, &d))) {
            cli_report(&d);
            goto done;
        }
        f.frame = (uint32_t)i;
        pls_result_t res;
        rc = pls_stream_frame(t, &f, &ss, &cam, &ro, &fb, shown, &res, &d);
        screen_scene_free(&ss);
        memset(&ss, 0, sizeof ss);
        if (rc) {
            cli_report(&d);
            goto done;
        }
        shown = res.status.frames_shown;
        last_st = res.status;
        bytes_sum += res.bytes;
        render_sum += res.render_s;
        if (!quiet)
            printf("frame %ld/%ld: %llu bytes (raw %llu, %.1f%%), %.3f s, board CRC 0x%08x matches\n", i + 1, frames,
                   (unsigned long long)res.bytes, (unsigned long long)res.raw_bytes,
                   100.0 * (double)res.bytes / (double)res.raw_bytes, res.total_s, (unsigned)res.crc);
    }
    double el = now_s() - t_start;
    if (!quiet) {
        double raw = (double)w * h * pls_bpp(format), per = (double)bytes_sum / (double)frames;
        double bps = el > 0.0 ? (double)bytes_sum / el : 0.0;
        printf("streamed %ld frame%s %dx%d %s%s to %s in %.3f s: %.2f frames/s (rendering %.0f%% of the time)\n",
               frames, frames == 1 ? "" : "s", w, h, fmt_name(format), comp ? " RLD565" : "", t->desc, el,
               el > 0.0 ? (double)frames / el : 0.0, el > 0.0 ? 100.0 * render_sum / el : 0.0);
        printf("  bytes per frame: %.0f (raw frame %.0f: %.1f%%, %.2fx smaller)\n", per, raw, 100.0 * per / raw,
               raw / per);
        double cap = t->link_bytes_per_s;
        if (cap > 0.0)
            printf("  link: %.1f kB/s, %.1f%% of its %.0f kB/s bulk capacity; it carries at most %.1f frames/s "
                   "of this\n",
                   bps / 1000.0, 100.0 * bps / cap, cap / 1000.0, cap / per);
        else
            printf("  link: %.1f kB/s (virtual board: no link; USB full speed carries at most 1216 kB/s of bulk "
                   "data: %.1f%% of that, at most %.1f frames/s of this size)\n",
                   bps / 1000.0, 100.0 * bps / 1216000.0, 1216000.0 / per);
        print_board_counters(t, &last_st);
    }
    status = 0;
done:
    if (have_fb)
        fb_free(&fb);
    screen_scene_free(&ss);
    scene_free(&scene);
    if ((rc = t->be->close(t, msg))) {
        fprintf(stderr, "patchline: %s\n", msg);
        status = 1;
    }
    return status;
}
