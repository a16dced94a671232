#include "stats.h"

#include <errno.h>
#include <json-c/json.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "fileio.h"
#include "zb_shade.h"

/* ---- the engines' counters: a field of engine_stats_t each ---- */

#define S(field, unit, desc, doc) {#field, desc, unit, doc, offsetof(engine_stats_t, field)}
const stat_def_t stat_defs[] = {
    S(patches, "patches", "screen-space patches given to the engine",
      "screen-space patches given to the engine, after near-plane handling"),
    S(near_splits, "splits", "host splits that resolve near-plane crossings",
      "host splits at the near plane"),
    S(near_culled, "pieces", "pieces culled behind the near plane",
      "pieces culled behind the near plane (or still crossing at the split cap)"),
    S(splits, "splits", "de Casteljau splits at t = 1/2",
      ""),
    S(flat_pieces, "pieces", "pieces accepted as flat (become polygons)",
      "pieces accepted as flat (including depth-limit hits)"),
    S(culled_pieces, "pieces", "pieces dropped off screen or covering no sample line",
      "pieces dropped off screen or covering no sample line (rtl: SU culls and patches below the frame at sort)"),
    S(backface_culled, "pieces", "pieces dropped as back-facing (back-face culling on)",
      "pieces dropped as back-facing (only with back-face culling on; not in `culled_pieces`)"),
    S(rebucketed, "pieces", "pieces sent back to the Y-sorted store",
      ""),
    S(depth_capped, "pieces", "pieces accepted because the depth cap was reached",
      "pieces accepted at the subdivision depth limit"),
    S(max_depth, "levels", "deepest subdivision level",
      ""),
    S(polygons, "polygons", "flat-piece polygons entered in the active list",
      "polygons (quads) entered in the active list"),
    S(peak_active, "polygons", "most active polygons on one scan line",
      "most active polygons at once"),
    S(peak_store, "pieces", "most pieces waiting in the Y-sorted store",
      "float: most pieces waiting in the store; rtl: largest bucket"),
    S(span_pixels, "samples", "pixel samples inside polygons (depth tests)",
      ""),
    S(pixels_written, "samples", "depth tests passed (scanline buffer writes)",
      "depth tests passed"),
    S(covered_pixels, "pixels", "pixels covered in the final image",
      ""),
    S(time_ns, "ns", "engine wall time in nanoseconds",
      "host wall time of the engine call (with `patchline render`, engine rtl projects the scene itself, streamed: that is in it too)"),
    S(peak_bytes, "bytes", "peak bytes of the engine's working store",
      "peak bytes of the engine's working store (active and inactive elements); 0 where an engine does not account it"),
    S(words_per_element, "words", "32-bit words per stored element (paper's figure of merit)",
      "32-bit words per stored element, the paper's figure of merit (sec. 6: 160 a patch for polygons, 192 for cubic edges). float: packed words at the store's peak (98 an inactive piece, 33 an active polygon; src/engines/engine_float.c); rtl: a piece record in patch memory (`rtl_piece_bytes`); the other engines: see their docs"),
    S(newton_iters, "iterations", "Newton iterations",
      "Newton iterations (engines blinn, whitted, combined, raycast where counted)"),
    S(newton_failures, "solves", "Newton solves that did not converge",
      ""),
    S(fallbacks, "solves", "solves finished by the fallback method",
      "solves finished by the engine's fallback method"),
    S(edges, "edges", "edges created",
      "edges created (whitted, combined)"),
    S(silhouette_defaults, "count", "silhouette generator defaults handled",
      "cases where the paper's silhouette generator 'defaults', handled and counted; engine combined counts its hull pieces, folded pieces on a silhouette ([engine-combined.md](engine-combined.md))"),
    S(aa_samples, "samples", "anti-aliasing samples per pixel (N x N; 0: off)",
      "anti-aliasing ([antialiasing.md](antialiasing.md)): N × N samples per pixel with `--aa N`, 0 when off; then `span_pixels` and `pixels_written` count samples and `depth_complexity` divides by it (engines float and rtl)"),
    S(vis_spans, "spans", "spans buffered for x-before-z / z-before-x",
      "float, rtl with `--visibility x-before-z` or `z-before-x`: spans buffered per line instead of z-buffered ([visibility.md](visibility.md)); 0 with the z-buffer"),
    S(vis_sort_compares, "compares", "span sort compares (left end; per-segment depth)",
      "compares sorting the line's spans by left end, plus (z-before-x) the per-segment depth sorts"),
    S(vis_isect_tests, "tests", "span intersection tests",
      "span intersection tests (the crossing pixel of two spans' depths, a division each in rtl)"),
    S(vis_depth_compares, "compares", "x-before-z depth compares",
      "x-before-z: depth compares where the visible span is chosen again (a new span, an intersection, the visible span's end)"),
    S(vis_segments, "segments", "z-before-x segments painted",
      "z-before-x: segments (pixel runs with a fixed depth order) painted far to near"),
    S(vis_overdraw, "pixels", "pixels painted over later on the line",
      "painted pixels painted over later on the same line (0 in x-before-z)"),
};
#undef S
const size_t stat_defs_count = sizeof stat_defs / sizeof stat_defs[0];
/* every counter of engine_stats_t registered: its uint64_t fields and the ext pointer */
_Static_assert(sizeof(engine_stats_t) ==
                   sizeof stat_defs / sizeof stat_defs[0] * sizeof(uint64_t) + sizeof(engine_ext_t *),
               "stat_defs: every field of engine_stats_t");

