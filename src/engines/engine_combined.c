/* engine_combined.c - the algorithm the paper proposes in its summary (CACM
 * 1980, sec. 6): Lane-Carpenter in structure, with Whitted's curved-edge
 * surface pieces as the active elements and Blinn-style procedural inactive
 * elements. docs/engine-combined.md gives the design and what the paper leaves
 * open.
 *
 *  1. Y-sort: one procedural record per screen-space patch (its index and the
 *     box [0,1]^2) into the bucket of the first scan line its control hull
 *     reaches (ysort.c).
 *  2. On each scan line y = j + 0.5 each record of bucket j is expanded: its
 *     control points are derived from the source patch (comb_expand). A piece
 *     that no longer reaches the line goes back to the store as a record. A
 *     piece whose projection does not fold (comb_jacobian_sign) and whose
 *     depth is within the tolerance of a plane (comb_plane_dev) becomes an
 *     active curved-edge piece. A folded piece that is flat in Lane-Carpenter's
 *     sense (within the tolerance of its corners' bilinear quad) becomes an
 *     active hull piece (a sub-tolerance piece on a silhouette). Any other piece
 *     is split at 1/2 into two records.
 *  3. Active curved pieces: each boundary curve is cut where y' = 0 into
 *     monotone segments; on each line each segment's crossing is solved in its
 *     own parameter (Newton from the last line's solution, bisection as the
 *     fallback). x and zs come from the curve, the normal from the source
 *     patch at the crossing's parameters. Crossings are sorted in x and the
 *     spans filled by the nonzero winding rule; zs and the intensity (or the
 *     normal, for phong and blinn) are linear along the span.
 *  4. A scanline z-buffer; the finished line goes to the frame.
 */
#include "engine_combined.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "bezier.h"
#include "grow.h"
#include "lc_loop.h"
#include "numerics.h"
#include "engine_float.h"
#include "ysort.h"

#define COMB_MAX_SEG 12 /* 4 curves, each at most 3 monotone segments */
#define COMB_SIL_TOL 0.5 /* pixels: the largest tolerance of a folded (silhouette) piece */
#define COMB_CONE_RAD_PER_PX 0.2 /* the normal cone's half-angle limit per pixel of tolerance */
#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* Words of the records as a hardware store would pack them (32-bit fields):
 * inactive: src, u0, v0, ul|vl|depth, and the store's link = 5. Active curved:
 * the 12 distinct boundary control points (x, y, z) = 36, the procedural
 * source record (4: shading reads the source patch), the last scan line (1),
 * and per monotone segment: ta, tb, the last t, curve|winding|j0|j1 packed (4).
 * Active hull: the 16 control points (48), the record (4), the last line and
 * the intensity (2). */
#define COMB_WORDS_INACTIVE 5u
#define COMB_WORDS_CURVED(nseg) (36u + 4u + 1u + 4u * (unsigned)(nseg))
#define COMB_WORDS_HULL (48u + 4u + 2u)

typedef struct comb_item {
    comb_rec_t r;
    uint8_t depth;
} comb_item_t;

typedef struct comb_seg {
    uint8_t curve;   /* boundary curve 0..3 */
    int8_t wind;     /* +1 y grows along the curve, -1 it falls */
    double ta, tb;   /* the monotone parameter range on the curve */
    double t;        /* the last solution (the next line's guess) */
    long j0, j1;     /* first and last scan line crossed */
} comb_seg_t;

typedef struct comb_act {
    comb_rec_t r;
    int hull;            /* 1: a folded sub-tolerance piece, filled by its control hull */
    vec3 s[4][4];        /* hull: the control points; curved: only the boundary rows are read */
    double inten;        /* hull: the mean of the corner intensities */
    vec3 nrm;            /* hull, per-pixel shading: the mean unit corner normal */
    int nseg;
    comb_seg_t seg[COMB_MAX_SEG];
    long jlast;
    unsigned words;
} comb_act_t;

typedef struct comb {
    const screen_scene_t *ss;
    const camera_t *cam;
    const render_opts_t *o;
    engine_stats_t *st;
    lc_lines_t lc;          /* store, work stack, free ids, scanline z-buffer (lc_loop.h) */
    comb_item_t *pool;
    size_t pool_n, pool_cap;
    comb_act_t *act;
    size_t act_n, act_cap;
    int perpix;
    shade_params_t sp;
    comb_solve_stats_t cs;
    long jcur;              /* the scan line being converted */
    /* the working store now: records alive (store + work stack), active pieces */
    uint64_t live_items, act_words;
    uint64_t peak_elems, peak_words;
} comb_t;

