/* engine_whitted.c - Whitted's algorithm ("whitted"), after Lane, Carpenter,
 * Whitted & Blinn, CACM 1980, sec. 4, in double.
 *
 * Patches are described by edges, cubic curves on the screen-space patch (the
 * Bezier patch of the projected control points, as the other engines):
 *  1. Edge generator (4.1). Per patch, the curvature rule (wh_interior_edges)
 *     picks m x n subpatches; the edges are the iso-curves f(u, j/n), j = 0..n,
 *     and f(i/m, v), i = 0..m: the four boundary cubics and the interior edges
 *     at k_u = i/m, k_v = j/n. The paper's 24 coefficients: each edge holds
 *     the 12 of its curve (x, y, zs), and each of its monotone pieces the 12
 *     of a cubic approximation of the world-space normal along it (one cubic
 *     for a whole edge misses normals that turn by 180 degrees, the lid knob).
 *  2. Silhouette generator (4.1). Each subpatch is examined (wh_silhouette_find):
 *     with two crossings on two different sides, a Hermite segment with the
 *     paper's alpha and beta joins them (wh_silhouette_hermite) and divides the
 *     subpatch into two cells, each one-to-one on the screen. Where the paper's
 *     generator "defaults" (one crossing, more than two, one side crossed twice,
 *     a silhouette inside) the subpatch is split at its midpoints by two more
 *     interior edges and each quarter is examined again, WH_DEFAULT_DEPTH levels
 *     at most; a quarter still defaulting there is drawn unsplit (its error is
 *     confined to it). Every default is counted: silhouette_defaults = splits
 *     + the subpatches left at the cap.
 *  3. Monotone splitting (4.2). Every edge is cut at the parameters where cells
 *     meet it (grid values, silhouette end points) and at its y extrema (the
 *     quadratic formula, wh_monotone_split) into pieces monotone in y.
 *  4. Intersection processor (4.2). Scan line y = j + 0.5 meets a piece when
 *     ylo <= y < yhi (half-open, so a closed loop of pieces is crossed an even
 *     number of times); t comes from Newton seeded with the previous line's t,
 *     with a binary-search fallback (wh_solve_y), once per piece and line even
 *     when two cells share it. Each cell's crossings are sorted in x and paired
 *     into segments; the line's segments are ordered by the mean depth of their
 *     end points (far first, the paper's reverse order of visibility) and drawn
 *     through a scan-line z-buffer, which decides visibility.
 *  5. Shading: at each crossing the piece's cubic normal is evaluated and
 *     oriented by its cell's facing (cell_end); Gouraud shades the end points
 *     (s max(0, N.L)) and interpolates the intensity along the segment; Phong
 *     and Blinn interpolate the normal and evaluate the model per pixel, the
 *     point recovered from screen x, y, zs.
 * The whole edge list is built before the first line, as the paper's y-sorted
 * list of modules; a piece's scan state (seed, crossing) lives in a slot of a
 * pool only from its first line to its last. peak_bytes counts the store, the
 * slots, the active list and the line buffers.
 */
#include "engine_whitted.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "bezier.h"
#include "grow.h"
#include "numerics.h"
#include "ysort.h"

#define WH_NEWTON_MAX 8
#define WH_Y_TOL 1e-9          /* px: a crossing's y residual accepted by Newton */
#define WH_BISECT_MAX 64
#define WH_DEFAULT_DEPTH 4     /* midpoint splits of a defaulting subpatch, at most */
#define WH_INTERIOR_GRID 6     /* interior samples (K-1)^2 for a silhouette inside */
/* Whole-frame budgets (the store is about 1 GB at their limits): a frame
 * beyond them is refused with a message, never allocated without bound. */
#define WH_MAX_CELLS (1u << 22)
#define WH_MAX_EDGES (1u << 21)
#define WH_MAX_PIECES (1u << 22)
#define WH_MAX_REFS (1u << 24)

/* ---- cubics ---- */

double wh_cubic_eval(const double c[4], double t) { return ((c[3] * t + c[2]) * t + c[1]) * t + c[0]; }

double wh_cubic_deriv(const double c[4], double t) { return (3.0 * c[3] * t + 2.0 * c[2]) * t + c[1]; }

/* Bezier control values b -> power basis. */
static void bez_to_power(const double b[4], double c[4])
{
    c[0] = b[0];
    c[1] = 3.0 * (b[1] - b[0]);
    c[2] = 3.0 * (b[0] - 2.0 * b[1] + b[2]);
    c[3] = -b[0] + 3.0 * b[1] - 3.0 * b[2] + b[3];
}

/* The cubic through y[k] at t = k/3 (Newton's forward differences, s = 3t). */
static void interp4(const double y[4], double c[4])
{
    double d1 = y[1] - y[0], d2 = y[2] - 2.0 * y[1] + y[0], d3 = y[3] - 3.0 * y[2] + 3.0 * y[1] - y[0];
    c[0] = y[0];
    c[1] = 3.0 * d1 - 1.5 * d2 + d3;
    c[2] = 4.5 * d2 - 4.5 * d3;
    c[3] = 4.5 * d3;
}

void wh_iso_curve(const vec3 g[4][4], int dir, double c, double out[3][4])
{
    double b[4];
    bz_bernstein(c, b);
    double q[3][4];
    for (int k = 0; k < 4; k++) {
        vec3 acc = v3(0, 0, 0);
        for (int l = 0; l < 4; l++)
            acc = v3_add(acc, v3_scale(dir == 0 ? g[k][l] : g[l][k], b[l]));
        /* Exact at c = 0 and 1 (b is 1, 0, 0, 0): a shared boundary is the same cubic. */
        if (c == 0.0 || c == 1.0)
            acc = dir == 0 ? g[k][c == 0.0 ? 0 : 3] : g[c == 0.0 ? 0 : 3][k];
        q[0][k] = acc.x;
        q[1][k] = acc.y;
        q[2][k] = acc.z;
    }
    for (int a = 0; a < 3; a++)
        bez_to_power(q[a], out[a]);
}

/* ---- the curvature rule ---- */

static int intervals(double d, double tol)
{
    if (!(tol > 0.0) || !isfinite(d))
        return WH_MAX_K;
    double k = ceil(sqrt(0.75 * d / tol));
    if (!(k >= 1.0))
        return 1;
    return k > WH_MAX_K ? WH_MAX_K : (int)k;
}