uint64_t stat_value(const engine_stats_t *st, const stat_def_t *def)
{
    uint64_t v;
    memcpy(&v, (const char *)st + def->offset, sizeof v);
    return v;
}

/* ---- engine rtl's hardware counters: rtl_model/counters.h, as they are ---- */

/* G's context travels through the lists' A as a parenthesised tuple. */
#define HW_ARGS(...) __VA_ARGS__
#define HW_DEF(...) HW_DEF_(__VA_ARGS__)
#define HW_DEF_(f, u, d, member, grp, pre, dgrp, list) {grp, pre #f, u, d, dgrp, list, offsetof(rtl_report_t, member.f)},
#define HW_X(f, u, d, A) HW_DEF(f, u, d, HW_ARGS A)
#define HW_G(list, member, grp, pre, dgrp) list(HW_X, (member, grp, pre, dgrp, #list))
const hw_stat_def_t hw_stat_defs[] = {RTL_COUNTER_GROUPS(HW_G)};
#undef HW_G
#undef HW_X
const size_t hw_stat_defs_count = sizeof hw_stat_defs / sizeof hw_stat_defs[0];
_Static_assert(MEM_NPORTS == 3 && RTL_NUNITS == 5, "RTL_COUNTER_GROUPS lists three ports and five units");

uint64_t hw_stat_value(const rtl_report_t *r, const hw_stat_def_t *def)
{
    uint64_t v;
    memcpy(&v, (const char *)r + def->offset, sizeof v);
    return v;
}

const hw_stat_def_t *hw_stat_find(const char *group, const char *name)
{
    for (size_t k = 0; k < hw_stat_defs_count; k++)
        if (!strcmp(hw_stat_defs[k].group, group) && !strcmp(hw_stat_defs[k].name, name))
            return &hw_stat_defs[k];
    return NULL;
}

/* ---- the other keys: figures over the counters and the configuration ---- */

typedef enum { V_U64, V_DBL, V_STR, V_NULL, V_VEC } val_kind_t;
typedef struct val {
    val_kind_t kind;
    uint64_t u;
    double d;
    const char *s;
    vec3 v;
} val_t;

/* What a key's value is computed from: one run. i is the FIFO for a
 * "fifos.<f>" key. */
typedef struct ctx {
    const run_info_t *ri;
    const engine_stats_t *st;
    const rtl_stats_t *rs; /* NULL when engine rtl did not fill it */
    int i;
} ctx_t;

typedef val_t (*key_fn)(const ctx_t *c);

/* One key that is not a registered counter. doc NULL: documented in the row
 * of the key before it. A NULL fn marks where the registered counters go
 * (stat_defs in "stats", hw_stat_defs at the root), each in its object. */
typedef struct key_def {
    const char *path; /* the JSON object, dotted ("" the root; "fifos.<f>": each FIFO) */
    const char *name;
    const char *unit;
    const char *doc;
    key_fn fn;
} key_def_t;

static val_t u64v(uint64_t u) { return (val_t){.kind = V_U64, .u = u}; }
static val_t dblv(double d) { return (val_t){.kind = V_DBL, .d = d}; }
static val_t strv(const char *s) { return (val_t){.kind = V_STR, .s = s}; }
static val_t vecv(vec3 v) { return (val_t){.kind = V_VEC, .v = v}; }

/* every engine */
static val_t k_scene(const ctx_t *c) { return strv(c->ri->scene); }
static val_t k_engine(const ctx_t *c) { return strv(c->ri->engine); }
static val_t k_width(const ctx_t *c) { return u64v((uint64_t)c->ri->cam->v.width); }
static val_t k_height(const ctx_t *c) { return u64v((uint64_t)c->ri->cam->v.height); }
static val_t k_eye(const ctx_t *c) { return vecv(c->ri->cam->v.eye); }
static val_t k_look_at(const ctx_t *c) { return vecv(c->ri->cam->v.look_at); }
static val_t k_up(const ctx_t *c) { return vecv(c->ri->cam->v.up); }
static val_t k_fov(const ctx_t *c) { return dblv(c->ri->cam->v.fov_deg); }
static val_t k_light(const ctx_t *c) { return vecv(c->ri->cam->light_dir); }
static val_t k_tol(const ctx_t *c) { return dblv(c->ri->flat_tol); }
static val_t k_coverage(const ctx_t *c)
{
    const view_t *v = &c->ri->cam->v;
    double px = (double)v->width * v->height;
    return dblv(c->st->covered_pixels / px);
}
static val_t k_depth_complexity(const ctx_t *c)
{
    /* per pixel: with anti-aliasing span_pixels counts samples, aa_samples of them a pixel */
    const engine_stats_t *st = c->st;
    double spp = st->aa_samples > 1 ? (double)st->aa_samples : 1.0;
    return dblv(st->covered_pixels ? (double)st->span_pixels / spp / st->covered_pixels : 0.0);
}
static val_t k_pieces_per_patch(const ctx_t *c)
{
    return dblv(c->st->patches ? (double)c->st->flat_pieces / c->st->patches : 0.0);
}

