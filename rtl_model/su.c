/* su.c - Bernstein subdivision unit (SU): see su.h for the contract.
 *
 * Cycle costs (one unit_count per tick):
 *   TEST    ceil(su_test_adds() / su.adders) ticks, with su.cull_backfaces
 *           ceil((su_test_adds() + su_cull_adds()) / su.adders); the tick that
 *           takes the piece (from the stack or the input FIFO) is its first cycle;
 *   SPLIT   ceil(144 / su.adders) ticks;
 *   SHADE   4 * su.shade_cycles ticks, corner k's intensity applied on tick
 *           (k + 1) * su.shade_cycles;
 *   OUT_SG, OUT_PS  1 tick per transfer, stall_out while the FIFO is full;
 *   SPILL   after the SPLIT whose push finds the on-chip stack full: stall_out
 *           until the MEM_SPILL write is done; the tick that sees it done pushes
 *           and starts TEST of the low half (busy);
 *   FILL    the tick that finds the on-chip stack empty issues the read
 *           (stall_in), stall_in until done; the tick that sees it done pops
 *           and starts TEST (busy);
 *   EOL     pop (1), forward to out_sg (1), forward to out_ps (1), each
 *           stall_out while its FIFO is full.
 */
#include "su.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

/* fx_fit(v, f, ovp, ovf) with f's range [lo, hi] already at hand (f may be
 * NULL only with the full int64 range, which fits everything). */
static inline fx_t fit_range(fx_t v, fx_t lo, fx_t hi, const fx_fmt_t *f, fx_overflow_t ovp, uint64_t *ovf)
{
    return v >= lo && v <= hi ? v : fx_fit_out(v, f, ovp, ovf);
}

/* ---- adder operations of TEST, as performed by hull_core, decide and
 * flat_core below (each counts them as it goes; the test bench checks the
 * count against this constant):
 *   bounds: 15 points beyond the first, x and y each against min and max:
 *           15 * 4                                                    =  60
 *   decision compares: xmax<0.5, xmin>W-0.5, ymax<yc, ymin>H-0.5,
 *           ymin>yc                                                   =   5
 *   9 * ztol = (ztol<<3) + ztol                                       =   1
 *   flatness, 12 non-corner points * 3 components (x, y, z), each:
 *           weighted corners: every non-corner point has weights whose
 *           non-zero terms cost 3 adds in all: on an edge two terms
 *           {6, 3}: 6 = (P<<2)+(P<<1) 1 add, 3 = (P<<1)+P 1 add, sum 1 add;
 *           inside four terms {4,2,2,1} (in some order): shifts only, sum
 *           3 adds                                                   -> 3
 *           9 P = (P<<3) + P                                         -> 1
 *           9 P - combination                                        -> 1
 *           |D| <= T as one add: D - T if D >= 0, else D + T, sign   -> 1
 *           12 * 3 * 6                                                = 216
 *   direction, u and v, 8 points (i in {1,2}, j in 0..3) * 3 components:
 *           3 P = (P<<1)+P 1, chord (2 P0 + P3 or P0 + 2 P3) 1,
 *           subtract 1, abs (conditional negate) 1                   -> 4
 *           max over 16 xy values: 15 compares, over 8 z values: 7
 *           2 * (8 * 3 * 4 + 15 + 7)                                  = 236
 *   du >= dv                                                          =   1
 *                                                              total  = 519
 * Every TEST performs all of them (the datapath has no early exit). */
#define SU_TEST_ADDS (15u * 4u + 5u + 1u + 12u * 3u * 6u + 2u * (8u * 3u * 4u + 15u + 7u) + 1u)
#define SU_SPLIT_ADDS (4u * 6u * RTL_NCOMP) /* 144, as su.h; also the shifts */

uint32_t su_test_adds(void) { return SU_TEST_ADDS; }

/* ---- the back-face test's datapath operations (su.h), with su.cull_backfaces:
 *   per control-net quad (9): diagonals d1, d2 in x and y: 4 subtractions;
 *           d1.x * d2.y and d1.y * d2.x: 2 multiplies (each counted as one
 *           operation, as if the adders also formed products; a design with
 *           separate multipliers would spend fewer adder cycles); their
 *           difference: 1 subtraction; A > 0: 1 compare              -> 8
 *           9 * 8                                                     =  72
 *   the AND of the 9 signs is logic, not counted.
 * Widths: xy values of width W bits give differences of W + 1 bits and
 * products of 2 W + 2 bits; A needs 2 W + 3 bits, so the model forms it in
 * 128-bit arithmetic (int64 would suffice only up to W = 30; W is at most
 * 48 here). */
#define SU_CULL_ADDS (9u * (4u + 2u + 1u + 1u))

uint32_t su_cull_adds(void) { return SU_CULL_ADDS; }

__extension__ typedef __int128 su_i128; /* GCC and Clang; exact for any xy width here */

int su_backfacing(const rtl_piece_t *p)
{
    int back = 1;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            su_i128 d1x = (su_i128)p->p[i + 1][j + 1][C_X] - p->p[i][j][C_X];
            su_i128 d1y = (su_i128)p->p[i + 1][j + 1][C_Y] - p->p[i][j][C_Y];
            su_i128 d2x = (su_i128)p->p[i][j + 1][C_X] - p->p[i + 1][j][C_X];
            su_i128 d2y = (su_i128)p->p[i][j + 1][C_Y] - p->p[i + 1][j][C_Y];
            back &= d1x * d2y - d1y * d2x > 0;
        }
    return back;
}



/* Bytes of one piece in memory, every field rounded up to whole bytes:
 *   16 control points * (x, y: 2 * ceil(xy width / 8)
 *                        + z: ceil(z width / 8)
 *                        + wx, wy, wz: 3 * ceil(w width / 8))
 *   + ztol: ceil(z width / 8) + depth: 1 + link: 4.
 * Defaults (xy 24, z 24, w 24 bits): 16 * 18 + 3 + 1 + 4 = 296. The validation
 * sideband (pid and parameter box, rtl.h) is the model's, not the design's:
 * not counted. */
uint32_t rtl_piece_bytes(const rtl_config_t *cfg)
{
    uint32_t bxy = (uint32_t)(fx_width(&cfg->xy) + 7) / 8;
    uint32_t bz = (uint32_t)(fx_width(&cfg->z) + 7) / 8;
    uint32_t bw = (uint32_t)(fx_width(&cfg->w) + 7) / 8;
    if (cfg->su_projection == RTL_PROJ_EXACT) {
        /* exact: H in place of z, and n' beside ztol (299 at the defaults) */
        uint32_t bh = (uint32_t)(fx_width(&cfg->h) + 7) / 8;
        return 16u * (2u * bxy + bh + 3u * bw) + bz + bh + 1u + 4u;
    }
    return 16u * (2u * bxy + bz + 3u * bw) + bz + 1u + 4u;
}

static int is_exact(const su_cfg_t *c) { return c->su_projection == RTL_PROJ_EXACT; }

/* ---- split ---- */

/* A component's format in SPLIT. */
static const fx_fmt_t *comp_fmt(const su_cfg_t *cfg, int c)
{
    return c <= C_Y ? &cfg->xy : c != C_Z ? &cfg->w : is_exact(cfg) ? &cfg->h : &cfg->z;
}

/* One curve; every computed value is fitted to [lo, hi] by fx_fit's rule (f,
 * ovp, counted into *ovf), so each register of the datapath holds an
 * in-range value; lo = INT64_MIN, hi = INT64_MAX fits nothing. Every shift
 * is rounded by rnd. Inline so that each rounding (a constant in the callers
 * below) gets its own straight-line code. */
static inline void split_curve_fit(const fx_t p[4], fx_t q[4], fx_t r[4], fx_round_t rnd, int halves, fx_t lo,
                                   fx_t hi, const fx_fmt_t *f, fx_overflow_t ovp, uint64_t *ovf)
{
#define FIT(v) fit_range((v), lo, hi, f, ovp, ovf)
    fx_t p0 = p[0], p3 = p[3], q1, r2, m, q2, r1, q3;
    q1 = FIT(fx_shr(p0 + p[1], 1, rnd));
    r2 = FIT(fx_shr(p[2] + p3, 1, rnd));
    if (halves) {
        /* su.split_form = halves: every shift is a halving of a sum. */
        m = FIT(fx_shr(p[1] + p[2], 1, rnd));
        q2 = FIT(fx_shr(q1 + m, 1, rnd));
        r1 = FIT(fx_shr(m + r2, 1, rnd));
    } else {
        /* su.split_form = paper: M = (P1 + P2) / 4, Q2 = Q1 / 2 + M, R1 = M + R2 / 2. */
        m = FIT(fx_shr(p[1] + p[2], 2, rnd));
        q2 = FIT(fx_shr(q1, 1, rnd) + m);
        r1 = FIT(m + fx_shr(r2, 1, rnd));
    }
    q3 = FIT(fx_shr(q2 + r1, 1, rnd));
#undef FIT
    q[0] = p0;
    q[1] = q1;
    q[2] = q2;
    q[3] = q3;
    r[0] = q3;
    r[1] = r1;
    r[2] = r2;
    r[3] = p3;
}

void su_split_curve(const fx_t p[4], fx_t q[4], fx_t r[4], fx_round_t rnd)
{
    split_curve_fit(p, q, r, rnd, 0, INT64_MIN, INT64_MAX, NULL, FX_SATURATE, NULL);
}

void su_split_curve_form(const fx_t p[4], fx_t q[4], fx_t r[4], fx_round_t rnd, rtl_split_form_t form)
{
    split_curve_fit(p, q, r, rnd, form == RTL_SPLIT_HALVES, INT64_MIN, INT64_MAX, NULL, FX_SATURATE, NULL);
}

/* The 24 curves of one direction with a constant rounding. Curve (t, c) reads
 * and writes only control points [k][t][c] (dir 0) or [t][k][c] (dir 1),
 * k = 0..3, and reads all four before writing, so in may alias lo or hi. */
