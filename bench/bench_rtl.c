/* bench_rtl.c - simulator throughput of engine rtl against engine float.
 *
 * For each scene and size: renders the frame R times with each engine and
 * reports medians of the engine wall time, the simulated cycles, simulated
 * cycles per host second and the rtl/float time ratio (both measured in the
 * same run, so the ratio is robust on a shared machine). Timing goals live
 * here, never in tests/.
 *
 *   bench_rtl [REPEATS] [SIZE...]     defaults: 5 repeats, 512
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench_util.h"

static int run(const char *name, int size, int reps)
{
    bench_frame_t f;
    if (bench_frame_open(&f, "bench_rtl", name, size, size))
        return 1;
    uint64_t t_rtl[64], t_flt[64], cycles = 0;
    for (int r = 0; r < reps; r++) {
        engine_stats_t st;
        if (bench_render(&f, &engine_rtl, &f.o, &st))
            return 1;
        t_rtl[r] = st.time_ns;
        cycles = rtl_stats_of(&st)->hw.cycles_total;
        if (bench_render(&f, &engine_float, &f.o, &st))
            return 1;
        t_flt[r] = st.time_ns;
    }
    uint64_t mr = bench_median_u64(t_rtl, reps), mf = bench_median_u64(t_flt, reps);
    printf("%-9s %5d  rtl %8.2f ms  float %7.2f ms  ratio %6.1f  cycles %9llu  %6.2f M cycles/s\n", name, size,
           mr / 1e6, mf / 1e6, (double)mr / (double)mf, (unsigned long long)cycles, cycles / (mr / 1e9) / 1e6);
    bench_frame_close(&f);
    return 0;
}

int main(int argc, char **argv)
{
    int reps, sizes[16];
    int nsizes = bench_args(argc, argv, "bench_rtl", 5, (const int[]){512}, 1, sizes, 16, &reps);
    if (nsizes < 0)
        return 2;
    printf("scene      size  medians of %d runs (engine time only; PNG output not included)\n", reps);
    static const char *const scenes[] = {"teapot", "teacup", "teaspoon"};
    for (int k = 0; k < nsizes; k++)
        for (int q = 0; q < 3; q++)
            if (run(scenes[q], sizes[k], reps)) {
                fprintf(stderr, "bench_rtl: %s failed\n", scenes[q]);
                return 1;
            }
    return 0;
}
