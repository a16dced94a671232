/* test_shading.c - the shading models of sec. 2.2 (docs/shading.md): the
 * functions on hand-computed cases, Phong with g = 0 as Lambert, the float
 * engine's per-pixel models on the teapot against Gouraud and against the
 * ray caster, and the CLI options. */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pl_test.h"
#include "engine.h"
#include "fixture.h"
#include "runcli.h"
#include "shading.h"

#define EPS 1e-12
#define RUN_TIMEOUT_MS 300000


/* ------------------------------------------------------------ functions */

static const vec3 Z = {0, 0, 1};

static void test_normal_incidence(void **state)
{
    (void)state;
    /* N = L = E = H: N.L = N.H = N.E = E.H = 1. */
    assert_true(fabs(shade_eval_lambert(0.5, Z, Z, Z) - 0.5) < EPS);
    assert_true(fabs(shade_eval_phong(0.5, 0.3, 40, Z, Z, Z) - 0.8) < EPS);
    /* Blinn: D = 1, G = 1, F = F0 = 0.04, N.E = 1: 0.5 + 0.3 * 0.5 * 0.04. */
    assert_true(fabs(shade_eval_blinn(0.5, 0.3, 40, Z, Z, Z) - 0.506) < EPS);
    /* Clamped to 1. */
    assert_true(fabs(shade_eval_phong(1.0, 1.0, 40, Z, Z, Z) - 1.0) < EPS);
    /* The normal's length and sign do not matter (oriented to the eye). */
    assert_true(fabs(shade_eval_phong(0.5, 0.3, 40, v3(0, 0, -7), Z, Z) - 0.8) < EPS);
    assert_true(fabs(shade_eval_blinn(0.5, 0.3, 40, v3(0, 0, -7), Z, v3(0, 0, 3)) - 0.506) < EPS);
}

static void test_oblique(void **state)
{
    (void)state;
    /* L 60 degrees from N, E = N: N.L = 1/2, H 30 degrees from N, N.H = E.H = cos 30. */
    vec3 l = v3(sqrt(3.0) / 2.0, 0, 0.5);
    double c30 = sqrt(3.0) / 2.0;
    assert_true(fabs(shade_eval_lambert(0.8, Z, l, Z) - 0.4) < EPS);
    /* n = 2: cos^2 30 = 3/4. */
    assert_true(fabs(shade_eval_phong(0.4, 0.4, 2, Z, l, Z) - (0.2 + 0.4 * 0.75)) < EPS);
    /* D (n = 2: c^2 = 1/2): (0.5 / (0.75 * -0.5 + 1))^2 = 0.8^2 = 0.64. */
    assert_true(fabs(shade_blinn_d(c30, 2) - 0.64) < EPS);
    /* G = min(1, 2 c30 * 1 / c30 = 2, 2 c30 * 0.5 / c30 = 1) = 1. */
    assert_true(fabs(shade_blinn_g(c30, 1.0, 0.5, c30) - 1.0) < EPS);
    double f = 0.04 + 0.96 * pow(1.0 - c30, 5);
    assert_true(fabs(shade_blinn_f(c30) - f) < EPS);
    assert_true(fabs(shade_eval_blinn(0.4, 0.5, 2, Z, l, Z) - (0.2 + 0.5 * 0.6 * 0.64 * f)) < EPS);
    /* G masking: 2 (N.H)(N.E)/(E.H) below 1. */
    assert_true(fabs(shade_blinn_g(0.9, 0.2, 0.8, 0.6) - 0.6) < EPS);
    /* Fresnel: F0 at normal incidence, 1 at grazing. */
    assert_true(fabs(shade_blinn_f(1.0) - 0.04) < EPS);
    assert_true(fabs(shade_blinn_f(0.0) - 1.0) < EPS);
}

