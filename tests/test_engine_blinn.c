/* test_engine_blinn.c - engine blinn (paper sec. 3): the Newton systems on
 * surfaces with closed-form answers, the boundary roots and their coherence,
 * the scan of one line on hand-made surfaces (a fan with a collapsed edge, a
 * dome whose scan lines start as closed loops), and the tea set against the
 * ray-cast ground truth. */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "pl_test.h"
#include "bezier.h"
#include "camera.h"
#include "compare.h"
#include "engine.h"
#include "engine_blinn.h"
#include "fixture.h"
#include "runcli.h"
#include "scene.h"

/* Bernstein coefficients of a + b t + c t^2 + d t^3 (exact for the cubic). */
static void bern_of(double a, double b, double c, double d, double out[4])
{
    out[0] = a;
    out[1] = a + b / 3.0;
    out[2] = a + 2.0 * b / 3.0 + c / 3.0;
    out[3] = a + b + c + d;
}

/* A polynomial surface X = fx(u) + gx(v), Y = fy(u) + gy(v), zs = 0.5: the
 * control points of a sum of a u-cubic and a v-cubic (each given by its
 * Bernstein coefficients) are the sums of theirs. */
static void sum_surface(bl_surf_t *s, const double xu[4], const double xv[4], const double yu[4], const double yv[4])
{
    vec3 p[4][4];
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            p[i][j] = v3(xu[i] + xv[j], yu[i] + yv[j], 0.5);
    bl_surf_poly(s, (const vec3(*)[4])p);
}

/* (1) Newton on the X scan of a plane (X, Y affine in u, v): one step is exact. */
static void test_newton_plane(void **state)
{
    (void)state;
    double xu[4], xv[4], yu[4], yv[4];
    bern_of(10.0, 100.0, 0, 0, xu); /* X = 10 + 100 u + 20 v */
    bern_of(0.0, 20.0, 0, 0, xv);
    bern_of(20.0, -30.0, 0, 0, yu); /* Y = 20 - 30 u + 50 v */
    bern_of(0.0, 50.0, 0, 0, yv);
    bl_surf_t s;
    sum_surface(&s, xu, xv, yu, yv);
    const double xs = 77.5, ys = 31.5;
    /* Closed form: solve the 2x2 system. */
    double det = 100.0 * 50.0 - 20.0 * -30.0;
    double wu = ((xs - 10.0) * 50.0 - 20.0 * (ys - 20.0)) / det;
    double wv = (100.0 * (ys - 20.0) + 30.0 * (xs - 10.0)) / det;
    const double starts[3][2] = {{0.5, 0.5}, {0.0, 1.0}, {0.9, 0.1}};
    for (int k = 0; k < 3; k++) {
        double u = starts[k][0], v = starts[k][1];
        bl_count_t c = {0};
        assert_int_equal(bl_newton_xscan(&s, xs, ys, &u, &v, &c), 1);
        assert_true(fabs(u - wu) < 1e-12 && fabs(v - wv) < 1e-12);
        assert_true(c.iters <= 2); /* affine: the first step lands, a second at most mops up rounding */
        assert_int_equal(c.failures, 0);
    }
}

/* (2) A bilinear map X = 20 + 100 u, Y = 10 + 80 v + 40 u v: the solution is
 * u = (xs - 20) / 100, v = (ys - 10) / (80 + 40 u); Newton converges
 * quadratically from anywhere in the square in a few steps. */
static void test_newton_bilinear(void **state)
{
    (void)state;
    vec3 p[4][4];
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            double u = i / 3.0, v = j / 3.0; /* bilinear: control points are the map at thirds */
            p[i][j] = v3(20.0 + 100.0 * u, 10.0 + 80.0 * v + 40.0 * u * v, 0.25);
        }
    bl_surf_t s;
    bl_surf_poly(&s, (const vec3(*)[4])p);
    uint64_t worst = 0;
    for (int a = 0; a <= 4; a++)
        for (int b = 0; b <= 4; b++) {
            double xs = 20.5 + 23.0 * a, ys = 10.5 + 24.0 * b;
            double wu = (xs - 20.0) / 100.0, wv = (ys - 10.0) / (80.0 + 40.0 * wu);
            double u = 0.5, v = 0.5;
            bl_count_t c = {0};
            assert_int_equal(bl_newton_xscan(&s, xs, ys, &u, &v, &c), 1);
            assert_true(fabs(u - wu) < 1e-10 && fabs(v - wv) < 1e-10);
            worst = c.iters > worst ? c.iters : worst;
        }
    print_message("# bilinear: at most %llu iterations from the centre\n", (unsigned long long)worst);
    assert_true(worst <= 6);
}

/* (3) A parabolic cylinder seen so that it folds in X: X = 40 + 200 (u - 0.5)^2,
 * Y = 10 + 100 v (the surface x = 200 (u - 0.5)^2, z = u, looked at along z).
 * Zn = Xu Yv = 40000 (u - 0.5): its silhouette is u = 0.5 exactly, at
 * v = (ys - 10) / 100. The X scan at xs = 40 + 200 d^2 has the two solutions
 * u = 0.5 -+ d, and Newton keeps to the sheet it starts on. */
