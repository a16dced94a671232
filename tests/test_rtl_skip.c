/* test_rtl_skip.c - idle-stretch skipping (rtl_pipe_step with skip on, the
 * default) against one rtl_pipe_tick per cycle (rtl_opts_t.tick_each_cycle): the tea set
 * rendered at several configurations (anti-aliasing among them) must give the
 * same rtl_report_t, byte for byte, and the same framebuffer (colour,
 * coverage, depth); also in the visibility modes x-before-z and z-before-x,
 * with and without alpha; and at randomised configurations. sim.skip =
 * lockstep (rtl_model/top.h) compares the two after every step: at random
 * configurations drawn from a seed that changes from run to run (printed;
 * PL_SKIP_SEED=N repeats one), it must find no difference, and it must find
 * the differences a test plants. */
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "pl_test.h"
#include "fixture.h"
#include "hwcfg.h"
#include "fileio.h"
#include "runcli.h"
#include "top.h"

/* Renders with skipping on or off, in visibility mode vis with opacity alpha
 * (docs/visibility.md); returns the engine's status. */
static int render(const fixture_t *fx, const rtl_config_t *hw, int skip, vis_mode_t vis, double alpha,
                  framebuffer_t *fb, engine_stats_t *st)
{
    render_opts_t o;
    fixture_opts(&o, hw, !skip, NULL, NULL);
    o.visibility = vis;
    o.alpha = alpha;
    return fixture_render_opts(fx, &engine_rtl, &o, fb, st);
}

static void cfg_default(rtl_config_t *c) { rtl_config_default(c); }
static void cfg_adders1(rtl_config_t *c) { rtl_config_default(c); c->su_adders = 1; }
static void cfg_latency200(rtl_config_t *c) { rtl_config_default(c); c->mem_latency = 200; }
static void cfg_ppc4(rtl_config_t *c) { rtl_config_default(c); c->zb_pixels_per_clock = 4; }
static void cfg_fifo1(rtl_config_t *c)
{
    rtl_config_default(c);
    c->fifo_ps_su = c->fifo_su_ps = c->fifo_su_sg = c->fifo_sg_zb = 1;
}
static void cfg_ps0(rtl_config_t *c) { rtl_config_default(c); c->ps_buffer = 0; }
static void cfg_stack1(rtl_config_t *c) { rtl_config_default(c); c->su_stack_depth = 1; }
/* A mix that keeps every block stalling on its neighbours and the bus. */
static void cfg_mix(rtl_config_t *c)
{
    rtl_config_default(c);
    c->su_adders = 3;
    c->su_stack_depth = 2;
    c->ps_buffer = 2;
    c->mem_latency = 50;
    c->fifo_ps_su = 1;
    c->fifo_su_sg = 2;
    c->zb_pixels_per_clock = 3;
    c->su_shade_cycles = 3;
}

/* Anti-aliasing (rtl_model/aa.h): the sub-line resolve phase, pixel cycles of
 * up to N samples, the row hand-off after N sub-lines. */
static void cfg_aa2(rtl_config_t *c) { rtl_config_default(c); c->zb_aa_samples = 2; }
static void cfg_aa4_slow(rtl_config_t *c)
{
    rtl_config_default(c);
    c->zb_aa_samples = 4;
    c->zb_aa_resolve_per_clock = 1;
    c->zb_pixels_per_clock = 3;
    c->fifo_sg_zb = 1;
    c->mem_latency = 200;
}
static void cfg_aa8(rtl_config_t *c) { rtl_config_default(c); c->zb_aa_samples = 8; c->zb_aa_resolve_per_clock = 64; }
/* The visibility modes' costs changed too (zb_vis.h). */
static void cfg_vis_costs(rtl_config_t *c)
{
    cfg_mix(c);
    c->zb_sort_cycles = 3;
    c->zb_test_cycles = 0;
    c->fifo_sg_zb = 1;
}

