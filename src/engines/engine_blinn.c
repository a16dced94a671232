/* engine_blinn.c - Blinn's algorithm ("blinn"; Lane, Carpenter, Whitted & Blinn,
 * CACM 1980, sec. 3): patches are scanned directly, with no subdivision, by
 * Newton iteration on the paper's systems of equations, in double.
 *
 * Per patch the engine works on the true perspective image of the world-space
 * patch (bl_surf_persp; the projected control points are not used), and per
 * scan line ys = j + 0.5 it
 *  1. solves the boundary equations (a)-(d), Y(0,v) = ys ... Y(u,1) = ys, for the
 *     points where the scan plane crosses the patch's edges (bl_boundary_roots;
 *     the previous line's roots are the Newton guesses);
 *  2. traces the curve Y(u,v) = ys across the parameter square from each
 *     crossing to the crossing where it leaves (predictor along the curve's
 *     tangent, corrector a minimum-norm Newton step onto Y = ys), about
 *     BL_STEP_PX pixels a step;
 *  3. finds the silhouette points on it, Y = ys and Zn = 0 (Zn = Xu Yv - Xv Yu
 *     changes sign between two traced points), by Newton from the nearest
 *     silhouette point of the previous line (coherence) or the chord's midpoint;
 *  4. adds the closed curves that touch no edge: they surround a local Y
 *     maximum or minimum (Yu = Yv = 0, solved once per patch when it becomes
 *     active) and appear when the scan plane passes it; each is seeded from the
 *     previous line's point on it, or from the extremum's Hessian on the first
 *     line, and traced around;
 *  5. between consecutive edge points (crossings and silhouettes) the curve is
 *     monotonic in X and single valued in Z: a span. Each pixel centre xs in a
 *     span solves the X scan, X = xs and Y = ys, by Newton from the previous
 *     pixel's (u, v) (bl_solve_pixel), and the point is depth tested in the
 *     frame (zs) and shaded with the true normal.
 * Where Newton fails (a singular Jacobian: at silhouettes, at cusps and at
 * collapsed edges such as the teapot lid's centre), the fallback is bisection:
 * on X along the traced chord for a pixel, on the bracket for a boundary root,
 * the chord's midpoint for a silhouette. docs/engine-blinn.md has the details,
 * the counters and the measured results.
 *
 * Stats filled: patches, near_splits, near_culled, culled_pieces (patches that
 * reach no pixel centre), polygons (patches made active), peak_active (most
 * active patches on a line), span_pixels (X-scan solves), pixels_written,
 * covered_pixels, time_ns, newton_iters, newton_failures, fallbacks, edges,
 * peak_bytes, words_per_element.
 */
#include "engine_blinn.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "bezier.h"
#include "grow.h"
#include "numerics.h"

#define BL_STEP_PX 2.0      /* tracer's step along the curve, in pixels of X */
#define BL_STEP_MAX (1.0 / 32.0) /* ... and at most this in parameter units */
#define BL_STEP_MIN 1e-9
#define BL_TURN 0.95        /* cosine of the largest turn of the traced curve's tangent per step */
#define BL_TRACE_MAX 8192   /* steps per traced curve, at most */
#define BL_EXT_SEEDS 6      /* a 6 x 6 grid of Newton starts for the extrema */
#define BL_FD_H 1e-6        /* central-difference step for second derivatives */
#define BL_DOM_EPS 1e-9     /* slack on the parameter square */

/* ---- the surface's image ---- */

static void bern(double t, double b[4], double d[4])
{
    double s = 1.0 - t;
    b[0] = s * s * s;
    b[1] = 3.0 * t * s * s;
    b[2] = 3.0 * t * t * s;
    b[3] = t * t * t;
    d[0] = -3.0 * s * s;
    d[1] = 3.0 * s * s - 6.0 * t * s;
    d[2] = 6.0 * t * s - 3.0 * t * t;
    d[3] = 3.0 * t * t;
}

void bl_surf_persp(bl_surf_t *s, const camera_t *cam, const vec3 w[4][4])
{
    memset(s, 0, sizeof *s);
    s->persp = 1;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            s->n[i][j] = camera_to_eye(cam, w[i][j]);
    s->f = cam->f;
    s->cx = cam->cx;
    s->cy = cam->cy;
    s->znear = cam->znear;
}

void bl_surf_poly(bl_surf_t *s, const vec3 p[4][4])
{
    memset(s, 0, sizeof *s);
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            s->n[i][j] = p[i][j];
}

void bl_eval(const bl_surf_t *s, double u, double v, bl_pt_t *p)
{
    double bu[4], du[4], bv[4], dv[4];
    bern(u, bu, du);
    bern(v, bv, dv);
    vec3 N = {0, 0, 0}, Nu = {0, 0, 0}, Nv = {0, 0, 0};
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            vec3 c = s->n[i][j];
            N = v3_add(N, v3_scale(c, bu[i] * bv[j]));
            Nu = v3_add(Nu, v3_scale(c, du[i] * bv[j]));
            Nv = v3_add(Nv, v3_scale(c, bu[i] * dv[j]));
        }
    if (s->persp) {
        /* Quotient rule; ez > 0 on the square (every control point is in front). */
        double ez = N.z, iz = 1.0 / ez, iz2 = iz * iz;
        p->x = s->cx + s->f * N.x * iz;
        p->y = s->cy - s->f * N.y * iz;
        p->z = 1.0 - s->znear * iz;
        p->xu = s->f * (Nu.x * ez - N.x * Nu.z) * iz2;
        p->xv = s->f * (Nv.x * ez - N.x * Nv.z) * iz2;
        p->yu = -s->f * (Nu.y * ez - N.y * Nu.z) * iz2;
        p->yv = -s->f * (Nv.y * ez - N.y * Nv.z) * iz2;
    } else {
        p->x = N.x;
        p->y = N.y;
        p->z = N.z;
        p->xu = Nu.x;
        p->xv = Nv.x;
        p->yu = Nu.y;
        p->yv = Nv.y;
    }
    p->zn = p->xu * p->yv - p->xv * p->yu;
}

static int finite2(double a, double b) { return isfinite(a) && isfinite(b); }

/* Newton steps may leave the square a little (the solution can sit on an edge);
 * beyond this they have gone astray. */
static int near_square(double u, double v) { return u > -0.25 && u < 1.25 && v > -0.25 && v < 1.25; }

