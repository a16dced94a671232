/* aa_float.h - anti-aliasing in engine float (--aa N): the double-precision
 * twin of rtl_model/aa.h. The engine runs on the N x N sample grid (screen x, y
 * times N, the flatness tolerance times N, N sub-scan-lines per pixel row);
 * after each sub-line its W*N samples (depth, intensity, covered) are added
 * into per-pixel accumulators, and after the row's last sub-line the pixel is
 * the mean of its N^2 samples (empty ones black), covered where any sample is,
 * at the nearest sample's depth. It shares no arithmetic with aa.c. */
#ifndef PL_AA_FLOAT_H
#define PL_AA_FLOAT_H

#include <stdint.h>

#include "engine.h"

typedef struct aaf {
    int n, w;      /* N; pixels per row */
    double *acc;   /* w * 3 colour sums in [0, N^2] */
    uint32_t *cnt; /* w covered samples */
    double *zmin;  /* w nearest sample depth (1.0: none) */
} aaf_t;

/* 1 if n is a valid --aa value (1, 2, 4, 8 or 16). */
int aaf_valid(int n);
/* PL_OK or PL_ERR_NOMEM; n > 1. */
int aaf_init(aaf_t *a, int n, int w);
void aaf_free(aaf_t *a);
/* Adds one sub-line: zline, iline, mline hold w * n samples; a sample's
 * colour is its intensity times colour, each channel clamped to [0, 1]. */
void aaf_subline(aaf_t *a, const double *zline, const double *iline, const uint8_t *mline, vec3 colour);
/* Writes pixel row `row` of fb (rgb, mask, depth, and cov if present) from the
 * accumulators and clears them. */
void aaf_row(aaf_t *a, framebuffer_t *fb, long row);

#endif
