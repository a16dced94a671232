/* zb_shade.h - the shader variants of ZB: per-pixel Phong and Blinn shading
 * in fixed point (the paper's 2.2.2 and 2.2.3; the float models are in
 * src/engines/shading.c and docs/shading.md).
 *
 *   span (nl, nr: corner normals interpolated by SG) --> [ set-up: dn, d(i0) ]
 *   pixel: n += dn, d += dd --> normalise N, E --> N.L, H, N.H --> phong | blinn --> I
 *
 * What is modelled:
 *   - N: the unit corner normals from SU (oriented to the eye there), signed
 *     s1.NB with NB = shade.normal_bits, carried by SG with sg.frac_bits more
 *     fraction bits and interpolated per pixel like the intensity;
 *   - E: a local viewer. The host loads the eye ray at pixel (0, 0) and its
 *     steps per pixel in x and in y (Q.30, from the camera basis: the same ray
 *     d = fwd + right (x - cx)/f - upv (y - cy)/f as the float engine); ZB
 *     forms d at the span's first pixel centre by two multiplies and adds the
 *     x step per pixel; E = -d / |d|;
 *   - L: the directional light (Q1.15, as SU's);
 *   - normalising: 1/sqrt(x) from a table of 2^T entries (T = shade.rsqrt_bits,
 *     3/4 of them used) indexed by x's mantissa in [1, 4), plus one Newton step
 *     y1 = y0 (3 - m y0^2) / 2; 1/x is the same unit squared;
 *   - the power (N.H)^n = exp2(n log2(N.H)), log2 and exp2 from tables of
 *     2^B + 1 entries (B = shade.log_bits, shade.exp_bits) with linear
 *     interpolation between neighbouring entries;
 *   - blinn: D (Trowbridge-Reitz), G, F (Schlick, F0 = 0.04) and the 1/(N.E)
 *     in fixed point, three reciprocals;
 *   - cost: a pixel occupies the shader shade.phong_cycles or
 *     shade.blinn_cycles cycles (zb.h); SG's edge set-up takes
 *     shade.sg_setup_cycles more per edge for the three normal slopes.
 * Formats inside the shader: unit vectors and cosines s1.16 (ZBS_F), the
 * tables' entries 16 fraction bits (ZBS_TAB_F), rsqrt mantissas and Newton at
 * 30 bits, the exponent n u10.8. Every shift truncates (floor) unless marked.
 * Not modelled: a shader gate by gate (the multipliers are priced by the
 * cycles-per-pixel keys), early-z compaction of rejected pixels' slots.
 * Gouraud (shade_model 0) never reaches this file's per-pixel code.
 */
#ifndef RTL_ZB_SHADE_H
#define RTL_ZB_SHADE_H

#include <stdint.h>

#include "rtl.h"

__extension__ typedef unsigned __int128 zbs_u128;
__extension__ typedef __int128 zbs_i128;

#define ZBS_F 16        /* fraction bits of unit vectors, cosines, intensities in the shader */
#define ZBS_ONE ((int64_t)1 << ZBS_F)
#define ZBS_TAB_F 16    /* fraction bits of every table entry */
#define ZBS_RS_F 30     /* fraction bits of the rsqrt mantissa and Newton result */
#define ZBS_RAY_F 30    /* fraction bits of the host-loaded eye ray and its steps */
#define ZBS_N_F 8       /* fraction bits of the exponent n */
#define ZBS_TAB_MAX_BITS 12
#define ZBS_F0 2621     /* round(0.04 * 2^16): Schlick's F0 */

enum { ZBS_GOURAUD = 0, ZBS_PHONG = 1, ZBS_BLINN = 2 };

