/* vis_float.c - engine float's x-before-z and z-before-x (vis_float.h). */
#include "vis_float.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "grow.h"

#define VIS_EPS 1e-9
#define LVIS_NONE LONG_MAX

#include <limits.h>

int lvis_init(lvis_t *v, int w, vis_mode_t mode, engine_stats_t *st)
{
    memset(v, 0, sizeof *v);
    v->w = w;
    v->mode = mode;
    v->st = st;
    v->mark = malloc((size_t)w + 1);
    v->painted = malloc((size_t)w);
    return v->mark && v->painted ? PL_OK : PL_ERR_NOMEM;
}

void lvis_free(lvis_t *v)
{
    PL_FREE_ZERO(v, v->sp, v->order, v->tmp, v->mark, v->painted);
}

int lvis_push(lvis_t *v, long i0, long i1, double z0, double dz, double in0, double di, const double n0[3],
              const double dn[3])
{
    if (pl_grow((void **)&v->sp, &v->cap, v->n + 1, sizeof *v->sp))
        return PL_ERR_NOMEM;
    if (v->ocap < v->cap) {
        long *a = realloc(v->order, v->cap * sizeof *a);
        if (a)
            v->order = a;
        long *b = a ? realloc(v->tmp, v->cap * sizeof *b) : NULL;
        if (!a || !b)
            return PL_ERR_NOMEM;
        v->tmp = b;
        v->ocap = v->cap;
    }
    lvis_span_t *s = &v->sp[v->n];
    s->i0 = i0;
    s->i1 = i1;
    s->k = (uint32_t)v->n;
    s->z0 = s->cz = z0;
    s->dz = dz;
    s->in0 = s->cin = in0;
    s->di = di;
    for (int m = 0; m < 3; m++) {
        s->n0[m] = s->cn[m] = n0[m];
        s->dn[m] = dn[m];
    }
    s->ci = i0;
    s->thr = LVIS_NONE;
    v->n++;
    v->st->vis_spans++;
    return PL_OK;
}

/* Step s's cursor to pixel i (>= its cursor), as fill_span's loop does. */
static void lv_to(lvis_span_t *s, long i)
{
    for (; s->ci < i; s->ci++) {
        s->cz += s->dz;
        s->cin += s->di;
        s->cn[0] += s->dn[0];
        s->cn[1] += s->dn[1];
        s->cn[2] += s->dn[2];
    }
}

static int lv_eligible(lvis_span_t *s, long i)
{
    lv_to(s, i);
    return s->cz < 1.0;
}

/* s wins against t at i (both eligible): the z-buffer's order. */
static int lv_wins(lvis_span_t *s, lvis_span_t *t, long i)
{
    lv_to(s, i);
    lv_to(t, i);
    return s->cz < t->cz || (s->cz == t->cz && s->k < t->k);
}

/* A linear function of the pixel, sa z_a(i) + sb z_b(i) + c, each z evaluated
 * from its own span's start (z0 + (i - i0) dz: no cancellation for the pixels
 * of the span, where the product is at most the span's depth change). */
typedef struct lv_lin {
    const lvis_span_t *a, *b; /* b may be NULL */
    double sa, sb, c;
} lv_lin_t;

static double lv_zlin(const lvis_span_t *s, long i) { return s->z0 + (double)(i - s->i0) * s->dz; }

static double lv_f(const lv_lin_t *f, long i)
{
    return f->sa * lv_zlin(f->a, i) + (f->b ? f->sb * lv_zlin(f->b, i) : 0.0) + f->c;
}

static double lv_slope(const lv_lin_t *f) { return f->sa * f->a->dz + (f->b ? f->sb * f->b->dz : 0.0); }

/* The first i in [lo, hi] with f(i) < T, or LVIS_NONE: from the division,
 * then checked against f itself on both sides (so f(c - 1) >= T as
 * evaluated, whatever the division's rounding). */
