/* bench_engines.c - the paper reproduced: every engine in engine_list on the
 * tea set, in time, memory and picture quality against the ray-cast ground
 * truth (the results table), and the engines' side-by-side figure.
 *
 *   bench_engines [--runs K] [--sizes 512,2048] [--scenes teapot,teacup,teaspoon]
 *                 [--engines NAME,...] [--tolerance PX] [--csv FILE] [--json FILE]
 *   bench_engines --figure FILE.png [--cell N] [--engines NAME,...] [--tolerance PX]
 *
 * Table: for each scene and size the reference is rendered once by engine
 * raycast (in this process); then each engine runs in a forked child that
 * renders K times and compares its last frame with the reference
 * (compare_frames: the metrics of compare_run). The child reports the median
 * of the K render times (wall time of the engine's render call), the engine's
 * own stats (peak_bytes, words_per_element) and the metrics through a pipe;
 * the parent reads its peak resident set (wait4's ru_maxrss) and its growth
 * over the parent's resident set at the fork. Markdown on stdout, CSV and
 * JSON to files, one progress line per run on stderr.
 *
 * Figure: teapot28 and the teapot (rows) by each engine (columns), each cell
 * N x N (default 256) under a label drawn with a built-in 5x7 font.
 */
#define _DEFAULT_SOURCE /* wait4, struct rusage */
#include <errno.h>
#ifdef __GLIBC__
#include <malloc.h> /* mallopt, malloc_trim: a clean resident set before each fork */
#endif
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/time.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "bench_util.h"
#include "compare.h"
#include "hwcfg.h"
#include "image.h"
#include "scene.h"

#define BE_MAX_RUNS 101
#define BE_MAX_LIST 16
#define BE_MAX_SIZE 8192

typedef struct be_list {
    int n;
    const char *item[BE_MAX_LIST];
} be_list_t;

/* What a child reports. */
typedef struct be_result {
    int ok;
    double median_ms, min_ms;
    engine_stats_t st;
    compare_result_t cmp;
    char err[256];
} be_result_t;

typedef struct be_row {
    char scene[32], engine[32];
    int size;
    be_result_t r;
    long rss_peak_kib, rss_delta_kib;
} be_row_t;

static void usage(FILE *f)
{
    fputs("usage: bench_engines [--runs K] [--sizes N,...] [--scenes NAME,...] [--engines NAME,...]\n"
          "                     [--tolerance PX] [--csv FILE] [--json FILE]\n"
          "       bench_engines --figure FILE.png [--cell N] [--engines NAME,...] [--tolerance PX]\n"
          "  --runs K       renders per engine and frame, the median is reported (1..101, default 3)\n"
          "  --sizes        square frame sizes (16..8192, default 512,2048)\n"
          "  --scenes       built-in scenes (default teapot,teacup,teaspoon)\n"
          "  --engines      engines (default: every engine in engine_list)\n"
          "  --csv, --json  also write the table there\n"
          "  --tolerance PX every engine's flatness tolerance (0 < PX <= 64, default 0.5)\n"
          "  --figure FILE  the side-by-side figure (teapot28 and teapot by each engine) instead\n"
          "  --cell N       the figure's cell size (32..1024, default 256)\n",
          f);
}

static int parse_int(const char *opt, const char *s, long lo, long hi, long *out)
{
    char *end;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (errno || end == s || *end || v < lo || v > hi) {
        fprintf(stderr, "bench_engines: %s: '%s' is not an integer in [%ld, %ld]\n", opt, s, lo, hi);
        return -1;
    }
    *out = v;
    return 0;
}

/* Splits a comma list in place (s is modified and must outlive the list). */
static int parse_list(const char *opt, char *s, be_list_t *l)
{
    l->n = 0;
    for (char *tok = strtok(s, ","); tok; tok = strtok(NULL, ",")) {
        if (l->n == BE_MAX_LIST) {
            fprintf(stderr, "bench_engines: %s: more than %d items\n", opt, BE_MAX_LIST);
            return -1;
        }
        l->item[l->n++] = tok;
    }
    if (l->n == 0) {
        fprintf(stderr, "bench_engines: %s: empty list\n", opt);
        return -1;
    }
    return 0;
}

