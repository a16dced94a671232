/* test_cli.c - end-to-end tests of the patchline command line.
 *
 * Runs the real binary (env PL_CLI, else ./patchline) in a child process with
 * stdout and stderr redirected to files in a private mkdtemp directory, and
 * checks the exit status and the messages. A watchdog kills a child that
 * runs too long, so a hang fails the test instead of blocking the suite.
 */
#include <stddef.h>
#include <stdint.h>


#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "pl_test.h"
#include "fixture.h"
#include "runcli.h"

#ifndef CLI_TIMEOUT_MS
#define CLI_TIMEOUT_MS 120000 /* per run; a render of a few pixels takes milliseconds */
#endif

static const char *g_cli;     /* the binary under test, as an absolute path */
static char g_cli_abs[4096];
static char g_tmp[4096];      /* mkdtemp directory, removed at the end */
static unsigned g_run_serial; /* distinct capture files per run */

/* ---------------------------------------------------------------- helpers */

typedef struct run_result {
    int exited;   /* 1: normal exit; 0: killed by a signal */
    int status;   /* exit code, or the signal number */
    int timedout; /* the watchdog fired */
    char *out;    /* captured stdout, NUL-terminated (may hold NULs inside) */
    size_t out_len;
    char *err; /* captured stderr */
    size_t err_len;
} run_result;

static void result_free(run_result *r)
{
    free(r->out);
    free(r->err);
    memset(r, 0, sizeof *r);
}

static char *path_in_tmp(const char *name)
{
    size_t n = strlen(g_tmp) + 1 + strlen(name) + 1;
    char *p = malloc(n);
    assert_non_null(p);
    snprintf(p, n, "%s/%s", g_tmp, name);
    return p;
}

static char *slurp(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        *len = 0;
        return NULL;
    }
    size_t cap = 4096, n = 0;
    char *buf = malloc(cap + 1);
    assert_non_null(buf);
    for (;;) {
        if (n == cap) {
            cap *= 2;
            char *nb = realloc(buf, cap + 1);
            assert_non_null(nb);
            buf = nb;
        }
        size_t got = fread(buf + n, 1, cap - n, f);
        n += got;
        if (got == 0)
            break;
    }
    fclose(f);
    buf[n] = 0;
    *len = n;
    return buf;
}

static void write_file(const char *path, const void *data, size_t len)
{
    FILE *f = fopen(path, "wb");
    if (!f)
        fail_msg("cannot create %s: %s", path, strerror(errno));
    if (len)
        assert_int_equal(fwrite(data, 1, len, f), len);
    assert_int_equal(fclose(f), 0);
}

static int file_exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

static long file_size(const char *path)
{
    struct stat st;
    if (stat(path, &st) != 0)
        return -1;
    return (long)st.st_size;
}

/* Run the CLI with args (NULL-terminated, not counting argv[0]); cwd may be
 * NULL for the test's own working directory. */
static void run_cli_v(run_result *r, const char *cwd, const char *const *args)
{
    memset(r, 0, sizeof *r);
    char outname[64], errname[64];
    unsigned serial = g_run_serial++;
    snprintf(outname, sizeof outname, ".run%u.out", serial);
    snprintf(errname, sizeof errname, ".run%u.err", serial);
    char *outpath = path_in_tmp(outname), *errpath = path_in_tmp(errname);

    const runcli_spec_t sp = {.cwd = cwd, .out_path = outpath, .err_path = errpath, .timeout_ms = CLI_TIMEOUT_MS};
    int st = runcli_run(g_cli, args, &sp, &r->timedout);
    r->exited = WIFEXITED(st);
    r->status = r->exited ? WEXITSTATUS(st) : (WIFSIGNALED(st) ? WTERMSIG(st) : -1);
    r->out = slurp(outpath, &r->out_len);
    r->err = slurp(errpath, &r->err_len);
    if (!r->out)
        r->out = strdup("");
    if (!r->err)
        r->err = strdup("");
    unlink(outpath);
    unlink(errpath);
    free(outpath);
    free(errpath);

    if (r->timedout)
        fail_msg("%s %s...: no exit within %d ms (hang?)", g_cli, args[0] ? args[0] : "", CLI_TIMEOUT_MS);
    if (!r->exited)
        fail_msg("%s %s...: killed by signal %d\nstderr: %s", g_cli, args[0] ? args[0] : "", r->status, r->err);
    if (r->status == 126 || r->status == 127)
        fprintf(stderr, "note: exit %d may mean the CLI '%s' could not be run\n", r->status, g_cli);
}

#define RUN(r, cwd, ...) run_cli_v((r), (cwd), (const char *const[]){__VA_ARGS__, NULL})

/* Fail with the whole captured output, so a regression is easy to diagnose. */
static void expect_status(const run_result *r, int code)
{
    if (r->status != code)
        fail_msg("exit status %d, expected %d\n--- stdout:\n%s\n--- stderr:\n%s", r->status, code, r->out, r->err);
}

static void expect_contains(const char *what, const char *hay, const char *needle)
{
    if (!strstr(hay, needle))
        fail_msg("%s does not contain \"%s\"\n--- %s:\n%s", what, needle, what, hay);
}