void wh_interior_edges(const spatch_t *p, double tol, int *m, int *n)
{
    double du = 0.0, dv = 0.0;
    double zs = p->zscale > 0.0 ? 1.0 / p->zscale : 0.0;
    for (int a = 0; a < 4; a++)
        for (int k = 0; k < 2; k++) {
            vec3 e = v3_add(v3_sub(p->s[k][a], v3_scale(p->s[k + 1][a], 2.0)), p->s[k + 2][a]);
            vec3 f = v3_add(v3_sub(p->s[a][k], v3_scale(p->s[a][k + 1], 2.0)), p->s[a][k + 2]);
            du = fmax(du, fmax(fmax(fabs(e.x), fabs(e.y)), fabs(e.z) * zs));
            dv = fmax(dv, fmax(fmax(fabs(f.x), fabs(f.y)), fabs(f.z) * zs));
        }
    *m = intervals(du, tol);
    *n = intervals(dv, tol);
}

/* ---- monotone splitting and the intersection processor ---- */

int wh_monotone_split(const double y[4], double t0, double t1, double out[4])
{
    /* y'(t) = 3 c3 t^2 + 2 c2 t + c1 = A t^2 + B t + C. */
    double A = 3.0 * y[3], B = 2.0 * y[2], C = y[1], r[2];
    /* A double root of y' is an inflection, not an extremum: no cut. */
    int nr = nm_quad_roots(A, B, C, 1e-14 * (fabs(A) + fabs(B) + fabs(C)), r);
    int k = 0;
    out[k++] = t0;
    for (int i = 0; i < nr; i++)
        if (r[i] > t0 && r[i] < t1 && r[i] > out[k - 1])
            out[k++] = r[i];
    out[k++] = t1;
    return k;
}

double wh_solve_y(const double y[4], double t0, double t1, double yc, double seed, wh_count_t *c)
{
    double t = seed;
    if (!(t >= t0))
        t = t0;
    if (t > t1)
        t = t1;
    for (int it = 0; it < WH_NEWTON_MAX; it++) {
        double f = wh_cubic_eval(y, t) - yc;
        if (fabs(f) <= WH_Y_TOL)
            return t;
        double d = wh_cubic_deriv(y, t);
        c->newton_iters++;
        if (d == 0.0 || !isfinite(d))
            break;
        double tn = t - f / d;
        if (!(tn >= t0 && tn <= t1))
            break; /* restricted to the piece, Newton has left it */
        t = tn;
    }
    if (fabs(wh_cubic_eval(y, t) - yc) <= WH_Y_TOL)
        return t;
    c->newton_failures++;
    c->fallbacks++;
    /* Binary search on the monotone piece, to an exact zero or adjacent doubles. */
    return nm_bisect(wh_cubic_eval, y, yc, t0, t1, 0.0, 0.0, WH_BISECT_MAX);
}

/* ---- the silhouette generator ---- */

double wh_nz(const vec3 g[4][4], double u, double v)
{
    vec3 fu, fv;
    bz_deriv_grid(g, u, v, &fu, &fv);
    return fu.x * fv.y - fv.x * fu.y;
}

/* Nz with its sign: 0 when |Nz| <= tiny. */
static int nz_sign(const vec3 g[4][4], double u, double v, double tiny)
{
    double nz = wh_nz(g, u, v);
    if (!(fabs(nz) > tiny))
        return 0;
    return nz > 0.0 ? 1 : -1;
}

/* The negligible Nz of patch g: 1e-10 S^2, S the control net's screen extent
 * (Nz is a product of two tangents of order S). Rounding leaves |Nz| ~ 1e-13 S^2
 * along a collapsed edge, where it is 0 exactly. */
static double nz_tiny(const vec3 g[4][4])
{
    double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            x0 = fmin(x0, g[i][j].x);
            x1 = fmax(x1, g[i][j].x);
            y0 = fmin(y0, g[i][j].y);
            y1 = fmax(y1, g[i][j].y);
        }
    double s = fmax(x1 - x0, y1 - y0);
    return 1e-10 * s * s;
}

/* Side s of [u0,u1] x [v0,v1] at side parameter t in [0, 1], increasing u or v. */
static void side_point(int s, double u0, double u1, double v0, double v1, double t, double *u, double *v)
{
    switch (s) {
    case 0: *u = u0 + (u1 - u0) * t; *v = v0; break;
    case 1: *u = u1; *v = v0 + (v1 - v0) * t; break;
    case 2: *u = u0 + (u1 - u0) * t; *v = v1; break;
    default: *u = u0; *v = v0 + (v1 - v0) * t; break;
    }
}

wh_sil_kind_t wh_silhouette_find(const vec3 g[4][4], double u0, double u1, double v0, double v1, wh_sil_t *out)
{
    memset(out, 0, sizeof *out);
    int per_side[4] = {0, 0, 0, 0}, seen_pos = 0, seen_neg = 0;
    double tiny = nz_tiny(g);
    for (int s = 0; s < 4; s++) {
        int last = 0;
        double tlast = 0.0;
        for (int k = 0; k <= WH_SIL_SAMPLES; k++) {
            double t = (double)k / WH_SIL_SAMPLES, u, v;
            side_point(s, u0, u1, v0, v1, t, &u, &v);
            int sg = nz_sign(g, u, v, tiny);
            if (sg == 0)
                continue;
            seen_pos |= sg > 0;
            seen_neg |= sg < 0;
            if (last != 0 && sg != last) {
                /* Refine the change on [tlast, t] by bisection. */
                double a = tlast, b = t;
                for (int it = 0; it < 60; it++) {
                    double m = 0.5 * (a + b), mu, mv;
                    if (m <= a || m >= b)
                        break;
                    side_point(s, u0, u1, v0, v1, m, &mu, &mv);
                    int sm = nz_sign(g, mu, mv, tiny);
                    if (sm == last)
                        a = m;
                    else if (sm == -last)
                        b = m;
                    else {
                        a = b = m;
                        break;
                    }
                }
                if (out->count < 2) {
                    side_point(s, u0, u1, v0, v1, 0.5 * (a + b), &out->u[out->count], &out->v[out->count]);
                    out->side[out->count] = s;
                }
                out->count++;
                per_side[s]++;
            }
            last = sg;
            tlast = t;
        }
    }
    if (out->count == 0) {
        /* Boundary of one sign: a sign change inside is a silhouette inside. */
        int bs = seen_pos ? 1 : seen_neg ? -1 : 0;
        for (int i = 1; i < WH_INTERIOR_GRID && bs; i++)
            for (int j = 1; j < WH_INTERIOR_GRID; j++) {
                double u = u0 + (u1 - u0) * i / WH_INTERIOR_GRID, v = v0 + (v1 - v0) * j / WH_INTERIOR_GRID;
                if (nz_sign(g, u, v, tiny) == -bs)
                    return out->kind = WH_SIL_DEF_INSIDE;
            }
        return out->kind = WH_SIL_NONE;
    }
    if (out->count == 1 || out->count == 3)
        return out->kind = out->count == 1 ? WH_SIL_DEF_ONCE : WH_SIL_DEF_MANY;
    if (out->count > 2)
        return out->kind = WH_SIL_DEF_MANY;
    for (int s = 0; s < 4; s++)
        if (per_side[s] > 1)
            return out->kind = WH_SIL_DEF_SIDE;
    return out->kind = WH_SIL_SPAN;
}

