/* bench_hdl.c - simulated SU cycles per second: the Verilated RTL (hdl/su.sv)
 * against the C model (rtl_model/su.c) on the same piece stream, as a ratio
 * measured in one run (both sides alternate, medians of R repeats, so the
 * ratio holds on a shared machine).
 *
 * The stream is the PS -> SU traffic of a real frame (tapped from the rtl
 * pipeline's ps_su FIFO), replayed by hdl/lockstep.h into one SU with free
 * outputs (SG and PS pop every cycle). Both projection modes: exact (the
 * default, model e16), then affine (the paper's, model d16).
 *
 *   bench_hdl [REPEATS] [SCENE] [SIZE]     defaults: 5 teapot 512
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "bench_util.h"
#include "lockstep.h"
#include "pipeline.h"
#include "su_capture.h"
#include "su_hdl.h"

/* One projection mode: capture the frame's stream, time both sides. */
static int run_mode(rtl_projection_t proj, int reps, const char *name, int size, bench_frame_t *f)
{
    int rc = 1;
    su_capture_t c;
    memset(&c, 0, sizeof c);
    rtl_observer_t ob = su_capture_observer(&c);
    rtl_config_t hw;
    rtl_config_default(&hw);
    hw.su_projection = proj;
    render_opts_t o;
    render_opts_default(&o);
    rtl_opts_t x;
    rtl_opts_init(&x, &hw);
    x.observers[0] = &ob;
    o.ext = &x.ext;
    o.projection = (render_proj_t)proj;
    engine_stats_t st;
    memset(&st, 0, sizeof st);
    if (engine_rtl.render(&f->ss, &f->cam, &o, &f->fb, &st, NULL) || c.bad) {
        fprintf(stderr, "bench_hdl: the capture render failed\n");
        goto fail;
    }
    char why[600];
    const su_hdl_model_t *m = su_hdl_find(&c.cfg, why, sizeof why);
    if (!m) {
        fprintf(stderr, "bench_hdl: %s\n", why);
        goto fail;
    }
    ls_opts_t lo = {1.0, 1.0, 1, 4000000000ull};
    double tc[64], th[64];
    uint64_t cyc_c = 0, cyc_h = 0;
    for (int r = 0; r < reps; r++) {
        double t0 = bench_now_s();
        cyc_c = ls_run_one(0, m, &c.cfg, &c.k, c.v, c.n, &lo);
        double t1 = bench_now_s();
        cyc_h = ls_run_one(1, m, &c.cfg, &c.k, c.v, c.n, &lo);
        double t2 = bench_now_s();
        tc[r] = t1 - t0;
        th[r] = t2 - t1;
    }
    if (!cyc_c || cyc_c != cyc_h) {
        fprintf(stderr, "bench_hdl: the two sides simulated different cycle counts (%llu, %llu)\n",
                (unsigned long long)cyc_c, (unsigned long long)cyc_h);
        goto fail;
    }
    bench_sort_d(tc, reps);
    bench_sort_d(th, reps);
    double mc = tc[reps / 2], mh = th[reps / 2];
    printf("%s %s %d: %zu pieces in, %llu SU cycles; C model %.3f s (%.2f M cycles/s), Verilated RTL (model %s) "
           "%.3f s (%.3f M cycles/s); RTL / C time ratio %.1f\n",
           proj == RTL_PROJ_EXACT ? "exact" : "affine", name, size, c.n, (unsigned long long)cyc_c, mc,
           (double)cyc_c / mc / 1e6, m->name, mh, (double)cyc_h / mh / 1e6, mh / mc);
    rc = 0;
fail:
    free(c.v);
    return rc;
}

int main(int argc, char **argv)
{
    int reps = argc > 1 ? atoi(argv[1]) : 5;
    const char *name = argc > 2 ? argv[2] : "teapot";
    int size = argc > 3 ? atoi(argv[3]) : 512;
    if (reps < 1 || reps > 64 || size < 16 || size > 4096) {
        fprintf(stderr, "usage: bench_hdl [REPEATS 1..64] [SCENE] [SIZE 16..4096]\n");
        return 2;
    }
    if (!su_hdl_available()) {
        fprintf(stderr, "bench_hdl: this build has no Verilated SU\n");
        return 1;
    }
    bench_frame_t f;
    if (bench_frame_open(&f, "bench_hdl", name, size, size))
        return 1;
    int rc = run_mode(RTL_PROJ_EXACT, reps, name, size, &f) | run_mode(RTL_PROJ_AFFINE, reps, name, size, &f);
    bench_frame_close(&f);
    return rc;
}