static double now_ms(void) { return 1e3 * bench_now_s(); }

static long rss_now_kib(void)
{
    FILE *f = fopen("/proc/self/statm", "r");
    long size = 0, res = 0;
    if (!f)
        return 0;
    if (fscanf(f, "%ld %ld", &size, &res) != 2)
        res = 0;
    fclose(f);
    return res * (sysconf(_SC_PAGESIZE) / 1024);
}

/* A scene seen at size x size from its default view, projected. */
static int setup(const char *name, int size, scene_t *s, camera_t *cam, screen_scene_t *ss)
{
    pl_diag_t d = {0};
    if (scene_builtin(name, s) != PL_OK) {
        fprintf(stderr, "bench_engines: unknown built-in scene '%s'\n", name);
        return -1;
    }
    view_t v = {0};
    v.width = v.height = size;
    camera_default_view(s, &v);
    if (camera_init(cam, &v, &d) || camera_project_scene(cam, s, ss, &d)) {
        fprintf(stderr, "bench_engines: %s: %s\n", name, d.msg);
        scene_free(s);
        return -1;
    }
    return 0;
}

static double g_tol = 0.5; /* --tolerance: every engine's flatness tolerance (rtl: su.flatness_px) */

static int render_once(const engine_t *e, const screen_scene_t *ss, const camera_t *cam, framebuffer_t *fb,
                       engine_stats_t *st, char *err, size_t errn)
{
    render_opts_t o;
    render_opts_default(&o);
    rtl_config_t hw;
    rtl_config_default(&hw);
    hw.su_flatness_px = g_tol;
    o.flat_tol = g_tol;
    rtl_opts_t x;
    rtl_opts_init(&x, &hw);
    o.ext = &x.ext;
    pl_diag_t d = {0};
    memset(st, 0, sizeof *st);
    int rc = e->render(ss, cam, &o, fb, st, &d);
    if (rc)
        snprintf(err, errn, "%s", d.msg[0] ? d.msg : pl_strerror(rc));
    return rc;
}

/* In the child: K renders, the metrics of the last against ref. */
static void child_run(const engine_t *e, const screen_scene_t *ss, const camera_t *cam, const framebuffer_t *ref,
                      int runs, be_result_t *r)
{
    framebuffer_t fb;
    double t[BE_MAX_RUNS];
    memset(r, 0, sizeof *r);
    if (fb_alloc(&fb, cam->v.width, cam->v.height)) {
        snprintf(r->err, sizeof r->err, "cannot allocate the frame");
        return;
    }
    for (int k = 0; k < runs; k++) {
        double t0 = now_ms();
        if (render_once(e, ss, cam, &fb, &r->st, r->err, sizeof r->err)) {
            fb_free(&fb);
            return;
        }
        t[k] = now_ms() - t0;
    }
    r->median_ms = bench_median_d(t, runs); /* sorts t */
    r->min_ms = t[0];
    compare_frames(&fb, ref, &r->cmp);
    r->ok = 1;
    fb_free(&fb);
}

static int measure(const engine_t *e, const screen_scene_t *ss, const camera_t *cam, const framebuffer_t *ref,
                   int runs, be_row_t *row)
{
    int fd[2];
    if (pipe(fd)) {
        fprintf(stderr, "bench_engines: pipe: %s\n", strerror(errno));
        return -1;
    }
    fflush(NULL);
#ifdef __GLIBC__
    malloc_trim(0); /* what earlier frames freed leaves the resident set */
#endif
    long base = rss_now_kib();
    pid_t pid = fork();
    if (pid < 0) {
        fprintf(stderr, "bench_engines: fork: %s\n", strerror(errno));
        close(fd[0]);
        close(fd[1]);
        return -1;
    }
    if (pid == 0) {
        close(fd[0]);
        be_result_t r;
        child_run(e, ss, cam, ref, runs, &r);
        const char *p = (const char *)&r;
        size_t left = sizeof r;
        while (left) {
            ssize_t w = write(fd[1], p, left);
            if (w <= 0)
                _exit(2);
            p += w;
            left -= (size_t)w;
        }
        _exit(0);
    }
    close(fd[1]);
    memset(&row->r, 0, sizeof row->r);
    char *p = (char *)&row->r;
    size_t got = 0;
    while (got < sizeof row->r) {
        ssize_t n = read(fd[0], p + got, sizeof row->r - got);
        if (n <= 0)
            break;
        got += (size_t)n;
    }
    close(fd[0]);
    int status = 0;
    struct rusage ru;
    memset(&ru, 0, sizeof ru);
    if (wait4(pid, &status, 0, &ru) < 0) {
        fprintf(stderr, "bench_engines: wait4: %s\n", strerror(errno));
        return -1;
    }
    if (got != sizeof row->r || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        snprintf(row->r.err, sizeof row->r.err, "the child died (status %d)", status);
        row->r.ok = 0;
    }
    row->rss_peak_kib = ru.ru_maxrss;
    row->rss_delta_kib = ru.ru_maxrss > base ? ru.ru_maxrss - base : 0;
    return 0;
}

