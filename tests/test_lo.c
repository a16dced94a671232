/* test_lo.c - line out: the MEM_FB write (bytes, cycles against mem_cost),
 * the framebuffer row and taps it leaves, and the cleared buffer. */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "pl_test.h"
#include "blockbench.h"
#include "lo.h"
#include "mem.h"
#include "rtl.h"
#include "zb.h"

#define W 40
#define H 4

static rtl_config_t cfg_make(void)
{
    rtl_config_t c = blockbench_cfg(W, H);
    blockbench_bus(&c);
    return c;
}

typedef struct bench {
    rtl_config_t c;
    mem_t m;
    lo_t lo;
    uint32_t depth[W];
    uint8_t rgb[W * 3], cov[W];
    zb_line_t line;
    uint8_t fb[W * H * 3], tcov[W * H];
    uint32_t tdepth[W * H];
    uint64_t cycle;
} bench_t;

static void bench_init(bench_t *b, const rtl_config_t *c, int taps)
{
    memset(b, 0, sizeof *b);
    b->c = *c;
    memset(b->fb, 0xAA, sizeof b->fb);
    memset(b->tcov, 0xAA, sizeof b->tcov);
    memset(b->tdepth, 0xAA, sizeof b->tdepth);
    mem_init(&b->m, c->mem_bus_bytes, c->mem_latency, c->mem_burst);
    assert_int_equal(lo_init(&b->lo, c, &b->m, b->fb, taps ? b->tdepth : NULL, taps ? b->tcov : NULL), 0);
    b->line = (zb_line_t){b->depth, b->rgb, b->cov};
}

/* A recognisable line: depth, colour and coverage all depend on the pixel. */
static void fill(bench_t *b, int seed)
{
    for (int i = 0; i < W; i++) {
        b->depth[i] = (uint32_t)(1000 * i + seed);
        b->cov[i] = (uint8_t)((i + seed) & 1);
        for (int k = 0; k < 3; k++)
            b->rgb[3 * i + k] = (uint8_t)(7 * i + 50 * k + seed);
    }
}

/* The pipeline's order: LO, then the bus. */
static void bench_cycle(bench_t *b)
{
    lo_tick(&b->lo);
    mem_tick(&b->m);
    b->cycle++;
    const unit_stats_t *u = &b->lo.st.u;
    assert_int_equal(u->busy + u->stall_in + u->stall_out + u->idle, b->cycle);
}

static uint64_t write_line(bench_t *b, int32_t y)
{
    assert_true(lo_can_accept(&b->lo));
    lo_accept(&b->lo, &b->line, y);
    assert_false(lo_can_accept(&b->lo));
    uint64_t t0 = b->cycle;
    while (b->lo.active) {
        bench_cycle(b);
        assert_true(b->cycle - t0 < 100000);
    }
    return b->cycle - t0;
}

static void assert_cleared(const bench_t *b)
{
    for (int i = 0; i < W; i++) {
        assert_int_equal(b->depth[i], 0xffffffu);
        assert_int_equal(b->cov[i], 0);
        for (int k = 0; k < 3; k++)
            assert_int_equal(b->rgb[3 * i + k], 0);
    }
}

/* W * 3 = 120 bytes: 15 beats of 8 bytes, 2 bursts: 2 * 20 + 15 = 55 bus
 * cycles. LO issues (busy), waits while the bus works (stall_out), then copies
 * and clears (busy): mem_cost + 1 cycles, the last wait cycle overlapping the
 * bus's last beat. */
