/* test_raycast.c - the ray-casting ground truth: an analytic square, hits on
 * the true surface, agreement with the float engine, shading, poles,
 * determinism. */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pl_test.h"
#include "bezier.h"
#include "camera.h"
#include "engine.h"
#include "engine_raycast.h"
#include "fixture.h"
#include "scene.h"


typedef struct {
    scene_t scene;
    view_t view;
    camera_t cam;
    screen_scene_t ss;
} setup_t;

static const vec3 test_light = {-0.4, -1.0, 0.9};

/* Scene s (taken over) seen from over's eye/look-at/up when given, else from
 * camera_default_view. */
static void setup_scene(setup_t *su, const scene_t *s, int w, int h, const view_t *over)
{
    memset(su, 0, sizeof *su);
    su->scene = *s;
    su->view.width = w;
    su->view.height = h;
    camera_default_view(&su->scene, &su->view);
    su->view.light = test_light;
    if (over) {
        su->view.eye = over->eye;
        su->view.look_at = over->look_at;
        su->view.up = over->up;
    }
    pl_diag_t d;
    assert_int_equal(camera_init(&su->cam, &su->view, &d), PL_OK);
    assert_int_equal(camera_project_scene(&su->cam, &su->scene, &su->ss, &d), PL_OK);
}

static void setup_builtin(setup_t *su, const char *name, int w, int h, const view_t *over)
{
    scene_t s;
    assert_int_equal(scene_builtin(name, &s), PL_OK);
    setup_scene(su, &s, w, h, over);
}

static void teardown(setup_t *su)
{
    screen_scene_free(&su->ss);
    scene_free(&su->scene);
}

static void render(const setup_t *su, const engine_t *e, const render_opts_t *o, framebuffer_t *fb,
                   engine_stats_t *st)
{
    pl_diag_t d;
    memset(st, 0, sizeof *st);
    assert_int_equal(fb_alloc(fb, su->view.width, su->view.height), PL_OK);
    assert_int_equal(e->render(&su->ss, &su->cam, o, fb, st, &d), PL_OK);
}

static vec3 pixel_ray(const camera_t *c, int i, int j)
{
    double a = ((double)i + 0.5 - c->cx) / c->f, b = ((double)j + 0.5 - c->cy) / c->f;
    return v3_add(c->fwd, v3_sub(v3_scale(c->right, a), v3_scale(c->upv, b)));
}

/* engine_float's 8-bit rounding. */
static uint8_t to8(double v)
{
    if (!(v > 0.0))
        return 0;
    if (v >= 1.0)
        return 255;
    return (uint8_t)lrint(v * 255.0);
}

/* (1) A plane rectangle seen head-on at eye depth 10: its edges fall a quarter
 * pixel from the nearest pixel centres, so the covered set is exact. */