static void test_newton_parabolic_cylinder(void **state)
{
    (void)state;
    double xu[4], xv[4], yu[4], yv[4];
    bern_of(40.0 + 50.0, -200.0, 200.0, 0, xu);
    bern_of(0, 0, 0, 0, xv);
    bern_of(10.0, 0, 0, 0, yu);
    bern_of(0, 100.0, 0, 0, yv);
    bl_surf_t s;
    sum_surface(&s, xu, xv, yu, yv);
    const double starts[4][2] = {{0.2, 0.2}, {0.9, 0.7}, {0.45, 0.5}, {0.05, 0.95}};
    for (int k = 0; k < 4; k++) {
        double u = starts[k][0], v = starts[k][1], ys = 47.5;
        bl_count_t c = {0};
        int ok = bl_newton_silhouette(&s, ys, &u, &v, &c);
        assert_int_equal(ok, 1);
        assert_true(fabs(u - 0.5) < 1e-9 && fabs(v - 0.375) < 1e-12);
        assert_true(c.iters <= 8);
    }
    const double d = 0.3, xs = 40.0 + 200.0 * d * d, ys = 60.5;
    double u = 0.1, v = 0.5;
    bl_count_t c = {0};
    assert_int_equal(bl_newton_xscan(&s, xs, ys, &u, &v, &c), 1);
    assert_true(fabs(u - (0.5 - d)) < 1e-10 && fabs(v - 0.505) < 1e-12);
    u = 0.95;
    v = 0.5;
    assert_int_equal(bl_newton_xscan(&s, xs, ys, &u, &v, &c), 1);
    assert_true(fabs(u - (0.5 + d)) < 1e-10);
    assert_true(c.iters <= 16);
    /* On the silhouette itself the X-scan Jacobian is singular: Newton refuses. */
    u = 0.5;
    v = 0.5;
    bl_count_t c2 = {0};
    assert_int_equal(bl_newton_xscan(&s, 40.0 + 8.0, 60.5, &u, &v, &c2), 0);
    assert_int_equal(c2.failures, 1);
}

/* (4) Local Y extrema, Yu = Yv = 0: a paraboloid's minimum and maximum and a
 * saddle, each at (0.3, 0.6). */
static void test_newton_extremum(void **state)
{
    (void)state;
    for (int sign = -1; sign <= 1; sign++) {
        double xu[4], xv[4], yu[4], yv[4];
        bern_of(0, 100.0, 0, 0, xu);
        bern_of(0, 0, 0, 0, xv);
        /* Y = 50 + 300 (u - 0.3)^2 + sign * 300 (v - 0.6)^2 (sign 0: a maximum, -300 (u-0.3)^2 - ...). */
        double a = sign == 0 ? -300.0 : 300.0, b = sign == 0 ? -300.0 : 300.0 * sign;
        bern_of(50.0 + a * 0.09, -0.6 * a, a, 0, yu);
        bern_of(b * 0.36, -1.2 * b, b, 0, yv);
        bl_surf_t s;
        sum_surface(&s, xu, xv, yu, yv);
        double u = 0.8, v = 0.1;
        int kind = 7;
        bl_count_t c = {0};
        assert_int_equal(bl_newton_extremum(&s, &u, &v, &kind, &c), 1);
        assert_true(fabs(u - 0.3) < 1e-9 && fabs(v - 0.6) < 1e-9);
        assert_int_equal(kind, sign == 1 ? 1 : sign == 0 ? -1 : 0);
        /* Y is quadratic: the central-difference Hessian is exact up to
         * rounding, so Newton lands at once. */
        assert_true(c.iters <= 3);
    }
}

/* (5) Boundary roots: edge u = 0 with Y(0, v) - ys = 900 (v - 0.2)(v - 0.45)(v - 0.9)
 * (three crossings); and the coherence: guesses from the line above save
 * iterations and mark no edge as new. */
static void test_boundary_roots(void **state)
{
    (void)state;
    /* (v - 0.2)(v - 0.45)(v - 0.9) = v^3 - 1.55 v^2 + 0.675 v - 0.081 */
    const double k = 900.0, ys = 100.5;
    double yv[4], yu[4], xu[4], xv[4];
    bern_of(ys - k * 0.081, k * 0.675, -k * 1.55, k, yv);
    bern_of(0, 40.0, 0, 0, yu);
    bern_of(0, 100.0, 0, 0, xu);
    bern_of(0, 10.0, 0, 0, xv);
    bl_surf_t s;
    sum_surface(&s, xu, xv, yu, yv);
    double t[BL_MAX_ROOTS];
    int fresh = -1;
    bl_count_t cold = {0};
    int n = bl_boundary_roots(&s, 0, ys, NULL, 0, t, BL_MAX_ROOTS, &fresh, &cold);
    assert_int_equal(n, 3);
    assert_int_equal(fresh, 3);
    assert_true(fabs(t[0] - 0.2) < 1e-12 && fabs(t[1] - 0.45) < 1e-12 && fabs(t[2] - 0.9) < 1e-12);
    /* The next line: the roots move a little; the old ones are the guesses. */
    const double ys2 = ys + 1.0;
    double t2[BL_MAX_ROOTS], t3[BL_MAX_ROOTS];
    bl_count_t warm = {0}, cold2 = {0};
    assert_int_equal(bl_boundary_roots(&s, 0, ys2, t, 3, t2, BL_MAX_ROOTS, &fresh, &warm), 3);
    assert_int_equal(fresh, 0);
    assert_int_equal(bl_boundary_roots(&s, 0, ys2, NULL, 0, t3, BL_MAX_ROOTS, &fresh, &cold2), 3);
    for (int m = 0; m < 3; m++) {
        assert_true(fabs(t2[m] - t3[m]) < 1e-12);
        /* Each is a root of the cubic at the new level. */
        double v = t2[m];
        assert_true(fabs(k * (v - 0.2) * (v - 0.45) * (v - 0.9) - 1.0) < 1e-9);
    }
    print_message("# boundary roots: %llu iterations with the line above's guesses, %llu without\n",
                  (unsigned long long)warm.iters, (unsigned long long)cold2.iters);
    assert_true(warm.iters < cold2.iters);
    /* Edge v = 1 lies wholly below the line: no crossing. */
    assert_int_equal(bl_boundary_roots(&s, 3, -1000.0, NULL, 0, t, BL_MAX_ROOTS, NULL, &warm), 0);
}

