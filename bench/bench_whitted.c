/* bench_whitted.c - engine whitted against engine float: wall time and store.
 *
 * For each tea-set scene at SIZE x SIZE (default view): renders the frame R
 * times with each engine, interleaved, and prints the median engine time of
 * each, their ratio (measured in the same run, so it is robust on a shared
 * machine), whitted's edges a patch, words per edge and store a patch. With
 * OUTDIR it also writes OUTDIR/whitted_edges_SCENE.png: the render with the
 * engine's edges drawn over it (wh_edge_overlay: boundary white, interior
 * blue, silhouette segments red). Timing goals live here, never in tests/.
 *
 *   bench_whitted [REPEATS [SIZE [TOL [OUTDIR]]]]    defaults: 5, 512, 0.5
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench_util.h"
#include "engine_whitted.h"
#include "image.h"

static int run(const char *name, int size, int reps, double tol, const char *outdir)
{
    bench_frame_t f;
    if (bench_frame_open(&f, "bench_whitted", name, size, size))
        return 1;
    render_opts_t o;
    render_opts_default(&o);
    o.flat_tol = tol;
    uint64_t t_wh[64], t_fl[64];
    engine_stats_t sw;
    for (int r = 0; r < reps; r++) {
        engine_stats_t st;
        if (bench_render(&f, &engine_float, &o, &st))
            return 1;
        t_fl[r] = st.time_ns;
        if (bench_render(&f, &engine_whitted, &o, &sw))
            return 1;
        t_wh[r] = sw.time_ns;
    }
    uint64_t mw = bench_median_u64(t_wh, reps), mf = bench_median_u64(t_fl, reps);
    double np = f.ss.count ? (double)f.ss.count : 1.0;
    printf("%-9s %5d %5.1f %9.2f %9.2f %6.2f %8.1f %6llu %9.0f %8llu %6llu\n", name, size, tol, mw / 1e6, mf / 1e6,
           (double)mw / (double)(mf ? mf : 1), (double)sw.edges / np, (unsigned long long)sw.words_per_element,
           (double)sw.peak_bytes / np, (unsigned long long)sw.newton_iters, (unsigned long long)sw.fallbacks);
    if (outdir) {
        char path[4096];
        snprintf(path, sizeof path, "%s/whitted_edges_%s.png", outdir, name);
        pl_diag_t d;
        if (wh_edge_overlay(&f.ss, &f.cam, &o, &f.fb) || image_write_rgb(path, &f.fb, &d)) {
            fprintf(stderr, "bench_whitted: cannot write %s\n", path);
            return 1;
        }
    }
    bench_frame_close(&f);
    return 0;
}

int main(int argc, char **argv)
{
    int reps = argc > 1 ? atoi(argv[1]) : 5, size = argc > 2 ? atoi(argv[2]) : 512;
    double tol = argc > 3 ? atof(argv[3]) : 0.5;
    const char *outdir = argc > 4 ? argv[4] : NULL;
    if (reps < 1 || reps > 64 || size < 16 || size > 4096 || !(tol > 0.0 && tol <= 64.0)) {
        fprintf(stderr, "usage: bench_whitted [REPEATS (1..64) [SIZE (16..4096) [TOL (0, 64] [OUTDIR]]]]\n");
        return 2;
    }
    printf("%-9s %5s %5s %9s %9s %6s %8s %6s %9s %8s %6s\n", "scene", "size", "tol", "whitt_ms", "float_ms", "ratio",
           "edges/p", "w/edge", "bytes/p", "newton", "fallb");
    const char *scenes[] = {"teapot", "teapot28", "teacup", "teaspoon"};
    for (int k = 0; k < 4; k++)
        if (run(scenes[k], size, reps, tol, outdir))
            return 1;
    return 0;
}
