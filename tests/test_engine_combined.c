/* test_engine_combined.c - engine combined (the paper's sec. 6 proposal):
 * its parts against closed forms (procedural re-expansion, the Jacobian's
 * Bernstein form, the plane bound, monotone cuts, the crossing solver), no
 * holes where pieces of different depths share a curved edge, and the tea set
 * against the ray-cast ground truth and against the approximation it draws. */
#include <math.h>
#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pl_test.h"
#include "bezier.h"
#include "compare.h"
#include "engine_combined.h"
#include "fixture.h"
#include "refimage.h"
#include "runcli.h"

/* A small deterministic generator (tests only). */
static uint64_t g_rng = 0x9e3779b97f4a7c15ull;
static double urand(void)
{
    g_rng = g_rng * 6364136223846793005ull + 1442695040888963407ull;
    return (double)(g_rng >> 11) * (1.0 / 9007199254740992.0);
}

static void random_grid(vec3 g[4][4])
{
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            g[i][j] = v3(100.0 * urand(), 100.0 * urand(), urand());
}

/* ---- procedural inactive element ---- */

/* A record re-expanded from the source patch is the source restricted to the
 * record's box: P_sub(s, t) = P(U, V) with U = (u0 + s) / 2^ul, V likewise. */

/* The view from (0, 0, 5) down -z onto the screen scenes below, size x size,
 * lit from +z. */
static view_t front_view(int size)
{
    return (view_t){.eye = {0, 0, 5}, .look_at = {0, 0, 0}, .up = {0, 1, 0}, .fov_deg = 40, .width = size,
                    .height = size, .light = {0, 0, 1}};
}

/* A render of a screen scene: its camera, options, frame and counters. */
typedef struct {
    camera_t cam;
    render_opts_t o;
    framebuffer_t fb;
    engine_stats_t st;
} screen_run_t;

/* ss seen from v: r->cam from v, r->o render_opts_default's, r->fb allocated
 * at v's size and rendered by engine combined, with its counters in r->st
 * (zeroed first); asserts each step succeeds. */
static void render_screen(const screen_scene_t *ss, const view_t *v, screen_run_t *r)
{
    assert_int_equal(camera_init(&r->cam, v, NULL), PL_OK);
    render_opts_default(&r->o);
    memset(&r->st, 0, sizeof r->st);
    assert_int_equal(fb_alloc(&r->fb, v->width, v->height), PL_OK);
    assert_int_equal(engine_combined.render(ss, &r->cam, &r->o, &r->fb, &r->st, NULL), PL_OK);
}

static void test_expand_is_subpatch(void **state)
{
    (void)state;
    for (int trial = 0; trial < 200; trial++) {
        vec3 g[4][4], sub[4][4];
        random_grid(g);
        comb_rec_t r = {0, 0, 0, (uint8_t)(trial % 13), (uint8_t)((trial * 7) % 11)};
        r.u0 = (uint32_t)(urand() * (double)(1u << r.ul));
        r.v0 = (uint32_t)(urand() * (double)(1u << r.vl));
        comb_expand((const vec3(*)[4])g, &r, sub);
        for (int k = 0; k < 9; k++) {
            double s = urand(), t = urand();
            double U = ((double)r.u0 + s) / (double)(1u << r.ul), V = ((double)r.v0 + t) / (double)(1u << r.vl);
            vec3 a = bz_eval_grid((const vec3(*)[4])sub, s, t), b = bz_eval_grid((const vec3(*)[4])g, U, V);
            assert_true(v3_len(v3_sub(a, b)) < 1e-10);
        }
    }
}

/* The same box reached by a chain of halvings in another order (v first,
 * interleaved) gives the same control points up to rounding. */
static void test_expand_matches_split_chain(void **state)
{
    (void)state;
    vec3 g[4][4];
    random_grid(g);
    comb_rec_t r = {0, 5, 2, 3, 2}; /* u in [5/8, 6/8], v in [2/4, 3/4] */
    vec3 cur[4][4], lo[4][4], hi[4][4], sub[4][4];
    memcpy(cur, g, sizeof cur);
    const int dirs[5] = {1, 0, 1, 0, 0};
    const int bits[5] = {1, 1, 0, 0, 1}; /* v: 1 then 0 (= 2 of 4); u: 1, 0, 1 (= 5 of 8) */
    for (int k = 0; k < 5; k++) {
        bz_split_grid((const vec3(*)[4])cur, dirs[k], lo, hi);
        memcpy(cur, bits[k] ? hi : lo, sizeof cur);
    }
    comb_expand((const vec3(*)[4])g, &r, sub);
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            assert_true(v3_len(v3_sub(sub[i][j], cur[i][j])) < 1e-12);
    /* The empty box is the patch itself. */
    comb_rec_t whole = {0, 0, 0, 0, 0};
    comb_expand((const vec3(*)[4])g, &whole, sub);
    assert_memory_equal(sub, g, sizeof sub);
}