/* The true perspective image: bl_eval's X, Y, zs are camera_eye_to_screen of
 * the world point, its partials match central differences, and the X scan's
 * solution projects onto the pixel centre. */
static void test_perspective(void **state)
{
    (void)state;
    view_t vw = {.eye = {1, -6, 3}, .look_at = {0, 0, 0.5}, .up = {0, 0, 1}, .fov_deg = 40, .width = 128,
                 .height = 96, .light = {0, -1, 1}};
    camera_t cam;
    pl_diag_t d;
    assert_int_equal(camera_init(&cam, &vw, &d), PL_OK);
    vec3 w[4][4];
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            w[i][j] = v3(i - 1.5, 0.4 * j * j - 1.0, 0.3 * i * j - 0.2 * (i == 1) + 0.5 * (j == 2));
    bl_surf_t s;
    bl_surf_persp(&s, &cam, (const vec3(*)[4])w);
    const double h = 1e-6;
    for (int a = 0; a <= 4; a++)
        for (int b = 0; b <= 4; b++) {
            double u = a / 4.0, v = b / 4.0;
            bl_pt_t p, pu0, pu1, pv0, pv1;
            bl_eval(&s, u, v, &p);
            vec3 sc = camera_eye_to_screen(&cam, camera_to_eye(&cam, bz_eval_grid((const vec3(*)[4])w, u, v)));
            assert_true(fabs(sc.x - p.x) < 1e-9 && fabs(sc.y - p.y) < 1e-9 && fabs(sc.z - p.z) < 1e-12);
            bl_eval(&s, u - h, v, &pu0);
            bl_eval(&s, u + h, v, &pu1);
            bl_eval(&s, u, v - h, &pv0);
            bl_eval(&s, u, v + h, &pv1);
            double tol = 1e-5 * (1.0 + fabs(p.xu) + fabs(p.xv) + fabs(p.yu) + fabs(p.yv));
            assert_true(fabs((pu1.x - pu0.x) / (2 * h) - p.xu) < tol);
            assert_true(fabs((pv1.x - pv0.x) / (2 * h) - p.xv) < tol);
            assert_true(fabs((pu1.y - pu0.y) / (2 * h) - p.yu) < tol);
            assert_true(fabs((pv1.y - pv0.y) / (2 * h) - p.yv) < tol);
        }
    bl_pt_t m;
    bl_eval(&s, 0.4, 0.6, &m);
    double xs = floor(m.x) + 0.5, ys = floor(m.y) + 0.5, u = 0.5, v = 0.5;
    bl_count_t c = {0};
    assert_int_equal(bl_newton_xscan(&s, xs, ys, &u, &v, &c), 1);
    vec3 sc = camera_eye_to_screen(&cam, camera_to_eye(&cam, bz_eval_grid((const vec3(*)[4])w, u, v)));
    assert_true(fabs(sc.x - xs) < 1e-6 && fabs(sc.y - ys) < 1e-6);
}

/* Pixel hits of bl_scan_line over lines 0..H-1 into cnt[j * W + i]. */
#define SW 64
#define SH 64
typedef struct hits {
    int j;
    int cnt[SH][SW];
    double u[SH][SW], v[SH][SW];
} hits_t;

static void on_hit(void *ctx, int i, double u, double v)
{
    hits_t *h = ctx;
    assert_true(i >= 0 && i < SW);
    h->cnt[h->j][i]++;
    h->u[h->j][i] = u;
    h->v[h->j][i] = v;
}

static void scan_all(const bl_surf_t *s, hits_t *h, bl_count_t *c)
{
    memset(h, 0, sizeof *h);
    bl_track_t t;
    bl_track_init(&t, s, c);
    bl_work_t *w;
    assert_int_equal(bl_work_new(&w), PL_OK);
    for (int j = 0; j < SH; j++) {
        h->j = j;
        assert_int_equal(bl_scan_line(w, s, &t, j + 0.5, SW, on_hit, h, c), PL_OK);
    }
    bl_work_free(w);
}

/* (6) A fan, the lid's kind of patch: edge u = 0 collapsed to the apex
 * A = (16.5, 16.5), P = A + u (24, 36 v - 18). It covers the triangle
 * |y - 16.5| <= 0.75 (x - 16.5), x <= 40.5. Scan line 16 passes through the
 * apex exactly: there the curve Y = ys contains the whole collapsed edge and
 * the spoke v = 1/2, and grad Y vanishes at their meeting (0, 1/2), so the
 * tracer cannot take a Newton step: the fallback is taken and counted, and the
 * line is still drawn exactly. Every other line is checked against the
 * triangle, pixel by pixel, skipping centres within 1e-6 of its edges. */