/* A 2x2 Newton step J d = -F, damped to at most 0.5 in each parameter. Returns 0
 * when J is singular relative to scale. */
static int step2(double a, double b, double c, double d, double f0, double f1, double scale, double *du, double *dv)
{
    double det = a * d - b * c;
    if (!(fabs(det) > 1e-12 * scale))
        return 0;
    *du = -(d * f0 - b * f1) / det;
    *dv = -(-c * f0 + a * f1) / det;
    double m = fmax(fabs(*du), fabs(*dv));
    if (m > 0.5) {
        *du *= 0.5 / m;
        *dv *= 0.5 / m;
    }
    return finite2(*du, *dv);
}

/* One counted Newton iteration: the step2 step applied to (u, v), *last its
 * size. 0 when J is singular or (u, v) leaves the square's neighbourhood. */
static int step2_apply(double a, double b, double c, double d, double f0, double f1, double scale, double *u,
                       double *v, double *last, bl_count_t *cnt)
{
    double du, dv;
    cnt->iters++;
    if (!step2(a, b, c, d, f0, f1, scale, &du, &dv))
        return 0;
    *u += du;
    *v += dv;
    *last = fmax(fabs(du), fabs(dv));
    return near_square(*u, *v);
}

int bl_newton_xscan(const bl_surf_t *s, double xs, double ys, double *u, double *v, bl_count_t *c)
{
    for (int it = 0; it <= BL_NEWTON_MAX; it++) {
        bl_pt_t p;
        bl_eval(s, *u, *v, &p);
        double fx = p.x - xs, fy = p.y - ys;
        if (!finite2(fx, fy))
            break;
        if (fabs(fx) <= BL_TOL_PX && fabs(fy) <= BL_TOL_PX)
            return 1;
        double sc = (fabs(p.xu) + fabs(p.xv)) * (fabs(p.yu) + fabs(p.yv)), last;
        if (it == BL_NEWTON_MAX || !step2_apply(p.xu, p.xv, p.yu, p.yv, fx, fy, sc, u, v, &last, c))
            break;
    }
    c->failures++;
    return 0;
}

static double zn_at(const bl_surf_t *s, double u, double v)
{
    bl_pt_t p;
    bl_eval(s, u, v, &p);
    return p.zn;
}

int bl_newton_silhouette(const bl_surf_t *s, double ys, double *u, double *v, bl_count_t *c)
{
    double last = INFINITY;
    for (int it = 0; it <= BL_NEWTON_MAX; it++) {
        bl_pt_t p;
        bl_eval(s, *u, *v, &p);
        double fy = p.y - ys, h = BL_FD_H;
        double znu = (zn_at(s, *u + h, *v) - zn_at(s, *u - h, *v)) / (2.0 * h);
        double znv = (zn_at(s, *u, *v + h) - zn_at(s, *u, *v - h)) / (2.0 * h);
        if (!finite2(fy, p.zn) || !finite2(znu, znv))
            break;
        /* Zn vanishes with the partials it is made of at a fold, so it is
         * measured against its own gradient: converged when the zero set is
         * within 1e-10 in the parameters and the last step no longer moves. */
        if (fabs(fy) <= BL_TOL_PX && fabs(p.zn) <= 1e-10 * (fabs(znu) + fabs(znv)) && last < 1e-9)
            return 1;
        double sc2 = (fabs(p.yu) + fabs(p.yv)) * (fabs(znu) + fabs(znv));
        if (it == BL_NEWTON_MAX || !step2_apply(p.yu, p.yv, znu, znv, fy, p.zn, sc2, u, v, &last, c))
            break;
    }
    c->failures++;
    return 0;
}

static void grad_y(const bl_surf_t *s, double u, double v, double *yu, double *yv)
{
    bl_pt_t p;
    bl_eval(s, u, v, &p);
    *yu = p.yu;
    *yv = p.yv;
}

/* Y's Hessian at (u, v) by central differences of the analytic gradient. */
static void hess_y(const bl_surf_t *s, double u, double v, double H[2][2])
{
    double h = BL_FD_H, a0, b0, a1, b1, c0, d0, c1, d1;
    grad_y(s, u + h, v, &a1, &b1);
    grad_y(s, u - h, v, &a0, &b0);
    grad_y(s, u, v + h, &c1, &d1);
    grad_y(s, u, v - h, &c0, &d0);
    H[0][0] = (a1 - a0) / (2.0 * h);
    H[1][0] = (b1 - b0) / (2.0 * h);
    H[0][1] = (c1 - c0) / (2.0 * h);
    H[1][1] = (d1 - d0) / (2.0 * h);
    /* Symmetric in exact arithmetic; average the rounding away. */
    H[0][1] = H[1][0] = 0.5 * (H[0][1] + H[1][0]);
}

int bl_newton_extremum(const bl_surf_t *s, double *u, double *v, int *kind, bl_count_t *c)
{
    double last = INFINITY;
    *kind = 0;
    for (int it = 0; it <= BL_NEWTON_MAX; it++) {
        bl_pt_t p;
        bl_eval(s, *u, *v, &p);
        if (!finite2(p.yu, p.yv))
            break;
        double H[2][2];
        hess_y(s, *u, *v, H);
        double hs = fabs(H[0][0]) + fabs(H[0][1]) + fabs(H[1][1]);
        if (fabs(p.yu) + fabs(p.yv) <= 1e-9 * (1.0 + hs) && last < 1e-9) {
            double det = H[0][0] * H[1][1] - H[0][1] * H[1][0];
            if (det > 1e-12 * hs * hs)
                *kind = H[0][0] > 0.0 ? 1 : -1;
            return 1;
        }
        if (it == BL_NEWTON_MAX ||
            !step2_apply(H[0][0], H[0][1], H[1][0], H[1][1], p.yu, p.yv, hs * hs, u, v, &last, c))
            break;
    }
    c->failures++;
    return 0;
}

/* ---- boundary curves: the paper's (a)-(d) ---- */

/* The edge's control points: t runs along v for edges 0, 1 and along u for 2, 3. */
static void edge_ctrl(const bl_surf_t *s, int edge, vec3 e[4])
{
    for (int k = 0; k < 4; k++)
        e[k] = edge == 0 ? s->n[0][k] : edge == 1 ? s->n[3][k] : edge == 2 ? s->n[k][0] : s->n[k][3];
}

