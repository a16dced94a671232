/* blockbench.h - what the block test benches (test_sg, test_zb, test_lo,
 * test_aa, test_vis) share: a configuration with only the design's default
 * formats set (rtl_config.c's defaults are not linked into a block bench: it
 * sets what its block reads), the bus they use, and hand-made spans in the
 * formats ZB reads: x at G = 24 fraction bits (xy's 8 plus sg.frac_bits 16),
 * z at 40, a at 28. */
#ifndef PL_TESTS_BLOCKBENCH_H
#define PL_TESTS_BLOCKBENCH_H

#include <math.h>
#include <string.h>

#include "rtl.h"

/* w x h with the default xy, z, w and a formats; everything else 0. */
static inline rtl_config_t blockbench_cfg(int w, int h)
{
    rtl_config_t c;
    memset(&c, 0, sizeof c);
    c.width = w;
    c.height = h;
    c.xy = (fx_fmt_t){15, 8, 1};
    c.z = (fx_fmt_t){0, 24, 0};
    c.w = (fx_fmt_t){3, 20, 1};
    c.a = (fx_fmt_t){1, 12, 0};
    return c;
}

/* The bus of the benches with a real LO: 8 bytes, latency 20, bursts of 8. */
static inline void blockbench_bus(rtl_config_t *c)
{
    c->mem_bus_bytes = 8;
    c->mem_latency = 20;
    c->mem_burst = 8;
}

/* A span item of line y from xl to xr (pixels, or samples with AA), depth
 * and alpha interpolated from left to right. */
static inline rtl_span_t blockbench_span(int32_t y, double xl, double xr, double zl, double zr, double al, double ar)
{
    rtl_span_t s;
    memset(&s, 0, sizeof s);
    s.kind = K_ITEM;
    s.y = y;
    s.xl = (fx_t)llround(ldexp(xl, 24));
    s.xr = (fx_t)llround(ldexp(xr, 24));
    s.zl = (fx_t)llround(ldexp(zl, 40));
    s.zr = (fx_t)llround(ldexp(zr, 40));
    s.al = (fx_t)llround(ldexp(al, 28));
    s.ar = (fx_t)llround(ldexp(ar, 28));
    return s;
}

#endif
