/* test_zb_shade.c - ZB's Phong and Blinn shader variants (rtl_model/zb_shade.h):
 * the 1/sqrt table plus one Newton step and the log2/exp2 power against libm
 * within bounds derived from the table spacing; one span through a real ZB and
 * LO against the float models of src/engines/shading.c; the teapot against engine
 * float with the same shading (PSNR); and the costs (ZB and SG busy cycles,
 * the counters) against what the cycle rules say. */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pl_test.h"
#include "compare.h"
#include "fifo.h"
#include "fixture.h"
#include "lo.h"
#include "mem.h"
#include "rtl.h"
#include "rtl_shade.h"
#include "runcli.h"
#include "shading.h"
#include "testrng.h"
#include "zb.h"
#include "zb_shade.h"

static zbs_t g_s; /* big (the ROMs): not on the stack */

static vec3 v3_normalize(vec3 a) { return v3_scale(a, 1.0 / v3_len(a)); }

static void shader_with(int model, int rs, int lg, int ex)
{
    rtl_config_t c;
    rtl_config_default(&c);
    c.shade_model = model;
    c.shade_rsqrt_bits = rs;
    c.shade_log_bits = lg;
    c.shade_exp_bits = ex;
    assert_int_equal(zbs_init(&g_s, &c), 0);
}

static uint64_t g_rng = 0x9e3779b97f4a7c15u;
static uint64_t rnd(void) { return test_rng64(&g_rng); }
static double urand(void) { return test_rng_unit(&g_rng); }

/* ---- 1/sqrt: table + one Newton step ----
 * The table holds 1/sqrt of each mantissa interval's centre, rounded to 16
 * bits. Over an interval of width w = 2^(2-T) (m >= 1) the relative error of
 * that value is at most (w/2) / (2m) <= 2^-T; the rounding adds at most
 * 2^-17 / 0.5 = 2^-16. So y0 = (1 + e)/sqrt(m) with |e| <= e0 = 2^-T + 2^-16.
 * Newton in exact arithmetic gives y1 = (1 - 3e^2/2 - e^3/2)/sqrt(m): relative
 * error <= 1.5 e0^2 + 0.5 e0^3. The truncations (mantissa at 30 bits, m y0^2
 * and y1 at 30 bits, y1 >= 1/2) add less than 2^-27. */
static double rsqrt_bound(int t)
{
    double e0 = ldexp(1.0, -t) + ldexp(1.0, -16);
    return 1.5 * e0 * e0 + 0.5 * e0 * e0 * e0 + ldexp(1.0, -27);
}

static double rsqrt_err(zbs_u128 x)
{
    int k;
    uint64_t y = zbs_rsqrt(&g_s, x, &k);
    double got = ldexp((double)y, -ZBS_RS_F - k);
    return fabs(got * sqrt((double)x) - 1.0);
}

static void test_rsqrt(void **state)
{
    (void)state;
    double prev = 1.0;
    for (int t = 4; t <= 12; t++) {
        shader_with(ZBS_PHONG, t, 8, 8);
        double worst = 0.0;
        /* every integer in [1, 2^16), all mantissas of small inputs */
        for (uint64_t x = 1; x < 65536; x++)
            worst = fmax(worst, rsqrt_err(x));
        /* random inputs of every bit length up to 120 */
        for (int n = 0; n < 20000; n++) {
            int b = 1 + (int)(rnd() % 120);
            zbs_u128 x = ((zbs_u128)rnd() << 64 | rnd()) >> (128 - b);
            if (x == 0)
                x = 1;
            worst = fmax(worst, rsqrt_err(x));
        }
        print_message("# rsqrt table bits %2d: max relative error %.3g (bound %.3g)\n", t, worst, rsqrt_bound(t));
        assert_true(worst <= rsqrt_bound(t));
        /* the table matters: the error falls with its size until the 16-bit entries limit it */
        if (t <= 8)
            assert_true(worst < prev);
        prev = worst;
    }
    int k = 7;
    assert_int_equal(zbs_rsqrt(&g_s, 0, &k), 0);
    assert_int_equal(k, 0);
}

/* 1/x as rsqrt(x)^2: relative error at most 2 * rsqrt_bound + the final
 * truncation, 1 LSB of 2^-16 on a result >= 1. */
static void test_recip(void **state)
{
    (void)state;
    shader_with(ZBS_BLINN, 8, 8, 8);
    double worst = 0.0;
    for (int64_t x = 1; x <= ZBS_ONE; x++) {
        double got = ldexp((double)zbs_recip(&g_s, x), -ZBS_F), want = ldexp(1.0, ZBS_F) / (double)x;
        worst = fmax(worst, fabs(got / want - 1.0));
    }
    print_message("# recip (rsqrt^2), 8 table bits: max relative error %.3g\n", worst);
    assert_true(worst <= 2.0 * rsqrt_bound(8) + ldexp(1.0, -16));
    assert_int_equal(zbs_recip(&g_s, 0), 0);
    assert_int_equal(zbs_recip(&g_s, -5), 0);
}

