/* test_aa.c - anti-aliasing (--aa N, zb.aa_samples; docs/antialiasing.md) in
 * engines float and rtl:
 *  - a known convex polygon: each pixel's coverage against its exact area
 *    (polygon clipping, here), within the derived bound;
 *  - the teapot's covered area against an independent dense-tessellation
 *    reference rasterised at 16 x 16 points per pixel (tests/refimage.c);
 *  - float and rtl agree (coverage and colour);
 *  - the rtl cost counters grow as the method says, and the storage formula;
 *  - the resolve unit alone (aa.c) against a hand computation;
 *  - N = 1 is today's frame; bad values are refused by the CLI. */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pl_test.h"
#include "aa.h"
#include "blockbench.h"
#include "fifo.h"
#include "lo.h"
#include "mem.h"
#include "zb.h"
#include "fixture.h"
#include "refimage.h"
#include "runcli.h"


/* Renders ss with eng at w x h, N = aa, into fb (with its coverage plane). */
static void render_cov(const engine_t *eng, const screen_scene_t *ss, const camera_t *cam, int w, int h, int aa,
                       rtl_config_t *hw_out, framebuffer_t *fb, engine_stats_t *st)
{
    rtl_config_t hw;
    rtl_config_default(&hw);
    hw.zb_aa_samples = aa;
    hw.width = w; /* as the engine sets it from fb */
    hw.height = h;
    render_opts_t o;
    fixture_opts(&o, &hw, 0, NULL, NULL);
    o.aa = aa;
    assert_int_equal(fb_alloc(fb, w, h), PL_OK);
    assert_int_equal(fb_alloc_cov(fb), PL_OK);
    fixture_stats(st);
    pl_diag_t d = {0};
    int rc = eng->render(ss, cam, &o, fb, st, &d);
    if (rc)
        fail_msg("%s: %s", eng->name, d.msg);
    if (hw_out)
        *hw_out = hw;
}

/* ------------------------------------------------------ exact polygon area */

typedef struct {
    double x, y;
} pt_t;

/* Sutherland-Hodgman against one axis-aligned half-plane: keep
 * sign * (coordinate axis of p - c) >= 0. */
static int clip(const pt_t *in, int n, pt_t *out, int axis, double c, double sign)
{
    int m = 0;
    for (int k = 0; k < n; k++) {
        pt_t a = in[k], b = in[(k + 1) % n];
        double da = sign * ((axis ? a.y : a.x) - c), db = sign * ((axis ? b.y : b.x) - c);
        if (da >= 0)
            out[m++] = a;
        if ((da >= 0) != (db >= 0)) {
            double t = da / (da - db);
            out[m++] = (pt_t){a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)};
        }
    }
    return m;
}

static double area_in_pixel(const pt_t *poly, int n, int i, int j)
{
    pt_t a[16], b[16];
    int m = clip(poly, n, a, 0, i, 1.0);
    m = clip(a, m, b, 0, i + 1, -1.0);
    m = clip(b, m, a, 1, j, 1.0);
    m = clip(a, m, b, 1, j + 1, -1.0);
    double s = 0.0;
    for (int k = 0; k < m; k++)
        s += b[k].x * b[(k + 1) % m].y - b[(k + 1) % m].x * b[k].y;
    return fabs(s) / 2.0;
}

/* One flat screen-space patch: the bilinear patch of the quad's corners
 * (straight boundary curves, no edge cover), at depth 0.5. */
static void quad_scene(screen_scene_t *ss, const pt_t c[4])
{
    memset(ss, 0, sizeof *ss);
    ss->count = 1;
    ss->patches = calloc(1, sizeof *ss->patches);
    assert_non_null(ss->patches);
    spatch_t *p = &ss->patches[0];
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            double u = i / 3.0, v = j / 3.0; /* corners (0,0) (3,0) (3,3) (0,3) = c[0..3] */
            double x = (1 - u) * (1 - v) * c[0].x + u * (1 - v) * c[1].x + u * v * c[2].x + (1 - u) * v * c[3].x;
            double y = (1 - u) * (1 - v) * c[0].y + u * (1 - v) * c[1].y + u * v * c[2].y + (1 - u) * v * c[3].y;
            p->s[i][j] = v3(x, y, 0.5);
            p->h[i][j] = v3(x, y, 1.0); /* H = 1: the same points, exactly */
            p->w[i][j] = v3(x / 64.0, -y / 64.0, 0.0);
        }
    p->hn = 0.5; /* zs = 1 - hn / H = 0.5 */
    p->zscale = 1e-3;
}

