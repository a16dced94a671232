/* test_sweep.c - `patchline sweep` end to end: runs the real CLI (env PL_CLI)
 * in a child, in a private mkdtemp directory, with its output captured.
 *
 * The grid is small and fast: fmt.xy_frac_bits=4..6 x su.rounding=trunc,half_even
 * on the teapot at 64x64 against float (6 configurations). A local run with
 * -j 2 gives a header and ids 0..5 in order with sane values; the same grid
 * as --emit-jobs lines, run by GNU parallel (or one by one with sh when
 * parallel is not installed), merges to the same CSV except for timing; bad
 * --grid arguments are refused naming the argument; --merge refuses a row file
 * with another header; --plot draws a PNG when gnuplot is installed.
 */
#include <stddef.h>
#include <stdint.h>


#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include "pl_test.h"
#include "fixture.h"
#include "runcli.h"

#define RUN_TIMEOUT_MS 300000
#define NCONF 6
#define MAXF 256

static int g_have_gnuplot, g_have_parallel;

#define GRID_ARGS "--size", "64x64", "--against", "float", "--grid", "fmt.xy_frac_bits=4..6", "--grid", \
                  "su.rounding=trunc,half_even"

/* ------------------------------------------------------------ running */

typedef runcli_result_t run_t;

static void tmp_path(char *out, size_t cap, const char *name) { runcli_path(out, cap, runcli_tmp, name); }

/* The CLI with args (NULL-terminated, after argv[0]) in runcli_tmp. */
#define RUN(r, ...) \
    runcli_capture((r), runcli_cli, (const char *const[]){__VA_ARGS__, NULL}, runcli_tmp, NULL, RUN_TIMEOUT_MS)

static void sh_run(run_t *r, const char *cmd)
{
    const char *args[] = {"-c", cmd, NULL};
    runcli_capture(r, "/bin/sh", args, runcli_tmp, NULL, RUN_TIMEOUT_MS);
}

/* ------------------------------------------------------------ CSV */

typedef struct csv {
    int nlines;
    char *line[64]; /* owned, no newline */
} csv_t;

static void csv_free(csv_t *c)
{
    for (int k = 0; k < c->nlines; k++)
        free(c->line[k]);
    memset(c, 0, sizeof *c);
}

static void csv_read(const char *name, csv_t *c)
{
    memset(c, 0, sizeof *c);
    char path[4200], buf[1 << 16];
    tmp_path(path, sizeof path, name);
    FILE *f = fopen(path, "r");
    if (!f)
        fail_msg("%s was not written", path);
    while (fgets(buf, sizeof buf, f)) {
        size_t l = strlen(buf);
        assert_true(l > 0 && buf[l - 1] == '\n'); /* whole lines, each ended */
        buf[l - 1] = 0;
        assert_true(c->nlines < 64);
        c->line[c->nlines] = strdup(buf);
        assert_non_null(c->line[c->nlines]);
        c->nlines++;
    }
    fclose(f);
}

/* Fields of a CSV line, unquoted into buf (RFC 4180). */
static int split(const char *line, char *buf, char **f)
{
    int n = 0;
    const char *s = line;
    char *o = buf;
    for (;;) {
        assert_true(n < MAXF);
        f[n++] = o;
        if (*s == '"') {
            for (s++; *s && !(*s == '"' && s[1] != '"'); s++) {
                if (*s == '"')
                    s++;
                *o++ = *s;
            }
            assert_int_equal(*s, '"');
            s++;
        } else {
            while (*s && *s != ',')
                *o++ = *s++;
        }
        *o++ = 0;
        if (!*s)
            return n;
        assert_int_equal(*s, ',');
        s++;
    }
}

static int col(const csv_t *c, const char *name)
{
    static char buf[1 << 16];
    char *f[MAXF];
    int n = split(c->line[0], buf, f);
    for (int k = 0; k < n; k++)
        if (!strcmp(f[k], name))
            return k;
    fail_msg("no column '%s' in the header:\n%s", name, c->line[0]);
    return -1;
}

