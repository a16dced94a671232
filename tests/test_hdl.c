/* test_hdl.c - the RTL SU (hdl/su.sv, Verilated) in lockstep with the C
 * model (rtl_model/su.c), cycle by cycle (hdl/lockstep.h compares every
 * message, handshake, register and counter on every cycle).
 *
 * Inputs:
 *  - real frames: the PS -> SU stream of real rtl renders (the tea set at
 *    several views and sizes, tapped from the pipeline's ps_su FIFO by an
 *    observer), replayed into both SUs; with model d16 (the default
 *    configuration) and with models a5 and a48 at their own formats;
 *  - random pieces with corner cases: values at the formats' ends (saturation
 *    and wrap-around in the split), tolerance 0 (subdivision to the depth cap,
 *    the stack deeper than its on-chip part: spill and fill), pieces near the
 *    frame's edges and the scan line (cull, return), back-facing nets (with
 *    su.cull_backfaces), a full output FIFO (random back-pressure), every
 *    rounding mode and overflow policy, several FIFO depths, memory timings,
 *    shade cycles and shading models, on every model (three adders settings
 *    and format sets).
 * Both projection modes: affine (models d16, a5, a48) and exact (e16, e5,
 * e48: homogeneous pieces, the exact TEST, PROJECT's quotients).
 * The run fails on the first difference. At least 100,000 pieces of real
 * frames are required in each mode (the counts are printed).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "engine.h"
#include "fixture.h"
#include "lockstep.h"
#include "pipeline.h"
#include "su_hdl.h"
#include "su_capture.h"
#include "testrng.h"

static int failures;

static uint64_t rs = 0x9E3779B97F4A7C15ull;
static uint64_t rnd64(void) { return test_rng64(&rs); }
static int64_t rnd_range(int64_t lo, int64_t hi) { return lo + (int64_t)(rnd64() % (uint64_t)(hi - lo + 1)); }
static double rnd_unit(void) { return test_rng_unit(&rs); }

static const su_hdl_model_t *model(const char *name)
{
    for (int i = 0; i < su_hdl_n_models; i++)
        if (!strcmp(su_hdl_models[i].name, name))
            return &su_hdl_models[i];
    return NULL;
}

/* The configuration of model m at w x h: defaults, with m's structural keys. */
static void model_cfg(const su_hdl_model_t *m, int w, int h, rtl_config_t *c)
{
    rtl_config_default(c);
    c->su_projection = m->exact ? RTL_PROJ_EXACT : RTL_PROJ_AFFINE;
    if (m->exact) {
        c->h.frac_bits = (uint8_t)(m->h_bits - 1);
        c->su_multipliers = m->multipliers;
    }
    c->width = w;
    c->height = h;
    c->su_adders = m->adders;
    c->xy.int_bits = (uint8_t)m->xy_int;
    c->xy.frac_bits = (uint8_t)m->xy_frac;
    c->z.frac_bits = (uint8_t)m->z_bits;
    c->w.int_bits = (uint8_t)m->w_int;
    c->w.frac_bits = (uint8_t)m->w_frac;
    c->a.frac_bits = (uint8_t)m->attr_bits;
    c->shade_normal_bits = m->normal_bits;
    c->su_stack_depth = m->stack_depth;
}

static int check(const char *what, const su_hdl_model_t *m, const rtl_config_t *cfg, const su_consts_t *k,
                 const rtl_piece_t *s, size_t n, const ls_opts_t *o, ls_result_t *r)
{
    int rc = ls_run(m, cfg, k, s, n, o, r);
    if (rc) {
        failures++;
        printf("FAIL %s (model %s, rounding %d, overflow %d, split_form %d, div_cycles %d): at cycle %llu: %s\n",
               what, m->name, (int)cfg->su_rounding, (int)cfg->overflow, (int)cfg->su_split_form,
               cfg->su_div_cycles, (unsigned long long)r->mismatch_cycle, r->why);
    }
    return rc;
}

