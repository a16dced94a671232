/* test_synth.c - synthetic scenes (synth.h) and their "random:N[:SEED]" names. */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pl_test.h"
#include "camera.h"
#include "engine.h"
#include "scene.h"
#include "synth.h"

/* The bound synth.c promises: centre 1 + half diagonal + bump, side <= 1.5. */
#define SYNTH_COORD_BOUND 2.5

static void test_deterministic(void **state)
{
    (void)state;
    scene_t a, b, c;
    assert_int_equal(scene_synthetic(500, 42, &a), 0);
    assert_int_equal(scene_synthetic(500, 42, &b), 0);
    assert_int_equal(scene_synthetic(500, 43, &c), 0);
    assert_int_equal(a.count, 500);
    assert_int_equal(b.count, 500);
    assert_memory_equal(a.patches, b.patches, 500 * sizeof *a.patches);
    assert_string_equal(a.name, b.name);
    assert_true(memcmp(a.patches, c.patches, 500 * sizeof *a.patches) != 0);
    /* no two patches of one scene alike */
    assert_true(memcmp(&a.patches[0], &a.patches[1], sizeof a.patches[0]) != 0);
    scene_free(&a);
    scene_free(&b);
    scene_free(&c);
    /* seed 0 and the largest seed work too, and differ */
    assert_int_equal(scene_synthetic(3, 0, &a), 0);
    assert_int_equal(scene_synthetic(3, UINT64_MAX, &b), 0);
    assert_true(memcmp(a.patches, b.patches, 3 * sizeof *a.patches) != 0);
    assert_string_equal(b.name, "random-3-18446744073709551615");
    scene_free(&a);
    scene_free(&b);
}

static void test_counts_and_fields(void **state)
{
    (void)state;
    static const size_t ns[] = {1, 2, 10, 1000, 20000};
    for (size_t k = 0; k < sizeof ns / sizeof ns[0]; k++) {
        scene_t s;
        assert_int_equal(scene_synthetic(ns[k], 7, &s), 0);
        assert_int_equal(s.count, ns[k]);
        assert_non_null(s.patches);
        assert_int_equal(s.z_up, 0);
        char want[64];
        snprintf(want, sizeof want, "random-%zu-7", ns[k]);
        assert_string_equal(s.name, want);
        scene_free(&s);
    }
    scene_t s;
    assert_int_equal(scene_synthetic(0, 1, &s), PL_ERR_RANGE);
    assert_int_equal(s.count, 0);
    assert_null(s.patches);
    assert_int_equal(scene_synthetic((size_t)SCENE_MAX_PATCHES + 1, 1, &s), PL_ERR_RANGE);
    assert_int_equal(scene_synthetic(1, 1, NULL), PL_ERR_USAGE);
}

/* Finite, bounded, and sized ~ 1/sqrt(n): the mean corner-quad area times n
 * is the same for every n (within sampling noise). */
static void test_bounds_and_size(void **state)
{
    (void)state;
    static const size_t ns[] = {1, 10, 100, 10000};
    double total[4];
    for (size_t k = 0; k < 4; k++) {
        scene_t s;
        assert_int_equal(scene_synthetic(ns[k], 3, &s), 0);
        double area = 0.0;
        for (size_t q = 0; q < s.count; q++) {
            const patch_t *p = &s.patches[q];
            for (int i = 0; i < 4; i++)
                for (int j = 0; j < 4; j++) {
                    const double c[3] = {p->p[i][j].x, p->p[i][j].y, p->p[i][j].z};
                    for (int a = 0; a < 3; a++) {
                        assert_true(isfinite(c[a]));
                        assert_true(fabs(c[a]) <= SYNTH_COORD_BOUND);
                        assert_true(fabs(c[a]) <= SCENE_MAX_COORD);
                    }
                }
            vec3 d1 = v3_sub(p->p[3][3], p->p[0][0]), d2 = v3_sub(p->p[0][3], p->p[3][0]);
            area += 0.5 * v3_len(v3_cross(d1, d2));
        }
        total[k] = area;
        scene_free(&s);
    }
    for (size_t k = 1; k < 4; k++) {
        double r = total[k] / total[0];
        assert_true(r > 0.7 && r < 1.4);
    }
}

static void test_load_names(void **state)
{
    (void)state;
    scene_t a, b;
    pl_diag_t d;
    memset(&d, 0, sizeof d);
    assert_int_equal(scene_load("random:100:7", &a, &d), 0);
    assert_int_equal(scene_synthetic(100, 7, &b), 0);
    assert_int_equal(a.count, 100);
    assert_string_equal(a.name, "random-100-7");
    assert_memory_equal(a.patches, b.patches, 100 * sizeof *a.patches);
    scene_free(&a);
    scene_free(&b);
    /* the default seed is 1 */
    assert_int_equal(scene_load("random:5", &a, &d), 0);
    assert_int_equal(scene_synthetic(5, 1, &b), 0);
    assert_string_equal(a.name, "random-5-1");
    assert_memory_equal(a.patches, b.patches, 5 * sizeof *a.patches);
    scene_free(&a);
    scene_free(&b);
    assert_int_equal(scene_load("random:1:18446744073709551615", &a, &d), 0);
    scene_free(&a);
    assert_int_equal(scene_load("random:1:0", &a, &d), 0);
    scene_free(&a);
}

