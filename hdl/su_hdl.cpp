// su_hdl.cpp - su_hdl.h: finding a model for a configuration, binding it to a
// su_t, and the SU function table of the pipeline (rtl_pipe_t.su_ops).
#include <cstdio>

#include "su_vwrap.hpp"

extern "C" {
#include "pipeline.h"
#include "su_hdl.h"
}

// c: an rtl_config_t or SU's su_cfg_t (the same field names)
template <class Cfg> static int fits(const su_hdl_model_t *m, const Cfg *c)
{
    return m->adders == c->su_adders && m->xy_int == c->xy.int_bits && m->xy_frac == c->xy.frac_bits &&
           c->xy.is_signed && m->z_bits == c->z.frac_bits && c->z.int_bits == 0 && !c->z.is_signed &&
           m->w_int == c->w.int_bits && m->w_frac == c->w.frac_bits && c->w.is_signed &&
           m->attr_bits == c->a.frac_bits && c->a.int_bits == 1 && !c->a.is_signed &&
           m->normal_bits == c->shade_normal_bits && m->stack_depth == c->su_stack_depth &&
           (m->has_cull || !c->su_cull_backfaces) && m->exact == (c->su_projection == RTL_PROJ_EXACT) &&
           (!m->exact || (m->h_bits == fx_width(&c->h) && c->h.int_bits == 1 && !c->h.is_signed &&
                          m->multipliers == c->su_multipliers));
}

extern "C" int su_hdl_available(void) { return su_hdl_n_models > 0; }

extern "C" const su_hdl_model_t *su_hdl_find(const rtl_config_t *c, char *msg, size_t cap)
{
    for (int i = 0; i < su_hdl_n_models; i++)
        if (fits(&su_hdl_models[i], c))
            return &su_hdl_models[i];
    if (msg && cap) {
        int ex = c->su_projection == RTL_PROJ_EXACT;
        int n = std::snprintf(msg, cap,
                              "no Verilated SU for su.projection=%s su.adders=%d su.stack_depth=%d fmt.xy=%d.%d "
                              "fmt.z_bits=%d fmt.w=%d.%d fmt.attr_bits=%d shade.normal_bits=%d",
                              ex ? "exact" : "affine", c->su_adders, c->su_stack_depth, c->xy.int_bits,
                              c->xy.frac_bits, c->z.frac_bits, c->w.int_bits, c->w.frac_bits, c->a.frac_bits,
                              c->shade_normal_bits);
        if (ex && n > 0 && (size_t)n < cap)
            n += std::snprintf(msg + n, cap - (size_t)n, " fmt.h_bits=%d su.multipliers=%d", fx_width(&c->h),
                               c->su_multipliers);
        if (n > 0 && (size_t)n < cap)
            n += std::snprintf(msg + n, cap - (size_t)n, "%s; this build has:",
                               c->su_cull_backfaces ? " su.cull_backfaces=1" : "");
        for (int i = 0; i < su_hdl_n_models && n > 0 && (size_t)n < cap; i++) {
            const su_hdl_model_t *m = &su_hdl_models[i];
            n += std::snprintf(msg + n, cap - (size_t)n, " [%s su.adders=%d su.stack_depth=%d fmt.xy=%d.%d z=%d w=%d.%d",
                               m->exact ? "exact" : "affine", m->adders, m->stack_depth, m->xy_int, m->xy_frac,
                               m->z_bits, m->w_int, m->w_frac);
            if (n > 0 && (size_t)n < cap)
                n += std::snprintf(msg + n, cap - (size_t)n, m->exact ? " h=%d su.multipliers=%d]" : "]", m->h_bits,
                                   m->multipliers);
        }
    }
    return nullptr;
}

extern "C" su_hdl_t *su_hdl_attach(su_t *s, const su_hdl_model_t *m, char *msg, size_t cap)
{
    if (!m || !fits(m, &s->cfg)) {
        if (msg && cap)
            std::snprintf(msg, cap, "the Verilated SU model does not match the configuration");
        return nullptr;
    }
    if (s->cfg.su_adders > 518 && !m->exact) { // su.sv: the affine TEST needs a cycle after the take
        if (msg && cap)
            std::snprintf(msg, cap, "the RTL SU supports su.adders <= 518");
        return nullptr;
    }
    su_hdl_t *h = m->create();
    if (!h) {
        if (msg && cap)
            std::snprintf(msg, cap, "out of memory for the Verilated SU");
        return nullptr;
    }
    h->bind(s);
    return h;
}

extern "C" void su_hdl_free(su_hdl_t *h) { delete h; }

extern "C" void su_hdl_tick(su_hdl_t *h) { h->tick(); }

// Quiet stretches: only where the RTL holds every register with its inputs
// unchanged (waiting with nothing to do, on the memory port, or on a full
// FIFO), so a skip only counts; every other state ticks the RTL (0).
static uint64_t hdl_quiet(const void *ctx)
{
    const su_t *s = static_cast<const su_hdl *>(ctx)->s;
    switch (s->phase) {
    case SU_P_IDLE: return s->sp == 0 && !fifo_valid(s->in) ? RTL_QUIET_FOREVER : 0;
    case SU_P_SPILL:
    case SU_P_FILL: return mem_busy(s->mem, MEM_SPILL) ? RTL_QUIET_FOREVER : 0;
    case SU_P_OUT_SG:
    case SU_P_EOL_SG: return fifo_ready(s->out_sg) ? 0 : RTL_QUIET_FOREVER;
    case SU_P_OUT_PS:
    case SU_P_EOL_PS: return fifo_ready(s->out_ps) ? 0 : RTL_QUIET_FOREVER;
    default: return 0;
    }
}

static void hdl_skip(void *ctx, uint64_t k)
{
    su_t *s = static_cast<su_hdl *>(ctx)->s;
    unit_count_n(&s->st.u, s->phase == SU_P_IDLE ? U_IDLE : s->phase == SU_P_FILL ? U_STALL_IN : U_STALL_OUT, k);
}

static void hdl_tick(void *ctx) { static_cast<su_hdl *>(ctx)->tick(); }

extern "C" const struct rtl_su_ops su_hdl_ops = {hdl_tick, hdl_quiet, hdl_skip};
