/* test_compare.c - the comparison (src/prof/compare.h): each metric's definition
 * on two hand-made frames, rtl against float on the teapot, an engine against
 * itself, degraded hardware, the JSON, the heat map, and `patchline compare`. */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <json-c/json.h>
#include <sys/wait.h>
#include <unistd.h>

#include "pl_test.h"
#include "compare.h"
#include "fixture.h"
#include "hwcfg.h"
#include "image.h"
#include "runcli.h"

static char g_tmp[64];

static void tmp_path(char *buf, size_t n, const char *name) { runcli_path(buf, n, g_tmp, name); }

static void run(const char *scene, int size, const engine_t *eng, const engine_t *ref, const rtl_config_t *hw,
                compare_result_t *r, const char *heat)
{
    compare_opts_t o = {eng, ref, hw, hw ? hw->su_flatness_px : 0.5, NULL, VIS_ZBUFFER, 1.0};
    fixture_compare(scene, size, size, NULL, &o, r, heat);
}

/* ---- two hand-made frames, so every pixel metric has a known value ----
 * The reference: the square [20, 44) x [20, 44) at depth 0.5, grey 100. The
 * engine: the same, but without (30, 30) (a crack, interior) and (20, 20) (a
 * corner: silhouette, 2 neighbours, no crack), with (44, 30) (silhouette) and
 * (5, 5) (interior), depth 0.51 at (25, 25) and red +10 at (26, 26). */
static void square(framebuffer_t *fb)
{
    for (int y = 20; y < 44; y++)
        for (int x = 20; x < 44; x++) {
            size_t k = (size_t)y * (size_t)fb->width + (size_t)x;
            fb->mask[k] = 1;
            fb->depth[k] = 0.5f;
            memset(fb->rgb + 3 * k, 100, 3);
        }
}

static void set_px(framebuffer_t *fb, int x, int y, int on)
{
    size_t k = (size_t)y * (size_t)fb->width + (size_t)x;
    fb->mask[k] = (uint8_t)on;
    fb->depth[k] = on ? 0.5f : 1.0f;
    memset(fb->rgb + 3 * k, on ? 100 : 0, 3);
}

static int fake_ref(const screen_scene_t *ss, const camera_t *cam, const render_opts_t *o, framebuffer_t *fb,
                    engine_stats_t *st, pl_diag_t *d)
{
    (void)ss, (void)cam, (void)o, (void)st, (void)d;
    square(fb);
    return PL_OK;
}

static int fake_eng(const screen_scene_t *ss, const camera_t *cam, const render_opts_t *o, framebuffer_t *fb,
                    engine_stats_t *st, pl_diag_t *d)
{
    (void)ss, (void)cam, (void)o, (void)st, (void)d;
    square(fb);
    set_px(fb, 30, 30, 0);
    set_px(fb, 20, 20, 0);
    set_px(fb, 44, 30, 1);
    set_px(fb, 5, 5, 1);
    fb->depth[25 * fb->width + 25] = 0.51f;
    fb->rgb[3 * (26 * fb->width + 26)] += 10;
    return PL_OK;
}

static const engine_t fake_engine = {"fake", "test frame", 0, fake_eng};
static const engine_t fake_reference = {"fake-ref", "test frame", 0, fake_ref};

static void heat_px(const uint8_t *px, int w, int x, int y, int r, int g, int b)
{
    const uint8_t *p = px + 3 * ((size_t)y * (size_t)w + (size_t)x);
    if (p[0] != r || p[1] != g || p[2] != b)
        fail_msg("heat map (%d, %d) is %d,%d,%d, expected %d,%d,%d", x, y, p[0], p[1], p[2], r, g, b);
}