static void test_collapsed_edge_fallback(void **state)
{
    (void)state;
    vec3 p[4][4];
    const double e[4] = {-6, -3, 3, 6}; /* 3 e(v) = 36 v - 18 */
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            p[i][j] = v3(16.5 + 8.0 * i, 16.5 + i * e[j], 0.5);
    bl_surf_t s;
    bl_surf_poly(&s, (const vec3(*)[4])p);
    hits_t *h = calloc(1, sizeof *h);
    assert_non_null(h);
    bl_count_t c = {0};
    /* The apex line alone first, for its own counters. */
    bl_track_t t;
    bl_track_init(&t, &s, &c);
    assert_int_equal(t.collapsed[0], 1);
    assert_int_equal(t.collapsed[1] + t.collapsed[2] + t.collapsed[3], 0);
    bl_work_t *w;
    assert_int_equal(bl_work_new(&w), PL_OK);
    h->j = 16;
    bl_count_t ca = {0};
    assert_int_equal(bl_scan_line(w, &s, &t, 16.5, SW, on_hit, h, &ca), PL_OK);
    bl_work_free(w);
    print_message("# apex line: fallbacks %llu (trace %llu, exit %llu, pixel %llu), Newton failures %llu\n",
                  (unsigned long long)ca.fallbacks, (unsigned long long)ca.fb_trace, (unsigned long long)ca.fb_exit,
                  (unsigned long long)ca.fb_pixel, (unsigned long long)ca.failures);
    assert_true(ca.fb_trace >= 1);
    assert_int_equal(ca.fallbacks, ca.fb_pixel + ca.fb_root + ca.fb_sil + ca.fb_exit + ca.fb_trace);
    for (int i = 0; i < SW; i++)
        assert_int_equal(h->cnt[16][i], i >= 16 && i <= 39 ? 1 : 0);
    /* The apex pixel's solution is the apex. */
    bl_pt_t q;
    bl_eval(&s, h->u[16][16], h->v[16][16], &q);
    assert_true(fabs(q.x - 16.5) < 1e-6 && fabs(q.y - 16.5) < 1e-6);

    scan_all(&s, h, &c);
    long covered = 0;
    for (int j = 0; j < SH; j++)
        for (int i = 0; i < SW; i++) {
            double x = i + 0.5, y = j + 0.5, edge = 0.75 * (x - 16.5) - fabs(y - 16.5);
            if (fabs(edge) < 1e-6 || fabs(x - 40.5) < 1e-6)
                continue;
            int in = edge > 0.0 && x < 40.5;
            assert_int_equal(h->cnt[j][i], in);
            covered += in;
        }
    assert_true(covered > 380); /* the triangle's area is 432 */
    assert_true(c.fb_trace >= 1);
    free(h);
}

/* The dome of test_loop_round_extremum (below) into *s. */
static void dome_surface(bl_surf_t *s)
{
    double xu[4], xv[4], yu[4], yv[4];
    bern_of(8.0, 48.0, 0, 0, xu);
    bern_of(0, 0, 0, 0, xv);
    bern_of(12.0 + 40.0, -160.0, 160.0, 0, yu);
    bern_of(40.0, -160.0, 160.0, 0, yv);
    sum_surface(s, xu, xv, yu, yv);
}

/* (7) A dome: X = 8 + 48 u, Y = 12 + 160 ((u - 1/2)^2 + (v - 1/2)^2), a bowl
 * folded over in Y whose top (Y's minimum, 12) is inside the patch. Below the
 * top each scan line meets the patch first in a closed curve (the circle
 * r^2 = (ys - 12) / 160 round (1/2, 1/2)) with two silhouettes at v = 1/2;
 * both sheets (v < 1/2 and v > 1/2) cover |x - 32| < 48 r, so every pixel
 * there is reported twice. Past ys = 52 the circle reaches the four edges
 * and the curves are boundary arcs. */
static void test_loop_round_extremum(void **state)
{
    (void)state;
    bl_surf_t s;
    dome_surface(&s);
    hits_t *h = calloc(1, sizeof *h);
    assert_non_null(h);
    bl_count_t c = {0};
    bl_track_t t;
    bl_track_init(&t, &s, &c);
    assert_int_equal(t.next, 1);
    assert_int_equal(t.ext[0].kind, 1);
    assert_true(fabs(t.ext[0].u - 0.5) < 1e-9 && fabs(t.ext[0].v - 0.5) < 1e-9 && fabs(t.ext[0].y - 12.0) < 1e-9);
    scan_all(&s, h, &c);
    for (int j = 0; j < SH; j++) {
        double ys = j + 0.5;
        for (int i = 0; i < SW; i++) {
            double x = i + 0.5;
            int want = 0;
            if (ys > 12.0 && ys < 92.0) {
                /* v's solutions at this (x, ys): (v - 1/2)^2 = (ys - 12)/160 - (u - 1/2)^2 */
                double uu = (x - 8.0) / 48.0, r2 = (ys - 12.0) / 160.0 - (uu - 0.5) * (uu - 0.5);
                if (fabs(r2) < 1e-6 || fabs(r2 - 0.25) < 1e-6 || fabs(uu) < 1e-6 || fabs(uu - 1.0) < 1e-6)
                    continue; /* on an edge of the region: either answer is right */
                if (uu > 0.0 && uu < 1.0 && r2 > 0.0 && r2 < 0.25) {
                    double dv = sqrt(r2);
                    want = (0.5 - dv >= 0.0) + (0.5 + dv <= 1.0);
                }
            }
            if (h->cnt[j][i] != want)
                print_message("# line %d pixel %d: %d hits, want %d\n", j, i, h->cnt[j][i], want);
            assert_int_equal(h->cnt[j][i], want);
            if (want) {
                bl_pt_t q;
                bl_eval(&s, h->u[j][i], h->v[j][i], &q);
                assert_true(fabs(q.x - x) < 1e-6 && fabs(q.y - ys) < 1e-6);
            }
        }
    }
    assert_true(c.edges >= 1); /* the loop's creation at least */
    free(h);
}

