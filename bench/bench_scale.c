/* bench_scale.c - speed and scale of patchline, for the README's section and
 * its figure (docs/speed_scale.png):
 *
 *  a) simulated cycles per host second of engine rtl, and rtl/float engine
 *     time, on the tea set at 512 and 2048 (in this process; each repeat runs
 *     rtl then float, so both see the same machine load);
 *  b) the time split of the whole `patchline render` process: wall time
 *     against the engine's own time (stats time_ns), for the teapot at 512,
 *     1024 and 2048 (the rest is start-up, scene, projection, allocation and
 *     the PNG);
 *  c) peak resident memory and wall time of `patchline render random:N:7` at
 *     512x512 for N = 10 ... 10^6, and the memory per patch.
 *
 *   bench_scale PATCHLINE OUTDIR [--quick] [--plot FILE.png]
 *
 * b) and c) run first, while this process is small: a child's peak RSS
 * (wait4's ru_maxrss) includes what the parent had mapped when it spawned.
 *
 * Writes OUTDIR/speed.csv, split.csv, memory.csv and prints a table. --quick:
 * one repeat, N up to 10^5. --plot draws the four panels with gnuplot.
 * Timing goals live here, never in tests/: the goals of the design (rtl/float
 * <= 1.3, outside-the-engine <= 35% at 2048, 10^6 patches in <= 1.2 GB and
 * <= 12 s) are printed as met or not, from the numbers of this run.
 */
#define _GNU_SOURCE
#include <errno.h>
#include <json-c/json.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "bench_util.h"
#include "gnuplot.h"

extern char **environ;

/* ---- a) in-process engine times ---- */

static int speed_row(FILE *csv, const char *name, int size, int reps, double *ratio_out)
{
    bench_frame_t f;
    if (bench_frame_open(&f, "bench_scale", name, size, size))
        return -1;
    double tr[16], tf[16], rat[16];
    uint64_t cycles = 0;
    for (int r = 0; r < reps; r++) {
        engine_stats_t st;
        if (bench_render(&f, &engine_rtl, &f.o, &st))
            return -1;
        tr[r] = (double)st.time_ns * 1e-9;
        cycles = rtl_stats_of(&st)->hw.cycles_total;
        if (bench_render(&f, &engine_float, &f.o, &st))
            return -1;
        tf[r] = (double)st.time_ns * 1e-9;
        rat[r] = tr[r] / tf[r];
    }
    double mr = bench_median_d(tr, reps), mf = bench_median_d(tf, reps), mq = bench_median_d(rat, reps);
    printf("  %-9s %5d  rtl %8.2f ms  float %8.2f ms  rtl/float %5.2f  %9llu cycles  %6.2f Mcycles/s\n", name,
           size, mr * 1e3, mf * 1e3, mq, (unsigned long long)cycles, (double)cycles / mr / 1e6);
    fprintf(csv, "%s,%d,%.6f,%.6f,%.4f,%llu,%.4f\n", name, size, mr, mf, mq, (unsigned long long)cycles,
            (double)cycles / mr / 1e6);
    *ratio_out = mq;
    bench_frame_close(&f);
    return 0;
}

/* ---- b), c) child processes ---- */

typedef struct {
    double wall_s, engine_s;
    double cpu_s; /* user + system time of the process: what it cost, whatever the machine's load */
    long maxrss_kb;
} run_t;

static int run_render(const char *cli, const char *outdir, const char *scene, int size, run_t *r)
{
    char png[4200], json[4200], sz[32];
    snprintf(png, sizeof png, "%s/scale-out.png", outdir);
    snprintf(json, sizeof json, "%s/scale-out.json", outdir);
    snprintf(sz, sizeof sz, "%dx%d", size, size);
    char a_cli[4096], a_scene[256], a_render[] = "render", a_size[] = "--size", a_o[] = "-o", a_stats[] = "--stats",
        a_q[] = "-q";
    snprintf(a_cli, sizeof a_cli, "%s", cli);
    snprintf(a_scene, sizeof a_scene, "%s", scene);
    char *argv[] = {a_cli, a_render, a_scene, a_size, sz, a_o, png, a_stats, json, a_q, NULL};
    double t0 = bench_now_s();
    pid_t pid;
    int err = posix_spawn(&pid, cli, NULL, NULL, argv, environ);
    if (err) {
        fprintf(stderr, "bench_scale: cannot run %s: %s\n", cli, strerror(err));
        return -1;
    }
    int status;
    struct rusage ru;
    if (wait4(pid, &status, 0, &ru) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        fprintf(stderr, "bench_scale: %s render %s failed\n", cli, scene);
        return -1;
    }
    r->wall_s = bench_now_s() - t0;
    r->maxrss_kb = ru.ru_maxrss;
    r->cpu_s = (double)ru.ru_utime.tv_sec + (double)ru.ru_utime.tv_usec * 1e-6 + (double)ru.ru_stime.tv_sec +
               (double)ru.ru_stime.tv_usec * 1e-6;
    json_object *j = json_object_from_file(json), *st, *t;
    if (!j || !json_object_object_get_ex(j, "stats", &st) || !json_object_object_get_ex(st, "time_ns", &t)) {
        fprintf(stderr, "bench_scale: %s: no stats.time_ns\n", json);
        json_object_put(j);
        return -1;
    }
    r->engine_s = (double)json_object_get_int64(t) * 1e-9;
    json_object_put(j);
    unlink(png);
    unlink(json);
    return 0;
}

