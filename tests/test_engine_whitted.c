/* test_engine_whitted.c - engine whitted (Whitted's algorithm, paper sec. 4):
 * monotone splitting, Newton from the previous line's seed and its
 * binary-search fallback, the curvature rule, the silhouette generator and its
 * Hermite approximation on patches with a closed-form silhouette, the
 * generator's defaults, coverage of folded patches, the tea set against the
 * ray-cast ground truth, the stats, refused options. */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pl_test.h"
#include "bezier.h"
#include "compare.h"
#include "engine_whitted.h"
#include "fixture.h"
#include "runcli.h"

/* A patch grid as the const the interfaces take. */
#define CG(g) ((const vec3(*)[4])(g))

/* The test's own Horner, so that checks do not go through the engine's. */
static double poly(const double c[4], double t) { return c[0] + t * (c[1] + t * (c[2] + t * c[3])); }

/* ---- monotone splitting ---- */

static void assert_monotone(const double y[4], double t0, double t1)
{
    double prev = poly(y, t0), sign = 0.0;
    for (int k = 1; k <= 1000; k++) {
        double t = t0 + (t1 - t0) * k / 1000.0, v = poly(y, t), d = v - prev;
        if (d != 0.0) {
            if (sign == 0.0)
                sign = d > 0 ? 1.0 : -1.0;
            assert_true(d * sign > 0.0);
        }
        prev = v;
    }
}

static void test_monotone_split(void **state)
{
    (void)state;
    /* y' = 3 (t - 1/4)(t - 3/4): y = t^3 - 1.5 t^2 + 0.5625 t, extrema at 1/4 and 3/4. */
    const double y[4] = {2.0, 0.5625, -1.5, 1.0};
    double b[4];
    assert_int_equal(wh_monotone_split(y, 0.0, 1.0, b), 4);
    assert_true(b[0] == 0.0 && b[3] == 1.0);
    assert_true(fabs(b[1] - 0.25) < 1e-12);
    assert_true(fabs(b[2] - 0.75) < 1e-12);
    for (int k = 0; k < 3; k++)
        assert_monotone(y, b[k], b[k + 1]);
    /* The unsplit cubic is not monotone (an independent check that splitting was needed). */
    assert_true(poly(y, 0.25) > poly(y, 0.0) && poly(y, 0.25) > poly(y, 0.5));
    /* A sub-range holding one extremum: two pieces; holding none: one. */
    assert_int_equal(wh_monotone_split(y, 0.5, 1.0, b), 3);
    assert_true(fabs(b[1] - 0.75) < 1e-12);
    assert_int_equal(wh_monotone_split(y, 0.3, 0.7, b), 2);
    /* Scaled and negated: the same roots (the stable quadratic formula). */
    const double y2[4] = {-7.0, -0.5625e6, 1.5e6, -1.0e6};
    assert_int_equal(wh_monotone_split(y2, 0.0, 1.0, b), 4);
    assert_true(fabs(b[1] - 0.25) < 1e-12 && fabs(b[2] - 0.75) < 1e-12);
    /* An inflection with y' = 0 (a double root) is no extremum: (t - 1/2)^3. */
    const double y3[4] = {-0.125, 0.75, -1.5, 1.0};
    assert_int_equal(wh_monotone_split(y3, 0.0, 1.0, b), 2);
    assert_monotone(y3, 0.0, 1.0);
    /* A quadratic (c3 = 0): one extremum from the linear y'. */
    const double y4[4] = {0.0, 1.0, -2.5, 0.0};
    assert_int_equal(wh_monotone_split(y4, 0.0, 1.0, b), 3);
    assert_true(fabs(b[1] - 0.2) < 1e-12);
    /* A line: nothing to split. */
    const double y5[4] = {3.0, 4.0, 0.0, 0.0};
    assert_int_equal(wh_monotone_split(y5, 0.0, 1.0, b), 2);
}

/* ---- the intersection processor ---- */

static void test_newton_seeded(void **state)
{
    (void)state;
    /* y = 10 + 50 t + 100 t^3, monotone on [0, 1] from 10 to 160: the scan
     * lines 10.5 .. 159.5 in order, each from the previous line's solution. */
    const double y[4] = {10.0, 50.0, 0.0, 100.0};
    wh_count_t c = {0};
    double t = 0.0;
    int lines = 0;
    for (double yc = 10.5; yc < 160.0; yc += 1.0, lines++) {
        t = wh_solve_y(y, 0.0, 1.0, yc, t, &c);
        assert_true(fabs(poly(y, t) - yc) <= 1e-9);
        assert_true(t >= 0.0 && t <= 1.0);
    }
    print_message("# %d lines: %llu Newton steps, %llu fallbacks\n", lines, (unsigned long long)c.newton_iters,
                  (unsigned long long)c.fallbacks);
    assert_int_equal(c.newton_failures, 0);
    assert_int_equal(c.fallbacks, 0);
    /* Coherence: one line down moves t by 1/y' <= 1/50, so Newton from the
     * previous t converges in a few steps (quadratically: 1e-9 px within 3). */
    assert_true(c.newton_iters <= 3u * (uint64_t)lines);
    /* From a poor seed (the far end) it still converges, with more steps. */
    wh_count_t c2 = {0};
    t = wh_solve_y(y, 0.0, 1.0, 12.5, 1.0, &c2);
    assert_true(fabs(poly(y, t) - 12.5) <= 1e-9);
    assert_int_equal(c2.fallbacks, 0);
    /* A decreasing piece, a sub-range and a seed outside it (clamped). */
    const double yd[4] = {200.0, -30.0, -20.0, 0.0};
    wh_count_t c3 = {0};
    t = wh_solve_y(yd, 0.2, 0.9, poly(yd, 0.6), -5.0, &c3);
    assert_true(fabs(t - 0.6) < 1e-9);
    assert_int_equal(c3.fallbacks, 0);
}