/* ---- the fold test ---- */

static double bern5(int k, double t) { return (double[]){1, 5, 10, 10, 5, 1}[k] * pow(t, k) * pow(1 - t, 5 - k); }

/* The degree-5 Bernstein form evaluates to x_u y_v - x_v y_u from the
 * derivatives of the patch itself. */
static void test_jacobian_bernstein_form(void **state)
{
    (void)state;
    for (int trial = 0; trial < 50; trial++) {
        vec3 g[4][4];
        double J[6][6];
        random_grid(g);
        comb_jacobian((const vec3(*)[4])g, J);
        for (int k = 0; k < 5; k++) {
            double u = urand(), v = urand(), sum = 0.0;
            for (int a = 0; a < 6; a++)
                for (int b = 0; b < 6; b++)
                    sum += J[a][b] * bern5(a, u) * bern5(b, v);
            vec3 du, dv;
            bz_deriv_grid((const vec3(*)[4])g, u, v, &du, &dv);
            double want = du.x * dv.y - dv.x * du.y;
            assert_true(fabs(sum - want) < 1e-8 * (1.0 + fabs(want)));
        }
    }
}

/* An affine patch never folds; a cylinder seen across its silhouette does. */
static void test_jacobian_sign(void **state)
{
    (void)state;
    vec3 g[4][4];
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            g[i][j] = v3(10.0 * i + 2.0 * j, 3.0 * i + 8.0 * j, 0.5);
    assert_int_equal(comb_jacobian_sign((const vec3(*)[4])g), 1);
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            g[i][j].x = -g[i][j].x; /* mirrored: orientation reversed */
    assert_int_equal(comb_jacobian_sign((const vec3(*)[4])g), -1);
    /* x = cos(theta) for theta across 0 (the silhouette of a cylinder whose
     * axis is y): the u-curve's x goes out to the silhouette and back. */
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            g[i][j] = v3((double[]){0.0, 1.0, 1.0, 0.0}[i] * 20.0, 10.0 * j + 3.0 * i, 0.5);
    assert_int_equal(comb_jacobian_sign((const vec3(*)[4])g), 0);
    /* A degenerate patch (all points on a line) has J = 0. */
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            g[i][j] = v3(i + j, 2.0 * (i + j), 0.0);
    assert_int_equal(comb_jacobian_sign((const vec3(*)[4])g), 0);
}

/* ---- the depth bound ---- */

static void test_plane_dev(void **state)
{
    (void)state;
    vec3 g[4][4];
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            double x = 10.0 * i + urand(), y = 10.0 * j + urand();
            g[i][j] = v3(x, y, 0.25 + 0.001 * x - 0.002 * y);
        }
    double dev;
    assert_int_equal(comb_plane_dev((const vec3(*)[4])g, &dev), 0);
    assert_true(dev < 1e-12);
    /* Lift one interior control point by h: the plane moves, the surface's
     * distance from it is bounded by dev, and dev is at most h. */
    g[1][2].z += 0.01;
    assert_int_equal(comb_plane_dev((const vec3(*)[4])g, &dev), 0);
    assert_true(dev > 0.005 && dev <= 0.01 + 1e-12);
    /* The bound holds on the surface (convex hull): sample it. */
    {
        double mx = 0, my = 0, mz = 0, sxx = 0, sxy = 0, syy = 0, sxz = 0, syz = 0;
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) {
                mx += g[i][j].x / 16.0;
                my += g[i][j].y / 16.0;
                mz += g[i][j].z / 16.0;
            }
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) {
                double x = g[i][j].x - mx, y = g[i][j].y - my, z = g[i][j].z - mz;
                sxx += x * x;
                sxy += x * y;
                syy += y * y;
                sxz += x * z;
                syz += y * z;
            }
        double det = sxx * syy - sxy * sxy;
        double pa = (sxz * syy - syz * sxy) / det, pb = (syz * sxx - sxz * sxy) / det;
        for (int k = 0; k < 200; k++) {
            vec3 p = bz_eval_grid((const vec3(*)[4])g, urand(), urand());
            assert_true(fabs(p.z - (mz + pa * (p.x - mx) + pb * (p.y - my))) <= dev + 1e-12);
        }
    }
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            g[i][j] = v3(10.0 * i, 10.0 * j, 0.0);
    assert_int_equal(comb_plane_dev((const vec3(*)[4])g, &dev), 0);
    assert_true(dev == 0.0);
    /* Collinear in x, y: no plane z(x, y). */
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            g[i][j] = v3(i + j, i + j, (double)i);
    assert_int_equal(comb_plane_dev((const vec3(*)[4])g, &dev), -1);
}