static int plot(const char *outdir, const char *png)
{
    char exe[4096];
    if (gp_find_gnuplot(exe, sizeof exe))
        return -1;
    if (!gp_path_quotable(outdir) || !gp_path_quotable(png)) {
        fprintf(stderr, "bench_scale: paths with quotes cannot go into the gnuplot script\n");
        return -1;
    }
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    if (!f)
        return -1;
    fprintf(f, "set terminal pngcairo size 1400,1000 font 'sans,11'\nset output '%s'\n", png);
    fprintf(f, "set datafile separator ','\nset key top left\nset grid\nset multiplot layout 2,2\n");
    /* 1: rtl/float and simulated Mcycles/s */
    fprintf(f, "set title 'engine rtl: simulated cycles per second, rtl/float engine time'\n"
               "set style data histograms\nset style histogram clustered gap 1\nset style fill solid 0.8\n"
               "set ylabel 'Mcycles / s'\nset y2label 'rtl / float'\nset y2tics\nset ytics nomirror\n"
               "set yrange [0:*]\nset y2range [0:*]\n"
               "plot '%s/speed.csv' every ::1 using 7:xtic(sprintf(\"%%s\\n%%d\", strcol(1), $2)) title 'Mcycles/s' lc rgb '#4477aa', \\\n"
               "     '' every ::1 using 0:5 axes x1y2 with linespoints pt 7 lw 2 lc rgb '#cc3311' title 'rtl/float', \\\n"
               "     1.3 axes x1y2 with lines dt 2 lc rgb '#cc3311' title 'goal 1.3'\n",
            outdir);
    fprintf(f, "unset y2tics\nunset y2label\nset ytics mirror\n");
    /* 2: time split */
    fprintf(f, "set title 'patchline render teapot: time split (median wall time)'\n"
               "set style histogram rowstacked\nset ylabel 'ms'\nset yrange [0:*]\n"
               "plot '%s/split.csv' every ::1 using ($3*1000):xtic(sprintf('%%dx%%d', $1, $1)) title 'engine' lc rgb '#4477aa', \\\n"
               "     '' every ::1 using (($2-$3)*1000) title 'outside the engine (set-up, PNG, ...)' lc rgb '#ddaa33'\n",
            outdir);
    /* 3: memory per patch */
    fprintf(f, "set title 'random:N:7 at 512x512: peak resident memory per patch'\nset style data linespoints\n"
               "set logscale x\nset logscale y\nset xlabel 'patches N'\nset ylabel 'bytes per patch'\nset yrange [*:*]\n"
               "plot '%s/memory.csv' every ::1 using 1:($2*1024/$1) pt 7 lw 2 title 'peak RSS / N', \\\n"
               "     '' every ::1 using 1:5 pt 5 lw 2 title '(peak RSS - RSS at N = 10) / N'\n",
            outdir);
    /* 4: time against N */
    fprintf(f, "set title 'random:N:7 at 512x512: time'\nset ylabel 's'\n"
               "plot '%s/memory.csv' every ::1 using 1:3 pt 7 lw 2 title 'wall (whole process)', \\\n"
               "     '' every ::1 using 1:6 pt 9 lw 2 title 'CPU (user + system)', \\\n"
               "     '' every ::1 using 1:4 pt 5 lw 2 title 'engine rtl'\n",
            outdir);
    fprintf(f, "unset multiplot\n");
    if (fclose(f)) {
        free(buf);
        return -1;
    }
    int rc = gp_render(exe, buf, len, png);
    free(buf);
    return rc;
}

