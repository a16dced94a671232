/* test_link.c - the USB link LO feeds (rtl_model/link.h): its bytes against an
 * independent count from the framebuffer's coverage and the protocol's message
 * sizes, the exact drain rate, link- versus pipeline-bound frames, link.speed
 * = none leaving the golden count alone, quiet-stretch skipping, and the
 * hwcfg keys. */
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <json-c/json.h>

#include "pl_test.h"
#include "pl_proto.h"
#include "fixture.h"
#include "goldens.h"
#include "hwcfg.h"
#include "link.h"
#include "stats.h"

static void cfg_link(rtl_config_t *c, const char *const *sets, int n)
{
    rtl_config_default(c);
    c->su_projection = RTL_PROJ_AFFINE; /* the paper's mode: these values */
    pl_diag_t d;
    memset(&d, 0, sizeof d);
    if (hwcfg_set_list(c, n, sets, &d) != PL_OK)
        fail_msg("hwcfg_set_list: %s", d.msg);
    assert_int_equal(hwcfg_check(c, &d), PL_OK);
}

static int render(const fixture_t *fx, const rtl_config_t *hw, int skip, framebuffer_t *fb, engine_stats_t *st)
{
    render_opts_t o;
    fixture_opts(&o, hw, !skip, NULL, NULL);
    return fixture_render_opts(fx, &engine_rtl, &o, fb, st);
}

/* The frame's protocol bytes from the final coverage, computed here from
 * pl_proto.h's sizes, not with link_line_bytes. */
static uint64_t expected_bytes(const framebuffer_t *fb, int bpp, uint64_t *spans_out)
{
    uint64_t bytes = PLP_HDR_BYTES + PLP_FRAME_BEGIN_BYTES + PLP_HDR_BYTES + PLP_FRAME_END_BYTES, spans = 0;
    for (int y = 0; y < fb->height; y++) {
        bytes += PLP_HDR_BYTES + PLP_LINE_BYTES;
        const uint8_t *row = fb->mask + (size_t)y * (size_t)fb->width;
        int in = 0;
        for (int x = 0; x < fb->width; x++) {
            if (row[x] && !in) {
                spans++;
                bytes += PLP_HDR_BYTES + PLP_SPAN_BYTES;
            }
            if (row[x])
                bytes += (uint64_t)bpp;
            in = row[x] != 0;
        }
    }
    *spans_out = spans;
    return bytes;
}

/* The rtl part of the --stats JSON of st, parsed. */
static json_object *stats_json(const fixture_t *fx, const engine_stats_t *st)
{
    char path[4096];
    int fd = pl_make_tmpfile("test_link", path, sizeof path);
    assert_true(fd >= 0);
    close(fd);
    run_info_t ri = {.scene = "teapot", .engine = "rtl", .cam = &fx->cam, .flat_tol = 0.5};
    pl_diag_t d;
    memset(&d, 0, sizeof d);
    assert_int_equal(stats_write_json(path, &ri, st, &d), PL_OK);
    json_object *root = json_object_from_file(path);
    unlink(path);
    assert_non_null(root);
    return root;
}

static json_object *jget(json_object *o, const char *key)
{
    json_object *v = NULL;
    if (!json_object_object_get_ex(o, key, &v))
        fail_msg("no key '%s' in the stats", key);
    return v;
}

static const char *jstr(json_object *o, const char *key) { return json_object_get_string(jget(o, key)); }

typedef struct run {
    framebuffer_t fb;
    engine_stats_t st;
} run_t;

static void run_teapot(fixture_t *fx, const char *const *sets, int n, run_t *r)
{
    rtl_config_t hw;
    cfg_link(&hw, sets, n);
    assert_int_equal(render(fx, &hw, 1, &r->fb, &r->st), PL_OK);
}

/* ---------------------------------------------------------------- the link alone */

/* Draining N bytes takes exactly ceil(N * 8 * 10^6 * clock / (raw * ppm))
 * busy cycles, ticked one by one or skipped. */
