/* test_hwcfg.c - the hardware description: defaults, every key through
 * --hw-set and files, range and syntax errors with key and line, FIFO depth
 * precedence, cross-field checks, print -> load round trip, size limit.
 *
 * The key list below is written from the specification, independently of the
 * table in hwcfg.c, so a drift between the two fails here.
 */
#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "pl_test.h"
#include "fixture.h"
#include "hwcfg.h"

/* ---------------------------------------------------------------- spec */

typedef enum { K_INT, K_POW2, K_DBL, K_ENUM } kind_t;

typedef struct spec {
    const char *key;
    kind_t kind;
    long long min, max;     /* K_INT, K_POW2; K_DBL: (min, max] */
    const char *names[4];   /* K_ENUM */
} spec_t;

static const spec_t specs[] = {
    {"clock_hz", K_INT, 1000, 10000000000LL, {0}},
    {"su.adders", K_INT, 1, 1024, {0}},
    {"su.stack_depth", K_INT, 1, 64, {0}},
    {"su.max_depth", K_INT, 1, 48, {0}},
    {"su.rounding", K_ENUM, 0, 0, {"trunc", "half_up", "half_even", NULL}},
    {"su.flatness_px", K_DBL, 0, 64, {0}},
    {"su.shade_cycles", K_INT, 1, 1000, {0}},
    {"su.cull_backfaces", K_INT, 0, 1, {0}},
    {"su.projection", K_ENUM, 0, 0, {"exact", "affine", NULL}},
    {"su.split_form", K_ENUM, 0, 0, {"paper", "halves", NULL}},
    {"su.multipliers", K_INT, 1, 1024, {0}},
    {"su.div_cycles", K_INT, 1, 1000, {0}},
    {"fmt.xy_int_bits", K_INT, 4, 24, {0}},
    {"fmt.xy_frac_bits", K_INT, 0, 24, {0}},
    {"fmt.z_bits", K_INT, 8, 32, {0}},
    {"fmt.h_frac_bits", K_INT, 12, 25, {0}},
    {"fmt.w_int_bits", K_INT, 1, 16, {0}},
    {"fmt.w_frac_bits", K_INT, 4, 30, {0}},
    {"fmt.attr_bits", K_INT, 4, 16, {0}},
    {"fmt.overflow", K_ENUM, 0, 0, {"saturate", "wrap", NULL, NULL}},
    {"ps.buffer", K_INT, 0, 65536, {0}},
    {"ps.memory_slots", K_INT, 0, 1048576, {0}},
    {"sg.max_active", K_INT, 1, 1048576, {0}},
    {"sg.setup_cycles", K_INT, 1, 100, {0}},
    {"sg.frac_bits", K_INT, 0, 24, {0}},
    {"zb.pixels_per_clock", K_INT, 1, 64, {0}},
    {"zb.setup_cycles", K_INT, 1, 100, {0}},
    {"zb.aa_samples", K_POW2, 1, 16, {0}},
    {"zb.aa_resolve_per_clock", K_INT, 1, 64, {0}},
    {"zb.span_buffer", K_INT, 1, 65536, {0}},
    {"zb.sort_cycles", K_INT, 0, 100, {0}},
    {"zb.test_cycles", K_INT, 0, 100, {0}},
    {"zb.merge_depth", K_INT, 0, 1 << 30, {0}},
    {"mem.bus_bytes", K_POW2, 1, 128, {0}},
    {"mem.latency", K_INT, 0, 10000, {0}},
    {"mem.burst", K_INT, 1, 256, {0}},
    {"fifo.depth", K_INT, 1, 1024, {0}},
    {"fifo.ps_su", K_INT, 1, 1024, {0}},
    {"fifo.su_ps", K_INT, 1, 1024, {0}},
    {"fifo.su_sg", K_INT, 1, 1024, {0}},
    {"fifo.sg_zb", K_INT, 1, 1024, {0}},
    {"link.speed", K_ENUM, 0, 0, {"none", "full", "high", NULL}},
    {"link.efficiency", K_DBL, 0, 1, {0}},
    {"link.format", K_ENUM, 0, 0, {"rgb565", "rgb888", NULL, NULL}},
    {"link.buffer_bytes", K_INT, 1, 16777216, {0}},
    {"sim.su", K_ENUM, 0, 0, {"c", "verilator", NULL, NULL}},
    {"sim.skip", K_ENUM, 0, 0, {"0", "1", "lockstep", NULL}},
    {"sim.cycle_cap", K_INT, 1, 1099511627776LL, {0}},
    {"shade.normal_bits", K_INT, 6, 20, {0}},
    {"shade.rsqrt_bits", K_INT, 4, 12, {0}},
    {"shade.log_bits", K_INT, 2, 12, {0}},
    {"shade.exp_bits", K_INT, 2, 12, {0}},
    {"shade.phong_cycles", K_INT, 1, 64, {0}},
    {"shade.blinn_cycles", K_INT, 1, 64, {0}},
    {"shade.sg_setup_cycles", K_INT, 0, 100, {0}},
};
#define NSPECS (sizeof specs / sizeof specs[0])

/* ---------------------------------------------------------------- helpers */

static rtl_config_t defaults(void)
{
    rtl_config_t c;
    memset(&c, 0xA5, sizeof c); /* rtl_config_default must clear padding too */
    rtl_config_default(&c);
    return c;
}

static void assert_fmt_equal(const fx_fmt_t *a, const fx_fmt_t *b)
{
    assert_int_equal(a->int_bits, b->int_bits);
    assert_int_equal(a->frac_bits, b->frac_bits);
    assert_int_equal(a->is_signed, b->is_signed);
}

