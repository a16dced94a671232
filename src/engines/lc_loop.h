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
 * The engine keeps its records, its store and its counters; these helpers
 * only walk them. */
#ifndef PL_LC_LOOP_H
#define PL_LC_LOOP_H

#include <stddef.h>
#include <stdint.h>

#include "engine.h"
#include "ysort.h"

/* The first scan line of a piece with screen bounds [x0, x1] x [y0, y1] on
 * a w x h sample grid (sample centres at i + 0.5, j + 0.5), as ysort_line_of;
 * -1 when it covers no sample line: off either side, above the first line
 * or below the last. */
long lc_first_line(double x0, double x1, double y0, double y1, int w, int h);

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

#endif
