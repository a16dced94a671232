/* lc_loop.h - the steps of the Lane-Carpenter scan-line loop (paper sec. 5)
 * that engines float and combined share. Before the loop, each patch whose
 * bounds cover a sample (lc_first_line) goes into the Y-sorted store at its
 * first line. Then per scan line j an engine:
 *   1. lc_subdivide_line: pops the line's records from the Y-sorted store and
 *      subdivides each through a work stack (its process function splits a
 *      record, pushes the halves, or makes it active) until the stack is empty;
 *   2. lc_line_clear: clears the scanline z-buffer (z 1, intensity 0, no mask);
 *   3. scan-converts its active pieces into the line (its own code);
 *   4. lc_line_out: writes the line's covered pixels into the frame.
 * lc_run drives steps 1, 2 and 4 around the engine's step 3 for every line.
 * The engine keeps its records and its counters in its own types; lc_lines_t
 * holds what both engines keep alike: the Y-sorted store, the work stack, the
 * record ids freed for reuse, and the scanline z-buffer. */
#ifndef PL_LC_LOOP_H
#define PL_LC_LOOP_H

#include <stddef.h>
#include <math.h>
#include <stdint.h>

#include "engine.h"
#include "ysort.h"

typedef struct lc_lines {
    int w, h;                     /* samples a line, lines */
    ysort_t ys;                   /* the Y-sorted store of record ids */
    int32_t *stack;               /* step 1's work stack */
    size_t stack_n, stack_cap;
    int32_t *free_ids;            /* ids freed for reuse, last freed first */
    size_t free_n, free_cap;
    double *zline, *iline;        /* the scanline z-buffer: depth, intensity, */
    uint8_t *mline;               /* and mask, w each */
} lc_lines_t;

/* The store for h lines and the z-buffer for w samples. PL_OK or
 * PL_ERR_NOMEM (then lc_lines_free releases what was made). */
int lc_lines_init(lc_lines_t *l, int w, int h);
void lc_lines_free(lc_lines_t *l);

/* A record id: the last one freed, else pool entry *pool_n of elem bytes
 * (the pool *pool of capacity *pool_cap grown with pl_grow). -1 when out of
 * memory or ids. */
int32_t lc_id_new(lc_lines_t *l, void **pool, size_t *pool_n, size_t *pool_cap, size_t elem);
/* Gives id back for reuse. PL_OK or PL_ERR_NOMEM. */
int lc_id_free(lc_lines_t *l, int32_t id);
/* Pushes id onto the work stack (a process function's pieces to do next,
 * last pushed first). PL_OK or PL_ERR_NOMEM. */
int lc_push(lc_lines_t *l, int32_t id);

/* The first scan line of a piece with screen bounds [x0, x1] x [y0, y1] on
 * a w x h sample grid (sample centres at i + 0.5, j + 0.5), as ysort_line_of;
 * -1 when it covers no sample line: off either side, above the first line
 * or below the last. */
long lc_first_line(double x0, double x1, double y0, double y1, int w, int h);

/* Step 3's span: the columns i whose sample centres i + 0.5 lie in [xl, xr),
 * clipped to 0 .. w - 1, as [*i0, *i1]. 0 when there is none (also for
 * xr <= xl or NaN), else 1. */
static inline int lc_span_cols(double xl, double xr, int w, long *i0, long *i1)
{
    if (!(xr > xl))
        return 0;
    long a = (long)ceil(xl - 0.5), b = (long)ceil(xr - 0.5) - 1; /* centres in [xl, xr) */
    if (a < 0)
        a = 0;
    if (b > w - 1)
        b = w - 1;
    if (b < a)
        return 0;
    *i0 = a;
    *i1 = b;
    return 1;
}

/* A crossing of a piece's outline with the scan line: x, depth z, intensity
 * i, the winding direction wind (+1 or -1) and the normal n that per-pixel
 * shading interpolates. */
typedef struct lc_xing {
    double x, z, i;
    int wind;
    vec3 n;
} lc_xing_t;

/* Sorts the n crossings x by x (insertion sort: equal x keep their order)
 * and calls span for each pair of neighbours between which the winding
 * number is nonzero (a twisted or self-overlapping outline is filled once). */
static inline void lc_fill_winding(lc_xing_t *x, int n,
                                   void (*span)(void *ctx, const lc_xing_t *l, const lc_xing_t *r), void *ctx)
{ /* inline, so that the engine's span function is inlined into it */
    for (int a = 1; a < n; a++)
        for (int b = a; b > 0 && x[b].x < x[b - 1].x; b--) {
            lc_xing_t t = x[b];
            x[b] = x[b - 1];
            x[b - 1] = t;
        }
    int wn = 0;
    for (int a = 0; a + 1 < n; a++) {
        wn += x[a].wind;
        if (wn != 0)
            span(ctx, &x[a], &x[a + 1]);
    }
}

/* Process record id on line j: may push further ids onto the work stack.
 * Returns PL_OK or an error code. */
typedef int (*lc_process_fn)(void *ctx, int32_t id, long j);

/* Step 1 for line j: each record ysort holds for j goes onto the work stack
 * (*stack, *stack_n of *stack_cap, grown with pl_grow), and the stack is
 * processed, last in first out, until empty. Returns PL_OK, PL_ERR_NOMEM, or
 * process's first error. */
int lc_subdivide_line(ysort_t *ys, long j, int32_t **stack, size_t *stack_n, size_t *stack_cap,
                      lc_process_fn process, void *ctx);

/* Step 2: z[i] = 1 (the far plane), in[i] = 0, m[i] = 0 for i < w. */
void lc_line_clear(double *z, double *in, uint8_t *m, int w);

/* Step 4: row j of fb (fb->width pixels) from the line: each pixel with
 * m[i] set gets in[i] x colour (or rgb[3i..3i+2] when rgb is not NULL), its
 * depth z[i] and its mask, and with cov (and fb->cov) its coverage 1. */
void lc_line_out(framebuffer_t *fb, long j, const double *z, const double *in, const uint8_t *m,
                 const double *rgb, vec3 colour, int cov);

/* What lc_run calls for the engine ctx on each line j. */
typedef struct lc_engine {
    lc_process_fn process;        /* step 1 */
    /* Step 3, after step 2 (the line is clear): the engine's own accounting
     * of the line and its scan conversion. Returns 0 to have lc_run write the
     * line out (step 4) and report progress, 1 when it has done so itself, or
     * a negative pl_err. */
    int (*scan)(void *ctx, long j);
    const size_t *act_n;          /* the engine's count of active pieces */
    const double *rgb;            /* lc_line_out's rgb and cov */
    int cov;
} lc_engine_t;

/* For j = 0 .. l->h - 1: step 1 (lc_subdivide_line with e->process), the
 * peaks of st (peak_store: the store's records, peak_active: *e->act_n),
 * step 2, e->scan, then unless it returned 1, step 4 (in o->colour) and o->progress every
 * hundredth of the lines and at the last. PL_OK, PL_ERR_NOMEM for an error
 * of step 1, or e->scan's error. */
int lc_run(lc_lines_t *l, const lc_engine_t *e, void *ctx, const render_opts_t *o, engine_stats_t *st,
           framebuffer_t *fb);

#endif