static inline void split_curves(const rtl_piece_t *in, int dir, fx_round_t rnd, rtl_piece_t *lo, rtl_piece_t *hi,
                                const su_cfg_t *cfg, uint64_t *ovf)
{
    fx_overflow_t ovp = cfg ? cfg->overflow : FX_SATURATE;
    int halves = cfg && cfg->su_split_form == RTL_SPLIT_HALVES;
    for (int c = 0; c < RTL_NCOMP; c++) {
        const fx_fmt_t *f = NULL;
        fx_t flo = INT64_MIN, fhi = INT64_MAX;
        if (cfg) {
            f = comp_fmt(cfg, c);
            flo = fx_min(f);
            fhi = fx_max(f);
        }
        for (int t = 0; t < 4; t++) {
            fx_t p[4], q[4], r[4];
            for (int k = 0; k < 4; k++)
                p[k] = dir == 0 ? in->p[k][t][c] : in->p[t][k][c];
            split_curve_fit(p, q, r, rnd, halves, flo, fhi, f, ovp, ovf);
            for (int k = 0; k < 4; k++) {
                if (dir == 0) {
                    lo->p[k][t][c] = q[k];
                    hi->p[k][t][c] = r[k];
                } else {
                    lo->p[t][k][c] = q[k];
                    hi->p[t][k][c] = r[k];
                }
            }
        }
    }
}

/* The network of split_curve_fit on lane n of a0..a3 (type T, shift SHR, a
 * constant rounding rnd and form halves), with SU_OUT(v) nonzero for a
 * value outside the lane's range ORed into bad, into q1..q3[n], r1, r2[n].
 * One text for the int64 and the int32 lanes. */
#define SU_SPLIT_NET(T, SHR)                                                                                  \
    T p0 = a0[n], p1 = a1[n], p2 = a2[n], p3 = a3[n];                                                        \
    T vq1 = SHR(p0 + p1, 1, rnd), vr2 = SHR(p2 + p3, 1, rnd), m, vq2, vr1;                                   \
    if (halves) {                                                                                             \
        m = SHR(p1 + p2, 1, rnd);                                                                             \
        vq2 = SHR(vq1 + m, 1, rnd);                                                                           \
        vr1 = SHR(m + vr2, 1, rnd);                                                                           \
    } else {                                                                                                  \
        m = SHR(p1 + p2, 2, rnd);                                                                             \
        vq2 = SHR(vq1, 1, rnd) + m;                                                                           \
        vr1 = m + SHR(vr2, 1, rnd);                                                                           \
    }                                                                                                         \
    T vq3 = SHR(vq2 + vr1, 1, rnd);                                                                           \
    bad |= SU_OUT(vq1) | SU_OUT(vr2) | SU_OUT(m) | SU_OUT(vq2) | SU_OUT(vr1) | SU_OUT(vq3);                  \
    q1[n] = vq1;                                                                                              \
    q2[n] = vq2;                                                                                              \
    q3[n] = vq3;                                                                                              \
    r1[n] = vr1;                                                                                              \
    r2[n] = vr2;

/* The fast path of split_curves: the same 24 curves as lanes, each shift
 * rounded by rnd (a constant in every caller), nothing fitted. Lane n reads
 * a0[n] .. a3[n] and writes q0..q3[n], r0..r3[n] (arrays apart from the
 * inputs). Returns nonzero if any computed value lies outside its lane's
 * range [lo[n], lo[n] + span[n]]; then the caller discards the lanes and
 * runs split_curves, whose fitting is the identity on in-range values, so
 * both give the same integers whenever this one is kept. */
static inline uint64_t split_lanes(const fx_t *a0, const fx_t *a1, const fx_t *a2, const fx_t *a3, fx_t *q0,
                                   fx_t *q1, fx_t *q2, fx_t *q3, fx_t *r0, fx_t *r1, fx_t *r2, fx_t *r3, int nl,
                                   const fx_t *lo, const uint64_t *span, fx_round_t rnd, int halves)
{
    uint64_t bad = 0;
#define SU_OUT(v) ((uint64_t)(v) - (uint64_t)lo[n] > span[n])
    for (int n = 0; n < nl; n++) {
        SU_SPLIT_NET(fx_t, fx_shr)
        q0[n] = p0;
        r0[n] = vq3;
        r3[n] = p3;
    }
#undef SU_OUT
    return bad;
}

/* All 24 curves of direction dir by split_lanes into lo and hi (which may
 * alias in: the results go to locals first); 0 if kept, else nonzero and
 * lo, hi and in untouched. Direction u: curve (t, c) is [k][t][c], k = 0..3,
 * so the lanes are the 24 values of each row p[k]; direction v: [t][k][c],
 * four groups of 6 lanes. */
static inline int split_fast(const rtl_piece_t *in, int dir, fx_round_t rnd, int halves, rtl_piece_t *lo,
                             rtl_piece_t *hi, const fx_t lo6[RTL_NCOMP], const uint64_t span6[RTL_NCOMP])
{
    fx_t q[4][4][RTL_NCOMP], r[4][4][RTL_NCOMP];
    uint64_t bad = 0;
    if (dir == 0) {
        fx_t lo24[4 * RTL_NCOMP];
        uint64_t span24[4 * RTL_NCOMP];
        for (int n = 0; n < 4 * RTL_NCOMP; n++) {
            lo24[n] = lo6[n % RTL_NCOMP];
            span24[n] = span6[n % RTL_NCOMP];
        }
        bad = split_lanes(in->p[0][0], in->p[1][0], in->p[2][0], in->p[3][0], q[0][0], q[1][0], q[2][0], q[3][0],
                          r[0][0], r[1][0], r[2][0], r[3][0], 4 * RTL_NCOMP, lo24, span24, rnd, halves);
    } else {
        for (int t = 0; t < 4; t++)
            bad |= split_lanes(in->p[t][0], in->p[t][1], in->p[t][2], in->p[t][3], q[t][0], q[t][1], q[t][2],
                               q[t][3], r[t][0], r[t][1], r[t][2], r[t][3], RTL_NCOMP, lo6, span6, rnd, halves);
    }
    if (bad)
        return 1;
    memcpy(lo->p, q, sizeof q);
    memcpy(hi->p, r, sizeof r);
    return 0;
}

/* The narrow path's lanes: split_lanes on int32, 4 * RTL_NCOMP lanes, the
 * rounding and the form constants in every caller, so that the compiler
 * vectorises the loop. Returns nonzero if a result left its lane's range. */
#if defined(__GNUC__)
#define SU_ALWAYS_INLINE __attribute__((always_inline)) /* one copy per constant rounding and form */
#else
#define SU_ALWAYS_INLINE
#endif
static inline SU_ALWAYS_INLINE uint32_t lanes32(const int32_t *a0, const int32_t *a1, const int32_t *a2,
                                                const int32_t *a3, int32_t *restrict q1, int32_t *restrict q2,
                                                int32_t *restrict q3, int32_t *restrict r1, int32_t *restrict r2,
                                                const su_lanes_t *L, fx_round_t rnd, int halves)
{
    uint32_t bad = 0;
    /* in range iff v - lo <= span = 2^k - 1 (every format's span), i.e. no
     * bit of ~span set in v - lo */
#define SU_OUT(v) (((uint32_t)(v) - (uint32_t)L->lo32[n]) & ~L->span32[n])
    for (int n = 0; n < 4 * RTL_NCOMP; n++) {
        SU_SPLIT_NET(int32_t, fx_shr32)
    }
#undef SU_OUT
    return bad;
}
#undef SU_SPLIT_NET

/* The narrow path: the same 24 curves as split_fast in int32 lanes, for a
 * piece whose control points all lie in their formats of at most
 * SU_NARROW_BITS bits (L->narrow), so every input converts exactly and every
 * sum and result stays within int32 (each result is within 1 of its format's
 * range before the check). Lane n = t * RTL_NCOMP + c holds curve (t, c)
 * whatever the direction, so both directions run the same 24 lanes. The same
 * integers and the same rejection rule as split_lanes: 0 if kept, else
 * nonzero and lo, hi untouched. */
static int split_narrow(const rtl_piece_t *in, int dir, fx_round_t rnd, int halves, rtl_piece_t *lo, rtl_piece_t *hi,
                        const su_lanes_t *L)
{
    enum { NL = 4 * RTL_NCOMP };
    int32_t a[4][NL], q1[NL], q2[NL], q3[NL], r1[NL], r2[NL];
    /* Curve (t, c) of direction u is [k][t][c], of v [t][k][c]: the lanes of
     * control point k are row p[k] (u), or the rows p[t][k] side by side (v),
     * gathered whole into w and narrowed in one loop. */
    fx_t w[4][NL];
    if (dir == 0)
        memcpy(w, in->p, sizeof w);
    else
        for (int k = 0; k < 4; k++)
            for (int t = 0; t < 4; t++)
                memcpy(&w[k][t * RTL_NCOMP], in->p[t][k], sizeof in->p[t][k]);
    for (int k = 0; k < 4; k++)
        for (int n = 0; n < NL; n++)
            a[k][n] = (int32_t)w[k][n];
    uint32_t bad;
#define SU_LANES(r, h) lanes32(a[0], a[1], a[2], a[3], q1, q2, q3, r1, r2, L, r, h)
    switch (rnd) {
    case FX_TRUNC: bad = halves ? SU_LANES(FX_TRUNC, 1) : SU_LANES(FX_TRUNC, 0); break;
    case FX_HALF_UP: bad = halves ? SU_LANES(FX_HALF_UP, 1) : SU_LANES(FX_HALF_UP, 0); break;
    default: bad = halves ? SU_LANES(FX_HALF_EVEN, 1) : SU_LANES(FX_HALF_EVEN, 0); break; /* fx_shr's rule */
    }
#undef SU_LANES
    if (bad)
        return 1;
    /* lo = (P0, Q1, Q2, Q3), hi = (Q3, R1, R2, P3) along the curves, widened
     * into w and wh, then scattered as gathered */
    fx_t wh[4][NL];
    for (int n = 0; n < NL; n++) {
        w[0][n] = a[0][n];
        w[1][n] = q1[n];
        w[2][n] = q2[n];
        w[3][n] = q3[n];
        wh[0][n] = q3[n];
        wh[1][n] = r1[n];
        wh[2][n] = r2[n];
        wh[3][n] = a[3][n];
    }
    if (dir == 0) {
        memcpy(lo->p, w, sizeof w);
        memcpy(hi->p, wh, sizeof wh);
    } else {
        for (int k = 0; k < 4; k++)
            for (int t = 0; t < 4; t++) {
                memcpy(lo->p[t][k], &w[k][t * RTL_NCOMP], sizeof lo->p[t][k]);
                memcpy(hi->p[t][k], &wh[k][t * RTL_NCOMP], sizeof hi->p[t][k]);
            }
    }
    return 0;
}

/* split_narrow (a piece in range, narrow formats) or split_fast for a
 * constant rounding and form, then split_curves if the lanes left a format. */
