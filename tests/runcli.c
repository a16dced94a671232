/* runcli.c - a child process with redirections and a watchdog for the CLI
 * tests (see runcli.h). */
#include "runcli.h"

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <fcntl.h>
#include <dirent.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "fileio.h"

static void sleep_ms(long ms)
{
    struct timespec ts = {ms / 1000, (ms % 1000) * 1000000L};
    while (nanosleep(&ts, &ts) != 0 && errno == EINTR) {
    }
}

static int open_out(const char *path)
{
    return path ? open(path, O_WRONLY | O_CREAT | O_TRUNC, 0600) : open("/dev/null", O_WRONLY);
}

int runcli_run(const char *prog, const char *const *args, const runcli_spec_t *sp, int *timedout)
{
    char *argv[RUNCLI_MAX_ARGS + 2];
    int argc = 0;
    argv[argc++] = (char *)(uintptr_t)prog; /* execv does not write them */
    for (int k = 0; args[k]; k++) {
        assert_true(argc <= RUNCLI_MAX_ARGS);
        argv[argc++] = (char *)(uintptr_t)args[k];
    }
    argv[argc] = NULL;
    *timedout = 0;

    fflush(stdout);
    fflush(stderr);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid > 0)
        setpgid(pid, pid); /* also here, so the group exists before any kill */
    if (pid == 0) {
        setpgid(0, 0); /* own process group: the watchdog kills it whole */
        int in = open("/dev/null", O_RDONLY);
        int fo = open_out(sp->out_path);
        int fe = open_out(sp->err_path);
        if (in < 0 || fo < 0 || fe < 0)
            _exit(126);
        if (dup2(in, 0) < 0 || dup2(fo, 1) < 0 || dup2(fe, 2) < 0)
            _exit(126);
        if (in > 2)
            close(in);
        if (fo > 2)
            close(fo);
        if (fe > 2)
            close(fe);
        if (sp->cwd && chdir(sp->cwd) != 0)
            _exit(126);
        if (sp->path_env && setenv("PATH", sp->path_env, 1) != 0)
            _exit(126);
        execv(argv[0], argv);
        _exit(127);
    }

    int st = 0;
    long waited = 0;
    for (;;) {
        pid_t w = waitpid(pid, &st, WNOHANG);
        if (w == pid)
            break;
        if (w < 0 && errno != EINTR)
            fail_msg("waitpid: %s", strerror(errno));
        if (waited >= sp->timeout_ms) {
            kill(-pid, SIGKILL);
            kill(pid, SIGKILL);
            while (waitpid(pid, &st, 0) < 0 && errno == EINTR) {
            }
            *timedout = 1;
            break;
        }
        long step = waited < 100 ? 2 : 20;
        sleep_ms(step);
        waited += step;
    }
    return st;
}

void runcli_path(char *out, size_t cap, const char *dir, const char *name)
{
    int n = snprintf(out, cap, "%s/%s", dir, name);
    assert_true(n > 0 && (size_t)n < cap);
}

/* The start of file path into buf (NUL-terminated; empty when it cannot be
 * read), then the file is removed. */
static void read_into(const char *path, char *buf, size_t cap)
{
    buf[0] = 0;
    FILE *f = fopen(path, "r");
    if (f) {
        size_t n = fread(buf, 1, cap - 1, f);
        buf[n] = 0;
        fclose(f);
    }
    unlink(path);
}

void runcli_capture(runcli_result_t *r, const char *prog, const char *const *args, const char *dir,
                    const char *path_env, long timeout_ms)
{
    memset(r, 0, sizeof *r);
    char outp[4200], errp[4200];
    runcli_path(outp, sizeof outp, dir, ".stdout");
    runcli_path(errp, sizeof errp, dir, ".stderr");
    const runcli_spec_t sp = {
        .cwd = dir, .path_env = path_env, .out_path = outp, .err_path = errp, .timeout_ms = timeout_ms};
    int timedout;
    int st = runcli_run(prog, args, &sp, &timedout);
    if (timedout)
        fail_msg("%s: no exit within %ld ms", prog, timeout_ms);
    r->status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    read_into(outp, r->out, sizeof r->out);
    read_into(errp, r->err, sizeof r->err);
}

