/* vcd.h - Value Change Dump of engine rtl's pipeline, for GTKWave.
 *
 * An rtl_observer_t that records, inside a window of cycles or of scan lines,
 * the signals listed in docs/profiling.md (VCD section): the clock; each FIFO's valid, ready
 * and occupancy; each unit's state (2 bits: 0 idle, 1 busy, 2 stall_in,
 * 3 stall_out); the current scan line (SU's line register); the SU stack
 * depth; the active-quad count; and per memory port a request strobe and the
 * bytes moved in that cycle. Only changes are written, so files stay small.
 */
#ifndef PL_VCD_H
#define PL_VCD_H

#include <stdint.h>

#include "engine_rtl.h"
#include "pl_error.h"

typedef struct vcd_window {
    int by_lines;     /* 1: [first, last] are scan lines (SU's line register); 0: cycles */
    int64_t first, last; /* inclusive; last < 0 means to the end of the frame */
} vcd_window_t;

typedef struct vcd vcd_t;

/* Parse "A:B" (inclusive, B may be empty for "to the end") into w.
 * Returns PL_OK, PL_ERR_USAGE (bad syntax) or PL_ERR_RANGE (B < A, negative). */
int vcd_parse_window(const char *text, int by_lines, vcd_window_t *w);
/* Open path for writing; the observer starts recording at the frame's begin. */
int vcd_open(vcd_t **out, const char *path, const vcd_window_t *w, pl_diag_t *d);
const rtl_observer_t *vcd_observer(vcd_t *v);
/* Flush and close; reports a write error. Frees v. */
int vcd_close(vcd_t *v, pl_diag_t *d);

#endif
