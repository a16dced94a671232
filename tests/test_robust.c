/* test_robust.c - the CLI against hostile use: failed writes to stdout, special
 * files where a file is read, inputs that would take unbounded time or memory,
 * values that round to nothing, silent black frames, output collisions and the
 * exit-code rule (README, "Exit status").
 *
 * Each case runs the real binary (env PL_CLI) in a child with its working
 * directory in a private mkdtemp directory, stdout to a file, /dev/full or
 * closed, stderr to a file, and an alarm that kills it after a few seconds,
 * so a child that blocks or computes for long fails the case instead of
 * hanging the suite. No case asserts a time; a refusal that must come before
 * reading or allocating is checked by the child's peak RSS (wait4).
 */
#define _DEFAULT_SOURCE /* wait4 */
#include <stddef.h>
#include <stdint.h>


#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/time.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "pl_test.h"
#include "fileio.h"
#include "runcli.h"

#define RB_MAX_ARGS 40
/* A peak RSS that shows a refusal read or allocated nothing large: the CLI
 * takes under 30 MiB for a small frame, also under AddressSanitizer. */
#define RB_SMALL_RSS_KB (48L * 1024)


enum { OUT_FILE, OUT_FULL, OUT_CLOSED };

typedef struct rb_run {
    int status;   /* exit code, or -signal */
    double secs;  /* wall time, for messages only: no case asserts a time */
    long maxrss_kb; /* the child's peak resident set (wait4) */
    char err[8192];
    char out[256]; /* the start of stdout (OUT_FILE) */
    size_t out_len;
} rb_run_t;

/* Run the CLI with args (NULL-terminated) in runcli_tmp; stdout as mode says; the
 * child is killed after limit_s seconds. */
static void rb_exec(rb_run_t *r, int mode, unsigned limit_s, const char *const *args)
{
    char *argv[RB_MAX_ARGS + 2];
    int n = 0;
    argv[n++] = runcli_cli;
    for (int k = 0; args[k]; k++) {
        assert_true(n <= RB_MAX_ARGS);
        argv[n++] = (char *)(uintptr_t)args[k];
    }
    argv[n] = NULL;
    char outp[4200], errp[4200];
    snprintf(outp, sizeof outp, "%s/.out", runcli_tmp);
    snprintf(errp, sizeof errp, "%s/.err", runcli_tmp);
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    fflush(stdout);
    fflush(stderr);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        int in = open("/dev/null", O_RDONLY);
        int fe = open(errp, O_WRONLY | O_CREAT | O_TRUNC, 0600);
        int fo = mode == OUT_FILE ? open(outp, O_WRONLY | O_CREAT | O_TRUNC, 0600)
                 : mode == OUT_FULL ? open("/dev/full", O_WRONLY)
                                    : -1;
        if (in < 0 || fe < 0 || (mode != OUT_CLOSED && fo < 0) || chdir(runcli_tmp) != 0)
            _exit(126);
        dup2(in, 0);
        dup2(fe, 2);
        if (mode == OUT_CLOSED)
            close(1);
        else
            dup2(fo, 1);
        alarm(limit_s); /* survives exec: SIGALRM ends a child that hangs */
        execv(argv[0], argv);
        _exit(127);
    }
    int st = 0;
    struct rusage ru;
    memset(&ru, 0, sizeof ru);
    while (wait4(pid, &st, 0, &ru) < 0 && errno == EINTR) {
    }
    r->maxrss_kb = ru.ru_maxrss;
    clock_gettime(CLOCK_MONOTONIC, &t1);
    r->secs = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
    r->status = WIFEXITED(st) ? WEXITSTATUS(st) : -WTERMSIG(st);
    memset(r->err, 0, sizeof r->err);
    FILE *f = fopen(errp, "rb");
    if (f) {
        size_t got = fread(r->err, 1, sizeof r->err - 1, f);
        r->err[got] = 0;
        fclose(f);
    }
    r->out_len = 0;
    if (mode == OUT_FILE && (f = fopen(outp, "rb"))) {
        r->out_len = fread(r->out, 1, sizeof r->out, f);
        fclose(f);
    }
}

