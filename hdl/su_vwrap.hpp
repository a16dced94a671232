// su_vwrap.hpp - one Verilated SU model behind su_hdl.h: the cycle's port
// traffic between the model and its su_t container. Included by one small
// translation unit per model (hdl/meson.build), with that model's class.
#ifndef PL_HDL_SU_VWRAP_HPP
#define PL_HDL_SU_VWRAP_HPP

#include <cstdint>
#include <cstring>

#include "verilated.h"

extern "C" {
#include "mem.h"
#include "su.h"
#include "su_hdl.h"
#include "su_ports.h"
}

enum { SU_HDL_WORDS = 192 }; // a piece at the widest formats (48-bit components) is < 150 words

struct su_hdl {
    su_t *s = nullptr;
    su_port_geom_t g{};
    virtual ~su_hdl() {}
    virtual void bind(su_t *c) = 0;
    virtual void tick() = 0;
};

namespace su_vw {
template <std::size_t N> inline void set(VlWide<N> &p, const uint32_t *w) { std::memcpy(p.data(), w, N * 4); }
inline void set(QData &p, const uint32_t *w) { p = (QData)w[0] | (QData)w[1] << 32; }
inline void set(IData &p, const uint32_t *w) { p = w[0]; }
template <std::size_t N> inline const uint32_t *words(const VlWide<N> &p) { return p.data(); }
template <std::size_t N> inline std::size_t nwords(const VlWide<N> &) { return N; }
} // namespace su_vw

