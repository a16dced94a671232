/* test_scene.c - scene loading: .bpt and OBJ parsers, files, built-in tea set.
 *
 * Environment: PL_SHARED_DATA (../shared/data, the reference .bpt files; the
 * tests that need it run as `test_scene --shared`, meson test scene_shared,
 * which exits 77 when it is absent) and PL_TEST_DATA (tests/data).
 */
#include <errno.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "pl_test.h"
#include "fileio.h"
#include "scene.h"

/* ---------------------------------------------------------------- helpers */

static const char *test_data_dir(void)
{
    const char *d = getenv("PL_TEST_DATA");
    return d && *d ? d : "tests/data";
}

/* The shared-data directory, or NULL (with a message) when it is absent. */
static const char *shared_dir(void)
{
    const char *d = getenv("PL_SHARED_DATA");
    struct stat st;
    if (!d || !*d || stat(d, &st) != 0 || !S_ISDIR(st.st_mode)) {
        print_message("SKIP: PL_SHARED_DATA (%s) is not a directory: no comparison with ../shared/data\n",
                      d ? d : "unset");
        return NULL;
    }
    return d;
}

static void path_join(char *dst, size_t n, const char *dir, const char *file)
{
    int w = snprintf(dst, n, "%s/%s", dir, file);
    assert_true(w > 0 && (size_t)w < n);
}

/* A growing string. */
typedef struct sbuf {
    char *p;
    size_t n, cap;
} sbuf;

static void sb_add(sbuf *b, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void sb_add(sbuf *b, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int need = vsnprintf(NULL, 0, fmt, ap);
    va_end(ap);
    assert_true(need >= 0);
    if (b->n + (size_t)need + 1 > b->cap) {
        size_t nc = (b->cap ? b->cap * 2 : 256) + (size_t)need;
        b->p = realloc(b->p, nc);
        assert_non_null(b->p);
        b->cap = nc;
    }
    va_start(ap, fmt);
    vsnprintf(b->p + b->n, (size_t)need + 1, fmt, ap);
    va_end(ap);
    b->n += (size_t)need;
}

static void sb_raw(sbuf *b, const char *s, size_t n)
{
    if (b->n + n + 1 > b->cap) {
        size_t nc = (b->cap ? b->cap * 2 : 256) + n;
        b->p = realloc(b->p, nc);
        assert_non_null(b->p);
        b->cap = nc;
    }
    memcpy(b->p + b->n, s, n);
    b->n += n;
    b->p[b->n] = '\0';
}

/* The first teapot patch, as 16 .bpt point lines. */
static const char *const patch1[16] = {
    "1.4 0.0 2.4",         "1.4 -0.784 2.4",         "0.784 -1.4 2.4",         "0.0 -1.4 2.4",
    "1.3375 0.0 2.53125",  "1.3375 -0.749 2.53125",  "0.749 -1.3375 2.53125",  "0.0 -1.3375 2.53125",
    "1.4375 0.0 2.53125",  "1.4375 -0.805 2.53125",  "0.805 -1.4375 2.53125",  "0.0 -1.4375 2.53125",
    "1.5 0.0 2.4",         "1.5 -0.84 2.4",          "0.84 -1.5 2.4",          "0.0 -1.5 2.4",
};

/* Lines of a .bpt with `count` on line 1 and npatch copies of patch1; lines
 * are 1-based: line 1 the count, patch k (0-based) on lines 2+17k .. 18+17k. */
static char **bpt_lines(const char *count, int npatch, int *nlines)
{
    int n = 1 + 17 * npatch;
    char **l = calloc((size_t)n, sizeof *l);
    assert_non_null(l);
    l[0] = strdup(count);
    for (int k = 0; k < npatch; k++) {
        l[1 + 17 * k] = strdup("3 3");
        for (int q = 0; q < 16; q++)
            l[2 + 17 * k + q] = strdup(patch1[q]);
    }
    *nlines = n;
    return l;
}

/* Join lines with '\n'; line `repl_at` (1-based, 0 = none) is replaced by repl
 * (NULL = deleted; may hold several lines); lines after `cut_after` (0 = none)
 * are dropped. */
static char *join_lines(char **l, int n, int repl_at, const char *repl, int cut_after, const char *eol)
{
    sbuf b = {0};
    sb_raw(&b, "", 0);
    for (int i = 0; i < n; i++) {
        if (cut_after && i + 1 > cut_after)
            break;
        if (i + 1 == repl_at) {
            if (repl)
                sb_add(&b, "%s%s", repl, eol);
            continue;
        }
        sb_add(&b, "%s%s", l[i], eol);
    }
    return b.p;
}

static void free_lines(char **l, int n)
{
    for (int i = 0; i < n; i++)
        free(l[i]);
    free(l);
}

/* A one-patch bpt with line `at` replaced by repl. */
static char *bpt_repl(int npatch, int at, const char *repl)
{
    int n;
    char **l = bpt_lines("1", npatch, &n);
    free(l[0]);
    char cnt[16];
    snprintf(cnt, sizeof cnt, "%d", npatch);
    l[0] = strdup(cnt);
    char *t = join_lines(l, n, at, repl, 0, "\n");
    free_lines(l, n);
    return t;
}

typedef int (*parse_fn)(const char *, size_t, const char *, scene_t *, pl_diag_t *);

/* Parse buf[0..len) and require failure with rc and line; the message must be
 * non-empty, the file named, and the scene left empty. */
static void expect_fail_n(parse_fn fn, const char *what, const char *buf, size_t len, int rc, int line)
{
    scene_t s;
    memset(&s, 0x5a, sizeof s); /* garbage: the parser must reset it */
    pl_diag_t d;
    memset(&d, 0, sizeof d);
    int got = fn(buf, len, "case.txt", &s, &d);
    if (got != rc || d.line != line || d.msg[0] == '\0' || s.patches != NULL || s.count != 0)
        print_error("case '%s': rc %d (want %d), line %d (want %d), msg '%s'\n", what, got, rc, d.line, line,
                    d.msg);
    assert_int_equal(got, rc);
    assert_int_equal(d.line, line);
    assert_true(strlen(d.msg) > 0);
    assert_string_equal(d.file, "case.txt");
    assert_null(s.patches);
    assert_int_equal(s.count, 0);
}

static void expect_fail(parse_fn fn, const char *what, const char *buf, int rc, int line)
{
    expect_fail_n(fn, what, buf, strlen(buf), rc, line);
}

/* Same, and frees buf. */
static void expect_fail_free(parse_fn fn, const char *what, char *buf, int rc, int line)
{
    expect_fail(fn, what, buf, rc, line);
    free(buf);
}

static void expect_ok_n(parse_fn fn, const char *what, const char *buf, size_t len, size_t count, scene_t *s)
{
    pl_diag_t d;
    memset(&d, 0, sizeof d);
    int got = fn(buf, len, "case.txt", s, &d);
    if (got != 0)
        print_error("case '%s': rc %d, line %d, msg '%s'\n", what, got, d.line, d.msg);
    assert_int_equal(got, 0);
    assert_int_equal(s->count, count);
    assert_non_null(s->patches);
}

static void expect_ok(parse_fn fn, const char *what, const char *buf, size_t count)
{
    scene_t s;
    expect_ok_n(fn, what, buf, strlen(buf), count, &s);
    scene_free(&s);
}

static void assert_patch_is_patch1(const patch_t *p)
{
    for (int q = 0; q < 16; q++) {
        double x, y, z;
        assert_int_equal(sscanf(patch1[q], "%lf %lf %lf", &x, &y, &z), 3);
        const vec3 *v = &p->p[q / 4][q % 4];
        assert_true(v->x == x && v->y == y && v->z == z);
    }
}

static void assert_scenes_equal(const scene_t *a, const scene_t *b)
{
    assert_int_equal(a->count, b->count);
    double maxd = 0;
    for (size_t k = 0; k < a->count; k++)
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) {
                vec3 d = v3_sub(a->patches[k].p[i][j], b->patches[k].p[i][j]);
                maxd = fmax(maxd, fmax(fabs(d.x), fmax(fabs(d.y), fabs(d.z))));
            }
    if (maxd != 0)
        print_error("max |diff| = %g\n", maxd);
    assert_true(maxd == 0);
}