/* ---- the power x^n = exp2(n log2 x) ----
 * log2(1 + f) interpolated linearly over spacing h = 2^-B errs by at most
 * h^2 max|f''| / 8 = h^2 / (8 ln 2); the entries' rounding adds 2^-17 and the
 * floor of the interpolation 2^-16. n times that, plus the product's floor
 * (2^-16), bounds the error dy of the exponent. exp2(-f) over spacing h errs
 * by h^2 ln(2)^2 / 8 + 2^-17 + 2^-16 on a value >= 1/2: relative de <= twice
 * that. The final shift truncates: 2^-16 absolute. So
 *   |got - x^n| <= x^n (2^dy (1 + de) - 1) + 2^-16. */
static double pow_bound(double x, double n, int lb, int eb)
{
    double hl = ldexp(1.0, -lb), he = ldexp(1.0, -eb), u = ldexp(1.0, -16);
    double elog = hl * hl / (8.0 * log(2.0)) + 1.5 * u;
    double dy = n * elog + u;
    double de = 2.0 * (he * he * log(2.0) * log(2.0) / 8.0 + 1.5 * u);
    return pow(x, n) * (exp2(dy) * (1.0 + de) - 1.0) + u;
}

static void test_pow(void **state)
{
    (void)state;
    static const double ns[] = {1, 2, 5, 40, 200, 1000};
    double prev = 1.0;
    for (int b = 2; b <= 12; b += 2) {
        shader_with(ZBS_PHONG, 8, b, b);
        double worst = 0.0, worst_n40 = 0.0;
        for (size_t j = 0; j < sizeof ns / sizeof ns[0]; j++) {
            int64_t nq = (int64_t)ns[j] << ZBS_N_F;
            for (int64_t x = 1; x <= ZBS_ONE; x += 7) {
                double xr = ldexp((double)x, -ZBS_F);
                double got = ldexp((double)zbs_pow(&g_s, x, nq), -ZBS_F);
                double err = fabs(got - pow(xr, ns[j]));
                if (err > pow_bound(xr, ns[j], b, b))
                    fail_msg("pow(%.6f, %g) = %.8f with %d table bits, want %.8f +- %.3g", xr, ns[j], got, b,
                             pow(xr, ns[j]), pow_bound(xr, ns[j], b, b));
                worst = fmax(worst, err);
                if (ns[j] == 40)
                    worst_n40 = fmax(worst_n40, err);
            }
        }
        print_message("# pow, log2/exp2 table bits %2d: max abs error %.3g (n = 40: %.3g)\n", b, worst, worst_n40);
        if (b <= 6)
            assert_true(worst_n40 < prev); /* the tables matter */
        prev = worst_n40;
    }
    assert_int_equal(zbs_pow(&g_s, 0, 40 << ZBS_N_F), 0);
    assert_int_equal(zbs_pow(&g_s, ZBS_ONE, 40 << ZBS_N_F), ZBS_ONE);
}

/* ---- one pixel: the fixed-point shader against src/engines/shading.c ----
 * Random normals and eye directions, with the light fixed. The unit vectors
 * are rounded to 16 fraction bits and each dot product is floored, so a
 * cosine errs by less than 4 * 2^-16. The power's slope n x^(n-1) reaches n
 * at N.H = 1, so Phong's term errs by up to g n 4 2^-16 (0.0022 for g = 0.9,
 * n = 40); the pow tables add < 2^-11 (test_pow at 8 bits), the diffuse term
 * s 4 2^-16. Blinn's D falls like (N.H)^(2n) near the peak and is smaller
 * than 1: the same bound covers it. */
