/* sweep_cmd.c - `patchline sweep`: compare_run over a grid of hardware
 * configurations, locally over worker processes or as one shell command per
 * configuration for a cluster, with the rows merged into one CSV.
 *
 * Configurations. The grid is the cartesian product of the scenes, the sizes
 * and the --grid keys' values. Configuration `id` (0-based) decodes
 * mixed-radix: the scene varies slowest, then the size, then the grid keys in
 * the order given, the last key fastest. The same command line therefore
 * always numbers its configurations the same way, which is what lets
 * `--job ID` (one configuration of the full grid) and the local run produce
 * the same rows. Every value is validated through hwcfg_set on a scratch
 * configuration while the options are parsed; the cross-field rules
 * (hwcfg_check) are checked per configuration, and a configuration that breaks
 * one becomes an error row like any other failure.
 *
 * CSV. One header: config_id,scene,width,height, one column per grid key,
 * compare_csv_header's columns, error. A row that failed has the compare
 * columns empty and the message in `error`; a good row has `error` empty.
 * Fields are quoted (RFC 4180) where they hold a comma, a quote or edge
 * blanks; CR and LF never appear inside a field, so every row is one line.
 *
 * Local run. The parent loads the scenes, forks -j workers and feeds
 * configuration ids through a pipe (a shared queue: whoever is free takes the
 * next). Each worker appends its rows to its own part file and reports "start
 * id" / "done id" on a status pipe, from which the parent draws the progress
 * line. A worker killed by a signal (an assert in the model, say) costs only
 * the configuration it was running, which becomes an error row; a fresh
 * worker takes its place. The parent then merges the part files by id.
 *
 * gnuplot for --plot runs through gnuplot.c as for `patchline plot`: found on
 * PATH, posix_spawnp, the script on its stdin, clean data files in a mkdtemp
 * directory, no shell.
 */
#include <ctype.h>
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <getopt.h>
#include <limits.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "camera.h"
#include "cli.h"
#include "cli_common.h"
#include "compare.h"
#include "engine.h"
#include "fileio.h"
#include "gnuplot.h"
#include "hwcfg.h"
#include "parse_opt.h"
#include "scene.h"

#define SWEEP_MAX_CONFIGS 100000L
#define SWEEP_MAX_GRIDS 64
#define SWEEP_MAX_SCENES 256
#define SWEEP_MAX_SIZES 256
#define SWEEP_MAX_JOBS 1024
#define SWEEP_MAX_FILE_BYTES (1024u << 20) /* one worker's part file of rows */
#define SWEEP_MAX_ROW_BYTES (1u << 20)     /* one row-ID.csv read by --merge: a header and one row */
#define SWEEP_PLOT_MAX_SERIES 16
#define SWEEP_PLOT_MAX_BITS 64
#define SWEEP_PLOT_WIDTH 1200
#define SWEEP_PLOT_HEIGHT 800

/* ------------------------------------------------------------ the plan */

typedef struct sweep_grid {
    const char *arg; /* the --grid argument as given (for messages and job lines) */
    char *key;       /* owned */
    char **val;      /* owned, n values, each validated by hwcfg_set */
    long n, cap;     /* cap: slots in val, grown by doubling */
} sweep_grid_t;

#define SWEEP_MAX_PASS (CLI_MAX_HW_SET + 16)
typedef struct sweep_plan {
    int ngrid;
    sweep_grid_t grid[SWEEP_MAX_GRIDS];
    int nscene;
    const char *scene_arg[SWEEP_MAX_SCENES]; /* as given */
    scene_t scene[SWEEP_MAX_SCENES];
    int nsize;
    int w[SWEEP_MAX_SIZES], h[SWEEP_MAX_SIZES];
    const char *size_arg[SWEEP_MAX_SIZES];
    long total; /* configurations, <= SWEEP_MAX_CONFIGS */
    const char *engine_name, *against_name;
    cli_view_opts_t view;   /* --eye, --look-at, --up, --fov, --light (each size its own w, h) */
    rtl_config_t base;      /* --hw, --hw-set, --tolerance, --projection: what the grid starts from */
    int npass;              /* those options as given, for the lines of --emit-jobs */
    const char *pass_opt[SWEEP_MAX_PASS], *pass_arg[SWEEP_MAX_PASS]; /* long name, value */
    const engine_t *engine, *against;
    char *header;  /* the CSV header line, no newline (owned) */
    int ncompare;  /* columns of compare_csv_header */
} sweep_plan_t;

static void sweep_help(FILE *f)
{
    fputs("Usage: patchline sweep SCENE... [--size WxH]... --grid KEY=SPEC [--grid ...]\n"
          "                       [--against float|raycast] [--engine rtl] [view and hardware options]\n"
          "                       [-j N] [--out DIR]\n"
          "                       [-o FILE.csv] [--emit-jobs FILE] [--plot FILE.png] [--quiet]\n"
          "       patchline sweep --merge DIR [-o merged.csv] [--plot FILE.png]\n"
          "Compare an engine (default rtl) against a reference render for every\n"
          "configuration of a grid of hardware keys, scenes and sizes; one CSV row each.\n"
          "\n"
          "Options:\n"
          "      --grid KEY=SPEC     a hardware key (see patchline render --print-hw) and\n"
          "                          its values: a comma list (su.rounding=trunc,half_even)\n"
          "                          or an integer range A..B, step 1 (fmt.xy_frac_bits=2..16);\n"
          "                          repeatable, one key each\n"
          "      --size WxH          image size, repeatable (default 512x512)\n"
          "      --against NAME      reference: float or raycast (default raycast, the ground truth)\n"
          "      --engine NAME       engine compared: rtl (the default, and the only engine that\n"
          "                          reads the hardware keys a grid varies)\n"
          "  -j, --jobs N            worker processes (default and at most: the online CPUs)\n"
          "      --out DIR           keep the workers' part files (or the job rows) in DIR\n"
          "  -o, --output FILE.csv   merged CSV (default sweep.csv; - for standard output)\n"
          "      --emit-jobs FILE    do not run: write one shell command per configuration\n"
          "                          (for GNU parallel or a Slurm array; rows go to --out DIR,\n"
          "                          default ./sweep-rows)\n"
          "      --job ID            run configuration ID only, writing DIR/row-ID.csv\n"
          "                          (the lines of --emit-jobs do this; needs --out)\n"
          "      --merge DIR         merge DIR/row-*.csv by config id into -o\n"
          "      --plot FILE.png     plot quant_err_max_px (log) and mismatch_pixels against\n"
          "                          fmt.xy_frac_bits, a line per su.rounding, bound dashed\n"
          "  -q, --quiet             no progress and no summary\n"
          "  -h, --help              this help\n"
          "The view of every configuration (render's, at each --size), and the base\n"
          "configuration the grid's assignments start from (a --grid key wins):\n",
          f);
    cli_groups_help(f, CLI_G_CAMERA | CLI_G_HW);
    fputs("\n"
          "Configuration ids: the scene varies slowest, then the size, then the grid keys\n"
          "in the order given (the last fastest); at most 100000 configurations.\n"
          "CSV columns: config_id,scene,width,height, one per grid key, compare's columns,\n"
          "error (empty unless that configuration failed).\n"
          "\n"
          "Exit status: 0 success, 2 usage error, 1 any other failure (including any\n"
          "configuration that failed; its row holds the message).\n",
          f);
}

static int sweep_usage(const char *what, const char *arg)
{
    fprintf(stderr, "patchline sweep: %s%s%s%s\nTry 'patchline sweep --help'.\n", what, arg[0] ? " '" : "", arg,
            arg[0] ? "'" : "");
    return EXIT_USAGE;
}

static void sweep_plan_free(sweep_plan_t *p)
{
    for (int g = 0; g < p->ngrid; g++) {
        for (long k = 0; k < p->grid[g].n; k++)
            free(p->grid[g].val[k]);
        free(p->grid[g].val);
        free(p->grid[g].key);
    }
    for (int s = 0; s < p->nscene; s++)
        scene_free(&p->scene[s]);
    free(p->header);
    memset(p, 0, sizeof *p);
}

/* A --grid value check: KEY=VAL through hwcfg_set on a scratch
 * configuration. Returns the exit code (0, 1, or 2 for malformed text). */