#define RUN(r, mode, limit, ...)                                                                                 \
    do {                                                                                                         \
        const char *a_[] = {__VA_ARGS__, NULL};                                                                  \
        rb_exec((r), (mode), (limit), a_);                                                                       \
    } while (0)

/* The run exited with status, within limit seconds, and stderr holds needle. */
static void rb_expect(const rb_run_t *r, int status, const char *needle)
{
    if (r->status != status || (needle && !strstr(r->err, needle))) {
        fprintf(stderr, "expected exit %d and '%s' on stderr; got %d after %.2f s with:\n%s\n", status,
                needle ? needle : "", r->status, r->secs, r->err);
        fail();
    }
}

static void rb_write(const char *name, const char *text)
{
    char p[4200];
    snprintf(p, sizeof p, "%s/%s", runcli_tmp, name);
    FILE *f = fopen(p, "wb");
    assert_non_null(f);
    fputs(text, f);
    assert_int_equal(fclose(f), 0);
}

static void rb_path(char *out, size_t cap, const char *name) { snprintf(out, cap, "%s/%s", runcli_tmp, name); }

/* A .bpt of n patches: patch k a gently curved square of side `side` at x0 + k*dx. */
static void rb_write_bpt(const char *name, int n, double x0, double dx, double side, double scale)
{
    char p[4200];
    rb_path(p, sizeof p, name);
    FILE *f = fopen(p, "w");
    assert_non_null(f);
    fprintf(f, "%d\n", n);
    for (int k = 0; k < n; k++) {
        fprintf(f, "3 3\n");
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++)
                fprintf(f, "%.17g %.17g %.17g\n", scale * (x0 + k * dx + i * side / 3), scale * (j * side / 3),
                        scale * ((i - 1.5) * (j - 1.5) * side / 12));
    }
    assert_int_equal(fclose(f), 0);
}

/* ------------------------------------------------ 1: every output stream checked */

static void test_stdout_full(void **state)
{
    (void)state;
    rb_run_t r;
    RUN(&r, OUT_FULL, 20, "render", "teapot", "--print-hw");
    rb_expect(&r, 1, "standard output");
    RUN(&r, OUT_FULL, 20, "render", "teapot", "--size", "16x16", "-o", "s.png");
    rb_expect(&r, 1, "standard output");
    RUN(&r, OUT_FULL, 20, "compare", "teapot", "--size", "16x16", "--against", "float");
    rb_expect(&r, 1, "standard output");
    RUN(&r, OUT_FULL, 20, "stream", "teapot", "--device", "virtual", "--size", "16x12");
    rb_expect(&r, 1, "standard output");
    RUN(&r, OUT_FULL, 30, "sweep", "teapot", "--size", "16x16", "--grid", "su.adders=16", "-o", "-", "-j", "1");
    rb_expect(&r, 1, "standard output");
    RUN(&r, OUT_FULL, 20, "render", "--help");
    rb_expect(&r, 1, "standard output");
    RUN(&r, OUT_FULL, 20, "--help");
    rb_expect(&r, 1, "standard output");
    RUN(&r, OUT_FULL, 20, "sweep", "--help");
    rb_expect(&r, 1, "standard output");
}

static void test_stdout_closed(void **state)
{
    (void)state;
    rb_run_t r;
    RUN(&r, OUT_CLOSED, 20, "render", "teapot", "--print-hw");
    rb_expect(&r, 1, "standard output");
    /* with stdout closed, the image must not land in fd 1 reopened by a file */
    RUN(&r, OUT_CLOSED, 20, "render", "teapot", "--size", "16x16", "-o", "c.png");
    rb_expect(&r, 1, "standard output");
    char p[4200];
    rb_path(p, sizeof p, "c.png");
    runcli_check_png(p, 16, 16);
    /* nothing written to stdout: nothing to fail */
    RUN(&r, OUT_CLOSED, 20, "render", "teapot", "--size", "16x16", "-o", "q.png", "-q");
    rb_expect(&r, 0, NULL);
}