/* (7b) The dome's edge points (bl_work_set_edge_fn): on a line that meets
 * it in a closed curve, two silhouette points at u = 1/2 -+ r, v = 1/2, so
 * x = 32 -+ 48 r, and no boundary point; past ys = 52 the circle meets all
 * four edges: four corner arcs with no silhouette, eight boundary points. */
typedef struct edges {
    int nsil, nbnd;
    double xs[8], xb[8];
} edges_t;

static void on_edge(void *ctx, int sil, double x, double zs)
{
    edges_t *e = ctx;
    assert_true(fabs(zs - 0.5) < 1e-12); /* the dome's zs is 1/2 everywhere */
    if (sil && e->nsil < 8)
        e->xs[e->nsil] = x;
    if (!sil && e->nbnd < 8)
        e->xb[e->nbnd] = x;
    e->nsil += sil;
    e->nbnd += !sil;
}

static void no_pixel(void *ctx, int i, double u, double v)
{
    (void)ctx;
    (void)i;
    (void)u;
    (void)v;
}

static void test_edges_dome(void **state)
{
    (void)state;
    bl_surf_t s;
    dome_surface(&s);
    bl_count_t c = {0};
    bl_track_t t;
    bl_track_init(&t, &s, &c);
    bl_work_t *w;
    assert_int_equal(bl_work_new(&w), PL_OK);
    edges_t e;
    bl_work_set_edge_fn(w, on_edge, &e);
    for (int j = 0; j < 64; j++) {
        double ys = j + 0.5;
        memset(&e, 0, sizeof e);
        assert_int_equal(bl_scan_line(w, &s, &t, ys, 64, no_pixel, NULL, &c), PL_OK);
        if (ys < 12.0) {
            assert_int_equal(e.nsil + e.nbnd, 0);
        } else if (ys < 52.0) {
            assert_int_equal(e.nbnd, 0);
            assert_int_equal(e.nsil, 2);
            double r = sqrt((ys - 12.0) / 160.0), lo = fmin(e.xs[0], e.xs[1]), hi = fmax(e.xs[0], e.xs[1]);
            assert_true(fabs(lo - (32.0 - 48.0 * r)) < 1e-6 && fabs(hi - (32.0 + 48.0 * r)) < 1e-6);
        } else {
            /* Four corner arcs, each from an edge u = 0 or 1 (x = 8 or 56) to
             * an edge v = 0 or 1, where u = 1/2 -+ d, d^2 = r^2 - 1/4. */
            assert_int_equal(e.nsil, 0);
            assert_int_equal(e.nbnd, 8);
            double d = sqrt((ys - 12.0) / 160.0 - 0.25);
            int at_u = 0, at_v = 0;
            for (int k = 0; k < 8; k++) {
                at_u += fabs(e.xb[k] - 8.0) < 1e-9 || fabs(e.xb[k] - 56.0) < 1e-9;
                at_v += fabs(fabs(e.xb[k] - 32.0) - 48.0 * d) < 1e-6;
            }
            assert_int_equal(at_u, 4);
            assert_int_equal(at_v, 4);
        }
    }
    bl_work_free(w);
}

/* Run compare_run for a built-in scene seen from its default view at N x N. */
static void compare_scene(const char *name, int N, compare_result_t *r)
{
    compare_opts_t o = {.engine = &engine_blinn, .against = &engine_raycast, .flat_tol = 0.5, .alpha = 1.0};
    fixture_compare(name, N, N, NULL, &o, r, NULL);
}

/* (8) The tea set at 256 x 256 against the ray-cast ground truth. Both solve
 * the same equations on the same true perspective surface in double, so they
 * can differ only where a pixel centre is within rounding (~1e-9 px) of a
 * silhouette or an edge, or where two sheets are within rounding in depth. Measured
 * (docs/engine-blinn.md): 0 mismatched pixels, 0 cracks, depth error max
 * 1.9e-4 (teapot: a pixel where the lid and the body's rim touch and the two
 * engines take different sheets) and mean <= 4e-8, on all three. The bounds
 * leave a margin of a few pixels for rounding on another compiler and fail on
 * a real regression: one missed span costs tens of pixels, a missed patch
 * hundreds. */