static void test_flat_square(void **state)
{
    (void)state;
    const int W = 64, H = 48;
    /* Screen x edges 20.25 and 41.75 (columns 20..41), y edges 10.75 and 30.25 (rows 11..29). */
    const double X0 = 20.25, X1 = 41.75, Y0 = 10.75, Y1 = 30.25, ze = 10.0;
    view_t over = {.eye = {0, -ze, 0}, .look_at = {0, 0, 0}, .up = {0, 0, 1}};
    /* The camera first, for f; the patch is then placed from it. */
    view_t v = over;
    v.width = W;
    v.height = H;
    v.fov_deg = 40.0;
    v.light = test_light;
    camera_t c;
    pl_diag_t d;
    assert_int_equal(camera_init(&c, &v, &d), PL_OK);
    double xa = (X0 - c.cx) * ze / c.f, xb = (X1 - c.cx) * ze / c.f;
    double za = -(Y1 - c.cy) * ze / c.f, zb = -(Y0 - c.cy) * ze / c.f;
    scene_t s;
    memset(&s, 0, sizeof s);
    s.z_up = 1;
    s.count = 1;
    s.patches = calloc(1, sizeof *s.patches);
    assert_non_null(s.patches);
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            s.patches[0].p[i][j] = v3(xa + (xb - xa) * i / 3.0, 0.0, za + (zb - za) * j / 3.0);
    setup_t su;
    setup_scene(&su, &s, W, H, &over);
    assert_true(fabs(su.cam.f - c.f) < 1e-12);
    render_opts_t o;
    render_opts_default(&o);
    framebuffer_t fb;
    engine_stats_t st;
    render(&su, &engine_raycast, &o, &fb, &st);
    float zs = (float)(1.0 - su.cam.znear / ze);
    for (int j = 0; j < H; j++)
        for (int i = 0; i < W; i++) {
            size_t k = (size_t)j * W + i;
            int in = i >= 20 && i <= 41 && j >= 11 && j <= 29;
            assert_int_equal(fb.mask[k], in);
            if (in)
                assert_true(fabs(fb.depth[k] - zs) <= 1e-7f);
            else
                assert_true(fb.depth[k] == 1.0f);
        }
    assert_int_equal(st.covered_pixels, 22 * 19);
    assert_int_equal(fb_covered(&fb), 22 * 19);
    fb_free(&fb);
    teardown(&su);
}

/* (2) Every hit of the teapot at 128x128 is on the surface and on the ray, and
 * the render drew exactly the cast hits at their depth. */
static void test_hits_on_surface(void **state)
{
    (void)state;
    const int N = 128;
    setup_t su;
    setup_builtin(&su, "teapot", N, N, NULL);
    render_opts_t o;
    render_opts_default(&o);
    framebuffer_t fb;
    engine_stats_t st, bst;
    render(&su, &engine_raycast, &o, &fb, &st);
    memset(&bst, 0, sizeof bst);
    rc_bvh_t *b;
    assert_int_equal(rc_bvh_build(&su.ss, &su.cam, N, N, &bst, &b), PL_OK);
    assert_int_equal(bst.polygons, st.polygons);
    uint64_t hits = 0;
    double worst = 0.0;
    for (int j = 0; j < N; j++)
        for (int i = 0; i < N; i++) {
            size_t pid, k = (size_t)j * N + i;
            double u, v, t;
            int hit = rc_bvh_cast(b, i, j, &pid, &u, &v, &t);
            assert_int_equal(hit, fb.mask[k]);
            if (!hit)
                continue;
            hits++;
            assert_true(pid < su.ss.count);
            assert_true(u >= -1e-9 && u <= 1 + 1e-9 && v >= -1e-9 && v <= 1 + 1e-9);
            vec3 d = pixel_ray(&su.cam, i, j);
            vec3 P = bz_eval_grid((const vec3(*)[4])su.ss.patches[pid].w, u, v);
            vec3 Q = v3_add(su.view.eye, v3_scale(d, t));
            double e = v3_len(v3_sub(P, Q));
            worst = fmax(worst, e);
            assert_true(e <= 1e-7);
            double ze = v3_dot(v3_sub(P, su.view.eye), su.cam.fwd);
            assert_true(ze >= su.cam.znear);
            assert_true(fabs(fb.depth[k] - (1.0 - su.cam.znear / ze)) <= 1e-6);
        }
    printf("# teapot %dx%d: %llu hits, largest |P(u,v) - (o + t d)| = %.3g\n", N, N, (unsigned long long)hits,
           worst);
    assert_int_equal(hits, st.covered_pixels);
    assert_true(hits > (uint64_t)N * N / 20);
    rc_bvh_free(b);
    fb_free(&fb);
    teardown(&su);
}

/* (3) Coverage against the float engine: they differ only where the paper's
 * projection approximation moves a silhouette across a pixel centre. */
