/* compare_cmd.c - `patchline compare`: one engine's frame against the float
 * engine or the ray-cast ground truth (src/prof/compare.h). Options, validation and
 * messages follow `patchline render`. */
#include <getopt.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "cli_common.h"
#include "cli_vis.h"
#include "compare.h"
#include "engine.h"
#include "parse_opt.h"
#include "scene.h"

static void compare_help(FILE *f)
{
    fputs("Usage: patchline compare SCENE [options]\n"
          "Render SCENE (a built-in name or a .bpt / .obj file) with an engine and with a\n"
          "reference, and report coverage, cracks, depth and shading differences, and the\n"
          "vertex errors of the flat pieces drawn.\n"
          "\n"
          "Options:\n"
          "      --engine NAME       engine compared (default " ENGINE_DEFAULT "): rtl, float, raycast, blinn,\n"
          "                          whitted or combined; not the reference itself\n"
          "      --against REF       reference: float or raycast (default raycast, the ground truth)\n",
          f);
    cli_groups_help(f, CLI_G_VIEW | CLI_G_HW | CLI_G_SHADE | CLI_G_FRAME);
    fputs(          "      --heatmap FILE.png  where the two frames differ, by kind (legend below)\n"
          "      --json FILE.json    write the metrics as JSON\n",
          f);
    cli_groups_help(f, CLI_G_QUIET | CLI_G_HELP);
    fputs("\n"
          "The shading, --aa, --visibility and --alpha apply to both renders (raycast stays\n"
          "an opaque pixel-centre reference: --alpha below 1 needs --against float);\n"
          "--cull-backfaces to the engine compared only.\n"
          "\n"
          "The view is render's: each built-in scene's default view, with the options\n"
          "given replacing the matching parts.\n"
          "\n"
          "Heat map: black both empty, dark grey both cover and agree, green engine only,\n"
          "magenta reference only, red crack (reference only, engine covers >= 3 of the 4\n"
          "neighbours), yellow depth error > 1e-4 (brighter is larger, log scale), blue\n"
          "shading difference > 2 levels (brighter is larger).\n"
          "\n"
          "Exit status: 0 success, 2 usage error, 1 any other failure.\n",
          f);
}

static int usage_error(const char *what, const char *arg) { return cli_usage_error("compare", what, arg); }

enum { OPT_ENGINE = CLI_OPT_OWN, OPT_AGAINST, OPT_HEAT, OPT_JSON };

