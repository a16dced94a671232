/* plot_cmd.c - `patchline plot per-line FILE.csv -o FILE.png [--title T]`.
 *
 * The CSV (the --per-line profile of render) is validated strictly first, so a
 * bad file is reported as FILE:LINE whether or not gnuplot is installed. Then
 * the cleaned numbers go to a data file in a private mkdtemp directory,
 * gnuplot (found on PATH, run with posix_spawn, no shell) reads a script on
 * its stdin and draws into that directory, and the image is moved to the
 * requested path. Only the temporary paths and the title appear in the script.
 */
#include <errno.h>
#include <getopt.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "cli_common.h"
#include "fileio.h"
#include "gnuplot.h"

#define PLOT_MAX_ROWS 65536
#define PLOT_MAX_BYTES (16u << 20)
#define PLOT_NCOLS 10
#define PLOT_WIDTH 1200
#define PLOT_HEIGHT 800

static const char plot_header[] =
    "line,ps_busy,su_busy,sg_busy,zb_busy,lo_busy,active_quads,splits,pixels_written,bytes";

typedef struct plot_row {
    uint64_t v[PLOT_NCOLS];
} plot_row_t;

static void plot_help(FILE *f)
{
    fputs("Usage: patchline plot per-line FILE.csv -o FILE.png [--title TEXT]\n"
          "Plot a per-line profile (patchline render --per-line FILE.csv) with gnuplot:\n"
          "each unit's busy cycles per scan line (left axis), and the splits and pixels\n"
          "written per line (right axis), as a 1200x800 PNG.\n"
          "\n"
          "Options:\n"
          "  -o, --output FILE.png   the image to write (required)\n"
          "      --title TEXT        plot title (default: the CSV file's name)\n",
          f);
    cli_groups_help(f, CLI_G_HELP);
    fputs("\n"
          "The CSV must have exactly the header\n"
          "  line,ps_busy,su_busy,sg_busy,zb_busy,lo_busy,active_quads,splits,pixels_written,bytes\n"
          "and rows of ten non-negative integers with line numbers increasing from 0\n"
          "(at most 65536 rows, 16 MiB). gnuplot must be on PATH (Debian: gnuplot-nox).\n"
          "\n"
          "Exit status: 0 success, 2 usage error, 1 any other failure.\n",
          f);
}

static int plot_usage(const char *what, const char *arg) { return cli_usage_error("plot", what, arg); }

/* ------------------------------------------------------------ the CSV */


/* Parse one data row (text of length len, no newline) into r. */
static int plot_parse_row(const char *path, int ln, const char *s, size_t len, plot_row_t *r, pl_diag_t *d)
{
    size_t i = 0;
    for (int c = 0; c < PLOT_NCOLS; c++) {
        if (c > 0) {
            if (i >= len)
                return pl_diag_set(d, PL_ERR_PARSE, path, ln, "%d columns, expected %d", c, PLOT_NCOLS);
            if (s[i] != ',')
                return pl_diag_set(d, PL_ERR_PARSE, path, ln, "column %d: not a non-negative integer", c);
            i++;
        }
        if (i >= len || s[i] < '0' || s[i] > '9')
            return pl_diag_set(d, PL_ERR_PARSE, path, ln, "column %d (%s): not a non-negative integer", c + 1,
                               c == 0 ? "line" : "value");
        uint64_t v = 0;
        while (i < len && s[i] >= '0' && s[i] <= '9') {
            unsigned dg = (unsigned)(s[i] - '0');
            if (v > (UINT64_MAX - dg) / 10)
                return pl_diag_set(d, PL_ERR_RANGE, path, ln, "column %d: number too large", c + 1);
            v = v * 10 + dg;
            i++;
        }
        if (i < len && s[i] != ',')
            return pl_diag_set(d, PL_ERR_PARSE, path, ln, "column %d: not a non-negative integer", c + 1);
        r->v[c] = v;
    }
    if (i < len)
        return pl_diag_set(d, PL_ERR_PARSE, path, ln, "more than %d columns", PLOT_NCOLS);
    return PL_OK;
}