static double sgn(double a) { return a > 0.0 ? 1.0 : a < 0.0 ? -1.0 : 0.0; }

void wh_silhouette_hermite(const vec3 g[4][4], double ua, double va, double ub, double vb, double out[3][4],
                           double *k)
{
    double du = ub - ua, dv = vb - va, l1 = fabs(du) + fabs(dv), len = hypot(du, dv);
    double au = 0.0, av = 0.0;
    if (l1 > 0.0) {
        /* |a_u'| / |a_v'| = |du| / |dv| with |a_u'| = 1 - |a_v'|, then scaled by the arclength. */
        au = sgn(du) * (fabs(du) / l1) * len;
        av = sgn(dv) * (fabs(dv) / l1) * len;
    }
    if (k)
        *k = l1 > 0.0 ? len / l1 : 1.0;
    vec3 pa = bz_eval_grid(g, ua, va), pb = bz_eval_grid(g, ub, vb), fua, fva, fub, fvb;
    bz_deriv_grid(g, ua, va, &fua, &fva);
    bz_deriv_grid(g, ub, vb, &fub, &fvb);
    vec3 ta = v3_add(v3_scale(fua, au), v3_scale(fva, av)); /* alpha */
    vec3 tb = v3_add(v3_scale(fub, au), v3_scale(fvb, av)); /* beta = alpha */
    const double P[3] = {pa.x, pa.y, pa.z}, Q[3] = {pb.x, pb.y, pb.z};
    const double TA[3] = {ta.x, ta.y, ta.z}, TB[3] = {tb.x, tb.y, tb.z};
    for (int a = 0; a < 3; a++) {
        out[a][0] = P[a];
        out[a][1] = TA[a];
        out[a][2] = 3.0 * (Q[a] - P[a]) - 2.0 * TA[a] - TB[a];
        out[a][3] = 2.0 * (P[a] - Q[a]) + TA[a] + TB[a];
    }
}

/* ---- the engine ---- */

/* How an edge runs on its patch: kind 0 f(t, c), 1 f(c, t), 2 the silhouette's
 * chord (ua, va) + h(t) (du, dv), h the Hermite parameter speed of wh_silhouette_hermite. */
typedef struct wh_path {
    int kind;
    double c, ua, va, du, dv, k;
} wh_path_t;

/* The stored element: a piece of an edge, monotone in y, with the cubic
 * approximation of the world normal along it, in s = (t - t0) / (t1 - t0). */
typedef struct wh_piece {
    uint32_t edge;
    uint32_t slot;     /* its scan state while active (wh_state_t), else WH_NO_SLOT */
    double nc[3][4];
    double t0, t1;     /* t0 < t1; y monotone between */
    double ylo, yhi;   /* crossed by y = j + 0.5 when ylo <= y < yhi */
    long jlast;        /* the last line crossing it */
} wh_piece_t;

/* A piece's scan state, held only from its first line to its last (the
 * active list's part of the store). */
#define WH_NO_SLOT UINT32_MAX
typedef struct wh_state {
    uint32_t piece;
    long stamp;        /* line of the crossing below */
    double t;          /* its t: the next line's seed */
    double x, z;       /* crossing: screen x, zs */
    double in[2];      /* crossing: Gouraud intensity with the normal negated (0) or as is (1) */
    double n[3];       /* crossing: world normal (cubic approximation) */
} wh_state_t;

typedef struct wh_cell {
    uint32_t first, count; /* piece indices in ref[first, first + count) */
    long j0, j1;           /* first and last scan line */
    int front;             /* 1: the world normals Pu x Pv face the eye (cell_end) */
} wh_cell_t;

typedef struct wh_side {
    uint32_t edge;
    double a, b;           /* parameter range on the edge, a < b */
} wh_side_t;

typedef struct wh_bp {
    uint32_t edge;
    double t;
} wh_bp_t;

typedef struct wh_seg {
    double xl, xr, zl, zr, il, ir, nl[3], nr[3];
    double key;            /* mean end-point depth */
    uint32_t order;
} wh_seg_t;

typedef struct wh {
    const screen_scene_t *ss;
    const camera_t *cam;
    const render_opts_t *o;
    engine_stats_t *st;
    wh_count_t cnt;
    int w, h, perpix;
    shade_params_t sp;
    wh_edge_t *edge;
    size_t nedge, edge_cap;
    wh_path_t *path;       /* per edge, build time only */
    size_t path_cap;
    const spatch_t *patch; /* the patch being built */
    double wtiny;          /* its negligible |Pu x Pv|: 1e-10 of its extent squared */
    uint32_t *epf, *epn;   /* per edge: first piece, piece count */
    size_t ep_cap;
    wh_piece_t *piece;
    size_t npiece, piece_cap;
    wh_state_t *state;     /* slots; the live ones are listed in live[] */
    size_t nstate, state_cap;
    uint32_t *live, *freeslot;
    size_t nlive, live_cap, nfree, free_cap;
    uint32_t *ref;
    size_t nref, ref_cap;
    wh_cell_t *cell;
    size_t ncell, cell_cap;
    /* per patch, temporary */
    wh_bp_t *bp;
    size_t nbp, bp_cap;
    wh_side_t *side;
    size_t nside, side_cap;
    uint32_t *cside;       /* per pending cell: first side, side count, facing (triples) */
    size_t ncside, cside_cap;
    /* scan */
    uint32_t *act;
    size_t nact, act_cap;
    wh_seg_t *seg;
    size_t nseg, seg_cap, peak_seg;
    double *zline, *iline;
    uint8_t *mline;
    int over;              /* a budget (WH_MAX_*) was reached */
} wh_t;


/* The world-space normal Pu x Pv at (u, v), unit; where it vanishes (a pole, a
 * collapsed edge) the parameters move inward by 1e-6, 1e-5, ... until it does
 * not. tiny: the negligible |Pu x Pv| (wtiny). Zero only when every nudge
 * fails (then shaded 0). */
static vec3 world_normal(const vec3 w[4][4], double tiny, double u, double v)
{
    vec3 n = nm_nudged_normal(w, fmin(fmax(u, 0.0), 1.0), fmin(fmax(v, 0.0), 1.0), tiny, 1e-3);
    double l = v3_len(n);
    return l > 0.0 ? v3_scale(n, 1.0 / l) : n;
}

/* Room for need elements of elem bytes in *p (capacity *cap), unless full, a
 * budget (WH_MAX_*) reached: then W->over is set. PL_OK or PL_ERR_NOMEM. */
static int wh_room(wh_t *W, int full, void **p, size_t *cap, size_t need, size_t elem)
{
    if (full) {
        W->over = 1;
        return PL_ERR_NOMEM;
    }
    return pl_grow(p, cap, need, elem);
}

