/* test_sg.c - span generator: edge set-up and crossings against hand-computed
 * and double-precision values, the edge cover and its clamp, winding, and a
 * cycle-level bench with real FIFOs (order, back-pressure, overflow, exact
 * cycle counts). */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "pl_test.h"
#include "blockbench.h"
#include "fifo.h"
#include "rtl.h"
#include "sg.h"

#define W 64
#define H 32

/* The documented defaults (rtl_config.c is not linked into this bench). */
static rtl_config_t cfg_make(void)
{
    rtl_config_t c = blockbench_cfg(W, H);
    c.sg_max_active = 16;
    c.sg_setup_cycles = 2;
    c.sg_frac_bits = 16;
    c.zb_pixels_per_clock = 1;
    c.zb_setup_cycles = 2;
    return c;
}

static fx_t XY(const rtl_config_t *c, double v) { return fx_from_double(v, &c->xy, FX_SATURATE, NULL); }

/* A quad from four corners (in edge order) with its boundary curves straight:
 * interior control points at 1/3 and 2/3 along each edge. */
static rtl_quad_t quad4(const rtl_config_t *c, const double x[4], const double y[4], int32_t line)
{
    rtl_quad_t q;
    memset(&q, 0, sizeof q);
    q.kind = K_ITEM;
    q.line = line;
    for (int k = 0; k < 4; k++) {
        q.x[k] = XY(c, x[k]);
        q.y[k] = XY(c, y[k]);
        q.z[k] = fx_from_double(0.25 + 0.125 * k, &c->z, FX_SATURATE, NULL);
        q.a[k] = fx_from_double(0.5 + 0.125 * k, &c->a, FX_SATURATE, NULL);
    }
    for (int k = 0; k < 4; k++) {
        int b = (k + 1) & 3;
        for (int p = 0; p < 2; p++) {
            double t = (p + 1) / 3.0;
            q.ex[k][p] = XY(c, x[k] + (x[b] - x[k]) * t);
            q.ey[k][p] = XY(c, y[k] + (y[b] - y[k]) * t);
        }
    }
    return q;
}

static rtl_quad_t square(const rtl_config_t *c, int32_t line)
{
    const double x[4] = {10.25, 20.75, 20.75, 10.25}, y[4] = {5.5, 5.5, 9.5, 9.5};
    return quad4(c, x, y, line);
}

static void test_div(void **state)
{
    (void)state;
    assert_int_equal(sg_div(7, 2), 4);
    assert_int_equal(sg_div(-7, 2), -4);
    assert_int_equal(sg_div(7, -2), -4);
    assert_int_equal(sg_div(-7, -2), 4);
    assert_int_equal(sg_div(5, 2), 3);
    assert_int_equal(sg_div(-5, 2), -3);
    assert_int_equal(sg_div(1, 3), 0);
    assert_int_equal(sg_div(2, 3), 1);
    assert_int_equal(sg_div(-2, 3), -1);
    assert_int_equal(sg_div(0, -5), 0);
    assert_int_equal(sg_div((sg_i128)1 << 100, 1), INT64_MAX);
    assert_int_equal(sg_div(-((sg_i128)1 << 100), 1), INT64_MIN);
    assert_int_equal(sg_div((sg_i128)INT64_MAX * 4 + 2, 4), INT64_MAX); /* 2^63 - 0.5 rounds up: saturates */
}

/* (10.25, 5.5)-(20.75, 9.5), F = 8, E = 16: centres 5.5 .. 8.5 are in
 * [5.5, 9.5), so lines 5..8; the left and right edges are vertical. */
