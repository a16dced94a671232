/* gnuplot.h - running gnuplot for `patchline plot` and `patchline sweep --plot`.
 *
 * gnuplot is found on PATH and run with posix_spawnp (no shell), reading its
 * script on stdin; its stdout is discarded and its stderr is ours, so its
 * messages reach the user. The clean data files and the image live in a
 * private mkdtemp directory, from which the image is moved into place. Only
 * the temporary paths (checked to be quotable) and titles go into a script.
 */
#ifndef PL_GNUPLOT_H
#define PL_GNUPLOT_H

#include <stddef.h>
#include <stdio.h>

/* The first executable `name` on PATH (default /usr/bin:/bin; an empty entry
 * is the current directory), into out; 0 if found, -1 if not. */
int gp_find_on_path(const char *name, char *out, size_t cap);

/* gnuplot on PATH into exe; when it is not there, says so on stderr and
 * returns -1. */
int gp_find_gnuplot(char *exe, size_t cap);

/* Whether path s can go into a script in single quotes (no quote, backslash,
 * CR or LF). */
int gp_path_quotable(const char *s);

/* s as a gnuplot single-quoted string, each ' doubled; with mask_controls,
 * control characters (and DEL) are written as '?'. */
void gp_put_quoted(FILE *f, const char *s, int mask_controls);

/* A private directory $TMPDIR/PREFIX-XXXXXX (TMPDIR unset or empty: /tmp)
 * whose path is quotable, into dir. On failure says why on stderr, leaves
 * dir empty and returns -1. */
int gp_make_tmpdir(const char *prefix, char *dir, size_t cap);

/* Close a data file written with stdio: 0, or -1 when a write or the close
 * failed. */
int gp_close_data(FILE *f);

/* Run gnuplot (exe) with the script on its stdin. Returns its exit status,
 * 128 + the signal that killed it, or -1 with errno when it could not run. */
int gp_run(const char *exe, const char *script, size_t len);

/* gp_run, then check that it drew a non-empty png. Returns 0 when it did;
 * otherwise says what went wrong on stderr and returns -1. */
int gp_render(const char *exe, const char *script, size_t len, const char *png);

/* What gp_move could not do (errno tells why). */
enum { GP_MOVE_WRITE = -1, GP_MOVE_READ = -2 };

/* Move src to dst, copying when they are on different file systems (a partial
 * copy is removed). Returns 0, GP_MOVE_READ when src could not be opened for
 * the copy, or GP_MOVE_WRITE when dst could not be written; errno is set. */
int gp_move(const char *src, const char *dst);

#endif
