/* engine_float.h - internals of the double-precision Lane-Carpenter engine that
 * tests exercise directly. */
#ifndef PL_ENGINE_FLOAT_H
#define PL_ENGINE_FLOAT_H

#include "camera.h"
#include "engine.h"

/* The flatness measure, mirroring the hardware's (rtl_model/su.h) in double:
 * the largest deviation of a control point from the bilinear interpolant of the
 * corners at its (i/3, j/3), in screen x,y (pixels, max norm) and in depth. It
 * bounds the surface's distance from that interpolant (convex combination). */
void lcf_deviation(const spatch_t *p, double *dxy, double *dz);
/* 1 if flat: dxy <= tol and dz <= ztol. Else 0 and *dir = the direction to split
 * (0 = u, 1 = v): the family of curves deviating more from their chords, in x,y
 * when the x,y test failed, else in z. */
int lcf_flat(const spatch_t *p, double tol, double ztol, int *dir);
/* The same for the rational piece of the homogeneous points h (SU's exact test,
 * rtl_model/su.c, in double; docs/fixed-point.md): with S = H00 P - P00 H (x,
 * y), D the deviations (9 P - corner weights) of S and H, flat in x,y iff
 * h_min max|D^S| + max|S| max|D^H| <= 9 tol H00 hc_min h_min for x and y, and
 * in depth iff hn max|D^H| <= 9 ztol h_min hc_min; the direction from the chord
 * deviations of S (x,y failed) or H. */
int lcf_flat_exact(const spatch_t *p, double tol, double ztol, int *dir);

/* The world-space normal at corner (ci, cj), ci, cj in {0, 3}, not normalised,
 * from the corner's own control points; skips collapsed edges (the teapot lid's
 * poles) to the next distinct control point; never zero unless the whole piece
 * is a point. */
vec3 lcf_corner_normal(const vec3 w[4][4], int ci, int cj);

/* The back-face test, SU's (rtl_model/su.h) in double: 1 if for each of the 9
 * control-net quads the projected diagonals d1 = s(i+1,j+1) - s(i,j), d2 =
 * s(i,j+1) - s(i+1,j) have d1.x d2.y - d1.y d2.x > 0 (screen y down: the quad's
 * dP/du x dP/dv faces away from the eye). Strict: an edge-on quad keeps the piece. */
int lcf_backfacing(const spatch_t *p);

#endif