static void test_square(void **state)
{
    (void)state;
    rtl_config_t c = cfg_make();
    rtl_quad_t q = square(&c, 0);
    sg_entry_t e;
    sg_setup(&c, &q, &e);
    const fx_t G = (fx_t)1 << 24; /* one pixel at F + E fraction bits */
    /* Edges 0 and 2 are horizontal: dropped. */
    assert_true(e.e[0].j1 < e.e[0].j0);
    assert_true(e.e[2].j1 < e.e[2].j0);
    /* Edge 1 runs down the right side, edge 3 up the left. */
    assert_int_equal(e.e[1].j0, 5);
    assert_int_equal(e.e[1].j1, 8);
    assert_int_equal(e.e[1].wind, 1);
    assert_int_equal(e.e[1].x, 20 * G + 3 * G / 4);
    assert_int_equal(e.e[1].dx, 0);
    assert_int_equal(e.e[3].j0, 5);
    assert_int_equal(e.e[3].j1, 8);
    assert_int_equal(e.e[3].wind, -1);
    assert_int_equal(e.e[3].x, 10 * G + G / 4);
    assert_int_equal(e.e[1].cover, 0);
    assert_int_equal(e.e[3].cover, 0);
    assert_int_equal(e.jlast, 8);
    /* z along edge 1: corner 1 (z = 0.375) at y = 5.5 to corner 2 (0.5) at
     * 9.5: z(5.5) = 0.375 exactly, dz = 0.125 / 4 per line (cfg.z + E bits). */
    const fx_t Z = (fx_t)1 << 40;
    assert_int_equal(e.e[1].z, 3 * Z / 8);
    assert_int_equal(e.e[1].dz, Z / 32);
    /* Edge 3 runs up: its top is corner 0 (z 0.25, a 0.5), bottom corner 3. */
    assert_int_equal(e.e[3].z, Z / 4);
    assert_int_equal(e.e[3].dz, 3 * Z / 32);
    const fx_t A = (fx_t)1 << 28;
    assert_int_equal(e.e[3].a, A / 2);
    assert_int_equal(e.e[3].da, (3 * A / 8) / 4);

    rtl_span_t s[4];
    assert_int_equal(sg_spans(&c, &e, 4, s), 0);
    assert_int_equal(sg_spans(&c, &e, 9, s), 0);
    for (int32_t j = 5; j <= 8; j++) {
        assert_int_equal(sg_spans(&c, &e, j, s), 1);
        assert_int_equal(s[0].kind, K_ITEM);
        assert_int_equal(s[0].y, j);
        assert_int_equal(s[0].xl, 10 * G + G / 4);
        assert_int_equal(s[0].xr, 20 * G + 3 * G / 4);
        assert_int_equal(s[0].zl, Z / 4);
        assert_int_equal(s[0].zr, 3 * Z / 8);
    }

    /* Made on line 7: the edges start there. */
    q = square(&c, 7);
    sg_setup(&c, &q, &e);
    assert_int_equal(e.e[1].j0, 7);
    assert_int_equal(e.e[3].j0, 7);
    assert_int_equal(e.e[1].z, 3 * Z / 8 + 2 * (Z / 32));
    /* One LSB below 5.5 the top line is still 5; one above, it is 6. */
    q = square(&c, 0);
    q.y[0] = q.y[1] = XY(&c, 5.5) - 1;
    sg_setup(&c, &q, &e);
    assert_int_equal(e.e[1].j0, 5);
    q.y[0] = q.y[1] = XY(&c, 5.5) + 1;
    sg_setup(&c, &q, &e);
    assert_int_equal(e.e[1].j0, 6);
    /* A bottom one LSB past 9.5 reaches line 9; exactly 9.5 does not. */
    q = square(&c, 0);
    q.y[2] = q.y[3] = XY(&c, 9.5) + 1;
    sg_setup(&c, &q, &e);
    assert_int_equal(e.e[1].j1, 9);
    /* Clipped at the frame bottom. */
    q.y[2] = q.y[3] = XY(&c, 100.0);
    sg_setup(&c, &q, &e);
    assert_int_equal(e.e[1].j1, H - 1);
    assert_int_equal(e.jlast, H - 1);
    /* A sliver between two centres crosses nothing. */
    q = square(&c, 0);
    q.y[0] = q.y[1] = XY(&c, 5.6);
    q.y[2] = q.y[3] = XY(&c, 6.4);
    sg_setup(&c, &q, &e);
    for (int k = 0; k < 4; k++)
        assert_true(e.e[k].j1 < e.e[k].j0);
    assert_int_equal(e.jlast, -1);
}

/* Step an entry's edges as SG does after line j. */
static void step_entry(sg_entry_t *e, int32_t j)
{
    for (int k = 0; k < 4; k++) {
        sg_edge_t *d = &e->e[k];
        if (j < d->j0 || j > d->j1)
            continue;
        d->x += d->dx;
        d->z += d->dz;
        d->a += d->da;
    }
}

/* Slanted quad: every edge's stepped crossing against a double-precision
 * evaluation of the same (quantised) corners. The slope and the value at j0
 * are each rounded to nearest (<= 1/2 LSB of F + E bits), so after k steps the
 * error is at most (k + 1) / 2 LSB; far below one cfg.xy LSB (2^E of them). */