static void edge_uv(int edge, double t, double *u, double *v)
{
    *u = edge == 0 ? 0.0 : edge == 1 ? 1.0 : t;
    *v = edge == 2 ? 0.0 : edge == 3 ? 1.0 : t;
}

static int sgn(double x) { return x < 0.0 ? -1 : 1; }

static double cubic(const double b[4], double t, double *d)
{
    double bb[4], dd[4];
    bern(t, bb, dd);
    *d = dd[0] * b[0] + dd[1] * b[1] + dd[2] * b[2] + dd[3] * b[3];
    return bb[0] * b[0] + bb[1] * b[1] + bb[2] * b[2] + bb[3] * b[3];
}

typedef struct root_ctx {
    const double *full; /* the whole edge's coefficients */
    const double *prev;
    int nprev;
    double *t;
    int cap, n, fresh;
    bl_count_t *c;
} root_ctx_t;

/* One root of the edge cubic in [lo, hi], where it changes sign: Newton from
 * the previous line's root or the secant point, bisection when a step leaves
 * the bracket. */
static double root_in(root_ctx_t *R, double lo, double hi, double guess)
{
    double d, flo = cubic(R->full, lo, &d);
    int slo = sgn(flo), bisected = 0;
    double t = guess;
    for (int it = 0; it < 100; it++) {
        double g = cubic(R->full, t, &d);
        if (g == 0.0)
            break;
        if (sgn(g) == slo)
            lo = t;
        else
            hi = t;
        R->c->iters++;
        double nt = t - g / d;
        if (fabs(nt - t) <= 1e-14) {
            /* Converged: a last step that rounds onto or past the bracket's end is no failure. */
            t = fmin(fmax(nt, lo), hi);
            break;
        }
        if (!(nt > lo && nt < hi)) {
            nt = 0.5 * (lo + hi);
            bisected = 1;
        }
        if (fabs(nt - t) <= 1e-15 || hi - lo <= 1e-15) {
            t = nt;
            break;
        }
        t = nt;
    }
    R->c->fallbacks += (uint64_t)bisected;
    R->c->fb_root += (uint64_t)bisected;
    return t;
}

static void isolate(root_ctx_t *R, const double b[4], double lo, double hi, int depth)
{
    int ch = 0;
    for (int k = 0; k < 3; k++)
        ch += sgn(b[k]) != sgn(b[k + 1]);
    if (ch == 0)
        return;
    int ends = sgn(b[0]) != sgn(b[3]);
    if ((ch == 1 && ends) || depth >= 40) {
        if (!ends)
            return; /* a tangency narrower than 2^-40: no crossing */
        double guess = -1.0;
        for (int k = 0; k < R->nprev; k++)
            if (R->prev[k] >= lo && R->prev[k] <= hi)
                guess = R->prev[k];
        if (guess < 0.0) {
            R->fresh++;
            guess = lo + (hi - lo) * b[0] / (b[0] - b[3]);
            if (!(guess > lo && guess < hi))
                guess = 0.5 * (lo + hi);
        }
        double r = root_in(R, lo, hi, guess);
        if (R->n < R->cap)
            R->t[R->n++] = r;
        return;
    }
    double l[4], r[4];
    bz_split_curve(b, l, r);
    double mid = 0.5 * (lo + hi);
    isolate(R, l, lo, mid, depth + 1);
    isolate(R, r, mid, hi, depth + 1);
}

int bl_boundary_roots(const bl_surf_t *s, int edge, double ys, const double *prev, int nprev, double *t, int cap,
                      int *new_edges, bl_count_t *c)
{
    vec3 e[4];
    edge_ctrl(s, edge, e);
    double b[4];
    /* (Y - ys) ez, a cubic with Y - ys's sign (ez > 0); Y - ys itself when polynomial. */
    for (int k = 0; k < 4; k++)
        b[k] = s->persp ? (s->cy - ys) * e[k].z - s->f * e[k].y : e[k].y - ys;
    root_ctx_t R = {b, prev, nprev, t, cap, 0, 0, c};
    isolate(&R, b, 0.0, 1.0, 0);
    if (new_edges)
        *new_edges = R.fresh;
    return R.n;
}

/* ---- one pixel of the X scan ---- */

static double seg_dist(double pu, double pv, double au, double av, double bu, double bv)
{
    double dx = bu - au, dy = bv - av, l2 = dx * dx + dy * dy;
    double t = l2 > 0.0 ? ((pu - au) * dx + (pv - av) * dy) / l2 : 0.0;
    t = fmin(fmax(t, 0.0), 1.0);
    return hypot(pu - (au + t * dx), pv - (av + t * dy));
}

/* Up to 8 minimum-norm Newton steps of the one equation Y = ys:
 * (u, v) -= (Y - ys) grad Y / |grad Y|^2. */
static int project_y(const bl_surf_t *s, double ys, double *u, double *v, bl_count_t *c)
{
    for (int it = 0; it < 8; it++) {
        bl_pt_t p;
        bl_eval(s, *u, *v, &p);
        double r = p.y - ys, g2 = p.yu * p.yu + p.yv * p.yv;
        if (!isfinite(r))
            return 0;
        if (fabs(r) <= 1e-9)
            return 1;
        if (!(g2 > 0.0))
            return 0;
        c->iters++;
        *u -= r * p.yu / g2;
        *v -= r * p.yv / g2;
    }
    bl_pt_t p;
    bl_eval(s, *u, *v, &p);
    return fabs(p.y - ys) <= BL_TOL_PX;
}

static int pixel_ok(double u, double v, double ua, double va, double ub, double vb)
{
    if (u < -BL_DOM_EPS || u > 1.0 + BL_DOM_EPS || v < -BL_DOM_EPS || v > 1.0 + BL_DOM_EPS)
        return 0;
    return seg_dist(u, v, ua, va, ub, vb) <= hypot(ub - ua, vb - va) + 1e-9;
}