static void expect_empty(const char *what, const char *s, size_t len)
{
    if (len != 0)
        fail_msg("%s should be empty, got %zu bytes:\n%s", what, len, s);
}

/* ------------------------------------------------------------ fixtures */

static int group_setup(void **state)
{
    (void)state;
    /* some runs chdir into the temp dir: runcli_find_cli makes PL_CLI absolute */
    if (runcli_group_setup("test_cli", g_cli_abs, sizeof g_cli_abs, g_tmp, sizeof g_tmp))
        return -1;
    g_cli = g_cli_abs;
    return 0;
}

static int group_teardown(void **state)
{
    (void)state;
    if (runcli_rmtree(g_tmp) != 0) {
        fprintf(stderr, "test_cli: cannot remove %s: %s\n", g_tmp, strerror(errno));
        return -1;
    }
    return 0;
}

/* -------------------------------------------------- top-level commands */

static void test_no_args(void **state)
{
    (void)state;
    run_result r;
    const char *const none[] = {NULL};
    run_cli_v(&r, NULL, none);
    expect_status(&r, 2);
    expect_contains("stderr", r.err, "Usage: patchline");
    expect_empty("stdout", r.out, r.out_len);
    result_free(&r);
}

static void test_help(void **state)
{
    (void)state;
    run_result r;
    RUN(&r, NULL, "--help");
    expect_status(&r, 0);
    expect_contains("stdout", r.out, "Usage: patchline");
    expect_contains("stdout", r.out, "render");
    expect_empty("stderr", r.err, r.err_len);
    result_free(&r);
}

static void test_version(void **state)
{
    (void)state;
    run_result r;
    RUN(&r, NULL, "--version");
    expect_status(&r, 0);
    if (strncmp(r.out, "patchline ", 10) != 0 || r.out_len < 12 || r.out[r.out_len - 1] != '\n')
        fail_msg("--version should print 'patchline VERSION\\n', got:\n%s", r.out);
    expect_empty("stderr", r.err, r.err_len);
    result_free(&r);
}

static void test_unknown_subcommand(void **state)
{
    (void)state;
    run_result r;
    RUN(&r, NULL, "frobnicate");
    expect_status(&r, 2);
    expect_contains("stderr", r.err, "unknown subcommand 'frobnicate'");
    expect_empty("stdout", r.out, r.out_len);
    result_free(&r);
}

static void test_render_help(void **state)
{
    (void)state;
    static const char *const opts[] = {"--output", "--size",      "--eye",   "--look-at", "--up",
                                       "--fov",    "--light",     "--engine", "--tolerance", "--depth-out",
                                       "--stats",  "--quiet",     "--help",  NULL};
    run_result r;
    RUN(&r, NULL, "render", "--help");
    expect_status(&r, 0);
    expect_contains("stdout", r.out, "Usage: patchline render SCENE");
    for (int k = 0; opts[k]; k++)
        expect_contains("stdout", r.out, opts[k]);
    /* the built-in scenes are listed */
    expect_contains("stdout", r.out, "teapot28");
    expect_contains("stdout", r.out, "teaspoon");
    expect_empty("stderr", r.err, r.err_len);
    result_free(&r);
}

/* ------------------------------------------ table-driven error checks */

typedef struct cli_case {
    const char *name;
    int code;
    const char *err1; /* required in stderr */
    const char *err2; /* also required, or NULL */
    const char *args[RUNCLI_MAX_ARGS];
} cli_case;

