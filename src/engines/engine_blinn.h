/* engine_blinn.h - Blinn's scan-line algorithm (Lane, Carpenter, Whitted & Blinn,
 * CACM 1980, sec. 3): the surface's image functions and the paper's Newton
 * systems, exposed for the unit tests. docs/engine-blinn.md describes the engine.
 *
 * A bl_surf_t is one patch's image: screen X(u,v), Y(u,v) in pixels (y down)
 * and depth zs(u,v), either
 *   perspective  (bl_surf_persp) the true image of the world-space patch:
 *                X = cx + f ex/ez, Y = cy - f ey/ez, zs = 1 - znear/ez with
 *                (ex, ey, ez) the eye-space bicubic; rational in u, v. The engine
 *                uses this one.
 *   polynomial   (bl_surf_poly) X, Y, zs are the bicubic of the given control
 *                points' x, y, z directly (the tests' closed-form surfaces).
 *
 * Every solver counts its Newton iterations and failures in a bl_count_t and
 * never allocates. Parameters live in [0,1]^2.
 */
#ifndef PL_ENGINE_BLINN_H
#define PL_ENGINE_BLINN_H

#include <stdint.h>

#include "camera.h"
#include "engine.h"

typedef struct bl_surf {
    int persp;          /* 1: perspective, 0: polynomial (see above) */
    vec3 n[4][4];       /* eye-space (perspective) or screen-space control points */
    double f, cx, cy, znear;
} bl_surf_t;

/* The image at one (u, v). zn is the Z component of the screen-space normal,
 * Xu Yv - Xv Yu: the paper's Zn, zero on a silhouette (and on a collapsed edge). */
typedef struct bl_pt {
    double x, y, z;
    double xu, xv, yu, yv;
    double zn;
} bl_pt_t;

typedef struct bl_count {
    uint64_t iters;     /* Newton iterations (every system, the tracer's corrector included) */
    uint64_t failures;  /* Newton solves that did not converge */
    uint64_t fallbacks; /* solves finished by the fallback method */
    uint64_t edges;     /* edge points (boundary or silhouette) with no predecessor on the line above */
    /* the fallbacks by kind (they sum to fallbacks) */
    uint64_t fb_pixel;  /* X scan: bisection along the chord */
    uint64_t fb_root;   /* boundary root: a bisection step */
    uint64_t fb_sil;    /* silhouette: the chord's midpoint */
    uint64_t fb_exit;   /* tracer: no crossing where the curve left the square; step clipped */
    uint64_t fb_trace;  /* tracer: grad Y = 0 (collapsed edge, cusp); last direction kept */
} bl_count_t;

#define BL_NEWTON_MAX 16   /* iterations per solve, at most */
#define BL_TOL_PX 1e-7     /* |residual| in pixels a converged X/Y solve reaches */

void bl_surf_persp(bl_surf_t *s, const camera_t *cam, const vec3 w[4][4]);
void bl_surf_poly(bl_surf_t *s, const vec3 p[4][4]);
void bl_eval(const bl_surf_t *s, double u, double v, bl_pt_t *p);

/* The X scan: X(u,v) = xs, Y(u,v) = ys from the guess in *u, *v. Returns 1 and
 * the solution when it converges (|residual| <= BL_TOL_PX), 0 otherwise (then *u,
 * *v are unspecified). A Jacobian that is singular (|Zn| below 1e-12 of the
 * partials' scale) fails at once. */
int bl_newton_xscan(const bl_surf_t *s, double xs, double ys, double *u, double *v, bl_count_t *c);

/* A silhouette point on the scan line: Y = ys, Zn = 0 (Zn's row of the
 * Jacobian by central differences). Same contract. */
int bl_newton_silhouette(const bl_surf_t *s, double ys, double *u, double *v, bl_count_t *c);

/* A local Y maximum, minimum or saddle: Yu = Yv = 0 (Hessian by central
 * differences). Same contract; *kind is +1 for a minimum of Y (the top of a
 * bump on screen, y down), -1 for a maximum, 0 for a saddle or a degenerate point. */
int bl_newton_extremum(const bl_surf_t *s, double *u, double *v, int *kind, bl_count_t *c);