static void test_newton_fallback(void **state)
{
    (void)state;
    /* y = (t - 1/2)^3 + 1e-3 (t - 1/2): monotone, nearly flat at the inflection.
     * Seeded there, Newton's first step (slope 1e-3) leaves [0, 1]. */
    const double y[4] = {-0.125 - 0.0005, 0.75 + 0.001, -1.5, 1.0};
    assert_true(fabs(poly(y, 0.5)) < 1e-15);
    wh_count_t c = {0};
    double yc = poly(y, 0.9);
    double t = wh_solve_y(y, 0.0, 1.0, yc, 0.5, &c);
    assert_int_equal(c.fallbacks, 1);
    assert_int_equal(c.newton_failures, 1);
    assert_true(fabs(t - 0.9) < 1e-9);
    /* y' = 0 exactly at the seed: (t - 1/2)^3 from t = 1/2. */
    const double y3[4] = {-0.125, 0.75, -1.5, 1.0};
    wh_count_t c2 = {0};
    t = wh_solve_y(y3, 0.0, 1.0, poly(y3, 0.2), 0.5, &c2);
    assert_int_equal(c2.fallbacks, 1);
    assert_true(fabs(t - 0.2) < 1e-9);
    /* The same solves from a good seed need no fallback. */
    wh_count_t c3 = {0};
    t = wh_solve_y(y, 0.0, 1.0, yc, 0.88, &c3);
    assert_int_equal(c3.fallbacks, 0);
    assert_true(fabs(poly(y, t) - yc) <= 1e-9);
}

/* ---- patches from polynomials ---- */

static double binom(int n, int k)
{
    static const double b[4][4] = {{1, 0, 0, 0}, {1, 1, 0, 0}, {1, 2, 1, 0}, {1, 3, 3, 1}};
    return b[n][k];
}

/* Bezier control values of the bicubic sum_ij a[i][j] u^i v^j: b_kl =
 * sum_{i<=k, j<=l} C(k,i) C(l,j) / (C(3,i) C(3,j)) a_ij (degree elevation). */
static void power_to_bezier(double a[4][4], double b[4][4])
{
    for (int k = 0; k < 4; k++)
        for (int l = 0; l < 4; l++) {
            double s = 0.0;
            for (int i = 0; i <= k; i++)
                for (int j = 0; j <= l; j++)
                    s += binom(k, i) * binom(l, j) / (binom(3, i) * binom(3, j)) * a[i][j];
            b[k][l] = s;
        }
}

static double poly2(double a[4][4], double u, double v)
{
    double s = 0.0;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            s += a[i][j] * pow(u, i) * pow(v, j);
    return s;
}

/* A screen-space patch with x, y, z the given polynomials. */
static void make_patch(double ax[4][4], double ay[4][4], double az[4][4], vec3 g[4][4])
{
    double bx[4][4], by[4][4], bz[4][4];
    power_to_bezier(ax, bx);
    power_to_bezier(ay, by);
    power_to_bezier(az, bz);
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            g[i][j] = v3(bx[i][j], by[i][j], bz[i][j]);
    /* The construction itself: the patch is the polynomial. */
    for (double u = 0.0; u <= 1.0; u += 0.125)
        for (double v = 0.0; v <= 1.0; v += 0.125) {
            vec3 p = bz_eval_grid(CG(g), u, v);
            assert_true(fabs(p.x - poly2(ax, u, v)) < 1e-9 && fabs(p.y - poly2(ay, u, v)) < 1e-9 &&
                        fabs(p.z - poly2(az, u, v)) < 1e-12);
        }
}

/* The silhouette patch: x = X0 + W u, y = Y0 + H (v^2 - 2 s(u) v), z = 0.5 + 0.1 v,
 * s(u) = A + B u + C u^2. Nz = x_u y_v - x_v y_u = 2 W H (v - s(u)): the silhouette
 * is exactly v = s(u), on the screen x = X0 + W u, y = Y0 - H s(u)^2. */
#define SX0 40.0
#define SY0 180.0
#define SW 160.0
#define SH 200.0
#define SA 0.3
#define SB 0.3
#define SC (-0.2)
static double sil_s(double u) { return SA + SB * u + SC * u * u; }

static void sil_patch(vec3 g[4][4])
{
    double ax[4][4] = {{0}}, ay[4][4] = {{0}}, az[4][4] = {{0}};
    ax[0][0] = SX0;
    ax[1][0] = SW;
    ay[0][0] = SY0;
    ay[0][2] = SH;
    ay[0][1] = -2.0 * SH * SA;
    ay[1][1] = -2.0 * SH * SB;
    ay[2][1] = -2.0 * SH * SC;
    az[0][0] = 0.5;
    az[0][1] = 0.1;
    make_patch(ax, ay, az, g);
}

