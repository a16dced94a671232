/* blinn_edges.c - a figure for docs/engine-blinn.md, not a benchmark: the
 * edge points engine blinn finds on every scan line, over its picture dimmed.
 * Boundary points (the paper's equations (a)-(d)) are orange and silhouette
 * points (Y = ys, Zn = 0) are green, two pixels wide; points on hidden surface
 * are left out. This is the paper's Fig. 2, "two types of edges for curved surfaces",
 * for a whole scene.
 *
 *   blinn_edges SCENE OUT.png [SIZE]      default SIZE 512 (square)
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench_util.h"
#include "engine_blinn.h"
#include "image.h"

typedef struct ectx {
    framebuffer_t *fb;
    int j;
    uint64_t boundary, silhouette;
} ectx_t;

static void no_pixel(void *ctx, int i, double u, double v)
{
    (void)ctx;
    (void)i;
    (void)u;
    (void)v;
}

static void on_edge(void *ctx, int sil, double x, double zs)
{
    ectx_t *e = ctx;
    framebuffer_t *fb = e->fb;
    double fl = floor(x);
    long i = lrint(fl);
    if (i < 0 || i >= fb->width)
        return;
    size_t k = (size_t)e->j * (size_t)fb->width + (size_t)i;
    e->boundary += (uint64_t)!sil;
    e->silhouette += (uint64_t)sil;
    /* Visible when no nearer surface was drawn at this pixel (the pixel's
     * depth is at its centre; allow for the slope across half a pixel). */
    if (fb->mask[k] && zs > (double)fb->depth[k] + 2e-5)
        return;
    static const uint8_t col[2][3] = {{255, 150, 30}, {70, 255, 70}};
    /* Two pixels wide: this one and the neighbour on the point's side. */
    long i2 = x - fl < 0.5 ? i - 1 : i + 1;
    memcpy(&fb->rgb[3 * k], col[sil], 3);
    if (i2 >= 0 && i2 < fb->width)
        memcpy(&fb->rgb[3 * (k + (size_t)(i2 - i))], col[sil], 3);
}

int main(int argc, char **argv)
{
    if (argc < 3 || argc > 4) {
        fprintf(stderr, "usage: blinn_edges SCENE OUT.png [SIZE]\n");
        return 2;
    }
    int size = bench_arg_int("blinn_edges", "SIZE", argc > 3 ? argv[3] : NULL, 512, 16, 4096);
    if (size < 0)
        return 2;
    bench_frame_t f;
    if (bench_frame_open(&f, "blinn_edges", argv[1], size, size))
        return 1;
    pl_diag_t d = {0};
    render_opts_t o;
    render_opts_default(&o);
    engine_stats_t st = {0};
    if (engine_blinn.render(&f.ss, &f.cam, &o, &f.fb, &st, &d)) {
        fprintf(stderr, "blinn_edges: %s\n", d.msg);
        return 1;
    }
    for (size_t k = 0; k < (size_t)size * (size_t)size * 3; k++)
        f.fb.rgb[k] = (uint8_t)(f.fb.rgb[k] / 3);
    bl_work_t *w;
    if (bl_work_new(&w))
        return 1;
    ectx_t e = {&f.fb, 0, 0, 0};
    bl_work_set_edge_fn(w, on_edge, &e);
    bl_count_t c = {0};
    for (size_t p = 0; p < f.ss.count; p++) {
        bl_surf_t sf;
        bl_track_t t;
        bl_surf_persp(&sf, &f.cam, (const vec3(*)[4])f.ss.patches[p].w);
        bl_track_init(&t, &sf, &c);
        for (int j = 0; j < size; j++) {
            e.j = j;
            if (bl_scan_line(w, &sf, &t, j + 0.5, size, no_pixel, NULL, &c))
                return 1;
        }
    }
    bl_work_free(w);
    if (image_write_rgb(argv[2], &f.fb, &d)) {
        fprintf(stderr, "blinn_edges: %s\n", d.msg);
        return 1;
    }
    printf("%s: %llu boundary and %llu silhouette points on %d lines, %llu patches\n", argv[2],
           (unsigned long long)e.boundary, (unsigned long long)e.silhouette, size, (unsigned long long)f.ss.count);
    bench_frame_close(&f);
    return 0;
}