static inline void split_dispatch(const rtl_piece_t *in, int dir, fx_round_t rnd, rtl_piece_t *lo, rtl_piece_t *hi,
                                  const su_cfg_t *cfg, uint64_t *ovf, const su_lanes_t *L, int in_range)
{
    int halves = cfg && cfg->su_split_form == RTL_SPLIT_HALVES;
    int bad;
    if (L->narrow && in_range)
        bad = split_narrow(in, dir, rnd, halves, lo, hi, L);
    else
        bad = halves ? split_fast(in, dir, rnd, 1, lo, hi, L->lo, L->span)
                     : split_fast(in, dir, rnd, 0, lo, hi, L->lo, L->span);
    if (bad)
        split_curves(in, dir, rnd, lo, hi, cfg, ovf);
}

/* SPLIT's ranges for cfg; without cfg the whole int64 range, not narrow. */
static void split_ranges(const su_cfg_t *cfg, su_lanes_t *L)
{
    L->narrow = cfg != NULL;
    for (int c = 0; c < RTL_NCOMP; c++) {
        if (cfg) {
            const fx_fmt_t *f = comp_fmt(cfg, c);
            L->lo[c] = fx_min(f);
            L->span[c] = (uint64_t)fx_max(f) - (uint64_t)fx_min(f);
            L->narrow &= fx_width(f) <= SU_NARROW_BITS;
        } else {
            L->lo[c] = INT64_MIN;
            L->span[c] = UINT64_MAX;
        }
    }
    for (int n = 0; n < 4 * RTL_NCOMP; n++) {
        L->lo32[n] = L->narrow ? (int32_t)L->lo[n % RTL_NCOMP] : 0;
        L->span32[n] = L->narrow ? (uint32_t)L->span[n % RTL_NCOMP] : 0;
    }
}

/* 1 if every control point of p lies in its component's range of L. */
static int piece_in_range(const rtl_piece_t *p, const su_lanes_t *L)
{
    /* v - lo <= span = 2^k - 1 iff no bit of ~span is set in v - lo */
    uint64_t bad = 0, lo[RTL_NCOMP], out[RTL_NCOMP];
    for (int c = 0; c < RTL_NCOMP; c++) {
        lo[c] = (uint64_t)L->lo[c];
        out[c] = ~L->span[c];
    }
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            for (int c = 0; c < RTL_NCOMP; c++)
                bad |= ((uint64_t)p->p[i][j][c] - lo[c]) & out[c];
    return !bad;
}

/* cfg == NULL: no fitting. Every control point of lo and hi is written by the
 * curves; the fields before them (kind, depth, line, ztol, the sideband and the
 * padding) are copied from in, as a whole-struct copy would. The sideband's
 * box halves in the split direction (rtl.h): lo 2 u0, hi 2 u0 + 1, ul + 1
 * (v likewise); unsigned, so it wraps beyond 32 levels. in_range: every
 * control point of in lies in L's ranges (then lo and hi do too: the values
 * kept are in range or fitted, and P0, P3 are in's). */
static void split_piece_fit(const rtl_piece_t *in, int dir, fx_round_t rnd, rtl_piece_t *lo, rtl_piece_t *hi,
                            const su_cfg_t *cfg, uint64_t *ovf, const su_lanes_t *L, int in_range)
{
    uint8_t depth = (uint8_t)(in->depth + 1);
    uint32_t u0 = in->u0, v0 = in->v0;
    uint8_t ul = in->ul, vl = in->vl;
    if (lo != in)
        memcpy(lo, in, offsetof(rtl_piece_t, p));
    if (hi != in)
        memcpy(hi, in, offsetof(rtl_piece_t, p));
    switch (rnd) {
    case FX_TRUNC: split_dispatch(in, dir, FX_TRUNC, lo, hi, cfg, ovf, L, in_range); break;
    case FX_HALF_UP: split_dispatch(in, dir, FX_HALF_UP, lo, hi, cfg, ovf, L, in_range); break;
    default: split_dispatch(in, dir, FX_HALF_EVEN, lo, hi, cfg, ovf, L, in_range); break; /* fx_shr's rule for any other value */
    }
    lo->kind = hi->kind = K_ITEM;
    lo->depth = hi->depth = depth;
    if (dir == 0) {
        lo->u0 = 2u * u0;
        hi->u0 = 2u * u0 + 1u;
        lo->ul = hi->ul = (uint8_t)(ul + 1);
    } else {
        lo->v0 = 2u * v0;
        hi->v0 = 2u * v0 + 1u;
        lo->vl = hi->vl = (uint8_t)(vl + 1);
    }
}

void su_split_piece(const rtl_piece_t *in, int dir, fx_round_t rnd, rtl_piece_t *lo, rtl_piece_t *hi)
{
    su_lanes_t L;
    split_ranges(NULL, &L);
    split_piece_fit(in, dir, rnd, lo, hi, NULL, NULL, &L, 0);
}

void su_split_piece_cfg(const rtl_piece_t *in, int dir, const rtl_config_t *cfg, rtl_piece_t *lo, rtl_piece_t *hi,
                        uint64_t *ovf)
{
    uint64_t n = 0;
    su_cfg_t sc = rtl_su_cfg(cfg);
    su_lanes_t L;
    split_ranges(&sc, &L);
    split_piece_fit(in, dir, cfg->su_rounding, lo, hi, &sc, &n, &L, piece_in_range(in, &L));
    if (ovf)
        *ovf += n;
}

/* ---- test ---- */

static void hull_core(const rtl_piece_t *p, fx_t *x0, fx_t *x1, fx_t *y0, fx_t *y1, uint32_t *adds)
{
    *x0 = *x1 = p->p[0][0][C_X];
    *y0 = *y1 = p->p[0][0][C_Y];
    for (int n = 1; n < 16; n++) {
        fx_t x = p->p[n / 4][n % 4][C_X], y = p->p[n / 4][n % 4][C_Y];
        if (x < *x0)
            *x0 = x;
        if (x > *x1)
            *x1 = x;
        if (y < *y0)
            *y0 = y;
        if (y > *y1)
            *y1 = y;
        *adds += 4;
    }
}

/* The flatness test and split direction. The datapath has no early exit, so
 * it always performs the same adds (SU_TEST_ADDS less the bounds and the
 * decisions, counted by the caller); the model computes the same integers
 * with multiplies by the constant weights, which shift-add hardware forms
 * exactly (no rounding anywhere in the test). */
/* The non-corner control points and their corner weights (3-i)(3-j),
 * i(3-j), (3-i)j, ij against P00, P30, P03, P33. */
static const struct {
    uint8_t i, j;
    int8_t w00, w30, w03, w33;
} flat_pts[12] = {
    {0, 1, 6, 0, 3, 0}, {0, 2, 3, 0, 6, 0}, {1, 0, 6, 3, 0, 0}, {1, 1, 4, 2, 2, 1},
    {1, 2, 2, 1, 4, 2}, {1, 3, 0, 0, 6, 3}, {2, 0, 3, 6, 0, 0}, {2, 1, 2, 4, 1, 2},
    {2, 2, 1, 2, 2, 4}, {2, 3, 0, 0, 3, 6}, {3, 1, 0, 6, 0, 3}, {3, 2, 0, 3, 0, 6},
};

/* |9 P_ij - corner combination| <= t for component c of every non-corner point. */
static int flat_comp_ok(const rtl_piece_t *p, int c, fx_t t)
{
    fx_t a = p->p[0][0][c], b = p->p[3][0][c], e = p->p[0][3][c], g = p->p[3][3][c];
    int ok = 1;
    for (int n = 0; n < 12; n++) {
        fx_t d = 9 * p->p[flat_pts[n].i][flat_pts[n].j][c] -
                 (flat_pts[n].w00 * a + flat_pts[n].w30 * b + flat_pts[n].w03 * e + flat_pts[n].w33 * g);
        ok &= d >= 0 ? d <= t : -d <= t;
    }
    return ok;
}

/* The flatness test and split direction. The datapath has no early exit, so
 * it always performs the same adds (SU_TEST_ADDS less the bounds and the
 * decisions, counted by the caller); the model computes the same integers
 * with multiplies by the constant weights, which shift-add hardware forms
 * exactly (no rounding anywhere in the test). The model itself skips what
 * cannot change the result: the z test once x,y failed (the piece is not flat
 * and the direction is judged in x,y either way). */
static int flat_core(const rtl_piece_t *p, fx_t tol9, int *dir, uint32_t *adds)
{
    *adds += SU_TEST_ADDS - 65;
    int xy_ok = flat_comp_ok(p, C_X, tol9) & flat_comp_ok(p, C_Y, tol9);
    if (xy_ok && flat_comp_ok(p, C_Z, p->ztol * 9))
        return 1;
    /* Direction: the chords' deviations of both families; judged in x,y when
     * x,y failed, else in z. */
    int c0 = xy_ok ? C_Z : C_X, c1 = xy_ok ? C_Z : C_Y;
    fx_t dm[2] = {0, 0};
    for (int c = c0; c <= c1; c++)
        for (int b = 0; b < 4; b++) {
            fx_t u0 = p->p[0][b][c], u3 = p->p[3][b][c], v0 = p->p[b][0][c], v3 = p->p[b][3][c];
            for (int a = 1; a <= 2; a++) {
                fx_t du = 3 * p->p[a][b][c] - ((3 - a) * u0 + a * u3);
                fx_t dv = 3 * p->p[b][a][c] - ((3 - a) * v0 + a * v3);
                du = du < 0 ? -du : du;
                dv = dv < 0 ? -dv : dv;
                dm[0] = du > dm[0] ? du : dm[0];
                dm[1] = dv > dm[1] ? dv : dm[1];
            }
        }
    if (dir)
        *dir = dm[0] >= dm[1] ? 0 : 1;
    return 0;
}

int su_flat(const rtl_piece_t *p, fx_t tol9, int *dir)
{
    uint32_t adds = 0;
    return flat_core(p, tol9, dir, &adds);
}

