/* test_zb.c - z-buffer and shader with a real LO and memory bus: the pixel
 * range rule, the depth test, the colour rule, pixel-loop cycles, and the line
 * buffer handoff (stalls while LO is busy, alternating buffers, no write into
 * the buffer LO holds). */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "pl_test.h"
#include "blockbench.h"
#include "fifo.h"
#include "lo.h"
#include "mem.h"
#include "rtl.h"
#include "zb.h"

#define W 40
#define H 8
#define FAR 0xffffffu /* fx_max of the 24-bit depth */

static rtl_config_t cfg_make(void)
{
    rtl_config_t c = blockbench_cfg(W, H);
    c.sg_frac_bits = 16;
    c.zb_pixels_per_clock = 1;
    c.zb_setup_cycles = 2;
    c.colour[0] = 255;
    c.colour[1] = 219;
    c.colour[2] = 158;
    blockbench_bus(&c);
    return c;
}

/* The end of line y (spans: blockbench_span, in pixels). */
static rtl_span_t eol(int32_t y)
{
    rtl_span_t s;
    memset(&s, 0, sizeof s);
    s.kind = K_EOL;
    s.y = y;
    return s;
}

#define MAXFEED 64

typedef struct bench {
    rtl_config_t c;
    mem_t m;
    lo_t lo;
    zb_t z;
    fifo_t in;
    rtl_span_t ib[4];
    uint32_t depth[2][W];
    uint8_t rgb[2][W * 3], cov[2][W];
    uint8_t fb[W * H * 3], tcov[W * H];
    uint32_t tdepth[W * H];
    rtl_span_t feed[MAXFEED];
    int n_feed, i_feed;
    uint64_t cycle;
    /* the buffer LO holds, as it was handed over */
    const struct zb_line *held;
    uint32_t snap_depth[W];
    uint8_t snap_rgb[W * 3], snap_cov[W];
    int order[16], n_order; /* buffer index of each handoff */
    uint64_t held_checks;
} bench_t;

static void bench_init(bench_t *b, const rtl_config_t *c)
{
    memset(b, 0, sizeof *b);
    b->c = *c;
    memset(b->fb, 0xAA, sizeof b->fb);
    mem_init(&b->m, c->mem_bus_bytes, c->mem_latency, c->mem_burst);
    fifo_init(&b->in, "sg_zb", b->ib, sizeof b->ib[0], 4);
    assert_int_equal(lo_init(&b->lo, c, &b->m, b->fb, b->tdepth, b->tcov), 0);
    zb_line_t l0 = {b->depth[0], b->rgb[0], b->cov[0]}, l1 = {b->depth[1], b->rgb[1], b->cov[1]};
    assert_int_equal(zb_init(&b->z, c, &b->in, &b->lo, l0, l1), 0);
}

static void add(bench_t *b, rtl_span_t s)
{
    assert_true(b->n_feed < MAXFEED);
    b->feed[b->n_feed++] = s;
}

/* One cycle in the pipeline's order (lo, zb, mem), then the driver feeds. */
static void bench_cycle(bench_t *b)
{
    lo_tick(&b->lo);
    zb_tick(&b->z);
    mem_tick(&b->m);
    if (b->lo.active) {
        const struct zb_line *l = b->lo.buf;
        if (l != b->held) { /* handed over this cycle: remember it */
            b->held = l;
            memcpy(b->snap_depth, l->depth, sizeof b->snap_depth);
            memcpy(b->snap_rgb, l->rgb, sizeof b->snap_rgb);
            memcpy(b->snap_cov, l->cov, sizeof b->snap_cov);
            assert_true(b->n_order < 16);
            b->order[b->n_order++] = l == &b->z.buf[0] ? 0 : 1;
        } else { /* ZB must not touch the buffer LO holds */
            assert_memory_equal(b->snap_depth, l->depth, sizeof b->snap_depth);
            assert_memory_equal(b->snap_rgb, l->rgb, sizeof b->snap_rgb);
            assert_memory_equal(b->snap_cov, l->cov, sizeof b->snap_cov);
            b->held_checks++;
        }
    } else {
        b->held = NULL;
    }
    if (b->i_feed < b->n_feed && fifo_ready(&b->in))
        fifo_push(&b->in, &b->feed[b->i_feed++]);
    fifo_sample(&b->in);
    b->cycle++;
    const unit_stats_t *u = &b->z.st.u;
    assert_int_equal(u->busy + u->stall_in + u->stall_out + u->idle, b->cycle);
    u = &b->lo.st.u;
    assert_int_equal(u->busy + u->stall_in + u->stall_out + u->idle, b->cycle);
}