/* ------------------------------------------------ 2, 3: only regular files are read; limits first */

static void test_special_files(void **state)
{
    (void)state;
    char p[4200];
    rb_run_t r;
    rb_path(p, sizeof p, "f.bpt");
    assert_int_equal(mkfifo(p, 0600), 0);
    RUN(&r, OUT_FILE, 5, "render", "f.bpt");
    rb_expect(&r, 1, "FIFO");
    rb_path(p, sizeof p, "f.ini");
    assert_int_equal(mkfifo(p, 0600), 0);
    RUN(&r, OUT_FILE, 5, "render", "teapot", "--hw", "f.ini");
    rb_expect(&r, 1, "FIFO");
    rb_path(p, sizeof p, "f.csv");
    assert_int_equal(mkfifo(p, 0600), 0);
    RUN(&r, OUT_FILE, 5, "plot", "per-line", "f.csv", "-o", "p.png");
    rb_expect(&r, 1, "FIFO");
    rb_path(p, sizeof p, "rows");
    assert_int_equal(mkdir(p, 0700), 0);
    rb_path(p, sizeof p, "rows/row-0.csv");
    assert_int_equal(mkfifo(p, 0600), 0);
    RUN(&r, OUT_FILE, 5, "sweep", "--merge", "rows", "-o", "m.csv");
    rb_expect(&r, 1, "FIFO");
    /* a device, directly and through a link named like a row file: refused
     * from its type, nothing read (the peak RSS stays small; the old reader
     * took 256 MiB, and 1 GiB for a row file) */
    RUN(&r, OUT_FILE, 5, "render", "/dev/zero");
    rb_expect(&r, 1, "character device");
    assert_true(r.maxrss_kb < RB_SMALL_RSS_KB);
    rb_path(p, sizeof p, "zrows");
    assert_int_equal(mkdir(p, 0700), 0);
    rb_path(p, sizeof p, "zrows/row-0.csv");
    assert_int_equal(symlink("/dev/zero", p), 0);
    RUN(&r, OUT_FILE, 5, "sweep", "--merge", "zrows", "-o", "m.csv");
    rb_expect(&r, 1, "character device");
    assert_true(r.maxrss_kb < RB_SMALL_RSS_KB);
    RUN(&r, OUT_FILE, 5, "render", "teapot", "--hw", "/dev/zero");
    rb_expect(&r, 1, "character device");
    RUN(&r, OUT_FILE, 5, "render", "-");
    rb_expect(&r, 1, "standard input");
    /* an output FIFO that no process reads: refused, not waited on */
    RUN(&r, OUT_FILE, 5, "render", "teapot", "--size", "16x16", "-o", "f.bpt");
    rb_expect(&r, 1, "a FIFO that no process reads");
    RUN(&r, OUT_FILE, 5, "render", "teapot", "--size", "16x16", "-o", "o.png", "--stats", "f.ini");
    rb_expect(&r, 1, "a FIFO that no process reads");
}

