/* test_rtl_skip.c - idle-stretch skipping (rtl_pipe_step with skip on, the
 * default) against one rtl_pipe_tick per cycle (rtl_tick_each_cycle): the tea set
 * rendered at several configurations must give the same rtl_report_t, byte
 * for byte, and the same framebuffer (colour, coverage, depth). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "fixture.h"

/* Renders with skipping on or off; returns the engine's status. */
static int render(const fixture_t *fx, const rtl_config_t *hw, int skip, framebuffer_t *fb, engine_stats_t *st)
{
    render_opts_t o;
    fixture_opts(&o, hw, !skip, NULL, NULL);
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

static const struct {
    const char *name;
    void (*make)(rtl_config_t *c);
} configs[] = {
    {"defaults", cfg_default},     {"su.adders=1", cfg_adders1}, {"mem.latency=200", cfg_latency200},
    {"zb.pixels_per_clock=4", cfg_ppc4}, {"fifo depth 1", cfg_fifo1}, {"ps.buffer=0", cfg_ps0},
    {"su.stack_depth=1", cfg_stack1}, {"mix", cfg_mix},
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
        int ra = render(&fx, &hw, 1, &fa, &sa);
        int rb = render(&fx, &hw, 0, &fb, &sb);
        printf("# %s %dx%d %s: %llu cycles\n", scene, w, h, configs[k].name, (unsigned long long)sa.hw.cycles_total);
        assert_int_equal(ra, PL_OK);
        assert_int_equal(rb, PL_OK);
        assert_int_equal(sa.hw.cycles_total, sb.hw.cycles_total);
        assert_memory_equal(&sa.hw, &sb.hw, sizeof sa.hw);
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

/* i9shade: ZB's Phong and Blinn variants (a pixel loop of ceil(n C / P)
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
                   (unsigned long long)st[1].hw.cycles_total, (unsigned long long)st[1].hw.zb.shade.pixels_shaded);
            assert_true(st[1].hw.zb.shade.pixels_shaded > 0);
            assert_memory_equal(&st[0].hw, &st[1].hw, sizeof st[0].hw);
            assert_memory_equal(fb[0].rgb, fb[1].rgb, npx * 3);
            assert_memory_equal(fb[0].mask, fb[1].mask, npx);
            fb_free(&fb[0]);
            fb_free(&fb[1]);
        }
    fixture_teardown(&fx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_shade_variants),
        cmocka_unit_test(test_teapot),
        cmocka_unit_test(test_teacup),
        cmocka_unit_test(test_teaspoon),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
