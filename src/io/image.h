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

/* The colour PNG encoded while the frame is drawn, on a thread of its own:
 * the engine says which rows are final (render_opts_t.rows_done, given
 * png_stream_rows and the stream), and the thread deflates them while the
 * rest is drawn. The file is written beside PATH under a temporary name and
 * renamed over PATH by png_stream_finish, so a failed frame leaves PATH as it
 * was; SIGINT, SIGTERM and SIGHUP remove the temporary file before the
 * process dies of them. The bytes are those image_write_rgb writes.
 *
 * png_stream_open returns NULL where this does not apply, and the caller
 * writes the frame with image_write_rgb afterwards: PATH is "-", a FIFO, a
 * device, a symbolic link or a file with other hard links (which a rename
 * would not update), its folder takes no temporary file, or no thread starts. */
typedef struct png_stream png_stream_t;
png_stream_t *png_stream_open(const char *path, const framebuffer_t *fb);
/* A rows_fn: rows [0, n) are final; n < 0: the frame failed, stop reading it. */
void png_stream_rows(void *stream, int n);
/* Every row is final: finish the file and rename it over PATH; frees the
 * stream. PL_OK, or the error in d (the temporary file removed). */
int png_stream_finish(png_stream_t *s, pl_diag_t *d);
/* The frame failed: stop, remove the temporary file, free the stream. */
void png_stream_abort(png_stream_t *s);

/* Read a PNG as 8-bit RGB (channels = 3) or 16-bit grey (channels = 1, values in
 * host order). *out is malloc'ed. For tests and tools. */
int image_read_png(const char *path, int want_channels, int *w, int *h, void **out, pl_diag_t *d);

#endif