static int bench_done(const bench_t *b)
{
    return b->i_feed == b->n_feed && !fifo_valid(&b->in) && b->z.phase == ZB_P_IDLE && !b->lo.active;
}

static void bench_run(bench_t *b)
{
    while (!bench_done(b)) {
        bench_cycle(b);
        assert_true(b->cycle < 1000000);
    }
}

static const uint8_t *px(const bench_t *b, int y, int i) { return &b->fb[((size_t)y * W + (size_t)i) * 3]; }

/* Covered pixels of a row, as a bit mask. */
static uint64_t covmask(const bench_t *b, int y)
{
    uint64_t m = 0;
    for (int i = 0; i < W; i++)
        if (b->tcov[y * W + i])
            m |= (uint64_t)1 << i;
    return m;
}

static uint64_t range(int i0, int i1) { return (((uint64_t)1 << (i1 + 1)) - 1) & ~(((uint64_t)1 << i0) - 1); }

/* Pixel centres in [xl, xr), clipped to the line. */
static void test_pixel_range(void **state)
{
    (void)state;
    rtl_config_t c = cfg_make();
    static bench_t b;
    bench_init(&b, &c);
    add(&b, blockbench_span(0, 10.25, 20.75, 0.5, 0.5, 1.0, 1.0)); /* 10..20 */
    add(&b, eol(0));
    add(&b, blockbench_span(1, 10.5, 20.5, 0.5, 0.5, 1.0, 1.0)); /* centre on xl in, on xr out: 10..19 */
    add(&b, eol(1));
    add(&b, blockbench_span(2, -5.0, 3.2, 0.5, 0.5, 1.0, 1.0)); /* clipped left: 0..2 */
    add(&b, blockbench_span(2, 35.6, 100.0, 0.5, 0.5, 1.0, 1.0)); /* clipped right: 36..39 */
    add(&b, eol(2));
    add(&b, blockbench_span(3, 10.6, 11.4, 0.5, 0.5, 1.0, 1.0)); /* between two centres: none */
    add(&b, blockbench_span(3, 50.0, 60.0, 0.5, 0.5, 1.0, 1.0)); /* off the line: none */
    add(&b, eol(3));
    bench_run(&b);
    assert_int_equal(covmask(&b, 0), range(10, 20));
    assert_int_equal(covmask(&b, 1), range(10, 19));
    assert_int_equal(covmask(&b, 2), range(0, 2) | range(36, 39));
    assert_int_equal(covmask(&b, 3), 0);
    for (int y = 0; y < 4; y++)
        for (int i = 0; i < W; i++) {
            int on = (int)((covmask(&b, y) >> i) & 1);
            assert_int_equal(b.tdepth[y * W + i], on ? 1u << 23 : FAR);
            assert_int_equal(px(&b, y, i)[0], on ? 255 : 0);
            assert_int_equal(px(&b, y, i)[1], on ? 219 : 0);
            assert_int_equal(px(&b, y, i)[2], on ? 158 : 0);
        }
    /* Rows not handed over are untouched. */
    assert_int_equal(px(&b, 5, 0)[0], 0xAA);
    const zb_stats_t *st = &b.z.st;
    assert_int_equal(st->spans, 6);
    assert_int_equal(st->pixels_tested, 11 + 10 + 3 + 4);
    assert_int_equal(st->pixels_written, 11 + 10 + 3 + 4);
    assert_int_equal(st->depth_rejects, 0);
    assert_int_equal(st->lines, 4);
    /* S per span, one pixel per cycle, one cycle per EOL; waiting for LO
     * (mem_cost 55 per line) comes on top as stall_out. */
    assert_int_equal(st->u.busy, 6 * 2 + 28 + 4);
    assert_int_equal(st->u.stall_in, 0);
    assert_true(st->u.stall_out > 0);
}

