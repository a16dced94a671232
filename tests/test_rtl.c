/* test_rtl.c - engine rtl end to end: agreement with the float engine at wide
 * formats, no holes at the defaults, golden frame checksums and cycle counts,
 * sensitivity to the design's throughput, accounting invariants. */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pl_test.h"
#include "fixture.h"
#include "goldens.h"
#include "refimage.h"

static void render(fixture_t *fx, const engine_t *eng, const rtl_config_t *hw, framebuffer_t *fb, engine_stats_t *st)
{
    fixture_render(fx, eng, hw, 0, NULL, NULL, fb, st);
}

static void wide_proj(rtl_config_t *c, rtl_projection_t proj)
{
    /* About 20 fraction bits everywhere, within the blocks' 48-bit datapath
     * limits (xy and z widths plus sg.frac_bits). */
    rtl_config_default(c);
    c->su_projection = proj;
    c->h.frac_bits = 25;
    c->xy.frac_bits = 16;
    c->z.frac_bits = 30;
    c->w.frac_bits = 26;
    c->a.frac_bits = 16;
    c->sg_frac_bits = 8;
}

static uint64_t mask_diff(const framebuffer_t *a, const framebuffer_t *b, uint64_t *off_silhouette)
{
    uint64_t n = 0, far = 0;
    int w = a->width, h = a->height;
    for (int j = 0; j < h; j++)
        for (int i = 0; i < w; i++) {
            size_t k = (size_t)j * w + i;
            if (a->mask[k] == b->mask[k])
                continue;
            n++;
            /* A silhouette pixel has a neighbour on the other side in the reference. */
            int edge = 0;
            for (int dj = -1; dj <= 1; dj++)
                for (int di = -1; di <= 1; di++) {
                    int x = i + di, y = j + dj;
                    if (x >= 0 && y >= 0 && x < w && y < h && b->mask[(size_t)y * w + x] != b->mask[k])
                        edge = 1;
                }
            far += (uint64_t)!edge;
        }
    *off_silhouette = far;
    return n;
}

/* The twin: at wide formats rtl and float subdivide alike. In the paper's
 * mode a few silhouette pixels may differ (the quantised polynomial pieces
 * straddle sample centres); in exact mode the same splits and no pixel. */
static void agrees_wide(rtl_projection_t proj, uint64_t *diff_out, uint64_t *far_out, uint64_t *maxc_out,
                        uint64_t *splits_r, uint64_t *splits_f)
{
    fixture_t fx;
    fixture_setup(&fx, "teapot", 512, 512);
    rtl_config_t hw;
    wide_proj(&hw, proj);
    framebuffer_t fr, ff;
    engine_stats_t sr, sf;
    render(&fx, &engine_rtl, &hw, &fr, &sr);
    render(&fx, &engine_float, &hw, &ff, &sf); /* the same projection and tolerance */
    uint64_t far, diff = mask_diff(&fr, &ff, &far);
    uint64_t maxc = 0, nc = 0;
    for (size_t k = 0; k < (size_t)512 * 512; k++)
        if (fr.mask[k] && ff.mask[k]) {
            for (int c = 0; c < 3; c++) {
                uint64_t dc = (uint64_t)abs((int)fr.rgb[3 * k + c] - (int)ff.rgb[3 * k + c]);
                maxc = dc > maxc ? dc : maxc;
            }
            nc++;
        }
    printf("# wide formats, %s: rtl covers %llu, float %llu; %llu pixels differ, %llu away from a silhouette; "
           "splits %llu vs %llu, flat %llu vs %llu; max colour difference %llu\n",
           proj == RTL_PROJ_EXACT ? "exact" : "affine", (unsigned long long)sr.covered_pixels,
           (unsigned long long)sf.covered_pixels, (unsigned long long)diff, (unsigned long long)far,
           (unsigned long long)sr.splits, (unsigned long long)sf.splits, (unsigned long long)sr.flat_pieces,
           (unsigned long long)sf.flat_pieces, (unsigned long long)maxc);
    *diff_out = diff;
    *far_out = far;
    *maxc_out = maxc;
    *splits_r = sr.splits;
    *splits_f = sf.splits;
    fb_free(&fr);
    fb_free(&ff);
    fixture_teardown(&fx);
}