static void test_load_bad_names(void **state)
{
    (void)state;
    static const struct {
        const char *name;
        int rc;
    } bad[] = {
        {"random:", PL_ERR_PARSE},
        {"random:0", PL_ERR_RANGE},
        {"random:x", PL_ERR_PARSE},
        {"random:10:y", PL_ERR_PARSE},
        {"random:2000000", PL_ERR_RANGE},
        {"random:1000001", PL_ERR_RANGE},
        {"random:99999999999999999999999", PL_ERR_RANGE},
        {"random:99999999999999999999999x", PL_ERR_PARSE},
        {"random:+5", PL_ERR_PARSE},
        {"random:-5", PL_ERR_PARSE},
        {"random: 5", PL_ERR_PARSE},
        {"random:5 ", PL_ERR_PARSE},
        {"random:5:", PL_ERR_PARSE},
        {"random:5:1:2", PL_ERR_PARSE},
        {"random:5:-1", PL_ERR_PARSE},
        {"random:5:18446744073709551616", PL_ERR_RANGE},
        {"random::5", PL_ERR_PARSE},
        {"random:1e3", PL_ERR_PARSE},
    };
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        scene_t s;
        pl_diag_t d;
        memset(&d, 0, sizeof d);
        int rc = scene_load(bad[k].name, &s, &d);
        if (rc != bad[k].rc)
            print_error("%s: got %d, want %d (%s)\n", bad[k].name, rc, bad[k].rc, d.msg);
        assert_int_equal(rc, bad[k].rc);
        assert_int_equal(s.count, 0);
        assert_null(s.patches);
        /* the diag names the scene argument (as its file) and says what is wrong */
        assert_string_equal(d.file, bad[k].name);
        if (bad[k].rc == PL_ERR_PARSE)
            assert_non_null(strstr(d.msg, "expected random:N or random:N:SEED"));
        else
            assert_non_null(strstr(d.msg, "out of range"));
    }
}

/* The default view frames the scene: every control point in front of the eye
 * and inside the frame. */
static void test_default_view_frames(void **state)
{
    (void)state;
    static const size_t ns[] = {1, 10, 1000, 100000};
    static const int sizes[][2] = {{512, 512}, {640, 360}, {200, 700}};
    for (size_t k = 0; k < sizeof ns / sizeof ns[0]; k++) {
        scene_t s;
        assert_int_equal(scene_synthetic(ns[k], 11, &s), 0);
        for (size_t z = 0; z < sizeof sizes / sizeof sizes[0]; z++) {
            view_t v;
            memset(&v, 0, sizeof v);
            v.width = sizes[z][0];
            v.height = sizes[z][1];
            camera_default_view(&s, &v);
            camera_t cam;
            pl_diag_t d;
            assert_int_equal(camera_init(&cam, &v, &d), 0);
            for (size_t q = 0; q < s.count; q++)
                for (int i = 0; i < 4; i++)
                    for (int j = 0; j < 4; j++) {
                        vec3 e = camera_to_eye(&cam, s.patches[q].p[i][j]);
                        assert_true(e.z >= cam.znear);
                        vec3 p = camera_eye_to_screen(&cam, e);
                        assert_true(p.x >= 0.0 && p.x <= v.width);
                        assert_true(p.y >= 0.0 && p.y <= v.height);
                    }
        }
        scene_free(&s);
    }
}

/* Both engines render a synthetic scene, and the covered area stays within a
 * small factor as n grows (the size scaling's purpose). */
static void test_renders(void **state)
{
    (void)state;
    static const size_t ns[] = {10, 1000};
    uint64_t cov[2][2];
    for (size_t k = 0; k < 2; k++) {
        scene_t s;
        assert_int_equal(scene_synthetic(ns[k], 1, &s), 0);
        view_t v;
        memset(&v, 0, sizeof v);
        v.width = v.height = 128;
        camera_default_view(&s, &v);
        camera_t cam;
        screen_scene_t ss;
        pl_diag_t d;
        assert_int_equal(camera_init(&cam, &v, &d), 0);
        assert_int_equal(camera_project_scene(&cam, &s, &ss, &d), 0);
        framebuffer_t fb;
        assert_int_equal(fb_alloc(&fb, 128, 128), 0);
        render_opts_t o;
        render_opts_default(&o);
        const engine_t *eng[2] = {&engine_rtl, &engine_float};
        for (int e = 0; e < 2; e++) {
            engine_stats_t st;
            memset(&st, 0, sizeof st);
            fb_clear(&fb);
            int rc = eng[e]->render(&ss, &cam, &o, &fb, &st, &d);
            if (rc)
                print_error("%s: %s\n", eng[e]->name, d.msg);
            assert_int_equal(rc, 0);
            cov[k][e] = st.covered_pixels;
            assert_true(cov[k][e] > 128 * 128 / 50);
        }
        fb_free(&fb);
        screen_scene_free(&ss);
        scene_free(&s);
    }
    for (int e = 0; e < 2; e++) {
        double r = (double)cov[1][e] / (double)cov[0][e];
        assert_true(r > 1.0 / 3.0 && r < 3.0);
    }
}

PL_TEST_MAIN(NULL, NULL, test_deterministic, test_counts_and_fields, test_bounds_and_size, test_load_names,
             test_load_bad_names, test_default_view_frames, test_renders)