int bl_solve_pixel(const bl_surf_t *s, double xs, double ys, double ua, double va, double ub, double vb, double gu,
                   double gv, int have_guess, double *u, double *v, bl_count_t *c)
{
    bl_pt_t pa, pb;
    bl_eval(s, ua, va, &pa);
    bl_eval(s, ub, vb, &pb);
    double dx = pb.x - pa.x, t = dx != 0.0 ? (xs - pa.x) / dx : 0.5;
    t = fmin(fmax(t, 0.0), 1.0);
    double su = ua + t * (ub - ua), sv = va + t * (vb - va);
    for (int pass = have_guess ? 0 : 1; pass < 2; pass++) {
        double nu = pass ? su : gu, nv = pass ? sv : gv;
        if (bl_newton_xscan(s, xs, ys, &nu, &nv, c) && pixel_ok(nu, nv, ua, va, ub, vb)) {
            *u = fmin(fmax(nu, 0.0), 1.0);
            *v = fmin(fmax(nv, 0.0), 1.0);
            return 1;
        }
    }
    /* Fallback: X along the chord is continuous and brackets xs. */
    double lo = 0.0, hi = 1.0;
    int up = pb.x >= pa.x;
    for (int it = 0; it < 60 && hi - lo > 1e-15; it++) {
        double m = 0.5 * (lo + hi);
        bl_pt_t p;
        bl_eval(s, ua + m * (ub - ua), va + m * (vb - va), &p);
        if ((p.x < xs) == up)
            lo = m;
        else
            hi = m;
    }
    double m = 0.5 * (lo + hi), fu = ua + m * (ub - ua), fv = va + m * (vb - va);
    double pu = fu, pv = fv;
    /* The chord point is off the curve by its sag; move it onto Y = ys when
     * that stays near the chord. */
    if (project_y(s, ys, &pu, &pv, c) && pixel_ok(pu, pv, ua, va, ub, vb)) {
        fu = pu;
        fv = pv;
    }
    c->fallbacks++;
    c->fb_pixel++;
    *u = fmin(fmax(fu, 0.0), 1.0);
    *v = fmin(fmax(fv, 0.0), 1.0);
    return 2;
}

/* ---- one scan line of one patch ---- */

typedef struct bl_tp {
    double u, v, x, zn;
} bl_tp_t;

typedef struct bl_cross {
    double u, v;
    int edge, used;
} bl_cross_t;

/* Scratch of bl_scan_line, reused from call to call. */
struct bl_work {
    bl_tp_t *tr;         /* the curve being traced: BL_TRACE_MAX + 2 points */
    size_t tr_n;
    bl_tp_t *pl;         /* every curve of this patch on this line (loop de-duplication) */
    size_t pl_n, pl_cap;
    bl_tp_t *sub;        /* one curve's points with its silhouettes inserted */
    size_t sub_cap;
    double sil_new[BL_MAX_SIL][2];
    uint32_t nsil_new;
    int oom;
    bl_edge_fn efn;      /* optional edge sink */
    void *ectx;
    /* the call's arguments */
    const bl_surf_t *s;
    bl_track_t *t;
    bl_count_t *c;
    bl_pixel_fn fn;
    void *ctx;
    int width;
    double ys;
};

int bl_work_new(bl_work_t **out)
{
    bl_work_t *w = calloc(1, sizeof *w);
    if (w)
        w->tr = malloc((BL_TRACE_MAX + 2) * sizeof *w->tr);
    if (!w || !w->tr) {
        free(w);
        *out = NULL;
        return PL_ERR_NOMEM;
    }
    *out = w;
    return PL_OK;
}

void bl_work_set_edge_fn(bl_work_t *w, bl_edge_fn fn, void *ctx)
{
    w->efn = fn;
    w->ectx = ctx;
}

void bl_work_free(bl_work_t *w)
{
    if (!w)
        return;
    free(w->tr);
    free(w->pl);
    free(w->sub);
    free(w);
}

/* One span: q[0..n) monotonic in X between two edge points. */
static void scan_span(bl_work_t *W, const bl_tp_t *q, size_t n)
{
    if (n < 2)
        return;
    int rev = q[n - 1].x < q[0].x;
    double lo = rev ? q[n - 1].x : q[0].x, hi = rev ? q[0].x : q[n - 1].x;
    long i0 = (long)ceil(lo - 0.5), i1 = (long)ceil(hi - 0.5) - 1;
    if (i0 < 0)
        i0 = 0;
    if (i1 > W->width - 1)
        i1 = W->width - 1;
    size_t k = 0;
    double gu = 0.0, gv = 0.0;
    int have = 0;
    double ys = W->ys;
    for (long i = i0; i <= i1; i++) {
        double xs = (double)i + 0.5;
        /* The chord q[a] - q[b] whose X brackets xs, walking in increasing X. */
        while (k + 2 < n && (rev ? q[n - 2 - k].x : q[k + 1].x) < xs)
            k++;
        const bl_tp_t *a = rev ? &q[n - 1 - k] : &q[k], *b = rev ? &q[n - 2 - k] : &q[k + 1];
        double u, v;
        bl_solve_pixel(W->s, xs, ys, a->u, a->v, b->u, b->v, gu, gv, have, &u, &v, W->c);
        W->fn(W->ctx, (int)i, u, v);
        gu = u;
        gv = v;
        have = 1;
    }
}


static void tp_at(const bl_surf_t *s, double u, double v, bl_tp_t *t)
{
    bl_pt_t p;
    bl_eval(s, u, v, &p);
    t->u = u;
    t->v = v;
    t->x = p.x;
    t->zn = p.zn;
}

/* The silhouette point between traced points a and b (Zn changes sign). */
static void silhouette(bl_work_t *W, const bl_tp_t *a, const bl_tp_t *b, bl_tp_t *out)
{
    double ys = W->ys;
    double mu = 0.5 * (a->u + b->u), mv = 0.5 * (a->v + b->v), len = hypot(b->u - a->u, b->v - a->v);
    double best = INFINITY, gu = mu, gv = mv;
    for (uint32_t k = 0; k < W->t->nsil; k++) {
        double dd = hypot(W->t->sil[k][0] - mu, W->t->sil[k][1] - mv);
        if (dd < best) {
            best = dd;
            gu = W->t->sil[k][0];
            gv = W->t->sil[k][1];
        }
    }
    /* The line above's point is a guess only when it is close (coherence). */
    int coherent = best <= 4.0 * BL_STEP_MAX;
    if (!coherent) {
        gu = mu;
        gv = mv;
        W->c->edges++;
    }
    double u = gu, v = gv;
    int ok = bl_newton_silhouette(W->s, ys, &u, &v, W->c) && seg_dist(u, v, a->u, a->v, b->u, b->v) <= len + 1e-9;
    if (!ok && coherent) {
        u = mu;
        v = mv;
        ok = bl_newton_silhouette(W->s, ys, &u, &v, W->c) &&
             seg_dist(u, v, a->u, a->v, b->u, b->v) <= len + 1e-9;
    }
    if (!ok || u < -BL_DOM_EPS || u > 1.0 + BL_DOM_EPS || v < -BL_DOM_EPS || v > 1.0 + BL_DOM_EPS) {
        /* Fallback: the chord's midpoint on the curve. */
        u = mu;
        v = mv;
        if (!project_y(W->s, ys, &u, &v, W->c) || seg_dist(u, v, a->u, a->v, b->u, b->v) > len + 1e-9) {
            u = mu;
            v = mv;
        }
        W->c->fallbacks++;
        W->c->fb_sil++;
    }
    u = fmin(fmax(u, 0.0), 1.0);
    v = fmin(fmax(v, 0.0), 1.0);
    tp_at(W->s, u, v, out);
    if (W->nsil_new < BL_MAX_SIL) {
        W->sil_new[W->nsil_new][0] = u;
        W->sil_new[W->nsil_new][1] = v;
        W->nsil_new++;
    }
}

