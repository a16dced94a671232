/* gnuplot.c - finding and running gnuplot, its temporary directory and moving
 * its image into place (see gnuplot.h). */
#include "gnuplot.h"

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include "fileio.h"

extern char **environ;

int gp_find_on_path(const char *name, char *out, size_t cap)
{
    const char *path = getenv("PATH");
    if (!path)
        path = "/usr/bin:/bin";
    for (;;) {
        const char *colon = strchr(path, ':');
        size_t l = colon ? (size_t)(colon - path) : strlen(path);
        /* An empty entry is the current directory. */
        int w = l ? snprintf(out, cap, "%.*s/%s", (int)l, path, name) : snprintf(out, cap, "./%s", name);
        struct stat st;
        if (w > 0 && (size_t)w < cap && stat(out, &st) == 0 && S_ISREG(st.st_mode) && access(out, X_OK) == 0)
            return 0;
        if (!colon)
            return -1;
        path = colon + 1;
    }
}

int gp_find_gnuplot(char *exe, size_t cap)
{
    if (gp_find_on_path("gnuplot", exe, cap) == 0)
        return 0;
    fprintf(stderr, "patchline: gnuplot not found: install gnuplot-nox (or put gnuplot on PATH)\n");
    return -1;
}

int gp_path_quotable(const char *s) { return !strpbrk(s, "'\"\n\r\\"); }

void gp_put_quoted(FILE *f, const char *s, int mask_controls)
{
    fputc('\'', f);
    for (; *s; s++) {
        if (*s == '\'')
            fputc('\'', f);
        fputc(mask_controls && ((unsigned char)*s < 0x20 || *s == 0x7f) ? '?' : *s, f);
    }
    fputc('\'', f);
}

int gp_make_tmpdir(const char *prefix, char *dir, size_t cap)
{
    const char *tmp = getenv("TMPDIR");
    if (tmp && !gp_path_quotable(tmp)) { /* the path goes into a gnuplot script */
        fprintf(stderr, "patchline: TMPDIR '%s' holds a quote, backslash or newline\n", tmp);
        dir[0] = 0;
        return -1;
    }
    return pl_make_tmpdir(prefix, dir, cap);
}

int gp_close_data(FILE *f)
{
    int bad = ferror(f);
    return fclose(f) != 0 || bad ? -1 : 0;
}

int gp_run(const char *exe, const char *script, size_t len)
{
    int fds[2];
    if (pipe(fds) != 0)
        return -1;
    fcntl(fds[0], F_SETFD, FD_CLOEXEC);
    fcntl(fds[1], F_SETFD, FD_CLOEXEC);
    posix_spawn_file_actions_t fa;
    if (posix_spawn_file_actions_init(&fa) != 0) {
        close(fds[0]);
        close(fds[1]);
        return -1;
    }
    posix_spawn_file_actions_adddup2(&fa, fds[0], 0);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    char *argv[] = {(char *)"gnuplot", NULL};
    pid_t pid;
    int e = posix_spawnp(&pid, exe, &fa, NULL, argv, environ);
    posix_spawn_file_actions_destroy(&fa);
    close(fds[0]);
    if (e != 0) {
        close(fds[1]);
        errno = e;
        return -1;
    }
    /* gnuplot may exit before reading everything: no SIGPIPE for us then. */
    struct sigaction ign, old;
    memset(&ign, 0, sizeof ign);
    ign.sa_handler = SIG_IGN;
    sigemptyset(&ign.sa_mask);
    sigaction(SIGPIPE, &ign, &old);
    for (size_t off = 0; off < len;) {
        ssize_t w = write(fds[1], script + off, len - off);
        if (w < 0 && errno == EINTR)
            continue;
        if (w <= 0)
            break; /* its exit status tells what went wrong */
        off += (size_t)w;
    }
    close(fds[1]);
    sigaction(SIGPIPE, &old, NULL);
    int st;
    while (waitpid(pid, &st, 0) < 0)
        if (errno != EINTR)
            return -1;
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + (WIFSIGNALED(st) ? WTERMSIG(st) : 0);
}

int gp_render(const char *exe, const char *script, size_t len, const char *png)
{
    int gst = gp_run(exe, script, len);
    if (gst < 0) {
        fprintf(stderr, "patchline: cannot run %s: %s\n", exe, strerror(errno));
        return -1;
    }
    struct stat st;
    if (gst != 0 || stat(png, &st) != 0 || st.st_size == 0) {
        if (gst > 128)
            fprintf(stderr, "patchline: gnuplot was killed by signal %d\n", gst - 128);
        else
            fprintf(stderr, "patchline: gnuplot failed (exit status %d); its messages are above\n", gst);
        return -1;
    }
    return 0;
}

int gp_move(const char *src, const char *dst)
{
    /* "-" (standard output) and a device or FIFO are written in place: a
     * rename would replace them. */
    struct stat dst_st;
    int in_place = !strcmp(dst, "-") || (stat(dst, &dst_st) == 0 && !S_ISREG(dst_st.st_mode));
    if (!in_place && rename(src, dst) == 0)
        return 0;
    if (!in_place && errno != EXDEV)
        return GP_MOVE_WRITE;
    FILE *in = fopen(src, "rb");
    if (!in)
        return GP_MOVE_READ;
    FILE *out = pl_out_open(dst, "the plot", NULL);
    if (!out) {
        int e = errno;
        fclose(in);
        errno = e;
        return GP_MOVE_WRITE;
    }
    char buf[1 << 15];
    size_t n;
    int bad = 0;
    while (!bad && (n = fread(buf, 1, sizeof buf, in)) > 0)
        bad = fwrite(buf, 1, n, out) != n;
    int e = errno;
    bad |= ferror(in) || ferror(out);
    fclose(in);
    errno = 0;
    if (pl_out_close(out, dst, "the plot", NULL) != 0 && !bad) {
        bad = 1;
        e = errno;
    }
    if (bad) {
        if (!in_place)
            unlink(dst);
        errno = e ? e : EIO;
        return GP_MOVE_WRITE;
    }
    return 0;
}