/* engine rtl */
#define R (&c->rs->hw)
#define CFG (&c->rs->hw_cfg)
static double frame_secs(const ctx_t *c) { return (double)R->cycles_total / (double)CFG->clock_hz; }
static val_t k_cycles_total(const ctx_t *c) { return u64v(R->cycles_total); }
static val_t k_clock_hz(const ctx_t *c) { return u64v(CFG->clock_hz); }
static val_t k_frame_seconds(const ctx_t *c) { return dblv(frame_secs(c)); }
static val_t k_fps(const ctx_t *c) { return dblv(frame_secs(c) > 0 ? 1.0 / frame_secs(c) : 0.0); }
static val_t k_aa_samples(const ctx_t *c) { return u64v((uint64_t)aa_n(CFG)); }
static val_t k_aa_buffer_bytes(const ctx_t *c) { return u64v((aa_buffer_bits(CFG) + 7u) / 8u); }
static val_t k_shader_model(const ctx_t *c)
{
    static const char *const names[] = {"gouraud", "phong", "blinn"};
    int sm = CFG->shade_model;
    return strv(names[sm >= 0 && sm <= 2 ? sm : 0]);
}
static val_t k_cycles_per_pixel(const ctx_t *c) { return u64v((uint64_t)zbs_cycles_per_pixel(CFG)); }
static val_t k_table_bits(const ctx_t *c) { return u64v(zbs_table_bits(CFG)); }
static val_t k_quad_extra_bits(const ctx_t *c) { return u64v(zbs_quad_extra_bits(CFG)); }
static val_t k_span_extra_bits(const ctx_t *c) { return u64v(zbs_span_extra_bits(CFG)); }
static val_t k_mem_read(const ctx_t *c)
{
    uint64_t n = 0;
    for (int p = 0; p < MEM_NPORTS; p++)
        n += R->mem[p].read_bytes;
    return u64v(n);
}
static val_t k_mem_write(const ctx_t *c)
{
    uint64_t n = 0;
    for (int p = 0; p < MEM_NPORTS; p++)
        n += R->mem[p].write_bytes;
    return u64v(n);
}
static val_t k_bus_busy(const ctx_t *c) { return u64v(R->mem_busy_cycles); }
static val_t k_fifo_depth(const ctx_t *c) { return u64v(R->fifo_depth[c->i]); }
static val_t k_fifo_max(const ctx_t *c) { return u64v(R->fifo_max[c->i]); }
static val_t k_fifo_full(const ctx_t *c) { return u64v(R->fifo_full_cycles[c->i]); }
static val_t k_ovf_xy(const ctx_t *c) { return u64v(c->rs->fmt_overflow[0]); }
static val_t k_ovf_z(const ctx_t *c) { return u64v(c->rs->fmt_overflow[1]); }
static val_t k_ovf_w(const ctx_t *c) { return u64v(c->rs->fmt_overflow[2]); }
static val_t k_ovf_a(const ctx_t *c) { return u64v(c->rs->fmt_overflow[3]); }
static val_t k_ovf_datapath(const ctx_t *c) { return u64v(R->datapath_overflow); }
static val_t k_guard_splits(const ctx_t *c) { return u64v(c->rs->guard_splits); }
static val_t k_guard_dropped(const ctx_t *c) { return u64v(c->rs->guard_dropped); }
static val_t k_lower_bound(const ctx_t *c) { return u64v(R->lower_bound); }
static val_t k_bound_unit(const ctx_t *c)
{
    return strv(R->bound_unit < RTL_NUNITS ? rtl_unit_names[R->bound_unit] : "bus");
}
static val_t k_efficiency(const ctx_t *c)
{
    return dblv(R->cycles_total ? (double)R->lower_bound / (double)R->cycles_total : 0.0);
}
static int link_speed(const ctx_t *c)
{
    return R->link_speed >= RTL_LINK_NONE && R->link_speed <= RTL_LINK_HIGH ? (int)R->link_speed : 0;
}
static val_t k_link_speed(const ctx_t *c)
{
    static const char *const names[] = {"none", "full", "high"};
    return strv(names[link_speed(c)]);
}
static val_t k_link_format(const ctx_t *c) { return strv(CFG->link_format == RTL_LINK_RGB888 ? "rgb888" : "rgb565"); }
static val_t k_link_buffer(const ctx_t *c) { return u64v((uint64_t)CFG->link_buffer_bytes); }
static val_t k_link_stall(const ctx_t *c) { return u64v(R->link_stall); }
static val_t k_link_capacity(const ctx_t *c) { return dblv(R->link_capacity); }
static val_t k_limit(const ctx_t *c) { return strv(R->link_bound ? "link" : "pipeline"); }
static val_t k_fps_link_bound(const ctx_t *c)
{
    if (!link_speed(c) || !R->link.bytes)
        return (val_t){.kind = V_NULL};
    return dblv(R->link_capacity / (double)R->link.bytes);
}
#undef R
#undef CFG

