#include "pipeline.h"

#include <string.h>

const char *const rtl_fifo_names[RTL_NFIFOS] = {"ps_su", "su_ps", "su_sg", "sg_zb"};

size_t rtl_fifo_entry_size(int fifo)
{
    switch (fifo) {
    case F_PS_SU:
    case F_SU_PS: return sizeof(rtl_piece_t);
    case F_SU_SG: return sizeof(rtl_quad_t);
    default: return sizeof(rtl_span_t);
    }
}

int rtl_fifo_depth(const rtl_config_t *cfg, int fifo)
{
    switch (fifo) {
    case F_PS_SU: return cfg->fifo_ps_su;
    case F_SU_PS: return cfg->fifo_su_ps;
    case F_SU_SG: return cfg->fifo_su_sg;
    default: return cfg->fifo_sg_zb;
    }
}

int rtl_pipe_init(rtl_pipe_t *p, const rtl_config_t *cfg, const rtl_storage_t *s, int32_t n_host,
                  const su_consts_t *k)
{
    memset(p, 0, sizeof *p);
    p->cfg = *cfg;
    mem_init(&p->mem, cfg->mem_bus_bytes, cfg->mem_latency, cfg->mem_burst);
    for (int f = 0; f < RTL_NFIFOS; f++)
        fifo_init(&p->fifo[f], rtl_fifo_names[f], s->fifo_buf[f], (uint32_t)rtl_fifo_entry_size(f),
                  (uint32_t)rtl_fifo_depth(cfg, f));
    /* anti-aliasing: the blocks before LO run on the sample grid (aa.h) */
    if (aa_check(cfg))
        return -1;
    rtl_config_t sc;
    aa_sample_config(cfg, &sc);
    if (ps_init(&p->ps, &sc, &p->fifo[F_PS_SU], &p->fifo[F_SU_PS], &p->mem, s->slots, s->slots_narrow, s->links, s->n_slots, s->heads,
                s->bucket_n, n_host))
        return -1;
    if (su_init(&p->su, &sc, &p->fifo[F_PS_SU], &p->fifo[F_SU_SG], &p->fifo[F_SU_PS], &p->mem))
        return -1;
    p->su.k = *k;
    if (sg_init(&p->sg, &sc, &p->fifo[F_SU_SG], &p->fifo[F_SG_ZB], s->sg_table))
        return -1;
    if (lo_init(&p->lo, cfg, &p->mem, s->fb_rgb, s->tap_depth, s->tap_cov))
        return -1;
    if (zb_init(&p->zb, &sc, &p->fifo[F_SG_ZB], &p->lo, s->lines[0], s->lines[1]) || zb_set_aa(&p->zb, s->aa))
        return -1;
    if (zb_attach_vis(&p->zb, s->zb_vis))
        return -1;
    if (link_init(&p->link, cfg))
        return -1;
    if (p->link.enabled)
        lo_set_link(&p->lo, &p->link);
    p->skip = 1;
    p->runs = 1;
    return 0;
}

void rtl_pipe_tick(rtl_pipe_t *p)
{
    link_tick(&p->link);
    lo_tick(&p->lo);
    zb_tick(&p->zb);
    sg_tick(&p->sg);
    if (p->su_ops)
        p->su_ops->tick(p->su_ctx);
    else
        su_tick(&p->su);
    ps_tick(&p->ps);
    mem_tick(&p->mem);
    for (int f = 0; f < RTL_NFIFOS; f++)
        fifo_sample(&p->fifo[f]);
    p->cycle++;
}

#define RTL__MIN_QUIET(expr)                                                                             \
    do {                                                                                                 \
        t = (expr);                                                                                      \
        if (t < q) {                                                                                     \
            if (t == 0)                                                                                  \
                return 0;                                                                                \
            q = t;                                                                                       \
        }                                                                                                \
    } while (0)

/* The quiet bound of PS, LO, the bus and the link, at most q; 0 at the first
 * that is not quiet. */
static uint64_t rtl__rest_quiet(const rtl_pipe_t *p, uint64_t q)
{
    uint64_t t;
    RTL__MIN_QUIET(ps_quiet(&p->ps));
    RTL__MIN_QUIET(lo_quiet(&p->lo));
    RTL__MIN_QUIET(mem_quiet(&p->mem));
    RTL__MIN_QUIET(link_quiet(&p->link, lo_link_need(&p->lo)));
    return q;
}