/* ---- su.projection = exact: the tests on the rational piece (su.h) ----
 * Every predicate is decided exactly in integers, by cross-multiplication
 * against H: no division. Units: X, Y carry xy.frac_bits (fx), H and n'
 * carry h.frac_bits (fh). The soundness proofs are in docs/fixed-point.md
 * ("Exact perspective"). Operation counts (the test bench checks them):
 *   bounds: per control point X - c H for c = 1/2 (a shift), W - 1/2 and
 *     H_frame - 1/2 (frame-constant multiplies), yc = line + 1/2 (a
 *     multiply): 3 multiplies, 4 subtractions                    16 * 4 = 64
 *   S = H00 P - P00 H for x and y, 15 points (S00 = 0): 2 multiplies and
 *     1 subtraction each                                          15 * 2 = 30
 *   deviations D of S_x, S_y and H, 12 non-corner points: weighted corners
 *     3, 9 P 1, difference 1, |D| 1, running max 1            12 * 3 * 7 = 252
 *   max |S| over 15 points, x and y: |S| 1, max 1               30 * 2 = 60
 *   h_min over 16 points 15, hc_min over the 4 corners 3              = 18
 *   xy decisions: h_min max|D^S| + max|S| max|D^H| (2 products, 1 add)
 *     against the right side (1 compare), x and y                2 * 2 = 4
 *   z decision: 9 ztol (1 add), compare (1)                           = 2
 *   direction as in affine mode, on S_x, S_y, H                       = 236
 *   du >= dv                                                          = 1
 *                                                              adds  = 667
 *   multiplies: bounds 16 * 3 = 48, S 15 * 2 * 2 = 60, right side
 *     9T H00 hc_min h_min 3, xy products 2 * 2 = 4, z products 3    = 118
 *   back-face (su.cull_backfaces), per control-net quad: the projected
 *     diagonals' numerators X_b H_a - X_a H_b (x, y; both diagonals)
 *     8 multiplies 4 subtractions, their cross product 2 multiplies
 *     1 subtraction, sign 1: 9 * (10 mul, 6 add)        adds 54, mul 90
 *   PROJECT (a flat piece): x, y, zs of the 4 corners and x, y of the 8
 *     interior boundary control points (the edge cover): 28 quotients. */
#define SU_TEST_ADDS_EXACT (16u * 4u + 15u * 2u + 12u * 3u * 7u + 30u * 2u + 18u + 4u + 2u + 2u * (8u * 3u * 4u + 15u + 7u) + 1u)
#define SU_TEST_MULS_EXACT (16u * 3u + 15u * 2u * 2u + 3u + 4u + 3u)
#define SU_CULL_ADDS_EXACT (9u * 6u)
#define SU_CULL_MULS_EXACT (9u * 10u)
#define SU_PROJECT_QUOTIENTS 28u

void su_test_ops(const rtl_config_t *c, uint32_t *adds, uint32_t *muls)
{
    if (c->su_projection == RTL_PROJ_EXACT) {
        *adds = SU_TEST_ADDS_EXACT + (c->su_cull_backfaces ? SU_CULL_ADDS_EXACT : 0u);
        *muls = SU_TEST_MULS_EXACT + (c->su_cull_backfaces ? SU_CULL_MULS_EXACT : 0u);
    } else {
        *adds = SU_TEST_ADDS + (c->su_cull_backfaces ? SU_CULL_ADDS : 0u);
        *muls = 0;
    }
}

uint32_t su_project_quotients(void) { return SU_PROJECT_QUOTIENTS; }

/* i128 times 2^k, without shifting a negative value. */
static inline su_i128 mul2k(su_i128 v, unsigned k) { return v * ((su_i128)1 << k); }

/* sign(X - (k + 1/2) H) in real terms, exactly: X carries fx, H fh fraction
 * bits, so compare X 2^(fh + 1) with (2k + 1) H 2^fx. */
static inline int cmp_centre(fx_t X, fx_t H, int64_t k, unsigned fx, unsigned fh)
{
    su_i128 a = mul2k((su_i128)X, fh + 1u), b = mul2k((su_i128)(2 * k + 1) * H, fx);
    return a < b ? -1 : a > b;
}

/* The hull decisions of TEST on the projected control points x_i = X_i/H_i,
 * decided by sign(X_i - c H_i) (H_i > 0): the rational piece lies in the hull
 * of its projected control points (positive weights). */
static void exact_bounds(const rtl_piece_t *p, const su_cfg_t *cfg, int32_t line, int *cull, int *ret)
{
    unsigned fx = cfg->xy.frac_bits, fh = cfg->h.frac_bits;
    int all_l = 1, all_r = 1, all_a = 1, all_b = 1, all_below = 1;
    /* In 64 bits when both sides fit: |X| 2^(fh + 1) < 2^(xy width + fh) and
     * (2k + 1) H 2^fx < 2^(16 + h width + fx) for every k here (2k + 1 <=
     * 2 * 16384 * 16 + 1 < 2^20 with anti-aliasing's sample lines), else in
     * 128 bits: the same signs. */
    int w64 = fx_width(&cfg->xy) + (int)fh <= 62 && 20 + fx_width(&cfg->h) + (int)fx <= 62 && line >= 0 &&
              line < (1 << 19);
    if (w64) {
        int64_t cl = 1, cr = 2 * (int64_t)cfg->width - 1, cy = 2 * (int64_t)line + 1, cb = 2 * (int64_t)cfg->height - 1;
        int64_t ux = (int64_t)1 << (fh + 1), uh = (int64_t)1 << fx;
        /* Once every flag is 0 the rest of the points cannot change them
         * (the datapath compares all 16; the model stops at the answer,
         * looking after each row of 4 points). The flags are kept negated
         * ("some point is not ..."), each point's five without a branch. */
        int not_l = 0, not_r = 0, not_a = 0, not_below = 0, not_b = 0;
        for (int i = 0; i < 4 && !(not_l & not_r & not_a & not_below & not_b); i++)
            for (int j = 0; j < 4; j++) {
                const fx_t *q = p->p[i][j];
                int64_t X = q[C_X] * ux, Y = q[C_Y] * ux, Hs = q[C_Z] * uh, hy = cy * Hs;
                not_l |= X >= cl * Hs;
                not_r |= X <= cr * Hs;
                not_a |= Y >= hy;
                not_below |= Y <= hy;
                not_b |= Y <= cb * Hs;
            }
        *cull = !(not_l & not_r & not_a & not_b);
        *ret = !not_below;
        return;
    }
    for (int n = 0; n < 16; n++) {
        const fx_t *q = p->p[n / 4][n % 4];
        fx_t H = q[C_Z];
        all_l &= cmp_centre(q[C_X], H, 0, fx, fh) < 0;              /* x < 1/2 */
        all_r &= cmp_centre(q[C_X], H, cfg->width - 1, fx, fh) > 0; /* x > W - 1/2 */
        int yc = cmp_centre(q[C_Y], H, line, fx, fh);
        all_a &= yc < 0;                                             /* y < yc */
        all_below &= yc > 0;                                         /* y > yc */
        all_b &= cmp_centre(q[C_Y], H, cfg->height - 1, fx, fh) > 0; /* y > H - 1/2 */
    }
    *cull = all_l | all_r | all_a | all_b;
    *ret = all_below;
}

/* The exact flatness test and split direction (su.h, docs/fixed-point.md).
 * S = H00 P - P00 H (x and y) is the piece in homogeneous screen coordinates
 * translated to its corner 00 and scaled by H00: S_ij = H00 H_ij (x_ij - x00).
 * With D the deviations (9 P - corner weights) of S and of H:
 *   xy flat iff h_min max|D^S| + max|S| max|D^H| <= 9 T H00 hc_min h_min
 *   z  flat iff n' max|D^H| <= 9 ztol h_min hc_min
 * (in integers, each side brought to the same scale). */
/* The body, for an integer type T wide enough for S and its deviations
 * (int64 when xy width + h width <= 56: |S| < 2^56, |D| < 18 * 2^56; else
 * __int128); the decisions' products are always formed in 128 bits. The two
 * instances compute the same integers. */
#define SU_ABS(v) ((v) < 0 ? -(v) : (v))
#define SU_FLAT_EXACT_BODY(T)                                                                                \
    unsigned fh = cfg->h.frac_bits, fz = cfg->z.frac_bits;                                                   \
    T S[4][4][2];                                                                                            \
    fx_t H00 = p->p[0][0][C_Z], hmin = H00;                                                                  \
    fx_t X00 = p->p[0][0][C_X], Y00 = p->p[0][0][C_Y];                                                      \
    for (int i = 0; i < 4; i++)                                                                              \
        for (int j = 0; j < 4; j++) {                                                                        \
            fx_t H = p->p[i][j][C_Z];                                                                        \
            hmin = H < hmin ? H : hmin;                                                                      \
            S[i][j][0] = (T)H00 * p->p[i][j][C_X] - (T)X00 * H;                                              \
            S[i][j][1] = (T)H00 * p->p[i][j][C_Y] - (T)Y00 * H;                                              \
        }                                                                                                    \
    fx_t hc = H00;                                                                                           \
    hc = p->p[3][0][C_Z] < hc ? p->p[3][0][C_Z] : hc;                                                        \
    hc = p->p[0][3][C_Z] < hc ? p->p[0][3][C_Z] : hc;                                                        \
    hc = p->p[3][3][C_Z] < hc ? p->p[3][3][C_Z] : hc;                                                        \
    T dS[2] = {0, 0}, mS[2] = {0, 0};                                                                        \
    fx_t dH = 0;                                                                                             \
    for (int n = 0; n < 12; n++) {                                                                           \
        int i = flat_pts[n].i, j = flat_pts[n].j;                                                            \
        for (int c = 0; c < 2; c++) {                                                                        \
            T d = 9 * S[i][j][c] - (flat_pts[n].w30 * S[3][0][c] + flat_pts[n].w03 * S[0][3][c] +            \
                                    flat_pts[n].w33 * S[3][3][c]);                                           \
            d = SU_ABS(d);                                                                                   \
            dS[c] = d > dS[c] ? d : dS[c];                                                                   \
        }                                                                                                    \
        fx_t d = 9 * p->p[i][j][C_Z] - (flat_pts[n].w00 * p->p[0][0][C_Z] + flat_pts[n].w30 * p->p[3][0][C_Z] + \
                                        flat_pts[n].w03 * p->p[0][3][C_Z] + flat_pts[n].w33 * p->p[3][3][C_Z]); \
        d = SU_ABS(d);                                                                                       \
        dH = d > dH ? d : dH;                                                                                \
    }                                                                                                        \
    for (int n = 1; n < 16; n++)                                                                             \
        for (int c = 0; c < 2; c++) {                                                                        \
            T a = SU_ABS(S[n / 4][n % 4][c]);                                                                \
            mS[c] = a > mS[c] ? a : mS[c];                                                                   \
        }                                                                                                    \
    /* Left sides carry 2^(fx + 2 fh), the right side 2^(fx + 3 fh). */                                      \
    su_i128 rhs = (su_i128)tol9 * H00 * hc * hmin;                                                           \
    int xy_ok = 1;                                                                                           \
    for (int c = 0; c < 2; c++)                                                                              \
        xy_ok &= mul2k((su_i128)dS[c] * hmin + (su_i128)mS[c] * dH, fh) <= rhs;                              \
    int z_ok = mul2k((su_i128)dH * p->hn, fz) <= (su_i128)(9 * p->ztol) * hmin * hc;                          \
    if (xy_ok && z_ok)                                                                                       \
        return 1;                                                                                            \
    /* Direction: the chords' deviations of both families, on S_x, S_y when                                  \
     * x,y failed, else on H. */                                                                             \
    T dm[2] = {0, 0};                                                                                        \
    for (int c = xy_ok ? 2 : 0; c <= (xy_ok ? 2 : 1); c++)                                                   \
        for (int b = 0; b < 4; b++)                                                                          \
            for (int a = 1; a <= 2; a++) {                                                                   \
                T pu, pu0, pu3, pv, pv0, pv3;                                                                \
                if (c == 2) {                                                                                \
                    pu = p->p[a][b][C_Z], pu0 = p->p[0][b][C_Z], pu3 = p->p[3][b][C_Z];                      \
                    pv = p->p[b][a][C_Z], pv0 = p->p[b][0][C_Z], pv3 = p->p[b][3][C_Z];                      \
                } else {                                                                                     \
                    pu = S[a][b][c], pu0 = S[0][b][c], pu3 = S[3][b][c];                                     \
                    pv = S[b][a][c], pv0 = S[b][0][c], pv3 = S[b][3][c];                                     \
                }                                                                                            \
                T du = 3 * pu - ((3 - a) * pu0 + a * pu3), dv = 3 * pv - ((3 - a) * pv0 + a * pv3);          \
                du = SU_ABS(du);                                                                             \
                dv = SU_ABS(dv);                                                                             \
                dm[0] = du > dm[0] ? du : dm[0];                                                             \
                dm[1] = dv > dm[1] ? dv : dm[1];                                                             \
            }                                                                                                \
    if (dir)                                                                                                 \
        *dir = dm[0] >= dm[1] ? 0 : 1;                                                                       \
    return 0;