static const struct {
    const char *name;
    void (*make)(rtl_config_t *c);
    vis_mode_t vis;
    double alpha;
} configs[] = {
    {"defaults", cfg_default, VIS_ZBUFFER, 1.0},     {"su.adders=1", cfg_adders1, VIS_ZBUFFER, 1.0},
    {"mem.latency=200", cfg_latency200, VIS_ZBUFFER, 1.0}, {"zb.pixels_per_clock=4", cfg_ppc4, VIS_ZBUFFER, 1.0},
    {"fifo depth 1", cfg_fifo1, VIS_ZBUFFER, 1.0},   {"ps.buffer=0", cfg_ps0, VIS_ZBUFFER, 1.0},
    {"su.stack_depth=1", cfg_stack1, VIS_ZBUFFER, 1.0}, {"mix", cfg_mix, VIS_ZBUFFER, 1.0},
    {"x-before-z", cfg_default, VIS_X_BEFORE_Z, 1.0}, {"z-before-x", cfg_default, VIS_Z_BEFORE_X, 1.0},
    {"x-before-z mix", cfg_mix, VIS_X_BEFORE_Z, 1.0}, {"z-before-x alpha 0.6 mix", cfg_vis_costs, VIS_Z_BEFORE_X, 0.6},
    {"z-before-x alpha 0.3 ppc4", cfg_ppc4, VIS_Z_BEFORE_X, 0.3},
    {"zb.aa_samples=2", cfg_aa2, VIS_ZBUFFER, 1.0},
    {"aa 4, resolve 1/clk, 3 px/clk, fifo 1, latency 200", cfg_aa4_slow, VIS_ZBUFFER, 1.0},
    {"zb.aa_samples=8, resolve 64/clk", cfg_aa8, VIS_ZBUFFER, 1.0},
};

static void check_scene(const char *scene, int w, int h)
{
    fixture_t fx;
    fixture_setup_ex(&fx, scene, w, h, NULL, NULL); /* camera_default_view's own light */
    size_t npx = (size_t)w * (size_t)h;
    for (size_t k = 0; k < sizeof configs / sizeof configs[0]; k++) {
        rtl_config_t hw;
        configs[k].make(&hw);
        framebuffer_t fa, fb;
        engine_stats_t sa, sb;
        int ra = render(&fx, &hw, 1, configs[k].vis, configs[k].alpha, &fa, &sa);
        int rb = render(&fx, &hw, 0, configs[k].vis, configs[k].alpha, &fb, &sb);
        printf("# %s %dx%d %s: %llu cycles\n", scene, w, h, configs[k].name, (unsigned long long)fixture_rtl(&sa)->hw.cycles_total);
        assert_int_equal(ra, PL_OK);
        assert_int_equal(rb, PL_OK);
        assert_int_equal(fixture_rtl(&sa)->hw.cycles_total, fixture_rtl(&sb)->hw.cycles_total);
        if (configs[k].vis != VIS_ZBUFFER) /* the mode is on: lines were resolved */
            assert_true(fixture_rtl(&sa)->hw.zb.vis.resolve_cycles > 0 && fixture_rtl(&sa)->hw.zb.vis.spans_buffered > 0);
        assert_memory_equal(&fixture_rtl(&sa)->hw, &fixture_rtl(&sb)->hw, sizeof fixture_rtl(&sa)->hw);
        assert_memory_equal(fa.rgb, fb.rgb, npx * 3);
        assert_memory_equal(fa.mask, fb.mask, npx);
        assert_memory_equal(fa.depth, fb.depth, npx * sizeof *fa.depth);
        fb_free(&fa);
        fb_free(&fb);
    }
    fixture_teardown(&fx);
}

static void test_teapot(void **state)
{
    (void)state;
    check_scene("teapot", 160, 120);
}

static void test_teacup(void **state)
{
    (void)state;
    check_scene("teacup", 128, 128);
}

static void test_teaspoon(void **state)
{
    (void)state;
    check_scene("teaspoon", 128, 96);
}

/* ZB's Phong and Blinn variants (a pixel loop of ceil(n C / P)
 * cycles, SG's longer edge set-up) skip exactly too. */
static void shade_ppc3(rtl_config_t *c)
{
    rtl_config_default(c);
    c->zb_pixels_per_clock = 3;
    c->shade_phong_cycles = 5;
    c->shade_blinn_cycles = 7;
}
static void shade_mix(rtl_config_t *c)
{
    cfg_mix(c);
    c->shade_sg_cycles = 3;
    c->shade_phong_cycles = 4;
    c->shade_blinn_cycles = 2;
}

static void test_shade_variants(void **state)
{
    (void)state;
    static void (*const makes[])(rtl_config_t *) = {cfg_default, cfg_fifo1, shade_ppc3, shade_mix};
    static const shade_model_t models[] = {SHADE_PHONG, SHADE_BLINN};
    fixture_t fx;
    fixture_setup_ex(&fx, "teapot", 160, 120, NULL, NULL);
    size_t npx = 160u * 120u;
    for (size_t m = 0; m < 2; m++)
        for (size_t k = 0; k < sizeof makes / sizeof makes[0]; k++) {
            rtl_config_t hw;
            makes[k](&hw);
            framebuffer_t fb[2];
            engine_stats_t st[2];
            for (int skip = 0; skip < 2; skip++) {
                render_opts_t o;
                fixture_opts(&o, &hw, !skip, NULL, NULL);
                o.shading = models[m];
                o.reflectance = 0.6;
                o.gloss = 0.8;
                assert_int_equal(fixture_render_opts(&fx, &engine_rtl, &o, &fb[skip], &st[skip]), PL_OK);
            }
            printf("# teapot 160x120 %s config %zu: %llu cycles, %llu pixels shaded\n", shade_model_name(models[m]), k,
                   (unsigned long long)fixture_rtl(&st[1])->hw.cycles_total, (unsigned long long)fixture_rtl(&st[1])->hw.zb.shade.pixels_shaded);
            assert_true(fixture_rtl(&st[1])->hw.zb.shade.pixels_shaded > 0);
            assert_memory_equal(&fixture_rtl(&st[0])->hw, &fixture_rtl(&st[1])->hw, sizeof fixture_rtl(&st[0])->hw);
            assert_memory_equal(fb[0].rgb, fb[1].rgb, npx * 3);
            assert_memory_equal(fb[0].mask, fb[1].mask, npx);
            fb_free(&fb[0]);
            fb_free(&fb[1]);
        }
    fixture_teardown(&fx);
}

