/* bench_vis.c - the visibility modes' cost (docs/visibility.md): for the
 * teapot at each size, engine rtl's frame cycles, ZB's busy and resolve
 * cycles, the pixels written, compares and tests, the span buffer's bytes,
 * and both engines' host time (medians of R runs) per mode, with and without
 * --alpha 0.6. The docs' table is the 512 row.
 *
 *   bench_vis [REPEATS] [SIZE...]     defaults: 3 repeats, 512
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "camera.h"
#include "engine_rtl.h"
#include "scene.h"

static int cmp_u64(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : x > y;
}

static uint64_t median(uint64_t *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp_u64);
    return v[n / 2];
}

static int run(int size, int reps)
{
    static const struct {
        const char *name;
        vis_mode_t vis;
        double alpha;
    } modes[] = {{"zbuffer", VIS_ZBUFFER, 1.0}, {"x-before-z", VIS_X_BEFORE_Z, 1.0},
                 {"z-before-x", VIS_Z_BEFORE_X, 1.0}, {"z-before-x a=0.6", VIS_Z_BEFORE_X, 0.6}};
    scene_t s;
    if (scene_builtin("teapot", &s))
        return 1;
    view_t v = {0};
    v.width = v.height = size;
    camera_default_view(&s, &v);
    camera_t cam;
    screen_scene_t ss;
    framebuffer_t fb;
    if (camera_init(&cam, &v, NULL) || camera_project_scene(&cam, &s, &ss, NULL) || fb_alloc(&fb, size, size))
        return 1;
    printf("teapot %dx%d\n%-17s %9s %8s %8s %8s %8s %8s %8s %8s %9s %9s\n", size, size, "mode", "cycles", "zb_busy",
           "resolve", "written", "sortcmp", "tests", "zcmp", "buf_B", "rtl_ms", "float_ms");
    for (size_t m = 0; m < sizeof modes / sizeof modes[0]; m++) {
        render_opts_t o;
        render_opts_default(&o);
        o.visibility = modes[m].vis;
        o.alpha = modes[m].alpha;
        uint64_t tr[64], tf[64];
        engine_stats_t st, sf;
        rtl_stats_t rs;
        for (int r = 0; r < reps; r++) {
            memset(&st, 0, sizeof st);
            rtl_stats_attach(&st, &rs);
            memset(&sf, 0, sizeof sf);
            if (engine_rtl.render(&ss, &cam, &o, &fb, &st, NULL) || engine_float.render(&ss, &cam, &o, &fb, &sf, NULL))
                return 1;
            tr[r] = st.time_ns;
            tf[r] = sf.time_ns;
        }
        const zb_vis_stats_t *z = &rs.hw.zb.vis;
        printf("%-17s %9llu %8llu %8llu %8llu %8llu %8llu %8llu %8llu %9.1f %9.1f\n", modes[m].name,
               (unsigned long long)rs.hw.cycles_total, (unsigned long long)rs.hw.unit[U_ZB].busy,
               (unsigned long long)z->resolve_cycles, (unsigned long long)st.pixels_written,
               (unsigned long long)st.vis_sort_compares, (unsigned long long)z->isect_tests,
               (unsigned long long)(modes[m].vis == VIS_ZBUFFER ? st.span_pixels : z->depth_compares),
               (unsigned long long)z->span_buffer_bytes, median(tr, reps) / 1e6, median(tf, reps) / 1e6);
    }
    fb_free(&fb);
    screen_scene_free(&ss);
    scene_free(&s);
    return 0;
}

int main(int argc, char **argv)
{
    int reps = argc > 1 ? atoi(argv[1]) : 3;
    if (reps < 1 || reps > 64) {
        fprintf(stderr, "bench_vis: REPEATS must be in 1..64\n");
        return 2;
    }
    if (argc <= 2)
        return run(512, reps);
    for (int k = 2; k < argc; k++) {
        int size = atoi(argv[k]);
        if (size < 16 || size > 4096) {
            fprintf(stderr, "bench_vis: SIZE must be in 16..4096: %s\n", argv[k]);
            return 2;
        }
        if (run(size, reps))
            return 1;
    }
    return 0;
}