static void test_silhouette_closed_form(void **state)
{
    (void)state;
    vec3 g[4][4];
    sil_patch(g);
    /* Nz as the engine computes it, against the closed form. */
    for (double u = 0.0; u <= 1.0; u += 0.25)
        for (double v = 0.0; v <= 1.0; v += 0.25)
            assert_true(fabs(wh_nz(CG(g), u, v) - 2.0 * SW * SH * (v - sil_s(u))) < 1e-6);
    wh_sil_t s;
    assert_int_equal(wh_silhouette_find(CG(g), 0.0, 1.0, 0.0, 1.0, &s), WH_SIL_SPAN);
    assert_int_equal(s.count, 2);
    /* Crossings on u = u1 (side 1) at v = s(1) = 0.4 and u = u0 (side 3) at v = s(0) = 0.3. */
    assert_int_equal(s.side[0], 1);
    assert_int_equal(s.side[1], 3);
    assert_true(fabs(s.u[0] - 1.0) < 1e-15 && fabs(s.v[0] - sil_s(1.0)) < 1e-9);
    assert_true(fabs(s.u[1] - 0.0) < 1e-15 && fabs(s.v[1] - sil_s(0.0)) < 1e-9);

    double c[3][4], k;
    wh_silhouette_hermite(CG(g), s.u[0], s.v[0], s.u[1], s.v[1], c, &k);
    /* The paper's alpha: |du| = 1, |dv| = 0.1: a_u = -(1 / 1.1) sqrt(1.01). */
    assert_true(fabs(k - sqrt(1.01) / 1.1) < 1e-9);
    /* End points on the true silhouette. */
    assert_true(fabs(poly(c[0], 0.0) - (SX0 + SW)) < 1e-9 && fabs(poly(c[1], 0.0) - (SY0 - SH * 0.16)) < 1e-9);
    assert_true(fabs(poly(c[0], 1.0) - SX0) < 1e-9 && fabs(poly(c[1], 1.0) - (SY0 - SH * 0.09)) < 1e-9);
    /* Between them: the distance in y from the true curve y = Y0 - H s(u)^2 at
     * the Hermite point's own x. Against it, the Hermite with the exact tangents
     * (on the silhouette f_v has no x, y part, so the silhouette's own tangent is
     * du f_u): x is then linear in t and the classical Hermite bound holds,
     * h^4 max|y^(4)| / 384 = H 24 C^2 / 384 = 0.5 px. The paper's alpha shortens
     * both tangents by k = 0.914 (|a_u'| + |a_v'| = 1 before the arclength
     * scaling), which moves points along the curve and adds error: measured
     * 1.063 px on this 160 x 200 px patch; asserted below 1.25 px. */
    vec3 fa, fva, fb, fvb;
    bz_deriv_grid(CG(g), s.u[0], s.v[0], &fa, &fva);
    bz_deriv_grid(CG(g), s.u[1], s.v[1], &fb, &fvb);
    double du = s.u[1] - s.u[0];
    const double P0[2] = {SX0 + SW, SY0 - SH * 0.16}, P1[2] = {SX0, SY0 - SH * 0.09};
    const double T0[2] = {du * fa.x, du * fa.y}, T1[2] = {du * fb.x, du * fb.y};
    double emax = 0.0, eexact = 0.0, xprev = INFINITY;
    for (int i = 0; i <= 400; i++) {
        double t = i / 400.0, x = poly(c[0], t), y = poly(c[1], t), u = (x - SX0) / SW;
        assert_true(x <= xprev + 1e-9); /* x runs one way: the curve is a graph over x */
        xprev = x;
        assert_true(u > -1e-9 && u < 1.0 + 1e-9);
        emax = fmax(emax, fabs(y - (SY0 - SH * sil_s(u) * sil_s(u))));
        /* The textbook Hermite basis h00, h10, h01, h11. */
        double h00 = 2 * t * t * t - 3 * t * t + 1, h10 = t * t * t - 2 * t * t + t, h01 = -2 * t * t * t + 3 * t * t,
               h11 = t * t * t - t * t;
        double xe = h00 * P0[0] + h10 * T0[0] + h01 * P1[0] + h11 * T1[0];
        double ye = h00 * P0[1] + h10 * T0[1] + h01 * P1[1] + h11 * T1[1], ue = (xe - SX0) / SW;
        eexact = fmax(eexact, fabs(ye - (SY0 - SH * sil_s(ue) * sil_s(ue))));
    }
    print_message("# Hermite silhouette: max error %.4f px with the paper's alpha (k = %.4f), %.4f px with "
                  "exact tangents\n",
                  emax, k, eexact);
    assert_true(eexact <= 0.5 + 1e-9); /* attained: y^(4) is constant */
    assert_true(emax < 1.25);
    assert_true(emax > 1e-3); /* it is an approximation: a quartic, not a cubic */
    /* Split at u = 1/2 (two subpatches): the error drops (h^4). */
    double e2 = 0.0;
    for (int half = 0; half < 2; half++) {
        double u0 = 0.5 * half, u1 = u0 + 0.5;
        assert_int_equal(wh_silhouette_find(CG(g), u0, u1, 0.0, 1.0, &s), WH_SIL_SPAN);
        wh_silhouette_hermite(CG(g), s.u[0], s.v[0], s.u[1], s.v[1], c, NULL);
        for (int i = 0; i <= 200; i++) {
            double t = i / 200.0, x = poly(c[0], t), y = poly(c[1], t), u = (x - SX0) / SW;
            e2 = fmax(e2, fabs(y - (SY0 - SH * sil_s(u) * sil_s(u))));
        }
    }
    print_message("# two segments: max error %.4f px\n", e2);
    assert_true(e2 < emax / 4.0);
}

/* Newton on a known surface: the edge f(c, v) of the silhouette patch is
 * x = X0 + W c, y = Y0 + H (v^2 - 2 s v) with s = s(c), whose extremum is at
 * v = s and whose crossings with y = yc are v = s -+ sqrt(s^2 + (yc - Y0) / H)
 * in closed form. The iso-curve, its monotone split and every line's solution
 * from the previous line's seed are checked against them. */
