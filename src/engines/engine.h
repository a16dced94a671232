/* engine.h - the engine interface: a renderer takes the screen-space scene and the
 * camera, fills a framebuffer and a stats record.
 *
 * Engines share this interface and nothing else: "float" (the double-precision
 * Lane-Carpenter reference in engine_float.c) shares no arithmetic with the
 * fixed-point model in rtl_model/.
 */
#ifndef PL_ENGINE_H
#define PL_ENGINE_H

#include <stdint.h>

#include "camera.h"
#include "pipeline.h"
#include "pl_error.h"
#include "shading.h"

typedef struct framebuffer {
    int width, height;
    uint8_t *rgb;   /* width*height*3, RGB888, row 0 at the top; linear intensity */
    float *depth;   /* width*height screen depth zs (smaller is nearer); 1.0 where empty */
    uint8_t *mask;  /* width*height, 1 where a surface was drawn */
    float *cov;     /* NULL (fb_alloc), or width*height set by the caller (fb_alloc_cov): engines
                       float and rtl write each pixel's coverage in [0, 1] there, the fraction of
                       its --aa samples covered (0 or 1 without anti-aliasing) */
} framebuffer_t;

int fb_alloc(framebuffer_t *fb, int width, int height);
/* As fb_alloc, but the planes are left uninitialised: for a framebuffer
 * handed straight to an engine's render, which sets every pixel of rgb,
 * depth and mask (engine rtl writes them all; the others fb_clear first).
 * Saves writing (and faulting in) the planes twice at large sizes. */
int fb_alloc_uninit(framebuffer_t *fb, int width, int height);
void fb_clear(framebuffer_t *fb);
void fb_free(framebuffer_t *fb);
/* Adds the optional coverage plane (fb->cov), cleared to 0; PL_ERR_NOMEM. */
int fb_alloc_cov(framebuffer_t *fb);
uint64_t fb_covered(const framebuffer_t *fb);

/* An observer of engine rtl's pipeline (waveforms, traces, per-line profiles):
 * step() is called after every advance of the clock by `cycles` cycles: 1 for
 * a tick, more for a quiet stretch (rtl_pipe_step). Within a quiet stretch no
 * FIFO is pushed or popped and no memory transfer starts or ends; each unit's
 * counters grow by `cycles` in total, in one state, or in two when the unit
 * finishes an internal operation inside the stretch (busy, then the state it
 * waits in: SG's set-up, SU's shading). The observer reads the pipeline; it
 * must not change it. */
typedef struct rtl_observer {
    void (*begin)(void *ctx, const rtl_pipe_t *p);
    void (*step)(void *ctx, const rtl_pipe_t *p, uint64_t cycles);
    void (*end)(void *ctx, const rtl_pipe_t *p);
    void *ctx;
} rtl_observer_t;
#define RENDER_MAX_OBSERVERS 4

/* Progress callback: lines done out of total. Engines call it at most ~100 times a frame. */
typedef void (*progress_fn)(void *ctx, int done, int total);

/* A flat piece as an engine drew it, for exact vertex errors (src/prof/vertexerr.h).
 * Its parameter range in source patch `pid` (the index in the object-space
 * scene) is the dyadic box u in [u0, u0 + 1] / 2^ul, v in [v0, v0 + 1] / 2^vl;
 * corners k = 0..3 are at parameters (u_lo, v_lo), (u_hi, v_lo), (u_hi, v_hi),
 * (u_lo, v_hi), in screen x, y (pixels) and zs as the engine computed them. */
typedef struct piece_rec {
    uint32_t pid;
    uint32_t u0, v0;
    uint8_t ul, vl;
    double x[4], y[4], z[4];
    double hq[4]; /* engine rtl with su.projection = exact: each corner's H as the datapath
                     held it (normalised, <= 1), for the bound through the divide; else 0 */
} piece_rec_t;
typedef void (*piece_sink_fn)(void *ctx, const piece_rec_t *r);

/* Visibility along a scan line (paper 2.1.1-2.1.3). */
typedef enum vis_mode { VIS_ZBUFFER = 0, VIS_X_BEFORE_Z, VIS_Z_BEFORE_X } vis_mode_t;