/* Per pixel |coverage - exact area|. Derivation of the bound for an N x N
 * ordered grid: on one sub-line, the samples (k + 1/2)/N in a pixel that lie
 * in a covered interval whose ends are at most one edge crossing each differ
 * from its length by at most 1/(2N) per end; the sub-line stands for a strip
 * of height 1/N, and over the strip the length is linear in y except where
 * an edge leaves the pixel or at a vertex, where the midpoint rule errs by at
 * most half the strip's width change, 1/(2N) per edge. A pixel holds at most
 * two edges of a convex quad at a vertex (or an edge and a vertex's two), so
 * |error| <= 2 * (1/(2N) + 1/(2N)) = 2/N; a pixel crossed by one edge and no
 * vertex errs by at most 1/N. */
static void check_polygon(const engine_t *eng, int n, const camera_t *cam)
{
    const int W = 64, H = 64;
    const pt_t c[4] = {{5.3, 4.1}, {50.7, 9.6}, {44.2, 55.9}, {8.8, 40.3}};
    screen_scene_t ss;
    quad_scene(&ss, c);
    framebuffer_t fb;
    engine_stats_t st;
    render_cov(eng, &ss, cam, W, H, n, NULL, &fb, &st);
    assert_int_equal(st.aa_samples, (uint64_t)n * (uint64_t)n); /* and span_pixels counts samples: */
    assert_true(st.span_pixels >= (uint64_t)(1682.0 * n * n * 0.99));
    double emax_edge = 0.0, emax = 0.0, sum = 0.0, exact_sum = 0.0;
    for (int j = 0; j < H; j++)
        for (int i = 0; i < W; i++) {
            double a = area_in_pixel(c, 4, i, j), got = fb.cov[(size_t)j * W + i];
            double e = fabs(got - a);
            int vertex = 0;
            for (int k = 0; k < 4; k++)
                vertex |= (int)floor(c[k].x) == i && (int)floor(c[k].y) == j;
            if (!vertex && e > emax_edge)
                emax_edge = e;
            if (e > emax)
                emax = e;
            sum += got;
            exact_sum += a;
            /* covered iff some sample is */
            assert_int_equal(fb.mask[(size_t)j * W + i] != 0, got > 0.0);
        }
    printf("# %s --aa %d: polygon area %.4f (exact %.4f), max pixel error %.4f (edge pixels %.4f)\n", eng->name, n,
           sum, exact_sum, emax, emax_edge);
    double q = eng == &engine_rtl ? 1.0 / 128.0 : 0.0; /* rtl: xy quantised to 1/256 sample, crossings rounded */
    assert_true(emax_edge <= 1.0 / n + q);
    assert_true(emax <= 2.0 / n + q);
    /* The total: the errors of the 2 crossings of each sub-line are at most
     * 1/(2N) px each, over H*N sub-lines of weight 1/N; the polygon is 52 rows
     * tall, so |sum - exact| <= 52 / N^2 (a far weaker bound than observed). */
    assert_true(fabs(sum - exact_sum) <= 52.0 / ((double)n * n) + 1e-9);
    fb_free(&fb);
    screen_scene_free(&ss);
}

static fixture_t g_fx; /* the teapot at 128 x 128 */

static void test_polygon_float(void **state)
{
    (void)state;
    for (int n = 2; n <= 16; n *= 2)
        check_polygon(&engine_float, n, &g_fx.cam);
}

static void test_polygon_rtl(void **state)
{
    (void)state;
    for (int n = 2; n <= 16; n *= 2)
        check_polygon(&engine_rtl, n, &g_fx.cam);
}

/* ------------------------------------------------------ the teapot's area */

static double cov_sum(const framebuffer_t *fb)
{
    double s = 0.0;
    for (size_t k = 0; k < (size_t)fb->width * (size_t)fb->height; k++)
        s += fb->cov[k];
    return s;
}

