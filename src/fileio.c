#include "fileio.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int pl_read_file(const char *path, size_t max_bytes, char **out, size_t *len, pl_diag_t *d)
{
    *out = NULL;
    *len = 0;
    FILE *f = fopen(path, "rb");
    if (!f)
        return pl_diag_set(d, PL_ERR_IO, path, 0, "cannot open: %s", strerror(errno));
    size_t cap = 1 << 14, n = 0;
    char *buf = malloc(cap + 1);
    int rc = PL_OK;
    while (buf) {
        if (n == cap) {
            if (cap > max_bytes)
                break; /* one byte more than allowed is enough to refuse */
            char *nb = realloc(buf, cap * 2 + 1);
            if (!nb) {
                free(buf);
                buf = NULL;
                break;
            }
            buf = nb;
            cap *= 2;
        }
        size_t got = fread(buf + n, 1, cap - n, f);
        n += got;
        if (got == 0)
            break;
    }
    if (!buf)
        rc = pl_diag_set(d, PL_ERR_NOMEM, path, 0, "out of memory reading the file");
    else if (ferror(f))
        rc = pl_diag_set(d, PL_ERR_IO, path, 0, "cannot read: %s", strerror(errno ? errno : EIO));
    else if (n > max_bytes)
        rc = pl_diag_set(d, PL_ERR_RANGE, path, 0, "file larger than %zu MiB", max_bytes >> 20);
    fclose(f);
    if (rc) {
        free(buf);
        return rc;
    }
    buf[n] = 0;
    *out = buf;
    *len = n;
    return PL_OK;
}

int pl_make_tmpdir(const char *prefix, char *dir, size_t cap)
{
    const char *tmp = getenv("TMPDIR");
    if (!tmp || !*tmp)
        tmp = "/tmp";
    int w = snprintf(dir, cap, "%s/%s-XXXXXX", tmp, prefix);
    if (w < 0 || (size_t)w >= cap) {
        fprintf(stderr, "patchline: TMPDIR '%s' is too long\n", tmp);
        dir[0] = 0;
        return -1;
    }
    if (!mkdtemp(dir)) {
        fprintf(stderr, "patchline: cannot create a temporary directory in %s: %s\n", tmp, strerror(errno));
        dir[0] = 0;
        return -1;
    }
    return 0;
}
