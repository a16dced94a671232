/* test_vis.c - the visibility modes and transparency (docs/visibility.md,
 * rtl_model/zb_vis.h, src/engines/vis_float.h), in engines float and rtl:
 *  - x-before-z and z-before-x give the z-buffer's opaque frame bit for bit
 *    (colour, coverage, depth) on the tea set, on random overlapping and
 *    intersecting patches and on the sphere, in both engines;
 *  - their work moves the way the algorithms say: x-before-z paints each
 *    visible pixel once and compares depths far less often than the
 *    z-buffer tests them; z-before-x paints every span pixel;
 *  - two layers with known colours blend to alpha c_near + (1 - alpha)
 *    alpha c_far (exact fixed point in rtl, within one level in float), and a
 *    layer split by a curved seam blends once there (zb.merge_depth);
 *  - a full span buffer fails the frame naming zb.span_buffer; bad
 *    configurations and CLI values are refused. */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pl_test.h"
#include "blockbench.h"
#include "fifo.h"
#include "fixture.h"
#include "lo.h"
#include "mem.h"
#include "runcli.h"
#include "synth.h"
#include "zb.h"
#include "zb_vis.h"

static const engine_t *const engines[2] = {&engine_rtl, &engine_float};

static int render_vis(const fixture_t *fx, const engine_t *eng, const rtl_config_t *hw, vis_mode_t vis, double alpha,
                      framebuffer_t *fb, engine_stats_t *st)
{
    render_opts_t o;
    fixture_opts(&o, hw, 0, NULL, NULL);
    o.visibility = vis;
    o.alpha = alpha;
    return fixture_render_opts(fx, eng, &o, fb, st);
}

static void assert_same_frame(const framebuffer_t *a, const framebuffer_t *b)
{
    size_t npx = (size_t)a->width * (size_t)a->height;
    assert_memory_equal(a->mask, b->mask, npx);
    assert_memory_equal(a->rgb, b->rgb, npx * 3);
    assert_memory_equal(a->depth, b->depth, npx * sizeof *a->depth);
}

/* Each mode against the z-buffer in both engines, and the work counters'
 * directions. */