/* A new edge: its curve p, and the parameter path it follows on the patch
 * (for the normal cubics of its pieces, made in piece_add). */
static int edge_new(wh_t *W, const double p[3][4], const wh_path_t *path, uint32_t *id)
{
    if (wh_room(W, W->nedge >= WH_MAX_EDGES, (void **)&W->edge, &W->edge_cap, W->nedge + 1, sizeof *W->edge) ||
        pl_grow((void **)&W->path, &W->path_cap, W->nedge + 1, sizeof *W->path))
        return PL_ERR_NOMEM;
    memcpy(W->edge[W->nedge].p, p, sizeof W->edge[W->nedge].p);
    W->path[W->nedge] = *path;
    *id = (uint32_t)W->nedge++;
    W->st->edges++;
    return PL_OK;
}

/* The patch parameters of edge e's point at t. */
static void path_at(const wh_path_t *pa, double t, double *u, double *v)
{
    if (pa->kind == 0) {
        *u = t;
        *v = pa->c;
    } else if (pa->kind == 1) {
        *u = pa->c;
        *v = t;
    } else {
        double h = pa->k * t + (3.0 - 3.0 * pa->k) * t * t + (2.0 * pa->k - 2.0) * t * t * t;
        *u = pa->ua + pa->du * h;
        *v = pa->va + pa->dv * h;
    }
}

/* The iso-parameter edge dir 0: f(t, c), dir 1: f(c, t). */
static int iso_edge(wh_t *W, const spatch_t *p, int dir, double c, uint32_t *id)
{
    double cur[3][4];
    wh_iso_curve(p->s, dir, c, cur);
    wh_path_t pa = {dir, c, 0, 0, 0, 0, 1};
    return edge_new(W, (const double(*)[4])cur, &pa, id);
}

static int bp_add(wh_t *W, uint32_t e, double t)
{
    if (pl_grow((void **)&W->bp, &W->bp_cap, W->nbp + 1, sizeof *W->bp))
        return PL_ERR_NOMEM;
    W->bp[W->nbp].edge = e;
    W->bp[W->nbp].t = t;
    W->nbp++;
    return PL_OK;
}

static int side_add(wh_t *W, uint32_t e, double a, double b)
{
    if (!(b > a))
        return PL_OK;
    if (pl_grow((void **)&W->side, &W->side_cap, W->nside + 1, sizeof *W->side))
        return PL_ERR_NOMEM;
    W->side[W->nside].edge = e;
    W->side[W->nside].a = a;
    W->side[W->nside].b = b;
    W->nside++;
    return PL_OK;
}

/* Starts a pending cell whose sides follow (side_add), ended by cell_end. */
static int cell_begin(wh_t *W)
{
    if (wh_room(W, W->ncell + W->ncside / 3 >= WH_MAX_CELLS, (void **)&W->cside, &W->cside_cap, W->ncside + 3,
                sizeof *W->cside))
        return PL_ERR_NOMEM;
    W->cside[W->ncside++] = (uint32_t)W->nside;
    W->cside[W->ncside++] = 0;
    W->cside[W->ncside++] = 0;
    return PL_OK;
}

/* Ends the pending cell and finds its facing: whether the world normal
 * Pu x Pv points to the eye (1) or away (0) inside it. A cell holds no
 * silhouette, so the sign is one over it; it is taken as the sign of the sum of
 * cos(N, E) at the ends and middles of its sides, where points on a silhouette
 * add about 0. The crossings' normals are oriented by it, not point by point:
 * near a silhouette N.E is about 0 and its sign is noise. */
static void cell_end(wh_t *W)
{
    uint32_t first = W->cside[W->ncside - 3];
    W->cside[W->ncside - 2] = (uint32_t)W->nside - first;
    double sum = 0.0;
    for (size_t k = first; k < W->nside; k++)
        for (int m = 0; m < 3; m++) {
            double t = W->side[k].a + (W->side[k].b - W->side[k].a) * 0.5 * m, u, v;
            path_at(&W->path[W->side[k].edge], t, &u, &v);
            vec3 e = v3_sub(W->cam->v.eye, bz_eval_grid(W->patch->w, u, v));
            double el = v3_len(e);
            if (el > 0.0)
                sum += v3_dot(world_normal(W->patch->w, W->wtiny, u, v), e) / el;
        }
    W->cside[W->ncside - 1] = sum >= 0.0;
}

/* A subpatch's four sides in loop order: 0 e[0] = f(u, v0) over [u0, u1],
 * 1 e[1] = f(u1, v) over [v0, v1], 2 e[2] = f(u, v1), 3 e[3] = f(u0, v). */
typedef struct wh_quad {
    double u0, u1, v0, v1;
    uint32_t e[4];
} wh_quad_t;

static void side_range(const wh_quad_t *q, int s, double *lo, double *hi)
{
    *lo = s == 0 || s == 2 ? q->u0 : q->v0;
    *hi = s == 0 || s == 2 ? q->u1 : q->v1;
}

/* The boundary of q from crossing a (side sa, parameter pa) round to crossing b
 * (sb, pb), in loop order (sides 0 and 1 run with their parameter, 2 and 3 against it). */
static int chain(wh_t *W, const wh_quad_t *q, int sa, double pa, int sb, double pb)
{
    double lo, hi;
    int rc;
    side_range(q, sa, &lo, &hi);
    if ((rc = sa < 2 ? side_add(W, q->e[sa], pa, hi) : side_add(W, q->e[sa], lo, pa)))
        return rc;
    for (int s = (sa + 1) % 4; s != sb; s = (s + 1) % 4) {
        side_range(q, s, &lo, &hi);
        if ((rc = side_add(W, q->e[s], lo, hi)))
            return rc;
    }
    side_range(q, sb, &lo, &hi);
    return sb < 2 ? side_add(W, q->e[sb], lo, pb) : side_add(W, q->e[sb], pb, hi);
}

static int plain_cell(wh_t *W, const wh_quad_t *q)
{
    int rc = cell_begin(W);
    for (int s = 0; s < 4 && rc == PL_OK; s++) {
        double lo, hi;
        side_range(q, s, &lo, &hi);
        rc = side_add(W, q->e[s], lo, hi);
    }
    if (rc == PL_OK)
        cell_end(W);
    return rc;
}