/* A NUL stops the read: a 64 MiB file with a NUL on line 2 is refused without being read. */
static void test_first_impossible_byte(void **state)
{
    (void)state;
    char p[4200];
    rb_path(p, sizeof p, "nul.bpt");
    FILE *f = fopen(p, "wb");
    assert_non_null(f);
    fputs("1\n3 3\n", f);
    fputc(0, f);
    assert_int_equal(fclose(f), 0);
    assert_int_equal(truncate(p, 64L << 20), 0); /* sparse: zeros to 64 MiB */
    rb_run_t r;
    RUN(&r, OUT_FILE, 5, "render", "nul.bpt");
    rb_expect(&r, 1, "nul.bpt:3: a NUL byte");
    assert_true(r.maxrss_kb < RB_SMALL_RSS_KB); /* the 64 MiB were not read */
    /* a control byte no scene holds stops the read too, with its column */
    rb_path(p, sizeof p, "ctl.obj");
    f = fopen(p, "wb");
    assert_non_null(f);
    fputs("v 0 0 0\nv 1\x01", f);
    for (int k = 0; k < 200000; k++)
        fputs("v 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n", f);
    assert_int_equal(fclose(f), 0);
    RUN(&r, OUT_FILE, 5, "render", "ctl.obj");
    rb_expect(&r, 1, "ctl.obj:2: invalid control byte 0x01 at column 4: not a text file");
    /* over the size limit: refused from its size, before reading */
    rb_path(p, sizeof p, "big.bpt");
    f = fopen(p, "wb");
    assert_non_null(f);
    fputs("1\n", f);
    assert_int_equal(fclose(f), 0);
    assert_int_equal(truncate(p, 300L << 20), 0);
    RUN(&r, OUT_FILE, 5, "render", "big.bpt");
    rb_expect(&r, 1, "larger than the limit");
    assert_true(r.maxrss_kb < RB_SMALL_RSS_KB);
}

/* ------------------------------------------------ 4, 5: bounded work and memory */

static void test_bounded_work(void **state)
{
    (void)state;
    static const char *const engines[] = {"rtl", "float", "raycast", "blinn", "whitted", "combined"};
    rb_run_t r;
    for (int k = 0; k < 6; k++) {
        RUN(&r, OUT_FILE, 5, "render", "teapot", "--engine", engines[k], "--tolerance", "1e-9", "-o", "t.png");
        rb_expect(&r, 1, "--tolerance 1e-9: out of range (pixels in [1/64, 64])");
    }
    RUN(&r, OUT_FILE, 5, "render", "teapot", "--hw-set", "su.flatness_px=1e-300", "-o", "t.png");
    rb_expect(&r, 1, "su.flatness_px: value 1e-300 out of range");
    RUN(&r, OUT_FILE, 5, "compare", "teapot", "--hw-set", "su.flatness_px=1e-300");
    rb_expect(&r, 1, "su.flatness_px");
    RUN(&r, OUT_FILE, 5, "stream", "teapot", "--device", "virtual", "--tolerance", "1e-9");
    rb_expect(&r, 1, "--tolerance");
    /* as SU uses it: 0.4 px is 0 in an xy format without fraction bits */
    RUN(&r, OUT_FILE, 5, "render", "teapot", "--hw-set", "fmt.xy_frac_bits=0", "--tolerance", "0.4", "-o", "t.png");
    rb_expect(&r, 1, "rounds to 0");
    /* the lower bound itself is accepted and quick */
    RUN(&r, OUT_FILE, 20, "render", "teapot", "--size", "64x64", "--tolerance", "0.015625", "-q", "-o", "t.png");
    rb_expect(&r, 0, NULL);
}

static void test_bounded_memory(void **state)
{
    (void)state;
    static const char *const engines[] = {"rtl", "float"};
    rb_run_t r;
    for (int k = 0; k < 2; k++) {
        RUN(&r, OUT_FILE, 5, "render", "teapot", "--size", "16384x16384", "--aa", "16", "--engine", engines[k], "-o",
            "m.png");
        rb_expect(&r, 1, "over the limit");
        assert_true(r.maxrss_kb < RB_SMALL_RSS_KB); /* refused before the 2.1 GB frame */
    }
    RUN(&r, OUT_FILE, 5, "compare", "teapot", "--size", "16384x16384", "--aa", "16");
    rb_expect(&r, 1, "over the limit");
    RUN(&r, OUT_FILE, 5, "render", "teapot", "--size", "16384x16384", "--hw-set", "zb.aa_samples=4", "-o", "m.png");
    rb_expect(&r, 1, "over the limit");
}

/* ------------------------------------------------ 6: a value that rounds to nothing */