int main(int argc, char **argv)
{
    const char *cli = NULL, *outdir = NULL, *png = NULL;
    int quick = 0;
    for (int k = 1; k < argc; k++) {
        if (strcmp(argv[k], "--quick") == 0)
            quick = 1;
        else if (strcmp(argv[k], "--plot") == 0 && k + 1 < argc)
            png = argv[++k];
        else if (!cli)
            cli = argv[k];
        else if (!outdir)
            outdir = argv[k];
        else
            outdir = NULL, k = argc;
    }
    if (!cli || !outdir) {
        fprintf(stderr, "usage: bench_scale PATCHLINE OUTDIR [--quick] [--plot FILE.png]\n");
        return 2;
    }
    if (mkdir(outdir, 0777) && errno != EEXIST) {
        fprintf(stderr, "bench_scale: %s: %s\n", outdir, strerror(errno));
        return 1;
    }
    char path[4200];
    int ok = 1;

    /* b) */
    snprintf(path, sizeof path, "%s/split.csv", outdir);
    FILE *csv = fopen(path, "w");
    if (!csv)
        return 1;
    fprintf(csv, "size,wall_s,engine_s,outside_share,maxrss_kb,cpu_s\n");
    int reps = quick ? 1 : 5;
    printf("b) patchline render teapot, medians of %d runs\n", reps);
    static const int split_sizes[] = {512, 1024, 2048};
    double share2048 = 1.0;
    for (int si = 0; si < 3; si++) {
        double wall[16], eng[16], share[16], cpu[16];
        long rss = 0;
        for (int r = 0; r < reps; r++) {
            run_t rr;
            if (run_render(cli, outdir, "teapot", split_sizes[si], &rr))
                return 1;
            wall[r] = rr.wall_s;
            eng[r] = rr.engine_s;
            share[r] = 1.0 - rr.engine_s / rr.wall_s;
            cpu[r] = rr.cpu_s;
            rss = rr.maxrss_kb;
        }
        double mw = bench_median_d(wall, reps), me = bench_median_d(eng, reps);
        double ms = bench_median_d(share, reps), mc = bench_median_d(cpu, reps);
        printf("  %4dx%-4d  wall %7.1f ms  engine %7.1f ms  outside the engine %4.1f%%  (process CPU %7.1f ms)  "
               "peak RSS %ld KB\n",
               split_sizes[si], split_sizes[si], mw * 1e3, me * 1e3, ms * 100.0, mc * 1e3, rss);
        fprintf(csv, "%d,%.6f,%.6f,%.4f,%ld,%.6f\n", split_sizes[si], mw, me, ms, rss, mc);
        if (split_sizes[si] == 2048)
            share2048 = ms;
    }
    fclose(csv);
    printf("   goal outside <= 35%% at 2048: %s (%.1f%%)\n", share2048 <= 0.35 ? "met" : "NOT met", share2048 * 100);

    /* c) */
    snprintf(path, sizeof path, "%s/memory.csv", outdir);
    csv = fopen(path, "w");
    if (!csv)
        return 1;
    fprintf(csv, "patches,maxrss_kb,wall_s,engine_s,marginal_bytes_per_patch,cpu_s\n");
    printf("c) patchline render random:N:7 --size 512x512, one run each\n");
    long base_kb = 0;
    int nmax = quick ? 100000 : 1000000;
    for (int n = 10; n <= nmax; n *= 10) {
        char scene[64];
        snprintf(scene, sizeof scene, "random:%d:7", n);
        run_t rr;
        if (run_render(cli, outdir, scene, 512, &rr))
            return 1;
        if (n == 10)
            base_kb = rr.maxrss_kb;
        double marg = n > 10 ? (double)(rr.maxrss_kb - base_kb) * 1024.0 / n : 0.0;
        printf("  N %8d  peak RSS %8ld KB (%7.0f B a patch; %6.0f B beyond N = 10)  wall %6.2f s  engine %6.2f s  "
               "CPU %6.2f s\n",
               n, rr.maxrss_kb, rr.maxrss_kb * 1024.0 / n, marg, rr.wall_s, rr.engine_s, rr.cpu_s);
        fprintf(csv, "%d,%ld,%.6f,%.6f,%.1f,%.6f\n", n, rr.maxrss_kb, rr.wall_s, rr.engine_s, marg, rr.cpu_s);
        if (n == 1000000)
            printf("   goal 10^6 patches in <= 1.2 GB and <= 12 s: %s (%.2f GB, %.1f s wall, %.1f s CPU)\n",
                   rr.maxrss_kb * 1024.0 <= 1.2e9 && rr.wall_s <= 12.0 ? "met" : "NOT met",
                   rr.maxrss_kb * 1024.0 / 1e9, rr.wall_s, rr.cpu_s);
    }
    fclose(csv);
    /* a) */
    snprintf(path, sizeof path, "%s/speed.csv", outdir);
    csv = fopen(path, "w");
    if (!csv)
        return 1;
    fprintf(csv, "scene,size,rtl_s,float_s,rtl_over_float,cycles,mcycles_per_s\n");
    printf("a) engine time, medians of %s repeats (rtl then float each repeat)\n", quick ? "1" : "5 (512) / 3 (2048)");
    static const char *const tea[] = {"teapot", "teacup", "teaspoon"};
    static const int sizes[] = {512, 2048};
    double worst = 0.0;
    for (int si = 0; si < 2; si++)
        for (int q = 0; q < 3; q++) {
            double ratio;
            if (speed_row(csv, tea[q], sizes[si], quick ? 1 : sizes[si] > 1024 ? 3 : 5, &ratio)) {
                fprintf(stderr, "bench_scale: %s at %d failed\n", tea[q], sizes[si]);
                return 1;
            }
            worst = ratio > worst ? ratio : worst;
        }
    fclose(csv);
    printf("   goal rtl/float <= 1.3: %s (worst %.2f)\n", worst <= 1.3 ? "met" : "NOT met", worst);

    if (png && plot(outdir, png)) {
        fprintf(stderr, "bench_scale: the plot failed\n");
        ok = 0;
    }
    return ok ? 0 : 1;
}