static void test_metric_definitions(void **state)
{
    (void)state;
    char heat[4200];
    tmp_path(heat, sizeof heat, "fake_heat.png");
    compare_result_t r;
    run("teapot", 64, &fake_engine, &fake_reference, NULL, &r, heat);
    assert_int_equal(r.ref_covered_pixels, 576);
    assert_int_equal(r.covered_pixels, 576);
    assert_int_equal(r.mismatch_pixels, 4);
    assert_int_equal(r.mismatch_silhouette, 2);
    assert_int_equal(r.mismatch_interior, 2);
    assert_int_equal(r.crack_pixels, 1);
    assert_int_equal(r.max_abs_diff, 10);
    assert_true(fabs(r.depth_err_max - 0.01) < 1e-6);
    assert_true(fabs(r.depth_err_mean - r.depth_err_max / 574.0) < 1e-9);
    double psnr = 10.0 * log10(255.0 * 255.0 / (100.0 / (3.0 * 574.0)));
    assert_true(fabs(r.psnr_db - psnr) < 1e-9);
    assert_true(r.seconds > 0.0);
    /* Not rtl: no hardware, no bound. */
    assert_false(r.rtl.ext.filled);
    assert_true(r.vertex_err_bound_px == 0.0 && r.vertex_err_bound_z == 0.0);

    int w, h;
    void *px;
    assert_int_equal(image_read_png(heat, 3, &w, &h, &px, NULL), PL_OK);
    assert_int_equal(w, 64);
    assert_int_equal(h, 64);
    heat_px(px, w, 0, 0, 0, 0, 0);       /* both empty */
    heat_px(px, w, 22, 22, 64, 64, 64);  /* agree */
    heat_px(px, w, 44, 30, 0, 200, 0);   /* engine only */
    heat_px(px, w, 5, 5, 0, 200, 0);
    heat_px(px, w, 20, 20, 255, 0, 255); /* reference only */
    heat_px(px, w, 30, 30, 255, 0, 0);   /* crack */
    const uint8_t *p = (const uint8_t *)px + 3 * (25 * 64 + 25); /* depth error: yellow */
    assert_true(p[0] >= 96 && p[0] == p[1] && p[2] == 0);
    p = (const uint8_t *)px + 3 * (26 * 64 + 26); /* shading: blue */
    assert_true(p[0] == 0 && p[1] == 0 && p[2] >= 96);
    free(px);
}

/* ---- real engines ---- */

static void test_rtl_vs_float(void **state)
{
    (void)state;
    compare_result_t r;
    run("teapot", 256, &engine_rtl, &engine_float, NULL, &r, NULL);
    print_message("# rtl vs float: covered %llu, mismatch %llu (%llu silhouette), cracks %llu, psnr %.2f\n",
                  (unsigned long long)r.covered_pixels, (unsigned long long)r.mismatch_pixels,
                  (unsigned long long)r.mismatch_silhouette, (unsigned long long)r.crack_pixels, r.psnr_db);
    assert_true(r.covered_pixels > 10000);
    assert_true(r.mismatch_pixels * 1000 <= r.covered_pixels);
    assert_int_equal(r.crack_pixels, 0);
    assert_true(r.rtl.ext.filled);
    assert_true(r.rtl.hw.cycles_total > 0);
}