/* ---- real frames: the ps_su stream of a render ---- */

/* Renders scene at w x h (eye from over when not NULL) with hw and captures the stream. */
static int capture(const char *scene, int w, int h, const view_t *over, const rtl_config_t *hw, su_capture_t *c)
{
    fixture_t fx;
    fixture_setup_ex(&fx, scene, w, h, &fixture_light, over);
    rtl_observer_t ob = su_capture_observer(c);
    render_opts_t o;
    fixture_opts(&o, hw, 0, &ob, NULL);
    framebuffer_t fb;
    engine_stats_t st;
    int rc = fixture_render_opts(&fx, &engine_rtl, &o, &fb, &st);
    fb_free(&fb);
    fixture_teardown(&fx);
    return rc == PL_OK && !c->bad ? 0 : -1;
}

static uint64_t real_pieces, real_pieces_exact;

static void real_frames(const char *mname, int sizes_n, const int *sizes)
{
    const su_hdl_model_t *m = model(mname);
    if (!m) {
        printf("FAIL model %s not built\n", mname);
        failures++;
        return;
    }
    static const char *const scenes[] = {"teapot", "teacup", "teaspoon"};
    /* three views: the default, from higher up and to the side, close */
    view_t views[3];
    int nviews = 3;
    for (int si = 0; si < 3; si++)
        for (int zi = 0; zi < sizes_n; zi++)
            for (int vi = 0; vi < nviews; vi++) {
                int w = sizes[zi], h = sizes[zi];
                fixture_t fx;
                fixture_setup(&fx, scenes[si], w, h);
                views[0] = fx.view;
                views[1] = fx.view;
                views[1].eye = v3_add(fx.view.look_at, v3_scale(v3_sub(fx.view.eye, fx.view.look_at), 0.8));
                views[1].eye.x += 4.0;
                views[1].eye.z += 3.0;
                views[2] = fx.view;
                views[2].eye = v3_add(fx.view.look_at, v3_scale(v3_sub(fx.view.eye, fx.view.look_at), 0.55));
                fixture_teardown(&fx);
                rtl_config_t hw;
                model_cfg(m, w, h, &hw);
                hw.su_cull_backfaces = vi == 1;
                hw.su_rounding = (fx_round_t)((si + zi + vi) % 3);
                if (m->exact) { /* the divider's speed, and the other split form on one view */
                    hw.su_div_cycles = 1 + (si + vi) % 3;
                    hw.su_split_form = si == 1 && vi == 0 ? RTL_SPLIT_HALVES : RTL_SPLIT_PAPER;
                }
                su_capture_t c;
                memset(&c, 0, sizeof c);
                if (capture(scenes[si], w, h, vi ? &views[vi] : NULL, &hw, &c)) {
                    printf("FAIL capture %s %dx%d view %d\n", scenes[si], w, h, vi);
                    failures++;
                    free(c.v);
                    continue;
                }
                ls_opts_t o = {1.0, 1.0, 1, 400000000ull};
                if (vi == 2) { /* back-pressure from SG and PS */
                    o.p_sg = 0.3;
                    o.p_ps = 0.5;
                    o.seed = 7u + (uint64_t)si;
                }
                ls_result_t r;
                char what[128];
                snprintf(what, sizeof what, "real %s %dx%d view %d", scenes[si], w, h, vi);
                if (!check(what, m, &c.cfg, &c.k, c.v, c.n, &o, &r)) {
                    real_pieces += r.pieces;
                    if (m->exact)
                        real_pieces_exact += r.pieces;
                    printf("ok   %-34s model %-3s %7zu in, %7llu pieces tested, %6llu quads, %5llu returned, "
                           "%4llu spills, %9llu cycles\n",
                           what, m->name, c.n, (unsigned long long)r.pieces, (unsigned long long)r.quads,
                           (unsigned long long)r.returned, (unsigned long long)r.spills,
                           (unsigned long long)r.cycles);
                }
                free(c.v);
            }
}