/* ---- the parts the tests see ---- */

/* One half of a de Casteljau split at 1/2 of the 4 values p[0], p[st], p[2 st],
 * p[3 st], in place: the same operations as bz_split_curve, so bit for bit its
 * result, without computing the other half. */
static void half_curve(double *p, int st, int hi)
{
    double p0 = p[0], p1 = p[st], p2 = p[2 * st], p3 = p[3 * st];
    double q1 = (p0 + p1) * 0.5, r2 = (p2 + p3) * 0.5, m = (p1 + p2) * 0.25;
    double q2 = q1 * 0.5 + m, r1 = m + r2 * 0.5, q3 = (q2 + r1) * 0.5;
    if (hi) {
        p[0] = q3;
        p[st] = r1;
        p[2 * st] = r2;
    } else {
        p[st] = q1;
        p[2 * st] = q2;
        p[3 * st] = q3;
    }
}

void comb_expand(const vec3 g[4][4], const comb_rec_t *r, vec3 out[4][4])
{
    double a[3][4][4]; /* coordinate, i, j */
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            a[0][i][j] = g[i][j].x;
            a[1][i][j] = g[i][j].y;
            a[2][i][j] = g[i][j].z;
        }
    for (int k = r->ul - 1; k >= 0; k--) {
        int hi = (int)((r->u0 >> k) & 1u);
        for (int c = 0; c < 3; c++)
            for (int j = 0; j < 4; j++)
                half_curve(&a[c][0][j], 4, hi); /* along i */
    }
    for (int k = r->vl - 1; k >= 0; k--) {
        int hi = (int)((r->v0 >> k) & 1u);
        for (int c = 0; c < 3; c++)
            for (int i = 0; i < 4; i++)
                half_curve(&a[c][i][0], 1, hi); /* along j */
    }
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            out[i][j] = v3(a[0][i][j], a[1][i][j], a[2][i][j]);
}

static const double binom[6][6] = {
    {1, 0, 0, 0, 0, 0}, {1, 1, 0, 0, 0, 0}, {1, 2, 1, 0, 0, 0},
    {1, 3, 3, 1, 0, 0}, {1, 4, 6, 4, 1, 0}, {1, 5, 10, 10, 5, 1},
};

void comb_jacobian(const vec3 s[4][4], double j[6][6])
{
    /* x_u, y_u: degree (2, 3), coefficient [i][jj] = 3 (p[i+1][jj] - p[i][jj]);
     * x_v, y_v: degree (3, 2). A product of Bernstein polynomials of degrees m
     * and n has degree m + n and coefficients
     * h_k = sum_{a+b=k} C(m,a) C(n,b) / C(m+n,k) f_a g_b, per direction. */
    double xu[3][4], yu[3][4], xv[4][3], yv[4][3];
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 4; b++) {
            xu[a][b] = 3.0 * (s[a + 1][b].x - s[a][b].x);
            yu[a][b] = 3.0 * (s[a + 1][b].y - s[a][b].y);
            xv[b][a] = 3.0 * (s[b][a + 1].x - s[b][a].x);
            yv[b][a] = 3.0 * (s[b][a + 1].y - s[b][a].y);
        }
    memset(j, 0, sizeof(double[6][6]));
    for (int i1 = 0; i1 < 3; i1++)
        for (int j1 = 0; j1 < 4; j1++)
            for (int i2 = 0; i2 < 4; i2++)
                for (int j2 = 0; j2 < 3; j2++) {
                    /* x_u (deg 2 in u, 3 in v) times y_v (deg 3 in u, 2 in v), and
                     * x_v (3, 2) times y_u (2, 3) at the mirrored indices. */
                    int k = i1 + i2, l = j1 + j2;
                    double wu = binom[2][i1] * binom[3][i2] / binom[5][k];
                    double wv = binom[3][j1] * binom[2][j2] / binom[5][l];
                    j[k][l] += wu * wv * xu[i1][j1] * yv[i2][j2];
                    j[k][l] -= wu * wv * yu[i1][j1] * xv[i2][j2];
                }
}

int comb_jacobian_sign(const vec3 s[4][4])
{
    double j[6][6], mx = 0.0, mn = INFINITY;
    int pos = 0, neg = 0;
    comb_jacobian(s, j);
    for (int a = 0; a < 6; a++)
        for (int b = 0; b < 6; b++) {
            mx = fmax(mx, fabs(j[a][b]));
            mn = fmin(mn, fabs(j[a][b]));
            pos += j[a][b] > 0.0;
            neg += j[a][b] < 0.0;
        }
    if (!(mx > 0.0) || !isfinite(mx) || !(mn > 1e-9 * mx))
        return 0;
    return pos == 36 ? 1 : neg == 36 ? -1 : 0;
}

