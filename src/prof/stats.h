/* stats.h - the one registry of engine statistics: {name, description, field}.
 * The text summary, the --stats JSON and (later) bench/ all read it. */
#ifndef PL_STATS_H
#define PL_STATS_H

#include <stdio.h>

#include "engine_rtl.h"

typedef struct stat_def {
    const char *name;
    const char *desc;
    size_t offset; /* of a uint64_t in engine_stats_t */
} stat_def_t;

extern const stat_def_t stat_defs[];
extern const size_t stat_defs_count;

uint64_t stat_value(const engine_stats_t *st, const stat_def_t *def);

/* Metadata written beside the counters. */
typedef struct run_info {
    const char *scene;
    const char *engine;
    const camera_t *cam;
    double flat_tol;
} run_info_t;

/* Write {"scene":..,"engine":..,"view":{..},"stats":{name:value..},"derived":{..}}.
 * Returns 0 or PL_ERR_IO with d filled. */
int stats_write_json(const char *path, const run_info_t *ri, const engine_stats_t *st, pl_diag_t *d);
void stats_print_summary(FILE *f, const run_info_t *ri, const engine_stats_t *st);

#endif