static void check_modes(const fixture_t *fx, const char *what)
{
    for (int e = 0; e < 2; e++) {
        framebuffer_t fz, fxz, fzx;
        engine_stats_t sz, sxz, szx;
        assert_int_equal(render_vis(fx, engines[e], NULL, VIS_ZBUFFER, 1.0, &fz, &sz), PL_OK);
        assert_int_equal(render_vis(fx, engines[e], NULL, VIS_X_BEFORE_Z, 1.0, &fxz, &sxz), PL_OK);
        assert_int_equal(render_vis(fx, engines[e], NULL, VIS_Z_BEFORE_X, 1.0, &fzx, &szx), PL_OK);
        print_message("# %s %s: covered %llu, span pixels %llu; writes zbuffer %llu, x-before-z %llu, "
                      "z-before-x %llu; x-before-z compares %llu, tests %llu; z-before-x segments %llu\n",
                      what, engines[e]->name, (unsigned long long)sz.covered_pixels,
                      (unsigned long long)sz.span_pixels, (unsigned long long)sz.pixels_written,
                      (unsigned long long)sxz.pixels_written, (unsigned long long)szx.pixels_written,
                      (unsigned long long)sxz.vis_depth_compares, (unsigned long long)sxz.vis_isect_tests,
                      (unsigned long long)szx.vis_segments);
        assert_true(sz.covered_pixels > 0);
        assert_same_frame(&fz, &fxz);
        assert_same_frame(&fz, &fzx);
        /* the same spans reach the resolve as reach the z-buffer */
        assert_int_equal(sxz.span_pixels, sz.span_pixels);
        assert_int_equal(szx.span_pixels, sz.span_pixels);
        assert_int_equal(sz.vis_spans, 0);
        assert_true(sxz.vis_spans > 0 && sxz.vis_spans == szx.vis_spans);
        /* x-before-z: only visible pixels, once each; far fewer depth compares
         * than the z-buffer's one per span pixel */
        assert_int_equal(sxz.pixels_written, sz.covered_pixels);
        assert_int_equal(sxz.vis_overdraw, 0);
        assert_true(sxz.vis_depth_compares < sz.span_pixels / 2);
        assert_true(sxz.vis_isect_tests > 0);
        /* z-before-x: every span pixel painted; the overdraw is the rest */
        assert_int_equal(szx.pixels_written, sz.span_pixels);
        assert_int_equal(szx.vis_overdraw, szx.pixels_written - sz.covered_pixels);
        assert_true(szx.vis_segments > 0);
        /* the z-buffer writes somewhere in between */
        assert_true(sz.pixels_written >= sz.covered_pixels && sz.pixels_written <= sz.span_pixels);
        if (engines[e] == &engine_rtl) {
            assert_int_equal(fixture_rtl(&sz)->hw.zb.vis.resolve_cycles, 0);
            assert_true(fixture_rtl(&sxz)->hw.zb.vis.resolve_cycles > 0 && fixture_rtl(&szx)->hw.zb.vis.resolve_cycles > 0);
            assert_int_equal(fixture_rtl(&sxz)->hw.zb.vis.span_overflow, 0);
            /* the z-buffer's per-pixel cost is gone: its busy cycles were spans
             * times set-up plus pixels; the modes' are set-up plus the resolve */
            uint64_t setup = fixture_rtl(&sz)->hw.zb.spans * 2u;
            assert_int_equal(fixture_rtl(&sz)->hw.unit[U_ZB].busy, setup + fixture_rtl(&sz)->hw.zb.pixels_tested + fixture_rtl(&sz)->hw.zb.lines);
            assert_int_equal(fixture_rtl(&sxz)->hw.unit[U_ZB].busy, setup + fixture_rtl(&sxz)->hw.zb.vis.resolve_cycles + fixture_rtl(&sxz)->hw.zb.lines);
            assert_int_equal(fixture_rtl(&szx)->hw.unit[U_ZB].busy, setup + fixture_rtl(&szx)->hw.zb.vis.resolve_cycles + fixture_rtl(&szx)->hw.zb.lines);
            assert_true(fixture_rtl(&sxz)->hw.zb.vis.span_buffer_bytes > 0);
        }
        fb_free(&fz);
        fb_free(&fxz);
        fb_free(&fzx);
    }
}

FIXTURE_TEST(test_teapot, "teapot", 256, 256)
{
    check_modes(fx, "teapot 256x256");
}

/* Engine float combines the opaque modes with anti-aliasing (per-sample
 * visibility on the N x N grid): the same frame as the z-buffer with --aa. */
FIXTURE_TEST(test_float_aa, "teapot", 96, 72)
{
    framebuffer_t f[3];
    engine_stats_t st[3];
    static const vis_mode_t modes[3] = {VIS_ZBUFFER, VIS_X_BEFORE_Z, VIS_Z_BEFORE_X};
    for (int m = 0; m < 3; m++) {
        render_opts_t o;
        fixture_opts(&o, NULL, 0, NULL, NULL);
        o.visibility = modes[m];
        o.aa = 4;
        assert_int_equal(fixture_render_opts(fx, &engine_float, &o, &f[m], &st[m]), PL_OK);
        assert_int_equal(st[m].aa_samples, 16);
    }
    assert_true(st[0].covered_pixels > 0);
    assert_true(st[1].vis_spans > 0);
    assert_same_frame(&f[0], &f[1]);
    assert_same_frame(&f[0], &f[2]);
    for (int m = 0; m < 3; m++)
        fb_free(&f[m]);
}

static void test_teacup_teaspoon(void **state)
{
    (void)state;
    fixture_t fx;
    fixture_setup(&fx, "teacup", 200, 150);
    check_modes(&fx, "teacup 200x150");
    fixture_teardown(&fx);
    fixture_setup(&fx, "teaspoon", 200, 150);
    check_modes(&fx, "teaspoon 200x150");
    fixture_teardown(&fx);
}

/* Random patches overlap and cut through each other everywhere: many spans
 * intersect on a line, where visibility switches inside a span. */