/* The int64 instance written out: the same integers as the body above in
 * the same order of decisions, with the constant weights in the code (shift
 * and add) rather than read from flat_pts, and S's maxima formed as S is. */
static int flat_exact64(const rtl_piece_t *p, const su_cfg_t *cfg, fx_t tol9, int *dir)
{
    unsigned fh = cfg->h.frac_bits, fz = cfg->z.frac_bits;
    int64_t Sx[4][4], Sy[4][4], Hh[4][4];
    fx_t H00 = p->p[0][0][C_Z], hmin = H00;
    fx_t X00 = p->p[0][0][C_X], Y00 = p->p[0][0][C_Y];
    int64_t mSx = 0, mSy = 0;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            const fx_t *q = p->p[i][j];
            fx_t H = q[C_Z];
            hmin = H < hmin ? H : hmin;
            int64_t sx = H00 * q[C_X] - X00 * H, sy = H00 * q[C_Y] - Y00 * H;
            Sx[i][j] = sx;
            Sy[i][j] = sy;
            Hh[i][j] = H;
            sx = SU_ABS(sx);
            sy = SU_ABS(sy);
            mSx = sx > mSx ? sx : mSx; /* S00 = 0 does not change a maximum of |S| */
            mSy = sy > mSy ? sy : mSy;
        }
    fx_t hc = H00;
    hc = Hh[3][0] < hc ? Hh[3][0] : hc;
    hc = Hh[0][3] < hc ? Hh[0][3] : hc;
    hc = Hh[3][3] < hc ? Hh[3][3] : hc;
    int64_t dSx = 0, dSy = 0, dH = 0, d;
    /* point (i, j) with corner weights w00, w30, w03, w33 (flat_pts); S00 = 0 */
#define SU_DEV(i, j, w00, w30, w03, w33)                                                                     \
    d = 9 * Sx[i][j] - (w30 * Sx[3][0] + w03 * Sx[0][3] + w33 * Sx[3][3]);                                   \
    d = SU_ABS(d);                                                                                           \
    dSx = d > dSx ? d : dSx;                                                                                 \
    d = 9 * Sy[i][j] - (w30 * Sy[3][0] + w03 * Sy[0][3] + w33 * Sy[3][3]);                                   \
    d = SU_ABS(d);                                                                                           \
    dSy = d > dSy ? d : dSy;                                                                                 \
    d = 9 * Hh[i][j] - (w00 * Hh[0][0] + w30 * Hh[3][0] + w03 * Hh[0][3] + w33 * Hh[3][3]);                  \
    d = SU_ABS(d);                                                                                           \
    dH = d > dH ? d : dH;
    SU_DEV(0, 1, 6, 0, 3, 0)
    SU_DEV(0, 2, 3, 0, 6, 0)
    SU_DEV(1, 0, 6, 3, 0, 0)
    SU_DEV(1, 1, 4, 2, 2, 1)
    SU_DEV(1, 2, 2, 1, 4, 2)
    SU_DEV(1, 3, 0, 0, 6, 3)
    SU_DEV(2, 0, 3, 6, 0, 0)
    SU_DEV(2, 1, 2, 4, 1, 2)
    SU_DEV(2, 2, 1, 2, 2, 4)
    SU_DEV(2, 3, 0, 0, 3, 6)
    SU_DEV(3, 1, 0, 6, 0, 3)
    SU_DEV(3, 2, 0, 3, 0, 6)
#undef SU_DEV
    /* Left sides carry 2^(fx + 2 fh), the right side 2^(fx + 3 fh). */
    su_i128 rhs = (su_i128)tol9 * H00 * hc * hmin;
    int xy_ok = mul2k((su_i128)dSx * hmin + (su_i128)mSx * dH, fh) <= rhs &&
                mul2k((su_i128)dSy * hmin + (su_i128)mSy * dH, fh) <= rhs;
    int z_ok = mul2k((su_i128)dH * p->hn, fz) <= (su_i128)(9 * p->ztol) * hmin * hc;
    if (xy_ok && z_ok)
        return 1;
    /* Direction: the chords' deviations of both families, on S_x, S_y when
     * x,y failed, else on H. */
    int64_t dm0 = 0, dm1 = 0;
#define SU_CHORDS(A)                                                                                         \
    for (int b = 0; b < 4; b++) {                                                                            \
        int64_t du1 = 3 * A[1][b] - (2 * A[0][b] + A[3][b]), du2 = 3 * A[2][b] - (A[0][b] + 2 * A[3][b]);   \
        int64_t dv1 = 3 * A[b][1] - (2 * A[b][0] + A[b][3]), dv2 = 3 * A[b][2] - (A[b][0] + 2 * A[b][3]);   \
        du1 = SU_ABS(du1);                                                                                   \
        du2 = SU_ABS(du2);                                                                                   \
        dv1 = SU_ABS(dv1);                                                                                   \
        dv2 = SU_ABS(dv2);                                                                                   \
        dm0 = du1 > dm0 ? du1 : dm0;                                                                         \
        dm0 = du2 > dm0 ? du2 : dm0;                                                                         \
        dm1 = dv1 > dm1 ? dv1 : dm1;                                                                         \
        dm1 = dv2 > dm1 ? dv2 : dm1;                                                                         \
    }
    if (xy_ok) {
        SU_CHORDS(Hh)
    } else {
        SU_CHORDS(Sx)
        SU_CHORDS(Sy)
    }
#undef SU_CHORDS
    if (dir)
        *dir = dm0 >= dm1 ? 0 : 1;
    return 0;
}

static int flat_exact128(const rtl_piece_t *p, const su_cfg_t *cfg, fx_t tol9, int *dir)
{
    SU_FLAT_EXACT_BODY(su_i128)
}
#undef SU_FLAT_EXACT_BODY

static int flat_exact(const rtl_piece_t *p, const su_cfg_t *cfg, fx_t tol9, int *dir)
{
    if (fx_width(&cfg->xy) + fx_width(&cfg->h) <= 56)
        return flat_exact64(p, cfg, tol9, dir);
    return flat_exact128(p, cfg, tol9, dir);
}

int su_flat_exact(const rtl_piece_t *p, const rtl_config_t *cfg, int *dir)
{
    su_cfg_t sc = rtl_su_cfg(cfg);
    return flat_exact(p, &sc, 9 * (fx_t)llround(ldexp(cfg->su_flatness_px, cfg->xy.frac_bits)), dir);
}

/* The back-face test of su.h on the projected control net, signs exact:
 * d = x_b - x_a = N / (H_a H_b) with N = X_b H_a - X_a H_b, so the sign of
 * d1 x d2 is the sign of N1 x N2. */
int su_backfacing_exact(const rtl_piece_t *p)
{
    int back = 1;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            const fx_t *a = p->p[i][j], *b = p->p[i + 1][j + 1], *c = p->p[i][j + 1], *d = p->p[i + 1][j];
            su_i128 n1x = (su_i128)b[C_X] * a[C_Z] - (su_i128)a[C_X] * b[C_Z];
            su_i128 n1y = (su_i128)b[C_Y] * a[C_Z] - (su_i128)a[C_Y] * b[C_Z];
            su_i128 n2x = (su_i128)c[C_X] * d[C_Z] - (su_i128)d[C_X] * c[C_Z];
            su_i128 n2y = (su_i128)c[C_Y] * d[C_Z] - (su_i128)d[C_Y] * c[C_Z];
            /* |N| < 2^(xy width + h width) <= 2^60 (hwcfg's rule), so the
             * products fit i128. */
            back &= n1x * n2y - n1y * n2x > 0;
        }
    return back;
}

/* x = X / H (fx fraction bits) and zs = 1 - n'/H (z format), rounded to
 * nearest (ties away from zero) by the divider; H < 1 LSB divides as 1. */
static inline fx_t div_xy(fx_t X, fx_t H, const su_cfg_t *cfg, uint64_t *ovf, int in_range)
{
    fx_t d = H > 0 ? H : 1;
    /* X in cfg.xy: |X 2^fh| <= 2^(xy width + h width - 2) <= 2^58 (su_init's
     * rule), so the numerator is an int64 and the quotient the same */
    fx_t q = in_range ? fx_div_round64(X * ((fx_t)1 << cfg->h.frac_bits), d)
                      : fx_div_round(mul2k((su_i128)X, cfg->h.frac_bits), d);
    return fx_fit(q, &cfg->xy, cfg->overflow, ovf);
}

static fx_t div_zs(fx_t hn, fx_t H, const su_cfg_t *cfg)
{
    fx_t d = H > 0 ? H : 1;
    fx_t zs = fx_one(&cfg->z) - fx_div_round(mul2k((su_i128)hn, cfg->z.frac_bits), d);
    return zs < 0 ? 0 : zs > fx_max(&cfg->z) ? fx_max(&cfg->z) : zs;
}

