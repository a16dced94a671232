/* test_rtl_store.c - engine rtl's host-side storage must not change a single
 * count or pixel:
 *  - narrow slot records (rtl_model/ps.h) against wide ones, at randomised
 *    configurations, and a scene that starts narrow and has to widen on the
 *    way (values beyond 2^30);
 *  - a streamed screen scene (src/scene/sstream.h, projected a chunk at a time, as
 *    `patchline render` gives engine rtl) against the projected one, with
 *    several chunks and near-plane splits;
 *  - the slot record round trip itself, and fb_covered. */
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>

#include "pl_test.h"
#include "camera.h"
#include "fixture.h"
#include "ps.h"
#include "scene.h"
#include "sstream.h"

typedef struct {
    scene_t scene;
    camera_t cam;
    screen_scene_t ss;  /* projected */
    screen_scene_t lazy; /* streamed */
    int w, h;
} setup_t;

/* scene at w x h from its default view; eye_scale moves the eye towards
 * (< 1) the look-at point, so that patches cross the near plane. */
static void setup(setup_t *s, const char *scene, int w, int h, double eye_scale)
{
    memset(s, 0, sizeof *s);
    pl_diag_t d = {0};
    assert_int_equal(scene_load(scene, &s->scene, &d), PL_OK);
    view_t v = {0};
    v.width = w;
    v.height = h;
    camera_default_view(&s->scene, &v);
    v.eye = v3_add(v.look_at, v3_scale(v3_sub(v.eye, v.look_at), eye_scale));
    assert_int_equal(camera_init(&s->cam, &v, &d), PL_OK);
    assert_int_equal(camera_project_scene(&s->cam, &s->scene, &s->ss, &d), PL_OK);
    sstream_lazy(&s->lazy, &s->scene);
    s->w = w;
    s->h = h;
}

static void teardown(setup_t *s)
{
    screen_scene_free(&s->ss);
    scene_free(&s->scene);
}

static void render(const setup_t *s, const screen_scene_t *ss, const rtl_config_t *hw, int wide, framebuffer_t *fb,
                   engine_stats_t *st)
{
    render_opts_t o;
    render_opts_default(&o);
    rtl_opts_t x;
    rtl_opts_init(&x, hw);
    x.wide_slots = wide;
    o.ext = &x.ext;
    o.flat_tol = hw->su_flatness_px;
    fixture_stats(st);
    assert_int_equal(fb_alloc(fb, s->w, s->h), PL_OK);
    pl_diag_t d = {0};
    int rc = engine_rtl.render(ss, &s->cam, &o, fb, st, &d);
    if (rc)
        print_message("# render failed: %s\n", d.msg);
    assert_int_equal(rc, PL_OK);
}

/* Everything the frame reports, and every pixel, equal. */
static void same_frame(const setup_t *s, const framebuffer_t *fa, const engine_stats_t *sa, const framebuffer_t *fb,
                       const engine_stats_t *sb)
{
    size_t npx = (size_t)s->w * (size_t)s->h;
    assert_int_equal(fixture_rtl(sa)->hw.cycles_total, fixture_rtl(sb)->hw.cycles_total);
    assert_memory_equal(&fixture_rtl(sa)->hw, &fixture_rtl(sb)->hw, sizeof fixture_rtl(sa)->hw);
    assert_int_equal(sa->patches, sb->patches);
    assert_int_equal(sa->near_splits, sb->near_splits);
    assert_int_equal(sa->near_culled, sb->near_culled);
    assert_int_equal(fixture_rtl(sa)->guard_splits, fixture_rtl(sb)->guard_splits);
    assert_int_equal(fixture_rtl(sa)->guard_dropped, fixture_rtl(sb)->guard_dropped);
    assert_memory_equal(fixture_rtl(sa)->fmt_overflow, fixture_rtl(sb)->fmt_overflow, sizeof fixture_rtl(sa)->fmt_overflow);
    assert_memory_equal(fa->rgb, fb->rgb, npx * 3);
    assert_memory_equal(fa->mask, fb->mask, npx);
    assert_memory_equal(fa->depth, fb->depth, npx * sizeof *fa->depth);
}

static void compare(const setup_t *s, const screen_scene_t *a, int wide_a, const screen_scene_t *b, int wide_b,
                    const rtl_config_t *hw, const char *what)
{
    framebuffer_t fa, fb;
    engine_stats_t sa, sb;
    render(s, a, hw, wide_a, &fa, &sa);
    render(s, b, hw, wide_b, &fb, &sb);
    printf("# %s: %llu patches, %llu cycles, %llu pixels covered\n", what, (unsigned long long)sa.patches,
           (unsigned long long)fixture_rtl(&sa)->hw.cycles_total, (unsigned long long)sa.covered_pixels);
    assert_true(sa.covered_pixels > 0);
    same_frame(s, &fa, &sa, &fb, &sb);
    fb_free(&fa);
    fb_free(&fb);
}

