/* sweep_plot.c - sweep's --plot: quant_err_max_px (log) and mismatch_pixels
 * against fmt.xy_frac_bits, a line per su.rounding, the bound dashed. gnuplot
 * runs through gnuplot.c as for `patchline plot`: found on PATH,
 * posix_spawnp, the script on its stdin, clean data files in a mkdtemp
 * directory, no shell. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "gnuplot.h"
#include "parse_opt.h"
#include "sweep.h"

#define SWEEP_PLOT_MAX_SERIES 16
#define SWEEP_PLOT_MAX_BITS 64
#define SWEEP_PLOT_WIDTH 1200
#define SWEEP_PLOT_HEIGHT 800

typedef struct plot_point {
    int have;
    double quant, bound, mismatch; /* the worst over the rows at this x */
} plot_point_t;

typedef struct plot_series {
    char name[64];
    plot_point_t p[SWEEP_PLOT_MAX_BITS];
} plot_series_t;

static int sweep_col(char **names, int n, const char *want)
{
    for (int k = 0; k < n; k++)
        if (!strcmp(names[k], want))
            return k;
    return -1;
}

/* The plot of a merged table (see --help); returns the exit code. */
int sweep_plot(const sweep_table_t *t, const char *png_out)
{
    enum { MAXF = 4096 };
    char **names = malloc(MAXF * sizeof *names), **f = malloc(MAXF * sizeof *f);
    char *hbuf = malloc(strlen(t->header) + 1);
    plot_series_t *ser = calloc(SWEEP_PLOT_MAX_SERIES, sizeof *ser);
    char *rbuf = NULL, *script = NULL;
    int status = 1, nser = 0, nh;
    char dir[4096] = "", png[4200] = "", data[SWEEP_PLOT_MAX_SERIES][4200];
    memset(data, 0, sizeof data);
    if (!names || !f || !hbuf || !ser) {
        fprintf(stderr, "patchline: out of memory\n");
        goto done;
    }
    nh = csv_split(t->header, hbuf, names, MAXF);
    static const char *const need[] = {"fmt.xy_frac_bits", "quant_err_max_px", "mismatch_pixels",
                                       "vertex_err_bound_px"};
    int col[4];
    for (int k = 0; k < 4; k++)
        if ((col[k] = nh > 0 ? sweep_col(names, nh, need[k]) : -1) < 0) {
            fprintf(stderr, "patchline: --plot: the CSV has no column '%s' (the plot needs --grid "
                    "fmt.xy_frac_bits=..., and compare's quant_err_max_px, mismatch_pixels, vertex_err_bound_px)\n",
                    need[k]);
            goto done;
        }
    int c_round = sweep_col(names, nh, "su.rounding"), c_err = sweep_col(names, nh, "error");
    int xmin = SWEEP_PLOT_MAX_BITS, xmax = -1;
    long used = 0;
    for (long id = 0; id < t->cap; id++) {
        if (!t->row[id])
            continue;
        free(rbuf);
        if (!(rbuf = malloc(strlen(t->row[id]) + 1))) {
            fprintf(stderr, "patchline: out of memory\n");
            goto done;
        }
        if (csv_split(t->row[id], rbuf, f, MAXF) != nh)
            continue;
        if (c_err >= 0 && f[c_err][0])
            continue; /* a failed configuration */
        long bits;
        double v[3];
        char *e;
        if (parse_long(f[col[0]], 0, SWEEP_PLOT_MAX_BITS - 1, &bits))
            continue;
        int ok = 1;
        for (int k = 0; k < 3; k++) {
            errno = 0;
            v[k] = strtod(f[col[k + 1]], &e);
            ok &= e != f[col[k + 1]] && !*e && isfinite(v[k]);
        }
        if (!ok)
            continue;
        const char *sname = c_round >= 0 ? f[c_round] : "all";
        int s;
        for (s = 0; s < nser && strcmp(ser[s].name, sname); s++) {
        }
        if (s == nser) {
            if (nser == SWEEP_PLOT_MAX_SERIES) {
                fprintf(stderr, "patchline: --plot: more than %d su.rounding values\n", SWEEP_PLOT_MAX_SERIES);
                goto done;
            }
            snprintf(ser[nser++].name, sizeof ser[0].name, "%s", sname);
        }
        plot_point_t *pt = &ser[s].p[bits];
        if (!pt->have || v[0] > pt->quant)
            pt->quant = v[0];
        if (!pt->have || v[2] > pt->bound)
            pt->bound = v[2];
        if (!pt->have || v[1] > pt->mismatch)
            pt->mismatch = v[1];
        pt->have = 1;
        xmin = bits < xmin ? (int)bits : xmin;
        xmax = bits > xmax ? (int)bits : xmax;
        used++;
    }
    if (!used) {
        fprintf(stderr, "patchline: --plot: no successful rows with numbers to plot\n");
        goto done;
    }
    char exe[4096];
    if (gp_find_gnuplot(exe, sizeof exe) || gp_make_tmpdir("patchline-sweep-plot", dir, sizeof dir))
        goto done;
    snprintf(png, sizeof png, "%s/plot.png", dir);
    /* Clean data: x, worst quantisation error, bound, mismatch; values the
     * log axis cannot show are written as missing. */
    for (int s = 0; s < nser; s++) {
        snprintf(data[s], sizeof data[s], "%s/series-%d.dat", dir, s);
        FILE *df = fopen(data[s], "w");
        if (!df) {
            fprintf(stderr, "patchline: %s: cannot write: %s\n", data[s], strerror(errno));
            goto done;
        }
        for (int x = 0; x < SWEEP_PLOT_MAX_BITS; x++) {
            const plot_point_t *pt = &ser[s].p[x];
            if (!pt->have)
                continue;
            fprintf(df, "%d ", x);
            if (pt->quant > 0)
                fprintf(df, "%.9g ", pt->quant);
            else
                fputs("? ", df);
            if (pt->bound > 0)
                fprintf(df, "%.9g ", pt->bound);
            else
                fputs("? ", df);
            fprintf(df, "%.9g\n", pt->mismatch);
        }
        if (gp_close_data(df)) {
            fprintf(stderr, "patchline: %s: cannot write\n", data[s]);
            goto done;
        }
    }
    size_t slen = 0;
    FILE *sf = open_memstream(&script, &slen);
    if (!sf) {
        fprintf(stderr, "patchline: out of memory for the gnuplot script\n");
        goto done;
    }
    fprintf(sf,
            "if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) {\n"
            "  set terminal pngcairo size %d,%d noenhanced font 'sans,10'\n"
            "} else {\n"
            "  set terminal png size %d,%d noenhanced\n"
            "}\n"
            "set output ",
            SWEEP_PLOT_WIDTH, SWEEP_PLOT_HEIGHT, SWEEP_PLOT_WIDTH, SWEEP_PLOT_HEIGHT);
    gp_put_quoted(sf, png, 1);
    fprintf(sf,
            "\nset title 'vertex quantisation error and mismatched pixels (worst of %ld rows)'\n"
            "set datafile missing '?'\n"
            "set xlabel 'fmt.xy_frac_bits'\n"
            "set ylabel 'quant_err_max_px (log); bound dashed'\n"
            "set y2label 'mismatch_pixels'\n"
            "set logscale y\n"
            "set format y '%%g'\n"
            "set ytics nomirror\n"
            "set y2tics\n"
            "set y2range [0:*]\n"
            "set xrange [%g:%g]\n"
            "set xtics 1\n"
            "set grid xtics ytics\n"
            "set key outside right top vertical box\n"
            "plot ",
            used, xmin - 0.5, xmax + 0.5);
    for (int s = 0; s < nser; s++) {
        char t1[128];
        fputs(s ? ", \\\n     " : "", sf);
        gp_put_quoted(sf, data[s], 1);
        snprintf(t1, sizeof t1, "%s: quant_err_max_px", ser[s].name);
        fprintf(sf, " using 1:2 axes x1y1 with linespoints lw 2 pt 7 lc %d title ", s + 1);
        gp_put_quoted(sf, t1, 1);
        fputs(", \\\n     ", sf);
        gp_put_quoted(sf, data[s], 1);
        snprintf(t1, sizeof t1, "%s: vertex_err_bound_px", ser[s].name);
        fprintf(sf, " using 1:3 axes x1y1 with lines dt 2 lw 1.5 lc %d title ", s + 1);
        gp_put_quoted(sf, t1, 1);
        fputs(", \\\n     ", sf);
        gp_put_quoted(sf, data[s], 1);
        snprintf(t1, sizeof t1, "%s: mismatch_pixels (right)", ser[s].name);
        fprintf(sf, " using 1:4 axes x1y2 with linespoints dt 3 lw 1 pt 4 lc %d title ", s + 1);
        gp_put_quoted(sf, t1, 1);
    }
    fputs("\nunset output\n", sf);
    if (fclose(sf) != 0) {
        fprintf(stderr, "patchline: out of memory for the gnuplot script\n");
        goto done;
    }
    if (gp_render(exe, script, slen, png) == 0) {
        if (gp_move(png, png_out) != 0)
            fprintf(stderr, "patchline: %s: cannot write: %s\n", png_out, strerror(errno));
        else
            status = 0;
    }
done:
    for (int s = 0; s < nser; s++)
        if (data[s][0])
            unlink(data[s]);
    if (png[0])
        unlink(png);
    if (dir[0])
        rmdir(dir);
    free(script);
    free(rbuf);
    free(ser);
    free(hbuf);
    free(f);
    free(names);
    return status;
}