static const cli_case error_cases[] = {
    /* usage errors: exit 2 */
    {"usage: unknown option", 2, "unknown option '--bogus'", "Try 'patchline render --help'",
     {"render", "teapot", "--bogus"}},
    {"usage: missing option value", 2, "option needs a value", "--size", {"render", "teapot", "--size"}},
    {"usage: missing SCENE", 2, "missing SCENE", "Try 'patchline render --help'", {"render"}},
    {"usage: extra argument", 2, "unexpected argument 'extra'", NULL, {"render", "teapot", "extra"}},
    {"usage: --size abc", 2, "invalid value 'abc' for --size", NULL, {"render", "teapot", "--size", "abc"}},
    {"usage: --size 10x", 2, "invalid value '10x' for --size", NULL, {"render", "teapot", "--size", "10x"}},
    {"usage: --eye 1,2", 2, "invalid value '1,2' for --eye", NULL, {"render", "teapot", "--eye", "1,2"}},
    {"usage: --eye 1,2,3,4", 2, "invalid value '1,2,3,4' for --eye", NULL,
     {"render", "teapot", "--eye", "1,2,3,4"}},
    {"usage: --fov abc", 2, "invalid value 'abc' for --fov", NULL, {"render", "teapot", "--fov", "abc"}},
    {"usage: --engine nope", 2, "unknown engine 'nope'", NULL, {"render", "teapot", "--engine", "nope"}},
    {"usage: --projection nope", 2, "--projection must be exact or affine", "nope",
     {"render", "teapot", "--projection", "nope"}},
    {"usage: compare --projection", 2, "--projection", NULL, {"compare", "teapot", "--projection"}},
    {"usage: sweep --projection nope", 2, "--projection must be exact or affine", NULL,
     {"sweep", "teapot", "--grid", "su.adders=16", "--projection", "nope"}},

    /* range errors: exit 1 */
    {"range: --size 0x10", 1, "out of range", "--size", {"render", "teapot", "--size", "0x10"}},
    {"range: --size 16385x16", 1, "out of range", "--size", {"render", "teapot", "--size", "16385x16"}},
    {"range: --size 100000000000x1", 1, "out of range", "--size",
     {"render", "teapot", "--size", "100000000000x1"}},
    {"range: --fov 0", 1, "out of range", "--fov", {"render", "teapot", "--fov", "0"}},
    {"range: --fov 180", 1, "out of range", "--fov", {"render", "teapot", "--fov", "180"}},
    {"range: --fov -5", 1, "out of range", "--fov", {"render", "teapot", "--fov", "-5"}},
    {"range: --fov nan", 1, "out of range", "--fov", {"render", "teapot", "--fov", "nan"}},
    {"range: --fov inf", 1, "out of range", "--fov", {"render", "teapot", "--fov", "inf"}},
    {"range: --eye 1e308,0,0", 1, "out of range", "eye", {"render", "teapot", "--eye", "1e308,0,0"}},
    {"range: --eye nan,0,0", 1, "out of range", "--eye", {"render", "teapot", "--eye", "nan,0,0"}},
    {"range: --tolerance 0", 1, "out of range", "--tolerance", {"render", "teapot", "--tolerance", "0"}},

    /* degenerate cameras: exit 1 */
    {"camera: eye == look-at", 1, "coincide", NULL, {"render", "teapot", "--eye", "0,0,1", "--look-at", "0,0,1"}},
    {"camera: up parallel to view", 1, "parallel", NULL,
     {"render", "teapot", "--eye", "0,-10,0", "--look-at", "0,0,0", "--up", "0,1,0"}},
    {"camera: zero light", 1, "light", "zero", {"render", "teapot", "--light", "0,0,0"}},

    /* hardware description */
    {"hw: --hw-set out of range", 1, "su.adders", "out of range", {"render", "teapot", "--hw-set", "su.adders=0"}},
    {"hw: --hw-set unknown key", 2, "unknown key 'su.adderz'", NULL,
     {"render", "teapot", "--hw-set", "su.adderz=4"}},
    {"hw: --hw-set not KEY=VALUE", 2, "--hw-set", NULL, {"render", "teapot", "--hw-set", "su.adders"}},
    {"hw: --hw-set bad rounding", 2, "su.rounding", "trunc", {"render", "teapot", "--hw-set", "su.rounding=up"}},
    {"hw: --hw missing file", 1, "/nonexistent/hw.ini", NULL, {"render", "teapot", "--hw", "/nonexistent/hw.ini"}},
    {"hw: cross-field rule", 1, "exceeds", NULL,
     {"render", "teapot", "--hw-set", "fmt.w_int_bits=16", "--hw-set", "fmt.w_frac_bits=30"}},
    {"hw: sg.max_active too small", 1, "sg.max_active", NULL,
     {"render", "teapot", "--size", "64x64", "--hw-set", "sg.max_active=2", "-o", "/dev/null"}},
};

#define N_ERROR_CASES (sizeof error_cases / sizeof error_cases[0])

static void test_error_case(void **state)
{
    const cli_case *c = *state;
    /* run in the temp dir: a check that regressed would write teapot.png there */
    run_result r;
    run_cli_v(&r, g_tmp, c->args);
    expect_status(&r, c->code);
    expect_contains("stderr", r.err, "patchline");
    expect_contains("stderr", r.err, c->err1);
    if (c->err2)
        expect_contains("stderr", r.err, c->err2);
    expect_empty("stdout", r.out, r.out_len);
    /* a failed run leaves no default image behind */
    char *png = path_in_tmp("teapot.png");
    if (file_exists(png)) {
        unlink(png);
        free(png);
        fail_msg("a failing run (exit %d) wrote teapot.png", r.status);
    }
    free(png);
    result_free(&r);
}

/* ---------------------------------------------------- bad scene files */

typedef enum { SF_CONTENT, SF_GARBAGE, SF_DIR, SF_MISSING, SF_UNREADABLE } scene_kind;

typedef struct scene_case {
    const char *name;
    scene_kind kind;
    const char *file;    /* name inside the temp dir */
    const char *content; /* SF_CONTENT: file text; SF_UNREADABLE: too */
    int line;            /* expected line in "FILE:LINE:", 0 for "FILE:" only */
} scene_case;

/* One bicubic patch: the degree line and 16 points (17 lines). The point on
 * line k (1-based within a whole file whose first line is the count) is
 * point k - 2 of the patch. */
#define BPT_POINTS_1_4 "1.4 0.0 2.4\n1.4 -0.784 2.4\n0.784 -1.4 2.4\n0.0 -1.4 2.4\n"
#define BPT_POINTS_5_8 "1.3375 0.0 2.53125\n1.3375 -0.749 2.53125\n0.749 -1.3375 2.53125\n0.0 -1.3375 2.53125\n"
#define BPT_POINTS_9 "1.4375 0.0 2.53125\n"
#define BPT_POINTS_10_12 "1.4375 -0.805 2.53125\n0.805 -1.4375 2.53125\n0.0 -1.4375 2.53125\n"
#define BPT_POINTS_13_16 "1.5 0.0 2.4\n1.5 -0.84 2.4\n0.84 -1.5 2.4\n0.0 -1.5 2.4\n"
#define BPT_PATCH "3 3\n" BPT_POINTS_1_4 BPT_POINTS_5_8 BPT_POINTS_9 BPT_POINTS_10_12 BPT_POINTS_13_16