/* Field by field (for a readable failure), then the bytes. */
static void assert_cfg_equal(const rtl_config_t *a, const rtl_config_t *b)
{
    assert_int_equal(a->width, b->width);
    assert_int_equal(a->height, b->height);
    assert_true(a->clock_hz == b->clock_hz);
    assert_fmt_equal(&a->xy, &b->xy);
    assert_fmt_equal(&a->z, &b->z);
    assert_fmt_equal(&a->w, &b->w);
    assert_fmt_equal(&a->a, &b->a);
    assert_int_equal(a->overflow, b->overflow);
    assert_int_equal(a->ps_buffer, b->ps_buffer);
    assert_int_equal(a->su_adders, b->su_adders);
    assert_int_equal(a->su_stack_depth, b->su_stack_depth);
    assert_int_equal(a->su_max_depth, b->su_max_depth);
    assert_int_equal(a->su_rounding, b->su_rounding);
    assert_true(a->su_flatness_px == b->su_flatness_px);
    assert_int_equal(a->su_shade_cycles, b->su_shade_cycles);
    assert_int_equal(a->su_cull_backfaces, b->su_cull_backfaces);
    assert_int_equal(a->sg_max_active, b->sg_max_active);
    assert_int_equal(a->sg_setup_cycles, b->sg_setup_cycles);
    assert_int_equal(a->sg_frac_bits, b->sg_frac_bits);
    assert_int_equal(a->zb_pixels_per_clock, b->zb_pixels_per_clock);
    assert_int_equal(a->zb_setup_cycles, b->zb_setup_cycles);
    assert_int_equal(a->zb_aa_samples, b->zb_aa_samples);
    assert_int_equal(a->zb_aa_resolve_per_clock, b->zb_aa_resolve_per_clock);
    assert_int_equal(a->zb_span_buffer, b->zb_span_buffer);
    assert_int_equal(a->zb_sort_cycles, b->zb_sort_cycles);
    assert_int_equal(a->zb_test_cycles, b->zb_test_cycles);
    assert_int_equal(a->zb_merge_depth, b->zb_merge_depth);
    assert_memory_equal(a->colour, b->colour, 3);
    assert_int_equal(a->mem_bus_bytes, b->mem_bus_bytes);
    assert_int_equal(a->mem_latency, b->mem_latency);
    assert_int_equal(a->mem_burst, b->mem_burst);
    assert_int_equal(a->fifo_ps_su, b->fifo_ps_su);
    assert_int_equal(a->fifo_su_ps, b->fifo_su_ps);
    assert_int_equal(a->fifo_su_sg, b->fifo_su_sg);
    assert_int_equal(a->fifo_sg_zb, b->fifo_sg_zb);
    assert_memory_equal(a, b, sizeof *a);
}

static void assert_contains(const char *hay, const char *needle)
{
    if (!strstr(hay, needle))
        fail_msg("'%s' does not contain '%s'", hay, needle);
}

/* Assignment rejected with rc and a message containing want; c unchanged. */
static void expect_set_fails(const char *assign, int rc, const char *want)
{
    rtl_config_t c = defaults(), before = c;
    pl_diag_t d;
    memset(&d, 0, sizeof d);
    int got = hwcfg_set(&c, assign, &d);
    if (got != rc)
        fail_msg("hwcfg_set(\"%s\") = %d (%s), want %d", assign, got, d.msg, rc);
    assert_string_equal(d.file, "--hw-set");
    assert_int_equal(d.line, 0);
    assert_contains(d.msg, want);
    assert_cfg_equal(&c, &before);
}

static rtl_config_t set_ok(rtl_config_t c, const char *assign)
{
    pl_diag_t d;
    memset(&d, 0, sizeof d);
    int rc = hwcfg_set(&c, assign, &d);
    if (rc != PL_OK)
        fail_msg("hwcfg_set(\"%s\") = %d: %s", assign, rc, d.msg);
    return c;
}

static char *print_to_string(const rtl_config_t *c, size_t *len)
{
    char *buf = NULL;
    size_t n = 0;
    FILE *f = open_memstream(&buf, &n);
    assert_non_null(f);
    hwcfg_print(f, c);
    assert_int_equal(fclose(f), 0);
    *len = n;
    return buf;
}

/* A temporary directory per test group. */
static void write_file(const char *path, const char *text, size_t len)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(text, 1, len, f), len);
    assert_int_equal(fclose(f), 0);
}

/* Write text to fixture_tmp/name and load it over the defaults. */
static int load_text(const char *name, const char *text, rtl_config_t *c, pl_diag_t *d, char *path, size_t pn)
{
    snprintf(path, pn, "%s/%s", fixture_tmp, name);
    write_file(path, text, strlen(text));
    *c = defaults();
    memset(d, 0, sizeof *d);
    return hwcfg_load_file(c, path, d);
}

/* File rejected at line with rc and a message containing want; c unchanged. */
static void expect_file_fails(const char *text, int line, int rc, const char *want)
{
    char path[512];
    rtl_config_t c;
    pl_diag_t d;
    int got = load_text("bad.ini", text, &c, &d, path, sizeof path);
    if (got != rc || d.line != line)
        fail_msg("file ---\n%s--- gave %d at line %d (%s), want %d at line %d", text, got, d.line, d.msg, rc,
                 line);
    assert_string_equal(d.file, path);
    assert_contains(d.msg, want);
    rtl_config_t def = defaults();
    assert_cfg_equal(&c, &def);
}

/* ---------------------------------------------------------------- tests */

static void test_defaults(void **state)
{
    (void)state;
    rtl_config_t c = defaults();
    assert_int_equal(c.width, 512);
    assert_int_equal(c.height, 512);
    assert_true(c.clock_hz == 100000000u);
    assert_int_equal(c.xy.int_bits, 15);
    assert_int_equal(c.xy.frac_bits, 8);
    assert_int_equal(c.xy.is_signed, 1);
    assert_int_equal(c.z.int_bits, 0);
    assert_int_equal(c.z.frac_bits, 24);
    assert_int_equal(c.z.is_signed, 0);
    assert_int_equal(c.w.int_bits, 3);
    assert_int_equal(c.w.frac_bits, 20);
    assert_int_equal(c.w.is_signed, 1);
    assert_int_equal(c.a.int_bits, 1);
    assert_int_equal(c.a.frac_bits, 12);
    assert_int_equal(c.a.is_signed, 0);
    assert_int_equal(c.overflow, FX_SATURATE);
    assert_int_equal(c.ps_buffer, 64);
    assert_int_equal(c.ps_memory_slots, 16384);
    assert_int_equal(c.sim_skip, 1);
    assert_true(c.sim_cycle_cap == UINT64_C(1) << 36);
    assert_int_equal(c.su_adders, 16);
    assert_int_equal(c.su_stack_depth, 16);
    assert_int_equal(c.su_max_depth, 24);
    assert_int_equal(c.su_rounding, FX_HALF_EVEN);
    assert_true(c.su_flatness_px == 0.5);
    assert_int_equal(c.su_shade_cycles, 4);
    assert_int_equal(c.su_cull_backfaces, 0);
    assert_int_equal(c.sg_max_active, 1024);
    assert_int_equal(c.sg_setup_cycles, 2);
    assert_int_equal(c.sg_frac_bits, 16);
    assert_int_equal(c.zb_pixels_per_clock, 1);
    assert_int_equal(c.zb_setup_cycles, 2);
    assert_int_equal(c.zb_aa_samples, 1); /* anti-aliasing off: today's frames */
    assert_int_equal(c.zb_aa_resolve_per_clock, 4);
    assert_int_equal(c.zb_visibility, 0);
    assert_int_equal(c.zb_alpha, 0);
    assert_int_equal(c.zb_span_buffer, 1024);
    assert_int_equal(c.zb_sort_cycles, 1);
    assert_int_equal(c.zb_test_cycles, 2);
    assert_int_equal(c.zb_merge_depth, 512);
    assert_int_equal(c.colour[0], 255);
    assert_int_equal(c.colour[1], 219);
    assert_int_equal(c.colour[2], 158);
    assert_int_equal(c.mem_bus_bytes, 8);
    assert_int_equal(c.mem_latency, 20);
    assert_int_equal(c.mem_burst, 8);
    assert_int_equal(c.fifo_ps_su, 4);
    assert_int_equal(c.fifo_su_ps, 4);
    assert_int_equal(c.fifo_su_sg, 4);
    assert_int_equal(c.fifo_sg_zb, 4);
    /* Deterministic bytes, and the defaults pass every check. */
    rtl_config_t c2;
    memset(&c2, 0x5A, sizeof c2);
    rtl_config_default(&c2);
    assert_memory_equal(&c, &c2, sizeof c);
    pl_diag_t d;
    memset(&d, 0, sizeof d);
    assert_int_equal(hwcfg_check(&c, &d), PL_OK);
}