/* ---- the shading bound ---- */

/* A plane has one normal; a quarter cylinder's normals span 90 degrees, so
 * the cone's half-angle is at least 45 and (coefficients lie near the arc)
 * not much more; the cone bounds every normal of the patch. */
static void test_normal_cone(void **state)
{
    (void)state;
    vec3 g[4][4];
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            g[i][j] = v3(i + 0.3 * j, 2.0 * j, 0.5 * i - 0.25 * j);
    assert_true(fabs(comb_normal_cone((const vec3(*)[4])g) - 1.0) < 1e-12);
    /* Quarter circle in x, z (the usual cubic arc, k = 0.5523), extruded in y. */
    const double k = 0.5523, cx[4] = {1, 1, k, 0}, cz[4] = {0, k, 1, 1};
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            g[i][j] = v3(cx[i], (double)j, cz[i]);
    double c = comb_normal_cone((const vec3(*)[4])g);
    assert_true(c <= cos(M_PI / 4) + 1e-9 && c > cos(M_PI / 4 + 0.2));
    /* Every normal of the patch is inside the cone around the axis the
     * coefficients give: check the angle between sampled normals. */
    for (int n = 0; n < 100; n++) {
        vec3 du, dv, eu, ev;
        bz_deriv_grid((const vec3(*)[4])g, urand(), urand(), &du, &dv);
        bz_deriv_grid((const vec3(*)[4])g, urand(), urand(), &eu, &ev);
        vec3 a = v3_cross(du, dv), b = v3_cross(eu, ev);
        /* two normals in a cone of half-angle t are at most 2t apart */
        assert_true(v3_dot(a, b) / (v3_len(a) * v3_len(b)) >= cos(2.0 * acos(c)) - 1e-9);
    }
    /* A pole (row i = 0 collapsed to a point) is skipped, not a zero normal. */
    for (int j = 0; j < 4; j++)
        g[0][j] = v3(1, 0, 0);
    c = comb_normal_cone((const vec3(*)[4])g);
    assert_true(c > -1.0 && c <= 1.0);
    /* All collapsed: no normal at all. */
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            g[i][j] = v3(1, 2, 3);
    assert_true(comb_normal_cone((const vec3(*)[4])g) == -1.0);
}

/* ---- monotone cuts and the crossing solver ---- */

/* Bernstein coefficients of c0 + c1 t + c2 t^2 + c3 t^3. */
static void power_to_bern(double c0, double c1, double c2, double c3, double b[4])
{
    b[0] = c0;
    b[1] = c0 + c1 / 3.0;
    b[2] = c0 + 2.0 * c1 / 3.0 + c2 / 3.0;
    b[3] = c0 + c1 + c2 + c3;
}

static void test_monotone_cuts(void **state)
{
    (void)state;
    /* y' = 3 (t - a)(t - b): extrema at a and b. */
    const double a = 0.2, b = 0.7;
    double y[4], t[4];
    power_to_bern(0.0, 3.0 * a * b, -1.5 * (a + b), 1.0, y);
    int n = comb_monotone_cuts(y, t);
    assert_int_equal(n, 4);
    assert_true(t[0] == 0.0 && t[3] == 1.0);
    assert_true(fabs(t[1] - a) < 1e-12 && fabs(t[2] - b) < 1e-12);
    /* One extremum inside (the other at 1.3, outside). */
    power_to_bern(0.0, 3.0 * 0.4 * 1.3, -1.5 * (0.4 + 1.3), 1.0, y);
    n = comb_monotone_cuts(y, t);
    assert_int_equal(n, 3);
    assert_true(fabs(t[1] - 0.4) < 1e-12);
    /* A quadratic (A = 0 in the derivative): y = (t - 0.3)^2. */
    power_to_bern(0.09, -0.6, 1.0, 0.0, y);
    n = comb_monotone_cuts(y, t);
    assert_int_equal(n, 3);
    assert_true(fabs(t[1] - 0.3) < 1e-12);
    /* Monotone and constant curves: no cut. */
    power_to_bern(0.0, 1.0, 0.0, 1.0, y);
    assert_int_equal(comb_monotone_cuts(y, t), 2);
    double c[4] = {5, 5, 5, 5};
    assert_int_equal(comb_monotone_cuts(c, t), 2);
}