/* Randomised configurations (a fixed seed, printed): every block's costs,
 * the FIFO depths, the bus and the on-chip stores drawn from wide ranges,
 * anti-aliasing and the shader variants among them; skipping must still give
 * the tick-by-tick frame and report. */
static uint32_t g_rng = 17u;
static int rnd(int lo, int hi)
{
    g_rng = g_rng * 1664525u + 1013904223u;
    return lo + (int)((g_rng >> 8) % (uint32_t)(hi - lo + 1));
}

/* Every block's costs, the FIFO depths, the bus and the on-chip stores, then
 * one of: nothing more (returns 0), anti-aliasing (1), a shader variant (2),
 * or nothing more (3). */
static int draw_config(rtl_config_t *hw, shade_model_t *sm)
{
    rtl_config_default(hw);
    /* one block a line, drawn left to right (the comma operator orders them) */
    hw->su_adders = rnd(1, 24), hw->su_stack_depth = rnd(1, 16), hw->su_shade_cycles = rnd(1, 6);
    hw->ps_buffer = rnd(0, 2) == 0 ? 0 : rnd(1, 128);
    hw->mem_latency = rnd(1, 150), hw->mem_burst = rnd(1, 16), hw->mem_bus_bytes = 4 << rnd(0, 2);
    hw->fifo_ps_su = rnd(1, 6), hw->fifo_su_ps = rnd(1, 6), hw->fifo_su_sg = rnd(1, 6), hw->fifo_sg_zb = rnd(1, 6);
    hw->sg_setup_cycles = rnd(1, 4), hw->zb_setup_cycles = rnd(1, 4), hw->zb_pixels_per_clock = rnd(1, 5);
    hw->su_rounding = (fx_round_t)rnd(0, 2);
    *sm = SHADE_GOURAUD;
    int variant = rnd(0, 3);
    if (variant == 1) {
        hw->zb_aa_samples = 2;
        hw->zb_aa_resolve_per_clock = rnd(1, 8);
    } else if (variant == 2) {
        *sm = rnd(0, 1) ? SHADE_PHONG : SHADE_BLINN;
        hw->shade_phong_cycles = rnd(1, 5);
        hw->shade_blinn_cycles = rnd(1, 5);
        hw->shade_sg_cycles = rnd(0, 3);
    }
    return variant;
}

/* The two frames (framebuffer and report) are one, byte for byte; frees them. */
static void check_same_frames(const engine_stats_t st[2], framebuffer_t fb[2], size_t npx)
{
    assert_memory_equal(&fixture_rtl(&st[0])->hw, &fixture_rtl(&st[1])->hw, sizeof fixture_rtl(&st[0])->hw);
    assert_memory_equal(fb[0].rgb, fb[1].rgb, npx * 3);
    assert_memory_equal(fb[0].mask, fb[1].mask, npx);
    assert_memory_equal(fb[0].depth, fb[1].depth, npx * sizeof *fb[0].depth);
    fb_free(&fb[0]);
    fb_free(&fb[1]);
}