/* Every engine's keys, in the JSON's order. */
static const key_def_t eng_keys[] = {
    {"", "scene", "", "built-in name or file base name", k_scene},
    {"", "engine", "", "the engine's name (`rtl`, `float`, ...)", k_engine},
    {"", "width", "pixels", "frame size in pixels", k_width},
    {"", "height", "pixels", NULL, k_height},
    {"view", "width", "", "the camera; `light` is the unit direction used, `flat_tol_px` the flatness tolerance in "
                          "pixels", k_width},
    {"view", "height", "", NULL, k_height},
    {"view", "eye", "", NULL, k_eye},
    {"view", "look_at", "", NULL, k_look_at},
    {"view", "up", "", NULL, k_up},
    {"view", "fov_deg", "", NULL, k_fov},
    {"view", "light", "", NULL, k_light},
    {"view", "flat_tol_px", "", NULL, k_tol},
    {"stats", NULL, NULL, NULL, NULL},
    {"derived", "coverage", "", "covered_pixels / (width × height)", k_coverage},
    {"derived", "depth_complexity", "", "span_pixels / covered_pixels (/ aa_samples with anti-aliasing)",
     k_depth_complexity},
    {"derived", "pieces_per_patch", "", "flat_pieces / patches", k_pieces_per_patch},
};

/* Engine rtl's keys, in the JSON's order. */
static const key_def_t hw_keys[] = {
    {"", "cycles_total", "cycles", "clocks from the first to the last of the frame", k_cycles_total},
    {"", "clock_hz", "Hz", "the design's clock (`clock_hz` key)", k_clock_hz},
    {"", "frame_seconds", "s", "cycles_total / clock_hz", k_frame_seconds},
    {"", "fps", "1/s", "its inverse", k_fps},
    {"", NULL, NULL, NULL, NULL},
    {"units.zb", "aa_samples", "", "anti-aliasing ([antialiasing.md](antialiasing.md)): N of `zb.aa_samples` "
                                   "(`--aa`), N × N samples per pixel; 1 = off, and then every `aa_` counter is 0",
     k_aa_samples},
    {"units.zb", "aa_buffer_bytes", "bytes", "modelled on-chip bytes of the AA storage: the sub-line's W × N "
                                             "samples (depth, RGB888, covered bit) and the W pixel accumulators "
                                             "(3 × (8 + 2 log2 N) colour bits, 2 log2 N + 1 count bits, a depth); 0 "
                                             "when off", k_aa_buffer_bytes},
    {"shader", "model", "", "ZB's shader variant: `gouraud` (the default: no per-pixel shader, every `shader.*` "
                            "count 0), `phong` or `blinn` (`--shading`; [shading.md](shading.md))", k_shader_model},
    {"shader", "cycles_per_pixel", "cycles", "C: cycles a pixel occupies ZB (`shade.phong_cycles`, "
                                             "`shade.blinn_cycles`; 1 for Gouraud)", k_cycles_per_pixel},
    {"shader", "table_bits", "bits", "on-chip ROM bits of the variant's tables: 3·2^(T−2) × 16 (1/sqrt) plus, for "
                                     "Phong, (2^B + 1) × 17 twice (log2, exp2)", k_table_bits},
    {"shader", "quad_extra_bits", "bits", "bits a `su_sg` quad and an `sg_zb` span entry grow by to carry the "
                                          "normals: 12 × (`shade.normal_bits` + 2), 6 × (`shade.normal_bits` + 2 + "
                                          "`sg.frac_bits`); 0 for Gouraud", k_quad_extra_bits},
    {"shader", "span_extra_bits", "bits", NULL, k_span_extra_bits},
    {"memory", "read_bytes", "bytes", "totals over the ports", k_mem_read},
    {"memory", "write_bytes", "bytes", NULL, k_mem_write},
    {"memory", "bus_busy_cycles", "cycles", "cycles the bus carried a transfer", k_bus_busy},
    {"fifos.<f>", "depth", "entries", "the FIFO's depth", k_fifo_depth},
    {"fifos.<f>", "max_occupancy", "entries", "most entries it held", k_fifo_max},
    {"fifos.<f>", "full_cycles", "cycles", "cycles it was full", k_fifo_full},
    {"overflow", "xy", "values", "host quantisation: values that did not fit each format", k_ovf_xy},
    {"overflow", "z", "values", NULL, k_ovf_z},
    {"overflow", "w", "values", NULL, k_ovf_w},
    {"overflow", "a", "values", NULL, k_ovf_a},
    {"overflow", "datapath", "values", "SU split results that did not fit their format", k_ovf_datapath},
    {"host", "guard_splits", "splits", "host splits to fit the xy range", k_guard_splits},
    {"host", "guard_dropped", "pieces", "pieces dropped still out of range", k_guard_dropped},
    {"", "cycles_lower_bound", "cycles", "the largest, over the units and the bus, of the work given divided by its "
                                         "throughput: a unit's busy cycles (each is one cycle of an operation at its "
                                         "rated rate), the bus's transfer cycles", k_lower_bound},
    {"", "bound_unit", "", "which unit (or `bus`) sets the bound", k_bound_unit},
    {"", "efficiency", "", "cycles_lower_bound / cycles_total", k_efficiency},
    {"link", "speed", "", "the USB link's keys as used (`none` / `full` / `high`; `rgb565` / `rgb888`)",
     k_link_speed},
    {"link", "format", "", NULL, k_link_format},
    {"link", "buffer_bytes", "bytes", NULL, k_link_buffer},
    {"link", "lo_stall_cycles", "cycles", "= `units.lo.stall_link`", k_link_stall},
    {"link", "capacity_bytes_per_s", "bytes/s", "bulk payload rate: raw bit rate (12 Mbit/s full, 480 Mbit/s "
                                                "high) / 8 × `link.efficiency`; 0 without a link", k_link_capacity},
    {"", "limit", "", "`link` when `link.busy` > `cycles_lower_bound` (the wire alone needs more cycles than the "
                      "pipeline's own lower bound, which ignores the link), else `pipeline` (always without a link)",
     k_limit},
    {"", "fps_link_bound", "1/s", "`link.capacity_bytes_per_s` / `link.bytes`: the frame rate the wire allows for "
                                  "this frame's bytes; `null` without a link", k_fps_link_bound},
};

