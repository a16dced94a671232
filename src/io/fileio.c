/* fileio.c - the one place where the host reads an input file whole and
 * opens and closes its output files (fileio.h). */
#include "fileio.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static const char *file_kind(mode_t m)
{
    if (S_ISFIFO(m)) return "a FIFO";
    if (S_ISCHR(m)) return "a character device";
    if (S_ISBLK(m)) return "a block device";
    if (S_ISSOCK(m)) return "a socket";
    return "not a regular file";
}

/* 1-based line of byte offset k in buf. */
static int line_of(const char *buf, size_t k)
{
    int ln = 1;
    for (size_t i = 0; i < k; i++)
        ln += buf[i] == '\n';
    return ln;
}

/* The first byte of p[0..n) no input can hold: NUL always, and with
 * PL_READ_NO_CONTROL any control byte but tab, LF and CR. NULL when none. */
static const char *first_bad(const char *p, size_t n, unsigned flags)
{
    if (!(flags & PL_READ_NO_CONTROL))
        return memchr(p, 0, n);
    for (size_t k = 0; k < n; k++) {
        unsigned char c = (unsigned char)p[k];
        if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7f)
            return p + k;
    }
    return NULL;
}

int pl_read_file(const char *path, size_t max_bytes, char **out, size_t *len, pl_diag_t *d)
{
    return pl_read_file_flags(path, max_bytes, 0, out, len, d);
}

int pl_read_file_flags(const char *path, size_t max_bytes, unsigned flags, char **out, size_t *len, pl_diag_t *d)
{
    *out = NULL;
    *len = 0;
    if (!path || !*path)
        return pl_diag_set(d, PL_ERR_IO, path, 0, "cannot open: empty file name");
    if (!strcmp(path, "-"))
        return pl_diag_set(d, PL_ERR_IO, path, 0, "standard input is not read here: give a file");
    /* O_NONBLOCK: opening a FIFO must not wait for a writer; it is refused below. */
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
    if (fd < 0)
        return pl_diag_set(d, PL_ERR_IO, path, 0, "cannot open: %s", strerror(errno));
    struct stat st;
    if (fstat(fd, &st) != 0) {
        int e = errno;
        close(fd);
        return pl_diag_set(d, PL_ERR_IO, path, 0, "cannot stat: %s", strerror(e));
    }
    if (S_ISDIR(st.st_mode)) {
        close(fd);
        return pl_diag_set(d, PL_ERR_IO, path, 0, "cannot read: %s", strerror(EISDIR));
    }
    if (!S_ISREG(st.st_mode)) {
        close(fd);
        return pl_diag_set(d, PL_ERR_IO, path, 0, "cannot read: %s, not a regular file", file_kind(st.st_mode));
    }
    if ((unsigned long long)st.st_size > max_bytes) {
        close(fd);
        return pl_diag_set(d, PL_ERR_NOMEM, path, 0, "file larger than the limit of %zu bytes (%zu MiB)", max_bytes,
                             max_bytes >> 20);
    }
    int fl = fcntl(fd, F_GETFL);
    if (fl >= 0)
        (void)fcntl(fd, F_SETFL, fl & ~O_NONBLOCK);
    /* The size is a hint (a file may grow while read): read at most one byte
     * past the limit, and stop at the first NUL, which no text input holds. */
    size_t cap = (size_t)st.st_size + 1, n = 0;
    if (cap > (1u << 16))
        cap = 1u << 16; /* grown by doubling as bytes arrive: nothing large before they are seen */
    if (cap < 4096)
        cap = 4096;
    if (cap > max_bytes + 1)
        cap = max_bytes + 1;
    char *buf = malloc(cap + 1);
    int rc = PL_OK;
    while (buf) {
        if (n == cap) {
            if (cap > max_bytes) {
                rc = pl_diag_set(d, PL_ERR_NOMEM, path, 0, "file larger than the limit of %zu bytes (%zu MiB)", max_bytes,
                             max_bytes >> 20);
                break;
            }
            size_t ncap = cap * 2 > max_bytes + 1 ? max_bytes + 1 : cap * 2;
            char *nb = realloc(buf, ncap + 1);
            if (!nb) {
                free(buf);
                buf = NULL;
                break;
            }
            buf = nb;
            cap = ncap;
        }
        /* 64 KiB at a time, so that a bad byte stops the read early */
        ssize_t got = read(fd, buf + n, cap - n < (1u << 16) ? cap - n : (1u << 16));
        if (got < 0 && errno == EINTR)
            continue;
        if (got < 0) {
            rc = pl_diag_set(d, PL_ERR_IO, path, 0, "cannot read: %s", strerror(errno));
            break;
        }
        if (got == 0)
            break;
        const char *bad = first_bad(buf + n, (size_t)got, flags);
        if (bad && !*bad) {
            rc = pl_diag_set(d, PL_ERR_PARSE, path, line_of(buf, (size_t)(bad - buf)),
                             "a NUL byte (at byte %zu): not a text file", (size_t)(bad - buf) + 1);
            break;
        }
        if (bad) {
            size_t col = 1;
            for (const char *q = bad; q > buf && q[-1] != '\n'; q--)
                col++;
            rc = pl_diag_set(d, PL_ERR_PARSE, path, line_of(buf, (size_t)(bad - buf)),
                             "invalid control byte 0x%02x at column %zu: not a text file", (unsigned char)*bad, col);
            break;
        }
        n += (size_t)got;
    }
    close(fd);
    if (!buf)
        return pl_diag_set(d, PL_ERR_NOMEM, path, 0, "out of memory reading the file");
    if (rc) {
        free(buf);
        return rc;
    }
    buf[n] = 0;
    *out = buf;
    *len = n;
    return PL_OK;
}