static int sweep_check_value(const sweep_grid_t *g, const char *val)
{
    size_t n = strlen(g->key) + 1 + strlen(val) + 1;
    char *a = malloc(n);
    if (!a) {
        fprintf(stderr, "patchline: out of memory\n");
        return 1;
    }
    snprintf(a, n, "%s=%s", g->key, val);
    rtl_config_t scratch;
    rtl_config_default(&scratch);
    pl_diag_t d = {0};
    int rc = hwcfg_set(&scratch, a, &d);
    free(a);
    if (rc == PL_OK)
        return 0;
    /* hwcfg's messages name the key; say it when one does not. */
    fprintf(stderr, "patchline: --grid '%s': %s%s%s\n", g->arg, strstr(d.msg, g->key) ? "" : g->key,
            strstr(d.msg, g->key) ? "" : ": ", d.msg);
    return rc == PL_ERR_USAGE || rc == PL_ERR_PARSE ? EXIT_USAGE : 1; /* as --hw-set (cli_hw_build) */
}

static int sweep_add_value(sweep_grid_t *g, const char *s, size_t len)
{
    if (g->n == g->cap) { /* doubling: a range of 10^5 values costs no quadratic copying */
        long ncap = g->cap ? 2 * g->cap : 16;
        char **nv = realloc(g->val, (size_t)ncap * sizeof *nv);
        if (!nv)
            return -1;
        g->val = nv;
        g->cap = ncap;
    }
    if (!(g->val[g->n] = malloc(len + 1)))
        return -1;
    memcpy(g->val[g->n], s, len);
    g->val[g->n][len] = 0;
    g->n++;
    return 0;
}

static int sweep_cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* Parse "KEY=SPEC" into g. Returns the exit code: 0, 2 for text that is not
 * of the form, 1 for a value hwcfg refuses or a range that is empty or too
 * long. */
static int sweep_parse_grid(const char *arg, sweep_grid_t *g)
{
    memset(g, 0, sizeof *g);
    g->arg = arg;
    const char *eq = strchr(arg, '=');
    if (!eq || eq == arg)
        return sweep_usage("--grid needs KEY=SPEC, not", arg);
    if (!(g->key = malloc((size_t)(eq - arg) + 1)))
        goto nomem;
    memcpy(g->key, arg, (size_t)(eq - arg));
    g->key[eq - arg] = 0;
    const char *spec = eq + 1;
    if (!*spec) {
        fprintf(stderr, "patchline sweep: --grid '%s': empty SPEC for key %s\nTry 'patchline sweep --help'.\n",
                arg, g->key);
        return EXIT_USAGE;
    }
    const char *dots = strstr(spec, "..");
    if (dots) {
        /* A..B: integers, A <= B, step 1. */
        char a_txt[32], b_txt[32];
        size_t la = (size_t)(dots - spec), lb = strlen(dots + 2);
        long a, b;
        if (la == 0 || lb == 0 || la >= sizeof a_txt || lb >= sizeof b_txt) {
            fprintf(stderr, "patchline sweep: --grid '%s': %s: the range must be A..B with integers A <= B\n"
                    "Try 'patchline sweep --help'.\n", arg, g->key);
            return EXIT_USAGE;
        }
        memcpy(a_txt, spec, la);
        a_txt[la] = 0;
        memcpy(b_txt, dots + 2, lb + 1);
        if (parse_long(a_txt, LONG_MIN / 4, LONG_MAX / 4, &a) || parse_long(b_txt, LONG_MIN / 4, LONG_MAX / 4, &b)) {
            fprintf(stderr, "patchline sweep: --grid '%s': %s: the range must be A..B with integers A <= B\n"
                    "Try 'patchline sweep --help'.\n", arg, g->key);
            return EXIT_USAGE;
        }
        if (a > b) {
            fprintf(stderr, "patchline: --grid '%s': %s: empty range %ld..%ld (A must be <= B)\n", arg, g->key, a,
                    b);
            return 1;
        }
        if (b - a >= SWEEP_MAX_CONFIGS) {
            fprintf(stderr, "patchline: --grid '%s': %s: %ld values, at most %ld configurations in all\n", arg,
                    g->key, b - a + 1, SWEEP_MAX_CONFIGS);
            return 1;
        }
        for (long v = a; v <= b; v++) {
            char t[32];
            int n = snprintf(t, sizeof t, "%ld", v);
            if (sweep_add_value(g, t, (size_t)n))
                goto nomem;
        }
    } else {
        for (const char *s = spec;;) {
            const char *c = strchr(s, ',');
            size_t l = c ? (size_t)(c - s) : strlen(s);
            if (l == 0) {
                fprintf(stderr, "patchline sweep: --grid '%s': %s: empty value in the list\n"
                        "Try 'patchline sweep --help'.\n", arg, g->key);
                return EXIT_USAGE;
            }
            if (g->n >= SWEEP_MAX_CONFIGS) {
                fprintf(stderr, "patchline: --grid '%s': %s: more than %ld values\n", arg, g->key,
                        SWEEP_MAX_CONFIGS);
                return 1;
            }
            if (sweep_add_value(g, s, l))
                goto nomem;
            if (!c)
                break;
            s = c + 1;
        }
        /* A value given twice, found in sorted order: n log n, not n^2. */
        char **sorted = malloc((size_t)g->n * sizeof *sorted);
        if (!sorted)
            goto nomem;
        memcpy(sorted, g->val, (size_t)g->n * sizeof *sorted);
        qsort(sorted, (size_t)g->n, sizeof *sorted, sweep_cmp_str);
        for (long k = 1; k < g->n; k++)
            if (!strcmp(sorted[k - 1], sorted[k])) {
                fprintf(stderr, "patchline: --grid '%s': %s: value '%s' given twice\n", arg, g->key, sorted[k]);
                free(sorted);
                return 1;
            }
        free(sorted);
    }
    for (long k = 0; k < g->n; k++) {
        int rc = sweep_check_value(g, g->val[k]);
        if (rc)
            return rc;
    }
    return 0;
nomem:
    fprintf(stderr, "patchline: out of memory\n");
    return 1;
}

/* The id's scene, size and value indices (see the top of the file). */
static void sweep_decode(const sweep_plan_t *p, long id, int *si, int *zi, long *gi)
{
    for (int g = p->ngrid - 1; g >= 0; g--) {
        gi[g] = id % p->grid[g].n;
        id /= p->grid[g].n;
    }
    *zi = (int)(id % p->nsize);
    *si = (int)(id / p->nsize);
}

/* ------------------------------------------------------------ CSV text */

/* s as one CSV field: CR and LF become blanks; quoted when it holds a
 * comma, a quote, or leading or trailing blanks. */
static void csv_put(FILE *f, const char *s)
{
    size_t l = strlen(s);
    int q = strpbrk(s, ",\"") != NULL || (l && (isspace((unsigned char)s[0]) || isspace((unsigned char)s[l - 1])));
    if (q)
        fputc('"', f);
    for (; *s; s++) {
        if (*s == '"')
            fputc('"', f);
        fputc(*s == '\n' || *s == '\r' ? ' ' : *s, f);
    }
    if (q)
        fputc('"', f);
}

/* Split a CSV line (no newline) into at most cap fields, unquoting into buf
 * (at least strlen(line) + 1 bytes). Returns the number of fields, or -1 for
 * a malformed quote or more than cap fields. */
static int csv_split(const char *line, char *buf, char **field, int cap)
{
    int n = 0;
    const char *s = line;
    char *o = buf;
    for (;;) {
        if (n == cap)
            return -1;
        field[n++] = o;
        if (*s == '"') {
            s++;
            for (;;) {
                if (!*s)
                    return -1;
                if (*s == '"') {
                    if (s[1] != '"')
                        break;
                    s++;
                }
                *o++ = *s++;
            }
            s++;
            if (*s && *s != ',')
                return -1;
        } else {
            while (*s && *s != ',') {
                if (*s == '"')
                    return -1;
                *o++ = *s++;
            }
        }
        *o++ = 0;
        if (!*s)
            return n;
        s++;
    }
}

static int csv_count(const char *line)
{
    char *buf = malloc(strlen(line) + 1);
    char **f = malloc(4096 * sizeof *f);
    int n = buf && f ? csv_split(line, buf, f, 4096) : -1;
    free(buf);
    free(f);
    return n;
}