static void test_agrees_with_float_wide(void **state)
{
    (void)state;
    uint64_t diff, far, maxc, sr, sf;
    agrees_wide(RTL_PROJ_AFFINE, &diff, &far, &maxc, &sr, &sf);
    assert_true(diff <= 8);
    assert_int_equal(far, 0);
    assert_true(maxc <= 2); /* corner intensities agree to the 8-bit output */
    agrees_wide(RTL_PROJ_EXACT, &diff, &far, &maxc, &sr, &sf);
    assert_int_equal(sr, sf); /* the same splits */
    assert_int_equal(diff, 0);
    assert_true(maxc <= 2);
}

static void check_no_holes(const char *name, int size, const view_t *over)
{
    fixture_t fx;
    fixture_setup_ex(&fx, name, size, size, &fixture_light, over);
    framebuffer_t fb;
    engine_stats_t st;
    render(&fx, &engine_rtl, NULL, &fb, &st);
    /* The defaults draw the exact perspective image: holes and strays
     * against the true image (reference_mask's exact surface). */
    uint64_t holes, strays;
    reference_holes(&fx.scene, &fx.view, 64, 0, fb.mask, &holes, &strays);
    printf("# rtl defaults, %s %dx%d: covers %llu, holes %llu, strays %llu, depth-limit hits %llu\n", name, size, size,
           (unsigned long long)st.covered_pixels, (unsigned long long)holes, (unsigned long long)strays,
           (unsigned long long)st.depth_capped);
    assert_int_equal(holes, 0);
    assert_int_equal(strays, 0);
    fb_free(&fb);
    fixture_teardown(&fx);
}

static void test_no_holes_at_defaults(void **state)
{
    (void)state;
    check_no_holes("teapot", 512, NULL);
    view_t v = {.eye = {0, -6, 7}, .look_at = {0, 0, 2.5}};
    check_no_holes("teapot", 1024, &v);
    check_no_holes("teacup", 256, NULL);
}

static uint32_t fnv1a(const uint8_t *p, size_t n)
{
    uint32_t h = 2166136261u;
    for (size_t k = 0; k < n; k++)
        h = (h ^ p[k]) * 16777619u;
    return h;
}

/* The golden frames (tests/goldens.h), both projection modes. */
static void test_golden(void **state)
{
    (void)state;
    int regen = getenv("PL_GOLDEN_PRINT") != NULL;
    for (size_t g = 0; g < PL_GOLDEN_COUNT; g++) {
        const pl_golden_t *gold = &pl_goldens[g];
        fixture_t fx;
        fixture_setup(&fx, gold->scene, 256, 256);
        framebuffer_t fb;
        engine_stats_t st;
        rtl_config_t hw;
        rtl_config_default(&hw);
        hw.su_projection = gold->proj;
        render(&fx, &engine_rtl, &hw, &fb, &st);
        uint32_t sum = fnv1a(fb.rgb, (size_t)256 * 256 * 3);
        printf("# golden %s %s 256x256: checksum 0x%08x, cycles %llu (PL_GOLDEN_PRINT=1 prints without checking)\n",
               gold->scene, gold->proj == RTL_PROJ_EXACT ? "exact" : "affine", sum,
               (unsigned long long)fixture_rtl(&st)->hw.cycles_total);
        if (!regen) {
            assert_int_equal(sum, gold->checksum);
            assert_int_equal(fixture_rtl(&st)->hw.cycles_total, gold->cycles);
        }
        fb_free(&fb);
        fixture_teardown(&fx);
    }
}

