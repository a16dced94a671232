#include "image.h"

#include "fileio.h"

#include <errno.h>
#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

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

/* IHDR, gAMA and the encoder's settings, then the header out. */
static void png_header(png_structp png, png_infop info, int w, int h, int bit_depth, int color_type,
                       int linear_gamma)
{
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
    png_header(png, info, w, h, bit_depth, color_type, linear_gamma);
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

/* ---- the colour PNG encoded while the frame is drawn ---- */

struct png_stream {
    const framebuffer_t *fb;
    char *path, *tmp;  /* PATH, and the temporary file beside it (removed on a signal: png__guard) */
    mode_t mode;       /* the file's mode when it is renamed */
    FILE *f;
    pthread_t thread;
    int joined;
    pthread_mutex_t mu;
    pthread_cond_t cv;
    int ready;         /* rows [0, ready) are final (under mu) */
    int stop;          /* the frame failed (under mu) */
    /* the thread's own, read after the join */
    int rows_written;
    int rc;
    pl_diag_t d;
};

/* A render stopped by SIGINT, SIGTERM or SIGHUP while a stream is open
 * removes the stream's temporary file, then dies of the signal as it would
 * have (unlink, sigaction and raise are async-signal-safe). A signal the
 * process ignores stays ignored. One stream at a time has this. */
static const int png__sigs[3] = {SIGINT, SIGTERM, SIGHUP};
static struct sigaction png__old[3];
static int png__hooked[3];
static char png__tmp[4096];
static volatile sig_atomic_t png__tmp_set;

static void png__on_signal(int sig)
{
    if (png__tmp_set)
        unlink(png__tmp);
    for (int k = 0; k < 3; k++)
        if (png__sigs[k] == sig)
            sigaction(sig, &png__old[k], NULL);
    raise(sig);
}

static void png__guard(const char *tmp)
{
    if (png__tmp_set || strlen(tmp) >= sizeof png__tmp)
        return;
    memcpy(png__tmp, tmp, strlen(tmp) + 1);
    png__tmp_set = 1;
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = png__on_signal;
    sigemptyset(&sa.sa_mask);
    for (int k = 0; k < 3; k++) {
        struct sigaction old;
        png__hooked[k] = 0;
        if (sigaction(png__sigs[k], NULL, &old) != 0 || old.sa_handler == SIG_IGN)
            continue;
        png__old[k] = old;
        png__hooked[k] = sigaction(png__sigs[k], &sa, NULL) == 0;
    }
}

static void png__unguard(const char *tmp)
{
    if (!png__tmp_set || !tmp || strcmp(tmp, png__tmp))
        return;
    for (int k = 0; k < 3; k++)
        if (png__hooked[k])
            sigaction(png__sigs[k], &png__old[k], NULL);
    png__tmp_set = 0;
}

static void *png_stream_main(void *arg)
{
    png_stream_t *s = arg;
    const framebuffer_t *fb = s->fb;
    png_ctx ctx = {s->path, &s->d};
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &ctx, on_png_error, on_png_warning);
    png_infop info = png ? png_create_info_struct(png) : NULL;
    if (!png || !info) {
        png_destroy_write_struct(&png, &info);
        s->rc = pl_diag_set(&s->d, PL_ERR_NOMEM, s->path, 0, "PNG: out of memory");
        return NULL;
    }
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        s->rc = PL_ERR_IO;
        return NULL;
    }
    png_init_io(png, s->f);
    png_header(png, info, fb->width, fb->height, 8, PNG_COLOR_TYPE_RGB, 1);
    size_t stride = (size_t)fb->width * 3;
    while (s->rows_written < fb->height) {
        pthread_mutex_lock(&s->mu);
        while (s->ready <= s->rows_written && !s->stop)
            pthread_cond_wait(&s->cv, &s->mu);
        int n = s->ready, stop = s->stop;
        pthread_mutex_unlock(&s->mu);
        if (stop)
            break;
        for (; s->rows_written < n; s->rows_written++)
            png_write_row(png, fb->rgb + (size_t)s->rows_written * stride);
    }
    if (s->rows_written == fb->height)
        png_write_end(png, NULL);
    png_destroy_write_struct(&png, &info);
    return NULL;
}

