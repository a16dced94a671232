/* numerics.h - the small numerical steps the reference engines share: a
 * pixel's intensity to 8 bits, a bracketed root by bisection, and a patch
 * normal that steps off a collapsed edge. Each is written once here so that
 * the engines that use it compute the same numbers the same way. */
#ifndef PL_NUMERICS_H
#define PL_NUMERICS_H

#include <stdint.h>

#include "vec3.h"

/* v in [0, 1] to 0..255, rounded to nearest; 0 for v <= 0 and NaN, 255 from 1. */
uint8_t nm_to8(double v);
/* px[0..2] = nm_to8 of intensity in times each of colour's channels. */
void nm_put_rgb(uint8_t px[3], double in, vec3 colour);

/* The real roots of a t^2 + b t + c, ascending, into r; returns their count
 * (0..2). Linear when |a| <= tiny (no root when also |b| <= tiny); a double
 * root (disc <= 0) counts as none, the sign does not change there. The
 * stable form: q = -(b + sgn(b) sqrt(disc)) / 2, the roots q/a and c/q. */
int nm_quad_roots(double a, double b, double c, double tiny, double r[2]);

/* Where the cubic eval(c, t) crosses level on [lo, hi], by bisection: f(t) =
 * eval(c, t) - level is monotone there and f(lo), f(hi) bracket 0. Halves
 * while the bracket is wider than width, at most max_iter times, and while a
 * double lies strictly inside it. Returns the first midpoint with |f| <= ftol
 * (ftol 0: an exact zero only), else the last bracket's midpoint. */
double nm_bisect(double (*eval)(const double c[4], double t), const double c[4], double level, double lo,
                 double hi, double ftol, double width, int max_iter);

/* Pu x Pv of the bicubic patch w at (u, v). Where |Pu x Pv| <= tiny or is not
 * finite (a collapsed edge, a pole) the parameters step towards the centre by
 * h = 1e-6, 1e-5, ... while h <= hmax, until it is not. The zero vector when
 * every step fails. Not unit. */
vec3 nm_nudged_normal(const vec3 w[4][4], double u, double v, double tiny, double hmax);

#endif
