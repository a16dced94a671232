/* test_su.c - test benches of the subdivision unit (rtl_model/su.c).
 *
 *  - datapath: the split bit-exact against a second typing of its network in
 *    128 bits, and within the derived error intervals of the exact rational
 *    de Casteljau (a different formulation, which can disagree)
 *    of the same rounding rules; convergence to the exact de Casteljau within a
 *    derived bound; the flatness test and split direction; the TEST add count;
 *    corner shading against a double computation on the teapot;
 *  - block: su wired to real FIFOs (depth 2) and a mem_t, ticked cycle by
 *    cycle: piece accounting, EOL order, golden cycle counts, back-pressure,
 *    stack spill / fill traffic, the depth limit.
 */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pl_test.h"
#include "engine_float.h"
#include "scene.h"
#include "su.h"
#include "testrng.h"

__extension__ typedef __int128 i128;

/* ---- helpers ---- */

static uint64_t rng_state = 0x2545F4914F6CDD1Dull;
static uint64_t rnd64(void) { return test_rng64(&rng_state); }
static int rnd_int(int lo, int hi) { return lo + (int)(rnd64() % (uint64_t)(hi - lo + 1)); }
/* uniform in [lo, hi] of the format */
static fx_t rnd_in(const fx_fmt_t *f)
{
    uint64_t span = (uint64_t)(fx_max(f) - fx_min(f)) + 1;
    return fx_min(f) + (fx_t)(rnd64() % span);
}

/* The design defaults at 64 x 64, with no surface colour (SU does not shade with it). */
static void cfg_default(rtl_config_t *c)
{
    rtl_config_default(c);
    c->su_projection = RTL_PROJ_AFFINE; /* the paper's mode: these values */
    c->width = 64;
    c->height = 64;
    c->colour[0] = c->colour[1] = c->colour[2] = 0;
}

static uint32_t cdiv(uint32_t a, uint32_t b) { return (a + b - 1) / b; }

/* A piece over the index grid: x = x0 + dx i + bowx b(j), y = y0 + dy j +
 * bowy b(i) with b = {0, 1, 1, 0} (bowy bends the u-curves in y, bowx the
 * v-curves in x); z and the world components vary smoothly. */
static void make_piece(rtl_piece_t *p, const rtl_config_t *c, double x0, double dx, double y0, double dy,
                       double bowx, double bowy)
{
    memset(p, 0, sizeof *p);
    p->kind = K_ITEM;
    p->ztol = fx_from_double(0.002, &c->z, c->overflow, NULL);
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            double bi = (i == 1 || i == 2), bj = (j == 1 || j == 2);
            double x = x0 + dx * i + bowx * bj, y = y0 + dy * j + bowy * bi;
            p->p[i][j][C_X] = fx_from_double(x, &c->xy, c->overflow, NULL);
            p->p[i][j][C_Y] = fx_from_double(y, &c->xy, c->overflow, NULL);
            p->p[i][j][C_Z] = fx_from_double(0.5 + 0.01 * (i + j), &c->z, c->overflow, NULL);
            p->p[i][j][C_WX] = fx_from_double(x / 32.0 - 1.0, &c->w, c->overflow, NULL);
            p->p[i][j][C_WY] = fx_from_double(y / 32.0, &c->w, c->overflow, NULL);
            p->p[i][j][C_WZ] = fx_from_double(0.3 * (bi + bj) * (bowx + bowy) / 8.0, &c->w, c->overflow, NULL);
        }
}

static void consts_default(su_consts_t *k)
{
    double l[3] = {-0.5, -1.0, 1.0}, n = sqrt(1.0 + 1.0 + 0.25);
    for (int c = 0; c < 3; c++)
        k->light[c] = (fx_t)llround(l[c] / n * 32768.0);
    const fx_fmt_t w = {3, 20, 1};
    k->eye[0] = fx_from_double(0.5, &w, FX_SATURATE, NULL);
    k->eye[1] = fx_from_double(-2.0, &w, FX_SATURATE, NULL);
    k->eye[2] = fx_from_double(3.0, &w, FX_SATURATE, NULL);
    k->refl = (fx_t)(0.8 * 4096.0);
}

/* ---- the block bench ---- */

#define BENCH_MAXQ 20000
#define BENCH_MAXB 20000

typedef struct bench {
    rtl_config_t cfg;
    su_t su;
    fifo_t in, osg, ops;
    rtl_piece_t in_buf[2], ops_buf[2];
    rtl_quad_t osg_buf[2];
    mem_t mem;
    const rtl_piece_t *feed;
    int nfeed, fed, eol_fed;
    rtl_quad_t q[BENCH_MAXQ];
    int nq, sg_eol, sg_eol_after; /* quads received, EOLs received, quads before the EOL */
    rtl_piece_t back[BENCH_MAXB];
    int nb, ps_eol, ps_eol_after, ps_eol_line, sg_eol_line;
    int hold_sg, hold_ps; /* do not drain that FIFO */
    uint64_t ticks;
} bench_t;

static bench_t *bench_new(const rtl_config_t *cfg, const rtl_piece_t *feed, int nfeed)
{
    bench_t *b = calloc(1, sizeof *b);
    assert_non_null(b);
    b->cfg = *cfg;
    fifo_init(&b->in, "ps_su", b->in_buf, sizeof(rtl_piece_t), 2);
    fifo_init(&b->ops, "su_ps", b->ops_buf, sizeof(rtl_piece_t), 2);
    fifo_init(&b->osg, "su_sg", b->osg_buf, sizeof(rtl_quad_t), 2);
    mem_init(&b->mem, cfg->mem_bus_bytes, cfg->mem_latency, cfg->mem_burst);
    assert_int_equal(su_init(&b->su, &b->cfg, &b->in, &b->osg, &b->ops, &b->mem), 0);
    consts_default(&b->su.k);
    b->feed = feed;
    b->nfeed = nfeed;
    return b;
}

/* One clock, consumers before producers: the bench drains the SU's outputs,
 * the SU ticks, the bench feeds the SU's input, the memory ticks. */
static void bench_cycle(bench_t *b)
{
    if (!b->hold_sg && fifo_valid(&b->osg)) {
        rtl_quad_t q;
        fifo_pop(&b->osg, &q);
        if (q.kind == K_EOL) {
            b->sg_eol++;
            b->sg_eol_after = b->nq;
            b->sg_eol_line = q.line;
        } else {
            assert_int_equal(b->sg_eol, 0); /* nothing after the EOL */
            assert_true(b->nq < BENCH_MAXQ);
            b->q[b->nq++] = q;
        }
    }
    if (!b->hold_ps && fifo_valid(&b->ops)) {
        rtl_piece_t p;
        fifo_pop(&b->ops, &p);
        if (p.kind == K_EOL) {
            b->ps_eol++;
            b->ps_eol_after = b->nb;
            b->ps_eol_line = p.line;
            assert_int_equal(b->sg_eol, 1); /* out_sg first, then out_ps */
        } else {
            assert_int_equal(b->ps_eol, 0);
            assert_true(b->nb < BENCH_MAXB);
            b->back[b->nb++] = p;
        }
    }
    su_tick(&b->su);
    if (fifo_ready(&b->in)) {
        if (b->fed < b->nfeed) {
            fifo_push(&b->in, &b->feed[b->fed++]);
        } else if (!b->eol_fed) {
            rtl_piece_t e;
            memset(&e, 0, sizeof e);
            e.kind = K_EOL;
            e.line = 0;
            fifo_push(&b->in, &e);
            b->eol_fed = 1;
        }
    }
    mem_tick(&b->mem);
    b->ticks++;
    /* invariants every cycle */
    const su_t *s = &b->su;
    assert_true(s->spilled >= 0 && s->spilled <= s->sp && s->sp < SU_STACK_MAX);
    assert_true(s->sp - s->spilled <= s->cfg.su_stack_depth);
    const unit_stats_t *u = &s->st.u;
    assert_true(u->busy + u->stall_in + u->stall_out + u->idle == b->ticks);
}

static void bench_run(bench_t *b, uint64_t max_ticks)
{
    while (!b->ps_eol && b->ticks < max_ticks)
        bench_cycle(b);
    assert_int_equal(b->ps_eol, 1);
}

/* The checks every finished run must pass. */
static void bench_check(const bench_t *b)
{
    const su_stats_t *st = &b->su.st;
    uint32_t A = (uint32_t)b->cfg.su_adders, T = cdiv(su_test_adds(), A), S = cdiv(144, A);
    uint32_t sc = (uint32_t)b->cfg.su_shade_cycles;
    /* every piece accounted for: each split takes one and makes two */
    assert_int_equal((uint64_t)b->nfeed + st->splits, st->flat + st->culled + st->returned);
    assert_int_equal(st->quads_out, st->flat);
    assert_int_equal(st->corners_shaded, 4 * st->flat);
    assert_int_equal((uint64_t)b->nq, st->quads_out);
    assert_int_equal((uint64_t)b->nb, st->returned);
    assert_int_equal(b->sg_eol_after, b->nq); /* EOL after all quads */
    assert_int_equal(b->ps_eol_after, b->nb);
    assert_int_equal(b->sg_eol, 1);
    assert_int_equal(b->sg_eol_line, 0);
    assert_int_equal(b->ps_eol_line, 0);
    assert_int_equal(st->eol, 1);
    assert_int_equal(b->su.line, 1);
    assert_int_equal(b->su.sp, 0);
    assert_int_equal(st->fills, st->spills);
    /* adds: counted by the datapath as it works, against the constant */
    uint64_t tests = st->splits + st->flat + st->culled + st->returned;
    assert_int_equal(st->adds, tests * su_test_adds() + st->splits * 144);
    assert_int_equal(st->shifts, st->splits * 144);
    /* golden busy cycles: TEST T, SPLIT S, SHADE 4 sc, each transfer 1, EOL 3 */
    uint64_t busy = st->splits * (T + S) + st->flat * (T + 4 * sc + 1) + st->culled * T + st->returned * (T + 1) +
                    st->eol * 3;
    assert_int_equal(st->u.busy, busy);
    const unit_stats_t *u = &st->u;
    assert_int_equal(u->busy + u->stall_in + u->stall_out + u->idle, b->ticks);
    for (int k = 0; k < b->nq; k++) {
        assert_int_equal(b->q[k].kind, K_ITEM);
        assert_int_equal(b->q[k].line, 0);
        for (int c = 0; c < 4; c++)
            assert_true(b->q[k].a[c] >= 0 && b->q[k].a[c] <= fx_one(&b->cfg.a));
    }
}

/* ---- TEST adds: derived independently from the operation list ---- */

static int popcount4(unsigned w) { return (int)(w & 1) + (int)((w >> 1) & 1) + (int)((w >> 2) & 1) + (int)((w >> 3) & 1); }