/* x < (c + 1/2) * 2^frac, exactly, for any c (no overflow). */
static int lt_half(fx_t x, int64_t c, unsigned frac)
{
    fx_t q = fx_shr(x, frac, FX_TRUNC), r = x - q * ((fx_t)1 << frac);
    if (q != c)
        return q < c;
    return 2 * r < ((fx_t)1 << frac);
}

/* x > (c - 1/2) * 2^frac, exactly. */
static int gt_half(fx_t x, int64_t c, unsigned frac)
{
    fx_t q = fx_shr(x, frac, FX_TRUNC), r = x - q * ((fx_t)1 << frac);
    if (q != c - 1)
        return q > c - 1;
    return 2 * r > ((fx_t)1 << frac);
}

/* ---- shade ---- */

static void cross3(const fx_t a[3], const fx_t b[3], fx_t n[3])
{
    n[0] = a[1] * b[2] - a[2] * b[1];
    n[1] = a[2] * b[0] - a[0] * b[2];
    n[2] = a[0] * b[1] - a[1] * b[0];
}

/* Any |v[c]| > noise (noise > 0, |v| < 2^33 here): v + noise outside
 * [0, 2 noise], one unsigned compare a component. */
static int big3(const fx_t v[3], fx_t noise)
{
    uint64_t w = 2u * (uint64_t)noise;
    return ((uint64_t)(v[0] + noise) > w) | ((uint64_t)(v[1] + noise) > w) | ((uint64_t)(v[2] + noise) > w);
}

static int nz3(const fx_t v[3]) { return v[0] != 0 || v[1] != 0 || v[2] != 0; }

static uint64_t isqrt_u64(uint64_t n)
{
    if (n < ((uint64_t)1 << 52)) {
        /* n and its square root are exact in double, and sqrt is correctly
         * rounded, so r is floor(sqrt(n)) or one more (rounding up just
         * below an integer); one correction makes it exact. r < 2^26. */
        uint64_t r = (uint64_t)sqrt((double)n);
        if (r * r > n)
            r--;
        return r;
    }
    uint64_t r = 0, bit = (uint64_t)1 << 62;
    while (bit > n)
        bit >>= 2;
    while (bit) {
        if (n >= r + bit) {
            n -= r + bit;
            r = (r >> 1) + bit;
        } else {
            r >>= 1;
        }
        bit >>= 2;
    }
    return r; /* floor(sqrt(n)) */
}

static fx_t clampv(fx_t v, fx_t lo, fx_t hi) { return v < lo ? lo : v > hi ? hi : v; }

/* The shader variants' hook: the unit normal n / |n| at cfg->shade_normal_bits fraction
 * bits (rounded to nearest, ties away from zero), from the oriented corner
 * normal of at most 20 bits: n << NB < 2^40, so the division is exact integer
 * arithmetic. The length is the same integer square root as the intensity's. */
static void su__unit_normal(const fx_t n[3], int nb, fx_t out[3])
{
    uint64_t nn = 0;
    for (int c = 0; c < 3; c++)
        nn += (uint64_t)(n[c] * n[c]);
    fx_t len = (fx_t)isqrt_u64(nn);
    for (int c = 0; c < 3; c++)
        out[c] = len > 0 ? fx_div_round((fx_i128)n[c] * ((fx_t)1 << nb), len) : 0;
}

fx_t su_shade_corner(const rtl_piece_t *p, int ci, int cj, const su_consts_t *k, const rtl_config_t *cfg)
{
    su_cfg_t sc = rtl_su_cfg(cfg);
    return su_shade_corner_n(p, ci, cj, k, &sc, NULL);
}

/* The shader; clamp = 0 only for a piece whose world points all lie in
 * cfg.w (the clamp is then the identity): the same intensity and normal. */
static inline SU_ALWAYS_INLINE fx_t shade_corner(const rtl_piece_t *p, int ci, int cj, const su_consts_t *k,
                                                 const su_cfg_t *cfg, fx_t nout[3], int clamp)
{
    if (nout)
        nout[0] = nout[1] = nout[2] = 0;
    /* The world points, fitted to cfg.w (a no-op for in-range pieces) so that
     * the products below stay within int64 whatever a register holds:
     * su_init limits cfg.w to 31 bits, so differences are < 2^32. */
    if ((ci != 0 && ci != 3) || (cj != 0 && cj != 3))
        return 0;
    fx_t wlo = fx_min(&cfg->w), whi = fx_max(&cfg->w);
    /* W[i][j][c]: fx_fit, saturating, counting nothing; formed where read. */
#define W(i, j, c) (clamp ? clampv(p->p[i][j][C_WX + (c)], wlo, whi) : p->p[i][j][C_WX + (c)])
    int si = ci == 0 ? 1 : -1, sj = cj == 0 ? 1 : -1;
    fx_t du[3] = {0, 0, 0}, dv[3] = {0, 0, 0}, n[3], t[3];
#define DIFF(out, ia, ja, ib, jb, s)                                                                     \
    do {                                                                                                 \
        for (int c_ = 0; c_ < 3; c_++)                                                                   \
            (out)[c_] = (W(ia, ja, c_) - W(ib, jb, c_)) * (s);                                           \
    } while (0)
    /* 1. tangents: the first difference beyond the rounding noise, the
     * corner's own edge first. A collapsed edge (the teapot lid's pole) stops
     * collapsing exactly once split with rounding: its points drift apart by
     * the splits' accumulated error, at most 1/2 + 2 depth LSB (docs/fixed-point.md),
     * so a difference within 4 (depth + 1) LSB counts as none. */
    fx_t noise = 4 * ((fx_t)p->depth + 1);
    for (int r = 0, found = 0; r < 4 && !found; r++)
        for (int q = 1; q < 4 && !found; q++) {
            DIFF(du, ci + si * q, cj + sj * r, ci, cj + sj * r, si);
            found = big3(du, noise);
        }
    for (int r = 0, found = 0; r < 4 && !found; r++)
        for (int q = 1; q < 4 && !found; q++) {
            DIFF(dv, ci + si * r, cj + sj * q, ci + si * r, cj, sj);
            found = big3(dv, noise);
        }
    /* 2. normal, with the fallbacks of a degenerate corner. */
    cross3(du, dv, n);
    for (int r = 1; r < 4 && !nz3(n); r++) {
        DIFF(t, ci + si * r, 3 - cj, ci + si * r, cj, sj);
        cross3(du, t, n);
        if (nz3(n))
            break;
        DIFF(t, 3 - ci, cj + sj * r, ci, cj + sj * r, si);
        cross3(t, dv, n);
    }
    if (!nz3(n)) {
        fx_t a[3], b[3];
        DIFF(a, 3, 3, 0, 0, 1);
        DIFF(b, 0, 3, 3, 0, 1);
        cross3(a, b, n);
    }
#undef DIFF
    if (!nz3(n))
        return 0;
    /* 3. normalise to at most 20 bits of magnitude (truncating shifts). */
    fx_t m = 0;
    for (int c = 0; c < 3; c++) {
        fx_t a = n[c] < 0 ? -n[c] : n[c];
        if (a > m)
            m = a;
    }
    int bits = 64 - __builtin_clzll((uint64_t)m); /* m > 0 (n nonzero): its bit length, <= 63 */
    if (bits > 20)
        for (int c = 0; c < 3; c++)
            n[c] = fx_shr(n[c], (unsigned)(bits - 20), FX_TRUNC);
    /* 4. orientation: towards the eye (|eye - W| < 2^32, |n| < 2^20). */
    fx_t o = 0;
    for (int c = 0; c < 3; c++)
        o += (clampv(k->eye[c], wlo, whi) - W(ci, cj, c)) * n[c];
#undef W
    if (o < 0)
        for (int c = 0; c < 3; c++)
            n[c] = -n[c];
    if (nout) /* the normal for ZB's per-pixel variants */
        su__unit_normal(n, cfg->shade_normal_bits, nout);
    /* 5. n . light, light in Q1.15 (clamped to [-1, 1]): < 3 * 2^35. */
    fx_t ndl = 0;
    for (int c = 0; c < 3; c++)
        ndl += clampv(k->light[c], -((fx_t)1 << 15), (fx_t)1 << 15) * n[c];
    if (ndl <= 0)
        return 0;
    /* 6. a = round_half_up(refl * ndl / (len * 2^15)) = floor((2 refl ndl + D) / 2D),
     * D = len * 2^15; refl < 2^24 (su_init), so 2 refl ndl < 2^62. */
    uint64_t nn = 0;
    for (int c = 0; c < 3; c++)
        nn += (uint64_t)(n[c] * n[c]);
    uint64_t len = isqrt_u64(nn);
    if (len == 0)
        return 0;
    fx_t one = fx_one(&cfg->a), amax = fx_max(&cfg->a);
    fx_t top = one < amax ? one : amax;
    uint64_t refl = (uint64_t)clampv(k->refl, 0, amax);
    uint64_t den = len << 15;
    uint64_t a = (2u * refl * (uint64_t)ndl + den) / (2u * den);
    return a > (uint64_t)top ? top : (fx_t)a;
}

fx_t su_shade_corner_n(const rtl_piece_t *p, int ci, int cj, const su_consts_t *k, const su_cfg_t *cfg,
                       fx_t nout[3])
{
    return shade_corner(p, ci, cj, k, cfg, nout, 1);
}

/* su_shade_corner_n of quad corner c (corner_i, corner_j) for a piece in
 * range (su_t.cur_in): one instance per corner, whose index arithmetic is
 * constant. */
static fx_t shade_corner_in(const rtl_piece_t *p, int c, const su_consts_t *k, const su_cfg_t *cfg, fx_t nout[3])
{
    switch (c) {
    case 0: return shade_corner(p, 0, 0, k, cfg, nout, 0);
    case 1: return shade_corner(p, 3, 0, k, cfg, nout, 0);
    case 2: return shade_corner(p, 3, 3, k, cfg, nout, 0);
    default: return shade_corner(p, 0, 3, k, cfg, nout, 0);
    }
}

/* ---- the block ---- */

static uint32_t ceil_div(uint32_t a, uint32_t b) { return (a + b - 1) / b; }

static fx_t tol9_of(const su_cfg_t *c)
{
    return 9 * (fx_t)llround(ldexp(c->su_flatness_px, c->xy.frac_bits));
}

static int fmt_ok(const fx_fmt_t *f) { return fx_width(f) >= 2 && fx_width(f) <= FX_MAX_WIDTH; }