/* Frame constants the host loads (registers), all set by zbs_load. */
typedef struct zbs_consts {
    int64_t light[3];   /* unit direction towards the light, ZBS_F */
    int64_t d0[3];      /* eye ray at pixel coordinates (0, 0), ZBS_RAY_F */
    int64_t ddx[3];     /* its change per pixel in x (right / f), ZBS_RAY_F */
    int64_t ddy[3];     /* its change per line in y (-upv / f), ZBS_RAY_F */
    int64_t s, g;       /* reflectance and gloss, ZBS_F, in [0, 1] */
    int64_t g1s;        /* g (1 - s), ZBS_F (blinn's specular weight) */
    int64_t n;          /* exponent, ZBS_N_F, in [1, 1000] */
    int64_t c2;         /* 2 / (n + 2), ZBS_F (blinn's D) */
} zbs_consts_t;

/* Per-pixel operations of each variant (ZB's counters add these per pixel
 * shaded: the datapath does all of them for every pixel; the guards only
 * select the result). */
#define ZBS_PHONG_RSQRT 3 /* N, E, H */
#define ZBS_BLINN_RSQRT 6 /* N, E, H, 1/den, 1/(E.H), 1/(N.E) */

/* zbs_stats_t and its counters, ZBS_STATS: counters.h (the stats registry). */

/* The ROMs (contents fixed by the configuration at zbs_init) and constants. */
typedef struct zbs {
    int model;                /* ZBS_GOURAUD, ZBS_PHONG, ZBS_BLINN */
    int rs_bits, log_bits, exp_bits, nb;
    uint16_t rs_tab[1 << ZBS_TAB_MAX_BITS];        /* 1/sqrt(m), m in [1, 4): u0.16 */
    uint32_t log_tab[(1 << ZBS_TAB_MAX_BITS) + 1]; /* log2(1 + i/2^B): u1.16 */
    uint32_t exp_tab[(1 << ZBS_TAB_MAX_BITS) + 1]; /* 2^(-i/2^B): u1.16 */
    zbs_consts_t k;
} zbs_t;

/* Checks the shade.* fields of cfg (0 or -1) and fills the tables. */
int zbs_init(zbs_t *s, const rtl_config_t *cfg);
void zbs_load(zbs_t *s, const zbs_consts_t *k);
/* Cycles one pixel occupies ZB: 1 for Gouraud, else the variant's key. */
int zbs_cycles_per_pixel(const rtl_config_t *cfg);
/* Extra SG cycles per edge set-up (0 for Gouraud). */
int zbs_sg_extra_cycles(const rtl_config_t *cfg);
/* On-chip table bits of the configured variant (0 for Gouraud). */
uint64_t zbs_table_bits(const rtl_config_t *cfg);
/* Extra FIFO entry bits when normals are carried (0 for Gouraud): a quad
 * (su_sg) carries 4 x 3 normal components, a span (sg_zb) 2 x 3. */
uint32_t zbs_quad_extra_bits(const rtl_config_t *cfg);
uint32_t zbs_span_extra_bits(const rtl_config_t *cfg);

/* ---- the datapath, exposed for test benches ---- */
/* 1/sqrt(x) for x > 0: returns y in (0.5, 1] (ZBS_RS_F) with
 * 1/sqrt(x) ~= y * 2^-ZBS_RS_F * 2^-k, *k set; counts nothing. x = 0 gives 0. */
uint64_t zbs_rsqrt(const zbs_t *s, zbs_u128 x, int *k);
/* v / |v| at ZBS_F fraction bits (v's own units cancel); 0 if v = 0. */
int zbs_normalise(const zbs_t *s, const int64_t v[3], int64_t out[3]);
/* 1/x for x in (0, 1] at ZBS_F (x > 0 raw): ZBS_F fraction bits. */
int64_t zbs_recip(const zbs_t *s, int64_t x);
/* x^n for x in [0, ZBS_ONE] (ZBS_F), n at ZBS_N_F: ZBS_F fraction bits. */
int64_t zbs_pow(const zbs_t *s, int64_t x, int64_t n);
/* The intensity I in [0, ZBS_ONE] at ZBS_F of one pixel: n the interpolated
 * normal (any scale), d the eye ray (any scale, pointing away from the eye). */
int64_t zbs_shade(const zbs_t *s, const int64_t n[3], const int64_t d[3]);

#endif
