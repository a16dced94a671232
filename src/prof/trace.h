/* trace.h - Chrome trace-event JSON of engine rtl's pipeline (Perfetto UI,
 * chrome://tracing): one track per unit, one slice per scan line per unit
 * (from the cycle the unit starts working on the line to the cycle it moves to
 * the next, by rtl_unit_line), and counter tracks for each FIFO's occupancy and
 * each memory port's bandwidth. Timestamps are in microseconds of modelled time
 * at the design's clock. */
#ifndef PL_TRACE_H
#define PL_TRACE_H

#include "engine_rtl.h"
#include "pl_error.h"

typedef struct trace trace_t;

int trace_open(trace_t **out, const char *path, pl_diag_t *d);
const rtl_observer_t *trace_observer(trace_t *t);
int trace_close(trace_t *t, pl_diag_t *d); /* writes the file; frees t */

#endif