static void test_pixel_against_float(void **state)
{
    (void)state;
    const vec3 l = v3_normalize(v3(-0.4, 0.6, -0.7));
    for (int model = ZBS_PHONG; model <= ZBS_BLINN; model++) {
        shader_with(model, 8, 8, 8);
        zbs_consts_t k;
        memset(&k, 0, sizeof k);
        double s = 0.4, g = 0.9, n = 40.0;
        k.light[0] = llrint(ldexp(l.x, ZBS_F));
        k.light[1] = llrint(ldexp(l.y, ZBS_F));
        k.light[2] = llrint(ldexp(l.z, ZBS_F));
        k.s = llrint(ldexp(s, ZBS_F));
        k.g = llrint(ldexp(g, ZBS_F));
        k.g1s = llrint(ldexp(g * (1.0 - s), ZBS_F));
        k.n = llrint(ldexp(n, ZBS_N_F));
        k.c2 = llrint(ldexp(2.0 / (n + 2.0), ZBS_F));
        zbs_load(&g_s, &k);
        double worst = 0.0;
        int lit = 0;
        for (int t = 0; t < 40000; t++) {
            /* E towards the eye; N within 60 degrees of H for half the samples (the highlight) */
            vec3 e = v3_normalize(v3(urand() - 0.5, urand() - 0.5, -urand() - 0.2));
            vec3 h = v3_normalize(v3_add(l, e));
            vec3 nv = t & 1 ? v3_normalize(v3_add(h, v3_scale(v3(urand() - 0.5, urand() - 0.5, urand() - 0.5), 0.8)))
                            : v3_normalize(v3(urand() - 0.5, urand() - 0.5, urand() - 0.5));
            /* N at shade.normal_bits + sg.frac_bits = 30 fraction bits, d = -E at the ray's 31 */
            int64_t nq[3] = {llrint(ldexp(nv.x, 30)), llrint(ldexp(nv.y, 30)), llrint(ldexp(nv.z, 30))};
            int64_t dq[3] = {llrint(ldexp(-e.x, 31)), llrint(ldexp(-e.y, 31)), llrint(ldexp(-e.z, 31))};
            vec3 nf = v3(ldexp((double)nq[0], -30), ldexp((double)nq[1], -30), ldexp((double)nq[2], -30));
            vec3 ef = v3(-ldexp((double)dq[0], -31), -ldexp((double)dq[1], -31), -ldexp((double)dq[2], -31));
            vec3 lf = v3(ldexp((double)k.light[0], -ZBS_F), ldexp((double)k.light[1], -ZBS_F),
                         ldexp((double)k.light[2], -ZBS_F));
            double want = model == ZBS_PHONG ? shade_eval_phong(s, g, n, nf, lf, ef) : shade_eval_blinn(s, g, n, nf, lf, ef);
            double got = ldexp((double)zbs_shade(&g_s, nq, dq), -ZBS_F);
            worst = fmax(worst, fabs(got - want));
            lit += want > shade_eval_lambert(s, nf, lf, ef) + 0.01; /* a visible specular term */
        }
        print_message("# %s pixel vs float model: max |dI| %.3g (%.2f 8-bit levels), %d of 40000 with a highlight\n",
                      model == ZBS_PHONG ? "phong" : "blinn", worst, worst * 255.0, lit);
        assert_true(lit > 500);
        assert_true(worst <= (g * n + s) * 4.0 * ldexp(1.0, -16) + ldexp(1.0, -11));
    }
}

/* Degenerate input shades 0, never garbage: zero normal, zero ray, light behind. */
static void test_pixel_guards(void **state)
{
    (void)state;
    shader_with(ZBS_BLINN, 8, 8, 8);
    zbs_consts_t k;
    memset(&k, 0, sizeof k);
    k.light[2] = -ZBS_ONE; /* towards -z */
    k.s = ZBS_ONE / 2;
    k.g = ZBS_ONE;
    k.g1s = ZBS_ONE / 2;
    k.n = 40 << ZBS_N_F;
    k.c2 = llrint(ldexp(2.0 / 42.0, ZBS_F));
    zbs_load(&g_s, &k);
    int64_t z[3] = {0, 0, 0}, n[3] = {0, 0, -(1 << 30)}, d[3] = {0, 0, 1 << 30};
    assert_int_equal(zbs_shade(&g_s, z, d), 0);
    assert_int_equal(zbs_shade(&g_s, n, z), 0);
    /* eye along -z looking at +z; N towards the eye and the light: full diffuse + Fresnel at normal incidence */
    int64_t in = zbs_shade(&g_s, n, d);
    double want = shade_eval_blinn(0.5, 1.0, 40.0, v3(0, 0, -1), v3(0, 0, -1), v3(0, 0, -1));
    assert_true(fabs(ldexp((double)in, -ZBS_F) - want) < 1e-3);
    k.light[2] = ZBS_ONE; /* light behind the surface */
    zbs_load(&g_s, &k);
    assert_int_equal(zbs_shade(&g_s, n, d), 0);
    /* L = -E: H undefined, diffuse 0 too (N.L <= 0 for N towards E) */
    int64_t huge[3] = {INT64_C(1) << 61, -(INT64_C(1) << 61), INT64_C(1) << 61};
    int64_t in2 = zbs_shade(&g_s, huge, d); /* large inputs stay in range */
    assert_true(in2 >= 0 && in2 <= ZBS_ONE);
}

/* ---- one span through ZB and LO ---- */
#define W 48
#define H 4

typedef struct {
    rtl_config_t c;
    mem_t m;
    fifo_t in;
    rtl_span_t ib[4];
    lo_t lo;
    zb_t z;
    uint32_t depth[2][W];
    uint8_t rgb[2][W * 3], cov[2][W];
    uint8_t fb[W * H * 3], tcov[W * H];
    uint32_t tdepth[W * H];
} bench_t;

static bench_t g_b;

