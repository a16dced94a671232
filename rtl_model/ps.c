/* ps.c - patch memory and Y-sorted patch store. See ps.h. */
#include "ps.h"

#include <assert.h>
#include <stddef.h>
#include <string.h>

#include "su.h"

/* ---- slot records (ps.h) ---- */
#define SLOT_HDR offsetof(rtl_piece_t, p)
#define SLOT_NV (16 * RTL_NCOMP)
#define SLOT_NARROW_LIM ((fx_t)1 << 30)
_Static_assert(offsetof(rtl_piece_t, p) + sizeof(((rtl_piece_t *)0)->p) == sizeof(rtl_piece_t),
               "rtl_piece_t.p must be the last member (narrow slot records copy what precedes it)");

size_t rtl_slot_stride(int narrow)
{
    if (!narrow)
        return sizeof(rtl_piece_t);
    size_t b = SLOT_HDR + SLOT_NV * sizeof(int32_t);
    return (b + 7) & ~(size_t)7;
}

int rtl_piece_fits_narrow(const rtl_piece_t *pc)
{
    const fx_t *v = &pc->p[0][0][0];
    for (int k = 0; k < SLOT_NV; k++)
        if (v[k] >= SLOT_NARROW_LIM || v[k] <= -SLOT_NARROW_LIM)
            return 0;
    return 1;
}

void rtl_slot_put(void *slot, int narrow, int32_t s, const rtl_piece_t *pc)
{
    unsigned char *r = (unsigned char *)slot + (size_t)s * rtl_slot_stride(narrow);
    if (!narrow) {
        memcpy(r, pc, sizeof *pc);
        return;
    }
    memcpy(r, pc, SLOT_HDR);
    int32_t *o = (int32_t *)(void *)(r + SLOT_HDR);
    const fx_t *v = &pc->p[0][0][0];
    uint64_t out_of_range = 0; /* a value beyond int32: bits above 32 in v + 2^31 */
    for (int k = 0; k < SLOT_NV; k++) {
        out_of_range |= ((uint64_t)v[k] + ((uint64_t)1 << 31)) >> 32;
        o[k] = (int32_t)v[k];
    }
    assert(out_of_range == 0);
    (void)out_of_range;
}

void rtl_slot_get(const void *slot, int narrow, int32_t s, rtl_piece_t *pc)
{
    const unsigned char *r = (const unsigned char *)slot + (size_t)s * rtl_slot_stride(narrow);
    if (!narrow) {
        memcpy(pc, r, sizeof *pc);
        return;
    }
    memcpy(pc, r, SLOT_HDR);
    const int32_t *in = (const int32_t *)(const void *)(r + SLOT_HDR);
    fx_t *v = &pc->p[0][0][0];
    for (int k = 0; k < SLOT_NV; k++)
        v[k] = in[k];
}

/* The op a memory transfer belongs to, completed when the port is free. */
enum { OP_NONE = 0, OP_SORT_READ, OP_SORT_LINK, OP_EMIT_READ, OP_INSERT_WRITE };

static uint32_t bytes_of(int bits) { return (uint32_t)(bits + 7) / 8; }

/* su.projection = exact: the top of the hull of the projected control points
 * y_i = Y_i / H_i. The sort-key unit finds the least y_i by cross-multiplied
 * compares (Y_a H_b < Y_b H_a, H > 0: 15 compares, 30 multiplies) and then
 * the line by one exact integer division, j = ceil(y - 1/2), the least j with
 * (2j + 1) H 2^fx >= 2 Y 2^fh. Its cycles are hidden under the piece's
 * memory read (at least rtl_piece_bytes / mem.bus_bytes beats), so PS is not
 * charged for them. */
__extension__ typedef __int128 ps_i128;