static void test_drain_rate(void **state)
{
    (void)state;
    static const struct {
        rtl_link_speed_t speed;
        double eff;
        uint64_t clock, bytes;
    } cases[] = {
        {RTL_LINK_FULL, 0.8, 100000000u, 1000},  {RTL_LINK_HIGH, 0.8, 100000000u, 4096},
        {RTL_LINK_FULL, 0.333333, 123456789u, 777}, {RTL_LINK_HIGH, 1.0, 1000u, 5000},
        {RTL_LINK_HIGH, 0.5, 10000000000u, 65536},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        rtl_config_t c;
        rtl_config_default(&c);
        c.su_projection = RTL_PROJ_AFFINE; /* the paper's mode: these values */
        c.link_speed = cases[i].speed;
        c.link_efficiency = cases[i].eff;
        c.clock_hz = cases[i].clock;
        c.link_buffer_bytes = 1 << 20;
        link_t a, b;
        assert_int_equal(link_init(&a, &c), 0);
        assert_int_equal(link_init(&b, &c), 0);
        uint64_t ppm = (uint64_t)(cases[i].eff * 1e6 + 0.5);
        __extension__ unsigned __int128 num = (unsigned __int128)cases[i].bytes * 8000000u * cases[i].clock;
        __extension__ unsigned __int128 den = (unsigned __int128)link_raw_bps(cases[i].speed) * ppm;
        uint64_t want = (uint64_t)((num + den - 1) / den);
        link_push(&a, cases[i].bytes, 0);
        link_push(&b, cases[i].bytes, 0);
        uint64_t n = 0;
        while (!link_drained(&a)) {
            link_tick(&a);
            n++;
        }
        assert_int_equal(n, want);
        assert_int_equal(a.st.busy, want);
        /* Skipping: quiet stretches, then the tick that empties it. */
        uint64_t m = 0;
        while (!link_drained(&b)) {
            uint64_t q = link_quiet(&b, 0);
            if (q > 0 && q != RTL_QUIET_FOREVER) {
                link_skip(&b, q);
                m += q;
                assert_false(link_drained(&b));
            }
            link_tick(&b);
            m++;
        }
        assert_int_equal(m, want);
        assert_memory_equal(&a.st, &b.st, sizeof a.st);
        assert_int_equal(a.credit, b.credit);
        link_skip(&b, 10);
        assert_int_equal(b.st.idle, 10);
    }
}

/* link_quiet(need) stops before the tick that makes room for need bytes. */
static void test_quiet_room(void **state)
{
    (void)state;
    rtl_config_t c;
    rtl_config_default(&c);
    c.su_projection = RTL_PROJ_AFFINE; /* the paper's mode: these values */
    c.link_speed = RTL_LINK_FULL;
    c.link_buffer_bytes = 100;
    link_t l;
    assert_int_equal(link_init(&l, &c), 0);
    link_push(&l, 90, 1);
    assert_false(link_can_take(&l, 30));
    assert_true(link_can_take(&l, 10));
    uint64_t q = link_quiet(&l, 30);
    assert_true(q > 0 && q != RTL_QUIET_FOREVER);
    link_skip(&l, q);
    assert_false(link_can_take(&l, 30));
    link_tick(&l);
    assert_true(link_can_take(&l, 30));
    assert_int_equal(l.pending, 70);
    /* A line larger than the buffer goes in only when it is empty. */
    assert_false(link_can_take(&l, 500));
    link_skip(&l, link_quiet(&l, 500));
    assert_false(link_drained(&l));
    link_tick(&l);
    assert_true(link_drained(&l));
    assert_true(link_can_take(&l, 500));
    assert_int_equal(link_quiet(&l, 0), RTL_QUIET_FOREVER);
    /* Absent: takes anything, holds nothing. */
    rtl_config_default(&c);
    c.su_projection = RTL_PROJ_AFFINE; /* the paper's mode: these values */
    assert_int_equal(link_init(&l, &c), 0);
    assert_true(link_can_take(&l, 1u << 30));
    link_push(&l, 1000, 3);
    assert_true(link_drained(&l));
    assert_int_equal(l.st.bytes, 0);
}

static void test_line_bytes(void **state)
{
    (void)state;
    const uint8_t cov[10] = {1, 1, 0, 0, 1, 0, 1, 1, 1, 0};
    uint32_t spans;
    assert_int_equal(link_line_bytes(cov, 10, 2, 0, 0, &spans), 12 + 3 * 12 + 6 * 2);
    assert_int_equal(spans, 3);
    assert_int_equal(link_line_bytes(cov, 10, 3, 1, 1, &spans), 12 + 3 * 12 + 6 * 3 + 24 + 12);
    const uint8_t none[4] = {0};
    assert_int_equal(link_line_bytes(none, 4, 2, 0, 0, &spans), 12);
    assert_int_equal(spans, 0);
}

/* ---------------------------------------------------------------- whole frames */