static void test_test_adds(void **state)
{
    (void)state;
    /* bounds: 15 points after the first, 4 compares each; 5 decision compares; 9 ztol */
    uint32_t n = 15 * 4 + 5 + 1;
    /* flatness: per non-corner point and x,y,z: the weighted corner sum (a
     * weight w costs popcount(w) - 1 adds, n terms cost n - 1 to sum), 9 P
     * (1), the subtraction (1), |D| <= T (1). */
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            if ((i == 0 || i == 3) && (j == 0 || j == 3))
                continue;
            unsigned w[4] = {(unsigned)((3 - i) * (3 - j)), (unsigned)(i * (3 - j)), (unsigned)((3 - i) * j),
                             (unsigned)(i * j)};
            int comb = 0, terms = 0;
            for (int t = 0; t < 4; t++)
                if (w[t]) {
                    comb += popcount4(w[t]) - 1;
                    terms++;
                }
            comb += terms - 1;
            assert_int_equal(comb, 3);
            n += 3u * (uint32_t)(comb + (popcount4(9) - 1) + 1 + 1);
        }
    /* direction: u and v, 8 points, x,y,z: 3P (1), chord (2P0 + P3: 1), sub,
     * abs; max of 16 xy and of 8 z values; one final compare. */
    n += 2 * (8 * 3 * ((popcount4(3) - 1) + 1 + 1 + 1) + (16 - 1) + (8 - 1)) + 1;
    assert_int_equal(n, 519);
    assert_int_equal(su_test_adds(), n);
}

/* ---- split: bit-exact against a second typing of the network (the
 * independent check is test_split_exact_rational below) ---- */

/* round(v / 2^k) by the rule r: floor division written with C's truncating
 * division and an explicit remainder / tie test. */
static i128 ref_round(i128 v, int k, fx_round_t r)
{
    i128 d = (i128)1 << k;
    i128 q = v / d, rem = v - q * d;
    if (rem < 0) {
        q -= 1;
        rem += d;
    }
    if (r == FX_TRUNC || rem * 2 < d)
        return q;
    if (rem * 2 > d)
        return q + 1;
    if (r == FX_HALF_UP)
        return q + 1;
    return (q & 1) ? q + 1 : q;
}

static void ref_split_curve(const fx_t p[4], fx_t q[4], fx_t r[4], fx_round_t rnd)
{
    i128 q1 = ref_round((i128)p[0] + p[1], 1, rnd), r2 = ref_round((i128)p[2] + p[3], 1, rnd);
    i128 m = ref_round((i128)p[1] + p[2], 2, rnd);
    i128 q2 = ref_round(q1, 1, rnd) + m, r1 = m + ref_round(r2, 1, rnd);
    i128 q3 = ref_round(q2 + r1, 1, rnd);
    q[0] = p[0], q[1] = (fx_t)q1, q[2] = (fx_t)q2, q[3] = (fx_t)q3;
    r[0] = (fx_t)q3, r[1] = (fx_t)r1, r[2] = (fx_t)r2, r[3] = p[3];
}

static void random_formats(rtl_config_t *c)
{
    cfg_default(c);
    c->xy = (fx_fmt_t){(uint8_t)rnd_int(10, 16), (uint8_t)rnd_int(4, 16), 1};
    c->z = (fx_fmt_t){0, (uint8_t)rnd_int(16, 28), 0};
    c->w = (fx_fmt_t){(uint8_t)rnd_int(2, 6), (uint8_t)rnd_int(8, 20), 1};
}

static void random_piece(rtl_piece_t *p, const rtl_config_t *c)
{
    memset(p, 0, sizeof *p);
    p->kind = K_ITEM;
    p->depth = (uint8_t)rnd_int(0, 30);
    p->line = rnd_int(0, 100);
    p->ztol = rnd_in(&c->z);
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            for (int k = 0; k < RTL_NCOMP; k++)
                p->p[i][j][k] = rnd_in(k <= C_Y ? &c->xy : k == C_Z ? &c->z : &c->w);
}

static void test_split_bitexact(void **state)
{
    (void)state;
    for (int n = 0; n < 3000; n++) {
        rtl_config_t c;
        random_formats(&c);
        rtl_piece_t p, lo, hi;
        random_piece(&p, &c);
        for (int r = FX_TRUNC; r <= FX_HALF_EVEN; r++)
            for (int dir = 0; dir < 2; dir++) {
                su_split_piece(&p, dir, (fx_round_t)r, &lo, &hi);
                assert_int_equal(lo.depth, p.depth + 1);
                assert_int_equal(hi.depth, p.depth + 1);
                assert_int_equal(lo.ztol, p.ztol);
                assert_int_equal(hi.ztol, p.ztol);
                assert_int_equal(lo.kind, K_ITEM);
                for (int t = 0; t < 4; t++)
                    for (int k = 0; k < RTL_NCOMP; k++) {
                        fx_t cv[4], q[4], rr[4];
                        for (int e = 0; e < 4; e++)
                            cv[e] = dir == 0 ? p.p[e][t][k] : p.p[t][e][k];
                        ref_split_curve(cv, q, rr, (fx_round_t)r);
                        for (int e = 0; e < 4; e++) {
                            fx_t gl = dir == 0 ? lo.p[e][t][k] : lo.p[t][e][k];
                            fx_t gh = dir == 0 ? hi.p[e][t][k] : hi.p[t][e][k];
                            if (gl != q[e] || gh != rr[e])
                                fail_msg("piece %d rnd %d dir %d curve %d comp %d point %d: lo %lld/%lld hi %lld/%lld",
                                         n, r, dir, t, k, e, (long long)gl, (long long)q[e], (long long)gh,
                                         (long long)rr[e]);
                        }
                        fx_t sq[4], sr[4];
                        su_split_curve(cv, sq, sr, (fx_round_t)r);
                        assert_memory_equal(sq, q, sizeof q);
                        assert_memory_equal(sr, rr, sizeof rr);
                    }
            }
        /* in place: lo may be the input */
        rtl_piece_t a = p;
        su_split_piece(&a, 1, FX_HALF_UP, &a, &hi);
        su_split_piece(&p, 1, FX_HALF_UP, &lo, &hi);
        assert_memory_equal(&a, &lo, sizeof a);
    }
}

/* ---- split as the block does it: every value fitted (su_split_piece_cfg) ----
 * The model splits without fitting and redoes a piece with fitting only when
 * a value leaves its format; this checks the outcome against a third typing
 * of the network that fits every value as it is formed, in the order of
 * su.h, and counts the values that did not fit. Pieces are random in their
 * formats, some with components pushed to the formats' ends so that sums
 * and rounding leave the range; random formats, rounding, form, overflow. */
static i128 ref_fit(i128 v, const fx_fmt_t *f, fx_overflow_t ovp, uint64_t *n)
{
    i128 lo = fx_min(f), hi = fx_max(f);
    if (v >= lo && v <= hi)
        return v;
    (*n)++;
    if (ovp == FX_SATURATE)
        return v < lo ? lo : hi;
    i128 m = (i128)1 << fx_width(f), u = ((v % m) + m) % m;
    if (f->is_signed && u >= m / 2)
        u -= m;
    return u;
}

static void ref_split_curve_fit(const fx_t p[4], fx_t q[4], fx_t r[4], fx_round_t rnd, int halves, const fx_fmt_t *f,
                                fx_overflow_t ovp, uint64_t *n)
{
    i128 q1 = ref_fit(ref_round((i128)p[0] + p[1], 1, rnd), f, ovp, n);
    i128 r2 = ref_fit(ref_round((i128)p[2] + p[3], 1, rnd), f, ovp, n);
    i128 m, q2, r1;
    if (halves) {
        m = ref_fit(ref_round((i128)p[1] + p[2], 1, rnd), f, ovp, n);
        q2 = ref_fit(ref_round(q1 + m, 1, rnd), f, ovp, n);
        r1 = ref_fit(ref_round(m + r2, 1, rnd), f, ovp, n);
    } else {
        m = ref_fit(ref_round((i128)p[1] + p[2], 2, rnd), f, ovp, n);
        q2 = ref_fit(ref_round(q1, 1, rnd) + m, f, ovp, n);
        r1 = ref_fit(m + ref_round(r2, 1, rnd), f, ovp, n);
    }
    i128 q3 = ref_fit(ref_round(q2 + r1, 1, rnd), f, ovp, n);
    q[0] = p[0], q[1] = (fx_t)q1, q[2] = (fx_t)q2, q[3] = (fx_t)q3;
    r[0] = (fx_t)q3, r[1] = (fx_t)r1, r[2] = (fx_t)r2, r[3] = p[3];
}

static void test_split_fit_random(void **state)
{
    (void)state;
    int n_over = 0, n_clean = 0;
    for (int n = 0; n < 4000; n++) {
        rtl_config_t c;
        random_formats(&c);
        c.su_projection = rnd_int(0, 1) ? RTL_PROJ_EXACT : RTL_PROJ_AFFINE;
        c.su_rounding = (fx_round_t)rnd_int(FX_TRUNC, FX_HALF_EVEN);
        c.su_split_form = rnd_int(0, 1) ? RTL_SPLIT_HALVES : RTL_SPLIT_PAPER;
        c.overflow = rnd_int(0, 1) ? FX_WRAP : FX_SATURATE;
        c.h = (fx_fmt_t){1, (uint8_t)rnd_int(12, 25), 0};
        rtl_piece_t p, lo, hi, a;
        random_piece(&p, &c);
        int exact = c.su_projection == RTL_PROJ_EXACT;
        const fx_fmt_t *fmt[RTL_NCOMP] = {&c.xy, &c.xy, exact ? &c.h : &c.z, &c.w, &c.w, &c.w};
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++)
                for (int k = 0; k < RTL_NCOMP; k++) {
                    p.p[i][j][k] = rnd_in(fmt[k]);
                    if (n % 3 == 0 && rnd_int(0, 3) > 0) /* at the format's top, where rounding overflows */
                        p.p[i][j][k] = fx_max(fmt[k]) - rnd_int(0, 1);
                    else if (n % 3 == 1 && rnd_int(0, 3) == 0) /* at its bottom */
                        p.p[i][j][k] = fx_min(fmt[k]) + rnd_int(0, 1);
                }
        int dir = rnd_int(0, 1);
        uint64_t ovf = 0, ref_ovf = 0;
        su_split_piece_cfg(&p, dir, &c, &lo, &hi, &ovf);
        for (int k = 0; k < RTL_NCOMP; k++)
            for (int t = 0; t < 4; t++) {
                fx_t cv[4], q[4], rr[4];
                for (int e = 0; e < 4; e++)
                    cv[e] = dir == 0 ? p.p[e][t][k] : p.p[t][e][k];
                ref_split_curve_fit(cv, q, rr, c.su_rounding, c.su_split_form == RTL_SPLIT_HALVES, fmt[k], c.overflow,
                                    &ref_ovf);
                for (int e = 0; e < 4; e++) {
                    fx_t gl = dir == 0 ? lo.p[e][t][k] : lo.p[t][e][k];
                    fx_t gh = dir == 0 ? hi.p[e][t][k] : hi.p[t][e][k];
                    if (gl != q[e] || gh != rr[e])
                        fail_msg("piece %d dir %d curve %d comp %d point %d: lo %lld/%lld hi %lld/%lld", n, dir, t, k,
                                 e, (long long)gl, (long long)q[e], (long long)gh, (long long)rr[e]);
                }
            }
        assert_int_equal(ovf, ref_ovf);
        n_over += ovf > 0;
        n_clean += ovf == 0;
        /* in place, as the block splits its current piece */
        a = p;
        su_split_piece_cfg(&a, dir, &c, &a, &hi, NULL);
        assert_memory_equal(a.p, lo.p, sizeof a.p);
    }
    print_message("# fitted split: %d pieces with values out of their format, %d without\n", n_over, n_clean);
    assert_true(n_over > 200 && n_clean > 200);
}

