/* test_plot.c - `patchline plot per-line` end to end: runs the real CLI (env
 * PL_CLI) in a child with stderr captured, on CSV files written here. A good
 * profile gives a 1200x800 PNG (when gnuplot is installed; otherwise those
 * checks are skipped with a message); bad files are refused as FILE:LINE
 * before gnuplot is looked for; usage errors exit 2. */
#include <stddef.h>
#include <stdint.h>


#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "pl_test.h"
#include "fixture.h"
#include "runcli.h"

#define RUN_TIMEOUT_MS 60000

static const char header[] = "line,ps_busy,su_busy,sg_busy,zb_busy,lo_busy,active_quads,splits,pixels_written,bytes";

static int g_have_gnuplot;

typedef runcli_result_t run_t;

static void tmp_path(char *out, size_t cap, const char *name) { runcli_path(out, cap, runcli_tmp, name); }

static void write_text(const char *name, const char *text) { runcli_write_text(runcli_tmp, name, text); }

/* runcli_tmp/name, opened for writing (asserted). */
static FILE *create_tmp(const char *name)
{
    char path[4200];
    tmp_path(path, sizeof path, name);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    return f;
}

/* A plausible profile of n lines: header and rows. */
static void write_good(const char *name, int n)
{
    FILE *f = create_tmp(name);
    fprintf(f, "%s\n", header);
    for (int j = 0; j < n; j++) {
        int in = j > n / 4 && j < 3 * n / 4;
        fprintf(f, "%d,%d,%d,%d,%d,2,%d,%d,%d,%d\n", j, 3 + j % 7, in ? 500 + (j * 37) % 900 : 3, in ? 120 : 1,
                in ? 300 + j : 1, in ? 40 + j % 30 : 0, in ? j % 11 : 0, in ? 200 + j % 50 : 0, 1536 + 64 * (j % 5));
    }
    assert_int_equal(fclose(f), 0);
}

/* Run the CLI in runcli_tmp with args (NULL-terminated, after argv[0]); path_env,
 * when not NULL, replaces PATH for the child. */
#define RUN(r, path_env, ...) \
    runcli_capture((r), runcli_cli, (const char *const[]){__VA_ARGS__, NULL}, runcli_tmp, (path_env), RUN_TIMEOUT_MS)

static void check_png(const char *name, unsigned long w, unsigned long h)
{
    char path[4200];
    tmp_path(path, sizeof path, name);
    runcli_check_png(path, w, h);
}

static int file_exists(const char *name)
{
    char path[4200];
    tmp_path(path, sizeof path, name);
    struct stat st;
    return stat(path, &st) == 0;
}

/* ------------------------------------------------------------------ tests */

static void test_good(void **state)
{
    (void)state;
    write_good("good.csv", 128);
    run_t r;
    if (!g_have_gnuplot) {
        print_message("# gnuplot not on PATH: skipping the PNG checks (apt-get install gnuplot-nox)\n");
        RUN(&r, NULL, "plot", "per-line", "good.csv", "-o", "out.png");
        runcli_expect(&r, 1, "gnuplot not found");
        skip();
    }
    RUN(&r, NULL, "plot", "per-line", "good.csv", "-o", "out.png");
    runcli_expect(&r, 0, NULL);
    check_png("out.png", 1200, 800);
    /* options anywhere; a title with quotes and gnuplot's special characters */
    RUN(&r, NULL, "plot", "--title", "it's \"teapot\" @ 50% \\n `x`", "-o", "out2.png", "per-line", "good.csv");
    runcli_expect(&r, 0, NULL);
    check_png("out2.png", 1200, 800);
    /* an output path with a quote: gnuplot never sees it */
    RUN(&r, NULL, "plot", "per-line", "good.csv", "-o", "it's.png");
    runcli_expect(&r, 0, NULL);
    check_png("it's.png", 1200, 800);
    /* a single row plots too */
    write_good("one.csv", 1);
    RUN(&r, NULL, "plot", "per-line", "one.csv", "-o", "one.png");
    runcli_expect(&r, 0, NULL);
    check_png("one.png", 1200, 800);
}

