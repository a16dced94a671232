#if defined(__linux__) && !defined(_DEFAULT_SOURCE)
#define _DEFAULT_SOURCE /* madvise(MADV_HUGEPAGE) for the framebuffer planes */
#endif
#include "engine.h"

#include "grow.h"
#include "hwcfg.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#if defined(__linux__)
#include <sys/mman.h>
#endif

/* A framebuffer plane of n bytes. A large one (4 MiB and more: 2048 x 2048
 * RGB is 12 MiB) is 2 MiB aligned and asks Linux for transparent huge pages,
 * so that the engine's first touch of its pages costs a fault per 2 MiB, not
 * per 4 KiB: in a virtual machine those faults were a third of `render`'s
 * time at 2048 x 2048. Freed with free(). */
static void *fb__plane(size_t n)
{
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    const size_t huge = (size_t)2 << 20;
    if (n >= 2 * huge) {
        size_t sz = (n + huge - 1) / huge * huge;
        void *p = aligned_alloc(huge, sz);
        if (p)
            (void)madvise(p, sz, MADV_HUGEPAGE); /* advice only: without it, ordinary pages */
        return p;
    }
#endif
    return malloc(n);
}

const engine_t *const engine_list[] = {&engine_rtl,     &engine_float,   &engine_raycast,
                                       &engine_blinn,   &engine_whitted, &engine_combined, NULL};

uint64_t engine_sample_limit = ENGINE_MAX_SAMPLES;

int engine_check_frame(int width, int height, int aa, double tol, pl_diag_t *d)
{
    if (width < 1 || height < 1 || width > VIEW_MAX_SIZE || height > VIEW_MAX_SIZE)
        return pl_diag_set(d, PL_ERR_RANGE, NULL, 0, "frame %dx%d: each side must be in 1..%d (--size)", width,
                           height, VIEW_MAX_SIZE);
    if (aa < 1)
        aa = 1;
    uint64_t n = (uint64_t)width * (uint64_t)height * (uint64_t)aa * (uint64_t)aa;
    if (n > engine_sample_limit)
        return pl_diag_set(d, PL_ERR_RANGE, NULL, 0,
                           "frame %dx%d with %d x %d samples a pixel is %llu samples, over the limit of %llu: "
                           "lower --size or --aa (zb.aa_samples)",
                           width, height, aa, aa, (unsigned long long)n, (unsigned long long)engine_sample_limit);
    if (!(tol >= PL_TOL_MIN_PX && tol <= 64.0))
        return pl_diag_set(d, PL_ERR_RANGE, NULL, 0,
                           "flatness tolerance %g px outside [1/64, 64] (--tolerance, su.flatness_px): a finer "
                           "one multiplies the subdivision work without a visible change",
                           tol);
    return PL_OK;
}

int engine_render_begin(const screen_scene_t *ss, const render_opts_t *o, const framebuffer_t *fb,
                        engine_stats_t *st, struct timespec *t0, pl_diag_t *d)
{
    int rc = engine_check_frame(fb->width, fb->height, o->aa, o->flat_tol, d); /* before any allocation */
    if (rc)
        return rc;
    clock_gettime(CLOCK_MONOTONIC, t0);
    st->patches = ss->count;
    st->near_splits = ss->near_splits;
    st->near_culled = ss->near_culled + ss->near_capped;
    return PL_OK;
}

void engine_render_time(engine_stats_t *st, const struct timespec *t0)
{
    struct timespec t1;
    clock_gettime(CLOCK_MONOTONIC, &t1);
    st->time_ns = (uint64_t)(t1.tv_sec - t0->tv_sec) * 1000000000u + (uint64_t)(t1.tv_nsec - t0->tv_nsec);
}

/* Each capability's option, as the messages name it, and its verb. */
static const struct {
    unsigned cap;
    const char *option;
    const char *verb;
} cap_names[] = {
    {ENGINE_CAP_AA, "--aa (zb.aa_samples)", "needs"},
    {ENGINE_CAP_CULL, "--cull-backfaces (su.cull_backfaces)", "needs"},
    {ENGINE_CAP_VIS, "--visibility and --alpha", "need"},
    {ENGINE_CAP_OBSERVE, "--vcd, --trace and --per-line", "need"},
    {ENGINE_CAP_HW, "a hardware description", "needs"},
    {ENGINE_CAP_STREAM, "a streamed scene", "needs"},
    {ENGINE_CAP_EXACT_LEAVES, "exact leaves", "need"},
    {ENGINE_CAP_PROJECTION, "--projection", "needs"},
};

unsigned render_opts_needs(const render_opts_t *o)
{
    unsigned need = 0;
    if (o->aa > 1)
        need |= ENGINE_CAP_AA;
    if (o->cull_backfaces)
        need |= ENGINE_CAP_CULL;
    if (o->visibility != VIS_ZBUFFER || o->alpha < 1.0)
        need |= ENGINE_CAP_VIS;
    return need;
}