/* What f wrote, as a string without its trailing newline (owned), or NULL. */
static char *memstream_line(char *text, size_t len)
{
    while (text && len && (text[len - 1] == '\n' || text[len - 1] == '\r'))
        text[--len] = 0;
    return text;
}

static int sweep_make_header(sweep_plan_t *p)
{
    char *cmp = NULL, *text = NULL;
    size_t clen = 0, len = 0;
    FILE *f = open_memstream(&cmp, &clen);
    if (!f)
        return -1;
    compare_csv_header(f);
    if (fclose(f) != 0)
        return -1;
    memstream_line(cmp, clen);
    if (strchr(cmp, '\n') || (p->ncompare = csv_count(cmp)) < 1) {
        fprintf(stderr, "patchline: compare_csv_header wrote no single header line\n");
        free(cmp);
        return -1;
    }
    if (!(f = open_memstream(&text, &len))) {
        free(cmp);
        return -1;
    }
    fputs("config_id,scene,width,height", f);
    for (int g = 0; g < p->ngrid; g++) {
        fputc(',', f);
        csv_put(f, p->grid[g].key);
    }
    fprintf(f, ",%s,error", cmp);
    free(cmp);
    if (fclose(f) != 0)
        return -1;
    p->header = text;
    return 0;
}

/* ------------------------------------------------------------ one configuration */

static void sweep_diag_text(const pl_diag_t *d, char *out, size_t cap)
{
    if (d->file[0] && d->line > 0)
        snprintf(out, cap, "%s:%d: %s", d->file, d->line, d->msg);
    else if (d->file[0])
        snprintf(out, cap, "%s: %s", d->file, d->msg);
    else
        snprintf(out, cap, "%s", d->msg[0] ? d->msg : "failed");
}

/* "SCENE WxH key=value ...", the configuration's canonical label. */
static void sweep_label(const sweep_plan_t *p, long id, char *out, size_t cap)
{
    int si, zi;
    long gi[SWEEP_MAX_GRIDS];
    sweep_decode(p, id, &si, &zi, gi);
    size_t n = (size_t)snprintf(out, cap, "%s %dx%d", p->scene[si].name, p->w[zi], p->h[zi]);
    for (int g = 0; g < p->ngrid && n < cap; g++)
        n += (size_t)snprintf(out + n, cap - n, " %s=%s", p->grid[g].key, p->grid[g].val[gi[g]]);
}

/* Run configuration id; *row gets its CSV row (owned, no newline). Returns 0
 * when it compared, 1 when the row is an error row, -1 out of memory. */
static int sweep_run_one(const sweep_plan_t *p, long id, char **row)
{
    int si, zi;
    long gi[SWEEP_MAX_GRIDS];
    sweep_decode(p, id, &si, &zi, gi);
    char err[600] = "";
    pl_diag_t d = {0};
    compare_result_t r;
    memset(&r, 0, sizeof r);

    /* The hardware: defaults, then the grid's assignments as one source
     * (a per-FIFO key wins over fifo.depth), then the cross-field rules. */
    rtl_config_t hw = p->base; /* --hw, --hw-set, --tolerance, --projection; a --grid key wins */
    char *assign[SWEEP_MAX_GRIDS] = {0};
    int rc = PL_OK;
    for (int g = 0; g < p->ngrid && rc == PL_OK; g++) {
        size_t n = strlen(p->grid[g].key) + strlen(p->grid[g].val[gi[g]]) + 2;
        if (!(assign[g] = malloc(n)))
            rc = pl_diag_set(&d, PL_ERR_NOMEM, NULL, 0, "out of memory");
        else
            snprintf(assign[g], n, "%s=%s", p->grid[g].key, p->grid[g].val[gi[g]]);
    }
    if (rc == PL_OK && p->ngrid)
        rc = hwcfg_set_list(&hw, p->ngrid, (const char *const *)assign, &d);
    for (int g = 0; g < p->ngrid; g++)
        free(assign[g]);
    if (rc == PL_OK)
        rc = hwcfg_check(&hw, &d);

    /* The camera: the scene's default view at this size, lit as render
     * lights it by default (over the viewer's left shoulder). */
    camera_t cam;
    if (rc == PL_OK) {
        cli_view_opts_t vo = p->view;
        vo.w = p->w[zi];
        vo.h = p->h[zi];
        rc = cli_camera(&p->scene[si], &vo, &cam, &d);
    }
    if (rc == PL_OK) {
        compare_opts_t o;
        memset(&o, 0, sizeof o);
        o.engine = p->engine;
        o.against = p->against;
        o.hw = &hw;
        o.flat_tol = hw.su_flatness_px; /* the reference subdivides to the same tolerance */
        rc = compare_run(&p->scene[si], &cam, &o, &r, NULL, &d);
    }
    if (rc != PL_OK)
        sweep_diag_text(&d, err, sizeof err);

    char *cmp = NULL;
    size_t clen = 0;
    if (rc == PL_OK) {
        FILE *cf = open_memstream(&cmp, &clen);
        if (!cf)
            return -1;
        compare_csv_row(cf, &r);
        if (fclose(cf) != 0)
            return -1;
        memstream_line(cmp, clen);
        int nc = strchr(cmp, '\n') ? -1 : csv_count(cmp);
        if (nc != p->ncompare) {
            snprintf(err, sizeof err, "compare_csv_row wrote %d columns, its header has %d", nc, p->ncompare);
            rc = PL_ERR_RANGE;
        }
    }
    char *text = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&text, &len);
    if (!f) {
        free(cmp);
        return -1;
    }
    fprintf(f, "%ld,", id);
    csv_put(f, p->scene[si].name);
    fprintf(f, ",%d,%d", p->w[zi], p->h[zi]);
    for (int g = 0; g < p->ngrid; g++) {
        fputc(',', f);
        csv_put(f, p->grid[g].val[gi[g]]);
    }
    if (rc == PL_OK) {
        fprintf(f, ",%s,", cmp);
    } else {
        for (int k = 0; k < p->ncompare; k++)
            fputc(',', f);
        fputc(',', f);
        csv_put(f, err);
    }
    free(cmp);
    if (fclose(f) != 0)
        return -1;
    *row = text;
    return rc == PL_OK ? 0 : 1;
}

/* ------------------------------------------------------------ tables of rows */

typedef struct sweep_table {
    char *header;         /* owned */
    char header_src[4200];/* where the header came from, for messages */
    char **row;           /* by config id; NULL: none */
    long cap;             /* ids 0..cap-1 */
} sweep_table_t;

static void sweep_table_free(sweep_table_t *t)
{
    for (long k = 0; k < t->cap; k++)
        free(t->row[k]);
    free(t->row);
    free(t->header);
    memset(t, 0, sizeof *t);
}

static int sweep_table_put(sweep_table_t *t, long id, char *row)
{
    if (id >= t->cap) {
        long nc = t->cap ? t->cap : 64;
        while (nc <= id)
            nc *= 2;
        char **nr = realloc(t->row, (size_t)nc * sizeof *nr);
        if (!nr)
            return -1;
        memset(nr + t->cap, 0, (size_t)(nc - t->cap) * sizeof *nr);
        t->row = nr;
        t->cap = nc;
    }
    t->row[id] = row;
    return 0;
}


/* Add the rows of one sweep CSV (a header, then rows) to t. The first file
 * sets t->header unless it is set; every file's header must equal it. With
 * want_id >= 0 the file must hold exactly that one row (row-ID.csv). */
