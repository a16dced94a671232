/* test_fx.c - fixed-point primitives (rtl_model/fx.c): the three roundings of
 * fx_shr against two independent references (exact long double arithmetic and
 * 128-bit floor division), fx_fit's overflow policies at the format edges,
 * and fx_from_double's ties-to-even, NaN and out-of-range handling. */
#include <float.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pl_test.h"
#include "fx.h"
#include "testrng.h"

__extension__ typedef __int128 i128;

static uint64_t rng_state = 0x9E3779B97F4A7C15ull;
static uint64_t rnd64(void) { return test_rng64(&rng_state); }

/* A random value with |v| < 2^bits, either sign. */
static int64_t rnd_signed(unsigned bits)
{
    uint64_t m = bits >= 63 ? UINT64_MAX >> 1 : ((uint64_t)1 << bits) - 1;
    int64_t v = (int64_t)(rnd64() & m);
    return (rnd64() & 1) ? -v : v;
}

/* Reference 1: integer floor division by C's truncating division plus a
 * correction, and rounding by comparing twice the remainder with the divisor. */
static int64_t ref_shr_int(int64_t v, unsigned s, fx_round_t r)
{
    i128 d = (i128)1 << s;
    i128 q = (i128)v / d, rem = (i128)v % d;
    if (rem < 0) {
        q -= 1;
        rem += d;
    }
    if (r == FX_TRUNC)
        return (int64_t)q;
    i128 twice = 2 * rem;
    if (twice > d)
        return (int64_t)(q + 1);
    if (twice < d)
        return (int64_t)q;
    if (r == FX_HALF_UP)
        return (int64_t)(q + 1);
    return (int64_t)((q % 2 != 0) ? q + 1 : q);
}

/* Reference 2: v / 2^s is exact in long double (64-bit significand, |v| < 2^62),
 * and so is x + 1/2; floorl / rintl (ties to even in the default mode) do the rest. */
static int64_t ref_shr_ld(int64_t v, unsigned s, fx_round_t r)
{
    long double x = ldexpl((long double)v, -(int)s);
    switch (r) {
    case FX_TRUNC: return (int64_t)floorl(x);
    case FX_HALF_UP: return (int64_t)floorl(x + 0.5L);
    default: return (int64_t)rintl(x);
    }
}

static void check_shr(int64_t v, unsigned s)
{
    for (int r = FX_TRUNC; r <= FX_HALF_EVEN; r++) {
        int64_t a = fx_shr(v, s, (fx_round_t)r), b = ref_shr_int(v, s, (fx_round_t)r);
        if (a != b)
            fail_msg("fx_shr(%lld, %u, %d) = %lld, int reference %lld", (long long)v, s, r, (long long)a,
                     (long long)b);
        if (LDBL_MANT_DIG >= 64) {
            int64_t c = ref_shr_ld(v, s, (fx_round_t)r);
            if (a != c)
                fail_msg("fx_shr(%lld, %u, %d) = %lld, long double reference %lld", (long long)v, s, r,
                         (long long)a, (long long)c);
        }
    }
}

static void test_shr_random(void **state)
{
    (void)state;
    for (unsigned s = 0; s <= 40; s++) {
        for (int n = 0; n < 3000; n++) {
            check_shr(rnd_signed(1 + (unsigned)(rnd64() % 61)), s);
            /* exact ties and their neighbours: k * 2^s + 2^(s-1) + {-1, 0, 1} */
            if (s > 0) {
                int64_t k = rnd_signed(60 - s);
                int64_t tie = k * ((int64_t)1 << s) + ((int64_t)1 << (s - 1));
                check_shr(tie - 1, s);
                check_shr(tie, s);
                check_shr(tie + 1, s);
            }
        }
    }
}