/* The nearer span wins whatever the order; z is interpolated at centres. */
static void test_depth(void **state)
{
    (void)state;
    rtl_config_t c = cfg_make();
    static bench_t b;
    bench_init(&b, &c);
    rtl_span_t nearer = blockbench_span(0, 5.0, 25.0, 0.25, 0.25, 0.5, 0.5);
    rtl_span_t farther = blockbench_span(0, 15.0, 35.0, 0.75, 0.75, 1.0, 1.0);
    add(&b, nearer);
    add(&b, farther);
    add(&b, eol(0));
    nearer.y = farther.y = 1;
    add(&b, farther);
    add(&b, nearer);
    add(&b, eol(1));
    /* Line 2: a depth ramp 0.25 .. 0.75 over [10, 20): z(i) = 0.25 + 0.05 (i + 0.5 - 10). */
    add(&b, blockbench_span(2, 10.0, 20.0, 0.25, 0.75, 1.0, 1.0));
    add(&b, eol(2));
    bench_run(&b);
    for (int y = 0; y < 2; y++)
        for (int i = 0; i < W; i++) {
            const uint8_t *p = px(&b, y, i);
            uint32_t d = b.tdepth[y * W + i];
            if (i >= 5 && i <= 24) { /* nearer: a = 0.5 */
                assert_int_equal(d, 1u << 22);
                assert_int_equal(p[0], 128);
                assert_int_equal(p[1], 110);
                assert_int_equal(p[2], 79);
            } else if (i >= 25 && i <= 34) {
                assert_int_equal(d, 3u << 22);
                assert_int_equal(p[0], 255);
            } else {
                assert_int_equal(d, FAR);
                assert_int_equal(b.tcov[y * W + i], 0);
            }
        }
    /* Line 0 (nearer first): 20 + 10 written, 10 rejected; line 1 (farther
     * first): 20 + 20 written, the nearer overwrites; then the ramp's 10. */
    assert_int_equal(b.z.st.depth_rejects, 10);
    assert_int_equal(b.z.st.pixels_written, 30 + 40 + 10);
    assert_int_equal(b.z.st.pixels_tested, 40 + 40 + 10);
    /* The ramp: truncated 24-bit depth within 1 LSB of the exact value, and
     * strictly increasing (dz is 0.05 of full range per pixel). */
    for (int i = 10; i < 20; i++) {
        double zd = 0.25 + 0.05 * (i + 0.5 - 10);
        double got = b.tdepth[2 * W + i];
        assert_true(fabs(got - floor(ldexp(zd, 24))) <= 1.0);
        if (i > 10)
            assert_true(b.tdepth[2 * W + i] > b.tdepth[2 * W + i - 1]);
    }
}

/* colour = min(255, (aq * colour + 2^(A-1)) >> A), aq = clamp(a >> E, 0, 2^A). */
static void test_colour(void **state)
{
    (void)state;
    rtl_config_t c = cfg_make();
    static bench_t b;
    bench_init(&b, &c);
    add(&b, blockbench_span(0, 0.0, 10.0, 0.5, 0.5, 0.5, 0.5));
    add(&b, blockbench_span(0, 10.0, 20.0, 0.5, 0.5, 1.5, 1.5));   /* over 1.0: clamped to 1.0 */
    add(&b, blockbench_span(0, 20.0, 30.0, 0.5, 0.5, -0.1, -0.1)); /* below 0: clamped to 0, still covered */
    add(&b, eol(0));
    add(&b, blockbench_span(1, 0.0, 40.0, 0.5, 0.5, 0.0, 1.0)); /* a gradient: a(i) = (i + 0.5) / 40 */
    add(&b, eol(1));
    bench_run(&b);
    for (int i = 0; i < 10; i++) {
        assert_int_equal(px(&b, 0, i)[0], 128);
        assert_int_equal(px(&b, 0, i)[1], 110); /* 109.5 + 0.5 */
        assert_int_equal(px(&b, 0, i)[2], 79);  /* 79 + 0.5, floored */
        assert_int_equal(px(&b, 0, 10 + i)[0], 255);
        assert_int_equal(px(&b, 0, 10 + i)[1], 219);
        assert_int_equal(px(&b, 0, 10 + i)[2], 158);
        for (int k = 0; k < 3; k++)
            assert_int_equal(px(&b, 0, 20 + i)[k], 0);
        assert_int_equal(b.tcov[20 + i], 1);
    }
    for (int i = 0; i < W; i++) {
        double a = (i + 0.5) / 40.0;
        for (int k = 0; k < 3; k++) {
            double want = floor((floor(a * 4096.0) * c.colour[k] + 2048.0) / 4096.0);
            assert_true(fabs(px(&b, 1, i)[k] - want) <= 1.0);
        }
        if (i > 0)
            assert_true(px(&b, 1, i)[0] >= px(&b, 1, i - 1)[0]);
    }
    assert_int_equal(px(&b, 1, W - 1)[0], 252); /* a = 0.9875: 251.8 + 0.5 */
}