/* The acceptance bounds at the default design, teapot 512x512. */
static void test_teapot_512_defaults(void **state)
{
    (void)state;
    compare_result_t r;
    run("teapot", 512, &engine_rtl, &engine_float, NULL, &r, NULL);
    print_message("# teapot 512 rtl vs float: covered %llu, mismatch %llu, cracks %llu, quant err %.4f px (bound %.4f)\n",
                  (unsigned long long)r.covered_pixels, (unsigned long long)r.mismatch_pixels,
                  (unsigned long long)r.crack_pixels, r.quant_err_max_px, r.vertex_err_bound_px);
    assert_true(r.mismatch_pixels * 1000 <= r.covered_pixels); /* at most 0.1% */
    assert_int_equal(r.crack_pixels, 0);
    assert_true(r.quant_err_max_px <= r.vertex_err_bound_px);
    assert_true(r.quant_err_max_px > 0.0);

    /* Against the ground truth: no cracks either; what differs is silhouette. */
    compare_result_t g;
    run("teapot", 512, &engine_rtl, &engine_raycast, NULL, &g, NULL);
    print_message("# teapot 512 rtl vs raycast: mismatch %llu (%llu interior), cracks %llu, projection %.3f px\n",
                  (unsigned long long)g.mismatch_pixels, (unsigned long long)g.mismatch_interior,
                  (unsigned long long)g.crack_pixels, g.proj_err_max_px);
    assert_int_equal(g.crack_pixels, 0);
    assert_int_equal(g.mismatch_interior, 0);

    /* float and raycast agree in coverage within the projection approximation's
     * measured effect: every mismatched pixel lies at a silhouette, and there are
     * no more of them than the silhouette pixels within the measured projection
     * error plus the tolerance (one per silhouette pixel per pixel of error). */
    compare_result_t fr;
    run("teapot", 512, &engine_float, &engine_raycast, NULL, &fr, NULL);
    framebuffer_t fb;
    engine_stats_t st;
    fixture_t fx;
    fixture_setup(&fx, "teapot", 512, 512);
    fixture_render(&fx, &engine_raycast, NULL, 0, NULL, NULL, &fb, &st);
    uint64_t edge = 0;
    for (int y = 1; y < 511; y++)
        for (int x = 1; x < 511; x++) {
            size_t k = (size_t)y * 512 + (size_t)x;
            edge += fb.mask[k] && (!fb.mask[k - 1] || !fb.mask[k + 1] || !fb.mask[k - 512] || !fb.mask[k + 512]);
        }
    double allowed = (double)edge * (fr.proj_err_max_px + 0.5);
    print_message("# float vs raycast: mismatch %llu (%llu interior), silhouette pixels %llu, projection %.3f px, "
                  "allowed %.0f\n",
                  (unsigned long long)fr.mismatch_pixels, (unsigned long long)fr.mismatch_interior,
                  (unsigned long long)edge, fr.proj_err_max_px, allowed);
    assert_int_equal(fr.mismatch_interior, 0);
    assert_true(fr.proj_err_max_px > 0.0);
    assert_true((double)fr.mismatch_pixels <= allowed);
    fb_free(&fb);
    fixture_teardown(&fx);
}

static void test_self(void **state)
{
    (void)state;
    char heat[4200], json[4200];
    tmp_path(heat, sizeof heat, "self_heat.png");
    tmp_path(json, sizeof json, "self.json");
    compare_result_t r;
    run("teapot", 128, &engine_float, &engine_float, NULL, &r, heat);
    assert_true(r.covered_pixels > 1000);
    assert_int_equal(r.covered_pixels, r.ref_covered_pixels);
    assert_int_equal(r.mismatch_pixels, 0);
    assert_int_equal(r.mismatch_silhouette, 0);
    assert_int_equal(r.mismatch_interior, 0);
    assert_int_equal(r.crack_pixels, 0);
    assert_true(r.depth_err_max == 0.0 && r.depth_err_mean == 0.0);
    assert_int_equal(r.max_abs_diff, 0);
    assert_true(isinf(r.psnr_db) && r.psnr_db > 0);
    assert_true(r.vertex_err_bound_px == 0.0);

    compare_opts_t o = {&engine_float, &engine_float, NULL, 0.5, NULL, VIS_ZBUFFER, 1.0};
    assert_int_equal(compare_write_json(json, &r, "teapot", &o, NULL), PL_OK);
    json_object *root = json_object_from_file(json);
    assert_non_null(root);
    json_object *v;
    assert_true(json_object_object_get_ex(root, "psnr_db", &v));
    assert_true(json_object_get_double(v) == 999.0);
    json_object_put(root);

    /* Only black and dark grey. */
    int w, h;
    void *px;
    assert_int_equal(image_read_png(heat, 3, &w, &h, &px, NULL), PL_OK);
    assert_int_equal(w, 128);
    assert_int_equal(h, 128);
    const uint8_t *p = px;
    for (int k = 0; k < w * h; k++)
        if (!((p[3 * k] == 0 || p[3 * k] == 64) && p[3 * k + 1] == p[3 * k] && p[3 * k + 2] == p[3 * k]))
            fail_msg("self comparison: heat map pixel %d is %d,%d,%d", k, p[3 * k], p[3 * k + 1], p[3 * k + 2]);
    free(px);
}