int su_init(su_t *s, const rtl_config_t *cfg, fifo_t *in, fifo_t *out_sg, fifo_t *out_ps, mem_t *mem)
{
    if (!s || !cfg || !in || !out_sg || !out_ps || !mem)
        return -1;
    if (in->elem != sizeof(rtl_piece_t) || out_ps->elem != sizeof(rtl_piece_t) ||
        out_sg->elem != sizeof(rtl_quad_t) || in->depth < 1 || out_ps->depth < 1 || out_sg->depth < 1)
        return -1;
    if (cfg->su_adders < 1 || cfg->su_adders > 1024 || cfg->su_stack_depth < 1 ||
        cfg->su_stack_depth > SU_STACK_MAX || cfg->su_max_depth < 1 || cfg->su_max_depth > 48 ||
        cfg->su_shade_cycles < 1 || cfg->su_shade_cycles > 1000 || cfg->width < 1 || cfg->width > 16384 ||
        cfg->height < 1 || cfg->height > 16384)
        return -1;
    if (!fmt_ok(&cfg->xy) || !fmt_ok(&cfg->z) || !fmt_ok(&cfg->w) || !fmt_ok(&cfg->a))
        return -1;
    /* The shader's multipliers: w differences and eye - w below 2^32, the
     * reflectance below 2^24 (see su_shade_corner). */
    if (fx_width(&cfg->w) > 31 || fx_width(&cfg->a) > 24)
        return -1;
    if ((unsigned)cfg->su_rounding > FX_HALF_EVEN || (unsigned)cfg->overflow > FX_WRAP ||
        (cfg->su_cull_backfaces != 0 && cfg->su_cull_backfaces != 1))
        return -1;
    if ((unsigned)cfg->su_projection > RTL_PROJ_AFFINE || (unsigned)cfg->su_split_form > RTL_SPLIT_HALVES)
        return -1;
    /* exact: the multiplier stage and the divider; the tests' products must
     * fit 128 bits (docs/fixed-point.md): xy width + h width <= 60, h <= 26 bits. */
    if (cfg->su_projection == RTL_PROJ_EXACT &&
        (cfg->su_multipliers < 1 || cfg->su_multipliers > 1024 || cfg->su_div_cycles < 1 ||
         cfg->su_div_cycles > 1000 || cfg->h.is_signed || cfg->h.int_bits != 1 || fx_width(&cfg->h) < 13 ||
         fx_width(&cfg->h) > 26 || fx_width(&cfg->xy) + fx_width(&cfg->h) > 60 || cfg->xy.frac_bits > 24))
        return -1;
    /* T = 9 * round(flatness * 2^frac) must fit comfortably (< 2^54). */
    if (!(cfg->su_flatness_px >= 0.0) || !(ldexp(cfg->su_flatness_px, cfg->xy.frac_bits) < ldexp(1.0, 50)))
        return -1;
    memset(s, 0, sizeof *s);
    s->cfg = rtl_su_cfg(cfg);
    s->piece_bytes = rtl_piece_bytes(cfg);
    s->in = in;
    s->out_sg = out_sg;
    s->out_ps = out_ps;
    s->mem = mem;
    s->tol9 = tol9_of(&s->cfg);
    split_ranges(&s->cfg, &s->lanes);
    su_test_ops(cfg, &s->test_adds, &s->test_muls);
    s->test_cycles = ceil_div(s->test_adds, (uint32_t)cfg->su_adders) +
                     (s->test_muls ? ceil_div(s->test_muls, (uint32_t)cfg->su_multipliers) : 0u);
    {
        uint32_t pq = SU_PROJECT_QUOTIENTS * (uint32_t)cfg->su_div_cycles, sh = 4u * (uint32_t)cfg->su_shade_cycles;
        s->project_extra = is_exact(&s->cfg) && pq > sh ? pq - sh : 0u;
    }
    su_reset(s);
    return 0;
}

/* Clears registers and statistics; keeps the configuration, the ports, the
 * frame constants s->k (host-loaded registers) and the tap's buffer (tap,
 * tap_cap), emptying it. */
void su_reset(su_t *s)
{
    s->tap_n = 0;
    s->tap_lost = 0;
    s->line = 0;
    s->phase = SU_P_IDLE;
    s->countdown = 0;
    memset(&s->cur, 0, sizeof s->cur);
    memset(&s->quad, 0, sizeof s->quad);
    s->split_dir = 0;
    memset(s->stack, 0, sizeof s->stack);
    s->cur_in = 0;
    memset(s->stack_in, 0, sizeof s->stack_in);
    s->sp = 0;
    s->spilled = 0;
    s->eol_line = 0;
    memset(&s->st, 0, sizeof s->st);
    s->ovf = 0;
}



/* cur's control points all in range (su_t.cur_in), checked once. */
static int cur_in_range(su_t *s)
{
    if (!s->cur_in)
        s->cur_in = (int8_t)piece_in_range(&s->cur, &s->lanes);
    return s->cur_in;
}

static const int corner_i[4] = {0, 3, 3, 0}, corner_j[4] = {0, 0, 3, 3};
/* Edge k's interior control points (i, j), in order from corner k to k + 1. */
static const uint8_t edge_ij[4][2][2] = {{{1, 0}, {2, 0}}, {{3, 1}, {3, 2}}, {{2, 3}, {1, 3}}, {{0, 2}, {0, 1}}};

/* The quad's geometry from the flat piece cur (the intensities come in SHADE). */
static void quad_geometry(su_t *s)
{
    const rtl_piece_t *p = &s->cur;
    rtl_quad_t *q = &s->quad;
    q->kind = K_ITEM;
    q->line = s->line;
    q->pid = p->pid;
    q->u0 = p->u0;
    q->v0 = p->v0;
    q->ul = p->ul;
    q->vl = p->vl;
    /* exact: the PROJECT divider's 28 quotients (the SU -> SG quad stays in
     * screen space, so SG and ZB are the same in both modes). The rational
     * boundary curve lies in the hull of its projected control points, so the
     * edge cover (sg.h) stays sound on the projected interior points. */
    int ex = is_exact(&s->cfg), in = ex && cur_in_range(s);
    for (int k = 0; k < 4; k++) {
        const fx_t *c = p->p[corner_i[k]][corner_j[k]];
        q->x[k] = ex ? div_xy(c[C_X], c[C_Z], &s->cfg, &s->ovf, in) : c[C_X];
        q->y[k] = ex ? div_xy(c[C_Y], c[C_Z], &s->cfg, &s->ovf, in) : c[C_Y];
        q->z[k] = ex ? div_zs(p->hn, c[C_Z], &s->cfg) : c[C_Z];
        q->hq[k] = ex ? c[C_Z] : 0;
        q->a[k] = 0;
        q->n[k][0] = q->n[k][1] = q->n[k][2] = 0; /* set in SHADE for Phong and Blinn (zb_shade.h) */
        for (int t = 0; t < 2; t++) {
            const fx_t *e = p->p[edge_ij[k][t][0]][edge_ij[k][t][1]];
            q->ex[k][t] = ex ? div_xy(e[C_X], e[C_Z], &s->cfg, &s->ovf, in) : e[C_X];
            q->ey[k][t] = ex ? div_xy(e[C_Y], e[C_Z], &s->cfg, &s->ovf, in) : e[C_Y];
        }
    }
}

static void finish_test(su_t *s)
{
    int cull, ret, dir = 0, flat, back = 0;
    if (is_exact(&s->cfg)) {
        exact_bounds(&s->cur, &s->cfg, s->line, &cull, &ret);
        /* The datapath forms every result; the model computes only those
         * the decision below reads: a culled or returned piece needs neither
         * the flatness test nor the back-face test. */
        flat = 0;
        if (!cull && !ret) {
            flat = flat_exact(&s->cur, &s->cfg, s->tol9, &dir);
            if (s->cfg.su_cull_backfaces)
                back = su_backfacing_exact(&s->cur);
        }
        s->st.adds += s->test_adds;
        s->st.muls += s->test_muls;
    } else {
        uint32_t adds = 0;
        fx_t x0, x1, y0, y1;
        hull_core(&s->cur, &x0, &x1, &y0, &y1, &adds);
        unsigned f = s->cfg.xy.frac_bits;
        cull = lt_half(x1, 0, f) | gt_half(x0, s->cfg.width, f) | lt_half(y1, s->line, f) |
               gt_half(y0, s->cfg.height, f);
        ret = gt_half(y0, (int64_t)s->line + 1, f);
        adds += 5;
        flat = 0;
        if (!cull && !ret) {
            flat = flat_core(&s->cur, s->tol9, &dir, &adds);
            if (s->cfg.su_cull_backfaces)
                back = su_backfacing(&s->cur);
        } else {
            adds += SU_TEST_ADDS - 65; /* flat_core's count */
        }
        if (s->cfg.su_cull_backfaces)
            adds += SU_CULL_ADDS;
        s->st.adds += adds;
    }
    if (cull) {
        s->st.culled++;
        s->phase = SU_P_IDLE;
    } else if (ret) {
        s->phase = SU_P_OUT_PS;
    } else if (back) {
        s->st.backface_culled++;
        s->phase = SU_P_IDLE;
    } else if (flat || s->cur.depth >= s->cfg.su_max_depth || s->sp >= SU_STACK_MAX - 1) {
        /* The last condition cannot hold (the stack is at most su.max_depth
         * deep); it keeps the stack in bounds whatever the input's depth. */
        if (!flat)
            s->st.depth_limit_hits++;
        s->st.flat++;
        quad_geometry(s);
        s->phase = SU_P_SHADE;
        s->countdown = 4u * (uint32_t)s->cfg.su_shade_cycles;
        if (is_exact(&s->cfg)) {
            /* PROJECT runs beside SHADE (the divider and the shader are
             * separate datapaths); only its excess is a phase of its own. */
            s->st.quotients += SU_PROJECT_QUOTIENTS;
            if (s->project_extra > 0) {
                s->phase = SU_P_PROJECT;
                s->countdown = s->project_extra;
            }
        }
    } else {
        s->split_dir = dir;
        s->phase = SU_P_SPLIT;
        s->countdown = ceil_div(SU_SPLIT_ADDS, (uint32_t)s->cfg.su_adders);
    }
}

static void start_test(su_t *s)
{
    s->phase = SU_P_TEST;
    s->countdown = s->test_cycles;
}

static void push_staged(su_t *s)
{
    s->sp++;
    if ((uint64_t)s->sp > s->st.stack_max)
        s->st.stack_max = (uint64_t)s->sp;
}