/* The same with SU: the blocks but SG and ZB (the front). */
static uint64_t rtl__front_quiet(const rtl_pipe_t *p, uint64_t q)
{
    uint64_t t;
    RTL__MIN_QUIET(p->su_ops ? p->su_ops->quiet(p->su_ctx) : su_quiet(&p->su));
    return rtl__rest_quiet(p, q);
}

/* Cycles from now that every block and the bus would spend quiet (rtl.h), or
 * RTL_QUIET_FOREVER; stops looking at the first block that is not quiet.
 *
 * Why the minimum is safe: in a quiet tick a block pushes and pops nothing,
 * requests nothing from the bus and hands nothing to a neighbour, and its
 * phase stays. So while every block is quiet, no FIFO occupancy and no
 * lo_can_accept() changes; while the bus is quiet (it neither grants nor
 * completes) no mem_busy() changes. Each block's quiet count assumed exactly
 * those inputs constant, so for k <= the minimum the k ticks of every block
 * are its quiet ticks, in any order, and each X_skip(k) reproduces them. The
 * FIFOs' occupancy samples see constant counts: max_occ (already at least the
 * count, sampled last cycle) stays, full_cycles grows by k for a full FIFO.
 * rtl_pipe_done's inputs (phases, counts, LO's lines) stay too. The link
 * drains its buffer in quiet ticks, but only until the tick that would empty
 * it or make room for the line LO waits to push (link_quiet), so what LO and
 * rtl_pipe_done read of it stays as well. */
enum { RTL__AT_BACK, RTL__AT_SU, RTL__AT_REST };

static uint64_t rtl_pipe_quiet(const rtl_pipe_t *p, int *at, uint64_t *back_q)
{
    /* SG and ZB first: they are the blocks most often not quiet (SG scanning
     * its table, ZB taking spans), so most steps stop at one of them. *at
     * says where the look stopped (the runs below start from there). */
    *at = RTL__AT_BACK;
    uint64_t q = sg_quiet(&p->sg), t;
    if (q == 0)
        return 0;
    RTL__MIN_QUIET(zb_quiet(&p->zb));
    *back_q = q; /* SG's and ZB's bound, for SU's run */
    *at = RTL__AT_SU;
    RTL__MIN_QUIET(p->su_ops ? p->su_ops->quiet(p->su_ctx) : su_quiet(&p->su));
    *at = RTL__AT_REST;
    return rtl__rest_quiet(p, q);
}
#undef RTL__MIN_QUIET

/* k quiet cycles of SU, PS, LO, the bus and the link, and the FIFOs other
 * than sg_zb (their counts constant: max_occ stays, full_cycles grows). */
static void rtl__front_skip(rtl_pipe_t *p, uint64_t k)
{
    link_skip(&p->link, k);
    lo_skip(&p->lo, k);
    if (p->su_ops)
        p->su_ops->skip(p->su_ctx, k);
    else
        su_skip(&p->su, k);
    ps_skip(&p->ps, k);
    mem_skip(&p->mem, k);
    for (int f = 0; f < F_SG_ZB; f++)
        if (p->fifo[f].count == p->fifo[f].depth)
            p->fifo[f].full_cycles += k;
}