/* ---- the slot records ---- */

static void test_slot_records(void **state)
{
    (void)state;
    assert_true(rtl_slot_stride(1) < rtl_slot_stride(0));
    assert_int_equal(rtl_slot_stride(0), sizeof(rtl_piece_t));
    assert_int_equal(rtl_slot_stride(1) % 8, 0);
    rtl_piece_t a, b;
    memset(&a, 0, sizeof a);
    a.kind = K_ITEM;
    a.depth = 7;
    a.ztol = 12345;
    a.pid = 999999;
    a.u0 = 0xdeadbeefu;
    a.v0 = 17;
    a.ul = 32;
    a.vl = 3;
    uint32_t x = 12345;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            for (int c = 0; c < RTL_NCOMP; c++) {
                x = x * 1103515245u + 12345u;
                a.p[i][j][c] = (fx_t)(int32_t)(x >> 1) / 2; /* within +-2^30 */
            }
    a.p[1][2][C_Z] = ((fx_t)1 << 30) - 1;
    a.p[3][0][C_X] = -((fx_t)1 << 30) + 1;
    assert_true(rtl_piece_fits_narrow(&a));
    unsigned char store[4 * sizeof(rtl_piece_t)];
    for (int narrow = 0; narrow < 2; narrow++) {
        memset(store, 0xa5, sizeof store);
        rtl_slot_put(store, narrow, 2, &a);
        memset(&b, 0x5a, sizeof b);
        rtl_slot_get(store, narrow, 2, &b);
        assert_memory_equal(&a, &b, sizeof a);
        /* record 2 only: records 1 and 3 are untouched */
        size_t st = rtl_slot_stride(narrow);
        for (size_t k = 0; k < st; k++) {
            assert_int_equal(store[st + k], 0xa5);
            assert_int_equal(store[3 * st + k], 0xa5);
        }
    }
    a.p[2][2][C_WY] = (fx_t)1 << 30;
    assert_false(rtl_piece_fits_narrow(&a));
    a.p[2][2][C_WY] = -((fx_t)1 << 30);
    assert_false(rtl_piece_fits_narrow(&a));
    a.p[2][2][C_WY] = (fx_t)1 << 40;
    assert_false(rtl_piece_fits_narrow(&a));
}

/* ---- narrow against wide slots ---- */

static uint32_t g_rng = 20261220u;
static int rnd(int lo, int hi)
{
    g_rng = g_rng * 1664525u + 1013904223u;
    return lo + (int)((g_rng >> 8) % (uint32_t)(hi - lo + 1));
}

/* A configuration drawn from ranges that keep every block busy in turn. */
static void random_config(rtl_config_t *c, char *desc, size_t cap)
{
    rtl_config_default(c);
    c->su_adders = rnd(1, 24);
    c->su_stack_depth = rnd(1, 16);
    c->ps_buffer = rnd(0, 3) == 0 ? 0 : rnd(1, 128);
    c->mem_latency = rnd(1, 120);
    c->mem_burst = rnd(1, 16);
    c->mem_bus_bytes = 4 << rnd(0, 2);
    c->fifo_ps_su = rnd(1, 6);
    c->fifo_su_ps = rnd(1, 6);
    c->fifo_su_sg = rnd(1, 6);
    c->fifo_sg_zb = rnd(1, 6);
    c->zb_pixels_per_clock = rnd(1, 4);
    c->su_shade_cycles = rnd(1, 6);
    c->sg_setup_cycles = rnd(1, 4);
    c->zb_setup_cycles = rnd(1, 4);
    c->su_rounding = (fx_round_t)rnd(0, 2);
    snprintf(desc, cap,
             "adders %d stack %d ps.buffer %d latency %d burst %d bus %d fifos %d/%d/%d/%d ppc %d shade %d sg %d zb %d "
             "rounding %d",
             c->su_adders, c->su_stack_depth, c->ps_buffer, c->mem_latency, c->mem_burst, c->mem_bus_bytes,
             c->fifo_ps_su, c->fifo_su_ps, c->fifo_su_sg, c->fifo_sg_zb, c->zb_pixels_per_clock, c->su_shade_cycles,
             c->sg_setup_cycles, c->zb_setup_cycles, (int)c->su_rounding);
}

