/* zb_vis.h - ZB's visibility modes other than the z-buffer, and transparency
 * (paper sec. 2.1.1 "Z before X", 2.1.2 "X before Z"; docs/visibility.md).
 *
 *   sg_zb --span--> [ set-up (as zbuffer) ] --> span buffer (zb.span_buffer entries)
 *   EOL(j) -------> [ resolve: sort, intersection tests, paint ] --> back line buffer --> LO
 *
 * With cfg.zb_visibility = ZB_VIS_ZBUFFER (the default) nothing here is used
 * and ZB is exactly as in zb.h. Otherwise ZB does not test pixels as spans
 * arrive: it sets each span up as usual (zb.setup_cycles) and stores
 * (i0, i1, z(i0), dz, a(i0), da) in the span buffer; at EOL(j) it resolves the
 * line in R cycles (zb_vis_resolve's count), writes the back buffer and hands
 * it to LO. A span that finds the buffer full is dropped and counted
 * (span_overflow); the host fails the frame naming zb.span_buffer.
 *
 * Depth order, exactly the z-buffer's (so the opaque line is bit-identical):
 * with zq(i) = floor(z(i) / 2^E) (E = sg.frac_bits) and k the arrival index on
 * the line, span s is visible at pixel i iff zq_s(i) < 2^fmt.z_bits - 1 (the
 * cleared depth) and it wins against every other such span t, where s wins
 * when: both zq < 0: k_s > k_t (ZB stores a negative depth as 0, so a later
 * negative one passes too); only zq_s < 0; else zq_s < zq_t, or equal and
 * k_s < k_t. z(i) = z(i0) + (i - i0) dz exactly (ZB's adds).
 * Certainty: for D(i) = z_t(i) - z_s(i) (exact, linear in i), D >= 2^E and
 * z_t(i) >= 0 imply that t loses to s; D is linear, so where this holds is an
 * interval found with one division ("an intersection test").
 *
 * x-before-z (2.1.2): the spans are sorted by i0 (stable merge sort, counted
 * compares); a sweep keeps the visible span v and, for each other active
 * span, the first pixel where it may beat v (an intersection test). v is
 * painted without compares until a span starts, v ends or leaves the depth
 * range, or such a pixel is reached; there the visible span is chosen again
 * (one compare per active span, or one per new span when nothing else
 * changed) and the tests are redone when v changes. Near an intersection
 * (|D| < 2^E) this is a compare per pixel. Only visible pixels are painted.
 *
 * z-before-x (2.1.1): the line is cut into segments at every span end, sign
 * change and depth-range change, and at every pixel of each overlapping pair's
 * ambiguous zone (|D| < 2^E; one test per overlapping pair, found after the
 * same sort by i0). In a segment the order of the spans covering it is fixed;
 * they are sorted far to near (insertion sort, counted compares) and painted
 * in that order, each pixel overwritten: every span pixel is painted. With
 * cfg.zb_alpha = al (u1.A, A = fmt.attr_bits) in [1, 2^A), each painted pixel
 * is blended: c = (al c_new + (2^A - al) c_old + 2^(A-1)) >> A per channel,
 * c_old starting at the black background; depth and coverage as opaque.
 * A layer whose zq is within zb.merge_depth of the pixel's top layer (the
 * depth stored) is the same surface: neighbouring pieces overlap by their
 * edge cover at seams, and blending twice there would speckle the surface. It
 * then replaces the top layer over what lay beneath it (under[], a second
 * colour line) instead of stacking on it.
 *
 * Cycle cost R of the resolve at EOL (S = zb.sort_cycles, T = zb.test_cycles,
 * P = zb.pixels_per_clock; at least 1):
 *   x-before-z  S * sort compares + T * tests + depth compares
 *               + sum over painted runs of ceil(run / P);
 *   z-before-x  S * (sort compares + segment sort compares) + T * tests
 *               + segments + sum over (segment, span) of ceil(pixels / P).
 * ZB is busy for those R cycles (the EOL pop is the first), then hands off.
 * Storage: the span buffer, its sort copy and active list (zb.span_buffer
 * entries each) and a W + 1 bit segment mask; span_buffer_bytes counts the
 * buffer at ZB_VIS_ENTRY_BITS per entry.
 * Not modelled: overlapping the resolve of line j with the buffering of
 * line j + 1 (a second span buffer); the sort and sweep datapaths gate by gate.
 */
#ifndef RTL_ZB_VIS_H
#define RTL_ZB_VIS_H

#include <stdint.h>

#include "rtl.h"

enum { ZB_VIS_ZBUFFER = 0, ZB_VIS_X_BEFORE_Z = 1, ZB_VIS_Z_BEFORE_X = 2 };

struct zb_line;

/* One buffered span: pixel range [i0, i1] (i0 <= i1, inside the line), depth
 * and intensity at i0 and per pixel (cfg.z / cfg.a + sg.frac_bits fraction
 * bits), arrival index on the line. */
typedef struct zb_vis_span {
    int32_t i0, i1;
    uint32_t k;
    fx_t z0, dz, a0, da;
    int32_t thr;  /* x-before-z: first pixel where it may beat the visible span */
} zb_vis_span_t;

/* Caller-owned storage, zb.span_buffer entries for the three arrays,
 * width + 1 bytes for the mask and 3 * width for under. */
typedef struct zb_vis_store {
    zb_vis_span_t *spans;
    int32_t *order, *tmp;
    uint8_t *mark;
    uint8_t *under; /* 3 * width: the colour beneath each pixel's top layer (alpha) */
} zb_vis_store_t;

/* Counters (ZB's stats, units.zb.vis_* in the JSON). */
/* zb_vis_stats_t and its counters, ZB_VIS_STATS: counters.h (the stats registry). */

/* Bits of one span-buffer entry: i0, i1 (16 each), z0, dz (z + E + 2 with
 * sign and headroom), a0, da (a + E + 2). */
int zb_vis_entry_bits(const rtl_config_t *cfg);

/* 0, or -1 when the configuration is not usable (mode, buffer, costs, alpha). */
int zb_vis_check(const rtl_config_t *cfg);

struct zb_cfg; /* zb.h: the keys ZB reads */

/* Store one set-up span (ZB's registers after zb__setup; empty spans are not
 * stored). n is the line's count so far, updated. */
void zb_vis_push(const struct zb_cfg *cfg, zb_vis_store_t *s, int32_t *n, zb_vis_stats_t *st, int32_t i0,
                 int32_t i1, fx_t z0, fx_t dz, fx_t a0, fx_t da);

/* Resolve the n buffered spans into line buffer b (cleared), count, and
 * return the cycles R >= 1 it takes. */
uint32_t zb_vis_resolve(const struct zb_cfg *cfg, zb_vis_store_t *s, int32_t n, zb_vis_stats_t *st,
                        struct zb_line *b);

#endif