static int32_t top_line_exact(const ps_cfg_t *cfg, const rtl_piece_t *pc)
{
    unsigned k = 0;
    for (unsigned n = 1; n < 16; n++) {
        const fx_t *a = pc->p[n >> 2][n & 3], *b = pc->p[k >> 2][k & 3];
        if ((ps_i128)a[C_Y] * b[C_Z] < (ps_i128)b[C_Y] * a[C_Z])
            k = n;
    }
    fx_t Y = pc->p[k >> 2][k & 3][C_Y], H = pc->p[k >> 2][k & 3][C_Z];
    if (H < 1)
        H = 1; /* the divider's rule (su.c) */
    ps_i128 num = (ps_i128)Y * ((ps_i128)1 << (cfg->h.frac_bits + 1u)) - (ps_i128)H * ((ps_i128)1 << cfg->xy.frac_bits);
    ps_i128 den = (ps_i128)H * ((ps_i128)1 << (cfg->xy.frac_bits + 1u));
    if (num <= 0)
        return 0;
    ps_i128 line;
    if (num <= INT64_MAX - den) /* both within int64: one 64-bit division, the same quotient */
        line = ((int64_t)num + (int64_t)den - 1) / (int64_t)den;
    else
        line = (num + den - 1) / den; /* ceil, num > 0 */
    return line > INT32_MAX ? INT32_MAX : (int32_t)line;
}

static int32_t top_line(const ps_cfg_t *cfg, const rtl_piece_t *pc)
{
    if (cfg->su_projection == RTL_PROJ_EXACT)
        return top_line_exact(cfg, pc);
    fx_t ymin = pc->p[0][0][C_Y];
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            if (pc->p[i][j][C_Y] < ymin)
                ymin = pc->p[i][j][C_Y];
    int f = cfg->xy.frac_bits;
    fx_t half = f > 0 ? (fx_t)1 << (f - 1) : 0;
    fx_t t = ymin - half; /* ceil(t / 2^f), f may be 0 */
    fx_t line = f > 0 ? -fx_shr(-t, (unsigned)f, FX_TRUNC) : t;
    if (line < 0)
        return 0;
    return line > INT32_MAX ? INT32_MAX : (int32_t)line;
}

int32_t ps_top_line(const rtl_config_t *cfg, const rtl_piece_t *pc)
{
    ps_cfg_t c = rtl_ps_cfg(cfg);
    return top_line(&c, pc);
}

int ps_init(ps_t *p, const rtl_config_t *cfg, fifo_t *out, fifo_t *in, mem_t *mem, void *slot, int slot_narrow,
            int32_t *link, int32_t n_slots, int32_t *head, uint32_t *bucket_n, int32_t n_host)
{
    memset(p, 0, sizeof *p);
    if (cfg->ps_buffer < 0 || cfg->height < 1 || n_host < 0 || n_slots < cfg->ps_buffer + n_host)
        return -1;
    p->cfg = rtl_ps_cfg(cfg);
    p->out = out;
    p->in = in;
    p->mem = mem;
    p->slot = slot;
    p->slot_narrow = slot_narrow != 0;
    p->slot_stride = (uint32_t)rtl_slot_stride(p->slot_narrow);
    p->link = link;
    p->n_slots = n_slots;
    p->head = head;
    p->bucket_n = bucket_n;
    p->n_host = n_host;
    p->piece_bytes = rtl_piece_bytes(cfg);
    ps_reset(p);
    return 0;
}

void ps_reset(ps_t *p)
{
    int nb = p->cfg.ps_buffer;
    for (int32_t l = 0; l < p->cfg.height; l++) {
        p->head[l] = -1;
        p->bucket_n[l] = 0;
    }
    /* Free lists: all on-chip slots, and the memory slots after the host's. */
    p->free_onchip = -1;
    for (int32_t s = nb - 1; s >= 0; s--) {
        p->link[s] = p->free_onchip;
        p->free_onchip = s;
    }
    p->free_mem = -1;
    for (int32_t s = p->n_slots - 1; s >= nb + p->n_host; s--) {
        p->link[s] = p->free_mem;
        p->free_mem = s;
    }
    p->phase = p->n_host > 0 || p->cfg.height > 0 ? PS_P_SORT : PS_P_DONE;
    p->line = 0;
    p->sort_idx = 0;
    p->sort_step = 0;
    p->cur = -1;
    p->mem_wait = OP_NONE;
    p->staged = 0;
    p->have_back = 0;
    memset(&p->st, 0, sizeof p->st);
}