typedef struct render_opts {
    double flat_tol;    /* flatness tolerance in pixels (default 0.5) */
    int max_depth;      /* subdivision depth cap (default 24) */
    double reflectance; /* s in s * max(0, L.N) */
    shade_model_t shading; /* SHADE_GOURAUD (default), SHADE_PHONG, SHADE_BLINN (every engine;
                              rtl: ZB's shader variants, rtl_model/zb_shade.h). docs/shading.md */
    double gloss;       /* g, in [0, 1] (default 0.5): phong and blinn only */
    double exponent;    /* n, in [1, 1000] (default 40): phong and blinn only */
    vec3 colour;        /* surface colour, linear, each in [0,1] */
    const rtl_config_t *hw; /* hardware description for engine rtl (NULL: defaults) */
    int rtl_tick_each_cycle; /* engine rtl: no skipping of quiet stretches (same results, slower) */
    int rtl_wide_slots;      /* engine rtl: keep patch memory as rtl_piece_t records even when the
                                scene fits narrow ones (rtl_model/ps.h; same results, twice the memory) */
    const rtl_observer_t *observers[RENDER_MAX_OBSERVERS]; /* engine rtl; NULL-padded */
    progress_fn progress;
    void *progress_ctx;
    piece_sink_fn on_piece; /* rtl and float: called once per flat piece drawn (may be NULL) */
    void *piece_ctx;
    int cull_backfaces; /* float: drop back-facing pieces (lcf_backfacing); default 0. Engine
                           rtl reads su.cull_backfaces in hw instead */
    vis_mode_t visibility; /* --visibility: VIS_ZBUFFER (default), VIS_X_BEFORE_Z, VIS_Z_BEFORE_X */
    double alpha;       /* --alpha: scene-wide opacity in (0, 1] (default 1: opaque); below 1
                           needs VIS_Z_BEFORE_X (paper 2.1.3) */
    int aa;             /* --aa: sub-scan-line samples per pixel row (1 = off, default) */
    rtl_projection_t projection; /* --projection (engine float; rtl reads su.projection in hw):
                                    RTL_PROJ_EXACT (default) subdivides the homogeneous control
                                    points, RTL_PROJ_AFFINE the projected ones (the paper's) */
} render_opts_t;

void render_opts_default(render_opts_t *o);

/* Engine statistics. Every field is registered once in stats.c with a name and a
 * description; the text summary and the JSON read that registry. */
