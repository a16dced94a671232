/* zb.c - scanline z-buffer and shader (contract in zb.h).
 *
 * Cycle costs, as modelled (S = zb.setup_cycles, P = zb.pixels_per_clock):
 *   span      S busy cycles (the pop cycle is the first), then ceil(n / P)
 *             busy cycles for its n pixels (0 when none): S + ceil(n / P);
 *   EOL(j)    1 busy cycle (the pop cycle hands the buffer to LO), plus one
 *             stall_out cycle for every cycle LO cannot accept it.
 * The pixel loop steps z and a between pixels, not after the last one (no
 * observable difference, and a one-pixel span's slope may be saturated).
 * A depth below 0 (rounding at a crossing) is stored as 0.
 * Anti-aliasing (aa.h, zb.aa_samples = N > 1): a pixel cycle tests the up to
 * N samples of one pixel, so a span's cost counts the pixels it touches; an
 * EOL is 1 cycle, then aa_resolve's cycles (phase AA_RESOLVE), then for a
 * row's last sub-line the hand-off (in the pop cycle when there is nothing
 * to resolve).
 */
#include "zb.h"

#include <assert.h>
#include <string.h>

#define ZB__MAX_DIM 16384

/* Clears the first w entries (the pixel width: cfg->width / N with AA). */
static void zb__clear(const zb_cfg_t *cfg, zb_line_t *b, int w)
{
    uint32_t far = (uint32_t)fx_max(&cfg->z);
    for (int i = 0; i < w; i++)
        b->depth[i] = far;
    memset(b->rgb, 0, (size_t)w * 3);
    memset(b->cov, 0, (size_t)w);
}

int zb_init(zb_t *z, const rtl_config_t *cfg, fifo_t *in, lo_t *lo, zb_line_t buf0, zb_line_t buf1)
{
    if (!z || !cfg || !in || !lo)
        return -1;
    if (!buf0.depth || !buf0.rgb || !buf0.cov || !buf1.depth || !buf1.rgb || !buf1.cov)
        return -1;
    if (cfg->width < 1 || cfg->width > ZB__MAX_DIM || cfg->height < 1 || cfg->height > ZB__MAX_DIM)
        return -1;
    if (cfg->zb_pixels_per_clock < 1 || cfg->zb_pixels_per_clock > 64)
        return -1;
    if (cfg->zb_setup_cycles < 1 || cfg->zb_setup_cycles > 100)
        return -1;
    if (fx_width(&cfg->z) > 32) /* depth words are 32 bits */
        return -1;
    if (cfg->sg_frac_bits < 0 || cfg->sg_frac_bits > 24)
        return -1;
    /* anti-aliasing: cfg is the sample grid (aa_sample_config), W*N wide */
    if (aa_n(cfg) > 1 && (cfg->zb_aa_samples > AA_MAX_SAMPLES || (cfg->zb_aa_samples & (cfg->zb_aa_samples - 1)) ||
                          cfg->width % aa_n(cfg) || cfg->height % aa_n(cfg) || cfg->zb_aa_resolve_per_clock < 1 ||
                          cfg->zb_aa_resolve_per_clock > 64))
        return -1;
    if (zb_vis_check(cfg)) /* visibility modes: zb_vis.h */
        return -1;
    /* a visibility mode resolves stored spans with Gouraud intensities on the pixel grid: not
     * combined with ZB's shader variants or anti-aliasing (refused; engine_rtl says so) */
    if (cfg->zb_visibility != 0 && (aa_n(cfg) > 1 || cfg->shade_model != ZBS_GOURAUD))
        return -1;
    memset(z, 0, sizeof *z);
    if (zbs_init(&z->sh, cfg)) /* the shade.* keys and the tables */
        return -1;
    z->cfg = rtl_zb_cfg(cfg);
    int abits = z->cfg.a.frac_bits;
    if (abits <= ZB_LUT_BITS) {
        for (fx_t aq = 0; aq <= (fx_t)1 << abits; aq++)
            for (int c = 0; c < 3; c++)
                z->lut[3 * aq + c] = zb_colour8(aq, z->cfg.colour[c], abits);
        z->lut_ok = 1;
    }
    z->shade_cpp = zbs_cycles_per_pixel(cfg);
    z->vis_entry_bits = zb_vis_entry_bits(cfg);
    z->in = in;
    z->lo = lo;
    z->buf[0] = buf0;
    z->buf[1] = buf1;
    aa_init(&z->aa, cfg);
    zb_reset(z);
    return 0;
}