/* ---- exact flatness test against a typing of su.h's rule in 128 bits ----
 * Random rational pieces (X, Y in cfg.xy, H in (0, 1] of cfg.h, n' and
 * ztol random) at random formats, narrow ones (the model's int64 path) and
 * wide ones (its 128-bit path): the same verdict and split direction. */
static i128 iabs(i128 v) { return v < 0 ? -v : v; }

static int ref_flat_exact(const rtl_piece_t *p, const rtl_config_t *c, int *dir)
{
    i128 tol9 = 9 * (i128)llround(ldexp(c->su_flatness_px, c->xy.frac_bits));
    i128 S[2][4][4], Hh[4][4];
    i128 H00 = p->p[0][0][C_Z], hmin = H00, hc = H00;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            Hh[i][j] = p->p[i][j][C_Z];
            hmin = Hh[i][j] < hmin ? Hh[i][j] : hmin;
            for (int k = 0; k < 2; k++)
                S[k][i][j] = H00 * p->p[i][j][k] - (i128)p->p[0][0][k] * p->p[i][j][C_Z];
        }
    for (int t = 1; t < 4; t++) {
        i128 h = Hh[t == 2 ? 0 : 3][t == 1 ? 0 : 3];
        hc = h < hc ? h : hc;
    }
    i128 dS[2] = {0, 0}, mS[2] = {0, 0}, dH = 0;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            for (int k = 0; k < 2; k++)
                mS[k] = iabs(S[k][i][j]) > mS[k] ? iabs(S[k][i][j]) : mS[k];
            if ((i == 0 || i == 3) && (j == 0 || j == 3))
                continue;
            for (int k = 0; k < 3; k++) {
                i128(*A)[4] = k < 2 ? S[k] : Hh;
                i128 d = 9 * A[i][j] - ((3 - i) * (3 - j) * A[0][0] + i * (3 - j) * A[3][0] + (3 - i) * j * A[0][3] +
                                        i * j * A[3][3]);
                if (k < 2)
                    dS[k] = iabs(d) > dS[k] ? iabs(d) : dS[k];
                else
                    dH = iabs(d) > dH ? iabs(d) : dH;
            }
        }
    i128 rhs = tol9 * H00 * hc * hmin;
    int xy_ok = 1;
    for (int k = 0; k < 2; k++)
        xy_ok &= (dS[k] * hmin + mS[k] * dH) * ((i128)1 << c->h.frac_bits) <= rhs;
    int z_ok = dH * p->hn * ((i128)1 << c->z.frac_bits) <= 9 * (i128)p->ztol * hmin * hc;
    if (xy_ok && z_ok)
        return 1;
    i128 du = 0, dv = 0;
    for (int k = xy_ok ? 2 : 0; k <= (xy_ok ? 2 : 1); k++) {
        i128(*A)[4] = k < 2 ? S[k] : Hh;
        for (int a = 1; a <= 2; a++)
            for (int b = 0; b < 4; b++) {
                i128 u = iabs(3 * A[a][b] - ((3 - a) * A[0][b] + a * A[3][b]));
                i128 v = iabs(3 * A[b][a] - ((3 - a) * A[b][0] + a * A[b][3]));
                du = u > du ? u : du;
                dv = v > dv ? v : dv;
            }
    }
    *dir = du >= dv ? 0 : 1;
    return 0;
}

static void test_flat_exact_random(void **state)
{
    (void)state;
    int nflat = 0, nsplit = 0, nwide = 0;
    for (int n = 0; n < 6000; n++) {
        rtl_config_t c;
        cfg_default(&c);
        c.su_projection = RTL_PROJ_EXACT;
        /* wide: xy width + h width > 56 (and <= 60, su_init's limit) */
        int wide = n % 2;
        int xyi = wide ? rnd_int(18, 22) : rnd_int(10, 16), xyf = wide ? rnd_int(12, 16) : rnd_int(4, 12);
        int xyw = xyi + xyf + 1, hf = rnd_int(12, 25);
        if (wide)
            hf = rnd_int(56 - xyw > 12 ? 56 - xyw : 12, 59 - xyw < 25 ? 59 - xyw : 25);
        else if (xyw + hf + 1 > 56)
            hf = 55 - xyw;
        c.xy = (fx_fmt_t){(uint8_t)xyi, (uint8_t)xyf, 1};
        c.h = (fx_fmt_t){1, (uint8_t)hf, 0};
        c.z = (fx_fmt_t){0, (uint8_t)rnd_int(16, 28), 0};
        c.su_flatness_px = ldexp(1.0, rnd_int(-6, 3));
        nwide += fx_width(&c.xy) + fx_width(&c.h) > 56;
        rtl_piece_t p;
        memset(&p, 0, sizeof p);
        p.kind = K_ITEM;
        /* a small curved piece somewhere on screen, seen at a random depth */
        double x0 = (double)rnd_int(-50, 500), y0 = (double)rnd_int(-50, 500), sz = ldexp(1.0, rnd_int(-3, 6));
        double bow = (double)rnd_int(0, 1000) / 1000.0 * sz, h0 = (double)rnd_int(50, 1000) / 1000.0;
        double dh = (double)rnd_int(-200, 200) / 1000.0 * h0;
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) {
                double b = ((i == 1 || i == 2) + (j == 1 || j == 2)) * bow;
                double h = h0 + dh * (i + j) / 6.0 + (double)rnd_int(-3, 3) * 1e-4;
                h = h > 1.0 ? 1.0 : h < 0.01 ? 0.01 : h;
                fx_t H = fx_from_double(h, &c.h, c.overflow, NULL);
                double x = x0 + sz * i / 3.0 + b, y = y0 + sz * j / 3.0 + b * (double)rnd_int(-1, 1);
                p.p[i][j][C_X] = fx_from_double(x * h, &c.xy, c.overflow, NULL) + rnd_int(-2, 2);
                p.p[i][j][C_Y] = fx_from_double(y * h, &c.xy, c.overflow, NULL) + rnd_int(-2, 2);
                p.p[i][j][C_Z] = H > 0 ? H : 1;
            }
        if (n % 5 == 0) /* fully random values in range */
            for (int i = 0; i < 4; i++)
                for (int j = 0; j < 4; j++) {
                    p.p[i][j][C_X] = rnd_in(&c.xy);
                    p.p[i][j][C_Y] = rnd_in(&c.xy);
                    p.p[i][j][C_Z] = 1 + (rnd_in(&c.h) % fx_max(&c.h));
                }
        p.hn = rnd_in(&c.h) >> rnd_int(0, 12);
        p.ztol = rnd_in(&c.z) >> rnd_int(0, 16);
        int d = -1, dr = -1;
        int f = su_flat_exact(&p, &c, &d), fr = ref_flat_exact(&p, &c, &dr);
        if (f != fr || (!f && d != dr))
            fail_msg("piece %d: model flat %d dir %d, reference flat %d dir %d", n, f, d, fr, dr);
        nflat += f;
        nsplit += !f;
    }
    print_message("# exact flatness against the reference: %d flat, %d split (%d wide formats)\n", nflat, nsplit, nwide);
    assert_true(nflat > 300 && nsplit > 300 && nwide > 1000);
}

/* ---- split: against the exact rational de Casteljau ----
 * A different formulation: the exact halves, 8 times over so that they are
 * integers (Q1 = (P0 + P1)/2, Q2 = (P0 + 2 P1 + P2)/4, Q3 = (P0 + 3 P1 + 3 P2
 * + P3)/8), and the error of each output of the model's network, from exact
 * integer inputs, checked against the interval docs/fixed-point.md derives
 * for it (in LSB; d1, d2 the rounding intervals of >> 1 and >> 2):
 *   paper:  Q1, R2 in d1;  Q2, R1 in 3/2 d1 + d2;  Q3 in 5/2 d1 + d2
 *   halves: Q1, R2 in d1;  Q2, R1 in 2 d1;         Q3 in 3 d1
 * Both bounds are reached, so the intervals are also checked to be tight. */
static void round_ivl(fx_round_t r, int k, double *lo, double *hi)
{
    /* the error v / 2^k rounded minus v / 2^k, over every remainder */
    if (r == FX_TRUNC) {
        *lo = -(1.0 - ldexp(1.0, -k));
        *hi = 0.0;
    } else if (r == FX_HALF_UP) {
        *lo = k == 1 ? 0.0 : -0.25;
        *hi = 0.5;
    } else {
        *lo = -0.5;
        *hi = 0.5;
    }
}

static void test_split_exact_rational(void **state)
{
    (void)state;
    for (int form = 0; form < 2; form++)
        for (int r = FX_TRUNC; r <= FX_HALF_EVEN; r++) {
            double a1, b1, a2, b2;
            round_ivl((fx_round_t)r, 1, &a1, &b1);
            round_ivl((fx_round_t)r, 2, &a2, &b2);
            /* [lo, hi] per output index 1, 2, 3 of Q (and, mirrored, R) */
            double lo[4], hi[4];
            lo[1] = a1, hi[1] = b1;
            if (form == RTL_SPLIT_PAPER) {
                lo[2] = 1.5 * a1 + a2, hi[2] = 1.5 * b1 + b2;
                lo[3] = 2.5 * a1 + a2, hi[3] = 2.5 * b1 + b2;
            } else {
                lo[2] = 2 * a1, hi[2] = 2 * b1;
                lo[3] = 3 * a1, hi[3] = 3 * b1;
            }
            double seen_lo[4] = {0, 0, 0, 0}, seen_hi[4] = {0, 0, 0, 0};
            for (int n = 0; n < 20000; n++) {
                fx_t p[4], q[4], rr[4];
                for (int k = 0; k < 4; k++)
                    p[k] = (fx_t)(rnd64() % 2000001) - 1000000;
                su_split_curve_form(p, q, rr, (fx_round_t)r, (rtl_split_form_t)form);
                i128 e1 = 4 * ((i128)p[0] + p[1]), e2 = 2 * ((i128)p[0] + 2 * (i128)p[1] + p[2]);
                i128 e3 = (i128)p[0] + 3 * (i128)p[1] + 3 * (i128)p[2] + p[3];
                i128 f1 = 4 * ((i128)p[3] + p[2]), f2 = 2 * ((i128)p[3] + 2 * (i128)p[2] + p[1]);
                const i128 ex[2][4] = {{8 * (i128)p[0], e1, e2, e3}, {e3, f2, f1, 8 * (i128)p[3]}};
                const fx_t *got[2] = {q, rr};
                for (int h = 0; h < 2; h++)
                    for (int k = 0; k < 4; k++) {
                        int idx = h == 0 ? k : 3 - k; /* R mirrors Q */
                        double err = (double)(8 * (i128)got[h][k] - ex[h][k]) / 8.0;
                        if (idx == 0) {
                            assert_true(err == 0.0);
                            continue;
                        }
                        if (err < lo[idx] - 1e-12 || err > hi[idx] + 1e-12)
                            fail_msg("form %d rounding %d output %d: error %.4f LSB outside [%.4f, %.4f]", form, r,
                                     idx, err, lo[idx], hi[idx]);
                        seen_lo[idx] = fmin(seen_lo[idx], err);
                        seen_hi[idx] = fmax(seen_hi[idx], err);
                    }
            }
            /* trunc and half_up reach the new corner's worst case: the interval is
             * exact there; half_even's ties alternate, so it stays inside */
            print_message("# split form %d rounding %d: Q3 error seen [%.3f, %.3f] of [%.3f, %.3f] LSB\n", form, r,
                          seen_lo[3], seen_hi[3], lo[3], hi[3]);
            if (r != FX_HALF_EVEN)
                assert_true(seen_lo[3] <= lo[3] + 1e-12 || seen_hi[3] >= hi[3] - 1e-12);
        }
}