static void bench_init(bench_t *b)
{
    mem_init(&b->m, b->c.mem_bus_bytes, b->c.mem_latency, b->c.mem_burst);
    fifo_init(&b->in, "sg_zb", b->ib, sizeof b->ib[0], 4);
    assert_int_equal(lo_init(&b->lo, &b->c, &b->m, b->fb, b->tdepth, b->tcov), 0);
    zb_line_t l0 = {b->depth[0], b->rgb[0], b->cov[0]}, l1 = {b->depth[1], b->rgb[1], b->cov[1]};
    assert_int_equal(zb_init(&b->z, &b->c, &b->in, &b->lo, l0, l1), 0);
}

/* Feeds the spans and clocks LO, ZB and the bus (the pipeline's order) until
 * every span is taken, ZB is idle and LO has written `lines` lines. */
static void bench_run(bench_t *b, const rtl_span_t *sp, int n, uint64_t lines)
{
    int fed = 0;
    for (uint64_t cyc = 0; cyc < 100000; cyc++) {
        lo_tick(&b->lo);
        zb_tick(&b->z);
        mem_tick(&b->m);
        if (fed < n && fifo_ready(&b->in))
            fifo_push(&b->in, &sp[fed++]);
        fifo_sample(&b->in);
        if (fed == n && !fifo_valid(&b->in) && b->z.phase == ZB_P_IDLE && !b->lo.active && b->lo.st.lines == lines)
            return;
    }
    fail_msg("the bench did not finish");
}

/* The camera of the hand-made frames: W x H, fov 40, looking at the origin
 * from eye, lit from (-0.5, 0.6, -1). */
static void hand_camera(camera_t *cam, vec3 eye)
{
    view_t v;
    memset(&v, 0, sizeof v);
    v.width = W;
    v.height = H;
    v.eye = eye;
    v.look_at = v3(0, 0, 0);
    v.up = v3(0, 1, 0);
    v.fov_deg = 40.0;
    v.light = v3(-0.5, 0.6, -1.0);
    assert_int_equal(camera_init(cam, &v, NULL), PL_OK);
}

/* A span on line 2 whose normals swing through the halfway vector, so the
 * highlight's peak and flanks are inside it. The float twin interpolates the
 * same quantised end normals in double at each pixel centre, takes E from the
 * camera's ray there, and evaluates src/engines/shading.c; ZB's colour must be within
 * 1 level: the pixel bound above (0.6 levels at g = 1, n = 30) plus the
 * rounding to fmt.attr_bits (2^-13, 0.03 levels) before the same 8-bit
 * rounding as the float engine's. */