static const char *field(const csv_t *c, int line, int k)
{
    static char buf[1 << 16];
    static char *f[MAXF];
    int n = split(c->line[line], buf, f);
    assert_true(k < n);
    return f[k];
}

static double num(const csv_t *c, int line, int k)
{
    const char *s = field(c, line, k);
    char *e;
    double v = strtod(s, &e);
    if (e == s || *e || !isfinite(v))
        fail_msg("line %d column %d: '%s' is not a finite number", line + 1, k + 1, s);
    return v;
}

/* Timing columns differ between runs. */
static int is_timing(const char *name) { return strstr(name, "seconds") != NULL || strstr(name, "time") != NULL; }

static void csv_equal_but_timing(const csv_t *a, const csv_t *b)
{
    assert_int_equal(a->nlines, b->nlines);
    assert_string_equal(a->line[0], b->line[0]);
    char hb[1 << 14], ab[1 << 16], bb[1 << 16];
    char *h[MAXF], *fa[MAXF], *fb[MAXF];
    int nh = split(a->line[0], hb, h);
    for (int l = 1; l < a->nlines; l++) {
        int na = split(a->line[l], ab, fa), nb = split(b->line[l], bb, fb);
        assert_int_equal(na, nh);
        assert_int_equal(nb, nh);
        for (int k = 0; k < nh; k++)
            if (!is_timing(h[k]) && strcmp(fa[k], fb[k]) != 0)
                fail_msg("line %d column %s: '%s' against '%s'", l + 1, h[k], fa[k], fb[k]);
    }
}

/* ------------------------------------------------------------ checks */

/* The 6-configuration grid's CSV: ids in order, the grid values in decode
 * order (the last key fastest), no errors, sane numbers. */
static void check_grid_csv(const char *name)
{
    csv_t c;
    csv_read(name, &c);
    assert_int_equal(c.nlines, NCONF + 1);
    assert_true(!strncmp(c.line[0], "config_id,scene,width,height,fmt.xy_frac_bits,su.rounding,", 58));
    int c_err = col(&c, "error"), c_q = col(&c, "quant_err_max_px"), c_b = col(&c, "vertex_err_bound_px");
    int c_m = col(&c, "mismatch_pixels");
    double q[2][3];
    for (int id = 0; id < NCONF; id++) {
        int l = id + 1;
        char want[16];
        snprintf(want, sizeof want, "%d", id);
        assert_string_equal(field(&c, l, 0), want);
        assert_string_equal(field(&c, l, 1), "teapot");
        assert_string_equal(field(&c, l, 2), "64");
        assert_string_equal(field(&c, l, 3), "64");
        snprintf(want, sizeof want, "%d", 4 + id / 2);
        assert_string_equal(field(&c, l, 4), want);
        assert_string_equal(field(&c, l, 5), id % 2 ? "half_even" : "trunc");
        assert_string_equal(field(&c, l, c_err), "");
        double qe = num(&c, l, c_q), bound = num(&c, l, c_b), mis = num(&c, l, c_m);
        assert_true(qe >= 0.0 && qe <= bound);
        assert_true(mis >= 0.0 && mis <= 64.0 * 64.0);
        q[id % 2][id / 2] = qe;
    }
    /* More fraction bits: the quantisation error is not larger. */
    for (int r = 0; r < 2; r++)
        for (int b = 1; b < 3; b++)
            if (q[r][b] > q[r][b - 1])
                fail_msg("%s: quant_err_max_px %g at %d bits > %g at %d bits", r ? "half_even" : "trunc", q[r][b],
                         4 + b, q[r][b - 1], 3 + b);
    csv_free(&c);
}

static void check_png(const char *name)
{
    char path[4200];
    tmp_path(path, sizeof path, name);
    runcli_check_png(path, 1200, 800);
}

/* ------------------------------------------------------------ tests */

