/* su_capture.h - an observer that records the PS -> SU stream of a render
 * (every piece and end-of-line PS pushes, in order) with SU's configuration
 * and constants: the input the SU lockstep (hdl/lockstep.h) replays. Shared
 * by tests/test_hdl.c and bench/bench_hdl.c. */
#ifndef PL_TESTS_SU_CAPTURE_H
#define PL_TESTS_SU_CAPTURE_H

#include <stddef.h>
#include <stdint.h>

#include "engine_rtl.h" /* rtl_observer_t */
#include "pipeline.h"

typedef struct su_capture {
    rtl_piece_t *v; /* the stream, malloc'ed (free it) */
    size_t n, cap;
    uint64_t seen;    /* ps_su pushes seen so far */
    rtl_config_t cfg; /* SU's configuration (the sample grid) */
    su_consts_t k;
    int bad; /* out of memory, or more than one push in a step */
} su_capture_t;

/* An observer recording into c (zeroed by the caller). */
rtl_observer_t su_capture_observer(su_capture_t *c);

#endif
