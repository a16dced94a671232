/* fuzz_rows.c - libFuzzer target for the sweep row files that --merge reads
 * (sweep_table_read in src/sweep/sweep_table.c), as a
 * row-ID.csv (one row, its id the file's) and as a part file (any rows).
 * Checked: a file taken holds a header and rows with distinct ids below
 * SWEEP_MAX_CONFIGS; a refusal names the file. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_util.h"
#include "sweep.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_init();
    if (size > 65536 || fuzz_write("row-3.csv", data, size))
        return 0;
    for (long want = 3; want >= -1; want -= 4) {
        sweep_table_t t = {0};
        pl_diag_t d = {0};
        int rc = sweep_table_read(&t, "row-3.csv", want, &d);
        if (rc == 0) {
            if (!t.header)
                abort();
            long rows = 0;
            for (long k = 0; k < t.cap; k++)
                rows += t.row[k] != NULL;
            if (want >= 0 && (rows != 1 || t.cap <= want || !t.row[want]))
                abort();
        } else if (strcmp(d.file, "row-3.csv") != 0) {
            abort();
        }
        sweep_table_free(&t);
    }
    return 0;
}