static void test_newton_on_surface(void **state)
{
    (void)state;
    vec3 g[4][4];
    sil_patch(g);
    const double c = 0.6, sc = sil_s(c);
    double e[3][4];
    wh_iso_curve(CG(g), 1, c, e);
    for (int k = 0; k <= 8; k++) {
        double v = k / 8.0;
        assert_true(fabs(poly(e[0], v) - (SX0 + SW * c)) < 1e-9);
        assert_true(fabs(poly(e[1], v) - (SY0 + SH * (v * v - 2 * sc * v))) < 1e-9);
    }
    double b[4];
    assert_int_equal(wh_monotone_split(e[1], 0.0, 1.0, b), 3);
    assert_true(fabs(b[1] - sc) < 1e-12);
    /* Piece 0, v in [0, s]: y falls from Y0 to Y0 - H s^2; piece 1 rises to Y0 + H (1 - 2s). */
    wh_count_t cnt = {0};
    int lines = 0;
    for (int p = 0; p < 2; p++) {
        double ya = poly(e[1], b[p]), yb = poly(e[1], b[p + 1]);
        double lo = fmin(ya, yb), hi = fmax(ya, yb);
        double t = -1.0;
        for (double yc = floor(lo - 0.5) + 1.5; yc < hi; yc += 1.0, lines++) {
            double seed = t < 0.0 ? 0.5 * (b[p] + b[p + 1]) : t;
            t = wh_solve_y(e[1], b[p], b[p + 1], yc, seed, &cnt);
            double r = sqrt(sc * sc + (yc - SY0) / SH), want = p == 0 ? sc - r : sc + r;
            assert_true(fabs(t - want) < 1e-9);
        }
    }
    print_message("# surface edge: %d lines, %llu Newton steps, %llu fallbacks\n", lines,
                  (unsigned long long)cnt.newton_iters, (unsigned long long)cnt.fallbacks);
    assert_true(lines > 100);
    /* Near the extremum y' -> 0 and the first line of each piece starts far off;
     * elsewhere one or two steps a line. */
    assert_true(cnt.newton_iters <= 4u * (uint64_t)lines);
    assert_true(cnt.fallbacks <= 2);
}

/* ---- the generator's defaults ---- */

/* x = X0 + W u, y = Y0 + H gy(u, v) with gy given; Nz = W H d gy / dv. */
static void fold_patch(double gy[4][4], vec3 g[4][4])
{
    double ax[4][4] = {{0}}, ay[4][4] = {{0}}, az[4][4] = {{0}};
    ax[0][0] = SX0;
    ax[1][0] = SW;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            ay[i][j] = SH * gy[i][j];
    ay[0][0] += SY0;
    az[0][0] = 0.5;
    az[1][0] = 0.05;
    az[0][1] = 0.1;
    make_patch(ax, ay, az, g);
}

/* gy_v = (u - 1/2)^2 + (v - 1/2)^2 - R^2, R^2 = 0.09: the silhouette is the circle
 * of radius 0.3 about the patch centre, wholly inside. gy = (u^2 - u + 1/4) v +
 * (v - 1/2)^3 / 3 - R^2 v. */
static void inside_patch(vec3 g[4][4])
{
    double gy[4][4] = {{0}};
    gy[0][1] = 0.25 - 0.09 + 0.25; /* 1/4 v from (u-1/2)^2 v, -R^2 v, and 3/4 v / 3 */
    gy[1][1] = -1.0;
    gy[2][1] = 1.0;
    gy[0][0] = -0.125 / 3.0;
    gy[0][2] = -0.5;
    gy[0][3] = 1.0 / 3.0;
    fold_patch(gy, g);
}

static void test_silhouette_defaults(void **state)
{
    (void)state;
    vec3 g[4][4];
    wh_sil_t s;
    inside_patch(g);
    assert_true(wh_nz(CG(g), 0.5, 0.5) < 0.0 && wh_nz(CG(g), 0.0, 0.5) > 0.0 && wh_nz(CG(g), 0.5, 0.0) > 0.0);
    assert_int_equal(wh_silhouette_find(CG(g), 0.0, 1.0, 0.0, 1.0, &s), WH_SIL_DEF_INSIDE);
    /* Its quarters each see the circle cross two sides: a segment each. */
    assert_int_equal(wh_silhouette_find(CG(g), 0.0, 0.5, 0.0, 0.5, &s), WH_SIL_SPAN);
    assert_true(s.side[0] == 1 && s.side[1] == 2);
    assert_true(fabs(hypot(s.u[0] - 0.5, s.v[0] - 0.5) - 0.3) < 1e-9);
    assert_int_equal(wh_silhouette_find(CG(g), 0.5, 1.0, 0.5, 1.0, &s), WH_SIL_SPAN);

    /* gy_v = (u - 1/2)^2 + v - 0.2: the silhouette v = 0.2 - (u - 1/2)^2 enters and
     * leaves through side v = 0 (at u = 1/2 +- sqrt(0.2)). */
    double gs[4][4] = {{0}};
    gs[0][1] = 0.25 - 0.2;
    gs[1][1] = -1.0;
    gs[2][1] = 1.0;
    gs[0][2] = 0.5;
    fold_patch(gs, g);
    assert_int_equal(wh_silhouette_find(CG(g), 0.0, 1.0, 0.0, 1.0, &s), WH_SIL_DEF_SIDE);
    assert_int_equal(s.count, 2);
    /* Crossed once: the part u in [0, 0.5] of that patch (side v = 0 once, at 0.053). */
    assert_int_equal(wh_silhouette_find(CG(g), 0.0, 0.5, 0.0, 1.0, &s), WH_SIL_SPAN);
    assert_int_equal(wh_silhouette_find(CG(g), 0.0, 0.5, 0.0, 0.1, &s), WH_SIL_SPAN);
    /* gy_v = (u - 1/2) (v - 1/2): two silhouettes crossing, four boundary crossings. */
    double gm[4][4] = {{0}};
    gm[0][1] = 0.25;
    gm[1][1] = -0.5;
    gm[0][2] = -0.25;
    gm[1][2] = 0.5;
    fold_patch(gm, g);
    assert_int_equal(wh_silhouette_find(CG(g), 0.0, 1.0, 0.0, 1.0, &s), WH_SIL_DEF_MANY);
    assert_int_equal(s.count, 4);
    /* A plane: none. */
    double gp[4][4] = {{0}};
    gp[0][1] = 1.0;
    fold_patch(gp, g);
    assert_int_equal(wh_silhouette_find(CG(g), 0.0, 1.0, 0.0, 1.0, &s), WH_SIL_NONE);
}

