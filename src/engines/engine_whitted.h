/* engine_whitted.h - the pieces of engine "whitted" (Whitted's algorithm,
 * Lane, Carpenter, Whitted & Blinn, CACM 1980, sec. 4) that the tests drive
 * directly: the curvature rule for interior edges, iso-parameter edges, monotone
 * splitting, the edge / scan-line intersection (Newton with a binary-search
 * fallback), the silhouette generator and its Hermite approximation.
 * docs/engine-whitted.md describes the whole engine.
 *
 * Conventions: a cubic is held in the power basis of its parameter t,
 *     c[0] + c[1] t + c[2] t^2 + c[3] t^3,
 * as the paper's [t^3 t^2 t 1] M P; an edge's curve has one such cubic for each
 * of screen x, y (pixels, y down) and zs. Patches are 4x4 grids g[i][j] with i
 * the u index (spatch_t.s). Everything is double; nothing here allocates.
 */
#ifndef PL_ENGINE_WHITTED_H
#define PL_ENGINE_WHITTED_H

#include <stdint.h>

#include "camera.h"
#include "engine.h"

#define WH_MAX_K 16 /* interior edges: at most WH_MAX_K intervals in u and in v */

/* An edge's curve: x, y (pixels), zs as cubics in its parameter t, the
 * paper's 12 curve coefficients. The other 12 of the paper's module, the cubic
 * approximation of the world-space normal, are held per monotone piece of the
 * edge in the engine (docs/engine-whitted.md says why). */
typedef struct wh_edge {
    double p[3][4];
} wh_edge_t;

/* Counters of the intersection processor. */
typedef struct wh_count {
    uint64_t newton_iters;    /* Newton steps taken */
    uint64_t newton_failures; /* solves where Newton left [t0, t1], met y' = 0 or did not converge */
    uint64_t fallbacks;       /* solves finished by binary search (= newton_failures here) */
} wh_count_t;

double wh_cubic_eval(const double c[4], double t);
double wh_cubic_deriv(const double c[4], double t);

/* The curvature rule (paper 4.1: interior edges at k_u, k_v for patches that
 * are too curved): the fewest intervals m (in u) and n (in v), each in
 * [1, WH_MAX_K], such that every iso-curve piece of parameter length 1/m
 * (1/n) deviates from its chord by at most tol pixels. A cubic Bezier with
 * second differences D = max |P[k] - 2 P[k+1] + P[k+2]| has |f''| <= 6 D, so a
 * piece of length h deviates at most h^2/8 * 6 D = 0.75 D h^2 from its chord;
 * D is taken in screen x, y (max norm) and in depth / zscale (depth as pixels,
 * as the float engine's flatness test). */
void wh_interior_edges(const spatch_t *p, double tol, int *m, int *n);

/* The screen-space iso-curve of patch g as a cubic in its free parameter:
 * dir 0: f(t, c) (u free, v = c), dir 1: f(c, t). out[k] is coordinate k. */
void wh_iso_curve(const vec3 g[4][4], int dir, double c, double out[3][4]);

/* Monotone splitting (paper 4.2): the y extrema of cubic y on (t0, t1), from
 * the quadratic formula on y'(t) = 0, in ascending order between t0 and t1:
 * out[0] = t0, then the interior roots, then t1. Returns the number of values
 * written (2, 3 or 4); consecutive values bound pieces monotone in y. A root
 * of multiplicity two (an inflection with y' = 0) is not an extremum and is
 * not returned. */
int wh_monotone_split(const double y[4], double t0, double t1, double out[4]);

/* The scan-line intersection (paper 4.2): t in [t0, t1] with y(t) = yc, for
 * y monotone on [t0, t1] and yc between y(t0) and y(t1). Newton from seed
 * (clamped into [t0, t1]; the caller passes the previous line's solution,
 * whose first step is the paper's first-order estimate t - (y(t) - yc) / y'(t)),
 * at most 8 steps, converged when |y(t) - yc| <= 1e-9 px. Should a step leave
 * [t0, t1], meet y' = 0 or not converge, a binary search finishes the solve
 * (counted in c->newton_failures and c->fallbacks). */
double wh_solve_y(const double y[4], double t0, double t1, double yc, double seed, wh_count_t *c);

/* The z component of the screen-space normal, x_u y_v - x_v y_u: zero on the
 * silhouette (paper 4.1: "the curve on the surface for which the z component
 * of the normal vector is zero"). */
double wh_nz(const vec3 g[4][4], double u, double v);

/* What the silhouette generator found on a subpatch [u0, u1] x [v0, v1]. */
typedef enum wh_sil_kind {
    WH_SIL_NONE = 0,      /* no silhouette: Nz keeps its sign */
    WH_SIL_SPAN,          /* two crossings on two different sides: an approximating segment */
    WH_SIL_DEF_ONCE,      /* defaults: the boundary is crossed once (an odd count) */
    WH_SIL_DEF_MANY,      /* defaults: crossed more than twice */
    WH_SIL_DEF_SIDE,      /* defaults: one side crossed more than once */
    WH_SIL_DEF_INSIDE,    /* defaults: the silhouette lies inside (Nz changes sign inside only) */
} wh_sil_kind_t;

typedef struct wh_sil {
    wh_sil_kind_t kind;
    int count;            /* boundary crossings found */
    int side[2];          /* WH_SIL_SPAN: the sides crossed (0 v = v0, 1 u = u1, 2 v = v1, 3 u = u0) */
    double u[2], v[2];    /* WH_SIL_SPAN: the crossings, in patch parameters */
} wh_sil_t;

/* The silhouette generator on one subpatch: sign changes of Nz along the four
 * sides (WH_SIL_SAMPLES samples a side, each change refined by bisection) and
 * on an interior grid. Samples with |Nz| <= 1e-10 S^2, S the control net's
 * screen extent (a collapsed edge, a pole, rounding), carry no sign and are
 * skipped. Returns out->kind. */
#define WH_SIL_SAMPLES 16
wh_sil_kind_t wh_silhouette_find(const vec3 g[4][4], double u0, double u1, double v0, double v1, wh_sil_t *out);

/* The paper's Hermite interpolant of the silhouette between (ua, va) and
 * (ub, vb): p(t) = [t^3 t^2 t 1] M [f(a); f(b); a_u f_u(a) + a_v f_v(a);
 * b_u f_u(b) + b_v f_v(b)], with du = ub - ua, dv = vb - va,
 * |a_u'| = |du| / (|du| + |dv|), |a_v'| = 1 - |a_u'|, scaled by the arclength
 * sqrt(du^2 + dv^2), signs those of du and dv, and beta = alpha. out is the
 * screen-space cubic (x, y, zs); *k, when not NULL, gets the parameter speed
 * sqrt(du^2 + dv^2) / (|du| + |dv|) of the implied parameter path (the chord,
 * run as h(t) = k t + (3 - 3k) t^2 + (2k - 2) t^3). */
void wh_silhouette_hermite(const vec3 g[4][4], double ua, double va, double ub, double vb, double out[3][4],
                           double *k);

/* Draws the frame's stored edge pieces over fb (which may hold a render) as
 * engine whitted builds them with options o: boundary edges white, interior
 * edges (k_u, k_v and default splits) blue, silhouette segments red. For
 * pictures (bench/bench_whitted.c); returns PL_OK or PL_ERR_NOMEM. */
int wh_edge_overlay(const screen_scene_t *ss, const camera_t *cam, const render_opts_t *o, framebuffer_t *fb);

#endif
