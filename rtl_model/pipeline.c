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
static uint64_t rtl_pipe_quiet(const rtl_pipe_t *p)
{
    /* SG and ZB first: they are the blocks most often not quiet (SG scanning
     * its table, ZB taking spans), so most steps stop at one of them. */
    uint64_t q = sg_quiet(&p->sg), t;
    if (q == 0)
        return 0;
#define RTL__MIN_QUIET(expr)                                                                             \
    do {                                                                                                 \
        t = (expr);                                                                                      \
        if (t < q) {                                                                                     \
            if (t == 0)                                                                                  \
                return 0;                                                                                \
            q = t;                                                                                       \
        }                                                                                                \
    } while (0)
    RTL__MIN_QUIET(zb_quiet(&p->zb));
    RTL__MIN_QUIET(p->su_ops ? p->su_ops->quiet(p->su_ctx) : su_quiet(&p->su));
    RTL__MIN_QUIET(ps_quiet(&p->ps));
    RTL__MIN_QUIET(lo_quiet(&p->lo));
    RTL__MIN_QUIET(mem_quiet(&p->mem));
    RTL__MIN_QUIET(link_quiet(&p->link, lo_link_need(&p->lo)));
#undef RTL__MIN_QUIET
    return q;
}

uint64_t rtl_pipe_step(rtl_pipe_t *p, uint64_t max_cycles)
{
    uint64_t k = p->skip ? rtl_pipe_quiet(p) : 0;
    if (k == 0 || max_cycles <= 1) {
        rtl_pipe_tick(p);
        return 1;
    }
    if (k > max_cycles)
        k = max_cycles;
    link_skip(&p->link, k);
    lo_skip(&p->lo, k);
    zb_skip(&p->zb, k);
    sg_skip(&p->sg, k);
    if (p->su_ops)
        p->su_ops->skip(p->su_ctx, k);
    else
        su_skip(&p->su, k);
    ps_skip(&p->ps, k);
    mem_skip(&p->mem, k);
    for (int f = 0; f < RTL_NFIFOS; f++)
        if (p->fifo[f].count == p->fifo[f].depth)
            p->fifo[f].full_cycles += k;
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
