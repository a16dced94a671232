/* bench_suite.c - the profiling suite: modelled cycles and memory traffic of
 * engine rtl, host time of both engines, and how each scales.
 *
 *   bench_suite [OUTDIR]        default OUTDIR: build/bench-out
 *
 * a) resolution sweep: teapot, teacup, teaspoon at 256..2048 square;
 * b) patch-count sweep: random:N:1 for N = 10 .. 100000 at 512x512;
 * c) memory traffic of the teapot at 512 against the minimum, and a sweep of
 *    ps.buffer x su.stack_depth;
 * d) scaling exponents (least-squares slopes on log-log axes) with verdicts
 *    computed against the algorithm's prediction;
 * e) CSV files and, when gnuplot is on PATH, PNG plots in OUTDIR.
 *
 * Host times are engine_stats_t.time_ns (the engine's render call, no PNG),
 * medians of R runs with the two engines interleaved, since the machine is
 * shared. The table goes to stdout and OUTDIR/summary.txt, progress to stderr.
 * Modelled counts are deterministic: every repeat must give the same cycles.
 */
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <spawn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include "bench_util.h"
#include "synth.h"

extern char **environ;

#define MAX_REPS 8
#define OUTDIR_MAX 3000

/* One measured configuration. */
typedef struct row {
    char scene[40];
    int size;                 /* square frame, pixels per side */
    uint64_t patches;         /* host patches given to the engine */
    int reps;
    uint64_t cycles, lower_bound, covered;
    int bound_unit;           /* rtl_unit_names index, RTL_NUNITS = the bus */
    uint64_t rd[MEM_NPORTS], wr[MEM_NPORTS];
    uint32_t piece_bytes;     /* rtl_piece_bytes of the effective config */
    ps_stats_t ps;            /* PS: sorted, patch_reads, written_back, returned, onchip_inserts */
    su_stats_t su;            /* SU: the stack's spills and fills */
    int ps_buffer, stack_depth;
    uint64_t clock_hz;
    double rtl_ms, flt_ms;    /* medians; flt_ms < 0 when not measured */
} row_t;

static uint64_t row_bytes(const row_t *r)
{
    uint64_t b = 0;
    for (int p = 0; p < MEM_NPORTS; p++)
        b += r->rd[p] + r->wr[p];
    return b;
}

static double row_eff(const row_t *r) { return r->cycles ? (double)r->lower_bound / (double)r->cycles : 0.0; }
static double row_mcps(const row_t *r) { return r->rtl_ms > 0 ? r->cycles / (r->rtl_ms * 1e-3) / 1e6 : 0.0; }
static double row_fps(const row_t *r) { return r->rtl_ms > 0 ? 1e3 / r->rtl_ms : 0.0; }
static const char *row_bound(const row_t *r)
{
    return r->bound_unit >= 0 && r->bound_unit < RTL_NUNITS ? rtl_unit_names[r->bound_unit] : "bus";
}

/* ---- output: the table goes to stdout and summary.txt alike ---- */

static FILE *g_summary;

