/* fuzz_obj.c - libFuzzer target for scene_parse_obj on raw bytes.
 * Build: clang -fsanitize=fuzzer,address,undefined -Isrc -Isrc/scene -Isrc/io -Isrc/cli fuzz/fuzz_obj.c src/scene/scene.c \
 *        src/scene/scene_obj.c src/scene/teaset_data.c src/pl_error.c -lm
 * The check (fuzz_scene.h): on success the scene must hold count > 0 finite,
 * bounded points; on failure it must be empty and the diagnostic filled. */
#include "fuzz_scene.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_scene_check(scene_parse_obj, data, size);
    return 0;
}