/* ---- one screen-space patch through the engine ---- */

typedef struct {
    camera_t cam;
    screen_scene_t ss;
    spatch_t p;
} one_t;

static void one_setup(one_t *o, const vec3 g[4][4])
{
    memset(o, 0, sizeof *o);
    view_t v = {0};
    v.eye = v3(0, -10, 0);
    v.look_at = v3(0, 0, 0);
    v.up = v3(0, 0, 1);
    v.fov_deg = 40.0;
    v.width = v.height = 256;
    v.light = v3(0.3, -1.0, 0.5);
    assert_int_equal(camera_init(&o->cam, &v, NULL), PL_OK);
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            o->p.s[i][j] = g[i][j];
            /* World points: only the normals use them; any smooth surface will do. */
            o->p.w[i][j] = v3(g[i][j].x / 100.0, g[i][j].z * 10.0, -g[i][j].y / 100.0);
        }
    o->p.zscale = 0.5 / o->cam.f;
    o->ss.count = 1;
    o->ss.patches = &o->p;
}

/* Render the patch; count pixels whose coverage disagrees with the exact image
 * (pixel centre with y between min_v and max_v of the column's curve x = X0 + W
 * u), leaving out those within margin px of a boundary of that interval. */
static uint64_t fold_coverage(const vec3 g[4][4], double tol, double margin, engine_stats_t *st, uint64_t *inside)
{
    one_t o;
    one_setup(&o, g);
    render_opts_t ro;
    render_opts_default(&ro);
    ro.flat_tol = tol;
    framebuffer_t fb;
    assert_int_equal(fb_alloc(&fb, 256, 256), PL_OK);
    memset(st, 0, sizeof *st);
    pl_diag_t d;
    assert_int_equal(engine_whitted.render(&o.ss, &o.cam, &ro, &fb, st, &d), PL_OK);
    uint64_t bad = 0;
    *inside = 0;
    for (int i = 0; i < 256; i++) {
        double u = ((double)i + 0.5 - SX0) / SW;
        if (u < 0.01 || u > 0.99)
            continue; /* the left and right ends: x boundary pixels */
        double lo = INFINITY, hi = -INFINITY;
        for (int k = 0; k <= 4000; k++) {
            vec3 p = bz_eval_grid(CG(g), u, k / 4000.0);
            lo = fmin(lo, p.y);
            hi = fmax(hi, p.y);
        }
        for (int j = 0; j < 256; j++) {
            double yc = j + 0.5;
            if (fabs(yc - lo) < margin || fabs(yc - hi) < margin)
                continue;
            int want = yc > lo && yc < hi, got = fb.mask[(size_t)j * 256 + (size_t)i];
            *inside += (uint64_t)want;
            bad += (uint64_t)(want != got);
        }
    }
    fb_free(&fb);
    return bad;
}

static void test_fold_coverage(void **state)
{
    (void)state;
    vec3 g[4][4];
    engine_stats_t st;
    uint64_t inside;
    /* The closed-form silhouette: the patch folds over along v = s(u); drawn as one
     * loop without the silhouette edge, the doubly covered part would cancel. */
    sil_patch(g);
    uint64_t bad = fold_coverage(CG(g), 0.5, 1.0, &st, &inside);
    print_message("# silhouette patch: %llu of %llu pixels wrong, %llu edges, %llu cells\n",
                  (unsigned long long)bad, (unsigned long long)inside, (unsigned long long)st.edges,
                  (unsigned long long)st.polygons);
    assert_true(inside > 10000);
    assert_int_equal(bad, 0);
    assert_int_equal(st.silhouette_defaults, 0);
    /* One subpatch only (tolerance 64 px): exact away from a 1.25 px margin, the
     * single Hermite segment's error bound (test above). */
    bad = fold_coverage(CG(g), 64.0, 1.25, &st, &inside);
    print_message("# one subpatch: %llu wrong, %llu edges, %llu cells\n", (unsigned long long)bad,
                  (unsigned long long)st.edges, (unsigned long long)st.polygons);
    assert_int_equal(bad, 0);
    /* The silhouette inside: the generator defaults once, the patch is split
     * once, the four quarters each get a segment. */
    inside_patch(g);
    bad = fold_coverage(CG(g), 64.0, 1.0, &st, &inside);
    print_message("# inside patch: %llu of %llu pixels wrong, defaults %llu, splits %llu\n",
                  (unsigned long long)bad, (unsigned long long)inside, (unsigned long long)st.silhouette_defaults,
                  (unsigned long long)st.splits);
    assert_int_equal(st.silhouette_defaults, 1);
    assert_int_equal(st.splits, 1);
    /* The fold is a thin band here (gy varies little); measured 2 wrong pixels,
     * next to where the silhouette circle turns back in x and two quarters'
     * Hermite segments meet. */
    assert_true(inside > 2000);
    assert_true(bad <= 4);
}

/* The edge overlay draws the silhouette segment where the closed form puts it:
 * a red pixel within 2 px (the 1.06 px Hermite error and the pixel grid) of
 * y = Y0 - H s(u)^2 in every column, and the boundary v = 1 in white where it
 * is in the frame. */