static void compare_float(int N, double band)
{
    setup_t su;
    setup_builtin(&su, "teapot", N, N, NULL);
    render_opts_t o;
    render_opts_default(&o);
    framebuffer_t fr, ff;
    engine_stats_t sr, sf;
    render(&su, &engine_raycast, &o, &fr, &sr);
    render(&su, &engine_float, &o, &ff, &sf);
    uint64_t cr = 0, cf = 0, only_r = 0, only_f = 0;
    for (size_t k = 0; k < (size_t)N * N; k++) {
        cr += fr.mask[k];
        cf += ff.mask[k];
        only_r += fr.mask[k] && !ff.mask[k];
        only_f += ff.mask[k] && !fr.mask[k];
    }
    double rel = ((double)cr - (double)cf) / (double)cf, sym = (double)(only_r + only_f) / (double)cf;
    printf("# teapot %dx%d: raycast covers %llu, float %llu (%+.3f%%); raycast only %llu, float only %llu "
           "(%.3f%% of float's)\n",
           N, N, (unsigned long long)cr, (unsigned long long)cf, 100.0 * rel, (unsigned long long)only_r,
           (unsigned long long)only_f, 100.0 * sym);
    assert_true(cf > (uint64_t)N * N / 20);
    assert_true(fabs(rel) < band);
    assert_true(sym < band);
    assert_int_equal(sr.covered_pixels, cr);
    fb_free(&fr);
    fb_free(&ff);
    teardown(&su);
}

static void test_against_float_256(void **state)
{
    (void)state;
    compare_float(256, 0.01);
}

/* (4) Sampled pixels are shaded with shade_lambert at the true normal. */
static void test_shading(void **state)
{
    (void)state;
    const int N = 160;
    setup_t su;
    setup_builtin(&su, "teapot", N, N, NULL);
    render_opts_t o;
    render_opts_default(&o);
    o.reflectance = 0.9;
    o.colour = v3(0.8, 0.5, 0.3);
    framebuffer_t fb;
    engine_stats_t st, bst;
    render(&su, &engine_raycast, &o, &fb, &st);
    memset(&bst, 0, sizeof bst);
    rc_bvh_t *b;
    assert_int_equal(rc_bvh_build(&su.ss, &su.cam, N, N, &bst, &b), PL_OK);
    int checked = 0, lit = 0;
    for (size_t k = 0; k < (size_t)N * N; k += 37) {
        int i = (int)(k % N), j = (int)(k / N);
        size_t pid;
        double u, v, t;
        if (!rc_bvh_cast(b, i, j, &pid, &u, &v, &t))
            continue;
        const vec3(*w)[4] = (const vec3(*)[4])su.ss.patches[pid].w;
        u = fmin(fmax(u, 0.0), 1.0);
        v = fmin(fmax(v, 0.0), 1.0);
        vec3 pu, pv;
        bz_deriv_grid(w, u, v, &pu, &pv);
        vec3 n = v3_cross(pu, pv);
        if (!(v3_len(n) > 1e-6))
            continue; /* a pole: covered by test_pole */
        double in = shade_lambert(&su.cam, &o, n, bz_eval_grid(w, u, v));
        assert_int_equal(fb.rgb[3 * k + 0], to8(in * o.colour.x));
        assert_int_equal(fb.rgb[3 * k + 1], to8(in * o.colour.y));
        assert_int_equal(fb.rgb[3 * k + 2], to8(in * o.colour.z));
        checked++;
        lit += in > 0.0;
    }
    printf("# shading: %d sampled hits match shade_lambert, %d of them lit\n", checked, lit);
    assert_true(checked > 50);
    assert_true(lit > checked / 3);
    /* Background stays black at depth 1. */
    for (size_t k = 0; k < (size_t)N * N; k++)
        if (!fb.mask[k])
            assert_true(fb.rgb[3 * k] == 0 && fb.rgb[3 * k + 1] == 0 && fb.rgb[3 * k + 2] == 0 &&
                        fb.depth[k] == 1.0f);
    rc_bvh_free(b);
    fb_free(&fb);
    teardown(&su);
}

