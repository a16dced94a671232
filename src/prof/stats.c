#include "stats.h"

#include <errno.h>
#include <json-c/json.h>
#include <stddef.h>
#include <string.h>

#include "fileio.h"
#include "zb_shade.h"

#define S(field, unit, desc) {#field, desc, unit, offsetof(engine_stats_t, field)}
const stat_def_t stat_defs[] = {
    S(patches, "patches", "screen-space patches given to the engine"),
    S(near_splits, "splits", "host splits that resolve near-plane crossings"),
    S(near_culled, "pieces", "pieces culled behind the near plane"),
    S(splits, "splits", "de Casteljau splits at t = 1/2"),
    S(flat_pieces, "pieces", "pieces accepted as flat (become polygons)"),
    S(culled_pieces, "pieces", "pieces dropped off screen or covering no sample line"),
    S(backface_culled, "pieces", "pieces dropped as back-facing (back-face culling on)"),
    S(rebucketed, "pieces", "pieces sent back to the Y-sorted store"),
    S(depth_capped, "pieces", "pieces accepted because the depth cap was reached"),
    S(max_depth, "levels", "deepest subdivision level"),
    S(polygons, "polygons", "flat-piece polygons entered in the active list"),
    S(peak_active, "polygons", "most active polygons on one scan line"),
    S(peak_store, "pieces", "most pieces waiting in the Y-sorted store"),
    S(span_pixels, "samples", "pixel samples inside polygons (depth tests)"),
    S(pixels_written, "samples", "depth tests passed (scanline buffer writes)"),
    S(covered_pixels, "pixels", "pixels covered in the final image"),
    S(time_ns, "ns", "engine wall time in nanoseconds"),
    S(peak_bytes, "bytes", "peak bytes of the engine's working store"),
    S(words_per_element, "words", "32-bit words per stored element (paper's figure of merit)"),
    S(newton_iters, "iterations", "Newton iterations"),
    S(newton_failures, "solves", "Newton solves that did not converge"),
    S(fallbacks, "solves", "solves finished by the fallback method"),
    S(edges, "edges", "edges created"),
    S(silhouette_defaults, "count", "silhouette generator defaults handled"),
    S(aa_samples, "samples", "anti-aliasing samples per pixel (N x N; 0: off)"),
    S(vis_spans, "spans", "spans buffered for x-before-z / z-before-x"),
    S(vis_sort_compares, "compares", "span sort compares (left end; per-segment depth)"),
    S(vis_isect_tests, "tests", "span intersection tests"),
    S(vis_depth_compares, "compares", "x-before-z depth compares"),
    S(vis_segments, "segments", "z-before-x segments painted"),
    S(vis_overdraw, "pixels", "pixels painted over later on the line"),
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

/* ---- engine rtl's hardware counters, from the blocks' registrations ---- */

#define HW(grp, pre, path, f, u, d) {grp, pre #f, u, d, offsetof(rtl_report_t, path.f)},
#define UPS_X(f, u, d) HW("units.ps", "", unit[U_PS], f, u, d)
#define USU_X(f, u, d) HW("units.su", "", unit[U_SU], f, u, d)
#define USG_X(f, u, d) HW("units.sg", "", unit[U_SG], f, u, d)
#define UZB_X(f, u, d) HW("units.zb", "", unit[U_ZB], f, u, d)
#define ULO_X(f, u, d) HW("units.lo", "", unit[U_LO], f, u, d)
#define PS_X(f, u, d) HW("units.ps", "", ps, f, u, d)
#define SU_X(f, u, d) HW("units.su", "", su, f, u, d)
#define SG_X(f, u, d) HW("units.sg", "", sg, f, u, d)
#define ZB_X(f, u, d) HW("units.zb", "", zb, f, u, d)
#define AA_X(f, u, d) HW("units.zb", "aa_", zb.aa, f, u, d)
#define VIS_X(f, u, d) HW("units.zb", "vis_", zb.vis, f, u, d)
#define LO_X(f, u, d) HW("units.lo", "", lo, f, u, d)
#define ZBS_X(f, u, d) HW("shader", "", zb.shade, f, u, d)
#define LINK_X(f, u, d) HW("link", "", link, f, u, d)
#define MEM0_X(f, u, d) HW("memory.ports.patch", "", mem[MEM_PATCH], f, u, d)
#define MEM1_X(f, u, d) HW("memory.ports.spill", "", mem[MEM_SPILL], f, u, d)
#define MEM2_X(f, u, d) HW("memory.ports.framebuffer", "", mem[MEM_FB], f, u, d)
const hw_stat_def_t hw_stat_defs[] = {
    UNIT_STATS(UPS_X) PS_STATS(PS_X)
    UNIT_STATS(USU_X) SU_STATS(SU_X)
    UNIT_STATS(USG_X) SG_STATS(SG_X)
    UNIT_STATS(UZB_X) ZB_STATS(ZB_X) AA_STATS(AA_X) ZB_VIS_STATS(VIS_X)
    UNIT_STATS(ULO_X) LO_STATS(LO_X)
    ZBS_STATS(ZBS_X)
    MEM_PORT_STATS(MEM0_X) MEM_PORT_STATS(MEM1_X) MEM_PORT_STATS(MEM2_X)
    LINK_STATS(LINK_X)
};
const size_t hw_stat_defs_count = sizeof hw_stat_defs / sizeof hw_stat_defs[0];

/* Every field of each block's stats registered: the registrations count the
 * struct's uint64_t fields (its unit_stats_t and nested structs aside). */
#define ONE(f, u, d) +1
_Static_assert(sizeof(unit_stats_t) == (0 UNIT_STATS(ONE)) * sizeof(uint64_t), "UNIT_STATS: every field");
_Static_assert(sizeof(ps_stats_t) == sizeof(unit_stats_t) + (0 PS_STATS(ONE)) * sizeof(uint64_t), "PS_STATS");
_Static_assert(sizeof(su_stats_t) == sizeof(unit_stats_t) + (0 SU_STATS(ONE)) * sizeof(uint64_t), "SU_STATS");
_Static_assert(sizeof(sg_stats_t) == sizeof(unit_stats_t) + (0 SG_STATS(ONE)) * sizeof(uint64_t), "SG_STATS");
_Static_assert(sizeof(zb_stats_t) == sizeof(unit_stats_t) + (0 ZB_STATS(ONE)) * sizeof(uint64_t) +
                                         sizeof(zbs_stats_t) + sizeof(aa_stats_t) + sizeof(zb_vis_stats_t),
               "ZB_STATS");
_Static_assert(sizeof(lo_stats_t) == sizeof(unit_stats_t) + (0 LO_STATS(ONE)) * sizeof(uint64_t), "LO_STATS");
_Static_assert(sizeof(aa_stats_t) == (0 AA_STATS(ONE)) * sizeof(uint64_t), "AA_STATS");
_Static_assert(sizeof(zb_vis_stats_t) == (0 ZB_VIS_STATS(ONE)) * sizeof(uint64_t), "ZB_VIS_STATS");
_Static_assert(sizeof(zbs_stats_t) == (0 ZBS_STATS(ONE)) * sizeof(uint64_t), "ZBS_STATS");
_Static_assert(sizeof(mem_port_stats_t) == (0 MEM_PORT_STATS(ONE)) * sizeof(uint64_t), "MEM_PORT_STATS");
_Static_assert(sizeof(link_stats_t) == (0 LINK_STATS(ONE)) * sizeof(uint64_t), "LINK_STATS");
_Static_assert(MEM_NPORTS == 3 && RTL_NUNITS == 5, "hw_stat_defs lists three ports and five units");
#undef ONE

uint64_t hw_stat_value(const rtl_report_t *r, const hw_stat_def_t *def)
{
    uint64_t v;
    memcpy(&v, (const char *)r + def->offset, sizeof v);
    return v;
}

static json_object *vec_json(vec3 a)
{
    json_object *o = json_object_new_array();
    json_object_array_add(o, json_object_new_double(a.x));
    json_object_array_add(o, json_object_new_double(a.y));
    json_object_array_add(o, json_object_new_double(a.z));
    return o;
}

static json_object *u64(uint64_t v) { return json_object_new_int64((int64_t)v); }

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

/* The hardware part of the JSON; every key is documented in docs/stats.md. */
static void add_hw(json_object *root, const rtl_stats_t *st)
{
    const rtl_report_t *r = &st->hw;
    const rtl_config_t *c = &st->hw_cfg;
    json_object_object_add(root, "cycles_total", u64(r->cycles_total));
    json_object_object_add(root, "clock_hz", u64(c->clock_hz));
    double secs = (double)r->cycles_total / (double)c->clock_hz;
    json_object_object_add(root, "frame_seconds", json_object_new_double(secs));
    json_object_object_add(root, "fps", json_object_new_double(secs > 0 ? 1.0 / secs : 0.0));
    /* every registered counter, each in its object */
    for (size_t k = 0; k < hw_stat_defs_count; k++)
        json_object_object_add(json_path(root, hw_stat_defs[k].group), hw_stat_defs[k].name,
                               u64(hw_stat_value(r, &hw_stat_defs[k])));
    /* anti-aliasing (rtl_model/aa.h): the key and its storage, from the configuration */
    json_object *zbo = json_path(root, "units.zb");
    json_object_object_add(zbo, "aa_samples", u64((uint64_t)aa_n(c)));
    json_object_object_add(zbo, "aa_buffer_bytes", u64((aa_buffer_bits(c) + 7u) / 8u));

    /* ZB's shader variant (rtl_model/zb_shade.h): its model and sizes; the counters are 0 with Gouraud */
    static const char *const shade_names[] = {"gouraud", "phong", "blinn"};
    json_object *sh = json_path(root, "shader");
    int sm = c->shade_model >= 0 && c->shade_model <= 2 ? c->shade_model : 0;
    json_object_object_add(sh, "model", json_object_new_string(shade_names[sm]));
    json_object_object_add(sh, "cycles_per_pixel", u64((uint64_t)zbs_cycles_per_pixel(c)));
    json_object_object_add(sh, "table_bits", u64(zbs_table_bits(c)));
    json_object_object_add(sh, "quad_extra_bits", u64(zbs_quad_extra_bits(c)));
    json_object_object_add(sh, "span_extra_bits", u64(zbs_span_extra_bits(c)));

    /* the report's own totals */
    json_object *mem = json_path(root, "memory");
    uint64_t rb = 0, wb = 0;
    for (int p = 0; p < MEM_NPORTS; p++) {
        rb += r->mem[p].read_bytes;
        wb += r->mem[p].write_bytes;
    }
    json_object_object_add(mem, "read_bytes", u64(rb));
    json_object_object_add(mem, "write_bytes", u64(wb));
    json_object_object_add(mem, "bus_busy_cycles", u64(r->mem_busy_cycles));

    json_object *fifos = json_object_new_object();
    json_object *o;
    for (int f = 0; f < RTL_NFIFOS; f++) {
        o = json_object_new_object();
        json_object_object_add(o, "depth", u64(r->fifo_depth[f]));
        json_object_object_add(o, "max_occupancy", u64(r->fifo_max[f]));
        json_object_object_add(o, "full_cycles", u64(r->fifo_full_cycles[f]));
        json_object_object_add(fifos, rtl_fifo_names[f], o);
    }
    json_object_object_add(root, "fifos", fifos);

    json_object *ov = json_object_new_object();
    static const char *const fmt_names[4] = {"xy", "z", "w", "a"};
    for (int k = 0; k < 4; k++)
        json_object_object_add(ov, fmt_names[k], u64(st->fmt_overflow[k]));
    json_object_object_add(ov, "datapath", u64(r->datapath_overflow));
    json_object_object_add(root, "overflow", ov);
    json_object *host = json_object_new_object();
    json_object_object_add(host, "guard_splits", u64(st->guard_splits));
    json_object_object_add(host, "guard_dropped", u64(st->guard_dropped));
    json_object_object_add(root, "host", host);

    json_object_object_add(root, "cycles_lower_bound", u64(r->lower_bound));
    json_object_object_add(root, "bound_unit",
                           json_object_new_string(r->bound_unit < RTL_NUNITS ? rtl_unit_names[r->bound_unit] : "bus"));
    json_object_object_add(root, "efficiency",
                           json_object_new_double(r->cycles_total ? (double)r->lower_bound / (double)r->cycles_total : 0.0));

    static const char *const speed_names[] = {"none", "full", "high"};
    json_object *lk = json_path(root, "link");
    int sp = r->link_speed >= RTL_LINK_NONE && r->link_speed <= RTL_LINK_HIGH ? (int)r->link_speed : 0;
    json_object_object_add(lk, "speed", json_object_new_string(speed_names[sp]));
    json_object_object_add(lk, "format", json_object_new_string(c->link_format == RTL_LINK_RGB888 ? "rgb888" : "rgb565"));
    json_object_object_add(lk, "buffer_bytes", u64((uint64_t)c->link_buffer_bytes));
    json_object_object_add(lk, "lo_stall_cycles", u64(r->link_stall));
    json_object_object_add(lk, "capacity_bytes_per_s", json_object_new_double(r->link_capacity));
    json_object_object_add(root, "limit", json_object_new_string(r->link_bound ? "link" : "pipeline"));
    json_object_object_add(root, "fps_link_bound",
                           sp && r->link.bytes ? json_object_new_double(r->link_capacity / (double)r->link.bytes) : NULL);
}

int stats_write_json(const char *path, const run_info_t *ri, const engine_stats_t *st, pl_diag_t *d)
{
    json_object *root = json_object_new_object();
    json_object_object_add(root, "scene", json_object_new_string(ri->scene));
    json_object_object_add(root, "engine", json_object_new_string(ri->engine));
    json_object_object_add(root, "width", json_object_new_int(ri->cam->v.width));
    json_object_object_add(root, "height", json_object_new_int(ri->cam->v.height));
    json_object *view = json_object_new_object();
    const view_t *v = &ri->cam->v;
    json_object_object_add(view, "width", json_object_new_int(v->width));
    json_object_object_add(view, "height", json_object_new_int(v->height));
    json_object_object_add(view, "eye", vec_json(v->eye));
    json_object_object_add(view, "look_at", vec_json(v->look_at));
    json_object_object_add(view, "up", vec_json(v->up));
    json_object_object_add(view, "fov_deg", json_object_new_double(v->fov_deg));
    json_object_object_add(view, "light", vec_json(ri->cam->light_dir));
    json_object_object_add(view, "flat_tol_px", json_object_new_double(ri->flat_tol));
    json_object_object_add(root, "view", view);
    json_object *s = json_object_new_object();
    for (size_t k = 0; k < stat_defs_count; k++)
        json_object_object_add(s, stat_defs[k].name, json_object_new_int64((int64_t)stat_value(st, &stat_defs[k])));
    json_object_object_add(root, "stats", s);
    json_object *dv = json_object_new_object();
    double px = (double)v->width * v->height;
    json_object_object_add(dv, "coverage", json_object_new_double(st->covered_pixels / px));
    /* per pixel: with anti-aliasing span_pixels counts samples, aa_samples of them a pixel */
    double spp = st->aa_samples > 1 ? (double)st->aa_samples : 1.0;
    json_object_object_add(dv, "depth_complexity",
                           json_object_new_double(st->covered_pixels ? (double)st->span_pixels / spp / st->covered_pixels
                                                                     : 0.0));
    json_object_object_add(dv, "pieces_per_patch",
                           json_object_new_double(st->patches ? (double)st->flat_pieces / st->patches : 0.0));
    json_object_object_add(root, "derived", dv);
    if (rtl_stats_of(st))
        add_hw(root, rtl_stats_of(st));
    const char *text = json_object_to_json_string_ext(root, JSON_C_TO_STRING_PRETTY | JSON_C_TO_STRING_NOSLASHESCAPE);
    int rc = PL_OK;
    FILE *f = pl_out_open(path, "stats", d);
    if (!f)
        rc = PL_ERR_IO;
    else {
        fputs(text, f);
        fputc('\n', f);
        rc = pl_out_close(f, path, "stats", d);
    }
    json_object_put(root);
    return rc;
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
    if (rtl_stats_of(st)) {
        const rtl_stats_t *rs = rtl_stats_of(st);
        const rtl_report_t *r = &rs->hw;
        const rtl_config_t *c = &rs->hw_cfg;
        double secs = (double)r->cycles_total / (double)c->clock_hz;
        uint64_t rb = 0, wb = 0;
        for (int p = 0; p < MEM_NPORTS; p++) {
            rb += r->mem[p].read_bytes;
            wb += r->mem[p].write_bytes;
        }
        fprintf(f, "  hardware: %llu cycles = %.3f ms at %.0f MHz (%.1f fps); bound %llu (%s), efficiency %.2f\n",
                (unsigned long long)r->cycles_total, secs * 1e3, c->clock_hz / 1e6, secs > 0 ? 1.0 / secs : 0.0,
                (unsigned long long)r->lower_bound, r->bound_unit < RTL_NUNITS ? rtl_unit_names[r->bound_unit] : "bus",
                r->cycles_total ? (double)r->lower_bound / (double)r->cycles_total : 0.0);
        fprintf(f, "  busy:");
        for (int u = 0; u < RTL_NUNITS; u++)
            fprintf(f, " %s %.1f%%", rtl_unit_names[u], r->cycles_total ? 100.0 * r->unit[u].busy / r->cycles_total : 0.0);
        fprintf(f, "; memory read %llu B, written %llu B\n", (unsigned long long)rb, (unsigned long long)wb);
        if (c->shade_model != 0)
            fprintf(f, "  shader: %s, %d cycles a pixel (+%llu ZB cycles), %llu pixels shaded, %llu rsqrt lookups "
                       "and Newton steps, %llu log2 + %llu exp2 lookups, tables %llu bits on chip\n",
                    c->shade_model == 1 ? "phong" : "blinn", zbs_cycles_per_pixel(c),
                    (unsigned long long)r->zb.shade.extra_cycles, (unsigned long long)r->zb.shade.pixels_shaded,
                    (unsigned long long)r->zb.shade.rsqrt_lookups, (unsigned long long)r->zb.shade.log_lookups,
                    (unsigned long long)r->zb.shade.exp_lookups, (unsigned long long)zbs_table_bits(c));
        if (aa_n(c) > 1) /* anti-aliasing (rtl_model/aa.h) */
            fprintf(f, "  anti-aliasing: %d x %d samples, %llu sub-lines, ZB %llu pixel cycles, resolve %llu cycles "
                       "(%llu pixels), %llu B of sample and accumulator buffers\n",
                    aa_n(c), aa_n(c), (unsigned long long)r->zb.aa.sublines,
                    (unsigned long long)r->zb.aa.pixel_cycles, (unsigned long long)r->zb.aa.resolve_cycles,
                    (unsigned long long)r->zb.aa.resolve_pixels,
                    (unsigned long long)((aa_buffer_bits(c) + 7u) / 8u));
        if (c->zb_visibility != 0) { /* docs/visibility.md */
            const zb_vis_stats_t *z = &r->zb.vis;
            fprintf(f, "  visibility: %s%s, ZB resolve %llu cycles (busy %llu), span buffer %llu B, most %llu spans "
                       "a line\n",
                    c->zb_visibility == 1 ? "x-before-z" : "z-before-x", z->blends ? " with alpha" : "",
                    (unsigned long long)z->resolve_cycles, (unsigned long long)r->unit[U_ZB].busy,
                    (unsigned long long)z->span_buffer_bytes, (unsigned long long)z->max_spans);
        }
        if (r->link_speed != RTL_LINK_NONE)
            fprintf(f, "  link: %s speed, %llu B a frame at %.3g MB/s (link-bound %.1f fps), busy %llu cycles, "
                       "LO waited %llu; limit: %s\n",
                    r->link_speed == RTL_LINK_HIGH ? "high" : "full", (unsigned long long)r->link.bytes,
                    r->link_capacity / 1e6, r->link.bytes ? r->link_capacity / (double)r->link.bytes : 0.0,
                    (unsigned long long)r->link.busy, (unsigned long long)r->link_stall,
                    r->link_bound ? "link" : "pipeline");
    }
    double px = (double)v->width * v->height, spp = st->aa_samples > 1 ? (double)st->aa_samples : 1.0;
    fprintf(f, "  coverage %.2f%%, depth complexity %.2f, %.1f flat pieces per patch, %.1f ms\n",
            100.0 * st->covered_pixels / px,
            st->covered_pixels ? (double)st->span_pixels / spp / st->covered_pixels : 0.0,
            st->patches ? (double)st->flat_pieces / st->patches : 0.0, st->time_ns / 1e6);
}
