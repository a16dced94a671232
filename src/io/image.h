/* image.h - PNG output (libpng). Colour PNGs hold the framebuffer's linear 8-bit
 * values unchanged and carry gAMA 1.0 so that colour-managed viewers decode them
 * as linear; depth PNGs are 16-bit grey. */
#ifndef PL_IMAGE_H
#define PL_IMAGE_H

#include <stdint.h>

#include "engine.h"
#include "pl_error.h"

int image_write_rgb(const char *path, const framebuffer_t *fb, pl_diag_t *d);
/* 0 where nothing is drawn; drawn pixels map the frame's depth range [zmin, zmax]
 * linearly to [65535, 1], so nearer is brighter and every drawn pixel is >= 1. */
int image_write_depth(const char *path, const framebuffer_t *fb, pl_diag_t *d);

/* Read a PNG as 8-bit RGB (channels = 3) or 16-bit grey (channels = 1, values in
 * host order). *out is malloc'ed. For tests and tools. */
int image_read_png(const char *path, int want_channels, int *w, int *h, void **out, pl_diag_t *d);

#endif
