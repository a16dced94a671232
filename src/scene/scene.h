/* scene.h - bicubic Bezier scenes in object space, as read from files or built in.
 *
 * A patch holds its 16 Bernstein control points row-major: p[i][j] is the
 * point of u-index i and v-index j (the file order of a .bpt patch: 4 rows of
 * 4 points, row = i). The surface is P(u,v) = sum B_i(u) B_j(v) p[i][j].
 */
#ifndef PL_SCENE_H
#define PL_SCENE_H

#include <stddef.h>

#include "pl_error.h"
#include "vec3.h"

typedef struct patch {
    vec3 p[4][4];
} patch_t;

/* Limits that bound what a hostile file can make us allocate or compute. */
#define SCENE_MAX_PATCHES 1000000  /* patches per scene */
#define SCENE_MAX_COORD 1.0e6      /* |coordinate| allowed in a file */
#define SCENE_MAX_FILE_BYTES (256u * 1024u * 1024u)

typedef struct scene {
    char name[64];     /* built-in name or file base name */
    int z_up;          /* 1: z is up (teapot); 0: y is up (teacup, teaspoon, most OBJ) */
    size_t count;      /* number of patches */
    patch_t *patches;  /* owned; free with scene_free */
} scene_t;

/* Parse a .bpt text held in buf[0..len). fname is used only in diagnostics.
 * Allocation grows with the patches actually present, never with a declared count. */
int scene_parse_bpt(const char *buf, size_t len, const char *fname, scene_t *out, pl_diag_t *diag);

/* Parse Wavefront OBJ free-form bicubic Bezier surfaces (v, cstype bezier, deg 3 3,
 * surf u0 u1 v0 v1 v1..v16, parm u/v, end). Anything else that is not a comment or
 * blank line is rejected with its line number. */
int scene_parse_obj(const char *buf, size_t len, const char *fname, scene_t *out, pl_diag_t *diag);

/* Read a file (.bpt or .obj by extension; otherwise by content) into out. */
int scene_load_file(const char *path, scene_t *out, pl_diag_t *diag);

/* Built-in Newell tea set: "teapot" (32 patches, z up), "teapot28", "teacup", "teaspoon". */
int scene_builtin(const char *name, scene_t *out);
/* NULL-terminated list of built-in names. */
extern const char *const scene_builtin_names[];

/* A built-in name, "random:N" or "random:N:SEED" (src/scene/synth.h), else a file path. */
int scene_load(const char *name_or_path, scene_t *out, pl_diag_t *diag);

void scene_free(scene_t *s);

/* Axis-aligned bounds of all control points; returns 0, or PL_ERR_RANGE when empty. */
int scene_bounds(const scene_t *s, vec3 *lo, vec3 *hi);

#endif