static void png_stream_free(png_stream_t *s)
{
    if (s->f)
        fclose(s->f);
    if (s->tmp) {
        unlink(s->tmp);
        png__unguard(s->tmp);
    }
    pthread_mutex_destroy(&s->mu);
    pthread_cond_destroy(&s->cv);
    free(s->path);
    free(s->tmp);
    free(s);
}

png_stream_t *png_stream_open(const char *path, const framebuffer_t *fb)
{
    if (!path || !*path || !strcmp(path, "-") || fb->width <= 0 || fb->height <= 0)
        return NULL;
    struct stat st;
    mode_t mode;
    if (lstat(path, &st) == 0) {
        if (!S_ISREG(st.st_mode) || st.st_nlink != 1)
            return NULL;
        mode = st.st_mode & 07777; /* an existing file keeps its mode */
    } else if (errno == ENOENT) {
        mode_t um = umask(0); /* a new file: as fopen would make it */
        umask(um);
        mode = 0666 & ~um;
    } else {
        return NULL; /* image_write_rgb reports it */
    }
    png_stream_t *s = calloc(1, sizeof *s);
    if (!s)
        return NULL;
    const char *slash = strrchr(path, '/');
    size_t dirlen = slash ? (size_t)(slash - path) + 1 : 0;
    size_t cap = strlen(path) + 16;
    s->path = strdup(path);
    s->tmp = malloc(cap);
    pthread_mutex_init(&s->mu, NULL);
    pthread_cond_init(&s->cv, NULL);
    s->fb = fb;
    s->mode = mode;
    if (!s->path || !s->tmp) {
        png_stream_free(s);
        return NULL;
    }
    /* DIR/.NAME.XXXXXX: the same file system, so the rename is atomic. The
     * signals png__guard hooks wait until it has the name. */
    snprintf(s->tmp, cap, "%.*s.%s.XXXXXX", (int)dirlen, path, path + dirlen);
    sigset_t block, old;
    sigemptyset(&block);
    for (int k = 0; k < 3; k++)
        sigaddset(&block, png__sigs[k]);
    pthread_sigmask(SIG_BLOCK, &block, &old);
    int fd = mkstemp(s->tmp);
    if (fd >= 0)
        png__guard(s->tmp);
    pthread_sigmask(SIG_SETMASK, &old, NULL);
    if (fd < 0) {
        free(s->tmp);
        s->tmp = NULL;
        png_stream_free(s);
        return NULL;
    }
    if (fchmod(fd, s->mode) != 0 || !(s->f = fdopen(fd, "wb"))) {
        close(fd);
        png_stream_free(s);
        return NULL;
    }
    if (pthread_create(&s->thread, NULL, png_stream_main, s) != 0) {
        png_stream_free(s);
        return NULL;
    }
    return s;
}

void png_stream_rows(void *stream, int n)
{
    png_stream_t *s = stream;
    if (s->joined)
        return;
    pthread_mutex_lock(&s->mu);
    if (n < 0)
        s->stop = 1;
    else if (n > s->ready)
        s->ready = n > s->fb->height ? s->fb->height : n;
    pthread_cond_signal(&s->cv);
    pthread_mutex_unlock(&s->mu);
    if (n < 0) { /* the engine clears the frame when this returns */
        pthread_join(s->thread, NULL);
        s->joined = 1;
    }
}

int png_stream_finish(png_stream_t *s, pl_diag_t *d)
{
    png_stream_rows(s, s->fb->height);
    if (!s->joined) {
        pthread_join(s->thread, NULL);
        s->joined = 1;
    }
    int rc = s->rc;
    if (rc)
        *d = s->d;
    else if (s->rows_written != s->fb->height)
        rc = pl_diag_set(d, PL_ERR_IO, s->path, 0, "cannot write the image: the frame was abandoned");
    FILE *f = s->f;
    s->f = NULL;
    int crc = pl_out_close(f, s->path, "the image", rc ? NULL : d);
    rc = rc ? rc : crc;
    if (!rc && rename(s->tmp, s->path) != 0)
        rc = pl_diag_set(d, PL_ERR_IO, s->path, 0, "cannot write the image: %s", strerror(errno));
    if (!rc) { /* renamed: nothing to remove */
        png__unguard(s->tmp);
        free(s->tmp);
        s->tmp = NULL;
    }
    png_stream_free(s);
    return rc;
}

void png_stream_abort(png_stream_t *s)
{
    if (!s)
        return;
    png_stream_rows(s, -1);
    png_stream_free(s);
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