static void test_shr_known(void **state)
{
    (void)state;
    /* hand-checked values: -5/4 = -1.25, -6/4 = -1.5, -2/4 = -0.5, 6/4 = 1.5, 10/4 = 2.5 */
    assert_int_equal(fx_shr(-5, 2, FX_TRUNC), -2);
    assert_int_equal(fx_shr(-5, 2, FX_HALF_UP), -1);
    assert_int_equal(fx_shr(-5, 2, FX_HALF_EVEN), -1);
    assert_int_equal(fx_shr(-6, 2, FX_TRUNC), -2);
    assert_int_equal(fx_shr(-6, 2, FX_HALF_UP), -1);
    assert_int_equal(fx_shr(-6, 2, FX_HALF_EVEN), -2);
    assert_int_equal(fx_shr(-2, 2, FX_HALF_UP), 0);
    assert_int_equal(fx_shr(-2, 2, FX_HALF_EVEN), 0);
    assert_int_equal(fx_shr(6, 2, FX_HALF_EVEN), 2);
    assert_int_equal(fx_shr(10, 2, FX_HALF_EVEN), 2);
    assert_int_equal(fx_shr(10, 2, FX_HALF_UP), 3);
    assert_int_equal(fx_shr(-1, 40, FX_TRUNC), -1);
    assert_int_equal(fx_shr(-1, 40, FX_HALF_UP), 0);
    for (int r = 0; r <= 2; r++) {
        assert_int_equal(fx_shr(-123456789, 0, (fx_round_t)r), -123456789);
        assert_int_equal(fx_shr(0, 17, (fx_round_t)r), 0);
    }
}

/* Independent wrap reference: reduce modulo 2^w into [lo, lo + 2^w). */
static int64_t ref_wrap(int64_t v, const fx_fmt_t *f)
{
    i128 span = (i128)1 << fx_width(f);
    i128 lo = f->is_signed ? -(span / 2) : 0;
    i128 t = ((i128)v - lo) % span;
    if (t < 0)
        t += span;
    return (int64_t)(t + lo);
}

static void test_fit_edges(void **state)
{
    (void)state;
    const fx_fmt_t fs = {3, 4, 1}, fu = {0, 8, 0}, fw = {15, 32, 0}, fws = {15, 32, 1};
    assert_int_equal(fx_width(&fs), 8);
    assert_int_equal(fx_min(&fs), -128);
    assert_int_equal(fx_max(&fs), 127);
    assert_int_equal(fx_min(&fu), 0);
    assert_int_equal(fx_max(&fu), 255);
    uint64_t ovf = 0;
    /* in range: unchanged, not counted */
    assert_int_equal(fx_fit(-128, &fs, FX_SATURATE, &ovf), -128);
    assert_int_equal(fx_fit(127, &fs, FX_WRAP, &ovf), 127);
    assert_int_equal(fx_fit(0, &fu, FX_WRAP, &ovf), 0);
    assert_int_equal(fx_fit(255, &fu, FX_SATURATE, &ovf), 255);
    assert_int_equal(ovf, 0);
    /* one past each end */
    assert_int_equal(fx_fit(128, &fs, FX_SATURATE, &ovf), 127);
    assert_int_equal(fx_fit(-129, &fs, FX_SATURATE, &ovf), -128);
    assert_int_equal(fx_fit(128, &fs, FX_WRAP, &ovf), -128);
    assert_int_equal(fx_fit(-129, &fs, FX_WRAP, &ovf), 127);
    assert_int_equal(fx_fit(256, &fu, FX_SATURATE, &ovf), 255);
    assert_int_equal(fx_fit(-1, &fu, FX_SATURATE, &ovf), 0);
    assert_int_equal(fx_fit(256, &fu, FX_WRAP, &ovf), 0);
    assert_int_equal(fx_fit(-1, &fu, FX_WRAP, &ovf), 255);
    assert_int_equal(ovf, 8);
    /* NULL counter is allowed */
    assert_int_equal(fx_fit(1000, &fs, FX_SATURATE, NULL), 127);
    /* the widest format */
    assert_int_equal(fx_width(&fws), FX_MAX_WIDTH);
    assert_int_equal(fx_fit(fx_max(&fws) + 1, &fws, FX_WRAP, &ovf), fx_min(&fws));
    assert_int_equal(fx_fit(fx_min(&fws) - 1, &fws, FX_WRAP, &ovf), fx_max(&fws));
    assert_int_equal(fx_fit(-1, &fw, FX_WRAP, &ovf), fx_max(&fw));
    assert_int_equal(ovf, 11);
    /* random values against the independent wrap and a plain clamp */
    const fx_fmt_t fmts[] = {fs, fu, fw, fws, {10, 8, 1}, {0, 24, 0}, {3, 20, 1}, {1, 0, 1}};
    for (size_t k = 0; k < sizeof fmts / sizeof fmts[0]; k++) {
        const fx_fmt_t *f = &fmts[k];
        for (int n = 0; n < 20000; n++) {
            int64_t v = rnd_signed((unsigned)(fx_width(f) + 2));
            int in = v >= fx_min(f) && v <= fx_max(f);
            uint64_t c = 0;
            int64_t sat = v < fx_min(f) ? fx_min(f) : v > fx_max(f) ? fx_max(f) : v;
            assert_int_equal(fx_fit(v, f, FX_SATURATE, &c), sat);
            assert_int_equal(fx_fit(v, f, FX_WRAP, &c), ref_wrap(v, f));
            assert_int_equal(c, in ? 0 : 2);
        }
    }
}

