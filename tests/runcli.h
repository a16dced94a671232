/* runcli.h - run a program in a child process for the end-to-end CLI tests:
 * stdin from /dev/null, stdout and stderr into files, and a watchdog that
 * kills a child running too long, so a hang fails a test instead of blocking
 * the suite. */
#ifndef PL_TESTS_RUNCLI_H
#define PL_TESTS_RUNCLI_H

#include <stddef.h>

#define RUNCLI_MAX_ARGS 24

typedef struct runcli_spec {
    const char *cwd;      /* the child's working directory; NULL: the caller's */
    const char *path_env; /* replaces PATH for the child; NULL: PATH unchanged */
    const char *out_path; /* the child's stdout, created or truncated; NULL: /dev/null */
    const char *err_path; /* likewise its stderr */
    long timeout_ms;      /* the watchdog: SIGKILL to the child's process group after this */
} runcli_spec_t;

/* Runs prog with args (NULL-terminated, not counting argv[0], at most
 * RUNCLI_MAX_ARGS) as sp says and waits for it. The child leads its own
 * process group, so the watchdog kills what it started too. Returns the wait
 * status; *timedout is 1 when the watchdog fired, else 0. Exit status 126
 * from the child: its redirections or chdir failed; 127: exec failed. */
int runcli_run(const char *prog, const char *const *args, const runcli_spec_t *sp, int *timedout);

/* dir/name into out, asserting it fits. */
void runcli_path(char *out, size_t cap, const char *dir, const char *name);

typedef struct runcli_result {
    int status; /* exit code; -1 if it did not exit normally */
    char out[16384];
    char err[16384];
} runcli_result_t;

/* runcli_run in dir (also its working directory) with path_env as in
 * runcli_spec_t, its stdout and stderr read into r (truncated to fit) through
 * the files dir/.stdout and dir/.stderr, which are removed. Fails the test
 * when the watchdog fires after timeout_ms. */
void runcli_capture(runcli_result_t *r, const char *prog, const char *const *args, const char *dir,
                    const char *path_env, long timeout_ms);

/* Fails the test unless r exited with status and, when needle is not NULL,
 * its stderr contains needle. */
void runcli_expect(const runcli_result_t *r, int status, const char *needle);

/* The CLI under test: env PL_CLI (default ./patchline), made absolute, into
 * out. Returns 0, or -1 after "TEST: the CLI '...' is not executable (set
 * PL_CLI)" on stderr. */
int runcli_find_cli(const char *test, char *out, size_t cap);

/* The usual group set-up of a CLI test: runcli_find_cli into cli, then a
 * private temporary directory $TMPDIR/TEST-XXXXXX (pl_make_tmpdir) into tmp.
 * 0, or -1 after a message on stderr. */
int runcli_group_setup(const char *test, char *cli, size_t clicap, char *tmp, size_t tmpcap);

/* The cmocka group set-up and tear-down of a CLI test: runcli_setup finds
 * the CLI (runcli_find_cli) into runcli_cli and makes a private temporary
 * directory $TMPDIR/pl-cli-XXXXXX into runcli_tmp; runcli_teardown removes
 * it with everything in it. */
extern char runcli_cli[4096], runcli_tmp[4096];
int runcli_setup(void **state);
int runcli_teardown(void **state);

/* Removes path and, when it is a directory, everything below it (links are
 * removed, not followed; directories made unreadable by a test are made
 * readable first). 0 (also when path is empty or absent), or -1 when
 * something could not be removed. */
int runcli_rmtree(const char *path);

/* 1 when an executable `name` is on PATH (default /usr/bin:/bin; an empty
 * entry is the current directory), else 0. */
int runcli_on_path(const char *name);

/* Writes text to the file dir/name, asserting it succeeds. */
void runcli_write_text(const char *dir, const char *name, const char *text);

/* Fails the test unless path is a PNG (signature, then IHDR) of w x h. */
void runcli_check_png(const char *path, unsigned long w, unsigned long h);

#endif