/* The covered area converges on the area of the projected patches. The
 * reference: refimage.c's dense tessellation of the same projected patches
 * (the paper's approximation, approx = 1), rasterised at 2048 x 2048, i.e. at
 * 16 x 16 points per pixel; its own sampling error is below 0.1 %. The
 * engines' edge cover may draw a silhouette up to its offset outside the
 * curve (docs/architecture.md: 0.18-0.51 % more area on the tea set), so the
 * bound is 0.6 % either way; and doubling N must move the area by less than
 * 0.2 % (the sampling error of the silhouette shrinks with N). */
static void test_teapot_area(void **state)
{
    (void)state;
    view_t big = g_fx.view;
    big.width = 128 * 16;
    big.height = 128 * 16;
    uint8_t *ref = reference_mask(&g_fx.scene, &big, 48, 1);
    assert_non_null(ref);
    double aref = 0.0;
    for (size_t k = 0; k < (size_t)big.width * (size_t)big.height; k++)
        aref += ref[k] != 0;
    aref /= 256.0;
    free(ref);
    const engine_t *engs[2] = {&engine_float, &engine_rtl};
    for (int e = 0; e < 2; e++) {
        double aprev = 0.0;
        for (int n = 1; n <= 8; n *= 2) {
            framebuffer_t fb;
            engine_stats_t st;
            render_cov(engs[e], &g_fx.ss, &g_fx.cam, 128, 128, n, NULL, &fb, &st);
            double a = cov_sum(&fb);
            printf("# teapot 128x128 %s --aa %d: area %.2f px, reference %.2f px (%+.3f %%)\n", engs[e]->name, n, a,
                   aref, 100.0 * (a - aref) / aref);
            assert_true(fabs(a - aref) <= 0.006 * aref);
            if (n > 1) /* more samples move the area by less than the silhouette's sampling error */
                assert_true(fabs(a - aprev) <= 0.002 * aref);
            aprev = a;
            if (engs[e] == &engine_rtl && n > 1) /* the counter is the same area */
                assert_true(fabs((double)fixture_rtl(&st)->hw.zb.aa.samples_covered / (n * n) - a) < 1e-6);
            fb_free(&fb);
        }
    }
}

/* ------------------------------------------------------ float vs rtl */

/* Both sample the same grid; their sample sets differ only where rtl's
 * quantised crossings (1/256 sample) and depths fall on the other side of a
 * sample or of a nearer sample's depth. Measured over the teapot: the
 * coverage planes and colours must agree closely. */
static void test_float_rtl_agree(void **state)
{
    (void)state;
    for (int n = 2; n <= 8; n *= 4) {
        framebuffer_t ff, fr;
        engine_stats_t sf, sr;
        render_cov(&engine_float, &g_fx.ss, &g_fx.cam, 128, 128, n, NULL, &ff, &sf);
        render_cov(&engine_rtl, &g_fx.ss, &g_fx.cam, 128, 128, n, NULL, &fr, &sr);
        size_t npx = 128 * 128;
        double cmax = 0.0, csum = 0.0, se = 0.0;
        for (size_t k = 0; k < npx; k++) {
            double dc = fabs(ff.cov[k] - fr.cov[k]);
            cmax = fmax(cmax, dc);
            csum += dc;
            for (int c = 0; c < 3; c++) {
                double dv = (double)ff.rgb[3 * k + c] - fr.rgb[3 * k + c];
                se += dv * dv;
            }
        }
        double mse = se / (3.0 * npx), psnr = mse > 0 ? 10.0 * log10(255.0 * 255.0 / mse) : 99.0;
        printf("# --aa %d float vs rtl: coverage max diff %.4f, sum |diff| %.3f px, PSNR %.2f dB\n", n, cmax, csum,
               psnr);
        /* A silhouette sample moves at most where a crossing moves by its
         * rounding: a few samples per pixel at most, and in total a few pixels. */
        assert_true(cmax <= 4.0 / ((double)n * n) + 1e-6);
        assert_true(csum <= 3.0);
        assert_true(psnr >= 45.0);
        fb_free(&ff);
        fb_free(&fr);
    }
}

/* ------------------------------------------------------ rtl costs */