static void test_random_configs(void **state)
{
    (void)state;
    static const char *const scenes[] = {"teapot", "teacup", "teaspoon"};
    for (int k = 0; k < 12; k++) {
        rtl_config_t hw;
        shade_model_t sm;
        draw_config(&hw, &sm);
        const char *scene = scenes[k % 3];
        fixture_t fx;
        int w = 64 + 8 * rnd(0, 6), h = 48 + 8 * rnd(0, 4);
        fixture_setup_ex(&fx, scene, w, h, NULL, NULL);
        framebuffer_t fb[2];
        engine_stats_t st[2];
        for (int skip = 0; skip < 2; skip++) {
            render_opts_t o;
            fixture_opts(&o, &hw, !skip, NULL, NULL);
            o.shading = sm;
            assert_int_equal(fixture_render_opts(&fx, &engine_rtl, &o, &fb[skip], &st[skip]), PL_OK);
        }
        printf("# random %d: %s %dx%d adders %d stack %d shade %d ps.buffer %d latency %d burst %d bus %d fifos "
               "%d/%d/%d/%d sg %d zb %d ppc %d rounding %d aa %d shading %s: %llu cycles\n",
               k, scene, w, h, hw.su_adders, hw.su_stack_depth, hw.su_shade_cycles, hw.ps_buffer, hw.mem_latency,
               hw.mem_burst, hw.mem_bus_bytes, hw.fifo_ps_su, hw.fifo_su_ps, hw.fifo_su_sg, hw.fifo_sg_zb,
               hw.sg_setup_cycles, hw.zb_setup_cycles, hw.zb_pixels_per_clock, (int)hw.su_rounding,
               hw.zb_aa_samples, shade_model_name(sm), (unsigned long long)fixture_rtl(&st[1])->hw.cycles_total);
        assert_true(st[1].covered_pixels > 0);
        check_same_frames(st, fb, (size_t)w * (size_t)h);
        fixture_teardown(&fx);
    }
}

/* ---- sim.skip = lockstep ---- */

static void lockstep_cfg(rtl_config_t *c, int w, int h)
{
    rtl_config_default(c);
    c->width = w;
    c->height = h;
    c->su_projection = RTL_PROJ_AFFINE; /* the piece below is in projected x, y, z */
    c->sim_skip = RTL_SKIP_LOCKSTEP;
}

/* One host piece in affine screen space: a flat 8 x 8 pixel square at depth
 * 0.5, at (x0, y0). */
static void put_square(const rtl_config_t *c, void *slots, int32_t slot, double x0, double y0)
{
    rtl_piece_t pc;
    memset(&pc, 0, sizeof pc);
    pc.kind = K_ITEM;
    pc.ztol = fx_from_double(0.01, &c->z, c->overflow, NULL);
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            pc.p[i][j][C_X] = fx_from_double(x0 + 8.0 * i / 3.0, &c->xy, c->overflow, NULL);
            pc.p[i][j][C_Y] = fx_from_double(y0 + 8.0 * j / 3.0, &c->xy, c->overflow, NULL);
            pc.p[i][j][C_Z] = fx_from_double(0.5, &c->z, c->overflow, NULL);
        }
    rtl_slot_put(slots, 0, slot, &pc);
}

typedef struct fault {
    int kind;         /* 0 none, 1 a counter of ZB at cycle >= 40, 2 a pixel of the finished frame,
                         3 sg_zb's full-cycle count after the first back-end run */
    int planted;
    uint64_t steps, max_adv;
    uint8_t *fb;
    /* the runs (rtl_pipe_step): steps of more than one cycle in which SG sent
     * or ZB took a span (the back end's run), or SU decided a piece flat (SU's) */
    uint64_t back_runs, su_runs, spans_out, zb_spans, flat;
} fault_t;

static int plant(void *ctx, rtl_pipe_t *p, uint64_t adv)
{
    fault_t *f = ctx;
    f->steps++;
    if (adv > f->max_adv)
        f->max_adv = adv;
    if (adv > 1 && (p->sg.st.spans_out != f->spans_out || p->zb.st.spans != f->zb_spans))
        f->back_runs++;
    if (adv > 1 && p->su.st.flat != f->flat)
        f->su_runs++;
    f->spans_out = p->sg.st.spans_out;
    f->zb_spans = p->zb.st.spans;
    f->flat = p->su.st.flat;
    if (f->kind == 3 && !f->planted && f->back_runs) {
        p->fifo[F_SG_ZB].full_cycles++;
        f->planted = 1;
    }
    if (f->kind == 1 && !f->planted && p->cycle >= 40) {
        p->zb.st.u.idle++;
        f->planted = 1;
    }
    if (f->kind == 2 && !f->planted && rtl_pipe_done(p)) {
        f->fb[3 * (12 * 32 + 10)] ^= 0x40; /* inside the square */
        f->planted = 1;
    }
    return 0;
}

/* Runs the two-square frame in mode skip with fault kind; returns the run's
 * result and fills *f and why. */