int comb_plane_dev(const vec3 s[4][4], double *dev)
{
    double mx = 0.0, my = 0.0, mz = 0.0;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            mx += s[i][j].x;
            my += s[i][j].y;
            mz += s[i][j].z;
        }
    mx /= 16.0;
    my /= 16.0;
    mz /= 16.0;
    double sxx = 0, sxy = 0, syy = 0, sxz = 0, syz = 0;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            double x = s[i][j].x - mx, y = s[i][j].y - my, z = s[i][j].z - mz;
            sxx += x * x;
            sxy += x * y;
            syy += y * y;
            sxz += x * z;
            syz += y * z;
        }
    double det = sxx * syy - sxy * sxy, tr = sxx + syy;
    *dev = INFINITY;
    if (!(tr > 0.0) || !(det > 1e-12 * tr * tr))
        return -1;
    double a = (sxz * syy - syz * sxy) / det, b = (syz * sxx - sxz * sxy) / det;
    double d = 0.0;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            d = fmax(d, fabs(s[i][j].z - (mz + a * (s[i][j].x - mx) + b * (s[i][j].y - my))));
    *dev = d;
    return isfinite(d) ? 0 : -1;
}

double comb_normal_cone(const vec3 w[4][4])
{
    /* N = w_u x w_v has degree (5, 5); its Bernstein coefficients by the same
     * product rule as comb_jacobian, per component. */
    vec3 nc[6][6];
    memset(nc, 0, sizeof nc);
    for (int i1 = 0; i1 < 3; i1++)
        for (int j1 = 0; j1 < 4; j1++) {
            vec3 a = v3_scale(v3_sub(w[i1 + 1][j1], w[i1][j1]), 3.0);
            for (int i2 = 0; i2 < 4; i2++)
                for (int j2 = 0; j2 < 3; j2++) {
                    int k = i1 + i2, l = j1 + j2;
                    double wt = binom[2][i1] * binom[3][i2] / binom[5][k] * binom[3][j1] * binom[2][j2] / binom[5][l];
                    vec3 b = v3_scale(v3_sub(w[i2][j2 + 1], w[i2][j2]), 3.0);
                    nc[k][l] = v3_add(nc[k][l], v3_scale(v3_cross(a, b), wt));
                }
        }
    /* The axis: the sum of the unit coefficients; coefficients that vanish
     * (a pole) carry no direction and are skipped. */
    double mx = 0.0;
    for (int a = 0; a < 6; a++)
        for (int b = 0; b < 6; b++)
            mx = fmax(mx, v3_len(nc[a][b]));
    if (!(mx > 0.0) || !isfinite(mx))
        return -1.0;
    vec3 m = v3(0, 0, 0);
    for (int a = 0; a < 6; a++)
        for (int b = 0; b < 6; b++) {
            double l = v3_len(nc[a][b]);
            if (l > 1e-9 * mx)
                m = v3_add(m, v3_scale(nc[a][b], 1.0 / l));
        }
    double ml = v3_len(m), c = 1.0;
    if (!(ml > 0.0))
        return -1.0;
    for (int a = 0; a < 6; a++)
        for (int b = 0; b < 6; b++) {
            double l = v3_len(nc[a][b]);
            if (l > 1e-9 * mx)
                c = fmin(c, v3_dot(nc[a][b], m) / (l * ml));
        }
    return c;
}

int comb_monotone_cuts(const double y[4], double t[4])
{
    /* y'(t) / 3 = A t^2 + B t + C with d0, d1, d2 the control differences. */
    double d0 = y[1] - y[0], d1 = y[2] - y[1], d2 = y[3] - y[2];
    double A = d0 - 2.0 * d1 + d2, B = 2.0 * (d1 - d0), C = d0;
    double r[2];
    int nr = nm_quad_roots(A, B, C, 1e-12 * (fabs(d0) + fabs(d1) + fabs(d2)), r);
    int n = 0;
    t[n++] = 0.0;
    for (int k = 0; k < nr; k++)
        if (r[k] > 1e-12 && r[k] < 1.0 - 1e-12 && r[k] > t[n - 1])
            t[n++] = r[k];
    t[n++] = 1.0;
    return n;
}

static double curve_d(const double p[4], double t)
{
    double s = 1.0 - t;
    return 3.0 * ((p[1] - p[0]) * s * s + 2.0 * (p[2] - p[1]) * s * t + (p[3] - p[2]) * t * t);
}

