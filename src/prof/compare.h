/* compare.h - compare one engine's render against a reference render
 * (engine float or the ray-cast ground truth), pixel by pixel and vertex by
 * vertex. Used by `patchline compare` and `patchline sweep`. */
#ifndef PL_COMPARE_H
#define PL_COMPARE_H

#include <stdint.h>
#include <stdio.h>

#include "camera.h"
#include "engine.h"
#include "engine_rtl.h"
#include "pl_error.h"
#include "scene.h"

typedef struct compare_opts {
    const engine_t *engine;     /* default engine_rtl */
    const engine_t *against;    /* engine_float or the raycast engine */
    const rtl_config_t *hw;     /* for rtl (NULL: defaults) */
    double flat_tol;            /* float's tolerance (rtl uses hw->su_flatness_px) */
    const shade_params_t *shade; /* shading model and material for both renders (NULL: Gouraud, s = 1) */
    vis_mode_t visibility;      /* --visibility for both renders (raycast: always opaque, ignores it) */
    double alpha;               /* --alpha for both renders; below 1 the reference must be float */
} compare_opts_t;

typedef struct compare_result {
    int width, height;
    uint64_t covered_pixels;     /* by the engine */
    uint64_t ref_covered_pixels; /* by the reference */
    uint64_t mismatch_pixels;    /* covered by exactly one of the two */
    uint64_t mismatch_silhouette;/* ... of them next to a reference silhouette (a 3x3 neighbour differs in the reference) */
    uint64_t mismatch_interior;  /* ... the others */
    uint64_t crack_pixels;       /* reference covers, engine does not, and the engine covers >= 3 of the 4 neighbours */
    double depth_err_max, depth_err_mean; /* |zs engine - zs ref| on pixels both cover */
    double psnr_db;              /* RGB over pixels both cover; +inf (written as 999) when identical */
    int max_abs_diff;            /* largest channel difference on pixels both cover */
    /* vertex errors of the engine's flat pieces (src/prof/vertexerr.h) */
    uint64_t pieces;
    double vertex_err_max_px, vertex_err_mean_px, vertex_err_p99_px;       /* against the true image */
    double quant_err_max_px, quant_err_mean_px, quant_err_p99_px;          /* against the approximation */
    double vertex_err_max_z, quant_err_max_z;
    double vertex_err_bound_px, vertex_err_bound_z; /* the largest per-corner bound drawn (rtl) */
    uint64_t bound_violations; /* rtl: corners whose quantisation error exceeds their own bound (0) */
    double proj_err_max_px;      /* the float engine's corners against the true image: the projection approximation */
    int max_level;
    /* the engine's own statistics */
    engine_stats_t st;
    rtl_stats_t rtl;             /* engine rtl's counters: rtl.ext.filled when rtl was the engine */
    double seconds;              /* host time of the whole comparison */
} compare_result_t;

/* Render the scene with both, fill r; optionally write a heat map PNG (colour
 * by kind: engine-only coverage, reference-only, cracks, depth error, shading
 * error). Returns 0 or a negative pl_err with d. */
int compare_run(const scene_t *scene, const camera_t *cam, const compare_opts_t *o, compare_result_t *r,
                const char *heatmap_path, pl_diag_t *d);
/* The pixel metrics alone (coverage, mismatch, cracks, depth error, PSNR, as
 * compare_run computes them) of frame fe against reference fr of the same
 * size, for callers that render the reference once and compare several
 * engines with it (bench/bench_engines.c). r is zeroed first. */
void compare_frames(const framebuffer_t *fe, const framebuffer_t *fr, compare_result_t *r);
int compare_write_json(const char *path, const compare_result_t *r, const char *scene, const compare_opts_t *o,
                       pl_diag_t *d);
void compare_print(FILE *f, const compare_result_t *r, const char *scene, const compare_opts_t *o);

/* CSV of one sweep row: the column names and a row (same order); the frame
 * size is not among them (the sweep writes it with the configuration). */
void compare_csv_header(FILE *f);
void compare_csv_row(FILE *f, const compare_result_t *r);

#endif
