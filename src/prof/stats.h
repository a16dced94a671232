/* stats.h - the registries of statistics: the engines' (stat_defs: name,
 * description, field of engine_stats_t) and engine rtl's hardware counters
 * (hw_stat_defs, built from rtl_model/counters.h, where each block's counters
 * are listed once and its *_stats_t is generated from the list), with the
 * keys computed from them (src/prof/stats.c). The --stats JSON, the text
 * summary (templates over the JSON's keys), the VCD (its unit-state and
 * memory signals, its closing comment) and docs/stats.md (stats_write_doc; `ninja -C build
 * stats-doc`) all read them; tests/test_stats.c checks that every key is
 * registered once, that docs/stats.md is the generated page, and the JSON,
 * the summary and the VCD against the registry. */
#ifndef PL_STATS_H
#define PL_STATS_H

#include <stdio.h>

#include "engine_rtl.h"

typedef struct stat_def {
    const char *name;
    const char *desc;
    const char *unit;
    const char *doc; /* docs/stats.md's longer text, or "": desc */
    size_t offset; /* of a uint64_t in engine_stats_t */
} stat_def_t;

extern const stat_def_t stat_defs[];
extern const size_t stat_defs_count;

uint64_t stat_value(const engine_stats_t *st, const stat_def_t *def);

/* One hardware counter: its JSON object (a dotted path: "units.su",
 * "memory.ports.patch", "shader", "link"), its key there, unit, description,
 * the object as docs/stats.md names it ("units.<u>" for every unit), the
 * list that registers it ("SU_STATS") and the offset of its uint64_t in
 * rtl_report_t. */
typedef struct hw_stat_def {
    const char *group;
    const char *name;
    const char *unit;
    const char *desc;
    const char *doc_group;
    const char *list;
    size_t offset;
} hw_stat_def_t;

extern const hw_stat_def_t hw_stat_defs[];
extern const size_t hw_stat_defs_count;

uint64_t hw_stat_value(const rtl_report_t *r, const hw_stat_def_t *def);
/* The counter registered as group.name ("units.su", "busy"), or NULL. */
const hw_stat_def_t *hw_stat_find(const char *group, const char *name);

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
/* Write root, pretty-printed, to path ("-": standard output) and free it;
 * what names the file in a message. Returns 0 or PL_ERR_IO with d filled. */
struct json_object;
int stats_json_out(const char *path, struct json_object *root, const char *what, pl_diag_t *d);
void stats_print_summary(FILE *f, const run_info_t *ri, const engine_stats_t *st);
/* 1 if key ("units.su.splits", "fifos.ps_su.depth", "derived.coverage") is
 * one the JSON can have (or one of the summary's own words, "text.*"). */
int stats_key_known(const char *key);
/* The summary's fields whose key the registry lacks, each reported to
 * report (may be NULL); 0 when all are known. */
size_t stats_summary_unknown_keys(FILE *report);
/* docs/stats.md, generated from the registries. */
void stats_write_doc(FILE *f);

#endif