/* The lid's knob ends in a pole (a collapsed patch edge, Pu x Pv = 0). Seen
 * from straight above with an odd image, the centre pixel's ray passes through
 * it: it is covered, lit as the upward normal, and nothing is NaN. */
static void test_pole(void **state)
{
    (void)state;
    const int N = 65;
    view_t over = {.eye = {0, 0, 12}, .look_at = {0, 0, 0}, .up = {0, 1, 0}};
    setup_t su;
    setup_builtin(&su, "teapot", N, N, &over);
    render_opts_t o;
    render_opts_default(&o);
    framebuffer_t fb;
    engine_stats_t st;
    render(&su, &engine_raycast, &o, &fb, &st);
    for (size_t k = 0; k < (size_t)N * N; k++)
        assert_true(isfinite(fb.depth[k]) && fb.depth[k] >= 0.0f && fb.depth[k] <= 1.0f);
    size_t k = (size_t)(N / 2) * N + N / 2;
    assert_int_equal(fb.mask[k], 1);
    double in = shade_lambert(&su.cam, &o, v3(0, 0, 1), v3(0, 0, 0));
    assert_true(in > 0.5);
    for (int c = 0; c < 3; c++) {
        double want = in * (c == 0 ? o.colour.x : c == 1 ? o.colour.y : o.colour.z);
        assert_true(abs((int)fb.rgb[3 * k + c] - (int)to8(want)) <= 1);
    }
    fb_free(&fb);
    teardown(&su);
}

/* (5) The same frame twice: identical buffers and counters. */
static void test_determinism(void **state)
{
    (void)state;
    const int N = 200;
    setup_t su;
    setup_builtin(&su, "teacup", N, N, NULL);
    render_opts_t o;
    render_opts_default(&o);
    fixture_progress_t pg = {0};
    o.progress = fixture_on_progress;
    o.progress_ctx = &pg;
    framebuffer_t a, b;
    engine_stats_t sa, sb;
    render(&su, &engine_raycast, &o, &a, &sa);
    assert_int_equal(pg.last, N);
    assert_true(pg.calls >= 1 && pg.calls <= 101);
    pg = (fixture_progress_t){0};
    render(&su, &engine_raycast, &o, &b, &sb);
    size_t n = (size_t)N * N;
    assert_memory_equal(a.rgb, b.rgb, n * 3);
    assert_memory_equal(a.mask, b.mask, n);
    assert_memory_equal(a.depth, b.depth, n * sizeof *a.depth);
    sa.time_ns = sb.time_ns = 0;
    assert_memory_equal(&sa, &sb, sizeof sa);
    /* Counter invariants. */
    assert_int_equal(sa.patches, su.ss.count);
    assert_int_equal(sa.polygons, sa.flat_pieces);
    assert_int_equal(sa.polygons + sa.culled_pieces, sa.splits + sa.patches);
    assert_true(sa.pixels_written >= sa.covered_pixels);
    assert_true(sa.span_pixels >= sa.pixels_written);
    assert_true(sa.covered_pixels > 0);
    fb_free(&a);
    fb_free(&b);
    teardown(&su);
}

/* A scene wholly behind the eye draws nothing and is not an error. */
static void test_empty(void **state)
{
    (void)state;
    view_t over = {.eye = {0, 10, 1}, .look_at = {0, 20, 1}, .up = {0, 0, 1}};
    setup_t su;
    setup_builtin(&su, "teapot", 32, 32, &over);
    render_opts_t o;
    render_opts_default(&o);
    framebuffer_t fb;
    engine_stats_t st;
    render(&su, &engine_raycast, &o, &fb, &st);
    assert_int_equal(fb_covered(&fb), 0);
    assert_int_equal(st.covered_pixels, 0);
    fb_free(&fb);
    teardown(&su);
}

PL_TEST_MAIN(NULL, NULL, test_flat_square, test_hits_on_surface, test_against_float_256, test_shading, test_pole,
             test_determinism, test_empty)
