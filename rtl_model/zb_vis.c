/* zb_vis.c - ZB's x-before-z and z-before-x resolves (contract in zb_vis.h).
 *
 * All depth arithmetic is exact: z(i) = z0 + (i - i0) dz in int128 (the
 * extrapolated line may leave int64 for far pixels; only values inside a
 * span's range are ever shifted to a depth), and the linear inequalities are
 * solved with floor division. */
#include "zb_vis.h"

#include <string.h>

#include "zb.h"

#define ZB_VIS__NONE INT32_MAX

int zb_vis_entry_bits(const rtl_config_t *cfg)
{
    int e = cfg->sg_frac_bits;
    return 2 * 16 + 2 * (fx_width(&cfg->z) + e + 2) + 2 * (fx_width(&cfg->a) + e + 2);
}

int zb_vis_check(const rtl_config_t *cfg)
{
    if (cfg->zb_visibility < ZB_VIS_ZBUFFER || cfg->zb_visibility > ZB_VIS_Z_BEFORE_X)
        return -1;
    if (cfg->zb_visibility == ZB_VIS_ZBUFFER) /* the keys below are not used; only opaque */
        return cfg->zb_alpha == 0 || cfg->zb_alpha == ((uint32_t)1 << cfg->a.frac_bits) ? 0 : -1;
    if (cfg->zb_span_buffer < 1 || cfg->zb_span_buffer > 65536)
        return -1;
    if (cfg->zb_sort_cycles < 0 || cfg->zb_sort_cycles > 100 || cfg->zb_test_cycles < 0 || cfg->zb_test_cycles > 100)
        return -1;
    if (cfg->zb_alpha > ((uint32_t)1 << cfg->a.frac_bits))
        return -1;
    if (cfg->zb_merge_depth < 0)
        return -1;
    /* transparency is painted far to near only */
    if (cfg->zb_alpha != 0 && cfg->zb_alpha != ((uint32_t)1 << cfg->a.frac_bits) &&
        cfg->zb_visibility != ZB_VIS_Z_BEFORE_X)
        return -1;
    return 0;
}

void zb_vis_push(const zb_cfg_t *cfg, zb_vis_store_t *s, int32_t *n, zb_vis_stats_t *st, int32_t i0,
                 int32_t i1, fx_t z0, fx_t dz, fx_t a0, fx_t da)
{
    if (i1 < i0)
        return;
    if (*n >= cfg->zb_span_buffer) {
        st->span_overflow++;
        return;
    }
    zb_vis_span_t *p = &s->spans[*n];
    p->i0 = i0;
    p->i1 = i1;
    p->k = (uint32_t)*n;
    p->z0 = z0;
    p->dz = dz;
    p->a0 = a0;
    p->da = da;
    p->thr = ZB_VIS__NONE;
    (*n)++;
    st->spans_buffered++;
    if ((uint64_t)*n > st->max_spans)
        st->max_spans = (uint64_t)*n;
}

/* ------------------------------------------------------------ exact lines */

static fx_i128 zv__floordiv(fx_i128 a, fx_i128 b) /* b > 0 */
{
    fx_i128 q = a / b;
    if (a % b != 0 && a < 0)
        q--;
    return q;
}

/* The first integer i in [lo, hi] with A + B i < T, or ZB_VIS__NONE. */
static int32_t zv__first_lt(fx_i128 A, fx_i128 B, fx_i128 T, int32_t lo, int32_t hi)
{
    if (lo > hi)
        return ZB_VIS__NONE;
    if (A + B * lo < T)
        return lo;
    if (B >= 0)
        return ZB_VIS__NONE;
    /* A + B i < T  <=>  i > (A - T) / (-B) */
    fx_i128 c = zv__floordiv(A - T, -B) + 1;
    return c > hi ? ZB_VIS__NONE : (int32_t)c;
}

/* z(i) = za + B i, with za = z0 - i0 dz. */
static fx_i128 zv__za(const zb_vis_span_t *s) { return (fx_i128)s->z0 - (fx_i128)s->i0 * s->dz; }
static fx_t zv__z(const zb_vis_span_t *s, int32_t i) { return s->z0 + (fx_t)(i - s->i0) * s->dz; }

static int32_t zv__min(int32_t a, int32_t b) { return a < b ? a : b; }
static int32_t zv__max(int32_t a, int32_t b) { return a > b ? a : b; }

typedef struct zv__ctx {
    const zb_cfg_t *cfg;
    unsigned e;
    fx_t far;     /* the cleared depth, 2^z_bits - 1: zq must be below it */
    fx_i128 zfar; /* far << e: z < zfar <=> zq < far */
    fx_i128 T;    /* 2^e */
    uint8_t *under; /* alpha: colour beneath the top layer, 3 per pixel */
} zv__ctx_t;

