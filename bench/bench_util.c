/* bench_util.c - the benchmarks' shared set-up and statistics (bench_util.h). */
#include "bench_util.h"

#include "engine_rtl.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

int bench_frame_open(bench_frame_t *f, const char *who, const char *scene, int w, int h)
{
    memset(f, 0, sizeof *f);
    pl_diag_t d = {0};
    if (scene_load(scene, &f->s, &d)) {
        fprintf(stderr, "%s: %s\n", who, d.msg);
        return -1;
    }
    f->v.width = w;
    f->v.height = h;
    camera_default_view(&f->s, &f->v);
    if (camera_init(&f->cam, &f->v, &d) || camera_project_scene(&f->cam, &f->s, &f->ss, &d)) {
        fprintf(stderr, "%s: %s: %s\n", who, scene, d.msg);
        scene_free(&f->s);
        return -1;
    }
    if (fb_alloc(&f->fb, w, h)) {
        fprintf(stderr, "%s: %s: out of memory for the %dx%d framebuffer\n", who, scene, w, h);
        screen_scene_free(&f->ss);
        scene_free(&f->s);
        return -1;
    }
    render_opts_default(&f->o);
    return 0;
}

void bench_frame_close(bench_frame_t *f)
{
    fb_free(&f->fb);
    screen_scene_free(&f->ss);
    scene_free(&f->s);
}

/* Engine rtl's counters of the latest bench_render with engine rtl (the
 * benchmarks run one render at a time). */
static rtl_stats_t bench__rs;

int bench_render(bench_frame_t *f, const engine_t *eng, const render_opts_t *o, engine_stats_t *st)
{
    memset(st, 0, sizeof *st);
    if (eng == &engine_rtl)
        rtl_stats_attach(st, &bench__rs);
    return eng->render(&f->ss, &f->cam, o, &f->fb, st, NULL);
}

static int bench__cmp_u64(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : x > y;
}

static int bench__cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

uint64_t bench_median_u64(uint64_t *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, bench__cmp_u64);
    return v[n / 2];
}

void bench_sort_d(double *v, int n) { qsort(v, (size_t)n, sizeof *v, bench__cmp_d); }

double bench_median_d(double *v, int n)
{
    bench_sort_d(v, n);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double bench_now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + (double)t.tv_nsec * 1e-9;
}

int bench_arg_int(const char *who, const char *name, const char *arg, int dflt, int lo, int hi)
{
    int v = arg ? atoi(arg) : dflt;
    if (v < lo || v > hi) {
        fprintf(stderr, "%s: %s must be %d..%d, not %s\n", who, name, lo, hi, arg ? arg : "(default)");
        return -1;
    }
    return v;
}

int bench_args(int argc, char **argv, const char *who, int dflt_reps, const int *dflt, int n_dflt, int *sizes,
               int max, int *reps)
{
    *reps = bench_arg_int(who, "REPEATS", argc > 1 ? argv[1] : NULL, dflt_reps, 1, 64);
    if (*reps < 0)
        return -1;
    int n = argc > 2 ? argc - 2 : n_dflt;
    if (n > max) {
        fprintf(stderr, "%s: at most %d sizes, not %d\n", who, max, n);
        return -1;
    }
    for (int k = 0; k < n; k++) {
        sizes[k] = argc > 2 ? bench_arg_int(who, "SIZE", argv[2 + k], 0, 16, 4096) : dflt[k];
        if (sizes[k] < 0)
            return -1;
    }
    return n;
}
