/* fileio.h - read a whole text file into memory, refusing what is not a
 * regular file or is over a limit; open and close an output file (or "-",
 * standard output) with every write checked; make a private temporary
 * directory. */
#ifndef PL_FILEIO_H
#define PL_FILEIO_H

#include <stddef.h>
#include <stdio.h>

#include "pl_error.h"

/* Read path into a malloc'ed, NUL-terminated buffer (*out, *len bytes). It
 * must name a regular file: a FIFO, device, socket or directory is refused at
 * once (a FIFO is opened without waiting for a writer), and so is "-" (no
 * input is read from standard input). A file whose size is over max_bytes is
 * refused before anything is read (PL_ERR_NOMEM, "file larger than the limit
 * of N bytes"), and so is one that grows past it while read. The first NUL
 * byte stops the read (PL_ERR_PARSE, with its line): every input is text. The
 * buffer grows with the bytes read (from 64 KiB), not with the declared size. */
int pl_read_file(const char *path, size_t max_bytes, char **out, size_t *len, pl_diag_t *d);

/* pl_read_file, and with PL_READ_NO_CONTROL in flags also stopping at the
 * first control byte but tab, LF and CR (PL_ERR_PARSE, its line and column):
 * for scenes, which hold none. */
#define PL_READ_NO_CONTROL 1u
int pl_read_file_flags(const char *path, size_t max_bytes, unsigned flags, char **out, size_t *len, pl_diag_t *d);

/* Open an output file for writing, "-" being standard output. what names the
 * output in messages ("the image", "stats"). A FIFO is opened only when a
 * process reads it (never waiting for one). NULL after filling d. */
FILE *pl_out_open(const char *path, const char *what, pl_diag_t *d);

/* Flush and close what pl_out_open returned (standard output is flushed, not
 * closed), checking the stream's error flag: a write that failed anywhere
 * (disk full, a closed pipe) is PL_ERR_IO with the path named. */
int pl_out_close(FILE *f, const char *path, const char *what, pl_diag_t *d);

/* Create a private directory $TMPDIR/PREFIX-XXXXXX (TMPDIR unset or empty:
 * /tmp) with mkdtemp; its path in dir. 0, or -1 after a message on stderr
 * (path too long, mkdtemp failed) with dir empty. */
int pl_make_tmpdir(const char *prefix, char *dir, size_t cap);

/* As pl_make_tmpdir for a file: creates $TMPDIR/PREFIX-XXXXXX with mkstemp,
 * its path in path. The open descriptor, or -1 after a message on stderr with
 * path empty. */
int pl_make_tmpfile(const char *prefix, char *path, size_t cap);

#endif
