/* link.h - the USB link that line out (LO) feeds: a byte FIFO of
 * link.buffer_bytes between LO and the wire, drained at the link's bulk
 * payload rate.
 *
 *  LO --(a line's protocol bytes, pl_proto.h)--> [ FIFO, link.buffer_bytes ] --wire--> host/board
 *
 * Bytes. Each line LO hands over is sent as the streaming protocol's messages
 * (include/pl_proto.h): a LINE message (PLP_HDR_BYTES +
 * PLP_LINE_BYTES) and one SPAN message (PLP_HDR_BYTES + PLP_SPAN_BYTES +
 * pixels * bytes per pixel) per maximal run of covered pixels in the line's
 * coverage row; the first line of a frame also carries FRAME_BEGIN
 * (PLP_HDR_BYTES + PLP_FRAME_BEGIN_BYTES) and the last FRAME_END
 * (PLP_HDR_BYTES + PLP_FRAME_END_BYTES). link_line_bytes counts them.
 *
 * Rate. The raw bit rate R (12 Mbit/s full speed, 480 Mbit/s high speed)
 * times link.efficiency (rounded to a millionth, e_ppm / 10^6) is the payload
 * capacity, R * e_ppm / (8 * 10^6) bytes per second; per clock that is
 * inc / unit bytes with inc = R * e_ppm and unit = 8 * 10^6 * clock_hz
 * (both divided by their gcd). A register `credit` holds the fraction of a
 * byte already sent, in 1/unit bytes, so the rate is exact with no drift:
 * in a cycle that starts with bytes buffered (busy) credit += inc, then
 * min(buffered, credit / unit) whole bytes leave and credit keeps the
 * remainder; when the buffer empties credit drops to 0 (an idle link banks no
 * bandwidth). A cycle that starts with the buffer empty is idle.
 *
 * Hand-off. LO may push a line only when link_can_take: the line fits in
 * the free part of the buffer, or the buffer is empty (a line larger than
 * the buffer then goes in whole). With link.speed = none the link is absent:
 * it takes everything, holds nothing and counts nothing.
 */
#ifndef RTL_LINK_H
#define RTL_LINK_H

#include <stdint.h>

#include "rtl.h"

/* link_stats_t and its counters, LINK_STATS: counters.h (the stats registry). */

typedef struct link {
    int enabled;          /* link.speed != none */
    uint64_t buffer;      /* link.buffer_bytes */
    uint64_t inc, unit;   /* credit per busy cycle; credit per byte */
    double capacity;      /* payload bytes per second, R * e_ppm / (8 * 10^6); 0 without a link */
    int bpp;              /* bytes per pixel on the wire */
    /* registers */
    uint64_t pending;     /* bytes in the buffer */
    uint64_t credit;      /* fraction of the next byte already sent, < unit */
    link_stats_t st;
} link_t;

/* Raw bit rate of a speed, bits per second (0 for none). */
uint64_t link_raw_bps(rtl_link_speed_t s);
/* Bytes per pixel of a wire format. */
int link_format_bpp(rtl_link_format_t f);
/* Protocol bytes of one line of width w with coverage row cov (nonzero =
 * covered): LINE + a SPAN per maximal covered run, plus FRAME_BEGIN if first
 * and FRAME_END if last. *spans (may be NULL) gets the number of runs. */
uint64_t link_line_bytes(const uint8_t *cov, int w, int bpp, int first, int last, uint32_t *spans);

/* Returns -1 for a configuration the link cannot model (efficiency outside
 * (0, 1], a buffer < 1, no clock). */
int link_init(link_t *l, const rtl_config_t *cfg);
void link_reset(link_t *l);
static inline int link_can_take(const link_t *l, uint64_t bytes)
{
    return !l->enabled || l->pending == 0 || l->pending + bytes <= l->buffer;
}
/* Hand over `bytes` (a line of `spans` SPAN messages); the caller checked link_can_take. */
void link_push(link_t *l, uint64_t bytes, uint32_t spans);
static inline int link_drained(const link_t *l) { return l->pending == 0; }
void link_tick(link_t *l);
/* Idle-stretch skipping (rtl.h). What others read of the link is
 * link_can_take (LO, when it waits to push `need` bytes; need = 0: nobody
 * waits) and link_drained (rtl_pipe_done). link_quiet counts the coming ticks
 * that change neither: RTL_QUIET_FOREVER when empty (or absent), else the
 * ticks before the one that empties the buffer or makes room for `need`.
 * link_skip(l, k) is exactly k link_tick calls (for any k). */
uint64_t link_quiet(const link_t *l, uint64_t need);
void link_skip(link_t *l, uint64_t k);

#endif