#define NKEYS(t) (sizeof(t) / sizeof(t)[0])

/* ---- JSON ---- */

static json_object *json_of(val_t v)
{
    switch (v.kind) {
    case V_U64: return json_object_new_int64((int64_t)v.u);
    case V_DBL: return json_object_new_double(v.d);
    case V_STR: return json_object_new_string(v.s);
    case V_VEC: {
        json_object *o = json_object_new_array();
        json_object_array_add(o, json_object_new_double(v.v.x));
        json_object_array_add(o, json_object_new_double(v.v.y));
        json_object_array_add(o, json_object_new_double(v.v.z));
        return o;
    }
    default: return NULL;
    }
}

/* The object at a dotted path under root, made where missing. */
static json_object *json_path(json_object *root, const char *path)
{
    json_object *o = root;
    char key[64];
    while (*path) {
        size_t n = strcspn(path, ".");
        snprintf(key, sizeof key, "%.*s", (int)n, path);
        json_object *next;
        if (!json_object_object_get_ex(o, key, &next)) {
            next = json_object_new_object();
            json_object_object_add(o, key, next);
        }
        o = next;
        path += n + (path[n] == '.');
    }
    return o;
}

/* The keys of t, in order, into root; a "fifos.<f>" key once per FIFO. */
static void add_keys(json_object *root, const key_def_t *t, size_t n, ctx_t *c)
{
    for (size_t k = 0; k < n; k++) {
        const key_def_t *e = &t[k];
        if (!e->fn && !strcmp(e->path, "stats")) {
            json_object *s = json_path(root, "stats");
            for (size_t j = 0; j < stat_defs_count; j++)
                json_object_object_add(s, stat_defs[j].name, json_of(u64v(stat_value(c->st, &stat_defs[j]))));
        } else if (!e->fn) {
            for (size_t j = 0; j < hw_stat_defs_count; j++)
                json_object_object_add(json_path(root, hw_stat_defs[j].group), hw_stat_defs[j].name,
                                       json_of(u64v(hw_stat_value(&c->rs->hw, &hw_stat_defs[j]))));
        } else if (!strcmp(e->path, "fifos.<f>")) {
            for (c->i = 0; c->i < RTL_NFIFOS; c->i++) {
                char p[64];
                snprintf(p, sizeof p, "fifos.%s", rtl_fifo_names[c->i]);
                json_object_object_add(json_path(root, p), e->name, json_of(e->fn(c)));
            }
        } else {
            json_object_object_add(json_path(root, e->path), e->name, json_of(e->fn(c)));
        }
    }
}

int stats_write_json(const char *path, const run_info_t *ri, const engine_stats_t *st, pl_diag_t *d)
{
    json_object *root = json_object_new_object();
    ctx_t c = {ri, st, rtl_stats_of(st), 0};
    add_keys(root, eng_keys, NKEYS(eng_keys), &c);
    if (c.rs)
        add_keys(root, hw_keys, NKEYS(hw_keys), &c);
    return stats_json_out(path, root, "stats", d);
}

int stats_json_out(const char *path, struct json_object *root, const char *what, pl_diag_t *d)
{
    const char *text = json_object_to_json_string_ext(root, JSON_C_TO_STRING_PRETTY | JSON_C_TO_STRING_NOSLASHESCAPE);
    int rc = PL_OK;
    FILE *f = pl_out_open(path, what, d);
    if (!f)
        rc = PL_ERR_IO;
    else {
        fputs(text, f);
        fputc('\n', f);
        rc = pl_out_close(f, path, what, d);
    }
    json_object_put(root);
    return rc;
}

/* ---- lookup by key: what the text summary reads ---- */

/* The summary's own words that are no JSON key. */
static val_t k_vis_mode(const ctx_t *c) { return strv(c->rs->hw_cfg.zb_visibility == 1 ? "x-before-z" : "z-before-x"); }
static val_t k_vis_alpha(const ctx_t *c) { return strv(c->rs->hw.zb.vis.blends ? " with alpha" : ""); }
static const key_def_t text_keys[] = {
    {"text", "visibility", "", NULL, k_vis_mode},
    {"text", "alpha", "", NULL, k_vis_alpha},
};

/* "path.name" names e (with <f> a FIFO's name: its index in *fifo). */
static int key_is(const char *key, const char *path, const char *name, int *fifo)
{
    size_t n = strlen(path);
    if (!strcmp(path, "fifos.<f>")) {
        if (strncmp(key, "fifos.", 6))
            return 0;
        for (int f = 0; f < RTL_NFIFOS; f++) {
            size_t m = strlen(rtl_fifo_names[f]);
            if (!strncmp(key + 6, rtl_fifo_names[f], m) && key[6 + m] == '.' && !strcmp(key + 7 + m, name)) {
                *fifo = f;
                return 1;
            }
        }
        return 0;
    }
    if (n == 0)
        return !strcmp(key, name);
    return !strncmp(key, path, n) && key[n] == '.' && !strcmp(key + n + 1, name);
}