/* The default printed for each key is the value rtl_config_default sets:
 * setting every key to its printed default changes nothing. */
static void test_printed_defaults_are_defaults(void **state)
{
    (void)state;
    rtl_config_t c = defaults(), def = c;
    size_t len;
    char *text = print_to_string(&c, &len);
    int keys = 0;
    for (char *p = text; (p = strstr(p, "(default ")) != NULL; keys++) {
        p += 9;
        char dv[64];
        size_t n = strcspn(p, ",");
        assert_true(n < sizeof dv);
        memcpy(dv, p, n);
        dv[n] = 0;
        char assign[128];
        snprintf(assign, sizeof assign, "%s=%s", specs[keys].key, dv);
        c = set_ok(c, assign);
    }
    assert_int_equal(keys, NSPECS);
    assert_cfg_equal(&c, &def);
    free(text);
}

static void test_set_each_key(void **state)
{
    (void)state;
    rtl_config_t d0 = defaults(), e, c;
#define SET(assign, mutate)                                                                                        \
    do {                                                                                                           \
        e = d0;                                                                                                    \
        mutate;                                                                                                    \
        c = set_ok(d0, assign);                                                                                    \
        assert_cfg_equal(&c, &e);                                                                                  \
    } while (0)
    SET("clock_hz=200000000", e.clock_hz = 200000000u);
    SET("clock_hz=10000000000", e.clock_hz = 10000000000u);
    SET("su.adders=32", e.su_adders = 32);
    SET("su.stack_depth=64", e.su_stack_depth = 64);
    SET("su.max_depth=48", e.su_max_depth = 48);
    SET("su.rounding=trunc", e.su_rounding = FX_TRUNC);
    SET("su.rounding=half_up", e.su_rounding = FX_HALF_UP);
    SET("su.rounding=half_even", e.su_rounding = FX_HALF_EVEN);
    SET("su.flatness_px=0.25", e.su_flatness_px = 0.25);
    SET("su.flatness_px=64", e.su_flatness_px = 64.0);
    SET("su.flatness_px=0.015625", e.su_flatness_px = 0.015625);
    SET("su.shade_cycles=1000", e.su_shade_cycles = 1000);
    SET("su.cull_backfaces=1", e.su_cull_backfaces = 1);
    SET("su.cull_backfaces=0", e.su_cull_backfaces = 0);
    SET("fmt.xy_int_bits=20", e.xy.int_bits = 20);
    SET("fmt.xy_frac_bits=0", e.xy.frac_bits = 0);
    SET("fmt.z_bits=32", e.z.frac_bits = 32);
    SET("fmt.w_int_bits=16", e.w.int_bits = 16);
    SET("fmt.w_frac_bits=4", e.w.frac_bits = 4);
    SET("fmt.attr_bits=16", e.a.frac_bits = 16);
    SET("fmt.overflow=wrap", e.overflow = FX_WRAP);
    SET("fmt.overflow=saturate", e.overflow = FX_SATURATE);
    SET("ps.buffer=0", e.ps_buffer = 0);
    SET("ps.buffer=65536", e.ps_buffer = 65536);
    SET("sg.max_active=1048576", e.sg_max_active = 1048576);
    SET("sg.setup_cycles=100", e.sg_setup_cycles = 100);
    SET("sg.frac_bits=0", e.sg_frac_bits = 0);
    SET("zb.pixels_per_clock=64", e.zb_pixels_per_clock = 64);
    SET("zb.setup_cycles=1", e.zb_setup_cycles = 1);
    SET("zb.aa_samples=16", e.zb_aa_samples = 16);
    SET("zb.aa_samples=1", e.zb_aa_samples = 1);
    SET("zb.aa_resolve_per_clock=64", e.zb_aa_resolve_per_clock = 64);
    SET("zb.span_buffer=1", e.zb_span_buffer = 1);
    SET("zb.span_buffer=65536", e.zb_span_buffer = 65536);
    SET("zb.sort_cycles=0", e.zb_sort_cycles = 0);
    SET("zb.test_cycles=100", e.zb_test_cycles = 100);
    SET("zb.merge_depth=0", e.zb_merge_depth = 0);
    for (int b = 1; b <= 128; b *= 2) {
        char a[32];
        snprintf(a, sizeof a, "mem.bus_bytes=%d", b);
        SET(a, e.mem_bus_bytes = b);
    }
    SET("mem.latency=0", e.mem_latency = 0);
    SET("mem.burst=256", e.mem_burst = 256);
    SET("fifo.depth=7", (e.fifo_ps_su = 7, e.fifo_su_ps = 7, e.fifo_su_sg = 7, e.fifo_sg_zb = 7));
    SET("fifo.ps_su=1", e.fifo_ps_su = 1);
    SET("fifo.su_ps=2", e.fifo_su_ps = 2);
    SET("fifo.su_sg=8", e.fifo_su_sg = 8);
    SET("fifo.sg_zb=1024", e.fifo_sg_zb = 1024);
    SET("su.adders=+5", e.su_adders = 5); /* strtol's sign and leading zeros are decimal */
    SET("su.adders=010", e.su_adders = 10);
#undef SET
}

/* Every integer key: min and max accepted, one past either end refused with
 * the key and the range in the message. */
