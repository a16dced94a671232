/* bezier.h - double-precision Bernstein cubic and bicubic helpers (host side).
 * The fixed-point datapath in rtl_model/ has its own arithmetic; nothing here is shared. */
#ifndef PL_BEZIER_H
#define PL_BEZIER_H

#include "scene.h"
#include "vec3.h"

/* de Casteljau at t = 1/2 in the paper's form (Lane-Carpenter, CACM 1980, sec. 5):
 *   Q0 = P0, Q1 = (P0+P1)/2, Q2 = Q1/2 + (P1+P2)/4, Q3 = (Q2+R1)/2,
 *   R3 = P3, R2 = (P2+P3)/2, R1 = (P1+P2)/4 + R2/2, R0 = Q3.
 * q and r may not alias p. */
void bz_split_curve(const double p[4], double q[4], double r[4]);
double bz_eval_curve(const double p[4], double t);
/* The four cubic Bernstein weights at t: (1-t)^3, 3(1-t)^2 t, 3(1-t) t^2, t^3. */
void bz_bernstein(double t, double b[4]);

/* Split a 4x4 grid of vec3 (g[i][j], i = u index) at 1/2: dir 0 splits u, dir 1 splits v.
 * lo gets the half with the smaller parameter. */
void bz_split_grid(const vec3 g[4][4], int dir, vec3 lo[4][4], vec3 hi[4][4]);
vec3 bz_eval_grid(const vec3 g[4][4], double u, double v);
/* Partial derivatives of the grid's surface at (u,v). */
void bz_deriv_grid(const vec3 g[4][4], double u, double v, vec3 *du, vec3 *dv);

/* Distance from point p to the segment a-b (to a when a == b). */
double bz_dist_point_segment(vec3 p, vec3 a, vec3 b);
#endif