static long lv_first_lt(const lv_lin_t *f, double T, long lo, long hi)
{
    if (lo > hi)
        return LVIS_NONE;
    double f0 = lv_f(f, lo), B = lv_slope(f);
    if (f0 < T)
        return lo;
    if (!(B < 0.0))
        return LVIS_NONE;
    double k = floor((f0 - T) / -B) + 1.0;
    long c = !(k < (double)(hi - lo) + 1.0) ? hi + 1 : lo + (k < 1.0 ? 1 : (long)k);
    while (c > lo + 1 && lv_f(f, c - 1) < T)
        c--;
    while (c <= hi && !(lv_f(f, c) < T))
        c++;
    return c > hi ? LVIS_NONE : c;
}

/* First pixel in [x, min(i1)] where t may win against v: z_t - z_v < eps. */
static long lv_threat(const lvis_span_t *t, const lvis_span_t *v, long x)
{
    long hi = t->i1 < v->i1 ? t->i1 : v->i1;
    lv_lin_t f = {t, v, 1.0, -1.0, 0.0};
    return lv_first_lt(&f, VIS_EPS, x, hi);
}

/* First pixel in [x, i1] where s may leave the depth range: z > 1 - eps. */
static long lv_leaves(const lvis_span_t *s, long x)
{
    lv_lin_t f = {s, NULL, -1.0, 0.0, 0.0};
    return lv_first_lt(&f, -(1.0 - VIS_EPS), x, s->i1);
}

static void lv_paint(lvis_t *v, lvis_span_t *s, long i, lvis_paint_fn paint, void *ctx)
{
    lv_to(s, i);
    if (v->painted[i])
        v->st->vis_overdraw++;
    v->painted[i] = 1;
    v->st->pixels_written++;
    paint(ctx, i, s->cz, s->cin, s->cn);
}