static void test_output_dir_missing(void **state)
{
    (void)state;
    if (!g_have_gnuplot)
        skip();
    write_good("good.csv", 16);
    run_t r;
    RUN(&r, NULL, "plot", "per-line", "good.csv", "-o", "no-such-dir/out.png");
    runcli_expect(&r, 1, "no-such-dir/out.png");
}

typedef struct bad_case {
    const char *name, *text, *where, *what;
} bad_case_t;

#define H "line,ps_busy,su_busy,sg_busy,zb_busy,lo_busy,active_quads,splits,pixels_written,bytes\n"
#define ROW(j) #j ",1,2,3,4,5,6,7,8,9\n"
static const bad_case_t bad_cases[] = {
    {"header.csv", "line,ps_busy,su_busy,sg_busy,zb_busy,lo_busy,active,splits,pixels_written,bytes\n" ROW(0),
     "header.csv:1:", "header"},
    {"nonnumber.csv", H ROW(0) ROW(1) ROW(2) "3,1,2,x,4,5,6,7,8,9\n" ROW(4), "nonnumber.csv:5:", "integer"},
    {"negative.csv", H ROW(0) "1,1,2,3,-4,5,6,7,8,9\n", "negative.csv:3:", "integer"},
    {"missing.csv", H ROW(0) "1,1,2,3,4,5,6,7,8\n", "missing.csv:3:", "columns"},
    {"extra.csv", H ROW(0) "1,1,2,3,4,5,6,7,8,9,10\n", "extra.csv:3:", "columns"},
    {"empty_field.csv", H "0,1,,3,4,5,6,7,8,9\n", "empty_field.csv:2:", "integer"},
    {"decreasing.csv", H ROW(0) ROW(1) ROW(0), "decreasing.csv:4:", "increase"},
    {"repeated.csv", H ROW(0) ROW(1) ROW(1), "repeated.csv:4:", "increase"},
    {"first.csv", H ROW(1) ROW(2), "first.csv:2:", "line 0"},
    {"space.csv", H "0, 1,2,3,4,5,6,7,8,9\n", "space.csv:2:", "integer"},
    {"crlf.csv", "line,ps_busy,su_busy,sg_busy,zb_busy,lo_busy,active_quads,splits,pixels_written,bytes\r\n",
     "crlf.csv:1:", "CR"},
    {"blank.csv", H ROW(0) "\n" ROW(1), "blank.csv:3:", "empty line"},
    {"huge.csv", H "0,1,2,3,4,5,6,7,8,99999999999999999999\n", "huge.csv:2:", "too large"},
    {"empty.csv", "", "empty.csv:1:", "empty"},
    {"noheader.csv", ROW(0), "noheader.csv:1:", "header"},
    {"norows.csv", H, "norows.csv:2:", "no data rows"},
};

/* Validation comes before gnuplot: the same errors without it on PATH. */
static void test_bad_csv(void **state)
{
    (void)state;
    char empty_dir[4200];
    tmp_path(empty_dir, sizeof empty_dir, "empty-path");
    mkdir(empty_dir, 0700);
    for (size_t k = 0; k < sizeof bad_cases / sizeof bad_cases[0]; k++) {
        const bad_case_t *c = &bad_cases[k];
        write_text(c->name, c->text);
        for (int nog = 0; nog < 2; nog++) {
            run_t r;
            RUN(&r, nog ? empty_dir : NULL, "plot", "per-line", c->name, "-o", "bad.png");
            if (r.status != 1 || !strstr(r.err, c->where) || !strstr(r.err, c->what) || !strstr(r.err, "patchline: "))
                fail_msg("%s%s: exit %d, expected 1 with \"%s\" and \"%s\"; stderr:\n%s", c->name,
                         nog ? " (no gnuplot)" : "", r.status, c->where, c->what, r.err);
        }
        assert_false(file_exists("bad.png"));
    }
    rmdir(empty_dir);
}