FIXTURE_TEST(test_accounting, "teapot", 320, 240)
{
    framebuffer_t fb, fb2;
    engine_stats_t st, st2;
    render(fx, &engine_rtl, NULL, &fb, &st);
    const rtl_report_t *r = &fixture_rtl(&st)->hw;
    assert_int_equal((rtl_stats_of(&st) != NULL), 1);
    for (int u = 0; u < RTL_NUNITS; u++) {
        const unit_stats_t *x = &r->unit[u];
        assert_int_equal(x->busy + x->stall_in + x->stall_out + x->idle, r->cycles_total);
    }
    /* Every piece the SU saw was split, culled, returned or made flat. */
    uint64_t in = r->ps.sorted + r->ps.returned; /* pieces PS sent: host patches and returns */
    assert_int_equal(in + r->su.splits, r->su.flat + r->su.culled + r->su.returned);
    assert_int_equal(r->su.quads_out, r->su.flat);
    assert_int_equal(r->sg.quads_in, r->su.quads_out);
    assert_int_equal(r->zb.lines, 240);
    assert_int_equal(r->lo.lines, 240);
    assert_int_equal(r->mem[MEM_FB].write_bytes, (uint64_t)320 * 240 * 3);
    assert_int_equal(r->mem[MEM_FB].read_bytes, 0);
    assert_true(r->mem[MEM_PATCH].read_bytes > 0);
    assert_true(r->lower_bound <= r->cycles_total);
    assert_int_equal(r->zb.pixels_tested, r->zb.pixels_written + r->zb.depth_rejects);
    assert_int_equal(st.covered_pixels, fb_covered(&fb));
    /* Deterministic: the same frame twice gives the same image and the same counts. */
    render(fx, &engine_rtl, NULL, &fb2, &st2);
    assert_memory_equal(fb.rgb, fb2.rgb, (size_t)320 * 240 * 3);
    assert_memory_equal(&fixture_rtl(&st)->hw, &fixture_rtl(&st2)->hw, sizeof fixture_rtl(&st)->hw);
    fb_free(&fb);
    fb_free(&fb2);
}

FIXTURE_TEST(test_sensitivity, "teapot", 256, 256)
{
    rtl_config_t base, more;
    rtl_config_default(&base);
    base.su_projection = RTL_PROJ_AFFINE; /* the paper's mode: these values */
    framebuffer_t fb;
    engine_stats_t s0, s1;
    render(fx, &engine_rtl, &base, &fb, &s0);
    fb_free(&fb);
    /* Twice the adders: TEST and SPLIT take about half the cycles; shading does not change. */
    more = base;
    more.su_adders *= 2;
    render(fx, &engine_rtl, &more, &fb, &s1);
    fb_free(&fb);
    double r_su = (double)fixture_rtl(&s1)->hw.unit[U_SU].busy / (double)fixture_rtl(&s0)->hw.unit[U_SU].busy;
    printf("# su.adders %d -> %d: SU busy %llu -> %llu (x%.3f), frame %llu -> %llu cycles\n", base.su_adders,
           more.su_adders, (unsigned long long)fixture_rtl(&s0)->hw.unit[U_SU].busy, (unsigned long long)fixture_rtl(&s1)->hw.unit[U_SU].busy, r_su,
           (unsigned long long)fixture_rtl(&s0)->hw.cycles_total, (unsigned long long)fixture_rtl(&s1)->hw.cycles_total);
    assert_int_equal(fixture_rtl(&s0)->hw.su.splits, fixture_rtl(&s1)->hw.su.splits); /* same work */
    assert_true(r_su > 0.5 && r_su < 0.85);
    assert_true(fixture_rtl(&s1)->hw.cycles_total <= fixture_rtl(&s0)->hw.cycles_total);
    /* Twice the pixels per clock: the pixel loop halves, the span set-up stays. */
    more = base;
    more.zb_pixels_per_clock *= 2;
    render(fx, &engine_rtl, &more, &fb, &s1);
    fb_free(&fb);
    double r_zb = (double)fixture_rtl(&s1)->hw.unit[U_ZB].busy / (double)fixture_rtl(&s0)->hw.unit[U_ZB].busy;
    printf("# zb.pixels_per_clock %d -> %d: ZB busy %llu -> %llu (x%.3f), frame %llu -> %llu cycles\n",
           base.zb_pixels_per_clock, more.zb_pixels_per_clock, (unsigned long long)fixture_rtl(&s0)->hw.unit[U_ZB].busy,
           (unsigned long long)fixture_rtl(&s1)->hw.unit[U_ZB].busy, r_zb, (unsigned long long)fixture_rtl(&s0)->hw.cycles_total,
           (unsigned long long)fixture_rtl(&s1)->hw.cycles_total);
    assert_int_equal(fixture_rtl(&s0)->hw.zb.pixels_tested, fixture_rtl(&s1)->hw.zb.pixels_tested);
    assert_true(r_zb > 0.5 && r_zb < 0.9);
    assert_true(fixture_rtl(&s1)->hw.cycles_total <= fixture_rtl(&s0)->hw.cycles_total);
}

