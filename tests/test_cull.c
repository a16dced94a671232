/* test_cull.c - back-face culling: the orientation convention of the
 * float and rtl tests on a single known patch, the "sphere" scene's outward
 * orientation, and on the closed sphere the same image with culling on and
 * off while the subdivision work drops. */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pl_test.h"
#include "bezier.h"
#include "engine_float.h"
#include "fixture.h"
#include "su.h"
#include "synth.h"

/* ---------------------------------------------------------------- orientation */

/* Every sphere patch's dP/du x dP/dv points outward (away from the centre,
 * the origin) at interior parameters; the patches are closed (every control
 * point is within the hull of the unit sphere's approximation). */
static void test_sphere_outward(void **state)
{
    (void)state;
    scene_t s;
    pl_diag_t d = {0};
    assert_int_equal(scene_load("sphere", &s, &d), PL_OK);
    assert_int_equal(s.count, 8);
    for (size_t k = 0; k < s.count; k++)
        for (int a = 0; a <= 8; a++)
            for (int b = 0; b < 8; b++) { /* v = 1 is the pole: dP/du vanishes there */
                double u = a / 8.0, v = b / 8.0;
                vec3 du, dv, p = bz_eval_grid((const vec3(*)[4])s.patches[k].p, u, v);
                bz_deriv_grid((const vec3(*)[4])s.patches[k].p, u, v, &du, &dv);
                vec3 n = v3_cross(du, dv);
                assert_true(v3_dot(n, p) > 1e-6 * v3_len(n) * v3_len(p));
                assert_true(fabs(v3_len(p) - 1.0) < 1e-3); /* near the unit sphere */
            }
    scene_free(&s);
}

/* The rtl piece of a screen-space patch: x, y in the default xy format
 * (8 fraction bits), rounded. Only x, y matter to the back-face test. */
static void to_piece(const spatch_t *sp, rtl_piece_t *p)
{
    memset(p, 0, sizeof *p);
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            p->p[i][j][C_X] = (fx_t)llround(sp->s[i][j].x * 256.0);
            p->p[i][j][C_Y] = (fx_t)llround(sp->s[i][j].y * 256.0);
        }
}

/* One planar patch P[i][j] = (i - 1.5, j - 1.5, 0) with a bump, normal
 * dP/du x dP/dv = +z: seen from +z it faces the eye (kept by both tests),
 * from -z it faces away (back-facing for both). Also checks the world-space
 * definition: n . (P - eye) > 0 for every control-net quad iff back-facing. */
static void check_view(double eye_z, int want_back)
{
    scene_t s;
    memset(&s, 0, sizeof s);
    s.patches = calloc(1, sizeof *s.patches);
    assert_non_null(s.patches);
    s.count = 1;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            s.patches[0].p[i][j] = v3(i - 1.5, j - 1.5, (i == 1 || i == 2) && (j == 1 || j == 2) ? 0.3 : 0.0);
    view_t v = {0};
    v.width = v.height = 64;
    v.eye = v3(0.2, 0.1, eye_z);
    v.look_at = v3(0, 0, 0);
    v.up = v3(0, 1, 0);
    v.fov_deg = 60;
    v.light = v3(0, 0, 1);
    camera_t cam;
    pl_diag_t d = {0};
    assert_int_equal(camera_init(&cam, &v, &d), PL_OK);
    screen_scene_t ss;
    assert_int_equal(camera_project_scene(&cam, &s, &ss, &d), PL_OK);
    assert_int_equal(ss.count, 1);
    int world_back = 1;
    const vec3(*w)[4] = (const vec3(*)[4])s.patches[0].p;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            vec3 n = v3_cross(v3_sub(w[i + 1][j + 1], w[i][j]), v3_sub(w[i][j + 1], w[i + 1][j]));
            world_back &= v3_dot(n, v3_sub(w[i][j], v.eye)) > 0;
        }
    assert_int_equal(world_back, want_back);
    assert_int_equal(lcf_backfacing(&ss.patches[0]), want_back);
    rtl_piece_t p;
    to_piece(&ss.patches[0], &p);
    assert_int_equal(su_backfacing(&p), want_back);
    /* Reversing u (or v) flips the orientation. */
    spatch_t r = ss.patches[0];
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            r.s[i][j] = ss.patches[0].s[3 - i][j];
    assert_int_equal(lcf_backfacing(&r), !want_back);
    to_piece(&r, &p);
    assert_int_equal(su_backfacing(&p), !want_back);
    screen_scene_free(&ss);
    scene_free(&s);
}

/* The two sides check_view looks from, a test each. */
static const struct view_case {
    const char *name;
    double eye_z;
    int want_back;
} conventions[] = {
    {"test_convention_front", 5.0, 0},
    {"test_convention_back", -5.0, 1},
};