static void test_random_intersecting(void **state)
{
    (void)state;
    fixture_t fx;
    memset(&fx, 0, sizeof fx);
    assert_int_equal(scene_synthetic(60, 7, &fx.scene), PL_OK);
    fx.view.width = 160;
    fx.view.height = 120;
    camera_default_view(&fx.scene, &fx.view);
    fx.view.light = fixture_light;
    assert_int_equal(camera_init(&fx.cam, &fx.view, NULL), PL_OK);
    assert_int_equal(camera_project_scene(&fx.cam, &fx.scene, &fx.ss, NULL), PL_OK);
    check_modes(&fx, "random:60:7 160x120");
    fixture_teardown(&fx);
    fixture_setup(&fx, "sphere", 96, 96);
    check_modes(&fx, "sphere 96x96");
    fixture_teardown(&fx);
}

/* ---------------------------------------------------------------- two layers */

/* A planar patch over x in [x0, x1] (or, with seam, from the curve x = seam_j
 * at v = j/3), y in [y0, y1], z = z0 + zx x. */
static void plane(patch_t *p, double x0, double x1, double y0, double y1, double z0, double zx, const double *seam_lo,
                  const double *seam_hi)
{
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            double lo = seam_lo ? seam_lo[j] : x0, hi = seam_hi ? seam_hi[j] : x1;
            double x = lo + (hi - lo) * i / 3.0, y = y0 + (y1 - y0) * j / 3.0;
            p->p[i][j] = v3(x, y, z0 + zx * x);
        }
}

/* Scene with the near layer (a tilted plane) and/or the far layer (two
 * patches meeting at a curved seam, so their edge covers overlap there). */
static void layers(fixture_t *fx, int near, int far)
{
    static const double seam[4] = {0.2, 0.5, -0.1, 0.2};
    memset(fx, 0, sizeof *fx);
    fx->scene.count = (size_t)(near + 2 * far);
    fx->scene.patches = calloc(fx->scene.count, sizeof *fx->scene.patches);
    assert_non_null(fx->scene.patches);
    snprintf(fx->scene.name, sizeof fx->scene.name, "layers");
    size_t k = 0;
    if (far) {
        plane(&fx->scene.patches[k++], -1.0, 0.0, -1.0, 1.0, 0.0, 0.0, NULL, seam);
        plane(&fx->scene.patches[k++], 0.0, 0.7, -1.0, 1.0, 0.0, 0.0, seam, NULL);
        for (int j = 0; j < 4; j++) /* the second patch's outer edge at x = 0.7 */
            fx->scene.patches[k - 1].p[3][j].x = 0.7;
    }
    if (near)
        plane(&fx->scene.patches[k++], -0.2, 1.4, -0.6, 0.6, 1.0, 0.3, NULL, NULL);
    fx->view = (view_t){.eye = v3(0.2, 0.0, 10.0), .look_at = v3(0.2, 0.0, 0.0), .up = v3(0, 1, 0),
                        .fov_deg = 30.0, .width = 96, .height = 96, .light = v3(0.0, 0.0, 1.0)};
    assert_int_equal(camera_init(&fx->cam, &fx->view, NULL), PL_OK);
    assert_int_equal(camera_project_scene(&fx->cam, &fx->scene, &fx->ss, NULL), PL_OK);
}

/* ZB's blend of c over c_old with alpha al (u1.12), as zb_vis.h states it. */
static int blend_fx(int al, int c, int c_old) { return (al * c + (4096 - al) * c_old + 2048) >> 12; }