static void edge_out(const bl_work_t *W, int sil, const bl_tp_t *q)
{
    if (!W->efn)
        return;
    bl_pt_t p;
    bl_eval(W->s, q->u, q->v, &p);
    W->efn(W->ectx, sil, q->x, p.z);
}

/* The traced curve W->tr[0..n): split it at its silhouettes into spans and scan
 * them. A closed curve (tr[n-1] == tr[0]) is scanned from its first silhouette
 * round to it. */
static void emit_curve(bl_work_t *W, int closed)
{
    size_t n = W->tr_n;
    if (n < 2)
        return;
    /* Points with silhouettes inserted, twice over for a closed curve's wrap. */
    if (pl_grow((void **)&W->sub, &W->sub_cap, 4 * n + 8, sizeof *W->sub)) {
        W->oom = 1;
        return;
    }
    bl_tp_t *q = W->sub;
    size_t m = 0, first = SIZE_MAX;
    q[m++] = W->tr[0];
    for (size_t k = 0; k + 1 < n; k++) {
        const bl_tp_t *a = &W->tr[k], *b = &W->tr[k + 1];
        if (sgn(a->zn) != sgn(b->zn)) {
            silhouette(W, a, b, &q[m]);
            if (first == SIZE_MAX)
                first = m;
            q[m].zn = 0.0; /* marks a cut */
            m++;
        }
        q[m++] = *b;
        q[m - 1].zn = 1.0;
    }
    q[0].zn = 1.0;
    /* Mark cuts: zn == 0 exactly marks an inserted silhouette point. */
    if (!closed) {
        size_t s0 = 0;
        edge_out(W, 0, &q[0]);
        for (size_t k = 1; k < m; k++)
            if (q[k].zn == 0.0 || k == m - 1) {
                edge_out(W, k < m - 1, &q[k]);
                scan_span(W, &q[s0], k - s0 + 1);
                s0 = k;
            }
        return;
    }
    if (first == SIZE_MAX)
        return; /* a closed curve with no silhouette: smaller than the trace resolves */
    for (size_t k = 0; k < m; k++)
        if (q[k].zn == 0.0)
            edge_out(W, 1, &q[k]);
    /* Rotate: append q[1..first] after q[m-1] (q[m-1] == q[0]). */
    for (size_t k = 1; k <= first; k++)
        q[m++] = q[k];
    size_t s0 = first;
    for (size_t k = first + 1; k < m; k++)
        if (q[k].zn == 0.0) {
            scan_span(W, &q[s0], k - s0 + 1);
            s0 = k;
        }
}

/* Remember the traced curve for the loops' de-duplication. */
static void keep_curve(bl_work_t *W)
{
    if (pl_grow((void **)&W->pl, &W->pl_cap, W->pl_n + W->tr_n + 1, sizeof *W->pl)) {
        W->oom = 1;
        return;
    }
    memcpy(W->pl + W->pl_n, W->tr, W->tr_n * sizeof *W->tr);
    W->pl_n += W->tr_n;
    /* A separator (u = NaN) between curves. */
    W->pl[W->pl_n++].u = NAN;
}

static int on_kept_curve(const bl_work_t *W, double u, double v)
{
    for (size_t k = 0; k + 1 < W->pl_n; k++) {
        const bl_tp_t *a = &W->pl[k], *b = &W->pl[k + 1];
        if (isnan(a->u) || isnan(b->u))
            continue;
        if (seg_dist(u, v, a->u, a->v, b->u, b->v) <= 0.5 * hypot(b->u - a->u, b->v - a->v) + 1e-9)
            return 1;
    }
    return 0;
}

static int inside(double u, double v) { return u >= 0.0 && u <= 1.0 && v >= 0.0 && v <= 1.0; }

/* Trace Y = ys from (u, v) (on it) in direction (du, dv) into W->tr. Ends at a
 * crossing of cr[] (marked used; returns 1), back at the start when loop
 * (returns 2), or not (0: the tracer failed, or a loop left the square). */
