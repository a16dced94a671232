/* zb_shade.c - ZB's Phong and Blinn shader variants in fixed point (contract
 * in zb_shade.h; the error bounds are derived in docs/shading.md and checked
 * by tests/test_zb_shade.c). */
#include "zb_shade.h"

#include <math.h>
#include <string.h>

static int zbs__bitlen(zbs_u128 x)
{
    uint64_t hi = (uint64_t)(x >> 64), lo = (uint64_t)x;
    if (hi)
        return 128 - __builtin_clzll(hi);
    return lo ? 64 - __builtin_clzll(lo) : 0;
}

/* Signed 128-bit shift right by sh >= 1, rounding half up. */
static int64_t zbs__rshr(zbs_i128 v, int sh) { return (int64_t)((v + ((zbs_i128)1 << (sh - 1))) >> sh); }

int zbs_cycles_per_pixel(const rtl_config_t *cfg)
{
    switch (cfg->shade_model) {
    case ZBS_PHONG: return cfg->shade_phong_cycles;
    case ZBS_BLINN: return cfg->shade_blinn_cycles;
    default: return 1;
    }
}

int zbs_sg_extra_cycles(const rtl_config_t *cfg) { return cfg->shade_model == ZBS_GOURAUD ? 0 : cfg->shade_sg_cycles; }

uint64_t zbs_table_bits(const rtl_config_t *cfg)
{
    if (cfg->shade_model == ZBS_GOURAUD)
        return 0;
    /* rsqrt: indices [2^(T-2), 2^T) are used, 16-bit entries; log2, exp2: 2^B + 1 entries of 17 bits. */
    uint64_t b = 3u * ((uint64_t)1 << (cfg->shade_rsqrt_bits - 2)) * 16u;
    if (cfg->shade_model == ZBS_PHONG)
        b += (((uint64_t)1 << cfg->shade_log_bits) + 1u) * 17u + (((uint64_t)1 << cfg->shade_exp_bits) + 1u) * 17u;
    return b;
}

uint32_t zbs_quad_extra_bits(const rtl_config_t *cfg)
{
    return cfg->shade_model == ZBS_GOURAUD ? 0 : 12u * (uint32_t)(cfg->shade_normal_bits + 2);
}

uint32_t zbs_span_extra_bits(const rtl_config_t *cfg)
{
    /* 6 components, each s1.NB plus sg.frac_bits fraction bits */
    return cfg->shade_model == ZBS_GOURAUD ? 0 : 6u * (uint32_t)(cfg->shade_normal_bits + 2 + cfg->sg_frac_bits);
}

int zbs_init(zbs_t *s, const rtl_config_t *cfg)
{
    if (cfg->shade_model < ZBS_GOURAUD || cfg->shade_model > ZBS_BLINN)
        return -1;
    memset(s, 0, sizeof *s);
    if (cfg->shade_model == ZBS_GOURAUD)
        return 0; /* no shader: the shade.* keys are not read */
    if (cfg->shade_rsqrt_bits < 4 || cfg->shade_rsqrt_bits > ZBS_TAB_MAX_BITS || cfg->shade_log_bits < 2 ||
        cfg->shade_log_bits > ZBS_TAB_MAX_BITS || cfg->shade_exp_bits < 2 || cfg->shade_exp_bits > ZBS_TAB_MAX_BITS)
        return -1;
    if (cfg->shade_normal_bits < 6 || cfg->shade_normal_bits > 20 || cfg->shade_phong_cycles < 1 ||
        cfg->shade_phong_cycles > 64 || cfg->shade_blinn_cycles < 1 || cfg->shade_blinn_cycles > 64 ||
        cfg->shade_sg_cycles < 0 || cfg->shade_sg_cycles > 100)
        return -1;
    s->model = cfg->shade_model;
    s->rs_bits = cfg->shade_rsqrt_bits;
    s->log_bits = cfg->shade_log_bits;
    s->exp_bits = cfg->shade_exp_bits;
    s->nb = cfg->shade_normal_bits;
    /* ROM contents: rounded to nearest. rsqrt entry idx covers mantissas
     * m in [idx, idx + 1) * 2^(2 - T) and holds 1/sqrt of the interval's centre. */
    int t = s->rs_bits;
    for (int i = 1 << (t - 2); i < (1 << t); i++)
        s->rs_tab[i] = (uint16_t)lrint(ldexp(1.0, ZBS_TAB_F) / sqrt(ldexp(i + 0.5, 2 - t)));
    for (int i = 0; i <= (1 << s->log_bits); i++)
        s->log_tab[i] = (uint32_t)lrint(ldexp(log2(1.0 + ldexp(i, -s->log_bits)), ZBS_TAB_F));
    for (int i = 0; i <= (1 << s->exp_bits); i++)
        s->exp_tab[i] = (uint32_t)lrint(ldexp(exp2(-ldexp(i, -s->exp_bits)), ZBS_TAB_F));
    return 0;
}