/* ------------------------------------------------------------- built-ins */

static void test_builtin_counts(void **state)
{
    (void)state;
    static const struct {
        const char *name;
        size_t count;
        int z_up;
    } want[] = {{"teapot", 32, 1}, {"teapot28", 28, 1}, {"teacup", 26, 0}, {"teaspoon", 16, 0}};
    int n = 0;
    for (; scene_builtin_names[n]; n++)
        assert_string_equal(scene_builtin_names[n], want[n].name);
    assert_int_equal(n, 4);
    for (int i = 0; i < 4; i++) {
        scene_t s;
        assert_int_equal(scene_builtin(want[i].name, &s), 0);
        assert_int_equal(s.count, want[i].count);
        assert_int_equal(s.z_up, want[i].z_up);
        assert_string_equal(s.name, want[i].name);
        for (size_t k = 0; k < s.count; k++)
            for (int a = 0; a < 4; a++)
                for (int b = 0; b < 4; b++) {
                    vec3 v = s.patches[k].p[a][b];
                    assert_true(isfinite(v.x) && isfinite(v.y) && isfinite(v.z));
                }
        scene_free(&s);
        assert_null(s.patches);
        assert_int_equal(s.count, 0);
    }
    scene_t s;
    assert_int_equal(scene_builtin("teapot32", &s), PL_ERR_NOTFOUND);
    assert_null(s.patches);
    assert_int_equal(scene_builtin("", &s), PL_ERR_NOTFOUND);
}

static void test_builtin_first_patch(void **state)
{
    (void)state;
    scene_t s;
    assert_int_equal(scene_builtin("teapot", &s), 0);
    assert_patch_is_patch1(&s.patches[0]);
    scene_free(&s);
}

static void test_builtin_equals_shared_bpt(void **state)
{
    const char *dir = *state;
    static const char *const files[][2] = {
        {"teapot", "teapot.bpt"}, {"teapot28", "teapot28.bpt"}, {"teacup", "teacup.bpt"}, {"teaspoon", "teaspoon.bpt"}};
    for (int i = 0; i < 4; i++) {
        char path[1024];
        path_join(path, sizeof path, dir, files[i][1]);
        scene_t f, b;
        pl_diag_t d = {0};
        int rc = scene_load_file(path, &f, &d);
        if (rc != 0)
            print_error("%s:%d: %s\n", d.file, d.line, d.msg);
        assert_int_equal(rc, 0);
        assert_string_equal(f.name, files[i][1]);
        assert_int_equal(f.z_up, 1);
        assert_int_equal(scene_builtin(files[i][0], &b), 0);
        assert_scenes_equal(&f, &b);
        scene_free(&f);
        scene_free(&b);
    }
}

static void test_bounds(void **state)
{
    (void)state;
    scene_t s;
    vec3 lo, hi;
    assert_int_equal(scene_builtin("teapot", &s), 0);
    assert_int_equal(scene_bounds(&s, &lo, &hi), 0);
    assert_true(lo.x == -3.0 && lo.y == -2.0 && lo.z == 0.0);
    assert_true(hi.x == 3.525 && hi.y == 2.0 && hi.z == 3.15);
    scene_free(&s);
    assert_int_equal(scene_builtin("teapot28", &s), 0);
    assert_int_equal(scene_bounds(&s, &lo, &hi), 0);
    assert_true(lo.z == 0.15);
    scene_free(&s);
    scene_t empty = {0};
    assert_int_equal(scene_bounds(&empty, &lo, &hi), PL_ERR_RANGE);
    assert_int_equal(scene_bounds(NULL, &lo, &hi), PL_ERR_RANGE);
    scene_free(NULL);
}

/* ------------------------------------------------------------ .bpt good */

static void test_bpt_good(void **state)
{
    (void)state;
    scene_t s;
    char *t = bpt_repl(1, 0, NULL);
    expect_ok_n(scene_parse_bpt, "one patch", t, strlen(t), 1, &s);
    assert_patch_is_patch1(&s.patches[0]);
    assert_int_equal(s.z_up, 1);
    assert_string_equal(s.name, "case.txt");
    scene_free(&s);
    /* no final newline */
    t[strlen(t) - 1] = '\0';
    expect_ok(scene_parse_bpt, "no final newline", t, 1);
    free(t);

    /* CRLF line endings */
    int n;
    char **l = bpt_lines("3", 3, &n);
    t = join_lines(l, n, 0, NULL, 0, "\r\n");
    expect_ok_n(scene_parse_bpt, "crlf", t, strlen(t), 3, &s);
    assert_patch_is_patch1(&s.patches[2]);
    scene_free(&s);
    free(t);
    /* blank lines, tabs, surrounding spaces, trailing blank lines */
    t = join_lines(l, n, 5, "  \t1.3375\t 0.0   2.53125  \n\n \t ", 0, "\n");
    sbuf b = {0};
    sb_add(&b, "\n%s\n\n  \n", t);
    expect_ok(scene_parse_bpt, "blank lines", b.p, 3);
    free(b.p);
    free(t);
    free_lines(l, n);

    /* a declared count above the patches' share of a growth step: 40 patches */
    l = bpt_lines("40", 40, &n);
    t = join_lines(l, n, 0, NULL, 0, "\n");
    expect_ok(scene_parse_bpt, "40 patches", t, 40);
    free(t);
    free_lines(l, n);

    /* numbers strtod accepts in decimal form */
    t = bpt_repl(1, 3, "+1e0 -.5 1000000");
    expect_ok_n(scene_parse_bpt, "number forms", t, strlen(t), 1, &s);
    assert_true(s.patches[0].p[0][0].x == 1.0 && s.patches[0].p[0][0].y == -0.5 && s.patches[0].p[0][0].z == 1e6);
    scene_free(&s);
    free(t);
    t = bpt_repl(1, 3, "1e-400 -1e6 0");
    expect_ok(scene_parse_bpt, "underflow is ~0", t, 1);
    free(t);
}

