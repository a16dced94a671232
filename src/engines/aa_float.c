/* aa_float.c - anti-aliasing accumulators of engine float (contract in aa_float.h). */
#include "aa_float.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "grow.h"
#include "numerics.h"

int aaf_valid(int n) { return n == 1 || n == 2 || n == 4 || n == 8 || n == 16; }

int aaf_init(aaf_t *a, int n, int w)
{
    memset(a, 0, sizeof *a);
    a->n = n;
    a->w = w;
    a->acc = calloc((size_t)w * 3, sizeof *a->acc);
    a->cnt = calloc((size_t)w, sizeof *a->cnt);
    a->zmin = malloc((size_t)w * sizeof *a->zmin);
    if (!a->acc || !a->cnt || !a->zmin) {
        aaf_free(a);
        return PL_ERR_NOMEM;
    }
    for (int i = 0; i < w; i++)
        a->zmin[i] = 1.0;
    return PL_OK;
}

void aaf_free(aaf_t *a)
{
    PL_FREE_ZERO(a, a->acc, a->cnt, a->zmin);
}

static double clamp01(double v) { return v > 0.0 ? (v < 1.0 ? v : 1.0) : 0.0; }

void aaf_subline(aaf_t *a, const double *zline, const double *iline, const uint8_t *mline, vec3 colour)
{
    size_t ns = (size_t)a->w * (size_t)a->n;
    for (size_t s = 0; s < ns; s++) {
        if (!mline[s])
            continue;
        size_t p = s / (size_t)a->n;
        double in = iline[s];
        a->acc[3 * p + 0] += clamp01(in * colour.x);
        a->acc[3 * p + 1] += clamp01(in * colour.y);
        a->acc[3 * p + 2] += clamp01(in * colour.z);
        a->cnt[p]++;
        if (zline[s] < a->zmin[p])
            a->zmin[p] = zline[s];
    }
}


void aaf_row(aaf_t *a, framebuffer_t *fb, long row)
{
    double inv = 1.0 / ((double)a->n * (double)a->n);
    size_t base = (size_t)row * (size_t)a->w;
    for (int i = 0; i < a->w; i++) {
        if (a->cnt[i]) {
            for (int c = 0; c < 3; c++)
                fb->rgb[3 * (base + (size_t)i) + (size_t)c] = nm_to8(a->acc[3 * (size_t)i + (size_t)c] * inv);
            fb->mask[base + (size_t)i] = 1;
            fb->depth[base + (size_t)i] = (float)a->zmin[i];
        }
        if (fb->cov)
            fb->cov[base + (size_t)i] = (float)((double)a->cnt[i] * inv);
        a->acc[3 * (size_t)i] = a->acc[3 * (size_t)i + 1] = a->acc[3 * (size_t)i + 2] = 0.0;
        a->cnt[i] = 0;
        a->zmin[i] = 1.0;
    }
}
