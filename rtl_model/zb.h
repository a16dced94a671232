/* zb.h - scanline z-buffer and shader (ZB).
 *
 *  sg_zb ---> [ span set-up | pixel loop, zb.pixels_per_clock ] ---> line buffer pair ---> LO
 *
 * Two line buffers (depth, RGB888, coverage), caller-owned: ZB builds line j in
 * the back buffer while LO writes the front buffer out.
 * A span (xl, xr, zl, zr, al, ar; G = xy fraction + sg.frac_bits bits) costs
 * zb.setup_cycles to set up:
 *   i0 = max(0, ceil(xl/2^G - 0.5)), i1 = min(W - 1, ceil(xr/2^G - 0.5) - 1); none if i1 < i0;
 *   dz = ((zr - zl) << G) / (xr - xl) per pixel, z(i0) = zl + ((zr - zl)(xc(i0) - xl)) / (xr - xl)
 *   with xc(i) = (i << G) + 2^(G-1); likewise for a; divisions as sg_div.
 * then zb.pixels_per_clock pixels per cycle. Per pixel: zq = z >> sg.frac_bits
 * (truncated); if zq < depth[i]: depth[i] = zq, coverage[i] = 1 and
 * colour[i][c] = min(255, (aq * colour[c] + 2^(A-1)) >> A) with
 * aq = clamp(a >> sg.frac_bits, 0, 2^A) and A = fmt.attr_bits; else a depth
 * reject. Then z += dz, a += da.
 * Shader variants (cfg.shade_model Phong or Blinn, zb_shade.h): the span also
 * carries the normals nl, nr, set up and stepped as a; a passing pixel's
 * colour uses the variant's intensity instead of a. Each pixel occupies the
 * shader C = shade.phong_cycles or shade.blinn_cycles cycles, so a span's
 * pixel loop takes ceil(n C / P) cycles (C = 1 for Gouraud: ceil(n / P));
 * after its t-th cycle min(n, floor(t P / C)) pixels are done.
 * Anti-aliasing (zb.aa_samples = N > 1): ZB runs on the sample grid and
 * resolves each sub-line into the pixel row, see aa.h; with N = 1 (default)
 * nothing below changes.
 * On EOL(j): ZB hands the back buffer (line j) to LO when LO can take it
 * (stall_out otherwise) and continues in the other buffer, which LO cleared.
 * cfg.zb_visibility x-before-z or z-before-x: spans are buffered instead of
 * tested, and EOL(j) first resolves the line (zb_vis.h, phase RESOLVE).
 */
#ifndef RTL_ZB_H
#define RTL_ZB_H

#include <stdint.h>

#include "aa.h"
#include "fifo.h"
#include "lo.h"
#include "rtl.h"
#include "zb_shade.h"
#include "zb_vis.h"

typedef struct zb_line {
    uint32_t *depth;  /* W entries, cfg.z raw; cleared to fx_max(z) */
    uint8_t *rgb;     /* W * 3 */
    uint8_t *cov;     /* W */
} zb_line_t;

/* zb_stats_t and its counters, ZB_STATS: counters.h (the stats registry). */

typedef enum zb_phase { ZB_P_IDLE = 0, ZB_P_SETUP, ZB_P_PIXELS, ZB_P_HANDOFF,
                        ZB_P_AA_RESOLVE, /* anti-aliasing: the sub-line resolve (aa.h) */
                        ZB_P_RESOLVE     /* visibility modes: the line's resolve (zb_vis.h) */ } zb_phase_t;

/* The design keys ZB (with its shader variant, anti-aliasing unit and
 * visibility modes) reads, with rtl_config_t's names (rtl_zb_cfg fills it;
 * the sample grid with anti-aliasing). */
typedef struct zb_cfg {
    int width, height;
    fx_fmt_t xy, z, a;
    int sg_frac_bits;
    int zb_pixels_per_clock, zb_setup_cycles;
    uint8_t colour[3];
    int zb_aa_samples, zb_aa_resolve_per_clock;
    int zb_visibility;
    uint32_t zb_alpha;
    int zb_span_buffer, zb_sort_cycles, zb_test_cycles, zb_merge_depth;
    int shade_model;
} zb_cfg_t;
zb_cfg_t rtl_zb_cfg(const rtl_config_t *c); /* rtl_config.c */