/* ------------------------------------------------------------- .bpt bad */

static void test_bpt_bad_count(void **state)
{
    (void)state;
    expect_fail_free(scene_parse_bpt, "count 0", bpt_repl(1, 1, "0"), PL_ERR_RANGE, 1);
    expect_fail_free(scene_parse_bpt, "count -1", bpt_repl(1, 1, "-1"), PL_ERR_RANGE, 1);
    expect_fail_free(scene_parse_bpt, "count -99999999999", bpt_repl(1, 1, "-99999999999"), PL_ERR_RANGE, 1);
    expect_fail_free(scene_parse_bpt, "count 1e9", bpt_repl(1, 1, "1000000000"), PL_ERR_NOMEM, 1);
    expect_fail_free(scene_parse_bpt, "count max+1", bpt_repl(1, 1, "1000001"), PL_ERR_NOMEM, 1);
    expect_fail_free(scene_parse_bpt, "count overflow", bpt_repl(1, 1, "99999999999999999999999999"), PL_ERR_NOMEM,
                     1);
    expect_fail_free(scene_parse_bpt, "count 1.0", bpt_repl(1, 1, "1.0"), PL_ERR_PARSE, 1);
    expect_fail_free(scene_parse_bpt, "count abc", bpt_repl(1, 1, "abc"), PL_ERR_PARSE, 1);
    expect_fail_free(scene_parse_bpt, "count 0x1", bpt_repl(1, 1, "0x1"), PL_ERR_PARSE, 1);
    expect_fail_free(scene_parse_bpt, "count two fields", bpt_repl(1, 1, "1 1"), PL_ERR_PARSE, 1);
    expect_fail_free(scene_parse_bpt, "count missing", bpt_repl(1, 1, NULL), PL_ERR_PARSE, 1);
    expect_fail(scene_parse_bpt, "empty file", "", PL_ERR_PARSE, 1);
    expect_fail(scene_parse_bpt, "blank file", "\n  \n\t\n", PL_ERR_PARSE, 4);
    expect_fail_n(scene_parse_bpt, "NULL buffer", NULL, 0, PL_ERR_PARSE, 1);

    /* fewer patches than declared: EOF after patch 1 (18 lines) -> line 19 */
    expect_fail_free(scene_parse_bpt, "2 declared, 1 present", bpt_repl(1, 1, "2"), PL_ERR_PARSE, 19);
    /* more patches than declared: patch 2's degree line (19) is trailing data */
    expect_fail_free(scene_parse_bpt, "1 declared, 2 present", bpt_repl(2, 1, "1"), PL_ERR_PARSE, 19);
    /* trailing garbage */
    char *t = bpt_repl(1, 0, NULL);
    sbuf b = {0};
    sb_add(&b, "%s\n \nfoo\n", t); /* lines 19, 20 blank; 21 garbage */
    expect_fail(scene_parse_bpt, "trailing garbage", b.p, PL_ERR_PARSE, 21);
    free(b.p);
    free(t);
}

static void test_bpt_bad_degree(void **state)
{
    (void)state;
    expect_fail_free(scene_parse_bpt, "deg 3 2", bpt_repl(1, 2, "3 2"), PL_ERR_RANGE, 2);
    expect_fail_free(scene_parse_bpt, "deg 2 2", bpt_repl(1, 2, "2 2"), PL_ERR_RANGE, 2);
    expect_fail_free(scene_parse_bpt, "deg 4 4", bpt_repl(1, 2, "4 4"), PL_ERR_RANGE, 2);
    expect_fail_free(scene_parse_bpt, "deg -3 3", bpt_repl(1, 2, "-3 3"), PL_ERR_RANGE, 2);
    expect_fail_free(scene_parse_bpt, "deg 3", bpt_repl(1, 2, "3"), PL_ERR_PARSE, 2);
    expect_fail_free(scene_parse_bpt, "deg 3 3 3", bpt_repl(1, 2, "3 3 3"), PL_ERR_PARSE, 2);
    expect_fail_free(scene_parse_bpt, "deg 3.0 3.0", bpt_repl(1, 2, "3.0 3.0"), PL_ERR_PARSE, 2);
    expect_fail_free(scene_parse_bpt, "deg missing", bpt_repl(1, 2, NULL), PL_ERR_PARSE, 2);
    /* second patch's degree line */
    expect_fail_free(scene_parse_bpt, "patch 2 deg 3 4", bpt_repl(2, 19, "3 4"), PL_ERR_RANGE, 19);
}

static void test_bpt_bad_fields(void **state)
{
    (void)state;
    expect_fail_free(scene_parse_bpt, "2 numbers", bpt_repl(1, 5, "1.0 2.0"), PL_ERR_PARSE, 5);
    expect_fail_free(scene_parse_bpt, "4 numbers", bpt_repl(1, 5, "1.0 2.0 3.0 4.0"), PL_ERR_PARSE, 5);
    expect_fail_free(scene_parse_bpt, "1 number", bpt_repl(1, 18, "1.0"), PL_ERR_PARSE, 18);
    expect_fail_free(scene_parse_bpt, "comma", bpt_repl(1, 3, "1.0,2.0,3.0"), PL_ERR_PARSE, 3);
    expect_fail_free(scene_parse_bpt, "comment", bpt_repl(1, 3, "1 2 3 # c"), PL_ERR_PARSE, 3);
    expect_fail_free(scene_parse_bpt, "letters", bpt_repl(1, 3, "1 2 x"), PL_ERR_PARSE, 3);
    expect_fail_free(scene_parse_bpt, "1.0abc", bpt_repl(1, 3, "1.0abc 2 3"), PL_ERR_PARSE, 3);
    expect_fail_free(scene_parse_bpt, "1e", bpt_repl(1, 3, "1e 2 3"), PL_ERR_PARSE, 3);
    expect_fail_free(scene_parse_bpt, "1..2", bpt_repl(1, 3, "1..2 2 3"), PL_ERR_PARSE, 3);
    expect_fail_free(scene_parse_bpt, "lone sign", bpt_repl(1, 3, "- 2 3"), PL_ERR_PARSE, 3);
    expect_fail_free(scene_parse_bpt, "1,5 decimal comma", bpt_repl(1, 3, "1,5 2 3"), PL_ERR_PARSE, 3);
    /* a 3-coordinate line where the degree line belongs (points shifted) */
    expect_fail_free(scene_parse_bpt, "17 points", bpt_repl(2, 18, "1 2 3\n1 2 3"), PL_ERR_PARSE, 19);
}

