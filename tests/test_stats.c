/* test_stats.c - the statistics registries (src/prof/stats.h): every key once,
 * docs/stats.md the page generated from them (so every key is documented),
 * the --stats JSON carrying each registered counter with its field's value,
 * as the VCD's closing comment does, and the text summary
 * naming only registered keys. (Every field of the blocks' *_stats_t is
 * registered by construction: rtl_model/counters.h generates the structs.) */
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <json-c/json.h>
#include <unistd.h>

#include "pl_test.h"
#include "fixture.h"
#include "stats.h"
#include "vcd.h"

static void test_keys_once(void **state)
{
    (void)state;
    for (size_t i = 0; i < stat_defs_count; i++) {
        assert_true(stat_defs[i].desc[0] && stat_defs[i].unit[0]);
        for (size_t j = 0; j < i; j++)
            assert_string_not_equal(stat_defs[i].name, stat_defs[j].name);
    }
    for (size_t i = 0; i < hw_stat_defs_count; i++) {
        const hw_stat_def_t *a = &hw_stat_defs[i];
        assert_true(a->unit[0] && a->desc[0]);
        assert_true(a->offset + sizeof(uint64_t) <= sizeof(rtl_report_t));
        for (size_t j = 0; j < i; j++) {
            const hw_stat_def_t *b = &hw_stat_defs[j];
            if (!strcmp(a->group, b->group) && !strcmp(a->name, b->name))
                fail_msg("%s.%s registered twice", a->group, a->name);
            assert_true(a->offset != b->offset); /* one field, one key */
        }
    }
    /* the memory ports' objects are named as the model names its ports */
    for (int p = 0; p < MEM_NPORTS; p++) {
        char grp[64];
        snprintf(grp, sizeof grp, "memory.ports.%s", mem_port_names[p]);
        size_t n = 0;
        for (size_t k = 0; k < hw_stat_defs_count; k++)
            n += !strcmp(hw_stat_defs[k].group, grp);
        assert_int_equal(n, sizeof(mem_port_stats_t) / sizeof(uint64_t));
    }
}

static char *read_doc(const char *name)
{
    const char *dir = getenv("PL_DOCS");
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", dir ? dir : "docs", name);
    FILE *f = fopen(path, "rb");
    if (!f)
        fail_msg("cannot open %s (PL_DOCS)", path);
    char *buf = malloc(1 << 20);
    assert_non_null(buf);
    size_t n = fread(buf, 1, (1 << 20) - 1, f);
    fclose(f);
    buf[n] = 0;
    return buf;
}

/* name as a key in the line [l, e): between backquotes, braces, commas, dots or spaces. */
static int line_names(const char *l, const char *e, const char *name)
{
    size_t n = strlen(name);
    for (const char *p = l; p + n <= e; p++) {
        if (strncmp(p, name, n) != 0)
            continue;
        char before = p > l ? p[-1] : ' ', after = p + n < e ? p[n] : ' ';
        if (strchr("`{, .", before) && strchr("`}, ", after))
            return 1;
    }
    return 0;
}

/* A table row of doc that names GROUP (or its <u> / <p> form) and NAME. */
static int documented(const char *doc, const char *group, const char *name)
{
    char g[96], gu[96];
    snprintf(g, sizeof g, "`%s.", group);
    if (!strncmp(group, "units.", 6))
        snprintf(gu, sizeof gu, "`units.<u>.");
    else if (!strncmp(group, "memory.ports.", 13))
        snprintf(gu, sizeof gu, "`memory.ports.<p>.");
    else
        snprintf(gu, sizeof gu, "%s", g);
    for (const char *l = doc; *l;) {
        const char *e = strchr(l, '\n');
        if (!e)
            e = l + strlen(l);
        if (l[0] == '|') {
            const char *hit = strstr(l, g), *hitu = strstr(l, gu);
            if (((hit && hit < e) || (hitu && hitu < e)) && line_names(l, e, name))
                return 1;
        }
        l = *e ? e + 1 : e;
    }
    return 0;
}

static void test_documented(void **state)
{
    (void)state;
    char *doc = read_doc("stats.md");
    int missing = 0;
    for (size_t k = 0; k < stat_defs_count; k++)
        if (!documented(doc, "stats", stat_defs[k].name)) {
            print_message("# docs/stats.md lacks stats.%s\n", stat_defs[k].name);
            missing++;
        }
    for (size_t k = 0; k < hw_stat_defs_count; k++)
        if (!documented(doc, hw_stat_defs[k].group, hw_stat_defs[k].name)) {
            print_message("# docs/stats.md lacks %s.%s\n", hw_stat_defs[k].group, hw_stat_defs[k].name);
            missing++;
        }
    assert_int_equal(missing, 0);
    /* and the check can fail: a key the page does not have */
    assert_false(documented(doc, "units.su", "no_such_counter"));
    free(doc);
}