FIXTURE_TEST(test_teapot_320x240, "teapot", 320, 240)
{
    static const char *const none[] = {"link.speed=none"}, *const full[] = {"link.speed=full"},
                             *const high[] = {"link.speed=high"}, *const full888[] = {"link.speed=full", "link.format=rgb888"};
    run_t rn, rf, rh, r8;
    run_teapot(fx, none, 1, &rn);
    run_teapot(fx, full, 1, &rf);
    run_teapot(fx, high, 1, &rh);
    run_teapot(fx, full888, 2, &r8);

    /* The image does not depend on the link. */
    size_t npx = (size_t)320 * 240;
    assert_memory_equal(rn.fb.rgb, rf.fb.rgb, npx * 3);
    assert_memory_equal(rn.fb.mask, rh.fb.mask, npx);

    /* Bytes: every line, every covered run, the frame's begin and end. */
    uint64_t spans, want = expected_bytes(&rf.fb, 2, &spans), spans8, want8 = expected_bytes(&r8.fb, 3, &spans8);
    const rtl_report_t *f = &fixture_rtl(&rf.st)->hw, *h = &fixture_rtl(&rh.st)->hw, *n = &fixture_rtl(&rn.st)->hw;
    printf("# teapot 320x240: %llu link bytes (rgb565, %llu spans), %llu (rgb888)\n", (unsigned long long)want,
           (unsigned long long)spans, (unsigned long long)want8);
    assert_int_equal(f->link.bytes, want);
    assert_int_equal(f->link.spans, spans);
    assert_int_equal(f->link.lines, 240);
    assert_int_equal(h->link.bytes, want);
    assert_int_equal(fixture_rtl(&r8.st)->hw.link.bytes, want8);
    assert_int_equal(n->link.bytes, 0);

    /* Full speed: link-bound. */
    double fps_n = 1e8 / (double)n->cycles_total, fps_f = 1e8 / (double)f->cycles_total,
           fps_h = 1e8 / (double)h->cycles_total;
    printf("# cycles: no link %llu (%.1f fps), full %llu (%.1f fps, link bound %.1f), high %llu (%.1f fps, "
           "link bound %.1f); lower bound %llu; LO link stalls full %llu high %llu\n",
           (unsigned long long)n->cycles_total, fps_n, (unsigned long long)f->cycles_total, fps_f,
           f->link_capacity / (double)f->link.bytes, (unsigned long long)h->cycles_total, fps_h,
           h->link_capacity / (double)h->link.bytes, (unsigned long long)n->lower_bound,
           (unsigned long long)f->link_stall, (unsigned long long)h->link_stall);
    assert_true(f->cycles_total > n->cycles_total);
    assert_true(f->link.busy > f->lower_bound);
    assert_int_equal(f->link_bound, 1);
    assert_true(f->link_stall > 0);
    assert_int_equal(f->link_stall, f->lo.stall_link);
    assert_true(f->link_stall <= f->unit[U_LO].stall_out);
    assert_int_equal(f->link.busy + f->link.idle, f->cycles_total);
    /* The frame time is the wire time, give or take the first line's latency. */
    assert_true(fps_f <= f->link_capacity / (double)f->link.bytes * 1.0001);
    assert_true(fps_f >= f->link_capacity / (double)f->link.bytes * 0.98);
    /* The pipeline's own bound does not see the link. */
    assert_int_equal(f->lower_bound, n->lower_bound);

    /* High speed: pipeline-bound, within 2% of no link. */
    assert_int_equal(h->link_bound, 0);
    assert_true(h->cycles_total >= n->cycles_total);
    assert_true((double)h->cycles_total <= (double)n->cycles_total * 1.02);
    assert_int_equal(h->link.busy + h->link.idle, h->cycles_total);

    /* The JSON. */
    json_object *jf = stats_json(fx, &rf.st), *jh = stats_json(fx, &rh.st), *jn = stats_json(fx, &rn.st);
    assert_string_equal(jstr(jf, "limit"), "link");
    assert_string_equal(jstr(jh, "limit"), "pipeline");
    assert_string_equal(jstr(jn, "limit"), "pipeline");
    json_object *lf = jget(jf, "link");
    assert_string_equal(jstr(lf, "speed"), "full");
    assert_int_equal(json_object_get_int64(jget(lf, "bytes")), (int64_t)want);
    assert_int_equal(json_object_get_int64(jget(lf, "busy")), (int64_t)f->link.busy);
    assert_int_equal(json_object_get_int64(jget(lf, "idle")), (int64_t)f->link.idle);
    assert_int_equal(json_object_get_int64(jget(lf, "lo_stall_cycles")), (int64_t)f->link_stall);
    assert_true(json_object_get_double(jget(lf, "capacity_bytes_per_s")) == 1.2e6);
    assert_true(json_object_get_double(jget(jget(jh, "link"), "capacity_bytes_per_s")) == 48e6);
    assert_true(json_object_get_double(jget(jf, "fps_link_bound")) == 1.2e6 / (double)want);
    assert_string_equal(jstr(jget(jn, "link"), "speed"), "none");
    assert_null(jget(jn, "fps_link_bound"));
    json_object_put(jf);
    json_object_put(jh);
    json_object_put(jn);

    run_t *all[] = {&rn, &rf, &rh, &r8};
    for (size_t i = 0; i < 4; i++)
        fb_free(&all[i]->fb);
}