static void test_bpt_bad_numbers(void **state)
{
    (void)state;
    static const struct {
        const char *tok;
        int rc;
    } cases[] = {
        {"nan", PL_ERR_RANGE},      {"NaN", PL_ERR_RANGE},       {"-nan", PL_ERR_RANGE},
        {"nan(0x1)", PL_ERR_RANGE}, {"inf", PL_ERR_RANGE},       {"-Inf", PL_ERR_RANGE},
        {"+INFINITY", PL_ERR_RANGE}, {"1e308", PL_ERR_RANGE},    {"-1e308", PL_ERR_RANGE},
        {"1e400", PL_ERR_RANGE},    {"1000000.5", PL_ERR_RANGE}, {"-1.000001e6", PL_ERR_RANGE},
        {"0x1p3", PL_ERR_PARSE},    {"0X10", PL_ERR_PARSE},      {"-0x1.8p1", PL_ERR_PARSE},
        {"1e+", PL_ERR_PARSE},      {"e5", PL_ERR_PARSE},        {".", PL_ERR_PARSE},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char line[64];
        snprintf(line, sizeof line, "0 %s 0", cases[i].tok);
        expect_fail_free(scene_parse_bpt, cases[i].tok, bpt_repl(1, 9, line), cases[i].rc, 9);
        snprintf(line, sizeof line, "%s 0 0", cases[i].tok);
        expect_fail_free(scene_parse_bpt, cases[i].tok, bpt_repl(1, 18, line), cases[i].rc, 18);
    }
    /* a very long number token */
    char longtok[200];
    memset(longtok, '1', sizeof longtok - 1);
    longtok[sizeof longtok - 1] = '\0';
    char line[256];
    snprintf(line, sizeof line, "0 0 %s", longtok);
    expect_fail_free(scene_parse_bpt, "long token", bpt_repl(1, 4, line), PL_ERR_PARSE, 4);
}

static void test_bpt_truncated(void **state)
{
    (void)state;
    int n;
    char **l = bpt_lines("1", 1, &n);
    /* cut after line 7 (count, degree, 5 points): missing line 8 */
    char *t = join_lines(l, n, 0, NULL, 7, "\n");
    expect_fail_free(scene_parse_bpt, "truncated after 5 points", t, PL_ERR_PARSE, 8);
    /* cut after the degree line */
    t = join_lines(l, n, 0, NULL, 2, "\n");
    expect_fail_free(scene_parse_bpt, "truncated after degree", t, PL_ERR_PARSE, 3);
    /* count only */
    expect_fail(scene_parse_bpt, "count only", "1\n", PL_ERR_PARSE, 2);
    expect_fail(scene_parse_bpt, "count only, no newline", "1", PL_ERR_PARSE, 2);
    /* cut in the middle of line 10 (no final newline) */
    t = join_lines(l, n, 0, NULL, 0, "\n");
    char *cut = strstr(t, "1.4375 0.0 2.53125");
    assert_non_null(cut);
    cut[8] = '\0'; /* "1.4375 0", point 9 on line 11 */
    expect_fail_free(scene_parse_bpt, "cut mid-line", t, PL_ERR_PARSE, 11);
    /* truncated through the length argument, not a NUL */
    t = join_lines(l, n, 0, NULL, 0, "\n");
    expect_fail_n(scene_parse_bpt, "len cuts the last line", t, strlen(t) - 6, PL_ERR_PARSE, 18);
    free(t);
    free_lines(l, n);
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

/* A declared count of 1000000 (the limit) with one patch present must fail on
 * the missing line 19 without allocating for a million patches up front. */
static void test_bpt_huge_declared_count(void **state)
{
    (void)state;
    char *t = bpt_repl(1, 1, "1000000");
    double t0 = now_s();
    for (int i = 0; i < 100; i++)
        expect_fail(scene_parse_bpt, "1000000 declared, 1 present", t, PL_ERR_PARSE, 19);
    double dt = now_s() - t0;
    print_message("100 parses of a 1000000-patch header with 1 patch: %.3f s\n", dt);
    assert_true(dt < 2.0); /* ~ms each; an up-front 1M-patch (384 MB) fill would be far slower */

#if defined(__linux__) && !defined(__SANITIZE_ADDRESS__)
    /* Proof without timing: in a child whose address space may grow by only
     * 64 MiB, an up-front allocation of 1000000 patches (384 MB) would fail with
     * PL_ERR_NOMEM; growing with what is present gives the truncation error. */
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        long pages = 0;
        FILE *f = fopen("/proc/self/statm", "r");
        if (!f || fscanf(f, "%ld", &pages) != 1)
            _exit(3);
        fclose(f);
        struct rlimit rl;
        rl.rlim_cur = rl.rlim_max = (rlim_t)pages * (rlim_t)sysconf(_SC_PAGESIZE) + (64u << 20);
        if (setrlimit(RLIMIT_AS, &rl) != 0)
            _exit(4);
        scene_t s;
        pl_diag_t d = {0};
        int rc = scene_parse_bpt(t, strlen(t), "case.txt", &s, &d);
        _exit(rc == PL_ERR_PARSE && d.line == 19 ? 0 : 1);
    }
    int status = 0;
    assert_int_equal(waitpid(pid, &status, 0), pid);
    assert_true(WIFEXITED(status));
    assert_int_equal(WEXITSTATUS(status), 0);
#else
    print_message("address-space limit check skipped (sanitizer build)\n");
#endif
    free(t);
}