static void test_narrow_wide_random(void **state)
{
    (void)state;
    static const char *const scenes[] = {"teapot", "teacup", "random:300:11"};
    for (int k = 0; k < 9; k++) {
        setup_t s;
        setup(&s, scenes[k % 3], 96 + 8 * k, 72 + 4 * k, 1.0);
        rtl_config_t hw;
        char desc[512], what[700];
        random_config(&hw, desc, sizeof desc);
        snprintf(what, sizeof what, "%s narrow/wide, %s", scenes[k % 3], desc);
        compare(&s, &s.ss, 0, &s.ss, 1, &hw, what);
        teardown(&s);
    }
}

static double extent(const spatch_t *p)
{
    double m = 0.0;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            m = fmax(m, fmax(fabs(p->s[i][j].x), fabs(p->s[i][j].y)));
    return m;
}

static int by_extent(const void *a, const void *b)
{
    double x = extent(a), y = extent(b);
    return x < y ? -1 : x > y;
}

/* 21 fraction bits: x, y of 512 pixels and more are 2^30 and more, so the store
 * starts narrow and widens part-way through the scene. */
static void test_widen_on_the_way(void **state)
{
    (void)state;
    setup_t s;
    setup(&s, "teapot", 1100, 1100, 1.0);
    qsort(s.ss.patches, s.ss.count, sizeof *s.ss.patches, by_extent); /* the small ones first */
    rtl_config_t hw;
    rtl_config_default(&hw);
    hw.xy.frac_bits = 21;
    hw.h.frac_bits = 22; /* su.projection = exact: xy width + h width <= 60 */
    hw.sg_frac_bits = 0;
    /* the first host patches fit narrow records (|x|, |y| < 511 px), a later one does not */
    size_t first_wide = s.ss.count;
    for (size_t k = 0; k < s.ss.count && first_wide == s.ss.count; k++)
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) {
                double x = s.ss.patches[k].s[i][j].x, y = s.ss.patches[k].s[i][j].y;
                if (x > 513.0 || y > 513.0 || x < -513.0 || y < -513.0)
                    first_wide = k;
                else
                    assert_true(k > 0 || (x < 511.0 && y < 511.0 && x > -511.0 && y > -511.0));
            }
    printf("# the first host patch beyond 2^30: %zu of %zu\n", first_wide, s.ss.count);
    assert_true(first_wide > 0 && first_wide < s.ss.count);
    compare(&s, &s.ss, 0, &s.ss, 1, &hw, "teapot 1100x1100 (small patches first) xy.frac_bits 21, narrow then widened / wide");
    teardown(&s);
}

/* ---- streamed against projected ---- */

static void test_streamed(void **state)
{
    (void)state;
    rtl_config_t hw;
    rtl_config_default(&hw);
    setup_t s;
    setup(&s, "teapot", 128, 96, 1.0);
    compare(&s, &s.lazy, 0, &s.ss, 0, &hw, "teapot streamed/projected");
    teardown(&s);

    /* Several chunks: pids offset by the chunk's start (the sideband counts
     * nothing, so compare the pieces' pids through on_piece would be longer;
     * the frame and counts must be equal). */
    setup(&s, "random:2500:5", 128, 128, 1.0);
    assert_true(s.scene.count > 2 * SSTREAM_CHUNK);
    compare(&s, &s.lazy, 0, &s.ss, 0, &hw, "random:2500:5 streamed/projected");
    teardown(&s);

    /* The eye inside the scene's bounds: near-plane splits and culls. */
    setup(&s, "teapot", 128, 96, 0.05);
    assert_true(s.ss.near_splits > 0);
    framebuffer_t fb;
    engine_stats_t st;
    render(&s, &s.lazy, &hw, 0, &fb, &st);
    assert_int_equal(st.near_splits, s.ss.near_splits);
    assert_int_equal(st.near_culled, s.ss.near_culled + s.ss.near_capped);
    assert_int_equal(st.patches, s.ss.count);
    fb_free(&fb);
    compare(&s, &s.lazy, 0, &s.ss, 1, &hw, "teapot, eye at 1/20 distance, streamed narrow/projected wide");
    teardown(&s);
}

/* The pieces engine rtl draws name their source patch (the sideband): a
 * streamed scene must give every piece the pid of the projected one. */
typedef struct {
    uint64_t n, sum, xor_;
} pid_acc_t;

static void on_piece(void *ctx, const piece_rec_t *r)
{
    pid_acc_t *a = ctx;
    a->n++;
    a->sum += (uint64_t)r->pid * 2654435761u + r->u0 * 40503u + r->v0 + r->ul * 7u + r->vl;
    a->xor_ ^= (uint64_t)r->pid << 20 ^ r->u0 ^ (uint64_t)r->v0 << 40;
}

