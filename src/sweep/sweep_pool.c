/* sweep_pool.c - sweep's local run. The parent forks -j workers and feeds
 * configuration ids through a pipe (a shared queue: whoever is free takes the
 * next). Each worker appends its rows to its own part file and reports "start
 * id" / "done id" on a status pipe, from which the parent draws the progress
 * line. A worker killed by a signal (an assert in the model, say) costs only
 * the configuration it was running, which becomes an error row; a fresh
 * worker takes its place. The parent then merges the part files by id. */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <poll.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "cli.h"
#include "sweep.h"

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
int sweep_local(const sweep_plan_t *p, int jobs, const char *dir, int quiet, sweep_table_t *t)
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
        size_t len = 0;
        FILE *f = open_memstream(&row, &len);
        if (!f) {
            status = 1;
            continue;
        }
        sweep_put_key(f, p, id);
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
void sweep_rm_parts(const char *dir)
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