static int sweep_table_read(sweep_table_t *t, const char *path, long want_id, pl_diag_t *d)
{
    char *buf;
    size_t len = 0;
    int rc = pl_read_file(path, want_id >= 0 ? SWEEP_MAX_ROW_BYTES : SWEEP_MAX_FILE_BYTES, &buf, &len, d);
    if (rc)
        return rc;
    if (memchr(buf, 0, len)) {
        free(buf);
        return pl_diag_set(d, PL_ERR_PARSE, path, 0, "holds a NUL byte: not a sweep CSV");
    }
    int ln = 0, rows = 0;
    char *s = buf;
    while (*s && rc == PL_OK) {
        ln++;
        char *nl = strchr(s, '\n');
        if (nl)
            *nl = 0;
        char *line = s;
        s = nl ? nl + 1 : s + strlen(s);
        if (strchr(line, '\r')) {
            rc = pl_diag_set(d, PL_ERR_PARSE, path, ln, "unexpected CR character");
            break;
        }
        if (ln == 1) {
            if (!t->header) {
                if (!(t->header = strdup(line))) {
                    rc = pl_diag_set(d, PL_ERR_NOMEM, path, ln, "out of memory");
                    break;
                }
                snprintf(t->header_src, sizeof t->header_src, "%s", path);
            } else if (strcmp(t->header, line) != 0) {
                rc = pl_diag_set(d, PL_ERR_PARSE, path, ln, "header differs from %s's", t->header_src);
            }
            continue;
        }
        if (!*line) {
            rc = pl_diag_set(d, PL_ERR_PARSE, path, ln, "empty line");
            break;
        }
        long id = 0;
        const char *c = line;
        if (!isdigit((unsigned char)*c))
            rc = pl_diag_set(d, PL_ERR_PARSE, path, ln, "config_id is not a non-negative integer");
        for (; rc == PL_OK && isdigit((unsigned char)*c); c++)
            if ((id = id * 10 + (*c - '0')) >= SWEEP_MAX_CONFIGS)
                rc = pl_diag_set(d, PL_ERR_RANGE, path, ln, "config_id beyond %ld", SWEEP_MAX_CONFIGS - 1);
        if (rc == PL_OK && *c != ',')
            rc = pl_diag_set(d, PL_ERR_PARSE, path, ln, "config_id is not a non-negative integer");
        if (rc == PL_OK && want_id >= 0 && id != want_id)
            rc = pl_diag_set(d, PL_ERR_PARSE, path, ln, "config_id %ld, but the file name says %ld", id, want_id);
        if (rc == PL_OK && id < t->cap && t->row[id])
            rc = pl_diag_set(d, PL_ERR_PARSE, path, ln, "config_id %ld appears twice", id);
        if (rc)
            break;
        char *copy = strdup(line);
        if (!copy || sweep_table_put(t, id, copy)) {
            free(copy);
            rc = pl_diag_set(d, PL_ERR_NOMEM, path, ln, "out of memory");
            break;
        }
        rows++;
    }
    if (rc == PL_OK && ln == 0)
        rc = pl_diag_set(d, PL_ERR_PARSE, path, 1, "empty file: expected a sweep header");
    else if (rc == PL_OK && want_id >= 0 && rows != 1)
        rc = pl_diag_set(d, PL_ERR_PARSE, path, ln + 1, "%d rows, expected one (config_id %ld)", rows, want_id);
    free(buf);
    return rc;
}

/* The last field (error) of a row, unquoted, into out; "" when empty. */
static void sweep_row_error(const char *row, char *out, size_t cap)
{
    out[0] = 0;
    size_t l = strlen(row);
    char *buf = malloc(l + 1);
    char **f = malloc(4096 * sizeof *f);
    int n = buf && f ? csv_split(row, buf, f, 4096) : -1;
    if (n > 0)
        snprintf(out, cap, "%s", f[n - 1]);
    else if (n < 0)
        snprintf(out, cap, "malformed row");
    free(buf);
    free(f);
}

/* Write the table to path atomically (a temporary name, then rename).
 * Counts the error rows into *failed and reports the first ten on stderr,
 * with their labels when the plan p is known (not for --merge). */
static int sweep_table_write(const sweep_table_t *t, const char *path, const sweep_plan_t *p, long *nrows,
                             long *failed)
{
    char tmp[4200];
    /* -o -: the CSV on standard output, checked at exit. A device or FIFO
     * (/dev/null) is written in place: a rename would replace it. */
    struct stat pst;
    int to_stdout = !strcmp(path, "-") || (stat(path, &pst) == 0 && !S_ISREG(pst.st_mode));
    if (snprintf(tmp, sizeof tmp, "%s.tmp-%ld", path, (long)getpid()) >= (int)sizeof tmp) {
        fprintf(stderr, "patchline: %s: path too long\n", path);
        return 1;
    }
    pl_diag_t od = {0};
    FILE *f = to_stdout ? pl_out_open(path, "the CSV", &od) : fopen(tmp, "w");
    if (!f && to_stdout) {
        cli_report(&od);
        return 1;
    }
    if (!f) {
        fprintf(stderr, "patchline: %s: cannot write: %s\n", path, strerror(errno));
        return 1;
    }
    fprintf(f, "%s\n", t->header);
    *nrows = *failed = 0;
    for (long k = 0; k < t->cap; k++) {
        if (!t->row[k])
            continue;
        fprintf(f, "%s\n", t->row[k]);
        (*nrows)++;
        char err[600];
        sweep_row_error(t->row[k], err, sizeof err);
        if (err[0]) {
            if (*failed < 10) {
                char label[512] = "";
                if (p && k < p->total)
                    sweep_label(p, k, label, sizeof label);
                fprintf(stderr, "patchline: sweep: config %ld%s%s%s failed: %s\n", k, label[0] ? " (" : "", label,
                        label[0] ? ")" : "", err);
            }
            (*failed)++;
        }
    }
    if (*failed > 10)
        fprintf(stderr, "patchline: sweep: ... %ld configurations failed in all\n", *failed);
    if (to_stdout) {
        pl_diag_t d = {0};
        if (pl_out_close(f, path, "the CSV", &d)) {
            cli_report(&d);
            return 1;
        }
        return 0;
    }
    int bad = ferror(f);
    int e = errno;
    if (fclose(f) != 0 && !bad) {
        bad = 1;
        e = errno;
    }
    if (bad || rename(tmp, path) != 0) {
        if (!bad)
            e = errno;
        unlink(tmp);
        fprintf(stderr, "patchline: %s: cannot write: %s\n", path, strerror(e ? e : EIO));
        return 1;
    }
    return 0;
}

/* ------------------------------------------------------------ --plot */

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
static int sweep_plot(const sweep_table_t *t, const char *png_out)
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

/* ------------------------------------------------------------ shell quoting */

/* s for POSIX sh: in single quotes, each ' as '\''. */
static void sh_quote(FILE *f, const char *s)
{
    fputc('\'', f);
    for (; *s; s++)
        if (*s == '\'')
            fputs("'\\''", f);
        else
            fputc(*s, f);
    fputc('\'', f);
}

/* ------------------------------------------------------------ local run */

enum { MSG_START = 1, MSG_OK = 2, MSG_FAIL = 3 };
typedef struct sweep_msg {
    uint32_t id;
    uint16_t slot;
    uint16_t kind;
} sweep_msg_t; /* 8 bytes: one write, atomic on a pipe */

#define WORKER_WRITE_FAILED 3

static int write_all(int fd, const void *p, size_t n)
{
    const char *c = p;
    while (n) {
        ssize_t w = write(fd, c, n);
        if (w < 0 && errno == EINTR)
            continue;
        if (w <= 0)
            return -1;
        c += w;
        n -= (size_t)w;
    }
    return 0;
}

/* A worker: take ids from job_r until EOF, append rows to part. Never
 * returns. */
static void sweep_worker(const sweep_plan_t *p, int slot, const char *part, int job_r, int msg_w)
{
    FILE *f = fopen(part, "w");
    if (!f) {
        fprintf(stderr, "patchline: %s: cannot write: %s\n", part, strerror(errno));
        _exit(WORKER_WRITE_FAILED);
    }
    fprintf(f, "%s\n", p->header);
    if (fflush(f) != 0) {
        fprintf(stderr, "patchline: %s: cannot write: %s\n", part, strerror(errno));
        _exit(WORKER_WRITE_FAILED);
    }
    for (;;) {
        uint32_t id;
        ssize_t n = read(job_r, &id, sizeof id);
        if (n < 0 && errno == EINTR)
            continue;
        if (n == 0)
            break;
        if (n != (ssize_t)sizeof id) {
            fprintf(stderr, "patchline: sweep worker: broken job queue\n");
            _exit(WORKER_WRITE_FAILED);
        }
        sweep_msg_t m = {id, (uint16_t)slot, MSG_START};
        write_all(msg_w, &m, sizeof m);
        char *row = NULL;
        int rc = sweep_run_one(p, (long)id, &row);
        if (rc < 0) {
            fprintf(stderr, "patchline: sweep worker: out of memory\n");
            _exit(WORKER_WRITE_FAILED);
        }
        fprintf(f, "%s\n", row);
        free(row);
        /* Each row reaches the file before it is reported done, so a worker
         * killed later loses nothing already reported. */
        if (fflush(f) != 0 || ferror(f)) {
            fprintf(stderr, "patchline: %s: cannot write: %s\n", part, strerror(errno ? errno : EIO));
            _exit(WORKER_WRITE_FAILED);
        }
        m.kind = rc ? MSG_FAIL : MSG_OK;
        write_all(msg_w, &m, sizeof m);
    }
    if (fclose(f) != 0) {
        fprintf(stderr, "patchline: %s: cannot write: %s\n", part, strerror(errno));
        _exit(WORKER_WRITE_FAILED);
    }
    _exit(0);
}