/* y(t) = 8 t^3 - 4 (monotone on [0, 1]) crosses y = yc at t = cbrt((yc + 4) / 8). */
static void test_solve_closed_form(void **state)
{
    (void)state;
    double y[4];
    power_to_bern(-4.0, 0.0, 0.0, 8.0, y);
    comb_solve_stats_t cs = {0};
    double t = 0.9;
    for (double yc = 3.5; yc > -3.99; yc -= 0.25) { /* successive scan lines, coherent guesses */
        t = comb_solve_y(y, 0.0, 1.0, yc, t, &cs);
        assert_true(fabs(t - cbrt((yc + 4.0) / 8.0)) < 1e-9);
    }
    assert_true(cs.newton_iters > 0);
    /* From t0 = 0, where y' = 0, Newton cannot start: bisection finishes it. */
    comb_solve_stats_t cs2 = {0};
    t = comb_solve_y(y, 0.0, 1.0, 0.0, 0.0, &cs2);
    assert_true(fabs(t - cbrt(0.5)) < 1e-9);
    assert_int_equal(cs2.fallbacks, 1);
    assert_int_equal(cs2.newton_failures, 1);
    /* Restricted to a sub-range (a monotone segment of a longer curve). */
    double y2[4];
    power_to_bern(0.0, 3.0 * 0.2 * 0.7, -1.5 * 0.9, 1.0, y2);
    double yc = 0.5 * (bz_eval_curve(y2, 0.2) + bz_eval_curve(y2, 0.7));
    t = comb_solve_y(y2, 0.2, 0.7, yc, 0.2, &cs);
    assert_true(t >= 0.2 && t <= 0.7);
    assert_true(fabs(bz_eval_curve(y2, t) - yc) < 1e-9);
}

/* ---- no holes where pieces share a curved edge ---- */

static void set_grid(spatch_t *p, const double xs[4][4], double y0, double y1, double bump)
{
    memset(p, 0, sizeof *p);
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            double y = y0 + (y1 - y0) * j / 3.0;
            double z = 0.5 + ((i == 1 || i == 2) && (j == 1 || j == 2) ? bump : 0.0);
            p->s[i][j] = v3(xs[i][j], y, z);
            p->w[i][j] = v3(xs[i][j], -y, 0.0); /* any surface facing the light */
        }
    p->zscale = 1e-3;
}

/* Two patches tile the square [10, 54)^2 and share a wavy edge; the right one
 * is bumpy in depth, so it is split deeper than the left one (T-junctions
 * along the shared edge for straight-edged polygons). Every pixel centre in
 * the square is drawn, none outside. */
static void test_shared_curved_edge_no_holes(void **state)
{
    (void)state;
    const double wave[4] = {30.0, 42.0, 18.0, 33.0}; /* the shared curve's x, by v */
    double xl[4][4], xr[4][4];
    for (int j = 0; j < 4; j++)
        for (int i = 0; i < 4; i++) {
            xl[i][j] = 10.0 + (wave[j] - 10.0) * i / 3.0;
            xr[i][j] = wave[j] + (54.0 - wave[j]) * i / 3.0;
        }
    screen_scene_t ss = {0};
    ss.count = 2;
    ss.patches = calloc(2, sizeof *ss.patches);
    assert_non_null(ss.patches);
    set_grid(&ss.patches[0], (const double(*)[4])xl, 10.0, 54.0, 0.0);
    set_grid(&ss.patches[1], (const double(*)[4])xr, 10.0, 54.0, 0.05);
    ss.patches[1].pid = 1;
    view_t v = {.eye = {32, -32, 100}, .look_at = {32, -32, 0}, .up = {0, 1, 0}, .fov_deg = 40, .width = 64,
                .height = 64, .light = {0, 0, 1}};
    screen_run_t r;
    render_screen(&ss, &v, &r);
    uint64_t holes = 0, strays = 0;
    for (int y = 0; y < 64; y++)
        for (int x = 0; x < 64; x++) {
            int in = x >= 10 && x < 54 && y >= 10 && y < 54, got = r.fb.mask[y * 64 + x] != 0;
            holes += (uint64_t)(in && !got);
            strays += (uint64_t)(!in && got);
        }
    print_message("# shared edge: %llu pieces, depth %llu, holes %llu, strays %llu\n",
                  (unsigned long long)r.st.polygons, (unsigned long long)r.st.max_depth, (unsigned long long)holes,
                  (unsigned long long)strays);
    assert_true(r.st.splits > 0); /* the bumpy patch was split: pieces of different sizes meet */
    assert_int_equal(holes, 0);
    assert_int_equal(strays, 0);
    assert_int_equal(r.st.covered_pixels, 44u * 44u);
    fb_free(&r.fb);
    free(ss.patches);
}

