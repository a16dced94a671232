/* fuzz_csv.c - libFuzzer target for the per-line CSV reader of `patchline
 * plot per-line` (plot_read_csv and its per-line plot_parse_row, static in
 * src/cli/plot_cmd.c, included here). Checked: a file taken has 1..PLOT_MAX_ROWS
 * rows; a refusal names the file. */
#include "../src/cli/plot_cmd.c"

#include "fuzz_util.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_init();
    if (size > 65536 || fuzz_write("p.csv", data, size))
        return 0;
    plot_row_t *rows = NULL;
    size_t n = 0;
    pl_diag_t d = {0};
    int rc = plot_read_csv("p.csv", &rows, &n, &d);
    if (rc == 0 && (n < 1 || n > PLOT_MAX_ROWS))
        abort();
    if (rc != 0 && strcmp(d.file, "p.csv") != 0)
        abort();
    free(rows);
    return 0;
}
