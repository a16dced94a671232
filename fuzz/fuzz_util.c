/* fuzz_util.c - see fuzz_util.h. */
#define _GNU_SOURCE /* nftw's FTW_DEPTH, FTW_PHYS */
#include "fuzz_util.h"

#include <fcntl.h>
#include <ftw.h>
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "engine.h"
#include "fileio.h"

static char g_dir[4096];

static int rm_entry(const char *path, const struct stat *st, int flag, struct FTW *f)
{
    (void)st;
    (void)flag;
    if (f->level == 0)
        return 0; /* keep the directory itself */
    remove(path);
    return 0;
}

static void fuzz_cleanup(void)
{
    nftw(g_dir, rm_entry, 16, FTW_DEPTH | FTW_PHYS);
    rmdir(g_dir);
}

void fuzz_init(void)
{
    static int done;
    if (done)
        return;
    done = 1;
    if (pl_make_tmpdir("pl-fuzz", g_dir, sizeof g_dir) || chdir(g_dir) != 0)
        abort();
    atexit(fuzz_cleanup);
    int nul = open("/dev/null", O_RDWR);
    if (nul < 0)
        abort();
    dup2(nul, 0);
    dup2(nul, 1);
    close(nul); /* stderr stays: libFuzzer's -close_fd_mask=2 silences the messages, not its reports */
    engine_sample_limit = 64 * 64; /* --size 64x64 without --aa, or 16x16 at --aa 4 */
}

void fuzz_after_run(void)
{
    fflush(stdout);
    clearerr(stdout);
    nftw(g_dir, rm_entry, 16, FTW_DEPTH | FTW_PHYS);
    /* optind = 0 makes glibc reinitialise getopt: no pointer into the last argv survives. */
    char prog[] = "x";
    char *argv[] = {prog, NULL};
    optind = 0;
    opterr = 0;
    (void)getopt(1, argv, "");
}

int fuzz_write(const char *name, const void *data, size_t n)
{
    FILE *f = fopen(name, "wb");
    if (!f)
        return -1;
    size_t w = fwrite(data, 1, n, f);
    return fclose(f) == 0 && w == n ? 0 : -1;
}