static void test_grazing_and_behind(void **state)
{
    (void)state;
    vec3 x = v3(1, 0, 0);
    /* Light grazing (N.L = 0) and behind (N.L < 0): 0, highlight included. */
    assert_true(shade_eval_lambert(1, Z, x, Z) == 0.0);
    assert_true(shade_eval_phong(0.5, 1, 1, Z, x, Z) == 0.0);
    assert_true(shade_eval_blinn(0.5, 1, 1, Z, x, Z) == 0.0);
    vec3 back = v3(0.3, 0, -1);
    assert_true(shade_eval_lambert(1, Z, back, Z) == 0.0);
    assert_true(shade_eval_phong(0.5, 1, 1, Z, back, Z) == 0.0);
    assert_true(shade_eval_blinn(0.5, 1, 1, Z, back, Z) == 0.0);
    /* Eye grazing (N.E = 0): the specular terms are 0, the diffuse stays. */
    assert_true(fabs(shade_eval_phong(0.5, 1, 1, Z, Z, x) - 0.5) < EPS);
    assert_true(fabs(shade_eval_blinn(0.5, 1, 1, Z, Z, x) - 0.5) < EPS);
    /* L = -E: no halfway vector, no highlight. */
    vec3 e = v3(0.6, 0, 0.8), l = v3(-0.6, 0, -0.8);
    assert_true(shade_eval_phong(0.5, 1, 1, v3(-0.6, 0, 0.8), l, e) == 0.0);
    /* Degenerate vectors: 0. */
    assert_true(shade_eval_phong(0.5, 1, 1, v3(0, 0, 0), Z, Z) == 0.0);
    assert_true(shade_eval_blinn(0.5, 1, 1, v3(NAN, 0, 1), Z, Z) == 0.0);
    assert_true(shade_eval_blinn(0.5, 1, 1, Z, Z, v3(0, 0, 0)) == 0.0);
    assert_true(shade_eval_blinn(0.5, 1, 1, v3(INFINITY, 0, 1), Z, Z) == 0.0);
}

static double frand(unsigned *seed)
{
    *seed = *seed * 1103515245u + 12345u;
    return ((*seed >> 8) & 0xffff) / 32768.0 - 1.0;
}

/* Random directions, some tiny or degenerate: always finite in [0, 1]; Phong
 * with g = 0 is s max(0, N.L) with N oriented to E. */
static void test_sweep_no_nan(void **state)
{
    (void)state;
    unsigned seed = 7;
    for (int k = 0; k < 200000; k++) {
        double sc = k % 97 == 0 ? 1e-200 : 1.0;
        vec3 n = v3_scale(v3(frand(&seed), frand(&seed), frand(&seed)), sc);
        vec3 l = v3(frand(&seed), frand(&seed), frand(&seed));
        vec3 e = k % 53 == 0 ? v3_scale(l, -1.0) : v3(frand(&seed), frand(&seed), frand(&seed));
        double s = (frand(&seed) + 1) / 2, g = (frand(&seed) + 1) / 2, ex = 1 + 500 * (frand(&seed) + 1);
        double a = shade_eval_lambert(s, n, l, e), p = shade_eval_phong(s, g, ex, n, l, e);
        double b = shade_eval_blinn(s, g, ex, n, l, e), p0 = shade_eval_phong(s, 0.0, ex, n, l, e);
        assert_true(a >= 0 && a <= 1 && p >= 0 && p <= 1 && b >= 0 && b <= 1);
        assert_true(p >= a && b >= a);
        assert_true(p0 == a);
        /* Lambert by hand. */
        double ln = v3_len(n), ll = v3_len(l), le = v3_len(e);
        if (ln > 0 && ll > 0 && le > 0) {
            double ne = v3_dot(n, e), nl = v3_dot(n, l) / (ln * ll);
            if (ne < 0)
                nl = -nl;
            assert_true(fabs(a - (nl > 0 ? s * nl : 0.0)) < 1e-12);
        }
    }
}

static void test_names(void **state)
{
    (void)state;
    shade_model_t m;
    assert_int_equal(shade_model_parse("phong", &m), 0);
    assert_int_equal(m, SHADE_PHONG);
    assert_int_equal(shade_model_parse("blinn", &m), 0);
    assert_int_equal(m, SHADE_BLINN);
    assert_int_equal(shade_model_parse("gouraud", &m), 0);
    assert_int_equal(m, SHADE_GOURAUD);
    assert_int_equal(shade_model_parse("Phong", &m), -1);
    assert_string_equal(shade_model_name(SHADE_BLINN), "blinn");
    render_opts_t o;
    render_opts_default(&o);
    assert_int_equal(o.shading, SHADE_GOURAUD);
}

/* ------------------------------------------------------------ engines */

static fixture_t g_fx;

