/* counters.h - the stats registry of the hardware: every block's counters,
 * once, and the *_stats_t structs generated from them.
 *
 * Each list is X(field, unit, description, A): the uint64_t field of the
 * block's stats struct, its unit, and what it counts (the text of
 * docs/stats.md, which is generated from this file: `ninja -C build
 * stats-doc`). A is passed through untouched, so a user can carry context
 * (src/prof/stats.c passes where the report holds the struct). A field is
 * declared only here, so every counter is registered by construction; the
 * blocks count into them inside tick() (SimpleScalar's stat registration,
 * with the struct beside it).
 *
 * RTL_COUNTER_GROUPS lists where rtl_report_t (pipeline.h) holds each struct
 * and the JSON object of --stats it goes to; the JSON, the text summary, the
 * VCD and docs/stats.md read the registry through src/prof/stats.h.
 */
#ifndef RTL_COUNTERS_H
#define RTL_COUNTERS_H

#include <stdint.h>

#define RTL_COUNTER_FIELD(f, u, d, A) uint64_t f;

/* A unit's cycles: each cycle is counted in exactly one state (rtl.h). */
#define UNIT_STATS(X, A) \
    X(busy, "cycles", "cycles working (each one cycle of an operation at the unit's rated rate)", A) \
    X(stall_in, "cycles", "cycles waiting for an input (memory read data, a partner)", A) \
    X(stall_out, "cycles", "cycles with a result held: the output FIFO full or the write not done", A) \
    X(idle, "cycles", "cycles with no task and nothing in the input; the four states sum to `cycles_total` (tested)", A)
typedef struct unit_stats { UNIT_STATS(RTL_COUNTER_FIELD, _) } unit_stats_t;

/* PS (ps.h) */
#define PS_STATS(X, A) \
    X(sorted, "patches", "host patches linked into buckets by the sort", A) \
    X(dropped, "patches", "host patches below the frame, dropped at sort", A) \
    X(inserts, "pieces", "bucket insertions (sort and returns)", A) \
    X(returned, "pieces", "pieces that came back from SU", A) \
    X(onchip_inserts, "pieces", "returns held on chip", A) \
    X(written_back, "pieces", "returns written to patch memory", A) \
    X(patch_reads, "pieces", "pieces read from patch memory for emission", A) \
    X(max_bucket, "pieces", "largest bucket", A) \
    X(eol, "lines", "end-of-line tokens PS took back from SU: lines finished (the frame's height, × N sub-lines " \
                    "with `--aa N`, when it completes; likewise `units.su.eol` and `units.sg.eol`)", A) \
    X(slots_full, "pieces", "returns lost because patch memory was full (an error)", A)
typedef struct ps_stats {
    unit_stats_t u;
    PS_STATS(RTL_COUNTER_FIELD, _)
} ps_stats_t;

/* SU (su.h) */
#define SU_STATS(X, A) \
    X(splits, "splits", "de Casteljau splits", A) \
    X(adds, "ops", "adder operations: per TEST 519, 591 with `su.cull_backfaces`; with `su.projection = exact` " \
                   "667, 721 with `su.cull_backfaces`; 144 per SPLIT", A) \
    X(shifts, "ops", "rounded shifts", A) \
    X(muls, "ops", "`su.projection = exact`: multiplies of TEST's multiplier stage (118 per TEST, 208 with " \
                   "`su.cull_backfaces`); 0 with `affine`", A) \
    X(quotients, "ops", "`su.projection = exact`: quotients of the PROJECT divider (28 per flat piece); 0 with " \
                        "`affine`", A) \
    X(flat, "pieces", "pieces TEST accepted as flat", A) \
    X(culled, "pieces", "pieces TEST culled", A) \
    X(returned, "pieces", "pieces sent back to PS", A) \
    X(depth_limit_hits, "pieces", "pieces accepted at the depth limit", A) \
    X(backface_culled, "pieces", "pieces dropped by the back-face test (`su.cull_backfaces = 1`)", A) \
    X(quads_out, "quads", "quads sent to SG", A) \
    X(corners_shaded, "corners", "corners shaded (4 a quad)", A) \
    X(stack_max, "entries", "deepest stack (on chip and spilled)", A) \
    X(max_level, "levels", "deepest subdivision level of a piece made", A) \
    X(spills, "entries", "stack entries spilled to memory", A) \
    X(fills, "entries", "stack entries filled from memory", A) \
    X(eol, "lines", "lines finished (end-of-line tokens sent on)", A)
typedef struct su_stats {
    unit_stats_t u;
    SU_STATS(RTL_COUNTER_FIELD, _)
} su_stats_t;