static void test_teaset_against_raycast(void **state)
{
    (void)state;
    const char *const names[] = {"teapot", "teacup", "teaspoon"};
    for (int k = 0; k < 3; k++) {
        compare_result_t r;
        compare_scene(names[k], 256, &r);
        print_message("# %s: covered %llu (raycast %llu), mismatch %llu, cracks %llu, depth max %.3g mean %.3g, "
                      "newton %llu, failures %llu, fallbacks %llu\n",
                      names[k], (unsigned long long)r.covered_pixels, (unsigned long long)r.ref_covered_pixels,
                      (unsigned long long)r.mismatch_pixels, (unsigned long long)r.crack_pixels, r.depth_err_max,
                      r.depth_err_mean, (unsigned long long)r.st.newton_iters,
                      (unsigned long long)r.st.newton_failures, (unsigned long long)r.st.fallbacks);
        assert_true(r.ref_covered_pixels > 1000);
        assert_true(r.mismatch_pixels * 2000 <= r.ref_covered_pixels); /* <= 0.05 % */
        assert_true(r.crack_pixels <= 1);
        assert_true(r.depth_err_max <= 2e-3);
        assert_true(r.depth_err_mean <= 1e-6);
        /* The one pixel of the teapot's depth error has another sheet's
         * colour (PSNR 43 dB over its 14305 pixels); 35 dB allows ~7 such. */
        assert_true(r.psnr_db >= 35.0);
        /* Counters. */
        assert_true(r.st.newton_iters > r.st.span_pixels); /* at least one per X-scan solve */
        assert_true(r.st.fallbacks * 100 <= r.st.span_pixels); /* Newton does nearly all the work */
        assert_true(r.st.words_per_element > 0 && r.st.peak_bytes >= 4 * r.st.words_per_element * r.st.peak_active);
        assert_true(r.st.peak_active >= 1 && r.st.peak_active <= r.st.patches);
        assert_true(r.st.edges > 0);
    }
}

/* A deterministic generator for the wild scene (an LCG; the test needs no
 * particular quality, only the same patches on every machine). */
static double lcg(uint64_t *x)
{
    *x = *x * 6364136223846793005u + 1442695040888963407u;
    return (double)(*x >> 11) * (1.0 / 9007199254740992.0) * 2.0 - 1.0;
}

/* Engine blinn against raycast (flat_tol 0.5) on s seen at size x size
 * from camera_default_view, into r; asserts compare_run succeeds. */
static void blinn_vs_raycast(const scene_t *s, int size, compare_result_t *r)
{
    view_t v = {0};
    v.width = v.height = size;
    camera_default_view(s, &v);
    camera_t cam;
    assert_int_equal(camera_init(&cam, &v, NULL), PL_OK);
    compare_opts_t o = {.engine = &engine_blinn, .against = &engine_raycast, .flat_tol = 0.5, .alpha = 1.0};
    assert_int_equal(compare_run(s, &cam, &o, r, NULL, NULL), PL_OK);
}

/* (8b) Wild patches: 30 with control points scattered +-1 round a centre in
 * [-2, 2]^3: folded, self-intersecting, full of silhouettes, cusps and
 * interior Y extrema (their scan lines begin as closed curves, some only a
 * few pixels across). Against raycast at 240 x 240 for four seeds of an LCG;
 * measured: 0 mismatched pixels on each. The bound, 0.05 % of the covered
 * pixels, is a few pixels: a missed loop or span costs more.
 * Then two such scenes in tests/data (blinn_wild3.bpt, blinn_wild4.bpt, made
 * by the same recipe with Python's random, seeds 3 and 4) at 300 x 300, on
 * which earlier versions of this engine failed: a loop seeded only from the
 * line above drifted onto another component and lost 72 pixels (wild4), and
 * a small loop closed before its far side lost 2 (wild3). Measured now: 0 on
 * both; bound 1 pixel (a rounding tie at a silhouette on another compiler). */
static void test_wild_patches(void **state)
{
    (void)state;
    for (uint64_t seed = 1; seed <= 4; seed++) {
        scene_t s = {0};
        snprintf(s.name, sizeof s.name, "wild%u", (unsigned)seed);
        s.count = 30;
        s.patches = calloc(s.count, sizeof *s.patches);
        assert_non_null(s.patches);
        uint64_t x = seed * 0x9e3779b97f4a7c15u;
        for (size_t k = 0; k < s.count; k++) {
            vec3 c = v3(2.0 * lcg(&x), 2.0 * lcg(&x), 2.0 * lcg(&x));
            for (int i = 0; i < 4; i++)
                for (int j = 0; j < 4; j++)
                    s.patches[k].p[i][j] = v3(c.x + lcg(&x), c.y + lcg(&x), c.z + lcg(&x));
        }
        compare_result_t r;
        blinn_vs_raycast(&s, 240, &r);
        print_message("# wild seed %u: covered %llu (raycast %llu), mismatch %llu, cracks %llu, fallbacks %llu, "
                      "failures %llu\n",
                      (unsigned)seed, (unsigned long long)r.covered_pixels, (unsigned long long)r.ref_covered_pixels,
                      (unsigned long long)r.mismatch_pixels, (unsigned long long)r.crack_pixels,
                      (unsigned long long)r.st.fallbacks, (unsigned long long)r.st.newton_failures);
        assert_true(r.ref_covered_pixels > 5000);
        assert_true(r.mismatch_pixels * 2000 <= r.ref_covered_pixels);
        assert_true(r.crack_pixels <= 1);
        scene_free(&s);
    }
    const char *dir = getenv("PL_TEST_DATA");
    assert_non_null(dir);
    for (int k = 3; k <= 4; k++) {
        char path[512];
        snprintf(path, sizeof path, "%s/blinn_wild%d.bpt", dir, k);
        scene_t s;
        pl_diag_t d = {0};
        assert_int_equal(scene_load_file(path, &s, &d), PL_OK);
        compare_result_t r;
        blinn_vs_raycast(&s, 300, &r);
        print_message("# %s: covered %llu (raycast %llu), mismatch %llu\n", path, (unsigned long long)r.covered_pixels,
                      (unsigned long long)r.ref_covered_pixels, (unsigned long long)r.mismatch_pixels);
        assert_true(r.ref_covered_pixels > 15000);
        assert_true(r.mismatch_pixels <= 1);
        scene_free(&s);
    }
}