static void convention(void **state)
{
    const struct view_case *c = *state;
    check_view(c->eye_z, c->want_back);
}

/* A piece seen edge-on (every projected quad of zero area) is kept: strict. */
static void test_edge_on_kept(void **state)
{
    (void)state;
    rtl_piece_t p;
    spatch_t sp;
    memset(&sp, 0, sizeof sp);
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            sp.s[i][j] = v3(10.0 + i + j, 20.0, 0.5); /* a segment */
    assert_int_equal(lcf_backfacing(&sp), 0);
    to_piece(&sp, &p);
    assert_int_equal(su_backfacing(&p), 0);
    assert_int_equal(su_cull_adds(), 72);
}

/* ---------------------------------------------------------------- the sphere */

/* Compares the images without (a) and with (b) culling against the ray-cast
 * ground truth t: every pixel b draws is a's, bit for bit (colour, depth); a
 * pixel only a draws must lie outside the true image (t empty): on the sphere
 * those are the few silhouette pixels where a back-facing piece's screen-space
 * approximation (the Bezier patch of the projected control points, camera.h)
 * sticks out past the front pieces'. Returns the number of such pixels. */
static uint64_t check_images(const framebuffer_t *a, const framebuffer_t *b, const framebuffer_t *t)
{
    uint64_t lost = 0;
    size_t px = (size_t)a->width * (size_t)a->height;
    for (size_t k = 0; k < px; k++) {
        if (b->mask[k]) {
            assert_int_equal(a->mask[k], 1);
            assert_memory_equal(a->rgb + 3 * k, b->rgb + 3 * k, 3);
            assert_memory_equal(&a->depth[k], &b->depth[k], sizeof(float));
        } else if (a->mask[k]) {
            if (getenv("PL_CULL_DEBUG"))
                printf("#   only without culling: (%zu, %zu), ray cast %d\n", k % (size_t)a->width,
                       k / (size_t)a->width, t->mask[k]);
            assert_int_equal(t->mask[k], 0);
            lost++;
        }
    }
    return lost;
}

static void raycast(const fixture_t *fx, framebuffer_t *fb)
{
    render_opts_t o;
    engine_stats_t st;
    fixture_opts(&o, NULL, 0, NULL, NULL);
    assert_int_equal(fixture_render_opts(fx, &engine_raycast, &o, fb, &st), PL_OK);
}

static void sphere_float(int size)
{
    fixture_t fx;
    fixture_setup_ex(&fx, "sphere", size, size, &fixture_light, NULL);
    framebuffer_t f0, f1;
    engine_stats_t s0, s1;
    render_opts_t o;
    fixture_opts(&o, NULL, 0, NULL, NULL);
    assert_int_equal(fixture_render_opts(&fx, &engine_float, &o, &f0, &s0), PL_OK);
    o.cull_backfaces = 1;
    assert_int_equal(fixture_render_opts(&fx, &engine_float, &o, &f1, &s1), PL_OK);
    framebuffer_t ft;
    raycast(&fx, &ft);
    uint64_t dp = check_images(&f0, &f1, &ft);
    printf("# float sphere %d: splits %llu -> %llu, flat %llu -> %llu, backface_culled %llu, time %.3f -> %.3f ms, "
           "pixels only without culling (outside the true image) %llu, covered %llu\n",
           size, (unsigned long long)s0.splits, (unsigned long long)s1.splits, (unsigned long long)s0.flat_pieces,
           (unsigned long long)s1.flat_pieces, (unsigned long long)s1.backface_culled, s0.time_ns / 1e6,
           s1.time_ns / 1e6, (unsigned long long)dp, (unsigned long long)s0.covered_pixels);
    assert_true(s0.covered_pixels > (uint64_t)size * size / 5);
    assert_true(dp * 1000 <= s0.covered_pixels);
    assert_int_equal(s0.backface_culled, 0);
    assert_true(s1.backface_culled > 0);
    assert_true(s1.splits * 10 < s0.splits * 7); /* at least 30% fewer */
    assert_true(s1.flat_pieces < s0.flat_pieces);
    /* Every piece ends flat, off screen / between lines, or back-facing. */
    assert_true(s0.patches + s0.splits == s0.flat_pieces + s0.culled_pieces);
    assert_true(s1.patches + s1.splits == s1.flat_pieces + s1.culled_pieces + s1.backface_culled);
    fb_free(&f0);
    fb_free(&f1);
    fb_free(&ft);
    fixture_teardown(&fx);
}

static void test_sphere_float_256(void **state)
{
    (void)state;
    sphere_float(256);
}