static void test_rounds_to_nothing(void **state)
{
    (void)state;
    rb_run_t r;
    RUN(&r, OUT_FILE, 5, "render", "teapot", "--hw-set", "link.speed=full", "--hw-set", "link.efficiency=1e-7", "-o",
        "l.png");
    rb_expect(&r, 1, "link.efficiency: value 1e-7 out of range");
    rb_write("l.ini", "[link]\nspeed = high\nefficiency = 4e-7\n");
    RUN(&r, OUT_FILE, 5, "render", "teapot", "--hw", "l.ini", "-o", "l.png");
    rb_expect(&r, 1, "l.ini:3: link.efficiency");
}

/* ------------------------------------------------ 7: silent black frames */

static void test_nothing_drawn(void **state)
{
    (void)state;
    rb_run_t r;
    char text[2048] = "1\n3 3\n";
    for (int k = 0; k < 16; k++)
        strcat(text, "1 2 3\n");
    rb_write("same.bpt", text);
    RUN(&r, OUT_FILE, 10, "render", "same.bpt", "-o", "s.png");
    rb_expect(&r, 0, "nothing was drawn: every patch (1) is degenerate");
    rb_write("same.obj", "v 1 2 3\ncstype bezier\ndeg 3 3\nsurf 0 1 0 1 1 1 1 1 1 1 1 1 1 1 1 1 1 1 1 1\nend\n");
    RUN(&r, OUT_FILE, 10, "render", "same.obj", "-o", "s.png");
    rb_expect(&r, 0, "nothing was drawn: every patch (1) is degenerate");
    rb_write_bpt("tiny.bpt", 2, 0.0, 2.0, 1.0, 1e-300);
    RUN(&r, OUT_FILE, 10, "render", "tiny.bpt", "-o", "s.png");
    rb_expect(&r, 0, "nothing was drawn: every patch (2) is degenerate");
    RUN(&r, OUT_FILE, 10, "compare", "tiny.bpt", "--size", "32x32", "--against", "float");
    rb_expect(&r, 0, "nothing was drawn");
    RUN(&r, OUT_FILE, 10, "render", "teapot", "--fov", "1e-300", "--size", "32x32", "-o", "s.png");
    rb_expect(&r, 0, "nothing was drawn: the field of view (--fov 1e-300) is too narrow");
    RUN(&r, OUT_FILE, 10, "render", "teapot", "--eye", "0,1000,0", "--look-at", "0,2000,0", "--size", "32x32", "-o",
        "s.png");
    rb_expect(&r, 0, "nothing was drawn");
    /* a frame with something in it says nothing of the kind */
    RUN(&r, OUT_FILE, 10, "render", "teapot", "--size", "32x32", "-o", "s.png");
    rb_expect(&r, 0, NULL);
    assert_null(strstr(r.err, "nothing was drawn"));
}

/* ------------------------------------------------ 8: the automatic view fits every valid scene */

static void test_default_view_far(void **state)
{
    (void)state;
    rb_run_t r;
    /* two patches 3e4 wide at x = -4.9e5 and +4e5: all within +-1e6 */
    rb_write_bpt("far.bpt", 2, -4.9e5, 8.9e5, 3e4, 1.0);
    RUN(&r, OUT_FILE, 20, "render", "far.bpt", "--size", "128x128", "-o", "far.png", "--stats", "far.json");
    rb_expect(&r, 0, NULL);
    assert_null(strstr(r.err, "out of range"));
    assert_null(strstr(r.err, "nothing was drawn"));
    RUN(&r, OUT_FILE, 60, "compare", "far.bpt", "--size", "64x64");
    rb_expect(&r, 0, NULL);
    /* two small patches at opposite corners of the coordinate cube, near z = +1e6 */
    {
        char path[4200];
        rb_path(path, sizeof path, "corner.bpt");
        FILE *f = fopen(path, "w");
        assert_non_null(f);
        fprintf(f, "2\n");
        for (int k = 0; k < 2; k++) {
            double o = k ? 9.9e5 : -1e6;
            fprintf(f, "3 3\n");
            for (int i = 0; i < 4; i++)
                for (int j = 0; j < 4; j++)
                    fprintf(f, "%.17g %.17g %.17g\n", o + i * 1e4 / 3, o + j * 1e4 / 3, 9.9e5 + (i - 1.5) * (j - 1.5) * 250);
        }
        assert_int_equal(fclose(f), 0);
        RUN(&r, OUT_FILE, 20, "render", "corner.bpt", "--size", "512x512", "-o", "corner.png");
        rb_expect(&r, 0, NULL);
        assert_null(strstr(r.err, "out of range"));
        assert_null(strstr(r.err, "nothing was drawn"));
    }
    /* at the coordinate bound itself */
    rb_write_bpt("edge.bpt", 2, -1e6, 1.99e6, 1e4, 1.0);
    RUN(&r, OUT_FILE, 20, "render", "edge.bpt", "--size", "64x64", "-o", "edge.png");
    rb_expect(&r, 0, NULL);
}

