/* test_ps.c - test bench of the Y-sorted patch store: bucket order, end-of-line
 * protocol, returned pieces, on-chip buffer versus patch-memory traffic, and
 * back-pressure. */
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "pl_test.h"
#include "ps.h"
#include "su.h"

enum { H = 12, NHOST = 6, SLOTS = 64 };

typedef struct bench {
    rtl_config_t cfg;
    mem_t mem;
    fifo_t out, in;
    rtl_piece_t out_buf[2], in_buf[2];
    rtl_piece_t slots[SLOTS];
    int32_t links[SLOTS], heads[H];
    uint32_t bn[H];
    ps_t ps;
} bench_t;

/* A piece whose control points span y in [top, top + 2.5] pixels. */
static void make_piece(const rtl_config_t *c, rtl_piece_t *p, double top, int id)
{
    memset(p, 0, sizeof *p);
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            p->p[i][j][C_X] = fx_from_double(10.0 + i + 0.01 * id, &c->xy, FX_SATURATE, NULL);
            p->p[i][j][C_Y] = fx_from_double(top + 2.5 * j / 3.0, &c->xy, FX_SATURATE, NULL);
        }
    p->depth = (uint8_t)id; /* a tag the store carries through untouched */
}

static void bench_init(bench_t *b, int buffer, const double *tops, int n)
{
    memset(b, 0, sizeof *b);
    rtl_config_default(&b->cfg);
    b->cfg.su_projection = RTL_PROJ_AFFINE; /* the paper's mode: these values */
    b->cfg.height = H;
    b->cfg.width = 64;
    b->cfg.ps_buffer = buffer;
    mem_init(&b->mem, b->cfg.mem_bus_bytes, b->cfg.mem_latency, b->cfg.mem_burst);
    fifo_init(&b->out, "ps_su", b->out_buf, sizeof(rtl_piece_t), 2);
    fifo_init(&b->in, "su_ps", b->in_buf, sizeof(rtl_piece_t), 2);
    for (int k = 0; k < n; k++)
        make_piece(&b->cfg, &b->slots[buffer + k], tops[k], k + 1);
    assert_int_equal(ps_init(&b->ps, &b->cfg, &b->out, &b->in, &b->mem, b->slots, 0, b->links, SLOTS, b->heads, b->bn, n),
                     0);
}

static void tick(bench_t *b, uint64_t *cycles)
{
    ps_tick(&b->ps);
    mem_tick(&b->mem);
    fifo_sample(&b->out);
    (*cycles)++;
}

static void test_top_line(void **state)
{
    (void)state;
    rtl_config_t c;
    rtl_config_default(&c);
    c.su_projection = RTL_PROJ_AFFINE; /* the paper's mode: these values */
    rtl_piece_t p;
    make_piece(&c, &p, 3.5, 0);
    assert_int_equal(ps_top_line(&c, &p), 3); /* centre 3.5 is at the top: line 3 */
    make_piece(&c, &p, 3.51, 0);
    assert_int_equal(ps_top_line(&c, &p), 4);
    make_piece(&c, &p, -7.0, 0);
    assert_int_equal(ps_top_line(&c, &p), 0);
}

/* Run the store against a model SU that returns each piece tagged <= 2 once,
 * two lines further down, and check what comes out on every line. */
static void run_store(int buffer, int stall_every)
{
    static const double tops[NHOST] = {0.2, 3.0, 3.4, 7.9, 100.0, -5.0};
    /* top lines: 0, 3, 3, 8, dropped (below the frame), 0 */
    bench_t b;
    bench_init(&b, buffer, tops, NHOST);
    int seen[NHOST + 1] = {0}, returned[NHOST + 1] = {0};
    int32_t line = 0, eols = 0;
    uint64_t cycles = 0;
    rtl_piece_t back;
    int have_back = 0;
    while (!ps_done(&b.ps) && cycles < 100000) {
        tick(&b, &cycles);
        /* The model SU: a return waits for space; otherwise consume one entry. */
        if (have_back) {
            if (fifo_ready(&b.in)) {
                fifo_push(&b.in, &back);
                have_back = 0;
            }
            continue;
        }
        if (stall_every && cycles % (uint64_t)stall_every != 0)
            continue; /* back-pressure: the SU takes an entry only now and then */
        if (!fifo_valid(&b.out))
            continue;
        rtl_piece_t e;
        fifo_pop(&b.out, &e);
        if (e.kind == K_EOL) {
            assert_int_equal(e.line, line);
            line++;
            eols++;
            back = e; /* EOL goes back after the line's pieces */
            have_back = 1;
            continue;
        }
        int id = e.depth;
        assert_true(id >= 1 && id <= NHOST);
        assert_int_equal(ps_top_line(&b.cfg, &e), line); /* emitted on its own top line */
        seen[id]++;
        if (id <= 2 && !returned[id]) {
            returned[id] = 1;
            rtl_piece_t r = e;
            for (int i = 0; i < 4; i++)
                for (int j = 0; j < 4; j++)
                    r.p[i][j][C_Y] += 2 * fx_one(&b.cfg.xy); /* two lines further down */
            back = r;
            have_back = 1;
        }
    }
    assert_true(ps_done(&b.ps));
    assert_int_equal(eols, H);
    assert_int_equal(seen[1], 2); /* once on line 0, again on line 2 */
    assert_int_equal(seen[2], 2);
    assert_int_equal(seen[3], 1);
    assert_int_equal(seen[4], 1);
    assert_int_equal(seen[5], 0); /* below the frame */
    assert_int_equal(seen[6], 1);
    const ps_stats_t *st = &b.ps.st;
    assert_int_equal(st->sorted, 5);
    assert_int_equal(st->dropped, 1);
    assert_int_equal(st->returned, 2);
    assert_int_equal(st->onchip_inserts + st->written_back, 2);
    assert_int_equal(st->eol, H);
    assert_int_equal(st->max_bucket, 2);
    /* Traffic: the sort reads 16 y values and writes a link per patch; each
     * memory-resident piece emitted is read once; each written-back one costs
     * its bytes plus a link. */
    uint32_t yb = 16 * (uint32_t)((fx_width(&b.cfg.xy) + 7) / 8), pb = rtl_piece_bytes(&b.cfg);
    const mem_port_stats_t *m = &b.mem.st[MEM_PATCH];
    uint64_t reads_mem = 5 + st->written_back; /* host patches emitted + written-back ones */
    assert_int_equal(m->read_bytes, NHOST * yb + reads_mem * pb);
    assert_int_equal(m->write_bytes, 5 * 4 + st->written_back * pb); /* pb includes the link */
    assert_int_equal(st->patch_reads, reads_mem);
    if (buffer == 0)
        assert_int_equal(st->written_back, 2);
    else
        assert_int_equal(st->onchip_inserts, 2);
    const unit_stats_t *u = &st->u;
    assert_int_equal(u->busy + u->stall_in + u->stall_out + u->idle, cycles);
    if (stall_every)
        assert_true(u->stall_out > 0);
}

static void test_store_onchip(void **state)
{
    (void)state;
    run_store(4, 0);
}

static void test_store_memory(void **state)
{
    (void)state;
    run_store(0, 0);
}

static void test_store_backpressure(void **state)
{
    (void)state;
    run_store(1, 7);
}

PL_TEST_MAIN(NULL, NULL, test_top_line, test_store_onchip, test_store_memory, test_store_backpressure)