static int subpatch(wh_t *W, const spatch_t *p, const wh_quad_t *q, int depth)
{
    wh_sil_t sil;
    wh_sil_kind_t k = wh_silhouette_find(p->s, q->u0, q->u1, q->v0, q->v1, &sil);
    int rc;
    if (k == WH_SIL_SPAN && !(fabs(sil.u[1] - sil.u[0]) + fabs(sil.v[1] - sil.v[0]) > 0.0))
        k = WH_SIL_DEF_ONCE; /* both crossings at one point (a corner): no segment to draw */
    if (k == WH_SIL_NONE)
        return plain_cell(W, q);
    if (k == WH_SIL_SPAN) {
        double cur[3][4], kk;
        wh_silhouette_hermite(p->s, sil.u[0], sil.v[0], sil.u[1], sil.v[1], cur, &kk);
        wh_path_t path = {2, 0, sil.u[0], sil.v[0], sil.u[1] - sil.u[0], sil.v[1] - sil.v[0], kk};
        uint32_t es;
        if ((rc = edge_new(W, (const double(*)[4])cur, &path, &es)))
            return rc;
        double pa = sil.side[0] % 2 == 0 ? sil.u[0] : sil.v[0], pb = sil.side[1] % 2 == 0 ? sil.u[1] : sil.v[1];
        if ((rc = bp_add(W, q->e[sil.side[0]], pa)) || (rc = bp_add(W, q->e[sil.side[1]], pb)) ||
            (rc = bp_add(W, es, 0.0)) || (rc = bp_add(W, es, 1.0)))
            return rc;
        /* The two cells: each boundary chain closed by the silhouette segment. */
        if ((rc = cell_begin(W)) || (rc = chain(W, q, sil.side[0], pa, sil.side[1], pb)) ||
            (rc = side_add(W, es, 0.0, 1.0)))
            return rc;
        cell_end(W);
        if ((rc = cell_begin(W)) || (rc = chain(W, q, sil.side[1], pb, sil.side[0], pa)) ||
            (rc = side_add(W, es, 0.0, 1.0)))
            return rc;
        cell_end(W);
        return PL_OK;
    }
    /* The generator defaults: counted, then handled by two more interior edges. */
    W->st->silhouette_defaults++;
    if (depth >= WH_DEFAULT_DEPTH)
        return plain_cell(W, q); /* left: silhouette_defaults - splits of them */
    W->st->splits++;
    double um = 0.5 * (q->u0 + q->u1), vm = 0.5 * (q->v0 + q->v1);
    uint32_t eu, ev;
    if ((rc = iso_edge(W, p, 0, vm, &eu)) || (rc = iso_edge(W, p, 1, um, &ev)))
        return rc;
    if ((rc = bp_add(W, q->e[0], um)) || (rc = bp_add(W, q->e[2], um)) || (rc = bp_add(W, q->e[1], vm)) ||
        (rc = bp_add(W, q->e[3], vm)) || (rc = bp_add(W, eu, q->u0)) || (rc = bp_add(W, eu, um)) ||
        (rc = bp_add(W, eu, q->u1)) || (rc = bp_add(W, ev, q->v0)) || (rc = bp_add(W, ev, vm)) ||
        (rc = bp_add(W, ev, q->v1)))
        return rc;
    wh_quad_t c[4] = {
        {q->u0, um, q->v0, vm, {q->e[0], ev, eu, q->e[3]}},
        {um, q->u1, q->v0, vm, {q->e[0], q->e[1], eu, ev}},
        {um, q->u1, vm, q->v1, {eu, q->e[1], q->e[2], ev}},
        {q->u0, um, vm, q->v1, {eu, ev, q->e[2], q->e[3]}},
    };
    for (int i = 0; i < 4; i++)
        if ((rc = subpatch(W, p, &c[i], depth + 1)))
            return rc;
    return PL_OK;
}

static int cmp_bp(const void *a, const void *b)
{
    const wh_bp_t *x = a, *y = b;
    if (x->edge != y->edge)
        return x->edge < y->edge ? -1 : 1;
    return x->t < y->t ? -1 : x->t > y->t ? 1 : 0;
}

/* First and last scan line whose centre j + 0.5 lies in [ylo, yhi), clamped to
 * the frame; *j1 < *j0 when there is none. */
static void line_range(double ylo, double yhi, int h, long *j0, long *j1)
{
    double a = ceil(ylo - 0.5), b = ceil(yhi - 0.5) - 1.0;
    if (a < 0.0)
        a = 0.0;
    if (b > h - 1)
        b = h - 1;
    if (!(a <= b)) {
        *j0 = 1;
        *j1 = 0;
        return;
    }
    *j0 = (long)a;
    *j1 = (long)b;
}

static int piece_add(wh_t *W, uint32_t e, double t0, double t1)
{
    const double *y = W->edge[e].p[1];
    double y0 = wh_cubic_eval(y, t0), y1 = wh_cubic_eval(y, t1);
    wh_piece_t pc;
    memset(&pc, 0, sizeof pc);
    pc.edge = e;
    pc.t0 = t0;
    pc.t1 = t1;
    pc.ylo = fmin(y0, y1);
    pc.yhi = fmax(y0, y1);
    pc.slot = WH_NO_SLOT;
    long j0, j1;
    line_range(pc.ylo, pc.yhi, W->h, &j0, &j1);
    pc.jlast = j1;
    if (j1 < j0 || !isfinite(pc.ylo) || !isfinite(pc.yhi))
        return PL_OK; /* no sample line crosses it: it adds nothing to any cell's crossings */
    double nn[3][4];
    for (int k = 0; k < 4; k++) {
        double u, v;
        path_at(&W->path[e], t0 + (t1 - t0) * k / 3.0, &u, &v);
        vec3 n = world_normal(W->patch->w, W->wtiny, u, v);
        nn[0][k] = n.x;
        nn[1][k] = n.y;
        nn[2][k] = n.z;
    }
    for (int a = 0; a < 3; a++)
        interp4(nn[a], pc.nc[a]);
    if (wh_room(W, W->npiece >= WH_MAX_PIECES, (void **)&W->piece, &W->piece_cap, W->npiece + 1, sizeof *W->piece))
        return PL_ERR_NOMEM;
    W->piece[W->npiece++] = pc;
    W->epn[e]++;
    return PL_OK;
}