/* ---- output ---- */

static double words_per_patch(const be_row_t *w)
{
    return w->r.st.patches && w->r.st.peak_bytes ? (double)w->r.st.peak_bytes / 4.0 / (double)w->r.st.patches : 0.0;
}

static double mismatch_pct(const be_row_t *w)
{
    return w->r.cmp.ref_covered_pixels ? 100.0 * (double)w->r.cmp.mismatch_pixels / (double)w->r.cmp.ref_covered_pixels
                                       : 0.0;
}

static void print_markdown(const be_row_t *rows, int n, int runs)
{
    printf("| scene | size | engine | time ms (median of %d) | engine peak KiB | RSS peak MiB | RSS growth MiB "
           "| words/element | peak words/patch | mismatch %% | cracks | depth err max | depth err mean |\n",
           runs);
    printf("|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for (int k = 0; k < n; k++) {
        const be_row_t *w = &rows[k];
        if (!w->r.ok) {
            printf("| %s | %d | %s | failed: %s | | | | | | | | | |\n", w->scene, w->size, w->engine, w->r.err);
            continue;
        }
        char pk[32] = "-", wpe[32] = "-", wpp[32] = "-";
        if (w->r.st.peak_bytes)
            snprintf(pk, sizeof pk, "%.1f", (double)w->r.st.peak_bytes / 1024.0);
        if (w->r.st.words_per_element)
            snprintf(wpe, sizeof wpe, "%llu", (unsigned long long)w->r.st.words_per_element);
        if (w->r.st.peak_bytes)
            snprintf(wpp, sizeof wpp, "%.0f", words_per_patch(w));
        printf("| %s | %d | %s | %.1f | %s | %.1f | %.1f | %s | %s | %.3f | %llu | %.3g | %.3g |\n", w->scene,
               w->size, w->engine, w->r.median_ms, pk, (double)w->rss_peak_kib / 1024.0,
               (double)w->rss_delta_kib / 1024.0, wpe, wpp, mismatch_pct(w),
               (unsigned long long)w->r.cmp.crack_pixels, w->r.cmp.depth_err_max, w->r.cmp.depth_err_mean);
    }
}

/* Creates the directory path's file goes in, when it is one level short (the
 * benchmark's build/bench-out). */
static void make_parent(const char *path)
{
    char dir[1024];
    const char *slash = strrchr(path, '/');
    if (!slash || (size_t)(slash - path) >= sizeof dir || slash == path)
        return;
    memcpy(dir, path, (size_t)(slash - path));
    dir[slash - path] = 0;
    mkdir(dir, 0777); /* an error shows when the file is opened */
}

/* path (its parent made first) opened for writing; NULL after a message naming
 * the option --opt. */
static FILE *open_out(const char *opt, const char *path)
{
    make_parent(path);
    FILE *f = fopen(path, "w");
    if (!f)
        fprintf(stderr, "bench_engines: --%s %s: %s\n", opt, path, strerror(errno));
    return f;
}

/* Closes f, written for --opt path: 0, or -1 after a message. */
static int close_out(FILE *f, const char *opt, const char *path)
{
    if (fclose(f)) {
        fprintf(stderr, "bench_engines: --%s %s: %s\n", opt, path, strerror(errno));
        return -1;
    }
    return 0;
}