/* ---- random pieces ---- */

static fx_t pick(const fx_fmt_t *f, int extreme, double v)
{
    if (extreme) {
        switch (rnd64() % 6) {
        case 0: return fx_min(f);
        case 1: return fx_max(f);
        case 2: return fx_min(f) + 1;
        case 3: return fx_max(f) - 1;
        case 4: return rnd_range(fx_min(f), fx_max(f));
        default: break;
        }
    }
    fx_t x = (fx_t)llround(ldexp(v, f->frac_bits));
    return x < fx_min(f) ? fx_min(f) : x > fx_max(f) ? fx_max(f) : x;
}

/* su.projection = exact: the piece's homogeneous form, X = x H, Y = y H, with
 * H varying over the net (perspective) around a random depth, n' below the
 * nearest H; with extreme, values at the formats' ends (H = 0 included). */
static void homogenise(const rtl_config_t *c, int extreme, rtl_piece_t *p)
{
    double hb = 0.15 + 1.7 * rnd_unit(), slope = (rnd_unit() - 0.5) * 0.6, hmin = 4.0;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            double u = i / 3.0, v = j / 3.0;
            double h = hb * (1.0 + slope * (u - v) + 0.2 * slope * u * v) + 0.01 * rnd_unit();
            fx_t H = pick(&c->h, extreme, h);
            double hr = ldexp((double)H, -(int)c->h.frac_bits);
            hmin = hr < hmin ? hr : hmin;
            double x = ldexp((double)p->p[i][j][C_X], -(int)c->xy.frac_bits);
            double y = ldexp((double)p->p[i][j][C_Y], -(int)c->xy.frac_bits);
            p->p[i][j][C_X] = pick(&c->xy, extreme, x * hr);
            p->p[i][j][C_Y] = pick(&c->xy, extreme, y * hr);
            p->p[i][j][C_Z] = H;
        }
    p->hn = extreme && rnd64() % 2 ? rnd_range(0, fx_max(&c->h)) : pick(&c->h, 0, hmin * 0.9 * rnd_unit());
}

/* A piece around scan line `line` of a w x h frame: a bent grid, a net folded
 * back (back-facing), or values at the formats' ends. */
static void random_piece(const rtl_config_t *c, int line, int max_depth, rtl_piece_t *p)
{
    memset(p, 0, sizeof *p);
    int kind = (int)(rnd64() % 8);
    int extreme = kind == 0;
    double size = ldexp(1.0, (int)rnd_range(0, 7)) * (0.5 + rnd_unit());
    double x0 = rnd_unit() * (c->width + 2 * size) - size, y0 = line - size * rnd_unit() * 1.2;
    double bow = (rnd_unit() - 0.5) * size * (kind == 1 ? 0.0 : 0.8);
    int flip = kind == 2; /* mirrored in x: back-facing where the default faces the eye */
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            double u = i / 3.0, v = j / 3.0;
            double x = x0 + size * (flip ? 1.0 - u : u) + bow * (j == 1 || j == 2) + (rnd_unit() - 0.5) * 0.3;
            double y = y0 + size * v + bow * (i == 1 || i == 2) * 0.5;
            double z = 0.5 + 0.2 * u - 0.1 * v + 0.02 * rnd_unit();
            p->p[i][j][C_X] = pick(&c->xy, extreme, x);
            p->p[i][j][C_Y] = pick(&c->xy, extreme, y);
            p->p[i][j][C_Z] = pick(&c->z, extreme, z);
            p->p[i][j][C_WX] = pick(&c->w, extreme, (u - 0.5) * 2.0 + 0.1 * rnd_unit());
            p->p[i][j][C_WY] = pick(&c->w, extreme, (v - 0.5) * 2.0);
            p->p[i][j][C_WZ] = pick(&c->w, extreme, 0.3 * (u * v) - 0.1);
        }
    p->kind = K_ITEM;
    /* A net that never gets flat (values at the formats' ends, or z
     * tolerance 0 with a z that is not bilinear) starts a few levels under
     * the cap: each level on the scan line doubles the pieces along it every
     * second split. */
    int stiff = extreme || rnd64() % 3 == 0;
    int d0 = stiff ? max_depth - (int)rnd_range(-2, 7) : rnd64() % 4 == 0 ? (int)rnd_range(0, max_depth + 2)
                                                                         : (int)rnd_range(0, 3);
    p->depth = (uint8_t)(d0 < 0 ? 0 : d0);
    p->ztol = stiff ? 0 : fx_max(&c->z) >> rnd_range(3, 12);
    p->line = (int32_t)rnd_range(-5, 5);
    p->pid = (uint32_t)rnd64();
    p->u0 = (uint32_t)rnd64();
    p->v0 = (uint32_t)rnd64();
    p->ul = (uint8_t)rnd64();
    p->vl = (uint8_t)rnd64();
    if (c->su_projection == RTL_PROJ_EXACT)
        homogenise(c, extreme, p);
}