static void degraded(rtl_config_t *c, const char *set)
{
    rtl_config_default(c);
    pl_diag_t d = {0};
    if (hwcfg_set(c, set, &d) || hwcfg_check(c, &d))
        fail_msg("%s: %s", set, d.msg);
}

/* Coverage: one fraction bit of x, y, and an 8-pixel flatness, each against
 * float at the default tolerance. */
static void test_degraded_coverage(void **state)
{
    (void)state;
    compare_result_t def, xy, fl;
    rtl_config_t c_xy, c_fl;
    degraded(&c_xy, "fmt.xy_frac_bits=1");
    degraded(&c_fl, "su.flatness_px=8");
    run("teapot", 256, &engine_rtl, &engine_float, NULL, &def, NULL);
    run("teapot", 256, &engine_rtl, &engine_float, &c_xy, &xy, NULL);
    /* the reference stays at 0.5 px: only the engine is coarse */
    compare_opts_t o = {&engine_rtl, &engine_float, &c_fl, 0.5, NULL, VIS_ZBUFFER, 1.0};
    fixture_compare("teapot", 256, 256, NULL, &o, &fl, NULL);
    print_message("# mismatch: defaults %llu, xy_frac_bits=1 %llu, flatness 8 px %llu\n",
                  (unsigned long long)def.mismatch_pixels, (unsigned long long)xy.mismatch_pixels,
                  (unsigned long long)fl.mismatch_pixels);
    assert_true(xy.mismatch_pixels > def.mismatch_pixels);
    assert_true(fl.mismatch_pixels > def.mismatch_pixels);
    assert_true(xy.depth_err_max > def.depth_err_max);
}

/* Vertex errors need the engines' piece records (render_opts_t.on_piece). */
static void test_degraded_vertex_error(void **state)
{
    (void)state;
    compare_result_t def, xy;
    rtl_config_t c_xy;
    degraded(&c_xy, "fmt.xy_frac_bits=1");
    run("teapot", 256, &engine_rtl, &engine_float, NULL, &def, NULL);
    run("teapot", 256, &engine_rtl, &engine_float, &c_xy, &xy, NULL);
    print_message("# vertex error: defaults %llu pieces, max %.4g px (quant %.4g, bound %.4g, level %d); "
                  "xy_frac_bits=1 max %.4g px (quant %.4g, bound %.4g); projection %.4g px\n",
                  (unsigned long long)def.pieces, def.vertex_err_max_px, def.quant_err_max_px, def.vertex_err_bound_px,
                  def.max_level, xy.vertex_err_max_px, xy.quant_err_max_px, xy.vertex_err_bound_px,
                  def.proj_err_max_px);
    assert_true(def.pieces > 0 && xy.pieces > 0);
    assert_true(xy.quant_err_max_px > def.quant_err_max_px);
    assert_true(xy.vertex_err_max_px > def.vertex_err_max_px);
    assert_true(xy.vertex_err_bound_px > def.vertex_err_bound_px);
    /* The measured quantisation error stays within the analytical bound. */
    assert_true(def.quant_err_max_px <= def.vertex_err_bound_px);
    assert_true(xy.quant_err_max_px <= xy.vertex_err_bound_px);
    assert_true(def.proj_err_max_px > 0.0);
}

