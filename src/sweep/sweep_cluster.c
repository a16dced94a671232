/* sweep_cluster.c - sweep for a cluster: --emit-jobs writes one shell command
 * per configuration (for GNU parallel or a Slurm array), --job ID runs one
 * into DIR/row-ID.csv, and --merge DIR joins those rows by id. */
#include <ctype.h>
#include <dirent.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli.h"
#include "fileio.h"
#include "sweep.h"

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

/* mkdir DIR unless it is a directory already. */
int sweep_mkdir(const char *dir)
{
    struct stat st;
    if (mkdir(dir, 0777) == 0 || (errno == EEXIST && stat(dir, &st) == 0 && S_ISDIR(st.st_mode)))
        return 0;
    fprintf(stderr, "patchline: %s: cannot create the directory: %s\n", dir,
            errno == EEXIST ? "exists and is not a directory" : strerror(errno));
    return 1;
}

int sweep_job(const sweep_plan_t *p, long id, const char *dir, int quiet)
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

char *sweep_abs(const char *path)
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

int sweep_emit(const sweep_plan_t *p, const char *jobs_path, const char *dir_arg, int quiet)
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

int sweep_merge(const char *dir, const char *out, const char *plot, int quiet)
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