/* ---- split: convergence to the exact de Casteljau ----
 * Error bound, in LSB, per split level with input error E (max over values)
 * and rounding error per shift rho (1/2 for half_up / half_even, < 1 for
 * trunc); every output is a convex combination of the inputs, so the inputs
 * contribute at most E:
 *   Q1, R2 = (P0+P1)>>1          E + rho
 *   M      = (P1+P2)>>2          E/2 + rho       (relative to (P1+P2)/4)
 *   Q2, R1 = (Q1>>1) + M         (E + rho)/2 + rho + E/2 + rho = E + 2.5 rho
 *   Q3     = (Q2+R1)>>1          E + 2.5 rho + rho             = E + 3.5 rho
 * so after L levels the error is at most 3.5 rho L. The reference is exact in
 * double: integers below 2^29 gain 3 fraction bits per level, L <= 6. */
static void exact_split(const double in[4][4][RTL_NCOMP], int dir, double lo[4][4][RTL_NCOMP],
                        double hi[4][4][RTL_NCOMP])
{
    for (int t = 0; t < 4; t++)
        for (int k = 0; k < RTL_NCOMP; k++) {
            double p[4];
            for (int e = 0; e < 4; e++)
                p[e] = dir == 0 ? in[e][t][k] : in[t][e][k];
            double a = (p[0] + p[1]) / 2, b = (p[1] + p[2]) / 2, c = (p[2] + p[3]) / 2;
            double d = (a + b) / 2, e2 = (b + c) / 2, f = (d + e2) / 2;
            double q[4] = {p[0], a, d, f}, r[4] = {f, e2, c, p[3]};
            for (int e = 0; e < 4; e++) {
                if (dir == 0) {
                    lo[e][t][k] = q[e];
                    hi[e][t][k] = r[e];
                } else {
                    lo[t][e][k] = q[e];
                    hi[t][e][k] = r[e];
                }
            }
        }
}

static void test_split_convergence(void **state)
{
    (void)state;
    double worst[3] = {0, 0, 0};
    for (int n = 0; n < 400; n++) {
        rtl_config_t c;
        random_formats(&c);
        rtl_piece_t p;
        random_piece(&p, &c);
        for (int r = FX_TRUNC; r <= FX_HALF_EVEN; r++) {
            rtl_piece_t f = p;
            static double ex[4][4][RTL_NCOMP], lo[4][4][RTL_NCOMP], hi[4][4][RTL_NCOMP];
            for (int i = 0; i < 4; i++)
                for (int j = 0; j < 4; j++)
                    for (int k = 0; k < RTL_NCOMP; k++)
                        ex[i][j][k] = (double)p.p[i][j][k];
            double rho = r == FX_TRUNC ? 1.0 : 0.5;
            for (int level = 1; level <= 6; level++) {
                int dir = (int)(rnd64() & 1), side = (int)(rnd64() & 1);
                rtl_piece_t a, b;
                su_split_piece(&f, dir, (fx_round_t)r, &a, &b);
                f = side ? b : a;
                exact_split((const double(*)[4][RTL_NCOMP])ex, dir, lo, hi);
                memcpy(ex, side ? hi : lo, sizeof ex);
                double bound = 3.5 * rho * level, m = 0.0;
                for (int i = 0; i < 4; i++)
                    for (int j = 0; j < 4; j++)
                        for (int k = 0; k < RTL_NCOMP; k++)
                            m = fmax(m, fabs((double)f.p[i][j][k] - ex[i][j][k]));
                if (m > bound)
                    fail_msg("rounding %d level %d: error %.4f LSB > bound %.2f", r, level, m, bound);
                if (m / level > worst[r])
                    worst[r] = m / level;
            }
        }
    }
    /* the bound is not vacuous: rounding does show, truncation most */
    assert_true(worst[FX_TRUNC] > 1.0);
    assert_true(worst[FX_HALF_EVEN] > 0.25);
    print_message("worst error per level (LSB): trunc %.3f half_up %.3f half_even %.3f (bounds 3.5, 1.75, 1.75)\n",
                  worst[0], worst[1], worst[2]);
}

/* ---- flatness ---- */

static void bilinear_piece(rtl_piece_t *p)
{
    memset(p, 0, sizeof *p);
    p->kind = K_ITEM;
    p->ztol = 1000;
    fx_t a[3], b[3], c[3], d[3];
    for (int k = 0; k < 3; k++) {
        a[k] = rnd_int(100000, 200000);
        b[k] = rnd_int(-3000, 3000);
        c[k] = rnd_int(-3000, 3000);
        d[k] = rnd_int(-300, 300); /* twist */
    }
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            for (int k = 0; k < 3; k++)
                p->p[i][j][k] = a[k] + b[k] * i + c[k] * j + d[k] * i * j;
}

static void test_flatness(void **state)
{
    (void)state;
    const fx_t tq = 128; /* 0.5 px at 8 fraction bits */
    const fx_t T = 9 * tq;
    for (int n = 0; n < 200; n++) {
        rtl_piece_t p, q;
        int dir = -1;
        bilinear_piece(&p);
        assert_int_equal(su_flat(&p, 0, &dir), 1); /* exactly bilinear: flat at zero tolerance */
        assert_int_equal(dir, -1);                  /* untouched when flat */
        /* a u-curve's interior point (1,0) lifted in x: tolerance edge, then u */
        for (int comp = C_X; comp <= C_Y; comp++) {
            q = p;
            q.p[1][0][comp] += (n & 1) ? tq : -tq;
            assert_int_equal(su_flat(&q, T, &dir), 1);
            q.p[1][0][comp] += (n & 1) ? 1 : -1;
            assert_int_equal(su_flat(&q, T, &dir), 0);
            assert_int_equal(dir, 0);
            /* a v-curve's interior point (0,2): v */
            q = p;
            q.p[0][2][comp] += tq + 1;
            dir = -1;
            assert_int_equal(su_flat(&q, T, &dir), 0);
            assert_int_equal(dir, 1);
            /* an interior point: both families deviate equally, a tie splits u */
            q = p;
            q.p[2][1][comp] -= tq + 1;
            dir = -1;
            assert_int_equal(su_flat(&q, T, &dir), 0);
            assert_int_equal(dir, 0);
        }
        /* z only: judged in z even though x,y deviate (within tolerance) the other way */
        q = p;
        q.p[1][0][C_X] += tq;        /* u deviation in x, but x,y pass */
        q.p[0][2][C_Z] += q.ztol;    /* at the z tolerance: flat */
        assert_int_equal(su_flat(&q, T, &dir), 1);
        q.p[0][2][C_Z] += 1;
        dir = -1;
        assert_int_equal(su_flat(&q, T, &dir), 0);
        assert_int_equal(dir, 1);
        /* x,y failing: judged in x,y, z ignored for the direction */
        q.p[1][0][C_X] += 1;
        q.p[0][2][C_Z] += 100000;
        assert_int_equal(su_flat(&q, T, &dir), 0);
        assert_int_equal(dir, 0);
    }
}

/* ---- block benches ---- */

static void test_init_validation(void **state)
{
    (void)state;
    rtl_config_t c;
    cfg_default(&c);
    static su_t s;
    fifo_t in, osg, ops;
    rtl_piece_t ib[2], ob[2];
    rtl_quad_t qb[2];
    mem_t m;
    fifo_init(&in, "in", ib, sizeof(rtl_piece_t), 2);
    fifo_init(&ops, "ops", ob, sizeof(rtl_piece_t), 2);
    fifo_init(&osg, "osg", qb, sizeof(rtl_quad_t), 2);
    mem_init(&m, 8, 20, 8);
    assert_int_equal(su_init(&s, &c, &in, &osg, &ops, &m), 0);
    assert_int_equal(s.phase, SU_P_IDLE);
    assert_int_equal(s.line, 0);
#define BAD(field, value)                                                                                    \
    do {                                                                                                     \
        rtl_config_t b_ = c;                                                                                 \
        b_.field = value;                                                                                    \
        assert_int_equal(su_init(&s, &b_, &in, &osg, &ops, &m), -1);                                         \
    } while (0)
#define GOOD(field, value)                                                                                   \
    do {                                                                                                     \
        rtl_config_t b_ = c;                                                                                 \
        b_.field = value;                                                                                    \
        assert_int_equal(su_init(&s, &b_, &in, &osg, &ops, &m), 0);                                          \
    } while (0)
    BAD(su_adders, 0);
    BAD(su_adders, 1025);
    GOOD(su_adders, 1);
    GOOD(su_adders, 1024);
    BAD(su_stack_depth, 0);
    BAD(su_stack_depth, SU_STACK_MAX + 1);
    GOOD(su_stack_depth, SU_STACK_MAX);
    BAD(su_max_depth, 0);
    BAD(su_max_depth, 49);
    GOOD(su_max_depth, 48);
    BAD(su_shade_cycles, 0);
    BAD(su_shade_cycles, 1001);
    GOOD(su_shade_cycles, 1000);
    BAD(width, 0);
    BAD(width, 16385);
    BAD(height, 0);
    BAD(height, 16385);
    GOOD(width, 16384);
    BAD(xy, ((fx_fmt_t){40, 9, 1}));
    BAD(z, ((fx_fmt_t){0, 49, 0}));
    GOOD(z, ((fx_fmt_t){0, 48, 0}));
    BAD(w, ((fx_fmt_t){20, 12, 1})); /* the shader's multipliers take 31 bits */
    BAD(a, ((fx_fmt_t){1, 24, 0}));
    GOOD(a, ((fx_fmt_t){1, 23, 0}));
    BAD(su_flatness_px, -1.0);
    BAD(su_flatness_px, NAN);
    BAD(su_rounding, (fx_round_t)3);
    BAD(overflow, (fx_overflow_t)2);
    assert_int_equal(su_init(&s, &c, NULL, &osg, &ops, &m), -1);
    assert_int_equal(su_init(&s, &c, &ops, &ops, &ops, &m), -1); /* out_sg carries quads */
    /* reset clears registers and statistics */
    assert_int_equal(su_init(&s, &c, &in, &osg, &ops, &m), 0);
    s.line = 7;
    s.sp = 3;
    s.st.splits = 5;
    s.phase = SU_P_SHADE;
    su_reset(&s);
    assert_int_equal(s.line, 0);
    assert_int_equal(s.sp, 0);
    assert_int_equal(s.st.splits, 0);
    assert_int_equal(s.phase, SU_P_IDLE);
    /* empty input: idle */
    for (int t = 0; t < 10; t++)
        su_tick(&s);
    assert_int_equal(s.st.u.idle, 10);
    /* piece bytes: 16 * (2*3 + 3 + 3*3) + 3 + 1 + 4 at the defaults */
    assert_int_equal(rtl_piece_bytes(&c), 296);
    c.xy = (fx_fmt_t){10, 4, 1};  /* 15 bits: 2 bytes */
    c.z = (fx_fmt_t){0, 28, 0};   /* 4 bytes */
    c.w = (fx_fmt_t){2, 8, 1};    /* 11 bits: 2 bytes */
    assert_int_equal(rtl_piece_bytes(&c), 16 * (2 * 2 + 4 + 3 * 2) + 4 + 1 + 4);
#undef BAD
#undef GOOD
}