static const char *const json_keys[] = {
    "scene", "engine", "against", "width", "height", "xy_frac_bits", "z_bits", "rounding", "flatness_px",
    "covered_pixels", "ref_covered_pixels", "mismatch_pixels", "mismatch_silhouette", "mismatch_interior",
    "crack_pixels", "depth_err_max", "depth_err_mean", "psnr_db", "max_abs_diff", "pieces", "vertex_err_max_px",
    "vertex_err_mean_px", "vertex_err_p99_px", "quant_err_max_px", "quant_err_mean_px", "quant_err_p99_px",
    "vertex_err_max_z", "quant_err_max_z", "vertex_err_bound_px", "vertex_err_bound_z", "proj_err_max_px",
    "max_level", "cycles_total", "bytes", "seconds", NULL,
};

static void check_json_keys(const char *path, const char *engine, const char *against, int size)
{
    json_object *root = json_object_from_file(path);
    if (!root)
        fail_msg("%s does not parse", path);
    for (int k = 0; json_keys[k]; k++)
        if (!json_object_object_get_ex(root, json_keys[k], NULL))
            fail_msg("%s: no key '%s'", path, json_keys[k]);
    json_object *v;
    json_object_object_get_ex(root, "engine", &v);
    assert_string_equal(json_object_get_string(v), engine);
    json_object_object_get_ex(root, "against", &v);
    assert_string_equal(json_object_get_string(v), against);
    json_object_object_get_ex(root, "width", &v);
    assert_int_equal(json_object_get_int(v), size);
    json_object_object_get_ex(root, "rounding", &v);
    assert_string_equal(json_object_get_string(v), "half_even");
    json_object_object_get_ex(root, "cycles_total", &v);
    assert_true(strcmp(engine, "rtl") != 0 || json_object_get_int64(v) > 0);
    json_object_object_get_ex(root, "bytes", &v);
    assert_true(strcmp(engine, "rtl") != 0 || json_object_get_int64(v) > 0);
    json_object_put(root);
}

static void test_json_and_csv(void **state)
{
    (void)state;
    char json[4200], heat[4200], csv[4200];
    tmp_path(json, sizeof json, "rtl.json");
    tmp_path(heat, sizeof heat, "rtl_heat.png");
    tmp_path(csv, sizeof csv, "rtl.csv");
    compare_result_t r;
    run("teapot", 96, &engine_rtl, &engine_float, NULL, &r, heat);
    compare_opts_t o = {&engine_rtl, &engine_float, NULL, 0.5, NULL, VIS_ZBUFFER, 1.0};
    assert_int_equal(compare_write_json(json, &r, "teapot", &o, NULL), PL_OK);
    check_json_keys(json, "rtl", "float", 96);
    pl_diag_t d = {0};
    assert_int_equal(compare_write_json("/nonexistent/dir/x.json", &r, "teapot", &o, &d), PL_ERR_IO);
    assert_string_equal(d.file, "/nonexistent/dir/x.json");

    int w, h;
    void *px;
    assert_int_equal(image_read_png(heat, 3, &w, &h, &px, NULL), PL_OK);
    assert_int_equal(w, 96);
    assert_int_equal(h, 96);
    free(px);

    /* CSV: a header and a row with the same number of columns. */
    FILE *f = fopen(csv, "w+");
    assert_non_null(f);
    compare_csv_header(f);
    compare_csv_row(f, &r);
    rewind(f);
    char line[2][2048];
    int commas[2] = {0, 0};
    for (int k = 0; k < 2; k++) {
        assert_non_null(fgets(line[k], sizeof line[k], f));
        assert_non_null(strchr(line[k], '\n'));
        for (const char *c = line[k]; *c; c++)
            commas[k] += *c == ',';
    }
    fclose(f);
    assert_int_equal(commas[0], commas[1]);
    assert_non_null(strstr(line[0], "mismatch_pixels"));
    assert_non_null(strstr(line[0], "cycles_total"));
    assert_non_null(strstr(line[0], "bytes"));

    /* The text summary names the legend and prints inf only for +inf. */
    char txt[4200];
    tmp_path(txt, sizeof txt, "summary.txt");
    f = fopen(txt, "w+");
    assert_non_null(f);
    compare_print(f, &r, "teapot", &o);
    rewind(f);
    char buf[4096];
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    buf[n] = 0;
    fclose(f);
    assert_non_null(strstr(buf, "magenta"));
    assert_non_null(strstr(buf, "mismatch"));
}

