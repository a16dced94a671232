/* pipeline.h - the top level: every block and FIFO of one pipeline, ticked once
 * per clock in reverse pipeline order (the link, LO, ZB, SG, SU, PS, then the memory bus),
 * so each block reads what its neighbours registered in the previous cycle.
 *
 *   patch memory --> PS --ps_su--> SU --su_sg--> SG --sg_zb--> ZB ==> LO --> framebuffer
 *                    ^             |  \                               |   (MEM_FB)
 *                    +----su_ps----+   spill (MEM_SPILL)              +--> link --> USB (link.*)
 *
 * All storage is caller-owned (rtl_storage_t), sized from the configuration
 * with rtl_storage_sizes(); nothing here allocates. top.h makes it:
 * rtl_pipe_create allocates the storage and calls rtl_pipe_init.
 * Anti-aliasing (zb.aa_samples = N > 1, aa.h): cfg is the pixel frame; PS, SU,
 * SG and ZB get aa_sample_config(cfg) (W*N x H*N), so heads and bucket_n hold
 * H*N entries, the host's patches are in sample coordinates, and LO (and the
 * link) get cfg.
 */
#ifndef RTL_PIPELINE_H
#define RTL_PIPELINE_H

#include <stddef.h>
#include <stdint.h>

#include "fifo.h"
#include "link.h"
#include "lo.h"
#include "mem.h"
#include "ps.h"
#include "aa.h"
#include "rtl.h"
#include "sg.h"
#include "su.h"
#include "zb.h"

enum { F_PS_SU = 0, F_SU_PS, F_SU_SG, F_SG_ZB, RTL_NFIFOS };
extern const char *const rtl_fifo_names[RTL_NFIFOS];

typedef struct rtl_storage {
    void *fifo_buf[RTL_NFIFOS];  /* depth * entry size each */
    void *slots;                 /* n_slots records of rtl_slot_stride(slots_narrow) bytes (ps.h);
                                    the host's patches at [ps.buffer, ps.buffer + n_host) */
    int slots_narrow;            /* 0: an rtl_piece_t array; 1: narrow records */
    int32_t *links;              /* n_slots */
    int32_t n_slots;
    int32_t *heads;              /* height */
    uint32_t *bucket_n;          /* height */
    sg_entry_t *sg_table;        /* sg.max_active */
    zb_line_t lines[2];          /* width each */
    zb_vis_store_t zb_vis;       /* zb.span_buffer entries, mask width + 1 (zb_vis.h); NULLs with the z-buffer */
    uint8_t *fb_rgb;             /* width * height * 3 */
    uint32_t *tap_depth;         /* width * height, or NULL */
    uint8_t *tap_cov;            /* width * height, or NULL */
    aa_buf_t aa;                 /* anti-aliasing (aa.h): aa_buffer_sizes; unused (NULLs) when off */
} rtl_storage_t;

/* The SU block's entry points when something other than rtl_model/su.c
 * computes it (the Verilated RTL, hdl/su_hdl.h, for sim.su = verilator):
 * tick, quiet and skip with su_tick's, su_quiet's and su_skip's contracts,
 * keeping rtl_pipe_t.su's registers and statistics as those would. NULL
 * su_ops (the default): the C model. */
typedef struct rtl_su_ops {
    void (*tick)(void *ctx);
    uint64_t (*quiet)(const void *ctx);
    void (*skip)(void *ctx, uint64_t k);
} rtl_su_ops_t;

typedef struct rtl_pipe {
    rtl_config_t cfg;
    mem_t mem;
    fifo_t fifo[RTL_NFIFOS];
    ps_t ps;
    su_t su;
    sg_t sg;
    zb_t zb;
    lo_t lo;
    link_t link;  /* the USB link LO feeds; absent (link.speed = none) by default */
    uint64_t cycle;
    const rtl_su_ops_t *su_ops; /* NULL: su_tick; else the SU block's replacement, on su_ctx */
    void *su_ctx;
    int skip;  /* 1 (rtl_pipe_init's default): rtl_pipe_step may advance a quiet
                  stretch of cycles at once; 0: it ticks one cycle at a time
                  (rtl_pipe_create sets it from sim.skip, top.h).
                  Every count and pixel is the same either way. */
    int runs;  /* 1 (rtl_pipe_init's default): with skip, a step may also advance
                  SG and ZB, or SU, on their own while every other block is
                  quiet (rtl_pipe_step); 0: quiet stretches only, so that
                  within a step no FIFO is pushed or popped (what a step
                  observer that draws every change needs; engine rtl clears
                  it when an observer has a step hook). Same counts either way. */
} rtl_pipe_t;