int engine_check_caps(const engine_t *eng, unsigned need, pl_diag_t *d)
{
    unsigned miss = need & ~eng->caps;
    if (!miss)
        return PL_OK;
    size_t k = 0;
    while (k + 1 < sizeof cap_names / sizeof cap_names[0] && !(miss & cap_names[k].cap))
        k++;
    /* the engines that have it, in alphabetical order: "A, B or C" */
    const engine_t *has[16];
    int n = 0;
    for (int e = 0; engine_list[e] && n < 16; e++)
        if (engine_list[e]->caps & cap_names[k].cap) {
            int at = n++;
            while (at > 0 && strcmp(has[at - 1]->name, engine_list[e]->name) > 0) {
                has[at] = has[at - 1];
                at--;
            }
            has[at] = engine_list[e];
        }
    char list[160] = "";
    size_t len = 0;
    for (int j = 0; j < n && len < sizeof list; j++)
        len += (size_t)snprintf(list + len, sizeof list - len, "%s%s", j == 0 ? "" : j == n - 1 ? " or " : ", ",
                                has[j]->name);
    return pl_diag_set(d, PL_ERR_USAGE, NULL, 0, "%s %s engine %s, not '%s'", cap_names[k].option, cap_names[k].verb,
                       n ? list : "(none)", eng->name);
}

const engine_t *engine_find(const char *name)
{
    for (int k = 0; engine_list[k]; k++)
        if (strcmp(engine_list[k]->name, name) == 0)
            return engine_list[k];
    return NULL;
}

/* fb_alloc (zeroed planes, depth 1) or fb_alloc_uninit (planes from fb__plane, left as they come). */
static int fb__alloc(framebuffer_t *fb, int width, int height, int zeroed)
{
    memset(fb, 0, sizeof *fb);
    if (width < 1 || height < 1 || width > VIEW_MAX_SIZE || height > VIEW_MAX_SIZE)
        return PL_ERR_RANGE;
    size_t n = (size_t)width * (size_t)height;
    if (zeroed) { /* calloc: the zero planes come from fresh pages, untouched until drawn */
        fb->rgb = calloc(n, 3);
        fb->depth = malloc(n * sizeof *fb->depth);
        fb->mask = calloc(n, 1);
    } else {
        fb->rgb = fb__plane(n * 3);
        fb->depth = fb__plane(n * sizeof *fb->depth);
        fb->mask = fb__plane(n);
    }
    if (!fb->rgb || !fb->depth || !fb->mask) {
        fb_free(fb);
        return PL_ERR_NOMEM;
    }
    fb->width = width;
    fb->height = height;
    for (size_t k = 0; zeroed && k < n; k++)
        fb->depth[k] = 1.0f;
    return PL_OK;
}

int fb_alloc(framebuffer_t *fb, int width, int height) { return fb__alloc(fb, width, height, 1); }

int fb_alloc_uninit(framebuffer_t *fb, int width, int height) { return fb__alloc(fb, width, height, 0); }

void fb_clear(framebuffer_t *fb)
{
    size_t n = (size_t)fb->width * (size_t)fb->height;
    memset(fb->rgb, 0, n * 3);
    memset(fb->mask, 0, n);
    for (size_t k = 0; k < n; k++)
        fb->depth[k] = 1.0f;
    if (fb->cov)
        memset(fb->cov, 0, n * sizeof *fb->cov);
}

int fb_alloc_cov(framebuffer_t *fb)
{
    free(fb->cov);
    fb->cov = calloc((size_t)fb->width * (size_t)fb->height, sizeof *fb->cov);
    return fb->cov ? PL_OK : PL_ERR_NOMEM;
}

void fb_free(framebuffer_t *fb)
{
    PL_FREE_ZERO(fb, fb->rgb, fb->depth, fb->mask, fb->cov);
}

uint64_t fb_covered(const framebuffer_t *fb)
{
    size_t n = (size_t)fb->width * (size_t)fb->height, k = 0;
    uint64_t c = 0;
    /* eight mask bytes at a time: the high bit of each byte of t is set
     * exactly where that byte of w is nonzero */
    const uint64_t lo7 = UINT64_C(0x7f7f7f7f7f7f7f7f), hi = UINT64_C(0x8080808080808080);
    for (; k + 8 <= n; k += 8) {
        uint64_t w;
        memcpy(&w, fb->mask + k, 8);
        uint64_t t = (((w & lo7) + lo7) | w) & hi;
        c += ((t >> 7) * UINT64_C(0x0101010101010101)) >> 56; /* the eight 0/1 bytes summed */
    }
    for (; k < n; k++)
        c += fb->mask[k] != 0;
    return c;
}

void render_opts_default(render_opts_t *o)
{
    memset(o, 0, sizeof *o);
    o->flat_tol = 0.5;
    o->max_depth = 24;
    o->reflectance = 1.0;
    o->colour = v3(1.0, 0.86, 0.62);
    o->shading = SHADE_GOURAUD;
    o->gloss = 0.5;
    o->exponent = 40.0;
    o->visibility = VIS_ZBUFFER;
    o->alpha = 1.0;
    o->aa = 1;
    o->merge_depth = ldexp(512.0, -24);
}

double shade_lambert(const camera_t *cam, const render_opts_t *o, vec3 n, vec3 p)
{
    double nl = v3_len(n);
    if (!(nl > 0.0) || !isfinite(nl))
        return 0.0;
    n = v3_scale(n, 1.0 / nl);
    if (v3_dot(n, v3_sub(cam->v.eye, p)) < 0.0)
        n = v3_scale(n, -1.0);
    double ndl = v3_dot(n, cam->light_dir);
    return ndl > 0.0 ? o->reflectance * ndl : 0.0;
}

shade_params_t render_opts_shade_params(const render_opts_t *o)
{
    shade_params_t p = {o->shading, o->reflectance, o->gloss, o->exponent};
    return p;
}