static void test_write(void **state)
{
    (void)state;
    rtl_config_t c = cfg_make();
    static bench_t b;
    bench_init(&b, &c, 1);
    bench_cycle(&b); /* nothing to do */
    assert_int_equal(b.lo.st.u.idle, 1);
    fill(&b, 3);
    uint8_t rgb[W * 3], cov[W];
    uint32_t depth[W];
    memcpy(rgb, b.rgb, sizeof rgb);
    memcpy(cov, b.cov, sizeof cov);
    memcpy(depth, b.depth, sizeof depth);
    uint64_t cost = mem_cost(&b.m, W * 3);
    assert_int_equal(cost, 55);
    assert_int_equal(write_line(&b, 2), cost + 1);
    assert_true(lo_can_accept(&b.lo));
    assert_int_equal(b.lo.st.u.busy, 2);
    assert_int_equal(b.lo.st.u.stall_out, cost - 1);
    assert_int_equal(b.lo.st.lines, 1);
    assert_int_equal(b.lo.st.bytes, W * 3);
    const mem_port_stats_t *fs = &b.m.st[MEM_FB];
    assert_int_equal(fs->write_bytes, W * 3);
    assert_int_equal(fs->read_bytes, 0);
    assert_int_equal(fs->requests, 1);
    assert_int_equal(fs->bursts, 2);
    assert_int_equal(fs->bus_cycles, cost);
    assert_int_equal(b.m.st[MEM_PATCH].requests + b.m.st[MEM_SPILL].requests, 0);
    /* Row 2 is the line; the other rows are untouched. */
    assert_memory_equal(&b.fb[2 * W * 3], rgb, W * 3);
    assert_memory_equal(&b.tdepth[2 * W], depth, W * sizeof depth[0]);
    assert_memory_equal(&b.tcov[2 * W], cov, W);
    for (int y = 0; y < H; y++) {
        if (y == 2)
            continue;
        for (int i = 0; i < W * 3; i++)
            assert_int_equal(b.fb[y * W * 3 + i], 0xAA);
        for (int i = 0; i < W; i++) {
            assert_int_equal(b.tcov[y * W + i], 0xAA);
            assert_int_equal(b.tdepth[y * W + i], 0xAAAAAAAAu);
        }
    }
    assert_cleared(&b);
    /* Back to idle afterwards. */
    bench_cycle(&b);
    assert_int_equal(b.lo.st.u.idle, 2);
    /* A second line, another row. */
    fill(&b, 9);
    memcpy(rgb, b.rgb, sizeof rgb);
    assert_int_equal(write_line(&b, 0), cost + 1);
    assert_memory_equal(&b.fb[0], rgb, W * 3);
    assert_int_equal(b.lo.st.lines, 2);
    assert_int_equal(b.lo.st.bytes, 2 * W * 3);
    assert_int_equal(b.lo.lines_done, 2);
    assert_int_equal(b.m.st[MEM_FB].bus_cycles, 2 * cost);
}

/* No taps: the framebuffer row only. Another bus shape: 4-byte beats, bursts
 * of 2, latency 3: 30 beats, 15 bursts, 15 * 3 + 30 = 75 cycles. */
static void test_no_taps_bus_shape(void **state)
{
    (void)state;
    rtl_config_t c = cfg_make();
    c.mem_bus_bytes = 4;
    c.mem_burst = 2;
    c.mem_latency = 3;
    static bench_t b;
    bench_init(&b, &c, 0);
    fill(&b, 1);
    uint8_t rgb[W * 3];
    memcpy(rgb, b.rgb, sizeof rgb);
    assert_int_equal(mem_cost(&b.m, W * 3), 75);
    assert_int_equal(write_line(&b, H - 1), 76);
    assert_int_equal(b.m.st[MEM_FB].bursts, 15);
    assert_memory_equal(&b.fb[(H - 1) * W * 3], rgb, W * 3);
    assert_int_equal(b.tcov[0], 0xAA); /* not attached: untouched */
    assert_cleared(&b);
}

/* The bus busy with another port first (round robin from PATCH): LO waits for
 * that transfer too, all of it as stall_out. */
static void test_contention(void **state)
{
    (void)state;
    rtl_config_t c = cfg_make();
    static bench_t b;
    bench_init(&b, &c, 1);
    fill(&b, 5);
    uint64_t cp = mem_cost(&b.m, 64), cf = mem_cost(&b.m, W * 3);
    mem_request(&b.m, MEM_PATCH, 64, 0);
    assert_int_equal(write_line(&b, 1), cp + cf + 1);
    assert_int_equal(b.lo.st.u.busy, 2);
    assert_int_equal(b.lo.st.u.stall_out, cp + cf - 1);
    assert_int_equal(b.m.st[MEM_FB].wait_cycles, cp);
}

static void test_init(void **state)
{
    (void)state;
    rtl_config_t c = cfg_make();
    static bench_t b;
    bench_init(&b, &c, 1);
    lo_t l;
    rtl_config_t x;
    assert_int_equal(lo_init(&l, &c, NULL, b.fb, NULL, NULL), -1);
    assert_int_equal(lo_init(&l, &c, &b.m, NULL, NULL, NULL), -1);
    x = c, x.width = 0;
    assert_int_equal(lo_init(&l, &x, &b.m, b.fb, NULL, NULL), -1);
    x = c, x.height = 16385;
    assert_int_equal(lo_init(&l, &x, &b.m, b.fb, NULL, NULL), -1);
    x = c, x.z = (fx_fmt_t){1, 32, 0};
    assert_int_equal(lo_init(&l, &x, &b.m, b.fb, NULL, NULL), -1);
    assert_int_equal(lo_init(&l, &c, &b.m, b.fb, NULL, NULL), 0);
    assert_true(lo_can_accept(&l));
    /* reset drops a line in flight */
    lo_accept(&l, &b.line, 0);
    lo_reset(&l);
    assert_true(lo_can_accept(&l));
    assert_int_equal(l.st.lines, 0);
}

PL_TEST_MAIN(NULL, NULL, test_write, test_no_taps_bus_shape, test_contention, test_init)
