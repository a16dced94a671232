/* sstream.h - the screen-space scene one chunk at a time.
 *
 * A screen_scene_t is either projected (camera_project_scene: every piece
 * stored, about 800 bytes each) or streamed (sstream_lazy: nothing stored;
 * src and the camera give the pieces on demand). sstream_each hands either
 * kind to a callback a chunk of pieces at a time, in the order and with the
 * values camera_project_scene would store them, so a consumer that needs each
 * piece only once (engine rtl's quantisation) never holds the whole projected
 * scene: a million patches take a chunk's worth of spatch_t instead of 800 MB.
 */
#ifndef PL_SSTREAM_H
#define PL_SSTREAM_H

#include "camera.h"
#include "pl_error.h"

/* Source patches projected per chunk. */
#define SSTREAM_CHUNK 1024

/* A streamed screen scene of s (borrowed: s must outlive ss); count and the
 * near-plane counts stay 0 until a pass has run (see sstream_each). */
void sstream_lazy(screen_scene_t *ss, const scene_t *s);
static inline int sstream_is_lazy(const screen_scene_t *ss) { return !ss->patches && ss->src; }

/* The counts camera_project_scene records, for the pieces a pass handed out. */
typedef struct sstream_counts {
    size_t count, near_splits, near_culled, near_capped;
} sstream_counts_t;

/* Calls fn(ctx, pieces, n) for consecutive runs of the scene's pieces (all of
 * them, in order; n >= 1) until fn returns non-zero, which is returned. A
 * projected scene is one run. Out of memory while projecting: PL_ERR_NOMEM
 * with a message in d. counts (may be NULL) gets the pass's counts. */
int sstream_each(const screen_scene_t *ss, const camera_t *cam, int (*fn)(void *ctx, const spatch_t *p, size_t n),
                 void *ctx, sstream_counts_t *counts, pl_diag_t *d);

#endif