static void test_slanted(void **state)
{
    (void)state;
    rtl_config_t c = cfg_make();
    const double x[4] = {10.3, 30.1, 25.6, 5.2}, y[4] = {2.7, 6.2, 20.9, 15.4};
    rtl_quad_t q = quad4(&c, x, y, 0);
    sg_entry_t e;
    sg_setup(&c, &q, &e);
    const double scale = ldexp(1.0, 24), zscale = ldexp(1.0, 40);
    int lines = 0;
    for (int k = 0; k < 4; k++) {
        int b = (k + 1) & 3;
        int t = q.y[k] < q.y[b] ? k : b, u = t == k ? b : k;
        double xt = fx_to_double(q.x[t], &c.xy), yt = fx_to_double(q.y[t], &c.xy);
        double xu = fx_to_double(q.x[u], &c.xy), yu = fx_to_double(q.y[u], &c.xy);
        double zt = fx_to_double(q.z[t], &c.z), zu = fx_to_double(q.z[u], &c.z);
        assert_int_equal(e.e[k].j0, (int32_t)ceil(yt - 0.5));
        assert_int_equal(e.e[k].j1, (int32_t)ceil(yu - 0.5) - 1);
        assert_int_equal(e.e[k].wind, t == k ? 1 : -1);
        sg_edge_t d = e.e[k];
        for (int32_t j = d.j0; j <= d.j1; j++) {
            double yc = j + 0.5;
            double xd = xt + (yc - yt) * (xu - xt) / (yu - yt);
            double zd = zt + (yc - yt) * (zu - zt) / (yu - yt);
            double bound = 0.5 * (j - d.j0 + 1) + 1e-6;
            assert_true(fabs((double)d.x - xd * scale) <= bound);
            assert_true(fabs((double)d.x - xd * scale) <= ldexp(1.0, 16));
            assert_true(fabs((double)d.z - zd * zscale) <= bound + 1e-3);
            d.x += d.dx;
            d.z += d.dz;
            lines++;
        }
    }
    assert_true(lines > 30);
    /* The spans: one per line, between the left and right crossings. */
    rtl_span_t s[4];
    for (int32_t j = 3; j <= 20; j++) {
        assert_int_equal(sg_spans(&c, &e, j, s), 1);
        assert_true(s[0].xl < s[0].xr);
        step_entry(&e, j);
    }
    assert_int_equal(sg_spans(&c, &e, 21, s), 0);
}

/* Edge cover on the square's right edge (out = +1: away from the centroid).
 * Bowed out by 0.4 px: the crossings move right by the quantised offset, which
 * the clamp (the curve's control-point x range) does not cut. */
static void test_cover(void **state)
{
    (void)state;
    rtl_config_t c = cfg_make();
    rtl_quad_t q = square(&c, 0);
    q.ex[1][0] = q.ex[1][1] = XY(&c, 20.75 + 0.4);
    sg_entry_t e;
    sg_setup(&c, &q, &e);
    fx_t bow = (XY(&c, 21.15) - XY(&c, 20.75)) << 16;
    assert_int_equal(bow, 102 << 16);
    assert_int_equal(e.e[1].cover, bow);
    assert_int_equal(e.e[1].cx0, XY(&c, 20.75) << 16);
    assert_int_equal(e.e[1].cx1, XY(&c, 21.15) << 16);
    rtl_span_t s[4];
    for (int32_t j = 5; j <= 8; j++) {
        assert_int_equal(sg_spans(&c, &e, j, s), 1);
        assert_int_equal(s[0].xl, XY(&c, 10.25) << 16);
        assert_int_equal(s[0].xr, (XY(&c, 20.75) << 16) + bow);
    }
    /* Only one control point out (by 0.4), the other on the chord: the larger
     * offset counts. The left edge bowed out moves left (out = -1). */
    q = square(&c, 0);
    q.ex[1][1] = XY(&c, 21.15);
    q.ex[3][0] = XY(&c, 10.25 - 0.4);
    sg_setup(&c, &q, &e);
    fx_t bowl = (XY(&c, 10.25) - XY(&c, 9.85)) << 16;
    assert_int_equal(e.e[1].cover, bow);
    assert_int_equal(e.e[3].cover, -bowl);
    assert_int_equal(sg_spans(&c, &e, 6, s), 1);
    assert_int_equal(s[0].xl, XY(&c, 9.85) << 16);
    assert_int_equal(s[0].xr, XY(&c, 21.15) << 16);
    /* Bowed inward: no move. */
    q = square(&c, 0);
    q.ex[1][0] = q.ex[1][1] = XY(&c, 20.75 - 0.4);
    q.ex[3][0] = q.ex[3][1] = XY(&c, 10.25 + 0.4);
    sg_setup(&c, &q, &e);
    assert_int_equal(e.e[1].cover, 0);
    assert_int_equal(e.e[3].cover, 0);
    assert_int_equal(sg_spans(&c, &e, 6, s), 1);
    assert_int_equal(s[0].xl, XY(&c, 10.25) << 16);
    assert_int_equal(s[0].xr, XY(&c, 20.75) << 16);

    /* A slanted edge: the control points sit 0.4 px out along the normal and
     * far along the edge, so the horizontal offset h (sg.h) exceeds the curve's
     * x range at the lower lines; there the crossing is clamped to cx1. */
    const double x[4] = {10.0, 20.0, 24.0, 6.0}, y[4] = {4.0, 4.0, 12.0, 12.0};
    q = quad4(&c, x, y, 0);
    /* Edge 1 from (20,4) to (24,12); unit normal out (8, -4)/sqrt(80). */
    double nx = 8.0 / sqrt(80.0), ny = -4.0 / sqrt(80.0);
    double p0x = 20.0 + 4.0 / 3 + 0.4 * nx, p0y = 4.0 + 8.0 / 3 + 0.4 * ny;
    double p1x = 20.0 + 8.0 / 3 + 0.4 * nx, p1y = 4.0 + 16.0 / 3 + 0.4 * ny;
    q.ex[1][0] = XY(&c, p0x), q.ey[1][0] = XY(&c, p0y);
    q.ex[1][1] = XY(&c, p1x), q.ey[1][1] = XY(&c, p1y);
    sg_setup(&c, &q, &e);
    /* Expected horizontal offset from the quantised points, in pixels. */
    double xa = fx_to_double(q.x[1], &c.xy), ya = fx_to_double(q.y[1], &c.xy);
    double xb = fx_to_double(q.x[2], &c.xy), yb = fx_to_double(q.y[2], &c.xy);
    double h = 0.0;
    for (int p = 0; p < 2; p++) {
        double px = fx_to_double(q.ex[1][p], &c.xy), py = fx_to_double(q.ey[1][p], &c.xy);
        h = fmax(h, (px - xa) - (py - ya) * (xb - xa) / (yb - ya));
    }
    assert_true(h > 0.4 && h < 0.5); /* 0.4 / cos of the edge's tilt: 0.447 */
    assert_true(fabs((double)e.e[1].cover - h * ldexp(1.0, 24)) <= 0.5 + 1e-6); /* F + E bits */
    fx_t cx1 = q.ex[1][1] > q.x[2] ? q.ex[1][1] : q.x[2];
    assert_int_equal(e.e[1].cx1, cx1 << 16);
    int clamped = 0, moved = 0;
    for (int32_t j = 4; j <= 11; j++) {
        assert_int_equal(sg_spans(&c, &e, j, s), 1);
        fx_t want = e.e[1].x + e.e[1].cover;
        if (want > e.e[1].cx1) {
            want = e.e[1].cx1;
            clamped++;
        } else {
            moved++;
        }
        assert_int_equal(s[0].xr, want);
        step_entry(&e, j);
    }
    assert_true(clamped > 0 && moved > 0);
}