typedef struct sweep_slot {
    pid_t pid;   /* 0: not running */
    long cur;    /* the id it is running, -1 none */
    int gen;     /* part file generation */
} sweep_slot_t;

typedef struct sweep_progress {
    int quiet, tty;
    long total, done, shown; /* shown: the count last drawn (tty) */
    int last_decile;
    struct timespec last;
} sweep_progress_t;

static void sweep_progress_show(sweep_progress_t *pr, int final)
{
    if (pr->quiet)
        return;
    if (pr->tty) {
        struct timespec now;
        clock_gettime(CLOCK_MONOTONIC, &now);
        double dt = (double)(now.tv_sec - pr->last.tv_sec) + 1e-9 * (double)(now.tv_nsec - pr->last.tv_nsec);
        if (!final && (pr->done == pr->shown || (dt < 0.1 && pr->done != pr->total)))
            return;
        pr->shown = pr->done;
        pr->last = now;
        fprintf(stderr, "\rsweep: %ld/%ld done", pr->done, pr->total);
        if (final)
            fputs("\r\033[K", stderr);
    } else {
        int dec = (int)(10 * pr->done / pr->total);
        if (dec == pr->last_decile || final)
            return;
        pr->last_decile = dec;
        fprintf(stderr, "sweep: %ld/%ld done\n", pr->done, pr->total);
    }
    fflush(stderr);
}

/* Part file path of a slot's generation into out. */
static void sweep_part_path(const char *dir, int slot, int gen, char *out, size_t cap)
{
    snprintf(out, cap, "%s/part-%d-%d.csv", dir, slot, gen);
}

static pid_t sweep_spawn(const sweep_plan_t *p, const char *dir, int slot, int gen, int job_r, int job_w,
                         int msg_r, int msg_w)
{
    char part[4200];
    sweep_part_path(dir, slot, gen, part, sizeof part);
    fflush(NULL);
    pid_t pid = fork();
    if (pid == 0) {
        if (job_w >= 0)
            close(job_w);
        close(msg_r);
        signal(SIGPIPE, SIG_DFL);
        sweep_worker(p, slot, part, job_r, msg_w);
    }
    return pid;
}

/* Run every configuration over jobs workers, part files in dir; the rows
 * land in t (error rows for those lost). Returns 0, or 1 when a worker
 * could not write. */
static int sweep_local(const sweep_plan_t *p, int jobs, const char *dir, int quiet, sweep_table_t *t)
{
    int jp[2], mp[2];
    if (pipe(jp) != 0 || pipe(mp) != 0) {
        fprintf(stderr, "patchline: cannot create a pipe: %s\n", strerror(errno));
        return 1;
    }
    fcntl(jp[1], F_SETFL, O_NONBLOCK);
    fcntl(mp[0], F_SETFL, O_NONBLOCK);
    struct sigaction ign, old;
    memset(&ign, 0, sizeof ign);
    ign.sa_handler = SIG_IGN;
    sigemptyset(&ign.sa_mask);
    sigaction(SIGPIPE, &ign, &old);

    sweep_slot_t *slot = calloc((size_t)jobs, sizeof *slot);
    unsigned char *state = calloc((size_t)p->total, 1); /* 0 not done, else MSG_OK/MSG_FAIL */
    char **lost = calloc((size_t)p->total, sizeof *lost); /* why a configuration has no row */
    int status = 0, alive = 0, job_w = jp[1];
    long next = 0, respawns = 0;
    sweep_progress_t pr = {quiet, isatty(2), p->total, 0, -1, 0, {0, 0}};
    if (!slot || !state || !lost) {
        fprintf(stderr, "patchline: out of memory\n");
        status = 1;
        goto out;
    }
    for (int s = 0; s < jobs; s++) {
        slot[s].cur = -1;
        slot[s].pid = sweep_spawn(p, dir, s, 0, jp[0], job_w, mp[0], mp[1]);
        if (slot[s].pid < 0) {
            fprintf(stderr, "patchline: cannot fork: %s\n", strerror(errno));
            slot[s].pid = 0;
            status = 1;
            break;
        }
        alive++;
    }
    char carry[sizeof(sweep_msg_t)];
    size_t ncarry = 0;
    while (alive > 0) {
        /* Feed the queue: whole ids, at most PIPE_BUF bytes a write (atomic). */
        while (job_w >= 0 && next < p->total) {
            uint32_t ids[PIPE_BUF / sizeof(uint32_t)];
            size_t k = 0;
            while (k < sizeof ids / sizeof ids[0] && next + (long)k < p->total) {
                ids[k] = (uint32_t)(next + (long)k);
                k++;
            }
            ssize_t w = write(job_w, ids, k * sizeof ids[0]);
            if (w < 0)
                break; /* EAGAIN: full for now */
            next += w / (ssize_t)sizeof ids[0];
        }
        if (job_w >= 0 && next == p->total) {
            close(job_w); /* the workers see EOF once the queue drains */
            job_w = -1;
        }
        struct pollfd pf[2] = {{mp[0], POLLIN, 0}, {job_w, POLLOUT, 0}};
        poll(pf, job_w >= 0 ? 2 : 1, 100);

        /* Reap first, then read the messages: a reaped worker's last
         * messages are in the pipe by then. */
        pid_t reaped[SWEEP_MAX_JOBS];
        int wst[SWEEP_MAX_JOBS], nreaped = 0;
        pid_t pid;
        int st;
        while (nreaped < SWEEP_MAX_JOBS && (pid = waitpid(-1, &st, WNOHANG)) > 0) {
            reaped[nreaped] = pid;
            wst[nreaped++] = st;
        }
        for (;;) {
            char buf[4096];
            memcpy(buf, carry, ncarry);
            ssize_t n = read(mp[0], buf + ncarry, sizeof buf - ncarry);
            if (n <= 0)
                break;
            size_t have = ncarry + (size_t)n, off = 0;
            for (; off + sizeof(sweep_msg_t) <= have; off += sizeof(sweep_msg_t)) {
                sweep_msg_t m;
                memcpy(&m, buf + off, sizeof m);
                if (m.slot >= jobs || m.id >= p->total)
                    continue;
                if (m.kind == MSG_START) {
                    slot[m.slot].cur = m.id;
                } else {
                    slot[m.slot].cur = -1;
                    if (!state[m.id]) {
                        state[m.id] = (unsigned char)m.kind;
                        pr.done++;
                    }
                }
            }
            ncarry = have - off;
            memcpy(carry, buf + off, ncarry);
        }
        for (int r = 0; r < nreaped; r++) {
            int s;
            for (s = 0; s < jobs && slot[s].pid != reaped[r]; s++) {
            }
            if (s == jobs)
                continue;
            alive--;
            slot[s].pid = 0;
            int ok = WIFEXITED(wst[r]) && WEXITSTATUS(wst[r]) == 0;
            if (WIFEXITED(wst[r]) && WEXITSTATUS(wst[r]) == WORKER_WRITE_FAILED)
                status = 1; /* it said why */
            if (!ok && slot[s].cur >= 0 && !state[slot[s].cur]) {
                char why[128];
                if (WIFSIGNALED(wst[r]))
                    snprintf(why, sizeof why, "the worker running it was killed by signal %d (%s)",
                             WTERMSIG(wst[r]), strsignal(WTERMSIG(wst[r])));
                else
                    snprintf(why, sizeof why, "the worker running it exited with status %d",
                             WIFEXITED(wst[r]) ? WEXITSTATUS(wst[r]) : -1);
                lost[slot[s].cur] = strdup(why);
                state[slot[s].cur] = MSG_FAIL;
                pr.done++;
            }
            slot[s].cur = -1;
            /* Replace a worker that died while work may remain. */
            if (!ok && !(WIFEXITED(wst[r]) && WEXITSTATUS(wst[r]) == WORKER_WRITE_FAILED) &&
                pr.done < p->total && respawns < p->total + jobs) {
                respawns++;
                slot[s].gen++;
                pid_t np = sweep_spawn(p, dir, s, slot[s].gen, jp[0], job_w, mp[0], mp[1]);
                if (np > 0) {
                    slot[s].pid = np;
                    alive++;
                }
            }
        }
        sweep_progress_show(&pr, 0);
    }
    if (!quiet && pr.tty)
        sweep_progress_show(&pr, 1);
    if (job_w >= 0)
        close(job_w);

    /* Merge the part files, then account for every configuration. */
    for (int s = 0; s < jobs; s++)
        for (int g = 0; g <= slot[s].gen; g++) {
            char part[4200];
            pl_diag_t d = {0};
            sweep_part_path(dir, s, g, part, sizeof part);
            if (access(part, F_OK) != 0)
                continue;
            if (sweep_table_read(t, part, -1, &d)) {
                cli_report(&d);
                status = 1;
            }
        }
    for (long id = 0; id < p->total; id++) {
        if (id < t->cap && t->row[id])
            continue;
        /* No row: make an error row that says why. */
        char *row = NULL;
        char label[512];
        sweep_label(p, id, label, sizeof label);
        int si, zi;
        long gi[SWEEP_MAX_GRIDS];
        sweep_decode(p, id, &si, &zi, gi);
        size_t len = 0;
        FILE *f = open_memstream(&row, &len);
        if (!f) {
            status = 1;
            continue;
        }
        fprintf(f, "%ld,", id);
        csv_put(f, p->scene[si].name);
        fprintf(f, ",%d,%d", p->w[zi], p->h[zi]);
        for (int g = 0; g < p->ngrid; g++) {
            fputc(',', f);
            csv_put(f, p->grid[g].val[gi[g]]);
        }
        for (int k = 0; k <= p->ncompare; k++)
            fputc(',', f);
        csv_put(f, lost[id] ? lost[id] : "not run (no worker left)");
        if (fclose(f) != 0 || sweep_table_put(t, id, row)) {
            free(row);
            status = 1;
        }
    }
out:
    sigaction(SIGPIPE, &old, NULL);
    close(jp[0]);
    close(mp[0]);
    close(mp[1]);
    if (lost)
        for (long k = 0; k < p->total; k++)
            free(lost[k]);
    free(lost);
    free(state);
    free(slot);
    return status;
}

