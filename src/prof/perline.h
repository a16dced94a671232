/* perline.h - per-scan-line cost profile of engine rtl, as CSV.
 *
 * Columns: line, ps_busy, su_busy, sg_busy, zb_busy, lo_busy (each unit's busy
 * cycles while working on that line, by rtl_unit_line), active_quads (the most
 * active quads in SG while it worked on the line), splits, pixels_written,
 * bytes (memory bytes moved by the unit that owns the port: patch = PS,
 * spill = SU, framebuffer = LO). The columns sum to the frame's totals.
 */
#ifndef PL_PERLINE_H
#define PL_PERLINE_H

#include "engine_rtl.h"
#include "pl_error.h"

typedef struct perline perline_t;

int perline_open(perline_t **out, const char *path, pl_diag_t *d);
const rtl_observer_t *perline_observer(perline_t *p);
int perline_close(perline_t *p, pl_diag_t *d); /* writes the CSV; frees p */

#endif