static int write_csv(const char *path, const be_row_t *rows, int n, int runs)
{
    FILE *f = open_out("csv", path);
    if (!f)
        return -1;
    fprintf(f, "scene,size,engine,ok,runs,time_ms_median,time_ms_min,peak_bytes,rss_peak_kib,rss_growth_kib,"
               "words_per_element,peak_words_per_patch,patches,covered_pixels,ref_covered_pixels,mismatch_pixels,"
               "mismatch_pct,crack_pixels,depth_err_max,depth_err_mean,psnr_db\n");
    for (int k = 0; k < n; k++) {
        const be_row_t *w = &rows[k];
        fprintf(f, "%s,%d,%s,%d,%d,%.3f,%.3f,%llu,%ld,%ld,%llu,%.1f,%llu,%llu,%llu,%llu,%.4f,%llu,%.6g,%.6g,%.3f\n",
                w->scene, w->size, w->engine, w->r.ok, runs, w->r.median_ms, w->r.min_ms,
                (unsigned long long)w->r.st.peak_bytes, w->rss_peak_kib, w->rss_delta_kib,
                (unsigned long long)w->r.st.words_per_element, words_per_patch(w),
                (unsigned long long)w->r.st.patches, (unsigned long long)w->r.cmp.covered_pixels,
                (unsigned long long)w->r.cmp.ref_covered_pixels, (unsigned long long)w->r.cmp.mismatch_pixels,
                mismatch_pct(w), (unsigned long long)w->r.cmp.crack_pixels, w->r.cmp.depth_err_max,
                w->r.cmp.depth_err_mean, isinf(w->r.cmp.psnr_db) ? 999.0 : w->r.cmp.psnr_db);
    }
    return close_out(f, "csv", path);
}

static int write_json(const char *path, const be_row_t *rows, int n, int runs)
{
    FILE *f = open_out("json", path);
    if (!f)
        return -1;
    fprintf(f, "{\"runs\": %d, \"reference\": \"raycast\", \"rows\": [\n", runs);
    for (int k = 0; k < n; k++) {
        const be_row_t *w = &rows[k];
        fprintf(f,
                "  {\"scene\": \"%s\", \"size\": %d, \"engine\": \"%s\", \"ok\": %s, \"time_ms_median\": %.3f, "
                "\"time_ms_min\": %.3f, \"peak_bytes\": %llu, \"rss_peak_kib\": %ld, \"rss_growth_kib\": %ld, "
                "\"words_per_element\": %llu, \"peak_words_per_patch\": %.1f, \"patches\": %llu, "
                "\"mismatch_pixels\": %llu, \"ref_covered_pixels\": %llu, \"mismatch_pct\": %.4f, "
                "\"crack_pixels\": %llu, \"depth_err_max\": %.6g, \"depth_err_mean\": %.6g}%s\n",
                w->scene, w->size, w->engine, w->r.ok ? "true" : "false", w->r.median_ms, w->r.min_ms,
                (unsigned long long)w->r.st.peak_bytes, w->rss_peak_kib, w->rss_delta_kib,
                (unsigned long long)w->r.st.words_per_element, words_per_patch(w),
                (unsigned long long)w->r.st.patches, (unsigned long long)w->r.cmp.mismatch_pixels,
                (unsigned long long)w->r.cmp.ref_covered_pixels, mismatch_pct(w),
                (unsigned long long)w->r.cmp.crack_pixels, w->r.cmp.depth_err_max, w->r.cmp.depth_err_mean,
                k + 1 < n ? "," : "");
    }
    fprintf(f, "]}\n");
    return close_out(f, "json", path);
}

/* ---- the figure ---- */

/* 5x7 glyphs over two descender rows (g j p q y ,), one byte per row, bit 4
 * the leftmost column. */
typedef struct glyph {
    char c;
    uint8_t rows[9];
} glyph_t;

