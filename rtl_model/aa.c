/* aa.c - anti-aliasing resolve for ZB (contract in aa.h). */
#include "aa.h"

#include <string.h>

static int aa__log2(int n)
{
    int s = 0;
    while ((1 << s) < n)
        s++;
    return s;
}

int aa_check(const rtl_config_t *c)
{
    int n = aa_n(c); /* 0 or 1: off (a config not made by rtl_config_default) */
    if (n == 1)
        return 0;
    if (n > AA_MAX_SAMPLES || (n & (n - 1)) != 0)
        return -1;
    if (c->zb_aa_resolve_per_clock < 1 || c->zb_aa_resolve_per_clock > 64)
        return -1;
    if ((int64_t)c->width * n > AA_MAX_DIM || (int64_t)c->height * n > AA_MAX_DIM)
        return -1;
    return 0;
}

void aa_sample_config(const rtl_config_t *pix, rtl_config_t *smp)
{
    *smp = *pix;
    int n = aa_n(pix);
    if (n == 1)
        return;
    smp->width = pix->width * n;
    smp->height = pix->height * n;
    smp->su_flatness_px = pix->su_flatness_px * n; /* the same tolerance in pixels */
}

uint64_t aa_buffer_bits(const rtl_config_t *pix)
{
    int n = aa_n(pix);
    if (n == 1)
        return 0;
    uint64_t s = (uint64_t)aa__log2(n), w = (uint64_t)pix->width, zb = (uint64_t)fx_width(&pix->z);
    uint64_t sub = w * (uint64_t)n * (zb + 24u + 1u);
    uint64_t acc = w * (3u * (8u + 2u * s) + 2u * s + 1u + zb);
    return sub + acc;
}

void aa_buffer_sizes(const rtl_config_t *pix, size_t *samples, size_t *pixels)
{
    int n = aa_n(pix);
    *samples = n == 1 ? 0 : (size_t)pix->width * (size_t)n;
    *pixels = n == 1 ? 0 : (size_t)pix->width;
}

void aa_init(aa_t *a, const rtl_config_t *smp)
{
    memset(a, 0, sizeof *a);
    a->n = aa_n(smp);
    a->shift = aa__log2(a->n);
    a->w = smp->width / a->n;
    a->h = smp->height / a->n;
    a->per_clock = smp->zb_aa_resolve_per_clock > 0 ? smp->zb_aa_resolve_per_clock : 1;
    a->ready = a->n == 1;
    a->far = (uint32_t)fx_max(&smp->z);
    a->lo = a->row_lo = INT32_MAX;
    a->hi = a->row_hi = -1;
}

int aa_attach(aa_t *a, aa_buf_t b)
{
    if (a->n == 1)
        return 0;
    if (!b.sdepth || !b.srgb || !b.scov || !b.acc || !b.cnt || !b.zmin)
        return -1;
    a->b = b;
    a->ready = 1;
    aa_reset(a);
    return 0;
}

/* Storage cleared and registers at their reset values. */
void aa_reset(aa_t *a)
{
    a->lo = a->row_lo = INT32_MAX;
    a->hi = a->row_hi = -1;
    if (a->n == 1 || !a->ready)
        return;
    size_t ns = (size_t)a->w * (size_t)a->n, np = (size_t)a->w;
    for (size_t k = 0; k < ns; k++)
        a->b.sdepth[k] = a->far;
    memset(a->b.srgb, 0, ns * 3);
    memset(a->b.scov, 0, ns);
    memset(a->b.acc, 0, np * 3 * sizeof *a->b.acc);
    memset(a->b.cnt, 0, np * sizeof *a->b.cnt);
    for (size_t k = 0; k < np; k++)
        a->b.zmin[k] = a->far;
}

uint32_t aa_resolve(aa_t *a, aa_stats_t *st, int32_t jsub, uint32_t *depth, uint8_t *rgb, uint8_t *cov)
{
    int n = a->n, last = aa_last(a, jsub);
    uint32_t far = a->far;
    uint64_t pix = 0;
    st->sublines++;
    if (a->lo <= a->hi) {
        for (int32_t p = a->lo; p <= a->hi; p++) {
            for (int k = 0; k < n; k++) {
                size_t s = (size_t)p * (size_t)n + (size_t)k;
                if (!a->b.scov[s])
                    continue;
                for (int c = 0; c < 3; c++)
                    a->b.acc[3 * (size_t)p + (size_t)c] += a->b.srgb[3 * s + (size_t)c];
                a->b.cnt[p]++;
                if (a->b.sdepth[s] < a->b.zmin[p])
                    a->b.zmin[p] = a->b.sdepth[s];
                a->b.sdepth[s] = far;
                a->b.srgb[3 * s] = a->b.srgb[3 * s + 1] = a->b.srgb[3 * s + 2] = 0;
                a->b.scov[s] = 0;
            }
        }
        if (a->lo < a->row_lo)
            a->row_lo = a->lo;
        if (a->hi > a->row_hi)
            a->row_hi = a->hi;
        if (!last)
            pix = (uint64_t)(a->hi - a->lo + 1);
    }
    a->lo = INT32_MAX;
    a->hi = -1;
    if (last && a->row_lo <= a->row_hi) {
        /* The same pass over the row's range writes the pixels out. */
        int sh = 2 * a->shift;
        uint32_t half = 1u << (sh - 1);
        int32_t line = jsub >> a->shift;
        for (int32_t p = a->row_lo; p <= a->row_hi; p++) {
            for (int c = 0; c < 3; c++) {
                uint32_t *s = &a->b.acc[3 * (size_t)p + (size_t)c];
                rgb[3 * (size_t)p + (size_t)c] = (uint8_t)((*s + half) >> sh); /* half up; <= 255 */
                *s = 0;
            }
            if (a->b.cnt[p]) {
                cov[p] = 1;
                depth[p] = a->b.zmin[p];
            }
            st->samples_covered += a->b.cnt[p];
            if (a->b.tap_cnt && line >= 0 && line < a->h)
                a->b.tap_cnt[(size_t)line * (size_t)a->w + (size_t)p] = a->b.cnt[p];
            a->b.cnt[p] = 0;
            a->b.zmin[p] = far;
        }
        pix = (uint64_t)(a->row_hi - a->row_lo + 1);
        a->row_lo = INT32_MAX;
        a->row_hi = -1;
    }
    st->resolve_pixels += pix;
    uint32_t cyc = (uint32_t)((pix + (uint64_t)a->per_clock - 1) / (uint64_t)a->per_clock);
    st->resolve_cycles += cyc;
    return cyc;
}
