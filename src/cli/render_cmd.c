/* render_cmd.c - `patchline render`. */
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "cli_common.h"
#include "cli_vis.h"
#include "engine.h"
#include "engine_rtl.h"
#include "image.h"
#include "parse_opt.h"
#include "perline.h"
#include "scene.h"
#include "sstream.h"
#include "stats.h"
#include "trace.h"
#include "vcd.h"

static void render_help(FILE *f)
{
    fputs("Usage: patchline render SCENE [options]\n"
          "Render SCENE (a built-in name or a .bpt / .obj file) to a PNG.\n"
          "\n"
          "Built-in scenes: teapot (32 patches), teapot28 (no bottom), teacup, teaspoon;\n"
          "also sphere (8 patches, closed) and random:N[:SEED].\n"
          "\n"
          "Options:\n"
          "  -o, --output FILE.png   colour image (default: SCENE-NAME.png; - for standard output,\n"
          "                          the summary then going to stderr)\n"
          "      --engine NAME       renderer (default " ENGINE_DEFAULT "; see below)\n"
          "      --print-hw          print the effective hardware description as INI and exit\n",
          f);
    cli_groups_help(f, CLI_G_VIEW | CLI_G_HW | CLI_G_SHADE | CLI_G_FRAME);
    fputs("      --vcd FILE.vcd      engine rtl: Value Change Dump of the pipeline (GTKWave)\n"
          "      --vcd-lines Y0:Y1   record only while SU works on scan lines Y0..Y1\n"
          "      --vcd-cycles C0:C1  record only cycles C0..C1 (Y1 or C1 may be empty: to the end)\n"
          "      --trace FILE.json   engine rtl: Chrome trace-event JSON (Perfetto, chrome://tracing)\n"
          "      --per-line FILE.csv engine rtl: per-scan-line cost profile (see patchline plot)\n"
          "      --depth-out FILE    16-bit grey depth PNG: 0 = empty, nearer is brighter\n"
          "      --stats FILE.json   write the engine statistics as JSON\n",
          f);
    cli_groups_help(f, CLI_G_QUIET | CLI_G_HELP);
    fputs("\n"
          "Without camera options each built-in scene has a default view (the teapot from\n"
          "the front and a little above, spout to the right). Options given replace the\n"
          "matching parts of that view.\n"
          "\n"
          "Engines:\n",
          f);
    for (int k = 0; engine_list[k]; k++)
        fprintf(f, "  %-10s %s\n", engine_list[k]->name, engine_list[k]->summary);
    fputs("\nExit status: 0 success, 2 usage error, 1 any other failure.\n", f);
}

static int usage_error(const char *what, const char *arg) { return cli_usage_error("render", what, arg); }

typedef struct {
    int tty;
    int last;
} progress_state;

static void on_progress(void *ctx, int done, int total)
{
    progress_state *p = ctx;
    int pct = (int)(100LL * done / total);
    if (pct == p->last)
        return;
    p->last = pct;
    fprintf(stderr, "\rrendering: line %d/%d (%d%%)", done, total, pct);
    if (done == total)
        fputs("\r\033[K", stderr);
    fflush(stderr);
}

enum { OPT_ENGINE = CLI_OPT_OWN, OPT_DEPTH, OPT_STATS, OPT_PRINT_HW, OPT_VCD, OPT_VCD_LINES, OPT_VCD_CYCLES,
       OPT_TRACE, OPT_PER_LINE };