static void test_bpt_binary(void **state)
{
    (void)state;
    static const char nul[] = "1\n3 3\n1.4 0.0\0 2.4\n";
    expect_fail_n(scene_parse_bpt, "NUL byte", nul, sizeof nul - 1, PL_ERR_PARSE, 3);
    expect_fail_n(scene_parse_bpt, "NUL first", "\0\0\0\0", 4, PL_ERR_PARSE, 1);
    expect_fail(scene_parse_bpt, "non-UTF8", "\xff\xfe\x80\n", PL_ERR_PARSE, 1);
    expect_fail_free(scene_parse_bpt, "UTF-8 minus sign", bpt_repl(1, 4, "0 \xe2\x88\x92" "1 0"), PL_ERR_PARSE, 4);
    expect_fail_free(scene_parse_bpt, "control byte", bpt_repl(1, 4, "0 1\x0b 0"), PL_ERR_PARSE, 4);
    expect_fail_free(scene_parse_bpt, "lone CR", bpt_repl(1, 4, "0 1\r0 0"), PL_ERR_PARSE, 4);
    /* pseudo-random bytes: must fail cleanly, never crash */
    unsigned char rnd[4096];
    uint32_t x = 12345;
    for (int rep = 0; rep < 50; rep++) {
        for (size_t i = 0; i < sizeof rnd; i++) {
            x = x * 1103515245u + 12345u;
            rnd[i] = (unsigned char)(x >> 16);
        }
        scene_t s;
        pl_diag_t d = {0};
        assert_true(scene_parse_bpt((const char *)rnd, sizeof rnd, "rnd", &s, &d) < 0);
        assert_null(s.patches);
        assert_true(d.line >= 1 && d.msg[0]);
        assert_true(scene_parse_obj((const char *)rnd, sizeof rnd, "rnd", &s, &d) < 0);
        assert_null(s.patches);
        assert_true(d.line >= 1 && d.msg[0]);
    }
}

/* ------------------------------------------------------------------- OBJ */

/* The one-surface OBJ of tests/data/one_surf.obj, by lines:
 *  1 comment, 2..17 v, 18 cstype, 19 deg, 20 surf, 21 parm u, 22 parm v, 23 end */
static char **obj_lines(int *nlines)
{
    char **l = calloc(23, sizeof *l);
    assert_non_null(l);
    l[0] = strdup("# one surface");
    for (int k = 0; k < 16; k++) {
        char b[64];
        snprintf(b, sizeof b, "v %s", patch1[(k % 4) * 4 + k / 4]); /* u fastest */
        l[1 + k] = strdup(b);
    }
    l[17] = strdup("cstype bezier");
    l[18] = strdup("deg 3 3");
    l[19] = strdup("surf 0 1 0 1 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16");
    l[20] = strdup("parm u 0 1");
    l[21] = strdup("parm v 0 1");
    l[22] = strdup("end");
    *nlines = 23;
    return l;
}

static char *obj_repl(int at, const char *repl)
{
    int n;
    char **l = obj_lines(&n);
    char *t = join_lines(l, n, at, repl, 0, "\n");
    free_lines(l, n);
    return t;
}

static void test_obj_good(void **state)
{
    (void)state;
    scene_t s;
    char *t = obj_repl(0, NULL);
    expect_ok_n(scene_parse_obj, "one surf", t, strlen(t), 1, &s);
    assert_patch_is_patch1(&s.patches[0]);
    assert_int_equal(s.z_up, 0);
    assert_string_equal(s.name, "case.txt");
    scene_free(&s);
    free(t);

    /* CRLF, no parm lines, ignored statements, inline comments, references
     * in all four forms, negative indices, a continued surf line. */
    sbuf b = {0};
    sb_add(&b, "mtllib x.mtl\r\ng teapot\r\no lid\r\ns off\r\nusemtl red\r\n\r\n");
    for (int k = 0; k < 16; k++)
        sb_add(&b, "v %s 1.0   # w = 1 is fine\r\n", patch1[(k % 4) * 4 + k / 4]);
    sb_add(&b, "vt 0 0\r\nvt 1 0 0\r\nvn 0 0 1\r\n");
    sb_add(&b, "cstype bezier\r\ndeg 3 3\r\nstep 3 3\r\n");
    /* refs 1..4, then 5..8 as -12..-9 (16 vertices defined), 9..16 plain */
    sb_add(&b, "surf 0 1 0 1 1/1 2/2/1 3//1 4 \\\r\n  -12 -11 -10/-1 -9 \\ \r\n");
    sb_add(&b, "\\\r\n9 10 11 12 13/-2/-1 14 15 16 # last eight\r\n");
    sb_add(&b, "parm u 0.0 1.0\r\nend\r\n# trailing comment \xc3\xa9\xff\r\n");
    expect_ok_n(scene_parse_obj, "variety", b.p, b.n, 1, &s);
    assert_patch_is_patch1(&s.patches[0]);
    scene_free(&s);
    free(b.p);

    /* statement ends at EOF inside a continuation */
    t = obj_repl(23, "end \\");
    expect_ok(scene_parse_obj, "continuation at EOF", t, 1);
    free(t);
}

/* The OBJ order: control vertex k (0-based) -> p[k % 4][k / 4] (u fastest). */
static void test_obj_order(void **state)
{
    (void)state;
    sbuf b = {0};
    for (int k = 0; k < 16; k++)
        sb_add(&b, "v %d %d 0\n", k % 4, k / 4);
    sb_add(&b, "cstype bezier\ndeg 3 3\nsurf 0 1 0 1");
    for (int k = 0; k < 16; k++)
        sb_add(&b, " %d", k + 1);
    sb_add(&b, "\nend\n");
    scene_t s;
    expect_ok_n(scene_parse_obj, "order", b.p, b.n, 1, &s);
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            assert_true(s.patches[0].p[i][j].x == i); /* x = u index */
            assert_true(s.patches[0].p[i][j].y == j); /* y = v index */
        }
    scene_free(&s);
    free(b.p);
}

/* Write a scene as OBJ (u fastest: for j, for i, p[i][j]); odd patches use
 * negative (relative) references. */
static char *scene_to_obj(const scene_t *s, size_t *len)
{
    sbuf b = {0};
    sb_add(&b, "# written by test_scene\ncstype bezier\ndeg 3 3\n");
    for (size_t k = 0; k < s->count; k++) {
        for (int j = 0; j < 4; j++)
            for (int i = 0; i < 4; i++) {
                vec3 v = s->patches[k].p[i][j];
                sb_add(&b, "v %.17g %.17g %.17g\n", v.x, v.y, v.z);
            }
        sb_add(&b, "surf 0 1 0 1");
        for (int q = 0; q < 16; q++) {
            if (k % 2)
                sb_add(&b, " %d", q - 16);
            else
                sb_add(&b, " %zu", k * 16 + (size_t)q + 1);
        }
        sb_add(&b, "\nparm u 0 1\nparm v 0 1\nend\n");
    }
    *len = b.n;
    return b.p;
}

static void test_obj_roundtrip(void **state)
{
    (void)state;
    for (int m = 0; scene_builtin_names[m]; m++) {
        scene_t a, c;
        assert_int_equal(scene_builtin(scene_builtin_names[m], &a), 0);
        size_t len;
        char *t = scene_to_obj(&a, &len);
        expect_ok_n(scene_parse_obj, scene_builtin_names[m], t, len, a.count, &c);
        assert_scenes_equal(&a, &c);
        scene_free(&a);
        scene_free(&c);
        free(t);
    }
}