/* One flat piece: exact cycle of every event and the quad's contents. */
static void test_bench_flat_piece(void **state)
{
    (void)state;
    rtl_config_t c;
    cfg_default(&c);
    c.su_adders = 7;
    c.su_shade_cycles = 3;
    rtl_piece_t p;
    make_piece(&p, &c, 10.0, 4.0, -3.0, 3.0, 0.0, 0.0);
    bench_t *b = bench_new(&c, &p, 1);
    uint32_t T = cdiv(su_test_adds(), 7);
    uint64_t t_quad = 0;
    while (!b->ps_eol && b->ticks < 10000) {
        bench_cycle(b);
        if (!t_quad && b->su.st.quads_out == 1)
            t_quad = b->ticks - 1; /* 0-based tick of the push */
    }
    /* tick 0: the bench pushes; 1..T test; T+1..T+12 shade; then out */
    assert_int_equal(t_quad, T + 4 * 3 + 1);
    /* EOL: pop, out_sg, out_ps; the bench sees out_ps the cycle after */
    assert_int_equal(b->ticks - 1, t_quad + 3 + 1);
    assert_int_equal(b->su.st.u.idle, 2); /* tick 0, and the tick the bench takes the EOL */
    assert_int_equal(b->su.st.u.stall_in + b->su.st.u.stall_out, 0);
    assert_int_equal(b->su.st.flat, 1);
    assert_int_equal(b->su.st.splits, 0);
    bench_check(b);
    /* the quad: corners (0,0) (3,0) (3,3) (0,3), edges' interior points in order */
    const rtl_quad_t *q = &b->q[0];
    static const int ci[4] = {0, 3, 3, 0}, cj[4] = {0, 0, 3, 3};
    static const int e[4][2][2] = {{{1, 0}, {2, 0}}, {{3, 1}, {3, 2}}, {{2, 3}, {1, 3}}, {{0, 2}, {0, 1}}};
    for (int k = 0; k < 4; k++) {
        assert_int_equal(q->x[k], p.p[ci[k]][cj[k]][C_X]);
        assert_int_equal(q->y[k], p.p[ci[k]][cj[k]][C_Y]);
        assert_int_equal(q->z[k], p.p[ci[k]][cj[k]][C_Z]);
        assert_int_equal(q->a[k], su_shade_corner(&p, ci[k], cj[k], &b->su.k, &c));
        for (int t = 0; t < 2; t++) {
            assert_int_equal(q->ex[k][t], p.p[e[k][t][0]][e[k][t][1]][C_X]);
            assert_int_equal(q->ey[k][t], p.p[e[k][t][0]][e[k][t][1]][C_Y]);
        }
    }
    assert_true(q->a[0] > 0);
    free(b);
}

/* One split into two flat halves: the golden timeline. */
static void test_bench_one_split(void **state)
{
    (void)state;
    for (int A = 1; A <= 200; A += 13) {
        rtl_config_t c;
        cfg_default(&c);
        c.su_adders = A;
        rtl_piece_t p;
        make_piece(&p, &c, 10.0, 4.0, -3.0, 3.0, 0.0, 1.5); /* u-curves bowed 1.5 px in y */
        bench_t *b = bench_new(&c, &p, 1);
        uint32_t T = cdiv(su_test_adds(), (uint32_t)A), S = cdiv(144, (uint32_t)A), sh = 4 * 4;
        uint64_t tq[2] = {0, 0};
        while (!b->ps_eol && b->ticks < 100000) {
            bench_cycle(b);
            for (int k = 0; k < 2; k++)
                if (!tq[k] && b->su.st.quads_out == (uint64_t)k + 1)
                    tq[k] = b->ticks - 1;
        }
        assert_int_equal(b->su.st.splits, 1);
        assert_int_equal(b->su.st.flat, 2);
        assert_int_equal(b->su.st.max_level, 1);
        /* test T, split S, test lo T, shade, out; test hi T, shade, out */
        assert_int_equal(tq[0], T + S + T + sh + 1);
        assert_int_equal(tq[1], tq[0] + T + sh + 1);
        assert_int_equal(b->ticks - 1, tq[1] + 3 + 1);
        assert_int_equal(b->su.st.u.busy, 3 * T + S + 2 * (sh + 1) + 3);
        bench_check(b);
        /* the low half (u in [0, 1/2]) comes out first */
        assert_true(b->q[0].x[0] < b->q[1].x[0]);
        free(b);
    }
}

/* A flat (affine) piece whose control hull is exactly [xa, xb] x [ya, yb]
 * (raw cfg.xy), slanted so that each minimum is at p[0][0] only and each
 * maximum at p[3][3] only. */
static void box_piece(rtl_piece_t *p, const rtl_config_t *c, fx_t xa, fx_t xb, fx_t ya, fx_t yb)
{
    const fx_t k = 30;
    make_piece(p, c, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            p->p[i][j][C_X] = xa + (xb - xa - k) * i / 3 + k * j / 3;
            p->p[i][j][C_Y] = ya + (yb - ya - k) * j / 3 + k * i / 3;
        }
}

/* The TEST decisions at their boundaries, on line 5 of a 64 x 48 frame
 * (8 fraction bits: 0.5 px = 128), in the projection mode of cfg; with
 * su.projection = exact each piece carries H = 1 (hn = 0), so the cross-
 * multiplied tests must reduce to the affine compares at the same boundaries. */
static void run_decisions(rtl_config_t *c)
{
    c->height = 48;
    const fx_t L = 5 * 256, yc = L + 128, W = 64 * 256, H = 48 * 256;
    /* expected outcome: 0 flat, 1 culled, 2 returned */
    const struct { fx_t xa, xb, ya, yb; int want; } cases[] = {
        {-900, 127, L - 500, L + 500, 1},          /* xmax < 0.5 */
        {-900, 128, L - 500, L + 500, 0},          /* xmax = 0.5 */
        {W - 127, W + 900, L - 500, L + 500, 1},   /* xmin > W - 0.5 */
        {W - 128, W + 900, L - 500, L + 500, 0},   /* xmin = W - 0.5 */
        {100, 900, L - 500, yc - 1, 1},            /* ymax < yc */
        {100, 900, L - 500, yc, 0},                /* ymax = yc */
        {100, 900, yc + 1, yc + 900, 2},           /* ymin > yc: back to PS */
        {100, 900, yc, yc + 900, 0},               /* ymin = yc */
        {100, 900, H - 127, H + 900, 1},           /* ymin > H - 0.5: culled, not returned */
    };
    for (size_t n = 0; n < sizeof cases / sizeof cases[0]; n++) {
        rtl_piece_t p;
        box_piece(&p, c, cases[n].xa, cases[n].xb, cases[n].ya, cases[n].yb);
        if (c->su_projection == RTL_PROJ_EXACT) {
            for (int i = 0; i < 4; i++)
                for (int j = 0; j < 4; j++)
                    p.p[i][j][C_Z] = fx_one(&c->h); /* H = 1: X = x, Y = y */
            p.hn = 0;
        }
        bench_t *b = bench_new(c, &p, 1);
        b->su.line = 5;
        while (!b->ps_eol && b->ticks < 10000)
            bench_cycle(b);
        const su_stats_t *st = &b->su.st;
        if (st->flat != (cases[n].want == 0) || st->culled != (cases[n].want == 1) ||
            st->returned != (cases[n].want == 2) || st->splits != 0)
            fail_msg("%s case %zu: flat %llu culled %llu returned %llu, want %d",
                     c->su_projection == RTL_PROJ_EXACT ? "exact" : "affine", n, (unsigned long long)st->flat,
                     (unsigned long long)st->culled, (unsigned long long)st->returned, cases[n].want);
        assert_int_equal(b->su.line, 1); /* EOL(0) sets line 0 + 1 */
        for (int k = 0; k < b->nq; k++)
            assert_int_equal(b->q[k].line, 5);
        free(b);
    }
}

static void test_bench_decisions(void **state)
{
    (void)state;
    rtl_config_t c;
    cfg_default(&c);
    run_decisions(&c);
}

/* A curved piece on line 0: splits, culls, returns and quads. */
static void curvy(rtl_piece_t *p, const rtl_config_t *c) { make_piece(p, c, 2.0, 20.0, -12.0, 8.0, 10.0, 6.0); }

static void test_bench_curved(void **state)
{
    (void)state;
    rtl_config_t c;
    cfg_default(&c);
    rtl_piece_t p[3];
    curvy(&p[0], &c);
    make_piece(&p[1], &c, 70.0, 4.0, -3.0, 3.0, 0.0, 0.0); /* right of the frame: culled */
    make_piece(&p[2], &c, 10.0, 4.0, 3.0, 3.0, 0.0, 0.0);  /* below the line: returned */
    bench_t *b = bench_new(&c, p, 3);
    bench_run(b, 1000000);
    bench_check(b);
    const su_stats_t *st = &b->su.st;
    assert_true(st->splits > 10);
    assert_true(st->culled > 1);
    assert_true(st->returned > 1);
    assert_true(st->flat > 5);
    assert_int_equal(st->depth_limit_hits, 0);
    assert_int_equal(st->spills, 0);
    assert_true(st->stack_max >= 2);
    assert_int_equal(b->su.ovf, 0);
    /* the returned pieces: kind, depth, ztol preserved, not reaching line 0 */
    for (int k = 0; k < b->nb; k++) {
        assert_int_equal(b->back[k].kind, K_ITEM);
        assert_int_equal(b->back[k].ztol, p[0].ztol);
        fx_t ymin = b->back[k].p[0][0][C_Y];
        for (int n = 0; n < 16; n++)
            if (b->back[k].p[n / 4][n % 4][C_Y] < ymin)
                ymin = b->back[k].p[n / 4][n % 4][C_Y];
        assert_true(ymin > 128); /* > 0.5 px */
    }
    print_message("curved: splits %llu flat %llu culled %llu returned %llu busy %llu ticks %llu\n",
                  (unsigned long long)st->splits, (unsigned long long)st->flat, (unsigned long long)st->culled,
                  (unsigned long long)st->returned, (unsigned long long)st->u.busy, (unsigned long long)b->ticks);
    free(b);
}