/* The value of a key of the JSON (or of text_keys); 0 if there is none, or
 * it is engine rtl's and c->rs is NULL. */
static int lookup(const char *key, ctx_t *c, val_t *out)
{
    static const struct {
        const key_def_t *t;
        size_t n;
        int hw;
    } tabs[] = {{eng_keys, NKEYS(eng_keys), 0}, {hw_keys, NKEYS(hw_keys), 1}, {text_keys, NKEYS(text_keys), 1}};
    int f = 0;
    for (size_t k = 0; k < stat_defs_count; k++)
        if (key_is(key, "stats", stat_defs[k].name, &f)) {
            if (c)
                *out = u64v(stat_value(c->st, &stat_defs[k]));
            return 1;
        }
    for (size_t k = 0; k < hw_stat_defs_count; k++)
        if (key_is(key, hw_stat_defs[k].group, hw_stat_defs[k].name, &f)) {
            if (c && !c->rs)
                return 0;
            if (c)
                *out = u64v(hw_stat_value(&c->rs->hw, &hw_stat_defs[k]));
            return 1;
        }
    for (size_t t = 0; t < sizeof tabs / sizeof tabs[0]; t++)
        for (size_t k = 0; k < tabs[t].n; k++) {
            const key_def_t *e = &tabs[t].t[k];
            if (e->fn && key_is(key, e->path, e->name, &f)) {
                if (c && tabs[t].hw && !c->rs)
                    return 0;
                if (c) {
                    c->i = f;
                    *out = e->fn(c);
                }
                return 1;
            }
        }
    return 0;
}

int stats_key_known(const char *key) { return lookup(key, NULL, NULL); }

/* ---- the text summary ---- */

static int on_always(const ctx_t *c) { return c != NULL; }
static int on_shader(const ctx_t *c) { return c->rs->hw_cfg.shade_model != 0; }
static int on_aa(const ctx_t *c) { return aa_n(&c->rs->hw_cfg) > 1; }
static int on_vis(const ctx_t *c) { return c->rs->hw_cfg.zb_visibility != 0; } /* docs/visibility.md */
static int on_link(const ctx_t *c) { return c->rs->hw.link_speed != RTL_LINK_NONE; }

/* Engine rtl's lines, each shown when on() holds. A field is {key} (an
 * integer or a name as it is), {key:.Nf} / {key:.Ng} (a number, optionally
 * scaled: {key:.3f*1e3}, {key:.0f/1e6}), or {a%b:.Nf} (100 a / b, 0 when
 * b is 0); the rest is text. Every key is one of the JSON's (docs/stats.md). */
static const struct {
    int (*on)(const ctx_t *c);
    const char *text;
} hw_lines[] = {
    {on_always, "  hardware: {cycles_total} cycles = {frame_seconds:.3f*1e3} ms at {clock_hz:.0f/1e6} MHz "
                "({fps:.1f} fps); bound {cycles_lower_bound} ({bound_unit}), efficiency {efficiency:.2f}"},
    {on_always, "  busy: ps {units.ps.busy%cycles_total:.1f}% su {units.su.busy%cycles_total:.1f}% "
                "sg {units.sg.busy%cycles_total:.1f}% zb {units.zb.busy%cycles_total:.1f}% "
                "lo {units.lo.busy%cycles_total:.1f}%; memory read {memory.read_bytes} B, "
                "written {memory.write_bytes} B"},
    {on_shader, "  shader: {shader.model}, {shader.cycles_per_pixel} cycles a pixel (+{shader.extra_cycles} ZB "
                "cycles), {shader.pixels_shaded} pixels shaded, {shader.rsqrt_lookups} rsqrt lookups and Newton "
                "steps, {shader.log_lookups} log2 + {shader.exp_lookups} exp2 lookups, tables {shader.table_bits} "
                "bits on chip"},
    {on_aa, "  anti-aliasing: {units.zb.aa_samples} x {units.zb.aa_samples} samples, {units.zb.aa_sublines} "
            "sub-lines, ZB {units.zb.aa_pixel_cycles} pixel cycles, resolve {units.zb.aa_resolve_cycles} cycles "
            "({units.zb.aa_resolve_pixels} pixels), {units.zb.aa_buffer_bytes} B of sample and accumulator "
            "buffers"},
    {on_vis, "  visibility: {text.visibility}{text.alpha}, ZB resolve {units.zb.vis_resolve_cycles} cycles "
             "(busy {units.zb.busy}), span buffer {units.zb.vis_span_buffer_bytes} B, most "
             "{units.zb.vis_max_spans} spans a line"},
    {on_link, "  link: {link.speed} speed, {link.bytes} B a frame at {link.capacity_bytes_per_s:.3g/1e6} MB/s "
              "(link-bound {fps_link_bound:.1f} fps), busy {link.busy} cycles, LO waited {link.lo_stall_cycles}; "
              "limit: {limit}"},
};