static void finish_split(su_t *s)
{
    int in = s->lanes.narrow ? cur_in_range(s) : s->cur_in;
    split_piece_fit(&s->cur, s->split_dir, s->cfg.su_rounding, &s->cur, &s->stack[s->sp], &s->cfg, &s->ovf,
                    &s->lanes, in);
    s->cur_in = s->stack_in[s->sp] = (int8_t)in;
    s->st.splits++;
    if (s->cur.depth > s->st.max_level)
        s->st.max_level = s->cur.depth;
    s->st.adds += SU_SPLIT_ADDS;
    s->st.shifts += SU_SPLIT_ADDS;
    if (s->sp - s->spilled < s->cfg.su_stack_depth) {
        push_staged(s);
        start_test(s);
        return;
    }
    /* On-chip part full: the bottom on-chip entry goes to memory first; the
     * high half waits in the staging slot stack[sp]. */
    s->phase = SU_P_SPILL;
    s->countdown = 0; /* 0: request not issued yet */
    if (!mem_busy(s->mem, MEM_SPILL)) {
        mem_request(s->mem, MEM_SPILL, s->piece_bytes, 1);
        s->countdown = 1;
    }
}

/* SHADE's corner c of cur into the quad. */
static void shade_one(su_t *s, int c)
{
    fx_t *nout = s->cfg.shade_model ? s->quad.n[c] : NULL;
    s->quad.a[c] = cur_in_range(s) ? shade_corner_in(&s->cur, c, &s->k, &s->cfg, nout)
                                   : su_shade_corner_n(&s->cur, corner_i[c], corner_j[c], &s->k, &s->cfg, nout);
}

/* One cycle of TEST, SPLIT or SHADE. */
static unit_state_t op_cycle(su_t *s)
{
    s->countdown--;
    if (s->phase == SU_P_SHADE) {
        uint32_t sc = (uint32_t)s->cfg.su_shade_cycles;
        if (s->countdown % sc == 0) {
            int c = 3 - (int)(s->countdown / sc);
            shade_one(s, c);
            s->st.corners_shaded++;
        }
        if (s->countdown == 0)
            s->phase = SU_P_OUT_SG;
        return U_BUSY;
    }
    if (s->countdown == 0) {
        if (s->phase == SU_P_TEST) {
            finish_test(s);
        } else if (s->phase == SU_P_PROJECT) {
            s->phase = SU_P_SHADE;
            s->countdown = 4u * (uint32_t)s->cfg.su_shade_cycles;
        } else {
            finish_split(s);
        }
    }
    return U_BUSY;
}

/* Take the next piece: from the stack, else a fill, else the input FIFO. */
static unit_state_t dispatch(su_t *s)
{
    if (s->sp > 0) {
        if (s->sp > s->spilled) {
            s->cur = s->stack[--s->sp];
            s->cur_in = s->stack_in[s->sp];
            start_test(s);
            return op_cycle(s);
        }
        s->phase = SU_P_FILL;
        s->countdown = 0;
        if (!mem_busy(s->mem, MEM_SPILL)) {
            mem_request(s->mem, MEM_SPILL, s->piece_bytes, 0);
            s->countdown = 1;
        }
        return U_STALL_IN;
    }
    if (!fifo_valid(s->in))
        return U_IDLE;
    const rtl_piece_t *h = (const rtl_piece_t *)fifo_peek(s->in);
    if (h->kind == K_EOL) {
        s->eol_line = h->line;
        fifo_pop(s->in, NULL);
        s->phase = SU_P_EOL_SG;
        return U_BUSY;
    }
    fifo_pop(s->in, &s->cur);
    s->cur_in = 0; /* not known until checked */
    start_test(s);
    return op_cycle(s);
}

/* SPILL / FILL: issue the request if the port was busy, else wait for it.
 * Returns 1 once the transfer is done. */
static int mem_wait(su_t *s, int is_write)
{
    if (s->countdown == 0) {
        if (!mem_busy(s->mem, MEM_SPILL)) {
            mem_request(s->mem, MEM_SPILL, s->piece_bytes, is_write);
            s->countdown = 1;
        }
        return 0;
    }
    return !mem_busy(s->mem, MEM_SPILL);
}

void su_tick(su_t *s)
{
    unit_state_t u = U_IDLE;
    switch (s->phase) {
    case SU_P_IDLE:
        u = dispatch(s);
        break;
    case SU_P_TEST:
    case SU_P_SPLIT:
    case SU_P_PROJECT:
    case SU_P_SHADE:
        u = op_cycle(s);
        break;
    case SU_P_SPILL:
        if (!mem_wait(s, 1)) {
            u = U_STALL_OUT;
            break;
        }
        s->spilled++;
        s->st.spills++;
        push_staged(s);
        start_test(s);
        u = op_cycle(s);
        break;
    case SU_P_FILL:
        if (!mem_wait(s, 0)) {
            u = U_STALL_IN;
            break;
        }
        s->spilled--;
        s->st.fills++;
        s->phase = SU_P_IDLE;
        u = dispatch(s);
        break;
    case SU_P_OUT_SG:
        if (!fifo_ready(s->out_sg)) {
            u = U_STALL_OUT;
            break;
        }
        fifo_push(s->out_sg, &s->quad);
        s->st.quads_out++;
        /* The validation tap: a copy of every quad sent (su.h). Pushes happen
         * only here, in a tick (su_quiet is 0 in OUT_SG when su_sg is ready),
         * never inside a skipped stretch. */
        if (s->tap) {
            if (s->tap_n < s->tap_cap)
                s->tap[s->tap_n++] = s->quad;
            else
                s->tap_lost++;
        }
        s->phase = SU_P_IDLE;
        u = U_BUSY;
        break;
    case SU_P_OUT_PS:
        if (!fifo_ready(s->out_ps)) {
            u = U_STALL_OUT;
            break;
        }
        fifo_push(s->out_ps, &s->cur);
        s->st.returned++;
        s->phase = SU_P_IDLE;
        u = U_BUSY;
        break;
    case SU_P_EOL_SG:
        if (!fifo_ready(s->out_sg)) {
            u = U_STALL_OUT;
            break;
        } else {
            rtl_quad_t q;
            memset(&q, 0, sizeof q);
            q.kind = K_EOL;
            q.line = s->eol_line;
            fifo_push(s->out_sg, &q);
        }
        s->phase = SU_P_EOL_PS;
        u = U_BUSY;
        break;
    case SU_P_EOL_PS:
        if (!fifo_ready(s->out_ps)) {
            u = U_STALL_OUT;
            break;
        } else {
            rtl_piece_t e;
            memset(&e, 0, sizeof e);
            e.kind = K_EOL;
            e.line = s->eol_line;
            fifo_push(s->out_ps, &e);
        }
        s->st.eol++;
        s->line = s->eol_line < INT32_MAX ? s->eol_line + 1 : INT32_MAX;
        s->phase = SU_P_IDLE;
        u = U_BUSY;
        break;
    }
    unit_count(&s->st.u, u);
}

/* Skip proof obligations (against su_tick, op_cycle, dispatch, mem_wait):
 *  - IDLE with an empty stack and an empty input: dispatch counts idle and
 *    changes nothing (PS, the producer, is quiet in a skip).
 *  - TEST, SPLIT with countdown c: each tick decrements it, the c-th one
 *    finishes the operation: c - 1 quiet ticks, busy.
 *  - SHADE with countdown c: c busy ticks; those that bring the countdown to
 *    a multiple of su.shade_cycles shade a corner, which reads only cur, the
 *    frame constants and the configuration and writes only quad.a and a
 *    counter, so su_skip does those shadings too; the c-th moves to OUT_SG,
 *    which then stalls (quiet, below) if su_sg is full now, else pushes.
 *  - SPILL (FILL) while mem_busy(MEM_SPILL): stall_out (stall_in), changes
 *    nothing, whether the request is issued (countdown 1) or not (0), for as
 *    long as the bus does not complete that port's transfer.
 *  - OUT_SG, EOL_SG with su_sg full; OUT_PS, EOL_PS with su_ps full:
 *    stall_out, changes nothing (SG and PS, the consumers, are quiet).
 *  - anything else: 0. */
uint64_t su_quiet(const su_t *s)
{
    switch (s->phase) {
    case SU_P_TEST:
    case SU_P_SPLIT:
    case SU_P_PROJECT:
        return s->countdown > 0 ? s->countdown - 1u : 0;
    case SU_P_SHADE:
        return fifo_ready(s->out_sg) ? s->countdown : RTL_QUIET_FOREVER;
    case SU_P_IDLE:
        return s->sp == 0 && !fifo_valid(s->in) ? RTL_QUIET_FOREVER : 0;
    case SU_P_SPILL:
    case SU_P_FILL:
        return mem_busy(s->mem, MEM_SPILL) ? RTL_QUIET_FOREVER : 0;
    case SU_P_OUT_SG:
    case SU_P_EOL_SG:
        return fifo_ready(s->out_sg) ? 0 : RTL_QUIET_FOREVER;
    case SU_P_OUT_PS:
    case SU_P_EOL_PS:
        return fifo_ready(s->out_ps) ? 0 : RTL_QUIET_FOREVER;
    default:
        return 0;
    }
}

void su_skip(su_t *s, uint64_t k)
{
    switch (s->phase) {
    case SU_P_TEST:
    case SU_P_SPLIT:
    case SU_P_PROJECT:
        s->countdown -= (uint32_t)k;
        unit_count_n(&s->st.u, U_BUSY, k);
        return;
    case SU_P_SHADE: {
        /* The t ticks bring the countdown to c - 1, ..., c - t (>= 0);
         * op_cycle shades corner 3 - v / sc at each multiple v of sc. */
        uint64_t t = k < s->countdown ? k : s->countdown;
        int64_t sc = s->cfg.su_shade_cycles, hi = (int64_t)s->countdown - 1, lo = (int64_t)s->countdown - (int64_t)t;
        for (int64_t v = hi - hi % sc; v >= lo; v -= sc) {
            int c = 3 - (int)(v / sc);
            shade_one(s, c);
            s->st.corners_shaded++;
        }
        s->countdown = (uint32_t)lo;
        unit_count_n(&s->st.u, U_BUSY, t);
        if (s->countdown == 0) {
            s->phase = SU_P_OUT_SG;
            unit_count_n(&s->st.u, U_STALL_OUT, k - t); /* su_sg full: su_quiet */
        }
        return;
    }
    case SU_P_IDLE:
        unit_count_n(&s->st.u, U_IDLE, k);
        return;
    case SU_P_FILL:
        unit_count_n(&s->st.u, U_STALL_IN, k);
        return;
    default: /* SPILL, OUT_*, EOL_* stalled */
        unit_count_n(&s->st.u, U_STALL_OUT, k);
        return;
    }
}