static fx_t zv__zq(const zv__ctx_t *c, const zb_vis_span_t *s, int32_t i) { return fx_shr(zv__z(s, i), c->e, FX_TRUNC); }

static int zv__eligible(const zv__ctx_t *c, const zb_vis_span_t *s, int32_t i) { return zv__zq(c, s, i) < c->far; }

/* s wins against t at pixel i (both eligible): the z-buffer's order. */
static int zv__wins(const zv__ctx_t *c, const zb_vis_span_t *s, const zb_vis_span_t *t, int32_t i)
{
    fx_t zs = zv__zq(c, s, i), zt = zv__zq(c, t, i);
    if (zs < 0 && zt < 0)
        return s->k > t->k;
    if (zs < 0)
        return 1;
    if (zt < 0)
        return 0;
    if (zs != zt)
        return zs < zt;
    return s->k < t->k;
}

/* The first pixel in [x, min(i1_t, i1_v)] where t may beat v: where
 * z_t - z_v < 2^e or z_t < 0; ZB_VIS__NONE if none. */
static int32_t zv__threat(const zv__ctx_t *c, const zb_vis_span_t *t, const zb_vis_span_t *v, int32_t x)
{
    int32_t hi = zv__min(t->i1, v->i1);
    fx_i128 A = zv__za(t) - zv__za(v), B = (fx_i128)t->dz - v->dz;
    int32_t a = zv__first_lt(A, B, c->T, x, hi);
    int32_t b = zv__first_lt(zv__za(t), t->dz, 0, x, hi);
    return zv__min(a, b);
}

/* The first pixel in [x, i1] where s is not eligible (z >= zfar). */
static int32_t zv__leaves(const zv__ctx_t *c, const zb_vis_span_t *s, int32_t x)
{
    return zv__first_lt(-zv__za(s), -(fx_i128)s->dz, 1 - c->zfar, x, s->i1);
}

/* ------------------------------------------------------------ pixels */

static void zv__paint(const zv__ctx_t *c, const zb_vis_span_t *s, int32_t i, struct zb_line *b, zb_vis_stats_t *st)
{
    uint8_t *under = c->under;
    const zb_cfg_t *cfg = c->cfg;
    int abits = cfg->a.frac_bits;
    fx_t zq = zv__zq(c, s, i);
    fx_t aq = fx_shr(s->a0 + (fx_t)(i - s->i0) * s->da, c->e, FX_TRUNC); /* truncated, then clamped, as zb.h */
    fx_t one = (fx_t)1 << abits, half = abits > 0 ? (fx_t)1 << (abits - 1) : 0;
    if (aq < 0)
        aq = 0;
    if (aq > one)
        aq = one;
    fx_t al = cfg->zb_alpha == 0 ? one : (fx_t)cfg->zb_alpha;
    fx_t zs = zq < 0 ? 0 : zq;
    /* alpha: a layer within zb.merge_depth of the top one is the same surface
     * (neighbouring pieces overlap at their seams by the edge cover): it
     * replaces the top layer over what was beneath it instead of stacking */
    int merge = 0;
    if (b->cov[i]) {
        st->overdraw++;
        fx_t dd = zs - (fx_t)b->depth[i];
        merge = al != one && (dd < 0 ? -dd : dd) <= (fx_t)cfg->zb_merge_depth;
    }
    for (int ch = 0; ch < 3; ch++) {
        fx_t v = zb_colour8(aq, cfg->colour[ch], abits);
        if (al != one) { /* c = al c_new + (1 - al) c_behind, rounded half up; stays in [0, 255] */
            uint8_t *beh = &under[3 * i + ch];
            if (!merge)
                *beh = b->cov[i] ? b->rgb[3 * i + ch] : 0;
            v = (al * v + (one - al) * (fx_t)*beh + half) >> abits;
        }
        b->rgb[3 * i + ch] = (uint8_t)v;
    }
    if (al != one)
        st->blends++;
    st->merges += (uint64_t)merge;
    b->depth[i] = (uint32_t)zs;
    b->cov[i] = 1;
    st->painted++;
}

/* Stable merge sort of order[0..n) by i0; returns the compares. */
static uint64_t zv__sort_i0(const zb_vis_span_t *sp, int32_t *order, int32_t *tmp, int32_t n)
{
    uint64_t cmp = 0;
    for (int32_t w = 1; w < n; w *= 2) {
        for (int32_t lo = 0; lo < n; lo += 2 * w) {
            int32_t mid = zv__min(lo + w, n), hi = zv__min(lo + 2 * w, n), a = lo, b = mid, o = lo;
            while (a < mid && b < hi) {
                cmp++;
                if (sp[order[b]].i0 < sp[order[a]].i0)
                    tmp[o++] = order[b++];
                else
                    tmp[o++] = order[a++];
            }
            while (a < mid)
                tmp[o++] = order[a++];
            while (b < hi)
                tmp[o++] = order[b++];
        }
        memcpy(order, tmp, (size_t)n * sizeof *order);
    }
    return cmp;
}

