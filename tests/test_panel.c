/* test_panel.c - the crop/centre rule of firmware/core/panel.c (CONTRACT 3):
 * hand-worked cases for each dimension, the run clipping at every edge, and
 * an exhaustive cross-check of panel_clip_run against the per-pixel rule on
 * small sizes. */
#include <stddef.h>
#include <stdint.h>

#include "pl_test.h"
#include "panel.h"

static void test_map_cases(void **state)
{
    (void)state;
    panel_map_t m;
    /* equal: identity */
    panel_map_init(&m, 240, 240, 240, 240);
    assert_true(m.src_x == 0 && m.src_y == 0 && m.dst_x == 0 && m.dst_y == 0 && m.w == 240 && m.h == 240);
    /* 320x240 on 240x240: columns 40..279 shown, rows all */
    panel_map_init(&m, 320, 240, 240, 240);
    assert_true(m.src_x == 40 && m.dst_x == 0 && m.w == 240 && m.src_y == 0 && m.h == 240);
    /* 400x300 on 240x240: (400-240)/2 = 80, (300-240)/2 = 30 */
    panel_map_init(&m, 400, 300, 240, 240);
    assert_true(m.src_x == 80 && m.src_y == 30 && m.dst_x == 0 && m.dst_y == 0 && m.w == 240 && m.h == 240);
    /* 160x120 on 240x240: centred at (40, 60) */
    panel_map_init(&m, 160, 120, 240, 240);
    assert_true(m.src_x == 0 && m.src_y == 0 && m.dst_x == 40 && m.dst_y == 60 && m.w == 160 && m.h == 120);
    /* odd differences round down: 241 on 240 -> source 0; 239 on 240 -> destination 0 */
    panel_map_init(&m, 241, 239, 240, 240);
    assert_true(m.src_x == 0 && m.w == 240 && m.dst_y == 0 && m.h == 239);
    panel_map_init(&m, 243, 237, 240, 240);
    assert_true(m.src_x == 1 && m.dst_y == 1);
    /* mixed: wider and shorter than a 240x135 panel */
    panel_map_init(&m, 320, 100, 240, 135);
    assert_true(m.src_x == 40 && m.dst_x == 0 && m.w == 240 && m.src_y == 0 && m.dst_y == 17 && m.h == 100);
    /* the extremes of the types */
    panel_map_init(&m, 65535, 1, 1, 65535);
    assert_true(m.src_x == 32767 && m.w == 1 && m.dst_y == 32767 && m.h == 1);
    panel_map_init(&m, 0, 0, 240, 240);
    assert_true(m.w == 0 && m.h == 0);
}

static void test_clip_edges(void **state)
{
    (void)state;
    panel_map_t m;
    uint16_t skip, px, py, n;
    panel_map_init(&m, 320, 240, 240, 240); /* columns 40..279 */
    n = panel_clip_run(&m, 0, 5, 40, &skip, &px, &py);
    assert_int_equal(n, 0); /* wholly left of the window */
    n = panel_clip_run(&m, 30, 5, 20, &skip, &px, &py);
    assert_true(n == 10 && skip == 10 && px == 0 && py == 5);
    n = panel_clip_run(&m, 270, 7, 50, &skip, &px, &py);
    assert_true(n == 10 && skip == 0 && px == 230 && py == 7);
    n = panel_clip_run(&m, 280, 7, 40, &skip, &px, &py);
    assert_int_equal(n, 0);
    n = panel_clip_run(&m, 0, 9, 320, &skip, &px, &py);
    assert_true(n == 240 && skip == 40 && px == 0);
    panel_map_init(&m, 400, 300, 240, 240); /* rows 30..269 */
    assert_int_equal(panel_clip_run(&m, 100, 29, 5, &skip, &px, &py), 0);
    assert_int_equal(panel_clip_run(&m, 100, 270, 5, &skip, &px, &py), 0);
    n = panel_clip_run(&m, 100, 30, 5, &skip, &px, &py);
    assert_true(n == 5 && px == 20 && py == 0);
    n = panel_clip_run(&m, 100, 269, 5, &skip, &px, &py);
    assert_true(n == 5 && py == 239);
    panel_map_init(&m, 160, 120, 240, 240); /* centred at (40, 60) */
    n = panel_clip_run(&m, 0, 0, 160, &skip, &px, &py);
    assert_true(n == 160 && skip == 0 && px == 40 && py == 60);
    n = panel_clip_run(&m, 159, 119, 1, &skip, &px, &py);
    assert_true(n == 1 && px == 199 && py == 179);
    /* a run past 65535 does not wrap */
    panel_map_init(&m, 65535, 1, 10, 1);
    n = panel_clip_run(&m, 65530, 0, 65535, &skip, &px, &py);
    assert_int_equal(n, 0);
}

/* Every run on small frames and panels agrees with the per-pixel rule. */
static void test_clip_exhaustive(void **state)
{
    (void)state;
    for (int fw = 1; fw <= 9; fw++)
        for (int pw = 1; pw <= 9; pw++) {
            panel_map_t m;
            panel_map_init(&m, (uint16_t)fw, 3, (uint16_t)pw, 3);
            for (int x = 0; x < fw; x++)
                for (int len = 1; x + len <= fw; len++) {
                    uint16_t skip, px, py;
                    uint16_t n = panel_clip_run(&m, (uint16_t)x, 1, (uint16_t)len, &skip, &px, &py);
                    /* per pixel: frame column f shows at f - (fw - pw) / 2 or f + (pw - fw) / 2 */
                    int first = -1, count = 0;
                    for (int i = 0; i < len; i++) {
                        int f = x + i, p = fw >= pw ? f - (fw - pw) / 2 : f + (pw - fw) / 2;
                        if (p >= 0 && p < pw) {
                            if (first < 0) {
                                first = i;
                                assert_int_equal(px, p);
                            }
                            count++;
                        }
                    }
                    assert_int_equal(n, count);
                    if (count)
                        assert_int_equal(skip, first);
                }
        }
}

PL_TEST_MAIN(NULL, NULL, test_map_cases, test_clip_edges, test_clip_exhaustive)