/* (8c) Degenerate patches: a point, a segment, a plane seen edge-on, and a
 * patch folded onto itself, each alone: no crash, nothing non-finite, and the
 * same pixels as the ground truth (the first three: none). */
static void test_degenerate_patches(void **state)
{
    (void)state;
    for (int kind = 0; kind < 4; kind++) {
        scene_t s = {0};
        snprintf(s.name, sizeof s.name, "degenerate%d", kind);
        s.count = 1;
        s.patches = calloc(1, sizeof *s.patches);
        assert_non_null(s.patches);
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) {
                vec3 p = kind == 0   ? v3(0.5, 0.5, 0.5)
                         : kind == 1 ? v3(i / 3.0, 0.0, 0.0)
                         : kind == 2 ? v3(i / 3.0, j / 3.0, 0.0)
                                     : v3((i % 2 ? -1.0 : 1.0) * i / 3.0, j / 3.0, ((i * j) % 3) / 3.0);
                s.patches[0].p[i][j] = p;
            }
        view_t v = {0};
        v.width = v.height = 120;
        camera_default_view(&s, &v);
        if (kind == 2) {
            /* In the plane z = 0: every ray grazes it. */
            v.eye = v3(0.5, -3.0, 0.0);
            v.look_at = v3(0.5, 0.5, 0.0);
            v.up = v3(0, 0, 1);
        }
        camera_t cam;
        assert_int_equal(camera_init(&cam, &v, NULL), PL_OK);
        compare_opts_t o = {.engine = &engine_blinn, .against = &engine_raycast, .flat_tol = 0.5, .alpha = 1.0};
        compare_result_t r;
        assert_int_equal(compare_run(&s, &cam, &o, &r, NULL, NULL), PL_OK);
        print_message("# degenerate %d: covered %llu (raycast %llu), mismatch %llu\n", kind,
                      (unsigned long long)r.covered_pixels, (unsigned long long)r.ref_covered_pixels,
                      (unsigned long long)r.mismatch_pixels);
        if (kind < 3)
            assert_int_equal(r.covered_pixels, 0);
        else
            assert_true(r.ref_covered_pixels > 500);
        assert_true(r.mismatch_pixels <= 1);
        assert_true(isfinite(r.depth_err_max));
        scene_free(&s);
    }
}

/* (9) The lid's pole from straight above (an odd image: the ray of the centre
 * pixel passes through the collapsed edge, and so does scan line 32): drawn,
 * matching the ground truth, with the fallbacks counted. */
static void test_teapot_pole(void **state)
{
    (void)state;
    fixture_t fx;
    memset(&fx, 0, sizeof fx);
    assert_int_equal(scene_builtin("teapot", &fx.scene), PL_OK);
    fx.view.width = fx.view.height = 65;
    camera_default_view(&fx.scene, &fx.view);
    fx.view.eye = v3(0, 0, 12);
    fx.view.look_at = v3(0, 0, 0);
    fx.view.up = v3(0, 1, 0);
    fx.view.light = fixture_light;
    assert_int_equal(camera_init(&fx.cam, &fx.view, NULL), PL_OK);
    assert_int_equal(camera_project_scene(&fx.cam, &fx.scene, &fx.ss, NULL), PL_OK);
    render_opts_t o;
    render_opts_default(&o);
    framebuffer_t fb, fr;
    engine_stats_t st, sr;
    assert_int_equal(fixture_render_opts(&fx, &engine_blinn, &o, &fb, &st), PL_OK);
    assert_int_equal(fixture_render_opts(&fx, &engine_raycast, &o, &fr, &sr), PL_OK);
    size_t k = 32 * 65 + 32;
    assert_int_equal(fb.mask[k], 1);
    assert_memory_equal(fb.mask, fr.mask, 65 * 65);
    for (size_t m = 0; m < 65 * 65; m++)
        if (fb.mask[m])
            assert_true(fabsf(fb.depth[m] - fr.depth[m]) < 1e-4f);
    print_message("# pole: fallbacks %llu, Newton failures %llu\n", (unsigned long long)st.fallbacks,
                  (unsigned long long)st.newton_failures);
    assert_true(st.fallbacks > 0);
    fb_free(&fb);
    fb_free(&fr);
    fixture_teardown(&fx);
}

