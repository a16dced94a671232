/* bench_blinn.c - host time of engine blinn (Blinn's algorithm, paper sec. 3)
 * on the tea set, against engine raycast (the same surface, per pixel) and
 * engine float (Lane-Carpenter), with its Newton counters.
 *
 *   bench_blinn [REPEATS] [SIZE...]     defaults: 3 repeats, 256 512 1024
 *
 * Times are engine_stats_t.time_ns, medians of REPEATS runs with the engines
 * interleaved (the machine is shared). raycast runs at 512 only (it is the
 * slow one). The goal, "512x512 teapot in seconds, not
 * minutes", is checked: the benchmark fails when the teapot's median at 512
 * exceeds BLINN_GOAL_S.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench_util.h"

#define BLINN_GOAL_S 10.0

static double median_ms(uint64_t *v, int n) { return (double)bench_median_u64(v, n) * 1e-6; }

/* One scene at one size; returns blinn's median in ms, or -1 on an error. */
static double run(const char *name, int size, int reps)
{
    bench_frame_t f;
    if (bench_frame_open(&f, "bench_blinn", name, size, size))
        return -1.0;
    uint64_t tb[64], tr[64], tf[64];
    engine_stats_t sb;
    int with_rc = size == 512, bad = 0;
    for (int r = 0; r < reps && !bad; r++) {
        engine_stats_t st;
        bad |= bench_render(&f, &engine_blinn, &f.o, &sb) != PL_OK;
        tb[r] = sb.time_ns;
        bad |= bench_render(&f, &engine_float, &f.o, &st) != PL_OK;
        tf[r] = st.time_ns;
        if (with_rc) {
            bad |= bench_render(&f, &engine_raycast, &f.o, &st) != PL_OK;
            tr[r] = st.time_ns;
        }
    }
    double mb = -1.0;
    if (!bad) {
        mb = median_ms(tb, reps);
        double mf = median_ms(tf, reps);
        char rc[32] = "-";
        if (with_rc)
            snprintf(rc, sizeof rc, "%.1f", median_ms(tr, reps));
        printf("%-9s %5d %10.1f %10s %10.1f %9llu %9.2f %7llu %7llu %9llu\n", name, size, mb, rc, mf,
               (unsigned long long)sb.covered_pixels,
               sb.span_pixels ? (double)sb.newton_iters / (double)sb.span_pixels : 0.0,
               (unsigned long long)sb.newton_failures, (unsigned long long)sb.fallbacks,
               (unsigned long long)sb.peak_bytes);
    }
    bench_frame_close(&f);
    return mb;
}

int main(int argc, char **argv)
{
    int reps, sizes[16];
    int ns = bench_args(argc, argv, "bench_blinn", 3, (const int[]){256, 512, 1024}, 3, sizes, 16, &reps);
    if (ns < 0)
        return 2;
    printf("engine blinn, median of %d (ms); raycast at 512 only\n", reps);
    printf("%-9s %5s %10s %10s %10s %9s %9s %7s %7s %9s\n", "scene", "size", "blinn", "raycast", "float", "covered",
           "iter/px", "fail", "fallbk", "peak_B");
    const char *const scenes[] = {"teapot", "teacup", "teaspoon"};
    double goal_ms = -1.0;
    for (int z = 0; z < ns; z++)
        for (int k = 0; k < 3; k++) {
            double ms = run(scenes[k], sizes[z], reps);
            if (ms < 0.0) {
                fprintf(stderr, "bench_blinn: %s at %d failed\n", scenes[k], sizes[z]);
                return 1;
            }
            if (k == 0 && sizes[z] == 512)
                goal_ms = ms;
        }
    if (goal_ms >= 0.0) {
        int ok = goal_ms <= BLINN_GOAL_S * 1000.0;
        printf("goal: teapot 512x512 in at most %.0f s: %.2f s, %s\n", BLINN_GOAL_S, goal_ms * 1e-3,
               ok ? "met" : "MISSED");
        return ok ? 0 : 1;
    }
    return 0;
}