/* A channel of a written pixel: min(255, (aq * colour + 2^(A-1)) >> A) for
 * an intensity aq in [0, 2^A], A = fmt.attr_bits (rounded half up). */
static inline uint8_t zb_colour8(fx_t aq, uint8_t colour, int abits)
{
    fx_t half = abits > 0 ? (fx_t)1 << (abits - 1) : 0;
    fx_t v = (aq * colour + half) >> abits;
    return (uint8_t)(v > 255 ? 255 : v);
}

/* The Gouraud colours for fmt.attr_bits up to this: a table, filled at
 * zb_init, of zb_colour8 for each intensity and channel (the same values; a
 * shortcut of the model, not a block of the design). */
#define ZB_LUT_BITS 12

typedef struct zb {
    zb_cfg_t cfg;
    int lut_ok;        /* cfg.a has at most ZB_LUT_BITS fraction bits: lut holds the colours */
    uint8_t lut[3 * ((1 << ZB_LUT_BITS) + 1)]; /* lut[3 i + c] = zb_colour8(i, colour[c], A) */
    fifo_t *in;
    lo_t *lo;
    zb_line_t buf[2];  /* caller-owned storage; cleared by zb_reset */
    int back;          /* buffer being built */
    /* registers */
    zb_phase_t phase;
    uint32_t countdown;
    int32_t i, i1;     /* next pixel, last pixel of the span */
    fx_t z, dz, a, da; /* with sg.frac_bits extra fraction bits */
    int32_t line;      /* line of the handoff */
    /* shader variants (zb_shade.h) */
    zbs_t sh;          /* tables and frame constants */
    int shade_cpp;     /* zbs_cycles_per_pixel(cfg): cycles a pixel occupies, from zb_init */
    int32_t i0;        /* first pixel of the span */
    uint32_t pt, pT;   /* pixel-loop cycles done, and in all: ceil(n * C / P) */
    fx_t n[3], dn[3];  /* normal, shade.normal_bits + sg.frac_bits fraction bits */
    int64_t d[3], dd[3]; /* eye ray at the pixel and its step, ZBS_RAY_F + 1 fraction bits */
    aa_t aa;           /* anti-aliasing unit (aa.h); off when zb.aa_samples = 1 */
    zb_line_t aa_sub;  /* its sub-line sample buffer as a line (W*N) */
    int aa_last;       /* the resolve under way ends a pixel row */
    /* visibility modes (zb_vis.h): the span buffer, caller-owned, and its fill */
    zb_vis_store_t vis;
    int32_t vis_n;
    int vis_entry_bits; /* zb_vis_entry_bits(cfg), from zb_init */
    zb_stats_t st;
} zb_t;

int zb_init(zb_t *z, const rtl_config_t *cfg, fifo_t *in, lo_t *lo, zb_line_t buf0, zb_line_t buf1);
void zb_reset(zb_t *z);
/* Anti-aliasing: attach the aa.h storage after zb_init and before the first
 * tick (required when zb.aa_samples > 1, a no-op otherwise); -1 if missing. */
int zb_set_aa(zb_t *z, aa_buf_t b);
/* Attach the span-buffer storage (zb_vis.h) after zb_init; needed, and
 * checked (-1 if missing), when cfg.zb_visibility is not the z-buffer. */
int zb_attach_vis(zb_t *z, zb_vis_store_t s);
void zb_tick(zb_t *z);
/* Idle-stretch skipping, see rtl.h. */
uint64_t zb_quiet(const zb_t *z);
void zb_skip(zb_t *z, uint64_t k);
/* For the back end's run (rtl_pipe_step): the ticks left in the span under
 * way (SETUP, PIXELS; 0 in any other phase), which read neither the input nor
 * LO, so zb_skip(k) for k up to it is exact whatever the input holds; and
 * whether the next tick touches nothing outside ZB but a pop of a span
 * (IDLE with no EOL at the head, SETUP, PIXELS). */
uint64_t zb_span_ticks(const zb_t *z);
int zb_run_ok(const zb_t *z);

#endif