int zb_set_aa(zb_t *z, aa_buf_t b)
{
    if (aa_attach(&z->aa, b))
        return -1;
    z->aa_sub = (zb_line_t){b.sdepth, b.srgb, b.scov};
    return 0;
}

int zb_attach_vis(zb_t *z, zb_vis_store_t s)
{
    if (z->cfg.zb_visibility != ZB_VIS_ZBUFFER && (!s.spans || !s.order || !s.tmp || !s.mark || !s.under))
        return -1;
    z->vis = s;
    return 0;
}

void zb_reset(zb_t *z)
{
    int w = z->cfg.width / z->aa.n; /* the pixel width */
    zb__clear(&z->cfg, &z->buf[0], w);
    zb__clear(&z->cfg, &z->buf[1], w);
    aa_reset(&z->aa);
    z->aa_last = 0;
    z->back = 0;
    z->phase = ZB_P_IDLE;
    z->countdown = 0;
    z->i = 0;
    z->i1 = -1;
    z->z = z->dz = z->a = z->da = 0;
    z->line = 0;
    z->i0 = 0;
    z->pt = z->pT = 0;
    for (int c = 0; c < 3; c++)
        z->n[c] = z->dn[c] = z->d[c] = z->dd[c] = 0;
    z->vis_n = 0;
    memset(&z->st, 0, sizeof z->st);
    z->st.vis.span_buffer_bytes = z->cfg.zb_visibility == ZB_VIS_ZBUFFER
                                      ? 0
                                      : ((uint64_t)z->cfg.zb_span_buffer * (uint64_t)z->vis_entry_bits + 7) / 8;
}

/* Span set-up: pixel range and the interpolators at the first pixel centre. */
static void zb__setup(zb_t *z, const rtl_span_t *s)
{
    unsigned g = z->cfg.xy.frac_bits + (unsigned)z->cfg.sg_frac_bits;
    /* the first pixel whose centre is at or right of a span end */
    int64_t i0 = fx_ceil_centre(s->xl, g);
    int64_t i1 = fx_ceil_centre(s->xr, g) - 1; /* centres in [xl, xr) */
    if (i0 < 0)
        i0 = 0;
    if (i1 > z->cfg.width - 1)
        i1 = z->cfg.width - 1;
    if (i1 < i0) {
        z->i = 0;
        z->i1 = -1;
        return;
    }
    /* i1 >= i0 implies xr > xl. xc(i0) - xl at G + 1 fraction bits, over 2 (xr - xl). */
    fx_t w = s->xr - s->xl;
    fx_i128 off2 = (fx_i128)(2 * i0 + 1) * ((fx_t)1 << g) - 2 * (fx_i128)s->xl;
    fx_t dzv = s->zr - s->zl, dav = s->ar - s->al;
    z->i = (int32_t)i0;
    z->i1 = (int32_t)i1;
    z->dz = fx_muldiv_round(dzv, (fx_t)1 << g, 1, w);
    z->da = fx_muldiv_round(dav, (fx_t)1 << g, 1, w);
    z->z = s->zl + fx_muldiv_round(dzv, off2, 1, 2 * w);
    z->a = s->al + fx_muldiv_round(dav, off2, 1, 2 * w);
    /* the pixel loop's length, and the variant's interpolators. */
    uint64_t n = (uint64_t)(i1 - i0 + 1), C = (uint64_t)z->shade_cpp;
    uint64_t P = (uint64_t)z->cfg.zb_pixels_per_clock;
    z->i0 = (int32_t)i0;
    z->pt = 0;
    z->pT = (uint32_t)((n * C + P - 1) / P);
    if (z->cfg.shade_model == ZBS_GOURAUD)
        return;
    z->st.shade.extra_cycles += z->pT - (n + P - 1) / P;
    const zbs_consts_t *k = &z->sh.k;
    for (int c = 0; c < 3; c++) {
        fx_t dnv = s->nr[c] - s->nl[c];
        z->dn[c] = fx_muldiv_round(dnv, (fx_t)1 << g, 1, w);
        z->n[c] = s->nl[c] + fx_muldiv_round(dnv, off2, 1, 2 * w);
        /* the ray at the centre (i0 + 1/2, y + 1/2), at ZBS_RAY_F + 1 bits: exact */
        z->d[c] = 2 * k->d0[c] + k->ddx[c] * (2 * i0 + 1) + k->ddy[c] * (2 * (int64_t)s->y + 1);
        z->dd[c] = 2 * k->ddx[c];
    }
}