static void test_bounds_every_key(void **state)
{
    (void)state;
    for (size_t i = 0; i < NSPECS; i++) {
        const spec_t *s = &specs[i];
        char a[128], want[128], range[64];
        if (s->kind == K_INT) {
            snprintf(range, sizeof range, "(%lld..%lld)", s->min, s->max);
            snprintf(a, sizeof a, "%s=%lld", s->key, s->min);
            (void)set_ok(defaults(), a);
            snprintf(a, sizeof a, "%s=%lld", s->key, s->max);
            (void)set_ok(defaults(), a);
            snprintf(a, sizeof a, "%s=%lld", s->key, s->min - 1);
            snprintf(want, sizeof want, "%s: value %lld out of range %s", s->key, s->min - 1, range);
            expect_set_fails(a, PL_ERR_RANGE, want);
            snprintf(a, sizeof a, "%s=%lld", s->key, s->max + 1);
            snprintf(want, sizeof want, "%s: value %lld out of range %s", s->key, s->max + 1, range);
            expect_set_fails(a, PL_ERR_RANGE, want);
        }
        if (s->kind != K_ENUM) {
            snprintf(a, sizeof a, "%s=x", s->key);
            snprintf(want, sizeof want, "%s: 'x' is not a", s->key);
            expect_set_fails(a, PL_ERR_PARSE, want);
        } else {
            snprintf(a, sizeof a, "%s=bogus", s->key);
            snprintf(want, sizeof want, "%s: 'bogus' is not one of ", s->key);
            expect_set_fails(a, PL_ERR_PARSE, want);
            for (int k = 0; s->names[k]; k++) {
                snprintf(a, sizeof a, "%s=%s", s->key, s->names[k]);
                (void)set_ok(defaults(), a);
            }
        }
    }
}

static void test_set_errors(void **state)
{
    (void)state;
    expect_set_fails("su.adders=0", PL_ERR_RANGE, "su.adders: value 0 out of range (1..1024)");
    expect_set_fails("su.adders=x", PL_ERR_PARSE, "su.adders: 'x' is not an integer");
    expect_set_fails("su.adders=32x", PL_ERR_PARSE, "su.adders: '32x' is not an integer");
    expect_set_fails("su.adders=", PL_ERR_PARSE, "su.adders: '' is not an integer");
    expect_set_fails("su.adders= 3", PL_ERR_PARSE, "su.adders: ' 3' is not an integer");
    expect_set_fails("su.adders=3 ", PL_ERR_PARSE, "su.adders: '3 ' is not an integer");
    expect_set_fails("su.adders=0x10", PL_ERR_PARSE, "is not an integer");
    expect_set_fails("su.adders=1.5", PL_ERR_PARSE, "is not an integer");
    expect_set_fails("su.adders=99999999999999999999999", PL_ERR_RANGE, "su.adders: value 99999999999999999999999 out of range");
    expect_set_fails("clock_hz=1e8", PL_ERR_PARSE, "clock_hz: '1e8' is not an integer");
    expect_set_fails("clock_hz=-1", PL_ERR_RANGE, "clock_hz: value -1 out of range (1000..10000000000)");
    expect_set_fails("su.flatness_px=0", PL_ERR_RANGE, "su.flatness_px: value 0 out of range ([1/64, 64])");
    expect_set_fails("su.flatness_px=-0.5", PL_ERR_RANGE, "out of range");
    expect_set_fails("su.flatness_px=64.000001", PL_ERR_RANGE, "out of range");
    expect_set_fails("su.flatness_px=nan", PL_ERR_RANGE, "su.flatness_px: value nan out of range");
    expect_set_fails("su.flatness_px=inf", PL_ERR_RANGE, "out of range");
    expect_set_fails("su.flatness_px=1e999", PL_ERR_RANGE, "out of range");
    expect_set_fails("su.flatness_px=abc", PL_ERR_PARSE, "su.flatness_px: 'abc' is not a number");
    expect_set_fails("su.flatness_px=0x1p-1", PL_ERR_PARSE, "is not a number");
    expect_set_fails("su.flatness_px=0.5px", PL_ERR_PARSE, "is not a number");
    expect_set_fails("su.rounding=round", PL_ERR_PARSE, "su.rounding: 'round' is not one of trunc|half_up|half_even");
    expect_set_fails("su.rounding=TRUNC", PL_ERR_PARSE, "is not one of");
    expect_set_fails("fmt.overflow=clamp", PL_ERR_PARSE, "fmt.overflow: 'clamp' is not one of saturate|wrap");
    expect_set_fails("mem.bus_bytes=3", PL_ERR_RANGE, "mem.bus_bytes: value 3 is not one of 1|2|4|8|16|32|64|128");
    expect_set_fails("mem.bus_bytes=256", PL_ERR_RANGE, "mem.bus_bytes: value 256 out of range");
    expect_set_fails("mem.bus_bytes=0", PL_ERR_RANGE, "mem.bus_bytes: value 0 out of range");
    expect_set_fails("su.adderz=3", PL_ERR_PARSE, "unknown key 'su.adderz'");
    expect_set_fails("foo.bar=1", PL_ERR_PARSE, "unknown key 'foo.bar'");
    expect_set_fails("adders=3", PL_ERR_PARSE, "unknown key 'adders' (did you mean su.adders?)");
    expect_set_fails("su.clock_hz=3", PL_ERR_PARSE, "(did you mean clock_hz at the top of the file?)");
    expect_set_fails("clock.clock_hz=3", PL_ERR_PARSE, "unknown key 'clock.clock_hz'");
    expect_set_fails("su.adders.x=3", PL_ERR_PARSE, "unknown key 'su.adders.x'");
    expect_set_fails("su.adders = 3", PL_ERR_PARSE, "unknown key 'su.adders '");
    expect_set_fails("noequals", PL_ERR_USAGE, "'noequals' is not KEY=VALUE");
    expect_set_fails("=5", PL_ERR_USAGE, "is not KEY=VALUE");
    expect_set_fails("", PL_ERR_USAGE, "is not KEY=VALUE");
    expect_set_fails("fifo.depth=0", PL_ERR_RANGE, "fifo.depth: value 0 out of range (1..1024)");
    expect_set_fails("fifo.su_sg=1025", PL_ERR_RANGE, "fifo.su_sg: value 1025 out of range (1..1024)");
    /* Untrusted bytes in messages are cut and made printable. */
    expect_set_fails("su.adders=\x01\x7f" "aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa", PL_ERR_PARSE,
                     "su.adders: '??aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa...' is not an integer");
    /* A failed list changes nothing, even the assignments before the bad one. */
    rtl_config_t c = defaults(), before = c;
    const char *list[] = {"su.adders=32", "su.max_depth=99"};
    pl_diag_t d;
    memset(&d, 0, sizeof d);
    assert_int_equal(hwcfg_set_list(&c, 2, list, &d), PL_ERR_RANGE);
    assert_contains(d.msg, "su.max_depth: value 99 out of range (1..48)");
    assert_cfg_equal(&c, &before);
    /* NULL diag is allowed. */
    assert_int_equal(hwcfg_set(&c, "su.adders=0", NULL), PL_ERR_RANGE);
    assert_int_equal(hwcfg_set(&c, "su.adders=5", NULL), PL_OK);
    assert_int_equal(c.su_adders, 5);
}

