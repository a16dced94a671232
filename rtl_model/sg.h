/* sg.h - span generator (SG).
 *
 *  su_sg ---> [ active-quad table (sg.max_active) ] ---> sg_zb (spans, EOL)
 *
 * A quad popped from the input sets up its four edges, sg.setup_cycles each
 * (the divider). Edge k runs from corner k to corner k+1. With F = xy fraction
 * bits, E = sg.frac_bits, values kept with E extra fraction bits:
 *   - a horizontal edge (equal y) crosses no sample line and is dropped;
 *   - top t, bottom b: it crosses the lines j with centre j + 0.5 in [y_t, y_b):
 *     j0 = max(ceil(y_t - 0.5), quad.line), j1 = min(ceil(y_b - 0.5) - 1, H - 1);
 *     none if j1 < j0;
 *   - slope dx = ((x_b - x_t) << (F + E)) / (y_b - y_t) per line, likewise dz, da;
 *     the value at line j0: v_t << E + ((v_b - v_t) * (yc(j0) - y_t) << E) / (y_b - y_t);
 *     divisions round to nearest, ties away from zero (sg_div);
 *   - edge cover: with Sx, Sy the sums of the four corners,
 *       D = (4 x_a - Sx)(y_b - y_a) + (Sy - 4 y_a)(x_b - x_a)  (a = corner k, b = k+1),
 *       out = sign(D) * sign(y_b - y_a)  (the side away from the centroid, in x);
 *     for each interior control point p of the edge's boundary curve,
 *       h = ((p.x - x_a) << E) - (((p.y - y_a)(x_b - x_a)) << E) / (y_b - y_a),
 *     and e = max(0, out * h). Each crossing is moved to x + out * e and then
 *     clamped to [cx0, cx1], the x range of the boundary curve's four control
 *     points (corners a, b and the two interior points). This covers the curve,
 *     which lies in the hull of its control points, so a T-junction leaves no
 *     crack;
 *   - winding: +1 if the edge runs down (y_b > y_a), else -1.
 * On EOL(j): each active quad, one per cycle, contributes its edges' crossings
 * on line j; they are sorted by x and a span is emitted between consecutive
 * crossings wherever the running winding is nonzero and xr > xl (one span per
 * cycle; a quad with n spans takes max(1, n) cycles). Edges then step
 * (x += dx, ...), and a quad whose last edge line is j retires. Then EOL(j)
 * goes out.
 * Shader variants (zb_shade.h): with Phong or Blinn the quad's corner normals
 * are three more attributes, set up, stepped and put in the spans exactly as
 * a; each edge's set-up then takes shade.sg_setup_cycles more cycles.
 * Table overflow: a quad that finds the table full is dropped and counted
 * (st.overflow); the engine stops the frame there and reports the error.
 */
#ifndef RTL_SG_H
#define RTL_SG_H

#include <stdint.h>

#include "fifo.h"
#include "rtl.h"

typedef struct sg_edge {
    int32_t j0, j1;       /* lines crossed; j1 < j0: no edge */
    fx_t x, z, a;         /* at the current line, E extra fraction bits */
    fx_t dx, dz, da;      /* per line */
    fx_t n[3], dn[3];     /* the normal (Phong, Blinn; 0 with Gouraud), like a */
    fx_t cover;           /* out * e, E extra fraction bits */
    fx_t cx0, cx1;        /* clamp of the covered crossing, E extra fraction bits */
    int8_t wind;
} sg_edge_t;

typedef struct sg_entry {
    sg_edge_t e[4];
    int32_t jlast;        /* last line any edge crosses */
} sg_entry_t;

/* sg_stats_t and its counters, SG_STATS: counters.h (the stats registry). */

typedef enum sg_phase { SG_P_IDLE = 0, SG_P_SETUP, SG_P_SCAN, SG_P_EOL } sg_phase_t;

/* The design keys SG reads, with rtl_config_t's names (rtl_sg_cfg fills it;
 * the sample grid with anti-aliasing). */
typedef struct sg_cfg {
    int width, height;
    fx_fmt_t xy, z, a;
    int sg_max_active, sg_setup_cycles, sg_frac_bits;
    int shade_model, shade_normal_bits, shade_sg_cycles;
} sg_cfg_t;
sg_cfg_t rtl_sg_cfg(const rtl_config_t *c); /* rtl_config.c */

typedef struct sg {
    sg_cfg_t cfg;
    fifo_t *in, *out;
    sg_entry_t *table;    /* caller-owned, cfg.sg_max_active entries */
    int n_active;
    int shade_extra;      /* zbs_sg_extra_cycles(cfg): the shader variant's cycles per edge */
    /* registers */
    sg_phase_t phase;
    uint32_t countdown;
    int32_t line;         /* line being scanned (SG_P_SCAN, SG_P_EOL) */
    int scan_idx;         /* next table entry to scan */
    rtl_span_t pend[4];   /* spans of the entry being scanned, not yet sent */
    int n_pend, i_pend;
    sg_stats_t st;
} sg_t;

int sg_init(sg_t *g, const rtl_config_t *cfg, fifo_t *in, fifo_t *out, sg_entry_t *table);
void sg_reset(sg_t *g);
void sg_tick(sg_t *g);
/* Idle-stretch skipping, see rtl.h. */
uint64_t sg_quiet(const sg_t *g);
void sg_skip(sg_t *g, uint64_t k);
/* For the back end's run (rtl_pipe_step): the next tick does not pop the
 * input (any phase but IDLE with a quad or EOL waiting). */
static inline int sg_run_ok(const sg_t *g) { return g->phase != SG_P_IDLE || !fifo_valid(g->in); }

/* Set up an entry from a quad (what SETUP computes); exposed for tests (they
 * and sg_spans read rtl_sg_cfg(cfg)). */
void sg_setup(const rtl_config_t *cfg, const rtl_quad_t *q, sg_entry_t *out);
/* Spans of entry on line j (up to 4 crossings, so at most 3 spans: 2 unless the
 * cover reorders crossings), without stepping. Returns the span count. */
int sg_spans(const rtl_config_t *cfg, const sg_entry_t *e, int32_t j, rtl_span_t out[4]);
/* Round-to-nearest (ties away from zero) division of 128-bit by 64-bit:
 * fx_div_round, which ZB's set-up shares. */
typedef fx_i128 sg_i128;
fx_t sg_div(sg_i128 n, fx_t d);

#endif