double comb_solve_y(const double y[4], double ta, double tb, double yc, double t0, comb_solve_stats_t *cs)
{
    const double eps = 1e-9;
    double t = t0 < ta ? ta : t0 > tb ? tb : t0;
    for (int it = 0; it < 8; it++) {
        double f = bz_eval_curve(y, t) - yc;
        if (fabs(f) <= eps)
            return t;
        double fd = curve_d(y, t);
        cs->newton_iters++;
        if (!(fabs(fd) > 0.0))
            break;
        t -= f / fd;
        if (!(t >= ta && t <= tb))
            break;
    }
    if (fabs(bz_eval_curve(y, t) - yc) <= eps && t >= ta && t <= tb)
        return t;
    cs->newton_failures++;
    cs->fallbacks++;
    /* Bisection: y is monotone on [ta, tb] and yc lies between its ends. */
    return nm_bisect(bz_eval_curve, y, yc, ta, tb, eps, 1e-15, 200);
}

/* ---- the store ---- */


/* The working store's size in packed 32-bit words (COMB_WORDS_*): the
 * records alive (in the store or on the work stack) and the active pieces.
 * stats.peak_bytes is 4 x its peak; this C model's own structs are larger
 * (doubles, fixed segment arrays: docs/engine-combined.md). */
static void account(comb_t *C)
{
    uint64_t words = C->live_items * COMB_WORDS_INACTIVE + C->act_words;
    if (words > C->peak_words) {
        C->peak_words = words;
        C->peak_elems = C->live_items + C->act_n;
    }
}

static int32_t item_new(comb_t *C)
{
    int32_t id = lc_id_new(&C->lc, (void **)&C->pool, &C->pool_n, &C->pool_cap, sizeof *C->pool);
    if (id < 0)
        return -1;
    C->live_items++;
    account(C);
    return id;
}

static int item_free(comb_t *C, int32_t id)
{
    if (lc_id_free(&C->lc, id))
        return PL_ERR_NOMEM;
    C->live_items--;
    return PL_OK;
}

static void grid_bounds(const vec3 s[4][4], double *x0, double *x1, double *y0, double *y1)
{
    double a = INFINITY, b = -INFINITY, c = INFINITY, d = -INFINITY;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            a = fmin(a, s[i][j].x);
            b = fmax(b, s[i][j].x);
            c = fmin(c, s[i][j].y);
            d = fmax(d, s[i][j].y);
        }
    *x0 = a;
    *x1 = b;
    *y0 = c;
    *y1 = d;
}

/* ---- shading from the source patch ---- */

/* Boundary curve k of a grid in polygon order (0,0) -> (3,0) -> (3,3) -> (0,3):
 * control point m of curve k, and its local parameters at t. */
static vec3 bcurve_pt(const vec3 s[4][4], int k, int m)
{
    switch (k) {
    case 0: return s[m][0];
    case 1: return s[3][m];
    case 2: return s[3 - m][3];
    default: return s[0][3 - m];
    }
}

static void bcurve_uv(int k, double t, double *u, double *v)
{
    switch (k) {
    case 0: *u = t; *v = 0.0; break;
    case 1: *u = 1.0; *v = t; break;
    case 2: *u = 1.0 - t; *v = 1.0; break;
    default: *u = 0.0; *v = 1.0 - t; break;
    }
}

/* The world normal and point of the source patch at the piece's local (u, v);
 * at a pole (a collapsed edge: the normal vanishes) the parameters are moved
 * towards the piece's centre until it does not. */
static vec3 src_normal(const comb_t *C, const comb_rec_t *r, double u, double v, vec3 *p)
{
    const vec3(*w)[4] = (const vec3(*)[4])C->ss->patches[r->src].w;
    double su = ldexp(1.0, -r->ul), sv = ldexp(1.0, -r->vl);
    static const double nudge[4] = {0.0, 1e-6, 1e-4, 1e-2};
    vec3 n = v3(0, 0, 0);
    for (int k = 0; k < 4; k++) {
        double lu = u + (0.5 - u) * nudge[k] * 2.0, lv = v + (0.5 - v) * nudge[k] * 2.0;
        double U = ((double)r->u0 + lu) * su, V = ((double)r->v0 + lv) * sv;
        vec3 du, dv;
        bz_deriv_grid(w, U, V, &du, &dv);
        n = v3_cross(du, dv);
        if (k == 0)
            *p = bz_eval_grid(w, U, V);
        double sc = v3_len(du) * v3_len(dv);
        if (v3_len(n) > 1e-9 * sc && sc > 0.0)
            return n;
    }
    return n;
}

