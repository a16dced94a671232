/* fuzz_obj.c - libFuzzer target for scene_parse_obj on raw bytes.
 * Build: clang -fsanitize=fuzzer,address,undefined -Isrc -Isrc/scene -Isrc/io -Isrc/cli fuzz/fuzz_obj.c src/scene/scene.c \
 *        src/scene/scene_obj.c src/scene/teaset_data.c src/pl_error.c -lm
 * The parser gets the bytes as they are (not NUL-terminated); on success the
 * scene must hold count > 0 finite, bounded points; on failure it must be empty
 * and the diagnostic filled. */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include "scene.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    scene_t s;
    pl_diag_t d = {{0}, 0, {0}};
    int rc = scene_parse_obj((const char *)data, size, "fuzz", &s, &d);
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
    return 0;
}