/* The store's accounting on one affine patch whose image is a diamond: it is
 * accepted at once as a curved piece with four monotone straight edges. By
 * the documented layout (docs/engine-combined.md) the store holds first one
 * record (5 words), then one active piece: 36 + 4 + 1 + 4 x 4 = 57 words. */
static void test_store_accounting(void **state)
{
    (void)state;
    screen_scene_t ss = {0};
    ss.count = 1;
    ss.patches = calloc(1, sizeof *ss.patches);
    assert_non_null(ss.patches);
    spatch_t *p = &ss.patches[0];
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            /* corners (32, 4), (60, 32), (32, 60), (4, 32) */
            double u = i / 3.0, v = j / 3.0;
            p->s[i][j] = v3(32.0 + 28.0 * (u - v), 4.0 + 28.0 * (u + v), 0.5);
            p->w[i][j] = v3(u, v, 0.0);
        }
    p->zscale = 1e-3;
    view_t v = front_view(64);
    screen_run_t r;
    render_screen(&ss, &v, &r);
    assert_int_equal(r.st.splits, 0);
    assert_int_equal(r.st.polygons, 1);
    assert_int_equal(r.st.edges, 4);
    assert_int_equal(r.st.peak_bytes, 4 * 57);
    assert_int_equal(r.st.words_per_element, 57);
    /* The diamond |x - 32| + |y - 32| < 28 at pixel centres, no more. */
    uint64_t want = 0;
    for (int y = 0; y < 64; y++)
        for (int x = 0; x < 64; x++) {
            double d = fabs(x + 0.5 - 32.0) + fabs(y + 0.5 - 32.0);
            if (d < 27.999)
                want++;
            if (d < 27.999 || d > 28.001)
                assert_int_equal(r.fb.mask[y * 64 + x], d < 28.0);
        }
    assert_true(r.st.covered_pixels >= want && r.st.covered_pixels <= want + 2 * 56);
    fb_free(&r.fb);
    free(ss.patches);
}

/* Nothing to draw, a frame of one pixel, patches behind the eye or off
 * screen, degenerate patches: no crash, stats consistent with the frame. */
static void test_edge_cases(void **state)
{
    (void)state;
    /* No patches. */
    screen_scene_t ss = {0};
    view_t v = front_view(16);
    screen_run_t r;
    render_screen(&ss, &v, &r);
    assert_int_equal(r.st.covered_pixels, 0);
    assert_int_equal(r.st.peak_bytes, 0);
    /* Degenerate patches: a point, a segment, one off screen. */
    ss.count = 3;
    ss.patches = calloc(3, sizeof *ss.patches);
    assert_non_null(ss.patches);
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            ss.patches[0].s[i][j] = v3(8.3, 8.3, 0.5);
            ss.patches[1].s[i][j] = v3(2.0 + i + j, 3.0 + 2.0 * (i + j), 0.5);
            ss.patches[2].s[i][j] = v3(100.0 + i, 100.0 + j, 0.5);
            ss.patches[0].w[i][j] = ss.patches[1].w[i][j] = ss.patches[2].w[i][j] = v3(i, j, 0);
        }
    memset(&r.st, 0, sizeof r.st);
    assert_int_equal(engine_combined.render(&ss, &r.cam, &r.o, &r.fb, &r.st, NULL), PL_OK);
    assert_int_equal(r.st.covered_pixels, fb_covered(&r.fb));
    assert_true(r.st.covered_pixels <= 12); /* a point and a thin segment: a few pixels at most */
    assert_true(r.st.culled_pieces >= 1);
    free(ss.patches);
    fb_free(&r.fb);
    /* The teapot into one pixel, and seen from inside its body. */
    fixture_t fx;
    fixture_setup(&fx, "teapot", 1, 1);
    assert_int_equal(fixture_render_opts(&fx, &engine_combined, &r.o, &r.fb, &r.st), PL_OK);
    assert_int_equal(r.st.covered_pixels, 1);
    fb_free(&r.fb);
    fixture_teardown(&fx);
    view_t in = {.eye = {0, 0, 1.5}, .look_at = {3, 0, 1.5}};
    fixture_setup_ex(&fx, "teapot", 64, 48, &fixture_light, &in);
    assert_true(fx.ss.near_splits > 0 || fx.ss.near_culled > 0);
    assert_int_equal(fixture_render_opts(&fx, &engine_combined, &r.o, &r.fb, &r.st), PL_OK);
    assert_int_equal(r.st.covered_pixels, 64u * 48u); /* inside a closed body every ray hits it */
    fb_free(&r.fb);
    fixture_teardown(&fx);
}

