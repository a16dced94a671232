/* sweep_cmd.c - `patchline sweep`: compare_run over a grid of hardware
 * configurations, locally over worker processes or as one shell command per
 * configuration for a cluster, with the rows merged into one CSV.
 *
 * This file is the command line: the options, their checks, and which part
 * of src/sweep/ runs (sweep.h says how configurations are numbered and what
 * the CSV holds; sweep_pool.c is the local run; sweep_cluster.c --emit-jobs,
 * --job and --merge; sweep_plot.c --plot).
 */
#include <errno.h>
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "cli.h"
#include "cli_common.h"
#include "engine.h"
#include "fileio.h"
#include "parse_opt.h"
#include "scene.h"
#include "sweep.h"

static void sweep_help(FILE *f)
{
    fputs("Usage: patchline sweep SCENE... [--size WxH]... --grid KEY=SPEC [--grid ...]\n"
          "                       [--against float|raycast] [--engine rtl] [view and hardware options]\n"
          "                       [-j N] [--out DIR]\n"
          "                       [-o FILE.csv] [--emit-jobs FILE] [--plot FILE.png] [--quiet]\n"
          "       patchline sweep --merge DIR [-o merged.csv] [--plot FILE.png]\n"
          "Compare an engine (default rtl) against a reference render for every\n"
          "configuration of a grid of hardware keys, scenes and sizes; one CSV row each.\n"
          "\n"
          "Options:\n"
          "      --grid KEY=SPEC     a hardware key (see patchline render --print-hw) and\n"
          "                          its values: a comma list (su.rounding=trunc,half_even)\n"
          "                          or an integer range A..B, step 1 (fmt.xy_frac_bits=2..16);\n"
          "                          repeatable, one key each\n"
          "      --size WxH          image size, repeatable (default 512x512)\n"
          "      --against NAME      reference: float or raycast (default raycast, the ground truth)\n"
          "      --engine NAME       engine compared: rtl (the default, and the only engine that\n"
          "                          reads the hardware keys a grid varies)\n"
          "  -j, --jobs N            worker processes (default and at most: the online CPUs)\n"
          "      --out DIR           keep the workers' part files (or the job rows) in DIR\n"
          "  -o, --output FILE.csv   merged CSV (default sweep.csv; - for standard output)\n"
          "      --emit-jobs FILE    do not run: write one shell command per configuration\n"
          "                          (for GNU parallel or a Slurm array; rows go to --out DIR,\n"
          "                          default ./sweep-rows)\n"
          "      --job ID            run configuration ID only, writing DIR/row-ID.csv\n"
          "                          (the lines of --emit-jobs do this; needs --out)\n"
          "      --merge DIR         merge DIR/row-*.csv by config id into -o\n"
          "      --plot FILE.png     plot quant_err_max_px (log) and mismatch_pixels against\n"
          "                          fmt.xy_frac_bits, a line per su.rounding, bound dashed\n"
          "  -q, --quiet             no progress and no summary\n"
          "  -h, --help              this help\n"
          "The view of every configuration (render's, at each --size), and the base\n"
          "configuration the grid's assignments start from (a --grid key wins):\n",
          f);
    cli_groups_help(f, CLI_G_CAMERA | CLI_G_HW);
    fputs("\n"
          "Configuration ids: the scene varies slowest, then the size, then the grid keys\n"
          "in the order given (the last fastest); at most 100000 configurations.\n"
          "CSV columns: config_id,scene,width,height, one per grid key, compare's columns,\n"
          "error (empty unless that configuration failed).\n"
          "\n"
          "Exit status: 0 success, 2 usage error, 1 any other failure (including any\n"
          "configuration that failed; its row holds the message).\n",
          f);
}

static int sweep_usage(const char *what, const char *arg) { return cli_usage_error("sweep", what, arg); }

/* ------------------------------------------------------------ the command */