static const scene_case scene_cases[] = {
    /* count 2, one patch: lines 1..18 present, the second patch should start on line 19 */
    {"scene: truncated .bpt", SF_CONTENT, "truncated.bpt", "2\n" BPT_PATCH, 19},
    /* line 1 count, line 2 degrees, lines 3..6 points 1-4, line 7 = point 5 */
    {"scene: nan coordinate", SF_CONTENT, "nan.bpt",
     "1\n3 3\n" BPT_POINTS_1_4 "1.3375 nan 2.53125\n" BPT_POINTS_5_8 BPT_POINTS_10_12 BPT_POINTS_13_16, 7},
    /* same layout, point 10 (line 12) is 1e308 */
    {"scene: 1e308 coordinate", SF_CONTENT, "huge.bpt",
     "1\n3 3\n" BPT_POINTS_1_4 BPT_POINTS_5_8 BPT_POINTS_9 "1e308 -0.805 2.53125\n"
     "0.805 -1.4375 2.53125\n0.0 -1.4375 2.53125\n" BPT_POINTS_13_16,
     12},
    {"scene: count 1000000000", SF_CONTENT, "count.bpt", "1000000000\n" BPT_PATCH, 1},
    {"scene: binary garbage .bpt", SF_GARBAGE, "garbage.bpt", NULL, 1},
    {"scene: binary garbage, no extension", SF_GARBAGE, "garbage.bin", NULL, 1},
    {"scene: empty file", SF_CONTENT, "empty.bpt", "", 1},
    {"scene: directory", SF_DIR, "adir", NULL, 0},
    {"scene: nonexistent file", SF_MISSING, "no-such-file.bpt", NULL, 0},
    {"scene: unreadable file", SF_UNREADABLE, "secret.bpt", "1\n" BPT_PATCH, 0},
    /* comment, 3 vertices, blank line, then the face on line 6 */
    {"scene: OBJ face", SF_CONTENT, "face.obj", "# a triangle\nv 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 3\n", 6},
    /* deg 2 2 on line 5 */
    {"scene: OBJ deg 2 2", SF_CONTENT, "deg.obj", "# quadratic\nv 0 0 0\nv 1 0 0\ncstype bezier\ndeg 2 2\n", 5},
};

#define N_SCENE_CASES (sizeof scene_cases / sizeof scene_cases[0])

/* Deterministic "random" bytes with NULs and no newline: all on line 1, and
 * the very first byte is a NUL. */
static void make_garbage(unsigned char *buf, size_t n)
{
    uint32_t x = 0x2545f491u;
    for (size_t i = 0; i < n; i++) {
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        unsigned char b = (unsigned char)(x >> 24);
        if (b == '\n' || i % 7 == 0)
            b = 0;
        buf[i] = b;
    }
}

static void test_scene_case(void **state)
{
    const scene_case *c = *state;
    char *path = path_in_tmp(c->file);
    char *png = path_in_tmp("scene_case.png");
    unlink(png);
    switch (c->kind) {
    case SF_CONTENT: write_file(path, c->content, strlen(c->content)); break;
    case SF_GARBAGE: {
        unsigned char g[512];
        make_garbage(g, sizeof g);
        write_file(path, g, sizeof g);
        break;
    }
    case SF_DIR: assert_true(mkdir(path, 0700) == 0 || errno == EEXIST); break;
    case SF_MISSING: unlink(path); break;
    case SF_UNREADABLE:
        write_file(path, c->content, strlen(c->content));
        assert_int_equal(chmod(path, 0), 0);
        break;
    }
    run_result r;
    RUN(&r, NULL, "render", path, "-o", png, "--size", "16x16", "-q");
    if (c->kind == SF_UNREADABLE && geteuid() == 0) {
        /* root reads mode-000 files: the run must still end cleanly, but we
         * cannot expect a failure */
        chmod(path, 0600);
        free(path);
        free(png);
        result_free(&r);
        skip();
    }

    char want[4200];
    if (c->line > 0)
        snprintf(want, sizeof want, "patchline: %s:%d:", path, c->line);
    else
        snprintf(want, sizeof want, "patchline: %s:", path);
    expect_status(&r, 1);
    expect_contains("stderr", r.err, want);
    if (c->line == 0) {
        /* "FILE: message" - no line number for open/read failures */
        const char *after = strstr(r.err, want) + strlen(want);
        if (*after != ' ')
            fail_msg("expected \"%s message\", got:\n%s", want, r.err);
    }
    expect_empty("stdout", r.out, r.out_len);
    if (file_exists(png))
        fail_msg("a rejected scene still produced %s", png);
    if (c->kind == SF_UNREADABLE)
        chmod(path, 0600);
    free(path);
    free(png);
    result_free(&r);
}

/* ---------------------------------------------------------- successes */

static unsigned long be32(const unsigned char *p)
{
    return ((unsigned long)p[0] << 24) | ((unsigned long)p[1] << 16) | ((unsigned long)p[2] << 8) | p[3];
}