static void test_fifo_precedence(void **state)
{
    (void)state;
    char path[512];
    rtl_config_t c;
    pl_diag_t d;
    /* In a file, the override wins whatever the order. */
    assert_int_equal(load_text("f1.ini", "[fifo]\nsu_sg = 8\ndepth = 2\n", &c, &d, path, sizeof path), PL_OK);
    assert_int_equal(c.fifo_ps_su, 2);
    assert_int_equal(c.fifo_su_ps, 2);
    assert_int_equal(c.fifo_su_sg, 8);
    assert_int_equal(c.fifo_sg_zb, 2);
    assert_int_equal(load_text("f2.ini", "[fifo]\ndepth = 2\nsu_sg = 8\nps_su=3\n", &c, &d, path, sizeof path), PL_OK);
    assert_int_equal(c.fifo_ps_su, 3);
    assert_int_equal(c.fifo_su_ps, 2);
    assert_int_equal(c.fifo_su_sg, 8);
    assert_int_equal(c.fifo_sg_zb, 2);
    /* Same within one --hw-set list. */
    const char *list[] = {"fifo.su_sg=8", "fifo.depth=2"};
    c = defaults();
    assert_int_equal(hwcfg_set_list(&c, 2, list, &d), PL_OK);
    assert_int_equal(c.fifo_ps_su, 2);
    assert_int_equal(c.fifo_su_sg, 8);
    assert_int_equal(c.fifo_sg_zb, 2);
    /* A repeated key in a list: the last one. */
    const char *rep[] = {"fifo.depth=5", "su.adders=3", "su.adders=9", "fifo.depth=6"};
    c = defaults();
    assert_int_equal(hwcfg_set_list(&c, 4, rep, &d), PL_OK);
    assert_int_equal(c.su_adders, 9);
    assert_int_equal(c.fifo_su_ps, 6);
    /* Across sources the later source wins: a file's override, then --hw-set fifo.depth. */
    assert_int_equal(load_text("f3.ini", "[fifo]\nsu_sg = 8\n", &c, &d, path, sizeof path), PL_OK);
    c = set_ok(c, "fifo.depth=3");
    assert_int_equal(c.fifo_su_sg, 3);
    assert_int_equal(c.fifo_sg_zb, 3);
    /* ... and a file's depth, then an --hw-set override. */
    assert_int_equal(load_text("f4.ini", "[fifo]\ndepth = 16\n", &c, &d, path, sizeof path), PL_OK);
    c = set_ok(c, "fifo.sg_zb=1");
    assert_int_equal(c.fifo_ps_su, 16);
    assert_int_equal(c.fifo_sg_zb, 1);
    /* A file without fifo.depth leaves the other FIFOs as they were. */
    c = set_ok(defaults(), "fifo.depth=9");
    snprintf(path, sizeof path, "%s/f5.ini", fixture_tmp);
    write_file(path, "[fifo]\nps_su = 1\n", 16);
    assert_int_equal(hwcfg_load_file(&c, path, &d), PL_OK);
    assert_int_equal(c.fifo_ps_su, 1);
    assert_int_equal(c.fifo_su_ps, 9);
}

static void test_cross_checks(void **state)
{
    (void)state;
    pl_diag_t d;
    memset(&d, 0, sizeof d);
    /* su.projection = exact: xy and H widths together at most 60 */
    rtl_config_t e = set_ok(set_ok(defaults(), "sg.frac_bits=0"), "fmt.xy_frac_bits=21");
    assert_int_equal(hwcfg_check(&e, &d), PL_ERR_RANGE);
    assert_contains(d.msg, "= 61 exceeds 60");
    e = set_ok(e, "fmt.h_frac_bits=22");
    assert_int_equal(hwcfg_check(&e, &d), PL_OK);
    /* the paper's datapath limits */
    rtl_config_t c = set_ok(set_ok(set_ok(defaults(), "su.projection=affine"), "fmt.xy_int_bits=24"), "fmt.xy_frac_bits=16");
    assert_int_equal(hwcfg_check(&c, &d), PL_ERR_RANGE);
    assert_contains(d.msg, "fmt.xy_int_bits + fmt.xy_frac_bits + 1 = 41 exceeds 40");
    assert_string_equal(d.file, "");
    assert_int_equal(d.line, 0);
    c = set_ok(c, "fmt.xy_frac_bits=15"); /* 40: at the limit */
    c = set_ok(c, "sg.frac_bits=7");      /* 24 + 2 * 15 + 1 + 7 = 62: the set-up limit */
    assert_int_equal(hwcfg_check(&c, &d), PL_OK);
    c = set_ok(c, "sg.frac_bits=8");
    assert_int_equal(hwcfg_check(&c, &d), PL_ERR_RANGE);
    assert_contains(d.msg, "fmt.xy_int_bits + 2 * fmt.xy_frac_bits + 1 + sg.frac_bits = 63 exceeds 62");

    c = set_ok(set_ok(defaults(), "fmt.w_int_bits=10"), "fmt.w_frac_bits=20");
    assert_int_equal(hwcfg_check(&c, &d), PL_OK);
    c = set_ok(c, "fmt.w_frac_bits=21");
    assert_int_equal(hwcfg_check(&c, &d), PL_ERR_RANGE);
    assert_contains(d.msg, "fmt.w_int_bits + fmt.w_frac_bits + 1 = 32 exceeds 31");

    c = set_ok(set_ok(defaults(), "fmt.z_bits=32"), "sg.frac_bits=17");
    assert_int_equal(hwcfg_check(&c, &d), PL_ERR_RANGE);
    assert_contains(d.msg, "fmt.z_bits + sg.frac_bits = 49 exceeds 48");

    /* An intermediate state may break a rule; only the final one is checked. */
    c = set_ok(defaults(), "fmt.xy_frac_bits=20"); /* 15 + 40 + 1 + 16 > 62 */
    c = set_ok(c, "sg.frac_bits=4");
    assert_int_equal(hwcfg_check(&c, &d), PL_OK);

    /* A config built by hand is checked key by key too. */
    c = defaults();
    c.su_adders = 0;
    assert_int_equal(hwcfg_check(&c, &d), PL_ERR_RANGE);
    assert_contains(d.msg, "su.adders: value 0 out of range (1..1024)");
    c = defaults();
    c.su_rounding = (fx_round_t)7;
    assert_int_equal(hwcfg_check(&c, &d), PL_ERR_PARSE);
    assert_contains(d.msg, "su.rounding: '7' is not one of");
    c = defaults();
    c.mem_bus_bytes = 24;
    assert_int_equal(hwcfg_check(&c, &d), PL_ERR_RANGE);
    assert_contains(d.msg, "mem.bus_bytes");
    c = defaults();
    c.su_flatness_px = NAN;
    assert_int_equal(hwcfg_check(&c, &d), PL_ERR_RANGE);
    assert_contains(d.msg, "su.flatness_px");
    c = defaults();
    c.z.int_bits = 1;
    assert_int_equal(hwcfg_check(&c, &d), PL_ERR_RANGE);
    assert_contains(d.msg, "z unsigned with 0 integer bits");
    c = defaults();
    c.fifo_su_ps = 0;
    assert_int_equal(hwcfg_check(&c, &d), PL_ERR_RANGE);
    assert_contains(d.msg, "fifo.su_ps: value 0 out of range");
}

