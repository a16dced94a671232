/* test_bezier.c - de Casteljau identities, the flatness measures, corner normals
 * and the Y-sorted store's bucket order. */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "pl_test.h"
#include "bezier.h"
#include "engine_float.h"
#include "ysort.h"

static double frand(unsigned *seed)
{
    *seed = *seed * 1103515245u + 12345u;
    return ((*seed >> 8) & 0xffff) / 65535.0 * 2.0 - 1.0;
}

static void test_curve_halves(void **state)
{
    (void)state;
    unsigned seed = 7;
    for (int trial = 0; trial < 100; trial++) {
        double p[4], q[4], r[4];
        for (int k = 0; k < 4; k++)
            p[k] = 10.0 * frand(&seed);
        bz_split_curve(p, q, r);
        assert_float_equal(q[3], bz_eval_curve(p, 0.5), 1e-12);
        assert_float_equal(r[0], q[3], 0.0);
        for (int s = 0; s <= 16; s++) {
            double t = s / 16.0;
            assert_float_equal(bz_eval_curve(q, t), bz_eval_curve(p, 0.5 * t), 1e-12);
            assert_float_equal(bz_eval_curve(r, t), bz_eval_curve(p, 0.5 + 0.5 * t), 1e-12);
        }
    }
}

static void test_patch_halves(void **state)
{
    (void)state;
    scene_t s;
    assert_int_equal(scene_builtin("teapot", &s), PL_OK);
    for (size_t k = 0; k < s.count; k++)
        for (int dir = 0; dir < 2; dir++) {
            vec3 lo[4][4], hi[4][4];
            const vec3(*g)[4] = (const vec3(*)[4])s.patches[k].p;
            bz_split_grid(g, dir, lo, hi);
            for (int a = 0; a <= 8; a++)
                for (int b = 0; b <= 8; b++) {
                    double u = a / 8.0, v = b / 8.0;
                    vec3 pl = bz_eval_grid((const vec3(*)[4])lo, u, v);
                    vec3 ph = bz_eval_grid((const vec3(*)[4])hi, u, v);
                    vec3 el = dir == 0 ? bz_eval_grid(g, 0.5 * u, v) : bz_eval_grid(g, u, 0.5 * v);
                    vec3 eh = dir == 0 ? bz_eval_grid(g, 0.5 + 0.5 * u, v) : bz_eval_grid(g, u, 0.5 + 0.5 * v);
                    assert_true(v3_len(v3_sub(pl, el)) < 1e-12);
                    assert_true(v3_len(v3_sub(ph, eh)) < 1e-12);
                }
        }
    scene_free(&s);
}

static camera_t test_camera(void)
{
    view_t v = {.eye = {0, 0, -10}, .look_at = {0, 0, 0}, .up = {0, 1, 0}, .fov_deg = 60, .width = 256,
                .height = 256, .light = {0, 0, -1}};
    camera_t c;
    assert_int_equal(camera_init(&c, &v, NULL), PL_OK);
    return c;
}

static void set_bilinear(spatch_t *sp, vec3 c00, vec3 c30, vec3 c03, vec3 c33)
{
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            double u = i / 3.0, v = j / 3.0;
            sp->s[i][j] = v3_add(v3_add(v3_scale(c00, (1 - u) * (1 - v)), v3_scale(c30, u * (1 - v))),
                                 v3_add(v3_scale(c03, (1 - u) * v), v3_scale(c33, u * v)));
        }
}

static void test_flatness_measure(void **state)
{
    (void)state;
    spatch_t sp;
    memset(&sp, 0, sizeof sp);
    /* A bilinear piece (even a twisted one) is exactly its corners' interpolant. */
    set_bilinear(&sp, v3(10, 10, 0.5), v3(40, 12, 0.6), v3(8, 30, 0.55), v3(45, 35, 0.7));
    double dxy, dz;
    lcf_deviation(&sp, &dxy, &dz);
    assert_true(dxy < 1e-12 && dz < 1e-12);
    int dir = -1;
    assert_int_equal(lcf_flat(&sp, 0.5, 1e-6, &dir), 1);
    /* Moving one interior control point by (0.7, -0.2) px: deviation 0.7 px, not
     * flat at 0.5, and the u-curves (through it along u) are the less straight. */
    sp.s[1][0].x += 0.7;
    sp.s[1][0].y -= 0.2;
    lcf_deviation(&sp, &dxy, &dz);
    assert_float_equal(dxy, 0.7, 1e-12);
    assert_int_equal(lcf_flat(&sp, 0.5, 1e-6, &dir), 0);
    assert_int_equal(dir, 0);
    assert_int_equal(lcf_flat(&sp, 0.75, 1e-6, &dir), 1);
    /* A bulge in depth only: x,y flat, z not; split by the z deviation (v here). */
    sp.s[1][0].x -= 0.7;
    sp.s[1][0].y += 0.2;
    sp.s[0][1].z += 3e-4;
    lcf_deviation(&sp, &dxy, &dz);
    assert_true(dxy < 1e-12);
    assert_float_equal(dz, 3e-4, 1e-12);
    assert_int_equal(lcf_flat(&sp, 0.5, 1e-4, &dir), 0);
    assert_int_equal(dir, 1);
    assert_int_equal(lcf_flat(&sp, 0.5, 4e-4, &dir), 1);
}