/* Cycles of one span with n pixels: zb.setup_cycles + ceil(n / P). */
static uint64_t span_cycles(int ppc, int setup, double xl, double xr)
{
    rtl_config_t c = cfg_make();
    c.zb_pixels_per_clock = ppc;
    c.zb_setup_cycles = setup;
    static bench_t b;
    bench_init(&b, &c);
    add(&b, blockbench_span(0, xl, xr, 0.5, 0.5, 1.0, 1.0));
    bench_run(&b);
    assert_int_equal(b.z.st.spans, 1);
    return b.z.st.u.busy;
}

static void test_pixels_per_clock(void **state)
{
    (void)state;
    /* 11 pixels (10..20). */
    assert_int_equal(span_cycles(1, 2, 10.25, 20.75), 2 + 11);
    assert_int_equal(span_cycles(4, 2, 10.25, 20.75), 2 + 3); /* the last group of 3 costs a cycle */
    assert_int_equal(span_cycles(11, 2, 10.25, 20.75), 2 + 1);
    assert_int_equal(span_cycles(64, 1, 0.0, 40.0), 1 + 1);
    assert_int_equal(span_cycles(4, 5, 0.0, 40.0), 5 + 10);
    assert_int_equal(span_cycles(1, 1, 0.0, 40.0), 1 + 40);
    /* No pixel: only the set-up. */
    assert_int_equal(span_cycles(1, 3, 10.6, 11.4), 3);
    /* 1 vs 4 pixels per clock over a long run: the pixel loop is 4x shorter. */
    uint64_t p1 = span_cycles(1, 2, 0.0, 40.0) - 2, p4 = span_cycles(4, 2, 0.0, 40.0) - 2;
    assert_int_equal(p1, 4 * p4);
}

/* EOL waits (stall_out) while LO writes the previous line: with LO ticked
 * before mem and the bus free, LO holds a line for mem_cost(W * 3) + 1 cycles
 * from the handoff, so the next handoff stalls exactly mem_cost cycles. */
static void test_handoff_stall(void **state)
{
    (void)state;
    rtl_config_t c = cfg_make();
    c.mem_latency = 200;
    static bench_t b;
    bench_init(&b, &c);
    uint64_t cost = mem_cost(&b.m, W * 3);
    assert_int_equal(cost, 2 * 200 + 15);
    add(&b, eol(0));
    add(&b, eol(1));
    bench_run(&b);
    assert_int_equal(b.z.st.lines, 2);
    assert_int_equal(b.z.st.u.busy, 2);
    assert_int_equal(b.z.st.u.stall_out, cost);
    assert_int_equal(b.lo.st.u.busy, 4);
    assert_int_equal(b.lo.st.u.stall_out, 2 * (cost - 1));
    assert_int_equal(b.lo.st.lines, 2);
    assert_int_equal(b.m.st[MEM_FB].write_bytes, 2 * W * 3);
}

/* Lines 0..5 with spans arriving while LO still writes the previous line: the
 * buffers alternate, each row gets its own line, and the buffer LO holds is
 * never written (checked every cycle by the bench). */
static void test_alternate(void **state)
{
    (void)state;
    rtl_config_t c = cfg_make();
    c.mem_latency = 60;
    static bench_t b;
    bench_init(&b, &c);
    for (int y = 0; y < 6; y++) {
        add(&b, blockbench_span(y, 2.0 * y, 2.0 * y + 10.0, 0.5, 0.5, 1.0, 1.0));
        add(&b, blockbench_span(y, 30.0, 31.0 + y, 0.25, 0.25, 0.5, 0.5));
        add(&b, eol(y));
    }
    bench_run(&b);
    assert_int_equal(b.n_order, 6);
    for (int k = 0; k < 6; k++)
        assert_int_equal(b.order[k], k & 1);
    assert_true(b.held_checks > 100);
    assert_true(b.z.st.u.stall_out > 0);
    for (int y = 0; y < 6; y++)
        assert_int_equal(covmask(&b, y), range(2 * y, 2 * y + 9) | range(30, 30 + y));
    /* Both line buffers come back cleared. */
    for (int k = 0; k < 2; k++)
        for (int i = 0; i < W; i++) {
            assert_int_equal(b.depth[k][i], FAR);
            assert_int_equal(b.cov[k][i], 0);
            assert_int_equal(b.rgb[k][3 * i], 0);
        }
}