static json_object *at(json_object *o, const char *path)
{
    char key[64];
    while (o && *path) {
        size_t n = strcspn(path, ".");
        snprintf(key, sizeof key, "%.*s", (int)n, path);
        json_object *next = NULL;
        if (!json_object_object_get_ex(o, key, &next))
            return NULL;
        o = next;
        path += n + (path[n] == '.');
    }
    return o;
}

/* A Phong render (so the shader's counters move) written with --stats' writer:
 * each registered key holds its field's value. */
FIXTURE_TEST(test_json_carries_every_counter, "teapot", 64, 48)
{
    render_opts_t o;
    fixture_opts(&o, NULL, 0, NULL, NULL);
    o.shading = SHADE_PHONG;
    framebuffer_t fb;
    engine_stats_t st;
    assert_int_equal(fixture_render_opts(fx, &engine_rtl, &o, &fb, &st), PL_OK);
    const rtl_stats_t *rs = fixture_rtl(&st);
    assert_true(rs->hw.zb.shade.pixels_shaded > 0);

    char dir[512], path[600];
    assert_int_equal(pl_make_tmpdir("test_stats", dir, sizeof dir), 0);
    snprintf(path, sizeof path, "%s/s.json", dir);
    run_info_t ri = {"teapot", "rtl", &fx->cam, 0.5};
    pl_diag_t d = {0};
    assert_int_equal(stats_write_json(path, &ri, &st, &d), PL_OK);
    json_object *root = json_object_from_file(path);
    assert_non_null(root);
    size_t nonzero = 0;
    for (size_t k = 0; k < hw_stat_defs_count; k++) {
        const hw_stat_def_t *h = &hw_stat_defs[k];
        json_object *g = at(root, h->group), *v = NULL;
        if (!g || !json_object_object_get_ex(g, h->name, &v))
            fail_msg("the JSON lacks %s.%s", h->group, h->name);
        uint64_t want = hw_stat_value(&rs->hw, h);
        assert_int_equal((uint64_t)json_object_get_int64(v), want);
        nonzero += want != 0;
    }
    json_object *s = at(root, "stats");
    for (size_t k = 0; k < stat_defs_count; k++) {
        json_object *v = NULL;
        assert_true(json_object_object_get_ex(s, stat_defs[k].name, &v));
        if (strcmp(stat_defs[k].name, "time_ns") != 0)
            assert_int_equal((uint64_t)json_object_get_int64(v), stat_value(&st, &stat_defs[k]));
    }
    /* the values are the frame's, not zeros: a few spot checks against the report */
    assert_true(nonzero > 40);
    assert_int_equal(json_object_get_int64(at(root, "units.su.splits")), (int64_t)rs->hw.su.splits);
    assert_int_equal(json_object_get_int64(at(root, "units.ps.eol")), 48);
    json_object_put(root);
    unlink(path);
    rmdir(dir);
    fb_free(&fb);
}

/* The VCD's closing comment lists every registered counter with the frame's value. */
FIXTURE_TEST(test_vcd_lists_every_counter, "teacup", 48, 32)
{
    char dir[512], path[600];
    assert_int_equal(pl_make_tmpdir("test_stats", dir, sizeof dir), 0);
    snprintf(path, sizeof path, "%s/w.vcd", dir);
    vcd_window_t w = {1, 5, 6}; /* two lines: the list is the frame's, not the window's */
    vcd_t *v;
    pl_diag_t d = {0};
    assert_int_equal(vcd_open(&v, path, &w, &d), PL_OK);
    framebuffer_t fb;
    engine_stats_t st;
    fixture_render(fx, &engine_rtl, NULL, 0, vcd_observer(v), NULL, &fb, &st);
    assert_int_equal(vcd_close(v, &d), PL_OK);
    const rtl_stats_t *rs = fixture_rtl(&st);
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    char *text = malloc(1 << 22);
    assert_non_null(text);
    size_t n = fread(text, 1, (1 << 22) - 1, f);
    fclose(f);
    text[n] = 0;
    const char *list = strstr(text, "counters at the frame's end");
    assert_non_null(list);
    for (size_t k = 0; k < hw_stat_defs_count; k++) {
        char want[160];
        snprintf(want, sizeof want, "\n  %s.%s %llu\n", hw_stat_defs[k].group, hw_stat_defs[k].name,
                 (unsigned long long)hw_stat_value(&rs->hw, &hw_stat_defs[k]));
        if (!strstr(list, want))
            fail_msg("the VCD lacks '%s'", want + 3);
    }
    free(text);
    unlink(path);
    rmdir(dir);
    fb_free(&fb);
}

/* The committed page is the generator's text, byte for byte: compared line
 * by line, so a failure names the first line that differs. */
static void test_doc_is_generated(void **state)
{
    (void)state;
    char *doc = read_doc("stats.md");
    FILE *gen = tmpfile();
    assert_non_null(gen);
    stats_write_doc(gen);
    rewind(gen);
    char line[4096];
    const char *d = doc;
    int n = 0, rows = 0;
    while (fgets(line, sizeof line, gen)) {
        size_t len = strlen(line);
        n++;
        if (strncmp(d, line, len) != 0)
            fail_msg("docs/stats.md line %d is not the registry's: run `ninja -C build stats-doc`", n);
        d += len;
        rows += !strncmp(line, "| `units.", 9) || !strncmp(line, "| `memory.ports.", 16);
    }
    if (*d)
        fail_msg("docs/stats.md has more than the registry's %d lines: run `ninja -C build stats-doc`", n);
    fclose(gen);
    free(doc);
    /* and the page has the counters' rows, not only its prose */
    assert_true(rows > 70);
}