static void test_two_layers(void **state)
{
    (void)state;
    const double alpha = 0.6;
    const int al = (int)nearbyint(alpha * 4096.0);
    fixture_t fn, ff, fb;
    layers(&fn, 1, 0);
    layers(&ff, 0, 1);
    layers(&fb, 1, 1);
    for (int e = 0; e < 2; e++) {
        framebuffer_t on, of, ob, tb;
        engine_stats_t sn, sf, sb, st;
        assert_int_equal(render_vis(&fn, engines[e], NULL, VIS_ZBUFFER, 1.0, &on, &sn), PL_OK);
        assert_int_equal(render_vis(&ff, engines[e], NULL, VIS_ZBUFFER, 1.0, &of, &sf), PL_OK);
        assert_int_equal(render_vis(&fb, engines[e], NULL, VIS_ZBUFFER, 1.0, &ob, &sb), PL_OK);
        assert_int_equal(render_vis(&fb, engines[e], NULL, VIS_Z_BEFORE_X, alpha, &tb, &st), PL_OK);
        size_t npx = (size_t)on.width * (size_t)on.height;
        uint64_t both = 0, near_only = 0, far_only = 0;
        int worst = 0;
        for (size_t q = 0; q < npx; q++) {
            int mn = on.mask[q], mf = of.mask[q];
            assert_int_equal(tb.mask[q], mn | mf);
            assert_int_equal(ob.mask[q], mn | mf);
            both += (uint64_t)(mn && mf);
            near_only += (uint64_t)(mn && !mf);
            far_only += (uint64_t)(!mn && mf);
            for (int c = 0; c < 3; c++) {
                int cn = on.rgb[3 * q + c], cf = of.rgb[3 * q + c], got = tb.rgb[3 * q + c];
                if (!mn && !mf) {
                    assert_int_equal(got, 0);
                    continue;
                }
                if (mn) /* opaque: the near layer hides the far one */
                    assert_int_equal(ob.rgb[3 * q + c], cn);
                int want;
                if (engines[e] == &engine_rtl) {
                    want = mn && mf ? blend_fx(al, cn, blend_fx(al, cf, 0)) : blend_fx(al, mn ? cn : cf, 0);
                    assert_int_equal(got, want);
                } else {
                    /* alpha C_n + (1 - alpha) alpha C_f, C within half a level of the opaque one */
                    double vn = cn / 255.0, vf = cf / 255.0;
                    double v = mn && mf ? alpha * vn + (1 - alpha) * alpha * vf : alpha * (mn ? vn : vf);
                    want = (int)lrint(v * 255.0);
                    int d = abs(got - want);
                    worst = d > worst ? d : worst;
                    assert_true(d <= 1);
                }
            }
        }
        print_message("# two layers, %s: %llu px both, %llu near only, %llu far only; float worst %d level\n",
                      engines[e]->name, (unsigned long long)both, (unsigned long long)near_only,
                      (unsigned long long)far_only, worst);
        assert_true(both > 300 && near_only > 300 && far_only > 500);
        if (engines[e] == &engine_rtl) { /* the seam was met, and blended once */
            assert_true(fixture_rtl(&st)->hw.zb.vis.merges > 0);
            assert_int_equal(fixture_rtl(&st)->hw.zb.vis.blends, st.span_pixels);
        }
        fb_free(&on);
        fb_free(&of);
        fb_free(&ob);
        fb_free(&tb);
    }
    fixture_teardown(&fn);
    fixture_teardown(&ff);
    fixture_teardown(&fb);
}

/* A transparent teapot: the layers behind show (brighter than the opaque
 * front where they add), the silhouette is the opaque one, float and rtl
 * agree closely. */