/* ---- the CLI ---- */

static const char *g_cli;

static int cli(const char *const *args, const char *out)
{
    runcli_spec_t sp = {g_tmp, NULL, out, NULL, 120000};
    char err[4200];
    tmp_path(err, sizeof err, "cli.err");
    sp.err_path = err;
    int to;
    int st = runcli_run(g_cli, args, &sp, &to);
    assert_false(to);
    assert_true(WIFEXITED(st));
    return WEXITSTATUS(st);
}

static void test_cli(void **state)
{
    (void)state;
    if (!g_cli)
        skip();
    char out[4200], json[4200];
    tmp_path(out, sizeof out, "cli.out");
    tmp_path(json, sizeof json, "x.json");
    unlink(json);
    assert_int_equal(cli((const char *const[]){"compare", "teapot", "--size", "64x64", "--against", "float", "--json",
                                               "x.json", NULL},
                         out),
                     0);
    check_json_keys(json, "rtl", "float", 64);
    assert_int_equal(cli((const char *const[]){"compare", "teapot", "--size", "64x64", "--engine", "float",
                                               "--against", "raycast", "--heatmap", "h.png", "-q", NULL},
                         out),
                     0);
    char heat[4200];
    tmp_path(heat, sizeof heat, "h.png");
    assert_int_equal(access(heat, F_OK), 0);
    assert_int_equal(cli((const char *const[]){"compare", "teapot", "--bogus", NULL}, out), 2);
    assert_int_equal(cli((const char *const[]){"compare", "teapot", "--against", "nonesuch", NULL}, out), 2);
    assert_int_equal(cli((const char *const[]){"compare", "teapot", "--engine", "nonesuch", NULL}, out), 2);
    assert_int_equal(cli((const char *const[]){"compare", NULL}, out), 2);
    assert_int_equal(cli((const char *const[]){"compare", "teapot", "--size", "0x5", NULL}, out), 1);
    assert_int_equal(cli((const char *const[]){"compare", "teapot", "--size", "big", NULL}, out), 2);
    assert_int_equal(cli((const char *const[]){"compare", "teapot", "--hw-set", "su.adderz=3", NULL}, out), 2); /* an unknown key: usage */
    assert_int_equal(cli((const char *const[]){"compare", "no-such-scene.bpt", NULL}, out), 1);
    assert_int_equal(cli((const char *const[]){"compare", "--help", NULL}, out), 0);
}

static void rm_tmp(void) { runcli_rmtree(g_tmp); }

int main(void)
{
    if (pl_make_tmpdir("test_compare", g_tmp, sizeof g_tmp)) {
        perror("test_compare: temporary directory");
        return 1;
    }
    /* The CLI runs with g_tmp as its working directory: make PL_CLI absolute. */
    static char cli_abs[4096];
    const char *c = getenv("PL_CLI");
    if (c && c[0] != '/' && getcwd(cli_abs, sizeof cli_abs - strlen(c) - 2)) {
        strcat(cli_abs, "/");
        strcat(cli_abs, c);
        c = cli_abs;
    }
    g_cli = c;
    int rc = PL_TEST_RUN(NULL, NULL, test_metric_definitions, test_rtl_vs_float, test_teapot_512_defaults, test_self,
                         test_degraded_coverage, test_degraded_vertex_error, test_json_and_csv, test_cli);
    rm_tmp();
    return rc;
}
