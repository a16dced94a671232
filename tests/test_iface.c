/* test_iface.c - the engine interface (src/engines/engine.h) and the option
 * table the subcommands share (src/cli/cli_common.h): capabilities checked in
 * one place with one message, engine rtl's extension structs taken only by
 * their own engine, compare's --cull-backfaces, and sweep's view options and
 * base hardware description. */
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <unistd.h>

#include "pl_test.h"
#include "fixture.h"
#include "runcli.h"

static void test_caps_one_message(void **state)
{
    (void)state;
    pl_diag_t d = {0};
    for (int k = 0; engine_list[k]; k++)
        assert_int_equal(engine_check_caps(engine_list[k], 0, &d), PL_OK);
    assert_int_equal(engine_check_caps(&engine_rtl, engine_rtl.caps, &d), PL_OK);
    /* the engines that have the capability, in alphabetical order */
    assert_int_equal(engine_check_caps(&engine_raycast, ENGINE_CAP_AA, &d), PL_ERR_USAGE);
    assert_string_equal(d.msg, "--aa (zb.aa_samples) needs engine float or rtl, not 'raycast'");
    assert_int_equal(engine_check_caps(&engine_whitted, ENGINE_CAP_CULL, &d), PL_ERR_USAGE);
    assert_string_equal(d.msg, "--cull-backfaces (su.cull_backfaces) needs engine combined, float or rtl, not 'whitted'");
    assert_int_equal(engine_check_caps(&engine_float, ENGINE_CAP_OBSERVE | ENGINE_CAP_AA, &d), PL_ERR_USAGE);
    assert_string_equal(d.msg, "--vcd, --trace and --per-line need engine rtl, not 'float'");
    assert_int_equal(engine_check_caps(&engine_blinn, ENGINE_CAP_VIS, &d), PL_ERR_USAGE);
    assert_non_null(strstr(d.msg, "need engine float or rtl, not 'blinn'"));

    render_opts_t o;
    render_opts_default(&o);
    assert_int_equal(render_opts_needs(&o), 0u);
    o.aa = 4;
    o.cull_backfaces = 1;
    assert_int_equal(render_opts_needs(&o), ENGINE_CAP_AA | ENGINE_CAP_CULL);
    render_opts_default(&o);
    o.alpha = 0.5;
    assert_int_equal(render_opts_needs(&o), ENGINE_CAP_VIS);
}

/* rtl_opts_t and rtl_stats_t: engine rtl reads and fills them; another
 * engine leaves them alone; a render without them still works. */
static void test_extensions_tagged(void **state)
{
    (void)state;
    rtl_config_t hw;
    rtl_config_default(&hw);
    hw.sg_max_active = 2; /* too few: rtl fails, so the options reached it */
    rtl_opts_t x;
    rtl_opts_init(&x, &hw);
    fixture_t fx;
    fixture_setup(&fx, "teacup", 40, 30);
    render_opts_t o;
    render_opts_default(&o);
    o.ext = &x.ext;
    framebuffer_t fb;
    engine_stats_t st;
    assert_int_equal(fixture_render_opts(&fx, &engine_rtl, &o, &fb, &st), PL_ERR_RANGE);
    fb_free(&fb);
    /* engine float takes the same options and ignores rtl's */
    assert_int_equal(fixture_render_opts(&fx, &engine_float, &o, &fb, &st), PL_OK);
    fb_free(&fb);
    rtl_stats_t rs;
    memset(&st, 0, sizeof st);
    rtl_stats_attach(&st, &rs);
    pl_diag_t d = {0};
    assert_int_equal(fb_alloc(&fb, 40, 30), PL_OK);
    assert_int_equal(engine_float.render(&fx.ss, &fx.cam, &o, &fb, &st, &d), PL_OK);
    assert_null(rtl_stats_of(&st)); /* float did not fill them */
    assert_int_equal(rs.hw.cycles_total, 0);
    /* rtl without options or counter storage: its defaults, counters dropped */
    render_opts_default(&o);
    memset(&st, 0, sizeof st);
    assert_int_equal(engine_rtl.render(&fx.ss, &fx.cam, &o, &fb, &st, &d), PL_OK);
    assert_null(rtl_stats_of(&st));
    assert_true(st.covered_pixels > 0);
    /* and with storage, filled */
    rtl_stats_attach(&st, &rs);
    assert_int_equal(engine_rtl.render(&fx.ss, &fx.cam, &o, &fb, &st, &d), PL_OK);
    assert_ptr_equal(rtl_stats_of(&st), &rs);
    assert_true(rs.hw.cycles_total > 0);
    assert_int_equal(rs.hw_cfg.width, 40);
    fb_free(&fb);
    fixture_teardown(&fx);
}

static char g_cli[4096], g_tmp[4096];
#define RUN(r, ...) runcli_capture((r), g_cli, (const char *const[]){__VA_ARGS__, NULL}, g_tmp, NULL, 120000)

static unsigned long long cost_cycles(const char *out)
{
    const char *c = strstr(out, "  cost ");
    assert_non_null(c);
    return strtoull(c + 7, NULL, 10);
}

/* compare --cull-backfaces: the engine culls (fewer cycles on the closed
 * sphere), the reference draws every piece, the image agrees the same. */