FIXTURE_TEST(test_transparent_teapot, "teapot", 128, 128)
{
    framebuffer_t fr, ff, fo;
    engine_stats_t sr, sf, so;
    assert_int_equal(render_vis(fx, &engine_rtl, NULL, VIS_Z_BEFORE_X, 0.6, &fr, &sr), PL_OK);
    assert_int_equal(render_vis(fx, &engine_float, NULL, VIS_Z_BEFORE_X, 0.6, &ff, &sf), PL_OK);
    assert_int_equal(render_vis(fx, &engine_rtl, NULL, VIS_ZBUFFER, 1.0, &fo, &so), PL_OK);
    size_t npx = 128u * 128u;
    assert_memory_equal(fr.mask, fo.mask, npx);
    assert_memory_equal(fr.depth, fo.depth, npx * sizeof *fr.depth); /* the nearest layer's depth */
    uint64_t diff = 0, n = 0, changed = 0;
    for (size_t q = 0; q < npx; q++) {
        if (!fr.mask[q])
            continue;
        n++;
        for (int c = 0; c < 3; c++) {
            diff += (uint64_t)abs(fr.rgb[3 * q + c] - ff.rgb[3 * q + c]);
            changed += (uint64_t)(fr.rgb[3 * q + c] != fo.rgb[3 * q + c]);
        }
    }
    print_message("# transparent teapot 128x128: mean |rtl - float| %.3f levels, %llu channels differ from opaque\n",
                  (double)diff / (3.0 * (double)n), (unsigned long long)changed);
    assert_true((double)diff / (3.0 * (double)n) < 1.0);
    assert_true(changed > n); /* most pixels changed */
    assert_true(fixture_rtl(&sr)->hw.zb.vis.blends == sr.span_pixels);
    fb_free(&fr);
    fb_free(&ff);
    fb_free(&fo);
}

/* ---------------------------------------------------------------- limits */

FIXTURE_TEST(test_span_buffer_overflow, "teapot", 128, 128)
{
    rtl_config_t hw;
    rtl_config_default(&hw);
    hw.zb_span_buffer = 8;
    render_opts_t o;
    fixture_opts(&o, &hw, 0, NULL, NULL);
    o.visibility = VIS_X_BEFORE_Z;
    framebuffer_t fb;
    engine_stats_t st;
    pl_diag_t d;
    assert_int_equal(fixture_render_diag(fx, &engine_rtl, &o, &fb, &st, &d), PL_ERR_RANGE);
    assert_non_null(strstr(d.msg, "zb.span_buffer = 8"));
    assert_true(fixture_rtl(&st)->hw.zb.vis.span_overflow > 0);
    assert_int_equal(fixture_rtl(&st)->hw.zb.vis.max_spans, 8);
    /* with room, the same frame renders */
    hw.zb_span_buffer = 1024;
    fixture_stats(&st);
    assert_int_equal(engine_rtl.render(&fx->ss, &fx->cam, &o, &fb, &st, &d), PL_OK);
    assert_int_equal(fixture_rtl(&st)->hw.zb.vis.span_overflow, 0);
    assert_true(fixture_rtl(&st)->hw.zb.vis.max_spans > 8 && fixture_rtl(&st)->hw.zb.vis.max_spans <= 1024);
    /* the boundary: a buffer of exactly the most spans on a line suffices, one less does not */
    int most = (int)fixture_rtl(&st)->hw.zb.vis.max_spans;
    hw.zb_span_buffer = most;
    fixture_stats(&st);
    assert_int_equal(engine_rtl.render(&fx->ss, &fx->cam, &o, &fb, &st, &d), PL_OK);
    assert_int_equal(fixture_rtl(&st)->hw.zb.vis.max_spans, most);
    assert_int_equal(fixture_rtl(&st)->hw.zb.vis.span_buffer_bytes, ((uint64_t)most * (uint64_t)zb_vis_entry_bits(&hw) + 7) / 8);
    hw.zb_span_buffer = most - 1;
    fixture_stats(&st);
    assert_int_equal(engine_rtl.render(&fx->ss, &fx->cam, &o, &fb, &st, &d), PL_ERR_RANGE);
    assert_true(fixture_rtl(&st)->hw.zb.vis.span_overflow >= 1);
    fb_free(&fb);
}