/* Unit normal oriented towards the eye (0 stays 0). */
static vec3 eye_unit(const camera_t *cam, vec3 n, vec3 p)
{
    double len = v3_len(n);
    if (!(len > 0.0) || !isfinite(len))
        return v3(0, 0, 0);
    n = v3_scale(n, 1.0 / len);
    return v3_dot(n, v3_sub(cam->v.eye, p)) < 0.0 ? v3_scale(n, -1.0) : n;
}

/* ---- activation ---- */

/* Reports an accepted piece to o->on_piece (its corners are points of the
 * surface, exact), in the object-space patch's parameters: the screen patch's
 * box refined by the record's. Skipped when that box needs more than 32 bits. */
static void report_piece(const comb_t *C, const comb_rec_t *r, const vec3 s[4][4])
{
    if (!C->o->on_piece)
        return;
    const spatch_t *src = &C->ss->patches[r->src];
    if ((int)src->ul + r->ul > 32 || (int)src->vl + r->vl > 32)
        return;
    piece_rec_t pr;
    memset(&pr, 0, sizeof pr);
    pr.pid = src->pid;
    pr.u0 = (uint32_t)(((uint64_t)src->u0 << r->ul) | r->u0);
    pr.v0 = (uint32_t)(((uint64_t)src->v0 << r->vl) | r->v0);
    pr.ul = (uint8_t)(src->ul + r->ul);
    pr.vl = (uint8_t)(src->vl + r->vl);
    static const int ci[4] = {0, 3, 3, 0}, cj[4] = {0, 0, 3, 3};
    for (int k = 0; k < 4; k++) {
        pr.x[k] = s[ci[k]][cj[k]].x;
        pr.y[k] = s[ci[k]][cj[k]].y;
        pr.z[k] = s[ci[k]][cj[k]].z;
    }
    C->o->on_piece(C->o->piece_ctx, &pr);
}

static int activate(comb_t *C, const comb_item_t *it, const vec3 s[4][4], int hull, long j)
{
    report_piece(C, &it->r, s);
    if (pl_grow((void **)&C->act, &C->act_cap, C->act_n + 1, sizeof *C->act))
        return PL_ERR_NOMEM;
    comb_act_t *A = &C->act[C->act_n];
    memset(A, 0, sizeof *A);
    A->r = it->r;
    A->hull = hull;
    memcpy(A->s, s, sizeof A->s);
    A->jlast = -1;
    if (hull) {
        double x0, x1, y0, y1, in = 0.0;
        vec3 nsum = v3(0, 0, 0);
        grid_bounds(s, &x0, &x1, &y0, &y1);
        A->jlast = (long)ceil(y1 - 0.5) - 1;
        for (int k = 0; k < 4; k++) {
            vec3 p;
            double u, v;
            bcurve_uv(k, 0.0, &u, &v);
            vec3 n = src_normal(C, &it->r, u, v, &p);
            in += shade_lambert(C->cam, C->o, n, p);
            nsum = v3_add(nsum, eye_unit(C->cam, n, p));
        }
        A->inten = in * 0.25;
        A->nrm = v3_scale(nsum, 0.25);
        A->words = COMB_WORDS_HULL;
    } else {
        for (int k = 0; k < 4; k++) {
            double y[4], cut[4];
            for (int m = 0; m < 4; m++)
                y[m] = bcurve_pt(s, k, m).y;
            int nc = comb_monotone_cuts(y, cut);
            for (int c = 0; c + 1 < nc; c++) {
                double ya = bz_eval_curve(y, cut[c]), yb = bz_eval_curve(y, cut[c + 1]);
                if (ya == yb)
                    continue; /* crosses no sample line under the half-open rule */
                double ymin = fmin(ya, yb), ymax = fmax(ya, yb);
                long j0 = ysort_line_of(ymin), j1 = (long)ceil(ymax - 0.5) - 1; /* centres in [ymin, ymax) */
                if (j0 < j)
                    j0 = j;
                if (j1 > C->lc.h - 1)
                    j1 = C->lc.h - 1;
                if (j1 < j0)
                    continue;
                comb_seg_t *S = &A->seg[A->nseg++];
                S->curve = (uint8_t)k;
                S->wind = (int8_t)(yb > ya ? 1 : -1);
                S->ta = cut[c];
                S->tb = cut[c + 1];
                /* The first guess: linear in y between the ends. */
                double yc = (double)j0 + 0.5;
                S->t = S->ta + (S->tb - S->ta) * (yc - ya) / (yb - ya);
                S->j0 = j0;
                S->j1 = j1;
                if (j1 > A->jlast)
                    A->jlast = j1;
                C->st->edges++;
            }
        }
        A->words = COMB_WORDS_CURVED(A->nseg);
        if (A->nseg < 2)
            return PL_OK; /* between sample lines: nothing to draw */
    }
    if (A->jlast < j)
        return PL_OK;
    C->act_n++;
    C->act_words += A->words;
    C->st->polygons++;
    account(C);
    return PL_OK;
}

