/* test_camera.c - camera maths against hand-computed projections, view
 * validation, and the host's near-plane handling. */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "pl_test.h"
#include "camera.h"

static view_t simple_view(void)
{
    /* Eye on -y looking at the origin, z up, 90 degree vertical fov, 200x100:
     * f = 50 px, the optical axis at (100, 50), znear = 0.01 * 10 = 0.1. */
    view_t v = {0};
    v.eye = v3(0, -10, 0);
    v.look_at = v3(0, 0, 0);
    v.up = v3(0, 0, 1);
    v.fov_deg = 90.0;
    v.width = 200;
    v.height = 100;
    v.light = v3(0, -1, 0);
    return v;
}

static void test_hand_projection(void **state)
{
    (void)state;
    camera_t c;
    view_t v = simple_view();
    assert_int_equal(camera_init(&c, &v, NULL), PL_OK);
    assert_float_equal(c.f, 50.0, 1e-12);
    assert_float_equal(c.znear, 0.1, 1e-12);
    struct { vec3 w; double sx, sy, sz; } cases[] = {
        {{0, 0, 0}, 100.0, 50.0, 1.0 - 0.1 / 10.0},
        {{1, 0, 2}, 105.0, 40.0, 1.0 - 0.1 / 10.0},     /* +x right, +z up -> smaller y */
        {{-2, -5, -1}, 80.0, 60.0, 1.0 - 0.1 / 5.0},    /* nearer: larger offsets */
        {{10, 0, 5}, 150.0, 25.0, 0.99},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        vec3 s = camera_eye_to_screen(&c, camera_to_eye(&c, cases[k].w));
        assert_float_equal(s.x, cases[k].sx, 1e-9);
        assert_float_equal(s.y, cases[k].sy, 1e-9);
        assert_float_equal(s.z, cases[k].sz, 1e-12);
    }
}

static void test_pixel_centre_ray(void **state)
{
    (void)state;
    /* The ray of pixel (i, j) passes through its centre (i + 0.5, j + 0.5): a world
     * point built along that ray by hand projects back onto the centre. */
    camera_t c;
    view_t v = simple_view();
    v.width = 7;
    v.height = 5;
    v.fov_deg = 60.0;
    assert_int_equal(camera_init(&c, &v, NULL), PL_OK);
    double f = 2.5 / tan(30.0 * 3.14159265358979323846 / 180.0);
    for (int j = 0; j < 5; j++)
        for (int i = 0; i < 7; i++) {
            double xe = (i + 0.5 - 3.5) / f, ye = -(j + 0.5 - 2.5) / f; /* at ze = 1 */
            double t = 3.0;
            vec3 w = v3(xe * t, -10.0 + t, ye * t); /* right = +x, fwd = +y, up = +z */
            vec3 s = camera_eye_to_screen(&c, camera_to_eye(&c, w));
            assert_float_equal(s.x, i + 0.5, 1e-9);
            assert_float_equal(s.y, j + 0.5, 1e-9);
        }
}

static void test_depth_monotone(void **state)
{
    (void)state;
    camera_t c;
    view_t v = simple_view();
    assert_int_equal(camera_init(&c, &v, NULL), PL_OK);
    double prev = -1.0;
    const double ze[] = {0.125, 0.1875, 0.25, 0.5, 1.0, 3.0, 10.0, 100.0, 1e4, 1e6};
    for (size_t k = 0; k < sizeof ze / sizeof ze[0]; k++) {
        vec3 s = camera_eye_to_screen(&c, camera_to_eye(&c, v3(0, -10.0 + ze[k], 0)));
        assert_true(s.z > prev);
        assert_true(s.z >= 0.0 && s.z < 1.0);
        prev = s.z;
    }
}