FIXTURE_TEST(test_overflow_reported, "teapot", 256, 256)
{
    rtl_config_t hw;
    rtl_config_default(&hw);
    hw.su_projection = RTL_PROJ_AFFINE; /* the paper's mode: these values */
    hw.sg_max_active = 4;
    render_opts_t o;
    render_opts_default(&o);
    rtl_opts_t x;
    rtl_opts_init(&x, &hw);
    o.ext = &x.ext;
    framebuffer_t fb;
    engine_stats_t st;
    pl_diag_t d;
    assert_int_equal(fixture_render_diag(fx, &engine_rtl, &o, &fb, &st, &d), PL_ERR_RANGE);
    assert_non_null(strstr(d.msg, "sg.max_active"));
    assert_true(fixture_rtl(&st)->hw.sg.overflow > 0);
    fb_free(&fb);
}

/* fmt.xy_int_bits must hold the frame: a 512x512 frame needs |x| <= 513,
 * which 9 integer bits (510) do not; refused, naming the key, before any
 * piece is silently dropped. 10 bits render. */
FIXTURE_TEST(test_xy_range_vs_frame, "teapot", 512, 512)
{
    rtl_config_t hw;
    rtl_config_default(&hw);
    hw.xy.int_bits = 9;
    render_opts_t o;
    fixture_opts(&o, &hw, 0, NULL, NULL);
    framebuffer_t fb;
    assert_int_equal(fb_alloc(&fb, 512, 512), PL_OK);
    engine_stats_t st;
    fixture_stats(&st);
    pl_diag_t d = {0};
    assert_int_equal(engine_rtl.render(&fx->ss, &fx->cam, &o, &fb, &st, &d), PL_ERR_RANGE);
    assert_non_null(strstr(d.msg, "fmt.xy_int_bits"));
    hw.xy.int_bits = 10;
    fixture_stats(&st);
    assert_int_equal(engine_rtl.render(&fx->ss, &fx->cam, &o, &fb, &st, &d), PL_OK);
    assert_int_equal(fixture_rtl(&st)->guard_dropped, 0);
    fb_free(&fb);
}

/* The rows engine rtl announces as final (render_opts_t.rows_done, which the
 * CLI's PNG encoder reads while the frame is drawn) are final: a copy taken
 * at each call equals the finished frame, the calls grow to the height, and
 * they come during the frame, not all at its end. With and without
 * sub-scan-line samples (two sample rows a pixel row), and on a failed
 * frame the last call is -1, before the engine clears the framebuffer. */
typedef struct rows_rec {
    const framebuffer_t *fb;
    uint8_t *copy;
    int told, calls, failed;
} rows_rec_t;

static void on_rows(void *ctx, int n)
{
    rows_rec_t *r = ctx;
    if (n < 0) {
        r->failed++;
        return;
    }
    assert_true(n > r->told);
    assert_true(n <= r->fb->height);
    size_t stride = (size_t)r->fb->width * 3;
    memcpy(r->copy + (size_t)r->told * stride, r->fb->rgb + (size_t)r->told * stride, (size_t)(n - r->told) * stride);
    r->told = n;
    r->calls++;
}