static void test_span_against_float(void **state)
{
    (void)state;
    camera_t cam;
    hand_camera(&cam, v3(0.3, 0.4, -3.0));
    for (int model = ZBS_PHONG; model <= ZBS_BLINN; model++) {
        bench_t *b = &g_b;
        memset(b, 0, sizeof *b);
        rtl_config_default(&b->c);
        b->c.width = W;
        b->c.height = H;
        b->c.colour[0] = b->c.colour[1] = b->c.colour[2] = 255;
        b->c.shade_model = model;
        render_opts_t o;
        render_opts_default(&o);
        o.shading = model == ZBS_PHONG ? SHADE_PHONG : SHADE_BLINN;
        o.reflectance = 0.4;
        o.gloss = 1.0;
        o.exponent = 30.0;
        zbs_consts_t k;
        rtl_shade_consts(&cam, &o, &k);
        /* the halfway vector at the span's middle */
        int y = 2;
        double xm = W / 2.0;
        vec3 d = v3_add(cam.fwd, v3_sub(v3_scale(cam.right, (xm - cam.cx) / cam.f),
                                        v3_scale(cam.upv, (y + 0.5 - cam.cy) / cam.f)));
        vec3 e = v3_normalize(v3_scale(d, -1.0)), h = v3_normalize(v3_add(cam.light_dir, e));
        vec3 side = v3_normalize(v3_cross(h, cam.upv));
        vec3 na = v3_normalize(v3_add(h, v3_scale(side, 0.5))), nb = v3_normalize(v3_sub(h, v3_scale(side, 0.5)));
        int e_bits = b->c.shade_normal_bits + b->c.sg_frac_bits, g = b->c.xy.frac_bits + b->c.sg_frac_bits;
        rtl_span_t sp[2];
        memset(sp, 0, sizeof sp);
        sp[0].kind = K_ITEM;
        sp[0].y = y;
        sp[0].xl = llrint(ldexp(1.3, g));
        sp[0].xr = llrint(ldexp(W - 1.6, g));
        sp[0].zl = sp[0].zr = (fx_t)1 << (24 + 16 - 2); /* 1/4: passes the cleared buffer */
        double nad[3] = {na.x, na.y, na.z}, nbd[3] = {nb.x, nb.y, nb.z};
        for (int c = 0; c < 3; c++) {
            sp[0].nl[c] = llrint(ldexp(nad[c], e_bits));
            sp[0].nr[c] = llrint(ldexp(nbd[c], e_bits));
        }
        sp[1].kind = K_EOL;
        sp[1].y = y;
        bench_init(b);
        zbs_load(&b->z.sh, &k); /* the host's frame constants */
        bench_run(b, sp, 2, 1);
        assert_int_equal(b->lo.st.lines, 1);
        double xl = ldexp((double)sp[0].xl, -g), xr = ldexp((double)sp[0].xr, -g);
        int i0 = (int)ceil(xl - 0.5), i1 = (int)ceil(xr - 0.5) - 1, worst = 0, spec = 0;
        assert_int_equal((int)b->z.st.shade.pixels_shaded, i1 - i0 + 1);
        for (int i = 0; i < W; i++) {
            const uint8_t *p = &b->fb[((size_t)y * W + (size_t)i) * 3];
            if (i < i0 || i > i1) {
                assert_int_equal(b->tcov[y * W + i], 0);
                continue;
            }
            assert_int_equal(b->tcov[y * W + i], 1);
            double t = ((double)i + 0.5 - xl) / (xr - xl), nf[3];
            for (int c = 0; c < 3; c++)
                nf[c] = ldexp((double)sp[0].nl[c], -e_bits) +
                        t * (ldexp((double)sp[0].nr[c], -e_bits) - ldexp((double)sp[0].nl[c], -e_bits));
            vec3 dd = v3_add(cam.fwd, v3_sub(v3_scale(cam.right, (i + 0.5 - cam.cx) / cam.f),
                                             v3_scale(cam.upv, (y + 0.5 - cam.cy) / cam.f)));
            shade_params_t spm = render_opts_shade_params(&o);
            double in = shade_eval(&spm, v3(nf[0], nf[1], nf[2]), cam.light_dir, v3_scale(dd, -1.0 / v3_len(dd)));
            int want = (int)lrint(in * 255.0);
            int diff = abs((int)p[0] - want);
            worst = diff > worst ? diff : worst;
            /* the highlight: above the diffuse term alone */
            double lamb = shade_eval_lambert(o.reflectance, v3(nf[0], nf[1], nf[2]), cam.light_dir,
                                             v3_scale(dd, -1.0 / v3_len(dd)));
            int over = (int)p[0] - (int)lrint(lamb * 255.0);
            spec = over > spec ? over : spec;
        }
        print_message("# %s span of %d pixels: max colour difference %d levels, highlight %d levels over diffuse\n",
                      model == ZBS_PHONG ? "phong" : "blinn", i1 - i0 + 1, worst, spec);
        assert_true(worst <= 1);
        /* the highlight is there: phong g = 1 saturates; blinn's is g (1 - s) F0 ~ 6 levels at normal incidence */
        assert_true(spec >= (model == ZBS_PHONG ? 100 : 3));
    }
}

/* The pixel loop's length: a span of n pixels takes zb.setup_cycles +
 * ceil(n C / P) busy cycles, then 1 for the hand-off, for any P and C; the
 * pixels are the same whatever the timing. */
static void test_pixel_loop_cycles(void **state)
{
    (void)state;
    static const int pc[][2] = {{1, 1}, {1, 2}, {3, 5}, {4, 2}, {2, 7}, {64, 3}, {5, 64}};
    static uint8_t first[W * 3];
    camera_t cam;
    hand_camera(&cam, v3(0.0, 0.0, -3.0));
    render_opts_t o;
    render_opts_default(&o);
    o.shading = SHADE_PHONG;
    o.reflectance = 0.5;
    zbs_consts_t k;
    rtl_shade_consts(&cam, &o, &k);
    for (size_t t = 0; t < sizeof pc / sizeof pc[0]; t++) {
        bench_t *b = &g_b;
        memset(b, 0, sizeof *b);
        rtl_config_default(&b->c);
        b->c.width = W;
        b->c.height = H;
        b->c.shade_model = ZBS_PHONG;
        b->c.zb_pixels_per_clock = pc[t][0];
        b->c.shade_phong_cycles = pc[t][1];
        int e_bits = b->c.shade_normal_bits + b->c.sg_frac_bits, g = b->c.xy.frac_bits + b->c.sg_frac_bits;
        rtl_span_t sp[2];
        memset(sp, 0, sizeof sp);
        sp[0].kind = K_ITEM;
        sp[0].y = 1;
        sp[0].xl = llrint(ldexp(0.3, g)); /* centres 0.5 .. 44.5: n = 45 */
        sp[0].xr = llrint(ldexp(44.9, g));
        sp[0].zl = sp[0].zr = (fx_t)1 << 30;
        sp[0].nl[2] = -((fx_t)1 << e_bits);
        sp[0].nr[0] = (fx_t)1 << (e_bits - 1);
        sp[0].nr[2] = -((fx_t)1 << (e_bits - 1));
        sp[1].kind = K_EOL;
        sp[1].y = 1;
        bench_init(b);
        zbs_load(&b->z.sh, &k);
        bench_run(b, sp, 2, 1);
        uint64_t n = 45, want = (uint64_t)b->c.zb_setup_cycles + (n * (uint64_t)pc[t][1] + (uint64_t)pc[t][0] - 1) /
                                                                      (uint64_t)pc[t][0] + 1;
        assert_int_equal(b->z.st.pixels_tested, n);
        assert_int_equal(b->z.st.u.busy, want);
        uint64_t base = (n + (uint64_t)pc[t][0] - 1) / (uint64_t)pc[t][0];
        assert_int_equal(b->z.st.shade.extra_cycles, want - (uint64_t)b->c.zb_setup_cycles - 1 - base);
        if (t == 0)
            memcpy(first, &b->fb[W * 3], sizeof first);
        else
            assert_memory_equal(first, &b->fb[W * 3], sizeof first);
    }
}