static void test_local(void **state)
{
    (void)state;
    run_t r;
    RUN(&r, "sweep", "teapot", GRID_ARGS, "-j", "2", "-o", "local.csv");
    runcli_expect(&r, 0, NULL);
    assert_non_null(strstr(r.err, "sweep: 6/6 done")); /* not a tty: a line every 10% */
    check_grid_csv("local.csv");
    /* the options in another order, -j 1, the part files kept in --out */
    RUN(&r, "sweep", "--grid", "fmt.xy_frac_bits=4..6", "-q", "-j", "1", "--out", "parts", "--size", "64x64",
        "--grid", "su.rounding=trunc,half_even", "teapot", "-o", "local1.csv");
    runcli_expect(&r, 0, NULL);
    assert_string_equal(r.out, "");
    check_grid_csv("local1.csv");
    char path[4200];
    struct stat st;
    tmp_path(path, sizeof path, "parts/part-0-0.csv");
    assert_int_equal(stat(path, &st), 0);
}

static void test_jobs_and_merge(void **state)
{
    (void)state;
    run_t r;
    RUN(&r, "sweep", "teapot", GRID_ARGS, "-q", "-o", "ref.csv");
    runcli_expect(&r, 0, NULL);
    /* A directory name with a blank and a quote: the lines must quote it. */
    RUN(&r, "sweep", "teapot", GRID_ARGS, "--emit-jobs", "jobs.txt", "--out", "rows it's");
    runcli_expect(&r, 0, NULL);
    char path[4200], line[8192];
    tmp_path(path, sizeof path, "jobs.txt");
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    int n = 0;
    char lines[NCONF][8192];
    while (fgets(line, sizeof line, f)) {
        assert_true(n < NCONF);
        char want[32];
        snprintf(want, sizeof want, " sweep --job %d ", n);
        assert_int_equal(line[0], '\'');
        assert_int_equal(line[1], '/'); /* an absolute path to the CLI */
        assert_non_null(strstr(line, want));
        assert_non_null(strstr(line, "/rows it'\\''s' "));
        line[strcspn(line, "\n")] = 0;
        snprintf(lines[n], sizeof lines[n], "%s", line);
        n++;
    }
    fclose(f);
    assert_int_equal(n, NCONF);

    if (g_have_parallel) {
        sh_run(&r, "parallel --will-cite -j 2 < jobs.txt");
        runcli_expect(&r, 0, NULL);
    } else {
        print_message("# GNU parallel not on PATH (apt-get install parallel): running the lines with sh\n");
        for (int k = NCONF - 1; k >= 0; k--) { /* any order */
            sh_run(&r, lines[k]);
            runcli_expect(&r, 0, NULL);
        }
    }
    for (int k = 0; k < NCONF; k++) {
        char name[64];
        struct stat st;
        snprintf(name, sizeof name, "rows it's/row-%d.csv", k);
        tmp_path(path, sizeof path, name);
        assert_int_equal(stat(path, &st), 0);
    }
    RUN(&r, "sweep", "--merge", "rows it's", "-o", "merged.csv");
    runcli_expect(&r, 0, NULL);
    check_grid_csv("merged.csv");
    csv_t a, b;
    csv_read("ref.csv", &a);
    csv_read("merged.csv", &b);
    csv_equal_but_timing(&a, &b);
    csv_free(&a);
    csv_free(&b);

    /* Running a line again replaces its row atomically; the merge is the same. */
    sh_run(&r, lines[3]);
    runcli_expect(&r, 0, NULL);
    RUN(&r, "sweep", "--merge", "rows it's", "-o", "merged2.csv", "-q");
    runcli_expect(&r, 0, NULL);
    check_grid_csv("merged2.csv");
    /* A missing row: merged anyway, but exit 1 naming the gap. */
    tmp_path(path, sizeof path, "rows it's/row-2.csv");
    assert_int_equal(unlink(path), 0);
    RUN(&r, "sweep", "--merge", "rows it's", "-o", "gap.csv", "-q");
    runcli_expect(&r, 1, "config_id 2");
}