/* ---- the tea set ---- */

/* Against the approximation the engine draws (the Bezier patch of the
 * projected control points, tests/refimage.c, independent of the engines):
 * no holes and no strays; and the stats' invariants. */
static void check_holes(const char *name, int size, const view_t *over)
{
    fixture_t fx;
    fixture_setup_ex(&fx, name, size, size, &fixture_light, over);
    framebuffer_t fb;
    engine_stats_t st;
    render_opts_t o;
    fixture_opts(&o, NULL, 0, NULL, NULL);
    assert_int_equal(fixture_render_opts(&fx, &engine_combined, &o, &fb, &st), PL_OK);
    uint64_t missing, stray;
    reference_holes(&fx.scene, &fx.view, 64, 1, fb.mask, &missing, &stray);
    print_message("# %s %d: holes %llu, strays %llu; %llu pieces (%llu on silhouettes), %llu edges, "
                  "%llu Newton steps, %llu fallbacks, peak %llu bytes, %llu words/element\n",
                  name, size, (unsigned long long)missing, (unsigned long long)stray,
                  (unsigned long long)st.polygons, (unsigned long long)st.silhouette_defaults,
                  (unsigned long long)st.edges, (unsigned long long)st.newton_iters,
                  (unsigned long long)st.fallbacks, (unsigned long long)st.peak_bytes,
                  (unsigned long long)st.words_per_element);
    assert_int_equal(missing, 0);
    assert_int_equal(stray, 0);
    assert_int_equal(st.covered_pixels, fb_covered(&fb));
    /* Every piece ends accepted or dropped (docs/architecture.md's invariant). */
    assert_int_equal(st.patches + st.splits, st.flat_pieces + st.culled_pieces + st.backface_culled);
    assert_true(st.polygons > 0 && st.edges >= 2 * (st.polygons - st.silhouette_defaults));
    assert_true(st.newton_iters > 0);
    assert_true(st.fallbacks == st.newton_failures);
    assert_true(st.fallbacks * 100 < st.newton_iters); /* coherence: Newton nearly always converges */
    assert_true(st.peak_bytes > 0);
    /* Between an inactive record (5 words) and a curved piece with 12 segments. */
    assert_true(st.words_per_element >= 5 && st.words_per_element <= 41 + 48);
    fb_free(&fb);
    fixture_teardown(&fx);
}

static void test_teaset_no_holes(void **state)
{
    (void)state;
    check_holes("teapot", 512, NULL);
    check_holes("teapot28", 256, NULL);
    check_holes("teacup", 256, NULL);
    check_holes("teaspoon", 256, NULL);
    /* The lid seen from above: rings of patches split to different depths. */
    view_t v = {.eye = {0, -6, 7}, .look_at = {0, 0, 2.5}};
    check_holes("teapot", 512, &v);
}

/* Against the ray-cast ground truth (compare_run). The bounds are the
 * measurement at the time of writing plus a margin (docs/engine-combined.md):
 * mismatch share measured 0.31 % (teapot), 0.28 % (teapot28), 0.64 % (teacup),
 * 0.22 % (teaspoon) at 512x512, all at silhouettes, where the projected
 * Bezier approximation itself differs from the true perspective image (float
 * measures 0.32, 0.34, 0.61, 0.31 %); bound 0.8 %. Crack pixels measured 0,
 * 0, 1, 0; bound 2. Depth error max measured <= 0.0028 (silhouette pixels
 * where the approximation and the true surface meet different depths); bound
 * 0.006; mean measured <= 6e-6, bound 2e-5. */
