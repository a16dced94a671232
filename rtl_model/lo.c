/* lo.c - line out (contract in lo.h).
 *
 * Cycle costs, as modelled, per line handed over (C = mem_cost(W * 3)):
 *   1 busy cycle issuing the MEM_FB write, stall_out while mem_busy, then 1
 *   busy cycle copying the line out and clearing the buffer; LO is ready
 *   (lo_can_accept) again from the cycle after. With mem ticked after LO and
 *   the bus free that is C + 1 cycles: 2 busy and C - 1 stall_out.
 * With a link: before that finishing cycle, stall_out (and stall_link) while
 *   the link cannot take the line's bytes; they are pushed in the finishing
 *   cycle. Without a link, or with room, nothing changes.
 */
#include "lo.h"

#include <assert.h>
#include <stddef.h>
#include <string.h>

#include "link.h"
#include "zb.h"

#define LO__MAX_DIM 16384

int lo_init(lo_t *l, const rtl_config_t *cfg, mem_t *mem, uint8_t *fb_rgb, uint32_t *tap_depth, uint8_t *tap_cov)
{
    if (!l || !cfg || !mem || !fb_rgb)
        return -1;
    if (cfg->width < 1 || cfg->width > LO__MAX_DIM || cfg->height < 1 || cfg->height > LO__MAX_DIM)
        return -1;
    if (fx_width(&cfg->z) > 32) /* depth words are 32 bits */
        return -1;
    /* the wiring; every register 0 (lo_reset's state), no link */
    *l = (lo_t){.cfg = rtl_lo_cfg(cfg), .mem = mem, .fb_rgb = fb_rgb, .tap_depth = tap_depth, .tap_cov = tap_cov};
    return 0;
}

void lo_reset(lo_t *l)
{
    /* the registers are lo_t's tail, from `active` on (lo.h) */
    memset(&l->active, 0, sizeof *l - offsetof(lo_t, active));
}

void lo_accept(lo_t *l, struct zb_line *buf, int32_t line)
{
    assert(!l->active && buf); /* ZB hands over only when lo_can_accept */
    l->active = 1;
    l->requested = 0;
    l->line = line;
    l->buf = buf;
    if (l->link && l->link->enabled)
        l->link_bytes = link_line_bytes(buf->cov, l->cfg.width, l->link->bpp, l->lines_done == 0,
                                        l->lines_done + 1 == (uint64_t)l->cfg.height, &l->link_spans);
}

/* The write is done but the link has no room for the line. */
static int lo__link_wait(const lo_t *l)
{
    return l->active && l->requested && !mem_busy(l->mem, MEM_FB) && l->link &&
           !link_can_take(l->link, l->link_bytes);
}

uint64_t lo_link_need(const lo_t *l) { return lo__link_wait(l) ? l->link_bytes : 0; }

/* The write is done: the line goes to the framebuffer (and the taps), and the
 * buffer is cleared for ZB's reuse. */
static void lo__finish(lo_t *l)
{
    size_t w = (size_t)l->cfg.width;
    zb_line_t *b = l->buf;
    if (l->line >= 0 && l->line < l->cfg.height) { /* a line off the frame is not stored */
        size_t row = (size_t)l->line * w;
        memcpy(l->fb_rgb + row * 3, b->rgb, w * 3);
        if (l->tap_depth)
            memcpy(l->tap_depth + row, b->depth, w * sizeof *b->depth);
        if (l->tap_cov)
            memcpy(l->tap_cov + row, b->cov, w);
        if (l->line == l->rows_out)
            l->rows_out++;
    }
    /* depth to far: one word, then copies of what is filled, doubling */
    b->depth[0] = (uint32_t)fx_max(&l->cfg.z);
    for (size_t n = 1; n < w; n *= 2)
        memcpy(b->depth + n, b->depth, (n < w - n ? n : w - n) * sizeof *b->depth);
    memset(b->rgb, 0, w * 3);
    memset(b->cov, 0, w);
    l->st.lines++;
    l->st.bytes += (uint64_t)w * 3;
    l->lines_done++;
    l->active = 0;
    l->requested = 0;
    l->buf = NULL;
}

void lo_tick(lo_t *l)
{
    unit_state_t s;
    if (!l->active) {
        s = U_IDLE;
    } else if (!l->requested) {
        mem_request(l->mem, MEM_FB, (uint32_t)l->cfg.width * 3u, 1);
        l->requested = 1;
        s = U_BUSY;
    } else if (mem_busy(l->mem, MEM_FB)) {
        s = U_STALL_OUT;
    } else if (l->link && !link_can_take(l->link, l->link_bytes)) {
        l->st.stall_link++;
        s = U_STALL_OUT;
    } else {
        if (l->link)
            link_push(l->link, l->link_bytes, l->link_spans);
        lo__finish(l);
        s = U_BUSY;
    }
    unit_count(&l->st.u, s);
}

/* Skip proof obligations (against lo_tick):
 *  - !active: idle, changes nothing; only ZB's lo_accept (not quiet) ends it.
 *  - active, requested, mem_busy(MEM_FB): stall_out, changes nothing, for as
 *    long as the bus does not complete the write (the bus's quiet bound).
 *  - active, write done, the link without room: stall_out and stall_link,
 *    changes nothing, for as long as link_can_take stays false (the link's
 *    quiet bound, given lo_link_need).
 *  - otherwise the next tick requests or finishes: 0. */
uint64_t lo_quiet(const lo_t *l)
{
    if (!l->active || (l->requested && mem_busy(l->mem, MEM_FB)) || lo__link_wait(l))
        return RTL_QUIET_FOREVER;
    return 0;
}

void lo_skip(lo_t *l, uint64_t k)
{
    if (lo__link_wait(l))
        l->st.stall_link += k;
    unit_count_n(&l->st.u, l->active ? U_STALL_OUT : U_IDLE, k);
}