/* Output back-pressure: the same result, with stall_out while held. */
static void test_bench_backpressure(void **state)
{
    (void)state;
    rtl_config_t c;
    cfg_default(&c);
    rtl_piece_t p[2];
    curvy(&p[0], &c);
    make_piece(&p[1], &c, 10.0, 4.0, 3.0, 3.0, 0.0, 0.0);
    bench_t *ref = bench_new(&c, p, 2);
    bench_run(ref, 1000000);
    bench_check(ref);
    for (int which = 0; which < 2; which++) {
        bench_t *b = bench_new(&c, p, 2);
        if (which == 0)
            b->hold_sg = 1;
        else
            b->hold_ps = 1;
        for (int t = 0; t < 5000; t++)
            bench_cycle(b);
        fifo_t *f = which == 0 ? &b->osg : &b->ops;
        assert_int_equal(f->count, 2); /* full */
        assert_int_equal(b->su.phase, which == 0 ? SU_P_OUT_SG : SU_P_OUT_PS);
        uint64_t so = b->su.st.u.stall_out, busy = b->su.st.u.busy;
        for (int t = 0; t < 100; t++)
            bench_cycle(b);
        assert_int_equal(b->su.st.u.stall_out, so + 100); /* stalled every cycle */
        assert_int_equal(b->su.st.u.busy, busy);
        assert_true(which == 0 ? b->su.st.quads_out == 2 : b->su.st.returned == 2);
        b->hold_sg = b->hold_ps = 0;
        bench_run(b, 1000000);
        bench_check(b);
        /* nothing lost or duplicated: the same quads and pieces in the same order */
        assert_int_equal(b->nq, ref->nq);
        assert_int_equal(b->nb, ref->nb);
        assert_memory_equal(b->q, ref->q, (size_t)ref->nq * sizeof(rtl_quad_t));
        assert_memory_equal(b->back, ref->back, (size_t)ref->nb * sizeof(rtl_piece_t));
        assert_int_equal(b->su.st.u.busy, ref->su.st.u.busy);
        assert_true(b->su.st.u.stall_out >= so + 100);
        free(b);
    }
    free(ref);
}

/* Doubling the adders halves (roughly) the busy cycles of a curved patch. */
static void test_bench_adders(void **state)
{
    (void)state;
    uint64_t busy[2];
    for (int k = 0; k < 2; k++) {
        rtl_config_t c;
        cfg_default(&c);
        c.su_adders = k ? 32 : 16;
        c.su_shade_cycles = 1;
        rtl_piece_t p;
        curvy(&p, &c);
        bench_t *b = bench_new(&c, &p, 1);
        bench_run(b, 1000000);
        bench_check(b);
        busy[k] = b->su.st.u.busy;
        free(b);
    }
    double ratio = (double)busy[1] / (double)busy[0];
    print_message("busy 16 adders %llu, 32 adders %llu, ratio %.3f\n", (unsigned long long)busy[0],
                  (unsigned long long)busy[1], ratio);
    assert_true(ratio > 0.45 && ratio < 0.6);
}

/* A one-entry on-chip stack: spills and fills, their memory traffic and
 * stall cycles, and the same quads as with a deep stack. */
static void test_bench_spill(void **state)
{
    (void)state;
    rtl_config_t c;
    cfg_default(&c);
    c.su_flatness_px = 0.125;
    rtl_piece_t p;
    curvy(&p, &c);
    bench_t *ref = bench_new(&c, &p, 1);
    bench_run(ref, 10000000);
    bench_check(ref);
    assert_int_equal(ref->su.st.spills, 0);
    c.su_stack_depth = 1;
    bench_t *b = bench_new(&c, &p, 1);
    bench_run(b, 10000000);
    bench_check(b);
    const su_stats_t *st = &b->su.st;
    uint32_t bytes = rtl_piece_bytes(&c);
    uint64_t cost = mem_cost(&b->mem, bytes);
    assert_true(st->spills > 0);
    assert_true(st->stack_max > 2);
    assert_int_equal(st->fills, st->spills);
    const mem_port_stats_t *ms = &b->mem.st[MEM_SPILL];
    assert_int_equal(ms->write_bytes, st->spills * bytes);
    assert_int_equal(ms->read_bytes, st->fills * bytes);
    assert_int_equal(ms->write_bytes + ms->read_bytes, (st->spills + st->fills) * bytes);
    assert_int_equal(ms->requests, st->spills + st->fills);
    assert_int_equal(b->mem.st[MEM_PATCH].requests + b->mem.st[MEM_FB].requests, 0);
    /* the SU is alone on the bus: a spill stalls cost - 1 cycles after the
     * SPLIT tick that issued it, a fill cost cycles from the tick that issued it */
    assert_int_equal(st->u.stall_out, st->spills * (cost - 1));
    assert_int_equal(st->u.stall_in, st->fills * cost);
    assert_int_equal(st->u.busy, ref->su.st.u.busy);
    assert_int_equal(b->nq, ref->nq);
    assert_memory_equal(b->q, ref->q, (size_t)ref->nq * sizeof(rtl_quad_t));
    assert_int_equal(b->nb, ref->nb);
    assert_memory_equal(b->back, ref->back, (size_t)ref->nb * sizeof(rtl_piece_t));
    print_message("spill: %llu spills, stack_max %llu, %llu quads, stall_out %llu stall_in %llu\n",
                  (unsigned long long)st->spills, (unsigned long long)st->stack_max,
                  (unsigned long long)st->quads_out, (unsigned long long)st->u.stall_out,
                  (unsigned long long)st->u.stall_in);
    free(ref);
    free(b);
}

static void test_bench_depth_limit(void **state)
{
    (void)state;
    rtl_config_t c;
    cfg_default(&c);
    c.su_max_depth = 2;
    rtl_piece_t p;
    make_piece(&p, &c, 2.0, 20.0, -12.0, 8.0, 30.0, 20.0); /* very curved */
    bench_t *b = bench_new(&c, &p, 1);
    bench_run(b, 1000000);
    bench_check(b);
    const su_stats_t *st = &b->su.st;
    assert_true(st->depth_limit_hits > 0);
    assert_true(st->depth_limit_hits <= st->flat);
    assert_true(st->quads_out > 0);
    assert_int_equal(st->max_level, 2);
    assert_true(st->splits <= 3); /* a binary tree of depth 2 */
    free(b);
}

/* Values at the top of z's range: the split's rounded sums exceed it by one
 * LSB; they are fitted (saturated) and counted. */
static void test_bench_split_fit(void **state)
{
    (void)state;
    rtl_config_t c;
    cfg_default(&c);
    rtl_piece_t p;
    curvy(&p, &c);
    for (int n = 0; n < 16; n++)
        p.p[n / 4][n % 4][C_Z] = fx_max(&c.z);
    bench_t *b = bench_new(&c, &p, 1);
    bench_run(b, 1000000);
    bench_check(b);
    assert_true(b->su.ovf > 0);
    for (int k = 0; k < b->nq; k++)
        for (int n = 0; n < 4; n++)
            assert_int_equal(b->q[k].z[n], fx_max(&c.z));
    free(b);
}

/* ---- shading ---- */

/* Double computation of the corner intensity, as the float engine shades. */
static int dnz(const double v[3]) { return v[0] != 0.0 || v[1] != 0.0 || v[2] != 0.0; }
static void dcross(const double a[3], const double b[3], double n[3])
{
    n[0] = a[1] * b[2] - a[2] * b[1];
    n[1] = a[2] * b[0] - a[0] * b[2];
    n[2] = a[0] * b[1] - a[1] * b[0];
}
static void ddiff(double W[4][4][3], int ia, int ja, int ib, int jb, double s, double out[3])
{
    for (int c = 0; c < 3; c++)
        out[c] = (W[ia][ja][c] - W[ib][jb][c]) * s;
}
/* Returns the intensity in [0, 1]; *cosv = cosine between eye ray and normal. */
static double ref_shade(double W[4][4][3], int ci, int cj, const double eye[3], const double light[3], double refl,
                        double *cosv)
{
    int si = ci == 0 ? 1 : -1, sj = cj == 0 ? 1 : -1;
    double du[3] = {0, 0, 0}, dv[3] = {0, 0, 0}, n[3], t[3];
    for (int r = 0; r < 4 && !dnz(du); r++)
        for (int k = 1; k < 4 && !dnz(du); k++)
            ddiff(W, ci + si * k, cj + sj * r, ci, cj + sj * r, si, du);
    for (int r = 0; r < 4 && !dnz(dv); r++)
        for (int k = 1; k < 4 && !dnz(dv); k++)
            ddiff(W, ci + si * r, cj + sj * k, ci + si * r, cj, sj, dv);
    dcross(du, dv, n);
    for (int r = 1; r < 4 && !dnz(n); r++) {
        ddiff(W, ci + si * r, 3 - cj, ci + si * r, cj, sj, t);
        dcross(du, t, n);
        if (dnz(n))
            break;
        ddiff(W, 3 - ci, cj + sj * r, ci, cj + sj * r, si, t);
        dcross(t, dv, n);
    }
    if (!dnz(n)) {
        double a[3], b[3];
        ddiff(W, 3, 3, 0, 0, 1, a);
        ddiff(W, 0, 3, 3, 0, 1, b);
        dcross(a, b, n);
    }
    double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    *cosv = 1.0;
    if (!(len > 0.0))
        return 0.0;
    double e[3], el = 0.0, o = 0.0, ndl = 0.0;
    for (int c = 0; c < 3; c++) {
        n[c] /= len;
        e[c] = eye[c] - W[ci][cj][c];
        el += e[c] * e[c];
        o += e[c] * n[c];
    }
    *cosv = o / sqrt(el);
    if (o < 0.0)
        for (int c = 0; c < 3; c++)
            n[c] = -n[c];
    for (int c = 0; c < 3; c++)
        ndl += n[c] * light[c];
    return ndl > 0.0 ? refl * ndl : 0.0;
}