/* The direction to split a piece that is not ready: across the fold, or the
 * direction whose curves bend more in depth away from the fitted plane. */
static int split_dir(const vec3 s[4][4], int folded)
{
    double du = 0.0, dv = 0.0;
    for (int a = 0; a < 4; a++)
        for (int k = 1; k < 3; k++) {
            if (folded) {
                du += hypot(s[k + 1][a].x - s[k][a].x, s[k + 1][a].y - s[k][a].y);
                dv += hypot(s[a][k + 1].x - s[a][k].x, s[a][k + 1].y - s[a][k].y);
            } else {
                double t = k / 3.0;
                du = fmax(du, fabs(s[k][a].z - ((1 - t) * s[0][a].z + t * s[3][a].z)));
                dv = fmax(dv, fabs(s[a][k].z - ((1 - t) * s[a][0].z + t * s[a][3].z)));
            }
        }
    if (folded) {
        for (int a = 0; a < 4; a++) {
            du += hypot(s[1][a].x - s[0][a].x, s[1][a].y - s[0][a].y);
            dv += hypot(s[a][1].x - s[a][0].x, s[a][1].y - s[a][0].y);
        }
    }
    return du >= dv ? 0 : 1;
}

/* Step 2 for one record popped on line j. */
static int process_item(comb_t *C, int32_t id, long j)
{
    double yc = (double)j + 0.5;
    comb_item_t it = C->pool[id];
    const spatch_t *src = &C->ss->patches[it.r.src];
    spatch_t pc;
    comb_expand((const vec3(*)[4])src->s, &it.r, pc.s);
    double x0, x1, y0, y1;
    grid_bounds((const vec3(*)[4])pc.s, &x0, &x1, &y0, &y1);
    if (x1 < 0.5 || x0 > C->lc.w - 0.5 || y1 < yc || y0 > C->lc.h - 0.5) {
        C->st->culled_pieces++;
        return item_free(C, id);
    }
    if (y0 > yc) {
        C->st->rebucketed++;
        return ysort_push(&C->lc.ys, (int)ysort_line_of(y0), id);
    }
    if (C->o->cull_backfaces && lcf_backfacing(&pc)) {
        C->st->backface_culled++;
        return item_free(C, id);
    }
    double tol = C->o->flat_tol, ztol = tol * src->zscale, dev;
    /* The boxes are 32-bit: depth (= ul + vl) stays below 31 whatever max_depth says. */
    int capped = it.depth >= (C->o->max_depth < 30 ? C->o->max_depth : 30);
    int sign = comb_jacobian_sign((const vec3(*)[4])pc.s);
    int planar = comb_plane_dev((const vec3(*)[4])pc.s, &dev) == 0 && dev <= ztol;
    if (sign && planar) {
        /* Gouraud across the piece: its normals within COMB_CONE_RAD_PER_PX x
         * tol of one axis (docs/engine-combined.md). */
        vec3 w[4][4];
        comb_expand((const vec3(*)[4])src->w, &it.r, w);
        double lim = COMB_CONE_RAD_PER_PX * tol;
        planar = lim >= M_PI || comb_normal_cone((const vec3(*)[4])w) >= cos(lim);
    }
    int dir = 0;
    pc.zscale = src->zscale;
    /* A folded piece is drawn by its hull, so its own tolerance is never above
     * COMB_SIL_TOL: the silhouette stays within half a pixel whatever the
     * tolerance of the interior (docs/engine-combined.md). */
    int lcflat = !(sign && planar) && lcf_flat(&pc, sign ? tol : fmin(tol, COMB_SIL_TOL), ztol, &dir);
    if ((sign && (planar || lcflat)) || (!sign && (lcflat || capped)) || capped) {
        int hull = sign == 0;
        C->st->flat_pieces++;
        C->st->depth_capped += (uint64_t)capped;
        C->st->silhouette_defaults += (uint64_t)hull;
        /* The record becomes the active piece: freed first, so the store is
         * never counted with both. */
        int rc = item_free(C, id);
        return rc ? rc : activate(C, &it, (const vec3(*)[4])pc.s, hull, j);
    }
    dir = split_dir((const vec3(*)[4])pc.s, sign == 0);
    /* The halves' control points come from this piece's (one split): a half
     * that does not reach this line goes to the store at once, and only the
     * others are expanded again, from the source patch, off the work stack. */
    vec3 half[2][4][4];
    bz_split_grid((const vec3(*)[4])pc.s, dir, half[0], half[1]);
    int rc = item_free(C, id);
    if (rc)
        return rc;
    C->st->splits++;
    if ((uint64_t)it.depth + 1 > C->st->max_depth)
        C->st->max_depth = (uint64_t)it.depth + 1;
    for (int h = 1; h >= 0; h--) { /* lo ends on top of the stack */
        comb_item_t child = it;
        child.depth = (uint8_t)(it.depth + 1);
        if (dir == 0) {
            child.r.u0 = 2u * it.r.u0 + (uint32_t)h;
            child.r.ul = (uint8_t)(it.r.ul + 1);
        } else {
            child.r.v0 = 2u * it.r.v0 + (uint32_t)h;
            child.r.vl = (uint8_t)(it.r.vl + 1);
        }
        grid_bounds((const vec3(*)[4])half[h], &x0, &x1, &y0, &y1);
        if (x1 < 0.5 || x0 > C->lc.w - 0.5 || y1 < yc || y0 > C->lc.h - 0.5) {
            C->st->culled_pieces++;
            continue;
        }
        int32_t c = item_new(C);
        if (c < 0)
            return PL_ERR_NOMEM;
        C->pool[c] = child;
        if (y0 > yc) {
            C->st->rebucketed++;
            if ((rc = ysort_push(&C->lc.ys, (int)ysort_line_of(y0), c)))
                return rc;
            continue;
        }
        if (lc_push(&C->lc, c))
            return PL_ERR_NOMEM;
    }
    return PL_OK;
}