static rtl_run_t run_squares(int skip, int kind, fault_t *f, char *why, size_t n)
{
    rtl_config_t c;
    lockstep_cfg(&c, 32, 24);
    c.sim_skip = skip;
    int64_t ns = rtl_patch_slots(&c, 2);
    assert_true(ns > 0);
    void *slots = calloc((size_t)ns, rtl_slot_stride(0));
    uint8_t *fb = calloc(32 * 24, 3), *cov = calloc(32 * 24, 1);
    assert_non_null(slots);
    assert_non_null(fb);
    assert_non_null(cov);
    put_square(&c, slots, c.ps_buffer, 6.0, 8.0);
    put_square(&c, slots, c.ps_buffer + 1, 20.0, 4.0);
    rtl_frame_t fr;
    memset(&fr, 0, sizeof fr);
    fr.slots = slots;
    fr.n_host = 2;
    fr.fb_rgb = fb;
    fr.tap_cov = cov;
    fr.su.light[2] = 32767; /* towards the viewer */
    fr.su.refl = fx_from_double(1.0, &c.a, c.overflow, NULL);
    rtl_pipe_t *p = NULL;
    assert_int_equal(rtl_pipe_create(&c, &fr, &p), RTL_OK);
    assert_int_equal(p->skip, skip != RTL_SKIP_OFF);
    memset(f, 0, sizeof *f);
    f->kind = kind;
    f->fb = fb;
    why[0] = 0;
    rtl_run_t rr = rtl_pipe_run(p, plant, f, why, n);
    if (rr == RTL_RUN_DONE) {
        assert_int_equal(p->cycle >= f->steps, 1);
        size_t covered = 0;
        for (size_t k = 0; k < 32 * 24; k++)
            covered += cov[k] != 0;
        assert_true(covered >= 100); /* the squares were drawn (two of 64 pixels, one partly off the frame) */
    }
    rtl_pipe_destroy(p);
    free(slots);
    free(fb);
    free(cov);
    return rr;
}

static void test_lockstep_plants(void **state)
{
    (void)state;
    fault_t f;
    char why[256];
    /* No fault: lockstep agrees, and skips (some step advanced > 1 cycle). */
    assert_int_equal(run_squares(RTL_SKIP_LOCKSTEP, 0, &f, why, sizeof why), RTL_RUN_DONE);
    assert_true(f.max_adv > 1);
    /* sim.skip = 0 ticks every clock. */
    assert_int_equal(run_squares(RTL_SKIP_OFF, 0, &f, why, sizeof why), RTL_RUN_DONE);
    assert_int_equal(f.max_adv, 1);
    /* A counter changed on one side is found at the next step. */
    assert_int_equal(run_squares(RTL_SKIP_LOCKSTEP, 1, &f, why, sizeof why), RTL_RUN_MISMATCH);
    assert_true(f.planted);
    printf("# planted counter: %s\n", why);
    assert_non_null(strstr(why, "zb's cycle states"));
    /* A pixel changed after the last step is found at the frame's end. */
    assert_int_equal(run_squares(RTL_SKIP_LOCKSTEP, 2, &f, why, sizeof why), RTL_RUN_MISMATCH);
    assert_true(f.planted);
    printf("# planted pixel: %s\n", why);
    assert_non_null(strstr(why, "framebuffers differ"));
    /* Without lockstep the same faults go unseen (nothing to compare with). */
    assert_int_equal(run_squares(RTL_SKIP_ON, 1, &f, why, sizeof why), RTL_RUN_DONE);
}

/* A replaced SU (sim.su) has one instance: lockstep refuses it. */
static void null_tick(void *ctx) { (void)ctx; }
static uint64_t null_quiet(const void *ctx) { (void)ctx; return 0; }
static void null_skip(void *ctx, uint64_t k) { (void)ctx; (void)k; }

static void test_lockstep_refuses_su_ops(void **state)
{
    (void)state;
    static const rtl_su_ops_t ops = {null_tick, null_quiet, null_skip};
    rtl_config_t c;
    lockstep_cfg(&c, 16, 8);
    void *slots = calloc((size_t)rtl_patch_slots(&c, 0), rtl_slot_stride(0));
    uint8_t fb[16 * 8 * 3];
    rtl_frame_t fr;
    memset(&fr, 0, sizeof fr);
    fr.slots = slots;
    fr.fb_rgb = fb;
    rtl_pipe_t *p = NULL;
    assert_int_equal(rtl_pipe_create(&c, &fr, &p), RTL_OK);
    p->su_ops = &ops;
    char why[256] = "";
    assert_int_equal(rtl_pipe_run(p, NULL, NULL, why, sizeof why), RTL_RUN_MISMATCH);
    assert_non_null(strstr(why, "sim.su"));
    assert_int_equal(p->cycle, 0);
    rtl_pipe_destroy(p);
    free(slots);
    /* and the engine refuses sim.su = verilator with lockstep before any work */
    fixture_t fx;
    fixture_setup(&fx, "teapot", 32, 24);
    rtl_config_t hw;
    rtl_config_default(&hw);
    hw.sim_su = 1;
    hw.sim_skip = RTL_SKIP_LOCKSTEP;
    render_opts_t o;
    fixture_opts(&o, &hw, 0, NULL, NULL);
    framebuffer_t fb2;
    engine_stats_t st;
    assert_int_equal(fixture_render_opts(&fx, &engine_rtl, &o, &fb2, &st), PL_ERR_USAGE);
    assert_null(rtl_stats_of(&st)); /* no counters: nothing ran */
    fb_free(&fb2);
    fixture_teardown(&fx);
}

