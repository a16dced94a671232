/* engine.h - the engine interface: a renderer takes the screen-space scene and the
 * camera, fills a framebuffer and a stats record.
 *
 * Engines share this interface and nothing else: "float" (the double-precision
 * Lane-Carpenter reference in engine_float.c) shares no arithmetic with the
 * fixed-point model in rtl_model/. This header names no engine's own types:
 * - each engine declares what it can do as ENGINE_CAP_* flags, and
 *   engine_check_caps is the one place that refuses an option an engine lacks;
 * - an engine's own options and counters live in its extension structs (for
 *   engine rtl, rtl_opts_t and rtl_stats_t in src/rtl_host/engine_rtl.h), which
 *   begin with an engine_ext_t and hang off render_opts_t.ext and
 *   engine_stats_t.ext. An engine reads or fills only an extension that
 *   carries its own tag.
 */
#ifndef PL_ENGINE_H
#define PL_ENGINE_H

#include <stdint.h>
#include <time.h>

#include "camera.h"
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

/* Progress callback: lines done out of total. Engines call it at most ~100 times a frame. */
typedef void (*progress_fn)(void *ctx, int done, int total);

/* Rows [0, n) of fb->rgb are final: the engine writes them no more in this
 * render, so the caller may read them while the rest is drawn (the PNG is
 * encoded as the frame is drawn: image.h's png_stream). n only grows within a
 * render. n < 0: the frame failed, and the engine is about to clear the
 * framebuffer: the callee stops reading it before it returns. Engines whose
 * rows are final only at the end (every engine but rtl) never call it. */
typedef void (*rows_fn)(void *ctx, int n);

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

/* The projection the subdividing engines work in (--projection; engine rtl's
 * su.projection has the same values). */
typedef enum render_proj { RENDER_PROJ_EXACT = 0, RENDER_PROJ_AFFINE = 1 } render_proj_t;

typedef struct engine engine_t;

/* The head of an engine's extension struct: the engine it belongs to, and
 * (counters) whether that engine filled it in this render. */
typedef struct engine_ext {
    const engine_t *engine;
    int filled;
} engine_ext_t;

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
    const engine_ext_t *ext; /* the engine's own options (engine rtl: rtl_opts_t), or NULL */
    progress_fn progress;
    void *progress_ctx;
    rows_fn rows_done;  /* engine rtl: rows as LO finishes them (may be NULL) */
    void *rows_ctx;
    piece_sink_fn on_piece; /* rtl and float: called once per flat piece drawn (may be NULL) */
    void *piece_ctx;
    int cull_backfaces; /* float, combined: drop back-facing pieces (lcf_backfacing); default 0.
                           Engine rtl reads su.cull_backfaces in its hardware description */
    vis_mode_t visibility; /* --visibility: VIS_ZBUFFER (default), VIS_X_BEFORE_Z, VIS_Z_BEFORE_X */
    double alpha;       /* --alpha: scene-wide opacity in (0, 1] (default 1: opaque); below 1
                           needs VIS_Z_BEFORE_X (paper 2.1.3) */
    int aa;             /* --aa: sub-scan-line samples per pixel row (1 = off, default) */
    render_proj_t projection; /* --projection (engine float; rtl reads su.projection in hw):
                                 RENDER_PROJ_EXACT (default) subdivides the homogeneous control
                                 points, RENDER_PROJ_AFFINE the projected ones (the paper's) */
    double merge_depth; /* float, --alpha below 1: layers this close in zs are one surface
                           (default 512 x 2^-24, engine rtl's zb.merge_depth in the z format) */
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
    /* The engine's own counters, in storage the caller owns (engine rtl: rtl_stats_t,
       src/rtl_host/engine_rtl.h), or NULL. Not counted by the registry above. */
    engine_ext_t *ext;
} engine_stats_t;

/* What an engine can do beyond the common options (render_opts_t's defaults). */
enum {
    ENGINE_CAP_AA = 1u << 0,        /* --aa N > 1: sub-scan-line anti-aliasing */
    ENGINE_CAP_CULL = 1u << 1,      /* --cull-backfaces: it has pieces to cull */
    ENGINE_CAP_VIS = 1u << 2,       /* --visibility other than zbuffer, and --alpha below 1 */
    ENGINE_CAP_OBSERVE = 1u << 3,   /* --vcd, --trace, --per-line: a clocked pipeline to observe */
    ENGINE_CAP_HW = 1u << 4,        /* reads a hardware description (--hw, --hw-set): its flatness
                                       is su.flatness_px and its depth cap su.max_depth */
    ENGINE_CAP_STREAM = 1u << 5,    /* reads the scene once, in order: it may be projected lazily
                                       (src/scene/sstream.h) */
    ENGINE_CAP_EXACT_LEAVES = 1u << 6, /* a piece at the depth cap is solved exactly, not drawn
                                          as it is: depth_capped is no warning */
    ENGINE_CAP_PROJECTION = 1u << 7,   /* --projection: subdivides the homogeneous points (exact) or
                                          the projected ones (affine); the others draw the latter */
};

struct engine {
    const char *name;
    const char *summary;
    unsigned caps; /* ENGINE_CAP_* */
    int (*render)(const screen_scene_t *ss, const camera_t *cam, const render_opts_t *o,
                  framebuffer_t *fb, engine_stats_t *st, pl_diag_t *d);
};

/* The capabilities o asks of an engine: AA for aa > 1, CULL for cull_backfaces,
 * VIS for a visibility mode or alpha below 1 (the others are the caller's to add). */
unsigned render_opts_needs(const render_opts_t *o);

/* The one check of capabilities: PL_OK when eng has every flag in need, else
 * PL_ERR_USAGE with "OPTION needs engine A or B, not NAME" in d, naming the first
 * missing flag's option and the engines that have it. */
int engine_check_caps(const engine_t *eng, unsigned need, pl_diag_t *d);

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

/* A reference engine's render opens with engine_render_begin: engine_check_frame
 * of fb's size and o's --aa and tolerance (before any allocation), then the
 * monotonic clock into *t0 and ss's counts into st (patches, near-plane splits,
 * near-plane culled and capped). PL_OK or the check's code. It closes with
 * engine_render_time: st->time_ns, the time since *t0. */
int engine_render_begin(const screen_scene_t *ss, const render_opts_t *o, const framebuffer_t *fb,
                        engine_stats_t *st, struct timespec *t0, pl_diag_t *d);
void engine_render_time(engine_stats_t *st, const struct timespec *t0);

/* Shading shared by the host engines' corner computation: s * max(0, L.N) with N
 * oriented towards the eye at point p. n need not be unit; a zero n gives 0. */
double shade_lambert(const camera_t *cam, const render_opts_t *o, vec3 n, vec3 p);

/* o's shading model and its parameters (reflectance, gloss, exponent). */
shade_params_t render_opts_shade_params(const render_opts_t *o);

#endif