static void test_error_row(void **state)
{
    (void)state;
    run_t r;
    /* 16 fraction bits break a cross-field rule of the default widths: that
     * configuration is an error row, the other runs, the exit status is 1. */
    RUN(&r, "sweep", "teapot", "--size", "32x32", "--grid", "fmt.xy_frac_bits=15..16", "-j", "2", "-o", "err.csv",
        "-q");
    runcli_expect(&r, 1, "config 1 (teapot 32x32 fmt.xy_frac_bits=16) failed");
    csv_t c;
    csv_read("err.csv", &c);
    assert_int_equal(c.nlines, 3);
    int c_err = col(&c, "error"), c_q = col(&c, "quant_err_max_px");
    assert_string_equal(field(&c, 1, c_err), "");
    assert_true(num(&c, 1, c_q) >= 0.0);
    assert_true(strlen(field(&c, 2, c_err)) > 0);
    assert_string_equal(field(&c, 2, c_q), "");
    csv_free(&c);
}

typedef struct bad_grid {
    const char *arg;
    int status;
    const char *what; /* besides the argument itself */
} bad_grid_t;

static void test_bad_grid(void **state)
{
    (void)state;
    static const bad_grid_t cases[] = {
        {"su.bogus=1", 2, "su.bogus"},
        {"su.rounding=trunc,banana", 2, "su.rounding"},
        {"fmt.xy_frac_bits=4..99", 1, "fmt.xy_frac_bits"},
        {"fmt.xy_frac_bits=", 2, "fmt.xy_frac_bits"},
        {"fmt.xy_frac_bits=5..2", 1, "fmt.xy_frac_bits"},
        {"fmt.xy_frac_bits=a..6", 2, "fmt.xy_frac_bits"},
        {"su.rounding=trunc,,half_even", 2, "su.rounding"},
        {"su.rounding=trunc,trunc", 1, "su.rounding"},
        {"fmt.xy_frac_bits", 2, ""},
        {"=4", 2, ""},
        {"su.adders=1..200000", 1, "su.adders"},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        run_t r;
        RUN(&r, "sweep", "teapot", "--size", "32x32", "--grid", cases[k].arg, "-o", "bad.csv");
        char quoted[256];
        snprintf(quoted, sizeof quoted, "'%s'", cases[k].arg);
        if (r.status != cases[k].status || !strstr(r.err, quoted) || !strstr(r.err, cases[k].what))
            fail_msg("--grid %s: exit %d (expected %d), stderr:\n%s", cases[k].arg, r.status, cases[k].status,
                     r.err);
        char path[4200];
        struct stat st;
        tmp_path(path, sizeof path, "bad.csv");
        assert_int_not_equal(stat(path, &st), 0); /* nothing ran */
    }
    run_t r;
    /* the product over the cap */
    RUN(&r, "sweep", "teapot", "--grid", "su.adders=1..400", "--grid", "sg.max_active=1..400");
    runcli_expect(&r, 1, "100000");
    /* the same key twice */
    RUN(&r, "sweep", "teapot", "--grid", "su.adders=1,2", "--grid", "su.adders=4");
    runcli_expect(&r, 2, "su.adders");
    /* usage */
    RUN(&r, "sweep", "teapot");
    runcli_expect(&r, 2, "--grid");
    RUN(&r, "sweep", "--grid", "su.adders=1");
    runcli_expect(&r, 2, "SCENE");
    RUN(&r, "sweep", "teapot", "--grid", "su.adders=1", "--against", "nothing");
    runcli_expect(&r, 2, "nothing");
    RUN(&r, "sweep", "--merge", "x", "teapot");
    runcli_expect(&r, 2, "--merge");
    /* only engine rtl reads the hardware keys a grid varies */
    RUN(&r, "sweep", "teapot", "--grid", "su.adders=1,2", "--engine", "blinn");
    runcli_expect(&r, 2, "only engine rtl");
    RUN(&r, "sweep", "--help");
    runcli_expect(&r, 0, NULL);
    assert_non_null(strstr(r.out, "--emit-jobs"));
}

static void write_file(const char *name, const char *text) { runcli_write_text(runcli_tmp, name, text); }