/* rtl_storage_sizes: the patch memory is ps.buffer + n_host +
 * ps.memory_slots slots, and a count past INT32_MAX is refused. */
static void test_storage_sizes(void **state)
{
    (void)state;
    rtl_sizes_t z;
    rtl_config_t c;
    lockstep_cfg(&c, 40, 30); /* the defaults at 40 x 30 */
    assert_int_equal(rtl_storage_sizes(&c, 100, &z), 0);
    assert_int_equal(z.n_slots, 64 + 100 + 16384);
    assert_int_equal(z.lines, 30);
    assert_int_equal(z.line_px, 40);
    assert_int_equal(z.aa_samples + z.aa_tap + z.vis_spans, 0);
    uint64_t plain = z.bytes;
    c.ps_memory_slots = 0;
    assert_int_equal(rtl_storage_sizes(&c, 100, &z), 0);
    assert_int_equal(z.n_slots, 164);
    assert_true(z.bytes < plain); /* fewer links */
    c.zb_aa_samples = 4;
    c.zb_visibility = ZB_VIS_X_BEFORE_Z;
    assert_int_equal(rtl_storage_sizes(&c, 100, &z), 0);
    assert_int_equal(z.lines, 120);
    assert_int_equal(z.aa_samples, 160);
    assert_int_equal(z.aa_tap, 1200);
    assert_int_equal(z.vis_spans, 1024);
    c.ps_memory_slots = 1048576;
    assert_int_equal(rtl_storage_sizes(&c, INT32_MAX - 1000, &z), -1);
    assert_int_equal(rtl_patch_slots(&c, INT32_MAX - 1000), -1);
}

/* Random configurations in lockstep: every block's costs, the FIFOs, the bus,
 * the on-chip stores and the patch memory, both projections and split forms,
 * back-face culling, the USB link, anti-aliasing, the shader variants and the
 * visibility modes. The seed changes from run to run (printed). Each frame
 * must show no difference between skipping and ticking at any step, and the
 * lockstep frame must be the plain (skipping) frame. */
static void test_lockstep_random(void **state)
{
    (void)state;
    const char *env = getenv("PL_SKIP_SEED");
    uint32_t seed = env && *env ? (uint32_t)strtoul(env, NULL, 10) : (uint32_t)time(NULL);
    printf("# lockstep seed %u (PL_SKIP_SEED=%u repeats it)\n", seed, seed);
    g_rng = seed;
    static const char *const scenes[] = {"teapot", "teacup", "teaspoon"};
    for (int k = 0; k < 10; k++) {
        rtl_config_t hw;
        shade_model_t sm;
        int variant = draw_config(&hw, &sm);
        if (hw.zb_aa_samples == 2 && rnd(0, 1))
            hw.zb_aa_samples = 4;
        hw.su_projection = rnd(0, 1) ? RTL_PROJ_AFFINE : RTL_PROJ_EXACT;
        hw.su_split_form = rnd(0, 1) ? RTL_SPLIT_HALVES : RTL_SPLIT_PAPER;
        hw.su_cull_backfaces = rnd(0, 3) == 0;
        hw.su_multipliers = rnd(1, 64);
        hw.su_div_cycles = rnd(1, 4);
        hw.ps_memory_slots = rnd(0, 3) == 0 ? rnd(16, 256) : 16384; /* small: the frame may fail, alike */
        if (rnd(0, 2) == 0) {
            hw.link_speed = rnd(0, 1) ? RTL_LINK_FULL : RTL_LINK_HIGH;
            hw.link_format = rnd(0, 1) ? RTL_LINK_RGB888 : RTL_LINK_RGB565;
            hw.link_buffer_bytes = rnd(64, 2048);
        }
        vis_mode_t vis = VIS_ZBUFFER;
        double alpha = 1.0;
        if (variant == 3) { /* neither anti-aliasing nor a shader variant: a visibility mode */
            vis = rnd(0, 1) ? VIS_X_BEFORE_Z : VIS_Z_BEFORE_X;
            alpha = vis == VIS_Z_BEFORE_X && rnd(0, 1) ? 0.5 : 1.0;
            hw.zb_sort_cycles = rnd(0, 3);
            hw.zb_test_cycles = rnd(0, 3);
        }
        const char *scene = scenes[rnd(0, 2)];
        int w = 48 + 8 * rnd(0, 8), h = 40 + 8 * rnd(0, 5);
        printf("# lockstep %d: %s %dx%d adders %d stack %d shade %d %s %s cull %d muls %d div %d ps.buffer %d "
               "memory_slots %d latency %d burst %d bus %d fifos %d/%d/%d/%d sg %d zb %d ppc %d link %d/%d/%d "
               "aa %d shading %s visibility %d alpha %g\n",
               k, scene, w, h, hw.su_adders, hw.su_stack_depth, hw.su_shade_cycles,
               hw.su_projection == RTL_PROJ_EXACT ? "exact" : "affine",
               hw.su_split_form == RTL_SPLIT_PAPER ? "paper" : "halves", hw.su_cull_backfaces, hw.su_multipliers,
               hw.su_div_cycles, hw.ps_buffer, hw.ps_memory_slots, hw.mem_latency, hw.mem_burst, hw.mem_bus_bytes,
               hw.fifo_ps_su, hw.fifo_su_ps, hw.fifo_su_sg, hw.fifo_sg_zb, hw.sg_setup_cycles, hw.zb_setup_cycles,
               hw.zb_pixels_per_clock, (int)hw.link_speed, (int)hw.link_format, hw.link_buffer_bytes,
               hw.zb_aa_samples, shade_model_name(sm), (int)vis, alpha);
        fixture_t fx;
        fixture_setup_ex(&fx, scene, w, h, NULL, NULL);
        framebuffer_t fb[2];
        engine_stats_t st[2];
        int rc[2];
        for (int m = 0; m < 2; m++) {
            rtl_config_t c = hw;
            c.sim_skip = m == 0 ? RTL_SKIP_LOCKSTEP : RTL_SKIP_ON;
            render_opts_t o;
            fixture_opts(&o, &c, 0, NULL, NULL);
            o.shading = sm;
            o.visibility = vis;
            o.alpha = alpha;
            rc[m] = fixture_render_opts(&fx, &engine_rtl, &o, &fb[m], &st[m]);
        }
        printf("#   status %d, %llu cycles\n", rc[1], (unsigned long long)fixture_rtl(&st[1])->hw.cycles_total);
        assert_int_equal(rc[0], rc[1]); /* a lockstep difference would be an error of its own */
        if (rc[1] == PL_OK)
            assert_true(st[1].covered_pixels > 0);
        check_same_frames(st, fb, (size_t)w * (size_t)h);
        fixture_teardown(&fx);
    }
}