/* ------------------------------------------------ 9: output collisions, -o - */

static void test_outputs(void **state)
{
    (void)state;
    rb_run_t r;
    RUN(&r, OUT_FILE, 10, "render", "teapot", "--size", "16x16", "-o", "x", "--stats", "x", "--depth-out", "x");
    rb_expect(&r, 2, "name one file");
    RUN(&r, OUT_FILE, 10, "render", "teapot", "--size", "16x16", "-o", "y.png", "--depth-out", "./y.png");
    rb_expect(&r, 2, "name one file");
    RUN(&r, OUT_FILE, 10, "render", "teapot", "--size", "16x16", "--stats", "teapot.png");
    rb_expect(&r, 2, "name one file");
    rb_write_bpt("in.bpt", 1, 0.0, 0.0, 1.0, 1.0);
    RUN(&r, OUT_FILE, 10, "render", "in.bpt", "--size", "16x16", "-o", "in.bpt");
    rb_expect(&r, 2, "overwrite the input");
    RUN(&r, OUT_FILE, 10, "compare", "teapot", "--size", "16x16", "--heatmap", "h", "--json", "h");
    rb_expect(&r, 2, "name one file");
    RUN(&r, OUT_FILE, 10, "sweep", "teapot", "--grid", "su.adders=16", "-o", "z", "--plot", "z");
    rb_expect(&r, 2, "name one file");
    /* -o -: the PNG on stdout, the summary on stderr */
    RUN(&r, OUT_FILE, 10, "render", "teapot", "--size", "16x16", "-o", "-");
    rb_expect(&r, 0, "patchline render: scene teapot");
    assert_true(r.out_len >= 8);
    assert_memory_equal(r.out, "\x89PNG\r\n\x1a\n", 8);
    char p[4200];
    rb_path(p, sizeof p, "-");
    struct stat st;
    assert_int_equal(stat(p, &st), -1);
    RUN(&r, OUT_FILE, 30, "sweep", "teapot", "--size", "16x16", "--grid", "su.adders=16", "-o", "-", "-j", "1");
    rb_expect(&r, 0, NULL);
    assert_true(r.out_len > 10);
    assert_memory_equal(r.out, "config_id,", 10);
    assert_int_equal(stat(p, &st), -1);
    /* a device is written in place: a link to /dev/null stays a link, not replaced by a rename */
    char l[4200];
    rb_path(l, sizeof l, "null-link");
    assert_int_equal(symlink("/dev/null", l), 0);
    RUN(&r, OUT_FILE, 30, "sweep", "teapot", "--size", "16x16", "--grid", "su.adders=16", "-o", "null-link", "-q");
    rb_expect(&r, 0, NULL);
    RUN(&r, OUT_FILE, 30, "sweep", "teapot", "--grid", "su.adders=16", "--emit-jobs", "null-link", "-q");
    rb_expect(&r, 0, NULL);
    assert_int_equal(lstat(l, &st), 0);
    assert_true(S_ISLNK(st.st_mode));
    /* several outputs may go to one device */
    RUN(&r, OUT_FILE, 10, "render", "teapot", "--size", "16x16", "-o", "/dev/null", "--stats", "/dev/null", "-q");
    rb_expect(&r, 0, NULL);
    /* plot -o -: the PNG on stdout, no file named '-' (gnuplot draws it) */
    if (runcli_on_path("gnuplot")) {
        RUN(&r, OUT_FILE, 30, "render", "teapot", "--size", "16x16", "-q", "-o", "pl.png", "--per-line", "pl.csv");
        rb_expect(&r, 0, NULL);
        RUN(&r, OUT_FILE, 60, "plot", "per-line", "pl.csv", "-o", "-");
        rb_expect(&r, 0, NULL);
        assert_true(r.out_len >= 8);
        assert_memory_equal(r.out, "\x89PNG\r\n\x1a\n", 8);
        assert_int_equal(stat(p, &st), -1);
    }
    /* a failed write to a file is reported too */
    RUN(&r, OUT_FILE, 10, "render", "teapot", "--size", "16x16", "-o", "o.png", "--stats", "/dev/full", "-q");
    rb_expect(&r, 1, "/dev/full: cannot write stats");
    RUN(&r, OUT_FILE, 10, "compare", "teapot", "--size", "16x16", "--json", "/dev/full", "-q");
    rb_expect(&r, 1, "/dev/full: cannot write");
}