static void test_streamed_pids(void **state)
{
    (void)state;
    setup_t s;
    setup(&s, "random:3000:9", 96, 96, 1.0);
    pid_acc_t acc[2];
    for (int k = 0; k < 2; k++) {
        memset(&acc[k], 0, sizeof acc[k]);
        render_opts_t o;
        render_opts_default(&o);
        o.on_piece = on_piece;
        o.piece_ctx = &acc[k];
        framebuffer_t fb;
        engine_stats_t st;
        fixture_stats(&st);
        assert_int_equal(fb_alloc(&fb, s.w, s.h), PL_OK);
        assert_int_equal(engine_rtl.render(k ? &s.ss : &s.lazy, &s.cam, &o, &fb, &st, NULL), PL_OK);
        fb_free(&fb);
    }
    printf("# random:3000:9: %llu pieces\n", (unsigned long long)acc[0].n);
    assert_true(acc[0].n > 100);
    assert_memory_equal(&acc[0], &acc[1], sizeof acc[0]);
    teardown(&s);
}

/* fb_covered (eight mask bytes at a time) against a byte loop, at sizes
 * that leave every remainder and with mask values beyond 1. */
static void test_fb_covered(void **state)
{
    (void)state;
    static const uint8_t vals[] = {0, 0, 0, 1, 2, 127, 128, 255};
    uint32_t x = 99;
    for (int w = 1; w <= 21; w++) {
        framebuffer_t fb;
        assert_int_equal(fb_alloc(&fb, w, 3), PL_OK);
        size_t n = (size_t)w * 3;
        uint64_t want = 0;
        for (size_t k = 0; k < n; k++) {
            x = x * 1103515245u + 12345u;
            fb.mask[k] = vals[(x >> 16) & 7];
            want += fb.mask[k] != 0;
        }
        assert_int_equal(fb_covered(&fb), want);
        fb_free(&fb);
    }
}

/* Engine rtl writes every pixel of the framebuffer (colour, mask, depth,
 * coverage): a framebuffer full of garbage gives the frame a fresh one does,
 * with anti-aliasing and the visibility modes too. */
static void test_writes_every_pixel(void **state)
{
    (void)state;
    setup_t s;
    setup(&s, "teapot", 120, 90, 1.0);
    static const struct {
        int aa;
        vis_mode_t vis;
        double alpha;
    } modes[] = {{1, VIS_ZBUFFER, 1.0}, {2, VIS_ZBUFFER, 1.0}, {4, VIS_ZBUFFER, 1.0},
                 {1, VIS_X_BEFORE_Z, 1.0}, {1, VIS_Z_BEFORE_X, 0.5}};
    size_t npx = (size_t)s.w * (size_t)s.h;
    for (size_t m = 0; m < sizeof modes / sizeof modes[0]; m++) {
        framebuffer_t fb[2];
        engine_stats_t st[2];
        for (int k = 0; k < 2; k++) {
            render_opts_t o;
            render_opts_default(&o);
            o.aa = modes[m].aa;
            o.visibility = modes[m].vis;
            o.alpha = modes[m].alpha;
            memset(&st[k], 0, sizeof st[k]);
            assert_int_equal(fb_alloc(&fb[k], s.w, s.h), PL_OK);
            assert_int_equal(fb_alloc_cov(&fb[k]), PL_OK);
            if (k) { /* garbage everywhere */
                memset(fb[k].rgb, 0xab, npx * 3);
                memset(fb[k].mask, 0x5c, npx);
                memset(fb[k].depth, 0x3d, npx * sizeof *fb[k].depth);
                memset(fb[k].cov, 0x7e, npx * sizeof *fb[k].cov);
            }
            assert_int_equal(engine_rtl.render(&s.ss, &s.cam, &o, &fb[k], &st[k], NULL), PL_OK);
        }
        assert_true(st[0].covered_pixels > 0);
        assert_int_equal(st[0].covered_pixels, st[1].covered_pixels);
        assert_memory_equal(fb[0].rgb, fb[1].rgb, npx * 3);
        assert_memory_equal(fb[0].mask, fb[1].mask, npx);
        assert_memory_equal(fb[0].depth, fb[1].depth, npx * sizeof *fb[0].depth);
        assert_memory_equal(fb[0].cov, fb[1].cov, npx * sizeof *fb[0].cov);
        fb_free(&fb[0]);
        fb_free(&fb[1]);
    }
    teardown(&s);
}

PL_TEST_MAIN(NULL, NULL, test_slot_records, test_narrow_wide_random, test_widen_on_the_way, test_streamed,
             test_streamed_pids, test_fb_covered, test_writes_every_pixel)