/* Remove a temporary part directory: only the files this run made. */
static void sweep_rm_parts(const char *dir)
{
    DIR *dh = opendir(dir);
    if (!dh)
        return;
    struct dirent *e;
    while ((e = readdir(dh))) {
        if (strncmp(e->d_name, "part-", 5) != 0)
            continue;
        char path[4400];
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        unlink(path);
    }
    closedir(dh);
    rmdir(dir);
}

/* mkdir DIR unless it is a directory already. */
static int sweep_mkdir(const char *dir)
{
    struct stat st;
    if (mkdir(dir, 0777) == 0 || (errno == EEXIST && stat(dir, &st) == 0 && S_ISDIR(st.st_mode)))
        return 0;
    fprintf(stderr, "patchline: %s: cannot create the directory: %s\n", dir,
            errno == EEXIST ? "exists and is not a directory" : strerror(errno));
    return 1;
}

/* ------------------------------------------------------------ --job, --emit-jobs, --merge */

static int sweep_job(const sweep_plan_t *p, long id, const char *dir, int quiet)
{
    if (sweep_mkdir(dir))
        return 1;
    char path[4200], tmp[4300];
    if (snprintf(path, sizeof path, "%s/row-%ld.csv", dir, id) >= (int)sizeof path) {
        fprintf(stderr, "patchline: --out '%s': path too long\n", dir);
        return 1;
    }
    snprintf(tmp, sizeof tmp, "%s/.row-%ld.csv.tmp-%ld", dir, id, (long)getpid());
    char *row = NULL;
    int rc = sweep_run_one(p, id, &row);
    if (rc < 0) {
        fprintf(stderr, "patchline: out of memory\n");
        return 1;
    }
    FILE *f = fopen(tmp, "w");
    if (!f) {
        fprintf(stderr, "patchline: %s: cannot write: %s\n", tmp, strerror(errno));
        free(row);
        return 1;
    }
    fprintf(f, "%s\n%s\n", p->header, row);
    int bad = ferror(f);
    if (fclose(f) != 0 || bad || rename(tmp, path) != 0) {
        fprintf(stderr, "patchline: %s: cannot write: %s\n", path, strerror(errno ? errno : EIO));
        unlink(tmp);
        free(row);
        return 1;
    }
    if (rc) {
        char err[600], label[512];
        sweep_row_error(row, err, sizeof err);
        sweep_label(p, id, label, sizeof label);
        fprintf(stderr, "patchline: sweep: config %ld (%s) failed: %s\n", id, label, err);
    } else if (!quiet) {
        printf("wrote %s\n", path);
    }
    free(row);
    return rc ? 1 : 0;
}

/* Close f; 1 when a write or the close failed. */
static int sweep_close_bad(FILE *f)
{
    int bad = ferror(f);
    return fclose(f) != 0 || bad;
}

/* path made absolute against the working directory (owned), or NULL. */
static char *sweep_abs(const char *path)
{
    if (path[0] == '/')
        return strdup(path);
    char cwd[4096];
    if (!getcwd(cwd, sizeof cwd))
        return NULL;
    size_t n = strlen(cwd) + 1 + strlen(path) + 1;
    char *a = malloc(n);
    if (a)
        snprintf(a, n, "%s/%s", cwd, path);
    return a;
}

/* The scene argument as a job line gives it: a built-in or random:... as is,
 * a file as an absolute path (the job may run in another directory). */
static char *sweep_scene_abs(const char *arg)
{
    for (int k = 0; scene_builtin_names[k]; k++)
        if (!strcmp(arg, scene_builtin_names[k]))
            return strdup(arg);
    if (!strncmp(arg, "random:", 7))
        return strdup(arg);
    return sweep_abs(arg);
}

static int sweep_emit(const sweep_plan_t *p, const char *jobs_path, const char *dir_arg, int quiet)
{
    char exe[4096];
    ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (n <= 0) {
        fprintf(stderr, "patchline: cannot find this program's path (/proc/self/exe): %s\n", strerror(errno));
        return 1;
    }
    exe[n] = 0;
    if (sweep_mkdir(dir_arg))
        return 1;
    char *dir = sweep_abs(dir_arg);
    if (!dir) {
        fprintf(stderr, "patchline: %s: %s\n", dir_arg, strerror(errno));
        return 1;
    }
    char *scenes[SWEEP_MAX_SCENES] = {0};
    int status = 1;
    for (int s = 0; s < p->nscene; s++)
        if (!(scenes[s] = sweep_scene_abs(p->scene_arg[s]))) {
            fprintf(stderr, "patchline: %s: %s\n", p->scene_arg[s], strerror(errno));
            goto done;
        }
    /* Everything but the id is the same on every line: build it once. */
    char *tail = NULL;
    size_t tlen = 0;
    FILE *tf = open_memstream(&tail, &tlen);
    if (!tf)
        goto done;
    fputs(" --out ", tf);
    sh_quote(tf, dir);
    fputs(" --engine ", tf);
    sh_quote(tf, p->engine_name);
    fputs(" --against ", tf);
    sh_quote(tf, p->against_name);
    for (int k = 0; k < p->npass; k++) { /* the view and the base hardware, as given */
        fprintf(tf, " --%s ", p->pass_opt[k]);
        sh_quote(tf, p->pass_arg[k]);
    }
    for (int z = 0; z < p->nsize; z++) {
        fputs(" --size ", tf);
        sh_quote(tf, p->size_arg[z]);
    }
    for (int g = 0; g < p->ngrid; g++) {
        fputs(" --grid ", tf);
        sh_quote(tf, p->grid[g].arg);
    }
    fputs(" --quiet --", tf);
    for (int s = 0; s < p->nscene; s++) {
        fputc(' ', tf);
        sh_quote(tf, scenes[s]);
    }
    if (fclose(tf) != 0)
        goto done;
    if (strchr(tail, '\n') || strchr(exe, '\n')) {
        fprintf(stderr, "patchline: --emit-jobs: an argument holds a newline; one command per line is impossible\n");
        free(tail);
        goto done;
    }
    char tmp[4200];
    snprintf(tmp, sizeof tmp, "%s.tmp-%ld", jobs_path, (long)getpid());
    /* "-" or a device (/dev/null) is written in place, not through a rename. */
    struct stat jst;
    int direct = !strcmp(jobs_path, "-") || (stat(jobs_path, &jst) == 0 && !S_ISREG(jst.st_mode));
    pl_diag_t od = {0};
    FILE *f = direct ? pl_out_open(jobs_path, "the jobs", &od) : fopen(tmp, "w");
    if (!f) {
        if (direct)
            cli_report(&od);
        else
            fprintf(stderr, "patchline: %s: cannot write: %s\n", jobs_path, strerror(errno));
        free(tail);
        goto done;
    }
    for (long id = 0; id < p->total; id++) {
        sh_quote(f, exe);
        fprintf(f, " sweep --job %ld%s\n", id, tail);
    }
    free(tail);
    if (direct) {
        if (pl_out_close(f, jobs_path, "the jobs", &od)) {
            cli_report(&od);
            goto done;
        }
    } else if (sweep_close_bad(f) || rename(tmp, jobs_path) != 0) {
        fprintf(stderr, "patchline: %s: cannot write: %s\n", jobs_path, strerror(errno ? errno : EIO));
        unlink(tmp);
        goto done;
    }
    if (!quiet) {
        printf("sweep: wrote %ld jobs to %s (rows go to %s)\n  run:   parallel --will-cite < ", p->total, jobs_path,
               dir);
        sh_quote(stdout, jobs_path);
        printf("   (or a Slurm array of %ld tasks, see docs/sweep.md)\n  merge: patchline sweep --merge ", p->total);
        sh_quote(stdout, dir);
        printf(" -o sweep.csv\n");
    }
    status = 0;
done:
    for (int s = 0; s < p->nscene; s++)
        free(scenes[s]);
    free(dir);
    return status;
}