/* PSNR (dB) of RGB over the pixels both cover; *both their count. */
static double psnr(const framebuffer_t *a, const framebuffer_t *b, size_t *both)
{
    double se = 0.0;
    size_t n = 0, np = (size_t)a->width * (size_t)a->height;
    for (size_t k = 0; k < np; k++) {
        if (!a->mask[k] || !b->mask[k])
            continue;
        n++;
        for (int c = 0; c < 3; c++) {
            double d = (double)a->rgb[3 * k + c] - (double)b->rgb[3 * k + c];
            se += d * d;
        }
    }
    *both = n;
    if (n == 0)
        return 0.0;
    double mse = se / (3.0 * (double)n);
    return mse > 0 ? 10.0 * log10(255.0 * 255.0 / mse) : INFINITY;
}

static int max_red(const framebuffer_t *fb)
{
    int m = 0;
    size_t np = (size_t)fb->width * (size_t)fb->height;
    for (size_t k = 0; k < np; k++)
        if (fb->mask[k] && fb->rgb[3 * k] > m)
            m = fb->rgb[3 * k];
    return m;
}

static void render_tol(const engine_t *eng, shade_model_t m, double s, double g, double n, double tol,
                       framebuffer_t *fb)
{
    render_opts_t o;
    fixture_opts(&o, NULL, 0, NULL, NULL);
    if (tol > 0)
        o.flat_tol = tol;
    o.shading = m;
    o.reflectance = s;
    o.gloss = g;
    o.exponent = n;
    engine_stats_t st;
    assert_int_equal(fixture_render_opts(&g_fx, eng, &o, fb, &st), PL_OK);
    size_t np = (size_t)fb->width * (size_t)fb->height;
    for (size_t k = 0; k < np; k++)
        assert_true(isfinite(fb->depth[k]));
}

static void render(const engine_t *eng, shade_model_t m, double s, double g, double n, framebuffer_t *fb)
{
    render_tol(eng, m, s, g, n, 0.0, fb);
}

/* --shading gouraud is today's image, whatever gloss and exponent say. */
static void test_gouraud_unchanged(void **state)
{
    (void)state;
    framebuffer_t a, b;
    render_opts_t o;
    engine_stats_t st;
    fixture_opts(&o, NULL, 0, NULL, NULL);
    assert_int_equal(fixture_render_opts(&g_fx, &engine_float, &o, &a, &st), PL_OK);
    render(&engine_float, SHADE_GOURAUD, 1.0, 0.9, 7.0, &b);
    size_t np = (size_t)a.width * (size_t)a.height;
    assert_memory_equal(a.rgb, b.rgb, np * 3);
    assert_memory_equal(a.mask, b.mask, np);
    assert_memory_equal(a.depth, b.depth, np * sizeof *a.depth);
    fb_free(&a);
    fb_free(&b);
}

/* Phong with g = 0 is Lambert per pixel from interpolated normals: close to
 * Gouraud. At the default tolerance (0.5 px) the difference is concentrated
 * on thin pieces whose normals turn fast (the lid's rim, the knob): 30.5 dB
 * measured; at 0.1 px those pieces are small and it is above 35 dB. */
static void test_phong_g0_close_to_gouraud(void **state)
{
    (void)state;
    static const double tol[2] = {0.0, 0.1}, want[2] = {29.0, 35.0};
    for (int t = 0; t < 2; t++) {
        framebuffer_t a, b;
        render_tol(&engine_float, SHADE_GOURAUD, 1.0, 0.0, 40, tol[t], &a);
        render_tol(&engine_float, SHADE_PHONG, 1.0, 0.0, 40, tol[t], &b);
        size_t both;
        double p = psnr(&a, &b, &both);
        printf("phong g=0 vs gouraud (float, teapot 256x256, tolerance %s): PSNR %.2f dB over %zu pixels\n",
               t ? "0.1" : "0.5", p, both);
        assert_memory_equal(a.mask, b.mask, (size_t)a.width * (size_t)a.height); /* same coverage */
        assert_true(p > want[t]);
        fb_free(&a);
        fb_free(&b);
    }
}

static void test_highlights(void **state)
{
    (void)state;
    framebuffer_t a, p, b;
    render(&engine_float, SHADE_GOURAUD, 0.7, 1.0, 40, &a);
    render(&engine_float, SHADE_PHONG, 0.7, 1.0, 40, &p);
    render(&engine_float, SHADE_BLINN, 0.7, 1.0, 40, &b);
    int ma = max_red(&a), mp = max_red(&p), mb = max_red(&b);
    printf("max red, s = 0.7 g = 1 n = 40: gouraud %d, phong %d, blinn %d\n", ma, mp, mb);
    assert_true(mp > ma + 40);
    assert_true(mb > ma);
    fb_free(&a);
    fb_free(&p);
    fb_free(&b);
}