static void link_in(ps_t *p, int32_t s, int32_t line)
{
    p->link[s] = p->head[line];
    p->head[line] = s;
    p->bucket_n[line]++;
    if (p->bucket_n[line] > p->st.max_bucket)
        p->st.max_bucket = p->bucket_n[line];
    p->st.inserts++;
}

static void free_slot(ps_t *p, int32_t s)
{
    if (s < p->cfg.ps_buffer) {
        p->link[s] = p->free_onchip;
        p->free_onchip = s;
    } else {
        p->link[s] = p->free_mem;
        p->free_mem = s;
    }
}

/* Complete the transfer in flight. */
static void finish_op(ps_t *p)
{
    switch (p->mem_wait) {
    case OP_SORT_READ:
        p->sort_step = 1;
        break;
    case OP_SORT_LINK: {
        int32_t s = p->cfg.ps_buffer + p->sort_idx;
        link_in(p, s, p->sort_line);
        p->st.sorted++;
        p->sort_idx++;
        p->sort_step = 0;
        break;
    }
    case OP_EMIT_READ:
        rtl_slot_get(p->slot, p->slot_narrow, p->cur, &p->staged_pc);
        p->staged = 1;
        p->st.patch_reads++;
        break;
    case OP_INSERT_WRITE: {
        int32_t s = p->free_mem;
        p->free_mem = p->link[s];
        rtl_slot_put(p->slot, p->slot_narrow, s, &p->back);
        link_in(p, s, top_line(&p->cfg, &p->back));
        p->st.written_back++;
        p->have_back = 0;
        break;
    }
    default:
        break;
    }
    p->mem_wait = OP_NONE;
}

static void next_line(ps_t *p)
{
    p->line++;
    p->cur = -1;
    p->staged = 0;
    p->phase = p->line >= p->cfg.height ? PS_P_DONE : PS_P_EMIT;
    if (p->phase == PS_P_EMIT) {
        p->cur = p->head[p->line];
        p->head[p->line] = -1;
        p->bucket_n[p->line] = 0;
    }
}