static uint64_t zv__runs(int32_t len, int ppc) { return ((uint64_t)len + (uint64_t)ppc - 1) / (uint64_t)ppc; }

/* ------------------------------------------------------------ x before z */

static uint64_t zv__x_before_z(const zv__ctx_t *c, zb_vis_store_t *s, int32_t n, zb_vis_stats_t *st,
                               struct zb_line *b)
{
    zb_vis_span_t *sp = s->spans;
    int32_t *order = s->order, *act = s->tmp; /* tmp is free again after the sort */
    uint64_t cyc = 0, tests = 0, cmps = 0;
    int32_t p = 0, na = 0, v = -1, vend = 0;
    int32_t x = n ? sp[order[0]].i0 : 0;
    while (p < n || na > 0) {
        if (na == 0 && sp[order[p]].i0 > x)
            x = sp[order[p]].i0;
        /* retire the spans that ended */
        int need = v < 0 || x >= vend;
        for (int32_t q = 0; q < na;)
            if (sp[act[q]].i1 < x) {
                act[q] = act[--na];
            } else {
                if (act[q] != v && sp[act[q]].thr <= x)
                    need = 1;
                q++;
            }
        int32_t first_new = na;
        while (p < n && sp[order[p]].i0 <= x)
            act[na++] = order[p++];
        if (na == 0)
            continue;
        int32_t old_v = v;
        if (!need) {
            /* nothing old threatens v: only the new spans are compared with it */
            for (int32_t q = first_new; q < na; q++) {
                cmps++;
                if (zv__eligible(c, &sp[act[q]], x) && zv__wins(c, &sp[act[q]], &sp[v], x))
                    v = act[q];
            }
        } else {
            /* choose again among all active spans */
            v = -1;
            for (int32_t q = 0; q < na; q++) {
                if (q > 0)
                    cmps++;
                if (zv__eligible(c, &sp[act[q]], x) && (v < 0 || zv__wins(c, &sp[act[q]], &sp[v], x)))
                    v = act[q];
            }
        }
        /* v wins at x; the threats to it, from x + 1: all of them when v is
         * new (or chosen again), else the new spans' only */
        if (v >= 0)
            for (int32_t q = (need || v != old_v) ? 0 : first_new; q < na; q++)
                if (act[q] != v) {
                    tests++;
                    sp[act[q]].thr = zv__threat(c, &sp[act[q]], &sp[v], x + 1);
                }
        if (v != old_v && v >= 0)
            st->switches++;
        /* the next event: a start, v's end or exit from the depth range, a threat */
        int32_t ev;
        if (v < 0) {
            ev = x + 1; /* nothing eligible here: look again at the next pixel */
        } else {
            vend = zv__min(sp[v].i1 + 1, zv__leaves(c, &sp[v], x));
            ev = vend;
            for (int32_t q = 0; q < na; q++)
                if (act[q] != v)
                    ev = zv__min(ev, sp[act[q]].thr);
        }
        if (p < n)
            ev = zv__min(ev, zv__max(sp[order[p]].i0, x + 1));
        if (v >= 0) {
            for (int32_t i = x; i < ev; i++)
                zv__paint(c, &sp[v], i, b, st);
            cyc += zv__runs(ev - x, c->cfg->zb_pixels_per_clock);
        }
        x = ev;
    }
    st->isect_tests += tests;
    st->depth_compares += cmps;
    return cyc + tests * (uint64_t)c->cfg->zb_test_cycles + cmps;
}

/* ------------------------------------------------------------ z before x */

/* Mark every pixel of [lo, hi] where |A + B i| < T, and the pixel after. */
static void zv__mark_zone(uint8_t *mark, fx_i128 A, fx_i128 B, fx_i128 T, int32_t lo, int32_t hi)
{
    if (B < 0) {
        A = -A;
        B = -B;
    }
    /* increasing: the zone is [first with A + B i > -T, first with A + B i >= T) */
    int32_t a = zv__first_lt(-A, -B, T, lo, hi);
    if (a == ZB_VIS__NONE)
        return;
    int32_t e = zv__first_lt(-A, -B, 1 - T, a, hi);
    if (e == ZB_VIS__NONE)
        e = hi + 1;
    for (int32_t i = a; i <= e; i++)
        mark[i] = 1;
}

