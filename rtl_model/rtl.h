/* rtl.h - types shared by the hardware blocks: the design configuration, the
 * messages carried by the FIFOs, and the per-unit cycle accounting.
 *
 * Coordinates on the datapath:
 *   x, y  screen pixels (y down), format cfg.xy: signed, fmt.xy_int_bits integer
 *         and fmt.xy_frac_bits fraction bits;
 *   z     screen depth zs = 1 - n/ze in [0,1), format cfg.z: unsigned pure
 *         fraction of fmt.z_bits bits; smaller is nearer;
 *   w     world-space position for shading, format cfg.w: signed,
 *         fmt.w_int_bits . fmt.w_frac_bits, in a frame the host normalises
 *         (translated to the look-at point, scaled by a power of two);
 *   a     Gouraud intensity at a quad corner, format cfg.a: unsigned,
 *         1 integer bit and fmt.attr_bits fraction bits (1.0 = full intensity);
 *   n     unit normal at a quad corner (Phong, Blinn only: zb_shade.h), signed,
 *         1 integer bit and shade.normal_bits fraction bits.
 *   h     homogeneous weight H (su.projection = exact), format cfg.h.
 * A piece (patch or subpatch) carries 16 control points of 6 components:
 * x, y, z, wx, wy, wz (RTL_NCOMP); with su.projection = exact X, Y, H, wx, wy,
 * wz (below).
 */
#ifndef RTL_RTL_H
#define RTL_RTL_H

#include <stdint.h>

#include "counters.h"
#include "fx.h"

enum { C_X = 0, C_Y, C_Z, C_WX, C_WY, C_WZ, RTL_NCOMP };

/* su.projection: how a piece carries screen space.
 *   exact   (the default) homogeneous screen coordinates, the exact perspective
 *           image: component C_X holds X = x H, C_Y holds Y = y H (cfg.xy), and
 *           C_Z holds H (cfg.h: unsigned, 1 integer bit, fmt.h_bits - 1
 *           fraction bits), H proportional to eye depth, normalised by the host
 *           so that a host patch's largest H is 1; the piece's hn holds n' (the
 *           near distance at the same scale), so screen depth is zs = 1 - n'/H.
 *           The Bezier patch of these control points *is* the perspective
 *           image (a rational patch in x = X/H, y = Y/H); de Casteljau splits
 *           it exactly with the same adds and shifts.
 *   affine  the paper's approximation: C_X, C_Y, C_Z hold the projected x, y
 *           and zs, and the screen surface is taken to be the polynomial patch
 *           of the projected control points. */
typedef enum rtl_projection { RTL_PROJ_EXACT = 0, RTL_PROJ_AFFINE = 1 } rtl_projection_t;
/* su.split_form: the add/shift network of one curve split (su.h). */
typedef enum rtl_split_form { RTL_SPLIT_PAPER = 0, RTL_SPLIT_HALVES = 1 } rtl_split_form_t;

/* link.speed: none (no link: LO's lines only go to the framebuffer), USB full
 * speed (12 Mbit/s raw) or high speed (480 Mbit/s raw). */
typedef enum rtl_link_speed { RTL_LINK_NONE = 0, RTL_LINK_FULL, RTL_LINK_HIGH } rtl_link_speed_t;
/* link.format: bytes per pixel on the wire (pl_proto.h's PLP_FMT_*). */
typedef enum rtl_link_format { RTL_LINK_RGB565 = 0, RTL_LINK_RGB888 } rtl_link_format_t;

