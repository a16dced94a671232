/* sstream.c - the screen-space scene one chunk at a time. See sstream.h. */
#include "sstream.h"

#include <string.h>

void sstream_lazy(screen_scene_t *ss, const scene_t *s)
{
    memset(ss, 0, sizeof *ss);
    ss->src = s;
}

int sstream_each(const screen_scene_t *ss, const camera_t *cam, int (*fn)(void *ctx, const spatch_t *p, size_t n),
                 void *ctx, sstream_counts_t *counts, pl_diag_t *d)
{
    sstream_counts_t c = {0};
    int rc = PL_OK;
    if (!sstream_is_lazy(ss)) {
        c.count = ss->count;
        c.near_splits = ss->near_splits;
        c.near_culled = ss->near_culled;
        c.near_capped = ss->near_capped;
        if (ss->count)
            rc = fn(ctx, ss->patches, ss->count);
    } else {
        const scene_t *s = ss->src;
        for (size_t k0 = 0; k0 < s->count && rc == PL_OK; k0 += SSTREAM_CHUNK) {
            scene_t part = *s;
            part.count = s->count - k0 < SSTREAM_CHUNK ? s->count - k0 : SSTREAM_CHUNK;
            part.patches = s->patches + k0;
            screen_scene_t pss;
            if ((rc = camera_project_scene(cam, &part, &pss, d)))
                break;
            for (size_t k = 0; k < pss.count; k++) /* pid: the index in the whole scene */
                pss.patches[k].pid += (uint32_t)k0;
            c.count += pss.count;
            c.near_splits += pss.near_splits;
            c.near_culled += pss.near_culled;
            c.near_capped += pss.near_capped;
            if (pss.count)
                rc = fn(ctx, pss.patches, pss.count);
            screen_scene_free(&pss);
        }
    }
    if (counts)
        *counts = c;
    return rc;
}
