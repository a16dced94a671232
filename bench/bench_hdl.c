/* bench_hdl.c - simulated SU cycles per second: the Verilated RTL (hdl/su.sv)
 * against the C model (rtl_model/su.c) on the same piece stream, as a ratio
 * measured in one run (both sides alternate, medians of R repeats, so the
 * ratio holds on a shared machine).
 *
 * The stream is the PS -> SU traffic of a real frame (tapped from the rtl
 * pipeline's ps_su FIFO), replayed by hdl/lockstep.h into one SU with free
 * outputs (SG and PS pop every cycle). Both projection modes, each at the
 * default configuration: exact (model e16), then affine (model d16).
 *
 *   bench_hdl [REPEATS] [SCENE] [SIZE]     defaults: 5 teapot 512
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "camera.h"
#include "engine.h"
#include "lockstep.h"
#include "pipeline.h"
#include "scene.h"
#include "su_hdl.h"

typedef struct cap {
    rtl_piece_t *v;
    size_t n, cap;
    uint64_t seen;
    rtl_config_t cfg;
    su_consts_t k;
    int bad;
} cap_t;

static void cap_begin(void *ctx, const rtl_pipe_t *p)
{
    cap_t *c = ctx;
    c->cfg = p->su.cfg;
    c->k = p->su.k;
}

static void cap_step(void *ctx, const rtl_pipe_t *p, uint64_t cycles)
{
    (void)cycles;
    cap_t *c = ctx;
    const fifo_t *f = &p->fifo[F_PS_SU];
    if (f->pushes == c->seen)
        return;
    c->seen = f->pushes;
    if (c->n == c->cap) {
        size_t nc = c->cap ? 2 * c->cap : 4096;
        rtl_piece_t *nv = realloc(c->v, nc * sizeof *nv);
        if (!nv) {
            c->bad = 1;
            return;
        }
        c->v = nv;
        c->cap = nc;
    }
    memcpy(&c->v[c->n++], f->buf + (size_t)((f->head + f->count - 1) % f->depth) * f->elem, sizeof(rtl_piece_t));
}

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + (double)t.tv_nsec * 1e-9;
}

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* One projection mode: capture the frame's stream, time both sides. */
static int run_mode(rtl_projection_t proj, int reps, const char *name, int size, const scene_t *sp, const view_t *vp)
{
    int rc = 1;
    camera_t cam;
    screen_scene_t ss;
    framebuffer_t fb;
    cap_t c;
    memset(&c, 0, sizeof c);
    memset(&ss, 0, sizeof ss);
    memset(&fb, 0, sizeof fb);
    if (camera_init(&cam, vp, NULL) || camera_project_scene(&cam, sp, &ss, NULL) || fb_alloc(&fb, size, size))
        goto fail;
    rtl_observer_t ob = {cap_begin, cap_step, NULL, &c};
    rtl_config_t hw;
    rtl_config_default(&hw);
    hw.su_projection = proj;
    render_opts_t o;
    render_opts_default(&o);
    o.hw = &hw;
    o.projection = proj;
    o.observers[0] = &ob;
    engine_stats_t st;
    memset(&st, 0, sizeof st);
    if (engine_rtl.render(&ss, &cam, &o, &fb, &st, NULL) || c.bad) {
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
        double t0 = now_s();
        cyc_c = ls_run_one(0, m, &c.cfg, &c.k, c.v, c.n, &lo);
        double t1 = now_s();
        cyc_h = ls_run_one(1, m, &c.cfg, &c.k, c.v, c.n, &lo);
        double t2 = now_s();
        tc[r] = t1 - t0;
        th[r] = t2 - t1;
    }
    if (!cyc_c || cyc_c != cyc_h) {
        fprintf(stderr, "bench_hdl: the two sides simulated different cycle counts (%llu, %llu)\n",
                (unsigned long long)cyc_c, (unsigned long long)cyc_h);
        goto fail;
    }
    qsort(tc, (size_t)reps, sizeof *tc, cmp_d);
    qsort(th, (size_t)reps, sizeof *th, cmp_d);
    double mc = tc[reps / 2], mh = th[reps / 2];
    printf("%s %s %d: %zu pieces in, %llu SU cycles; C model %.3f s (%.2f M cycles/s), Verilated RTL (model %s) %.3f s "
           "(%.3f M cycles/s); RTL / C time ratio %.1f\n",
           proj == RTL_PROJ_EXACT ? "exact" : "affine", name, size, c.n, (unsigned long long)cyc_c, mc, (double)cyc_c / mc / 1e6, m->name, mh,
           (double)cyc_h / mh / 1e6, mh / mc);
    rc = 0;
fail:
    free(c.v);
    fb_free(&fb);
    screen_scene_free(&ss);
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
    scene_t s;
    if (scene_builtin(name, &s)) {
        fprintf(stderr, "bench_hdl: no scene %s\n", name);
        return 1;
    }
    view_t v = {0};
    v.width = v.height = size;
    camera_default_view(&s, &v);
    /* the default mode (exact, model e16), then the paper's (affine, model d16) */
    int rc = run_mode(RTL_PROJ_EXACT, reps, name, size, &s, &v) | run_mode(RTL_PROJ_AFFINE, reps, name, size, &s, &v);
    scene_free(&s);
    return rc;
}