/* sg_spans of e on line j: exactly the spans [xl0, xr0) and [xl1, xr1). */
static void expect_two_spans(const rtl_config_t *c, const sg_entry_t *e, int32_t j, fx_t xl0, fx_t xr0, fx_t xl1,
                             fx_t xr1)
{
    rtl_span_t s[4];
    int n = sg_spans(c, e, j, s);
    if (n != 2)
        fail_msg("line %d: %d spans, want 2", (int)j, n);
    if (s[0].xl != xl0 || s[0].xr != xr0 || s[1].xl != xl1 || s[1].xr != xr1)
        fail_msg("line %d: spans [%lld, %lld) [%lld, %lld), want [%lld, %lld) [%lld, %lld)", (int)j,
                 (long long)s[0].xl, (long long)s[0].xr, (long long)s[1].xl, (long long)s[1].xr, (long long)xl0,
                 (long long)xr0, (long long)xl1, (long long)xr1);
}

/* A twisted quad (bow-tie): corners (10,2) (20,12) (20,2) (10,12). The
 * diagonals cross at the centroid (15,7), so their cover direction is 0; the
 * nonzero rule fills both lobes. */
static void test_bowtie(void **state)
{
    (void)state;
    rtl_config_t c = cfg_make();
    const double x[4] = {10, 20, 20, 10}, y[4] = {2, 12, 2, 12};
    const fx_t G = (fx_t)1 << 24;
    rtl_span_t s[4];
    sg_entry_t e;
    rtl_quad_t q = quad4(&c, x, y, 4);
    sg_setup(&c, &q, &e);
    for (int k = 0; k < 4; k++)
        assert_int_equal(e.e[k].cover, 0);
    /* Line 4 (y = 4.5): crossings 10 (-1), 12.5 (+1), 17.5 (+1), 20 (-1). */
    expect_two_spans(&c, &e, 4, 10 * G, 12 * G + G / 2, 17 * G + G / 2, 20 * G);
    /* Line 7 (y = 7.5), just past the crossing point: 10, 14.5, 15.5, 20. */
    q = quad4(&c, x, y, 7);
    sg_setup(&c, &q, &e);
    expect_two_spans(&c, &e, 7, 10 * G, 14 * G + G / 2, 15 * G + G / 2, 20 * G);
    /* Stepped from line 4 to 7, the same spans. */
    q = quad4(&c, x, y, 4);
    sg_setup(&c, &q, &e);
    for (int32_t j = 4; j < 7; j++)
        step_entry(&e, j);
    assert_int_equal(sg_spans(&c, &e, 7, s), 2);
    assert_int_equal(s[0].xr, 14 * G + G / 2);
    assert_int_equal(s[1].xl, 15 * G + G / 2);
    /* Reversed orientation: windings flip, the fill is the same. */
    const double xr[4] = {10, 20, 20, 10}, yr[4] = {12, 2, 12, 2};
    q = quad4(&c, xr, yr, 4);
    sg_setup(&c, &q, &e);
    assert_int_equal(sg_spans(&c, &e, 4, s), 2);
    assert_int_equal(s[0].xr, 12 * G + G / 2);
    assert_int_equal(s[1].xl, 17 * G + G / 2);
}