static uint64_t zv__z_before_x(const zv__ctx_t *c, zb_vis_store_t *s, int32_t n, zb_vis_stats_t *st,
                               struct zb_line *b)
{
    const zb_cfg_t *cfg = c->cfg;
    zb_vis_span_t *sp = s->spans;
    int32_t *order = s->order, *act = s->tmp;
    uint8_t *mark = s->mark;
    uint64_t cyc = 0, tests = 0, scmp = 0, segs = 0;
    memset(mark, 0, (size_t)cfg->width + 1);
    for (int32_t q = 0; q < n; q++) {
        const zb_vis_span_t *t = &sp[order[q]];
        mark[t->i0] = mark[t->i1 + 1] = 1;
        /* where its sign or its eligibility changes */
        int32_t i = zv__first_lt(zv__za(t), t->dz, 0, t->i0, t->i1);
        if (i != ZB_VIS__NONE)
            mark[i] = 1;
        i = zv__first_lt(-zv__za(t), -(fx_i128)t->dz, 1, t->i0, t->i1); /* first z >= 0 */
        if (i != ZB_VIS__NONE)
            mark[i] = 1;
        i = zv__leaves(c, t, t->i0);
        if (i != ZB_VIS__NONE)
            mark[i] = 1;
        i = zv__first_lt(zv__za(t), t->dz, c->zfar, t->i0, t->i1); /* first eligible */
        if (i != ZB_VIS__NONE)
            mark[i] = 1;
        /* overlapping pairs (sorted by i0: the later ones that start inside) */
        for (int32_t r = q + 1; r < n && sp[order[r]].i0 <= t->i1; r++) {
            const zb_vis_span_t *u = &sp[order[r]];
            tests++;
            zv__mark_zone(mark, zv__za(u) - zv__za(t), (fx_i128)u->dz - t->dz, c->T, u->i0, zv__min(t->i1, u->i1));
        }
    }
    /* segments, left to right; act holds the spans covering the segment */
    int32_t p = 0, na = 0;
    for (int32_t x = 0; x < cfg->width;) {
        int32_t e = x + 1;
        while (e < cfg->width && !mark[e])
            e++;
        for (int32_t q = 0; q < na;)
            if (sp[act[q]].i1 < x)
                act[q] = act[--na];
            else
                q++;
        while (p < n && sp[order[p]].i0 <= x)
            act[na++] = order[p++];
        if (na > 0) {
            segs++;
            /* far to near: insertion sort, the loser first */
            for (int32_t q = 1; q < na; q++)
                for (int32_t r = q; r > 0; r--) {
                    scmp++;
                    const zb_vis_span_t *hi = &sp[act[r]], *lo = &sp[act[r - 1]];
                    int lo_e = zv__eligible(c, lo, x), hi_e = zv__eligible(c, hi, x);
                    /* lo must not win against hi: an ineligible span is farthest */
                    int swap = lo_e && (!hi_e || zv__wins(c, lo, hi, x));
                    if (!swap)
                        break;
                    int32_t t = act[r];
                    act[r] = act[r - 1];
                    act[r - 1] = t;
                }
            for (int32_t q = 0; q < na; q++) {
                const zb_vis_span_t *t = &sp[act[q]];
                if (!zv__eligible(c, t, x))
                    continue; /* beyond the far depth in the whole segment */
                for (int32_t i = x; i < e; i++)
                    zv__paint(c, t, i, b, st);
                cyc += zv__runs(e - x, cfg->zb_pixels_per_clock);
            }
        } else if (p < n && sp[order[p]].i0 > e) {
            e = sp[order[p]].i0; /* skip the empty stretch */
        }
        x = e;
    }
    st->isect_tests += tests;
    st->seg_compares += scmp;
    st->segments += segs;
    return cyc + tests * (uint64_t)cfg->zb_test_cycles + scmp * (uint64_t)cfg->zb_sort_cycles + segs;
}

uint32_t zb_vis_resolve(const zb_cfg_t *cfg, zb_vis_store_t *s, int32_t n, zb_vis_stats_t *st,
                        struct zb_line *b)
{
    zv__ctx_t c;
    c.cfg = cfg;
    c.e = (unsigned)cfg->sg_frac_bits;
    c.far = fx_max(&cfg->z);
    c.zfar = (fx_i128)c.far << c.e;
    c.T = (fx_i128)1 << c.e;
    c.under = s->under;
    for (int32_t q = 0; q < n; q++)
        s->order[q] = q;
    uint64_t scmp = zv__sort_i0(s->spans, s->order, s->tmp, n);
    st->sort_compares += scmp;
    uint64_t r = scmp * (uint64_t)cfg->zb_sort_cycles;
    if (cfg->zb_visibility == ZB_VIS_X_BEFORE_Z)
        r += zv__x_before_z(&c, s, n, st, b);
    else
        r += zv__z_before_x(&c, s, n, st, b);
    if (r < 1)
        r = 1;
    if (r > UINT32_MAX)
        r = UINT32_MAX;
    st->resolve_cycles += r;
    return (uint32_t)r;
}
