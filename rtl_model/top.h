/* top.h - the pipeline as one object: its storage sized from the
 * configuration, created and destroyed in one call each, loaded with the
 * frame, and run to the end of the frame.
 *
 *   rtl_storage_sizes(cfg, n_host)   every array's size (no allocation)
 *   rtl_pipe_create(cfg, frame)      allocates the storage, rtl_pipe_init
 *   rtl_pipe_run(p, hook, ctx)       clocks until the frame is out (or fails)
 *   rtl_pipe_destroy(p)              frees what create allocated
 *
 * The host owns two things and lends them: the patch memory's slot records
 * (it quantises its patches straight into them: rtl_frame_t.slots, at least
 * rtl_patch_slots(cfg, n_host) records) and the framebuffer LO writes
 * (fb_rgb and the taps). Everything else is allocated here.
 *
 * The patch memory holds ps.buffer on-chip slots, the host's n_host patches,
 * and ps.memory_slots more for the subpatches SU returns (a frame that needs
 * more fails with ps.st.slots_full). The frame may take at most sim.cycle_cap
 * cycles.
 *
 * sim.skip (rtl_config_t.sim_skip) picks how the clock advances:
 *   1 (RTL_SKIP_ON, the default)  quiet stretches at once (rtl_pipe_step);
 *   0 (RTL_SKIP_OFF)              one rtl_pipe_tick per cycle;
 *   lockstep (RTL_SKIP_LOCKSTEP)  both: a second pipeline, made from the same
 *        frame, ticks every cycle beside the skipping one; after every step
 *        the two are compared (every counter, the FIFOs, each block's phase
 *        and line, and at the end the framebuffers), and the first difference
 *        stops the run with RTL_RUN_MISMATCH and a description.
 * Every count and pixel is the same in the three modes; lockstep proves it
 * for one frame, at the price of running it twice.
 */
#ifndef RTL_TOP_H
#define RTL_TOP_H

#include <stddef.h>
#include <stdint.h>

#include "pipeline.h"
#include "zb_shade.h"

enum { RTL_SKIP_OFF = 0, RTL_SKIP_ON = 1, RTL_SKIP_LOCKSTEP = 2 };

/* Element counts of every array of rtl_storage_t for a frame of cfg (the
 * pixel frame; anti-aliasing's sample lines are counted here) with n_host
 * host patches, and the bytes rtl_pipe_create allocates for them. */
typedef struct rtl_sizes {
    size_t fifo_bytes[RTL_NFIFOS]; /* depth * entry size */
    int32_t n_slots;               /* patch-memory slots: rtl_patch_slots */
    size_t lines;                  /* heads, bucket_n: H * N sample lines */
    size_t sg_entries;             /* sg.max_active */
    size_t line_px;                /* each of ZB's two line buffers: W */
    size_t aa_samples, aa_pixels;  /* aa_buffer_sizes; 0 when off */
    size_t aa_tap;                 /* W * H covered-sample counts; 0 when off */
    size_t vis_spans;              /* zb.span_buffer; 0 with the z-buffer */
    size_t vis_px;                 /* W; 0 with the z-buffer */
    uint64_t bytes;                /* all of the above that rtl_pipe_create allocates (not the slots) */
} rtl_sizes_t;

/* ps.buffer + n_host + ps.memory_slots, or -1 when that exceeds INT32_MAX. */
int64_t rtl_patch_slots(const rtl_config_t *cfg, int64_t n_host);
/* Fills *z; returns 0, or -1 when the patch memory would exceed INT32_MAX slots. */
int rtl_storage_sizes(const rtl_config_t *cfg, int32_t n_host, rtl_sizes_t *z);

/* What the host loads for a frame. */
typedef struct rtl_frame {
    void *slots;          /* >= rtl_patch_slots(cfg, n_host) records of rtl_slot_stride(slots_narrow)
                             bytes, the host's patches at [ps.buffer, ps.buffer + n_host) (ps.h);
                             the pipeline writes returned subpatches into it */
    int slots_narrow;
    int32_t n_host;
    uint8_t *fb_rgb;      /* W * H * 3, written by LO */
    uint32_t *tap_depth;  /* W * H or NULL */
    uint8_t *tap_cov;     /* W * H or NULL */
    su_consts_t su;       /* SU's frame constants */
    zbs_consts_t zbs;     /* ZB shader's frame constants */
} rtl_frame_t;

enum { RTL_OK = 0, RTL_E_CONFIG = -1, RTL_E_NOMEM = -2 };

/* Allocates and initialises a pipeline for cfg (its clock mode from
 * cfg->sim_skip) and frame f. Returns RTL_OK and *out, RTL_E_NOMEM, or
 * RTL_E_CONFIG when a block refuses the configuration. In lockstep mode the
 * second pipeline gets its own copy of the slots and its own framebuffer. */
int rtl_pipe_create(const rtl_config_t *cfg, const rtl_frame_t *f, rtl_pipe_t **out);
void rtl_pipe_destroy(rtl_pipe_t *p); /* NULL is fine */
/* The anti-aliasing tap of covered samples per pixel (W * H), or NULL when off. */
const uint16_t *rtl_pipe_aa_tap(const rtl_pipe_t *p);

/* Called after every step with the cycles it advanced; nonzero stops the run. */
typedef int (*rtl_step_fn)(void *ctx, rtl_pipe_t *p, uint64_t adv);

typedef enum rtl_run {
    RTL_RUN_DONE = 0, /* rtl_pipe_done */
    RTL_RUN_LOST,     /* SG dropped a quad (sg.st.overflow) or PS a subpatch (ps.st.slots_full): stopped at once */
    RTL_RUN_CAP,      /* sim.cycle_cap cycles and not done */
    RTL_RUN_STOPPED,  /* the hook returned nonzero */
    RTL_RUN_MISMATCH  /* lockstep: skipping and ticking differ (why) */
} rtl_run_t;

/* Clocks p (made by rtl_pipe_create) until the frame is done or fails. A SU
 * replacement (p->su_ops) cannot run in lockstep (it has one instance):
 * RTL_RUN_MISMATCH saying so. why (may be NULL) gets a description for
 * RTL_RUN_MISMATCH. */
rtl_run_t rtl_pipe_run(rtl_pipe_t *p, rtl_step_fn hook, void *ctx, char *why, size_t why_len);

#endif
