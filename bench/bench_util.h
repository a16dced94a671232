/* bench_util.h - what the benchmarks share: a scene seen from its default
 * view and projected, with a framebuffer to render it into; medians; a
 * monotonic clock. Timing goals live in bench/, never in tests/. */
#ifndef PL_BENCH_UTIL_H
#define PL_BENCH_UTIL_H

#include <stdint.h>

#include "camera.h"
#include "engine.h"
#include "engine_rtl.h"
#include "scene.h"

typedef struct {
    scene_t s;
    view_t v;           /* camera_default_view at the size asked for */
    camera_t cam;
    screen_scene_t ss;  /* s projected through cam */
    framebuffer_t fb;   /* v.width x v.height */
    render_opts_t o;    /* render_opts_default's, for the caller to change */
} bench_frame_t;

/* Loads scene (scene_load: a built-in name, random:N, or a file), sees it at
 * w x h from camera_default_view, projects it, allocates the framebuffer and
 * sets the options to render_opts_default's.
 * 0, or -1 after a message on stderr led by who (nothing is left to free). */
int bench_frame_open(bench_frame_t *f, const char *who, const char *scene, int w, int h);
void bench_frame_close(bench_frame_t *f);

/* One render of f with eng and options o into f->fb, st zeroed first (its
 * time_ns is the engine's time) with engine rtl's counters attached
 * (rtl_stats_of(st), valid until the next bench_render with engine rtl). The engine's status
 * (0: PL_OK). */
int bench_render(bench_frame_t *f, const engine_t *eng, const render_opts_t *o, engine_stats_t *st);

/* Sorts v[0..n) and returns its upper median, v[n / 2]. */
uint64_t bench_median_u64(uint64_t *v, int n);
/* Sorts v[0..n) and returns its median (the mean of the middle two when n is even). */
double bench_median_d(double *v, int n);
/* Sorts v[0..n) ascending. */
void bench_sort_d(double *v, int n);

/* The integer in arg (atoi; NULL: dflt) when it lies in lo..hi (lo >= 0);
 * else -1 after the message "who: name must be lo..hi, not arg" on stderr. */
int bench_arg_int(const char *who, const char *name, const char *arg, int dflt, int lo, int hi);

/* A benchmark's arguments REPEATS [SIZE...]: *reps from argv[1] (default
 * dflt_reps) in 1..64, and the sizes argv[2...] (none: the n_dflt sizes at
 * dflt), each in 16..4096, into sizes[0..max). Returns how many sizes, or -1
 * after a message led by who (a bad value, or more than max sizes). */
int bench_args(int argc, char **argv, const char *who, int dflt_reps, const int *dflt, int n_dflt, int *sizes,
               int max, int *reps);

/* CLOCK_MONOTONIC in seconds. */
double bench_now_s(void);

#endif