/* The user's switch: --hw-set sim.skip=0 and =lockstep give the default's
 * image and cycle count. */
static void test_cli_sim_skip(void **state)
{
    (void)state;
    char cli[1024], dir[1024];
    if (runcli_find_cli("test_rtl_skip", cli, sizeof cli))
        fail();
    assert_int_equal(pl_make_tmpdir("test_rtl_skip", dir, sizeof dir), 0);
    static const char *const modes[] = {"sim.skip=1", "sim.skip=0", "sim.skip=lockstep"};
    char png[3][1100], cyc[3][128];
    for (int m = 0; m < 3; m++) {
        snprintf(png[m], sizeof png[m], "%s/m%d.png", dir, m);
        const char *args[] = {"render", "teapot", "--size", "64x48", "-o", png[m], "--hw-set", modes[m], NULL};
        runcli_result_t r;
        runcli_capture(&r, cli, args, dir, NULL, 60000);
        runcli_expect(&r, 0, NULL);
        const char *hw = strstr(r.out, "hardware: ");
        assert_non_null(hw);
        size_t n = strcspn(hw, "=");
        assert_true(n < sizeof cyc[m]);
        memcpy(cyc[m], hw, n);
        cyc[m][n] = 0;
        printf("# %s: %s\n", modes[m], cyc[m]);
    }
    for (int m = 1; m < 3; m++) {
        assert_string_equal(cyc[m], cyc[0]);
        FILE *a = fopen(png[0], "rb"), *b = fopen(png[m], "rb");
        assert_non_null(a);
        assert_non_null(b);
        int ca, cb;
        do {
            ca = fgetc(a);
            cb = fgetc(b);
            assert_int_equal(ca, cb);
        } while (ca != EOF);
        fclose(a);
        fclose(b);
    }
    for (int m = 0; m < 3; m++)
        remove(png[m]);
    remove(dir);
}

/* The runs of rtl_pipe_step (SG and ZB, or SU, advancing alone while the
 * rest is quiet) happen, are compared by lockstep after every step, and a
 * count changed after one is found. */