/* The nonzero rule itself, on a crafted entry: crossings with windings
 * +1 +1 -1 -1 (a cover can reorder a quad's crossings like this) fill all of
 * [10, 16) as three spans; an even-odd rule would leave [12, 14) open. Equal
 * crossings give no empty span. */
static void test_nonzero(void **state)
{
    (void)state;
    rtl_config_t c = cfg_make();
    const fx_t G = (fx_t)1 << 24;
    sg_entry_t e;
    memset(&e, 0, sizeof e);
    /* Edge order is not x order: the sort matters. */
    const int wind[4] = {-1, 1, -1, 1};
    const fx_t xs[4] = {14 * G, 10 * G, 16 * G, 12 * G};
    for (int k = 0; k < 4; k++) {
        e.e[k].j0 = 3;
        e.e[k].j1 = 3;
        e.e[k].x = xs[k];
        e.e[k].z = k;
        e.e[k].cx0 = 0;
        e.e[k].cx1 = 100 * G;
        e.e[k].wind = (int8_t)wind[k];
    }
    e.jlast = 3;
    rtl_span_t s[4];
    assert_int_equal(sg_spans(&c, &e, 3, s), 3);
    assert_int_equal(s[0].xl, 10 * G);
    assert_int_equal(s[0].xr, 12 * G);
    assert_int_equal(s[1].xl, 12 * G);
    assert_int_equal(s[1].xr, 14 * G);
    assert_int_equal(s[2].xl, 14 * G);
    assert_int_equal(s[2].xr, 16 * G);
    assert_int_equal(s[0].zl, 1); /* z of the crossing edges */
    assert_int_equal(s[0].zr, 3);
    assert_int_equal(s[2].zl, 0);
    assert_int_equal(s[2].zr, 2);
    /* The clamp applies to each crossing: cx1 of edge 2 cuts it to 15. */
    e.e[2].cx1 = 15 * G;
    assert_int_equal(sg_spans(&c, &e, 3, s), 3);
    assert_int_equal(s[2].xr, 15 * G);
    /* Two crossings at the same x: no zero-width span. */
    e.e[2].cx1 = 100 * G;
    e.e[0].x = 12 * G;
    assert_int_equal(sg_spans(&c, &e, 3, s), 2);
    assert_int_equal(s[0].xr, 12 * G);
    assert_int_equal(s[1].xl, 12 * G);
    assert_int_equal(s[1].xr, 16 * G);
    /* Ties keep edge order (stable sort): edge 0 (-1) closes the first span,
     * edge 3 (+1, z 3) opens the second. */
    assert_int_equal(s[0].zr, 0);
    assert_int_equal(s[1].zl, 3);
    /* Off the edges' lines: nothing. */
    assert_int_equal(sg_spans(&c, &e, 4, s), 0);
}

static void test_init(void **state)
{
    (void)state;
    rtl_config_t c = cfg_make();
    sg_t g;
    fifo_t in, out;
    rtl_quad_t ib[2];
    rtl_span_t ob[2];
    sg_entry_t tab[16];
    fifo_init(&in, "in", ib, sizeof ib[0], 2);
    fifo_init(&out, "out", ob, sizeof ob[0], 2);
    assert_int_equal(sg_init(&g, &c, &in, &out, tab), 0);
    rtl_config_t b;
    b = c, b.sg_max_active = 0;
    assert_int_equal(sg_init(&g, &b, &in, &out, tab), -1);
    b = c, b.sg_max_active = (1 << 20) + 1;
    assert_int_equal(sg_init(&g, &b, &in, &out, tab), -1);
    b = c, b.sg_setup_cycles = 0;
    assert_int_equal(sg_init(&g, &b, &in, &out, tab), -1);
    b = c, b.sg_setup_cycles = 101;
    assert_int_equal(sg_init(&g, &b, &in, &out, tab), -1);
    b = c, b.sg_frac_bits = -1;
    assert_int_equal(sg_init(&g, &b, &in, &out, tab), -1);
    b = c, b.sg_frac_bits = 25;
    assert_int_equal(sg_init(&g, &b, &in, &out, tab), -1);
    b = c, b.width = 0;
    assert_int_equal(sg_init(&g, &b, &in, &out, tab), -1);
    b = c, b.height = 16385;
    assert_int_equal(sg_init(&g, &b, &in, &out, tab), -1);
    b = c, b.xy = (fx_fmt_t){30, 17, 1}; /* 48 + 17 + 16 bits: a slope would not fit */
    assert_int_equal(sg_init(&g, &b, &in, &out, tab), -1);
    assert_int_equal(sg_init(&g, &c, NULL, &out, tab), -1);
    b = c, b.sg_max_active = 1, b.sg_setup_cycles = 100, b.sg_frac_bits = 24;
    assert_int_equal(sg_init(&g, &b, &in, &out, tab), 0);
}

