/* vertexerr.h - exact vertex error of the flat pieces an engine drew.
 *
 * For each piece_rec_t, the corners' parameters are exact dyadic fractions of
 * the source patch. Two references, both in double:
 *   true    the object-space surface P(u,v) through the camera's real
 *           perspective (camera_to_eye + camera_eye_to_screen);
 *   approx  the Bezier patch of the projected control points at (u,v): the
 *           surface the paper's method draws (the projection approximation).
 * For engine float, corner - approx is rounding only (~1e-12) and corner - true
 * is the projection approximation's error; for engine rtl, corner - approx is
 * the pure quantisation error of the fixed-point datapath.
 * Errors: x, y in pixels (the larger of |dx|, |dy| per corner, and also the
 * Euclidean distance), z in depth units (zs).
 */
#ifndef PL_VERTEXERR_H
#define PL_VERTEXERR_H

#include <stddef.h>
#include <stdint.h>

#include "camera.h"
#include "engine_rtl.h"
#include "scene.h"

/* A distribution of non-negative samples: max, mean, 99th percentile. Keeps
 * every sample (bounded by the pieces a frame draws). */
typedef struct err_dist {
    double *v;
    size_t n, cap;
    double sum, max;
} err_dist_t;

void err_dist_add(err_dist_t *d, double x);
double err_dist_mean(const err_dist_t *d);
double err_dist_p99(err_dist_t *d); /* sorts in place */
void err_dist_free(err_dist_t *d);

typedef struct vertex_err {
    const scene_t *scene;   /* object space, the one the camera projected */
    const camera_t *cam;
    uint64_t pieces, corners;
    err_dist_t true_px, true_z;     /* against the true perspective image */
    err_dist_t approx_px, approx_z; /* against the projected-control-point surface */
    double true_l2_max, approx_l2_max; /* the largest Euclidean distance in x, y (pixels) */
    /* Records whose source patch has a control point behind the near plane:
     * camera_project_scene split it in world space and projected each piece,
     * so no single projected-control-point surface exists for it; such
     * corners are left out of approx_* (still in true_*). */
    uint64_t approx_skipped;        /* corners */
    /* Set by the caller for an engine that subdivides the homogeneous control
     * points (--projection exact): the surface it draws is the true image, so
     * approx_* measure against the true image too (never skipped). */
    int exact;
    uint64_t bad_records;           /* pid out of the scene or range not a dyadic box in [0,1]^2: ignored */
    int oom;                        /* an allocation failed: the results are incomplete */
    /* private: the projected control points of each source patch, computed
     * on first use (proj_state 0 not yet, 1 done, 2 reaches behind the near plane) */
    vec3 (*proj)[4][4];
    uint8_t *proj_state;
} vertex_err_t;

void vertex_err_init(vertex_err_t *ve, const scene_t *scene, const camera_t *cam);
/* A piece_sink_fn: ctx is a vertex_err_t. */
void vertex_err_sink(void *ctx, const piece_rec_t *r);
void vertex_err_free(vertex_err_t *ve);

/* The analytical bound (docs/fixed-point.md) on the quantisation error of a
 * corner at subdivision level L for configuration c: in pixels (max norm of
 * x, y) and in depth units. */
double vertex_err_bound_px(const rtl_config_t *c, int level);
double vertex_err_bound_z(const rtl_config_t *c, int level);
/* The largest |corner error| in LSB after a splits in u and b in v (any
 * order): the interval recurrence of docs/fixed-point.md. */
double vertex_err_bound_lsb(const rtl_config_t *c, int a, int b);
/* The same for the piece of parameter box (u0, ul, v0, vl), whose halves are
 * known (the a-th u split took bit ul - a of u0): tighter. */
double vertex_err_bound_lsb_box(const rtl_config_t *c, uint32_t u0, int ul, uint32_t v0, int vl);
/* The bound of corner k of record r (its own ul, vl; with su.projection =
 * exact through the divide, from the corner's datapath H, r->hq[k]). */
void vertex_err_corner_bound(const rtl_config_t *c, const piece_rec_t *r, int k, double *bpx, double *bz);

#endif