typedef struct rtl_config {
    /* frame, from the view (not INI keys) */
    int width, height;          /* 1..16384 */
    /* clock */
    uint64_t clock_hz;          /* clock_hz, default 100000000 */
    /* formats */
    fx_fmt_t xy, z, w, a;       /* fmt.xy_int_bits=15 fmt.xy_frac_bits=8 fmt.z_bits=24
                                   fmt.w_int_bits=3 fmt.w_frac_bits=20 fmt.attr_bits=12 */
    fx_fmt_t h;                 /* fmt.h_bits=24: H of su.projection = exact, unsigned,
                                   1 integer bit and h_bits - 1 fraction bits */
    fx_overflow_t overflow;     /* fmt.overflow = saturate | wrap, default saturate */
    /* patch store */
    int ps_buffer;              /* ps.buffer: on-chip slots for returned subpatches, default 64 */
    int ps_memory_slots;        /* ps.memory_slots: patch-memory slots for returned subpatches, beside
                                   the host's patches (top.h), default 16384 */
    /* subdivision unit */
    int su_adders;              /* su.adders: adders per clock, default 16 */
    int su_stack_depth;         /* su.stack_depth: on-chip stack entries, default 16 */
    int su_max_depth;           /* su.max_depth: subdivision depth limit, default 24 */
    fx_round_t su_rounding;     /* su.rounding = trunc | half_up | half_even, default half_even */
    double su_flatness_px;      /* su.flatness_px: tolerance in pixels, default 0.5 */
    int su_shade_cycles;        /* su.shade_cycles: cycles per quad corner shaded, default 4 */
    int su_cull_backfaces;      /* su.cull_backfaces: 0/1, drop back-facing pieces in TEST (su.h), default 0 */
    rtl_projection_t su_projection; /* su.projection = exact | affine, default exact (above) */
    rtl_split_form_t su_split_form; /* su.split_form = paper | halves, default paper (su.h) */
    int su_multipliers;         /* su.multipliers: multiplies per clock of TEST's multiplier stage (exact), default 32 */
    int su_div_cycles;          /* su.div_cycles: cycles per quotient of the projection divider (exact), default 1 */
    /* span generator */
    int sg_max_active;          /* sg.max_active: active-quad capacity, default 1024 */
    int sg_setup_cycles;        /* sg.setup_cycles: cycles per edge set-up (divider), default 2 */
    int sg_frac_bits;           /* sg.frac_bits: extra fraction bits of edge accumulators, default 16 */
    /* z-buffer and shader */
    int zb_pixels_per_clock;    /* zb.pixels_per_clock, default 1 */
    int zb_setup_cycles;        /* zb.setup_cycles: cycles per span set-up, default 2 */
    uint8_t colour[3];          /* surface colour, 8 bits per channel (render option) */
    /* anti-aliasing (aa.h): N x N ordered-grid samples per pixel,
     * made as N sub-scan-lines per pixel row; 1 = off (then nothing changes) */
    int zb_aa_samples;          /* zb.aa_samples: N in {1, 2, 4, 8, 16}, default 1 (render --aa) */
    int zb_aa_resolve_per_clock; /* zb.aa_resolve_per_clock: pixels per clock of the sub-line resolve, default 4 */
    /* visibility modes and transparency in ZB (zb_vis.h) */
    int zb_visibility;          /* render option --visibility: 0 zbuffer (default), 1 x-before-z, 2 z-before-x */
    uint32_t zb_alpha;          /* render option --alpha in cfg.a units (1.0 = 1 << fmt.attr_bits); 0: opaque */
    int zb_span_buffer;         /* zb.span_buffer: spans one line's buffer holds, default 1024 */
    int zb_sort_cycles;         /* zb.sort_cycles: cycles per sort compare, default 1 */
    int zb_test_cycles;         /* zb.test_cycles: cycles per intersection test (a division), default 2 */
    int zb_merge_depth;         /* zb.merge_depth: alpha: layers this close (cfg.z LSBs) are one surface, default 512 */
    /* memory */
    int mem_bus_bytes;          /* mem.bus_bytes, default 8 */
    int mem_latency;            /* mem.latency: cycles before the first beat of a burst, default 20 */
    int mem_burst;              /* mem.burst: beats per burst, default 8 */
    /* FIFOs */
    int fifo_ps_su, fifo_su_ps, fifo_su_sg, fifo_sg_zb; /* fifo.depth default 4; fifo.ps_su etc. override */
    /* USB link that LO feeds (link.h) */
    rtl_link_speed_t link_speed;   /* link.speed = none | full | high, default none (no link) */
    double link_efficiency;        /* link.efficiency: bulk payload / raw bit rate, default 0.8 */
    rtl_link_format_t link_format; /* link.format = rgb565 | rgb888, default rgb565 */
    int link_buffer_bytes;         /* link.buffer_bytes: FIFO between LO and the wire, default 4096 */
    /* ZB shader variants (zb_shade.h) */
    int shade_model;        /* 0 Gouraud (default), 1 Phong, 2 Blinn: the render option --shading, not a key */
    int shade_normal_bits;  /* shade.normal_bits: fraction bits of the normals SU -> SG -> ZB, s1.N, default 14 */
    int shade_rsqrt_bits;   /* shade.rsqrt_bits: 1/sqrt table index bits, default 8 */
    int shade_log_bits;     /* shade.log_bits: log2 table index bits, default 8 */
    int shade_exp_bits;     /* shade.exp_bits: exp2 table index bits, default 8 */
    int shade_phong_cycles; /* shade.phong_cycles: ZB cycles per pixel with Phong, default 2 */
    int shade_blinn_cycles; /* shade.blinn_cycles: ZB cycles per pixel with Blinn, default 4 */
    int shade_sg_cycles;    /* shade.sg_setup_cycles: extra SG cycles per edge for the normals, default 1 */
    /* simulation (not hardware) */
    int sim_su;             /* sim.su: 0 c (rtl_model/su.c, default), 1 verilator (hdl/su.sv, docs/hdl.md) */
    int sim_skip;           /* sim.skip: 1 skip quiet stretches (default), 0 tick every clock, 2 lockstep (top.h) */
    uint64_t sim_cycle_cap; /* sim.cycle_cap: a frame not done after this many cycles fails, default 2^36 */
} rtl_config_t;