/* ---- cycle-level bench ---- */

#define MAXLOG 512
#define MAXIN 64

typedef struct bench {
    rtl_config_t c;
    sg_t g;
    fifo_t in, out;
    rtl_quad_t ib[16];
    rtl_span_t ob[16];
    sg_entry_t tab[16];
    const rtl_quad_t *feed;
    int n_feed, i_feed;
    rtl_span_t log[MAXLOG];
    int n_log;
    uint64_t cycle;
} bench_t;

static void bench_init(bench_t *b, const rtl_config_t *c, uint32_t in_depth, uint32_t out_depth)
{
    memset(b, 0, sizeof *b);
    b->c = *c;
    fifo_init(&b->in, "su_sg", b->ib, sizeof b->ib[0], in_depth);
    fifo_init(&b->out, "sg_zb", b->ob, sizeof b->ob[0], out_depth);
    assert_int_equal(sg_init(&b->g, c, &b->in, &b->out, b->tab), 0);
}

/* One cycle, consumers first: drain `out` (when allowed), tick SG, feed `in`. */
static void bench_cycle(bench_t *b, int drain)
{
    if (drain && fifo_valid(&b->out)) {
        assert_true(b->n_log < MAXLOG);
        fifo_pop(&b->out, &b->log[b->n_log++]);
    }
    sg_tick(&b->g);
    if (b->i_feed < b->n_feed && fifo_ready(&b->in))
        fifo_push(&b->in, &b->feed[b->i_feed++]);
    fifo_sample(&b->in);
    fifo_sample(&b->out);
    b->cycle++;
    /* Invariants each cycle. */
    assert_true(b->g.n_active >= 0 && b->g.n_active <= b->c.sg_max_active);
    assert_true(b->out.count <= b->out.depth);
    const unit_stats_t *u = &b->g.st.u;
    assert_int_equal(u->busy + u->stall_in + u->stall_out + u->idle, b->cycle);
}

static int bench_done(const bench_t *b)
{
    return b->i_feed == b->n_feed && !fifo_valid(&b->in) && !fifo_valid(&b->out) && b->g.phase == SG_P_IDLE;
}

/* The reference: the same stream worked without timing, from sg_setup and
 * sg_spans; returns the busy cycles the contract gives (4S per quad, and per
 * EOL the sum of max(1, n) over the active entries, plus 1). */
static uint64_t reference(const rtl_config_t *c, const rtl_quad_t *feed, int n, rtl_span_t *log, int *n_log,
                          uint64_t *overflow)
{
    sg_entry_t tab[16];
    int na = 0;
    uint64_t busy = 0;
    *n_log = 0;
    *overflow = 0;
    for (int i = 0; i < n; i++) {
        if (feed[i].kind == K_ITEM) {
            busy += 4u * (uint64_t)c->sg_setup_cycles;
            if (na < c->sg_max_active)
                sg_setup(c, &feed[i], &tab[na++]);
            else
                (*overflow)++;
            continue;
        }
        int32_t j = feed[i].line;
        int w = 0;
        for (int k = 0; k < na; k++) {
            rtl_span_t s[4];
            int ns = sg_spans(c, &tab[k], j, s);
            for (int m = 0; m < ns; m++)
                log[(*n_log)++] = s[m];
            busy += (uint64_t)(ns > 0 ? ns : 1);
            step_entry(&tab[k], j);
            if (tab[k].jlast > j)
                tab[w++] = tab[k];
        }
        na = w;
        rtl_span_t eol;
        memset(&eol, 0, sizeof eol);
        eol.kind = K_EOL;
        eol.y = j;
        log[(*n_log)++] = eol;
        busy += 1;
    }
    return busy;
}

static void assert_same_log(const rtl_span_t *a, int na, const rtl_span_t *b, int nb)
{
    assert_int_equal(na, nb);
    for (int i = 0; i < na; i++) {
        assert_int_equal(a[i].kind, b[i].kind);
        assert_int_equal(a[i].y, b[i].y);
        if (a[i].kind == K_EOL)
            continue;
        assert_int_equal(a[i].xl, b[i].xl);
        assert_int_equal(a[i].xr, b[i].xr);
        assert_int_equal(a[i].zl, b[i].zl);
        assert_int_equal(a[i].zr, b[i].zr);
        assert_int_equal(a[i].al, b[i].al);
        assert_int_equal(a[i].ar, b[i].ar);
    }
}