/* The round trip from the .bpt file of ../shared/data itself. */
static void test_obj_roundtrip_shared_bpt(void **state)
{
    const char *dir = *state;
    char path[1024];
    path_join(path, sizeof path, dir, "teapot.bpt");
    scene_t a, c;
    pl_diag_t d = {0};
    assert_int_equal(scene_load_file(path, &a, &d), 0);
    size_t len;
    char *t = scene_to_obj(&a, &len);
    expect_ok_n(scene_parse_obj, "teapot.bpt as OBJ", t, len, 32, &c);
    assert_scenes_equal(&a, &c);
    scene_free(&a);
    scene_free(&c);
    free(t);
}

static void test_obj_bad_vertex(void **state)
{
    (void)state;
    expect_fail_free(scene_parse_obj, "w = 0.5", obj_repl(5, "v 1 2 3 0.5"), PL_ERR_RANGE, 5);
    expect_fail_free(scene_parse_obj, "w = 0", obj_repl(5, "v 1 2 3 0"), PL_ERR_RANGE, 5);
    expect_fail_free(scene_parse_obj, "v 2 numbers", obj_repl(5, "v 1 2"), PL_ERR_PARSE, 5);
    expect_fail_free(scene_parse_obj, "v 5 numbers", obj_repl(5, "v 1 2 3 1 1"), PL_ERR_PARSE, 5);
    expect_fail_free(scene_parse_obj, "v nan", obj_repl(5, "v 1 nan 3"), PL_ERR_RANGE, 5);
    expect_fail_free(scene_parse_obj, "v inf", obj_repl(5, "v 1 2 -inf"), PL_ERR_RANGE, 5);
    expect_fail_free(scene_parse_obj, "v 1e308", obj_repl(5, "v 1e308 2 3"), PL_ERR_RANGE, 5);
    expect_fail_free(scene_parse_obj, "v hex", obj_repl(5, "v 0x1p1 2 3"), PL_ERR_PARSE, 5);
    expect_fail_free(scene_parse_obj, "v junk", obj_repl(5, "v 1 2 3x"), PL_ERR_PARSE, 5);
    expect_fail_free(scene_parse_obj, "vt 4 numbers", obj_repl(2, "v 1.4 0.0 2.4\nvt 1 2 3 4"), PL_ERR_PARSE, 3);
    expect_fail_free(scene_parse_obj, "vn 2 numbers", obj_repl(2, "v 1.4 0.0 2.4\nvn 1 2"), PL_ERR_PARSE, 3);
    expect_fail_free(scene_parse_obj, "vn nan", obj_repl(2, "v 1.4 0.0 2.4\nvn 1 2 nan"), PL_ERR_RANGE, 3);
}

static void test_obj_bad_type(void **state)
{
    (void)state;
    expect_fail_free(scene_parse_obj, "cstype rat bezier", obj_repl(18, "cstype rat bezier"), PL_ERR_PARSE, 18);
    expect_fail_free(scene_parse_obj, "cstype bspline", obj_repl(18, "cstype bspline"), PL_ERR_PARSE, 18);
    expect_fail_free(scene_parse_obj, "cstype bmat", obj_repl(18, "cstype bmat"), PL_ERR_PARSE, 18);
    expect_fail_free(scene_parse_obj, "cstype none", obj_repl(18, "cstype"), PL_ERR_PARSE, 18);
    expect_fail_free(scene_parse_obj, "cstype missing", obj_repl(18, NULL), PL_ERR_PARSE, 19);
    expect_fail_free(scene_parse_obj, "deg 2 2", obj_repl(19, "deg 2 2"), PL_ERR_RANGE, 19);
    expect_fail_free(scene_parse_obj, "deg 3 2", obj_repl(19, "deg 3 2"), PL_ERR_RANGE, 19);
    expect_fail_free(scene_parse_obj, "deg 3", obj_repl(19, "deg 3"), PL_ERR_RANGE, 19);
    expect_fail_free(scene_parse_obj, "deg x y", obj_repl(19, "deg x y"), PL_ERR_PARSE, 19);
    expect_fail_free(scene_parse_obj, "deg 3 3 3", obj_repl(19, "deg 3 3 3"), PL_ERR_PARSE, 19);
    expect_fail_free(scene_parse_obj, "deg missing", obj_repl(19, NULL), PL_ERR_PARSE, 19);
    expect_fail_free(scene_parse_obj, "step without bezier", obj_repl(18, "step 1 1"), PL_ERR_PARSE, 18);
    expect_fail_free(scene_parse_obj, "step bad", obj_repl(19, "deg 3 3\nstep 0"), PL_ERR_PARSE, 20);
    expect_fail_free(scene_parse_obj, "bmat", obj_repl(18, "cstype bezier\nbmat u 1 0 0 0"), PL_ERR_PARSE, 19);
}

static void test_obj_bad_statement(void **state)
{
    (void)state;
    static const char *const stmts[] = {"f 1 2 3", "l 1 2", "p 1", "curv 0 1 1 2 3 4", "curv2 1 2 3 4",
                                        "trim 0 1 1", "vp 0.5 0.5", "con 1 0 1 1 2 0 1 1", "ctech cparm 1",
                                        "foo bar", "V 1 2 3", "\xff\xfe"};
    for (size_t i = 0; i < sizeof stmts / sizeof stmts[0]; i++)
        expect_fail_free(scene_parse_obj, stmts[i], obj_repl(1, stmts[i]), PL_ERR_PARSE, 1);
    /* body statements other than parm/end inside a surf body */
    expect_fail_free(scene_parse_obj, "trim in body", obj_repl(21, "trim 0 1 1"), PL_ERR_PARSE, 21);
    expect_fail_free(scene_parse_obj, "v in body", obj_repl(21, "v 1 2 3"), PL_ERR_PARSE, 21);
    /* an unknown statement on a continuation line is reported at its start */
    expect_fail_free(scene_parse_obj, "continued f", obj_repl(3, "f 1 \\\n 2 3"), PL_ERR_PARSE, 3);
}