static void test_rtl_costs(void **state)
{
    (void)state;
    const int W = 128, H = 128;
    engine_stats_t s[5];
    uint64_t prev_busy = 0;
    for (int e = 0, n = 1; n <= 8; e++, n *= 2) {
        framebuffer_t fb;
        rtl_config_t hw;
        render_cov(&engine_rtl, &g_fx.ss, &g_fx.cam, W, H, n, &hw, &fb, &s[e]);
        const rtl_report_t *r = &fixture_rtl(&s[e])->hw;
        printf("# teapot %dx%d --aa %d: %llu cycles, zb busy %llu, pixel cycles %llu, samples tested %llu, resolve "
               "%llu cycles, sg busy %llu, su busy %llu, buffer %llu bits\n",
               W, H, n, (unsigned long long)r->cycles_total, (unsigned long long)r->unit[U_ZB].busy,
               (unsigned long long)r->zb.aa.pixel_cycles, (unsigned long long)r->zb.pixels_tested,
               (unsigned long long)r->zb.aa.resolve_cycles, (unsigned long long)r->unit[U_SG].busy,
               (unsigned long long)r->unit[U_SU].busy, (unsigned long long)aa_buffer_bits(&hw));
        /* N sub-lines per row, every one through SG and ZB; H rows out. */
        assert_int_equal(r->sg.eol, (uint64_t)H * n);
        assert_int_equal(r->zb.lines, (uint64_t)H);
        assert_int_equal(r->lo.lines, (uint64_t)H);
        if (n == 1) {
            assert_int_equal(r->zb.aa.sublines, 0);
            assert_int_equal(r->zb.aa.pixel_cycles, 0);
            assert_int_equal(r->zb.aa.resolve_cycles, 0);
            assert_int_equal(aa_buffer_bits(&hw), 0);
        } else {
            assert_int_equal(r->zb.aa.sublines, (uint64_t)H * n);
            /* N x N samples for each pixel: the sample tests grow as N^2
             * (within the silhouette's share), each pixel cycle takes 1..N of them. */
            double ratio = (double)r->zb.pixels_tested / (double)fixture_rtl(&s[0])->hw.zb.pixels_tested / ((double)n * n);
            assert_true(ratio > 0.9 && ratio < 1.15);
            assert_true(r->zb.aa.pixel_cycles * (uint64_t)n >= r->zb.pixels_tested);
            assert_true(r->zb.aa.pixel_cycles <= r->zb.pixels_tested);
            /* resolve: ceil(pixels / 4) a sub-line, so between pixels / 4 and that plus one a sub-line */
            assert_true(r->zb.aa.resolve_cycles * 4 >= r->zb.aa.resolve_pixels);
            assert_true(r->zb.aa.resolve_cycles <= r->zb.aa.resolve_pixels / 4 + r->zb.aa.sublines);
            /* the storage formula, by hand: W*N samples of 24 + 24 + 1 bits, W
             * accumulators of 3 (8 + 2s) + 2s + 1 + 24 bits */
            int sh = n == 2 ? 1 : n == 4 ? 2 : 3;
            uint64_t bits = (uint64_t)W * n * 49 + (uint64_t)W * (3 * (8 + 2 * sh) + 2 * sh + 1 + 24);
            assert_int_equal(aa_buffer_bits(&hw), bits);
            assert_true(r->unit[U_ZB].busy > prev_busy);
            assert_true(r->unit[U_SG].busy > fixture_rtl(&s[e - 1])->hw.unit[U_SG].busy);
        }
        prev_busy = r->unit[U_ZB].busy;
        /* the four states still account for every cycle */
        for (int u = 0; u < RTL_NUNITS; u++)
            assert_int_equal(r->unit[u].busy + r->unit[u].stall_in + r->unit[u].stall_out + r->unit[u].idle,
                             r->cycles_total);
        fb_free(&fb);
    }
}

/* ------------------------------------------------------ the resolve alone */

