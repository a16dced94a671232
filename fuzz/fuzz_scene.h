/* fuzz_scene.h - the check fuzz_bpt and fuzz_obj share: a scene parser gets
 * the bytes as they are (not NUL-terminated); on success the scene must hold
 * count > 0 finite, bounded points; on failure it must be empty and the
 * diagnostic filled. Anything else aborts (libFuzzer reports it). */
#ifndef PL_FUZZ_SCENE_H
#define PL_FUZZ_SCENE_H

#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include "scene.h"

typedef int (*fuzz_scene_parser_t)(const char *text, size_t len, const char *name, scene_t *out, pl_diag_t *d);

static inline void fuzz_scene_check(fuzz_scene_parser_t parse, const uint8_t *data, size_t size)
{
    scene_t s;
    pl_diag_t d = {{0}, 0, {0}};
    int rc = parse((const char *)data, size, "fuzz", &s, &d);
    if (rc == 0) {
        if (s.count == 0 || s.patches == NULL)
            abort();
        for (size_t k = 0; k < s.count; k++)
            for (int i = 0; i < 4; i++)
                for (int j = 0; j < 4; j++) {
                    vec3 p = s.patches[k].p[i][j];
                    if (!(fabs(p.x) <= SCENE_MAX_COORD && fabs(p.y) <= SCENE_MAX_COORD &&
                          fabs(p.z) <= SCENE_MAX_COORD))
                        abort();
                }
    } else {
        if (rc > 0 || s.patches != NULL || s.count != 0 || d.msg[0] == '\0' || d.line < 1)
            abort();
    }
    scene_free(&s);
}

#endif
