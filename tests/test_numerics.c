/* test_numerics.c - the engines' shared numerics (numerics.c: nm_to8,
 * nm_quad_roots, nm_bisect, nm_nudged_normal) and Lane-Carpenter line steps
 * (lc_loop.c), each against values worked out by hand. */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "pl_test.h"
#include "bezier.h"
#include "grow.h"
#include "lc_loop.h"
#include "numerics.h"
#include "pl_error.h"

static void test_to8(void **state)
{
    (void)state;
    assert_int_equal(nm_to8(0.0), 0);
    assert_int_equal(nm_to8(-3.0), 0);
    assert_int_equal(nm_to8(NAN), 0);
    assert_int_equal(nm_to8(1.0), 255);
    assert_int_equal(nm_to8(7.5), 255);
    assert_int_equal(nm_to8(INFINITY), 255);
    assert_int_equal(nm_to8(1.0 / 255.0), 1);
    assert_int_equal(nm_to8(0.4 / 255.0), 0);  /* rounds to nearest */
    assert_int_equal(nm_to8(0.6 / 255.0), 1);
    assert_int_equal(nm_to8(100.0 / 255.0), 100);
    int last = 0;
    for (int k = 0; k <= 1000; k++) { /* monotone over [0, 1] */
        int v = nm_to8(k / 1000.0);
        assert_true(v >= last);
        last = v;
    }
    assert_int_equal(last, 255);
    uint8_t px[3] = {9, 9, 9};
    nm_put_rgb(px, 0.5, v3(1.0, 0.2, 0.0));
    assert_int_equal(px[0], nm_to8(0.5));
    assert_int_equal(px[1], nm_to8(0.1));
    assert_int_equal(px[2], 0);
}

static void test_quad_roots(void **state)
{
    (void)state;
    double r[2] = {0, 0};
    /* (t - 0.2)(t - 0.7), and the same with a < 0: ascending either way. */
    assert_int_equal(nm_quad_roots(1.0, -0.9, 0.14, 1e-14, r), 2);
    assert_float_equal(r[0], 0.2, 1e-15);
    assert_float_equal(r[1], 0.7, 1e-15);
    assert_int_equal(nm_quad_roots(-2.0, 1.8, -0.28, 1e-14, r), 2);
    assert_float_equal(r[0], 0.2, 1e-15);
    assert_float_equal(r[1], 0.7, 1e-15);
    /* No real root, and a double root (no sign change): none. */
    assert_int_equal(nm_quad_roots(1.0, 0.0, 1.0, 1e-14, r), 0);
    assert_int_equal(nm_quad_roots(1.0, -1.0, 0.25, 1e-14, r), 0);
    /* |a| at or below tiny: linear, b t + c; none when b is tiny too. */
    assert_int_equal(nm_quad_roots(1e-20, 2.0, -1.0, 1e-12, r), 1);
    assert_float_equal(r[0], 0.5, 0.0);
    assert_int_equal(nm_quad_roots(1e-20, 1e-20, 1.0, 1e-12, r), 0);
    assert_int_equal(nm_quad_roots(0.0, 0.0, 0.0, 0.0, r), 0);
    /* A root at 0 (c = 0): q = -b, roots -b/a and 0. */
    assert_int_equal(nm_quad_roots(1.0, -0.5, 0.0, 1e-14, r), 2);
    assert_float_equal(r[0], 0.0, 0.0);
    assert_float_equal(r[1], 0.5, 1e-16);
    /* Random pairs: no cancellation, relative error near rounding. */
    unsigned seed = 5;
    for (int k = 0; k < 1000; k++) {
        seed = seed * 1103515245u + 12345u;
        double x = ((seed >> 8) & 0xffff) / 65535.0 * 2.0 - 1.0;
        seed = seed * 1103515245u + 12345u;
        double y = x + 1e-3 + ((seed >> 8) & 0xffff) / 65535.0;
        double a = k % 2 ? 3.0 : -0.25;
        assert_int_equal(nm_quad_roots(a, -a * (x + y), a * x * y, 1e-14, r), 2);
        assert_true(r[0] <= r[1]);
        assert_float_equal(r[0], x, 1e-12);
        assert_float_equal(r[1], y, 1e-12);
    }
}

static double cube_pow(const double c[4], double t) { return ((c[3] * t + c[2]) * t + c[1]) * t + c[0]; }