/* ---- the teapot against engine float with the same shading ----
 * PSNR over the pixels both cover, as `patchline compare --against float`.
 * At the default formats the geometry (silhouette pixels, where the two
 * engines' pieces differ by rounding) dominates: Gouraud gives the same
 * figure. With the wide formats of test_rtl.c (coverage identical to float's)
 * what is left is mostly the shader's own error. Measured (docs/shading.md):
 * defaults gouraud 49.6, phong 48.4, blinn 48.5 dB; wide gouraud 61.0, phong
 * 60.5, blinn 60.6 dB. The thresholds keep about 3.5 dB of margin; a broken
 * variant (a wrong vector, a missing term) falls below 35 dB. */
static double teapot_psnr(shade_model_t m, const rtl_config_t *hw)
{
    fixture_t fx;
    fixture_setup(&fx, "teapot", 256, 256);
    shade_params_t sp = {m, 0.6, 0.8, 40.0};
    compare_opts_t o = {&engine_rtl, &engine_float, hw, 0.5, &sp, VIS_ZBUFFER, 1.0};
    compare_result_t r;
    assert_int_equal(compare_run(&fx.scene, &fx.cam, &o, &r, NULL, NULL), PL_OK);
    fixture_teardown(&fx);
    return r.psnr_db;
}

static void wide(rtl_config_t *c)
{
    rtl_config_default(c);
    c->xy.frac_bits = 16;
    c->z.frac_bits = 30;
    c->w.frac_bits = 26;
    c->a.frac_bits = 16;
    c->sg_frac_bits = 8;
    c->shade_normal_bits = 20;
}

static void test_teapot_psnr(void **state)
{
    (void)state;
    rtl_config_t w;
    wide(&w);
    double pg = teapot_psnr(SHADE_GOURAUD, NULL), pp = teapot_psnr(SHADE_PHONG, NULL),
           pb = teapot_psnr(SHADE_BLINN, NULL);
    double wg = teapot_psnr(SHADE_GOURAUD, &w), wp = teapot_psnr(SHADE_PHONG, &w), wb = teapot_psnr(SHADE_BLINN, &w);
    print_message("# teapot 256x256 rtl vs float, s 0.6 g 0.8 n 40: defaults gouraud %.2f phong %.2f blinn %.2f dB; "
                  "wide gouraud %.2f phong %.2f blinn %.2f dB\n",
                  pg, pp, pb, wg, wp, wb);
    assert_true(pp > 45.0);
    assert_true(pb > 45.0);
    assert_true(wp > 57.0);
    assert_true(wb > 57.0);
}

/* ---- cost ----
 * With P = 1 a span of n pixels takes n C pixel-loop cycles, so ZB's busy
 * cycles grow by exactly (C - 1) per pixel tested over Gouraud's (same spans,
 * same set-ups); SG's by shade.sg_setup_cycles per edge, 4 edges per quad. */
static void render_cost(const fixture_t *fx, shade_model_t m, const rtl_config_t *hw, engine_stats_t *st)
{
    render_opts_t o;
    fixture_opts(&o, hw, 0, NULL, NULL);
    o.shading = m;
    o.reflectance = 0.6;
    o.gloss = 0.8;
    framebuffer_t fb;
    assert_int_equal(fixture_render_opts(fx, &engine_rtl, &o, &fb, st), PL_OK);
    fb_free(&fb);
}