/* SG (sg.h) */
#define SG_STATS(X, A) \
    X(quads_in, "quads", "quads taken from SU", A) \
    X(edges_setup, "edges", "edges set up (crossing a line)", A) \
    X(spans_out, "spans", "spans emitted to ZB", A) \
    X(quad_lines, "quad-lines", "quad-lines scanned", A) \
    X(retired, "quads", "quads retired", A) \
    X(max_active, "quads", "most quads active at once", A) \
    X(overflow, "quads", "quads dropped for a full active table (an error)", A) \
    X(eol, "lines", "lines finished (end-of-line tokens sent to ZB)", A)
typedef struct sg_stats {
    unit_stats_t u;
    SG_STATS(RTL_COUNTER_FIELD, _)
} sg_stats_t;

/* ZB's shader variant (zb_shade.h); all 0 with Gouraud. */
#define ZBS_STATS(X, A) \
    X(pixels_shaded, "pixels", "pixels the variant evaluated: those that passed the depth test " \
                               "(= `units.zb.pixels_written`, tested)", A) \
    X(rsqrt_lookups, "lookups", "1/sqrt table reads: 3 per pixel shaded (Phong: N, E, H), 6 (Blinn: also the " \
                                "three reciprocals)", A) \
    X(newton_steps, "steps", "Newton steps, one after each 1/sqrt table read", A) \
    X(log_lookups, "lookups", "interpolated log2 reads (two entries each): 1 per pixel shaded with Phong, 0 with " \
                              "Blinn", A) \
    X(exp_lookups, "lookups", "interpolated exp2 reads (two entries each): as `shader.log_lookups`", A) \
    X(extra_cycles, "cycles", "ZB pixel-loop cycles the variant adds: the sum over spans of ⌈n·C/P⌉ − ⌈n/P⌉ " \
                              "(counted at set-up); with P = 1, (C − 1) × `units.zb.pixels_tested` (tested)", A)
typedef struct zbs_stats { ZBS_STATS(RTL_COUNTER_FIELD, _) } zbs_stats_t;

/* Anti-aliasing (aa.h); all 0 when off. */
#define AA_STATS(X, A) \
    X(sublines, "lines", "sub-line EOLs resolved (H × N)", A) \
    X(resolve_pixels, "pixels", "pixels passed through the resolve after each sub-line", A) \
    X(resolve_cycles, "cycles", "busy cycles of the resolve (⌈pixels / `zb.aa_resolve_per_clock`⌉ per sub-line)", A) \
    X(pixel_cycles, "cycles", "pixel cycles of the span loop, each testing the up to N samples of one pixel on one " \
                              "sub-line (`pixels_tested`, `pixels_written` and `depth_rejects` count samples)", A) \
    X(samples_covered, "samples", "covered samples resolved into pixels: / N² it is the frame's covered area in " \
                                  "pixels", A)
typedef struct aa_stats { AA_STATS(RTL_COUNTER_FIELD, _) } aa_stats_t;

/* x-before-z, z-before-x (zb_vis.h, docs/visibility.md); all 0 with the z-buffer. */
#define ZB_VIS_STATS(X, A) \
    X(spans_buffered, "spans", "spans put in the span buffer", A) \
    X(span_overflow, "spans", "spans dropped because the span buffer was full (an error naming `zb.span_buffer`)", A) \
    X(max_spans, "spans", "most spans buffered on one line", A) \
    X(sort_compares, "compares", "compares of the sort by left end", A) \
    X(seg_compares, "compares", "z-before-x: compares of the per-segment depth sorts", A) \
    X(isect_tests, "tests", "intersection tests (the crossing pixel of two spans' depths, a division each)", A) \
    X(depth_compares, "compares", "x-before-z: depth compares where the visible span is chosen again", A) \
    X(segments, "segments", "z-before-x: segments painted", A) \
    X(switches, "count", "x-before-z: times a span became the visible one (also after a gap with none)", A) \
    X(painted, "pixels", "pixels written into the line buffer", A) \
    X(overdraw, "pixels", "painted pixels painted over later on the line", A) \
    X(blends, "pixels", "painted pixels blended (`--alpha` below 1)", A) \
    X(merges, "pixels", "blends merged as the same surface as the top layer (within `zb.merge_depth`)", A) \
    X(resolve_cycles, "cycles", "ZB's busy cycles resolving lines at EOL (the sum of R, zb_vis.h)", A) \
    X(span_buffer_bytes, "bytes", "size of the span buffer: `zb.span_buffer` entries of 2·16 + 2·(z + frac + 2) + " \
                                  "2·(a + frac + 2) bits (178 by default); 0 with the z-buffer", A)
typedef struct zb_vis_stats { ZB_VIS_STATS(RTL_COUNTER_FIELD, _) } zb_vis_stats_t;

