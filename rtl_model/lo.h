/* lo.h - line out (LO): writes each finished line to the framebuffer in memory.
 *
 *  ZB --(zb_line_t, line)--> [ write W * 3 bytes RGB888 on MEM_FB, then clear ] ---> framebuffer
 *
 * lo_can_accept() is LO's ready; lo_accept() hands it a line buffer. LO then
 * requests one write of W * 3 bytes on the FB port (bus_bytes per beat, in
 * bursts), waits for it (stall_out), copies the line into the modelled
 * framebuffer memory, and clears the buffer for ZB's reuse (depth to the
 * format's maximum, colour and coverage to 0). The depth line is copied to an
 * optional debug tap, which models no traffic.
 *
 * With a link attached (lo_set_link, link.h), LO also hands each line's
 * protocol bytes to the link before it clears the buffer: lo_accept counts
 * them from the coverage row (link_line_bytes), and once the write is done LO
 * waits, counting stall_out and stall_link, until link_can_take; the
 * hand-off happens in the finishing cycle. Without a link (NULL, the
 * default) LO is exactly as above.
 */
#ifndef RTL_LO_H
#define RTL_LO_H

#include <stdint.h>

#include "mem.h"
#include "rtl.h"

struct zb_line;
struct link;

/* The design keys LO reads, with rtl_config_t's names (rtl_lo_cfg fills it;
 * the pixel frame). */
typedef struct lo_cfg {
    int width, height;
    fx_fmt_t z;
} lo_cfg_t;
lo_cfg_t rtl_lo_cfg(const rtl_config_t *c); /* rtl_config.c */

/* lo_stats_t and its counters, LO_STATS: counters.h (the stats registry). */

typedef struct lo {
    lo_cfg_t cfg;
    mem_t *mem;
    uint8_t *fb_rgb;       /* W * H * 3: the framebuffer in modelled memory (caller-owned) */
    uint32_t *tap_depth;   /* W * H or NULL: debug tap of the depth lines */
    uint8_t *tap_cov;      /* W * H or NULL: debug tap of coverage */
    struct link *link;     /* the USB link fed with each line, or NULL */
    /* registers, to the end of the struct (lo_reset clears them) */
    int active;            /* a line is being written */
    int requested;         /* its memory write was issued */
    int32_t line;
    struct zb_line *buf;
    uint64_t link_bytes;   /* the line's protocol bytes for the link */
    uint32_t link_spans;   /* its SPAN messages */
    uint64_t lines_done;
    int32_t rows_out;      /* rows [0, rows_out) of fb_rgb are written, for a host that takes
                              the frame as it is drawn (lines come in order; not a counter) */
    lo_stats_t st;
} lo_t;

int lo_init(lo_t *l, const rtl_config_t *cfg, mem_t *mem, uint8_t *fb_rgb, uint32_t *tap_depth, uint8_t *tap_cov);
void lo_reset(lo_t *l);
/* Attach the link LO feeds (NULL: none); before the first tick. */
static inline void lo_set_link(lo_t *l, struct link *link) { l->link = link; }
static inline int lo_can_accept(const lo_t *l) { return !l->active; }
void lo_accept(lo_t *l, struct zb_line *buf, int32_t line);
void lo_tick(lo_t *l);
/* Idle-stretch skipping, see rtl.h. */
uint64_t lo_quiet(const lo_t *l);
void lo_skip(lo_t *l, uint64_t k);
/* Bytes LO waits to hand to the link (its write done, the link full), or 0. */
uint64_t lo_link_need(const lo_t *l);

#endif
