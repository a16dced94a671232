/* test_perline.c - the per-line profile of engine rtl (src/prof/perline.c): render
 * the teapot and the teacup with the profile observer, read the CSV back and
 * check the header, one row per scan line, that every column sums exactly to
 * the frame's counter, that the rows where the teapot is cost the z-buffer
 * more than the empty rows above it, and that skipping quiet stretches gives
 * the same file as ticking every cycle. */
#include <inttypes.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <unistd.h>

#include "pl_test.h"
#include "fixture.h"
#include "perline.h"
#include "pipeline.h"

enum { C_LINE = 0, C_PS, C_SU, C_SG, C_ZB, C_LO, C_ACTIVE, C_SPLITS, C_PIXELS, C_BYTES, NCOLS };

static const char header[] = "line,ps_busy,su_busy,sg_busy,zb_busy,lo_busy,active_quads,splits,pixels_written,bytes";

typedef struct profile {
    int rows;
    uint64_t (*v)[NCOLS];
    uint8_t *covered; /* per row: the frame has a covered pixel on it */
    engine_stats_t st;
} profile_t;

static char *slurp(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    assert_int_equal(fseek(f, 0, SEEK_END), 0);
    long n = ftell(f);
    assert_true(n >= 0);
    rewind(f);
    char *buf = malloc((size_t)n + 1);
    assert_non_null(buf);
    assert_int_equal(fread(buf, 1, (size_t)n, f), (size_t)n);
    buf[n] = 0;
    fclose(f);
    *len = (size_t)n;
    return buf;
}

/* Render name at size x size with a profile, read the CSV back into p. */
static void profile_render(const char *name, int size, int tick_each_cycle, profile_t *p)
{
    memset(p, 0, sizeof *p);
    fixture_t fx;
    fixture_setup(&fx, name, size, size);

    char path[300];
    snprintf(path, sizeof path, "%s/%s-%d-%d.csv", fixture_tmp, name, size, tick_each_cycle);
    perline_t *pl = NULL;
    pl_diag_t d = {0};
    assert_int_equal(perline_open(&pl, path, &d), PL_OK);
    framebuffer_t fb;
    fixture_render(&fx, &engine_rtl, NULL, tick_each_cycle, perline_observer(pl), NULL, &fb, &p->st);
    assert_int_equal(perline_close(pl, &d), PL_OK);
    p->covered = calloc((size_t)size, 1);
    assert_non_null(p->covered);
    for (int j = 0; j < size; j++)
        for (int i = 0; i < size; i++)
            p->covered[j] |= fb.mask[(size_t)j * size + i];
    fb_free(&fb);
    fixture_teardown(&fx);

    size_t len;
    char *buf = slurp(path, &len);
    unlink(path);
    assert_true(len > 0 && buf[len - 1] == '\n');
    char *save = NULL;
    char *line = strtok_r(buf, "\n", &save);
    assert_non_null(line);
    assert_string_equal(line, header);
    p->v = calloc((size_t)size + 1, sizeof *p->v);
    assert_non_null(p->v);
    while ((line = strtok_r(NULL, "\n", &save)) != NULL) {
        assert_true(p->rows < size);
        const char *s = line;
        for (int c = 0; c < NCOLS; c++) {
            char *end;
            assert_true(*s >= '0' && *s <= '9');
            p->v[p->rows][c] = strtoull(s, &end, 10);
            assert_true(*end == (c + 1 < NCOLS ? ',' : '\0'));
            s = end + (c + 1 < NCOLS);
        }
        assert_int_equal(p->v[p->rows][C_LINE], p->rows);
        p->rows++;
    }
    assert_int_equal(p->rows, size);
    free(buf);
}

static void profile_free(profile_t *p)
{
    free(p->v);
    free(p->covered);
    memset(p, 0, sizeof *p);
}

static uint64_t column_sum(const profile_t *p, int c)
{
    uint64_t s = 0;
    for (int j = 0; j < p->rows; j++)
        s += p->v[j][c];
    return s;
}

static void check_sums(const profile_t *p)
{
    const rtl_report_t *hw = &fixture_rtl(&p->st)->hw;
    assert_true((rtl_stats_of(&p->st) != NULL));
    static const int unit_col[RTL_NUNITS] = {[U_PS] = C_PS, [U_SU] = C_SU, [U_SG] = C_SG, [U_ZB] = C_ZB,
                                             [U_LO] = C_LO};
    for (int u = 0; u < RTL_NUNITS; u++)
        assert_int_equal(column_sum(p, unit_col[u]), hw->unit[u].busy);
    assert_int_equal(column_sum(p, C_SPLITS), hw->su.splits);
    assert_int_equal(column_sum(p, C_PIXELS), hw->zb.pixels_written);
    uint64_t bytes = 0;
    for (int k = 0; k < MEM_NPORTS; k++)
        bytes += hw->mem[k].read_bytes + hw->mem[k].write_bytes;
    assert_int_equal(column_sum(p, C_BYTES), bytes);
    uint64_t amax = 0;
    for (int j = 0; j < p->rows; j++)
        if (p->v[j][C_ACTIVE] > amax)
            amax = p->v[j][C_ACTIVE];
    assert_true(amax > 0);
    assert_true(amax <= hw->sg.max_active);
    /* LO writes each line once, W * 3 bytes on the framebuffer port */
    for (int j = 0; j < p->rows; j++)
        assert_true(p->v[j][C_BYTES] >= (uint64_t)p->rows * 3);
}