static void test_bisect(void **state)
{
    (void)state;
    const double line[4] = {-0.3, 1.0, 0.0, 0.0}; /* t - 0.3 */
    /* One halving of [0, 1]: m = 0.5 is above, the answer is [0, 0.5]'s middle. */
    assert_float_equal(nm_bisect(cube_pow, line, 0.0, 0.0, 1.0, 0.0, 0.0, 1), 0.25, 0.0);
    /* A tolerance that the first midpoint meets returns it. */
    assert_float_equal(nm_bisect(cube_pow, line, 0.0, 0.0, 1.0, 0.25, 0.0, 100), 0.5, 0.0);
    /* width stops the halving: the bracket's middle, within width of the root. */
    double t = nm_bisect(cube_pow, line, 0.0, 0.0, 1.0, 0.0, 1e-3, 100);
    assert_true(fabs(t - 0.3) <= 1e-3);
    assert_true(fabs(t - 0.3) > 1e-7); /* it stopped long before the doubles ran out */
    /* No tolerance, no width: to adjacent doubles (or the exact zero). */
    const double cube[4] = {0.0, 0.0, 0.0, 1.0}; /* t^3 = level */
    t = nm_bisect(cube_pow, cube, 0.2, 0.0, 1.0, 0.0, 0.0, 200);
    assert_float_equal(t, cbrt(0.2), 1e-15);
    /* A falling Bernstein cubic (4, 3, 1, 0) through level 2.5. */
    const double fall[4] = {4.0, 3.0, 1.0, 0.0};
    t = nm_bisect(bz_eval_curve, fall, 2.5, 0.0, 1.0, 1e-9, 1e-15, 200);
    assert_true(fabs(bz_eval_curve(fall, t) - 2.5) <= 1e-9);
    assert_true(t > 0.0 && t < 0.5);
}

static void test_nudged_normal(void **state)
{
    (void)state;
    vec3 g[4][4];
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            g[i][j] = v3(i / 3.0, j / 3.0, 0.0); /* P(u, v) = (u, v, 0) */
    vec3 n = nm_nudged_normal((const vec3(*)[4])g, 0.3, 0.6, 1e-12, 1e-3);
    assert_float_equal(n.x, 0.0, 1e-15);
    assert_float_equal(n.y, 0.0, 1e-15);
    assert_float_equal(n.z, 1.0, 1e-12);
    /* Row u = 0 collapsed to a point (a lid's centre): Pv vanishes there, the
     * nudge finds the fan's normal just inside. */
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            double a = j / 3.0 * 1.5;
            g[i][j] = v3(i / 3.0 * cos(a), i / 3.0 * sin(a), 0.0);
        }
    vec3 pu, pv;
    bz_deriv_grid((const vec3(*)[4])g, 0.0, 0.4, &pu, &pv);
    assert_true(v3_len(v3_cross(pu, pv)) <= 1e-12);
    n = nm_nudged_normal((const vec3(*)[4])g, 0.0, 0.4, 1e-12, 1e-3);
    assert_true(v3_len(n) > 1e-12);
    assert_true(n.z > 0.0);
    assert_float_equal(n.x, 0.0, 1e-12);
    assert_float_equal(n.y, 0.0, 1e-12);
    /* A patch collapsed to one point: no normal anywhere. */
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            g[i][j] = v3(1.0, 2.0, 3.0);
    n = nm_nudged_normal((const vec3(*)[4])g, 0.5, 0.5, 1e-12, 1e-3);
    assert_true(n.x == 0.0 && n.y == 0.0 && n.z == 0.0);
}

static void test_first_line(void **state)
{
    (void)state;
    assert_int_equal(lc_first_line(1.0, 5.0, 2.2, 4.0, 10, 8), 2);  /* ceil(2.2 - 0.5) */
    assert_int_equal(lc_first_line(1.0, 5.0, -3.0, 4.0, 10, 8), 0); /* above the top: line 0 */
    assert_int_equal(lc_first_line(-5.0, 0.4, 2.2, 4.0, 10, 8), -1); /* left of the first centre */
    assert_int_equal(lc_first_line(9.6, 12.0, 2.2, 4.0, 10, 8), -1); /* right of the last */
    assert_int_equal(lc_first_line(1.0, 5.0, -3.0, 0.4, 10, 8), -1); /* above the first line's centre */
    assert_int_equal(lc_first_line(1.0, 5.0, 7.6, 9.0, 10, 8), -1);  /* below the last line */
    assert_int_equal(lc_first_line(1.0, 5.0, 7.5, 9.0, 10, 8), 7);
}

typedef struct order_ctx {
    int32_t **stack;
    size_t *stack_n, *stack_cap;
    int32_t seen[16];
    int n, fail_on;
} order_ctx_t;