/* Boundary curve `edge` (0: u = 0, 1: u = 1, 2: v = 0, 3: v = 1) against the scan
 * line Y = ys, the paper's equations (a)-(d): (Y - ys) ez is a cubic in the
 * edge's parameter t, isolated by Bernstein subdivision (an interval whose
 * coefficients change sign once holds one root) and solved in each interval by
 * Newton from prev[k] when one of the nprev previous roots lies in it, else
 * from the interval's secant point; a Newton step that leaves the interval is
 * replaced by bisection (counted as a fallback). Writes the roots in increasing
 * t to t[0..cap) and returns their number. new_edges (may be NULL) gets the
 * number of roots with no previous root in their interval. */
int bl_boundary_roots(const bl_surf_t *s, int edge, double ys, const double *prev, int nprev, double *t, int cap,
                      int *new_edges, bl_count_t *c);

/* One pixel of the X scan on a traced chord: the scan-line curve runs from
 * (ua, va) to (ub, vb) with X(a) <= xs <= X(b) or the reverse. Newton from the
 * guess (gu, gv) (the previous pixel's solution: coherence along the line),
 * then from the chord's secant point; the solution must lie in [0,1]^2 and
 * within one chord length of the chord. When both fail, the fallback:
 * bisection on X along the chord, then projection onto Y = ys along grad Y
 * (counted in c->fallbacks). Returns 1 for Newton, 2 for the fallback. */
int bl_solve_pixel(const bl_surf_t *s, double xs, double ys, double ua, double va, double ub, double vb, double gu,
                   double gv, int have_guess, double *u, double *v, bl_count_t *c);

/* ---- one scan line of one patch (the engine's inner loop, exposed for tests) ---- */

#define BL_MAX_ROOTS 3      /* a cubic edge meets the scan plane at most 3 times */
#define BL_MAX_SIL 16       /* silhouette points kept per patch for the next line */
#define BL_MAX_EXT 8        /* local Y extrema kept per patch */

typedef struct bl_ext {
    double u, v, y;   /* the extremum and its Y */
    int kind;         /* +1 minimum of Y (its loops lie below, ys > y), -1 maximum */
    int have;         /* a point on its loop is known from the line above */
    double pu, pv;
} bl_ext_t;

/* What a patch carries from one scan line to the next: the coherence. */
typedef struct bl_track {
    uint8_t collapsed[4];             /* edge (as in bl_boundary_roots) is a single point */
    uint8_t nroot[4];
    double root[4][BL_MAX_ROOTS];     /* the line above's boundary roots per edge */
    uint32_t nsil;
    double sil[BL_MAX_SIL][2];        /* the line above's silhouette points (u, v) */
    uint32_t next;
    bl_ext_t ext[BL_MAX_EXT];         /* the patch's interior Y maxima and minima */
} bl_track_t;

/* Called once per pixel centre (i + 0.5, ys) the patch covers, with its (u, v). */
typedef void (*bl_pixel_fn)(void *ctx, int i, double u, double v);

typedef struct bl_work bl_work_t; /* scratch: the traced curves */
int bl_work_new(bl_work_t **w);   /* PL_OK or PL_ERR_NOMEM */
void bl_work_free(bl_work_t *w);

/* Optional: told each edge point (a span's end) as the scan finds them, at
 * screen x and depth zs on the line: silhouette 1 for a silhouette point
 * (Y = ys, Zn = 0), 0 for a boundary point (equations (a)-(d)). Each point
 * once, hidden or not. fn NULL: none (the default). */
typedef void (*bl_edge_fn)(void *ctx, int silhouette, double x, double zs);
void bl_work_set_edge_fn(bl_work_t *w, bl_edge_fn fn, void *ctx);

/* A patch becomes active: its collapsed edges, and its local Y extrema by
 * Newton from a 6 x 6 grid of starts (a start that wanders off is not counted
 * as a failure: most do). */
void bl_track_init(bl_track_t *t, const bl_surf_t *s, bl_count_t *c);

/* Scan line ys of surface s: the pixels i in [0, width) whose centres the
 * patch covers, each once per sheet of the surface over it, through fn. Lines
 * must come in increasing ys for the coherence to help (any order is correct).
 * Returns PL_OK or PL_ERR_NOMEM. */
int bl_scan_line(bl_work_t *w, const bl_surf_t *s, bl_track_t *t, double ys, int width, bl_pixel_fn fn, void *ctx,
                 bl_count_t *c);

#endif