static void test_obj_bad_surf(void **state)
{
    (void)state;
    expect_fail_free(scene_parse_obj, "15 refs",
                     obj_repl(20, "surf 0 1 0 1 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15"), PL_ERR_PARSE, 20);
    expect_fail_free(scene_parse_obj, "17 refs",
                     obj_repl(20, "surf 0 1 0 1 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 1"), PL_ERR_PARSE, 20);
    expect_fail_free(scene_parse_obj, "40 refs",
                     obj_repl(20, "surf 0 1 0 1 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 1 2 3 4 5 6 7 8 9 10 "
                                  "11 12 13 14 15 16 1 2 3 4 5 6 7 8"),
                     PL_ERR_PARSE, 20);
    expect_fail_free(scene_parse_obj, "no range", obj_repl(20, "surf"), PL_ERR_PARSE, 20);
    expect_fail_free(scene_parse_obj, "range 0 2",
                     obj_repl(20, "surf 0 2 0 1 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16"), PL_ERR_RANGE, 20);
    expect_fail_free(scene_parse_obj, "range nan",
                     obj_repl(20, "surf 0 1 nan 1 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16"), PL_ERR_RANGE, 20);
    expect_fail_free(scene_parse_obj, "index 0",
                     obj_repl(20, "surf 0 1 0 1 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 0"), PL_ERR_RANGE, 20);
    expect_fail_free(scene_parse_obj, "index 17",
                     obj_repl(20, "surf 0 1 0 1 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 17"), PL_ERR_RANGE, 20);
    expect_fail_free(scene_parse_obj, "index -17",
                     obj_repl(20, "surf 0 1 0 1 -17 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16"), PL_ERR_RANGE, 20);
    expect_fail_free(scene_parse_obj, "index huge",
                     obj_repl(20, "surf 0 1 0 1 99999999999999999999999 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16"),
                     PL_ERR_RANGE, 20);
    expect_fail_free(scene_parse_obj, "index -huge",
                     obj_repl(20, "surf 0 1 0 1 -99999999999999999999999 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16"),
                     PL_ERR_RANGE, 20);
    expect_fail_free(scene_parse_obj, "vt missing",
                     obj_repl(20, "surf 0 1 0 1 1/1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16"), PL_ERR_RANGE, 20);
    expect_fail_free(scene_parse_obj, "vn missing",
                     obj_repl(20, "surf 0 1 0 1 1//1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16"), PL_ERR_RANGE, 20);
    static const char *const badrefs[] = {"1/", "1//", "1/2/3/4", "a", "1.0", "/1", "1/x", "+", "1/1/", "--1"};
    for (size_t i = 0; i < sizeof badrefs / sizeof badrefs[0]; i++) {
        char line[200];
        snprintf(line, sizeof line, "vt 0 0\nvt 0 0\nvn 0 0 1\nsurf 0 1 0 1 1 2 %s 4 5 6 7 8 9 10 11 12 13 14 15 16",
                 badrefs[i]);
        expect_fail_free(scene_parse_obj, badrefs[i], obj_repl(20, line), PL_ERR_PARSE, 23);
    }
    /* a bad reference on the continuation line is reported on that line */
    expect_fail_free(scene_parse_obj, "bad ref continued",
                     obj_repl(20, "surf 0 1 0 1 1 2 3 4 \\\n5 6 7 8 9 10 11 12 13 14 15 99"), PL_ERR_RANGE, 21);
    expect_fail_free(scene_parse_obj, "surf before cstype",
                     obj_repl(18, "surf 0 1 0 1 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16\nend\ncstype bezier"),
                     PL_ERR_PARSE, 18);
    expect_fail_free(scene_parse_obj, "surf in surf",
                     obj_repl(21, "surf 0 1 0 1 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16"), PL_ERR_PARSE, 21);
    expect_fail_free(scene_parse_obj, "missing end", obj_repl(23, NULL), PL_ERR_PARSE, 23);
    expect_fail_free(scene_parse_obj, "end without surf", obj_repl(19, "deg 3 3\nend"), PL_ERR_PARSE, 20);
    expect_fail_free(scene_parse_obj, "end with args", obj_repl(23, "end now"), PL_ERR_PARSE, 23);
    int n;
    char **l = obj_lines(&n);
    expect_fail_free(scene_parse_obj, "no surfaces", join_lines(l, n, 0, NULL, 19, "\n"), PL_ERR_PARSE, 20);
    free_lines(l, n);
}

static void test_obj_bad_parm(void **state)
{
    (void)state;
    expect_fail_free(scene_parse_obj, "parm two spans", obj_repl(21, "parm u 0 0.5 1"), PL_ERR_RANGE, 21);
    expect_fail_free(scene_parse_obj, "parm 0 2", obj_repl(22, "parm v 0 2"), PL_ERR_RANGE, 22);
    expect_fail_free(scene_parse_obj, "parm -1 1", obj_repl(22, "parm v -1 1"), PL_ERR_RANGE, 22);
    expect_fail_free(scene_parse_obj, "parm one value", obj_repl(22, "parm v 0"), PL_ERR_RANGE, 22);
    expect_fail_free(scene_parse_obj, "parm w", obj_repl(22, "parm w 0 1"), PL_ERR_PARSE, 22);
    expect_fail_free(scene_parse_obj, "parm nan", obj_repl(22, "parm v 0 nan"), PL_ERR_RANGE, 22);
    expect_fail_free(scene_parse_obj, "parm outside", obj_repl(19, "deg 3 3\nparm u 0 1"), PL_ERR_PARSE, 20);
}

static void test_obj_empty_and_binary(void **state)
{
    (void)state;
    expect_fail(scene_parse_obj, "empty", "", PL_ERR_PARSE, 1);
    expect_fail(scene_parse_obj, "comments only", "# a\n\n# b\n", PL_ERR_PARSE, 4);
    expect_fail_n(scene_parse_obj, "NULL buffer", NULL, 0, PL_ERR_PARSE, 1);
    static const char nul[] = "# x\nv 1 2\0 3\n";
    expect_fail_n(scene_parse_obj, "NUL byte", nul, sizeof nul - 1, PL_ERR_PARSE, 2);
    static const char nulc[] = "# comment \0 with NUL\n";
    expect_fail_n(scene_parse_obj, "NUL in comment", nulc, sizeof nulc - 1, PL_ERR_PARSE, 1);
    expect_fail(scene_parse_obj, "control byte", "v 1 2 3\x01\n", PL_ERR_PARSE, 1);
    expect_fail(scene_parse_obj, "non-UTF8 number", "v 1 2 \xff\n", PL_ERR_PARSE, 1);
    expect_fail_free(scene_parse_bpt, "obj text as bpt", obj_repl(0, NULL), PL_ERR_PARSE, 1);
}

/* Declared counts must not matter for OBJ, and limits are enforced on what is
 * present; here only that many vertices are accepted and freed cleanly. */