static void rows_case(fixture_t *fx, int aa, uint64_t cycle_cap)
{
    rtl_config_t hw;
    rtl_config_default(&hw);
    hw.zb_aa_samples = aa;
    if (cycle_cap)
        hw.sim_cycle_cap = cycle_cap;
    render_opts_t o;
    fixture_opts(&o, &hw, 0, NULL, NULL);
    int w = fx->view.width, h = fx->view.height;
    framebuffer_t fb;
    assert_int_equal(fb_alloc(&fb, w, h), PL_OK);
    rows_rec_t rec = {&fb, calloc((size_t)w * (size_t)h, 3), 0, 0, 0};
    assert_non_null(rec.copy);
    o.rows_done = on_rows;
    o.rows_ctx = &rec;
    engine_stats_t st;
    fixture_stats(&st);
    pl_diag_t d = {0};
    int rc = engine_rtl.render(&fx->ss, &fx->cam, &o, &fb, &st, &d);
    if (cycle_cap) {
        assert_int_equal(rc, PL_ERR_RANGE);
        assert_non_null(strstr(d.msg, "sim.cycle_cap"));
        assert_int_equal(rec.failed, 1);
        assert_true(rec.told > 0 && rec.told < h); /* some rows were out before it failed */
    } else {
        assert_int_equal(rc, PL_OK);
        assert_int_equal(rec.failed, 0);
        assert_int_equal(rec.told, h);
        assert_true(rec.calls >= h / 32);
        assert_memory_equal(rec.copy, fb.rgb, (size_t)w * (size_t)h * 3);
        printf("# rows_done, zb.aa_samples = %d: %d calls over %d rows\n", aa, rec.calls, h);
    }
    free(rec.copy);
    fb_free(&fb);
}

FIXTURE_TEST(test_rows_final_as_announced, "teapot", 256, 192)
{
    rows_case(fx, 1, 0);
    rows_case(fx, 2, 0);
    /* half the frame's cycles: rows are out when it stops */
    rtl_config_t hw;
    rtl_config_default(&hw);
    framebuffer_t fb;
    engine_stats_t st;
    render(fx, &engine_rtl, &hw, &fb, &st);
    uint64_t total = fixture_rtl(&st)->hw.cycles_total;
    fb_free(&fb);
    rows_case(fx, 1, total / 2);
}

/* LO's depth words come back as floats: word * 2^-z_bits where covered, 1.0
 * where not, whole blocks and the tail alike (333 x 197 is not a multiple of
 * the host's block of 1024); and they are the depths engine float finds, to
 * the format's step and the pieces' flatness. */
FIXTURE_TEST(test_depth_words_to_floats, "teapot", 333, 197)
{
    rtl_config_t hw;
    rtl_config_default(&hw);
    framebuffer_t fr, ff;
    engine_stats_t sr, sf;
    render(fx, &engine_rtl, &hw, &fr, &sr);
    render(fx, &engine_float, &hw, &ff, &sf);
    size_t npx = (size_t)333 * 197, both = 0;
    double scale = ldexp(1.0, (int)hw.z.frac_bits), maxd = 0.0;
    for (size_t q = 0; q < npx; q++) {
        if (!fr.mask[q]) {
            assert_true(fr.depth[q] == 1.0f);
            continue;
        }
        double w = (double)fr.depth[q] * scale;
        assert_true(w >= 0.0 && w < scale && w == floor(w)); /* a word of the format, exactly */
        if (ff.mask[q]) {
            double dd = fabs((double)fr.depth[q] - (double)ff.depth[q]);
            maxd = dd > maxd ? dd : maxd;
            both++;
        }
    }
    printf("# depth: %zu pixels covered by both engines, largest difference %.3g\n", both, maxd);
    assert_true(both > npx / 8);
    assert_true(maxd < 1e-3);
    fb_free(&fr);
    fb_free(&ff);
}

PL_TEST_MAIN(NULL, NULL, test_agrees_with_float_wide, test_no_holes_at_defaults, test_golden, test_accounting,
             test_xy_range_vs_frame, test_sensitivity, test_overflow_reported,
             test_rows_final_as_announced, test_depth_words_to_floats)