static int sweep_merge(const char *dir, const char *out, const char *plot, int quiet)
{
    DIR *dh = opendir(dir);
    if (!dh) {
        fprintf(stderr, "patchline: %s: cannot open the directory: %s\n", dir, strerror(errno));
        return 1;
    }
    /* row-<digits>.csv, in id order (a bitmap of ids seen). */
    unsigned char *seen = calloc((size_t)SWEEP_MAX_CONFIGS, 1);
    if (!seen) {
        closedir(dh);
        fprintf(stderr, "patchline: out of memory\n");
        return 1;
    }
    struct dirent *e;
    long nfiles = 0, maxid = -1;
    while ((e = readdir(dh))) {
        const char *nm = e->d_name;
        if (strncmp(nm, "row-", 4) != 0 || !isdigit((unsigned char)nm[4]))
            continue;
        long id = 0;
        const char *c = nm + 4;
        for (; isdigit((unsigned char)*c); c++)
            if (id < SWEEP_MAX_CONFIGS)
                id = id * 10 + (*c - '0');
        if (strcmp(c, ".csv") != 0)
            continue;
        if (id >= SWEEP_MAX_CONFIGS) {
            fprintf(stderr, "patchline: %s/%s: config_id beyond %ld: not a row of a sweep\n", dir, nm,
                    SWEEP_MAX_CONFIGS - 1);
            closedir(dh);
            free(seen);
            return 1;
        }
        if (seen[id]) {
            fprintf(stderr, "patchline: %s/%s: config_id %ld has two row files\n", dir, nm, id);
            closedir(dh);
            free(seen);
            return 1;
        }
        seen[id] = 1;
        nfiles++;
        maxid = id > maxid ? id : maxid;
    }
    closedir(dh);
    if (!nfiles) {
        fprintf(stderr, "patchline: %s: no row-*.csv files\n", dir);
        free(seen);
        return 1;
    }
    sweep_table_t t = {0};
    int status = 0;
    long missing = 0, first_missing = -1;
    for (long id = 0; id <= maxid; id++) {
        if (!seen[id]) {
            if (!missing++)
                first_missing = id;
            continue;
        }
        char path[4200];
        pl_diag_t d = {0};
        snprintf(path, sizeof path, "%s/row-%ld.csv", dir, id);
        if (sweep_table_read(&t, path, id, &d)) {
            cli_report(&d);
            sweep_table_free(&t);
            free(seen);
            return 1;
        }
    }
    free(seen);
    if (missing) {
        fprintf(stderr, "patchline: %s: no row for config_id %ld%s (%ld of 0..%ld missing): jobs that did not "
                "finish?\n", dir, first_missing, missing > 1 ? " and others" : "", missing, maxid);
        status = 1;
    }
    long nrows, failed;
    if (sweep_table_write(&t, out, NULL, &nrows, &failed))
        status = 1;
    else if (!quiet)
        fprintf(strcmp(out, "-") ? stdout : stderr, "sweep: merged %ld rows (%ld failed) into %s\n", nrows, failed,
                out);
    if (failed)
        status = 1;
    if (plot && sweep_plot(&t, plot))
        status = 1;
    else if (plot && !quiet)
        fprintf(strcmp(out, "-") ? stdout : stderr, "  wrote %s\n", plot);
    sweep_table_free(&t);
    return status;
}

/* ------------------------------------------------------------ the command */