/* (10) Determinism, progress, shading models, and nothing to draw. */
static void test_determinism_and_empty(void **state)
{
    (void)state;
    fixture_t fx;
    fixture_setup(&fx, "teacup", 150, 120);
    render_opts_t o;
    render_opts_default(&o);
    fixture_progress_t pg = {0};
    o.progress = fixture_on_progress;
    o.progress_ctx = &pg;
    o.shading = SHADE_PHONG;
    framebuffer_t a, b, r;
    engine_stats_t sa, sb, sr;
    assert_int_equal(fixture_render_opts(&fx, &engine_blinn, &o, &a, &sa), PL_OK);
    assert_int_equal(pg.last, 120);
    assert_true(pg.calls >= 1 && pg.calls <= 121);
    pg = (fixture_progress_t){0};
    assert_int_equal(fixture_render_opts(&fx, &engine_blinn, &o, &b, &sb), PL_OK);
    o.progress = NULL;
    assert_int_equal(fixture_render_opts(&fx, &engine_raycast, &o, &r, &sr), PL_OK);
    size_t n = 150 * 120, diff = 0;
    assert_memory_equal(a.rgb, b.rgb, n * 3);
    assert_memory_equal(a.depth, b.depth, n * sizeof *a.depth);
    sa.time_ns = sb.time_ns = 0;
    assert_memory_equal(&sa, &sb, sizeof sa);
    /* Phong per pixel from the true normal, as the ground truth does. */
    for (size_t m = 0; m < n * 3; m++)
        diff += abs((int)a.rgb[m] - (int)r.rgb[m]) > 2;
    assert_true(diff <= 10);
    assert_int_equal(sa.covered_pixels, fb_covered(&a));
    assert_true(sa.pixels_written >= sa.covered_pixels && sa.span_pixels >= sa.pixels_written);
    fb_free(&a);
    fb_free(&b);
    fb_free(&r);
    fixture_teardown(&fx);

    view_t away = {.eye = {0, 10, 1}, .look_at = {0, 20, 1}, .up = {0, 0, 1}};
    fixture_setup_ex(&fx, "teapot", 32, 32, &fixture_light, &away);
    render_opts_default(&o);
    assert_int_equal(fixture_render_opts(&fx, &engine_blinn, &o, &a, &sa), PL_OK);
    assert_int_equal(fb_covered(&a), 0);
    assert_int_equal(sa.covered_pixels, 0);
    fb_free(&a);
    fixture_teardown(&fx);
}

/* (11) The CLI: render and compare with engine blinn, its counters in the
 * stats JSON, the rtl-only options refused. */
static char g_cli[4096], g_tmp[4096];
#define RUN(r, ...) runcli_capture((r), g_cli, (const char *const[]){__VA_ARGS__, NULL}, g_tmp, NULL, 120000)

static void test_cli(void **state)
{
    (void)state;
    if (runcli_find_cli("test_engine_blinn", g_cli, sizeof g_cli) ||
        pl_make_tmpdir("test_engine_blinn", g_tmp, sizeof g_tmp))
        fail();
    static runcli_result_t r;
    char png[4200], js[4200];
    runcli_path(png, sizeof png, g_tmp, "x.png");
    runcli_path(js, sizeof js, g_tmp, "s.json");
    RUN(&r, "render", "teapot", "--engine", "blinn", "--size", "96x64", "--shading", "phong", "-o", "x.png",
        "--stats", "s.json");
    runcli_expect(&r, 0, NULL);
    runcli_check_png(png, 96, 64);
    assert_non_null(strstr(r.out, "newton_iters"));
    FILE *f = fopen(js, "r");
    assert_non_null(f);
    static char buf[65536];
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = 0;
    assert_non_null(strstr(buf, "\"engine\":\"blinn\""));
    const char *ni = strstr(buf, "\"newton_iters\"");
    assert_non_null(ni);
    ni = strchr(ni, ':');
    assert_non_null(ni);
    assert_true(strtoull(ni + 1, NULL, 10) > 0);
    RUN(&r, "compare", "teapot", "--engine", "blinn", "--against", "raycast", "--size", "64x64");
    runcli_expect(&r, 0, NULL);
    assert_non_null(strstr(r.out, "engine blinn against raycast"));
    assert_non_null(strstr(r.out, "cracks 0"));
    RUN(&r, "render", "teapot", "--engine", "blinn", "--vcd", "x.vcd", "-o", "x.png");
    runcli_expect(&r, 2, "need engine rtl");
    RUN(&r, "render", "--help");
    runcli_expect(&r, 0, NULL);
    assert_non_null(strstr(r.out, "blinn      Blinn (paper sec. 3)"));
    /* per-pixel solving leaves no pieces to cull: refused, not silently ignored */
    RUN(&r, "render", "teapot", "--engine", "blinn", "--size", "96x64", "--cull-backfaces", "-o", "x.png");
    runcli_expect(&r, 2, "--cull-backfaces");
    assert_int_equal(runcli_rmtree(g_tmp), 0);
}

PL_TEST_MAIN(NULL, NULL, test_newton_plane, test_newton_bilinear, test_newton_parabolic_cylinder,
             test_newton_extremum, test_boundary_roots, test_perspective, test_collapsed_edge_fallback,
             test_loop_round_extremum, test_edges_dome, test_teaset_against_raycast, test_wild_patches,
             test_degenerate_patches, test_teapot_pole, test_determinism_and_empty, test_cli)