/* The back end's run: up to max cycles in which SU, PS, LO, the bus and the
 * link are quiet while SG and ZB work, ticked between themselves only; the
 * others are skipped once at the end. Returns the cycles advanced (0: none,
 * the caller ticks).
 *
 * Why it is exact (against rtl_pipe_tick, cycle by cycle):
 *  - the front (SU, PS, LO, bus, link) is quiet for q >= m cycles PROVIDED
 *    what it reads stays (rtl_pipe_quiet's argument). Of that, SG and ZB
 *    could change only su_sg (SG's pop: sg_run_ok is required before every
 *    SG tick, so SG never pops in a run) and LO's ready (ZB's hand-off:
 *    zb_run_ok is required before every real ZB tick, so ZB takes spans
 *    only, never an EOL). SG and ZB use no memory port. So the front's m
 *    ticks are its quiet ticks, and rtl__front_skip(m) reproduces them, FIFO
 *    samples included (their counts do not change either).
 *  - SG and ZB tick in rtl_pipe_tick's order (ZB, then SG), each reading
 *    sg_zb as the previous cycle left it; sg_zb is sampled after each cycle.
 *  - ZB's span in SETUP or PIXELS reads neither its input nor LO
 *    (zb_span_ticks), so those zs ticks are owed (zlag) and done by one
 *    zb_skip when they run out (or at the end); ZB then ticks for real again
 *    (its next tick may pop). Nothing else reads ZB's registers meanwhile.
 *  - a jump of SG by sg_skip(j) with j <= sg_quiet: SG's inputs stay for j
 *    cycles, the quads (SU is quiet) and, stalled on a full sg_zb, the
 *    room in it (ZB owes at least j quiet ticks, so it does not pop);
 *    sg_zb's count stays, so its samples are j full_cycles if full. With
 *    both SG and ZB quiet otherwise, the run ends: that is a skip's work.
 *  - SG's line (st.eol), its table (n_active) and overflow change only in a
 *    tick that ends in IDLE (the EOL push, the end of SETUP), and the run
 *    ends with it; ZB's line count changes only at a hand-off, never in a
 *    run; so a step hook sees lines, rtl_pipe_done and the frame's failure
 *    change only at a step's end, as with ticks. */
static uint64_t rtl__back_run(rtl_pipe_t *p, uint64_t max)
{
    uint64_t q = rtl__front_quiet(p, max);
    if (q == 0)
        return 0;
    zb_t *z = &p->zb;
    sg_t *g = &p->sg;
    fifo_t *f = &p->fifo[F_SG_ZB];
    uint64_t m = 0, zlag = 0, zs = zb_span_ticks(z); /* ZB owes zlag of the zs quiet ticks of its span */
    while (m < q) {
        if (zlag == zs) {
            if (zlag)
                zb_skip(z, zlag);
            zlag = zs = 0;
            if (!zb_run_ok(z))
                break;
        }
        if (!sg_run_ok(g))
            break;
        uint64_t sq = sg_quiet(g);
        if (sq > 0) { /* SG waits: jump while ZB is in its span too */
            if (zlag == zs && zb_quiet(z) > 0)
                break; /* both quiet: a skip */
            if (zlag < zs) {
                uint64_t j = zs - zlag;
                if (sq < j)
                    j = sq;
                if (g->phase == SG_P_SETUP && g->countdown < j)
                    j = g->countdown; /* the insert ends the run */
                if (q - m < j)
                    j = q - m;
                int busy = g->phase != SG_P_IDLE;
                zlag += j;
                sg_skip(g, j);
                if (f->count == f->depth)
                    f->full_cycles += j;
                m += j;
                if (busy && g->phase == SG_P_IDLE)
                    break;
                continue;
            }
        }
        if (zlag < zs) {
            zlag++;
        } else {
            zb_tick(z);
            zs = zb_span_ticks(z);
        }
        int busy = g->phase != SG_P_IDLE;
        sg_tick(g);
        fifo_sample(f);
        m++;
        if (busy && g->phase == SG_P_IDLE)
            break;
    }
    if (zlag)
        zb_skip(z, zlag);
    if (m == 0)
        return 0;
    rtl__front_skip(p, m);
    p->cycle += m;
    return m;
}

/* What a block reads of SU, or SU of them, other than through su_quiet's
 * inputs: the FIFOs' traffic, the spill port's requests, SU's line, its phase
 * (rtl_pipe_done) and its validation tap. */
typedef struct rtl__su_mark {
    uint64_t io[3], req;
    int32_t line;
    int idle;
    uint32_t tap_n;
} rtl__su_mark_t;

static rtl__su_mark_t rtl__su_mark(const rtl_pipe_t *p)
{
    const su_t *s = &p->su;
    rtl__su_mark_t k = {{p->fifo[F_PS_SU].pops, p->fifo[F_SU_PS].pushes, p->fifo[F_SU_SG].pushes},
                        p->mem.st[MEM_SPILL].requests, s->line, s->phase == SU_P_IDLE, s->tap_n};
    return k;
}

static int rtl__su_same(const rtl__su_mark_t *a, const rtl__su_mark_t *b)
{
    return a->io[0] == b->io[0] && a->io[1] == b->io[1] && a->io[2] == b->io[2] && a->req == b->req &&
           a->line == b->line && a->idle == b->idle && a->tap_n == b->tap_n;
}