static void out(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static void out(const char *fmt, ...)
{
    va_list ap, aq;
    va_start(ap, fmt);
    va_copy(aq, ap);
    vprintf(fmt, ap);
    if (g_summary)
        vfprintf(g_summary, fmt, aq);
    va_end(aq);
    va_end(ap);
}


/* ---- measuring ---- */

/* One render of ss with eng into fb, st zeroed first with engine rtl's
 * counters at rs, and the engine's time in *ms. Returns 0, or 1 with a
 * message naming label, size and the engine. */
static int timed_render(const engine_t *eng, const screen_scene_t *ss, const camera_t *cam, const render_opts_t *o,
                        framebuffer_t *fb, engine_stats_t *st, rtl_stats_t *rs, const char *label, int size, double *ms)
{
    pl_diag_t d;
    memset(&d, 0, sizeof d);
    memset(st, 0, sizeof *st);
    rtl_stats_attach(st, rs);
    if (eng->render(ss, cam, o, fb, st, &d)) {
        fprintf(stderr, "bench_suite: %s at %d: engine %s: %s\n", label, size, eng->name, d.msg);
        return 1;
    }
    *ms = (double)st->time_ns * 1e-6;
    return 0;
}

/* Render s at size x size, reps times with engine rtl (cfg) and, if with_float,
 * as often with engine float, interleaved. Returns 0, or 1 with a message. */
static int measure(const scene_t *s, const char *label, int size, int reps, const rtl_config_t *cfg,
                   int with_float, row_t *r)
{
    memset(r, 0, sizeof *r);
    snprintf(r->scene, sizeof r->scene, "%s", label);
    r->size = size;
    r->reps = reps;
    r->flt_ms = -1.0;
    view_t v;
    memset(&v, 0, sizeof v);
    v.width = v.height = size;
    camera_default_view(s, &v);
    camera_t cam;
    screen_scene_t ss;
    pl_diag_t d;
    memset(&d, 0, sizeof d);
    if (camera_init(&cam, &v, &d) || camera_project_scene(&cam, s, &ss, &d)) {
        fprintf(stderr, "bench_suite: %s: %s\n", label, d.msg);
        return 1;
    }
    framebuffer_t fb;
    if (fb_alloc(&fb, size, size)) {
        screen_scene_free(&ss);
        fprintf(stderr, "bench_suite: %s: out of memory for the framebuffer\n", label);
        return 1;
    }
    render_opts_t o;
    render_opts_default(&o);
    rtl_opts_t x;
    rtl_opts_init(&x, cfg);
    o.ext = &x.ext;
    double t_rtl[MAX_REPS], t_flt[MAX_REPS];
    int rc = 0;
    for (int k = 0; k < reps && !rc; k++) {
        engine_stats_t st;
        rtl_stats_t rs;
        if (timed_render(&engine_rtl, &ss, &cam, &o, &fb, &st, &rs, label, size, &t_rtl[k])) {
            rc = 1;
            break;
        }
        if (k > 0 && rs.hw.cycles_total != r->cycles) {
            fprintf(stderr, "bench_suite: %s at %d: cycles differ between repeats (%llu, %llu)\n", label, size,
                    (unsigned long long)r->cycles, (unsigned long long)rs.hw.cycles_total);
            rc = 1;
            break;
        }
        r->patches = st.patches;
        r->cycles = rs.hw.cycles_total;
        r->lower_bound = rs.hw.lower_bound;
        r->bound_unit = rs.hw.bound_unit;
        r->covered = st.covered_pixels;
        for (int p = 0; p < MEM_NPORTS; p++) {
            r->rd[p] = rs.hw.mem[p].read_bytes;
            r->wr[p] = rs.hw.mem[p].write_bytes;
        }
        r->piece_bytes = rtl_piece_bytes(&rs.hw_cfg);
        r->ps = rs.hw.ps;
        r->su = rs.hw.su;
        r->ps_buffer = rs.hw_cfg.ps_buffer;
        r->stack_depth = rs.hw_cfg.su_stack_depth;
        r->clock_hz = rs.hw_cfg.clock_hz;
        if (with_float && timed_render(&engine_float, &ss, &cam, &o, &fb, &st, &rs, label, size, &t_flt[k])) {
            rc = 1;
            break;
        }
    }
    if (!rc) {
        r->rtl_ms = bench_median_d(t_rtl, reps);
        if (with_float)
            r->flt_ms = bench_median_d(t_flt, reps);
    }
    fb_free(&fb);
    screen_scene_free(&ss);
    return rc;
}

static void progress(const char *what, const row_t *r)
{
    fprintf(stderr, "bench_suite: %-12s %-16s %5dx%-5d %9llu cycles  rtl %9.2f ms", what, r->scene, r->size, r->size,
            (unsigned long long)r->cycles, r->rtl_ms);
    if (r->flt_ms >= 0)
        fprintf(stderr, "  float %8.2f ms", r->flt_ms);
    fprintf(stderr, "  (%d run%s)\n", r->reps, r->reps == 1 ? "" : "s");
}

/* ---- tables and CSV ---- */

static void table_head(void)
{
    out("%-16s %5s %7s %4s %10s %5s %-4s %8s %10s %10s %9s %9s %9s %9s %9s %9s %9s %6s %8s %7s\n", "scene",
        "size", "patches", "R", "cycles", "eff", "bnd", "covered", "bytes_rd", "bytes_wr", "patch_rd", "patch_wr",
        "spill_rd", "spill_wr", "fb_wr", "rtl_ms", "float_ms", "ratio", "Mcyc/s", "fps");
}

static void table_row(const row_t *r)
{
    uint64_t rd = 0, wr = 0;
    for (int p = 0; p < MEM_NPORTS; p++) {
        rd += r->rd[p];
        wr += r->wr[p];
    }
    out("%-16s %5d %7llu %4d %10llu %5.3f %-4s %8llu %10llu %10llu %9llu %9llu %9llu %9llu %9llu %9.2f %9.2f "
        "%6.2f %8.2f %7.1f\n",
        r->scene, r->size, (unsigned long long)r->patches, r->reps, (unsigned long long)r->cycles, row_eff(r),
        row_bound(r), (unsigned long long)r->covered, (unsigned long long)rd, (unsigned long long)wr,
        (unsigned long long)r->rd[MEM_PATCH], (unsigned long long)r->wr[MEM_PATCH],
        (unsigned long long)r->rd[MEM_SPILL], (unsigned long long)r->wr[MEM_SPILL],
        (unsigned long long)r->wr[MEM_FB], r->rtl_ms, r->flt_ms, r->flt_ms > 0 ? r->rtl_ms / r->flt_ms : 0.0,
        row_mcps(r), row_fps(r));
}

/* CSV column numbers (1-based) used by the gnuplot scripts below. */
enum { CSV_SCENE = 1, CSV_SIZE, CSV_PATCHES, CSV_REPS, CSV_CYCLES, CSV_LB, CSV_EFF, CSV_BOUND, CSV_COVERED,
       CSV_RD, CSV_WR, CSV_TOTAL, CSV_PATCH_RD, CSV_PATCH_WR, CSV_SPILL_RD, CSV_SPILL_WR, CSV_FB_RD,
       CSV_FB_WR, CSV_RTL_MS, CSV_FLT_MS, CSV_RATIO, CSV_MCPS, CSV_FPS, CSV_MODEL_FPS };

static int write_rows_csv(const char *path, const row_t *rows, int n)
{
    FILE *f = fopen(path, "w");
    if (!f) {
        fprintf(stderr, "bench_suite: cannot write %s: %s\n", path, strerror(errno));
        return 1;
    }
    fprintf(f, "scene,size,patches,reps,cycles,lower_bound,efficiency,bound_unit,covered_pixels,bytes_read,"
               "bytes_written,bytes_total,patch_read,patch_write,spill_read,spill_write,fb_read,fb_write,"
               "rtl_ms,float_ms,rtl_float_ratio,sim_mcycles_per_host_s,host_fps,model_fps\n");
    for (int k = 0; k < n; k++) {
        const row_t *r = &rows[k];
        uint64_t rd = 0, wr = 0;
        for (int p = 0; p < MEM_NPORTS; p++) {
            rd += r->rd[p];
            wr += r->wr[p];
        }
        fprintf(f, "%s,%d,%llu,%d,%llu,%llu,%.6f,%s,%llu,%llu,%llu,%llu,%llu,%llu,%llu,%llu,%llu,%llu,%.4f,%.4f,"
                   "%.4f,%.4f,%.3f,%.3f\n",
                r->scene, r->size, (unsigned long long)r->patches, r->reps, (unsigned long long)r->cycles,
                (unsigned long long)r->lower_bound, row_eff(r), row_bound(r), (unsigned long long)r->covered,
                (unsigned long long)rd, (unsigned long long)wr, (unsigned long long)(rd + wr),
                (unsigned long long)r->rd[MEM_PATCH], (unsigned long long)r->wr[MEM_PATCH],
                (unsigned long long)r->rd[MEM_SPILL], (unsigned long long)r->wr[MEM_SPILL],
                (unsigned long long)r->rd[MEM_FB], (unsigned long long)r->wr[MEM_FB], r->rtl_ms, r->flt_ms,
                r->flt_ms > 0 ? r->rtl_ms / r->flt_ms : 0.0, row_mcps(r), row_fps(r),
                r->cycles ? (double)r->clock_hz / (double)r->cycles : 0.0);
    }
    if (fclose(f) != 0) {
        fprintf(stderr, "bench_suite: cannot write %s: %s\n", path, strerror(errno));
        return 1;
    }
    return 0;
}

/* ---- scaling exponents ---- */

/* Least-squares slope of log y against log x. */
static double loglog_slope(const double *x, const double *y, int n)
{
    double mx = 0, my = 0;
    for (int k = 0; k < n; k++) {
        mx += log(x[k]);
        my += log(y[k]);
    }
    mx /= n;
    my /= n;
    double sxy = 0, sxx = 0;
    for (int k = 0; k < n; k++) {
        double dx = log(x[k]) - mx;
        sxy += dx * (log(y[k]) - my);
        sxx += dx * dx;
    }
    return sxx > 0 ? sxy / sxx : NAN;
}

typedef struct expo {
    char name[96];
    char x[24], y[24];
    double k;                 /* the exponent */
    double k_first, k_last;   /* local slopes of the first and last segment */
    double fixed_share;       /* y = a + b x fitted in linear space: a / y(x_min), 0 if a <= 0 */
    double lo, hi;            /* the predicted range */
    int ok;
    char verdict[640];
} expo_t;

/* Fit, then judge against [lo, hi]. cyc: the modelled-cycles exponent of the
 * same sweep when e is a host-time exponent (NULL otherwise), to tell a host
 * effect from the model's own scaling. */
static void expo_fit(expo_t *e, const double *x, const double *y, int n, double lo, double hi, const expo_t *cyc)
{
    e->k = loglog_slope(x, y, n);
    e->k_first = loglog_slope(x, y, 2);
    e->k_last = loglog_slope(x + n - 2, y + n - 2, 2);
    e->lo = lo;
    e->hi = hi;
    /* linear least squares y = a + b x */
    double mx = 0, my = 0;
    for (int k = 0; k < n; k++) {
        mx += x[k];
        my += y[k];
    }
    mx /= n;
    my /= n;
    double sxy = 0, sxx = 0;
    for (int k = 0; k < n; k++) {
        sxy += (x[k] - mx) * (y[k] - my);
        sxx += (x[k] - mx) * (x[k] - mx);
    }
    double b = sxx > 0 ? sxy / sxx : 0, a = my - b * mx;
    double xmin = x[0];
    for (int k = 1; k < n; k++)
        xmin = fmin(xmin, x[k]);
    double y0 = a + b * xmin;
    e->fixed_share = a > 0 && y0 > 0 ? a / y0 : 0.0;
    e->ok = e->k >= lo && e->k <= hi;
    char *v = e->verdict;
    size_t cap = sizeof e->verdict, l;
    if (e->ok) {
        snprintf(v, cap, "as predicted (%.2f in [%.2f, %.2f]; local slope %.2f -> %.2f)", e->k, lo, hi, e->k_first,
                 e->k_last);
    } else if (e->k < lo && e->k_last >= lo) {
        snprintf(v, cap, "below prediction overall, but the local slope rises %.2f -> %.2f: a cost that does not "
                         "grow with %s dominates the low end",
                 e->k_first, e->k_last, e->x);
        l = strlen(v);
        if (e->fixed_share > 0.0)
            snprintf(v + l, cap - l, " (fit y = a + b*x: a is %.0f%% of y at the smallest x)",
                     100.0 * e->fixed_share);
        l = strlen(v);
        if (e->k_last <= hi)
            snprintf(v + l, cap - l, "; linear at the high end");
    } else if (e->k < lo) {
        snprintf(v, cap, "below prediction: sub-linear throughout (local slope %.2f -> %.2f): the cost per unit of "
                         "x = %s falls as x grows",
                 e->k_first, e->k_last, e->x);
        l = strlen(v);
        if (e->fixed_share > 0.0)
            snprintf(v + l, cap - l, "; a part that does not grow with x (fit y = a + b*x: a is %.0f%% of y at the "
                                     "smallest x) still weighs at the top",
                     100.0 * e->fixed_share);
    } else {
        snprintf(v, cap, "above prediction: the cost per unit of x = %s grows with x (local slope %.2f -> %.2f)",
                 e->x, e->k_first, e->k_last);
    }
    if (cyc) {
        /* host time / cycles: compare the two exponents, overall and at the top */
        l = strlen(v);
        double d = e->k - cyc->k, dl = e->k_last - cyc->k_last;
        if (d > 0.1)
            snprintf(v + l, cap - l, "; cycles scale with %.2f, so host time per simulated cycle grows with x: a "
                                     "host effect (working set, caches), not the model",
                     cyc->k);
        else if (d < -0.1)
            snprintf(v + l, cap - l, "; cycles scale with %.2f, so host time per simulated cycle falls as x grows "
                                     "(per-frame host costs and skipped quiet stretches weigh less)",
                     cyc->k);
        else
            snprintf(v + l, cap - l, "; cycles scale alike (%.2f)", cyc->k);
        l = strlen(v);
        if (dl > 0.15)
            snprintf(v + l, cap - l, "; at the top the host's local slope %.2f exceeds the cycles' %.2f: the host "
                                     "slows per simulated cycle there",
                     e->k_last, cyc->k_last);
    }
}

/* ---- files and gnuplot ---- */

static int mkdir_p(const char *dir)
{
    char buf[OUTDIR_MAX + 1];
    size_t n = strlen(dir);
    if (n == 0 || n > OUTDIR_MAX)
        return -1;
    memcpy(buf, dir, n + 1);
    for (size_t i = 1; i <= n; i++) {
        if (buf[i] == '/' || buf[i] == '\0') {
            char c = buf[i];
            buf[i] = '\0';
            if (mkdir(buf, 0777) != 0 && errno != EEXIST)
                return -1;
            buf[i] = c;
        }
    }
    struct stat st;
    return stat(dir, &st) == 0 && S_ISDIR(st.st_mode) ? 0 : -1;
}

/* The path of gnuplot if an executable one is on PATH (posix_spawnp searches
 * PATH the same way). */
static int have_gnuplot(void)
{
    const char *path = getenv("PATH");
    if (!path)
        return 0;
    char buf[4096];
    while (*path) {
        const char *c = strchr(path, ':');
        size_t n = c ? (size_t)(c - path) : strlen(path);
        if (n == 0)
            snprintf(buf, sizeof buf, "./gnuplot");
        else
            snprintf(buf, sizeof buf, "%.*s/gnuplot", (int)n, path);
        if (access(buf, X_OK) == 0)
            return 1;
        path += n + (c ? 1 : 0);
    }
    return 0;
}

/* Run gnuplot with the script on its stdin; no shell. Returns 0 on exit status 0. */
static int run_gnuplot(const char *script)
{
    int fds[2];
    if (pipe(fds) != 0)
        return -1;
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, fds[0], 0);
    posix_spawn_file_actions_addclose(&fa, fds[0]);
    posix_spawn_file_actions_addclose(&fa, fds[1]);
    char arg0[] = "gnuplot";
    char *argv[] = {arg0, NULL};
    pid_t pid;
    int rc = posix_spawnp(&pid, "gnuplot", &fa, NULL, argv, environ);
    posix_spawn_file_actions_destroy(&fa);
    close(fds[0]);
    if (rc != 0) {
        close(fds[1]);
        fprintf(stderr, "bench_suite: cannot start gnuplot: %s\n", strerror(rc));
        return -1;
    }
    /* A gnuplot that dies early must not kill us with SIGPIPE. */
    struct sigaction ign, old;
    memset(&ign, 0, sizeof ign);
    ign.sa_handler = SIG_IGN;
    sigaction(SIGPIPE, &ign, &old);
    size_t len = strlen(script), off = 0;
    while (off < len) {
        ssize_t w = write(fds[1], script + off, len - off);
        if (w < 0) {
            if (errno == EINTR)
                continue;
            break;
        }
        off += (size_t)w;
    }
    close(fds[1]);
    sigaction(SIGPIPE, &old, NULL);
    int status = 0;
    while (waitpid(pid, &status, 0) < 0)
        if (errno != EINTR)
            return -1;
    return WIFEXITED(status) && WEXITSTATUS(status) == 0 && off == len ? 0 : -1;
}