static const glyph_t font[] = {
    {'%', {0x18, 0x19, 0x02, 0x04, 0x08, 0x13, 0x03, 0x00, 0x00}},
    {'(', {0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02, 0x00, 0x00}},
    {')', {0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08, 0x00, 0x00}},
    {'+', {0x00, 0x04, 0x04, 0x1f, 0x04, 0x04, 0x00, 0x00, 0x00}},
    {',', {0x00, 0x00, 0x00, 0x00, 0x00, 0x0c, 0x0c, 0x04, 0x08}},
    {'-', {0x00, 0x00, 0x00, 0x1f, 0x00, 0x00, 0x00, 0x00, 0x00}},
    {'.', {0x00, 0x00, 0x00, 0x00, 0x00, 0x0c, 0x0c, 0x00, 0x00}},
    {'/', {0x01, 0x02, 0x02, 0x04, 0x08, 0x08, 0x10, 0x00, 0x00}},
    {'0', {0x0e, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0e, 0x00, 0x00}},
    {'1', {0x04, 0x0c, 0x04, 0x04, 0x04, 0x04, 0x0e, 0x00, 0x00}},
    {'2', {0x0e, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1f, 0x00, 0x00}},
    {'3', {0x1f, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0e, 0x00, 0x00}},
    {'4', {0x02, 0x06, 0x0a, 0x12, 0x1f, 0x02, 0x02, 0x00, 0x00}},
    {'5', {0x1f, 0x10, 0x1e, 0x01, 0x01, 0x11, 0x0e, 0x00, 0x00}},
    {'6', {0x06, 0x08, 0x10, 0x1e, 0x11, 0x11, 0x0e, 0x00, 0x00}},
    {'7', {0x1f, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08, 0x00, 0x00}},
    {'8', {0x0e, 0x11, 0x11, 0x0e, 0x11, 0x11, 0x0e, 0x00, 0x00}},
    {'9', {0x0e, 0x11, 0x11, 0x0f, 0x01, 0x02, 0x0c, 0x00, 0x00}},
    {':', {0x00, 0x0c, 0x0c, 0x00, 0x0c, 0x0c, 0x00, 0x00, 0x00}},
    {'_', {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x1f, 0x00, 0x00}},
    {'a', {0x00, 0x00, 0x0e, 0x01, 0x0f, 0x11, 0x0f, 0x00, 0x00}},
    {'b', {0x10, 0x10, 0x16, 0x19, 0x11, 0x11, 0x1e, 0x00, 0x00}},
    {'c', {0x00, 0x00, 0x0e, 0x10, 0x10, 0x11, 0x0e, 0x00, 0x00}},
    {'d', {0x01, 0x01, 0x0d, 0x13, 0x11, 0x11, 0x0f, 0x00, 0x00}},
    {'e', {0x00, 0x00, 0x0e, 0x11, 0x1f, 0x10, 0x0e, 0x00, 0x00}},
    {'f', {0x06, 0x09, 0x08, 0x1c, 0x08, 0x08, 0x08, 0x00, 0x00}},
    {'g', {0x00, 0x00, 0x0f, 0x11, 0x11, 0x13, 0x0d, 0x01, 0x0e}},
    {'h', {0x10, 0x10, 0x16, 0x19, 0x11, 0x11, 0x11, 0x00, 0x00}},
    {'i', {0x04, 0x00, 0x0c, 0x04, 0x04, 0x04, 0x0e, 0x00, 0x00}},
    {'j', {0x02, 0x00, 0x06, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0c}},
    {'k', {0x10, 0x10, 0x12, 0x14, 0x18, 0x14, 0x12, 0x00, 0x00}},
    {'l', {0x0c, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0e, 0x00, 0x00}},
    {'m', {0x00, 0x00, 0x1a, 0x15, 0x15, 0x11, 0x11, 0x00, 0x00}},
    {'n', {0x00, 0x00, 0x16, 0x19, 0x11, 0x11, 0x11, 0x00, 0x00}},
    {'o', {0x00, 0x00, 0x0e, 0x11, 0x11, 0x11, 0x0e, 0x00, 0x00}},
    {'p', {0x00, 0x00, 0x1e, 0x11, 0x11, 0x11, 0x1e, 0x10, 0x10}},
    {'q', {0x00, 0x00, 0x0d, 0x13, 0x11, 0x11, 0x0f, 0x01, 0x01}},
    {'r', {0x00, 0x00, 0x16, 0x19, 0x10, 0x10, 0x10, 0x00, 0x00}},
    {'s', {0x00, 0x00, 0x0f, 0x10, 0x0e, 0x01, 0x1e, 0x00, 0x00}},
    {'t', {0x08, 0x08, 0x1c, 0x08, 0x08, 0x09, 0x06, 0x00, 0x00}},
    {'u', {0x00, 0x00, 0x11, 0x11, 0x11, 0x13, 0x0d, 0x00, 0x00}},
    {'v', {0x00, 0x00, 0x11, 0x11, 0x11, 0x0a, 0x04, 0x00, 0x00}},
    {'w', {0x00, 0x00, 0x11, 0x11, 0x15, 0x15, 0x0a, 0x00, 0x00}},
    {'x', {0x00, 0x00, 0x11, 0x0a, 0x04, 0x0a, 0x11, 0x00, 0x00}},
    {'y', {0x00, 0x00, 0x11, 0x11, 0x11, 0x13, 0x0d, 0x01, 0x0e}},
    {'z', {0x00, 0x00, 0x1f, 0x02, 0x04, 0x08, 0x1f, 0x00, 0x00}},
};