/* link.speed = none is the design without a link: the golden count
 * (tests/goldens.h, the paper's mode), even with the other link keys changed. */
FIXTURE_TEST(test_none_is_golden, "teapot", 256, 256)
{
    static const char *const none[] = {"link.speed=none", "link.format=rgb888", "link.buffer_bytes=1",
                                       "link.efficiency=0.01"};
    const pl_golden_t *gold = pl_golden("teapot", RTL_PROJ_AFFINE);
    assert_non_null(gold);
    run_t r;
    run_teapot(fx, none, 4, &r);
    assert_int_equal(fixture_rtl(&r.st)->hw.cycles_total, gold->cycles);
    const rtl_report_t *hw = &fixture_rtl(&r.st)->hw;
    assert_int_equal(hw->link.busy + hw->link.idle + hw->link.bytes + hw->link_stall, 0);
    fb_free(&r.fb);
}

/* Skip on and off give the same report and image, byte for byte. */
static void test_skip_equal(void **state)
{
    (void)state;
    static const char *const cfgs[][4] = {
        {"link.speed=full", NULL, NULL, NULL},
        {"link.speed=high", NULL, NULL, NULL},
        {"link.speed=full", "link.buffer_bytes=64", NULL, NULL},
        {"link.speed=high", "link.buffer_bytes=200", "link.format=rgb888", "clock_hz=123456789"},
        {"link.speed=full", "link.efficiency=0.123457", "mem.latency=200", "fifo.depth=1"},
        {"link.speed=high", "link.efficiency=0.05", "link.buffer_bytes=1", "zb.pixels_per_clock=4"},
    };
    fixture_t fx;
    fixture_setup(&fx, "teapot", 160, 120);
    size_t npx = (size_t)160 * 120;
    for (size_t k = 0; k < sizeof cfgs / sizeof cfgs[0]; k++) {
        int n = 0;
        while (n < 4 && cfgs[k][n])
            n++;
        rtl_config_t hw;
        cfg_link(&hw, cfgs[k], n);
        framebuffer_t fa, fb;
        engine_stats_t sa, sb;
        assert_int_equal(render(&fx, &hw, 1, &fa, &sa), PL_OK);
        assert_int_equal(render(&fx, &hw, 0, &fb, &sb), PL_OK);
        printf("# skip %zu (%s ...): %llu cycles, link busy %llu, LO waited %llu\n", k, cfgs[k][0],
               (unsigned long long)fixture_rtl(&sa)->hw.cycles_total, (unsigned long long)fixture_rtl(&sa)->hw.link.busy,
               (unsigned long long)fixture_rtl(&sa)->hw.link_stall);
        assert_int_equal(fixture_rtl(&sa)->hw.cycles_total, fixture_rtl(&sb)->hw.cycles_total);
        assert_memory_equal(&fixture_rtl(&sa)->hw, &fixture_rtl(&sb)->hw, sizeof fixture_rtl(&sa)->hw);
        assert_memory_equal(fa.rgb, fb.rgb, npx * 3);
        assert_memory_equal(fa.mask, fb.mask, npx);
        assert_true(fixture_rtl(&sa)->hw.link.bytes > 0);
        fb_free(&fa);
        fb_free(&fb);
    }
    fixture_teardown(&fx);
}

/* ---------------------------------------------------------------- keys */