/* the variant's intensity at the current pixel, in cfg.a (rounded
 * half up from ZBS_F bits; fmt.attr_bits <= 16), and its counters. */
static fx_t zb__shade(zb_t *z)
{
    zbs_stats_t *st = &z->st.shade;
    int64_t in = zbs_shade(&z->sh, z->n, z->d);
    st->pixels_shaded++;
    if (z->cfg.shade_model == ZBS_PHONG) {
        st->rsqrt_lookups += ZBS_PHONG_RSQRT;
        st->newton_steps += ZBS_PHONG_RSQRT;
        st->log_lookups++;
        st->exp_lookups++;
    } else {
        st->rsqrt_lookups += ZBS_BLINN_RSQRT;
        st->newton_steps += ZBS_BLINN_RSQRT;
    }
    int sh = ZBS_F - (int)z->cfg.a.frac_bits;
    return sh > 0 ? (in + ((int64_t)1 << (sh - 1))) >> sh : in;
}

/* Pixels done after the pixel loop's t-th cycle: min(n, floor(t P / C)). */
static int32_t zb__pixels_after(const zb_t *z, uint64_t t)
{
    uint64_t n = (uint64_t)((int64_t)z->i1 - z->i0 + 1);
    uint64_t m = t * (uint64_t)z->cfg.zb_pixels_per_clock / (uint64_t)z->shade_cpp;
    return z->i0 + (int32_t)(m < n ? m : n);
}

static void zb__pixel(zb_t *z, zb_line_t *b)
{
    unsigned e = (unsigned)z->cfg.sg_frac_bits;
    int abits = z->cfg.a.frac_bits;
    int32_t i = z->i;
    fx_t zq = fx_shr(z->z, e, FX_TRUNC); /* truncated to cfg.z */
    z->st.pixels_tested++;
    if (zq < (fx_t)b->depth[i]) {
        fx_t aq = fx_shr(z->a, e, FX_TRUNC); /* truncated, then clamped to [0, 1.0] */
        fx_t one = (fx_t)1 << abits;
        if (z->cfg.shade_model != ZBS_GOURAUD) /* the variant's intensity replaces a */
            aq = zb__shade(z);
        if (aq < 0)
            aq = 0;
        if (aq > one)
            aq = one;
        b->depth[i] = (uint32_t)(zq < 0 ? 0 : zq);
        b->cov[i] = 1;
        for (int c = 0; c < 3; c++)
            b->rgb[3 * i + c] = zb_colour8(aq, z->cfg.colour[c], abits);
        z->st.pixels_written++;
        if (z->aa.n > 1) /* anti-aliasing: the resolve's written range */
            aa_mark(&z->aa, i);
    } else {
        z->st.depth_rejects++;
    }
    if (i < z->i1) {
        z->z += z->dz;
        z->a += z->da;
        for (int c = 0; c < 3; c++) { /* the normals (0 with Gouraud) */
            z->n[c] += z->dn[c];
            z->d[c] += z->dd[c];
        }
    }
    z->i = i + 1;
}

/* m pixels of the span (1 <= m <= i1 - i + 1) with Gouraud shading and no
 * anti-aliasing: exactly m zb__pixel calls, with the loop's state in locals
 * (dn and dd are 0 with Gouraud, so n and d stay). The colours come from the
 * table lut (zb_t.lut) or, with lut NULL, from zb_colour8; inlined into one
 * copy of each. */