static void test_compare_cull(void **state)
{
    (void)state;
    static runcli_result_t a, b;
    RUN(&a, "compare", "sphere", "--size", "64x64");
    runcli_expect(&a, 0, NULL);
    RUN(&b, "compare", "sphere", "--size", "64x64", "--cull-backfaces");
    runcli_expect(&b, 0, NULL);
    assert_true(cost_cycles(b.out) < cost_cycles(a.out));
    const char *ma = strstr(a.out, "  mismatch"), *mb = strstr(b.out, "  mismatch");
    assert_non_null(ma);
    assert_non_null(mb);
    assert_int_equal(strtol(ma + 14, NULL, 10), strtol(mb + 14, NULL, 10));
    RUN(&b, "compare", "sphere", "--size", "32x32", "--cull-backfaces", "--engine", "raycast", "--against", "float");
    runcli_expect(&b, 2, "--cull-backfaces (su.cull_backfaces) needs engine combined, float or rtl, not 'raycast'");
}

/* One CSV field (0-based column col) of line 1 (the first row). */
static void csv_field(const char *path, int col, char *out, size_t cap)
{
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    char line[8192];
    assert_non_null(fgets(line, sizeof line, f));
    assert_non_null(fgets(line, sizeof line, f));
    fclose(f);
    const char *p = line;
    for (int k = 0; k < col; k++) {
        p = strchr(p, ',');
        assert_non_null(p);
        p++;
    }
    size_t n = strcspn(p, ",\n");
    assert_true(n < cap);
    memcpy(out, p, n);
    out[n] = 0;
}

static int csv_col(const char *path, const char *name)
{
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    char line[8192];
    assert_non_null(fgets(line, sizeof line, f));
    fclose(f);
    int col = 0;
    for (char *t = strtok(line, ",\n"); t; t = strtok(NULL, ",\n"), col++)
        if (!strcmp(t, name))
            return col;
    fail_msg("no column %s in %s", name, path);
    return -1;
}

/* sweep's view options and base configuration reach every row, and the
 * lines of --emit-jobs. */
static void test_sweep_view_and_base(void **state)
{
    (void)state;
    static runcli_result_t r;
    char a[4200], b[4200], c[4200], jobs[4200], v[64], w[64];
    runcli_path(a, sizeof a, g_tmp, "a.csv");
    runcli_path(b, sizeof b, g_tmp, "b.csv");
    runcli_path(c, sizeof c, g_tmp, "c.csv");
    runcli_path(jobs, sizeof jobs, g_tmp, "jobs.sh");
    RUN(&r, "sweep", "teapot", "--size", "40x40", "--grid", "su.rounding=trunc", "--against", "float", "-o", a, "-q");
    runcli_expect(&r, 0, NULL);
    RUN(&r, "sweep", "teapot", "--size", "40x40", "--grid", "su.rounding=trunc", "--against", "float", "--hw-set",
        "su.adders=1", "-o", b, "-q");
    runcli_expect(&r, 0, NULL);
    RUN(&r, "sweep", "teapot", "--size", "40x40", "--grid", "su.rounding=trunc", "--against", "float", "--eye",
        "0,9,4", "-o", c, "-q");
    runcli_expect(&r, 0, NULL);
    int cyc = csv_col(a, "cycles_total"), cov = csv_col(a, "covered_pixels");
    csv_field(a, cyc, v, sizeof v);
    csv_field(b, cyc, w, sizeof w);
    assert_true(strtoull(w, NULL, 10) > strtoull(v, NULL, 10)); /* one SU adder: slower */
    csv_field(a, cov, v, sizeof v);
    csv_field(c, cov, w, sizeof w);
    assert_string_not_equal(v, w); /* another view */
    /* a --grid key wins over the base */
    RUN(&r, "sweep", "teapot", "--size", "40x40", "--grid", "su.adders=4", "--against", "float", "--hw-set",
        "su.adders=1", "-o", b, "-q");
    runcli_expect(&r, 0, NULL);
    csv_field(b, csv_col(b, "su.adders"), w, sizeof w);
    assert_string_equal(w, "4");
    RUN(&r, "sweep", "teapot", "--size", "40x40", "--grid", "su.rounding=trunc", "--emit-jobs", jobs, "--hw-set",
        "su.adders=1", "--fov", "30", "-q");
    runcli_expect(&r, 0, NULL);
    FILE *f = fopen(jobs, "r");
    assert_non_null(f);
    char line[8192];
    assert_non_null(fgets(line, sizeof line, f));
    fclose(f);
    assert_non_null(strstr(line, " --hw-set 'su.adders=1'"));
    assert_non_null(strstr(line, " --fov '30'"));
    assert_non_null(strstr(line, " --against 'raycast'")); /* the default, as compare's */
    RUN(&r, "sweep", "teapot", "--grid", "su.rounding=trunc", "--size", "40x40", "--hw-set", "no.such=1");
    runcli_expect(&r, 2, "no.such");
    unlink(a);
    unlink(b);
    unlink(c);
    unlink(jobs);
    char rows[4200];
    runcli_path(rows, sizeof rows, g_tmp, "sweep-rows");
    rmdir(rows);
}

static int cli_setup(void **state)
{
    (void)state;
    return runcli_find_cli("test_iface", g_cli, sizeof g_cli) || pl_make_tmpdir("test_iface", g_tmp, sizeof g_tmp);
}

static int cli_teardown(void **state)
{
    (void)state;
    rmdir(g_tmp);
    return 0;
}

PL_TEST_MAIN(cli_setup, cli_teardown, test_caps_one_message, test_extensions_tagged, test_compare_cull,
             test_sweep_view_and_base)