static void test_from_double(void **state)
{
    (void)state;
    const fx_fmt_t f0 = {15, 0, 1}, f8 = {15, 8, 1}, fu = {0, 24, 0};
    uint64_t ovf = 0;
    /* ties to even, both signs */
    assert_int_equal(fx_from_double(0.5, &f0, FX_SATURATE, &ovf), 0);
    assert_int_equal(fx_from_double(1.5, &f0, FX_SATURATE, &ovf), 2);
    assert_int_equal(fx_from_double(2.5, &f0, FX_SATURATE, &ovf), 2);
    assert_int_equal(fx_from_double(-0.5, &f0, FX_SATURATE, &ovf), 0);
    assert_int_equal(fx_from_double(-1.5, &f0, FX_SATURATE, &ovf), -2);
    assert_int_equal(fx_from_double(-2.5, &f0, FX_SATURATE, &ovf), -2);
    assert_int_equal(fx_from_double(2.5000001, &f0, FX_SATURATE, &ovf), 3);
    assert_int_equal(fx_from_double(1.0 / 512.0, &f8, FX_SATURATE, &ovf), 0);      /* 0.5 LSB */
    assert_int_equal(fx_from_double(3.0 / 512.0, &f8, FX_SATURATE, &ovf), 2);      /* 1.5 LSB */
    assert_int_equal(fx_from_double(-3.0 / 512.0, &f8, FX_SATURATE, &ovf), -2);
    assert_int_equal(fx_from_double(1.25, &f8, FX_SATURATE, &ovf), 320);
    assert_int_equal(ovf, 0);
    /* NaN: counted, 0 */
    assert_int_equal(fx_from_double(NAN, &f8, FX_SATURATE, &ovf), 0);
    assert_int_equal(fx_from_double(NAN, &f8, FX_WRAP, &ovf), 0);
    assert_int_equal(ovf, 2);
    /* just out of range: the policy of fx_fit */
    assert_int_equal(fx_from_double(32768.0, &f8, FX_SATURATE, &ovf), fx_max(&f8));
    assert_int_equal(fx_from_double(32768.0, &f8, FX_WRAP, &ovf), fx_min(&f8));
    assert_int_equal(fx_from_double(1.0, &fu, FX_SATURATE, &ovf), fx_max(&fu));
    assert_int_equal(fx_from_double(-1e-3, &fu, FX_SATURATE, &ovf), 0);
    assert_int_equal(ovf, 6);
    /* huge and infinite: counted; saturate to the end, wrap gives 0 */
    assert_int_equal(fx_from_double(1e300, &f8, FX_SATURATE, &ovf), fx_max(&f8));
    assert_int_equal(fx_from_double(-1e300, &f8, FX_SATURATE, &ovf), fx_min(&f8));
    assert_int_equal(fx_from_double(INFINITY, &f8, FX_SATURATE, &ovf), fx_max(&f8));
    assert_int_equal(fx_from_double(-INFINITY, &fu, FX_SATURATE, &ovf), 0);
    assert_int_equal(fx_from_double(1e300, &f8, FX_WRAP, &ovf), 0);
    assert_int_equal(ovf, 11);
    assert_true(fabs(fx_to_double(320, &f8) - 1.25) == 0.0);
    /* random in-range values: nearest, ties to even, against rint */
    for (int n = 0; n < 100000; n++) {
        double d = (double)rnd_signed(40) / 16777216.0; /* |d| < 2^16 */
        fx_t want = (fx_t)rint(ldexp(d, 8));
        if (want > fx_max(&f8) || want < fx_min(&f8))
            continue;
        uint64_t c = 0;
        assert_int_equal(fx_from_double(d, &f8, FX_SATURATE, &c), want);
        assert_int_equal(c, 0);
    }
}