/* xorshift64: deterministic random configs. */
static uint64_t rng = 0x9E3779B97F4A7C15u;
static uint64_t next_rand(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return rng;
}

static void check_round_trip(const rtl_config_t *c)
{
    size_t len;
    char *text = print_to_string(c, &len);
    /* Read back over a config that differs in every key. */
    rtl_config_t back = defaults();
    const char *other[] = {"clock_hz=1234", "su.adders=1023", "su.stack_depth=63", "su.max_depth=47",
                           "su.rounding=half_up", "su.flatness_px=63.5", "su.shade_cycles=999", "su.cull_backfaces=1",
                           "fmt.xy_int_bits=5", "fmt.xy_frac_bits=23", "fmt.z_bits=31", "fmt.w_int_bits=15",
                           "fmt.w_frac_bits=29", "fmt.attr_bits=15", "fmt.overflow=wrap", "ps.buffer=65535",
                           "sg.max_active=1048575", "sg.setup_cycles=99", "sg.frac_bits=23",
                           "zb.pixels_per_clock=63", "zb.setup_cycles=99", "zb.aa_samples=8",
                           "zb.aa_resolve_per_clock=63", "mem.bus_bytes=64", "mem.latency=9999",
                           "mem.burst=255", "fifo.ps_su=1021", "fifo.su_ps=1022", "fifo.su_sg=1023",
                           "fifo.sg_zb=1019"};
    pl_diag_t d;
    memset(&d, 0, sizeof d);
    assert_int_equal(hwcfg_set_list(&back, (int)(sizeof other / sizeof other[0]), other, &d), PL_OK);
    int rc = hwcfg_load_buffer(&back, text, len, "printed", &d);
    if (rc != PL_OK)
        fail_msg("printed config does not load: %s:%d: %s\n%s", d.file, d.line, d.msg, text);
    assert_cfg_equal(&back, c);
    /* Printing is deterministic. */
    size_t len2;
    char *text2 = print_to_string(&back, &len2);
    assert_int_equal(len, len2);
    assert_memory_equal(text, text2, len);
    free(text2);
    free(text);
}

static void test_round_trip(void **state)
{
    (void)state;
    rtl_config_t c = defaults();
    check_round_trip(&c);
    /* Hand-picked awkward values. */
    const char *odd[] = {"su.flatness_px=0.1", "su.flatness_px=0.0156250001", "su.flatness_px=63.999999999999993",
                         "su.flatness_px=0.30000000000000004"};
    for (size_t i = 0; i < sizeof odd / sizeof odd[0]; i++) {
        c = set_ok(defaults(), odd[i]);
        check_round_trip(&c);
    }
    /* Random valid values of every key (rules across keys do not matter here). */
    for (int iter = 0; iter < 300; iter++) {
        c = defaults();
        for (size_t i = 0; i < NSPECS; i++) {
            const spec_t *s = &specs[i];
            char a[128];
            uint64_t r = next_rand();
            switch (s->kind) {
            case K_INT:
                snprintf(a, sizeof a, "%s=%lld", s->key, s->min + (long long)(r % (uint64_t)(s->max - s->min + 1)));
                break;
            case K_POW2: { /* a power of two in [min, max] */
                int np = 0;
                while ((s->min << np) <= s->max)
                    np++;
                snprintf(a, sizeof a, "%s=%lld", s->key, s->min << (r % (uint64_t)np));
                break;
            }
            case K_DBL: {
                double v = (double)(r >> 11) / 9007199254740992.0 * (double)s->max;
                if (v <= 0)
                    v = 1e-6;
                snprintf(a, sizeof a, "%s=%.17g", s->key, v);
                break;
            }
            case K_ENUM: {
                int n = 0;
                while (s->names[n])
                    n++;
                snprintf(a, sizeof a, "%s=%s", s->key, s->names[r % (uint64_t)n]);
                break;
            }
            }
            c = set_ok(c, a);
        }
        check_round_trip(&c);
    }
    /* Through a real file as well. */
    c = set_ok(set_ok(defaults(), "fifo.su_sg=77"), "su.flatness_px=0.7");
    char path[512];
    snprintf(path, sizeof path, "%s/printed.ini", fixture_tmp);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    hwcfg_print(f, &c);
    assert_int_equal(fclose(f), 0);
    rtl_config_t back = defaults();
    pl_diag_t d;
    memset(&d, 0, sizeof d);
    assert_int_equal(hwcfg_load_file(&back, path, &d), PL_OK);
    assert_cfg_equal(&back, &c);
}

static void test_print_format(void **state)
{
    (void)state;
    rtl_config_t c = set_ok(defaults(), "su.adders=32");
    size_t len;
    char *text = print_to_string(&c, &len);
    assert_contains(text, "# subdivision adders per clock (default 16, range 1..1024)\nadders = 32\n");
    assert_contains(text, "(default half_even, range trunc|half_up|half_even)\nrounding = half_even\n");
    assert_contains(text, "(default 0.5, range [1/64, 64])\nflatness_px = 0.5\n");
    assert_contains(text, "(default 8, range 1|2|4|8|16|32|64|128)\nbus_bytes = 8\n");
    /* Fixed section order; clock_hz before the first section. */
    const char *order[] = {"\nclock_hz = ", "\n[su]\n", "\n[fmt]\n", "\n[ps]\n", "\n[sg]\n",
                           "\n[zb]\n", "\n[mem]\n", "\n[fifo]\n"};
    const char *prev = text;
    for (size_t i = 0; i < sizeof order / sizeof order[0]; i++) {
        const char *p = strstr(text, order[i]);
        if (!p || p < prev)
            fail_msg("'%s' missing or out of order", order[i]);
        prev = p;
    }
    assert_true(strstr(text, "clock_hz = ") < strchr(text, '['));
    /* Every key line is preceded by its comment line. */
    int keys = 0;
    for (char *line = text; *line;) {
        char *nl = strchr(line, '\n');
        assert_non_null(nl);
        if (*line != '#' && *line != '[' && line != nl) {
            keys++;
            assert_true(line >= text + 2);
            char *prev_line = line - 2;
            while (prev_line > text && prev_line[-1] != '\n')
                prev_line--;
            assert_true(prev_line[0] == '#');
            assert_non_null(strstr(prev_line, "(default "));
        }
        line = nl + 1;
    }
    assert_int_equal(keys, NSPECS);
    free(text);
}