static int trace(bl_work_t *W, double u, double v, double du, double dv, int loop, bl_cross_t *cr, int ncr)
{
    const bl_surf_t *s = W->s;
    double ys = W->ys;
    W->tr_n = 0;
    tp_at(s, u, v, &W->tr[W->tr_n++]);
    double u0 = u, v0 = v;
    for (int stepn = 0; stepn < BL_TRACE_MAX; stepn++) {
        bl_pt_t p;
        bl_eval(s, u, v, &p);
        double g = hypot(p.yu, p.yv), tu, tv;
        if (g > 0.0) {
            tu = -p.yv / g;
            tv = p.yu / g;
            if (tu * du + tv * dv < 0.0) {
                tu = -tu;
                tv = -tv;
            }
        } else {
            /* grad Y = 0: a singular point (a collapsed edge, a cusp), where the
             * curve has no tangent. Fallback: keep the last direction. */
            double dl = hypot(du, dv);
            if (!(dl > 0.0)) {
                W->c->failures++;
                return 0;
            }
            tu = du / dl;
            tv = dv / dl;
            W->c->fallbacks++;
            W->c->fb_trace++;
        }
        double speed = fabs(p.xu * tu + p.xv * tv);
        double h = speed > 0.0 ? fmin(BL_STEP_PX / speed, BL_STEP_MAX) : BL_STEP_MAX;
        double qu = u, qv = v;
        int ok = 0;
        while (h >= BL_STEP_MIN) {
            qu = u + h * tu;
            qv = v + h * tv;
            if (project_y(s, ys, &qu, &qv, W->c) && hypot(qu - u, qv - v) <= 2.0 * h) {
                /* Keep the turn per step under BL_TURN (curvature control), so a
                 * small closed curve gets enough points to show its silhouettes. */
                bl_pt_t pq;
                bl_eval(s, qu, qv, &pq);
                double gq = hypot(pq.yu, pq.yv);
                if (!(gq > 0.0) || fabs(-pq.yv * tu + pq.yu * tv) >= BL_TURN * gq || h <= 64.0 * BL_STEP_MIN) {
                    ok = 1;
                    break;
                }
            }
            h *= 0.5;
        }
        if (!ok) {
            W->c->failures++;
            return 0;
        }
        if (!inside(qu, qv)) {
            if (loop)
                return 0;
            /* The crossing where the curve leaves: the nearest unused one. */
            int best = -1;
            double bd = INFINITY;
            for (int k = 0; k < ncr; k++) {
                if (cr[k].used)
                    continue;
                double dd = seg_dist(cr[k].u, cr[k].v, u, v, qu, qv);
                if (dd < bd) {
                    bd = dd;
                    best = k;
                }
            }
            if (best >= 0 && bd <= 2.0 * h + 1e-9) {
                cr[best].used = 1;
                tp_at(s, cr[best].u, cr[best].v, &W->tr[W->tr_n++]);
            } else {
                /* Fallback: clip the step at the square's edge. */
                double t = 1.0, tk;
                int side = -1; /* the edge the step crosses first: 0 u = 0, 1 u = 1, 2 v = 0, 3 v = 1 */
                if (qu < 0.0 && (tk = u / (u - qu)) < t)
                    t = tk, side = 0;
                if (qu > 1.0 && (tk = (1.0 - u) / (qu - u)) < t)
                    t = tk, side = 1;
                if (qv < 0.0 && (tk = v / (v - qv)) < t)
                    t = tk, side = 2;
                if (qv > 1.0 && (tk = (1.0 - v) / (qv - v)) < t)
                    t = tk, side = 3;
                double cu = fmin(fmax(u + t * (qu - u), 0.0), 1.0), cv = fmin(fmax(v + t * (qv - v), 0.0), 1.0);
                /* On that edge exactly, whatever the rounding of t. */
                if (side == 0 || side == 1)
                    cu = side;
                else if (side >= 2)
                    cv = side - 2;
                tp_at(s, cu, cv, &W->tr[W->tr_n++]);
                W->c->fallbacks++;
                W->c->fb_exit++;
            }
            return 1;
        }
        /* A loop closes on the step that passes its start (close to the step's
         * chord, within its length): the start ends the curve. */
        if (loop && stepn >= 2 && seg_dist(u0, v0, u, v, qu, qv) <= 0.25 * hypot(qu - u, qv - v)) {
            tp_at(s, u0, v0, &W->tr[W->tr_n++]);
            return 2;
        }
        du = tu;
        dv = tv;
        u = qu;
        v = qv;
        tp_at(s, u, v, &W->tr[W->tr_n++]);
    }
    W->c->failures++;
    return 0;
}

static int collapsed_edge(const bl_surf_t *s, int edge)
{
    vec3 e[4];
    edge_ctrl(s, edge, e);
    double sc = 0.0;
    for (int i = 0; i < 4; i++)
        for (int jj = 0; jj < 4; jj++)
            sc = fmax(sc, v3_len(s->n[i][jj]));
    for (int k = 1; k < 4; k++)
        if (v3_len(v3_sub(e[k], e[0])) > 1e-12 * sc)
            return 0;
    return 1;
}

/* The patch's local Y extrema (Yu = Yv = 0) from a grid of Newton starts. */
static void find_extrema(bl_track_t *e, const bl_surf_t *s, bl_count_t *cnt)
{
    e->next = 0;
    for (int a = 0; a < BL_EXT_SEEDS; a++)
        for (int b = 0; b < BL_EXT_SEEDS; b++) {
            double u = (a + 0.5) / BL_EXT_SEEDS, v = (b + 0.5) / BL_EXT_SEEDS;
            int kind;
            bl_count_t c = {0};
            int ok = bl_newton_extremum(s, &u, &v, &kind, &c);
            cnt->iters += c.iters; /* a start that wanders off is no failure: most do */
            if (!ok || kind == 0 || !(u > 1e-6 && u < 1.0 - 1e-6 && v > 1e-6 && v < 1.0 - 1e-6))
                continue;
            int dup = 0;
            for (uint32_t k = 0; k < e->next; k++)
                dup |= hypot(e->ext[k].u - u, e->ext[k].v - v) < 1e-6;
            if (dup || e->next == BL_MAX_EXT)
                continue;
            bl_pt_t p;
            bl_eval(s, u, v, &p);
            bl_ext_t *x = &e->ext[e->next++];
            memset(x, 0, sizeof *x);
            x->u = u;
            x->v = v;
            x->y = p.y;
            x->kind = kind;
        }
}

/* A point on the loop round extremum x at level ys: from the line above's
 * point moved onto the new level (hessian 0), or from the extremum's Hessian
 * (hessian 1): the level ellipse's nearest point. */
static int loop_seed(bl_work_t *W, const bl_ext_t *x, int hessian, double *u, double *v)
{
    double ys = W->ys;
    if (!hessian) {
        *u = x->pu;
        *v = x->pv;
        return x->have && project_y(W->s, ys, u, v, W->c) && inside(*u, *v);
    }
    double H[2][2];
    hess_y(W->s, x->u, x->v, H);
    /* The eigenvector of the larger curvature. */
    double tr = H[0][0] + H[1][1], det = H[0][0] * H[1][1] - H[0][1] * H[1][0];
    double disc = sqrt(fmax(0.25 * tr * tr - det, 0.0));
    double lam = x->kind > 0 ? 0.5 * tr + disc : 0.5 * tr - disc;
    double wu = H[0][1], wv = lam - H[0][0];
    if (hypot(wu, wv) < 1e-12 * (fabs(lam) + 1e-300)) {
        wu = lam - H[1][1];
        wv = H[1][0];
    }
    double wl = hypot(wu, wv);
    if (!(wl > 0.0) || !(fabs(lam) > 0.0)) {
        wu = 1.0;
        wv = 0.0;
        wl = 1.0;
    }
    double r = sqrt(2.0 * fabs(ys - x->y) / fabs(lam));
    if (!isfinite(r) || r > 1.5)
        return 0;
    *u = x->u + r * wu / wl;
    *v = x->v + r * wv / wl;
    return project_y(W->s, ys, u, v, W->c) && inside(*u, *v);
}