/* The PNG signature and the IHDR chunk that must follow it. */
static void check_png(const char *path, unsigned long w, unsigned long h, int depth, int colour_type)
{
    static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    size_t n;
    char *buf = slurp(path, &n);
    if (!buf)
        fail_msg("%s was not written", path);
    const unsigned char *p = (const unsigned char *)buf;
    if (n < 8 + 8 + 13 + 4 || memcmp(p, sig, 8) != 0) {
        free(buf);
        fail_msg("%s is not a PNG (%zu bytes)", path, n);
    }
    unsigned long len = be32(p + 8), gw = be32(p + 16), gh = be32(p + 20);
    int gd = p[24], gc = p[25];
    int is_ihdr = memcmp(p + 12, "IHDR", 4) == 0;
    free(buf);
    if (!is_ihdr || len != 13)
        fail_msg("%s: first chunk is not a 13-byte IHDR", path);
    if (gw != w || gh != h || gd != depth || gc != colour_type)
        fail_msg("%s: IHDR %lux%lu depth %d colour type %d, expected %lux%lu depth %d colour type %d", path, gw, gh, gd,
                 gc, w, h, depth, colour_type);
}

static void test_render_all_outputs_quiet(void **state)
{
    (void)state;
    char *png = path_in_tmp("t.png"), *depth = path_in_tmp("d.png"), *json = path_in_tmp("s.json");
    run_result r;
    RUN(&r, NULL, "render", "teapot", "-o", png, "--size", "64x48", "--depth-out", depth, "--stats", json, "-q");
    expect_status(&r, 0);
    expect_empty("stdout (with -q)", r.out, r.out_len);
    expect_empty("stderr", r.err, r.err_len);
    assert_true(file_size(png) > 0);
    assert_true(file_size(depth) > 0);
    assert_true(file_size(json) > 0);
    check_png(png, 64, 48, 8, 2);   /* 8-bit RGB */
    check_png(depth, 64, 48, 16, 0); /* 16-bit greyscale */
    size_t n;
    char *js = slurp(json, &n);
    assert_non_null(js);
    expect_contains(json, js, "\"covered_pixels\"");
    expect_contains(json, js, "\"splits\"");
    free(js);
    unlink(png);
    unlink(depth);
    unlink(json);
    free(png);
    free(depth);
    free(json);
    result_free(&r);
}

/* --projection: exact is the default and sets su.projection (the JSON says
 * which); affine draws another image; compare in exact mode puts rtl's corners
 * at the quantisation level of the true image, and affine at the paper's
 * approximation (over a pixel away on the teapot at 256x256). */
static void test_projection_option(void **state)
{
    (void)state;
    char *a = path_in_tmp("pa.png"), *e = path_in_tmp("pe.png"), *d = path_in_tmp("pd.png");
    char *js = path_in_tmp("p.json"), *cj = path_in_tmp("pc.json");
    run_result r;
    RUN(&r, NULL, "render", "teapot", "--size", "96x72", "-o", d, "--stats", js, "-q");
    expect_status(&r, 0);
    result_free(&r);
    size_t n;
    char *txt = slurp(js, &n);
    assert_non_null(txt);
    expect_contains(js, txt, "\"muls\"");
    free(txt);
    RUN(&r, NULL, "render", "teapot", "--size", "96x72", "--projection", "exact", "-o", e, "-q");
    expect_status(&r, 0);
    result_free(&r);
    RUN(&r, NULL, "render", "teapot", "--size", "96x72", "--projection", "affine", "-o", a, "-q");
    expect_status(&r, 0);
    result_free(&r);
    size_t na, ne, nd;
    char *pa = slurp(a, &na), *pe = slurp(e, &ne), *pd = slurp(d, &nd);
    assert_true(nd == ne && memcmp(pd, pe, nd) == 0); /* exact is the default */
    assert_true(na != ne || memcmp(pa, pe, na) != 0); /* affine is another image */
    free(pa);
    free(pe);
    free(pd);
    const char *modes[2] = {"exact", "affine"};
    for (int m = 0; m < 2; m++) {
        RUN(&r, NULL, "compare", "teapot", "--size", "256x256", "--projection", modes[m], "--json", cj);
        expect_status(&r, 0);
        result_free(&r);
        txt = slurp(cj, &n);
        assert_non_null(txt);
        const char *k = strstr(txt, "\"vertex_err_max_px\"");
        assert_non_null(k);
        double v = strtod(strchr(k, ':') + 1, NULL);
        const char *b = strstr(txt, "\"bound_violations\"");
        assert_non_null(b);
        assert_true(strtod(strchr(b, ':') + 1, NULL) == 0.0);
        if (m == 0)
            assert_true(v < 0.05);
        else
            assert_true(v > 0.5);
        free(txt);
    }
    unlink(a);
    unlink(e);
    unlink(d);
    unlink(js);
    unlink(cj);
    free(a);
    free(e);
    free(d);
    free(js);
    free(cj);
}