/* The inline 64-bit divider against the 128-bit one: same rounded quotient
 * for random and edge numerators and divisors. */
static void test_div_round_fast(void **state)
{
    (void)state;
    static const int64_t edge[] = {0, 1, -1, 2, -2, 3, -3, 7, -7, INT64_MAX, -INT64_MAX, INT64_MAX - 1,
                                   (int64_t)1 << 62, -((int64_t)1 << 62), (int64_t)1 << 32, 1000000007};
    size_t ne = sizeof edge / sizeof edge[0];
    for (size_t a = 0; a < ne; a++)
        for (size_t b = 0; b < ne; b++) {
            if (edge[b] == 0)
                continue;
            assert_int_equal(fx_div_round(edge[a], edge[b]), fx_div_round_wide(edge[a], edge[b]));
        }
    assert_int_equal(fx_div_round(5, INT64_MIN), fx_div_round_wide(5, INT64_MIN));
    assert_int_equal(fx_div_round(INT64_MAX, INT64_MIN), fx_div_round_wide(INT64_MAX, INT64_MIN));
    assert_int_equal(fx_div_round(7, 2), 4);   /* ties away from zero */
    assert_int_equal(fx_div_round(-7, 2), -4);
    assert_int_equal(fx_div_round(7, -2), -4);
    assert_int_equal(fx_div_round(5, 3), 2);
    assert_int_equal(fx_div_round(-4, 3), -1);
    uint64_t x = 88172645463325252u;
    for (int k = 0; k < 200000; k++) {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        int64_t n = (int64_t)x >> (x & 63);
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        int64_t d = (int64_t)x >> (x & 63);
        if (d == 0 || n == INT64_MIN)
            continue;
        if (fx_div_round(n, d) != fx_div_round_wide(n, d))
            fail_msg("fx_div_round(%lld, %lld)", (long long)n, (long long)d);
    }
}

/* fx_muldiv_round against the product formed in 128 bits: products that fit
 * 64 bits, that do not, and a middle factor beyond 64 bits. */
static void test_muldiv_round(void **state)
{
    (void)state;
    int wide = 0, narrow = 0;
    for (int k = 0; k < 200000; k++) {
        int64_t a = rnd_signed(1 + (unsigned)(rnd64() % 40)), c = rnd_signed(1 + (unsigned)(rnd64() % 24));
        fx_i128 b = rnd_signed(1 + (unsigned)(rnd64() % 44));
        if (k % 16 == 0)
            b *= (fx_i128)1 << 24; /* past int64 now and then */
        int64_t d = rnd_signed(1 + (unsigned)(rnd64() % 62));
        if (d == 0)
            continue;
        fx_i128 n = (fx_i128)a * b * c;
        int fits = n >= -(fx_i128)INT64_MAX && n <= (fx_i128)INT64_MAX;
        wide += !fits;
        narrow += fits;
        if (fx_muldiv_round(a, b, c, d) != fx_div_round_wide(n, d))
            fail_msg("fx_muldiv_round(%lld, %lld, %lld, %lld)", (long long)a, (long long)b, (long long)c,
                     (long long)d);
    }
    assert_true(wide > 1000 && narrow > 1000);
    assert_int_equal(fx_muldiv_round(7, 1, 1, 2), 4); /* ties away from zero, as fx_div_round */
    assert_int_equal(fx_muldiv_round(-7, 1, 1, 2), -4);
    assert_int_equal(fx_muldiv_round(INT64_MAX, 2, 1, 2), INT64_MAX);
}

PL_TEST_MAIN(NULL, NULL, test_shr_known, test_shr_random, test_fit_edges, test_from_double, test_div_round_fast,
             test_muldiv_round)