typedef struct engine_stats {
    uint64_t patches;        /* screen-space patches given to the engine */
    uint64_t near_splits;    /* host splits at the near plane */
    uint64_t near_culled;    /* pieces culled behind the near plane */
    uint64_t splits;         /* de Casteljau splits (one split makes two pieces) */
    uint64_t flat_pieces;    /* pieces accepted as flat */
    uint64_t culled_pieces;  /* pieces dropped: off screen or covering no sample line */
    uint64_t backface_culled; /* pieces dropped as back-facing (culling on; not in culled_pieces) */
    uint64_t rebucketed;     /* pieces sent back to the Y-sorted store */
    uint64_t depth_capped;   /* pieces made polygons because the depth cap was hit */
    uint64_t max_depth;      /* deepest subdivision level reached */
    uint64_t polygons;       /* flat-piece polygons put in the active list */
    uint64_t peak_active;    /* most polygons active on one scan line */
    uint64_t peak_store;     /* most pieces waiting in the Y-sorted store */
    uint64_t span_pixels;    /* pixel samples inside polygons (depth tests) */
    uint64_t pixels_written; /* depth tests passed: writes to the scanline buffer */
    uint64_t covered_pixels; /* pixels covered in the final image */
    uint64_t time_ns;        /* wall time of the engine's render call */
    /* memory and the other algorithms (engines blinn, whitted, combined; others where they apply) */
    uint64_t peak_bytes;     /* peak bytes of the engine's working store (active + inactive elements) */
    uint64_t words_per_element; /* 32-bit words per stored element (the paper's figure of merit) */
    uint64_t newton_iters;   /* Newton iterations */
    uint64_t newton_failures;/* Newton solves that did not converge */
    uint64_t fallbacks;      /* solves finished by the fallback method */
    uint64_t edges;          /* edges created */
    uint64_t silhouette_defaults; /* silhouette generator 'defaults' handled (paper sec. 4) */
    uint64_t aa_samples;     /* anti-aliasing (--aa N): N * N samples per pixel; 0 when off. With it,
                                span_pixels and pixels_written count samples */
    /* visibility modes (--visibility x-before-z | z-before-x; docs/visibility.md): engines float and rtl */
    uint64_t vis_spans;          /* spans buffered per line instead of z-buffered */
    uint64_t vis_sort_compares;  /* sort compares: by left end, and (z-before-x) per segment by depth */
    uint64_t vis_isect_tests;    /* span intersection tests (a division each in rtl) */
    uint64_t vis_depth_compares; /* x-before-z: depth compares where the visible span is chosen */
    uint64_t vis_segments;       /* z-before-x: segments painted far to near */
    uint64_t vis_overdraw;       /* painted pixels painted over later on the same line */
    /* engine rtl only (has_hw): the hardware counters and the host's quantisation */
    int has_hw;
    rtl_report_t hw;
    rtl_config_t hw_cfg;       /* the effective configuration */
    uint64_t fmt_overflow[4];  /* values that did not fit: xy, z, w, a */
    uint64_t guard_splits;     /* host splits to fit the xy format's range */
    uint64_t guard_dropped;    /* pieces dropped still out of range at the cap */
} engine_stats_t;

typedef struct engine {
    const char *name;
    const char *summary;
    int (*render)(const screen_scene_t *ss, const camera_t *cam, const render_opts_t *o,
                  framebuffer_t *fb, engine_stats_t *st, pl_diag_t *d);
} engine_t;

extern const engine_t engine_float;
extern const engine_t engine_rtl;
/* Ground truth: per-pixel ray casting against the object-space patches (src/engines/engine_raycast.c). */
extern const engine_t engine_raycast;
/* Blinn's algorithm (paper sec. 3): Newton iteration per scan line (src/engines/engine_blinn.c). */
extern const engine_t engine_blinn;
/* The paper's proposed algorithm (sec. 6): curved-edge active pieces, procedural inactive records
 * (src/engines/engine_combined.c, docs/engine-combined.md). */
extern const engine_t engine_combined;
/* Whitted's algorithm (paper sec. 4): cubic edges and silhouettes (src/engines/engine_whitted.c). */
extern const engine_t engine_whitted;
/* NULL-terminated. */
extern const engine_t *const engine_list[];
const engine_t *engine_find(const char *name);
#define ENGINE_DEFAULT "rtl"

/* The frame's sample budget: width x height x aa^2 samples (aa: --aa N, 1
 * when off) at most engine_sample_limit, ENGINE_MAX_SAMPLES (2^28, 16384 x
 * 16384 without anti-aliasing) unless a harness lowers it. Every engine and
 * every command checks it before it allocates a frame. */
#define ENGINE_MAX_SAMPLES (UINT64_C(1) << 28)
extern uint64_t engine_sample_limit;

/* The limits every engine checks before it allocates or subdivides anything:
 * the sample budget for a width x height frame at aa sub-samples a side, and
 * the flatness tolerance tol in [PL_TOL_MIN_PX, 64] (the lower bound bounds
 * the subdivision work). PL_OK, or PL_ERR_RANGE with a message in d that
 * names the options (--size, --aa, --tolerance / su.flatness_px). */
int engine_check_frame(int width, int height, int aa, double tol, pl_diag_t *d);

/* Shading shared by the host engines' corner computation: s * max(0, L.N) with N
 * oriented towards the eye at point p. n need not be unit; a zero n gives 0. */
double shade_lambert(const camera_t *cam, const render_opts_t *o, vec3 n, vec3 p);

/* o's shading model and its parameters (reflectance, gloss, exponent). */
shade_params_t render_opts_shade_params(const render_opts_t *o);

#endif
