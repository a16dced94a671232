/* testrng.h - the tests' random numbers: xorshift64* (Vigna), deterministic
 * and independent of the C library's rand(), so a failure reproduces. Each
 * test keeps its own state (and seed, which must not be 0). */
#ifndef PL_TESTS_TESTRNG_H
#define PL_TESTS_TESTRNG_H

#include <stdint.h>

static inline uint64_t test_rng64(uint64_t *state)
{
    uint64_t x = *state;
    x ^= x >> 12;
    x ^= x << 25;
    x ^= x >> 27;
    *state = x;
    return x * 0x2545F4914F6CDD1Dull;
}

/* Uniform in [0, 1) with 53 bits. */
static inline double test_rng_unit(uint64_t *state) { return (double)(test_rng64(state) >> 11) * 0x1p-53; }

#endif