static void test_resolve_unit(void **state)
{
    (void)state;
    rtl_config_t c;
    rtl_config_default(&c);
    c.su_projection = RTL_PROJ_AFFINE; /* the paper's mode: these values */
    c.width = 4;
    c.height = 2;
    c.zb_aa_samples = 2;
    c.zb_aa_resolve_per_clock = 1;
    assert_int_equal(aa_check(&c), 0);
    rtl_config_t sc;
    aa_sample_config(&c, &sc);
    assert_int_equal(sc.width, 8);
    assert_int_equal(sc.height, 4);
    assert_true(sc.su_flatness_px == 1.0);
    uint32_t sdepth[8], zmin[4], depth[4];
    uint8_t srgb[24], scov[8], rgb[12], cov[4];
    uint32_t acc[12];
    uint16_t cnt[4], tap[8] = {0};
    aa_t a;
    aa_init(&a, &sc);
    assert_false(a.ready);
    aa_buf_t b = {sdepth, srgb, scov, acc, cnt, zmin, tap};
    assert_int_equal(aa_attach(&a, b), 0);
    aa_stats_t st = {0};
    uint32_t far = (uint32_t)fx_max(&c.z);
    for (int i = 0; i < 4; i++) {
        depth[i] = far;
        cov[i] = 0;
    }
    memset(rgb, 0, sizeof rgb);
    /* sub-line 0: samples 2, 3 (pixel 1) and 6 (pixel 3) */
    int set[3] = {2, 3, 6};
    uint8_t val[3] = {200, 100, 255};
    for (int k = 0; k < 3; k++) {
        int s = set[k];
        sdepth[s] = 1000u + (uint32_t)s;
        srgb[3 * s] = srgb[3 * s + 1] = srgb[3 * s + 2] = val[k];
        scov[s] = 1;
        aa_mark(&a, s);
    }
    assert_int_equal(aa_resolve(&a, &st, 0, depth, rgb, cov), 3); /* pixels 1..3, 1 a clock */
    for (int s = 0; s < 8; s++) { /* cleared */
        assert_int_equal(scov[s], 0);
        assert_int_equal(sdepth[s], far);
    }
    assert_int_equal(cov[1], 0); /* nothing out yet */
    /* sub-line 1 (the row's last): sample 3 (pixel 1) nearer */
    sdepth[3] = 10;
    srgb[9] = srgb[10] = srgb[11] = 51;
    scov[3] = 1;
    aa_mark(&a, 3);
    assert_int_equal(aa_resolve(&a, &st, 1, depth, rgb, cov), 3); /* the row's range, 1..3 */
    /* pixel 1: (200 + 100 + 51 + 0 + 2) >> 2 = 88; pixel 3: (255 + 2) >> 2 = 64 */
    assert_int_equal(rgb[3], 88);
    assert_int_equal(rgb[9], 64);
    assert_int_equal(rgb[0], 0);
    assert_int_equal(cov[0], 0);
    assert_int_equal(cov[1], 1);
    assert_int_equal(cov[2], 0);
    assert_int_equal(cov[3], 1);
    assert_int_equal(depth[1], 10);
    assert_int_equal(depth[3], 1006);
    assert_int_equal(depth[2], far);
    assert_int_equal(tap[1], 3);
    assert_int_equal(tap[3], 1);
    assert_int_equal(st.sublines, 2);
    assert_int_equal(st.resolve_pixels, 6);
    assert_int_equal(st.resolve_cycles, 6);
    assert_int_equal(st.samples_covered, 4);
    /* an empty sub-line costs nothing */
    assert_int_equal(aa_resolve(&a, &st, 2, depth, rgb, cov), 0);
    /* refused configurations */
    c.zb_aa_samples = 3;
    assert_int_equal(aa_check(&c), -1);
    c.zb_aa_samples = 32;
    assert_int_equal(aa_check(&c), -1);
    c.zb_aa_samples = 16;
    c.width = 1025;
    assert_int_equal(aa_check(&c), -1);
    c.width = 1024;
    assert_int_equal(aa_check(&c), 0);
    c.zb_aa_resolve_per_clock = 0;
    assert_int_equal(aa_check(&c), -1);
}

/* ------------------------------------------------------ ZB with AA, cycle by cycle */

/* A span in samples; x at G = 24 fraction bits, z at 40, a at 28 (defaults). */
static rtl_span_t sspan(int32_t y, double xl, double xr, double z, double a)
{
    return blockbench_span(y, xl, xr, z, z, a, a);
}