/* Defaults of every key, as documented in docs/architecture.md. */
void rtl_config_default(rtl_config_t *c);

/* ---- messages ---- */
typedef enum rtl_kind { K_ITEM = 0, K_EOL = 1 } rtl_kind_t;

/* Validation sideband (pid, u0, v0, ul, vl in rtl_piece_t and rtl_quad_t):
 * the piece's source patch in the host's object-space scene and its dyadic
 * parameter box u in [u0, u0 + 1] / 2^ul, v in [v0, v0 + 1] / 2^vl, which the
 * host sets and SU's split updates (su.h). It is carried with the data for
 * measuring exact vertex errors (src/prof/vertexerr.h) and is not part of the
 * design: no block decides anything by it, and it is not counted in
 * rtl_piece_bytes or any memory traffic. Exact while ul, vl <= 32 (then
 * u0, v0 wrap modulo 2^32). */

/* PS <-> SU: a patch or subpatch, or an end-of-line token. */
typedef struct rtl_piece {
    uint8_t kind;   /* K_ITEM or K_EOL */
    uint8_t depth;  /* subdivision level, 0 for a host patch */
    int32_t line;   /* K_EOL: the scan line that ended */
    fx_t ztol;      /* z flatness tolerance of the source patch, cfg.z units */
    fx_t hn;        /* su.projection = exact: n', the near distance at the scale of
                       this piece's H, cfg.h units (zs = 1 - n'/H); 0 in affine */
    uint32_t pid, u0, v0; /* validation sideband, see above */
    uint8_t ul, vl;
    fx_t p[4][4][RTL_NCOMP]; /* control points [u][v][component] */
} rtl_piece_t;

/* SU -> SG: a flat piece as a quad, or an end-of-line token. Corners in order
 * (0,0) (3,0) (3,3) (0,3) of the piece; edge k runs from corner k to k+1 (mod
 * 4) and ex/ey hold that boundary curve's two interior control points in order
 * along the edge, for the edge cover (see sg.h). */