/* ---- scan conversion ---- */

typedef lc_xing_t xing_t;

/* Scan-converts the span between crossings l and r on line C->jcur. */
static void fill_span(void *ctx, const xing_t *l, const xing_t *r)
{
    comb_t *C = ctx;
    long j = C->jcur;
    long i0, i1;
    if (!lc_span_cols(l->x, r->x, C->lc.w, &i0, &i1))
        return;
    double inv = 1.0 / (r->x - l->x);
    double dz = (r->z - l->z) * inv, di = (r->i - l->i) * inv;
    vec3 dn = v3_scale(v3_sub(r->n, l->n), inv);
    double off = (double)i0 + 0.5 - l->x;
    for (long i = i0; i <= i1; i++) {
        double t = off + (double)(i - i0);
        double z = l->z + t * dz;
        C->st->span_pixels++;
        if (z < C->lc.zline[i]) {
            C->lc.zline[i] = z;
            if (C->perpix) {
                vec3 n = v3_add(l->n, v3_scale(dn, t));
                C->lc.iline[i] = shade_eval(&C->sp, n, C->cam->light_dir,
                                            camera_eye_dir(C->cam, (double)i + 0.5, (double)j + 0.5));
            } else {
                C->lc.iline[i] = l->i + t * di;
            }
            C->lc.mline[i] = 1;
            C->st->pixels_written++;
        }
    }
}

/* A hull piece on line j: the control hull's extent on the line (every pair of
 * control points whose segment meets the line), depth linear between its ends. */
static void scan_hull(comb_t *C, const comb_act_t *A, long j)
{
    double yc = (double)j + 0.5;
    xing_t l = {INFINITY, 0, A->inten, 1, A->nrm}, r = {-INFINITY, 0, A->inten, -1, A->nrm};
    const vec3 *p = &A->s[0][0];
    for (int a = 0; a < 16; a++)
        for (int b = a; b < 16; b++) {
            double ya = p[a].y, yb = p[b].y;
            if ((ya - yc) * (yb - yc) > 0.0)
                continue;
            double t = ya == yb ? 0.0 : (yc - ya) / (yb - ya);
            double x = p[a].x + t * (p[b].x - p[a].x), z = p[a].z + t * (p[b].z - p[a].z);
            if (x < l.x) {
                l.x = x;
                l.z = z;
            }
            if (x > r.x) {
                r.x = x;
                r.z = z;
            }
        }
    if (l.x <= r.x)
        fill_span(C, &l, &r);
}

