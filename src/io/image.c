#include "image.h"

#include "fileio.h"

#include <errno.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
    const char *path;
    pl_diag_t *d;
} png_ctx;

static void on_png_error(png_structp png, png_const_charp msg)
{
    png_ctx *c = png_get_error_ptr(png);
    pl_diag_set(c->d, PL_ERR_IO, c->path, 0, "PNG: %s", msg);
    png_longjmp(png, 1);
}

static void on_png_warning(png_structp png, png_const_charp msg)
{
    (void)png;
    (void)msg;
}

static int write_png(const char *path, int w, int h, int bit_depth, int color_type, const uint8_t *const *rows,
                     int linear_gamma, pl_diag_t *d)
{
    FILE *f = pl_out_open(path, "the image", d);
    if (!f)
        return PL_ERR_IO;
    png_ctx ctx = {path, d};
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &ctx, on_png_error, on_png_warning);
    png_infop info = png ? png_create_info_struct(png) : NULL;
    if (!png || !info) {
        png_destroy_write_struct(&png, &info);
        pl_out_close(f, path, "the image", NULL);
        return pl_diag_set(d, PL_ERR_NOMEM, path, 0, "PNG: out of memory");
    }
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        pl_out_close(f, path, "the image", NULL);
        return PL_ERR_IO;
    }
    png_init_io(png, f);
    png_set_IHDR(png, info, (png_uint_32)w, (png_uint_32)h, bit_depth, color_type, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    if (linear_gamma)
        png_set_gAMA_fixed(png, info, PNG_GAMMA_LINEAR);
    /* Speed over size: deflate level 1 and one fixed filter instead of
     * libpng's default (level 6, the best of five filters per row). The
     * pixels are the same; the files are larger (teapot at 2048x2048, RGB
     * with no filter: 556 KB instead of 382 KB) and written 5-6x faster
     * (about 30 ms instead of 170-220 ms). RGB frames are mostly flat
     * background, where no filter does best; depth is smooth, where Up does. */
    png_set_compression_level(png, 1);
    png_set_filter(png, PNG_FILTER_TYPE_BASE, bit_depth == 16 ? PNG_FILTER_UP : PNG_FILTER_NONE);
    png_write_info(png, info);
    if (bit_depth == 16)
        png_set_swap(png); /* rows are in host (little-endian) order */
    png_write_image(png, (png_bytepp)(uintptr_t)rows);
    png_write_end(png, NULL);
    png_destroy_write_struct(&png, &info);
    return pl_out_close(f, path, "the image", d);
}

int image_write_rgb(const char *path, const framebuffer_t *fb, pl_diag_t *d)
{
    const uint8_t **rows = malloc((size_t)fb->height * sizeof *rows);
    if (!rows)
        return pl_diag_set(d, PL_ERR_NOMEM, path, 0, "out of memory");
    for (int y = 0; y < fb->height; y++)
        rows[y] = fb->rgb + (size_t)y * (size_t)fb->width * 3;
    int rc = write_png(path, fb->width, fb->height, 8, PNG_COLOR_TYPE_RGB, rows, 1, d);
    free(rows);
    return rc;
}

int image_write_depth(const char *path, const framebuffer_t *fb, pl_diag_t *d)
{
    size_t n = (size_t)fb->width * (size_t)fb->height;
    float zmin = 1.0f, zmax = 0.0f;
    for (size_t k = 0; k < n; k++)
        if (fb->mask[k]) {
            zmin = fb->depth[k] < zmin ? fb->depth[k] : zmin;
            zmax = fb->depth[k] > zmax ? fb->depth[k] : zmax;
        }
    uint16_t *px = malloc(n * sizeof *px);
    const uint8_t **rows = malloc((size_t)fb->height * sizeof *rows);
    if (!px || !rows) {
        free(px);
        free(rows);
        return pl_diag_set(d, PL_ERR_NOMEM, path, 0, "out of memory");
    }
    double range = (double)zmax - (double)zmin;
    for (size_t k = 0; k < n; k++) {
        if (!fb->mask[k]) {
            px[k] = 0;
            continue;
        }
        double t = range > 0.0 ? ((double)zmax - fb->depth[k]) / range : 1.0; /* 1 = nearest */
        long v = 1 + lrint(t * 65534.0);
        px[k] = (uint16_t)(v < 1 ? 1 : v > 65535 ? 65535 : v);
    }
    for (int y = 0; y < fb->height; y++)
        rows[y] = (const uint8_t *)(px + (size_t)y * (size_t)fb->width);
    int rc = write_png(path, fb->width, fb->height, 16, PNG_COLOR_TYPE_GRAY, rows, 0, d);
    free(rows);
    free(px);
    return rc;
}

int image_read_png(const char *path, int want_channels, int *w, int *h, void **out, pl_diag_t *d)
{
    /* The low-level API, so that stored values come back without gamma handling. */
    FILE *f = fopen(path, "rb");
    if (!f)
        return pl_diag_set(d, PL_ERR_IO, path, 0, "cannot open: %s", strerror(errno));
    png_ctx ctx = {path, d};
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &ctx, on_png_error, on_png_warning);
    png_infop info = png ? png_create_info_struct(png) : NULL;
    uint8_t *volatile px = NULL;
    png_bytep *volatile rows = NULL;
    if (!png || !info || setjmp(png_jmpbuf(png))) {
        png_destroy_read_struct(&png, &info, NULL);
        free(px);
        free(rows);
        fclose(f);
        return PL_ERR_IO;
    }
    png_init_io(png, f);
    png_read_info(png, info);
    int bd = png_get_bit_depth(png, info), ct = png_get_color_type(png, info);
    if (want_channels == 3 && !(bd == 8 && ct == PNG_COLOR_TYPE_RGB))
        png_error(png, "not an 8-bit RGB PNG");
    if (want_channels != 3 && !(bd == 16 && ct == PNG_COLOR_TYPE_GRAY))
        png_error(png, "not a 16-bit grey PNG");
    if (bd == 16)
        png_set_swap(png);
    png_uint_32 ww = png_get_image_width(png, info), hh = png_get_image_height(png, info);
    if (ww > VIEW_MAX_SIZE || hh > VIEW_MAX_SIZE)
        png_error(png, "image too large");
    size_t stride = (size_t)ww * (want_channels == 3 ? 3 : 2);
    px = malloc(stride * hh);
    rows = malloc((size_t)hh * sizeof *rows);
    if (!px || !rows)
        png_error(png, "out of memory");
    for (png_uint_32 y = 0; y < hh; y++)
        rows[y] = px + (size_t)y * stride;
    png_read_image(png, rows);
    png_destroy_read_struct(&png, &info, NULL);
    free(rows);
    fclose(f);
    *w = (int)ww;
    *h = (int)hh;
    *out = px;
    return PL_OK;
}
