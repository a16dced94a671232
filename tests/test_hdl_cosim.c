/* test_hdl_cosim.c - co-simulation: the Verilated RTL SU (hdl/su.sv) in place
 * of rtl_model/su.c inside the whole rtl pipeline (sim.su = verilator). The
 * teapot and the teacup at 256 x 256 in the default mode (su.projection =
 * exact, model e16) must give the C model's frame pixel for pixel (colour,
 * depth, coverage) and its counters: cycles_total, every unit's busy /
 * stall_in / stall_out / idle, the SU's statistics, the memory traffic and the
 * FIFOs' occupancy; so must the teapot with Phong (exact) and the teacup in
 * the paper's mode (affine, model d16). Also the CLI: --hw-set
 * sim.su=verilator gives the same PNG, and an SU configuration with no
 * Verilated model is refused with a message naming the keys.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pl_test.h"
#include "fixture.h"
#include "runcli.h"
#include "su_hdl.h"

static void render(const char *scene, rtl_projection_t proj, int sim, int shading, framebuffer_t *fb,
                   engine_stats_t *st)
{
    fixture_t fx;
    fixture_setup(&fx, scene, 256, 256);
    rtl_config_t hw;
    rtl_config_default(&hw);
    hw.su_projection = proj;
    hw.sim_su = sim;
    render_opts_t o;
    fixture_opts(&o, &hw, 0, NULL, NULL);
    o.shading = (shade_model_t)shading;
    assert_int_equal(fixture_render_opts(&fx, &engine_rtl, &o, fb, st), PL_OK);
    fixture_teardown(&fx);
}

static void same_frame(const char *scene, rtl_projection_t proj, int shading)
{
    framebuffer_t fc, fv;
    engine_stats_t sc, sv;
    render(scene, proj, 0, shading, &fc, &sc);
    render(scene, proj, 1, shading, &fv, &sv);
    size_t npx = (size_t)fc.width * (size_t)fc.height;
    assert_memory_equal(fc.rgb, fv.rgb, npx * 3);
    assert_memory_equal(fc.depth, fv.depth, npx * sizeof *fc.depth);
    assert_memory_equal(fc.mask, fv.mask, npx);
    const rtl_report_t *a = &fixture_rtl(&sc)->hw, *b = &fixture_rtl(&sv)->hw;
    printf("%s (%s): %llu cycles; SU busy %llu stall_in %llu stall_out %llu idle %llu (both)\n", scene,
           proj == RTL_PROJ_EXACT ? "exact" : "affine",
           (unsigned long long)a->cycles_total, (unsigned long long)a->unit[U_SU].busy,
           (unsigned long long)a->unit[U_SU].stall_in, (unsigned long long)a->unit[U_SU].stall_out,
           (unsigned long long)a->unit[U_SU].idle);
    assert_int_equal(a->cycles_total, b->cycles_total);
    for (int u = 0; u < RTL_NUNITS; u++) {
        assert_int_equal(a->unit[u].busy, b->unit[u].busy);
        assert_int_equal(a->unit[u].stall_in, b->unit[u].stall_in);
        assert_int_equal(a->unit[u].stall_out, b->unit[u].stall_out);
        assert_int_equal(a->unit[u].idle, b->unit[u].idle);
    }
    /* everything else the report holds, byte for byte */
    assert_memory_equal(&a->su, &b->su, sizeof a->su);
    assert_memory_equal(&a->ps, &b->ps, sizeof a->ps);
    assert_memory_equal(&a->sg, &b->sg, sizeof a->sg);
    assert_memory_equal(&a->zb, &b->zb, sizeof a->zb);
    assert_memory_equal(a->mem, b->mem, sizeof a->mem);
    assert_memory_equal(a->fifo_max, b->fifo_max, sizeof a->fifo_max);
    assert_memory_equal(a->fifo_full_cycles, b->fifo_full_cycles, sizeof a->fifo_full_cycles);
    assert_int_equal(a->datapath_overflow, b->datapath_overflow);
    assert_true(a->su.quads_out > 1000); /* a real frame, not an empty one */
    if (proj == RTL_PROJ_EXACT)
        assert_true(a->su.quotients > 0 && a->su.muls > 0); /* the exact datapath ran */
    fb_free(&fc);
    fb_free(&fv);
}

/* The frames compared, a test each: the scene, su.projection, Phong. */
static const struct frame_case {
    const char *name;
    const char *scene;
    rtl_projection_t proj;
    int phong;
} frames[] = {
    {"teapot", "teapot", RTL_PROJ_EXACT, 0},
    {"teacup", "teacup", RTL_PROJ_EXACT, 0},
    {"teapot_phong", "teapot", RTL_PROJ_EXACT, 1}, /* the corner normals come through the shade port too */
    {"teacup_affine", "teacup", RTL_PROJ_AFFINE, 0}, /* the paper's mode */
};

static void frame_case(void **state)
{
    const struct frame_case *c = *state;
    same_frame(c->scene, c->proj, c->phong);
}

static int files_equal(const char *a, const char *b)
{
    FILE *fa = fopen(a, "rb"), *fb = fopen(b, "rb");
    int eq = fa && fb;
    while (eq) {
        int ca = fgetc(fa), cb = fgetc(fb);
        if (ca != cb)
            eq = 0;
        if (ca == EOF || cb == EOF)
            break;
    }
    if (fa)
        fclose(fa);
    if (fb)
        fclose(fb);
    return eq;
}

static void cli(void **state)
{
    (void)state;
    const char *prog = getenv("PL_CLI");
    assert_non_null(prog);
    char dir[512], a[600], b[600];
    assert_int_equal(pl_make_tmpdir("hdl_cosim", dir, sizeof dir), 0);
    snprintf(a, sizeof a, "%s/c.png", dir);
    snprintf(b, sizeof b, "%s/v.png", dir);
    static runcli_result_t r;
    runcli_capture(&r, prog, (const char *const[]){"render", "teacup", "--size", "128x128", "-o", a, NULL}, dir,
                   NULL, 120000);
    assert_int_equal(r.status, 0);
    runcli_capture(&r, prog,
                   (const char *const[]){"render", "teacup", "--size", "128x128", "-o", b, "--hw-set",
                                         "sim.su=verilator", NULL},
                   dir, NULL, 300000);
    assert_int_equal(r.status, 0);
    assert_int_equal(files_equal(a, b), 1);
    /* no model for su.adders = 7 in this build: refused, naming the key */
    runcli_capture(&r, prog,
                   (const char *const[]){"render", "teacup", "--size", "64x64", "--projection", "affine", "-o", b,
                                         "--hw-set", "sim.su=verilator", "--hw-set", "su.adders=7", NULL},
                   dir, NULL, 60000);
    assert_int_not_equal(r.status, 0);
    assert_non_null(strstr(r.err, "sim.su=verilator"));
    assert_non_null(strstr(r.err, "su.adders=7"));
    /* exact (the default) with su.multipliers = 5: no model either */
    runcli_capture(&r, prog,
                   (const char *const[]){"render", "teacup", "--size", "64x64", "-o", b, "--hw-set",
                                         "sim.su=verilator", "--hw-set", "su.multipliers=5", NULL},
                   dir, NULL, 60000);
    assert_int_not_equal(r.status, 0);
    assert_non_null(strstr(r.err, "su.projection=exact"));
    assert_non_null(strstr(r.err, "su.multipliers=5"));
    remove(a);
    remove(b);
    remove(dir);
}

PL_TEST_MAIN_TABLE(NULL, NULL, frame_case, frames, cli)