typedef struct rtl_quad {
    uint8_t kind;     /* K_ITEM or K_EOL */
    int32_t line;     /* K_ITEM: the scan line on which it was made (first it may cover);
                         K_EOL: the line that ended */
    fx_t x[4], y[4];  /* cfg.xy */
    fx_t z[4];        /* cfg.z */
    fx_t a[4];        /* cfg.a: corner intensity */
    fx_t n[4][3];     /* unit corner normals, s1.shade_normal_bits (zb_shade.h); 0 with Gouraud */
    fx_t ex[4][2], ey[4][2]; /* cfg.xy */
    uint32_t pid, u0, v0; /* validation sideband: the flat piece's, see above */
    fx_t hq[4];       /* validation sideband (exact): each corner's H, cfg.h; 0 in affine */
    uint8_t ul, vl;
} rtl_quad_t;

/* SG -> ZB: one span on line y between two edge crossings, or an end-of-line
 * token. xl < xr are crossing positions (cfg.xy with sg_frac_bits extra
 * fraction bits); zl, zr (cfg.z + sg_frac_bits) and al, ar (cfg.a + sg_frac_bits)
 * the interpolated values at the crossings. */
typedef struct rtl_span {
    uint8_t kind;     /* K_ITEM or K_EOL */
    int32_t y;
    fx_t xl, xr, zl, zr, al, ar;
    fx_t nl[3], nr[3]; /* normals at the crossings, s1.shade_normal_bits + sg_frac_bits; 0 with Gouraud */
} rtl_span_t;

/* ---- cycle accounting ---- */
typedef enum unit_state { U_IDLE = 0, U_BUSY, U_STALL_IN, U_STALL_OUT } unit_state_t;

/* Every unit counts each cycle in exactly one state:
 *   busy       did useful work;
 *   stall_in   has a task but waits for an input (memory read data, a partner);
 *   stall_out  has a result but the output FIFO is full or the write is not done;
 *   idle       no task and nothing in its input. */
/* unit_stats_t and its counters, UNIT_STATS: counters.h (the stats registry). */

static inline void unit_count(unit_stats_t *s, unit_state_t st)
{
    switch (st) {
    case U_BUSY: s->busy++; break;
    case U_STALL_IN: s->stall_in++; break;
    case U_STALL_OUT: s->stall_out++; break;
    default: s->idle++; break;
    }
}

/* ---- idle-stretch skipping (see rtl_pipe_step in pipeline.c) ----
 * Each block offers, besides init/reset/tick:
 *   X_quiet(x)    the number of its coming ticks that would be "quiet": each
 *                 only counts one cycle in the unit's current state and
 *                 advances private registers (a countdown, a pixel loop, ...),
 *                 with no FIFO push or pop, no memory request, no hand-off to
 *                 a neighbour and no change of phase, PROVIDED everything the
 *                 block reads from outside (FIFO occupancies, mem_busy, LO's
 *                 ready) stays as it is now. RTL_QUIET_FOREVER when the block
 *                 waits on such an input and would wait for ever; 0 when its
 *                 next tick does something else.
 *   X_skip(x, k)  for 0 < k <= X_quiet(x): exactly the effect of k X_tick
 *                 calls under that proviso.
 * The top level skips only when every block (and the bus) is quiet, so no
 * block changes what another reads, and the proviso holds by induction. Its
 * runs (rtl_pipe_step) skip the quiet blocks while one block, or SG and ZB,
 * tick, and end where those would change what a skipped block reads. */
#define RTL_QUIET_FOREVER UINT64_MAX

/* k cycles in state st at once: the same as k unit_count calls. */
static inline void unit_count_n(unit_stats_t *s, unit_state_t st, uint64_t k)
{
    switch (st) {
    case U_BUSY: s->busy += k; break;
    case U_STALL_IN: s->stall_in += k; break;
    case U_STALL_OUT: s->stall_out += k; break;
    default: s->idle += k; break;
    }
}

#endif