static void test_shade_teapot(void **state)
{
    (void)state;
    scene_t sc;
    assert_int_equal(scene_builtin("teapot", &sc), PL_OK);
    assert_int_equal(sc.count, 32);
    rtl_config_t c;
    cfg_default(&c);
    static const double eyes[3][3] = {{2.5, -3.5, 2.0}, {-3.0, 1.0, 1.5}, {0.5, 3.5, -1.0}};
    static const double lights[3][3] = {{-0.5, -1.0, 1.0}, {1.0, 0.2, 0.3}, {0.0, 0.0, -1.0}};
    int compared = 0, skipped = 0, lit = 0;
    double worst = 0.0, sum = 0.0;
    for (int e = 0; e < 3; e++)
        for (int l = 0; l < 3; l++) {
            su_consts_t k;
            double L[3], ln = sqrt(lights[l][0] * lights[l][0] + lights[l][1] * lights[l][1] +
                                   lights[l][2] * lights[l][2]);
            for (int a = 0; a < 3; a++) {
                L[a] = lights[l][a] / ln;
                k.light[a] = (fx_t)llround(L[a] * 32768.0);
                k.eye[a] = fx_from_double(eyes[e][a], &c.w, FX_SATURATE, NULL);
            }
            k.refl = fx_from_double(0.9, &c.a, FX_SATURATE, NULL);
            for (size_t n = 0; n < sc.count; n++) {
                rtl_piece_t p;
                double W[4][4][3];
                memset(&p, 0, sizeof p);
                for (int i = 0; i < 4; i++)
                    for (int j = 0; j < 4; j++) {
                        const vec3 *v = &sc.patches[n].p[i][j];
                        double w3[3] = {v->x / 4.0, v->y / 4.0, v->z / 4.0};
                        for (int a = 0; a < 3; a++) {
                            uint64_t ovf = 0;
                            p.p[i][j][C_WX + a] = fx_from_double(w3[a], &c.w, FX_SATURATE, &ovf);
                            assert_int_equal(ovf, 0);
                            W[i][j][a] = w3[a];
                        }
                    }
                for (int ci = 0; ci <= 3; ci += 3)
                    for (int cj = 0; cj <= 3; cj += 3) {
                        double cosv;
                        double ref = ref_shade(W, ci, cj, eyes[e], L, 0.9, &cosv) * 4096.0;
                        fx_t got = su_shade_corner(&p, ci, cj, &k, &c);
                        assert_true(got >= 0 && got <= 4096);
                        if (fabs(cosv) < 1e-3) {
                            skipped++; /* the eye in the tangent plane: orientation is a coin toss */
                            continue;
                        }
                        double d = fabs((double)got - ref);
                        if (d > worst)
                            worst = d;
                        sum += d;
                        if (d > 2.0)
                            fail_msg("patch %zu corner (%d,%d) eye %d light %d: %lld vs %.3f", n, ci, cj, e, l,
                                     (long long)got, ref);
                        compared++;
                        lit += got > 0;
                    }
            }
        }
    scene_free(&sc);
    print_message("shade: %d corners compared (%d lit), %d skipped, worst %.3f LSB, mean %.3f LSB\n", compared,
                  lit, skipped, worst, sum / compared);
    /* rounding to nearest: the mean error is the quantisation's, well below 1/2 */
    assert_true(sum / compared < 0.3);
    assert_true(compared >= 1100);
    assert_true(lit > 300);
}

static void test_shade_exact(void **state)
{
    (void)state;
    rtl_config_t c;
    cfg_default(&c);
    rtl_piece_t p;
    memset(&p, 0, sizeof p);
    /* a unit square in the plane z = 0.25, normal +-z */
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            p.p[i][j][C_WX] = fx_from_double(i / 3.0, &c.w, FX_SATURATE, NULL);
            p.p[i][j][C_WY] = fx_from_double(j / 3.0, &c.w, FX_SATURATE, NULL);
            p.p[i][j][C_WZ] = fx_from_double(0.25, &c.w, FX_SATURATE, NULL);
        }
    su_consts_t k = {{0, 0, 32768}, {0, 0, 0}, 4096};
    k.eye[2] = fx_from_double(2.0, &c.w, FX_SATURATE, NULL);
    for (int ci = 0; ci <= 3; ci += 3)
        for (int cj = 0; cj <= 3; cj += 3) {
            assert_int_equal(su_shade_corner(&p, ci, cj, &k, &c), 4096); /* light along N: 1.0 */
            k.refl = 2000;
            assert_int_equal(su_shade_corner(&p, ci, cj, &k, &c), 2000);
            k.refl = 4096;
            /* light at 60 degrees: cos = 0.5 (light z = 16384 of a 32768 unit) */
            k.light[0] = 28378;
            k.light[2] = 16384;
            fx_t a = su_shade_corner(&p, ci, cj, &k, &c);
            assert_int_equal(a, 2048);
            k.refl = 4095; /* 2047.5 rounds half up */
            assert_int_equal(su_shade_corner(&p, ci, cj, &k, &c), 2048);
            k.refl = 4093; /* 2046.5 */
            assert_int_equal(su_shade_corner(&p, ci, cj, &k, &c), 2047);
            k.refl = 4096;
            k.light[0] = 0;
            k.light[2] = 32768;
            /* the eye below: the normal flips, the light is behind */
            k.eye[2] = -k.eye[2];
            assert_int_equal(su_shade_corner(&p, ci, cj, &k, &c), 0);
            k.eye[2] = -k.eye[2];
        }
    /* a collapsed edge (pole at u = 0): the next row gives the v tangent */
    rtl_piece_t q = p;
    for (int j = 0; j < 4; j++) {
        q.p[0][j][C_WX] = p.p[0][0][C_WX];
        q.p[0][j][C_WY] = fx_from_double(0.5, &c.w, FX_SATURATE, NULL);
    }
    assert_int_equal(su_shade_corner(&q, 0, 0, &k, &c), 4096);
    /* everything at one point: no normal, 0 */
    rtl_piece_t z;
    memset(&z, 0, sizeof z);
    assert_int_equal(su_shade_corner(&z, 0, 0, &k, &c), 0);
    assert_int_equal(su_shade_corner(&z, 3, 3, &k, &c), 0);
}

/* ---- su.projection = exact ---- */

/* With every H = 1, exact mode's decisions are the paper's, at the same
 * boundaries (the cross-multiplied tests reduce to the affine compares). */
static void test_exact_decisions(void **state)
{
    (void)state;
    rtl_config_t c;
    cfg_default(&c);
    c.su_projection = RTL_PROJ_EXACT;
    run_decisions(&c);
}

/* A plane tilted in depth: X, Y as make_piece makes them and H from 1 down
 * to 0.7, all bilinear, so flat (every deviation 0); n' 0.02, ztol 0.5. */
static void exact_plane(rtl_piece_t *p, const rtl_config_t *c)
{
    make_piece(p, c, 10.0, 4.0, -3.0, 3.0, 0.0, 0.0);
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            p->p[i][j][C_Z] = fx_from_double(1.0 - 0.05 * i - 0.05 * j, &c->h, c->overflow, NULL);
    p->hn = fx_from_double(0.02, &c->h, c->overflow, NULL);
    p->ztol = fx_from_double(0.5, &c->z, c->overflow, NULL);
}

/* A flat homogeneous piece: the timeline (TEST = adders stage + multiplier
 * stage, PROJECT's excess over SHADE, SHADE, out), the operation counts, and
 * the quad's corners and edge points, each the correctly rounded X/H (ties
 * away from zero) computed here independently in long double, zs = 1 - n'/H. */
static void test_exact_flat_piece(void **state)
{
    (void)state;
    for (int dc = 1; dc <= 3; dc += 2) {
        rtl_config_t c;
        cfg_default(&c);
        c.su_projection = RTL_PROJ_EXACT;
        c.su_adders = 7;
        c.su_multipliers = 5;
        c.su_div_cycles = dc;
        c.su_shade_cycles = 3;
        rtl_piece_t p;
        exact_plane(&p, &c);
        bench_t *b = bench_new(&c, &p, 1);
        uint64_t t_quad = 0;
        while (!b->ps_eol && b->ticks < 10000) {
            bench_cycle(b);
            if (!t_quad && b->su.st.quads_out == 1)
                t_quad = b->ticks - 1;
        }
        uint32_t adds, muls;
        su_test_ops(&c, &adds, &muls);
        assert_int_equal(adds, 667);
        assert_int_equal(muls, 118);
        uint32_t T = cdiv(667, 7) + cdiv(118, 5), proj = 28u * (uint32_t)dc > 12u ? 28u * (uint32_t)dc - 12u : 0u;
        assert_int_equal(b->su.st.flat, 1);
        assert_int_equal(t_quad, T + proj + 4 * 3 + 1);
        assert_int_equal(b->su.st.adds, 667);
        assert_int_equal(b->su.st.muls, 118);
        assert_int_equal(b->su.st.quotients, 28);
        const rtl_quad_t *q = &b->q[0];
        static const int ci[4] = {0, 3, 3, 0}, cj[4] = {0, 0, 3, 3};
        static const int e[4][2][2] = {{{1, 0}, {2, 0}}, {{3, 1}, {3, 2}}, {{2, 3}, {1, 3}}, {{0, 2}, {0, 1}}};
        long double sc = ldexpl(1.0L, c.h.frac_bits);
#define QDIV(v, h) ((fx_t)llroundl((long double)(v) * sc / (long double)(h)))
        for (int k = 0; k < 4; k++) {
            const fx_t *pt = p.p[ci[k]][cj[k]];
            assert_int_equal(q->x[k], QDIV(pt[C_X], pt[C_Z]));
            assert_int_equal(q->y[k], QDIV(pt[C_Y], pt[C_Z]));
            fx_t zq = (fx_t)llroundl((long double)p.hn * ldexpl(1.0L, c.z.frac_bits) / (long double)pt[C_Z]);
            assert_int_equal(q->z[k], fx_one(&c.z) - zq);
            assert_int_equal(q->hq[k], pt[C_Z]);
            for (int t = 0; t < 2; t++) {
                const fx_t *ep = p.p[e[k][t][0]][e[k][t][1]];
                assert_int_equal(q->ex[k][t], QDIV(ep[C_X], ep[C_Z]));
                assert_int_equal(q->ey[k][t], QDIV(ep[C_Y], ep[C_Z]));
            }
        }
#undef QDIV
        free(b);
    }
}

/* The flatness test on the rational piece against the float twin's
 * (lcf_flat_exact, src/engines/engine_float.c) on the same numbers: random curved
 * homogeneous pieces, the same decision and split direction. */
static void test_exact_flat_twin(void **state)
{
    (void)state;
    rtl_config_t c;
    cfg_default(&c);
    c.su_projection = RTL_PROJ_EXACT;
    int nflat = 0, nsplit = 0;
    for (int n = 0; n < 4000; n++) {
        rtl_piece_t p;
        double bow = (double)(rnd64() % 1000) / 1000.0, sz = 0.5 + (double)(rnd64() % 4000) / 1000.0;
        make_piece(&p, &c, 5.0, sz, 7.0, sz * 0.8, bow * 0.3, bow * 0.2);
        spatch_t sp;
        memset(&sp, 0, sizeof sp);
        double dh = (double)(rnd64() % 300) / 1000.0, curv = (double)(rnd64() % 20) / 1000.0;
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) {
                double h = 1.0 - dh * (i + j) / 6.0 - curv * ((i == 1 || i == 2) + (j == 1 || j == 2));
                fx_t H = fx_from_double(h, &c.h, c.overflow, NULL);
                fx_t X = fx_from_double(fx_to_double(p.p[i][j][C_X], &c.xy) * h, &c.xy, c.overflow, NULL);
                fx_t Y = fx_from_double(fx_to_double(p.p[i][j][C_Y], &c.xy) * h, &c.xy, c.overflow, NULL);
                p.p[i][j][C_X] = X, p.p[i][j][C_Y] = Y, p.p[i][j][C_Z] = H;
                sp.h[i][j] = v3(fx_to_double(X, &c.xy), fx_to_double(Y, &c.xy), fx_to_double(H, &c.h));
            }
        p.hn = fx_from_double(0.01, &c.h, c.overflow, NULL);
        p.ztol = fx_from_double(1e-3, &c.z, c.overflow, NULL);
        sp.hn = fx_to_double(p.hn, &c.h);
        int dr = -1, df = -1;
        int fr = su_flat_exact(&p, &c, &dr);
        int ff = lcf_flat_exact(&sp, fx_to_double(9 * (fx_t)llround(ldexp(c.su_flatness_px, c.xy.frac_bits)), &c.xy) / 9.0,
                                fx_to_double(p.ztol, &c.z), &df);
        if (fr != ff || (!fr && dr != df))
            fail_msg("piece %d: rtl flat %d dir %d, float flat %d dir %d", n, fr, dr, ff, df);
        nflat += fr;
        nsplit += !fr;
    }
    print_message("# exact flatness, rtl against float: %d flat, %d split, all agree\n", nflat, nsplit);
    assert_true(nflat > 100 && nsplit > 100);
}