static void expect_bad(const char *assign, int rc, const char *want)
{
    rtl_config_t c, before;
    rtl_config_default(&c);
    c.su_projection = RTL_PROJ_AFFINE; /* the paper's mode: these values */
    before = c;
    pl_diag_t d;
    memset(&d, 0, sizeof d);
    int got = hwcfg_set(&c, assign, &d);
    if (got != rc || !strstr(d.msg, want))
        fail_msg("hwcfg_set(\"%s\") = %d (%s), want %d and '%s'", assign, got, d.msg, rc, want);
    assert_memory_equal(&c, &before, sizeof c);
}

static void test_keys(void **state)
{
    (void)state;
    rtl_config_t c;
    rtl_config_default(&c);
    c.su_projection = RTL_PROJ_AFFINE; /* the paper's mode: these values */
    assert_int_equal(c.link_speed, RTL_LINK_NONE);
    assert_true(c.link_efficiency == 0.8);
    assert_int_equal(c.link_format, RTL_LINK_RGB565);
    assert_int_equal(c.link_buffer_bytes, 4096);
    static const char *const good[] = {"link.speed=high", "link.efficiency=1", "link.format=rgb888",
                                       "link.buffer_bytes=16777216"};
    cfg_link(&c, good, 4);
    assert_int_equal(c.link_speed, RTL_LINK_HIGH);
    assert_true(c.link_efficiency == 1.0);
    assert_int_equal(c.link_format, RTL_LINK_RGB888);
    assert_int_equal(c.link_buffer_bytes, 16777216);
    expect_bad("link.speed=super", PL_ERR_PARSE, "link.speed: 'super' is not one of none|full|high");
    expect_bad("link.speed=FULL", PL_ERR_PARSE, "is not one of");
    expect_bad("link.speed=", PL_ERR_PARSE, "is not one of");
    expect_bad("link.efficiency=0", PL_ERR_RANGE, "link.efficiency: value 0 out of range ([1e-06, 1])");
    expect_bad("link.efficiency=1.01", PL_ERR_RANGE, "out of range");
    expect_bad("link.efficiency=-0.5", PL_ERR_RANGE, "out of range");
    expect_bad("link.efficiency=fast", PL_ERR_PARSE, "is not a number");
    expect_bad("link.format=rgb444", PL_ERR_PARSE, "link.format: 'rgb444' is not one of rgb565|rgb888");
    expect_bad("link.buffer_bytes=0", PL_ERR_RANGE, "link.buffer_bytes: value 0 out of range (1..16777216)");
    expect_bad("link.buffer_bytes=16777217", PL_ERR_RANGE, "out of range");
    expect_bad("link.buffer_bytes=4k", PL_ERR_PARSE, "is not an integer");
    expect_bad("link.rate=1", PL_ERR_PARSE, "unknown key 'link.rate'");
    /* In a file too, and hwcfg_check refuses a value set behind its back. */
    rtl_config_default(&c);
    c.su_projection = RTL_PROJ_AFFINE; /* the paper's mode: these values */
    pl_diag_t d;
    memset(&d, 0, sizeof d);
    const char ini[] = "[link]\nspeed = full\nformat = rgb888\n";
    assert_int_equal(hwcfg_load_buffer(&c, ini, sizeof ini - 1, "t.ini", &d), PL_OK);
    assert_int_equal(c.link_speed, RTL_LINK_FULL);
    assert_int_equal(c.link_format, RTL_LINK_RGB888);
    const char bad[] = "[link]\nspeed = usb3\n";
    assert_int_equal(hwcfg_load_buffer(&c, bad, sizeof bad - 1, "t.ini", &d), PL_ERR_PARSE);
    assert_int_equal(d.line, 2);
    c.link_speed = (rtl_link_speed_t)7;
    assert_int_equal(hwcfg_check(&c, &d), PL_ERR_PARSE);
    assert_non_null(strstr(d.msg, "link.speed"));
    rtl_config_default(&c);
    c.su_projection = RTL_PROJ_AFFINE; /* the paper's mode: these values */
    c.link_efficiency = 2.0;
    assert_int_equal(hwcfg_check(&c, &d), PL_ERR_RANGE);
    /* The model refuses what the keys refuse. */
    link_t l;
    rtl_config_default(&c);
    c.su_projection = RTL_PROJ_AFFINE; /* the paper's mode: these values */
    c.link_speed = RTL_LINK_FULL;
    c.link_buffer_bytes = 0;
    assert_int_equal(link_init(&l, &c), -1);
}

PL_TEST_MAIN(NULL, NULL, test_drain_rate, test_quiet_room, test_line_bytes, test_teapot_320x240, test_none_is_golden,
             test_skip_equal, test_keys)
