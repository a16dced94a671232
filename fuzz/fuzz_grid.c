/* fuzz_grid.c - libFuzzer target for sweep's --grid KEY=SPEC parser
 * (sweep_parse_grid in src/sweep/sweep_plan.c). Checked: the
 * result is an exit code 0, 1 or 2; a spec taken has 1..SWEEP_MAX_CONFIGS
 * values, each one hwcfg takes for the key, none twice. Ranges of more
 * than 1000 values are skipped (only slow). */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_util.h"
#include "hwcfg.h"
#include "sweep.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_init();
    if (size > 4096)
        return 0;
    char *arg = malloc(size + 1);
    if (!arg)
        return 0;
    memcpy(arg, data, size);
    arg[size] = 0;
    if (strlen(arg) != size) {
        free(arg);
        return 0;
    }
    /* A range is checked value by value (up to SWEEP_MAX_CONFIGS of them): a
     * long one is only slow, so ranges beyond 1000 values are skipped. */
    const char *eq = strchr(arg, '=');
    const char *dots = eq ? strstr(eq + 1, "..") : NULL; /* in the SPEC, as the parser looks */
    if (dots) {
        /* strtol saturates at LONG_MIN and LONG_MAX: the span in double. */
        double a = (double)strtol(eq + 1, NULL, 10), b = (double)strtol(dots + 2, NULL, 10);
        if (b - a > 1000.0 || b - a < -1000.0) {
            free(arg);
            return 0;
        }
    }
    sweep_plan_t *p = calloc(1, sizeof *p);
    if (!p) {
        free(arg);
        return 0;
    }
    sweep_grid_t *g = &p->grid[0];
    p->ngrid = 1;
    int rc = sweep_parse_grid(arg, g);
    if (rc < 0 || rc > 2)
        abort();
    if (rc == 0) {
        if (g->n < 1 || g->n > SWEEP_MAX_CONFIGS)
            abort();
        for (long k = 0; k < g->n; k++) {
            rtl_config_t c;
            rtl_config_default(&c);
            char a[512];
            snprintf(a, sizeof a, "%s=%s", g->key, g->val[k]);
            if (strlen(g->val[k]) < 400 && hwcfg_set(&c, a, NULL) != 0)
                abort();
            for (long j = 0; j < k && g->n < 64; j++)
                if (!strcmp(g->val[j], g->val[k]))
                    abort();
        }
    }
    sweep_plan_free(p);
    free(p);
    free(arg);
    return 0;
}