static void test_flatness_converges(void **state)
{
    (void)state;
    /* Subdividing a projected teapot patch halves (roughly quarters) the deviation:
     * the measure converges, as Lane and Riesenfeld show for the control hull. */
    camera_t c = test_camera();
    scene_t s;
    assert_int_equal(scene_builtin("teapot", &s), PL_OK);
    spatch_t sp;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            sp.w[i][j] = s.patches[0].p[i][j];
            sp.s[i][j] = camera_eye_to_screen(&c, camera_to_eye(&c, sp.w[i][j]));
        }
    double d0, z0;
    lcf_deviation(&sp, &d0, &z0);
    assert_true(d0 > 1.0);
    spatch_t cur = sp;
    for (int lvl = 0; lvl < 8; lvl++) {
        spatch_t lo, hi;
        bz_split_grid((const vec3(*)[4])cur.s, lvl & 1, lo.s, hi.s);
        cur = lo;
    }
    double d8, z8;
    lcf_deviation(&cur, &d8, &z8);
    assert_true(d8 < d0 / 64.0);
    scene_free(&s);
}

static void test_corner_normals(void **state)
{
    (void)state;
    scene_t s;
    assert_int_equal(scene_builtin("teapot", &s), PL_OK);
    /* Every corner of every teapot patch, including the lid's and bottom's
     * collapsed poles, gets a finite non-zero normal that agrees with the true
     * surface normal just inside the corner. */
    int poles = 0;
    for (size_t k = 0; k < s.count; k++) {
        const vec3(*g)[4] = (const vec3(*)[4])s.patches[k].p;
        for (int ci = 0; ci <= 3; ci += 3)
            for (int cj = 0; cj <= 3; cj += 3) {
                vec3 n = lcf_corner_normal(g, ci, cj);
                double nl = v3_len(n);
                assert_true(isfinite(nl) && nl > 0.0);
                vec3 du, dv;
                double u = ci ? 1.0 - 1e-4 : 1e-4, v = cj ? 1.0 - 1e-4 : 1e-4;
                bz_deriv_grid(g, u, v, &du, &dv);
                vec3 t = v3_cross(du, dv);
                double c = fabs(v3_dot(n, t)) / (nl * v3_len(t));
                if (v3_len(v3_sub(g[ci][cj], g[ci][3 - cj])) < 1e-9 || v3_len(v3_sub(g[ci][cj], g[3 - ci][cj])) < 1e-9)
                    poles++;
                assert_true(c > 0.98);
            }
    }
    assert_true(poles >= 8); /* the lid knob and the bottom each have four */
    scene_free(&s);
}

static void test_bucket_order(void **state)
{
    (void)state;
    enum { LINES = 97, N = 5000 };
    ysort_t ys;
    assert_int_equal(ysort_init(&ys, LINES), PL_OK);
    static int line_of[N];
    unsigned seed = 11;
    for (int k = 0; k < N; k++) {
        line_of[k] = (int)((frand(&seed) + 1.0) * 0.5 * (LINES - 1) + 0.5);
        assert_int_equal(ysort_push(&ys, line_of[k], k), PL_OK);
    }
    assert_int_equal(ys.count, N);
    int seen = 0;
    for (int l = 0; l < LINES; l++) {
        int prev = -1, id;
        while ((id = ysort_pop(&ys, l)) >= 0) {
            assert_int_equal(line_of[id], l);
            assert_true(id > prev); /* FIFO within a bucket */
            prev = id;
            seen++;
        }
    }
    assert_int_equal(seen, N);
    assert_int_equal(ys.count, 0);
    assert_int_equal(ysort_push(&ys, LINES, 0), PL_ERR_RANGE);
    assert_int_equal(ysort_push(&ys, -1, 0), PL_ERR_RANGE);
    ysort_free(&ys);
    /* Bucket = first scan line whose centre y = j + 0.5 is at or below the top. */
    assert_int_equal(ysort_line_of(0.5), 0);
    assert_int_equal(ysort_line_of(0.50001), 1);
    assert_int_equal(ysort_line_of(1.5), 1);
    assert_int_equal(ysort_line_of(-40.0), 0);
    assert_int_equal(ysort_line_of(7.2), 7);
}

PL_TEST_MAIN(NULL, NULL, test_curve_halves, test_patch_halves, test_flatness_measure, test_flatness_converges,
             test_corner_normals, test_bucket_order)