static void test_edge_overlay(void **state)
{
    (void)state;
    vec3 g[4][4];
    sil_patch(g);
    one_t o;
    one_setup(&o, CG(g));
    render_opts_t ro;
    render_opts_default(&ro);
    ro.flat_tol = 64.0; /* one subpatch, one silhouette segment */
    framebuffer_t fb;
    assert_int_equal(fb_alloc(&fb, 256, 256), PL_OK);
    assert_int_equal(wh_edge_overlay(&o.ss, &o.cam, &ro, &fb), PL_OK);
    int cols = 0, wcols = 0;
    for (int i = (int)SX0 + 2; i < (int)(SX0 + SW) - 2; i++, cols++) {
        double u = ((double)i + 0.5 - SX0) / SW, ys = SY0 - SH * sil_s(u) * sil_s(u), yb = SY0 + SH * (1 - 2 * sil_s(u));
        int red = 0, white = 0;
        for (int j = (int)floor(ys) - 2; j <= (int)floor(ys) + 2; j++) {
            const uint8_t *p = fb.rgb + 3 * ((size_t)j * 256 + (size_t)i);
            red |= p[0] == 255 && p[1] == 40 && p[2] == 40;
        }
        assert_true(red);
        if (yb < 254.0) {
            for (int j = (int)floor(yb) - 1; j <= (int)floor(yb) + 1; j++) {
                const uint8_t *p = fb.rgb + 3 * ((size_t)j * 256 + (size_t)i);
                white |= p[0] == 255 && p[1] == 255 && p[2] == 255;
            }
            assert_true(white);
            wcols++;
        }
    }
    assert_true(cols > 100 && wcols > 50);
    fb_free(&fb);
}

/* ---- the curvature rule ---- */

static void test_interior_edges(void **state)
{
    (void)state;
    spatch_t p;
    memset(&p, 0, sizeof p);
    p.zscale = 1.0;
    /* A plane: no interior edges. */
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            p.s[i][j] = v3(30.0 * i, 20.0 * j, 0.5);
    int m, n;
    wh_interior_edges(&p, 0.5, &m, &n);
    assert_int_equal(m, 1);
    assert_int_equal(n, 1);
    /* Curved in u only: y = 100 * (bulge) with second difference D = 60 px. */
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            p.s[i][j] = v3(30.0 * i, 20.0 * j + (i == 1 || i == 2 ? 60.0 : 0.0), 0.5);
    wh_interior_edges(&p, 0.5, &m, &n);
    assert_int_equal(m, (int)ceil(sqrt(0.75 * 60.0 / 0.5))); /* 10 */
    assert_int_equal(n, 1);
    /* The rule's promise, checked independently: each of the m pieces of every
     * u iso-curve lies within tol of its chord. */
    double worst = 0.0;
    for (int jj = 0; jj <= 8; jj++)
        for (int k = 0; k < m; k++) {
            double v = jj / 8.0, a = (double)k / m, b = (double)(k + 1) / m;
            vec3 pa = bz_eval_grid(CG(p.s), a, v), pb = bz_eval_grid(CG(p.s), b, v);
            for (int s = 1; s < 50; s++) {
                vec3 q = bz_eval_grid(CG(p.s), a + (b - a) * s / 50.0, v);
                worst = fmax(worst, bz_dist_point_segment(q, pa, pb));
            }
        }
    print_message("# u pieces: %d, worst chord deviation %.3f px (tol 0.5)\n", m, worst);
    assert_true(worst <= 0.5);
    /* Depth counts in pixels of zscale; a huge curvature is capped. */
    p.zscale = 1e-9;
    p.s[1][0].z = 0.6;
    wh_interior_edges(&p, 0.5, &m, &n);
    assert_int_equal(m, WH_MAX_K);
    assert_int_equal(n, WH_MAX_K);
}

/* ---- the tea set against the ground truth ---- */

/* compare_run at size x size from the default view, or from eye / look when eye is not NULL. */
static void run_compare_at(const char *scene, int size, const engine_t *against, const vec3 *eye, const vec3 *look,
                           compare_result_t *r)
{
    view_t over = {0};
    if (eye) {
        over.eye = *eye;
        over.look_at = *look;
    }
    compare_opts_t o = {.engine = &engine_whitted, .against = against, .hw = NULL, .flat_tol = 0.5};
    fixture_compare(scene, size, size, eye ? &over : NULL, &o, r, NULL);
}

static void run_compare(const char *scene, int size, const engine_t *against, compare_result_t *r)
{
    run_compare_at(scene, size, against, NULL, NULL, r);
}

/* Bounds from measurement at 256 x 256, tolerance 0.5 px, with a margin (about
 * 1.5 to 2x): mismatch share (pixels covered by exactly one of whitted and
 * raycast, over raycast's coverage), cracks, largest depth error.
 *   measured:  teapot 0.196 %, 0 cracks, 6.4e-4 | teacup 0.49 %, 0, 2.8e-3 |
 *              teaspoon 0.107 %, 0, 2.8e-5
 * Mismatches are silhouette pixels: the Bezier patch of the projected control
 * points (the paper's approximation of the perspective image) moves outlines
 * by up to ~2 px, and engine float has the same (0.2 to 0.6 % at 512); the
 * depth error is that same approximation. A hole or a stray span in the
 * interior would add far more: a 10-pixel crack is 0.07 % of the teapot at 256.
 * Cracks: 2 at most (engine float has 1 or 2). */