static void test_merge_bad_header(void **state)
{
    (void)state;
    run_t r;
    RUN(&r, "sweep", "--job", "0", "--out", "mix", "teapot", "--size", "32x32", "--grid", "su.rounding=trunc,half_up");
    runcli_expect(&r, 0, NULL);
    RUN(&r, "sweep", "--job", "1", "--out", "mix", "teapot", "--size", "32x32", "--grid", "su.rounding=trunc,half_up");
    runcli_expect(&r, 0, NULL);
    RUN(&r, "sweep", "--merge", "mix", "-o", "mix.csv", "-q");
    runcli_expect(&r, 0, NULL);
    /* row 1 from a sweep over another key */
    RUN(&r, "sweep", "--job", "1", "--out", "other", "teapot", "--size", "32x32", "--grid", "su.adders=8,16");
    runcli_expect(&r, 0, NULL);
    char from[4200], to[4200];
    tmp_path(from, sizeof from, "other/row-1.csv");
    tmp_path(to, sizeof to, "mix/row-1.csv");
    assert_int_equal(rename(from, to), 0);
    RUN(&r, "sweep", "--merge", "mix", "-o", "mix2.csv");
    runcli_expect(&r, 1, "row-1.csv:1:");
    /* a row whose id does not match its file name; a file with no rows */
    sh_run(&r, "mkdir ids && cp mix/row-0.csv ids/row-0.csv && cp mix/row-0.csv ids/row-3.csv");
    runcli_expect(&r, 0, NULL);
    RUN(&r, "sweep", "--merge", "ids", "-o", "mix3.csv");
    runcli_expect(&r, 1, "row-3.csv:2: config_id 0, but the file name says 3");
    sh_run(&r, "head -n 1 mix/row-0.csv > ids/row-3.csv");
    runcli_expect(&r, 0, NULL);
    RUN(&r, "sweep", "--merge", "ids", "-o", "mix3.csv");
    runcli_expect(&r, 1, "row-3.csv:2: 0 rows, expected one");
    write_file("ids/row-3.csv", "");
    RUN(&r, "sweep", "--merge", "ids", "-o", "mix3.csv");
    runcli_expect(&r, 1, "row-3.csv:1: empty file");
    RUN(&r, "sweep", "--merge", "other", "-o", "mix4.csv");
    runcli_expect(&r, 1, "no row-");
    /* --job beyond the grid */
    RUN(&r, "sweep", "--job", "2", "--out", "mix", "teapot", "--grid", "su.rounding=trunc,half_up");
    runcli_expect(&r, 1, "0..1");
}

static void test_plot(void **state)
{
    (void)state;
    run_t r;
    if (!g_have_gnuplot) {
        print_message("# gnuplot not on PATH: skipping the PNG checks (apt-get install gnuplot-nox)\n");
        RUN(&r, "sweep", "teapot", GRID_ARGS, "-q", "-o", "p.csv", "--plot", "p.png");
        runcli_expect(&r, 1, "gnuplot not found");
        skip();
    }
    RUN(&r, "sweep", "teapot", GRID_ARGS, "-q", "-o", "p.csv", "--plot", "p.png");
    runcli_expect(&r, 0, NULL);
    check_png("p.png");
    /* from row files too */
    RUN(&r, "sweep", "--job", "0", "--out", "prow", "teapot", GRID_ARGS);
    runcli_expect(&r, 0, NULL);
    RUN(&r, "sweep", "--job", "5", "--out", "prow", "teapot", GRID_ARGS);
    runcli_expect(&r, 0, NULL);
    RUN(&r, "sweep", "--merge", "prow", "-o", "prow.csv", "--plot", "it's.png", "-q");
    runcli_expect(&r, 1, "config_id 1"); /* a gap, but the plot is drawn */
    check_png("it's.png");
    /* without fmt.xy_frac_bits in the grid there is nothing to plot */
    RUN(&r, "sweep", "teapot", "--size", "32x32", "--grid", "su.rounding=trunc", "-q", "-o", "np.csv", "--plot",
        "np.png");
    runcli_expect(&r, 1, "fmt.xy_frac_bits");
}

/* ------------------------------------------------------------ set-up */

static int group_setup(void **state)
{
    g_have_gnuplot = runcli_on_path("gnuplot");
    g_have_parallel = runcli_on_path("parallel");
    return runcli_setup(state);
}

PL_TEST_MAIN(group_setup, runcli_teardown, test_local, test_jobs_and_merge, test_error_row, test_bad_grid,
             test_merge_bad_header, test_plot)