static void test_init(void **state)
{
    (void)state;
    rtl_config_t c = cfg_make();
    static bench_t b;
    bench_init(&b, &c);
    zb_line_t l0 = {b.depth[0], b.rgb[0], b.cov[0]}, l1 = {b.depth[1], b.rgb[1], b.cov[1]};
    zb_t z;
    rtl_config_t x;
    x = c, x.zb_pixels_per_clock = 0;
    assert_int_equal(zb_init(&z, &x, &b.in, &b.lo, l0, l1), -1);
    x = c, x.zb_pixels_per_clock = 65;
    assert_int_equal(zb_init(&z, &x, &b.in, &b.lo, l0, l1), -1);
    x = c, x.zb_setup_cycles = 0;
    assert_int_equal(zb_init(&z, &x, &b.in, &b.lo, l0, l1), -1);
    x = c, x.zb_setup_cycles = 101;
    assert_int_equal(zb_init(&z, &x, &b.in, &b.lo, l0, l1), -1);
    x = c, x.z = (fx_fmt_t){0, 33, 0};
    assert_int_equal(zb_init(&z, &x, &b.in, &b.lo, l0, l1), -1);
    l1.cov = NULL;
    assert_int_equal(zb_init(&z, &c, &b.in, &b.lo, l0, l1), -1);
    l1.cov = b.cov[1];
    x = c, x.zb_pixels_per_clock = 64, x.zb_setup_cycles = 100, x.z = (fx_fmt_t){0, 32, 0};
    memset(b.depth, 0, sizeof b.depth);
    assert_int_equal(zb_init(&z, &x, &b.in, &b.lo, l0, l1), 0);
    assert_int_equal(b.depth[0][0], 0xffffffffu); /* reset clears to the format's maximum */
    assert_int_equal(b.depth[1][W - 1], 0xffffffffu);
}

/* The Gouraud colours come from a table filled at zb_init (fmt.attr_bits up
 * to ZB_LUT_BITS), else from the products themselves: both give the same
 * bytes. Each configuration is run twice, once with the table switched off,
 * over ramps that cross 0 and 1.0 (clamped) and overlap (depth test). */
static void test_colour_table(void **state)
{
    (void)state;
    static const uint8_t colours[][3] = {{255, 219, 158}, {1, 2, 3}, {37, 255, 0}, {255, 255, 255}};
    static const int abits[] = {1, 8, ZB_LUT_BITS};
    static bench_t b0, b1;
    for (size_t ci = 0; ci < sizeof colours / sizeof colours[0]; ci++)
        for (size_t ai = 0; ai < sizeof abits / sizeof abits[0]; ai++) {
            rtl_config_t c = cfg_make();
            memcpy(c.colour, colours[ci], 3);
            c.a.frac_bits = abits[ai];
            bench_t *bs[2] = {&b0, &b1};
            for (int k = 0; k < 2; k++) {
                bench_init(bs[k], &c);
                assert_int_equal(bs[k]->z.lut_ok, 1);
                if (k == 1)
                    bs[k]->z.lut_ok = 0; /* the products */
                for (int y = 0; y < H; y++) {
                    add(bs[k], blockbench_span(y, 0.0, 40.0, 0.5, 0.5, -0.2 + 0.01 * y, 1.3 - 0.02 * y));
                    add(bs[k], blockbench_span(y, 3.5 + y, 31.0, 0.25, 0.75, 0.9, 0.1)); /* in front on the left */
                    add(bs[k], eol(y));
                }
                bench_run(bs[k]);
            }
            assert_memory_equal(b0.fb, b1.fb, sizeof b0.fb);
            assert_memory_equal(b0.tdepth, b1.tdepth, sizeof b0.tdepth);
            assert_int_equal(b0.z.st.pixels_written, b1.z.st.pixels_written);
            assert_int_equal(b0.cycle, b1.cycle);
        }
}

PL_TEST_MAIN(NULL, NULL, test_pixel_range, test_depth, test_colour, test_colour_table, test_pixels_per_clock, test_handoff_stall,
             test_alternate, test_init)