static void test_config_checks(void **state)
{
    (void)state;
    rtl_config_t c;
    rtl_config_default(&c);
    assert_int_equal(zb_vis_check(&c), 0);
    c.zb_alpha = 2048; /* alpha with the z-buffer */
    assert_int_equal(zb_vis_check(&c), -1);
    c.zb_visibility = ZB_VIS_X_BEFORE_Z;
    assert_int_equal(zb_vis_check(&c), -1);
    c.zb_visibility = ZB_VIS_Z_BEFORE_X;
    assert_int_equal(zb_vis_check(&c), 0);
    c.zb_alpha = 4097; /* above 1.0 */
    assert_int_equal(zb_vis_check(&c), -1);
    c.zb_alpha = 4096;
    c.zb_visibility = ZB_VIS_X_BEFORE_Z;
    assert_int_equal(zb_vis_check(&c), 0); /* exactly opaque */
    c.zb_span_buffer = 0;
    assert_int_equal(zb_vis_check(&c), -1);
    c.zb_span_buffer = 1;
    c.zb_visibility = 3;
    assert_int_equal(zb_vis_check(&c), -1);
    /* the engines refuse alpha below 1 outside z-before-x */
    fixture_t fx;
    fixture_setup(&fx, "teaspoon", 32, 32);
    for (int e = 0; e < 2; e++) {
        framebuffer_t fb;
        engine_stats_t st;
        assert_int_equal(render_vis(&fx, engines[e], NULL, VIS_X_BEFORE_Z, 0.5, &fb, &st), PL_ERR_USAGE);
        fb_free(&fb);
        assert_int_equal(render_vis(&fx, engines[e], NULL, VIS_Z_BEFORE_X, 0.0, &fb, &st), PL_ERR_USAGE);
        fb_free(&fb);
    }
    fixture_teardown(&fx);
}


/* ---------------------------------------------------------------- ZB alone */

#define BW 40

/* ZB with a real LO and bus, one line of hand-made spans (x at G = 24, z at
 * 40, a at 28 fraction bits: the default formats plus sg.frac_bits 16). */
typedef struct zbench {
    rtl_config_t c;
    mem_t m;
    lo_t lo;
    zb_t z;
    fifo_t in;
    rtl_span_t ib[4];
    uint32_t depth[2][BW];
    uint8_t rgb[2][BW * 3], cov[2][BW];
    uint8_t fb[BW * 3], tcov[BW];
    uint32_t tdepth[BW];
    zb_vis_span_t spans[16];
    int32_t order[16], tmp[16];
    uint8_t mark[BW + 1], under[BW * 3];
    rtl_span_t feed[16];
    int n_feed, i_feed;
    uint64_t cycle;
} zbench_t;

static rtl_span_t hspan(double xl, double xr, double zl, double zr, double al, double ar)
{
    return blockbench_span(0, xl, xr, zl, zr, al, ar);
}

/* Runs one line of n spans and EOL through ZB in mode vis (alpha al). */
static void zbench_run(zbench_t *b, int vis, uint32_t al, const rtl_span_t *sp, int n)
{
    memset(b, 0, sizeof *b);
    rtl_config_default(&b->c);
    b->c.width = BW;
    b->c.height = 1;
    b->c.zb_visibility = vis;
    b->c.zb_alpha = al;
    b->c.zb_span_buffer = 16;
    mem_init(&b->m, b->c.mem_bus_bytes, b->c.mem_latency, b->c.mem_burst);
    fifo_init(&b->in, "sg_zb", b->ib, sizeof b->ib[0], 4);
    assert_int_equal(lo_init(&b->lo, &b->c, &b->m, b->fb, b->tdepth, b->tcov), 0);
    zb_line_t l0 = {b->depth[0], b->rgb[0], b->cov[0]}, l1 = {b->depth[1], b->rgb[1], b->cov[1]};
    assert_int_equal(zb_init(&b->z, &b->c, &b->in, &b->lo, l0, l1), 0);
    zb_vis_store_t st = {b->spans, b->order, b->tmp, b->mark, b->under};
    assert_int_equal(zb_attach_vis(&b->z, st), 0);
    for (int k = 0; k < n; k++)
        b->feed[b->n_feed++] = sp[k];
    rtl_span_t e;
    memset(&e, 0, sizeof e);
    e.kind = K_EOL;
    b->feed[b->n_feed++] = e;
    while (b->i_feed < b->n_feed || fifo_valid(&b->in) || b->z.phase != ZB_P_IDLE || b->lo.active) {
        lo_tick(&b->lo);
        zb_tick(&b->z);
        mem_tick(&b->m);
        if (b->i_feed < b->n_feed && fifo_ready(&b->in))
            fifo_push(&b->in, &b->feed[b->i_feed++]);
        fifo_sample(&b->in);
        b->cycle++;
        assert_true(b->cycle < 100000);
    }
    const unit_stats_t *u = &b->z.st.u;
    assert_int_equal(u->busy + u->stall_in + u->stall_out + u->idle, b->cycle);
}