static int plot_read_csv(const char *path, plot_row_t **rows_out, size_t *n_out, pl_diag_t *d)
{
    *rows_out = NULL;
    *n_out = 0;
    char *buf;
    size_t len = 0;
    int rc = pl_read_file(path, PLOT_MAX_BYTES, &buf, &len, d);
    if (rc)
        return rc;
    plot_row_t *rows = NULL;
    size_t n = 0, cap = 0, pos = 0;
    int ln = 0;
    while (pos < len) {
        ln++;
        const char *s = buf + pos;
        const char *nl = memchr(s, '\n', len - pos);
        size_t l = nl ? (size_t)(nl - s) : len - pos;
        pos += l + (nl ? 1 : 0);
        if (memchr(s, '\0', l) || memchr(s, '\r', l)) {
            rc = pl_diag_set(d, PL_ERR_PARSE, path, ln, "unexpected %s character", memchr(s, '\0', l) ? "NUL" : "CR");
            break;
        }
        if (ln == 1) {
            if (l != sizeof plot_header - 1 || memcmp(s, plot_header, l) != 0) {
                rc = pl_diag_set(d, PL_ERR_PARSE, path, ln, "not a per-line profile: the header must be '%s'",
                                 plot_header);
                break;
            }
            continue;
        }
        if (l == 0) {
            rc = pl_diag_set(d, PL_ERR_PARSE, path, ln, "empty line");
            break;
        }
        if (n == PLOT_MAX_ROWS) {
            rc = pl_diag_set(d, PL_ERR_RANGE, path, ln, "too many rows (at most %d)", PLOT_MAX_ROWS);
            break;
        }
        if (n == cap) {
            size_t nc = cap ? cap * 2 : 1024;
            plot_row_t *nr = realloc(rows, nc * sizeof *nr);
            if (!nr) {
                rc = pl_diag_set(d, PL_ERR_NOMEM, path, ln, "out of memory");
                break;
            }
            rows = nr;
            cap = nc;
        }
        if ((rc = plot_parse_row(path, ln, s, l, &rows[n], d)))
            break;
        uint64_t line = rows[n].v[0];
        if (n == 0 && line != 0) {
            rc = pl_diag_set(d, PL_ERR_PARSE, path, ln, "the first row must be line 0, not %" PRIu64, line);
            break;
        }
        if (n > 0 && line <= rows[n - 1].v[0]) {
            rc = pl_diag_set(d, PL_ERR_PARSE, path, ln, "line %" PRIu64 " after line %" PRIu64
                             ": line numbers must increase", line, rows[n - 1].v[0]);
            break;
        }
        n++;
    }
    if (!rc && ln == 0)
        rc = pl_diag_set(d, PL_ERR_PARSE, path, 1, "empty file: expected the header '%s'", plot_header);
    else if (!rc && n == 0)
        rc = pl_diag_set(d, PL_ERR_PARSE, path, ln + 1, "no data rows");
    free(buf);
    if (rc) {
        free(rows);
        return rc;
    }
    *rows_out = rows;
    *n_out = n;
    return PL_OK;
}

/* ------------------------------------------------------------ gnuplot */

static int plot_write_data(const char *path, const plot_row_t *rows, size_t n)
{
    FILE *f = fopen(path, "w");
    if (!f)
        return -1;
    for (size_t k = 0; k < n; k++)
        for (int c = 0; c < PLOT_NCOLS; c++)
            fprintf(f, "%" PRIu64 "%c", rows[k].v[c], c + 1 < PLOT_NCOLS ? ' ' : '\n');
    return gp_close_data(f);
}

static char *plot_script(const char *data, const char *png, const char *title, uint64_t last_line, size_t *len)
{
    char *text = NULL;
    FILE *f = open_memstream(&text, len);
    if (!f)
        return NULL;
    fprintf(f,
            "if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) {\n"
            "  set terminal pngcairo size %d,%d noenhanced font 'sans,10'\n"
            "} else {\n"
            "  set terminal png size %d,%d noenhanced\n"
            "}\n",
            PLOT_WIDTH, PLOT_HEIGHT, PLOT_WIDTH, PLOT_HEIGHT);
    fputs("set output ", f);
    gp_put_quoted(f, png, 0);
    fputs("\nset title ", f);
    gp_put_quoted(f, title, 0);
    fputs("\n"
          "set xlabel 'scan line'\n"
          "set ylabel 'busy cycles per line'\n"
          "set y2label 'splits, pixels written per line'\n"
          "set ytics nomirror\n"
          "set y2tics\n"
          "set yrange [0:*]\n"
          "set y2range [0:*]\n"
          "set grid xtics ytics\n"
          "set key outside right top vertical box\n"
          "set style data lines\n",
          f);
    fprintf(f, "set xrange [0:%" PRIu64 "]\n", last_line ? last_line : 1);
    fputs("plot ", f);
    static const char *const series[] = {"ps busy", "su busy", "sg busy", "zb busy", "lo busy"};
    for (int u = 0; u < 5; u++) {
        fputs(u ? ", \\\n     " : "", f);
        gp_put_quoted(f, data, 0);
        fprintf(f, " using 1:%d axes x1y1 lw 2 title '%s'", u + 2, series[u]);
    }
    fputs(", \\\n     ", f);
    gp_put_quoted(f, data, 0);
    fputs(" using 1:8 axes x1y2 dt 2 lw 1.5 title 'splits (right)', \\\n     ", f);
    gp_put_quoted(f, data, 0);
    fputs(" using 1:9 axes x1y2 dt 3 lw 1.5 title 'pixels written (right)'\n"
          "unset output\n",
          f);
    if (fclose(f) != 0) {
        free(text);
        return NULL;
    }
    return text;
}