/* Quads made on line 2 and 5, EOLs for lines 2..24. */
static int make_stream(const rtl_config_t *c, rtl_quad_t *feed)
{
    int n = 0;
    const double sx[4] = {10.3, 30.1, 25.6, 5.2}, sy[4] = {2.7, 6.2, 20.9, 15.4};
    const double bx[4] = {10, 20, 20, 10}, by[4] = {2, 12, 2, 12};
    rtl_quad_t eol;
    memset(&eol, 0, sizeof eol);
    eol.kind = K_EOL;
    /* Table order: bow-tie, slanted, sliver, square, rectangle. Entries retire
     * from the middle (sliver on 5, square on 8, bow-tie on 11), so the
     * compaction must move the later ones up, in order. */
    feed[n++] = quad4(c, bx, by, 2);
    feed[n++] = quad4(c, sx, sy, 2);
    for (int32_t j = 2; j <= 24; j++) {
        if (j == 5) {
            const double tx[4] = {40, 50, 45, 40}, ty[4] = {5.2, 5.4, 5.45, 5.3}; /* between centres */
            feed[n++] = quad4(c, tx, ty, 5);
            feed[n++] = square(c, 5);
            const double rx[4] = {30, 38, 38, 30}, ry[4] = {5, 5, 14, 14};
            feed[n++] = quad4(c, rx, ry, 5);
        }
        eol.line = j;
        feed[n++] = eol;
    }
    return n;
}

static void run_stream(int hold_pattern, uint64_t *stall_out, rtl_span_t *log, int *n_log)
{
    rtl_config_t c = cfg_make();
    rtl_quad_t feed[MAXIN];
    int n = make_stream(&c, feed);
    static bench_t b;
    bench_init(&b, &c, 2, 2);
    b.feed = feed;
    b.n_feed = n;
    while (!bench_done(&b)) {
        int drain = 1;
        if (hold_pattern == 1)
            drain = (b.cycle / 5) % 3 == 0; /* hold `out` full 10 of every 15 cycles */
        else if (hold_pattern == 2)
            drain = b.cycle >= 40 && b.cycle % 2 == 0;
        bench_cycle(&b, drain);
        assert_true(b.cycle < 100000);
    }
    rtl_span_t ref[MAXLOG];
    int n_ref;
    uint64_t ovf;
    uint64_t busy = reference(&c, feed, n, ref, &n_ref, &ovf);
    assert_same_log(b.log, b.n_log, ref, n_ref);
    const sg_stats_t *st = &b.g.st;
    /* Back-pressure never changes the work: busy is the contract's count. */
    assert_int_equal(st->u.busy, busy);
    assert_int_equal(st->u.stall_in, 0);
    assert_int_equal(st->u.busy + st->u.stall_out + st->u.idle, b.cycle);
    assert_int_equal(st->quads_in, 5);
    assert_int_equal(st->eol, 23);
    assert_int_equal(st->overflow, 0);
    assert_int_equal(st->spans_out, (uint64_t)(n_ref - 23));
    /* slanted 4 edges, bow-tie 4, square and rectangle 2 each (2 horizontal);
     * the sliver none. */
    assert_int_equal(st->edges_setup, 12);
    assert_int_equal(st->retired, 5);
    assert_int_equal(b.g.n_active, 0);
    /* slanted: lines 2..20 (19); bow-tie 2..11 (10); square 5..8 (4); sliver 5
     * (1); rectangle 5..13 (9). */
    assert_int_equal(st->quad_lines, 19 + 10 + 4 + 1 + 9);
    assert_int_equal(st->max_active, 5);
    assert_int_equal(b.in.pushes, (uint64_t)n);
    assert_int_equal(b.out.pops, (uint64_t)n_ref);
    assert_true(b.in.max_occ <= 2 && b.out.max_occ <= 2);
    *stall_out = st->u.stall_out;
    memcpy(log, b.log, (size_t)b.n_log * sizeof *log);
    *n_log = b.n_log;
}

static void test_bench_stream(void **state)
{
    (void)state;
    static rtl_span_t l0[MAXLOG], l1[MAXLOG], l2[MAXLOG];
    int n0, n1, n2;
    uint64_t s0, s1, s2;
    run_stream(0, &s0, l0, &n0);
    run_stream(1, &s1, l1, &n1);
    run_stream(2, &s2, l2, &n2);
    /* Drained every cycle, a depth-2 FIFO never fills. */
    assert_int_equal(s0, 0);
    assert_true(s1 > 0);
    assert_true(s2 > 0);
    assert_same_log(l0, n0, l1, n1);
    assert_same_log(l0, n0, l2, n2);
}

/* Exact back-pressure: S = 1, one square (1 span on lines 5..8) and EOL 5..8
 * already queued; `out` (depth 2) is not drained before cycle T.
 *   c0..c3  set-up (4 S)
 *   c4      EOL5 popped, span pushed      (out: 1)
 *   c5      EOL5 pushed                   (out: 2, full)
 *   c6..    EOL6 popped, its span stalls until the drain frees a slot at T.
 * From T on the drain pops every cycle and SG never stalls again. */