/* k quiet cycles of the blocks ticked after SU (PS, the bus). */
static void rtl__su_skip_after(rtl_pipe_t *p, uint64_t k)
{
    if (k == 0)
        return;
    ps_skip(&p->ps, k);
    mem_skip(&p->mem, k);
}

/* SU's run: up to max cycles in which every block but SU is quiet, with SU
 * ticked alone (its quiet stretches by su_skip) until a tick of it is seen to
 * reach outside (rtl__su_mark); that tick ends the run. Returns the cycles
 * advanced (0: none, the caller ticks). The C model's SU only.
 *
 * Why it is exact (against rtl_pipe_tick, cycle by cycle): the other blocks
 * are quiet for q >= m cycles PROVIDED what they read stays. Until SU's last
 * tick nothing they read changes: SU pushed, popped and requested nothing
 * (its FIFO and port counters are unchanged), and what SU itself reads
 * (su_sg's and su_ps's room, ps_su's entries, mem_busy of the spill port)
 * the quiet others do not change; so su_tick and su_skip see what they
 * would. In the last cycle m, the blocks ticked before SU in rtl_pipe_tick
 * (the link, LO, ZB, SG) have ticked on the old state: their m ticks are
 * quiet ones (their skips read only their own state, mem_busy of their own
 * port and the link). The blocks ticked after it (PS, the bus) would see
 * SU's push, pop or request in that same cycle, and their skips read the
 * FIFOs and the ports; so they are skipped up to the cycle before each real
 * tick of SU, and when SU reached out they get their real tick of cycle m.
 * The FIFOs' counts are constant before it, and cycle m is sampled. SU's line, phase and tap change only in
 * the step's last tick, so the step hook and rtl_pipe_done see them as with
 * ticks; a quiet SU that would wait for ever ends the run (a skip's work). */
static uint64_t rtl__su_run(rtl_pipe_t *p, uint64_t max, uint64_t back_q)
{
    if (p->su_ops)
        return 0;
    uint64_t q = back_q < max ? back_q : max; /* SG's and ZB's quiet bound, from rtl_pipe_quiet */
    if ((q = rtl__rest_quiet(p, q)) == 0)
        return 0;
    su_t *s = &p->su;
    uint64_t m = 0, late = 0; /* PS and the bus have had late of the m cycles */
    int out = 0, full[RTL_NFIFOS]; /* as they stay until SU's last tick */
    for (int f = 0; f < RTL_NFIFOS; f++)
        full[f] = p->fifo[f].count == p->fifo[f].depth;
    while (m < q) {
        uint64_t sq = su_quiet(s);
        if (sq == RTL_QUIET_FOREVER)
            break;
        if (sq > 0) {
            uint64_t j = sq < q - m ? sq : q - m;
            su_skip(s, j);
            m += j;
            continue;
        }
        rtl__su_skip_after(p, m - late); /* before SU can reach them */
        late = m;
        rtl__su_mark_t a = rtl__su_mark(p), b;
        su_tick(s);
        m++;
        b = rtl__su_mark(p);
        if (!rtl__su_same(&a, &b)) {
            out = 1;
            break;
        }
    }
    if (m == 0)
        return 0;
    rtl__su_skip_after(p, m - (uint64_t)out - late);
    link_skip(&p->link, m);
    lo_skip(&p->lo, m);
    zb_skip(&p->zb, m);
    sg_skip(&p->sg, m);
    uint64_t before = m - (uint64_t)out; /* the cycles of constant FIFO counts */
    for (int f = 0; f < RTL_NFIFOS; f++)
        if (full[f])
            p->fifo[f].full_cycles += before;
    if (out) {
        ps_tick(&p->ps);
        mem_tick(&p->mem);
        for (int f = 0; f < RTL_NFIFOS; f++)
            fifo_sample(&p->fifo[f]);
    }
    p->cycle += m;
    return m;
}