/* ZB (zb.h) */
#define ZB_STATS(X, A) \
    X(spans, "spans", "spans taken from SG", A) \
    X(pixels_tested, "pixels", "pixel samples depth-tested: `pixels_written` + `depth_rejects` (tested); in " \
                               "x-before-z and z-before-x the span pixels buffered (the `vis_` keys count the work)", A) \
    X(pixels_written, "pixels", "depth tests passed (0 in x-before-z and z-before-x)", A) \
    X(depth_rejects, "pixels", "depth tests failed (0 in x-before-z and z-before-x)", A) \
    X(lines, "lines", "lines handed to LO", A)
typedef struct zb_stats {
    unit_stats_t u;
    ZB_STATS(RTL_COUNTER_FIELD, _)
    zbs_stats_t shade;  /* the shader variant's counters */
    aa_stats_t aa;      /* anti-aliasing */
    zb_vis_stats_t vis; /* span-buffer visibility */
} zb_stats_t;

/* LO (lo.h) */
#define LO_STATS(X, A) \
    X(lines, "lines", "lines written out", A) \
    X(bytes, "bytes", "bytes written out", A) \
    X(stall_link, "cycles", "LO's stall_out cycles spent waiting for room in the USB link's buffer (0 with " \
                            "`link.speed = none`)", A)
typedef struct lo_stats {
    unit_stats_t u;
    LO_STATS(RTL_COUNTER_FIELD, _)
} lo_stats_t;

/* One memory port (mem.h) */
#define MEM_PORT_STATS(X, A) \
    X(read_bytes, "bytes", "bytes read", A) \
    X(write_bytes, "bytes", "bytes written", A) \
    X(requests, "requests", "requests", A) \
    X(bursts, "bursts", "bursts", A) \
    X(bus_cycles, "cycles", "cycles this port held the bus", A) \
    X(wait_cycles, "cycles", "cycles a request waited for the bus", A)
typedef struct mem_port_stats { MEM_PORT_STATS(RTL_COUNTER_FIELD, _) } mem_port_stats_t;

/* The USB link (link.h); all 0 without one. */
#define LINK_STATS(X, A) \
    X(bytes, "bytes", "protocol bytes of the frame handed to the link: FRAME_BEGIN, a LINE per line, a SPAN per " \
                      "run of covered pixels with its pixels, FRAME_END (`include/pl_proto.h` sizes); all sent by " \
                      "the end of the frame", A) \
    X(lines, "messages", "LINE messages sent", A) \
    X(spans, "messages", "SPAN messages sent", A) \
    X(busy, "cycles", "cycles that started with bytes in the link's buffer (sending)", A) \
    X(idle, "cycles", "cycles that started with it empty; with a link `busy` + `idle` = `cycles_total` (tested)", A)
typedef struct link_stats { LINK_STATS(RTL_COUNTER_FIELD, _) } link_stats_t;

/* Where each list's struct sits: G(list, member of rtl_report_t, JSON object,
 * key prefix there, the object as docs/stats.md names it when the list
 * serves several). The order is the JSON's. */
#define RTL_COUNTER_GROUPS(G) \
    G(UNIT_STATS, unit[U_PS], "units.ps", "", "units.<u>") \
    G(PS_STATS, ps, "units.ps", "", "units.ps") \
    G(UNIT_STATS, unit[U_SU], "units.su", "", "units.<u>") \
    G(SU_STATS, su, "units.su", "", "units.su") \
    G(UNIT_STATS, unit[U_SG], "units.sg", "", "units.<u>") \
    G(SG_STATS, sg, "units.sg", "", "units.sg") \
    G(UNIT_STATS, unit[U_ZB], "units.zb", "", "units.<u>") \
    G(ZB_STATS, zb, "units.zb", "", "units.zb") \
    G(AA_STATS, zb.aa, "units.zb", "aa_", "units.zb") \
    G(ZB_VIS_STATS, zb.vis, "units.zb", "vis_", "units.zb") \
    G(UNIT_STATS, unit[U_LO], "units.lo", "", "units.<u>") \
    G(LO_STATS, lo, "units.lo", "", "units.lo") \
    G(ZBS_STATS, zb.shade, "shader", "", "shader") \
    G(MEM_PORT_STATS, mem[MEM_PATCH], "memory.ports.patch", "", "memory.ports.<p>") \
    G(MEM_PORT_STATS, mem[MEM_SPILL], "memory.ports.spill", "", "memory.ports.<p>") \
    G(MEM_PORT_STATS, mem[MEM_FB], "memory.ports.framebuffer", "", "memory.ports.<p>") \
    G(LINK_STATS, link, "link", "", "link")

#endif