static int plot_per_line(const char *csv, const char *out, const char *title)
{
    pl_diag_t d = {0};
    plot_row_t *rows;
    size_t n;
    if (plot_read_csv(csv, &rows, &n, &d)) {
        cli_report(&d);
        return 1;
    }
    char exe[4096], dir[4096], data[4200], png[4200];
    if (gp_find_gnuplot(exe, sizeof exe) || gp_make_tmpdir("patchline-plot", dir, sizeof dir)) {
        free(rows);
        return 1;
    }
    snprintf(data, sizeof data, "%s/per-line.dat", dir);
    snprintf(png, sizeof png, "%s/plot.png", dir);
    int status = 1;
    char *script = NULL;
    size_t slen = 0;
    if (plot_write_data(data, rows, n)) {
        fprintf(stderr, "patchline: %s: cannot write: %s\n", data, strerror(errno ? errno : EIO));
        goto done;
    }
    if (!(script = plot_script(data, png, title, rows[n - 1].v[0], &slen))) {
        fprintf(stderr, "patchline: out of memory for the gnuplot script\n");
        goto done;
    }
    if (gp_render(exe, script, slen, png))
        goto done;
    int mv = gp_move(png, out);
    if (mv == GP_MOVE_READ)
        pl_diag_set(&d, PL_ERR_IO, png, 0, "cannot read gnuplot's output: %s", strerror(errno));
    else if (mv)
        pl_diag_set(&d, PL_ERR_IO, out, 0, "cannot write: %s", strerror(errno));
    if (mv) {
        cli_report(&d);
        goto done;
    }
    status = 0;
done:
    unlink(data);
    unlink(png);
    rmdir(dir);
    free(script);
    free(rows);
    return status;
}

int cmd_plot(int argc, char **argv)
{
    enum { OPT_TITLE = CLI_OPT_OWN };
    static const struct option own[] = {
        {"output", required_argument, NULL, 'o'},
        {"title", required_argument, NULL, OPT_TITLE},
        {NULL, 0, NULL, 0},
    };
    struct option longopts[CLI_MAX_LONGOPTS];
    cli_longopts(CLI_G_HELP, own, longopts, CLI_MAX_LONGOPTS);
    const char *out = NULL, *title = NULL;
    int c;
    optind = 1;
    opterr = 0;
    while ((c = getopt_long(argc, argv, ":o:h", longopts, NULL)) != -1) {
        switch (c) {
        case 'o': out = optarg; break;
        case OPT_TITLE: title = optarg; break;
        case 'h': plot_help(stdout); return 0;
        case ':': return plot_usage("option needs a value:", argv[optind - 1]);
        default: return plot_usage("unknown option", argv[optind - 1]);
        }
    }
    if (optind >= argc)
        return plot_usage("missing the plot kind (per-line)", "");
    if (strcmp(argv[optind], "per-line") != 0)
        return plot_usage("unknown plot kind (expected per-line):", argv[optind]);
    if (optind + 1 >= argc)
        return plot_usage("missing FILE.csv", "");
    if (optind + 2 < argc)
        return plot_usage("unexpected argument", argv[optind + 2]);
    if (!out)
        return plot_usage("missing -o FILE.png", "");
    const char *csv = argv[optind + 1];
    if (!*out)
        return plot_usage("empty output path", "");
    if (title && strpbrk(title, "\n\r"))
        return plot_usage("the title must not contain a newline", "");
    char deftitle[300];
    if (!title) {
        const char *base = strrchr(csv, '/');
        base = base && base[1] ? base + 1 : csv;
        snprintf(deftitle, sizeof deftitle, "per-line profile: %.280s", base);
        for (char *p = deftitle; *p; p++)
            if (*p == '\n' || *p == '\r')
                *p = ' ';
        title = deftitle;
    }
    return plot_per_line(csv, out, title);
}