/* ZB on an 8 x 2 frame with N = 2 (a 16 x 4 sample grid), a real LO and bus:
 * the pixel cycles, the resolve cycles, the row hand-off after two
 * sub-lines, and the resolved colours, by hand. */
static void test_zb_bench(void **state)
{
    (void)state;
    enum { PW = 8, PH = 2, N = 2 };
    rtl_config_t c;
    rtl_config_default(&c);
    c.su_projection = RTL_PROJ_AFFINE; /* the paper's mode: these values */
    c.width = PW;
    c.height = PH;
    c.zb_aa_samples = N;
    c.zb_aa_resolve_per_clock = 1;
    rtl_config_t sc;
    aa_sample_config(&c, &sc);
    static uint32_t depth[2][PW], tdepth[PW * PH], sdepth[PW * N], zmin[PW], acc[PW * 3];
    static uint8_t rgb[2][PW * 3], cov[2][PW], fb[PW * PH * 3], tcov[PW * PH], srgb[PW * N * 3], scov[PW * N];
    static uint16_t cnt[PW], tap[PW * PH];
    static rtl_span_t ib[4];
    mem_t m;
    lo_t lo;
    zb_t z;
    fifo_t in;
    mem_init(&m, c.mem_bus_bytes, c.mem_latency, c.mem_burst);
    fifo_init(&in, "sg_zb", ib, sizeof ib[0], 4);
    assert_int_equal(lo_init(&lo, &c, &m, fb, tdepth, tcov), 0);
    zb_line_t l0 = {depth[0], rgb[0], cov[0]}, l1 = {depth[1], rgb[1], cov[1]};
    assert_int_equal(zb_init(&z, &sc, &in, &lo, l0, l1), 0);
    assert_int_equal(zb_set_aa(&z, (aa_buf_t){NULL, srgb, scov, acc, cnt, zmin, tap}), -1); /* a buffer missing */
    assert_int_equal(zb_set_aa(&z, (aa_buf_t){sdepth, srgb, scov, acc, cnt, zmin, NULL}), 0); /* the tap is optional */
    assert_int_equal(zb_set_aa(&z, (aa_buf_t){sdepth, srgb, scov, acc, cnt, zmin, tap}), 0);
    rtl_span_t feed[] = {
        sspan(0, 2.0, 6.0, 0.5, 1.0), /* samples 2..5: pixels 1 and 2, 2 pixel cycles */
        {.kind = K_EOL, .y = 0},       /* resolve pixels 1..2: 2 cycles */
        sspan(1, 3.0, 4.0, 0.5, 1.0), /* sample 3: pixel 1, 1 pixel cycle */
        sspan(1, 3.0, 4.0, 0.75, 0.5), /* behind it: rejected */
        {.kind = K_EOL, .y = 1},       /* the row: pixels 1..2, 2 cycles, then the hand-off */
        {.kind = K_EOL, .y = 2},       /* nothing written: 1 cycle */
        {.kind = K_EOL, .y = 3},       /* row 1 out in the pop cycle (after LO is free) */
    };
    size_t nf = sizeof feed / sizeof feed[0], fi = 0;
    uint64_t cyc = 0;
    while (fi < nf || fifo_valid(&in) || z.phase != ZB_P_IDLE || lo.active) {
        lo_tick(&lo);
        zb_tick(&z);
        mem_tick(&m);
        if (fi < nf && fifo_ready(&in))
            fifo_push(&in, &feed[fi++]);
        fifo_sample(&in);
        cyc++;
        assert_int_equal(z.st.u.busy + z.st.u.stall_in + z.st.u.stall_out + z.st.u.idle, cyc);
        assert_true(cyc < 100000);
    }
    const zb_stats_t *st = &z.st;
    assert_int_equal(st->lines, 2);
    assert_int_equal(lo.st.lines, 2);
    assert_int_equal(st->pixels_tested, 4 + 1 + 1);
    assert_int_equal(st->pixels_written, 5);
    assert_int_equal(st->aa.pixel_cycles, 2 + 1 + 1);
    assert_int_equal(st->aa.sublines, 4);
    assert_int_equal(st->aa.resolve_cycles, 4);
    assert_int_equal(st->aa.samples_covered, 5);
    /* 3 spans x 2 set-up + 4 pixel cycles + 4 EOL pops + 4 resolve + 1 hand-off after a resolve */
    assert_int_equal(st->u.busy, 6 + 4 + 4 + 4 + 1);
    /* pixel 1: 3 of 4 samples at full intensity, (3 c + 2) >> 2; pixel 2: 2 of 4 */
    const uint8_t col[3] = {255, 219, 158};
    for (int k = 0; k < 3; k++) {
        assert_int_equal(fb[3 * 1 + k], (3 * col[k] + 2) >> 2);
        assert_int_equal(fb[3 * 2 + k], (2 * col[k] + 2) >> 2);
        assert_int_equal(fb[3 * 0 + k], 0);
        assert_int_equal(fb[3 * 3 + k], 0);
    }
    assert_int_equal(tcov[0], 0);
    assert_int_equal(tcov[1], 1);
    assert_int_equal(tcov[2], 1);
    assert_int_equal(tdepth[1], 1u << 23); /* z 0.5 at 24 bits */
    assert_int_equal(tap[1], 3);
    assert_int_equal(tap[2], 2);
    for (int i = 0; i < PW; i++) /* row 1 is empty */
        assert_int_equal(tcov[PW + i], 0);
}