/* Record id; id 1 splits into 10 and 11 (pushed as a work stack would). */
static int order_process(void *ctx, int32_t id, long j)
{
    order_ctx_t *c = ctx;
    assert_int_equal(j, 3);
    c->seen[c->n++] = id;
    if (id == c->fail_on)
        return PL_ERR_RANGE;
    if (id == 1) {
        if (pl_grow((void **)c->stack, c->stack_cap, *c->stack_n + 2, sizeof **c->stack))
            return PL_ERR_NOMEM;
        (*c->stack)[(*c->stack_n)++] = 10;
        (*c->stack)[(*c->stack_n)++] = 11;
    }
    return PL_OK;
}

static void test_subdivide_line(void **state)
{
    (void)state;
    ysort_t ys;
    assert_int_equal(ysort_init(&ys, 5), 0);
    assert_int_equal(ysort_push(&ys, 3, 1), 0);
    assert_int_equal(ysort_push(&ys, 3, 2), 0);
    assert_int_equal(ysort_push(&ys, 4, 7), 0);
    int32_t *stack = NULL;
    size_t n = 0, cap = 0;
    order_ctx_t c = {&stack, &n, &cap, {0}, 0, -1};
    assert_int_equal(lc_subdivide_line(&ys, 3, &stack, &n, &cap, order_process, &c), PL_OK);
    /* Store order between records, last in first out within one. */
    assert_int_equal(c.n, 4);
    assert_int_equal(c.seen[0], 1);
    assert_int_equal(c.seen[1], 11);
    assert_int_equal(c.seen[2], 10);
    assert_int_equal(c.seen[3], 2);
    assert_int_equal(n, 0);
    assert_int_equal(ys.count, 1); /* line 4's record stays */
    /* The first error stops the line and is returned. */
    assert_int_equal(ysort_push(&ys, 3, 5), 0);
    assert_int_equal(ysort_push(&ys, 3, 6), 0);
    c.n = 0;
    c.fail_on = 5;
    assert_int_equal(lc_subdivide_line(&ys, 3, &stack, &n, &cap, order_process, &c), PL_ERR_RANGE);
    assert_int_equal(c.n, 1);
    free(stack);
    ysort_free(&ys);
}

static void test_line_out(void **state)
{
    (void)state;
    enum { W = 4 };
    double z[W], in[W], rgb[3 * W];
    uint8_t m[W];
    lc_line_clear(z, in, m, W);
    for (int i = 0; i < W; i++) {
        assert_float_equal(z[i], 1.0, 0.0);
        assert_float_equal(in[i], 0.0, 0.0);
        assert_int_equal(m[i], 0);
    }
    z[1] = 0.25;
    in[1] = 0.5;
    m[1] = 1;
    z[3] = 0.75;
    in[3] = 1.0;
    m[3] = 1;
    framebuffer_t fb;
    assert_int_equal(fb_alloc(&fb, W, 2), 0);
    assert_int_equal(fb_alloc_cov(&fb), 0);
    fb_clear(&fb);
    lc_line_out(&fb, 1, z, in, m, NULL, v3(1.0, 0.5, 0.0), 0);
    for (int i = 0; i < W; i++) {
        size_t k = (size_t)W + (size_t)i;
        assert_int_equal(fb.mask[k], m[i]);
        assert_float_equal(fb.cov[k], 0.0f, 0.0f); /* cov 0: left as it was */
        assert_int_equal(fb.mask[i], 0); /* row 0 untouched */
    }
    assert_float_equal(fb.depth[W + 1], 0.25f, 0.0f);
    assert_float_equal(fb.depth[W + 3], 0.75f, 0.0f);
    assert_int_equal(fb.rgb[3 * (W + 1) + 0], nm_to8(0.5));
    assert_int_equal(fb.rgb[3 * (W + 1) + 1], nm_to8(0.25));
    assert_int_equal(fb.rgb[3 * (W + 3) + 0], 255);
    assert_int_equal(fb.rgb[3 * (W + 3) + 2], 0);
    /* With a colour line and coverage: the colours as they are, cov 1. */
    for (int k = 0; k < 3 * W; k++)
        rgb[k] = k / 12.0;
    lc_line_out(&fb, 0, z, in, m, rgb, v3(1.0, 1.0, 1.0), 1);
    assert_int_equal(fb.rgb[3 * 1 + 2], nm_to8(5 / 12.0));
    assert_int_equal(fb.rgb[3 * 3 + 0], nm_to8(9 / 12.0));
    assert_float_equal(fb.cov[1], 1.0f, 0.0f);
    assert_float_equal(fb.cov[0], 0.0f, 0.0f);
    assert_int_equal(fb.mask[2], 0);
    fb_free(&fb);
}

PL_TEST_MAIN(NULL, NULL, test_to8, test_quad_roots, test_bisect, test_nudged_normal, test_first_line,
             test_subdivide_line, test_line_out)
