/* camera.h - object space -> eye space -> perspective -> screen space, in double.
 *
 * Eye space: origin at the eye, +x right, +y up, +z forward (eye depth ze > 0 in
 * front). Screen space: x to the right and y DOWN, in pixels; the image covers
 * [0,W] x [0,H], pixel (i,j) is the unit square with centre (i+0.5, j+0.5), and
 * the optical axis passes through (W/2, H/2). Screen depth is
 *     zs = 1 - znear / ze           (0 at the near plane, -> 1 at infinity)
 * which is an affine function of screen x and y over any plane, so a flat piece's
 * depth interpolates exactly along edges and spans; smaller is nearer.
 *
 * Like the paper, the projected patch is taken to be the Bezier patch of the
 * projected control points. That is an approximation: a perspective image of a
 * polynomial patch is rational. docs/architecture.md discusses the error.
 */
#ifndef PL_CAMERA_H
#define PL_CAMERA_H

#include <stdint.h>

#include "pl_error.h"
#include "scene.h"
#include "vec3.h"

#define VIEW_MAX_SIZE 16384   /* pixels per side */
#define VIEW_MAX_COORD 1.0e6  /* |eye|, |look-at| components */

typedef struct view {
    vec3 eye, look_at, up;
    double fov_deg;  /* vertical field of view, in (0, 180) */
    int width, height;
    vec3 light;      /* world-space direction towards the light; need not be unit */
} view_t;

typedef struct camera {
    view_t v;
    vec3 right, upv, fwd;  /* orthonormal eye basis in world space */
    vec3 light_dir;        /* unit light direction, world space */
    double f;              /* focal length in pixels: (H/2) / tan(fov/2) */
    double cx, cy;         /* W/2, H/2 */
    double znear;          /* near-plane eye depth, > 0 */
} camera_t;

/* Validate the view and derive the camera. Returns PL_ERR_RANGE for out-of-range
 * or non-finite values and PL_ERR_CAMERA for a degenerate camera (eye at look-at,
 * up parallel to the view direction, zero light direction), with a message in d. */
int camera_init(camera_t *c, const view_t *v, pl_diag_t *d);

/* A good default view of a scene: front and a little above, whole scene in frame.
 * width/height are kept from *v; everything else is overwritten. */
void camera_default_view(const scene_t *s, view_t *v);

vec3 camera_to_eye(const camera_t *c, vec3 world);
/* Eye space -> screen (x px, y px down, zs). Requires e.z >= znear. */
vec3 camera_eye_to_screen(const camera_t *c, vec3 e);
/* Unit direction towards the eye from the surface seen at screen (x, y): minus
 * the eye ray d = fwd + right (x - cx) / f - upv (y - cy) / f. */
vec3 camera_eye_dir(const camera_t *c, double x, double y);

/* A screen-space patch: projected control points plus the world-space control
 * points, which the engines subdivide in step so that shading can use true normals.
 * pid, u0, v0, ul, vl: where the piece lies in the object-space scene, for
 * validation only (src/prof/vertexerr.h): patch pid, parameters u in [u0, u0 + 1] / 2^ul,
 * v in [v0, v0 + 1] / 2^vl. Every split (near plane, guard band, the engines')
 * updates them with spatch_split_range; exact while ul, vl <= 32. */
/* Copies the validation sideband, the source patch and the dyadic parameter
 * box (pid, u0, v0, ul, vl), between any two records that carry it: screen
 * pieces, region records, rtl_model's pieces and quads, piece reports. */
#define PL_SIDEBAND_COPY(dst, src)                                                                             \
    do {                                                                                                       \
        (dst)->pid = (src)->pid;                                                                               \
        (dst)->u0 = (src)->u0;                                                                                 \
        (dst)->v0 = (src)->v0;                                                                                 \
        (dst)->ul = (src)->ul;                                                                                 \
        (dst)->vl = (src)->vl;                                                                                 \
    } while (0)

typedef struct spatch {
    vec3 s[4][4]; /* screen space: x, y in pixels, z = zs */
    vec3 h[4][4]; /* homogeneous screen space (X, Y, H) = (cx ze + f xe, cy ze - f ye, ze):
                     x = X/H, y = Y/H, zs = 1 - hn/H. The Bezier patch of these
                     points is exactly the perspective image (rational in x, y) */
    double hn;    /* the near distance n at the scale of h (zs = 1 - hn/H) */
    vec3 w[4][4]; /* world (object) space */
    double zscale; /* depth units per pixel at the patch's farthest control point,
                      (1 - zs_max) / f: the flatness test's depth tolerance is
                      tolerance_px * zscale */
    uint32_t pid;     /* index of the source patch in the object-space scene */
    uint32_t u0, v0;  /* dyadic parameter box, see above */
    uint8_t ul, vl;
} spatch_t;

/* The parameter ranges of the halves of a split of p in direction dir (0: u,
 * 1: v; lo the half with the smaller parameter), as bz_split_grid splits the
 * control points: u0 -> 2 u0 (lo), 2 u0 + 1 (hi), ul -> ul + 1. Sets pid, u0,
 * v0, ul, vl of lo and hi and nothing else; lo or hi may be p. */
void spatch_split_range(const spatch_t *p, int dir, spatch_t *lo, spatch_t *hi);

/* Split p at 1/2 in direction dir into lo and hi (neither may be p): the world
 * points, the parameter range, zscale and hn; with exact != 0 the homogeneous
 * points h, the screen points s then being their projection (spatch_project);
 * else the screen points s as the paper splits them (h is split too, so a
 * piece keeps both). */
void spatch_split(const spatch_t *p, int dir, int exact, spatch_t *lo, spatch_t *hi);
/* s = the projection of h: (X/H, Y/H, 1 - hn/H) for every control point. */
void spatch_project(spatch_t *p);
/* Eye space to homogeneous screen space (X, Y, H), camera.h's convention. */
vec3 camera_eye_to_homog(const camera_t *c, vec3 e);

typedef struct screen_scene {
    size_t count;
    spatch_t *patches;   /* owned */
    const scene_t *src;  /* NULL; or, with patches NULL: not projected yet, a
                            streamed scene (src/scene/sstream.h) that engine rtl
                            projects a chunk at a time */
    size_t near_splits;  /* host splits made to resolve near-plane crossings */
    size_t near_culled;  /* pieces dropped wholly behind the near plane */
    size_t near_capped;  /* pieces still crossing at the split cap, dropped (each tiny) */
} screen_scene_t;

#define NEAR_SPLIT_MAX_DEPTH 16

/* Transform all patches. Patches wholly behind the near plane are culled; those
 * crossing it are split (de Casteljau at 1/2, of the world-space control points,
 * each piece then projected) until each piece is wholly in front or wholly
 * behind. Every value in the output is finite. Each output patch records its
 * source patch's index and its parameter range in it (spatch_t.pid ...). */
int camera_project_scene(const camera_t *c, const scene_t *s, screen_scene_t *out, pl_diag_t *d);
void screen_scene_free(screen_scene_t *ss);

#endif
