/* test_engine_float.c - the float Lane-Carpenter engine end to end: coverage
 * against an independent dense tessellation, no cracks or strays, stats
 * invariants, determinism. */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pl_test.h"
#include "fixture.h"
#include "refimage.h"

static void render(fixture_t *fx, framebuffer_t *fb, engine_stats_t *st, double tol)
{
    render_opts_t o;
    fixture_opts(&o, NULL, 0, NULL, NULL);
    o.flat_tol = tol;
    assert_int_equal(fixture_render_opts(fx, &engine_float, &o, fb, st), PL_OK);
}

static void check_against_reference(const char *name, int size, double band, const view_t *over)
{
    fixture_t fx;
    fixture_setup_ex(&fx, name, size, size, &fixture_light, over);
    framebuffer_t fb;
    engine_stats_t st;
    render(&fx, &fb, &st, 0.5);
    uint8_t *ref = reference_mask(&fx.scene, &fx.view, 64, 0);
    uint8_t *apx = reference_mask(&fx.scene, &fx.view, 64, 1);
    uint64_t nref = 0, napx = 0, ngot = fb_covered(&fb);
    for (size_t k = 0; k < (size_t)size * size; k++) {
        nref += ref[k] != 0;
        napx += apx[k] != 0;
    }
    /* Holes and strays are judged against the surface the engine is meant to
     * draw: with --projection exact (the default) the true image itself; the
     * count band against the true image. */
    uint64_t missing = count_missing_interior(fb.mask, ref, size, size);
    uint64_t stray = count_stray(fb.mask, ref, size, size);
    double rel = ((double)ngot - (double)nref) / (double)nref;
    printf("# %s %dx%d: float covers %llu, true image %llu (%+.4f%%), approximation %llu, interior holes %llu, "
           "strays %llu\n",
           name, size, size, (unsigned long long)ngot, (unsigned long long)nref, 100.0 * rel,
           (unsigned long long)napx, (unsigned long long)missing, (unsigned long long)stray);
    free(apx);
    assert_true(nref > (uint64_t)size * size / 20); /* the object really fills the frame */
    assert_true(fabs(rel) < band);
    assert_int_equal(missing, 0);
    assert_int_equal(stray, 0);
    assert_int_equal(st.covered_pixels, ngot);
    free(ref);
    fb_free(&fb);
    fixture_teardown(&fx);
}

static void test_teapot_coverage_512(void **state)
{
    (void)state;
    check_against_reference("teapot", 512, 0.005, NULL);
}

static void test_teapot_lid_cracks_1024(void **state)
{
    (void)state;
    /* Seen from above, the lid's rings of patches meet pieces split to other
     * depths: T-junctions that crack without the engine's edge cover. */
    view_t v = {.eye = {0, -6, 7}, .look_at = {0, 0, 2.5}};
    check_against_reference("teapot", 1024, 0.005, &v);
}

static void test_teaset_coverage_256(void **state)
{
    (void)state;
    check_against_reference("teapot28", 256, 0.01, NULL);
    check_against_reference("teacup", 256, 0.01, NULL);
    check_against_reference("teaspoon", 256, 0.01, NULL);
}

FIXTURE_TEST(test_same_frame_twice, "teapot", 320, 240)
{
    framebuffer_t a, b;
    engine_stats_t sa, sb;
    render(fx, &a, &sa, 0.5);
    render(fx, &b, &sb, 0.5);
    size_t n = (size_t)320 * 240;
    assert_memory_equal(a.rgb, b.rgb, n * 3);
    assert_memory_equal(a.depth, b.depth, n * sizeof *a.depth);
    assert_memory_equal(a.mask, b.mask, n);
    sa.time_ns = sb.time_ns = 0;
    assert_memory_equal(&sa, &sb, sizeof sa);
    fb_free(&a);
    fb_free(&b);
}

FIXTURE_TEST(test_stats_and_values, "teapot", 256, 256)
{
    framebuffer_t fb;
    engine_stats_t st;
    render(fx, &fb, &st, 0.5);
    /* Every piece is split (one becomes two), culled, or accepted as flat. */
    assert_int_equal(st.patches + st.splits, st.flat_pieces + st.culled_pieces);
    assert_true(st.polygons <= st.flat_pieces);
    assert_true(st.pixels_written <= st.span_pixels);
    assert_true(st.covered_pixels <= st.pixels_written);
    assert_int_equal(st.depth_capped, 0);
    assert_true(st.max_depth > 2 && st.max_depth < 20);
    size_t n = (size_t)256 * 256;
    uint64_t lit = 0;
    for (size_t k = 0; k < n; k++) {
        if (fb.mask[k]) {
            assert_true(isfinite(fb.depth[k]) && fb.depth[k] >= 0.0f && fb.depth[k] < 1.0f);
            lit += fb.rgb[3 * k] > 0;
        } else {
            assert_int_equal(fb.rgb[3 * k] | fb.rgb[3 * k + 1] | fb.rgb[3 * k + 2], 0); /* black background */
            assert_true(fb.depth[k] == 1.0f);
        }
    }
    assert_true(lit > st.covered_pixels / 2);
    /* A finer tolerance costs more pieces and draws the same object. */
    framebuffer_t fine;
    engine_stats_t sf;
    render(fx, &fine, &sf, 0.125);
    assert_true(sf.flat_pieces > 2 * st.flat_pieces);
    double rel = fabs((double)sf.covered_pixels - (double)st.covered_pixels) / (double)st.covered_pixels;
    assert_true(rel < 0.01);
    fb_free(&fine);
    fb_free(&fb);
}

static void test_offscreen_and_near(void **state)
{
    (void)state;
    fixture_t fx;
    /* The eye inside the teapot's body: many patches cross the near plane or lie
     * behind; the engine must still produce finite output. */
    view_t inside = {.eye = v3(0.0, 0.0, 1.5), .look_at = v3(0.0, 1.0, 1.5)};
    fixture_setup_ex(&fx, "teapot", 128, 128, &fixture_light, &inside);
    framebuffer_t fb;
    engine_stats_t st;
    render(&fx, &fb, &st, 0.5);
    assert_true(st.near_culled + st.near_splits > 0);
    assert_true(st.culled_pieces > 0);
    assert_true(st.covered_pixels > 0);
    for (size_t k = 0; k < (size_t)128 * 128; k++)
        assert_true(isfinite(fb.depth[k]));
    fb_free(&fb);
    fixture_teardown(&fx);
}

PL_TEST_MAIN(NULL, NULL, test_teapot_coverage_512, test_teapot_lid_cracks_1024, test_teaset_coverage_256,
             test_same_frame_twice, test_stats_and_values, test_offscreen_and_near)
