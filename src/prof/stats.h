/* stats.h - the registries of statistics: the engines' (stat_defs: name,
 * description, field of engine_stats_t) and engine rtl's hardware counters
 * (hw_stat_defs: each block's counters as its header registers them next to
 * its *_stats_t, e.g. PS_STATS in rtl_model/ps.h). The --stats JSON reads
 * both, the VCD's closing comment hw_stat_defs, the text summary's counter
 * table stat_defs (its hardware lines are a chosen few, to fit a 24-line
 * screen); tests/test_stats.c checks that every key is registered once and
 * documented in docs/stats.md, and in the JSON and the VCD. */
#ifndef PL_STATS_H
#define PL_STATS_H

#include <stdio.h>

#include "engine_rtl.h"

typedef struct stat_def {
    const char *name;
    const char *desc;
    const char *unit;
    size_t offset; /* of a uint64_t in engine_stats_t */
} stat_def_t;

extern const stat_def_t stat_defs[];
extern const size_t stat_defs_count;

uint64_t stat_value(const engine_stats_t *st, const stat_def_t *def);

/* One hardware counter: its JSON object (a dotted path: "units.su",
 * "memory.ports.patch", "shader", "link"), its key there, unit, description,
 * and the offset of its uint64_t in rtl_report_t. */
typedef struct hw_stat_def {
    const char *group;
    const char *name;
    const char *unit;
    const char *desc;
    size_t offset;
} hw_stat_def_t;

extern const hw_stat_def_t hw_stat_defs[];
extern const size_t hw_stat_defs_count;

uint64_t hw_stat_value(const rtl_report_t *r, const hw_stat_def_t *def);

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