static void check_scene(const char *scene, double share_max, uint64_t cracks_max, double depth_max)
{
    compare_result_t r;
    run_compare(scene, 256, &engine_raycast, &r);
    double share = (double)r.mismatch_pixels / (double)r.ref_covered_pixels;
    print_message("# %s: mismatch %.3f %% (%llu interior), cracks %llu, depth max %.3g mean %.3g, PSNR %.2f dB, "
                  "%llu edges, %llu Newton steps, %llu fallbacks, %llu defaults\n",
                  scene, 100.0 * share, (unsigned long long)r.mismatch_interior, (unsigned long long)r.crack_pixels,
                  r.depth_err_max, r.depth_err_mean, r.psnr_db, (unsigned long long)r.st.edges,
                  (unsigned long long)r.st.newton_iters, (unsigned long long)r.st.fallbacks,
                  (unsigned long long)r.st.silhouette_defaults);
    assert_true(r.ref_covered_pixels > 1000);
    assert_true(share <= share_max);
    assert_true(r.crack_pixels <= cracks_max);
    assert_true(r.depth_err_max <= depth_max);
    assert_true(r.mismatch_interior <= r.mismatch_pixels / 10); /* mismatches are at outlines */
}

static void test_teapot(void **state)
{
    (void)state;
    check_scene("teapot", 0.004, 2, 1.5e-3);
}

static void test_teacup(void **state)
{
    (void)state;
    check_scene("teacup", 0.008, 2, 5e-3);
}

static void test_teaspoon(void **state)
{
    (void)state;
    check_scene("teaspoon", 0.0025, 2, 1e-4);
}

/* Close views: the teapot cut by the frame's edges (x and y clipping of
 * segments and pieces), and the eye inside the body (every pixel is the inner
 * wall; the near plane splits patches). Measured: 0.354 % mismatch, 0 interior,
 * 0 cracks (float 0.414 %); inside, 0 mismatches. */
static void test_close_views(void **state)
{
    (void)state;
    compare_result_t r;
    vec3 eye = v3(2.5, -4.5, 3.2), look = v3(1.5, 0.0, 1.8);
    run_compare_at("teapot", 256, &engine_raycast, &eye, &look, &r);
    double share = (double)r.mismatch_pixels / (double)r.ref_covered_pixels;
    print_message("# clipped view: mismatch %.3f %% (%llu interior), cracks %llu, depth max %.3g\n", 100.0 * share,
                  (unsigned long long)r.mismatch_interior, (unsigned long long)r.crack_pixels, r.depth_err_max);
    assert_true(r.ref_covered_pixels > 20000);
    assert_true(share <= 0.006);
    assert_true(r.mismatch_interior <= r.mismatch_pixels / 10);
    assert_true(r.crack_pixels <= 2);
    eye = v3(0.6, -2.2, 2.2);
    look = v3(0.0, 0.0, 1.5);
    run_compare_at("teapot", 128, &engine_raycast, &eye, &look, &r);
    print_message("# inside: %llu of %llu covered, mismatch %llu\n", (unsigned long long)r.covered_pixels,
                  (unsigned long long)r.ref_covered_pixels, (unsigned long long)r.mismatch_pixels);
    assert_int_equal(r.ref_covered_pixels, 128 * 128);
    assert_true(r.mismatch_pixels <= 16); /* 0.1 % */
}

/* ---- stats, shading, options ---- */

FIXTURE_TEST(test_stats, "teapot", 256, 256)
{
    render_opts_t o;
    render_opts_default(&o);
    framebuffer_t fb;
    engine_stats_t st;
    assert_int_equal(fixture_render_opts(fx, &engine_whitted, &o, &fb, &st), PL_OK);
    /* The edges, recounted from the rule and the generator: m + 1 + n + 1 iso-curves
     * a patch, one per silhouette segment, two per default split. */
    uint64_t edges = 0, spans = 0, defaults = 0;
    for (size_t k = 0; k < fx->ss.count; k++) {
        int m, n;
        wh_interior_edges(&fx->ss.patches[k], o.flat_tol, &m, &n);
        edges += (uint64_t)(m + n + 2);
        for (int i = 0; i < m; i++)
            for (int j = 0; j < n; j++) {
                wh_sil_t s;
                wh_sil_kind_t kd = wh_silhouette_find(CG(fx->ss.patches[k].s), (double)i / m, (double)(i + 1) / m,
                                                      (double)j / n, (double)(j + 1) / n, &s);
                spans += kd == WH_SIL_SPAN;
                defaults += kd >= WH_SIL_DEF_ONCE;
            }
    }
    print_message("# teapot 256: %llu edges (%llu silhouette), %llu words per edge, peak %llu B, "
                  "%llu Newton, %llu fallbacks\n",
                  (unsigned long long)st.edges, (unsigned long long)spans, (unsigned long long)st.words_per_element,
                  (unsigned long long)st.peak_bytes,
                  (unsigned long long)st.newton_iters, (unsigned long long)st.fallbacks);
    assert_int_equal(defaults, 0);
    assert_int_equal(st.silhouette_defaults, 0);
    assert_true(spans > 0);
    assert_int_equal(st.edges, edges + spans);
    assert_int_equal(st.patches, fx->ss.count);
    assert_int_equal(st.covered_pixels, fb_covered(&fb));
    assert_true(st.pixels_written >= st.covered_pixels && st.span_pixels >= st.pixels_written);
    /* Coherence: Newton from the previous line rarely fails. */
    assert_true(st.newton_iters > 0);
    assert_true(st.fallbacks * 100 < st.newton_iters);
    assert_int_equal(st.fallbacks, st.newton_failures);
    /* The store holds at least the paper's 12 curve + 12 normal words an edge. */
    assert_true(st.words_per_element >= 24);
    assert_true(st.peak_bytes + 4 * st.edges >= st.edges * st.words_per_element * 4);
    assert_true(st.peak_active > 0 && st.time_ns > 0);
    /* Deterministic. */
    framebuffer_t fb2;
    engine_stats_t st2;
    assert_int_equal(fixture_render_opts(fx, &engine_whitted, &o, &fb2, &st2), PL_OK);
    assert_memory_equal(fb.rgb, fb2.rgb, 256 * 256 * 3);
    assert_int_equal(st.newton_iters, st2.newton_iters);
    fb_free(&fb2);
    fb_free(&fb);
}