int cmd_compare(int argc, char **argv)
{
    static const struct option own[] = {
        {"engine", required_argument, NULL, OPT_ENGINE},   {"against", required_argument, NULL, OPT_AGAINST},
        {"heatmap", required_argument, NULL, OPT_HEAT},    {"json", required_argument, NULL, OPT_JSON},
        {NULL, 0, NULL, 0},
    };
    struct option longopts[CLI_MAX_LONGOPTS];
    cli_longopts(CLI_G_VIEW | CLI_G_HW | CLI_G_SHADE | CLI_G_FRAME | CLI_G_QUIET | CLI_G_HELP, own, longopts,
                 CLI_MAX_LONGOPTS);
    cli_view_opts_t vo;
    cli_hw_opts_t ho;
    cli_frame_opts_t fo;
    cli_opts_init(&vo, &ho);
    cli_frame_init(&fo);
    const char *engine_name = ENGINE_DEFAULT, *against_name = CLI_AGAINST_DEFAULT;
    const char *heat_path = NULL, *json_path = NULL;
    int quiet = 0, c, rc;
    optind = 1;
    opterr = 0;
    while ((c = getopt_long(argc, argv, ":qh", longopts, NULL)) != -1) {
        switch (c) {
        case 'q': quiet = 1; break;
        case 'h': compare_help(stdout); return 0;
        case OPT_ENGINE: engine_name = optarg; break;
        case OPT_AGAINST: against_name = optarg; break;
        case OPT_HEAT: heat_path = optarg; break;
        case OPT_JSON: json_path = optarg; break;
        default:
            if ((rc = cli_group_option("compare", c, argv, &vo, &ho, &fo)))
                return rc;
            break;
        }
    }
    rtl_config_t hw;
    if ((rc = cli_hw_build(&ho, &fo, &hw))) /* --aa: both engines read zb.aa_samples (compare.c) */
        return rc;
    const engine_t *eng;
    if ((rc = cli_scene_and_engine("compare", argc, argv, engine_name, &eng)))
        return rc;
    const engine_t *ref = !strcmp(against_name, "float")     ? &engine_float
                          : !strcmp(against_name, "raycast") ? &engine_raycast
                                                             : NULL;
    if (!ref)
        return usage_error("unknown reference (float or raycast)", against_name);
    render_opts_t vis; /* the options as the engine compared reads them */
    render_opts_default(&vis);
    cli_frame_apply(&fo, &vis);
    vis.aa = hw.zb_aa_samples;
    vis.cull_backfaces = hw.su_cull_backfaces;
    if ((rc = cli_vis_check("compare", &vis)) || (rc = cli_check_caps("compare", eng, render_opts_needs(&vis))))
        return rc;
    if (vis.alpha < 1.0 && !(ref->caps & ENGINE_CAP_VIS))
        return usage_error("--alpha below 1 needs --against float (the ray-cast truth is opaque), not", against_name);

    if (eng == ref)
        return usage_error("the engine and the reference are one engine:", engine_name);
    {
        const char *opt[] = {"--heatmap", "--json"};
        const char *path[] = {heat_path, json_path};
        if ((rc = cli_check_outputs("compare", argv[optind], 2, opt, path)) ||
            (ho.file && (rc = cli_check_outputs("compare", ho.file, 2, opt, path))))
            return rc;
    }
    /* The frame's limits before the scene is read or anything allocated. */
    if (cli_frame_check(vo.w, vo.h, hw.zb_aa_samples, ho.tol) ||
        cli_frame_check(vo.w, vo.h, hw.zb_aa_samples, hw.su_flatness_px))
        return 1;

    scene_t scene = {0};
    camera_t cam;
    if (cli_load_scene_camera(argv[optind], &vo, &scene, &cam))
        return 1;
    pl_diag_t d = {0};
    compare_opts_t co = {eng, ref, &hw, ho.tol, fo.shade_set ? &fo.shade : NULL, fo.visibility, fo.alpha};
    compare_result_t r;
    int status = 0;
    if (compare_run(&scene, &cam, &co, &r, heat_path, &d) || (json_path && compare_write_json(json_path, &r,
                                                                                              scene.name, &co, &d))) {
        cli_report(&d);
        status = 1;
        goto done;
    }
    {
        render_opts_t ro;
        render_opts_default(&ro);
        cli_warn_pieces(eng, &r.st, (eng->caps & ENGINE_CAP_HW) ? hw.su_max_depth : ro.max_depth);
    }
    if (!r.st.covered_pixels) {
        screen_scene_t ss = {0};
        if (camera_project_scene(&cam, &scene, &ss, NULL) == PL_OK)
            cli_warn_empty("compare", &scene, &ss, &cam, &r.st, 0);
        screen_scene_free(&ss);
    }
    if (!quiet) {
        /* With an output on stdout ("-"), the report goes to stderr. */
        FILE *sf = (heat_path && !strcmp(heat_path, "-")) || (json_path && !strcmp(json_path, "-")) ? stderr : stdout;
        compare_print(sf, &r, scene.name, &co);
        if (heat_path || json_path)
            fprintf(sf, "  wrote %s%s%s\n", heat_path ? heat_path : "", heat_path && json_path ? ", " : "",
                   json_path ? json_path : "");
    }
done:
    scene_free(&scene);
    return status;
}