static void scan_curved(comb_t *C, comb_act_t *A, long j)
{
    double yc = (double)j + 0.5;
    xing_t x[COMB_MAX_SEG];
    int n = 0;
    for (int k = 0; k < A->nseg; k++) {
        comb_seg_t *S = &A->seg[k];
        if (j < S->j0 || j > S->j1)
            continue;
        double cx[4], cy[4], cz[4];
        for (int m = 0; m < 4; m++) {
            vec3 q = bcurve_pt((const vec3(*)[4])A->s, S->curve, m);
            cx[m] = q.x;
            cy[m] = q.y;
            cz[m] = q.z;
        }
        double t = comb_solve_y(cy, S->ta, S->tb, yc, S->t, &C->cs);
        S->t = t;
        double u, v;
        vec3 p;
        bcurve_uv(S->curve, t, &u, &v);
        vec3 nw = src_normal(C, &A->r, u, v, &p);
        xing_t *X = &x[n++];
        X->x = bz_eval_curve(cx, t);
        X->z = bz_eval_curve(cz, t);
        X->wind = S->wind;
        X->i = shade_lambert(C->cam, C->o, nw, p);
        X->n = C->perpix ? eye_unit(C->cam, nw, p) : v3(0, 0, 0);
    }
    lc_fill_winding(x, n, fill_span, C);
}

static void scan_active(comb_t *C, long j)
{
    size_t k = 0;
    C->jcur = j;
    while (k < C->act_n) {
        comb_act_t *A = &C->act[k];
        if (A->hull)
            scan_hull(C, A, j);
        else
            scan_curved(C, A, j);
        if (A->jlast <= j) {
            C->act_words -= A->words;
            C->act[k] = C->act[--C->act_n];
        } else {
            k++;
        }
    }
    account(C);
}

static void comb_free(comb_t *C)
{
    free(C->pool);
    free(C->act);
    lc_lines_free(&C->lc);
}

/* process_item as lc_loop's process function. */
static int comb_process(void *ctx, int32_t id, long j) { return process_item(ctx, id, j); }

/* scan_active as lc_run's scan function (lc_run writes the line out). */
static int comb_scan(void *ctx, long j)
{
    scan_active(ctx, j);
    return 0;
}

static int comb_render(const screen_scene_t *ss, const camera_t *cam, const render_opts_t *o, framebuffer_t *fb,
                       engine_stats_t *st, pl_diag_t *d)
{
    struct timespec t0;
    int lim_rc = engine_render_begin(ss, o, fb, st, &t0, d);
    if (lim_rc)
        return lim_rc;
    comb_t C;
    memset(&C, 0, sizeof C);
    C.ss = ss;
    C.cam = cam;
    C.o = o;
    C.st = st;
    C.lc.w = fb->width;
    C.lc.h = fb->height;
    C.sp = render_opts_shade_params(o);
    C.perpix = o->shading == SHADE_PHONG || o->shading == SHADE_BLINN;
    if (ss->count > UINT32_MAX)
        return pl_diag_set(d, PL_ERR_RANGE, NULL, 0, "combined engine: too many patches (%zu)", ss->count);
    if (lc_lines_init(&C.lc, C.lc.w, C.lc.h))
        goto nomem;
    fb_clear(fb);

    /* Step 1: one procedural record per patch, by the top of its control hull. */
    for (size_t k = 0; k < ss->count; k++) {
        double x0, x1, y0, y1;
        grid_bounds((const vec3(*)[4])ss->patches[k].s, &x0, &x1, &y0, &y1);
        long line = lc_first_line(x0, x1, y0, y1, C.lc.w, C.lc.h);
        if (line < 0) {
            st->culled_pieces++;
            continue;
        }
        int32_t id = item_new(&C);
        if (id < 0)
            goto nomem;
        memset(&C.pool[id], 0, sizeof C.pool[id]);
        C.pool[id].r.src = (uint32_t)k;
        if (ysort_push(&C.lc.ys, (int)line, id))
            goto nomem;
    }
    if (C.lc.ys.count > st->peak_store)
        st->peak_store = C.lc.ys.count;

    const lc_engine_t eng = {comb_process, comb_scan, &C.act_n, NULL, 0};
    if (lc_run(&C.lc, &eng, &C, o, st, fb))
        goto nomem;
    st->covered_pixels = fb_covered(fb);
    st->peak_bytes = 4u * C.peak_words;
    st->words_per_element = C.peak_elems ? (C.peak_words + C.peak_elems / 2) / C.peak_elems : 0;
    st->newton_iters = C.cs.newton_iters;
    st->newton_failures = C.cs.newton_failures;
    st->fallbacks = C.cs.fallbacks;
    comb_free(&C);
    engine_render_time(st, &t0);
    return PL_OK;
nomem:
    comb_free(&C);
    return pl_diag_set(d, PL_ERR_NOMEM, NULL, 0, "combined engine: out of memory");
}

const engine_t engine_combined = {
    .name = "combined",
    .summary = "paper sec. 6: curved-edge active pieces, procedural inactive list",
    .caps = ENGINE_CAP_CULL,
    .render = comb_render,
};
