/* sweep.h - the parts of `patchline sweep` below its command line
 * (src/cli/sweep_cmd.c parses the options and calls these).
 *
 *   sweep_plan.c     the grid plan: --grid KEY=SPEC values, configuration ids,
 *                    the CSV header, a configuration's label
 *   sweep_run.c      one configuration: hardware, camera, compare_run, its row
 *   sweep_csv.c      RFC 4180 fields: writing, splitting, counting
 *   sweep_table.c    the rows by configuration id: reading part and row files,
 *                    writing the merged CSV
 *   sweep_plot.c     --plot through gnuplot
 *   sweep_pool.c     the local run: fork/pipe worker pool and progress
 *   sweep_cluster.c  --job, --emit-jobs and --merge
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
 * A function that returns "the exit code" returns the command's: 0, 1 for a
 * failure, 2 (EXIT_USAGE) for text that is not of the form, its message on
 * stderr. */
#ifndef PL_SWEEP_H
#define PL_SWEEP_H

#include <stdio.h>

#include "cli_common.h"
#include "engine.h"
#include "pl_error.h"
#include "rtl.h"
#include "scene.h"

#define SWEEP_MAX_CONFIGS 100000L
#define SWEEP_MAX_GRIDS 64
#define SWEEP_MAX_SCENES 256
#define SWEEP_MAX_SIZES 256
#define SWEEP_MAX_JOBS 1024
#define SWEEP_MAX_FILE_BYTES (1024u << 20) /* one worker's part file of rows */
#define SWEEP_MAX_ROW_BYTES (1u << 20)     /* one row-ID.csv read by --merge: a header and one row */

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

/* Free what the plan owns (grids, scenes, header) and zero it. */
void sweep_plan_free(sweep_plan_t *p);
/* Parse "KEY=SPEC" into g. Returns the exit code: 0, 2 for text that is not
 * of the form, 1 for a value hwcfg refuses or a range that is empty or too
 * long. */
int sweep_parse_grid(const char *arg, sweep_grid_t *g);
/* The id's scene, size and value indices (gi: one per grid). */
void sweep_decode(const sweep_plan_t *p, long id, int *si, int *zi, long *gi);
/* p->header and p->ncompare from the grid and compare_csv_header; -1 on failure. */
int sweep_make_header(sweep_plan_t *p);
/* "SCENE WxH key=value ...", the configuration's canonical label. */
void sweep_label(const sweep_plan_t *p, long id, char *out, size_t cap);
/* A row's first columns, config_id,scene,width,height and the grid values,
 * onto f (no comma after the last). */
void sweep_put_key(FILE *f, const sweep_plan_t *p, long id);

/* Run configuration id; *row gets its CSV row (owned, no newline). Returns 0
 * when it compared, 1 when the row is an error row, -1 out of memory. */
int sweep_run_one(const sweep_plan_t *p, long id, char **row);

/* ------------------------------------------------------------ CSV text */

/* s as one CSV field: CR and LF become blanks; quoted when it holds a
 * comma, a quote, or leading or trailing blanks. */
void csv_put(FILE *f, const char *s);
/* Split a CSV line (no newline) into at most cap fields, unquoting into buf
 * (at least strlen(line) + 1 bytes). Returns the number of fields, or -1 for
 * a malformed quote or more than cap fields. */
int csv_split(const char *line, char *buf, char **field, int cap);
/* The fields of a line (at most 4096), or -1. */
int csv_count(const char *line);
/* text (len bytes, from open_memstream) without its trailing newline. */
char *memstream_line(char *text, size_t len);

/* ------------------------------------------------------------ tables of rows */

typedef struct sweep_table {
    char *header;         /* owned */
    char header_src[4200];/* where the header came from, for messages */
    char **row;           /* by config id; NULL: none */
    long cap;             /* ids 0..cap-1 */
} sweep_table_t;

void sweep_table_free(sweep_table_t *t);
/* t->row[id] = row (taken), growing the table; -1 out of memory. */
int sweep_table_put(sweep_table_t *t, long id, char *row);
/* Add the rows of one sweep CSV (a header, then rows) to t. The first file
 * sets t->header unless it is set; every file's header must equal it. With
 * want_id >= 0 the file must hold exactly that one row (row-ID.csv). */
int sweep_table_read(sweep_table_t *t, const char *path, long want_id, pl_diag_t *d);
/* The last field (error) of a row, unquoted, into out; "" when empty. */
void sweep_row_error(const char *row, char *out, size_t cap);
/* Write the table to path atomically (a temporary name, then rename; "-"
 * and devices in place). Counts the error rows into *failed and reports the
 * first ten on stderr, with their labels when the plan p is known (not for
 * --merge). Returns the exit code. */
int sweep_table_write(const sweep_table_t *t, const char *path, const sweep_plan_t *p, long *nrows,
                      long *failed);

/* The --plot of a merged table (see sweep --help); returns the exit code. */
int sweep_plot(const sweep_table_t *t, const char *png_out);

/* ------------------------------------------------------------ running */

/* Run every configuration over jobs workers, part files in dir; the rows
 * land in t (error rows for those lost). Returns 0, or 1 when a worker
 * could not write. */
int sweep_local(const sweep_plan_t *p, int jobs, const char *dir, int quiet, sweep_table_t *t);
/* Remove a temporary part directory: only the files this run made. */
void sweep_rm_parts(const char *dir);
/* mkdir DIR unless it is a directory already; 1 (said why) on failure. */
int sweep_mkdir(const char *dir);
/* path made absolute against the working directory (owned), or NULL with errno. */
char *sweep_abs(const char *path);
/* --job ID: configuration id into DIR/row-ID.csv; the exit code. */
int sweep_job(const sweep_plan_t *p, long id, const char *dir, int quiet);
/* --emit-jobs FILE: one shell command per configuration, rows to dir_arg;
 * the exit code. */
int sweep_emit(const sweep_plan_t *p, const char *jobs_path, const char *dir_arg, int quiet);
/* --merge DIR: DIR/row-*.csv by config id into out (and the plot); the exit
 * code. */
int sweep_merge(const char *dir, const char *out, const char *plot, int quiet);

#endif
