/* bench_vis.c - the visibility modes' cost (docs/visibility.md): for the
 * teapot at each size, engine rtl's frame cycles, ZB's busy and resolve
 * cycles, the pixels written, compares and tests, the span buffer's bytes,
 * and both engines' host time (medians of R runs) per mode, with and without
 * --alpha 0.6. The docs' table is the 512 row.
 *
 *   bench_vis [REPEATS] [SIZE...]     defaults: 3 repeats, 512
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench_util.h"

static int run(int size, int reps)
{
    static const struct {
        const char *name;
        vis_mode_t vis;
        double alpha;
    } modes[] = {{"zbuffer", VIS_ZBUFFER, 1.0}, {"x-before-z", VIS_X_BEFORE_Z, 1.0},
                 {"z-before-x", VIS_Z_BEFORE_X, 1.0}, {"z-before-x a=0.6", VIS_Z_BEFORE_X, 0.6}};
    bench_frame_t f;
    if (bench_frame_open(&f, "bench_vis", "teapot", size, size))
        return 1;
    printf("teapot %dx%d\n%-17s %9s %8s %8s %8s %8s %8s %8s %8s %9s %9s\n", size, size, "mode", "cycles", "zb_busy",
           "resolve", "written", "sortcmp", "tests", "zcmp", "buf_B", "rtl_ms", "float_ms");
    for (size_t m = 0; m < sizeof modes / sizeof modes[0]; m++) {
        render_opts_t o;
        render_opts_default(&o);
        o.visibility = modes[m].vis;
        o.alpha = modes[m].alpha;
        uint64_t tr[64], tf[64];
        engine_stats_t st, sf;
        for (int r = 0; r < reps; r++) {
            if (bench_render(&f, &engine_rtl, &o, &st) || bench_render(&f, &engine_float, &o, &sf))
                return 1;
            tr[r] = st.time_ns;
            tf[r] = sf.time_ns;
        }
        const rtl_stats_t *rs = rtl_stats_of(&st);
        const zb_vis_stats_t *z = &rs->hw.zb.vis;
        printf("%-17s %9llu %8llu %8llu %8llu %8llu %8llu %8llu %8llu %9.1f %9.1f\n", modes[m].name,
               (unsigned long long)rs->hw.cycles_total, (unsigned long long)rs->hw.unit[U_ZB].busy,
               (unsigned long long)z->resolve_cycles, (unsigned long long)st.pixels_written,
               (unsigned long long)st.vis_sort_compares, (unsigned long long)z->isect_tests,
               (unsigned long long)(modes[m].vis == VIS_ZBUFFER ? st.span_pixels : z->depth_compares),
               (unsigned long long)z->span_buffer_bytes, bench_median_u64(tr, reps) / 1e6, bench_median_u64(tf, reps) / 1e6);
    }
    bench_frame_close(&f);
    return 0;
}

int main(int argc, char **argv)
{
    int reps, sizes[16];
    int nsizes = bench_args(argc, argv, "bench_vis", 3, (const int[]){512}, 1, sizes, 16, &reps);
    if (nsizes < 0)
        return 2;
    for (int k = 0; k < nsizes; k++)
        if (run(sizes[k], reps))
            return 1;
    return 0;
}
