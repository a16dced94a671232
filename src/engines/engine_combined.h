/* engine_combined.h - the parts of engine "combined" (the algorithm the paper
 * proposes in sec. 6, docs/engine-combined.md) that the tests exercise directly.
 *
 * Inactive elements are procedural: a record of the source patch (an index into
 * the screen-space scene) and a dyadic parameter box in it; the control points
 * are derived from the source patch when the record is taken out of the store.
 * Active elements are surface pieces bounded by their four cubic boundary
 * curves, tracked scan line by scan line (Newton, bisection as the fallback).
 */
#ifndef PL_ENGINE_COMBINED_H
#define PL_ENGINE_COMBINED_H

#include <stdint.h>

#include "engine.h"

/* The procedural inactive element: source patch `src` (index in the
 * screen-space scene) and the box u in [u0, u0 + 1] / 2^ul, v in [v0, v0 + 1] /
 * 2^vl of its own parameters. ul, vl <= 31. */
typedef struct comb_rec {
    uint32_t src;
    uint32_t u0, v0;
    uint8_t ul, vl;
} comb_rec_t;

/* The control points of g restricted to the box of r (its src is not read):
 * ul midpoint splits in u (most significant bit of u0 first), then vl in v, by
 * bz_split_grid, so the result is bit for bit the grid a chain of halvings
 * reaches. out may not alias g. */
void comb_expand(const vec3 g[4][4], const comb_rec_t *r, vec3 out[4][4]);

/* The Bernstein coefficients (degree 5 x 5) of the screen Jacobian
 * J(u, v) = x_u y_v - x_v y_u of the grid s (x, y of each point). */
void comb_jacobian(const vec3 s[4][4], double j[6][6]);
/* +1 (or -1) when every coefficient of J is positive (negative), beyond a
 * relative 1e-9 of the largest: J then keeps its sign on the whole piece (convex
 * hull), the projection folds nowhere, there is no silhouette inside. Else 0. */
int comb_jacobian_sign(const vec3 s[4][4]);

/* The least-squares plane z = a x + b y + c through the 16 control points of s
 * and dev = the largest |z - plane| among them, which bounds the surface's
 * distance from the plane in depth (convex hull). Returns 0, or -1 when the
 * points' x, y are (nearly) collinear and the plane is not defined. */
int comb_plane_dev(const vec3 s[4][4], double *dev);

/* The normal cone of the world grid w: the smallest cosine between a
 * Bernstein coefficient of N = w_u x w_v (degree 5 x 5) and their axis (the
 * sum of the unit coefficients). Every normal of the piece is a positive
 * combination of the coefficients, so its angle to the axis is at most
 * acos(result). Coefficients that vanish (a pole) are skipped; -1 when all
 * vanish or they cancel. */
double comb_normal_cone(const vec3 w[4][4]);

/* The parameters 0 = t[0] < ... < t[n-1] = 1 that cut the cubic Bernstein
 * y[0..3] into pieces monotone in y (the zeros of y' in (0, 1), by the
 * quadratic formula). Returns n, 2..4. */
int comb_monotone_cuts(const double y[4], double t[4]);

/* Counters of the crossing solver. */
typedef struct comb_solve_stats {
    uint64_t newton_iters, newton_failures, fallbacks;
} comb_solve_stats_t;

/* The t in [ta, tb] with y(t) = yc, y (a cubic Bernstein) monotone on [ta, tb]
 * with yc between y(ta) and y(tb). Newton from the guess t0 (the previous scan
 * line's solution: the paper's first-order estimate is Newton's first step); if
 * it leaves [ta, tb] or has not converged to |y - yc| <= 1e-9 in 8 steps,
 * bisection on [ta, tb]. */
double comb_solve_y(const double y[4], double ta, double tb, double yc, double t0, comb_solve_stats_t *cs);

#endif
