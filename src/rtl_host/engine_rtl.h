/* engine_rtl.h - engine rtl's extensions of the engine interface (engine.h):
 * its own options (rtl_opts_t, at render_opts_t.ext) and counters (rtl_stats_t,
 * at engine_stats_t.ext), and the observers of its pipeline.
 *
 * A caller that wants the hardware counters gives storage for them:
 *
 *     rtl_opts_t x;  rtl_opts_init(&x, &hw);  ro.ext = &x.ext;
 *     rtl_stats_t rs; rtl_stats_attach(&st, &rs);
 *     engine_rtl.render(&ss, &cam, &ro, &fb, &st, &d);
 *     if (rtl_stats_of(&st)) ... rs.hw.cycles_total ...
 */
#ifndef PL_ENGINE_RTL_H
#define PL_ENGINE_RTL_H

#include "engine.h"
#include "pipeline.h"

/* An observer of engine rtl's pipeline (waveforms, traces, per-line profiles):
 * step() is called after every advance of the clock by `cycles` cycles: 1 for
 * a tick, more for a quiet stretch (rtl_pipe_step). Within a quiet stretch no
 * FIFO is pushed or popped and no memory transfer starts or ends; each unit's
 * counters grow by `cycles` in total, in one state, or in two when the unit
 * finishes an internal operation inside the stretch (busy, then the state it
 * waits in: SG's set-up, SU's shading). The observer reads the pipeline; it
 * must not change it. */
typedef struct rtl_observer {
    void (*begin)(void *ctx, const rtl_pipe_t *p);
    void (*step)(void *ctx, const rtl_pipe_t *p, uint64_t cycles);
    void (*end)(void *ctx, const rtl_pipe_t *p);
    void *ctx;
} rtl_observer_t;
#define RENDER_MAX_OBSERVERS 4

/* Engine rtl's options. */
typedef struct rtl_opts {
    engine_ext_t ext;        /* {&engine_rtl}: set by rtl_opts_init */
    const rtl_config_t *hw;  /* hardware description (NULL: defaults) */
    int tick_each_cycle;     /* no skipping of quiet stretches (same results, slower) */
    int wide_slots;          /* keep patch memory as rtl_piece_t records even when the scene fits
                                narrow ones (rtl_model/ps.h; same results, twice the memory) */
    const rtl_observer_t *observers[RENDER_MAX_OBSERVERS]; /* NULL-padded */
} rtl_opts_t;

/* Engine rtl's counters: the hardware's and the host's quantisation. */
typedef struct rtl_stats {
    engine_ext_t ext;          /* {&engine_rtl, filled}: set by rtl_stats_attach and the render */
    rtl_report_t hw;
    rtl_config_t hw_cfg;       /* the effective configuration */
    uint64_t fmt_overflow[4];  /* values that did not fit: xy, z, w, a */
    uint64_t guard_splits;     /* host splits to fit the xy format's range */
    uint64_t guard_dropped;    /* pieces dropped still out of range at the cap */
} rtl_stats_t;

/* x zeroed, tagged, with hw (may be NULL). */
void rtl_opts_init(rtl_opts_t *x, const rtl_config_t *hw);
/* o's rtl options, or NULL when it has none. */
const rtl_opts_t *rtl_opts_of(const render_opts_t *o);
/* rs zeroed and tagged, and hung on st->ext. */
void rtl_stats_attach(engine_stats_t *st, rtl_stats_t *rs);
/* st's rtl counters when engine rtl filled them, else NULL. */
const rtl_stats_t *rtl_stats_of(const engine_stats_t *st);

/* Render options for engine rtl and the engines beside it from one hardware
 * description: o's ext is x (rtl_opts_init(x, hw)), and the generic options the
 * description also sets follow it: projection (su.projection), cull_backfaces
 * (su.cull_backfaces), aa (zb.aa_samples) and merge_depth (zb.merge_depth). */
void rtl_opts_apply(render_opts_t *o, rtl_opts_t *x, const rtl_config_t *hw);

#endif