void zbs_load(zbs_t *s, const zbs_consts_t *k) { s->k = *k; }

uint64_t zbs_rsqrt(const zbs_t *s, zbs_u128 x, int *k)
{
    *k = 0;
    if (x == 0)
        return 0;
    /* x = m 4^k with m in [1, 4): the mantissa at ZBS_RS_F bits, truncated. */
    int b = zbs__bitlen(x);
    int kk = (b - 1) / 2;
    int sh = 2 * kk - ZBS_RS_F;
    uint64_t mq = (uint64_t)(sh >= 0 ? x >> sh : x << -sh); /* [2^30, 2^32) */
    uint64_t idx = mq >> (ZBS_RS_F + 2 - s->rs_bits);
    uint64_t y0 = (uint64_t)s->rs_tab[idx] << (ZBS_RS_F - ZBS_TAB_F);
    /* One Newton step y1 = y0 (3 - m y0^2) / 2, products truncated. */
    zbs_u128 t = ((zbs_u128)mq * y0 * y0) >> (2 * ZBS_RS_F); /* m y0^2, ZBS_RS_F */
    zbs_u128 three = (zbs_u128)3 << ZBS_RS_F;
    uint64_t y1 = t < three ? (uint64_t)(((zbs_u128)y0 * (three - t)) >> (ZBS_RS_F + 1)) : 0;
    *k = kk;
    return y1;
}

int zbs_normalise(const zbs_t *s, const int64_t v[3], int64_t out[3])
{
    zbs_u128 x = 0;
    for (int c = 0; c < 3; c++)
        x += (zbs_u128)((zbs_i128)v[c] * v[c]);
    int k;
    uint64_t y = zbs_rsqrt(s, x, &k);
    if (y == 0) {
        out[0] = out[1] = out[2] = 0;
        return 0;
    }
    /* v y 2^-(30 + k) at ZBS_F fraction bits, rounded half up; k >= 0 so the shift is >= 14. */
    for (int c = 0; c < 3; c++)
        out[c] = zbs__rshr((zbs_i128)v[c] * (zbs_i128)y, ZBS_RS_F + k - ZBS_F);
    return 1;
}

int64_t zbs_recip(const zbs_t *s, int64_t x)
{
    if (x <= 0)
        return 0;
    int k;
    uint64_t y = zbs_rsqrt(s, (zbs_u128)x, &k);
    /* 2^16 / x = y^2 2^(16 - 60 - 2k) real, so at 16 fraction bits y^2 >> (28 + 2k). */
    return (int64_t)(((zbs_u128)y * y) >> (2 * ZBS_RS_F - 2 * ZBS_F + 2 * k));
}

/* log2(x) for x in (0, 1] at ZBS_F, result <= 0 at ZBS_F (floor of the interpolation). */
static int64_t zbs__log2(const zbs_t *s, int64_t x)
{
    int b = zbs__bitlen((zbs_u128)x); /* 1 .. 17 */
    int64_t e = (int64_t)(b - 1 - ZBS_F);
    /* x = 2^(b-1) (1 + f): f at 30 bits */
    uint64_t fq = ((uint64_t)x << (30 - (b - 1))) - ((uint64_t)1 << 30);
    int lb = s->log_bits, r = 30 - lb;
    uint64_t idx = fq >> r, t = fq & (((uint64_t)1 << r) - 1);
    int64_t a = s->log_tab[idx], d = (int64_t)s->log_tab[idx + 1] - a;
    return e * ZBS_ONE + a + (int64_t)(((uint64_t)d * t) >> r); /* d >= 0: log2 increases */
}