static void patch_line(bl_work_t *W)
{
    double ys = W->ys;
    bl_cross_t cr[4 * BL_MAX_ROOTS];
    int ncr = 0;
    for (int ed = 0; ed < 4; ed++) {
        if (W->t->collapsed[ed]) {
            W->t->nroot[ed] = 0;
            continue;
        }
        double t[BL_MAX_ROOTS];
        int fresh = 0;
        int n = bl_boundary_roots(W->s, ed, ys, W->t->root[ed], W->t->nroot[ed], t, BL_MAX_ROOTS, &fresh, W->c);
        W->c->edges += (uint64_t)fresh;
        W->t->nroot[ed] = (uint8_t)n;
        for (int k = 0; k < n; k++) {
            W->t->root[ed][k] = t[k];
            double u, v;
            edge_uv(ed, t[k], &u, &v);
            /* A crossing at a corner is on two edges: keep one. */
            int dup = 0;
            for (int m = 0; m < ncr; m++)
                dup |= hypot(cr[m].u - u, cr[m].v - v) < 1e-9;
            if (!dup) {
                cr[ncr].u = u;
                cr[ncr].v = v;
                cr[ncr].edge = ed;
                cr[ncr].used = 0;
                ncr++;
            }
        }
    }
    W->pl_n = 0;
    W->nsil_new = 0;
    for (int k = 0; k < ncr; k++) {
        if (cr[k].used)
            continue;
        cr[k].used = 1;
        bl_pt_t p;
        bl_eval(W->s, cr[k].u, cr[k].v, &p);
        /* Into the square: the tangent (-Yv, Yu) with a positive inward part. */
        double tu = -p.yv, tv = p.yu;
        double in = cr[k].edge == 0 ? tu : cr[k].edge == 1 ? -tu : cr[k].edge == 2 ? tv : -tv;
        if (in < 0.0) {
            tu = -tu;
            tv = -tv;
        }
        if (in == 0.0)
            continue;
        /* A failed trace (counted) still scans the part it traced. */
        trace(W, cr[k].u, cr[k].v, tu, tv, 0, cr, ncr);
        emit_curve(W, 0);
        keep_curve(W);
    }
    for (uint32_t k = 0; k < W->t->next; k++) {
        bl_ext_t *x = &W->t->ext[k];
        if (!(x->kind > 0 ? ys > x->y : ys < x->y)) {
            x->have = 0;
            continue;
        }
        /* Both seeds: the line above's point may have drifted onto another
         * component of the curve (one that reached an edge), while the
         * extremum's own loop is still there. */
        int had = 0, was = x->have;
        for (int hs = 0; hs < 2; hs++) {
            double u, v;
            if (!loop_seed(W, x, hs, &u, &v))
                continue;
            if (!had) {
                had = 1;
                x->pu = u;
                x->pv = v;
            }
            if (on_kept_curve(W, u, v))
                continue;
            bl_pt_t p;
            bl_eval(W->s, u, v, &p);
            if (trace(W, u, v, -p.yv, p.yu, 1, NULL, 0) != 2)
                continue;
            W->c->edges += (uint64_t)!was; /* a loop created on this line */
            emit_curve(W, 1);
            keep_curve(W);
        }
        x->have = had;
    }
    memcpy(W->t->sil, W->sil_new, sizeof W->t->sil);
    W->t->nsil = W->nsil_new;
}


void bl_track_init(bl_track_t *t, const bl_surf_t *s, bl_count_t *c)
{
    memset(t, 0, sizeof *t);
    for (int ed = 0; ed < 4; ed++)
        t->collapsed[ed] = (uint8_t)collapsed_edge(s, ed);
    find_extrema(t, s, c);
}

int bl_scan_line(bl_work_t *w, const bl_surf_t *s, bl_track_t *t, double ys, int width, bl_pixel_fn fn, void *ctx,
                 bl_count_t *c)
{
    w->s = s;
    w->t = t;
    w->c = c;
    w->fn = fn;
    w->ctx = ctx;
    w->width = width;
    w->ys = ys;
    patch_line(w);
    return w->oom ? PL_ERR_NOMEM : PL_OK;
}

/* ---- the engine ---- */

/* An active element: one patch being scanned, with what the next line needs. */
typedef struct bl_elem {
    bl_surf_t s;
    bl_track_t t;
    uint32_t pid;                      /* screen-scene patch (world points, for shading) */
    int32_t jlast;                     /* last scan line it reaches */
} bl_elem_t;

/* An inactive element: a patch waiting for its first scan line. */
typedef struct bl_inact {
    uint32_t pid;
    int32_t jfirst, jlast;
} bl_inact_t;

typedef struct bl_ctx {
    const screen_scene_t *ss;
    const camera_t *cam;
    const render_opts_t *o;
    framebuffer_t *fb;
    engine_stats_t *st;
    bl_count_t cnt;
    shade_params_t sp;
    int perpix;
    double *scale;       /* per patch: world size, for the normal's nudge */
    bl_work_t *work;
    const bl_elem_t *e;  /* the element being scanned, and its line */
    int j;
} bl_ctx_t;

/* Pu x Pv of the world patch; where it vanishes (a collapsed edge) the
 * parameters move inward by 1e-6, 1e-5 ... 1e-3 until it does not. */
static vec3 bl_normal(const vec3 w[4][4], double scale, double u, double v)
{
    return nm_nudged_normal(w, u, v, 1e-10 * scale * scale, 1.001e-3);
}