static inline __attribute__((always_inline)) void zb__gouraud_run(zb_t *z, zb_line_t *b, int32_t m,
                                                                  const uint8_t *lut)
{
    unsigned e = (unsigned)z->cfg.sg_frac_bits;
    int abits = z->cfg.a.frac_bits;
    fx_t one = (fx_t)1 << abits;
    const uint8_t *col = z->cfg.colour;
    int32_t i = z->i, i1 = z->i1, end = i + m;
    fx_t zz = z->z, aa = z->a, dz = z->dz, da = z->da;
    uint32_t *depth = b->depth;
    uint8_t *rgb = b->rgb, *cov = b->cov;
    uint64_t written = 0;
    for (; i < end; i++) {
        fx_t zq = fx_shr(zz, e, FX_TRUNC); /* truncated to cfg.z */
        if (zq < (fx_t)depth[i]) {
            fx_t aq = fx_shr(aa, e, FX_TRUNC); /* truncated, then clamped to [0, 1.0] */
            aq = aq < 0 ? 0 : aq > one ? one : aq;
            depth[i] = (uint32_t)(zq < 0 ? 0 : zq);
            cov[i] = 1;
            if (lut) {
                memcpy(&rgb[3 * i], &lut[3 * aq], 3);
            } else {
                rgb[3 * i] = zb_colour8(aq, col[0], abits);
                rgb[3 * i + 1] = zb_colour8(aq, col[1], abits);
                rgb[3 * i + 2] = zb_colour8(aq, col[2], abits);
            }
            written++;
        }
        if (i < i1) {
            zz += dz;
            aa += da;
        }
    }
    z->i = i;
    z->z = zz;
    z->a = aa;
    z->st.pixels_tested += (uint64_t)m;
    z->st.pixels_written += written;
    z->st.depth_rejects += (uint64_t)m - written;
}

static void zb__pixels_gouraud(zb_t *z, zb_line_t *b, int32_t m)
{
    if (z->lut_ok)
        zb__gouraud_run(z, b, m, z->lut);
    else
        zb__gouraud_run(z, b, m, NULL);
}

/* One pixel cycle: the samples of one pixel in the span (one sample without
 * anti-aliasing; up to N with it, aa.h). */
static void zb__pixel_cycle(zb_t *z, zb_line_t *b)
{
    int32_t p = z->i >> z->aa.shift;
    do
        zb__pixel(z, b);
    while (z->i <= z->i1 && (z->i >> z->aa.shift) == p);
}

/* The buffer the span loop writes: the AA sub-line, or the back line. */
static zb_line_t *zb__target(zb_t *z) { return z->aa.n > 1 ? &z->aa_sub : &z->buf[z->back]; }

static unit_state_t zb__handoff(zb_t *z)
{
    if (!lo_can_accept(z->lo))
        return U_STALL_OUT;
    lo_accept(z->lo, &z->buf[z->back], z->line);
    z->back ^= 1; /* the other buffer was cleared by LO when it finished it */
    z->st.lines++;
    z->phase = ZB_P_IDLE;
    return U_BUSY;
}