static void test_too_many_rows(void **state)
{
    (void)state;
    FILE *f = create_tmp("many.csv");
    fprintf(f, "%s\n", header);
    for (int j = 0; j <= 65536; j++)
        fprintf(f, "%d,0,0,0,0,0,0,0,0,0\n", j);
    assert_int_equal(fclose(f), 0);
    run_t r;
    RUN(&r, NULL, "plot", "per-line", "many.csv", "-o", "many.png");
    runcli_expect(&r, 1, "many.csv:65538:");
    runcli_expect(&r, 1, "too many rows");
}

static void test_too_large(void **state)
{
    (void)state;
    FILE *f = create_tmp("large.csv");
    fprintf(f, "%s\n0,", header);
    for (int k = 0; k < (17 << 20) / 64; k++)
        fputs("0000000000000000000000000000000000000000000000000000000000000000", f);
    fputs(",0,0,0,0,0,0,0,0\n", f);
    assert_int_equal(fclose(f), 0);
    run_t r;
    RUN(&r, NULL, "plot", "per-line", "large.csv", "-o", "large.png");
    runcli_expect(&r, 1, "16 MiB");
}

static void test_missing_file(void **state)
{
    (void)state;
    run_t r;
    RUN(&r, NULL, "plot", "per-line", "no-such.csv", "-o", "x.png");
    runcli_expect(&r, 1, "patchline: no-such.csv: cannot open");
}

static void test_no_gnuplot(void **state)
{
    (void)state;
    write_good("good.csv", 8);
    char empty_dir[4200];
    tmp_path(empty_dir, sizeof empty_dir, "empty-path2");
    mkdir(empty_dir, 0700);
    run_t r;
    RUN(&r, empty_dir, "plot", "per-line", "good.csv", "-o", "ng.png");
    runcli_expect(&r, 1, "gnuplot not found: install gnuplot-nox");
    assert_false(file_exists("ng.png"));
    rmdir(empty_dir);
}

static void test_usage(void **state)
{
    (void)state;
    write_good("good.csv", 8);
    run_t r;
    RUN(&r, NULL, "plot", "per-line", "good.csv");
    runcli_expect(&r, 2, "-o");
    RUN(&r, NULL, "plot", "per-line", "-o", "x.png");
    runcli_expect(&r, 2, "FILE.csv");
    RUN(&r, NULL, "plot", "-o", "x.png");
    runcli_expect(&r, 2, "per-line");
    RUN(&r, NULL, "plot", "histogram", "good.csv", "-o", "x.png");
    runcli_expect(&r, 2, "histogram");
    RUN(&r, NULL, "plot", "per-line", "good.csv", "more.csv", "-o", "x.png");
    runcli_expect(&r, 2, "more.csv");
    RUN(&r, NULL, "plot", "per-line", "good.csv", "-o", "x.png", "--bogus");
    runcli_expect(&r, 2, "--bogus");
    RUN(&r, NULL, "plot", "per-line", "good.csv", "-o");
    runcli_expect(&r, 2, "needs a value");
    RUN(&r, NULL, "plot", "per-line", "good.csv", "-o", "x.png", "--title", "two\nlines");
    runcli_expect(&r, 2, "newline");
    assert_false(file_exists("x.png"));
    RUN(&r, NULL, "plot", "--help");
    runcli_expect(&r, 0, NULL);
    RUN(&r, NULL, "plot", "per-line", "--help");
    runcli_expect(&r, 0, NULL);
}

/* ---------------------------------------------------------------- fixture */

static int group_setup(void **state)
{
    g_have_gnuplot = runcli_on_path("gnuplot");
    return runcli_setup(state);
}

PL_TEST_MAIN(group_setup, runcli_teardown, test_good, test_output_dir_missing, test_bad_csv, test_too_many_rows,
             test_too_large, test_missing_file, test_no_gnuplot, test_usage)
