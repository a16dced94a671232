/* test_rtl_skip.c - idle-stretch skipping (rtl_pipe_step with skip on, the
 * default) against one rtl_pipe_tick per cycle (rtl_opts_t.tick_each_cycle): the tea set
 * rendered at several configurations (anti-aliasing among them) must give the
 * same rtl_report_t, byte for byte, and the same framebuffer (colour,
 * coverage, depth); also in the visibility modes x-before-z and z-before-x,
 * with and without alpha; and at randomised configurations. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "fixture.h"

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

static void test_random_configs(void **state)
{
    (void)state;
    static const char *const scenes[] = {"teapot", "teacup", "teaspoon"};
    for (int k = 0; k < 12; k++) {
        rtl_config_t hw;
        rtl_config_default(&hw);
        hw.su_adders = rnd(1, 24);
        hw.su_stack_depth = rnd(1, 16);
        hw.su_shade_cycles = rnd(1, 6);
        hw.ps_buffer = rnd(0, 2) == 0 ? 0 : rnd(1, 128);
        hw.mem_latency = rnd(1, 150);
        hw.mem_burst = rnd(1, 16);
        hw.mem_bus_bytes = 4 << rnd(0, 2);
        hw.fifo_ps_su = rnd(1, 6);
        hw.fifo_su_ps = rnd(1, 6);
        hw.fifo_su_sg = rnd(1, 6);
        hw.fifo_sg_zb = rnd(1, 6);
        hw.sg_setup_cycles = rnd(1, 4);
        hw.zb_setup_cycles = rnd(1, 4);
        hw.zb_pixels_per_clock = rnd(1, 5);
        hw.su_rounding = (fx_round_t)rnd(0, 2);
        shade_model_t sm = SHADE_GOURAUD;
        int variant = rnd(0, 3);
        if (variant == 1) {
            hw.zb_aa_samples = 2;
            hw.zb_aa_resolve_per_clock = rnd(1, 8);
        } else if (variant == 2) {
            sm = rnd(0, 1) ? SHADE_PHONG : SHADE_BLINN;
            hw.shade_phong_cycles = rnd(1, 5);
            hw.shade_blinn_cycles = rnd(1, 5);
            hw.shade_sg_cycles = rnd(0, 3);
        }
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
        size_t npx = (size_t)w * (size_t)h;
        assert_true(st[1].covered_pixels > 0);
        assert_memory_equal(&fixture_rtl(&st[0])->hw, &fixture_rtl(&st[1])->hw, sizeof fixture_rtl(&st[0])->hw);
        assert_memory_equal(fb[0].rgb, fb[1].rgb, npx * 3);
        assert_memory_equal(fb[0].mask, fb[1].mask, npx);
        assert_memory_equal(fb[0].depth, fb[1].depth, npx * sizeof *fb[0].depth);
        fb_free(&fb[0]);
        fb_free(&fb[1]);
        fixture_teardown(&fx);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_shade_variants),
        cmocka_unit_test(test_teapot),
        cmocka_unit_test(test_teacup),
        cmocka_unit_test(test_teaspoon),
        cmocka_unit_test(test_random_configs),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