static void test_obj_many(void **state)
{
    (void)state;
    sbuf b = {0};
    sb_add(&b, "cstype bezier\ndeg 3 3\n");
    for (int k = 0; k < 2000; k++)
        sb_add(&b, "v %d 0 0\n", k);
    for (int k = 0; k < 300; k++) {
        sb_add(&b, "surf 0 1 0 1");
        for (int q = 0; q < 16; q++)
            sb_add(&b, " %d", 1 + (k + q) % 2000);
        sb_add(&b, "\nend\n");
    }
    scene_t s;
    expect_ok_n(scene_parse_obj, "300 surfaces", b.p, b.n, 300, &s);
    assert_true(s.patches[299].p[3][3].x == (299 + 15) % 2000);
    scene_free(&s);
    free(b.p);
}

/* ------------------------------------------------------------------ files */

static void test_load_file(void **state)
{
    (void)state;
    const char *dir = test_data_dir();
    char p1[1024], p2[1024];
    scene_t a, b;
    pl_diag_t d = {0};
    path_join(p1, sizeof p1, dir, "one_patch.bpt");
    path_join(p2, sizeof p2, dir, "one_surf.obj");
    assert_int_equal(scene_load_file(p1, &a, &d), 0);
    assert_int_equal(a.count, 1);
    assert_int_equal(a.z_up, 1);
    assert_string_equal(a.name, "one_patch.bpt");
    assert_patch_is_patch1(&a.patches[0]);
    assert_int_equal(scene_load_file(p2, &b, &d), 0);
    assert_int_equal(b.z_up, 0);
    assert_string_equal(b.name, "one_surf.obj");
    assert_scenes_equal(&a, &b);
    scene_free(&b);
    /* no known extension: by content */
    path_join(p2, sizeof p2, dir, "one_patch.txt");
    assert_int_equal(scene_load_file(p2, &b, &d), 0);
    assert_int_equal(b.z_up, 1);
    assert_scenes_equal(&a, &b);
    scene_free(&b);
    path_join(p2, sizeof p2, dir, "one_surf.txt");
    assert_int_equal(scene_load_file(p2, &b, &d), 0);
    assert_int_equal(b.z_up, 0);
    assert_scenes_equal(&a, &b);
    scene_free(&b);
    /* scene_load: a file path, and a built-in name */
    assert_int_equal(scene_load(p1, &b, &d), 0);
    assert_scenes_equal(&a, &b);
    scene_free(&b);
    scene_free(&a);
    assert_int_equal(scene_load("teacup", &b, &d), 0);
    assert_int_equal(b.count, 26);
    assert_string_equal(b.name, "teacup");
    scene_free(&b);
}

static void expect_io(const char *path, int err_no)
{
    scene_t s;
    memset(&s, 0x5a, sizeof s);
    pl_diag_t d = {0};
    int rc = scene_load_file(path, &s, &d);
    if (rc != PL_ERR_IO || !strstr(d.msg, strerror(err_no)))
        print_error("%s: rc %d, msg '%s'\n", path, rc, d.msg);
    assert_int_equal(rc, PL_ERR_IO);
    assert_string_equal(d.file, path);
    assert_int_equal(d.line, 0);
    assert_non_null(strstr(d.msg, strerror(err_no)));
    assert_null(s.patches);
    assert_int_equal(s.count, 0);
}

static void test_load_file_errors(void **state)
{
    (void)state;
    const char *dir = test_data_dir();
    expect_io(dir, EISDIR);
    char p[1024];
    path_join(p, sizeof p, dir, "no_such_file.bpt");
    expect_io(p, ENOENT);
    /* scene_load with a name that is neither built-in nor a file */
    scene_t s;
    pl_diag_t d = {0};
    assert_int_equal(scene_load("teapot33", &s, &d), PL_ERR_IO);
    assert_string_equal(d.file, "teapot33");
    /* an unreadable file (not testable as root) */
    char tmpl[4096];
    int fd = pl_make_tmpfile("test_scene", tmpl, sizeof tmpl);
    assert_true(fd >= 0);
    assert_true(write(fd, "1\n", 2) == 2);
    close(fd);
    assert_int_equal(chmod(tmpl, 0), 0);
    if (access(tmpl, R_OK) != 0)
        expect_io(tmpl, EACCES);
    else
        print_message("running with read access to mode-0 files (root?): unreadable-file case skipped\n");
    unlink(tmpl);
    /* a parse error through a file keeps file name and line */
    char tmpl2[4096];
    fd = pl_make_tmpfile("test_scene", tmpl2, sizeof tmpl2);
    assert_true(fd >= 0);
    assert_true(write(fd, "1\n3 2\n", 6) == 6);
    close(fd);
    memset(&d, 0, sizeof d);
    assert_int_equal(scene_load_file(tmpl2, &s, &d), PL_ERR_RANGE);
    assert_string_equal(d.file, tmpl2);
    assert_int_equal(d.line, 2);
    unlink(tmpl2);
    /* an extension-less file with OBJ content that is broken goes to the OBJ parser */
    char tmpl3[4096];
    fd = pl_make_tmpfile("test_scene", tmpl3, sizeof tmpl3);
    assert_true(fd >= 0);
    assert_true(write(fd, "# c\nf 1 2 3\n", 12) == 12);
    close(fd);
    assert_int_equal(scene_load_file(tmpl3, &s, &d), PL_ERR_PARSE);
    assert_int_equal(d.line, 2);
    assert_non_null(strstr(d.msg, "'f'"));
    unlink(tmpl3);
}

/* test_scene runs the tests that need nothing but the build; test_scene
 * --shared (meson test scene_shared) those that compare with ../shared/data,
 * and exits 77 (meson: SKIP) when it is absent. */
int main(int argc, char **argv)
{
    if (argc > 1 && strcmp(argv[1], "--shared") == 0) {
        const char *dir = shared_dir();
        if (!dir)
            return 77;
        const struct CMUnitTest shared[] = {
            cmocka_unit_test_prestate(test_builtin_equals_shared_bpt, (void *)(uintptr_t)dir),
            cmocka_unit_test_prestate(test_obj_roundtrip_shared_bpt, (void *)(uintptr_t)dir),
        };
        return cmocka_run_group_tests_name("scene_shared", shared, NULL, NULL);
    }
    return PL_TEST_RUN(NULL, NULL, test_builtin_counts, test_builtin_first_patch, test_bounds, test_bpt_good,
                       test_bpt_bad_count, test_bpt_bad_degree, test_bpt_bad_fields, test_bpt_bad_numbers,
                       test_bpt_truncated, test_bpt_huge_declared_count, test_bpt_binary, test_obj_good,
                       test_obj_order, test_obj_roundtrip, test_obj_bad_vertex, test_obj_bad_type,
                       test_obj_bad_statement, test_obj_bad_surf, test_obj_bad_parm, test_obj_empty_and_binary,
                       test_obj_many, test_load_file, test_load_file_errors);
}