static void test_cost(void **state)
{
    (void)state;
    fixture_t fx;
    fixture_setup(&fx, "teapot", 128, 96);
    static engine_stats_t g, g2, p1, p3, b4, b4sg;
    rtl_config_t c;
    rtl_config_default(&c);
    render_cost(&fx, SHADE_GOURAUD, &c, &g);
    /* Gouraud reads no shade.* key: the same frame and counts with odd values */
    c.shade_phong_cycles = c.shade_blinn_cycles = 9;
    c.shade_sg_cycles = 5;
    c.shade_rsqrt_bits = 4;
    c.shade_normal_bits = 6;
    render_cost(&fx, SHADE_GOURAUD, &c, &g2);
    assert_memory_equal(&fixture_rtl(&g)->hw, &fixture_rtl(&g2)->hw, sizeof fixture_rtl(&g)->hw);
    rtl_config_default(&c);
    c.shade_phong_cycles = 1;
    render_cost(&fx, SHADE_PHONG, &c, &p1);
    c.shade_phong_cycles = 3;
    render_cost(&fx, SHADE_PHONG, &c, &p3);
    c.shade_sg_cycles = 0;
    render_cost(&fx, SHADE_BLINN, &c, &b4);
    c.shade_sg_cycles = 2;
    render_cost(&fx, SHADE_BLINN, &c, &b4sg);
    fixture_teardown(&fx);
    uint64_t px = fixture_rtl(&g)->hw.zb.pixels_tested;
    print_message("# teapot 128x96 ZB busy: gouraud %llu, phong C=1 %llu, C=3 %llu, blinn C=4 %llu; frame %llu, %llu, "
                  "%llu, %llu cycles\n",
                  (unsigned long long)fixture_rtl(&g)->hw.unit[U_ZB].busy, (unsigned long long)fixture_rtl(&p1)->hw.unit[U_ZB].busy,
                  (unsigned long long)fixture_rtl(&p3)->hw.unit[U_ZB].busy, (unsigned long long)fixture_rtl(&b4)->hw.unit[U_ZB].busy,
                  (unsigned long long)fixture_rtl(&g)->hw.cycles_total, (unsigned long long)fixture_rtl(&p1)->hw.cycles_total,
                  (unsigned long long)fixture_rtl(&p3)->hw.cycles_total, (unsigned long long)fixture_rtl(&b4)->hw.cycles_total);
    /* the same geometry and spans in every variant */
    assert_int_equal(fixture_rtl(&p3)->hw.zb.spans, fixture_rtl(&g)->hw.zb.spans);
    assert_int_equal(fixture_rtl(&p3)->hw.zb.pixels_tested, px);
    assert_int_equal(fixture_rtl(&b4)->hw.zb.pixels_written, fixture_rtl(&g)->hw.zb.pixels_written);
    /* Gouraud counts nothing in the shader */
    assert_int_equal(fixture_rtl(&g)->hw.zb.shade.pixels_shaded, 0);
    assert_int_equal(fixture_rtl(&g)->hw.zb.shade.extra_cycles, 0);
    /* ZB: (C - 1) cycles more per pixel tested */
    assert_int_equal(fixture_rtl(&p1)->hw.unit[U_ZB].busy, fixture_rtl(&g)->hw.unit[U_ZB].busy);
    assert_int_equal(fixture_rtl(&p3)->hw.unit[U_ZB].busy, fixture_rtl(&g)->hw.unit[U_ZB].busy + 2 * px);
    assert_int_equal(fixture_rtl(&p3)->hw.zb.shade.extra_cycles, 2 * px);
    assert_int_equal(fixture_rtl(&b4)->hw.unit[U_ZB].busy, fixture_rtl(&g)->hw.unit[U_ZB].busy + 3 * px);
    /* SG: the default 1 more cycle per edge set-up, 0 or 2 when set */
    uint64_t q = fixture_rtl(&g)->hw.sg.quads_in;
    assert_int_equal(fixture_rtl(&p1)->hw.unit[U_SG].busy, fixture_rtl(&g)->hw.unit[U_SG].busy + 4 * q);
    assert_int_equal(fixture_rtl(&b4)->hw.unit[U_SG].busy, fixture_rtl(&g)->hw.unit[U_SG].busy);
    assert_int_equal(fixture_rtl(&b4sg)->hw.unit[U_SG].busy, fixture_rtl(&g)->hw.unit[U_SG].busy + 8 * q);
    /* the per-pixel counters: shaded = written; 3 (phong) or 6 (blinn) rsqrt lookups each */
    assert_int_equal(fixture_rtl(&p3)->hw.zb.shade.pixels_shaded, fixture_rtl(&g)->hw.zb.pixels_written);
    assert_int_equal(fixture_rtl(&p3)->hw.zb.shade.rsqrt_lookups, 3 * fixture_rtl(&g)->hw.zb.pixels_written);
    assert_int_equal(fixture_rtl(&p3)->hw.zb.shade.newton_steps, 3 * fixture_rtl(&g)->hw.zb.pixels_written);
    assert_int_equal(fixture_rtl(&p3)->hw.zb.shade.log_lookups, fixture_rtl(&g)->hw.zb.pixels_written);
    assert_int_equal(fixture_rtl(&p3)->hw.zb.shade.exp_lookups, fixture_rtl(&g)->hw.zb.pixels_written);
    assert_int_equal(fixture_rtl(&b4)->hw.zb.shade.rsqrt_lookups, 6 * fixture_rtl(&g)->hw.zb.pixels_written);
    assert_int_equal(fixture_rtl(&b4)->hw.zb.shade.log_lookups, 0);
    /* a slower shader never makes the frame faster here (ZB is not the bound at C = 1) */
    assert_true(fixture_rtl(&p3)->hw.cycles_total >= fixture_rtl(&p1)->hw.cycles_total);
    assert_true(fixture_rtl(&b4)->hw.cycles_total > fixture_rtl(&g)->hw.cycles_total);
}