/* A growing script buffer. */
typedef struct sbuf {
    char *p;
    size_t n, cap;
    int oom;
} sbuf_t;

static void sb(sbuf_t *b, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void sb(sbuf_t *b, const char *fmt, ...)
{
    if (b->oom)
        return;
    for (;;) {
        va_list ap;
        va_start(ap, fmt);
        int m = vsnprintf(b->p ? b->p + b->n : NULL, b->p ? b->cap - b->n : 0, fmt, ap);
        va_end(ap);
        if (m < 0) {
            b->oom = 1;
            return;
        }
        if (b->p && b->n + (size_t)m < b->cap) {
            b->n += (size_t)m;
            return;
        }
        size_t ncap = (b->cap ? b->cap * 2 : 4096) + (size_t)m;
        char *np = realloc(b->p, ncap);
        if (!np) {
            b->oom = 1;
            return;
        }
        b->p = np;
        b->cap = ncap;
    }
}

static const char *const res_scenes[] = {"teapot", "teacup", "teaspoon"};
#define N_RES_SCENES 3
static const int res_sizes[] = {256, 512, 1024, 2048};
#define N_RES_SIZES 4
static const int res_reps[] = {5, 5, 3, 1};
static const int patch_ns[] = {10, 100, 1000, 10000, 100000};
#define N_PATCH_NS 5
#define PATCH_SIZE 512
static const int sweep_buffer[] = {0, 16, 64, 256, 1024};
#define N_SWEEP_BUFFER 5
static const int sweep_stack[] = {1, 4, 16};
#define N_SWEEP_STACK 3

static int plot_all(const char *od, const row_t *res, const row_t *pat)
{
    sbuf_t b = {0};
    sb(&b, "set terminal pngcairo size 1400,560 font 'Sans,10' noenhanced\n");
    sb(&b, "set datafile separator ','\nset grid\nset key top left\n");
    /* resolution: slope-1 reference lines through the teapot's smallest frame */
    sb(&b, "set output '%s/scaling_resolution.png'\n", od);
    sb(&b, "set multiplot layout 1,2 title 'Resolution sweep 256..2048 (square): log-log, dashed = slope 1'\n");
    sb(&b, "set logscale xy\nset xlabel 'covered pixels'\nset ylabel 'modelled cycles per frame'\n");
    sb(&b, "plot ");
    for (int s = 0; s < N_RES_SCENES; s++)
        sb(&b, "'%s/resolution.csv' skip 1 using (strcol(%d) eq '%s' ? $%d : NaN):%d with linespoints lw 2 pt 7 "
               "lc %d title '%s', ",
           od, CSV_SCENE, res_scenes[s], CSV_COVERED, CSV_CYCLES, s + 1, res_scenes[s]);
    sb(&b, "%.6g*x with lines dt 2 lc 'gray' title 'slope 1'\n",
       (double)res[0].cycles / (double)res[0].covered);
    sb(&b, "set ylabel 'host time per frame (ms)'\nplot ");
    for (int s = 0; s < N_RES_SCENES; s++)
        sb(&b, "'%s/resolution.csv' skip 1 using (strcol(%d) eq '%s' ? $%d : NaN):%d with linespoints lw 2 pt 7 "
               "lc %d title '%s rtl', '' skip 1 using (strcol(%d) eq '%s' ? $%d : NaN):%d with linespoints dt 3 "
               "pt 6 lc %d title '%s float', ",
           od, CSV_SCENE, res_scenes[s], CSV_COVERED, CSV_RTL_MS, s + 1, res_scenes[s], CSV_SCENE, res_scenes[s],
           CSV_COVERED, CSV_FLT_MS, s + 1, res_scenes[s]);
    sb(&b, "%.6g*x with lines dt 2 lc 'gray' title 'slope 1'\n", res[0].rtl_ms / (double)res[0].covered);
    sb(&b, "unset multiplot\n");
    /* patches */
    sb(&b, "set output '%s/scaling_patches.png'\n", od);
    sb(&b, "set multiplot layout 1,2 title 'Patch-count sweep random:N:1 at %dx%d: log-log, dashed = slope 1 "
           "through N = 100'\n",
       PATCH_SIZE, PATCH_SIZE);
    sb(&b, "set xlabel 'patches N'\nset ylabel 'modelled cycles per frame'\n");
    sb(&b, "plot '%s/patches.csv' skip 1 using %d:%d with linespoints lw 2 pt 7 lc 1 title 'rtl cycles', "
           "%.6g*x with lines dt 2 lc 'gray' title 'slope 1'\n",
       od, CSV_PATCHES, CSV_CYCLES, (double)pat[1].cycles / (double)pat[1].patches);
    sb(&b, "set ylabel 'host time per frame (ms)'\n");
    sb(&b, "plot '%s/patches.csv' skip 1 using %d:%d with linespoints lw 2 pt 7 lc 1 title 'rtl', "
           "'' skip 1 using %d:%d with linespoints lw 2 pt 6 dt 3 lc 2 title 'float', "
           "%.6g*x with lines dt 2 lc 'gray' title 'slope 1'\n",
       od, CSV_PATCHES, CSV_RTL_MS, CSV_PATCHES, CSV_FLT_MS, pat[1].rtl_ms / (double)pat[1].patches);
    sb(&b, "unset multiplot\n");
    /* memory sweep: ps.buffer on a categorical axis, a line per stack depth */
    sb(&b, "set output '%s/memory_sweep.png'\n", od);
    sb(&b, "unset logscale\nset yrange [0:*]\nset key top right\n");
    sb(&b, "set multiplot layout 1,2 title 'Teapot %dx%d: ps.buffer x su.stack_depth'\n", PATCH_SIZE, PATCH_SIZE);
    sb(&b, "set xlabel 'ps.buffer (on-chip slots)'\nset xrange [-0.3:%d.3]\nset xtics (", N_SWEEP_BUFFER - 1);
    for (int k = 0; k < N_SWEEP_BUFFER; k++)
        sb(&b, "%s'%d' %d", k ? ", " : "", sweep_buffer[k], k);
    sb(&b, ")\nxi(v) = ");
    for (int k = 0; k < N_SWEEP_BUFFER; k++)
        sb(&b, "v == %d ? %d : ", sweep_buffer[k], k);
    sb(&b, "NaN\n");
    static const char *const ylab[2] = {"memory bytes per frame (read + write)", "modelled cycles per frame"};
    static const int ycol[2] = {3, 4}; /* memory_sweep.csv: ps_buffer, stack_depth, bytes_total, cycles */
    for (int p = 0; p < 2; p++) {
        sb(&b, "set ylabel '%s'\nplot ", ylab[p]);
        for (int s = 0; s < N_SWEEP_STACK; s++)
            sb(&b, "%s'%s/memory_sweep.csv' skip 1 using ($2 == %d ? xi($1) : NaN):%d with linespoints lw 2 pt 7 "
                   "lc %d title 'su.stack_depth %d'",
               s ? ", " : "", od, sweep_stack[s], ycol[p], s + 1, sweep_stack[s]);
        sb(&b, "\n");
    }
    sb(&b, "unset multiplot\n");
    if (b.oom) {
        free(b.p);
        fprintf(stderr, "bench_suite: out of memory for the gnuplot script\n");
        return -1;
    }
    int rc = run_gnuplot(b.p);
    free(b.p);
    return rc;
}

/* ---- main ---- */

int main(int argc, char **argv)
{
    setvbuf(stdout, NULL, _IOLBF, 0); /* the table as it grows, also under meson test -v */
    const char *od = argc > 1 ? argv[1] : "build/bench-out";
    if (argc > 2 || strcmp(od, "-h") == 0 || strcmp(od, "--help") == 0) {
        fprintf(stderr, "usage: bench_suite [OUTDIR]   (default build/bench-out)\n");
        return 2;
    }
    /* OUTDIR is quoted into gnuplot scripts: refuse what could break out. */
    if (!*od || strlen(od) > OUTDIR_MAX || strpbrk(od, "'\"\n\r`\\")) {
        fprintf(stderr, "bench_suite: OUTDIR must be a non-empty path without quotes, backslashes or "
                        "newlines\n");
        return 2;
    }
    if (mkdir_p(od) != 0) {
        fprintf(stderr, "bench_suite: cannot create %s: %s\n", od, strerror(errno));
        return 1;
    }
    char path[OUTDIR_MAX + 64];
    snprintf(path, sizeof path, "%s/summary.txt", od);
    g_summary = fopen(path, "w");
    if (!g_summary) {
        fprintf(stderr, "bench_suite: cannot write %s: %s\n", path, strerror(errno));
        return 1;
    }
    rtl_config_t cfg;
    rtl_config_default(&cfg);
    int fail = 0;

    /* a) resolution sweep */
    row_t res[N_RES_SCENES * N_RES_SIZES];
    out("== a) resolution sweep: engine rtl (modelled, default hardware) and host time of both engines\n");
    out("   medians of R runs; eff = cycles_lower_bound / cycles_total; bnd = the unit (or bus) that sets the "
        "bound;\n   bytes = modelled memory traffic per frame, per port; ratio = rtl/float host time\n");
    table_head();
    for (int s = 0; s < N_RES_SCENES && !fail; s++) {
        scene_t sc;
        if (scene_builtin(res_scenes[s], &sc)) {
            fprintf(stderr, "bench_suite: cannot build %s\n", res_scenes[s]);
            fail = 1;
            break;
        }
        for (int z = 0; z < N_RES_SIZES && !fail; z++) {
            row_t *r = &res[s * N_RES_SIZES + z];
            fail = measure(&sc, res_scenes[s], res_sizes[z], res_reps[z], &cfg, 1, r);
            if (!fail) {
                progress("resolution", r);
                table_row(r);
            }
        }
        scene_free(&sc);
    }
    if (fail)
        return 1;
    snprintf(path, sizeof path, "%s/resolution.csv", od);
    fail |= write_rows_csv(path, res, N_RES_SCENES * N_RES_SIZES);

    /* b) patch-count sweep */
    row_t pat[N_PATCH_NS];
    out("\n== b) patch-count sweep: random:N:1 at %dx%d (total patch area constant)\n", PATCH_SIZE, PATCH_SIZE);
    table_head();
    for (int k = 0; k < N_PATCH_NS && !fail; k++) {
        char name[40];
        snprintf(name, sizeof name, "random:%d:1", patch_ns[k]);
        scene_t sc;
        pl_diag_t d;
        memset(&d, 0, sizeof d);
        if (scene_load(name, &sc, &d)) {
            fprintf(stderr, "bench_suite: %s\n", d.msg);
            fail = 1;
            break;
        }
        fail = measure(&sc, name, PATCH_SIZE, 5, &cfg, 1, &pat[k]);
        if (!fail) {
            progress("patches", &pat[k]);
            table_row(&pat[k]);
        }
        scene_free(&sc);
    }
    if (fail)
        return 1;
    snprintf(path, sizeof path, "%s/patches.csv", od);
    fail |= write_rows_csv(path, pat, N_PATCH_NS);

    /* c) memory traffic explained */
    const row_t *tp = &res[1]; /* teapot at 512 */
    uint64_t min_patch = tp->patches * tp->piece_bytes;
    uint64_t min_fb = (uint64_t)tp->size * (uint64_t)tp->size * 3u;
    out("\n== c) memory traffic, teapot %dx%d, default hardware (bytes per frame)\n", tp->size, tp->size);
    out("%-12s %12s %12s %12s %12s %7s\n", "port", "read", "written", "total", "minimum", "ratio");
    uint64_t tot = 0;
    for (int p = 0; p < MEM_NPORTS; p++) {
        uint64_t t = tp->rd[p] + tp->wr[p], m = p == MEM_PATCH ? min_patch : p == MEM_FB ? min_fb : 0;
        tot += t;
        char ratio[16];
        if (m)
            snprintf(ratio, sizeof ratio, "%.2f", (double)t / (double)m);
        else
            snprintf(ratio, sizeof ratio, "%s", t ? "inf" : "-");
        out("%-12s %12llu %12llu %12llu %12llu %7s\n", mem_port_names[p], (unsigned long long)tp->rd[p],
            (unsigned long long)tp->wr[p], (unsigned long long)t, (unsigned long long)m, ratio);
    }
    out("%-12s %12s %12s %12llu %12llu %7.2f\n", "all", "", "", (unsigned long long)tot,
        (unsigned long long)(min_patch + min_fb), (double)tot / (double)(min_patch + min_fb));
    out("   minimum = each host patch read once (%llu x %u B = rtl_piece_bytes) + the framebuffer written once "
        "(%d x %d x 3 B)\n",
        (unsigned long long)tp->patches, tp->piece_bytes, tp->size, tp->size);
    {
        /* The patch port's bytes from PS's own counts; the remainders are the
         * sort pass (y values read, links written). */
        uint64_t emit_rd = tp->ps.patch_reads * tp->piece_bytes, back_wr = tp->ps.written_back * tp->piece_bytes;
        uint64_t sort_rd = tp->rd[MEM_PATCH] - emit_rd, link_wr = tp->wr[MEM_PATCH] - back_wr;
        out("   patch read  = %llu pieces x %u B emitted from memory (%llu host patches + %llu written back) "
            "+ %llu B sort reads (y values, %llu B a patch)\n",
            (unsigned long long)tp->ps.patch_reads, tp->piece_bytes, (unsigned long long)tp->ps.sorted,
            (unsigned long long)(tp->ps.patch_reads - tp->ps.sorted), (unsigned long long)sort_rd,
            (unsigned long long)(tp->ps.sorted ? sort_rd / tp->ps.sorted : 0));
        out("   patch write = %llu of %llu returned subpatches x %u B (the other %llu took one of ps.buffer = %d "
            "on-chip slots) + %llu B bucket links\n",
            (unsigned long long)tp->ps.written_back, (unsigned long long)tp->ps.returned, tp->piece_bytes,
            (unsigned long long)tp->ps.onchip_inserts, tp->ps_buffer, (unsigned long long)link_wr);
        out("   spill       = %llu spills + %llu fills x %u B (su.stack_depth = %d on chip)\n",
            (unsigned long long)tp->su.spills, (unsigned long long)tp->su.fills, tp->piece_bytes, tp->stack_depth);
        out("   so the excess over the minimum is the round trip of returned subpatches through patch memory; "
            "the sweep below moves it\n");
    }
    snprintf(path, sizeof path, "%s/memory.csv", od);
    FILE *f = fopen(path, "w");
    if (f) {
        fprintf(f, "port,read,written,total,minimum\n");
        for (int p = 0; p < MEM_NPORTS; p++)
            fprintf(f, "%s,%llu,%llu,%llu,%llu\n", mem_port_names[p], (unsigned long long)tp->rd[p],
                    (unsigned long long)tp->wr[p], (unsigned long long)(tp->rd[p] + tp->wr[p]),
                    (unsigned long long)(p == MEM_PATCH ? min_patch : p == MEM_FB ? min_fb : 0));
        fprintf(f, "all,,,%llu,%llu\n", (unsigned long long)tot, (unsigned long long)(min_patch + min_fb));
        fail |= fclose(f) != 0;
    } else {
        fprintf(stderr, "bench_suite: cannot write %s: %s\n", path, strerror(errno));
        fail = 1;
    }

    out("\n   sweep: ps.buffer x su.stack_depth (teapot %dx%d, other keys default; one run each, counts are "
        "exact)\n",
        PATCH_SIZE, PATCH_SIZE);
    out("%9s %11s %12s %11s %11s %11s %11s %10s %6s %5s\n", "ps.buffer", "stack_depth", "bytes_total", "patch_rd",
        "patch_wr", "spill_rd", "spill_wr", "cycles", "eff", "bnd");
    snprintf(path, sizeof path, "%s/memory_sweep.csv", od);
    f = fopen(path, "w");
    if (!f) {
        fprintf(stderr, "bench_suite: cannot write %s: %s\n", path, strerror(errno));
        return 1;
    }
    fprintf(f, "ps_buffer,stack_depth,bytes_total,cycles,patch_read,patch_write,spill_read,spill_write,fb_write,"
               "efficiency,bound_unit\n");
    {
        scene_t sc;
        if (scene_builtin("teapot", &sc))
            return 1;
        for (int sd = 0; sd < N_SWEEP_STACK && !fail; sd++)
            for (int pb = 0; pb < N_SWEEP_BUFFER && !fail; pb++) {
                rtl_config_t c;
                rtl_config_default(&c);
                c.ps_buffer = sweep_buffer[pb];
                c.su_stack_depth = sweep_stack[sd];
                row_t r;
                char label[40];
                snprintf(label, sizeof label, "teapot b%d s%d", c.ps_buffer, c.su_stack_depth);
                fail = measure(&sc, label, PATCH_SIZE, 1, &c, 0, &r);
                if (fail)
                    break;
                progress("memory sweep", &r);
                out("%9d %11d %12llu %11llu %11llu %11llu %11llu %10llu %6.3f %5s\n", c.ps_buffer,
                    c.su_stack_depth, (unsigned long long)row_bytes(&r), (unsigned long long)r.rd[MEM_PATCH],
                    (unsigned long long)r.wr[MEM_PATCH], (unsigned long long)r.rd[MEM_SPILL],
                    (unsigned long long)r.wr[MEM_SPILL], (unsigned long long)r.cycles, row_eff(&r), row_bound(&r));
                fprintf(f, "%d,%d,%llu,%llu,%llu,%llu,%llu,%llu,%llu,%.6f,%s\n", c.ps_buffer, c.su_stack_depth,
                        (unsigned long long)row_bytes(&r), (unsigned long long)r.cycles,
                        (unsigned long long)r.rd[MEM_PATCH], (unsigned long long)r.wr[MEM_PATCH],
                        (unsigned long long)r.rd[MEM_SPILL], (unsigned long long)r.wr[MEM_SPILL],
                        (unsigned long long)r.wr[MEM_FB], row_eff(&r), row_bound(&r));
            }
        scene_free(&sc);
    }
    fail |= fclose(f) != 0;
    if (fail)
        return 1;

    /* d) scaling exponents */
    expo_t ex[3 * N_RES_SCENES + 3];
    int nex = 0;
    for (int s = 0; s < N_RES_SCENES; s++) {
        double x[N_RES_SIZES], yc[N_RES_SIZES], yt[N_RES_SIZES], yf[N_RES_SIZES];
        for (int z = 0; z < N_RES_SIZES; z++) {
            const row_t *r = &res[s * N_RES_SIZES + z];
            x[z] = (double)r->covered;
            yc[z] = (double)r->cycles;
            yt[z] = r->rtl_ms;
            yf[z] = r->flt_ms;
        }
        expo_t *e = &ex[nex++];
        snprintf(e->name, sizeof e->name, "%s: modelled cycles vs covered pixels", res_scenes[s]);
        snprintf(e->x, sizeof e->x, "covered pixels");
        expo_fit(e, x, yc, N_RES_SIZES, 0.8, 1.2, NULL);
        const expo_t *kc = e;
        e = &ex[nex++];
        snprintf(e->name, sizeof e->name, "%s: rtl host time vs covered pixels", res_scenes[s]);
        snprintf(e->x, sizeof e->x, "covered pixels");
        expo_fit(e, x, yt, N_RES_SIZES, 0.8, 1.2, kc);
        e = &ex[nex++];
        snprintf(e->name, sizeof e->name, "%s: float host time vs covered pixels", res_scenes[s]);
        snprintf(e->x, sizeof e->x, "covered pixels");
        expo_fit(e, x, yf, N_RES_SIZES, 0.8, 1.2, NULL);
    }
    {
        /* N >= 100: the first point (N = 10) is left out of the fits */
        double x[N_PATCH_NS - 1], yc[N_PATCH_NS - 1], yt[N_PATCH_NS - 1], yf[N_PATCH_NS - 1];
        for (int k = 1; k < N_PATCH_NS; k++) {
            x[k - 1] = (double)pat[k].patches;
            yc[k - 1] = (double)pat[k].cycles;
            yt[k - 1] = pat[k].rtl_ms;
            yf[k - 1] = pat[k].flt_ms;
        }
        expo_t *e = &ex[nex++];
        snprintf(e->name, sizeof e->name, "random: modelled cycles vs N (N >= 100)");
        snprintf(e->x, sizeof e->x, "N");
        expo_fit(e, x, yc, N_PATCH_NS - 1, 0.8, 1.25, NULL);
        const expo_t *kc = e;
        e = &ex[nex++];
        snprintf(e->name, sizeof e->name, "random: rtl host time vs N (N >= 100)");
        snprintf(e->x, sizeof e->x, "N");
        expo_fit(e, x, yt, N_PATCH_NS - 1, 0.8, 1.25, kc);
        e = &ex[nex++];
        snprintf(e->name, sizeof e->name, "random: float host time vs N (N >= 100)");
        snprintf(e->x, sizeof e->x, "N");
        expo_fit(e, x, yf, N_PATCH_NS - 1, 0.8, 1.25, NULL);
    }
    out("\n== d) scaling exponents: least-squares slope of log(y) vs log(x)\n");
    out("   prediction: linear in covered pixels (ok in [0.80, 1.20]); near-linear in patches (ok in [0.80, "
        "1.25])\n");
    for (int k = 0; k < nex; k++)
        out("%-46s %6.3f  %s\n", ex[k].name, ex[k].k, ex[k].verdict);
    snprintf(path, sizeof path, "%s/exponents.csv", od);
    f = fopen(path, "w");
    if (f) {
        fprintf(f, "what,exponent,local_first,local_last,fixed_share,lo,hi,as_predicted\n");
        for (int k = 0; k < nex; k++)
            fprintf(f, "%s,%.4f,%.4f,%.4f,%.4f,%.2f,%.2f,%d\n", ex[k].name, ex[k].k, ex[k].k_first, ex[k].k_last,
                    ex[k].fixed_share, ex[k].lo, ex[k].hi, ex[k].ok);
        fail |= fclose(f) != 0;
    } else {
        fail = 1;
    }

    /* e) plots */
    out("\n== e) outputs in %s: summary.txt resolution.csv patches.csv memory.csv memory_sweep.csv "
        "exponents.csv",
        od);
    if (have_gnuplot()) {
        fprintf(stderr, "bench_suite: plotting\n");
        if (plot_all(od, res, pat) == 0) {
            out(" scaling_resolution.png scaling_patches.png memory_sweep.png\n");
        } else {
            out("\n   gnuplot failed: no plots\n");
            fail = 1;
        }
    } else {
        out("\n   note: gnuplot not found on PATH; plots skipped (apt-get install gnuplot-nox)\n");
    }
    if (fclose(g_summary) != 0)
        fail = 1;
    g_summary = NULL;
    return fail;
}