static void sphere_rtl(int size)
{
    fixture_t fx;
    fixture_setup_ex(&fx, "sphere", size, size, &fixture_light, NULL);
    framebuffer_t f0, f1;
    engine_stats_t s0, s1;
    rtl_config_t hw;
    rtl_config_default(&hw);
    hw.su_projection = RTL_PROJ_AFFINE; /* the paper's mode: these values */
    fixture_render(&fx, &engine_rtl, &hw, 0, NULL, NULL, &f0, &s0);
    hw.su_cull_backfaces = 1;
    fixture_render(&fx, &engine_rtl, &hw, 0, NULL, NULL, &f1, &s1);
    framebuffer_t ft;
    raycast(&fx, &ft);
    uint64_t dp = check_images(&f0, &f1, &ft);
    const su_stats_t *a = &fixture_rtl(&s0)->hw.su, *b = &fixture_rtl(&s1)->hw.su;
    printf("# rtl sphere %d: cycles %llu -> %llu, SU busy %llu -> %llu, splits %llu -> %llu, flat %llu -> %llu, "
           "backface_culled %llu, pixels only without culling (outside the true image) %llu\n",
           size, (unsigned long long)fixture_rtl(&s0)->hw.cycles_total, (unsigned long long)fixture_rtl(&s1)->hw.cycles_total,
           (unsigned long long)a->u.busy, (unsigned long long)b->u.busy, (unsigned long long)a->splits,
           (unsigned long long)b->splits, (unsigned long long)a->flat, (unsigned long long)b->flat,
           (unsigned long long)b->backface_culled, (unsigned long long)dp);
    assert_true(dp * 1000 <= s0.covered_pixels);
    assert_int_equal(a->backface_culled, 0);
    assert_true(b->backface_culled > 0);
    assert_int_equal(s1.backface_culled, b->backface_culled);
    assert_true(b->splits * 10 < a->splits * 7);
    assert_true(b->flat < a->flat);
    assert_true(b->u.busy < a->u.busy);
    assert_true(fixture_rtl(&s1)->hw.cycles_total < fixture_rtl(&s0)->hw.cycles_total);
    /* Adds: every TEST costs 519 (+ 72 with culling), every SPLIT 144. */
    uint64_t tests0 = a->flat + a->culled + a->returned, tests1 = b->flat + b->culled + b->returned + b->backface_culled;
    tests0 += a->splits;
    tests1 += b->splits;
    assert_true(a->adds == tests0 * su_test_adds() + a->splits * 144);
    assert_true(b->adds == tests1 * (su_test_adds() + su_cull_adds()) + b->splits * 144);
    fb_free(&f0);
    fb_free(&f1);
    fb_free(&ft);
    fixture_teardown(&fx);
}

static void test_sphere_rtl_256(void **state)
{
    (void)state;
    sphere_rtl(256);
}

static void test_sphere_rtl_512(void **state)
{
    (void)state;
    sphere_rtl(512);
}

/* The open teapot with culling on: no assertion on the image (its inside shows
 * through holes where it would have been seen), the numbers only. */
FIXTURE_TEST(test_teapot_report, "teapot", 256, 256)
{
    framebuffer_t f0, f1;
    engine_stats_t s0, s1;
    rtl_config_t hw;
    rtl_config_default(&hw);
    hw.su_projection = RTL_PROJ_AFFINE; /* the paper's mode: these values */
    fixture_render(fx, &engine_rtl, &hw, 0, NULL, NULL, &f0, &s0);
    hw.su_cull_backfaces = 1;
    fixture_render(fx, &engine_rtl, &hw, 0, NULL, NULL, &f1, &s1);
    uint64_t dp = 0;
    for (size_t k = 0; k < (size_t)256 * 256; k++)
        dp += f0.mask[k] != f1.mask[k] || memcmp(f0.rgb + 3 * k, f1.rgb + 3 * k, 3) != 0;
    printf("# rtl teapot 256: cycles %llu -> %llu, splits %llu -> %llu, backface_culled %llu, pixels differing "
           "%llu, covered %llu -> %llu\n",
           (unsigned long long)fixture_rtl(&s0)->hw.cycles_total, (unsigned long long)fixture_rtl(&s1)->hw.cycles_total,
           (unsigned long long)fixture_rtl(&s0)->hw.su.splits, (unsigned long long)fixture_rtl(&s1)->hw.su.splits,
           (unsigned long long)fixture_rtl(&s1)->hw.su.backface_culled, (unsigned long long)dp,
           (unsigned long long)s0.covered_pixels, (unsigned long long)s1.covered_pixels);
    assert_true(fixture_rtl(&s1)->hw.su.backface_culled > 0);
    fb_free(&f0);
    fb_free(&f1);
}

PL_TEST_MAIN_TABLE(NULL, NULL, convention, conventions, test_sphere_outward, test_edge_on_kept,
                   test_sphere_float_256, test_sphere_rtl_256, test_sphere_rtl_512, test_teapot_report)