/* The rows with the object on them cost ZB more than the empty rows above it. */
static void check_zb_where_drawn(const profile_t *p)
{
    int first = 0;
    while (first < p->rows && !p->covered[first])
        first++;
    assert_true(first > 0 && first < p->rows); /* some empty rows at the top */
    uint64_t empty = 0, drawn = 0;
    int n_drawn = 0;
    for (int j = 0; j < first; j++)
        empty += p->v[j][C_ZB];
    for (int j = first; j < p->rows; j++)
        if (p->covered[j]) {
            drawn += p->v[j][C_ZB];
            n_drawn++;
        }
    double empty_mean = (double)empty / first, drawn_mean = (double)drawn / n_drawn;
    print_message("# zb_busy per row: %.1f on %d empty top rows, %.1f on %d drawn rows\n", empty_mean, first,
                  drawn_mean, n_drawn);
    assert_true(drawn_mean > 4.0 * empty_mean + 1.0);
    /* and the middle row, which the object crosses, beats the top row */
    assert_true(p->covered[p->rows / 2]);
    assert_true(p->v[p->rows / 2][C_ZB] > p->v[0][C_ZB]);
    assert_true(p->v[p->rows / 2][C_PIXELS] > 0);
    assert_int_equal(p->v[0][C_PIXELS], 0);
}

/* The scenes profiled at 256 x 256, a test each. */
static const struct scene_case {
    const char *name;
    const char *scene;
} scenes_256[] = {
    {"test_perline_teapot_256", "teapot"},
    {"test_perline_teacup_256", "teacup"},
};

static void profile_256(void **state)
{
    const struct scene_case *c = *state;
    profile_t p;
    profile_render(c->scene, 256, 0, &p);
    check_sums(&p);
    check_zb_where_drawn(&p);
    profile_free(&p);
}

/* The attribution is exact: ticking every cycle gives the same rows. */
static void test_perline_skip_invariant(void **state)
{
    (void)state;
    profile_t a, b;
    profile_render("teacup", 64, 0, &a);
    profile_render("teacup", 64, 1, &b);
    check_sums(&a);
    check_sums(&b);
    assert_int_equal(a.rows, b.rows);
    for (int j = 0; j < a.rows; j++)
        for (int c = 0; c < NCOLS; c++)
            if (a.v[j][c] != b.v[j][c])
                fail_msg("line %d column %d: %" PRIu64 " skipping, %" PRIu64 " ticking", j, c, a.v[j][c], b.v[j][c]);
    profile_free(&a);
    profile_free(&b);
}

static void test_perline_open_fails(void **state)
{
    (void)state;
    perline_t *p = (perline_t *)&p;
    pl_diag_t d = {0};
    assert_int_equal(perline_open(&p, "/nonexistent-dir/x/p.csv", &d), PL_ERR_IO);
    assert_null(p);
    assert_string_equal(d.file, "/nonexistent-dir/x/p.csv");
}

/* Closed without a frame (the render failed before it began): the header only. */
static void test_perline_no_frame(void **state)
{
    (void)state;
    char path[300];
    snprintf(path, sizeof path, "%s/empty.csv", fixture_tmp);
    perline_t *p = NULL;
    pl_diag_t d = {0};
    assert_int_equal(perline_open(&p, path, &d), PL_OK);
    assert_int_equal(perline_close(p, &d), PL_OK);
    size_t len;
    char *buf = slurp(path, &len);
    assert_int_equal(len, sizeof header);
    assert_memory_equal(buf, header, sizeof header - 1);
    free(buf);
    unlink(path);
}

static void test_perline_write_error(void **state)
{
    (void)state;
    fixture_need_dev_full();
    perline_t *p = NULL;
    pl_diag_t d = {0};
    assert_int_equal(perline_open(&p, "/dev/full", &d), PL_OK);
    assert_int_equal(perline_close(p, &d), PL_ERR_IO);
    assert_non_null(strstr(d.msg, "cannot write"));
}

PL_TEST_MAIN_TABLE(fixture_tmp_setup, fixture_tmp_teardown, profile_256, scenes_256, test_perline_skip_invariant,
                   test_perline_open_fails, test_perline_no_frame, test_perline_write_error)