static void test_render_summary(void **state)
{
    (void)state;
    char *png = path_in_tmp("summary.png");
    run_result r;
    RUN(&r, NULL, "render", "teapot", "-o", png, "--size", "64x48");
    expect_status(&r, 0);
    expect_contains("stdout", r.out, "covered_pixels");
    expect_contains("stdout", r.out, png); /* names what it wrote */
    expect_empty("stderr (not a tty: no progress)", r.err, r.err_len);
    int lines = 0;
    for (size_t i = 0; i < r.out_len; i++)
        lines += r.out[i] == '\n';
    if (lines > 24)
        fail_msg("summary is %d lines, should fit on one 24-line screen:\n%s", lines, r.out);
    check_png(png, 64, 48, 8, 2);
    unlink(png);
    free(png);
    result_free(&r);
}

static void test_print_hw(void **state)
{
    (void)state;
    run_result r;
    RUN(&r, NULL, "render", "--print-hw", "--hw-set", "su.adders=32", "--hw-set", "fifo.sg_zb=9");
    expect_status(&r, 0);
    expect_contains("stdout", r.out, "[su]");
    expect_contains("stdout", r.out, "adders = 32");
    expect_contains("stdout", r.out, "sg_zb = 9");
    expect_contains("stdout", r.out, "clock_hz = 100000000");
    /* The printed description reads back to the same description. */
    char *ini = path_in_tmp("hw.ini");
    write_file(ini, r.out, r.out_len);
    run_result r2;
    RUN(&r2, NULL, "render", "--print-hw", "--hw", ini);
    expect_status(&r2, 0);
    assert_int_equal(r2.out_len, r.out_len);
    assert_memory_equal(r2.out, r.out, r.out_len);
    result_free(&r2);
    /* An error in the file names the file and its line. */
    static const char bad[] = "[su]\nadders = 8\nadderz = 3\n";
    write_file(ini, bad, sizeof bad - 1);
    RUN(&r2, NULL, "render", "teapot", "--hw", ini, "-o", "/dev/null");
    expect_status(&r2, 1);
    char want[4200];
    snprintf(want, sizeof want, "patchline: %s:3: unknown key 'su.adderz'", ini);
    expect_contains("stderr", r2.err, want);
    result_free(&r2);
    unlink(ini);
    free(ini);
    result_free(&r);
}

static void test_depth_limit_warning(void **state)
{
    (void)state;
    run_result r;
    RUN(&r, NULL, "render", "teapot", "-o", "/dev/null", "--size", "64x64", "-q", "--hw-set", "su.max_depth=3");
    expect_status(&r, 0);
    expect_contains("stderr", r.err, "warning");
    expect_contains("stderr", r.err, "depth limit (3)");
    result_free(&r);
}

static void test_rtl_stats(void **state)
{
    (void)state;
    char *png = path_in_tmp("rtl.png"), *json = path_in_tmp("rtl.json");
    run_result r;
    RUN(&r, NULL, "render", "teapot", "-o", png, "--size", "96x64", "--stats", json, "--hw-set", "zb.pixels_per_clock=2");
    expect_status(&r, 0);
    expect_contains("stdout", r.out, "engine rtl");
    expect_contains("stdout", r.out, "hardware:");
    size_t n;
    char *js = slurp(json, &n);
    assert_non_null(js);
    static const char *const keys[] = {"\"cycles_total\"", "\"clock_hz\"", "\"fps\"", "\"units\"", "\"stall_out\"",
                                       "\"memory\"", "\"framebuffer\"", "\"fifos\"", "\"overflow\"",
                                       "\"cycles_lower_bound\"", "\"efficiency\""};
    for (size_t k = 0; k < sizeof keys / sizeof keys[0]; k++)
        expect_contains(json, js, keys[k]);
    free(js);
    /* The float engine writes no hardware keys. */
    run_result r2;
    RUN(&r2, NULL, "render", "teapot", "-o", png, "--size", "96x64", "--stats", json, "--engine", "float", "-q");
    expect_status(&r2, 0);
    js = slurp(json, &n);
    assert_non_null(js);
    assert_null(strstr(js, "\"cycles_total\""));
    expect_contains(json, js, "\"engine\":\"float\"");
    free(js);
    result_free(&r2);
    unlink(png);
    unlink(json);
    free(png);
    free(json);
    result_free(&r);
}

static void test_default_output_name(void **state)
{
    (void)state;
    char *dir = path_in_tmp("cwd");
    assert_true(mkdir(dir, 0700) == 0 || errno == EEXIST);
    char *png = path_in_tmp("cwd/teapot.png");
    unlink(png);
    run_result r;
    RUN(&r, dir, "render", "teapot", "--size", "32x24", "-q");
    expect_status(&r, 0);
    expect_empty("stdout", r.out, r.out_len);
    expect_empty("stderr", r.err, r.err_len);
    if (!file_exists(png))
        fail_msg("no -o: expected %s", png);
    check_png(png, 32, 24, 8, 2);
    unlink(png);
    free(png);
    free(dir);
    result_free(&r);
}

static void test_output_dir_missing(void **state)
{
    (void)state;
    char *png = path_in_tmp("no-such-dir/out.png");
    run_result r;
    RUN(&r, NULL, "render", "teapot", "-o", png, "--size", "16x16", "-q");
    expect_status(&r, 1);
    char want[4200];
    snprintf(want, sizeof want, "patchline: %s:", png);
    expect_contains("stderr", r.err, want);
    expect_empty("stdout", r.out, r.out_len);
    free(png);
    result_free(&r);
}

