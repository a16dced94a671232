/* fileio.h - read a whole file into memory, refusing anything over a limit;
 * make a private temporary directory. */
#ifndef PL_FILEIO_H
#define PL_FILEIO_H

#include <stddef.h>

#include "pl_error.h"

/* Read path into a malloc'ed, NUL-terminated buffer (*out, *len bytes). A file
 * of more than max_bytes is refused with PL_ERR_RANGE ("file larger than N
 * MiB"); the buffer grows with what is read, never with a declared size. */
int pl_read_file(const char *path, size_t max_bytes, char **out, size_t *len, pl_diag_t *d);

/* Create a private directory $TMPDIR/PREFIX-XXXXXX (TMPDIR unset or empty:
 * /tmp) with mkdtemp; its path in dir. 0, or -1 after a message on stderr
 * (path too long, mkdtemp failed) with dir empty. */
int pl_make_tmpdir(const char *prefix, char *dir, size_t cap);

#endif
