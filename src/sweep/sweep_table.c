/* sweep_table.c - sweep's rows by configuration id: read from the workers'
 * part files and from --job's row-ID.csv files (bounded sizes, one header,
 * distinct ids), written as one CSV atomically. */
#include <ctype.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli.h"
#include "fileio.h"
#include "sweep.h"

void sweep_table_free(sweep_table_t *t)
{
    for (long k = 0; k < t->cap; k++)
        free(t->row[k]);
    free(t->row);
    free(t->header);
    memset(t, 0, sizeof *t);
}

int sweep_table_put(sweep_table_t *t, long id, char *row)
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
int sweep_table_read(sweep_table_t *t, const char *path, long want_id, pl_diag_t *d)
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
void sweep_row_error(const char *row, char *out, size_t cap)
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
int sweep_table_write(const sweep_table_t *t, const char *path, const sweep_plan_t *p, long *nrows,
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