/* Entry sizes of the FIFOs, for sizing fifo_buf. */
size_t rtl_fifo_entry_size(int fifo);
int rtl_fifo_depth(const rtl_config_t *cfg, int fifo);

/* Returns 0, or -1 naming nothing (the host validated the config; a failure
 * here is a block refusing a value, reported by the engine). */
int rtl_pipe_init(rtl_pipe_t *p, const rtl_config_t *cfg, const rtl_storage_t *s, int32_t n_host,
                  const su_consts_t *k);
void rtl_pipe_tick(rtl_pipe_t *p);
/* Advance the clock by n cycles, 1 <= n <= max_cycles (max_cycles >= 1), with
 * exactly the effect of n rtl_pipe_tick calls; returns n. With p->skip, a
 * stretch in which every block and the bus is quiet (only counts, see rtl.h)
 * is advanced at once, and with p->runs also a stretch in which only SG and
 * ZB, or only SU, work (ending where they reach the other blocks); otherwise
 * n = 1. rtl_pipe_done and lo.st.lines cannot
 * change within such a stretch, so a caller that checks them after each step
 * sees the same values as one checking after each tick. */
uint64_t rtl_pipe_step(rtl_pipe_t *p, uint64_t max_cycles);
/* The frame is finished: PS done, every FIFO empty, every unit idle, all lines
 * out, and the link (if any) has sent every byte. */
int rtl_pipe_done(const rtl_pipe_t *p);

#endif

#ifndef RTL_PIPELINE_REPORT
#define RTL_PIPELINE_REPORT
enum { U_PS = 0, U_SU, U_SG, U_ZB, U_LO, RTL_NUNITS };
extern const char *const rtl_unit_names[RTL_NUNITS];

/* A snapshot of every counter after a frame, for the host's JSON and summary. */
typedef struct rtl_report {
    uint64_t cycles_total;
    unit_stats_t unit[RTL_NUNITS];
    ps_stats_t ps;
    su_stats_t su;
    sg_stats_t sg;
    zb_stats_t zb;
    lo_stats_t lo;
    mem_port_stats_t mem[MEM_NPORTS];
    uint64_t mem_busy_cycles;
    uint32_t fifo_max[RTL_NFIFOS], fifo_depth[RTL_NFIFOS];
    uint64_t fifo_full_cycles[RTL_NFIFOS];
    uint64_t datapath_overflow; /* SU results that did not fit their formats */
    uint64_t lower_bound;       /* max over units (and the bus) of work / throughput */
    int bound_unit;             /* index into rtl_unit_names, or RTL_NUNITS for the bus */
    /* the USB link (all 0 with link.speed = none) */
    rtl_link_speed_t link_speed;
    link_stats_t link;          /* bytes, lines, spans, busy and idle cycles */
    uint64_t link_stall;        /* LO's stall_out cycles waiting for the link (lo.stall_link) */
    double link_capacity;       /* payload bytes per second */
    int link_bound;             /* link.busy > lower_bound: the link, not the pipeline, limits the frame */
} rtl_report_t;

void rtl_pipe_report(const rtl_pipe_t *p, rtl_report_t *r);

/* The scan line a unit is working on now, in [0, H - 1], for attributing cost
 * to lines (per-line profiles, traces): PS the line it emits or waits on, SU
 * its line register, SG the line whose quads it gathers or scans (lines
 * scanned so far), ZB the line it builds (lines handed off so far), LO the line
 * it writes (or the next one). */
int32_t rtl_unit_line(const rtl_pipe_t *p, int unit);
#endif