static void test_depth_dir_missing(void **state)
{
    (void)state;
    char *png = path_in_tmp("ok.png"), *depth = path_in_tmp("no-such-dir/d.png");
    run_result r;
    RUN(&r, NULL, "render", "teapot", "-o", png, "--depth-out", depth, "--size", "16x16", "-q");
    expect_status(&r, 1);
    char want[4200];
    snprintf(want, sizeof want, "patchline: %s:", depth);
    expect_contains("stderr", r.err, want);
    unlink(png);
    free(png);
    free(depth);
    result_free(&r);
}

static void test_stats_dir_missing(void **state)
{
    (void)state;
    char *png = path_in_tmp("ok2.png"), *json = path_in_tmp("no-such-dir/s.json");
    run_result r;
    RUN(&r, NULL, "render", "teapot", "-o", png, "--stats", json, "--size", "16x16", "-q");
    expect_status(&r, 1);
    char want[4200];
    snprintf(want, sizeof want, "patchline: %s:", json);
    expect_contains("stderr", r.err, want);
    unlink(png);
    free(png);
    free(json);
    result_free(&r);
}

static const char *const builtin_scenes[] = {"teapot", "teapot28", "teacup", "teaspoon"};
#define N_BUILTINS (sizeof builtin_scenes / sizeof builtin_scenes[0])

static void test_builtin(void **state)
{
    const char *name = *state;
    char fname[64];
    snprintf(fname, sizeof fname, "builtin-%s.png", name);
    char *png = path_in_tmp(fname);
    run_result r;
    RUN(&r, NULL, "render", name, "-o", png, "--size", "32x32", "-q");
    expect_status(&r, 0);
    expect_empty("stdout", r.out, r.out_len);
    expect_empty("stderr", r.err, r.err_len);
    check_png(png, 32, 32, 8, 2);
    unlink(png);
    free(png);
    result_free(&r);
}

/* ---------------------------------------------------------------- the PNG encoded as the frame is drawn */

static int dir_entries(const char *dir)
{
    DIR *d = opendir(dir);
    assert_non_null(d);
    int n = 0;
    for (struct dirent *e; (e = readdir(d));)
        n += strcmp(e->d_name, ".") && strcmp(e->d_name, "..");
    closedir(d);
    return n;
}

static void expect_file_bytes(const char *path, const char *want, size_t want_len)
{
    size_t len;
    char *got = slurp(path, &len);
    if (!got)
        fail_msg("%s: missing", path);
    if (len != want_len || memcmp(got, want, len))
        fail_msg("%s: %zu bytes, not the %zu expected", path, len, want_len);
    free(got);
}

/* Engine rtl hands rows to the PNG encoder as LO finishes them, and the file
 * is written beside -o under a temporary name, then renamed over it. The file
 * holds the bytes the frame written after the render would have (-o -, which
 * is written after it), with and without sub-scan-line samples, and for an
 * engine that announces no rows (float); an existing file keeps its mode; a
 * failed frame leaves the old file and no temporary; a symbolic link stays a
 * link, and the file it names is written. */
static void test_png_while_drawn(void **state)
{
    (void)state;
    char *dir = path_in_tmp("png-stream"), *png = path_in_tmp("png-stream/a.png");
    char *link = path_in_tmp("png-stream/link.png"), *json = path_in_tmp("png-stream.json");
    assert_true(mkdir(dir, 0700) == 0 || errno == EEXIST);
    mode_t um = umask(0);
    umask(um);
    /* engine, size, and an optional key */
    static const char *const cases[][3] = {
        {"rtl", "256x192", NULL},
        {"rtl", "128x96", "zb.aa_samples=2"},
        {"float", "128x96", NULL},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        const char *const *c = cases[k];
        if (k == 1)
            assert_int_equal(chmod(png, 0640), 0);
        run_result a, b;
        const char *to_file[] = {"render", "teapot", "--engine", c[0], "--size", c[1], "-q", "-o", png, "--hw-set", c[2], NULL};
        const char *to_out[] = {"render", "teapot", "--engine", c[0], "--size", c[1], "-q", "-o", "-", "--hw-set", c[2], NULL};
        if (!c[2])
            to_file[9] = to_out[9] = NULL; /* no key: the list ends before --hw-set */
        run_cli_v(&a, NULL, to_file);
        expect_status(&a, 0);
        run_cli_v(&b, NULL, to_out);
        expect_status(&b, 0);
        expect_file_bytes(png, b.out, b.out_len);
        assert_int_equal(dir_entries(dir), 1);
        struct stat st;
        assert_int_equal(stat(png, &st), 0);
        assert_int_equal(st.st_mode & 0777, k == 0 ? (0666 & ~um) : 0640);
        result_free(&a);
        result_free(&b);
    }
    /* a failed frame: half the frame's cycles (sim.cycle_cap) */
    run_result r;
    RUN(&r, NULL, "render", "teapot", "--size", "256x192", "-q", "-o", "/dev/null", "--stats", json);
    expect_status(&r, 0);
    result_free(&r);
    size_t jl;
    char *js = slurp(json, &jl);
    assert_non_null(js);
    const char *ct = strstr(js, "\"cycles_total\":");
    assert_non_null(ct);
    unsigned long long total = strtoull(ct + strlen("\"cycles_total\":"), NULL, 10);
    free(js);
    assert_true(total > 1000);
    char cap[64];
    snprintf(cap, sizeof cap, "sim.cycle_cap=%llu", total / 2);
    write_file(png, "old", 3);
    RUN(&r, NULL, "render", "teapot", "--size", "256x192", "-q", "-o", png, "--hw-set", cap);
    expect_status(&r, 1);
    expect_contains("stderr", r.err, "sim.cycle_cap");
    expect_file_bytes(png, "old", 3);
    assert_int_equal(dir_entries(dir), 1);
    result_free(&r);
    /* a symbolic link */
    assert_int_equal(symlink("a.png", link), 0);
    RUN(&r, NULL, "render", "teapot", "--size", "32x24", "-q", "-o", link);
    expect_status(&r, 0);
    struct stat st;
    assert_int_equal(lstat(link, &st), 0);
    assert_true(S_ISLNK(st.st_mode));
    check_png(png, 32, 24, 8, 2);
    assert_int_equal(dir_entries(dir), 2);
    result_free(&r);
    unlink(link);
    unlink(png);
    unlink(json);
    rmdir(dir);
    free(dir);
    free(png);
    free(link);
    free(json);
}