static void check_raycast(const char *name, double max_share)
{
    scene_t s;
    assert_int_equal(scene_builtin(name, &s), PL_OK);
    view_t v = {0};
    v.width = v.height = 512;
    camera_default_view(&s, &v);
    v.light = fixture_light;
    camera_t cam;
    assert_int_equal(camera_init(&cam, &v, NULL), PL_OK);
    compare_opts_t o = {.engine = &engine_combined, .against = &engine_raycast, .flat_tol = 0.5, .alpha = 1.0};
    compare_result_t r;
    pl_diag_t d = {0};
    assert_int_equal(compare_run(&s, &cam, &o, &r, NULL, &d), PL_OK);
    double share = (double)r.mismatch_pixels / (double)r.ref_covered_pixels;
    print_message("# %s vs raycast: mismatch %.3f%% (%llu interior), cracks %llu, depth max %.3g mean %.3g, "
                  "PSNR %.1f dB\n",
                  name, 100.0 * share, (unsigned long long)r.mismatch_interior, (unsigned long long)r.crack_pixels,
                  r.depth_err_max, r.depth_err_mean, r.psnr_db);
    assert_true(r.ref_covered_pixels > 512u * 512u / 30u);
    assert_true(share < max_share);
    assert_int_equal(r.mismatch_interior, 0);
    assert_true(r.crack_pixels <= 2);
    assert_true(r.depth_err_max < 0.006);
    assert_true(r.depth_err_mean < 2e-5);
    /* The pieces' corners, re-expanded procedurally from the screen patches,
     * are the object-space patches' projected approximation at the corners'
     * parameters (src/prof/vertexerr.c evaluates it independently). */
    assert_true(r.pieces > 0);
    assert_true(r.quant_err_max_px < 1e-9);
    scene_free(&s);
}

/* Silhouette pieces (folded) keep a tolerance of at most half a pixel, so a
 * coarse tolerance coarsens the interior only: at 8 px the teapot's coverage
 * mismatch stays that of 0.5 px (measured 0.308 % both; float: 2.36 % at 8 px,
 * with interior mismatch from its straight edges), while the pieces halve. */
static void test_coarse_tolerance_keeps_silhouettes(void **state)
{
    (void)state;
    compare_opts_t fine = {.engine = &engine_combined, .against = &engine_raycast, .flat_tol = 0.5, .alpha = 1.0}, coarse = fine;
    coarse.flat_tol = 8.0;
    compare_result_t a, b;
    fixture_compare("teapot", 512, 512, NULL, &fine, &a, NULL);
    fixture_compare("teapot", 512, 512, NULL, &coarse, &b, NULL);
    double sa = (double)a.mismatch_pixels / (double)a.ref_covered_pixels;
    double sb = (double)b.mismatch_pixels / (double)b.ref_covered_pixels;
    print_message("# tolerance 0.5: %.3f%%, %llu pieces; 8: %.3f%%, %llu pieces\n", 100 * sa,
                  (unsigned long long)a.st.polygons, 100 * sb, (unsigned long long)b.st.polygons);
    assert_true(sb < 0.005);
    assert_int_equal(b.mismatch_interior, 0);
    assert_true(b.st.polygons * 3 < a.st.polygons * 2);
}

static void test_teaset_vs_raycast(void **state)
{
    (void)state;
    check_raycast("teapot", 0.008);
    check_raycast("teapot28", 0.008);
    check_raycast("teacup", 0.008);
    check_raycast("teaspoon", 0.008);
}

/* The shading model changes intensities, never coverage or depth; the same
 * frame twice is the same frame. */