static void random_runs(const char *mname, int runs, uint64_t *pieces_out)
{
    const su_hdl_model_t *m = model(mname);
    if (!m) {
        printf("FAIL model %s not built\n", mname);
        failures++;
        return;
    }
    uint64_t pieces = 0, spills = 0, ovf = 0, depth_hits = 0, back = 0, cycles = 0, full = 0;
    for (int run = 0; run < runs; run++) {
        rtl_config_t c;
        model_cfg(m, (int)rnd_range(16, 700), (int)rnd_range(16, 500), &c);
        c.su_rounding = (fx_round_t)(run % 3);
        c.overflow = (fx_overflow_t)((run / 3) % 2);
        c.su_cull_backfaces = (run / 6) % 2;
        c.su_split_form = run % 7 == 3 ? RTL_SPLIT_HALVES : RTL_SPLIT_PAPER;
        /* Tolerance 0 subdivides every piece on the scan line to the depth
         * cap (2^(depth/2) pieces along the line): a low cap then; with a
         * tolerance any cap up to 48 (the stack then goes deepest). */
        c.su_flatness_px = rnd64() % 4 == 0 ? 0.0 : 0.05 + rnd_unit() * 2.0;
        c.su_max_depth = (int)(c.su_flatness_px == 0.0 ? rnd_range(1, 12) : rnd_range(1, 48));
        /* every fourth run: tolerance 0 to a depth just beyond the on-chip
         * stack, with few pieces, so it spills on every model */
        int deep = run % 4 == 1;
        if (deep) {
            c.su_flatness_px = 0.0;
            c.su_max_depth = m->stack_depth + (int)rnd_range(3, 8);
        }
        c.su_shade_cycles = (int)rnd_range(1, 6);
        if (m->exact) { /* PROJECT beyond SHADE, or within it (no PROJECT phase) */
            c.su_div_cycles = (int)rnd_range(1, 5);
            if (run % 5 == 0) {
                c.su_div_cycles = 1;
                c.su_shade_cycles = (int)rnd_range(7, 10);
            }
        }
        c.shade_model = (int)(rnd64() % 3);
        c.fifo_ps_su = (int)rnd_range(1, 4);
        c.fifo_su_sg = (int)rnd_range(1, 4);
        c.fifo_su_ps = (int)rnd_range(1, 4);
        c.mem_latency = (int)rnd_range(0, 60);
        c.mem_bus_bytes = 1 << rnd_range(0, 4);
        c.mem_burst = (int)rnd_range(1, 16);
        su_consts_t k;
        memset(&k, 0, sizeof k);
        double l[3] = {rnd_unit() - 0.5, rnd_unit() - 0.5, rnd_unit()}, ln = sqrt(l[0] * l[0] + l[1] * l[1] + l[2] * l[2]);
        for (int q = 0; q < 3; q++) {
            k.light[q] = (fx_t)lrint(l[q] / ln * 32768.0);
            k.eye[q] = pick(&c.w, 0, (rnd_unit() - 0.5) * 8.0);
        }
        k.refl = pick(&c.a, 0, rnd_unit());
        /* lines 0 .. nl - 1, a few pieces each, then EOL */
        int nl = deep ? 2 : (int)rnd_range(3, 12);
        size_t cap = (size_t)nl * 12 + 1, n = 0;
        rtl_piece_t *s = calloc(cap, sizeof *s);
        if (!s) {
            failures++;
            return;
        }
        int line0 = deep ? 0 : (int)rnd_range(0, c.height / 2);
        for (int L = 0; L < nl; L++) {
            int np = deep ? 1 : (int)rnd_range(0, 10);
            for (int q = 0; q < np; q++) {
                random_piece(&c, line0 + L, c.su_max_depth, &s[n]);
                /* corner (0,0) exactly at x = 1/2 px and on the scan line's
                 * centre, x and y falling along u and v (exactly bilinear),
                 * z rough with tolerance 0: every low half keeps that corner
                 * and splits again, every high half is culled when popped, so
                 * the stack holds one entry per level, to the cap */
                if (deep && !m->exact) {
                    fx_t e = fx_one(&c.xy) / 16;
                    for (int i = 0; i < 4; i++)
                        for (int j = 0; j < 4; j++) {
                            s[n].p[i][j][C_X] = fx_one(&c.xy) / 2 - (fx_t)(i * 3 + j) * e;
                            s[n].p[i][j][C_Y] = (fx_t)(line0 + L) * fx_one(&c.xy) + fx_one(&c.xy) / 2 -
                                                (fx_t)(j * 3 + i) * e;
                            s[n].p[i][j][C_Z] = pick(&c.z, 0, 0.5 + 0.3 * (rnd_unit() - 0.5));
                        }
                    s[n].depth = 0;
                    s[n].ztol = 0;
                } else if (deep) {
                    /* the same in homogeneous form: x = X/H exactly as above,
                     * H rough (the z test fails with tolerance 0), each H a
                     * multiple of 2^(fh + 1 - fx) so that X00 = H00 / 2 is exact */
                    unsigned fh = c.h.frac_bits, fxb = c.xy.frac_bits;
                    fx_t step = fh + 1 > fxb ? (fx_t)1 << (fh + 1 - fxb) : 1;
                    fx_t e = fx_one(&c.xy) / 16;
                    for (int i = 0; i < 4; i++)
                        for (int j = 0; j < 4; j++) {
                            fx_t H = pick(&c.h, 0, 0.5 + 0.2 * (rnd_unit() - 0.5)) / step * step;
                            fx_t x = fx_one(&c.xy) / 2 - (fx_t)(i * 3 + j) * e;
                            fx_t y = (fx_t)(line0 + L) * fx_one(&c.xy) + fx_one(&c.xy) / 2 - (fx_t)(j * 3 + i) * e;
                            /* X = x H in xy units: x (fx) times H (fh), exact for the corner */
                            s[n].p[i][j][C_X] = fx_shr(x * H, fh, FX_TRUNC);
                            s[n].p[i][j][C_Y] = fx_shr(y * H, fh, FX_TRUNC);
                            s[n].p[i][j][C_Z] = H;
                        }
                    s[n].hn = s[n].p[0][0][C_Z] / 4;
                    s[n].depth = 0;
                    s[n].ztol = 0;
                }
                n++;
            }
            s[n].kind = K_EOL;
            s[n].line = line0 + L;
            n++;
        }
        /* The SU starts at line 0: the first EOLs bring it to line0 quickly. */
        ls_opts_t o = {run % 4 == 3 ? 1.0 : 0.05 + 0.9 * rnd_unit(), 0.1 + 0.9 * rnd_unit(), rnd64() | 1u,
                       200000000ull};
        ls_result_t r;
        char what[64];
        snprintf(what, sizeof what, "random run %d", run);
        if (check(what, m, &c, &k, s, n, &o, &r)) {
            free(s);
            return; /* the first difference is enough */
        }
        if (getenv("PL_HDL_VERBOSE"))
            printf("     run %d (max_depth %d, stack_max %llu): %llu pieces, %llu cycles, %llu spills, %llu ovf, %llu depth hits\n", run, c.su_max_depth, (unsigned long long)r.stack_max,
                   (unsigned long long)r.pieces, (unsigned long long)r.cycles, (unsigned long long)r.spills,
                   (unsigned long long)r.ovf, (unsigned long long)r.depth_hits);
        pieces += r.pieces;
        spills += r.spills;
        ovf += r.ovf;
        depth_hits += r.depth_hits;
        back += r.backface;
        cycles += r.cycles;
        full += r.sg_full_cycles;
        free(s);
    }
    printf("ok   random, model %-3s: %d runs, %llu pieces tested, %llu spills, %llu overflows, %llu depth-limit hits, "
           "%llu back-facing, %llu cycles with su_sg full, %llu cycles\n",
           m->name, runs, (unsigned long long)pieces, (unsigned long long)spills, (unsigned long long)ovf,
           (unsigned long long)depth_hits, (unsigned long long)back, (unsigned long long)full,
           (unsigned long long)cycles);
    /* the corner cases must have happened, or this bench tests less than it says */
    if (!spills || !ovf || !depth_hits || !back || !full) {
        printf("FAIL random, model %s: a corner case never occurred\n", m->name);
        failures++;
    }
    *pieces_out += pieces;
}