int cmd_sweep(int argc, char **argv)
{
    enum { OPT_SIZE = CLI_OPT_OWN, OPT_GRID, OPT_AGAINST, OPT_ENGINE, OPT_OUT, OPT_EMIT, OPT_PLOT, OPT_MERGE, OPT_JOB };
    static const struct option own[] = {
        {"size", required_argument, NULL, OPT_SIZE},     {"grid", required_argument, NULL, OPT_GRID},
        {"against", required_argument, NULL, OPT_AGAINST}, {"engine", required_argument, NULL, OPT_ENGINE},
        {"jobs", required_argument, NULL, 'j'},          {"out", required_argument, NULL, OPT_OUT},
        {"output", required_argument, NULL, 'o'},        {"emit-jobs", required_argument, NULL, OPT_EMIT},
        {"plot", required_argument, NULL, OPT_PLOT},     {"merge", required_argument, NULL, OPT_MERGE},
        {"job", required_argument, NULL, OPT_JOB},       {NULL, 0, NULL, 0},
    };
    struct option longopts[CLI_MAX_LONGOPTS];
    cli_longopts(CLI_G_CAMERA | CLI_G_HW | CLI_G_QUIET | CLI_G_HELP, own, longopts, CLI_MAX_LONGOPTS);
    cli_hw_opts_t ho;
    char *hw_abs[SWEEP_MAX_PASS] = {0}; /* by pass index: --hw's file, absolute, for the lines of --emit-jobs */
    sweep_plan_t *p = calloc(1, sizeof *p);
    if (!p) {
        fprintf(stderr, "patchline: out of memory\n");
        return 1;
    }
    p->engine_name = ENGINE_DEFAULT;
    p->against_name = CLI_AGAINST_DEFAULT;
    cli_opts_init(&p->view, &ho);
    const char *out_dir = NULL, *csv_out = NULL, *emit = NULL, *plot = NULL, *merge = NULL;
    long jobs = 0, job_id = -1;
    int quiet = 0, c, rc, status = 1;
    optind = 1;
    opterr = 0;
    while ((c = getopt_long(argc, argv, ":j:o:qh", longopts, NULL)) != -1) {
        switch (c) {
        case OPT_SIZE: {
            int w, h;
            if (p->nsize == SWEEP_MAX_SIZES) {
                status = sweep_usage("too many --size options, at most 256:", optarg);
                goto done;
            }
            if ((status = cli_size_option("sweep", optarg, &w, &h)))
                goto done;
            p->w[p->nsize] = w;
            p->h[p->nsize] = h;
            p->size_arg[p->nsize++] = optarg;
            break;
        }
        case OPT_GRID:
            if (p->ngrid == SWEEP_MAX_GRIDS) {
                status = sweep_usage("too many --grid options, at most 64:", optarg);
                goto done;
            }
            if ((status = sweep_parse_grid(optarg, &p->grid[p->ngrid++])))
                goto done;
            status = 1;
            for (int g = 0; g + 1 < p->ngrid; g++)
                if (!strcmp(p->grid[g].key, p->grid[p->ngrid - 1].key)) {
                    fprintf(stderr, "patchline sweep: --grid '%s': key %s is already swept by --grid '%s'\n"
                            "Try 'patchline sweep --help'.\n", optarg, p->grid[g].key, p->grid[g].arg);
                    status = EXIT_USAGE;
                    goto done;
                }
            break;
        case OPT_AGAINST: p->against_name = optarg; break;
        case OPT_ENGINE: p->engine_name = optarg; break;
        case 'j':
            if ((rc = parse_long(optarg, 1, SWEEP_MAX_JOBS, &jobs))) {
                /* as everywhere: not a number is usage (2), a number out of range is 1 */
                status = cli_value_error("sweep", rc, "-j", optarg, "1..1024");
                goto done;
            }
            break;
        case OPT_JOB:
            if ((rc = parse_long(optarg, 0, SWEEP_MAX_CONFIGS - 1, &job_id))) {
                status = rc == PL_ERR_USAGE ? sweep_usage("--job needs a configuration id, not", optarg)
                                            : cli_value_error("sweep", rc, "--job", optarg, "0..99999");
                goto done;
            }
            break;
        case OPT_OUT: out_dir = optarg; break;
        case 'o': csv_out = optarg; break;
        case OPT_EMIT: emit = optarg; break;
        case OPT_PLOT: plot = optarg; break;
        case OPT_MERGE: merge = optarg; break;
        case 'q': quiet = 1; break;
        case 'h':
            sweep_help(stdout);
            status = 0;
            goto done;
        default: /* the view and the base hardware (cli_common.h), kept for --emit-jobs */
            if ((status = cli_group_option("sweep", c, argv, &p->view, &ho, NULL)))
                goto done;
            status = 1;
            if (p->npass == SWEEP_MAX_PASS) {
                status = sweep_usage("too many view and hardware options, at most 272:", optarg);
                goto done;
            }
            if (c == CLI_OPT_HW) { /* each --hw given (the last wins), absolute, owned until the end */
                if (!(hw_abs[p->npass] = sweep_abs(optarg))) {
                    fprintf(stderr, "patchline: %s: %s\n", ho.file, strerror(errno));
                    goto done;
                }
                optarg = hw_abs[p->npass];
            }
            for (int k = 0; longopts[k].name; k++)
                if (longopts[k].val == c)
                    p->pass_opt[p->npass] = longopts[k].name;
            p->pass_arg[p->npass++] = optarg;
            break;
        }
    }
    if ((status = cli_hw_build(&ho, NULL, &p->base)))
        goto done;
    status = 1;
    {
        const char *opt[] = {"-o", "--plot", "--emit-jobs"};
        const char *path[] = {csv_out, plot, emit};
        if ((status = cli_check_outputs("sweep", NULL, 3, opt, path)))
            goto done;
    }
    status = EXIT_USAGE;
    if (merge) {
        if (optind < argc || p->ngrid || p->nsize || p->npass || emit || job_id >= 0 || jobs || out_dir) {
            sweep_usage("--merge DIR takes only -o, --plot and --quiet", "");
            goto done;
        }
        status = sweep_merge(merge, csv_out ? csv_out : "sweep.csv", plot, quiet);
        goto done;
    }
    if (optind >= argc) {
        sweep_usage("missing SCENE", "");
        goto done;
    }
    if (!p->ngrid) {
        sweep_usage("missing --grid KEY=SPEC", "");
        goto done;
    }
    if (emit && (job_id >= 0 || csv_out || plot || jobs)) {
        sweep_usage("--emit-jobs takes no --job, -o, --plot or -j", "");
        goto done;
    }
    if (job_id >= 0 && (csv_out || plot || jobs || !out_dir)) {
        sweep_usage(out_dir ? "--job takes no -o, --plot or -j" : "--job needs --out DIR", "");
        goto done;
    }
    if (argc - optind > SWEEP_MAX_SCENES) {
        sweep_usage("too many scenes, at most 256", "");
        goto done;
    }
    if (!(p->engine = engine_find(p->engine_name))) {
        sweep_usage("unknown engine", p->engine_name);
        goto done;
    }
    if (!(p->engine->caps & ENGINE_CAP_HW)) { /* the grid is of hardware keys: only engine rtl reads them */
        sweep_usage("the grid varies hardware keys, which only engine rtl reads; not", p->engine_name);
        goto done;
    }
    if (!strcmp(p->against_name, "float"))
        p->against = &engine_float;
    else if (!strcmp(p->against_name, "raycast"))
        p->against = &engine_raycast;
    else {
        sweep_usage("--against must be float or raycast, not", p->against_name);
        goto done;
    }
    if (!p->nsize) {
        p->w[0] = p->h[0] = 512;
        p->size_arg[0] = "512x512";
        p->nsize = 1;
    }
    status = 1;
    /* The number of configurations, capped before anything is allocated. */
    p->total = (long)(argc - optind) * p->nsize;
    for (int g = 0; g < p->ngrid; g++) {
        if (p->total > SWEEP_MAX_CONFIGS / p->grid[g].n) {
            p->total = SWEEP_MAX_CONFIGS + 1;
            break;
        }
        p->total *= p->grid[g].n;
    }
    if (p->total > SWEEP_MAX_CONFIGS) {
        fprintf(stderr, "patchline: sweep: more than %ld configurations (scenes x sizes x grid values)\n",
                SWEEP_MAX_CONFIGS);
        goto done;
    }
    if (job_id >= p->total) {
        fprintf(stderr, "patchline: --job %ld: this grid has configurations 0..%ld\n", job_id, p->total - 1);
        goto done;
    }
    for (int s = 0; optind + s < argc; s++) {
        pl_diag_t d = {0};
        p->scene_arg[s] = argv[optind + s];
        if (scene_load(p->scene_arg[s], &p->scene[s], &d)) {
            cli_report(&d);
            goto done;
        }
        p->nscene++;
    }
    if (sweep_make_header(p)) {
        fprintf(stderr, "patchline: cannot build the CSV header\n");
        goto done;
    }
    if (emit) {
        status = sweep_emit(p, emit, out_dir ? out_dir : "sweep-rows", quiet);
        goto done;
    }
    if (job_id >= 0) {
        status = sweep_job(p, job_id, out_dir, quiet);
        goto done;
    }

    /* The local run. */
    {
        /* Each worker holds its own copy of the scenes and frames, and the
         * configurations are CPU-bound: more workers than CPUs only add memory. */
        long n = sysconf(_SC_NPROCESSORS_ONLN);
        n = n < 1 ? 1 : n > SWEEP_MAX_JOBS ? SWEEP_MAX_JOBS : n;
        if (jobs > n && !quiet)
            fprintf(stderr, "patchline: sweep: -j %ld capped at the %ld online CPUs (each worker holds a copy of "
                            "the scenes and frames)\n", jobs, n);
        if (!jobs || jobs > n)
            jobs = n;
    }
    if (jobs > p->total)
        jobs = p->total;
    char dir[4096];
    int temp_dir = !out_dir;
    if (out_dir) {
        if (sweep_mkdir(out_dir))
            goto done;
        snprintf(dir, sizeof dir, "%s", out_dir);
    } else {
        if (pl_make_tmpdir("patchline-sweep", dir, sizeof dir))
            goto done;
    }
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    sweep_table_t t = {0};
    if (!(t.header = strdup(p->header))) {
        fprintf(stderr, "patchline: out of memory\n");
        goto done;
    }
    snprintf(t.header_src, sizeof t.header_src, "this sweep");
    status = sweep_local(p, (int)jobs, dir, quiet, &t);
    if (temp_dir)
        sweep_rm_parts(dir);
    const char *csv = csv_out ? csv_out : "sweep.csv";
    long nrows = 0, failed = 0;
    if (sweep_table_write(&t, csv, p, &nrows, &failed))
        status = 1;
    else if (failed)
        status = 1;
    clock_gettime(CLOCK_MONOTONIC, &t1);
    if (!quiet)
        fprintf(strcmp(csv, "-") ? stdout : stderr,
                "sweep: %ld configurations over %ld workers in %.1f s, %ld failed; wrote %s\n", p->total, jobs,
               (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec), failed, csv);
    if (plot) {
        if (sweep_plot(&t, plot))
            status = 1;
        else if (!quiet)
            fprintf(strcmp(csv, "-") ? stdout : stderr, "  wrote %s\n", plot);
    }
    sweep_table_free(&t);
done:
    for (int k = 0; k < SWEEP_MAX_PASS; k++)
        free(hw_abs[k]);
    sweep_plan_free(p);
    free(p);
    return status;
}
