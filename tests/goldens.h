/* goldens.h - the golden frames of the design, in one place: the tea set at
 * 256 x 256 from camera_default_view, lit from fixture_light, rendered by
 * engine rtl with rtl_config_default and su.projection as given. checksum is
 * FNV-1a (32-bit) of the RGB888 framebuffer, cycles the frame's
 * cycles_total. su.projection = affine is the paper's mode (these values are
 * the model's before exact mode was added, unchanged), exact the default.
 *
 * Read by tests/test_rtl.c (all of them), tests/test_link.c (link.speed =
 * none is the design without a link) and tests/fw/test_fw_emu.mjs (which
 * parses this table: keep one entry a line, in this form). A change of any
 * value is a deliberate change of the model and must be explained in the
 * commit message; PL_GOLDEN_PRINT=1 meson test rtl prints the new ones. */
#ifndef PL_TESTS_GOLDENS_H
#define PL_TESTS_GOLDENS_H

#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "rtl.h"

typedef struct {
    const char *scene;
    rtl_projection_t proj;
    uint32_t checksum; /* FNV-1a of the RGB888 frame */
    uint64_t cycles;   /* cycles_total */
} pl_golden_t;

static const pl_golden_t pl_goldens[] = {
    {"teapot", RTL_PROJ_AFFINE, 0xac911894u, 296806u},
    {"teacup", RTL_PROJ_AFFINE, 0x1b1ac4d6u, 292938u},
    {"teaspoon", RTL_PROJ_AFFINE, 0xcd8557a2u, 104178u},
    {"teapot", RTL_PROJ_EXACT, 0xfdf6fe93u, 390363u},
    {"teacup", RTL_PROJ_EXACT, 0xbdf8e08au, 370633u},
    {"teaspoon", RTL_PROJ_EXACT, 0x24298438u, 121830u},
};
#define PL_GOLDEN_COUNT (sizeof pl_goldens / sizeof pl_goldens[0])

/* The entry for scene in mode proj; NULL when there is none. */
static inline const pl_golden_t *pl_golden(const char *scene, rtl_projection_t proj)
{
    for (size_t g = 0; g < PL_GOLDEN_COUNT; g++)
        if (pl_goldens[g].proj == proj && strcmp(pl_goldens[g].scene, scene) == 0)
            return &pl_goldens[g];
    return NULL;
}

#endif