static void test_raycast_agrees(void **state)
{
    (void)state;
    for (int m = SHADE_PHONG; m <= SHADE_BLINN; m++) {
        framebuffer_t f, r;
        render(&engine_float, (shade_model_t)m, 0.7, 0.8, 40, &f);
        render(&engine_raycast, (shade_model_t)m, 0.7, 0.8, 40, &r);
        size_t both;
        double p = psnr(&f, &r, &both);
        printf("%s float vs raycast (teapot 256x256): PSNR %.2f dB over %zu pixels\n",
               shade_model_name((shade_model_t)m), p, both);
        assert_true(both > 10000);
        assert_true(p > 25.0);
        fb_free(&f);
        fb_free(&r);
    }
}

/* ------------------------------------------------------------ CLI */

#define RUN(r, ...) runcli_capture((r), runcli_cli, (const char *const[]){__VA_ARGS__, NULL}, runcli_tmp, NULL, RUN_TIMEOUT_MS)

static void test_cli(void **state)
{
    (void)state;
    static runcli_result_t r;
    char png[4200];
    runcli_path(png, sizeof png, runcli_tmp, "x.png");
    RUN(&r, "render", "teapot", "--engine", "float", "--size", "64x48", "--shading", "phong", "--gloss", "0.5",
        "--exponent", "40", "-o", "x.png", "-q");
    runcli_expect(&r, 0, NULL);
    runcli_check_png(png, 64, 48);
    RUN(&r, "render", "teapot", "--engine", "raycast", "--size", "32x24", "--shading", "blinn", "--reflectance",
        "0.6", "-o", "x.png", "-q");
    runcli_expect(&r, 0, NULL);
    RUN(&r, "render", "teapot", "--size", "32x24", "--reflectance", "0.5", "-o", "x.png", "-q");
    runcli_expect(&r, 0, NULL); /* rtl takes --reflectance */
    /* engine rtl has the variants as ZB's shader variants (tests/test_zb_shade.c checks them) */
    RUN(&r, "render", "teapot", "--size", "32x24", "--shading", "phong", "-o", "x.png", "-q");
    runcli_expect(&r, 0, NULL);
    runcli_check_png(png, 32, 24);
    RUN(&r, "render", "teapot", "--engine", "rtl", "--size", "32x24", "--shading", "blinn", "-o", "x.png", "-q");
    runcli_expect(&r, 0, NULL);
    runcli_check_png(png, 32, 24);
    /* refused values: exit status (0: 1 or 2) and the message (NULL: any) */
    static const struct {
        const char *opt, *value;
        int status;
        const char *msg;
    } bad[] = {
        {"--shading", "toon", 2, "unknown shading model"},
        {"--gloss", "1.5", 1, "--gloss 1.5: out of range"},
        {"--gloss", "abc", 2, "invalid value 'abc' for --gloss"},
        {"--exponent", "0.5", 1, "--exponent 0.5: out of range"},
        {"--exponent", "1001", 1, "--exponent 1001: out of range"},
        {"--reflectance", "-0.1", 1, "--reflectance -0.1: out of range"},
        {"--reflectance", "nan", 0, NULL},
    };
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        RUN(&r, "render", "teapot", "--engine", "float", bad[k].opt, bad[k].value, "-o", "x.png");
        if (bad[k].status)
            runcli_expect(&r, bad[k].status, bad[k].msg);
        else
            assert_true(r.status == 1 || r.status == 2);
    }
    RUN(&r, "render", "--help");
    runcli_expect(&r, 0, NULL);
    assert_non_null(strstr(r.out, "--shading MODEL"));
}

FIXTURE_CLI_GROUP(g_fx, "teapot", 256, 256)

PL_TEST_MAIN(group_setup, group_teardown, test_normal_incidence, test_oblique, test_grazing_and_behind,
             test_sweep_no_nan, test_names, test_gouraud_unchanged, test_phong_g0_close_to_gouraud, test_highlights,
             test_raycast_agrees, test_cli)