void zb_tick(zb_t *z)
{
    assert(z->aa.ready); /* zb_set_aa was called when zb.aa_samples > 1 */
    unit_state_t s = U_BUSY;
    switch (z->phase) {
    case ZB_P_IDLE: {
        if (!fifo_valid(z->in)) {
            s = U_IDLE;
            break;
        }
        /* Read in place: the popped slot is refilled by SG's push at the
         * earliest, and SG ticks after ZB in every cycle. */
        const rtl_span_t *sp = fifo_peek(z->in);
        fifo_pop(z->in, NULL);
        if (sp->kind == K_EOL && z->aa.n > 1) { /* anti-aliasing: resolve the sub-line (aa.h) */
            z->aa_last = aa_last(&z->aa, sp->y);
            z->line = sp->y >> z->aa.shift;
            zb_line_t *b = &z->buf[z->back];
            z->countdown = aa_resolve(&z->aa, &z->st.aa, sp->y, b->depth, b->rgb, b->cov);
            if (z->countdown > 0) {
                z->phase = ZB_P_AA_RESOLVE;
            } else if (z->aa_last) {
                z->phase = ZB_P_HANDOFF;
                s = zb__handoff(z);
            }
            break;
        }
        if (sp->kind == K_EOL) {
            z->line = sp->y;
            if (z->cfg.zb_visibility != ZB_VIS_ZBUFFER) { /* hook: zb_vis.h, resolve the buffered line */
                z->countdown = zb_vis_resolve(&z->cfg, &z->vis, z->vis_n, &z->st.vis, &z->buf[z->back]) - 1u;
                z->vis_n = 0;
                z->phase = z->countdown ? ZB_P_RESOLVE : ZB_P_HANDOFF;
                break;
            }
            z->phase = ZB_P_HANDOFF;
            s = zb__handoff(z);
            break;
        }
        z->st.spans++;
        zb__setup(z, sp);
        if (z->cfg.zb_visibility != ZB_VIS_ZBUFFER) { /* hook: zb_vis.h, buffer the span, no pixel loop */
            if (z->i <= z->i1)
                z->st.pixels_tested += (uint64_t)(z->i1 - z->i + 1);
            zb_vis_push(&z->cfg, &z->vis, &z->vis_n, &z->st.vis, z->i, z->i1, z->z, z->dz, z->a, z->da);
            z->i = 0;
            z->i1 = -1;
        }
        z->countdown = (uint32_t)z->cfg.zb_setup_cycles - 1u;
        z->phase = ZB_P_SETUP;
        if (z->countdown == 0)
            z->phase = z->i <= z->i1 ? ZB_P_PIXELS : ZB_P_IDLE;
        break;
    }
    case ZB_P_SETUP:
        if (--z->countdown == 0)
            z->phase = z->i <= z->i1 ? ZB_P_PIXELS : ZB_P_IDLE;
        break;
    case ZB_P_PIXELS: {
        zb_line_t *b = zb__target(z);
        if (z->cfg.shade_model != ZBS_GOURAUD) { /* C cycles a pixel (no AA: refused with it) */
            int32_t to = zb__pixels_after(z, ++z->pt);
            while (z->i < to)
                zb__pixel(z, b);
        } else if (z->aa.n == 1) {
            int32_t left = z->i1 - z->i + 1, ppc = z->cfg.zb_pixels_per_clock;
            zb__pixels_gouraud(z, b, left < ppc ? left : ppc);
        } else {
            for (int k = 0; k < z->cfg.zb_pixels_per_clock && z->i <= z->i1; k++)
                zb__pixel_cycle(z, b);
        }
        z->st.aa.pixel_cycles += (uint64_t)(z->aa.n > 1);
        if (z->i > z->i1 || (z->cfg.shade_model != ZBS_GOURAUD && z->pt >= z->pT))
            z->phase = ZB_P_IDLE;
        break;
    }
    case ZB_P_AA_RESOLVE:
        if (--z->countdown == 0)
            z->phase = z->aa_last ? ZB_P_HANDOFF : ZB_P_IDLE;
        break;
    case ZB_P_HANDOFF:
        s = zb__handoff(z);
        break;
    case ZB_P_RESOLVE:
        if (--z->countdown == 0)
            z->phase = ZB_P_HANDOFF;
        break;
    default:
        s = U_IDLE;
        break;
    }
    unit_count(&z->st.u, s);
}

/* Skip proof obligations (against zb_tick). Ticks that touch only ZB's own
 * registers and the back buffer are quiet, phase changes included:
 *  - IDLE with the input empty: idle, changes nothing (SG, the producer, is
 *    quiet in a skip, so the FIFO stays empty).
 *  - SETUP with countdown c: c busy ticks; the c-th moves to PIXELS (pixels
 *    to do) or IDLE, reading only i and i1.
 *  - PIXELS with n = i1 - i + 1 pixels left (n >= 1 in this phase): each tick
 *    does min(P, n) of them, so r = ceil(n / P) busy ticks, the r-th moving
 *    to IDLE. The pixels touch only the back buffer and ZB's registers; LO
 *    holds the other buffer (zb__handoff flips back), so the order against
 *    LO's ticks is immaterial.
 *  - after SETUP or PIXELS, IDLE as above if the input is empty now (it stays
 *    so); if not, the next tick pops: the quiet ticks end there.
 *  - HANDOFF while LO is active: stall_out, changes nothing; LO becomes ready
 *    only in a tick that finishes its write (not quiet).
 *  - anything else (a pop, a hand-off): 0. */
/* Pixel cycles left in the span: pixels (groups of samples with AA) over P;
 * with a shader variant, what is left of ceil(n C / P). */
static uint64_t zb__pixel_groups(const zb_t *z)
{
    return (uint64_t)((int64_t)(z->i1 >> z->aa.shift) - (z->i >> z->aa.shift) + 1);
}

static uint64_t zb__pixel_ticks(const zb_t *z)
{
    if (z->cfg.shade_model != ZBS_GOURAUD)
        return (uint64_t)(z->pT - z->pt);
    uint64_t n = zb__pixel_groups(z), ppc = (uint64_t)z->cfg.zb_pixels_per_clock;
    return (n + ppc - 1) / ppc;
}