/* Table bits: 3/4 of 2^T 16-bit rsqrt entries; 2^B + 1 17-bit log2 and exp2 entries (phong only). */
static void test_table_bits(void **state)
{
    (void)state;
    rtl_config_t c;
    rtl_config_default(&c);
    assert_int_equal(zbs_table_bits(&c), 0);
    assert_int_equal(zbs_quad_extra_bits(&c), 0);
    assert_int_equal(zbs_span_extra_bits(&c), 0);
    c.shade_model = ZBS_PHONG;
    assert_int_equal(zbs_table_bits(&c), 192 * 16 + 2 * 257 * 17);
    assert_int_equal(zbs_quad_extra_bits(&c), 12 * 16);
    assert_int_equal(zbs_span_extra_bits(&c), 6 * (16 + 16));
    c.shade_model = ZBS_BLINN;
    c.shade_rsqrt_bits = 12;
    assert_int_equal(zbs_table_bits(&c), 3072 * 16);
    /* out-of-range keys are refused at init */
    c.shade_rsqrt_bits = 13;
    assert_int_equal(zbs_init(&g_s, &c), -1);
    c.shade_rsqrt_bits = 8;
    c.shade_blinn_cycles = 0;
    assert_int_equal(zbs_init(&g_s, &c), -1);
    c.shade_blinn_cycles = 4;
    c.shade_model = 3;
    assert_int_equal(zbs_init(&g_s, &c), -1);
}

/* ---- the CLI: render and compare take the variants; bad values are refused ---- */
#define RUN(r, ...) runcli_capture((r), runcli_cli, (const char *const[]){__VA_ARGS__, NULL}, runcli_tmp, NULL, 300000)

static void test_cli(void **state)
{
    (void)state;
    static runcli_result_t r;
    char json[4200];
    runcli_path(json, sizeof json, runcli_tmp, "c.json");
    RUN(&r, "render", "teapot", "--size", "48x32", "--shading", "blinn", "--stats", "s.json", "-o", "x.png");
    runcli_expect(&r, 0, NULL);
    assert_non_null(strstr(r.out, "shader: blinn, 4 cycles a pixel"));
    RUN(&r, "compare", "teapot", "--size", "48x32", "--against", "float", "--shading", "phong", "--reflectance",
        "0.6", "--gloss", "0.8", "--exponent", "20", "--json", "c.json");
    runcli_expect(&r, 0, NULL);
    assert_non_null(strstr(r.out, "model         phong, s 0.6, g 0.8, n 20 (both renders)"));
    FILE *f = fopen(json, "r");
    assert_non_null(f);
    char buf[8192];
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = 0;
    assert_non_null(strstr(buf, "\"shading\":\"phong\""));
    RUN(&r, "compare", "teapot", "--size", "48x32", "--shading", "toon");
    runcli_expect(&r, 2, "unknown shading model");
    RUN(&r, "compare", "teapot", "--size", "48x32", "--gloss", "1.5");
    runcli_expect(&r, 1, "--gloss 1.5: out of range");
    RUN(&r, "compare", "teapot", "--size", "48x32", "--exponent", "x");
    runcli_expect(&r, 2, "invalid value 'x' for --exponent");
    RUN(&r, "render", "teapot", "--size", "48x32", "--shading", "phong", "--hw-set", "shade.rsqrt_bits=13", "-o",
        "x.png");
    runcli_expect(&r, 1, "shade.rsqrt_bits");
    RUN(&r, "render", "teapot", "--size", "48x32", "--hw-set", "shade.phong_cycles=0", "-o", "x.png");
    runcli_expect(&r, 1, "shade.phong_cycles");
    RUN(&r, "compare", "--help");
    runcli_expect(&r, 0, NULL);
    assert_non_null(strstr(r.out, "--shading MODEL"));
    static const char *const files[] = {"x.png", "s.json", "c.json"};
    for (size_t k = 0; k < 3; k++) {
        char p[4200];
        runcli_path(p, sizeof p, runcli_tmp, files[k]);
        remove(p);
    }
}

PL_TEST_MAIN(runcli_setup, runcli_teardown, test_rsqrt, test_recip, test_pow, test_pixel_against_float,
             test_pixel_guards, test_span_against_float, test_pixel_loop_cycles, test_teapot_psnr, test_cost,
             test_table_bits, test_cli)