/* ------------------------------------------------ 10: one exit-code rule */

static void test_exit_codes(void **state)
{
    (void)state;
    rb_run_t r;
    /* 2: an unknown option, a missing or unparsable value, an unknown key */
    static const char *const usage[][8] = {
        {"render", "teapot", "--hw-set", "su.adders=1.5", NULL},
        {"render", "teapot", "--hw-set", "su.adders=", NULL},
        {"render", "teapot", "--hw-set", "su.nosuch=1", NULL},
        {"render", "teapot", "--hw-set", "su.rounding=sideways", NULL},
        {"render", "teapot", "--size", "64.5x64", NULL},
        {"render", "teapot", "--tolerance", "fine", NULL},
        {"render", "teapot", "--frobnicate", NULL},
        {"render", "teapot", "--size", NULL},
        {"compare", "teapot", "--hw-set", "su.adders=1.5", NULL},
        {"compare", "teapot", "--hw-set", "nosuch=1", NULL},
        {"stream", "teapot", "--device", "virtual", "--hw-set", "su.adders=x", NULL},
        {"sweep", "teapot", "--grid", "foo=1", NULL},
        {"sweep", "teapot", "--grid", "su.adders=1.5", NULL},
        {"sweep", "teapot", "--grid", "su.adders=16", "--size", "64.5x64", NULL},
        {"sweep", "teapot", "--grid", "su.adders=16", "-j", "many", NULL},
        {"render", "teapot", "--aa", "x", NULL},
    };
    for (size_t k = 0; k < sizeof usage / sizeof usage[0]; k++) {
        rb_exec(&r, OUT_FILE, 10, usage[k]);
        if (r.status != 2)
            fprintf(stderr, "case %zu (%s %s %s %s)\n", k, usage[k][0], usage[k][1], usage[k][2],
                    usage[k][3] ? usage[k][3] : "");
        rb_expect(&r, 2, NULL);
    }
    /* 1: a value that parses but is out of range, a bad file */
    static const char *const other[][8] = {
        {"render", "teapot", "--hw-set", "su.adders=0", NULL},
        {"render", "teapot", "--size", "0x64", NULL},
        {"sweep", "teapot", "--grid", "su.adders=0", NULL},
        {"sweep", "teapot", "--grid", "su.adders=16", "-j", "0", NULL},
        {"render", "teapot", "--aa", "3", NULL},
        {"render", "nosuch.bpt", NULL},
    };
    for (size_t k = 0; k < sizeof other / sizeof other[0]; k++) {
        rb_exec(&r, OUT_FILE, 10, other[k]);
        rb_expect(&r, 1, NULL);
    }
    /* a bad value in an INI file is a bad file: 1, with the line */
    rb_write("bad.ini", "[su]\nadders = 1.5\n");
    RUN(&r, OUT_FILE, 10, "render", "teapot", "--hw", "bad.ini");
    rb_expect(&r, 1, "bad.ini:2:");
}