FILE *pl_out_open(const char *path, const char *what, pl_diag_t *d)
{
    if (!path || !*path) {
        pl_diag_set(d, PL_ERR_IO, path, 0, "cannot write %s: empty file name", what);
        return NULL;
    }
    if (!strcmp(path, "-"))
        return stdout;
    struct stat st;
    if (stat(path, &st) == 0 && S_ISDIR(st.st_mode)) {
        pl_diag_set(d, PL_ERR_IO, path, 0, "cannot write %s: a directory", what);
        return NULL;
    }
    if (stat(path, &st) == 0 && S_ISFIFO(st.st_mode)) {
        /* A FIFO is written only when a reader has it open: never wait for one. */
        int fd = open(path, O_WRONLY | O_NONBLOCK | O_CLOEXEC);
        if (fd < 0) {
            pl_diag_set(d, PL_ERR_IO, path, 0, "cannot write %s: %s", what,
                        errno == ENXIO ? "a FIFO that no process reads" : strerror(errno));
            return NULL;
        }
        int fl = fcntl(fd, F_GETFL);
        if (fl >= 0)
            (void)fcntl(fd, F_SETFL, fl & ~O_NONBLOCK);
        FILE *f = fdopen(fd, "wb");
        if (!f) {
            pl_diag_set(d, PL_ERR_IO, path, 0, "cannot write %s: %s", what, strerror(errno));
            close(fd);
        }
        return f;
    }
    errno = 0;
    FILE *f = fopen(path, "wb");
    if (!f)
        pl_diag_set(d, PL_ERR_IO, path, 0, "cannot open %s for writing: %s", what, strerror(errno ? errno : EIO));
    return f;
}

int pl_out_close(FILE *f, const char *path, const char *what, pl_diag_t *d)
{
    if (!f)
        return PL_ERR_IO;
    errno = 0;
    int bad = fflush(f) != 0 || ferror(f);
    int e = errno;
    if (f != stdout) {
        errno = 0;
        if (fclose(f) != 0 && !bad) {
            bad = 1;
            e = errno;
        }
    }
    if (bad)
        return pl_diag_set(d, PL_ERR_IO, f == stdout ? "standard output" : path, 0, "cannot write %s: %s", what,
                           strerror(e ? e : EIO));
    return PL_OK;
}

/* $TMPDIR/PREFIX-XXXXXX into out; the temporary root, or NULL after a message
 * when it does not fit. */
static const char *tmp_template(const char *prefix, char *out, size_t cap)
{
    const char *tmp = getenv("TMPDIR");
    if (!tmp || !*tmp)
        tmp = "/tmp";
    int w = snprintf(out, cap, "%s/%s-XXXXXX", tmp, prefix);
    if (w < 0 || (size_t)w >= cap) {
        fprintf(stderr, "patchline: TMPDIR '%s' is too long\n", tmp);
        out[0] = 0;
        return NULL;
    }
    return tmp;
}

int pl_make_tmpdir(const char *prefix, char *dir, size_t cap)
{
    const char *tmp = tmp_template(prefix, dir, cap);
    if (!tmp)
        return -1;
    if (!mkdtemp(dir)) {
        fprintf(stderr, "patchline: cannot create a temporary directory in %s: %s\n", tmp, strerror(errno));
        dir[0] = 0;
        return -1;
    }
    return 0;
}

int pl_make_tmpfile(const char *prefix, char *path, size_t cap)
{
    const char *tmp = tmp_template(prefix, path, cap);
    if (!tmp)
        return -1;
    int fd = mkstemp(path);
    if (fd < 0) {
        fprintf(stderr, "patchline: cannot create a temporary file in %s: %s\n", tmp, strerror(errno));
        path[0] = 0;
    }
    return fd;
}