/* A render whose summary shows some of engine rtl's optional lines. */
typedef struct summary_case {
    const char *scene;
    shade_model_t shading;
    int aa;
    vis_mode_t visibility;
    rtl_link_speed_t link;
    const char *has[3];   /* lines it shows (their start) */
    const char *hasnt[2]; /* lines it leaves out */
} summary_case_t;

/* The summary's text for c, and its hardware lines checked against the
 * report's fields (not through the registry). */
static char *summary_of(const summary_case_t *c)
{
    rtl_config_t hw;
    rtl_config_default(&hw);
    hw.link_speed = c->link;
    fixture_t fx;
    fixture_setup(&fx, c->scene, 64, 48);
    render_opts_t o;
    fixture_opts(&o, &hw, 0, NULL, NULL);
    o.shading = c->shading;
    o.aa = c->aa;
    o.visibility = c->visibility;
    framebuffer_t fb;
    engine_stats_t st;
    assert_int_equal(fixture_render_opts(&fx, &engine_rtl, &o, &fb, &st), PL_OK);
    const rtl_stats_t *rs = fixture_rtl(&st);
    const rtl_report_t *r = &rs->hw;
    run_info_t ri = {c->scene, "rtl", &fx.cam, 0.5};
    char *text = NULL;
    size_t n = 0;
    FILE *f = open_memstream(&text, &n);
    assert_non_null(f);
    stats_print_summary(f, &ri, &st);
    assert_int_equal(fclose(f), 0);

    char want[4][160];
    snprintf(want[0], sizeof want[0], "  hardware: %llu cycles = ", (unsigned long long)r->cycles_total);
    snprintf(want[1], sizeof want[1], "written %llu B\n",
             (unsigned long long)(r->mem[0].write_bytes + r->mem[1].write_bytes + r->mem[2].write_bytes));
    snprintf(want[2], sizeof want[2], "(+%llu ZB cycles), %llu pixels shaded",
             (unsigned long long)r->zb.shade.extra_cycles, (unsigned long long)r->zb.shade.pixels_shaded);
    snprintf(want[3], sizeof want[3], "most %llu spans a line\n", (unsigned long long)r->zb.vis.max_spans);
    int shows[4] = {1, 1, rs->hw_cfg.shade_model != 0, rs->hw_cfg.zb_visibility != 0};
    for (int k = 0; k < 4; k++)
        if (shows[k] && !strstr(text, want[k]))
            fail_msg("the summary lacks '%s':\n%s", want[k], text);
    assert_null(strstr(text, "{?")); /* every field's key resolved */
    fb_free(&fb);
    fixture_teardown(&fx);
    return text;
}

static void test_summary_from_registry(void **state)
{
    (void)state;
    assert_int_equal(stats_summary_unknown_keys(stderr), 0);
    assert_true(stats_key_known("units.su.splits") && stats_key_known("fifos.sg_zb.full_cycles") &&
                stats_key_known("derived.coverage") && stats_key_known("stats.time_ns"));
    assert_false(stats_key_known("units.su.no_such_counter") || stats_key_known("fifos.nope.depth"));

    static const summary_case_t cases[] = {
        {"teapot", SHADE_PHONG, 1, VIS_ZBUFFER, RTL_LINK_FULL,
         {"  shader: phong, ", "  link: full speed, ", NULL}, {"  anti-aliasing: ", NULL}},
        {"teapot", SHADE_GOURAUD, 2, VIS_ZBUFFER, RTL_LINK_NONE,
         {"  anti-aliasing: 2 x 2 samples, 96 sub-lines, ", NULL, NULL}, {"  link: ", "  shader: "}},
        {"teacup", SHADE_GOURAUD, 1, VIS_Z_BEFORE_X, RTL_LINK_NONE,
         {"  visibility: z-before-x, ZB resolve ", NULL, NULL}, {"  shader: ", "  anti-aliasing: "}},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        char *text = summary_of(&cases[k]);
        for (int j = 0; j < 3 && cases[k].has[j]; j++)
            if (!strstr(text, cases[k].has[j]))
                fail_msg("case %zu: the summary lacks '%s':\n%s", k, cases[k].has[j], text);
        for (int j = 0; j < 2 && cases[k].hasnt[j]; j++)
            if (strstr(text, cases[k].hasnt[j]))
                fail_msg("case %zu: the summary shows '%s':\n%s", k, cases[k].hasnt[j], text);
        free(text);
    }
}

PL_TEST_MAIN(NULL, NULL, test_keys_once, test_documented, test_json_carries_every_counter,
             test_vcd_lists_every_counter, test_doc_is_generated, test_summary_from_registry)