int cmd_render(int argc, char **argv)
{
    static const struct option own[] = {
        {"output", required_argument, NULL, 'o'},     {"engine", required_argument, NULL, OPT_ENGINE},
        {"depth-out", required_argument, NULL, OPT_DEPTH}, {"stats", required_argument, NULL, OPT_STATS},
        {"print-hw", no_argument, NULL, OPT_PRINT_HW},
        {"vcd", required_argument, NULL, OPT_VCD},    {"vcd-lines", required_argument, NULL, OPT_VCD_LINES},
        {"vcd-cycles", required_argument, NULL, OPT_VCD_CYCLES}, {"trace", required_argument, NULL, OPT_TRACE},
        {"per-line", required_argument, NULL, OPT_PER_LINE}, {NULL, 0, NULL, 0},
    };
    struct option longopts[CLI_MAX_LONGOPTS];
    cli_longopts(CLI_G_VIEW | CLI_G_HW | CLI_G_SHADE | CLI_G_FRAME | CLI_G_QUIET | CLI_G_HELP, own, longopts,
                 CLI_MAX_LONGOPTS);
    const char *out = NULL, *depth_out = NULL, *stats_out = NULL, *engine_name = ENGINE_DEFAULT;
    cli_view_opts_t vo;
    cli_hw_opts_t ho;
    cli_frame_opts_t fo;
    cli_opts_init(&vo, &ho);
    cli_frame_init(&fo);
    int quiet = 0, print_hw = 0;
    render_opts_t ro;
    render_opts_default(&ro);
    const char *vcd_path = NULL, *trace_path = NULL, *perline_path = NULL;
    vcd_window_t vwin = {0, 0, -1};
    int have_vwin = 0;
    int c, rc;
    optind = 1;
    opterr = 0;
    while ((c = getopt_long(argc, argv, ":o:qh", longopts, NULL)) != -1) {
        switch (c) {
        case 'o': out = optarg; break;
        case 'q': quiet = 1; break;
        case 'h': render_help(stdout); return 0;
        case OPT_PRINT_HW: print_hw = 1; break;
        case OPT_VCD: vcd_path = optarg; break;
        case OPT_VCD_LINES:
        case OPT_VCD_CYCLES:
            if (have_vwin)
                return usage_error("give at most one of --vcd-lines and --vcd-cycles:", optarg);
            if ((rc = vcd_parse_window(optarg, c == OPT_VCD_LINES, &vwin)))
                return cli_value_error("render", rc, c == OPT_VCD_LINES ? "--vcd-lines" : "--vcd-cycles", optarg,
                                       "A:B with 0 <= A <= B, or A:");
            have_vwin = 1;
            break;
        case OPT_TRACE: trace_path = optarg; break;
        case OPT_PER_LINE: perline_path = optarg; break;
        case OPT_ENGINE: engine_name = optarg; break;
        case OPT_DEPTH: depth_out = optarg; break;
        case OPT_STATS: stats_out = optarg; break;
        default:
            if ((rc = cli_group_option("render", c, argv, &vo, &ho, &fo)))
                return rc;
            break;
        }
    }
    rtl_config_t hw;
    if ((rc = cli_hw_build(&ho, &fo, &hw)))
        return rc;
    if (print_hw) {
        hwcfg_print(stdout, &hw);
        return 0;
    }
    const engine_t *eng;
    if ((rc = cli_scene_and_engine("render", argc, argv, engine_name, &eng)))
        return rc;
    const char *scene_arg = argv[optind];
    if (have_vwin && !vcd_path)
        return usage_error("--vcd-lines and --vcd-cycles need --vcd", "");
    /* The options as the engine reads them: --cull-backfaces and --aa are
     * su.cull_backfaces and zb.aa_samples, --projection su.projection. */
    cli_frame_apply(&fo, &ro);
    rtl_opts_t rx;
    rtl_opts_apply(&ro, &rx, &hw);
    ro.flat_tol = ho.tol;
    if ((rc = cli_vis_check("render", &ro)) ||
        (rc = cli_check_caps("render", eng,
                             render_opts_needs(&ro) | (vcd_path || trace_path || perline_path ? ENGINE_CAP_OBSERVE : 0))))
        return rc;
    const int eng_hw = (eng->caps & ENGINE_CAP_HW) != 0; /* reads su.flatness_px and su.max_depth */

    {
        const char *opt[] = {"-o", "--depth-out", "--stats", "--vcd", "--trace", "--per-line"};
        const char *path[] = {out, depth_out, stats_out, vcd_path, trace_path, perline_path};
        if ((rc = cli_check_outputs("render", scene_arg, 6, opt, path)) ||
            (ho.file && (rc = cli_check_outputs("render", ho.file, 6, opt, path))))
            return rc;
    }
    /* The frame's limits before the scene is read or anything allocated. */
    if (cli_frame_check(vo.w, vo.h, hw.zb_aa_samples, eng_hw ? hw.su_flatness_px : ho.tol))
        return 1;

    scene_t scene = {0};
    camera_t cam;
    if (cli_load_scene_camera(scene_arg, &vo, &scene, &cam))
        return 1;
    char defname[96];
    if (!out) {
        /* SCENE-NAME.png in the current directory, without the file's extension. */
        const char *nm = scene.name[0] ? scene.name : "out";
        const char *dot = strrchr(nm, '.');
        int len = dot && dot != nm ? (int)(dot - nm) : (int)strlen(nm);
        snprintf(defname, sizeof defname, "%.*s.png", len, nm);
        out = defname;
        const char *opt[] = {"-o (default)", "--depth-out", "--stats", "--vcd", "--trace", "--per-line"};
        const char *path[] = {out, depth_out, stats_out, vcd_path, trace_path, perline_path};
        if ((rc = cli_check_outputs("render", scene_arg, 6, opt, path))) {
            scene_free(&scene);
            return rc;
        }
    }
    pl_diag_t d = {0};
    screen_scene_t ss;
    framebuffer_t fb;
    /* An engine that reads each piece once (engine rtl) projects the scene itself,
     * a chunk at a time (src/scene/sstream.h); the others get it projected whole. */
    if (eng->caps & ENGINE_CAP_STREAM)
        sstream_lazy(&ss, &scene);
    else if ((rc = camera_project_scene(&cam, &scene, &ss, &d))) {
        cli_report(&d);
        scene_free(&scene);
        return 1;
    }
    if ((rc = fb_alloc_uninit(&fb, vo.w, vo.h))) { /* the engine sets every pixel */
        fprintf(stderr, "patchline: cannot allocate a %dx%d framebuffer\n", vo.w, vo.h);
        screen_scene_free(&ss);
        scene_free(&scene);
        return 1;
    }
    progress_state ps = {isatty(2), -1};
    if (!quiet && ps.tty) {
        ro.progress = on_progress;
        ro.progress_ctx = &ps;
    }
    /* The PNG is encoded as the engine finishes rows (engine rtl), on a second
     * thread; where that does not apply, it is written after the frame. */
    png_stream_t *png = png_stream_open(out, &fb);
    if (png) {
        ro.rows_done = png_stream_rows;
        ro.rows_ctx = png;
    }
    engine_stats_t st = {0};
    rtl_stats_t rs;
    rtl_stats_attach(&st, &rs);
    int status = 0;
    vcd_t *vcd = NULL;
    trace_t *trace = NULL;
    perline_t *perline = NULL;
    int nobs = 0;
    if (vcd_path) {
        if ((rc = vcd_open(&vcd, vcd_path, &vwin, &d)))
            goto failed;
        rx.observers[nobs++] = vcd_observer(vcd);
    }
    if (trace_path) {
        if ((rc = trace_open(&trace, trace_path, &d)))
            goto failed;
        rx.observers[nobs++] = trace_observer(trace);
    }
    if (perline_path) {
        if ((rc = perline_open(&perline, perline_path, &d)))
            goto failed;
        rx.observers[nobs++] = perline_observer(perline);
    }
    rc = eng->render(&ss, &cam, &ro, &fb, &st, &d);
    if (rc)
        goto failed;
    /* Close the profiles now, so that a write error is reported: the first
     * error stops here, and done closes the rest. */
    rc = vcd ? vcd_close(vcd, &d) : PL_OK;
    vcd = NULL;
    if (!rc) {
        rc = trace ? trace_close(trace, &d) : PL_OK;
        trace = NULL;
    }
    if (!rc) {
        rc = perline ? perline_close(perline, &d) : PL_OK;
        perline = NULL;
    }
    if (rc)
        goto failed;
    cli_warn_pieces(eng, &st, eng_hw ? hw.su_max_depth : ro.max_depth);
    {
        /* Engine rtl streamed the scene (never held whole): to say why nothing
         * was drawn, project it once now, for scenes of a size that allows it. */
        uint64_t cov = fb_covered(&fb);
        screen_scene_t full;
        pl_diag_t d2 = {0};
        if (!cov && sstream_is_lazy(&ss) && scene.count <= 100000 &&
            camera_project_scene(&cam, &scene, &full, &d2) == PL_OK) {
            cli_warn_empty("render", &scene, &full, &cam, &st, cov);
            screen_scene_free(&full);
        } else {
            cli_warn_empty("render", &scene, &ss, &cam, &st, cov);
        }
    }
    if (png) { /* the rows the engine did not announce, the end, the rename */
        rc = png_stream_finish(png, &d);
        png = NULL;
    } else {
        rc = image_write_rgb(out, &fb, &d);
    }
    if (rc || (depth_out && (rc = image_write_depth(depth_out, &fb, &d))))
        goto failed;
    run_info_t ri = {scene.name, eng->name, &cam, eng_hw ? hw.su_flatness_px : ho.tol};
    if (stats_out && (rc = stats_write_json(stats_out, &ri, &st, &d)))
        goto failed;
    if (!quiet) {
        /* With an output on stdout (-o -), the summary goes to stderr. */
        FILE *sf = stdout;
        const char *outs[] = {out, depth_out, stats_out, vcd_path, trace_path, perline_path};
        for (int k = 0; k < 6; k++)
            if (outs[k] && !strcmp(outs[k], "-"))
                sf = stderr;
        stats_print_summary(sf, &ri, &st);
        fprintf(sf, "  wrote %s%s%s%s%s%s%s%s%s%s%s\n", out, depth_out ? ", " : "", depth_out ? depth_out : "",
               stats_out ? ", " : "", stats_out ? stats_out : "", vcd_path ? ", " : "", vcd_path ? vcd_path : "",
               trace_path ? ", " : "", trace_path ? trace_path : "", perline_path ? ", " : "",
               perline_path ? perline_path : "");
    }
    goto done;
failed: /* an error in d */
    cli_report(&d);
    status = 1;
done:
    png_stream_abort(png);
    if (vcd)
        vcd_close(vcd, NULL);
    if (trace)
        trace_close(trace, NULL);
    if (perline)
        perline_close(perline, NULL);
    fb_free(&fb);
    screen_scene_free(&ss);
    scene_free(&scene);
    return status;
}
