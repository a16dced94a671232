/* prof_file.h - the output file of a profiling observer (trace.c,
 * perline.c): opened before the frame, so a bad path fails before anything
 * is rendered, and closed keeping the first write error. */
#ifndef PL_PROF_FILE_H
#define PL_PROF_FILE_H

#include <errno.h>
#include <stdio.h>

#include "fileio.h"

/* Open path for what ("-": standard output), its name kept in keep[cap] for
 * the close's message; NULL after a message in d. */
static inline FILE *prof_file_open(const char *path, const char *what, char *keep, size_t cap, pl_diag_t *d)
{
    snprintf(keep, cap, "%s", path);
    return pl_out_open(path, what, d);
}

/* Flush and close f (standard output is flushed, not closed). e is the errno
 * of an earlier failed write, 0 if none; returns the first failure's errno,
 * 0 if there was none. */
static inline int prof_file_close(FILE *f, int e)
{
    if (fflush(f) != 0 && !e)
        e = errno ? errno : EIO;
    if (ferror(f) && !e)
        e = EIO;
    if (f != stdout && fclose(f) != 0 && !e)
        e = errno ? errno : EIO;
    return e;
}

#endif