/* Phases 3 and the cells' piece lists, for the edges [e0, nedge) of one patch. */
static int finish_patch(wh_t *W, size_t e0)
{
    if (pl_grow((void **)&W->epf, &W->ep_cap, W->nedge, sizeof *W->epf))
        return PL_ERR_NOMEM;
    size_t cap2 = W->ep_cap;
    uint32_t *np = realloc(W->epn, cap2 * sizeof *W->epn);
    if (!np)
        return PL_ERR_NOMEM;
    W->epn = np;
    if (W->nbp > 1)
        qsort(W->bp, W->nbp, sizeof *W->bp, cmp_bp);
    size_t k = 0;
    int rc;
    for (size_t e = e0; e < W->nedge; e++) {
        W->epf[e] = (uint32_t)W->npiece;
        W->epn[e] = 0;
        while (k < W->nbp && W->bp[k].edge < e)
            k++;
        double prev = NAN;
        for (; k < W->nbp && W->bp[k].edge == e; k++) {
            double t = W->bp[k].t;
            if (isnan(prev) || !(t > prev)) {
                prev = isnan(prev) ? t : prev;
                continue;
            }
            double br[4];
            int nb = wh_monotone_split(W->edge[e].p[1], prev, t, br);
            for (int i = 0; i + 1 < nb; i++)
                if ((rc = piece_add(W, (uint32_t)e, br[i], br[i + 1])))
                    return rc;
            prev = t;
        }
    }
    /* Each pending cell: the pieces inside its sides' ranges. */
    for (size_t c = 0; c < W->ncside; c += 3) {
        uint32_t sf = W->cside[c], sn = W->cside[c + 1];
        wh_cell_t cl = {(uint32_t)W->nref, 0, 0, -1, (int)W->cside[c + 2]};
        double ylo = INFINITY, yhi = -INFINITY;
        for (uint32_t s = sf; s < sf + sn; s++) {
            const wh_side_t *sd = &W->side[s];
            for (uint32_t pi = W->epf[sd->edge]; pi < W->epf[sd->edge] + W->epn[sd->edge]; pi++) {
                const wh_piece_t *pc = &W->piece[pi];
                if (pc->t0 < sd->a || pc->t1 > sd->b)
                    continue;
                if (wh_room(W, W->nref >= WH_MAX_REFS, (void **)&W->ref, &W->ref_cap, W->nref + 1, sizeof *W->ref))
                    return PL_ERR_NOMEM;
                W->ref[W->nref++] = pi;
                cl.count++;
                ylo = fmin(ylo, pc->ylo);
                yhi = fmax(yhi, pc->yhi);
            }
        }
        if (cl.count < 2) {
            W->nref = cl.first; /* crosses no line twice: draws nothing */
            continue;
        }
        line_range(ylo, yhi, W->h, &cl.j0, &cl.j1);
        if (pl_grow((void **)&W->cell, &W->cell_cap, W->ncell + 1, sizeof *W->cell))
            return PL_ERR_NOMEM;
        W->cell[W->ncell++] = cl;
    }
    W->nbp = W->nside = W->ncside = 0;
    return PL_OK;
}

/* The iso-parameter edges of direction dir at at[0..nat] into ids, each
 * with a break point at brk[0..nbrk]. PL_OK or the first error. */
static int iso_edges(wh_t *W, const spatch_t *p, int dir, const double *at, int nat, const double *brk, int nbrk,
                     uint32_t *ids)
{
    int rc;
    for (int a = 0; a <= nat; a++) {
        if ((rc = iso_edge(W, p, dir, at[a], &ids[a])))
            return rc;
        for (int b = 0; b <= nbrk; b++)
            if ((rc = bp_add(W, ids[a], brk[b])))
                return rc;
    }
    return PL_OK;
}

static int build_patch(wh_t *W, const spatch_t *p)
{
    int m, n, rc;
    W->patch = p;
    double scale = 0.0;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            scale = fmax(scale, v3_len(v3_sub(p->w[i][j], p->w[0][0])));
    W->wtiny = 1e-10 * scale * scale;
    wh_interior_edges(p, W->o->flat_tol, &m, &n);
    size_t e0 = W->nedge;
    double ug[WH_MAX_K + 1], vg[WH_MAX_K + 1];
    for (int i = 0; i <= m; i++)
        ug[i] = (double)i / m;
    for (int j = 0; j <= n; j++)
        vg[j] = (double)j / n;
    uint32_t eu[WH_MAX_K + 1], ev[WH_MAX_K + 1];
    if ((rc = iso_edges(W, p, 0, vg, n, ug, m, eu)) || (rc = iso_edges(W, p, 1, ug, m, vg, n, ev)))
        return rc;
    for (int i = 0; i < m; i++)
        for (int j = 0; j < n; j++) {
            wh_quad_t q = {ug[i], ug[i + 1], vg[j], vg[j + 1], {eu[j], ev[i + 1], eu[j + 1], ev[i]}};
            if ((rc = subpatch(W, p, &q, 0)))
                return rc;
        }
    return finish_patch(W, e0);
}

/* Screen (x, y, zs) -> world. */
static vec3 unproject(const camera_t *c, double x, double y, double zs)
{
    double ze = c->znear / fmax(1.0 - zs, 1e-12);
    double ex = (x - c->cx) * ze / c->f, ey = (c->cy - y) * ze / c->f;
    return v3_add(c->v.eye,
                  v3_add(v3_add(v3_scale(c->right, ex), v3_scale(c->upv, ey)), v3_scale(c->fwd, ze)));
}

/* The crossing of piece pi with line j (centre yc), once per line: the slot
 * of its state (an index: the pool may move), or WH_NO_SLOT when out of memory. */
static uint32_t crossing(wh_t *W, uint32_t pi, long j, double yc, uint64_t *solved)
{
    wh_piece_t *pc = &W->piece[pi];
    const wh_edge_t *e = &W->edge[pc->edge];
    wh_state_t *sc;
    double seed;
    if (pc->slot != WH_NO_SLOT) {
        sc = &W->state[pc->slot];
        if (sc->stamp == j)
            return pc->slot;
        seed = sc->t;
    } else {
        /* First line: a slot, and a seed by linear interpolation in y. */
        uint32_t slot;
        if (W->nfree) {
            slot = W->freeslot[--W->nfree];
        } else {
            if (W->nstate >= WH_NO_SLOT ||
                pl_grow((void **)&W->state, &W->state_cap, W->nstate + 1, sizeof *W->state))
                return WH_NO_SLOT;
            slot = (uint32_t)W->nstate++;
        }
        if (pl_grow((void **)&W->live, &W->live_cap, W->nlive + 1, sizeof *W->live))
            return WH_NO_SLOT;
        W->live[W->nlive++] = slot;
        pc->slot = slot;
        sc = &W->state[slot];
        sc->piece = pi;
        double y0 = wh_cubic_eval(e->p[1], pc->t0), y1 = wh_cubic_eval(e->p[1], pc->t1);
        seed = pc->t0 + (pc->t1 - pc->t0) * (yc - y0) / (y1 - y0);
    }
    double t = wh_solve_y(e->p[1], pc->t0, pc->t1, yc, seed, &W->cnt);
    sc->t = t;
    sc->stamp = j;
    sc->x = wh_cubic_eval(e->p[0], t);
    sc->z = wh_cubic_eval(e->p[2], t);
    for (int a = 0; a < 3; a++)
        sc->n[a] = wh_cubic_eval(pc->nc[a], (t - pc->t0) / (pc->t1 - pc->t0));
    /* s max(0, N.L) with N oriented by the cell (shade_lambert orients by N.E). */
    vec3 n = v3(sc->n[0], sc->n[1], sc->n[2]);
    double nl = v3_len(n), d = nl > 0.0 && isfinite(nl) ? v3_dot(n, W->cam->light_dir) / nl : 0.0;
    sc->in[1] = d > 0.0 ? W->o->reflectance * d : 0.0;
    sc->in[0] = d < 0.0 ? -W->o->reflectance * d : 0.0;
    (*solved)++;
    return pc->slot;
}