static void test_lockstep_runs(void **state)
{
    (void)state;
    fault_t f;
    char why[256];
    assert_int_equal(run_squares(RTL_SKIP_LOCKSTEP, 0, &f, why, sizeof why), RTL_RUN_DONE);
    printf("# squares, lockstep: %llu steps, %llu back-end runs, %llu SU runs\n", (unsigned long long)f.steps,
           (unsigned long long)f.back_runs, (unsigned long long)f.su_runs);
    assert_true(f.back_runs > 0);
    assert_true(f.su_runs > 0);
    uint64_t lock_steps = f.steps;
    assert_int_equal(run_squares(RTL_SKIP_ON, 0, &f, why, sizeof why), RTL_RUN_DONE);
    assert_int_equal(f.steps, lock_steps); /* lockstep takes the skipping pipeline's steps */
    assert_int_equal(run_squares(RTL_SKIP_OFF, 0, &f, why, sizeof why), RTL_RUN_DONE);
    assert_int_equal(f.back_runs + f.su_runs, 0);
    assert_int_equal(run_squares(RTL_SKIP_LOCKSTEP, 3, &f, why, sizeof why), RTL_RUN_MISMATCH);
    assert_true(f.planted);
    printf("# planted after a run: %s\n", why);
    assert_non_null(strstr(why, "FIFO statistics"));
}

/* Configurations at the runs' edges, in lockstep on two scenes against
 * ticking: SG stalled on a one-entry sg_zb behind a one-pixel ZB; a deep
 * sg_zb and a wide ZB; one-cycle set-ups; SU spilling to a slow bus; SU's
 * shading longer than its output's room; anti-aliasing; a visibility mode; a
 * slow USB link. Each is a list of --hw-set assignments over the defaults
 * (the shader variants' runs are in test_lockstep_random). */
static void test_lockstep_run_edges(void **state)
{
    (void)state;
    static const char *const setup1[] = {"sg.setup_cycles=1", "zb.setup_cycles=1", "su.shade_cycles=1"};
    const struct { /* automatic: the compound literals below are */
        const char *name;
        int n;
        const char *const *set;
        vis_mode_t vis;
    } edges[] = {
        {"sg_zb 1, 1 px/clk", 2, (const char *const[]){"fifo.sg_zb=1", "zb.pixels_per_clock=1"}, VIS_ZBUFFER},
        {"sg_zb 16, 64 px/clk", 4,
         (const char *const[]){"fifo.sg_zb=16", "fifo.su_sg=8", "zb.pixels_per_clock=64", "zb.setup_cycles=1"},
         VIS_ZBUFFER},
        {"one-cycle set-ups", 3, setup1, VIS_ZBUFFER},
        {"spills, latency 200", 3, (const char *const[]){"su.stack_depth=1", "mem.latency=200", "ps.buffer=0"},
         VIS_ZBUFFER},
        {"shade 7, FIFOs of 1", 2, (const char *const[]){"su.shade_cycles=7", "fifo.depth=1"}, VIS_ZBUFFER},
        {"aa 4", 2, (const char *const[]){"zb.aa_samples=4", "fifo.sg_zb=2"}, VIS_ZBUFFER},
        {"x-before-z", 3, setup1, VIS_X_BEFORE_Z},
        {"usb full speed", 2, (const char *const[]){"link.speed=full", "link.buffer_bytes=256"}, VIS_ZBUFFER},
    };
    static const char *const scenes[] = {"teapot", "teacup"};
    for (int sc = 0; sc < 2; sc++) {
        fixture_t fx;
        fixture_setup_ex(&fx, scenes[sc], 64, 48, NULL, NULL);
        for (size_t k = 0; k < sizeof edges / sizeof edges[0]; k++) {
            rtl_config_t c[2];
            rtl_config_default(&c[0]);
            pl_diag_t d = {0};
            assert_int_equal(hwcfg_set_list(&c[0], edges[k].n, edges[k].set, &d), PL_OK);
            c[1] = c[0];
            c[0].sim_skip = RTL_SKIP_LOCKSTEP;
            c[1].sim_skip = RTL_SKIP_OFF;
            framebuffer_t fb[2];
            engine_stats_t st[2];
            for (int m = 0; m < 2; m++)
                assert_int_equal(render(&fx, &c[m], 1, edges[k].vis, 1.0, &fb[m], &st[m]), PL_OK);
            printf("# %s 64x48 %s: %llu cycles\n", scenes[sc], edges[k].name,
                   (unsigned long long)fixture_rtl(&st[0])->hw.cycles_total);
            assert_true(st[0].covered_pixels > 0);
            check_same_frames(st, fb, (size_t)64 * 48);
        }
        fixture_teardown(&fx);
    }
}

PL_TEST_MAIN(NULL, NULL, test_shade_variants, test_teapot, test_teacup, test_teaspoon, test_random_configs,
             test_storage_sizes, test_lockstep_plants, test_lockstep_refuses_su_ops, test_lockstep_random,
             test_cli_sim_skip, test_lockstep_runs, test_lockstep_run_edges)