static double num_of(val_t v) { return v.kind == V_U64 ? (double)v.u : v.kind == V_DBL ? v.d : 0.0; }

/* One field's text (between the braces, n chars) into f; -1 if its key is
 * unknown or its format is not one the summary has. */
static int field(FILE *f, const char *s, size_t n, ctx_t *c)
{
    char key[96], den[96] = "";
    size_t kn = strcspn(s, ":%}");
    if (kn >= sizeof key || kn > n)
        return -1;
    snprintf(key, sizeof key, "%.*s", (int)kn, s);
    const char *p = s + kn;
    if (*p == '%') {
        size_t dn = strcspn(p + 1, ":}");
        if (dn >= sizeof den)
            return -1;
        snprintf(den, sizeof den, "%.*s", (int)dn, p + 1);
        p += 1 + dn;
    }
    val_t a, b = u64v(0);
    if (!lookup(key, c, &a) || (den[0] && !lookup(den, c, &b)))
        return -1;
    if (*p != ':') { /* as it is */
        if (den[0] || (a.kind != V_U64 && a.kind != V_STR))
            return -1;
        if (f && a.kind == V_U64)
            fprintf(f, "%llu", (unsigned long long)a.u);
        else if (f)
            fputs(a.s, f);
        return 0;
    }
    /* :.N[fg] with an optional *K or /K */
    char *end;
    if (p[1] != '.')
        return -1;
    long prec = strtol(p + 2, &end, 10);
    char conv = *end;
    if (prec < 0 || prec > 9 || (conv != 'f' && conv != 'g'))
        return -1;
    double x = num_of(a);
    if (den[0])
        x = num_of(b) != 0.0 ? 100.0 * x / num_of(b) : 0.0;
    const char *q = end + 1;
    if (*q == '*' || *q == '/') {
        double k = strtod(q + 1, &end);
        if (end == q + 1)
            return -1;
        x = *q == '*' ? x * k : x / k;
        q = end;
    }
    if (q != s + n)
        return -1;
    if (f && conv == 'f')
        fprintf(f, "%.*f", (int)prec, x);
    else if (f)
        fprintf(f, "%.*g", (int)prec, x);
    return 0;
}

/* A template into f (NULL: only checked); the fields it could not show. */
static int render_line(FILE *f, const char *t, ctx_t *c)
{
    int bad = 0;
    while (*t) {
        const char *o = strchr(t, '{');
        size_t lit = o ? (size_t)(o - t) : strlen(t);
        if (f)
            fwrite(t, 1, lit, f);
        if (!o)
            break;
        const char *e = strchr(o, '}');
        if (!e)
            return bad + 1;
        if (field(f, o + 1, (size_t)(e - o - 1), c) < 0) {
            bad++;
            if (f)
                fprintf(f, "{?%.*s}", (int)(e - o - 1), o + 1);
        }
        t = e + 1;
    }
    if (f)
        fputc('\n', f);
    return bad;
}

size_t stats_summary_unknown_keys(FILE *report)
{
    size_t bad = 0;
    for (size_t k = 0; k < NKEYS(hw_lines); k++) {
        const char *t = hw_lines[k].text;
        for (const char *o = strchr(t, '{'); o; o = strchr(o + 1, '{')) {
            const char *e = strchr(o, '}');
            char key[96];
            size_t kn = strcspn(o + 1, ":%}");
            if (!e || kn >= sizeof key) {
                bad++;
                continue;
            }
            snprintf(key, sizeof key, "%.*s", (int)kn, o + 1);
            int ok = stats_key_known(key);
            if (ok && o[1 + kn] == '%') {
                size_t dn = strcspn(o + 2 + kn, ":}");
                snprintf(key, sizeof key, "%.*s", (int)(dn < sizeof key ? dn : 0), o + 2 + kn);
                ok = stats_key_known(key);
            }
            if (!ok) {
                bad++;
                if (report)
                    fprintf(report, "the summary names %.*s, which the registry lacks\n", (int)(e - o - 1), o + 1);
            }
        }
    }
    return bad;
}

void stats_print_summary(FILE *f, const run_info_t *ri, const engine_stats_t *st)
{
    const view_t *v = &ri->cam->v;
    fprintf(f, "patchline render: scene %s, engine %s, %dx%d, fov %.3g deg, tolerance %.3g px\n", ri->scene,
            ri->engine, v->width, v->height, v->fov_deg, ri->flat_tol);
    int after_time = 0; /* the fields after time_ns apply to some engines only: shown when not 0 */
    for (size_t k = 0; k < stat_defs_count; k++) {
        if (strcmp(stat_defs[k].name, "time_ns") == 0) {
            after_time = 1;
            continue;
        }
        if (after_time && stat_value(st, &stat_defs[k]) == 0)
            continue;
        fprintf(f, "  %-16s %12llu  %s\n", stat_defs[k].name, (unsigned long long)stat_value(st, &stat_defs[k]),
                stat_defs[k].desc);
    }
    ctx_t c = {ri, st, rtl_stats_of(st), 0};
    if (c.rs)
        for (size_t k = 0; k < NKEYS(hw_lines); k++)
            if (hw_lines[k].on(&c))
                render_line(f, hw_lines[k].text, &c);
    double px = (double)v->width * v->height;
    fprintf(f, "  coverage %.2f%%, depth complexity %.2f, %.1f flat pieces per patch, %.1f ms\n",
            100.0 * st->covered_pixels / px, k_depth_complexity(&c).d, k_pieces_per_patch(&c).d, st->time_ns / 1e6);
}