void ps_tick(ps_t *p)
{
    uint32_t pb = p->piece_bytes;
    if (p->mem_wait != OP_NONE) {
        if (mem_busy(p->mem, MEM_PATCH)) {
            int reading = p->mem_wait == OP_SORT_READ || p->mem_wait == OP_EMIT_READ;
            unit_count(&p->st.u, reading ? U_STALL_IN : U_STALL_OUT);
            return;
        }
        finish_op(p);
        unit_count(&p->st.u, U_BUSY);
        return;
    }
    /* Returned pieces first, so SU never waits on a full return FIFO. */
    if (fifo_valid(p->in)) {
        const rtl_piece_t *r = fifo_peek(p->in);
        if (r->kind == K_EOL) {
            fifo_pop(p->in, NULL);
            p->st.eol++;
            next_line(p);
            unit_count(&p->st.u, U_BUSY);
            return;
        }
        p->st.returned++;
        if (p->free_onchip >= 0) {
            int32_t s = p->free_onchip;
            p->free_onchip = p->link[s];
            rtl_piece_t pc;
            fifo_pop(p->in, &pc);
            rtl_slot_put(p->slot, p->slot_narrow, s, &pc);
            link_in(p, s, top_line(&p->cfg, &pc));
            p->st.onchip_inserts++;
        } else if (p->free_mem >= 0) {
            fifo_pop(p->in, &p->back);
            p->have_back = 1;
            mem_request(p->mem, MEM_PATCH, pb, 1); /* pb includes the link */
            p->mem_wait = OP_INSERT_WRITE;
        } else {
            fifo_pop(p->in, NULL); /* patch memory full: counted, reported by the engine */
            p->st.slots_full++;
        }
        unit_count(&p->st.u, U_BUSY);
        return;
    }
    switch (p->phase) {
    case PS_P_SORT:
        if (p->sort_idx >= p->n_host) {
            /* Sorted: start line 0. */
            p->line = -1;
            next_line(p);
            unit_count(&p->st.u, U_BUSY);
            return;
        }
        if (p->sort_step == 0) {
            /* the sort key's inputs: 16 y values (exact: 16 Y and 16 H) */
            mem_request(p->mem, MEM_PATCH,
                        16 * (bytes_of(fx_width(&p->cfg.xy)) +
                              (p->cfg.su_projection == RTL_PROJ_EXACT ? bytes_of(fx_width(&p->cfg.h)) : 0u)),
                        0);
            p->mem_wait = OP_SORT_READ;
        } else {
            int32_t s = p->cfg.ps_buffer + p->sort_idx;
            rtl_piece_t pc;
            rtl_slot_get(p->slot, p->slot_narrow, s, &pc);
            p->sort_line = top_line(&p->cfg, &pc);
            if (p->sort_line >= p->cfg.height) {
                p->st.dropped++;
                p->sort_idx++;
                p->sort_step = 0;
            } else {
                mem_request(p->mem, MEM_PATCH, 4, 1);
                p->mem_wait = OP_SORT_LINK;
            }
        }
        unit_count(&p->st.u, U_BUSY);
        return;
    case PS_P_EMIT:
        if (p->cur >= 0) {
            if (!p->staged) {
                if (p->cur >= p->cfg.ps_buffer) {
                    mem_request(p->mem, MEM_PATCH, pb, 0);
                    p->mem_wait = OP_EMIT_READ;
                } else {
                    rtl_slot_get(p->slot, p->slot_narrow, p->cur, &p->staged_pc);
                    p->staged = 1; /* on chip: one cycle */
                }
                unit_count(&p->st.u, U_BUSY);
                return;
            }
            if (!fifo_ready(p->out)) {
                unit_count(&p->st.u, U_STALL_OUT);
                return;
            }
            int32_t s = p->cur;
            p->staged_pc.kind = K_ITEM;
            fifo_push(p->out, &p->staged_pc);
            p->cur = p->link[s];
            free_slot(p, s);
            p->staged = 0;
            unit_count(&p->st.u, U_BUSY);
            return;
        }
        if (!fifo_ready(p->out)) {
            unit_count(&p->st.u, U_STALL_OUT);
            return;
        }
        {
            rtl_piece_t eol;
            memset(&eol, 0, sizeof eol);
            eol.kind = K_EOL;
            eol.line = p->line;
            fifo_push(p->out, &eol);
        }
        p->phase = PS_P_WAIT;
        unit_count(&p->st.u, U_BUSY);
        return;
    case PS_P_WAIT:
        unit_count(&p->st.u, U_STALL_IN); /* waiting for SU to finish the line */
        return;
    default:
        unit_count(&p->st.u, U_IDLE);
        return;
    }
}

/* Skip proof obligations (against ps_tick). The state of the unit in a quiet
 * tick, or U_BUSY (never quiet) when the tick would do something:
 *  - a transfer outstanding and mem_busy(MEM_PATCH): stall_in (a read) or
 *    stall_out (a write), changes nothing, for as long as the bus does not
 *    complete it; the input is not looked at.
 *  - no transfer, the input su_ps empty (SU, its producer, is quiet in a
 *    skip), and: EMIT with the piece staged (or the list done, EOL next) and
 *    ps_su full (SU, its consumer, is quiet): stall_out; WAIT: stall_in;
 *    DONE: idle. Each changes nothing.
 *  - anything else (SORT, staging, a push, finishing a transfer, an input
 *    entry): not quiet. */
static unit_state_t ps__quiet_state(const ps_t *p)
{
    if (p->mem_wait != OP_NONE) {
        if (!mem_busy(p->mem, MEM_PATCH))
            return U_BUSY;
        return p->mem_wait == OP_SORT_READ || p->mem_wait == OP_EMIT_READ ? U_STALL_IN : U_STALL_OUT;
    }
    if (fifo_valid(p->in))
        return U_BUSY;
    switch (p->phase) {
    case PS_P_EMIT:
        return (p->cur < 0 || p->staged) && !fifo_ready(p->out) ? U_STALL_OUT : U_BUSY;
    case PS_P_WAIT:
        return U_STALL_IN;
    case PS_P_DONE:
        return U_IDLE;
    default:
        return U_BUSY;
    }
}

uint64_t ps_quiet(const ps_t *p) { return ps__quiet_state(p) == U_BUSY ? 0 : RTL_QUIET_FOREVER; }

void ps_skip(ps_t *p, uint64_t k) { unit_count_n(&p->st.u, ps__quiet_state(p), k); }
