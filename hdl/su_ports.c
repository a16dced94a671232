/* su_ports.c - rtl_piece_t / rtl_quad_t <-> su.sv's packed ports (su_ports.h). */
#include "su_ports.h"

#include <string.h>

void su_port_geom(const su_cfg_t *cfg, su_port_geom_t *g)
{
    g->xyw = (unsigned)fx_width(&cfg->xy);
    g->zw = (unsigned)fx_width(&cfg->z);
    g->ww = (unsigned)fx_width(&cfg->w);
    g->aw = (unsigned)fx_width(&cfg->a);
    g->nw = (unsigned)cfg->shade_normal_bits + 2u;
    /* exact: H in the place of z, n' in the header, each quad corner's H */
    g->hw = cfg->su_projection == RTL_PROJ_EXACT ? (unsigned)fx_width(&cfg->h) : 0u;
    g->zcw = g->hw ? g->hw : g->zw;
}

static unsigned point_bits(const su_port_geom_t *g) { return 2u * g->xyw + g->zcw + 3u * g->ww; }
static unsigned off_hn(const su_port_geom_t *g) { return 41u + g->zw + 3u * 32u + 16u; }
static unsigned off_p(const su_port_geom_t *g) { return off_hn(g) + g->hw; }

unsigned su_port_piece_bits(const su_port_geom_t *g) { return off_p(g) + 16u * point_bits(g); }

unsigned su_port_quad_bits(const su_port_geom_t *g)
{
    return 33u + 8u * g->xyw + 4u * g->zw + 4u * g->aw + 12u * g->nw + 16u * g->xyw + 3u * 32u + 16u + 4u * g->hw;
}

/* Bits [pos, pos + n) of the word array, n <= 64. */
static void put(uint32_t *w, unsigned pos, unsigned n, uint64_t v)
{
    for (unsigned k = 0; k < n;) {
        unsigned word = (pos + k) / 32u, bit = (pos + k) % 32u;
        unsigned take = 32u - bit < n - k ? 32u - bit : n - k;
        uint32_t mask = take == 32u ? 0xffffffffu : ((1u << take) - 1u) << bit;
        w[word] = (w[word] & ~mask) | ((uint32_t)(v >> k) << bit & mask);
        k += take;
    }
}

static uint64_t get(const uint32_t *w, unsigned pos, unsigned n)
{
    uint64_t v = 0;
    for (unsigned k = 0; k < n;) {
        unsigned word = (pos + k) / 32u, bit = (pos + k) % 32u;
        unsigned take = 32u - bit < n - k ? 32u - bit : n - k;
        uint64_t part = (w[word] >> bit) & (take == 32u ? 0xffffffffu : (1u << take) - 1u);
        v |= part << k;
        k += take;
    }
    return v;
}

static fx_t sget(const uint32_t *w, unsigned pos, unsigned n)
{
    uint64_t v = get(w, pos, n);
    if (n < 64 && (v >> (n - 1)) & 1u)
        v |= ~(uint64_t)0 << n;
    return (fx_t)v;
}

/* component c's width and offset within a point */
static unsigned cwid(const su_port_geom_t *g, int c) { return c <= C_Y ? g->xyw : c == C_Z ? g->zcw : g->ww; }
static unsigned coff(const su_port_geom_t *g, int c)
{
    return c <= C_Y ? (unsigned)c * g->xyw : c == C_Z ? 2u * g->xyw : 2u * g->xyw + g->zcw + (unsigned)(c - C_WX) * g->ww;
}

void su_port_pack_piece(const su_port_geom_t *g, const rtl_piece_t *p, uint32_t *w)
{
    memset(w, 0, (su_port_piece_bits(g) + 31u) / 32u * 4u);
    put(w, 0, 1, p->kind);
    put(w, 1, 8, p->depth);
    put(w, 9, 32, (uint32_t)p->line);
    put(w, 41, g->zw, (uint64_t)p->ztol);
    unsigned o = 41u + g->zw;
    put(w, o, 32, p->pid);
    put(w, o + 32u, 32, p->u0);
    put(w, o + 64u, 32, p->v0);
    put(w, o + 96u, 8, p->ul);
    put(w, o + 104u, 8, p->vl);
    if (g->hw)
        put(w, off_hn(g), g->hw, (uint64_t)p->hn);
    for (int n = 0; n < 16; n++)
        for (int c = 0; c < RTL_NCOMP; c++)
            put(w, off_p(g) + (unsigned)n * point_bits(g) + coff(g, c), cwid(g, c), (uint64_t)p->p[n / 4][n % 4][c]);
}