/* A render stopped by a signal while the PNG is being encoded removes the
 * temporary file and dies of the signal; the old file stays. The frame is
 * slow on purpose (every clock ticked at 2048x2048), and the signal goes as
 * soon as the temporary file is there. */
static void test_png_signal(void **state)
{
    (void)state;
    char *dir = path_in_tmp("png-signal"), *png = path_in_tmp("png-signal/s.png");
    assert_true(mkdir(dir, 0700) == 0 || errno == EEXIST);
    write_file(png, "old", 3);
    static const int sigs[] = {SIGTERM, SIGINT};
    for (size_t k = 0; k < sizeof sigs / sizeof sigs[0]; k++) {
        pid_t pid = fork();
        assert_true(pid >= 0);
        if (pid == 0) {
            int fd = open("/dev/null", O_RDWR);
            if (fd >= 0) {
                dup2(fd, 0);
                dup2(fd, 1);
                dup2(fd, 2);
            }
            execl(g_cli, g_cli, "render", "teapot", "--size", "2048x2048", "-q", "--hw-set", "sim.skip=0", "-o", png,
                  (char *)NULL);
            _exit(127);
        }
        int seen = 0;
        for (int t = 0; t < 20000 && !seen; t++) { /* up to 20 s for the file to appear */
            seen = dir_entries(dir) > 1;
            if (!seen)
                nanosleep(&(struct timespec){0, 1000000}, NULL);
        }
        assert_true(seen);
        assert_int_equal(kill(pid, sigs[k]), 0);
        int st = 0;
        assert_int_equal(waitpid(pid, &st, 0), pid);
        assert_true(WIFSIGNALED(st));
        assert_int_equal(WTERMSIG(st), sigs[k]);
        assert_int_equal(dir_entries(dir), 1);
        expect_file_bytes(png, "old", 3);
    }
    unlink(png);
    rmdir(dir);
    free(dir);
    free(png);
}

/* ---------------------------------------------------------------- main */

int main(void)
{
    enum { N_FIXED = 17 }; /* the tests PL_TEST_LIST lists below */
    size_t total = N_FIXED + N_ERROR_CASES + N_SCENE_CASES + N_BUILTINS;
    struct CMUnitTest *tests = calloc(total, sizeof *tests);
    static char builtin_names[N_BUILTINS][48];
    if (!tests)
        return 1;
    size_t n = PL_TEST_LIST(tests, N_FIXED, test_no_args, test_help, test_version, test_unknown_subcommand,
                            test_render_help, test_print_hw, test_rtl_stats, test_depth_limit_warning,
                            test_render_all_outputs_quiet, test_render_summary, test_projection_option,
                            test_default_output_name, test_output_dir_missing, test_depth_dir_missing,
                            test_stats_dir_missing, test_png_while_drawn, test_png_signal);
    for (size_t k = 0; k < N_ERROR_CASES; k++) {
        struct CMUnitTest t = {error_cases[k].name, test_error_case, NULL, NULL, NULL};
        t.initial_state = (void *)(uintptr_t)&error_cases[k];
        tests[n++] = t;
    }
    for (size_t k = 0; k < N_SCENE_CASES; k++) {
        struct CMUnitTest t = {scene_cases[k].name, test_scene_case, NULL, NULL, NULL};
        t.initial_state = (void *)(uintptr_t)&scene_cases[k];
        tests[n++] = t;
    }
    for (size_t k = 0; k < N_BUILTINS; k++) {
        snprintf(builtin_names[k], sizeof builtin_names[k], "builtin: %s at 32x32", builtin_scenes[k]);
        struct CMUnitTest t = {builtin_names[k], test_builtin, NULL, NULL, NULL};
        t.initial_state = (void *)(uintptr_t)builtin_scenes[k];
        tests[n++] = t;
    }
    int failed = _cmocka_run_group_tests("cli", tests, n, group_setup, group_teardown);
    free(tests);
    return failed;
}
