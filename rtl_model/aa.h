/* aa.h - anti-aliasing in ZB: an N x N ordered grid of
 * samples per pixel, made in scan-line order as N sub-scan-lines per pixel
 * row, with a depth per sample and a box-filter resolve after each sub-line.
 *
 *   sample grid (W*N x H*N)                         pixel row j (W pixels)
 *   PS -> SU -> SG: sub-line j' = N*j + s  ---> ZB: sub-line buffer W*N samples
 *                                                     | resolve (aa.resolve_per_clock)
 *                                                     v
 *                                                   row accumulators W x (sum RGB, count, zmin)
 *                                                     | after sub-line N-1: RGB = sum / N^2
 *                                                     v
 *                                                   line buffer (W) ---> LO, as without AA
 *
 * Off (zb.aa_samples = 1, the default) nothing here runs and no count changes.
 * With N > 1 (a power of two, 2..16):
 *  - The host scales screen x, y by N (aa_sample_config): PS, SU, SG and ZB
 *    see a W*N x H*N frame whose pixel centres are the samples
 *    (i + (a + 1/2)/N, j + (b + 1/2)/N) of pixel (i, j), and su.flatness_px
 *    times N, so the tolerance in pixels is unchanged. The blocks need no
 *    other change: SU subdivides per sub-line, SG steps its edges one
 *    sub-line at a time, and the cost of doing so is theirs, counted as usual.
 *  - ZB's span set-up and depth test are the usual ones, on samples; the
 *    sub-line buffer holds W*N (depth, RGB888, covered) samples, so
 *    visibility is exact at every sample (an occluded or abutting piece keeps
 *    the samples it wins, nothing is approximated).
 *  - ZB tests the up to N samples of one pixel on one sub-line in one pixel
 *    cycle (N depth comparators, N z steps by shifted adds): a span costs
 *    zb.setup_cycles + ceil(pixels touched / zb.pixels_per_clock).
 *  - After sub-line j' (its EOL), the resolve adds each written pixel's N
 *    samples into the row accumulators and clears them: the pixels between
 *    the first and last pixel written on the sub-line (two registers), at
 *    zb.aa_resolve_per_clock pixels a cycle. After the row's last sub-line the
 *    same pass covers the row's written range and writes the line buffer:
 *    RGB = (sum + N^2/2) >> 2 log2 N (rounded half up; empty samples count as
 *    black), coverage = (count > 0), depth = the nearest sample's; then the
 *    hand-off to LO as without AA.
 *  - Cost of an EOL: 1 cycle (pop), ceil(pixels / aa_resolve_per_clock) busy
 *    resolve cycles, and for the last sub-line of a row the 1-cycle hand-off
 *    (done in the pop cycle when nothing was written).
 * Memory (aa_buffer_bits): the sub-line buffer W*N*(z bits + 24 + 1) and the
 * accumulators W*(3*(8 + 2 log2 N) + 2 log2 N + 1 + z bits) bits, on top of
 * the two W-pixel line buffers; PS's bucket heads grow to H*N lines.
 * Not modelled: other filters than the box, sample patterns other than the
 * ordered grid, a per-pixel adaptive sample count.
 */
#ifndef RTL_AA_H
#define RTL_AA_H

#include <stddef.h>
#include <stdint.h>

#include "rtl.h"

#define AA_MAX_SAMPLES 16
#define AA_MAX_DIM 16384 /* the blocks' largest frame: W*N and H*N must fit */

/* Caller-owned storage, sized by aa_buffer_sizes from the pixel config. */
typedef struct aa_buf {
    uint32_t *sdepth;  /* W*N sample depths of the sub-line, cfg.z raw; cleared to fx_max(z) */
    uint8_t *srgb;     /* W*N*3 sample colours */
    uint8_t *scov;     /* W*N: 1 where a sample was written */
    uint32_t *acc;     /* W*3 colour sums, each < 256 * N^2 (8 + 2 log2 N bits) */
    uint16_t *cnt;     /* W covered samples, 0..N^2 */
    uint32_t *zmin;    /* W nearest sample depth of the row */
    uint16_t *tap_cnt; /* W*H or NULL: debug tap of each pixel's covered-sample count (no traffic) */
} aa_buf_t;

/* aa_stats_t and its counters, AA_STATS: counters.h (the stats registry). */

typedef struct aa {
    int n, shift;      /* N and log2 N; n == 1: off */
    int w, h;          /* pixel frame */
    int per_clock;     /* zb.aa_resolve_per_clock */
    int ready;         /* buffers attached (aa_attach) */
    uint32_t far;      /* fx_max(cfg.z): a cleared depth */
    aa_buf_t b;
    /* registers */
    int32_t lo, hi;         /* pixels written on this sub-line; lo > hi: none */
    int32_t row_lo, row_hi; /* pixels written in this row so far */
} aa_t;

/* N of a config: zb.aa_samples, 1 when off. */
static inline int aa_n(const rtl_config_t *c) { return c->zb_aa_samples > 1 ? c->zb_aa_samples : 1; }

/* 0 if c's anti-aliasing keys are usable with its frame, else -1: N a power of
 * two in 1..16, aa_resolve_per_clock in 1..64, W*N and H*N at most AA_MAX_DIM. */
int aa_check(const rtl_config_t *c); /* N of 0 counts as off */
/* The sample grid the blocks before LO see (see above); smp = *pix when off. */
void aa_sample_config(const rtl_config_t *pix, rtl_config_t *smp);
/* Modelled on-chip bits of the AA storage (0 when off). */
uint64_t aa_buffer_bits(const rtl_config_t *pix);
/* Element counts of aa_buf_t's arrays for the pixel config (all 0 when off). */
void aa_buffer_sizes(const rtl_config_t *pix, size_t *samples, size_t *pixels);

/* ZB's side. smp is the sample config ZB runs on. aa_init leaves the unit
 * off when N = 1; with N > 1 it waits for aa_attach before any use. */
void aa_init(aa_t *a, const rtl_config_t *smp);
int aa_attach(aa_t *a, aa_buf_t b); /* -1 when an array is missing */
void aa_reset(aa_t *a);
/* Sample s (sub-line column, 0..W*N-1) was written. */
static inline void aa_mark(aa_t *a, int32_t s)
{
    int32_t p = s >> a->shift;
    if (p < a->lo)
        a->lo = p;
    if (p > a->hi)
        a->hi = p;
}
/* 1 when sub-line j' is the last of its pixel row. */
static inline int aa_last(const aa_t *a, int32_t jsub) { return (jsub & (a->n - 1)) == a->n - 1; }
/* The resolve after sub-line jsub (what the EOL's resolve cycles compute):
 * accumulates and clears the sub-line; for the row's last sub-line also writes
 * pixel row jsub / N into (depth, rgb, cov), W entries each, which must be
 * cleared. Counts in st; returns the cycles it takes (ceil(pixels / per_clock)). */
uint32_t aa_resolve(aa_t *a, aa_stats_t *st, int32_t jsub, uint32_t *depth, uint8_t *rgb, uint8_t *cov);

#endif