/* Two disjoint spans: the resolve's cycles by the cost formula of zb_vis.h,
 * counted by hand. */
static void test_zb_resolve_cycles(void **state)
{
    (void)state;
    const rtl_span_t sp[2] = {hspan(2.0, 10.0, 0.5, 0.5, 1.0, 1.0), hspan(20.0, 30.0, 0.4, 0.4, 0.5, 0.5)};
    static zbench_t b;
    /* x-before-z: 1 sort compare; at pixel 2 the only active span is chosen
     * (no compare, no test) and painted to its end (8 cycles); at 20 the same
     * (10 cycles): R = 1 + 8 + 10 */
    zbench_run(&b, ZB_VIS_X_BEFORE_Z, 0, sp, 2);
    assert_int_equal(b.z.st.vis.resolve_cycles, 19);
    assert_int_equal(b.z.st.u.busy, 2 * 2 + 19 + 1); /* set-ups, the resolve, the hand-off */
    assert_int_equal(b.z.st.vis.sort_compares, 1);
    assert_int_equal(b.z.st.vis.isect_tests, 0);
    assert_int_equal(b.z.st.vis.painted, 18);
    /* z-before-x: 1 sort compare, no overlapping pair, 2 segments of one
     * span each: R = 1 + 2 + 8 + 10 */
    zbench_run(&b, ZB_VIS_Z_BEFORE_X, 0, sp, 2);
    assert_int_equal(b.z.st.vis.resolve_cycles, 21);
    assert_int_equal(b.z.st.u.busy, 2 * 2 + 21 + 1);
    assert_int_equal(b.z.st.vis.segments, 2);
    for (int i = 0; i < BW; i++)
        assert_int_equal(b.tcov[i], (i >= 2 && i < 10) || (i >= 20 && i < 30));
}

/* Two spans crossing in depth: A (left 0.2, right 0.6 over 4..28),
 * B (0.5 down to 0.3 over 8..36), crossing at x = 17.8. The z-buffer's ownership, bit for bit, in
 * both modes: A left of the crossing, B right of it, each alone outside the
 * overlap. */
static void test_zb_crossing(void **state)
{
    (void)state;
    const rtl_span_t sp[2] = {hspan(4.0, 28.0, 0.2, 0.6, 1.0, 1.0), hspan(8.0, 36.0, 0.5, 0.3, 0.5, 0.5)};
    static zbench_t ref, b;
    zbench_run(&ref, ZB_VIS_ZBUFFER, 0, sp, 2);
    /* the crossing: zA = 0.2 + (x - 4) / 60, zB = 0.5 - (x - 8) / 140: equal at x = 17.8 */
    for (int i = 0; i < BW; i++) {
        int a = i >= 4 && i < 28, bb = i >= 8 && i < 36;
        assert_int_equal(ref.tcov[i], a || bb);
        if (a || bb) /* A's colour is 255, B's 128 (half intensity) */
            assert_int_equal(ref.fb[3 * i], (a && (!bb || i + 0.5 < 17.8)) ? 255 : 128);
    }
    for (int vis = ZB_VIS_X_BEFORE_Z; vis <= ZB_VIS_Z_BEFORE_X; vis++) {
        zbench_run(&b, vis, 0, sp, 2);
        assert_memory_equal(b.fb, ref.fb, sizeof b.fb);
        assert_memory_equal(b.tdepth, ref.tdepth, sizeof b.tdepth);
        assert_memory_equal(b.tcov, ref.tcov, sizeof b.tcov);
        assert_true(b.z.st.vis.isect_tests >= 1);
    }
    /* x-before-z painted each covered pixel once and switched once at the crossing
     * (A at 4, B at 18) */
    zbench_run(&b, ZB_VIS_X_BEFORE_Z, 0, sp, 2);
    assert_int_equal(b.z.st.vis.painted, 32);
    assert_int_equal(b.z.st.vis.switches, 2);
    /* z-before-x with alpha 0.5 (2048): in the overlap the near one over the far one */
    zbench_run(&b, ZB_VIS_Z_BEFORE_X, 2048, sp, 2);
    for (int i = 8; i < 28; i++) {
        int near_a = i + 0.5 < 17.8, cn = near_a ? 255 : 128, cf = near_a ? 128 : 255;
        int under = (2048 * cf + 2048) >> 12, want = (2048 * cn + 2048 * under + 2048) >> 12;
        assert_int_equal(b.fb[3 * i], want);
    }
    assert_int_equal(b.fb[3 * 5], (2048 * 255 + 2048) >> 12); /* A alone */
    assert_int_equal(b.fb[3 * 30], (2048 * 128 + 2048) >> 12); /* B alone */
}