static void test_markdown(void **state)
{
    (void)state;
    char *buf = NULL;
    size_t n = 0;
    FILE *f = open_memstream(&buf, &n);
    assert_non_null(f);
    hwcfg_write_markdown(f);
    assert_int_equal(fclose(f), 0);
    assert_contains(buf, "| key | default | range | meaning |\n|---|---|---|---|\n");
    assert_contains(buf, "| `su.adders` | 16 | 1..1024 | subdivision adders per clock |\n");
    assert_contains(buf, "| `su.rounding` | half_even | trunc\\|half_up\\|half_even |");
    for (size_t i = 0; i < NSPECS; i++) {
        char row[64];
        snprintf(row, sizeof row, "| `%s` | ", specs[i].key);
        assert_contains(buf, row);
    }
    assert_contains(buf, "`fmt.xy_int_bits + fmt.xy_frac_bits + 1` <= 40");
    free(buf);
}

static void test_file_ok(void **state)
{
    (void)state;
    char path[512];
    rtl_config_t c;
    pl_diag_t d;
    const char *text = "\xEF\xBB\xBF; a hardware description\r\n"
                       "# hash comments too\r\n"
                       "clock_hz = 200000000\r\n"
                       "\r\n"
                       "[ su ]  ; spaces inside brackets\r\n"
                       "   adders = 32 ; inline comment\r\n"
                       "\trounding:trunc\r\n"
                       "[fmt]\r\n"
                       "overflow=wrap\r\n"
                       "[su]\r\n"
                       "max_depth = 30\r\n"
                       "[ps]\r\n"
                       "[mem]\r\n"
                       "bus_bytes = 16"; /* no final newline */
    assert_int_equal(load_text("ok.ini", text, &c, &d, path, sizeof path), PL_OK);
    rtl_config_t e = defaults();
    e.clock_hz = 200000000u;
    e.su_adders = 32;
    e.su_rounding = FX_TRUNC;
    e.overflow = FX_WRAP;
    e.su_max_depth = 30;
    e.mem_bus_bytes = 16;
    assert_cfg_equal(&c, &e);
    /* Empty file and comment-only file change nothing. */
    assert_int_equal(load_text("empty.ini", "", &c, &d, path, sizeof path), PL_OK);
    e = defaults();
    assert_cfg_equal(&c, &e);
    assert_int_equal(load_text("comments.ini", "; x\n\n# y\n   \n", &c, &d, path, sizeof path), PL_OK);
    assert_cfg_equal(&c, &e);
    /* From a buffer that is not NUL-terminated. */
    char buf[] = {'[', 's', 'u', ']', '\n', 'a', 'd', 'd', 'e', 'r', 's', '=', '7', '9'};
    c = defaults();
    assert_int_equal(hwcfg_load_buffer(&c, buf, 13, "buf", &d), PL_OK);
    assert_int_equal(c.su_adders, 7);
}

static void test_file_errors(void **state)
{
    (void)state;
    expect_file_fails("clock_hz = 200000000\n[su]\nadders = 32\nadderz = 3\n", 4, PL_ERR_PARSE,
                      "unknown key 'su.adderz'");
    expect_file_fails("[su]\n\nadders = 0\n", 3, PL_ERR_RANGE, "su.adders: value 0 out of range (1..1024)");
    expect_file_fails("; c\n[su]\nadders = x\n", 3, PL_ERR_PARSE, "su.adders: 'x' is not an integer");
    expect_file_fails("[su]\nadders = 4 junk\n", 2, PL_ERR_PARSE, "su.adders: '4 junk' is not an integer");
    expect_file_fails("[su]\nadders = 4;c\n", 2, PL_ERR_PARSE, "su.adders: '4;c' is not an integer");
    expect_file_fails("[su]\nadders =\n", 2, PL_ERR_PARSE, "su.adders: '' is not an integer");
    expect_file_fails("[su]\nadders = 2\nmax_depth = 3\n\nadders = 5\n", 5, PL_ERR_PARSE,
                      "duplicate key 'su.adders' (first set on line 2)");
    expect_file_fails("[su]\nadders = 2\n[fmt]\n[su]\nadders = 2\n", 5, PL_ERR_PARSE, "duplicate key 'su.adders'");
    expect_file_fails("clock_hz=1000\n[su]\n[foo]\n", 3, PL_ERR_PARSE, "unknown section [foo]");
    expect_file_fails("[clock]\nclock_hz = 1000\n", 1, PL_ERR_PARSE, "unknown section [clock]");
    expect_file_fails("[]\n", 1, PL_ERR_PARSE, "unknown section []");
    expect_file_fails("[su]\nadders 32\n", 2, PL_ERR_PARSE, "malformed line");
    expect_file_fails("[su\nadders = 32\n", 1, PL_ERR_PARSE, "malformed line");
    expect_file_fails("[su] adders = 3\n", 1, PL_ERR_PARSE, "text after the section header");
    /* The first error in the file is the one reported. */
    expect_file_fails("[su]\nadders\nadderz = 3\n", 2, PL_ERR_PARSE, "malformed line");
    expect_file_fails("[su]\nadderz = 3\nadders\n", 2, PL_ERR_PARSE, "unknown key 'su.adderz'");
    expect_file_fails("adders = 3\n", 1, PL_ERR_PARSE, "unknown key 'adders' (did you mean su.adders?)");
    expect_file_fails("[su]\nclock_hz = 1000\n", 2, PL_ERR_PARSE,
                      "unknown key 'su.clock_hz' (did you mean clock_hz at the top of the file?)");
    expect_file_fails("[fifo]\nsu.adders = 3\n", 2, PL_ERR_PARSE, "unknown key 'fifo.su.adders'");
    expect_file_fails("[su]\n= 3\n", 2, PL_ERR_PARSE, "unknown key 'su.'");
    expect_file_fails("[su]\nflatness_px = 0\n", 2, PL_ERR_RANGE, "su.flatness_px: value 0 out of range ([1/64, 64])");
    expect_file_fails("[su]\nrounding = nearest\n", 2, PL_ERR_PARSE, "su.rounding: 'nearest' is not one of");
    expect_file_fails("[mem]\nbus_bytes = 12\n", 2, PL_ERR_RANGE, "mem.bus_bytes: value 12 is not one of");
    expect_file_fails("clock_hz = 999\n", 1, PL_ERR_RANGE, "clock_hz: value 999 out of range (1000..10000000000)");
    /* Continuation-style indentation is not a continuation: a duplicate. */
    expect_file_fails("[su]\nadders = 3\n  adders = 4\n", 3, PL_ERR_PARSE, "duplicate key 'su.adders'");

    /* A long line, a NUL byte (buffer API). */
    char longline[1024];
    memset(longline, 0, sizeof longline);
    strcpy(longline, "[su]\n; ");
    memset(longline + 7, 'x', 400);
    strcat(longline, "\nadders = 3\n");
    expect_file_fails(longline, 2, PL_ERR_PARSE, "line longer than");
    rtl_config_t c = defaults(), before = c;
    pl_diag_t d;
    memset(&d, 0, sizeof d);
    const char nul[] = "[su]\nadders = 3\nmax_depth = 4\0\n";
    assert_int_equal(hwcfg_load_buffer(&c, nul, sizeof nul - 1, "nul.ini", &d), PL_ERR_PARSE);
    assert_string_equal(d.file, "nul.ini");
    assert_int_equal(d.line, 3);
    assert_contains(d.msg, "NUL byte");
    assert_cfg_equal(&c, &before);
}

