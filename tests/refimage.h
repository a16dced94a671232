/* refimage.h - test helpers: an independent coverage reference for renders of
 * Bezier scenes (dense tessellation rasterised at pixel centres), and mask
 * comparisons. Shares no code with the engines or the camera. */
#ifndef PL_TEST_REFIMAGE_H
#define PL_TEST_REFIMAGE_H

#include <stdint.h>

#include "camera.h"
#include "scene.h"

/* approx = 0: project true surface points (the real perspective image).
 * approx = 1: project the control points and evaluate the Bezier patch of the
 * projected points, the paper's approximation that the engines draw.
 * n x n quads per patch. Returns a calloc'ed width*height mask. */
uint8_t *reference_mask(const scene_t *s, const view_t *v, int n, int approx);
/* Pixels unset in got whose whole 3x3 neighbourhood is set in ref (holes). */
uint64_t count_missing_interior(const uint8_t *got, const uint8_t *ref, int w, int h);
/* Pixels set in got with no set pixel of ref within one pixel (strays). */
uint64_t count_stray(const uint8_t *got, const uint8_t *ref, int w, int h);
/* The holes and strays of the mask got (v's size) against
 * reference_mask(s, v, n, approx). */
void reference_holes(const scene_t *s, const view_t *v, int n, int approx, const uint8_t *got, uint64_t *holes,
                     uint64_t *strays);

#endif