template <class V> struct su_hdl_impl final : su_hdl {
    VerilatedContext ctx;
    V *m;
    uint32_t inbuf[SU_HDL_WORDS];
    uint64_t in_pops = UINT64_MAX; // s->in->pops when inbuf was packed (UINT64_MAX: not packed)
    uint32_t spill[64][SU_HDL_WORDS]; // the spill memory's contents, by entry
    int rd_addr = -1;
    uint32_t test_ops = 0, test_muls = 0, piece_bytes = 0;
    uint64_t ovf_pending = 0;

    su_hdl_impl() : m(new V(&ctx, "su")) {}
    ~su_hdl_impl() override
    {
        m->final();
        delete m;
    }

    void clock()
    {
        m->clk = 1;
        m->eval();
        m->clk = 0;
    }

    void bind(su_t *c) override
    {
        s = c;
        su_port_geom(&c->cfg, &g);
        const su_cfg_t *k = &c->cfg;
        m->cfg_rounding = (CData)k->su_rounding;
        m->cfg_halves = (CData)(k->su_split_form == RTL_SPLIT_HALVES);
        m->cfg_div_cycles = (SData)k->su_div_cycles;
        m->cfg_overflow = (CData)(k->overflow == FX_WRAP);
        m->cfg_cull = (CData)k->su_cull_backfaces;
        m->cfg_max_depth = (CData)k->su_max_depth;
        m->cfg_width = (SData)k->width;
        m->cfg_height = (SData)k->height;
        m->cfg_shade_cycles = (SData)k->su_shade_cycles;
        // T, clamped to the datapath's TOLW bits (su.sv): affine |D| < 2^(TOLW - 1), exact
        // the flatness test's left side < 2^TOLW (docs/hdl.md), so the clamp changes no comparison
        unsigned cw = g.xyw > g.zcw + 1 ? g.xyw : g.zcw + 1;
        cw = cw > g.ww ? cw : g.ww;
        unsigned tolw = g.hw ? (g.xyw + g.hw + 2) + g.hw + 5 + (g.hw - 1) : cw + 5;
        uint64_t tmax = tolw >= 64 ? UINT64_MAX : ((uint64_t)1 << tolw) - 1;
        uint64_t t = c->tol9 < 0 ? 0 : (uint64_t)c->tol9;
        uint32_t tw[8] = {(uint32_t)(t > tmax ? tmax : t), (uint32_t)((t > tmax ? tmax : t) >> 32), 0, 0, 0, 0, 0, 0};
        su_vw::set(m->cfg_tol9, tw);
        test_ops = c->test_adds; // su_test_ops of the configuration, from su_init
        test_muls = c->test_muls;
        piece_bytes = c->piece_bytes; // rtl_piece_bytes of the configuration, from su_init
        m->in_valid = 0;
        m->sg_ready = 0;
        m->ps_ready = 0;
        m->spill_busy = 0;
        m->shade_a = 0;
        m->clk = 0;
        m->rst = 1;
        m->eval();
        clock();
        m->rst = 0;
        m->eval();
        in_pops = UINT64_MAX;
        rd_addr = -1;
        ovf_pending = 0;
    }

    void tick() override
    {
        static const int ci[4] = {0, 3, 3, 0}, cj[4] = {0, 0, 3, 3};
        su_t *c = s;
        // inputs of this cycle: the FIFO heads and readies, the port's busy
        int valid = fifo_valid(c->in);
        m->in_valid = (CData)valid;
        if (valid && in_pops != c->in->pops) {
            su_port_pack_piece(&g, (const rtl_piece_t *)fifo_peek(c->in), inbuf);
            su_vw::set(m->in_data, inbuf);
            in_pops = c->in->pops;
        }
        m->sg_ready = (CData)fifo_ready(c->out_sg);
        m->ps_ready = (CData)fifo_ready(c->out_ps);
        m->spill_busy = (CData)mem_busy(c->mem, MEM_SPILL);
        if (rd_addr >= 0) // the entry of the last read request, for the cycle the fill completes
            su_vw::set(m->spill_rdata, spill[rd_addr]);
        m->eval();
        // the shade port, served by the C shader within the cycle
        if (m->shade_req) {
            rtl_piece_t p;
            fx_t n[3] = {0, 0, 0};
            uint32_t nw[4];
            su_port_unpack_piece(&g, su_vw::words(m->cur_data), &p);
            int k = m->shade_corner;
            m->shade_a = (IData)su_shade_corner_n(&p, ci[k], cj[k], &c->k, &c->cfg, c->cfg.shade_model ? n : NULL);
            su_port_pack_normal(&g, n, nw);
            su_vw::set(m->shade_n, nw);
            m->eval();
        }
        // this cycle's transfers
        if (m->in_pop)
            fifo_pop(c->in, NULL);
        if (m->sg_valid && m->sg_ready) {
            rtl_quad_t q;
            su_port_unpack_quad(&g, su_vw::words(m->sg_data), &q);
            fifo_push(c->out_sg, &q);
            if (q.kind == K_ITEM) {
                c->st.quads_out++;
                if (c->tap) {
                    if (c->tap_n < c->tap_cap)
                        c->tap[c->tap_n++] = q;
                    else
                        c->tap_lost++;
                }
            }
        }
        if (m->ps_valid && m->ps_ready) {
            rtl_piece_t p;
            su_port_unpack_piece(&g, su_vw::words(m->ps_data), &p);
            fifo_push(c->out_ps, &p);
        }
        if (m->spill_req) {
            int a = m->spill_addr;
            if (m->spill_we)
                std::memcpy(spill[a], su_vw::words(m->spill_wdata), su_vw::nwords(m->spill_wdata) * 4);
            else
                rd_addr = a;
            mem_request(c->mem, MEM_SPILL, piece_bytes, m->spill_we);
        }
        // the cycle's accounting and statistics
        unit_count(&c->st.u, (unit_state_t)m->ustate);
        if (m->ev_test) {
            c->st.adds += test_ops;
            c->st.muls += test_muls;
        }
        // exact: a quad's 28 quotients, and their overflows, in the TEST cycle that
        // makes it (su.c quad_geometry)
        if (m->ev_flat && c->cfg.su_projection == RTL_PROJ_EXACT) {
            c->st.quotients += su_project_quotients();
            c->ovf += m->ovf_q;
        }
        c->st.culled += m->ev_cull;
        c->st.backface_culled += m->ev_back;
        c->st.flat += m->ev_flat;
        c->st.depth_limit_hits += m->ev_depth;
        c->st.returned += m->ev_ret;
        c->st.spills += m->ev_spill;
        c->st.fills += m->ev_fill;
        c->st.corners_shaded += m->ev_shade;
        c->st.eol += m->ev_eol;
        // su.c counts a split's overflows when it completes; the lanes report them
        // in the cycle they form the values
        ovf_pending += m->ovf_inc;
        int split = m->ev_split;
        if (split) {
            c->ovf += ovf_pending;
            ovf_pending = 0;
            c->st.splits++;
            c->st.adds += 4u * 6u * RTL_NCOMP;
            c->st.shifts += 4u * 6u * RTL_NCOMP;
        }
        clock();
        c->phase = (su_phase_t)m->phase_o;
        c->line = (int32_t)m->line_o;
        c->sp = m->sp_o;
        c->spilled = m->spilled_o;
        if ((uint64_t)c->sp > c->st.stack_max)
            c->st.stack_max = (uint64_t)c->sp;
        if (split && m->cur_depth_o > c->st.max_level)
            c->st.max_level = m->cur_depth_o;
    }
};

#endif