static const uint8_t *glyph_rows(char c)
{
    if (c >= 'A' && c <= 'Z')
        c = (char)(c - 'A' + 'a');
    for (size_t k = 0; k < sizeof font / sizeof font[0]; k++)
        if (font[k].c == c)
            return font[k].rows;
    return NULL; /* space and anything else: blank */
}

/* Text at (x, y) (top left) in img (w x h RGB), each font pixel scale x scale. */
static void draw_text(uint8_t *img, int w, int h, int x, int y, int scale, const char *s, uint8_t v)
{
    for (; *s; s++, x += 6 * scale) {
        const uint8_t *g = glyph_rows(*s);
        if (!g)
            continue;
        for (int r = 0; r < 9; r++)
            for (int c = 0; c < 5; c++) {
                if (!(g[r] >> (4 - c) & 1))
                    continue;
                for (int dy = 0; dy < scale; dy++)
                    for (int dx = 0; dx < scale; dx++) {
                        int px = x + c * scale + dx, py = y + r * scale + dy;
                        if (px >= 0 && px < w && py >= 0 && py < h)
                            memset(img + 3 * ((size_t)py * (size_t)w + (size_t)px), v, 3);
                    }
            }
    }
}

static int figure(const char *path, int cell, const be_list_t *engines)
{
    static const char *const scenes[2] = {"teapot28", "teapot"};
    /* The labels' size: double when the longest fits the cell. */
    size_t longest = 0;
    for (int c = 0; c < engines->n; c++)
        longest = strlen(engines->item[c]) > longest ? strlen(engines->item[c]) : longest;
    longest += strlen("teapot28: ") + (g_tol != 0.5 ? strlen(", 00.00 px") : 0);
    const int gap = 2, scale = (int)longest * 12 <= cell - 8 ? 2 : 1, label = 9 * scale + 6;
    const int ncol = engines->n, W = ncol * cell + (ncol + 1) * gap, H = 2 * (cell + label) + 3 * gap;
    uint8_t *img = calloc((size_t)W * (size_t)H, 3);
    if (!img) {
        fprintf(stderr, "bench_engines: out of memory\n");
        return -1;
    }
    memset(img, 96, (size_t)W * (size_t)H * 3); /* the grid's lines */
    int rc = 0;
    for (int r = 0; r < 2 && !rc; r++) {
        scene_t s;
        camera_t cam;
        screen_scene_t ss;
        if (setup(scenes[r], cell, &s, &cam, &ss)) {
            rc = -1;
            break;
        }
        for (int c = 0; c < ncol && !rc; c++) {
            const engine_t *e = engine_find(engines->item[c]);
            framebuffer_t fb;
            engine_stats_t st;
            char err[256];
            if (fb_alloc(&fb, cell, cell) || render_once(e, &ss, &cam, &fb, &st, err, sizeof err)) {
                fprintf(stderr, "bench_engines: --figure: %s on %s failed\n", e->name, scenes[r]);
                fb_free(&fb);
                rc = -1;
                break;
            }
            fprintf(stderr, "figure: %s %s %.1f ms\n", scenes[r], e->name, 1e-6 * (double)st.time_ns);
            int x0 = gap + c * (cell + gap), y0 = gap + r * (cell + label + gap);
            for (int y = 0; y < label; y++)
                memset(img + 3 * ((size_t)(y0 + y) * (size_t)W + (size_t)x0), 24, (size_t)cell * 3);
            char text[64];
            if (g_tol != 0.5)
                snprintf(text, sizeof text, "%s: %s, %g px", scenes[r], e->name, g_tol);
            else
                snprintf(text, sizeof text, "%s: %s", scenes[r], e->name);
            draw_text(img, W, H, x0 + 4, y0 + 3, scale, text, 235);
            for (int y = 0; y < cell; y++)
                memcpy(img + 3 * ((size_t)(y0 + label + y) * (size_t)W + (size_t)x0),
                       fb.rgb + 3 * (size_t)y * (size_t)cell, (size_t)cell * 3);
            fb_free(&fb);
        }
        screen_scene_free(&ss);
        scene_free(&s);
    }
    if (!rc) {
        framebuffer_t out = {.width = W, .height = H, .rgb = img};
        pl_diag_t d = {0};
        if (image_write_rgb(path, &out, &d)) {
            fprintf(stderr, "bench_engines: --figure %s: %s\n", path, d.msg);
            rc = -1;
        } else {
            fprintf(stderr, "wrote %s (%dx%d)\n", path, W, H);
        }
    }
    free(img);
    return rc;
}