static void test_view_validation(void **state)
{
    (void)state;
    camera_t c;
    pl_diag_t d;
    view_t v = simple_view();
    v.fov_deg = 0.0;
    assert_int_equal(camera_init(&c, &v, &d), PL_ERR_RANGE);
    v.fov_deg = 180.0;
    assert_int_equal(camera_init(&c, &v, &d), PL_ERR_RANGE);
    v.fov_deg = NAN;
    assert_int_equal(camera_init(&c, &v, &d), PL_ERR_RANGE);
    v = simple_view();
    v.width = VIEW_MAX_SIZE + 1;
    assert_int_equal(camera_init(&c, &v, &d), PL_ERR_RANGE);
    v = simple_view();
    v.eye = v.look_at;
    assert_int_equal(camera_init(&c, &v, &d), PL_ERR_CAMERA);
    assert_non_null(strstr(d.msg, "coincide"));
    v = simple_view();
    v.up = v3(0, 2, 0); /* parallel to the view direction */
    assert_int_equal(camera_init(&c, &v, &d), PL_ERR_CAMERA);
    assert_non_null(strstr(d.msg, "parallel"));
    v = simple_view();
    v.light = v3(0, 0, 0);
    assert_int_equal(camera_init(&c, &v, &d), PL_ERR_CAMERA);
    v = simple_view();
    v.eye = v3(INFINITY, 0, 0);
    assert_int_equal(camera_init(&c, &v, &d), PL_ERR_RANGE);
    v = simple_view();
    v.eye = v3(2e6, 0, 0);
    assert_int_equal(camera_init(&c, &v, &d), PL_ERR_RANGE);
}

static void plane_patch(patch_t *p, double y0, double y1)
{
    /* A flat patch in x-z spanning eye depths y0..y1 along v. */
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            p->p[i][j] = v3(-1.0 + 2.0 * i / 3.0, y0 + (y1 - y0) * j / 3.0, 0.3 * (i - 1.5) * (j - 1.5));
}

static void test_near_plane(void **state)
{
    (void)state;
    camera_t c;
    view_t v = simple_view();
    assert_int_equal(camera_init(&c, &v, NULL), PL_OK);
    patch_t ps[3];
    /* Crosses the near plane (eye at y = -10, znear 0.1); its first row lies in the
     * eye plane itself and would divide by zero if it reached the projection. */
    plane_patch(&ps[0], -10.0, -5.0);
    plane_patch(&ps[1], -20.0, -10.5); /* wholly behind the eye */
    plane_patch(&ps[2], -5.0, 5.0);    /* wholly in front */
    scene_t s = {.name = "near", .count = 3, .patches = ps};
    screen_scene_t ss;
    assert_int_equal(camera_project_scene(&c, &s, &ss, NULL), PL_OK);
    assert_true(ss.near_splits > 0);
    assert_true(ss.near_culled >= 1);
    assert_true(ss.count >= 2);
    for (size_t k = 0; k < ss.count; k++)
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) {
                vec3 e = camera_to_eye(&c, ss.patches[k].w[i][j]);
                vec3 p = ss.patches[k].s[i][j];
                assert_true(e.z >= c.znear);
                assert_true(isfinite(p.x) && isfinite(p.y) && isfinite(p.z));
                assert_true(p.z >= 0.0 && p.z < 1.0);
            }
    screen_scene_free(&ss);
}

static void test_default_view(void **state)
{
    (void)state;
    scene_t s;
    assert_int_equal(scene_builtin("teapot", &s), PL_OK);
    view_t v = {0};
    v.width = v.height = 256;
    camera_default_view(&s, &v);
    v.light = v3(0, 0, 1);
    camera_t c;
    assert_int_equal(camera_init(&c, &v, NULL), PL_OK);
    /* Front, a little above, spout (+x) to the right, lid (+z) on top. */
    vec3 spout = camera_eye_to_screen(&c, camera_to_eye(&c, v3(3.4, 0, 2.4)));
    vec3 handle = camera_eye_to_screen(&c, camera_to_eye(&c, v3(-2.9, 0, 1.8)));
    vec3 lid = camera_eye_to_screen(&c, camera_to_eye(&c, v3(0, 0, 3.15)));
    vec3 base = camera_eye_to_screen(&c, camera_to_eye(&c, v3(0, 0, 0)));
    assert_true(spout.x > handle.x);
    assert_true(lid.y < base.y);
    assert_true(v.eye.z > v.look_at.z);
    /* The whole control hull is in frame. */
    for (size_t k = 0; k < s.count; k++)
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) {
                vec3 p = camera_eye_to_screen(&c, camera_to_eye(&c, s.patches[k].p[i][j]));
                assert_true(p.x > 0 && p.x < 256 && p.y > 0 && p.y < 256);
            }
    scene_free(&s);
}

PL_TEST_MAIN(NULL, NULL, test_hand_projection, test_pixel_centre_ray, test_depth_monotone, test_view_validation,
             test_near_plane, test_default_view)