uint64_t zb_span_ticks(const zb_t *z)
{
    switch (z->phase) {
    case ZB_P_SETUP: return z->countdown + (z->i <= z->i1 ? zb__pixel_ticks(z) : 0);
    case ZB_P_PIXELS: return zb__pixel_ticks(z);
    default: return 0;
    }
}

/* The back end's run (pipeline.c): in IDLE the next tick pops a span (not
 * an EOL, which leads to a resolve or a hand-off to LO) or idles on an empty
 * input; SETUP and PIXELS touch only ZB's registers and the buffer it builds. */
int zb_run_ok(const zb_t *z)
{
    switch (z->phase) {
    case ZB_P_IDLE: return !fifo_valid(z->in) || ((const rtl_span_t *)fifo_peek(z->in))->kind != K_EOL;
    case ZB_P_SETUP:
    case ZB_P_PIXELS: return 1;
    default: return 0;
    }
}

uint64_t zb_quiet(const zb_t *z)
{
    uint64_t q;
    switch (z->phase) {
    case ZB_P_IDLE:
        return fifo_valid(z->in) ? 0 : RTL_QUIET_FOREVER;
    case ZB_P_SETUP:
    case ZB_P_PIXELS:
        q = zb_span_ticks(z);
        break;
    case ZB_P_HANDOFF:
        return lo_can_accept(z->lo) ? 0 : RTL_QUIET_FOREVER;
    case ZB_P_AA_RESOLVE:
        /* countdown busy ticks, the last moving to HANDOFF (quiet only while LO
         * cannot accept: then it stalls for ever) or IDLE (as after SETUP) */
        if (z->aa_last)
            return lo_can_accept(z->lo) ? z->countdown : RTL_QUIET_FOREVER;
        q = z->countdown;
        break;
    case ZB_P_RESOLVE: /* countdown busy ticks, the last moving to HANDOFF; then as HANDOFF */
        return lo_can_accept(z->lo) ? z->countdown : RTL_QUIET_FOREVER;
    default:
        return 0;
    }
    return fifo_valid(z->in) ? q : RTL_QUIET_FOREVER;
}

void zb_skip(zb_t *z, uint64_t k)
{
    if (z->phase == ZB_P_AA_RESOLVE || z->phase == ZB_P_RESOLVE) {
        uint64_t t = k < z->countdown ? k : z->countdown;
        z->countdown -= (uint32_t)t;
        unit_count_n(&z->st.u, U_BUSY, t);
        k -= t;
        if (z->countdown == 0)
            z->phase = z->phase == ZB_P_RESOLVE || z->aa_last ? ZB_P_HANDOFF : ZB_P_IDLE;
    }
    if (z->phase == ZB_P_SETUP) {
        uint64_t t = k < z->countdown ? k : z->countdown;
        z->countdown -= (uint32_t)t;
        unit_count_n(&z->st.u, U_BUSY, t);
        k -= t;
        if (z->countdown == 0)
            z->phase = z->i <= z->i1 ? ZB_P_PIXELS : ZB_P_IDLE;
    }
    if (k > 0 && z->phase == ZB_P_PIXELS) {
        uint64_t r = zb__pixel_ticks(z), t = k < r ? k : r;
        zb_line_t *b = zb__target(z);
        if (z->cfg.shade_model != ZBS_GOURAUD) {
            z->pt += (uint32_t)t;
            int32_t to = zb__pixels_after(z, z->pt);
            while (z->i < to)
                zb__pixel(z, b);
        } else {
            uint64_t n = zb__pixel_groups(z), m = t * (uint64_t)z->cfg.zb_pixels_per_clock;
            m = m < n ? m : n;
            if (z->aa.n == 1)
                zb__pixels_gouraud(z, b, (int32_t)m);
            else
                for (; m > 0; m--)
                    zb__pixel_cycle(z, b);
        }
        unit_count_n(&z->st.u, U_BUSY, t);
        if (z->aa.n > 1)
            z->st.aa.pixel_cycles += t;
        k -= t;
        if (z->i > z->i1 || (z->cfg.shade_model != ZBS_GOURAUD && z->pt >= z->pT))
            z->phase = ZB_P_IDLE;
    }
    if (k > 0)
        unit_count_n(&z->st.u, z->phase == ZB_P_HANDOFF ? U_STALL_OUT : U_IDLE, k);
}