/* After line j: the states of pieces whose last line it was go back to the pool. */
static int retire_states(wh_t *W, long j)
{
    size_t keep = 0;
    for (size_t k = 0; k < W->nlive; k++) {
        uint32_t slot = W->live[k];
        wh_piece_t *pc = &W->piece[W->state[slot].piece];
        if (pc->jlast > j) {
            W->live[keep++] = slot;
            continue;
        }
        pc->slot = WH_NO_SLOT;
        if (pl_grow((void **)&W->freeslot, &W->free_cap, W->nfree + 1, sizeof *W->freeslot))
            return PL_ERR_NOMEM;
        W->freeslot[W->nfree++] = slot;
    }
    W->nlive = keep;
    return PL_OK;
}

static int cmp_seg(const void *a, const void *b)
{
    const wh_seg_t *x = a, *y = b;
    if (x->key != y->key)
        return x->key > y->key ? -1 : 1; /* far first */
    return x->order < y->order ? -1 : x->order > y->order ? 1 : 0;
}

static int seg_push(wh_t *W, uint32_t ls, uint32_t rs, int front)
{
    const wh_state_t *l = &W->state[ls], *r = &W->state[rs];
    if (!(r->x > l->x))
        return PL_OK;
    if (pl_grow((void **)&W->seg, &W->seg_cap, W->nseg + 1, sizeof *W->seg))
        return PL_ERR_NOMEM;
    wh_seg_t *s = &W->seg[W->nseg];
    s->xl = l->x;
    s->xr = r->x;
    s->zl = l->z;
    s->zr = r->z;
    s->il = l->in[front];
    s->ir = r->in[front];
    for (int a = 0; a < 3; a++) {
        s->nl[a] = front ? l->n[a] : -l->n[a];
        s->nr[a] = front ? r->n[a] : -r->n[a];
    }
    s->key = 0.5 * (l->z + r->z);
    s->order = (uint32_t)W->nseg;
    W->nseg++;
    return PL_OK;
}

static void draw_seg(wh_t *W, const wh_seg_t *s, double yc)
{
    double a = ceil(s->xl - 0.5), b = ceil(s->xr - 0.5) - 1.0;
    if (a < 0.0)
        a = 0.0;
    if (b > W->w - 1)
        b = W->w - 1;
    if (!(a <= b))
        return;
    double inv = 1.0 / (s->xr - s->xl);
    for (long i = (long)a; i <= (long)b; i++) {
        double f = ((double)i + 0.5 - s->xl) * inv, z = s->zl + f * (s->zr - s->zl);
        W->st->span_pixels++;
        if (!(z < W->zline[i]))
            continue;
        W->st->pixels_written++;
        W->zline[i] = z;
        W->mline[i] = 1;
        if (W->perpix) {
            vec3 n = v3(s->nl[0] + f * (s->nr[0] - s->nl[0]), s->nl[1] + f * (s->nr[1] - s->nl[1]),
                        s->nl[2] + f * (s->nr[2] - s->nl[2]));
            vec3 pw = unproject(W->cam, (double)i + 0.5, yc, z);
            W->iline[i] = shade_eval(&W->sp, n, W->cam->light_dir, v3_sub(W->cam->v.eye, pw));
        } else {
            W->iline[i] = s->il + f * (s->ir - s->il);
        }
    }
}

static int scan(wh_t *W, framebuffer_t *fb)
{
    ysort_t ys;
    if (ysort_init(&ys, W->h))
        return PL_ERR_NOMEM;
    int rc = PL_OK;
    for (size_t c = 0; c < W->ncell && rc == PL_OK; c++)
        if (W->cell[c].j0 <= W->cell[c].j1)
            rc = ysort_push(&ys, (int)W->cell[c].j0, (int32_t)c);
    int step = W->h / 100 > 0 ? W->h / 100 : 1;
    double xs[64];
    uint32_t cr[64];
    for (long j = 0; j < W->h && rc == PL_OK; j++) {
        double yc = (double)j + 0.5;
        for (int32_t id; (id = ysort_pop(&ys, (int)j)) >= 0;) {
            if ((rc = pl_grow((void **)&W->act, &W->act_cap, W->nact + 1, sizeof *W->act)))
                break;
            W->act[W->nact++] = (uint32_t)id;
        }
        W->nseg = 0;
        uint64_t solved = 0;
        size_t keep = 0;
        for (size_t a = 0; a < W->nact && rc == PL_OK; a++) {
            const wh_cell_t *cl = &W->cell[W->act[a]];
            if (cl->j1 < j)
                continue; /* retired */
            W->act[keep++] = W->act[a];
            int nc = 0;
            for (uint32_t r = cl->first; r < cl->first + cl->count; r++) {
                const wh_piece_t *pc = &W->piece[W->ref[r]];
                if (!(pc->ylo <= yc && yc < pc->yhi) || nc == 64)
                    continue;
                if ((cr[nc] = crossing(W, W->ref[r], j, yc, &solved)) == WH_NO_SLOT) {
                    rc = PL_ERR_NOMEM;
                    break;
                }
                xs[nc] = W->state[cr[nc]].x;
                /* Insertion into x order (a cell has only a few crossings). */
                for (int k = nc; k > 0 && xs[k] < xs[k - 1]; k--) {
                    double tx = xs[k];
                    xs[k] = xs[k - 1];
                    xs[k - 1] = tx;
                    uint32_t tp = cr[k];
                    cr[k] = cr[k - 1];
                    cr[k - 1] = tp;
                }
                nc++;
            }
            for (int k = 0; k + 1 < nc && rc == PL_OK; k += 2)
                rc = seg_push(W, cr[k], cr[k + 1], cl->front);
        }
        W->nact = keep;
        if (rc)
            break;
        if (solved > W->st->peak_active)
            W->st->peak_active = solved;
        if (W->nseg > W->peak_seg)
            W->peak_seg = W->nseg;
        /* The depth-ordered segment list, far first, into the scan-line z-buffer. */
        if (W->nseg > 1)
            qsort(W->seg, W->nseg, sizeof *W->seg, cmp_seg);
        for (int i = 0; i < W->w; i++) {
            W->zline[i] = INFINITY;
            W->mline[i] = 0;
        }
        for (size_t s = 0; s < W->nseg; s++)
            draw_seg(W, &W->seg[s], yc);
        for (int i = 0; i < W->w; i++) {
            if (!W->mline[i])
                continue;
            size_t k = (size_t)j * (size_t)W->w + (size_t)i;
            double in = W->iline[i];
            nm_put_rgb(&fb->rgb[3 * k], in, W->o->colour);
            fb->depth[k] = (float)W->zline[i];
            fb->mask[k] = 1;
        }
        if ((rc = retire_states(W, j)))
            break;
        if (W->o->progress && ((j + 1) % step == 0 || j + 1 == W->h))
            W->o->progress(W->o->progress_ctx, (int)j + 1, W->h);
    }
    ysort_free(&ys);
    return rc;
}

