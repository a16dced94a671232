/* ps.h - patch memory and Y-sorted patch store (PS).
 *
 *   host ---> patch memory (slots) ---> [ bucket table: head per line ] ---> ps_su (pieces, EOL)
 *                                  ^                                   |
 *                                  +---- su_ps (pieces back, EOL) <----+
 *
 * Slots [0, ps.buffer) are on chip; slots from ps.buffer on are in patch memory
 * (MEM_PATCH). Each slot has a link; a bucket is a linked list, newest first.
 * How the simulator stores a slot is not the design (memory traffic counts
 * rtl_piece_bytes whatever the layout): a wide slot is an rtl_piece_t; a
 * narrow slot (rtl_slot_narrow) holds the control points as 32-bit integers,
 * half the host memory, for scenes whose values all fit (rtl_piece_fits_narrow).
 * Phases:
 *   SORT   for each host patch (already in memory): read its 16 y values
 *          (16 * ceil(xy width / 8) bytes), compute the top line
 *          ceil(ymin - 0.5) (clamped to 0), link it into that bucket (a 4-byte
 *          link write). Patches below the frame (top line >= H) are dropped.
 *          One pass: a linear-time bucket sort.
 *   EMIT j each piece of bucket j, in list order: a memory slot is read
 *          (rtl_piece_bytes) and freed, an on-chip slot costs one cycle; the
 *          piece is pushed to ps_su; then EOL(j).
 *   WAIT j pieces that come back from SU are inserted into the bucket of their
 *          own top line, on chip if a slot is free, else written to a memory
 *          slot (rtl_piece_bytes, which includes the link); EOL(j) from SU ends the wait
 *          and PS moves to line j + 1. After line H - 1, PS is done.
 */
#ifndef RTL_PS_H
#define RTL_PS_H

#include <stdint.h>

#include "fifo.h"
#include "mem.h"
#include "rtl.h"

/* ps_stats_t and its counters, PS_STATS: counters.h (the stats registry). */

typedef enum ps_phase { PS_P_SORT = 0, PS_P_EMIT, PS_P_WAIT, PS_P_DONE } ps_phase_t;

/* The design keys PS reads, with rtl_config_t's names (rtl_ps_cfg fills it;
 * the sample grid with anti-aliasing). */
typedef struct ps_cfg {
    int height;
    fx_fmt_t xy, h;
    int ps_buffer;
    rtl_projection_t su_projection;
} ps_cfg_t;
ps_cfg_t rtl_ps_cfg(const rtl_config_t *c); /* rtl_config.c */

typedef struct ps {
    ps_cfg_t cfg;
    fifo_t *out, *in;
    mem_t *mem;
    /* caller-owned storage */
    unsigned char *slot;  /* n_slots slot records: [0, ps.buffer) on chip, the rest in memory */
    uint32_t slot_stride; /* rtl_slot_stride(slot_narrow) bytes a record */
    int slot_narrow;      /* 1: narrow records (see above) */
    int32_t *link;        /* n_slots links, -1 = end */
    int32_t n_slots;
    int32_t *head;        /* H bucket heads, -1 = empty */
    uint32_t *bucket_n;   /* H bucket sizes */
    int32_t n_host;       /* host patches in slots [ps.buffer, ps.buffer + n_host) */
    uint32_t piece_bytes; /* rtl_piece_bytes(cfg) */
    /* registers */
    ps_phase_t phase;
    int32_t line;
    int32_t sort_idx;     /* next host patch to sort */
    int sort_step;        /* 0: read y values, 1: write link */
    int32_t cur;          /* slot being emitted or -1 */
    int mem_wait;         /* the op whose memory transfer is outstanding (ps.c) */
    int staged;           /* the piece at cur has been read and waits to be pushed */
    int32_t free_onchip, free_mem; /* free lists through link[] */
    rtl_piece_t back;     /* a returned piece waiting for its write */
    rtl_piece_t staged_pc; /* the piece read from the slot at cur (staged) */
    int32_t sort_line;    /* SORT: the top line of the host patch being sorted */
    int have_back;
    ps_stats_t st;
} ps_t;

/* The caller has put n_host patches in slots ps.buffer ... (rtl_slot_put);
 * n_slots bounds the memory. slot holds n_slots records of
 * rtl_slot_stride(slot_narrow) bytes (with slot_narrow 0: an rtl_piece_t
 * array). Returns 0 or -1 for a bad configuration. */
int ps_init(ps_t *p, const rtl_config_t *cfg, fifo_t *out, fifo_t *in, mem_t *mem, void *slot, int slot_narrow,
            int32_t *link, int32_t n_slots, int32_t *head, uint32_t *bucket_n, int32_t n_host);
void ps_reset(ps_t *p);
void ps_tick(ps_t *p);
/* Idle-stretch skipping, see rtl.h. */
uint64_t ps_quiet(const ps_t *p);
void ps_skip(ps_t *p, uint64_t k);
static inline int ps_done(const ps_t *p) { return p->phase == PS_P_DONE; }
/* Slot records. A narrow record is the piece's bytes before p (copied as
 * they are), then the 16 x RTL_NCOMP control-point values as int32_t. A piece
 * fits a narrow record when every control-point value is within +-2^30: then
 * every subpatch SU can return does too (its values are rounded midpoints of
 * its parent's, at most one LSB beyond them a level; rtl_slot_put asserts it). */
size_t rtl_slot_stride(int narrow);
int rtl_piece_fits_narrow(const rtl_piece_t *pc);
void rtl_slot_put(void *slot, int narrow, int32_t s, const rtl_piece_t *pc);
void rtl_slot_get(const void *slot, int narrow, int32_t s, rtl_piece_t *pc);
/* Top line of a piece: ceil(ymin - 0.5) with ymin over its control points, >= 0. */
int32_t ps_top_line(const rtl_config_t *cfg, const rtl_piece_t *pc);

#endif