/* ---- the narrow paths: SPLIT in int32 lanes, PROJECT and SHADE without
 * their wide arithmetic and clamps for a piece in range ----
 * Formats of at most 29 bits (SU_NARROW_BITS; a quarter at exactly 29, the
 * edge where int32 sums of results could overflow) run SPLIT in int32 lanes;
 * pieces in range and at their formats' ends (rounding overflows there), and
 * one piece in six with a control point outside its format, some beyond
 * int32, which must take the wide path. Against the fitting typing above. */
/* X 2^fh / H rounded to nearest, ties away from zero, in 128 bits (H < 1
 * divides as 1), as PROJECT's divider; saturates beyond int64. */
static fx_t ref_div(fx_t X, fx_t H, unsigned fh)
{
    i128 n = (i128)X * ((i128)1 << fh), d = H > 0 ? H : 1;
    i128 an = n < 0 ? -n : n, q = an / d, r = an % d;
    q += 2 * r >= d;
    q = n < 0 ? -q : q;
    return q > INT64_MAX ? INT64_MAX : q < -INT64_MAX ? -INT64_MAX : (fx_t)q;
}

/* Each control point of p redrawn in its format (fmt[c]); mode 0: three in
 * four at the top (where rounding overflows), mode 1: one in four at the
 * bottom, else uniform. */
static void fill_ends(rtl_piece_t *p, const fx_fmt_t *const fmt[RTL_NCOMP], int mode)
{
    fx_t *v = &p->p[0][0][0];
    for (int n = 0; n < 16 * RTL_NCOMP; n++) {
        const fx_fmt_t *f = fmt[n % RTL_NCOMP];
        int r = rnd_int(0, 3);
        v[n] = mode == 0 && r > 0 ? fx_max(f) - rnd_int(0, 1) : mode == 1 && r == 0 ? fx_min(f) + rnd_int(0, 1) : rnd_in(f);
    }
}

/* The whole split by ref_split_curve_fit: lo and hi's control points (the
 * rest of them is not written), the values that did not fit counted. */
static void ref_split_piece(const rtl_piece_t *p, int dir, const rtl_config_t *c, const fx_fmt_t *const fmt[RTL_NCOMP],
                            rtl_piece_t *lo, rtl_piece_t *hi, uint64_t *ovf)
{
    for (int t = 0; t < 4; t++)
        for (int k = 0; k < RTL_NCOMP; k++) {
            fx_t cv[4], q[4], r[4];
            for (int e = 0; e < 4; e++)
                cv[e] = dir == 0 ? p->p[e][t][k] : p->p[t][e][k];
            ref_split_curve_fit(cv, q, r, c->su_rounding, c->su_split_form == RTL_SPLIT_HALVES, fmt[k], c->overflow, ovf);
            for (int e = 0; e < 4; e++) {
                *(dir == 0 ? &lo->p[e][t][k] : &lo->p[t][e][k]) = q[e];
                *(dir == 0 ? &hi->p[e][t][k] : &hi->p[t][e][k]) = r[e];
            }
        }
}

static fx_fmt_t narrow_fmt(int is_signed, int min_w)
{
    int w = rnd_int(0, 3) == 0 ? SU_NARROW_BITS : rnd_int(min_w, SU_NARROW_BITS);
    int frac = rnd_int(w / 3, w - 1 - is_signed);
    return (fx_fmt_t){(uint8_t)(w - frac - is_signed), (uint8_t)frac, (uint8_t)is_signed};
}

static void test_split_narrow_random(void **state)
{
    (void)state;
    int n_over = 0, n_wide = 0, n_clean = 0;
    for (int n = 0; n < 6000; n++) {
        rtl_config_t c;
        cfg_default(&c);
        c.xy = narrow_fmt(1, 10);
        c.z = narrow_fmt(0, 8);
        c.w = narrow_fmt(1, 10);
        c.h = (fx_fmt_t){1, (uint8_t)rnd_int(12, 25), 0};
        c.su_projection = rnd_int(0, 1) ? RTL_PROJ_EXACT : RTL_PROJ_AFFINE;
        c.su_rounding = (fx_round_t)rnd_int(FX_TRUNC, FX_HALF_EVEN);
        c.su_split_form = rnd_int(0, 1) ? RTL_SPLIT_HALVES : RTL_SPLIT_PAPER;
        c.overflow = rnd_int(0, 1) ? FX_WRAP : FX_SATURATE;
        int exact = c.su_projection == RTL_PROJ_EXACT;
        const fx_fmt_t *fmt[RTL_NCOMP] = {&c.xy, &c.xy, exact ? &c.h : &c.z, &c.w, &c.w, &c.w};
        rtl_piece_t p, lo, hi, a, rlo, rhi;
        random_piece(&p, &c);
        fill_ends(&p, fmt, n % 3);
        int wide = n % 6 == 5;
        if (wide) { /* one point out of its format: just beyond, or beyond int32 */
            int k = rnd_int(0, RTL_NCOMP - 1);
            fx_t out = rnd_int(0, 1) ? fx_max(fmt[k]) + rnd_int(1, 3) : ((fx_t)1 << 33) + rnd_int(0, 1000);
            p.p[rnd_int(0, 3)][rnd_int(0, 3)][k] = rnd_int(0, 1) ? out : -out;
        }
        int dir = rnd_int(0, 1);
        uint64_t ovf = 0, ref_ovf = 0;
        su_split_piece_cfg(&p, dir, &c, &lo, &hi, &ovf);
        ref_split_piece(&p, dir, &c, fmt, &rlo, &rhi, &ref_ovf);
        const fx_t *gl = &lo.p[0][0][0], *gh = &hi.p[0][0][0], *wl = &rlo.p[0][0][0], *wh = &rhi.p[0][0][0];
        for (int v = 0; v < 16 * RTL_NCOMP; v++)
            if (gl[v] != wl[v] || gh[v] != wh[v])
                fail_msg("narrow piece %d dir %d point %d comp %d: lo %lld/%lld hi %lld/%lld", n, dir, v / RTL_NCOMP,
                         v % RTL_NCOMP, (long long)gl[v], (long long)wl[v], (long long)gh[v], (long long)wh[v]);
        assert_int_equal(ovf, ref_ovf);
        assert_int_equal(lo.depth, p.depth + 1);
        assert_int_equal(hi.ztol, p.ztol);
        n_wide += wide;
        n_over += !wide && ovf > 0;
        n_clean += !wide && ovf == 0;
        a = p;
        su_split_piece_cfg(&a, dir, &c, &a, &hi, NULL);
        assert_memory_equal(a.p, lo.p, sizeof a.p);
    }
    print_message("# narrow split: %d in range without overflow, %d with, %d out of range\n", n_clean, n_over, n_wide);
    assert_true(n_over > 300 && n_clean > 300 && n_wide > 300);
}

/* The block's PROJECT and SHADE of a flat exact piece, in range and with
 * points out of range (world points beyond cfg.w in z, which the shader clamps; X
 * beyond cfg.xy, so the quotients saturate): the quad's quotients against a
 * division in 128 bits fitted here, its intensities and Phong normals against
 * su_shade_corner_n, which always clamps. */
static void test_bench_range_paths(void **state)
{
    (void)state;
    static const int ci[4] = {0, 3, 3, 0}, cj[4] = {0, 0, 3, 3};
    static const int e[4][2][2] = {{{1, 0}, {2, 0}}, {{3, 1}, {3, 2}}, {{2, 3}, {1, 3}}, {{0, 2}, {0, 1}}};
    for (int v = 0; v < 3; v++) {
        rtl_config_t c;
        cfg_default(&c);
        c.su_projection = RTL_PROJ_EXACT;
        c.shade_model = 1;
        rtl_piece_t p;
        exact_plane(&p, &c);
        if (v == 1) { /* world points beyond cfg.w at corners 0 and 2 */
            p.p[0][0][C_WZ] = fx_max(&c.w) + ((fx_t)1 << 22);
            p.p[3][3][C_WZ] = fx_min(&c.w) - ((fx_t)3 << 21);
        } else if (v == 2) { /* X beyond cfg.xy from the second column on, still bilinear */
            for (int i = 1; i < 4; i++)
                for (int j = 0; j < 4; j++)
                    p.p[i][j][C_X] = p.p[0][j][C_X] + i * (fx_max(&c.xy) / 2 + 1);
        }
        bench_t *b = bench_new(&c, &p, 1);
        while (!b->ps_eol && b->ticks < 10000)
            bench_cycle(b);
        assert_int_equal(b->nq, 1);
        const rtl_quad_t *q = &b->q[0];
        su_cfg_t sc = rtl_su_cfg(&c);
        uint64_t ovf = 0;
#define QDIV(X, H) fx_fit(ref_div(X, H, c.h.frac_bits), &c.xy, c.overflow, &ovf)
        /* the 12 points the quad carries: corner k (t = -1), edge k's t = 0, 1 */
        for (int m = 0; m < 12; m++) {
            int k = m / 3, t = m % 3 - 1;
            const fx_t *pt = t < 0 ? p.p[ci[k]][cj[k]] : p.p[e[k][t][0]][e[k][t][1]];
            assert_int_equal(t < 0 ? q->x[k] : q->ex[k][t], QDIV(pt[C_X], pt[C_Z]));
            assert_int_equal(t < 0 ? q->y[k] : q->ey[k][t], QDIV(pt[C_Y], pt[C_Z]));
        }
        for (int k = 0; k < 4; k++) {
            fx_t nr[3];
            assert_int_equal(q->a[k], su_shade_corner_n(&p, ci[k], cj[k], &b->su.k, &sc, nr));
            assert_memory_equal(q->n[k], nr, sizeof nr);
        }
#undef QDIV
        assert_int_equal(b->su.ovf, ovf);
        assert_true(v != 2 || ovf > 0);
        free(b);
    }
}

PL_TEST_MAIN(NULL, NULL, test_test_adds, test_split_bitexact, test_split_fit_random, test_flat_exact_random,
             test_split_exact_rational, test_exact_decisions, test_exact_flat_piece, test_exact_flat_twin,
             test_split_convergence, test_flatness, test_init_validation, test_bench_flat_piece, test_bench_one_split,
             test_bench_decisions, test_bench_curved, test_bench_backpressure, test_bench_adders, test_bench_spill,
             test_bench_depth_limit, test_bench_split_fit, test_shade_exact, test_shade_teapot,
             test_split_narrow_random, test_bench_range_paths)