/* ------------------------------------------------------ off is today */

static void test_off_unchanged(void **state)
{
    (void)state;
    /* zb.aa_samples = 1 set explicitly is the default frame, count for count
     * (the goldens of test_rtl.c pin the default itself). */
    framebuffer_t a, b;
    engine_stats_t sa, sb;
    render_cov(&engine_rtl, &g_fx.ss, &g_fx.cam, 128, 128, 1, NULL, &a, &sa);
    fixture_render(&g_fx, &engine_rtl, NULL, 0, NULL, NULL, &b, &sb);
    assert_memory_equal(&fixture_rtl(&sa)->hw, &fixture_rtl(&sb)->hw, sizeof fixture_rtl(&sa)->hw);
    assert_memory_equal(a.rgb, b.rgb, 128 * 128 * 3);
    fb_free(&a);
    fb_free(&b);
    render_cov(&engine_float, &g_fx.ss, &g_fx.cam, 128, 128, 1, NULL, &a, &sa);
    fixture_render(&g_fx, &engine_float, NULL, 0, NULL, NULL, &b, &sb);
    assert_memory_equal(a.rgb, b.rgb, 128 * 128 * 3);
    for (size_t k = 0; k < 128 * 128; k++)
        assert_true(a.cov[k] == (float)(a.mask[k] != 0));
    fb_free(&a);
    fb_free(&b);
}

/* render_opts_t.aa alone sets engine rtl's zb.aa_samples; a conflict is refused. */
static void test_api(void **state)
{
    (void)state;
    framebuffer_t a, b;
    engine_stats_t sa, sb;
    render_cov(&engine_rtl, &g_fx.ss, &g_fx.cam, 128, 128, 2, NULL, &a, &sa);
    render_opts_t o;
    fixture_opts(&o, NULL, 0, NULL, NULL);
    o.aa = 2;
    assert_int_equal(fixture_render_opts(&g_fx, &engine_rtl, &o, &b, &sb), PL_OK);
    assert_int_equal(fixture_rtl(&sb)->hw_cfg.zb_aa_samples, 2);
    assert_memory_equal(a.rgb, b.rgb, 128 * 128 * 3);
    assert_int_equal(fixture_rtl(&sa)->hw.cycles_total, fixture_rtl(&sb)->hw.cycles_total);
    fb_free(&b);
    rtl_config_t hw;
    rtl_config_default(&hw);
    hw.su_projection = RTL_PROJ_AFFINE; /* the paper's mode: these values */
    hw.zb_aa_samples = 4;
    fixture_opts(&o, &hw, 0, NULL, NULL);
    o.aa = 2;
    pl_diag_t d = {0};
    fixture_stats(&sb);
    assert_int_equal(engine_rtl.render(&g_fx.ss, &g_fx.cam, &o, &a, &sb, &d), PL_ERR_RANGE);
    assert_non_null(strstr(d.msg, "--aa 2 but zb.aa_samples = 4"));
    o.aa = 3; /* not a power of two: both engines refuse it */
    hw.zb_aa_samples = 1;
    assert_int_equal(engine_rtl.render(&g_fx.ss, &g_fx.cam, &o, &a, &sb, &d), PL_ERR_RANGE);
    assert_int_equal(engine_float.render(&g_fx.ss, &g_fx.cam, &o, &a, &sb, &d), PL_ERR_RANGE);
    assert_non_null(strstr(d.msg, "--aa 3"));
    fb_free(&a);
}