static void lv_sort_i0(lvis_t *v)
{
    long n = (long)v->n, *order = v->order, *tmp = v->tmp;
    for (long q = 0; q < n; q++)
        order[q] = q;
    for (long w = 1; w < n; w *= 2) {
        for (long lo = 0; lo < n; lo += 2 * w) {
            long mid = lo + w < n ? lo + w : n, hi = lo + 2 * w < n ? lo + 2 * w : n, a = lo, b = mid, o = lo;
            while (a < mid && b < hi) {
                v->st->vis_sort_compares++;
                if (v->sp[order[b]].i0 < v->sp[order[a]].i0)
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
}

static void lv_x_before_z(lvis_t *v, lvis_paint_fn paint, void *ctx)
{
    lvis_span_t *sp = v->sp;
    long n = (long)v->n, *order = v->order, *act = v->tmp;
    long p = 0, na = 0, cur = -1, vend = 0;
    long x = n ? sp[order[0]].i0 : 0;
    while (p < n || na > 0) {
        if (na == 0 && sp[order[p]].i0 > x)
            x = sp[order[p]].i0;
        int need = cur < 0 || x >= vend;
        for (long q = 0; q < na;)
            if (sp[act[q]].i1 < x) {
                act[q] = act[--na];
            } else {
                if (act[q] != cur && sp[act[q]].thr <= x)
                    need = 1;
                q++;
            }
        long first_new = na;
        while (p < n && sp[order[p]].i0 <= x)
            act[na++] = order[p++];
        if (na == 0)
            continue;
        long old = cur;
        if (!need) {
            for (long q = first_new; q < na; q++) {
                v->st->vis_depth_compares++;
                if (lv_eligible(&sp[act[q]], x) && lv_wins(&sp[act[q]], &sp[cur], x))
                    cur = act[q];
            }
        } else {
            cur = -1;
            for (long q = 0; q < na; q++) {
                if (q > 0)
                    v->st->vis_depth_compares++;
                if (lv_eligible(&sp[act[q]], x) && (cur < 0 || lv_wins(&sp[act[q]], &sp[cur], x)))
                    cur = act[q];
            }
        }
        if (cur >= 0)
            for (long q = (need || cur != old) ? 0 : first_new; q < na; q++)
                if (act[q] != cur) {
                    v->st->vis_isect_tests++;
                    sp[act[q]].thr = lv_threat(&sp[act[q]], &sp[cur], x + 1);
                }
        long ev;
        if (cur < 0) {
            ev = x + 1;
        } else {
            long lv = lv_leaves(&sp[cur], x + 1);
            vend = sp[cur].i1 + 1 < lv ? sp[cur].i1 + 1 : lv;
            ev = vend;
            for (long q = 0; q < na; q++)
                if (act[q] != cur && sp[act[q]].thr < ev)
                    ev = sp[act[q]].thr;
        }
        if (p < n && sp[order[p]].i0 < ev)
            ev = sp[order[p]].i0;
        if (cur >= 0)
            for (long i = x; i < ev; i++)
                lv_paint(v, &sp[cur], i, paint, ctx);
        x = ev;
    }
}

/* Mark [a, e] where |f(i)| < eps on [lo, hi]: a the first with it, e the
 * first beyond (or hi + 1); a jump across the zone between two pixels marks
 * the pixel after it. */
static void lv_mark_zone(uint8_t *mark, lv_lin_t f, double T, long lo, long hi)
{
    if (lv_slope(&f) > 0.0) { /* make f non-increasing */
        f.sa = -f.sa;
        f.sb = -f.sb;
        f.c = -f.c;
    }
    long a = lv_first_lt(&f, T, lo, hi);
    if (a == LVIS_NONE)
        return;
    long e = lv_first_lt(&f, -T, a, hi);
    if (e == LVIS_NONE)
        e = hi + 1;
    for (long i = a; i <= e; i++)
        mark[i] = 1;
}

static void lv_z_before_x(lvis_t *v, lvis_paint_fn paint, void *ctx)
{
    lvis_span_t *sp = v->sp;
    long n = (long)v->n, *order = v->order, *act = v->tmp, w = v->w;
    uint8_t *mark = v->mark;
    memset(mark, 0, (size_t)w + 1);
    for (long q = 0; q < n; q++) {
        const lvis_span_t *t = &sp[order[q]];
        mark[t->i0] = mark[t->i1 + 1] = 1;
        lv_mark_zone(mark, (lv_lin_t){t, NULL, 1.0, 0.0, -1.0}, VIS_EPS, t->i0, t->i1); /* near the far depth */
        for (long r = q + 1; r < n && sp[order[r]].i0 <= t->i1; r++) {
            const lvis_span_t *u = &sp[order[r]];
            v->st->vis_isect_tests++;
            lv_mark_zone(mark, (lv_lin_t){u, t, 1.0, -1.0, 0.0}, VIS_EPS, u->i0, t->i1 < u->i1 ? t->i1 : u->i1);
        }
    }
    long p = 0, na = 0;
    for (long x = 0; x < w;) {
        long e = x + 1;
        while (e < w && !mark[e])
            e++;
        for (long q = 0; q < na;)
            if (sp[act[q]].i1 < x)
                act[q] = act[--na];
            else
                q++;
        while (p < n && sp[order[p]].i0 <= x)
            act[na++] = order[p++];
        if (na > 0) {
            v->st->vis_segments++;
            for (long q = 1; q < na; q++)
                for (long r = q; r > 0; r--) {
                    v->st->vis_sort_compares++;
                    lvis_span_t *hi = &sp[act[r]], *lo = &sp[act[r - 1]];
                    int lo_e = lv_eligible(lo, x), hi_e = lv_eligible(hi, x);
                    if (!(lo_e && (!hi_e || lv_wins(lo, hi, x))))
                        break;
                    long t = act[r];
                    act[r] = act[r - 1];
                    act[r - 1] = t;
                }
            for (long q = 0; q < na; q++) {
                lvis_span_t *t = &sp[act[q]];
                if (!lv_eligible(t, x))
                    continue;
                for (long i = x; i < e; i++)
                    lv_paint(v, t, i, paint, ctx);
            }
        } else if (p < n && sp[order[p]].i0 > e) {
            e = sp[order[p]].i0;
        }
        x = e;
    }
}

void lvis_resolve(lvis_t *v, lvis_paint_fn paint, void *ctx)
{
    memset(v->painted, 0, (size_t)v->w);
    lv_sort_i0(v);
    if (v->mode == VIS_X_BEFORE_Z)
        lv_x_before_z(v, paint, ctx);
    else
        lv_z_before_x(v, paint, ctx);
    v->n = 0;
}