/* ---- docs/stats.md ---- */

static const char doc_head[] =
    "# Statistics: `--stats FILE.json`\n"
    "\n"
    "<!-- Generated from the stats registry (rtl_model/counters.h, src/prof/stats.c)\n"
    "     by `ninja -C build stats-doc`: edit the registry, not this page.\n"
    "     tests/test_stats.c fails when the two differ. -->\n"
    "\n"
    "`patchline render --stats FILE.json` writes one JSON object. Keys are stable:\n"
    "new keys may be added, but existing ones keep their name and meaning. All\n"
    "counts are integers; ratios are floats. A short human summary goes to stdout\n"
    "unless `--quiet`: the engines' counters, then engine rtl's lines, each a\n"
    "template over the keys below (`hw_lines` in src/prof/stats.c).\n"
    "\n"
    "## Every engine\n";

static const char doc_invariant[] =
    "Invariant (tested): `patches + splits = flat_pieces + culled_pieces +\n"
    "backface_culled` for `float` (backface_culled is 0 unless culling is on).\n"
    "\n"
    "## Engine `rtl` only\n"
    "\n"
    "Every hardware counter is registered once, in `rtl_model/counters.h`: its\n"
    "field, unit and description in its block's list (`PS_STATS`, `SU_STATS`,\n"
    "`SG_STATS`, `ZB_STATS`, `AA_STATS`, `ZB_VIS_STATS`, `ZBS_STATS`, `LO_STATS`,\n"
    "`MEM_PORT_STATS`, `LINK_STATS`, and `UNIT_STATS` for the unit states), from\n"
    "which the block's `*_stats_t` is generated, so every field is registered by\n"
    "construction. `RTL_COUNTER_GROUPS` there places each list in the report\n"
    "and in the JSON; `src/prof/stats.c` builds `hw_stat_defs` from it and adds\n"
    "the keys computed from the counters and the configuration. The JSON, the\n"
    "text summary, the VCD (its unit-state and memory signals and its closing\n"
    "list, [profiling.md](profiling.md)) and this page read them.\n";

static const char doc_table[] = "\n| key | unit | meaning |\n|---|---|---|\n";

/* A row's keys: e and the doc-less keys after it. */
static size_t doc_row(FILE *f, const key_def_t *t, size_t n, size_t k)
{
    size_t m = 1;
    while (k + m < n && t[k + m].fn && !t[k + m].doc)
        m++;
    const char *path = t[k].path;
    fputs("| ", f);
    if (m > 1 && path[0]) {
        fprintf(f, "`%s.{", path);
        for (size_t j = 0; j < m; j++)
            fprintf(f, "%s%s", j ? ", " : "", t[k + j].name);
        fputs("}`", f);
    } else {
        for (size_t j = 0; j < m; j++)
            fprintf(f, "%s`%s%s%s`", j ? ", " : "", t[k + j].path, t[k + j].path[0] ? "." : "", t[k + j].name);
    }
    fprintf(f, " | %s | %s |\n", t[k].unit, t[k].doc);
    return m;
}

static void doc_keys(FILE *f, const key_def_t *t, size_t n)
{
    fputs(doc_table, f);
    for (size_t k = 0; k < n;) {
        if (t[k].fn) {
            k += doc_row(f, t, n, k);
            continue;
        }
        if (!strcmp(t[k].path, "stats"))
            for (size_t j = 0; j < stat_defs_count; j++)
                fprintf(f, "| `stats.%s` | %s | %s |\n", stat_defs[j].name, stat_defs[j].unit,
                        stat_defs[j].doc[0] ? stat_defs[j].doc : stat_defs[j].desc);
        else
            for (size_t j = 0; j < hw_stat_defs_count; j++) {
                const hw_stat_def_t *h = &hw_stat_defs[j];
                size_t seen = 0;
                while (seen < j && (strcmp(hw_stat_defs[seen].doc_group, h->doc_group) ||
                                    strcmp(hw_stat_defs[seen].name, h->name)))
                    seen++;
                if (seen == j) /* a list that serves several objects: once */
                    fprintf(f, "| `%s.%s` | %s | %s |\n", h->doc_group, h->name, h->unit, h->desc);
            }
        k++;
    }
}

static void doc_names(FILE *f, const char *what, const char *const *names, int n)
{
    fprintf(f, "%s", what);
    for (int k = 0; k < n; k++)
        fprintf(f, "%s%s", k ? (k + 1 < n ? ", " : " and ") : "", names[k]);
}

void stats_write_doc(FILE *f)
{
    fputs(doc_head, f);
    doc_keys(f, eng_keys, NKEYS(eng_keys));
    fputc('\n', f);
    fputs(doc_invariant, f);
    doc_names(f, "\n`<u>` is each unit: ", rtl_unit_names, RTL_NUNITS);
    doc_names(f, "; `<p>` each memory port: ", mem_port_names, MEM_NPORTS);
    doc_names(f, ";\n`<f>` each FIFO: ", rtl_fifo_names, RTL_NFIFOS);
    fputs(".\n", f);
    doc_keys(f, hw_keys, NKEYS(hw_keys));
}
