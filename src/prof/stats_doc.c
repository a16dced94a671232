/* stats_doc.c - writes docs/stats.md from the stats registries
 * (`ninja -C build stats-doc`; tests/test_stats.c checks the committed page). */
#include <stdio.h>
#include <string.h>

#include "stats.h"

int main(int argc, char **argv)
{
    if (argc != 2 || !strcmp(argv[1], "--help")) {
        fprintf(stderr, "usage: stats_doc FILE.md (- for standard output)\n");
        return 2;
    }
    FILE *f = strcmp(argv[1], "-") ? fopen(argv[1], "wb") : stdout;
    if (!f) {
        perror(argv[1]);
        return 1;
    }
    stats_write_doc(f);
    if (ferror(f) || (f != stdout && fclose(f) != 0)) {
        fprintf(stderr, "stats_doc: cannot write %s\n", argv[1]);
        return 1;
    }
    return 0;
}