/* ---------------------------------------------------------------- CLI */

static void test_cli(void **state)
{
    (void)state;
    char cli[4096], dir[4096], png[4200];
    if (runcli_find_cli("test_vis", cli, sizeof cli))
        fail();
    assert_int_equal(pl_make_tmpdir("test_vis", dir, sizeof dir), 0);
    runcli_result_t *r = malloc(sizeof *r);
    assert_non_null(r);
    const struct {
        const char *args[12];
        int status;
        const char *needle;
    } cases[] = {
        {{"render", "teaspoon", "--visibility", "nope", NULL}, 2, "unknown visibility mode"},
        {{"render", "teaspoon", "--alpha", "0", NULL}, 1, "--alpha 0: out of range"},
        {{"render", "teaspoon", "--alpha", "1.5", NULL}, 1, "--alpha 1.5: out of range"},
        {{"render", "teaspoon", "--alpha", "nan", "--visibility", "z-before-x", NULL}, 1, "--alpha"},
        {{"render", "teaspoon", "--alpha", "x", NULL}, 2, "invalid value 'x' for --alpha"},
        {{"render", "teaspoon", "--alpha", "0.5", NULL}, 2, "needs --visibility z-before-x"},
        {{"render", "teaspoon", "--alpha", "0.5", "--visibility", "x-before-z", NULL}, 2, "z-before-x"},
        {{"render", "teaspoon", "--engine", "raycast", "--visibility", "x-before-z", NULL}, 2, "raycast"},
        {{"render", "teaspoon", "--visibility", NULL}, 2, "needs a value"},
        {{"render", "teaspoon", "--visibility", "x-before-z", "--hw-set", "zb.span_buffer=0", NULL}, 1,
         "zb.span_buffer"},
        {{"compare", "teaspoon", "--visibility", "z-before-x", "--alpha", "0.5", NULL}, 2, "--against float"},
        {{"compare", "teaspoon", "--visibility", "sideways", NULL}, 2, "unknown visibility mode"},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        runcli_capture(r, cli, cases[k].args, dir, NULL, 60000);
        runcli_expect(r, cases[k].status, cases[k].needle);
    }
    const char *ok[] = {"render", "teaspoon", "--size", "64x48", "--visibility", "z-before-x", "--alpha", "0.6",
                        "-o", "t.png", "-q", NULL};
    runcli_capture(r, cli, ok, dir, NULL, 60000);
    runcli_expect(r, 0, NULL);
    runcli_path(png, sizeof png, dir, "t.png");
    runcli_check_png(png, 64, 48);
    remove(png);
    const char *cmp[] = {"compare", "teaspoon", "--size", "64x48", "--visibility", "z-before-x", "--alpha", "0.6",
                         "--against", "float", "-q", NULL};
    runcli_capture(r, cli, cmp, dir, NULL, 60000);
    runcli_expect(r, 0, NULL);
    free(r);
    remove(dir);
}

PL_TEST_MAIN(NULL, NULL, test_teapot, test_teacup_teaspoon, test_float_aa, test_random_intersecting, test_two_layers,
             test_transparent_teapot, test_span_buffer_overflow, test_config_checks, test_zb_resolve_cycles,
             test_zb_crossing, test_cli)