/* The share of pixels covered by both fa and fb whose channels differ by at most lv. */
static double share_close(const framebuffer_t *fa, const framebuffer_t *fb, int lv, uint64_t *both)
{
    uint64_t n = 0, close = 0;
    for (size_t k = 0; k < (size_t)fa->width * (size_t)fa->height; k++) {
        if (!fa->mask[k] || !fb->mask[k])
            continue;
        n++;
        int ok = 1;
        for (int c = 0; c < 3; c++)
            ok &= abs(fa->rgb[3 * k + c] - fb->rgb[3 * k + c]) <= lv;
        close += (uint64_t)ok;
    }
    *both = n;
    return n ? (double)close / (double)n : 0.0;
}

/* Shading against raycast's on the pixels both cover, Gouraud and Phong: the
 * share within 8 levels, measured 95.2 % (Gouraud) and 96.6 % (Phong), asserted
 * above 94 % and 95.5 %. Engine float (corner normals) is printed beside it for
 * scale: 93.7 % and 95.2 %. */
FIXTURE_TEST(test_shading, "teapot", 256, 256)
{
    for (int m = 0; m < 2; m++) {
        render_opts_t o;
        render_opts_default(&o);
        o.shading = m ? SHADE_PHONG : SHADE_GOURAUD;
        framebuffer_t fw, fr, ff;
        engine_stats_t sw, sr, sf;
        assert_int_equal(fixture_render_opts(fx, &engine_whitted, &o, &fw, &sw), PL_OK);
        assert_int_equal(fixture_render_opts(fx, &engine_raycast, &o, &fr, &sr), PL_OK);
        assert_int_equal(fixture_render_opts(fx, &engine_float, &o, &ff, &sf), PL_OK);
        uint64_t nw, nf;
        double cw = share_close(&fw, &fr, 8, &nw), cf = share_close(&ff, &fr, 8, &nf);
        print_message("# %s: whitted %.2f %% of %llu pixels within 8 levels, float %.2f %%\n",
                      m ? "phong" : "gouraud", 100.0 * cw, (unsigned long long)nw, 100.0 * cf);
        assert_true(nw > 10000);
        assert_true(cw >= (m ? 0.955 : 0.94));
        fb_free(&fw);
        fb_free(&fr);
        fb_free(&ff);
    }
}

FIXTURE_TEST(test_refused, "teapot", 32, 32)
{
    render_opts_t o;
    framebuffer_t fb;
    engine_stats_t st;
    pl_diag_t d;
    for (int k = 0; k < 4; k++) {
        render_opts_default(&o);
        if (k == 0)
            o.alpha = 0.5;
        else if (k == 1)
            o.visibility = VIS_Z_BEFORE_X;
        else if (k == 2)
            o.aa = 4;
        else
            o.cull_backfaces = 1;
        assert_int_equal(fb_alloc(&fb, 32, 32), PL_OK);
        memset(&st, 0, sizeof st);
        memset(&d, 0, sizeof d);
        assert_int_equal(engine_whitted.render(&fx->ss, &fx->cam, &o, &fb, &st, &d), PL_ERR_USAGE);
        assert_non_null(strstr(d.msg, "whitted"));
        fb_free(&fb);
    }
    /* An empty scene draws nothing. */
    screen_scene_t empty = {0};
    render_opts_default(&o);
    assert_int_equal(fb_alloc(&fb, 32, 32), PL_OK);
    memset(&st, 0, sizeof st);
    assert_int_equal(engine_whitted.render(&empty, &fx->cam, &o, &fb, &st, &d), PL_OK);
    assert_int_equal(st.covered_pixels, 0);
    assert_int_equal(st.edges, 0);
    fb_free(&fb);
}

/* ---- the CLI ---- */

#define RUN(r, ...) runcli_capture((r), runcli_cli, (const char *const[]){__VA_ARGS__, NULL}, runcli_tmp, NULL, 300000)

static void test_cli(void **state)
{
    (void)state;
    static runcli_result_t r;
    char png[4200], js[4200];
    runcli_path(png, sizeof png, runcli_tmp, "w.png");
    runcli_path(js, sizeof js, runcli_tmp, "w.json");
    RUN(&r, "render", "teapot", "--engine", "whitted", "--size", "96x64", "-o", "w.png", "--stats", "w.json", "-q");
    runcli_expect(&r, 0, NULL);
    runcli_check_png(png, 96, 64);
    RUN(&r, "render", "teacup", "--engine", "whitted", "--size", "64x64", "--shading", "blinn", "-o", "w.png", "-q");
    runcli_expect(&r, 0, NULL);
    RUN(&r, "compare", "teaspoon", "--engine", "whitted", "--against", "raycast", "--size", "64x64");
    runcli_expect(&r, 0, NULL);
    assert_non_null(strstr(r.out, "engine whitted against raycast"));
    RUN(&r, "render", "teapot", "--engine", "whitted", "--cull-backfaces", "--size", "32x32", "-o", "w.png");
    runcli_expect(&r, 2, "not 'whitted'"); /* refused by render before the engine runs */
    RUN(&r, "render", "--help");
    runcli_expect(&r, 0, NULL);
    assert_non_null(strstr(r.out, "whitted"));
    remove(png);
    remove(js);
}

PL_TEST_MAIN(runcli_setup, runcli_teardown, test_monotone_split, test_newton_seeded, test_newton_fallback,
             test_silhouette_closed_form, test_newton_on_surface, test_silhouette_defaults, test_fold_coverage,
             test_edge_overlay, test_interior_edges, test_teapot, test_teacup, test_teaspoon, test_close_views,
             test_stats, test_shading, test_refused, test_cli)