int64_t zbs_pow(const zbs_t *s, int64_t x, int64_t n)
{
    if (x <= 0)
        return 0;
    if (x >= ZBS_ONE)
        return ZBS_ONE;
    int64_t lg = zbs__log2(s, x);                    /* < 0 */
    int64_t q = -fx_shr(n * lg, ZBS_N_F, FX_TRUNC);  /* -(n log2 x) >= 0 at ZBS_F, floor of the product */
    int64_t k = q >> ZBS_F, fr = q & (ZBS_ONE - 1);
    if (k > ZBS_F)
        return 0;
    int eb = s->exp_bits, r = ZBS_F - eb;
    int64_t idx = fr >> r, t = fr & (((int64_t)1 << r) - 1);
    int64_t a = s->exp_tab[idx], d = a - (int64_t)s->exp_tab[idx + 1]; /* >= 0: 2^-f decreases */
    int64_t ex = a - ((d * t) >> r);
    return ex >> k;
}

static int64_t zbs__dot(const int64_t a[3], const int64_t b[3])
{
    return (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) >> ZBS_F; /* floor */
}

static int64_t zbs__min(int64_t a, int64_t b) { return a < b ? a : b; }

int64_t zbs_shade(const zbs_t *s, const int64_t n[3], const int64_t d[3])
{
    const zbs_consts_t *k = &s->k;
    int64_t N[3], E[3], H[3], md[3] = {-d[0], -d[1], -d[2]};
    if (!zbs_normalise(s, n, N) || !zbs_normalise(s, md, E))
        return 0;
    int64_t ne = zbs__dot(N, E);
    if (ne < 0) { /* oriented towards the eye, as the float model */
        for (int c = 0; c < 3; c++)
            N[c] = -N[c];
        ne = zbs__dot(N, E);
    }
    int64_t nl = zbs__dot(N, k->light);
    if (nl <= 0)
        return 0; /* light behind the surface: no diffuse, no highlight */
    int64_t in = (k->s * nl) >> ZBS_F;
    int64_t hv[3] = {k->light[0] + E[0], k->light[1] + E[1], k->light[2] + E[2]};
    if (s->model == ZBS_PHONG) {
        if (k->g > 0 && ne > 0 && zbs_normalise(s, hv, H)) {
            int64_t nh = zbs__dot(N, H);
            if (nh > 0)
                in += (k->g * zbs_pow(s, zbs__min(nh, ZBS_ONE), k->n)) >> ZBS_F;
        }
    } else if (s->model == ZBS_BLINN) {
        if (k->g1s > 0 && ne > 0 && zbs_normalise(s, hv, H)) {
            int64_t nh = zbs__min(zbs__dot(N, H), ZBS_ONE), eh = zbs__min(zbs__dot(E, H), ZBS_ONE);
            if (nh > 0 && eh > 0) {
                /* D = (c2 / (nh^2 (c2 - 1) + 1))^2; the denominator lies in [c2, 1]. */
                int64_t nh2 = (nh * nh) >> ZBS_F;
                int64_t den = ((nh2 * (k->c2 - ZBS_ONE)) >> ZBS_F) + ZBS_ONE;
                int64_t D = 0;
                if (den > 0) {
                    int64_t q = zbs__min((k->c2 * zbs_recip(s, den)) >> ZBS_F, ZBS_ONE);
                    D = (q * q) >> ZBS_F;
                }
                /* G = min(1, 2 nh ne / eh, 2 nh nl / eh) */
                int64_t reh = zbs_recip(s, eh);
                int64_t gm = (2 * ((nh * ne) >> ZBS_F) * reh) >> ZBS_F;
                int64_t gs = (2 * ((nh * nl) >> ZBS_F) * reh) >> ZBS_F;
                int64_t G = zbs__min(ZBS_ONE, zbs__min(gm, gs));
                /* F = F0 + (1 - F0)(1 - eh)^5 */
                int64_t m = ZBS_ONE - eh, m2 = (m * m) >> ZBS_F, m5 = (((m2 * m2) >> ZBS_F) * m) >> ZBS_F;
                int64_t F = ZBS_F0 + (((ZBS_ONE - ZBS_F0) * m5) >> ZBS_F);
                int64_t dgf = (((D * G) >> ZBS_F) * F) >> ZBS_F;
                /* / ne; capped at 2^16 (real) so g1s * spec fits: I saturates long before. */
                int64_t spec = zbs__min((dgf * zbs_recip(s, ne)) >> ZBS_F, ZBS_ONE << ZBS_F);
                in += (k->g1s * spec) >> ZBS_F;
            }
        }
    }
    return in < 0 ? 0 : in > ZBS_ONE ? ZBS_ONE : in;
}
