/* vis_float.h - engine float's x-before-z and z-before-x (paper 2.1.1-2.1.2),
 * the double-precision twin of rtl_model/zb_vis.h (docs/visibility.md). It
 * shares no arithmetic with the fixed-point model.
 *
 * A line's spans are buffered as fill_span would start them: pixel range
 * [i0, i1], and z, intensity and normal at i0 with their per-pixel steps.
 * The value at pixel i is the one fill_span's loop reaches there, i - i0
 * additions from i0 (a cursor per span steps forward), so a resolved pixel is
 * bit for bit the z-buffer's: the span with the smallest z there (ties: the
 * first to arrive), if its z < 1. The sort and sweep decide with the line
 * z0 + (i - i0) dz, evaluated from each span's own start inside its range
 * (no cancellation), which differs from the stepped value by less than
 * 1e-11 on a line of 16384 pixels; differences of at least VIS_EPS = 1e-9
 * are therefore certain, and closer ones are compared pixel by pixel. A
 * crossing pixel found by division is checked against the line on both
 * sides, so its rounding cannot claim a pixel the line does not.
 */
#ifndef PL_VIS_FLOAT_H
#define PL_VIS_FLOAT_H

#include <stddef.h>
#include <stdint.h>

#include "engine.h"

typedef struct lvis_span {
    long i0, i1;
    uint32_t k;                           /* arrival on the line */
    double z0, dz, in0, di, n0[3], dn[3]; /* at i0, and per pixel */
    long ci;                              /* cursor: pixel, and the values there */
    double cz, cin, cn[3];
    long thr;                             /* x-before-z: first pixel it may win */
} lvis_span_t;

/* Paints pixel i of the line with span s's values there (z, intensity,
 * normal); the engine shades, writes or blends. */
typedef void (*lvis_paint_fn)(void *ctx, long i, double z, double in, const double n[3]);

typedef struct lvis {
    int w;
    vis_mode_t mode;
    lvis_span_t *sp;
    size_t n, cap;
    long *order, *tmp;
    size_t ocap;
    uint8_t *mark, *painted; /* w + 1, w */
    engine_stats_t *st;
} lvis_t;

int lvis_init(lvis_t *v, int w, vis_mode_t mode, engine_stats_t *st);
void lvis_free(lvis_t *v);
/* Buffer a span (fill_span's i0, i1 and start values); PL_OK or PL_ERR_NOMEM. */
int lvis_push(lvis_t *v, long i0, long i1, double z0, double dz, double in0, double di, const double n0[3],
              const double dn[3]);
/* Resolve the buffered spans of the line through paint, then empty the buffer. */
void lvis_resolve(lvis_t *v, lvis_paint_fn paint, void *ctx);

#endif
