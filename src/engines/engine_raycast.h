/* engine_raycast.h - the ray-cast ground truth's BVH, exposed for tests: build
 * it, cast the eye ray through pixel centre (i + 0.5, j + 0.5) and get the hit
 * (screen-scene piece, parameters u, v in that piece, ray distance t). */
#ifndef PL_ENGINE_RAYCAST_H
#define PL_ENGINE_RAYCAST_H

#include <stddef.h>

#include "camera.h"
#include "engine.h"

typedef struct rc_bvh rc_bvh_t;
int rc_bvh_build(const screen_scene_t *ss, const camera_t *cam, int width, int height, engine_stats_t *st,
                 rc_bvh_t **out);
/* 1 on a hit (pid, u, v, t filled), 0 on a miss. */
int rc_bvh_cast(const rc_bvh_t *b, int i, int j, size_t *pid, double *u, double *v, double *t);
void rc_bvh_free(rc_bvh_t *b);

#endif