static void test_bench_stall_exact(void **state)
{
    (void)state;
    rtl_config_t c = cfg_make();
    c.sg_setup_cycles = 1;
    const uint64_t T = 30;
    rtl_quad_t feed[5];
    feed[0] = square(&c, 5);
    for (int k = 0; k < 4; k++) {
        memset(&feed[1 + k], 0, sizeof feed[1 + k]);
        feed[1 + k].kind = K_EOL;
        feed[1 + k].line = 5 + k;
    }
    static bench_t b;
    bench_init(&b, &c, 8, 2);
    for (int k = 0; k < 5; k++)
        fifo_push(&b.in, &feed[k]);
    for (int k = 0; k < 4; k++) {
        bench_cycle(&b, 0);
        assert_int_equal(b.g.n_active, k == 3 ? 1 : 0);
    }
    assert_int_equal(b.g.st.u.busy, 4);
    while (b.cycle < T) {
        bench_cycle(&b, 0);
        assert_true(b.out.count <= 2);
    }
    assert_int_equal(b.out.count, 2);
    assert_int_equal(b.g.st.u.stall_out, T - 6);
    while (!bench_done(&b))
        bench_cycle(&b, 1);
    assert_int_equal(b.g.st.u.stall_out, T - 6);
    assert_int_equal(b.g.st.u.busy, 4 + 4 * 2);
    assert_int_equal(b.n_log, 8);
    for (int k = 0; k < 4; k++) {
        assert_int_equal(b.log[2 * k].kind, K_ITEM);
        assert_int_equal(b.log[2 * k].y, 5 + k);
        assert_int_equal(b.log[2 * k + 1].kind, K_EOL);
        assert_int_equal(b.log[2 * k + 1].y, 5 + k);
    }
    assert_int_equal(b.g.st.retired, 1);
}

/* sg.max_active = 2 and three quads: the third is dropped and counted. */
static void test_overflow(void **state)
{
    (void)state;
    rtl_config_t c = cfg_make();
    c.sg_max_active = 2;
    rtl_quad_t feed[4];
    const double bx[4] = {10, 20, 20, 10}, by[4] = {2, 12, 2, 12};
    feed[0] = square(&c, 5);
    feed[1] = quad4(&c, bx, by, 5);
    feed[2] = square(&c, 5);
    memset(&feed[3], 0, sizeof feed[3]);
    feed[3].kind = K_EOL;
    feed[3].line = 5;
    static bench_t b;
    bench_init(&b, &c, 2, 2);
    b.feed = feed;
    b.n_feed = 4;
    while (!bench_done(&b))
        bench_cycle(&b, 1);
    assert_int_equal(b.g.st.quads_in, 3);
    assert_int_equal(b.g.st.overflow, 1);
    assert_int_equal(b.g.st.max_active, 2);
    assert_int_equal(b.g.n_active, 2);
    assert_int_equal(b.g.st.edges_setup, 2 + 4 + 2); /* the dropped quad was still set up */
    /* Line 5: the square's span, the bow-tie's two, then EOL. */
    assert_int_equal(b.n_log, 4);
    assert_int_equal(b.g.st.u.busy, 3 * 4 * 2 + 1 + 2 + 1);
}

/* Each quad costs exactly 4 * sg.setup_cycles cycles: it enters the table at
 * the end of the last one, and the next quad is popped the cycle after. */
static void test_setup_cycles(void **state)
{
    (void)state;
    rtl_config_t c = cfg_make();
    c.sg_setup_cycles = 3;
    static bench_t b;
    bench_init(&b, &c, 4, 2);
    rtl_quad_t q = square(&c, 5);
    fifo_push(&b.in, &q);
    fifo_push(&b.in, &q);
    for (int k = 1; k <= 24; k++) {
        bench_cycle(&b, 1);
        assert_int_equal(b.g.n_active, k / 12);
        assert_int_equal(b.in.count, k <= 12 ? 1u : 0u);
        assert_int_equal(b.g.st.u.busy, (uint64_t)k);
    }
    assert_int_equal(b.g.phase, SG_P_IDLE);
    bench_cycle(&b, 1);
    assert_int_equal(b.g.st.u.busy, 24);
    assert_int_equal(b.g.st.u.idle, 1);
    /* An EOL with an empty table costs one cycle (pop and push together). */
    sg_reset(&b.g);
    b.cycle = 0;
    rtl_quad_t eol;
    memset(&eol, 0, sizeof eol);
    eol.kind = K_EOL;
    eol.line = 3;
    fifo_push(&b.in, &eol);
    bench_cycle(&b, 0);
    assert_int_equal(b.g.st.u.busy, 1);
    assert_int_equal(b.g.st.eol, 1);
    assert_int_equal(b.out.count, 1);
}

PL_TEST_MAIN(NULL, NULL, test_div, test_square, test_slanted, test_cover, test_bowtie, test_nonzero, test_init,
             test_bench_stream, test_bench_stall_exact, test_overflow, test_setup_cycles)