int main(int argc, char **argv)
{
    int quick = argc > 1 && !strcmp(argv[1], "--quick");
    setvbuf(stdout, NULL, _IOLBF, 0);
    if (!su_hdl_available()) {
        printf("FAIL this build has no Verilated SU (install verilator: scripts/setup.sh)\n");
        return 1;
    }
    uint64_t rnd_pieces = 0;
    const char *only = getenv("PL_HDL_ONLY"); /* a development aid: one model's random runs */
    if (only) {
        random_runs(only, 32, &rnd_pieces);
        printf("%llu random pieces, %d failure(s)\n", (unsigned long long)rnd_pieces, failures);
        return failures ? 1 : 0;
    }
    /* su.projection = affine (the paper's datapath) */
    random_runs("a5", quick ? 16 : 32, &rnd_pieces);
    random_runs("a48", quick ? 16 : 32, &rnd_pieces);
    random_runs("d16", quick ? 8 : 16, &rnd_pieces);
    /* su.projection = exact (the default) */
    random_runs("e5", quick ? 16 : 32, &rnd_pieces);
    random_runs("e48", quick ? 8 : 24, &rnd_pieces);
    if (!quick)
        random_runs("e16", 12, &rnd_pieces);
    if (!failures) {
        static const int s_d16[] = {256}, s_a5[] = {256, 384}, s_a48[] = {192}, s_e16[] = {256, 384}, s_e5[] = {256, 384};
        if (!quick)
            real_frames("d16", 1, s_d16);
        real_frames("a5", quick ? 1 : 2, s_a5);
        if (!quick)
            real_frames("a48", 1, s_a48);
        if (!quick)
            real_frames("e16", 2, s_e16);
        real_frames("e5", quick ? 1 : 2, s_e5);
    }
    printf("%llu pieces of real frames (%llu of them exact), %llu random pieces, %d failure(s)\n",
           (unsigned long long)real_pieces, (unsigned long long)real_pieces_exact,
           (unsigned long long)rnd_pieces, failures);
    if (!quick && (real_pieces - real_pieces_exact < 100000 || real_pieces_exact < 100000)) {
        printf("FAIL fewer than 100,000 pieces of real frames in a projection mode\n");
        failures++;
    }
    return failures ? 1 : 0;
}