/* ------------------------------------------------------ CLI */

#define RUN(r, ...) runcli_capture((r), runcli_cli, (const char *const[]){__VA_ARGS__, NULL}, runcli_tmp, NULL, 60000)

static void test_cli(void **state)
{
    (void)state;
    static runcli_result_t r;
    char png[4200];
    runcli_path(png, sizeof png, runcli_tmp, "x.png");
    RUN(&r, "render", "teapot", "--size", "64x48", "--aa", "4", "-o", "x.png", "-q");
    runcli_expect(&r, 0, NULL);
    runcli_check_png(png, 64, 48);
    RUN(&r, "render", "teapot", "--engine", "float", "--size", "64x48", "--aa", "2", "-o", "x.png", "-q");
    runcli_expect(&r, 0, NULL);
    const char *bad[] = {"3", "0", "64", "-2", "32"};
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        RUN(&r, "render", "teapot", "--aa", bad[k], "-o", "x.png");
        runcli_expect(&r, 1, "--aa");
        assert_non_null(strstr(r.err, "out of range (1 (off), 2, 4, 8 or 16)"));
        RUN(&r, "compare", "teapot", "--aa", bad[k]);
        runcli_expect(&r, 1, "--aa");
    }
    RUN(&r, "render", "teapot", "--aa", "four", "-o", "x.png");
    runcli_expect(&r, 2, "invalid value 'four' for --aa");
    RUN(&r, "render", "teapot", "--aa", "4", "--engine", "raycast", "-o", "x.png");
    runcli_expect(&r, 2, "needs engine float or rtl");
    /* ZB's shader variants run per pixel: rtl refuses them with anti-aliasing; float takes both */
    RUN(&r, "render", "teapot", "--size", "64x48", "--aa", "2", "--shading", "phong", "-o", "x.png");
    runcli_expect(&r, 1, "not modelled");
    RUN(&r, "render", "teapot", "--engine", "float", "--size", "64x48", "--aa", "2", "--shading", "blinn", "-o",
        "x.png", "-q");
    runcli_expect(&r, 0, NULL);
    /* visibility modes: float combines the opaque ones with --aa (the same frame), refuses alpha; rtl
     * refuses both */
    RUN(&r, "render", "teapot", "--engine", "float", "--size", "64x48", "--aa", "2", "--visibility", "z-before-x",
        "--alpha", "0.5", "-o", "x.png");
    runcli_expect(&r, 1, "not supported");
    RUN(&r, "render", "teapot", "--size", "64x48", "--aa", "2", "--visibility", "x-before-z", "-o", "x.png");
    runcli_expect(&r, 1, "not modelled");
    RUN(&r, "render", "teapot", "--hw-set", "zb.aa_samples=3", "-o", "x.png");
    runcli_expect(&r, 1, "zb.aa_samples");
    RUN(&r, "render", "teapot", "--aa", "16", "--size", "2048x64", "-o", "x.png");
    runcli_expect(&r, 1, "at most 16384");
    RUN(&r, "compare", "teapot", "--size", "48x48", "--aa", "2", "--against", "float", "-q");
    runcli_expect(&r, 0, NULL);
    RUN(&r, "render", "--help");
    runcli_expect(&r, 0, NULL);
    assert_non_null(strstr(r.out, "--aa N"));
    remove(png);
}

FIXTURE_CLI_GROUP(g_fx, "teapot", 128, 128)

PL_TEST_MAIN(group_setup, group_teardown, test_resolve_unit, test_zb_bench, test_polygon_float, test_polygon_rtl,
             test_teapot_area, test_float_rtl_agree, test_rtl_costs, test_off_unchanged, test_api, test_cli)
