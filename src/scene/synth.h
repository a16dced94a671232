/* synth.h - synthetic scenes of random bicubic patches, for scaling benchmarks.
 * The scene name "random:N" or "random:N:SEED" (N in 1..1000000) loads one. */
#ifndef PL_SYNTH_H
#define PL_SYNTH_H

#include <stddef.h>
#include <stdint.h>

#include "scene.h"

/* N patches from a seeded generator (deterministic for a given N and seed). */
int scene_synthetic(size_t n, uint64_t seed, scene_t *out);

/* The scene name "sphere": a closed unit sphere of 8 bicubic patches (2
 * hemispheres x 4 quadrants), every patch's dP/du x dP/dv pointing outward. */
int scene_sphere(scene_t *out);

#endif