int main(int argc, char **argv)
{
#ifdef __GLIBC__
    /* A fixed threshold: frames are always mapped and unmapped, never kept in
     * the heap, so each child's growth is its own. */
    mallopt(M_MMAP_THRESHOLD, 256 * 1024);
#endif
    long runs = 3, cell = 256;
    char sizes_buf[256] = "512,2048", scenes_buf[256] = "teapot,teacup,teaspoon", engines_buf[512] = "";
    const char *csv = NULL, *json = NULL, *fig = NULL;
    for (int k = 0; engine_list[k]; k++) {
        if (k)
            strncat(engines_buf, ",", sizeof engines_buf - strlen(engines_buf) - 1);
        strncat(engines_buf, engine_list[k]->name, sizeof engines_buf - strlen(engines_buf) - 1);
    }
    for (int k = 1; k < argc; k++) {
        const char *a = argv[k];
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            usage(stdout);
            return 0;
        }
        if (k + 1 >= argc) {
            fprintf(stderr, "bench_engines: %s: %s\n", a,
                    a[0] == '-' ? "needs a value" : "unexpected argument");
            usage(stderr);
            return 2;
        }
        const char *v = argv[++k];
        char *dst = NULL;
        size_t cap = 0;
        if (!strcmp(a, "--runs")) {
            if (parse_int(a, v, 1, BE_MAX_RUNS, &runs))
                return 2;
        } else if (!strcmp(a, "--cell")) {
            if (parse_int(a, v, 32, 1024, &cell))
                return 2;
        } else if (!strcmp(a, "--sizes")) {
            dst = sizes_buf;
            cap = sizeof sizes_buf;
        } else if (!strcmp(a, "--scenes")) {
            dst = scenes_buf;
            cap = sizeof scenes_buf;
        } else if (!strcmp(a, "--engines")) {
            dst = engines_buf;
            cap = sizeof engines_buf;
        } else if (!strcmp(a, "--tolerance")) {
            char *end;
            errno = 0;
            g_tol = strtod(v, &end);
            if (errno || end == v || *end || !(g_tol >= PL_TOL_MIN_PX && g_tol <= 64.0)) {
                fprintf(stderr, "bench_engines: --tolerance: '%s' is not a number in [1/64, 64]\n", v);
                return 2;
            }
        } else if (!strcmp(a, "--csv")) {
            csv = v;
        } else if (!strcmp(a, "--json")) {
            json = v;
        } else if (!strcmp(a, "--figure")) {
            fig = v;
        } else {
            fprintf(stderr, "bench_engines: unknown option '%s'\n", a);
            usage(stderr);
            return 2;
        }
        if (dst) {
            if (strlen(v) >= cap) {
                fprintf(stderr, "bench_engines: %s: value too long\n", a);
                return 2;
            }
            strcpy(dst, v);
        }
    }
    be_list_t sizes, scenes, engines;
    if (parse_list("--engines", engines_buf, &engines))
        return 2;
    for (int k = 0; k < engines.n; k++)
        if (!engine_find(engines.item[k])) {
            fprintf(stderr, "bench_engines: --engines: unknown engine '%s'\n", engines.item[k]);
            return 2;
        }
    if (fig)
        return figure(fig, (int)cell, &engines) ? 1 : 0;
    if (parse_list("--sizes", sizes_buf, &sizes) || parse_list("--scenes", scenes_buf, &scenes))
        return 2;
    int size_v[BE_MAX_LIST];
    for (int k = 0; k < sizes.n; k++) {
        long s;
        if (parse_int("--sizes", sizes.item[k], 16, BE_MAX_SIZE, &s))
            return 2;
        size_v[k] = (int)s;
    }
    for (int k = 0; k < scenes.n; k++) {
        scene_t s;
        if (scene_builtin(scenes.item[k], &s) != PL_OK) {
            fprintf(stderr, "bench_engines: --scenes: unknown built-in scene '%s'\n", scenes.item[k]);
            return 2;
        }
        scene_free(&s);
    }
    int nrows = sizes.n * scenes.n * engines.n, done = 0;
    be_row_t *rows = calloc((size_t)nrows, sizeof *rows);
    if (!rows) {
        fprintf(stderr, "bench_engines: out of memory\n");
        return 1;
    }
    int rc = 0;
    for (int sc = 0; sc < scenes.n && !rc; sc++)
        for (int sz = 0; sz < sizes.n && !rc; sz++) {
            scene_t s;
            camera_t cam;
            screen_scene_t ss;
            if (setup(scenes.item[sc], size_v[sz], &s, &cam, &ss)) {
                rc = 1;
                break;
            }
            framebuffer_t ref;
            engine_stats_t rst;
            char err[256];
            double t0 = now_ms();
            if (fb_alloc(&ref, size_v[sz], size_v[sz]) ||
                render_once(&engine_raycast, &ss, &cam, &ref, &rst, err, sizeof err)) {
                fprintf(stderr, "bench_engines: the raycast reference of %s at %d failed\n", scenes.item[sc],
                        size_v[sz]);
                fb_free(&ref);
                rc = 1;
            }
            fprintf(stderr, "reference %s %d: raycast %.0f ms\n", scenes.item[sc], size_v[sz], now_ms() - t0);
            for (int en = 0; en < engines.n && !rc; en++) {
                be_row_t *w = &rows[done];
                snprintf(w->scene, sizeof w->scene, "%s", scenes.item[sc]);
                snprintf(w->engine, sizeof w->engine, "%s", engines.item[en]);
                w->size = size_v[sz];
                if (measure(engine_find(engines.item[en]), &ss, &cam, &ref, (int)runs, w)) {
                    rc = 1;
                    break;
                }
                done++;
                fprintf(stderr, "[%d/%d] %s %d %s: %s %.1f ms, mismatch %.3f%%, RSS %.1f MiB\n", done, nrows,
                        w->scene, w->size, w->engine, w->r.ok ? "median" : "FAILED", w->r.median_ms,
                        mismatch_pct(w), (double)w->rss_peak_kib / 1024.0);
            }
            fb_free(&ref);
            screen_scene_free(&ss);
            scene_free(&s);
        }
    print_markdown(rows, done, (int)runs);
    if (csv && write_csv(csv, rows, done, (int)runs))
        rc = 1;
    if (json && write_json(json, rows, done, (int)runs))
        rc = 1;
    for (int k = 0; k < done; k++)
        if (!rows[k].r.ok)
            rc = 1;
    free(rows);
    return rc;
}