int cmd_sweep(int argc, char **argv)
{
    enum { OPT_SIZE = CLI_OPT_OWN, OPT_GRID, OPT_AGAINST, OPT_ENGINE, OPT_OUT, OPT_EMIT, OPT_PLOT, OPT_MERGE, OPT_JOB };
    static const struct option own[] = {
        {"size", required_argument, NULL, OPT_SIZE},     {"grid", required_argument, NULL, OPT_GRID},
        {"against", required_argument, NULL, OPT_AGAINST}, {"engine", required_argument, NULL, OPT_ENGINE},
        {"jobs", required_argument, NULL, 'j'},          {"out", required_argument, NULL, OPT_OUT},
        {"output", required_argument, NULL, 'o'},        {"emit-jobs", required_argument, NULL, OPT_EMIT},
        {"plot", required_argument, NULL, OPT_PLOT},     {"merge", required_argument, NULL, OPT_MERGE},
        {"job", required_argument, NULL, OPT_JOB},       {NULL, 0, NULL, 0},
    };
    struct option longopts[CLI_MAX_LONGOPTS];
    cli_longopts(CLI_G_CAMERA | CLI_G_HW | CLI_G_QUIET | CLI_G_HELP, own, longopts, CLI_MAX_LONGOPTS);
    cli_hw_opts_t ho;
    char *hw_abs = NULL; /* --hw's file, absolute, for the lines of --emit-jobs */
    sweep_plan_t *p = calloc(1, sizeof *p);
    if (!p) {
        fprintf(stderr, "patchline: out of memory\n");
        return 1;
    }
    p->engine_name = ENGINE_DEFAULT;
    p->against_name = CLI_AGAINST_DEFAULT;
    cli_opts_init(&p->view, &ho);
    const char *out_dir = NULL, *csv_out = NULL, *emit = NULL, *plot = NULL, *merge = NULL;
    long jobs = 0, job_id = -1;
    int quiet = 0, c, rc, status = 1;
    optind = 1;
    opterr = 0;
    while ((c = getopt_long(argc, argv, ":j:o:qh", longopts, NULL)) != -1) {
        switch (c) {
        case OPT_SIZE: {
            int w, h;
            if (p->nsize == SWEEP_MAX_SIZES) {
                status = sweep_usage("too many --size options, at most 256:", optarg);
                goto done;
            }
            if ((status = cli_size_option("sweep", optarg, &w, &h)))
                goto done;
            p->w[p->nsize] = w;
            p->h[p->nsize] = h;
            p->size_arg[p->nsize++] = optarg;
            break;
        }
        case OPT_GRID:
            if (p->ngrid == SWEEP_MAX_GRIDS) {
                status = sweep_usage("too many --grid options, at most 64:", optarg);
                goto done;
            }
            if ((status = sweep_parse_grid(optarg, &p->grid[p->ngrid++])))
                goto done;
            status = 1;
            for (int g = 0; g + 1 < p->ngrid; g++)
                if (!strcmp(p->grid[g].key, p->grid[p->ngrid - 1].key)) {
                    fprintf(stderr, "patchline sweep: --grid '%s': key %s is already swept by --grid '%s'\n"
                            "Try 'patchline sweep --help'.\n", optarg, p->grid[g].key, p->grid[g].arg);
                    status = EXIT_USAGE;
                    goto done;
                }
            break;
        case OPT_AGAINST: p->against_name = optarg; break;
        case OPT_ENGINE: p->engine_name = optarg; break;
        case 'j':
            if ((rc = parse_long(optarg, 1, SWEEP_MAX_JOBS, &jobs))) {
                /* as everywhere: not a number is usage (2), a number out of range is 1 */
                status = cli_value_error("sweep", rc, "-j", optarg, "1..1024");
                goto done;
            }
            break;
        case OPT_JOB:
            if ((rc = parse_long(optarg, 0, SWEEP_MAX_CONFIGS - 1, &job_id))) {
                status = rc == PL_ERR_USAGE ? sweep_usage("--job needs a configuration id, not", optarg)
                                            : cli_value_error("sweep", rc, "--job", optarg, "0..99999");
                goto done;
            }
            break;
        case OPT_OUT: out_dir = optarg; break;
        case 'o': csv_out = optarg; break;
        case OPT_EMIT: emit = optarg; break;
        case OPT_PLOT: plot = optarg; break;
        case OPT_MERGE: merge = optarg; break;
        case 'q': quiet = 1; break;
        case 'h':
            sweep_help(stdout);
            status = 0;
            goto done;
        default: /* the view and the base hardware (cli_common.h), kept for --emit-jobs */
            if ((status = cli_group_option("sweep", c, argv, &p->view, &ho, NULL)))
                goto done;
            status = 1;
            if (c == CLI_OPT_HW && !(optarg = hw_abs = sweep_abs(optarg))) {
                fprintf(stderr, "patchline: %s: %s\n", ho.file, strerror(errno));
                goto done;
            }
            if (p->npass == SWEEP_MAX_PASS) {
                status = sweep_usage("too many view and hardware options, at most 272:", optarg);
                goto done;
            }
            for (int k = 0; longopts[k].name; k++)
                if (longopts[k].val == c)
                    p->pass_opt[p->npass] = longopts[k].name;
            p->pass_arg[p->npass++] = optarg;
            break;
        }
    }
    if ((status = cli_hw_build(&ho, NULL, &p->base)))
        goto done;
    status = 1;
    {
        const char *opt[] = {"-o", "--plot", "--emit-jobs"};
        const char *path[] = {csv_out, plot, emit};
        if ((status = cli_check_outputs("sweep", NULL, 3, opt, path)))
            goto done;
    }
    status = EXIT_USAGE;
    if (merge) {
        if (optind < argc || p->ngrid || p->nsize || p->npass || emit || job_id >= 0 || jobs || out_dir) {
            sweep_usage("--merge DIR takes only -o, --plot and --quiet", "");
            goto done;
        }
        status = sweep_merge(merge, csv_out ? csv_out : "sweep.csv", plot, quiet);
        goto done;
    }
    if (optind >= argc) {
        sweep_usage("missing SCENE", "");
        goto done;
    }
    if (!p->ngrid) {
        sweep_usage("missing --grid KEY=SPEC", "");
        goto done;
    }
    if (emit && (job_id >= 0 || csv_out || plot || jobs)) {
        sweep_usage("--emit-jobs takes no --job, -o, --plot or -j", "");
        goto done;
    }
    if (job_id >= 0 && (csv_out || plot || jobs || !out_dir)) {
        sweep_usage(out_dir ? "--job takes no -o, --plot or -j" : "--job needs --out DIR", "");
        goto done;
    }
    if (argc - optind > SWEEP_MAX_SCENES) {
        sweep_usage("too many scenes, at most 256", "");
        goto done;
    }
    if (!(p->engine = engine_find(p->engine_name))) {
        sweep_usage("unknown engine", p->engine_name);
        goto done;
    }
    if (!(p->engine->caps & ENGINE_CAP_HW)) { /* the grid is of hardware keys: only engine rtl reads them */
        sweep_usage("the grid varies hardware keys, which only engine rtl reads; not", p->engine_name);
        goto done;
    }
    if (!strcmp(p->against_name, "float"))
        p->against = &engine_float;
    else if (!strcmp(p->against_name, "raycast"))
        p->against = &engine_raycast;
    else {
        sweep_usage("--against must be float or raycast, not", p->against_name);
        goto done;
    }
    if (!p->nsize) {
        p->w[0] = p->h[0] = 512;
        p->size_arg[0] = "512x512";
        p->nsize = 1;
    }
    status = 1;
    /* The number of configurations, capped before anything is allocated. */
    p->total = (long)(argc - optind) * p->nsize;
    for (int g = 0; g < p->ngrid; g++) {
        if (p->total > SWEEP_MAX_CONFIGS / p->grid[g].n) {
            p->total = SWEEP_MAX_CONFIGS + 1;
            break;
        }
        p->total *= p->grid[g].n;
    }
    if (p->total > SWEEP_MAX_CONFIGS) {
        fprintf(stderr, "patchline: sweep: more than %ld configurations (scenes x sizes x grid values)\n",
                SWEEP_MAX_CONFIGS);
        goto done;
    }
    if (job_id >= p->total) {
        fprintf(stderr, "patchline: --job %ld: this grid has configurations 0..%ld\n", job_id, p->total - 1);
        goto done;
    }
    for (int s = 0; optind + s < argc; s++) {
        pl_diag_t d = {0};
        p->scene_arg[s] = argv[optind + s];
        if (scene_load(p->scene_arg[s], &p->scene[s], &d)) {
            cli_report(&d);
            goto done;
        }
        p->nscene++;
    }
    if (sweep_make_header(p)) {
        fprintf(stderr, "patchline: cannot build the CSV header\n");
        goto done;
    }
    if (emit) {
        status = sweep_emit(p, emit, out_dir ? out_dir : "sweep-rows", quiet);
        goto done;
    }
    if (job_id >= 0) {
        status = sweep_job(p, job_id, out_dir, quiet);
        goto done;
    }

    /* The local run. */
    {
        /* Each worker holds its own copy of the scenes and frames, and the
         * configurations are CPU-bound: more workers than CPUs only add memory. */
        long n = sysconf(_SC_NPROCESSORS_ONLN);
        n = n < 1 ? 1 : n > SWEEP_MAX_JOBS ? SWEEP_MAX_JOBS : n;
        if (jobs > n && !quiet)
            fprintf(stderr, "patchline: sweep: -j %ld capped at the %ld online CPUs (each worker holds a copy of "
                            "the scenes and frames)\n", jobs, n);
        if (!jobs || jobs > n)
            jobs = n;
    }
    if (jobs > p->total)
        jobs = p->total;
    char dir[4096];
    int temp_dir = !out_dir;
    if (out_dir) {
        if (sweep_mkdir(out_dir))
            goto done;
        snprintf(dir, sizeof dir, "%s", out_dir);
    } else {
        if (pl_make_tmpdir("patchline-sweep", dir, sizeof dir))
            goto done;
    }
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    sweep_table_t t = {0};
    if (!(t.header = strdup(p->header))) {
        fprintf(stderr, "patchline: out of memory\n");
        goto done;
    }
    snprintf(t.header_src, sizeof t.header_src, "this sweep");
    status = sweep_local(p, (int)jobs, dir, quiet, &t);
    if (temp_dir)
        sweep_rm_parts(dir);
    const char *csv = csv_out ? csv_out : "sweep.csv";
    long nrows = 0, failed = 0;
    if (sweep_table_write(&t, csv, p, &nrows, &failed))
        status = 1;
    else if (failed)
        status = 1;
    clock_gettime(CLOCK_MONOTONIC, &t1);
    if (!quiet)
        fprintf(strcmp(csv, "-") ? stdout : stderr,
                "sweep: %ld configurations over %ld workers in %.1f s, %ld failed; wrote %s\n", p->total, jobs,
               (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec), failed, csv);
    if (plot) {
        if (sweep_plot(&t, plot))
            status = 1;
        else if (!quiet)
            fprintf(strcmp(csv, "-") ? stdout : stderr, "  wrote %s\n", plot);
    }
    sweep_table_free(&t);
done:
    free(hw_abs);
    sweep_plan_free(p);
    free(p);
    return status;
}