uint64_t rtl_pipe_step(rtl_pipe_t *p, uint64_t max_cycles)
{
    if (!p->skip) {
        rtl_pipe_tick(p);
        return 1;
    }
    int at;
    uint64_t back_q = 0, k = rtl_pipe_quiet(p, &at, &back_q);
    if (k == 0 && p->runs) {
        if (at == RTL__AT_BACK && (k = rtl__back_run(p, max_cycles)) > 0)
            return k;
        if (at == RTL__AT_SU && (k = rtl__su_run(p, max_cycles, back_q)) > 0)
            return k;
    }
    if (k == 0 || max_cycles <= 1) {
        rtl_pipe_tick(p);
        return 1;
    }
    if (k > max_cycles)
        k = max_cycles;
    zb_skip(&p->zb, k);
    sg_skip(&p->sg, k);
    rtl__front_skip(p, k);
    if (p->fifo[F_SG_ZB].count == p->fifo[F_SG_ZB].depth)
        p->fifo[F_SG_ZB].full_cycles += k;
    p->cycle += k;
    return k;
}

int rtl_pipe_done(const rtl_pipe_t *p)
{
    if (!ps_done(&p->ps))
        return 0;
    for (int f = 0; f < RTL_NFIFOS; f++)
        if (p->fifo[f].count)
            return 0;
    return p->su.phase == SU_P_IDLE && p->sg.phase == SG_P_IDLE && p->zb.phase == ZB_P_IDLE && !p->lo.active &&
           p->lo.st.lines == (uint64_t)p->cfg.height && link_drained(&p->link);
}

const char *const rtl_unit_names[RTL_NUNITS] = {"ps", "su", "sg", "zb", "lo"};

void rtl_pipe_report(const rtl_pipe_t *p, rtl_report_t *r)
{
    memset(r, 0, sizeof *r);
    r->cycles_total = p->cycle;
    r->ps = p->ps.st;
    r->su = p->su.st;
    r->sg = p->sg.st;
    r->zb = p->zb.st;
    r->lo = p->lo.st;
    r->unit[U_PS] = p->ps.st.u;
    r->unit[U_SU] = p->su.st.u;
    r->unit[U_SG] = p->sg.st.u;
    r->unit[U_ZB] = p->zb.st.u;
    r->unit[U_LO] = p->lo.st.u;
    for (int k = 0; k < MEM_NPORTS; k++)
        r->mem[k] = p->mem.st[k];
    r->mem_busy_cycles = p->mem.busy_cycles;
    for (int f = 0; f < RTL_NFIFOS; f++) {
        r->fifo_max[f] = p->fifo[f].max_occ;
        r->fifo_depth[f] = p->fifo[f].depth;
        r->fifo_full_cycles[f] = p->fifo[f].full_cycles;
    }
    r->datapath_overflow = p->su.ovf;
    /* Each unit's busy cycles are its work divided by its throughput (a busy
     * cycle is one cycle of an operation at the unit's rated rate); the bus's
     * are the transfers' cycles. The frame cannot take fewer cycles than the
     * largest of them. */
    r->lower_bound = r->mem_busy_cycles;
    r->bound_unit = RTL_NUNITS;
    for (int u = 0; u < RTL_NUNITS; u++)
        if (r->unit[u].busy > r->lower_bound) {
            r->lower_bound = r->unit[u].busy;
            r->bound_unit = u;
        }
    /* The link is a throughput limit outside the pipeline: its busy cycles are
     * its bytes over its rate, and when they exceed the pipeline's own bound
     * the link, not the pipeline, sets the frame time. */
    r->link_speed = p->link.enabled ? p->cfg.link_speed : RTL_LINK_NONE;
    r->link = p->link.st;
    r->link_stall = p->lo.st.stall_link;
    r->link_capacity = p->link.capacity;
    r->link_bound = p->link.enabled && r->link.busy > r->lower_bound;
}

int32_t rtl_unit_line(const rtl_pipe_t *p, int unit)
{
    int64_t l;
    switch (unit) {
    case U_PS: l = p->ps.line; break;
    case U_SU: l = p->su.line; break;
    case U_SG: l = (int64_t)p->sg.st.eol; break;
    case U_ZB: l = (int64_t)p->zb.st.lines; break;
    default: l = p->lo.active ? p->lo.line : (int64_t)p->lo.st.lines; break;
    }
    if (unit == U_PS || unit == U_SU || unit == U_SG) /* anti-aliasing: sub-lines to pixel rows */
        l /= aa_n(&p->cfg);
    if (l < 0)
        l = 0;
    if (l > p->cfg.height - 1)
        l = p->cfg.height - 1;
    return (int32_t)l;
}