void su_port_unpack_piece(const su_port_geom_t *g, const uint32_t *w, rtl_piece_t *p)
{
    memset(p, 0, sizeof *p);
    p->kind = (uint8_t)get(w, 0, 1);
    p->depth = (uint8_t)get(w, 1, 8);
    p->line = (int32_t)(uint32_t)get(w, 9, 32);
    p->ztol = (fx_t)get(w, 41, g->zw);
    unsigned o = 41u + g->zw;
    p->pid = (uint32_t)get(w, o, 32);
    p->u0 = (uint32_t)get(w, o + 32u, 32);
    p->v0 = (uint32_t)get(w, o + 64u, 32);
    p->ul = (uint8_t)get(w, o + 96u, 8);
    p->vl = (uint8_t)get(w, o + 104u, 8);
    if (g->hw)
        p->hn = (fx_t)get(w, off_hn(g), g->hw);
    for (int n = 0; n < 16; n++)
        for (int c = 0; c < RTL_NCOMP; c++) {
            unsigned pos = off_p(g) + (unsigned)n * point_bits(g) + coff(g, c);
            p->p[n / 4][n % 4][c] = c == C_Z ? (fx_t)get(w, pos, g->zcw) : sget(w, pos, cwid(g, c));
        }
}

void su_port_unpack_quad(const su_port_geom_t *g, const uint32_t *w, rtl_quad_t *q)
{
    memset(q, 0, sizeof *q);
    q->kind = (uint8_t)get(w, 0, 1);
    q->line = (int32_t)(uint32_t)get(w, 1, 32);
    unsigned ox = 33u, oy = ox + 4u * g->xyw, oz = oy + 4u * g->xyw, oa = oz + 4u * g->zw, on = oa + 4u * g->aw;
    unsigned oex = on + 12u * g->nw, oey = oex + 8u * g->xyw, opid = oey + 8u * g->xyw;
    for (unsigned k = 0; k < 4; k++) {
        q->x[k] = sget(w, ox + k * g->xyw, g->xyw);
        q->y[k] = sget(w, oy + k * g->xyw, g->xyw);
        q->z[k] = (fx_t)get(w, oz + k * g->zw, g->zw);
        q->a[k] = (fx_t)get(w, oa + k * g->aw, g->aw);
        for (unsigned c = 0; c < 3; c++)
            q->n[k][c] = sget(w, on + (k * 3u + c) * g->nw, g->nw);
        for (unsigned t = 0; t < 2; t++) {
            q->ex[k][t] = sget(w, oex + (k * 2u + t) * g->xyw, g->xyw);
            q->ey[k][t] = sget(w, oey + (k * 2u + t) * g->xyw, g->xyw);
        }
    }
    q->pid = (uint32_t)get(w, opid, 32);
    q->u0 = (uint32_t)get(w, opid + 32u, 32);
    q->v0 = (uint32_t)get(w, opid + 64u, 32);
    q->ul = (uint8_t)get(w, opid + 96u, 8);
    q->vl = (uint8_t)get(w, opid + 104u, 8);
    for (unsigned k = 0; k < 4 && g->hw; k++)
        q->hq[k] = (fx_t)get(w, opid + 112u + k * g->hw, g->hw);
}

void su_port_pack_normal(const su_port_geom_t *g, const fx_t n[3], uint32_t *w)
{
    memset(w, 0, (3u * g->nw + 31u) / 32u * 4u);
    for (unsigned c = 0; c < 3; c++)
        put(w, c * g->nw, g->nw, (uint64_t)n[c]);
}

int su_port_piece_eq(const rtl_piece_t *a, const rtl_piece_t *b)
{
    if (a->kind != b->kind || a->depth != b->depth || a->line != b->line || a->ztol != b->ztol ||
        a->pid != b->pid || a->u0 != b->u0 || a->v0 != b->v0 || a->ul != b->ul || a->vl != b->vl || a->hn != b->hn)
        return 0;
    return memcmp(a->p, b->p, sizeof a->p) == 0;
}

int su_port_quad_eq(const rtl_quad_t *a, const rtl_quad_t *b)
{
    if (a->kind != b->kind || a->line != b->line || a->pid != b->pid || a->u0 != b->u0 || a->v0 != b->v0 ||
        a->ul != b->ul || a->vl != b->vl)
        return 0;
    return memcmp(a->x, b->x, sizeof a->x) == 0 && memcmp(a->y, b->y, sizeof a->y) == 0 &&
           memcmp(a->z, b->z, sizeof a->z) == 0 && memcmp(a->a, b->a, sizeof a->a) == 0 &&
           memcmp(a->n, b->n, sizeof a->n) == 0 && memcmp(a->ex, b->ex, sizeof a->ex) == 0 &&
           memcmp(a->ey, b->ey, sizeof a->ey) == 0 && memcmp(a->hq, b->hq, sizeof a->hq) == 0;
}
