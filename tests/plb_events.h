/* plb_events.h - an FNV-1a hash over the calls a board (firmware/core/plb.h)
 * makes on its display, each call and its arguments: two displays that saw
 * the same calls hold the same hash. The test displays of test_board.c and
 * fuzz/fuzz_board.c keep it; each checks the calls in its own way. */
#ifndef PL_TESTS_PLB_EVENTS_H
#define PL_TESTS_PLB_EVENTS_H

#include <stddef.h>
#include <stdint.h>

/* *h folded with the n bytes at p. */
static inline void plbev_hash(uint32_t *h, const void *p, size_t n)
{
    const uint8_t *b = p;
    for (size_t i = 0; i < n; i++)
        *h = (*h ^ b[i]) * 16777619u;
}

/* The display calls, one each: the call's tag (1..4) and its arguments;
 * plbev_pixels also the n pixels of bpp bytes at px. */
static inline void plbev_begin(uint32_t *h, uint16_t w, uint16_t height, uint8_t format, uint32_t bg)
{
    uint32_t ev[5] = {1, w, height, format, bg};
    plbev_hash(h, ev, sizeof ev);
}

static inline void plbev_pixels(uint32_t *h, uint16_t x, uint16_t y, const uint8_t *px, uint16_t n, unsigned bpp)
{
    uint32_t ev[4] = {2, x, y, n};
    plbev_hash(h, ev, sizeof ev);
    plbev_hash(h, px, (size_t)n * bpp);
}

static inline void plbev_line_end(uint32_t *h, uint16_t y)
{
    uint32_t ev[2] = {3, y};
    plbev_hash(h, ev, sizeof ev);
}

static inline void plbev_end(uint32_t *h, int ok, uint32_t crc)
{
    uint32_t ev[3] = {4, (uint32_t)ok, crc};
    plbev_hash(h, ev, sizeof ev);
}

#endif