static void wh_free(wh_t *W)
{
    free(W->edge);
    free(W->path);
    free(W->epf);
    free(W->epn);
    free(W->piece);
    free(W->state);
    free(W->live);
    free(W->freeslot);
    free(W->ref);
    free(W->cell);
    free(W->bp);
    free(W->side);
    free(W->cside);
    free(W->act);
    free(W->seg);
    free(W->zline);
    free(W->iline);
    free(W->mline);
}

static int wh_render(const screen_scene_t *ss, const camera_t *cam, const render_opts_t *o, framebuffer_t *fb,
                     engine_stats_t *st, pl_diag_t *d)
{
    struct timespec t0;
    int lim_rc = engine_render_begin(ss, o, fb, st, &t0, d);
    if (lim_rc)
        return lim_rc;
    if (o->visibility != VIS_ZBUFFER || o->alpha != 1.0 || o->aa != 1 || o->cull_backfaces)
        return pl_diag_set(d, PL_ERR_USAGE, NULL, 0,
                           "whitted engine: --visibility, --alpha, --aa and --cull-backfaces are not supported "
                           "(z-buffer, opaque, one sample, no culling only)");
    fb_clear(fb);
    wh_t W;
    memset(&W, 0, sizeof W);
    W.ss = ss;
    W.cam = cam;
    W.o = o;
    W.st = st;
    W.w = fb->width;
    W.h = fb->height;
    W.perpix = o->shading == SHADE_PHONG || o->shading == SHADE_BLINN;
    W.sp = render_opts_shade_params(o);
    int rc = PL_OK;
    size_t wsz = (size_t)W.w;
    W.zline = malloc(wsz * sizeof *W.zline);
    W.iline = malloc(wsz * sizeof *W.iline);
    W.mline = malloc(wsz);
    if (!W.zline || !W.iline || !W.mline)
        rc = PL_ERR_NOMEM;
    for (size_t k = 0; k < ss->count && rc == PL_OK; k++)
        rc = build_patch(&W, &ss->patches[k]);
    if (rc == PL_OK)
        rc = scan(&W, fb);
    if (rc) {
        wh_free(&W);
        int over = W.over;
        return over ? pl_diag_set(d, rc, NULL, 0,
                                  "whitted engine: the scene needs more than %u edges, %u pieces or %u cells "
                                  "(%zu patches); raise --tolerance",
                                  (unsigned)WH_MAX_EDGES, (unsigned)WH_MAX_PIECES, (unsigned)WH_MAX_CELLS, ss->count)
                    : pl_diag_set(d, rc, NULL, 0, "whitted engine: out of memory");
    }
    st->polygons = W.ncell;
    st->newton_iters = W.cnt.newton_iters;
    st->newton_failures = W.cnt.newton_failures;
    st->fallbacks = W.cnt.fallbacks;
    size_t store = W.nedge * (sizeof *W.edge + sizeof *W.epf + sizeof *W.epn) + W.npiece * sizeof *W.piece +
                   W.nref * sizeof *W.ref + W.ncell * sizeof *W.cell;
    st->peak_bytes = store + W.act_cap * sizeof *W.act + W.peak_seg * sizeof *W.seg +
                     W.nstate * sizeof *W.state + (W.live_cap + W.free_cap) * sizeof *W.live +
                     wsz * (sizeof *W.zline + sizeof *W.iline + 1);
    st->words_per_element = W.nedge ? (store + 4 * W.nedge - 1) / (4 * W.nedge) : 0;
    st->covered_pixels = fb_covered(fb);
    wh_free(&W);
    engine_render_time(st, &t0);
    return PL_OK;
}

/* Plots piece pc's curve into fb in colour rgb, about four samples a pixel. */
static void plot_piece(const wh_t *W, const wh_piece_t *pc, const uint8_t rgb[3], framebuffer_t *fb)
{
    const wh_edge_t *e = &W->edge[pc->edge];
    double len = 0.0, px = wh_cubic_eval(e->p[0], pc->t0), py = wh_cubic_eval(e->p[1], pc->t0);
    for (int k = 1; k <= 8; k++) {
        double t = pc->t0 + (pc->t1 - pc->t0) * k / 8.0, x = wh_cubic_eval(e->p[0], t), y = wh_cubic_eval(e->p[1], t);
        len += hypot(x - px, y - py);
        px = x;
        py = y;
    }
    double n = ceil(4.0 * fmin(len, 4.0 * (fb->width + fb->height))) + 1.0;
    for (double k = 0.0; k <= n; k += 1.0) {
        double t = pc->t0 + (pc->t1 - pc->t0) * k / n;
        double x = floor(wh_cubic_eval(e->p[0], t)), y = floor(wh_cubic_eval(e->p[1], t));
        if (!(x >= 0.0 && y >= 0.0 && x < fb->width && y < fb->height))
            continue;
        size_t q = (size_t)y * (size_t)fb->width + (size_t)x;
        memcpy(fb->rgb + 3 * q, rgb, 3);
    }
}

int wh_edge_overlay(const screen_scene_t *ss, const camera_t *cam, const render_opts_t *o, framebuffer_t *fb)
{
    engine_stats_t st;
    memset(&st, 0, sizeof st);
    wh_t W;
    memset(&W, 0, sizeof W);
    W.ss = ss;
    W.cam = cam;
    W.o = o;
    W.st = &st;
    W.w = fb->width;
    W.h = fb->height;
    int rc = PL_OK;
    for (size_t k = 0; k < ss->count && rc == PL_OK; k++)
        rc = build_patch(&W, &ss->patches[k]);
    static const uint8_t boundary[3] = {255, 255, 255}, interior[3] = {70, 110, 255}, sil[3] = {255, 40, 40};
    /* Interior first, so that boundaries and silhouettes stay on top. */
    for (int pass = 0; pass < 3 && rc == PL_OK; pass++)
        for (size_t k = 0; k < W.npiece; k++) {
            const wh_path_t *pa = &W.path[W.piece[k].edge];
            int kind = pa->kind == 2 ? 2 : pa->c == 0.0 || pa->c == 1.0 ? 1 : 0;
            if (kind == pass)
                plot_piece(&W, &W.piece[k], kind == 2 ? sil : kind == 1 ? boundary : interior, fb);
        }
    wh_free(&W);
    return rc;
}

const engine_t engine_whitted = {
    .name = "whitted",
    .summary = "Whitted's algorithm (paper sec. 4): cubic edges, Newton scan-line intersection",
    .caps = 0,
    .render = wh_render,
};