/* ------------------------------------------------ 11: the smaller ones */

static void test_obj_index_echo(void **state)
{
    (void)state;
    rb_run_t r;
    rb_write("big.obj", "v 0 0 0\ncstype bezier\ndeg 3 3\nsurf 0 1 0 1 99999999999999999999 1 1 1 1 1 1 1 1 1 1 1 1 "
                        "1 1 1\nend\n");
    RUN(&r, OUT_FILE, 5, "render", "big.obj");
    rb_expect(&r, 1, "index 99999999999999999999 in");
}

static void test_merge_overflowing_id(void **state)
{
    (void)state;
    rb_run_t r;
    char p[4200];
    rb_path(p, sizeof p, "orows");
    assert_int_equal(mkdir(p, 0700), 0);
    rb_write("orows/row-99999999999999999999.csv", "config_id,x\n0,1\n");
    RUN(&r, OUT_FILE, 5, "sweep", "--merge", "orows", "-o", "m.csv");
    rb_expect(&r, 1, "row-99999999999999999999.csv: config_id beyond");
}

static void test_compare_engine_itself(void **state)
{
    (void)state;
    rb_run_t r;
    RUN(&r, OUT_FILE, 5, "compare", "teapot", "--engine", "raycast");
    rb_expect(&r, 2, "one engine");
    RUN(&r, OUT_FILE, 5, "compare", "teapot", "--engine", "float", "--against", "float");
    rb_expect(&r, 2, "one engine");
}

static void test_sweep_jobs_capped(void **state)
{
    (void)state;
    rb_run_t r;
    RUN(&r, OUT_FILE, 30, "sweep", "teapot", "--size", "16x16", "--grid", "su.adders=16", "-j", "1024", "-o",
        "j.csv");
    rb_expect(&r, 0, "capped at the");
}

static void test_raycast_no_depth_warning(void **state)
{
    (void)state;
    rb_run_t r;
    /* raycast's leaves at its level cap are solved exactly: no depth-limit
     * warning. 128 patches give a level cap of 5; seen from close by, each
     * spans some 400 px, so leaves are capped (depth_capped > 0). */
    rb_write_bpt("row128.bpt", 128, 0.0, 10.0, 10.0, 1.0);
    RUN(&r, OUT_FILE, 60, "render", "row128.bpt", "--engine", "raycast", "--size", "256x256", "--eye", "5,5,8",
        "--look-at", "5,5,0", "--up", "0,1,0", "-o", "rc.png", "--stats", "rc.json");
    rb_expect(&r, 0, NULL);
    assert_null(strstr(r.err, "depth limit"));
    char jp[4200], js[65536];
    rb_path(jp, sizeof jp, "rc.json");
    FILE *jsf = fopen(jp, "rb");
    assert_non_null(jsf);
    size_t jn = fread(js, 1, sizeof js - 1, jsf);
    js[jn] = 0;
    fclose(jsf);
    const char *dc = strstr(js, "\"depth_capped\":");
    assert_non_null(dc);
    assert_true(atol(dc + strlen("\"depth_capped\":")) > 0);
}

PL_TEST_MAIN(runcli_setup, runcli_teardown, test_stdout_full, test_stdout_closed, test_special_files,
             test_first_impossible_byte, test_bounded_work, test_bounded_memory, test_rounds_to_nothing,
             test_nothing_drawn, test_default_view_far, test_outputs, test_exit_codes, test_obj_index_echo,
             test_merge_overflowing_id, test_compare_engine_itself, test_sweep_jobs_capped,
             test_raycast_no_depth_warning)