FIXTURE_TEST(test_shading_and_determinism, "teapot", 256, 256)
{
    render_opts_t o;
    fixture_opts(&o, NULL, 0, NULL, NULL);
    framebuffer_t a, b, c;
    engine_stats_t sa, sb, sc;
    assert_int_equal(fixture_render_opts(fx, &engine_combined, &o, &a, &sa), PL_OK);
    assert_int_equal(fixture_render_opts(fx, &engine_combined, &o, &b, &sb), PL_OK);
    size_t n = 256u * 256u;
    assert_memory_equal(a.rgb, b.rgb, n * 3);
    assert_memory_equal(a.mask, b.mask, n);
    o.shading = SHADE_PHONG;
    assert_int_equal(fixture_render_opts(fx, &engine_combined, &o, &c, &sc), PL_OK);
    assert_memory_equal(a.mask, c.mask, n);
    assert_memory_equal(a.depth, c.depth, n * sizeof *a.depth);
    assert_true(memcmp(a.rgb, c.rgb, n * 3) != 0);
    /* Gouraud intensities of the crossings come from the source patch's true
     * normals: the lit side is bright, the frame is not flat grey. */
    int lo = 255, hi = 0;
    for (size_t k = 0; k < n; k++)
        if (a.mask[k]) {
            lo = a.rgb[3 * k] < lo ? a.rgb[3 * k] : lo;
            hi = a.rgb[3 * k] > hi ? a.rgb[3 * k] : hi;
        }
    assert_true(hi > 200 && lo < 60);
    fb_free(&a);
    fb_free(&b);
    fb_free(&c);
}

/* Back-face culling drops pieces and keeps the front (the closed sphere:
 * every back piece is hidden, so the frame's coverage is unchanged). */
FIXTURE_TEST(test_cull_backfaces, "sphere", 128, 128)
{
    render_opts_t o;
    fixture_opts(&o, NULL, 0, NULL, NULL);
    framebuffer_t a, b;
    engine_stats_t sa, sb;
    assert_int_equal(fixture_render_opts(fx, &engine_combined, &o, &a, &sa), PL_OK);
    o.cull_backfaces = 1;
    assert_int_equal(fixture_render_opts(fx, &engine_combined, &o, &b, &sb), PL_OK);
    assert_true(sb.backface_culled > 0);
    assert_int_equal(sb.patches + sb.splits, sb.flat_pieces + sb.culled_pieces + sb.backface_culled);
    assert_int_equal(sa.backface_culled, 0);
    uint64_t diff = 0;
    for (size_t k = 0; k < 128u * 128u; k++)
        diff += a.mask[k] != b.mask[k];
    assert_true(diff * 200 < sa.covered_pixels); /* only silhouette pixels may differ */
    fb_free(&a);
    fb_free(&b);
}

/* The CLI: render and compare with --engine combined; the stats it prints. */
static void test_cli(void **state)
{
    (void)state;
    char cli[4096], dir[256], png[512];
    assert_int_equal(runcli_find_cli("test_engine_combined", cli, sizeof cli), 0);
    assert_int_equal(pl_make_tmpdir("pl-combined", dir, sizeof dir), 0);
    runcli_path(png, sizeof png, dir, "t.png");
    runcli_result_t *r = malloc(sizeof *r);
    assert_non_null(r);
    const char *render[] = {"render", "teapot", "--engine", "combined", "--size", "96x64", "-o", png, NULL};
    runcli_capture(r, cli, render, dir, NULL, 60000);
    runcli_expect(r, 0, NULL);
    runcli_check_png(png, 96, 64);
    assert_non_null(strstr(r->out, "newton_iters"));
    assert_non_null(strstr(r->out, "words_per_element"));
    const char *cmp[] = {"compare", "teapot", "--engine", "combined", "--against", "raycast", "--size", "64x64", NULL};
    runcli_capture(r, cli, cmp, dir, NULL, 60000);
    runcli_expect(r, 0, NULL);
    assert_non_null(strstr(r->out, "engine combined against raycast"));
    /* A bad tolerance is the CLI's to refuse, for this engine as for the others. */
    const char *bad[] = {"render", "teapot", "--engine", "combined", "--tolerance", "0", "-o", png, NULL};
    runcli_capture(r, cli, bad, dir, NULL, 60000);
    assert_true(r->status != 0);
    assert_non_null(strstr(r->err, "--tolerance"));
    remove(png);
    remove(dir);
    free(r);
}

PL_TEST_MAIN(NULL, NULL, test_expand_is_subpatch, test_expand_matches_split_chain, test_jacobian_bernstein_form,
             test_jacobian_sign, test_plane_dev, test_normal_cone, test_monotone_cuts, test_solve_closed_form,
             test_shared_curved_edge_no_holes, test_store_accounting, test_edge_cases, test_teaset_no_holes,
             test_teaset_vs_raycast, test_coarse_tolerance_keeps_silhouettes, test_shading_and_determinism,
             test_cull_backfaces, test_cli)
