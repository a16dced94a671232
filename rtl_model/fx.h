/* fx.h - fixed-point formats, rounding and overflow for the hardware model.
 *
 * A value is carried as fx_t (int64_t) holding the raw two's-complement integer
 * v; its meaning is v / 2^frac_bits. A format is a small descriptor: integer
 * bits, fraction bits and a sign bit, total width 2..48 bits, so every sum of
 * two in-range values fits int64 without overflow.
 *
 * Rounding of a right shift by s (v / 2^s), the only division the subdivision
 * datapath has:
 *   FX_TRUNC      floor(v / 2^s): an arithmetic shift, dropping the bits
 *                 (towards -infinity for negative values, as two's-complement
 *                 hardware does);
 *   FX_HALF_UP    floor((v + 2^(s-1)) / 2^s): ties go towards +infinity;
 *   FX_HALF_EVEN  nearest, ties to the even result.
 * Overflow: a value outside the format's range is counted in the format's
 * counter and either saturated to the nearest end or wrapped modulo 2^width
 * (two's complement). Never undefined behaviour.
 */
#ifndef RTL_FX_H
#define RTL_FX_H

#include <stdint.h>

typedef int64_t fx_t;
__extension__ typedef __int128 fx_i128;

typedef enum fx_round { FX_TRUNC = 0, FX_HALF_UP = 1, FX_HALF_EVEN = 2 } fx_round_t;
typedef enum fx_overflow { FX_SATURATE = 0, FX_WRAP = 1 } fx_overflow_t;

#define FX_MAX_WIDTH 48

typedef struct fx_fmt {
    uint8_t int_bits;  /* integer bits, not counting the sign */
    uint8_t frac_bits; /* fraction bits */
    uint8_t is_signed; /* 1: two's complement with a sign bit */
} fx_fmt_t;

static inline int fx_width(const fx_fmt_t *f) { return f->int_bits + f->frac_bits + f->is_signed; }
static inline fx_t fx_one(const fx_fmt_t *f) { return (fx_t)1 << f->frac_bits; }
static inline fx_t fx_max(const fx_fmt_t *f) { return ((fx_t)1 << (f->int_bits + f->frac_bits)) - 1; }
static inline fx_t fx_min(const fx_fmt_t *f) { return f->is_signed ? -((fx_t)1 << (f->int_bits + f->frac_bits)) : 0; }

/* floor(v / 2^s), s in 0..62. Where the compiler shifts a negative value
 * arithmetically (GCC and Clang document it; checked here as a constant),
 * one shift; else without right-shifting a negative value (implementation-
 * defined in C): for v < 0, ~v = -v - 1 >= 0 and floor(v / d) =
 * -floor((-v - 1) / d) - 1 = ~(~v >> s). No overflow for any v. */
static inline fx_t fx_floor_shr(fx_t v, unsigned s)
{
    if (((fx_t)-1 >> 1) == (fx_t)-1 && ((fx_t)-5 >> 1) == (fx_t)-3)
        return v >> s;
    fx_t sm = -(fx_t)(v < 0); /* 0, or all ones for v < 0 (then v ^ sm = ~v) */
    return ((v ^ sm) >> s) ^ sm;
}

/* v / 2^s with the given rounding; s in 0..62. Exact for s == 0.
 * Inline: the subdivision datapath does six per curve split. */
static inline fx_t fx_shr(fx_t v, unsigned s, fx_round_t r)
{
    if (s == 0)
        return v;
    fx_t q = fx_floor_shr(v, s);
    if (r == FX_TRUNC)
        return q;
    /* Round up by one when the remainder v - q 2^s (v's low s bits) is
     * above half, or at half for FX_HALF_UP, or at half with q odd (ties to
     * even). Written without branches: the remainder is data, so branches
     * on it mispredict. The remainder's top bit (v's bit s - 1) says "at
     * least half"; its other bits, "above half" if any is set. */
    uint64_t uv = (uint64_t)v, half_bit = (uv >> (s - 1)) & 1u;
    uint64_t above = (uv & ((((uint64_t)1 << s) >> 1) - 1u)) != 0; /* bits below s - 1 */
    uint64_t tie_up = r == FX_HALF_UP ? 1u : ((uint64_t)q & 1u);
    return q + (fx_t)(half_bit & (above | tie_up));
}

/* fx_shr on an int32 value, the same rule and result (v / 2^s rounded by
 * r, s in 1..30): the subdivision datapath's narrow lanes (su.c), written
 * without branches so that the compiler can run several lanes at once. */