void runcli_expect(const runcli_result_t *r, int status, const char *needle)
{
    if (r->status != status)
        fail_msg("exit status %d, expected %d; stderr:\n%s", r->status, status, r->err);
    if (needle && !strstr(r->err, needle))
        fail_msg("stderr does not contain \"%s\":\n%s", needle, r->err);
}

int runcli_find_cli(const char *test, char *out, size_t cap)
{
    const char *cli = getenv("PL_CLI");
    if (!cli || !*cli)
        cli = "./patchline";
    if (cli[0] == '/') {
        snprintf(out, cap, "%s", cli);
    } else {
        char cwd[2048];
        if (!getcwd(cwd, sizeof cwd))
            return -1;
        snprintf(out, cap, "%s/%s", cwd, cli);
    }
    if (access(out, X_OK) != 0) {
        fprintf(stderr, "%s: the CLI '%s' is not executable (set PL_CLI)\n", test, out);
        return -1;
    }
    return 0;
}

int runcli_group_setup(const char *test, char *cli, size_t clicap, char *tmp, size_t tmpcap)
{
    return runcli_find_cli(test, cli, clicap) || pl_make_tmpdir(test, tmp, tmpcap) ? -1 : 0;
}

char runcli_cli[4096], runcli_tmp[4096];

int runcli_setup(void **state)
{
    (void)state;
    return runcli_group_setup("pl-cli", runcli_cli, sizeof runcli_cli, runcli_tmp, sizeof runcli_tmp);
}

int runcli_teardown(void **state)
{
    (void)state;
    return runcli_rmtree(runcli_tmp);
}

int runcli_rmtree(const char *path)
{
    struct stat st;
    if (!path[0] || lstat(path, &st) != 0)
        return !path[0] || errno == ENOENT ? 0 : -1;
    if (!S_ISDIR(st.st_mode))
        return unlink(path);
    chmod(path, 0700); /* a test may have taken the permissions away */
    DIR *d = opendir(path);
    if (!d)
        return -1;
    int bad = 0;
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, ".."))
            continue;
        size_t n = strlen(path) + 1 + strlen(e->d_name) + 1;
        char *sub = malloc(n);
        if (!sub) {
            bad = 1;
            break;
        }
        snprintf(sub, n, "%s/%s", path, e->d_name);
        bad |= runcli_rmtree(sub) != 0;
        free(sub);
    }
    closedir(d);
    return rmdir(path) || bad ? -1 : 0;
}

int runcli_on_path(const char *name)
{
    const char *path = getenv("PATH");
    char buf[4200];
    for (const char *p = path ? path : "/usr/bin:/bin"; p;) {
        const char *c = strchr(p, ':');
        int l = c ? (int)(c - p) : (int)strlen(p);
        snprintf(buf, sizeof buf, "%.*s/%s", l ? l : 1, l ? p : ".", name);
        if (access(buf, X_OK) == 0)
            return 1;
        p = c ? c + 1 : NULL;
    }
    return 0;
}

static unsigned long be32(const unsigned char *p)
{
    return (unsigned long)p[0] << 24 | (unsigned long)p[1] << 16 | (unsigned long)p[2] << 8 | p[3];
}

void runcli_check_png(const char *path, unsigned long w, unsigned long h)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        fail_msg("%s was not written", path);
    unsigned char b[24];
    size_t n = fread(b, 1, sizeof b, f);
    fclose(f);
    static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    assert_int_equal(n, sizeof b);
    assert_memory_equal(b, sig, 8);
    assert_memory_equal(b + 12, "IHDR", 4);
    assert_int_equal(be32(b + 16), w);
    assert_int_equal(be32(b + 20), h);
}

void runcli_write_text(const char *dir, const char *name, const char *text)
{
    char path[4200];
    runcli_path(path, sizeof path, dir, name);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    assert_int_equal(fclose(f), 0);
}