/* bl_pixel_fn of the engine: depth test and shade pixel (i, C->j). */
static void put_pixel(void *ctx, int i, double u, double v)
{
    bl_ctx_t *C = ctx;
    const bl_elem_t *e = C->e;
    int j = C->j;
    bl_pt_t p;
    bl_eval(&e->s, u, v, &p);
    framebuffer_t *fb = C->fb;
    size_t k = (size_t)j * (size_t)fb->width + (size_t)i;
    C->st->span_pixels++;
    if (!((float)p.z < fb->depth[k]))
        return;
    C->st->pixels_written++;
    const vec3(*w)[4] = (const vec3(*)[4])C->ss->patches[e->pid].w;
    vec3 P = bz_eval_grid(w, u, v);
    vec3 n = bl_normal(w, C->scale[e->pid], u, v);
    double in = C->perpix ? shade_eval(&C->sp, n, C->cam->light_dir, v3_sub(C->cam->v.eye, P))
                          : shade_lambert(C->cam, C->o, n, P);
    nm_put_rgb(&fb->rgb[3 * k], in, C->o->colour);
    fb->depth[k] = (float)p.z;
    fb->mask[k] = 1;
}


static int cmp_inact(const void *a, const void *b)
{
    const bl_inact_t *x = a, *y = b;
    if (x->jfirst != y->jfirst)
        return x->jfirst < y->jfirst ? -1 : 1;
    return x->pid < y->pid ? -1 : x->pid > y->pid;
}

static int bl_render(const screen_scene_t *ss, const camera_t *cam, const render_opts_t *o, framebuffer_t *fb,
                     engine_stats_t *st, pl_diag_t *d)
{
    struct timespec t0;
    int lim_rc = engine_render_begin(ss, o, fb, st, &t0, d);
    if (lim_rc)
        return lim_rc;
    st->words_per_element = (sizeof(bl_elem_t) + 3) / 4;
    fb_clear(fb);
    bl_ctx_t C;
    memset(&C, 0, sizeof C);
    C.ss = ss;
    C.cam = cam;
    C.o = o;
    C.fb = fb;
    C.st = st;
    C.sp = render_opts_shade_params(o);
    C.perpix = o->shading == SHADE_PHONG || o->shading == SHADE_BLINN;
    bl_inact_t *in = NULL;
    bl_elem_t *act = NULL;
    size_t nin = 0, nact = 0, act_cap = 0, next_in = 0;
    int rc = PL_OK;
    if (ss->count > UINT32_MAX) {
        rc = PL_ERR_NOMEM;
        goto done;
    }
    C.scale = malloc((ss->count ? ss->count : 1) * sizeof *C.scale);
    in = malloc((ss->count ? ss->count : 1) * sizeof *in);
    if (!C.scale || !in || bl_work_new(&C.work)) {
        rc = PL_ERR_NOMEM;
        goto done;
    }
    /* The inactive list: each patch at the first scan line its control hull
     * reaches (the projected hull holds the perspective image: positive weights). */
    for (size_t k = 0; k < ss->count; k++) {
        const spatch_t *sp = &ss->patches[k];
        double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
        vec3 lo = v3(INFINITY, INFINITY, INFINITY), hi = v3(-INFINITY, -INFINITY, -INFINITY);
        for (int a = 0; a < 4; a++)
            for (int b = 0; b < 4; b++) {
                vec3 sc = camera_eye_to_screen(cam, camera_to_eye(cam, sp->w[a][b]));
                x0 = fmin(x0, sc.x);
                x1 = fmax(x1, sc.x);
                y0 = fmin(y0, sc.y);
                y1 = fmax(y1, sc.y);
                vec3 w = sp->w[a][b];
                lo = v3(fmin(lo.x, w.x), fmin(lo.y, w.y), fmin(lo.z, w.z));
                hi = v3(fmax(hi.x, w.x), fmax(hi.y, w.y), fmax(hi.z, w.z));
            }
        C.scale[k] = v3_len(v3_sub(hi, lo));
        double jf = ceil(y0 - 0.5), jl = floor(y1 - 0.5);
        if (!(x1 >= 0.5 && x0 <= fb->width - 0.5 && jl >= 0.0 && jf <= fb->height - 1.0 && jf <= jl)) {
            st->culled_pieces++;
            continue;
        }
        in[nin].pid = (uint32_t)k;
        in[nin].jfirst = (int32_t)fmax(jf, 0.0);
        in[nin].jlast = (int32_t)fmin(jl, fb->height - 1.0);
        nin++;
    }
    qsort(in, nin, sizeof *in, cmp_inact);
    int pstep = fb->height / 100 > 0 ? fb->height / 100 : 1;
    for (int j = 0; j < fb->height; j++) {
        while (next_in < nin && in[next_in].jfirst <= j) {
            if (pl_grow((void **)&act, &act_cap, nact + 1, sizeof *act)) {
                rc = PL_ERR_NOMEM;
                goto done;
            }
            bl_elem_t *e = &act[nact++];
            memset(e, 0, sizeof *e);
            e->pid = in[next_in].pid;
            e->jlast = in[next_in].jlast;
            bl_surf_persp(&e->s, cam, (const vec3(*)[4])ss->patches[e->pid].w);
            bl_track_init(&e->t, &e->s, &C.cnt);
            st->polygons++;
            next_in++;
        }
        uint64_t bytes = nact * sizeof(bl_elem_t) + (nin - next_in) * sizeof(bl_inact_t);
        if (bytes > st->peak_bytes)
            st->peak_bytes = bytes;
        if (nact > st->peak_active)
            st->peak_active = nact;
        C.j = j;
        for (size_t k = 0; k < nact; k++) {
            C.e = &act[k];
            if ((rc = bl_scan_line(C.work, &act[k].s, &act[k].t, j + 0.5, fb->width, put_pixel, &C, &C.cnt)))
                goto done;
        }
        /* Delete the elements whose last line this was (order kept: determinism). */
        size_t m = 0;
        for (size_t k = 0; k < nact; k++)
            if (act[k].jlast > j)
                act[m++] = act[k];
        nact = m;
        if (o->progress && ((j + 1) % pstep == 0 || j + 1 == fb->height))
            o->progress(o->progress_ctx, j + 1, fb->height);
    }
done:
    st->newton_iters = C.cnt.iters;
    st->newton_failures = C.cnt.failures;
    st->fallbacks = C.cnt.fallbacks;
    st->edges = C.cnt.edges;
    st->covered_pixels = fb_covered(fb);
    free(C.scale);
    bl_work_free(C.work);
    free(in);
    free(act);
    engine_render_time(st, &t0);
    if (rc)
        return pl_diag_set(d, rc, NULL, 0, "blinn engine: out of memory");
    return PL_OK;
}

const engine_t engine_blinn = {
    .name = "blinn",
    .summary = "Blinn (paper sec. 3): Newton iteration on the patches, scan line by scan line",
    .caps = 0,
    .render = bl_render,
};