static void test_file_io(void **state)
{
    (void)state;
    rtl_config_t c = defaults(), before = c;
    pl_diag_t d;
    memset(&d, 0, sizeof d);
    assert_int_equal(hwcfg_load_file(&c, fixture_tmp, &d), PL_ERR_IO);
    assert_string_equal(d.file, fixture_tmp);
    assert_int_equal(d.line, 0);
    assert_contains(d.msg, strerror(EISDIR));
    char path[512];
    snprintf(path, sizeof path, "%s/missing.ini", fixture_tmp);
    assert_int_equal(hwcfg_load_file(&c, path, &d), PL_ERR_IO);
    assert_contains(d.msg, strerror(ENOENT));
    assert_int_equal(hwcfg_load_file(&c, "", &d), PL_ERR_IO);
    assert_cfg_equal(&c, &before);
    if (geteuid() != 0) { /* root reads anything */
        snprintf(path, sizeof path, "%s/noperm.ini", fixture_tmp);
        write_file(path, "[su]\n", 5);
        assert_int_equal(chmod(path, 0), 0);
        assert_int_equal(hwcfg_load_file(&c, path, &d), PL_ERR_IO);
        assert_contains(d.msg, strerror(EACCES));
    }
}

static void test_file_size_limit(void **state)
{
    (void)state;
    /* Exactly the limit: 64-byte lines, the first one a key. */
    size_t lim = HWCFG_MAX_FILE_BYTES;
    assert_int_equal(lim, 1048576u);
    char *text = malloc(lim + 2);
    assert_non_null(text);
    for (size_t i = 0; i < lim; i += 64) {
        memset(text + i, ' ', 63);
        text[i] = ';';
        text[i + 63] = '\n';
    }
    memcpy(text, "clock_hz = 5000  ", 17);
    char path[512];
    snprintf(path, sizeof path, "%s/big.ini", fixture_tmp);
    write_file(path, text, lim);
    rtl_config_t c = defaults();
    pl_diag_t d;
    memset(&d, 0, sizeof d);
    assert_int_equal(hwcfg_load_file(&c, path, &d), PL_OK);
    assert_true(c.clock_hz == 5000u);
    assert_int_equal(hwcfg_load_buffer(&c, text, lim, "big", &d), PL_OK);
    /* One byte more. */
    text[lim] = '\n';
    write_file(path, text, lim + 1);
    c = defaults();
    rtl_config_t before = c;
    assert_int_equal(hwcfg_load_file(&c, path, &d), PL_ERR_NOMEM);
    assert_string_equal(d.file, path);
    assert_contains(d.msg, "larger than the limit of 1048576 bytes");
    assert_int_equal(hwcfg_load_buffer(&c, text, lim + 1, "big", &d), PL_ERR_NOMEM);
    assert_contains(d.msg, "larger than the limit");
    assert_cfg_equal(&c, &before);
    free(text);
    /* Not a regular file: a FIFO is refused at once, without waiting for a writer. */
    snprintf(path, sizeof path, "%s/pipe.ini", fixture_tmp);
    assert_int_equal(mkfifo(path, 0600), 0);
    c = defaults();
    assert_int_equal(hwcfg_load_file(&c, path, &d), PL_ERR_IO);
    assert_contains(d.msg, "a FIFO, not a regular file");
    assert_cfg_equal(&c, &before);
}

/* docs/hw-keys.md is the table hwcfg_write_markdown() makes, so the docs
 * cannot drift from the key table. Regenerate with PL_WRITE_DOCS=1. */
static void test_docs_table_current(void **state)
{
    (void)state;
    const char *dir = getenv("PL_DOCS");
    if (!dir) {
        printf("# PL_DOCS not set: skipped\n");
        return;
    }
    char path[1024];
    snprintf(path, sizeof path, "%s/hw-keys.md", dir);
    char *want = NULL;
    size_t wlen = 0;
    FILE *m = open_memstream(&want, &wlen);
    assert_non_null(m);
    hwcfg_write_markdown(m);
    fclose(m);
    if (getenv("PL_WRITE_DOCS")) {
        FILE *f = fopen(path, "w");
        assert_non_null(f);
        fwrite(want, 1, wlen, f);
        fclose(f);
    }
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    char *got = malloc(wlen + 2);
    assert_non_null(got);
    size_t glen = fread(got, 1, wlen + 1, f);
    fclose(f);
    assert_int_equal(glen, wlen);
    assert_memory_equal(got, want, wlen);
    free(got);
    free(want);
}

PL_TEST_MAIN(fixture_tmp_setup, fixture_tmp_teardown, test_defaults, test_printed_defaults_are_defaults,
             test_set_each_key, test_bounds_every_key, test_set_errors, test_fifo_precedence, test_cross_checks,
             test_round_trip, test_print_format, test_markdown, test_file_ok, test_file_errors, test_file_io,
             test_file_size_limit, test_docs_table_current)