static inline int32_t fx_shr32(int32_t v, unsigned s, fx_round_t r)
{
    int32_t q;
    if (((int32_t)-1 >> 1) == (int32_t)-1 && ((int32_t)-5 >> 1) == (int32_t)-3) {
        q = v >> s;
    } else {
        int32_t sm = -(int32_t)(v < 0);
        q = ((v ^ sm) >> s) ^ sm;
    }
    if (r == FX_TRUNC)
        return q;
    uint32_t uv = (uint32_t)v, half_bit = (uv >> (s - 1)) & 1u;
    uint32_t above = (uv & ((((uint32_t)1 << s) >> 1) - 1u)) != 0;
    uint32_t tie_up = r == FX_HALF_UP ? 1u : ((uint32_t)q & 1u);
    return q + (int32_t)(half_bit & (above | tie_up));
}

/* n / d rounded to nearest, ties away from zero; a quotient beyond int64
 * saturates; 0 for d == 0 (never asked). The divider of SG's edge and ZB's
 * span set-up (fx.c). Inline: a numerator within int64 (nearly every call)
 * takes one 64-bit division, with the same quotient as the general path. */
fx_t fx_div_round_wide(fx_i128 n, fx_t d);
/* The same for |n64| <= INT64_MAX and d != 0: one 64-bit division. */
static inline fx_t fx_div_round64(int64_t n64, fx_t d)
{
    int neg = (n64 < 0) != (d < 0);
    uint64_t un = n64 < 0 ? (uint64_t)0 - (uint64_t)n64 : (uint64_t)n64;
    uint64_t ud = d < 0 ? (uint64_t)0 - (uint64_t)d : (uint64_t)d;
    uint64_t q = un / ud, r = un % ud; /* un < 2^63: q + 1 <= INT64_MAX */
    q += r >= ud - r;                  /* 2r >= |d|: a tie goes away from zero */
    return neg ? -(fx_t)q : (fx_t)q;
}
static inline fx_t fx_div_round(fx_i128 n, fx_t d)
{
    int64_t n64 = (int64_t)n; /* n itself when it fits int64: one compare */
    if ((fx_i128)n64 != n || n64 == INT64_MIN || d == 0)
        return fx_div_round_wide(n, d);
    return fx_div_round64(n64, d);
}

/* fx_div_round(a * b * c, d) for the set-ups' slopes and start values: the
 * product in 64 bits when b and it fit there (the same value, so the same
 * quotient), else in 128. */
static inline fx_t fx_muldiv_round(fx_t a, fx_i128 b, fx_t c, fx_t d)
{
    fx_t b64 = (fx_t)b, ab, abc;
    if ((fx_i128)b64 == b && !__builtin_mul_overflow(a, b64, &ab) && !__builtin_mul_overflow(ab, c, &abc))
        return fx_div_round(abc, d);
    return fx_div_round((fx_i128)a * b * c, d);
}

/* ceil(v / 2^f - 1/2): the first sample (line or pixel) whose centre is at or
 * beyond v, for a raw value v with f fraction bits. Evaluated at f + 1
 * fraction bits so f = 0 works too. */
static inline int64_t fx_ceil_centre(fx_t v, unsigned f)
{
    fx_t t = 2 * v - ((fx_t)1 << f);
    return -fx_shr(-t, f + 1, FX_TRUNC);
}

/* fx_fit of a value outside the format's range (fx.c). */
fx_t fx_fit_out(fx_t v, const fx_fmt_t *f, fx_overflow_t p, uint64_t *ovf);

/* Bring v into the format's range by the overflow policy; counts into *ovf
 * (may be NULL) when v was out of range. Inline: the in-range case (nearly
 * every call) is two compares. */
static inline fx_t fx_fit(fx_t v, const fx_fmt_t *f, fx_overflow_t p, uint64_t *ovf)
{
    if (v >= fx_min(f) && v <= fx_max(f))
        return v;
    return fx_fit_out(v, f, p, ovf);
}

/* Host-side quantisation: d * 2^frac_bits rounded to nearest, ties to even,
 * then fitted; a NaN counts as an overflow and becomes 0. */
fx_t fx_from_double(double d, const fx_fmt_t *f, fx_overflow_t p, uint64_t *ovf);
double fx_to_double(fx_t v, const fx_fmt_t *f);

#endif
