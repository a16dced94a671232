/* hwcfg.c - the hardware description: one key table, the INI loader (inih),
 * --hw-set assignments, the cross-field checks, and the printers. */
#include "hwcfg.h"

#include <ctype.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <ini.h>

#include "fileio.h"
#include "parse_opt.h"

/* Integer keys go through parse_long; clock_hz needs up to 1e10. */
#if LONG_MAX < 10000000000
#error "hwcfg.c needs a 64-bit long (clock_hz goes up to 1e10)"
#endif

/* ------------------------------------------------------------ key table */

typedef enum hw_type {
    HW_INT,      /* int field, min..max */
    HW_U8,       /* uint8_t field (a format's bit count), min..max */
    HW_U64,      /* uint64_t field, min..max */
    HW_POW2,     /* int field, a power of two in min..max */
    HW_DOUBLE,   /* double field, finite, min < v <= max */
    /* HW_ROUND .. HW_SKIP, contiguous: the keys set by name (key_is_enum) */
    HW_ROUND,    /* fx_round_t field, by name */
    HW_OVERFLOW, /* fx_overflow_t field, by name */
    HW_LINK_SPEED,  /* rtl_link_speed_t field, by name */
    HW_LINK_FORMAT, /* rtl_link_format_t field, by name */
    HW_PROJECTION,  /* rtl_projection_t field, by name */
    HW_SPLIT_FORM,  /* rtl_split_form_t field, by name */
    HW_SIM,      /* int field, a simulator of a block by name: c (the C model) or verilator */
    HW_SKIP,     /* int field, the clock mode by name: 0, 1 or lockstep (rtl_model/top.h) */
    HW_FIFO,     /* int field, one FIFO's depth: wins over fifo.depth in the same source */
    HW_FIFO_ALL  /* fifo.depth: no field; sets every HW_FIFO not set in the same source */
} hw_type_t;

typedef struct hw_key {
    const char *section; /* "" for the top level */
    const char *name;
    hw_type_t type;
    size_t off;          /* offsetof(rtl_config_t, field); unused for HW_FIFO_ALL */
    long min, max;       /* integer bounds; HW_DOUBLE: min exclusive, max inclusive */
    const char *comment; /* meaning, one line */
} hw_key_t;

#define OFF(f) offsetof(rtl_config_t, f)

/* The only list of keys. Sections are contiguous and in print order. Defaults
 * are not repeated here: they are whatever rtl_config_default sets. */
static const hw_key_t hw_keys[] = {
    {"", "clock_hz", HW_U64, OFF(clock_hz), 1000, 10000000000L, "clock frequency in Hz"},

    {"su", "adders", HW_INT, OFF(su_adders), 1, 1024, "subdivision adders per clock"},
    {"su", "stack_depth", HW_INT, OFF(su_stack_depth), 1, 64, "on-chip stack entries; deeper entries spill to memory"},
    {"su", "max_depth", HW_INT, OFF(su_max_depth), 1, 48, "subdivision depth limit"},
    {"su", "rounding", HW_ROUND, OFF(su_rounding), 0, 0, "rounding of the subdivision halvings"},
    {"su", "flatness_px", HW_DOUBLE, OFF(su_flatness_px), 0, 64, "flatness tolerance in pixels"},
    {"su", "shade_cycles", HW_INT, OFF(su_shade_cycles), 1, 1000, "cycles per quad corner shaded"},
    {"su", "cull_backfaces", HW_INT, OFF(su_cull_backfaces), 0, 1, "1: TEST drops back-facing pieces (costs 72 more adds)"},
    {"su", "projection", HW_PROJECTION, OFF(su_projection), 0, 0,
     "exact: subdivide homogeneous screen points (the true perspective image); affine: the paper's projected points"},
    {"su", "split_form", HW_SPLIT_FORM, OFF(su_split_form), 0, 0,
     "curve split network: paper (M = (P1+P2)>>2) or halves (every shift >> 1); both 6 adds, 6 shifts"},
    {"su", "multipliers", HW_INT, OFF(su_multipliers), 1, 1024, "multiplies per clock of TEST's multiplier stage (exact)"},
    {"su", "div_cycles", HW_INT, OFF(su_div_cycles), 1, 1000,
     "cycles per quotient of the divider that projects a flat piece (exact; 28 quotients, beside SHADE)"},

    {"fmt", "xy_int_bits", HW_U8, OFF(xy.int_bits), 4, 24, "screen x, y integer bits, signed format"},
    {"fmt", "xy_frac_bits", HW_U8, OFF(xy.frac_bits), 0, 24, "screen x, y fraction bits"},
    {"fmt", "z_bits", HW_U8, OFF(z.frac_bits), 8, 32, "screen depth fraction bits, unsigned, no integer bits"},
    {"fmt", "h_frac_bits", HW_U8, OFF(h.frac_bits), 12, 25,
     "fraction bits of the homogeneous weight H (exact), unsigned, 1 integer bit; below 12 its rounding noise "
     "alone fails the depth flatness test"},
    {"fmt", "w_int_bits", HW_U8, OFF(w.int_bits), 1, 16, "world position integer bits, signed format"},
    {"fmt", "w_frac_bits", HW_U8, OFF(w.frac_bits), 4, 30, "world position fraction bits"},
    {"fmt", "attr_bits", HW_U8, OFF(a.frac_bits), 4, 16, "intensity fraction bits, unsigned, 1 integer bit"},
    {"fmt", "overflow", HW_OVERFLOW, OFF(overflow), 0, 0, "what a value outside its format becomes"},

    {"ps", "buffer", HW_INT, OFF(ps_buffer), 0, 65536, "patch store on-chip slots for returned subpatches"},
    {"ps", "memory_slots", HW_INT, OFF(ps_memory_slots), 0, 1048576,
     "patch-memory slots for returned subpatches, beside the host's patches; a frame that needs more fails"},

    {"sg", "max_active", HW_INT, OFF(sg_max_active), 1, 1048576, "span generator active-quad capacity"},
    {"sg", "setup_cycles", HW_INT, OFF(sg_setup_cycles), 1, 100, "cycles per edge set-up in the divider"},
    {"sg", "frac_bits", HW_INT, OFF(sg_frac_bits), 0, 24, "extra fraction bits of the edge accumulators"},

    {"zb", "pixels_per_clock", HW_INT, OFF(zb_pixels_per_clock), 1, 64, "z-buffer pixels per clock"},
    {"zb", "setup_cycles", HW_INT, OFF(zb_setup_cycles), 1, 100, "cycles per span set-up"},
    /* anti-aliasing (rtl_model/aa.h) */
    {"zb", "aa_samples", HW_POW2, OFF(zb_aa_samples), 1, 16,
     "anti-aliasing: N sub-scan-lines per pixel row, N x N samples per pixel (1: off)"},
    {"zb", "aa_resolve_per_clock", HW_INT, OFF(zb_aa_resolve_per_clock), 1, 64,
     "anti-aliasing: pixels per clock of the resolve after each sub-line"},
    /* visibility modes (rtl_model/zb_vis.h; --visibility x-before-z | z-before-x) */
    {"zb", "span_buffer", HW_INT, OFF(zb_span_buffer), 1, 65536,
     "spans one line's span buffer holds (x-before-z, z-before-x); a full buffer fails the frame"},
    {"zb", "sort_cycles", HW_INT, OFF(zb_sort_cycles), 0, 100, "cycles per sort compare (x-before-z, z-before-x)"},
    {"zb", "test_cycles", HW_INT, OFF(zb_test_cycles), 0, 100,
     "cycles per span intersection test, a division (x-before-z, z-before-x)"},
    {"zb", "merge_depth", HW_INT, OFF(zb_merge_depth), 0, 1 << 30,
     "alpha < 1: layers closer than this many depth LSBs are one surface (blended once)"},

    {"mem", "bus_bytes", HW_POW2, OFF(mem_bus_bytes), 1, 128, "memory bus width in bytes"},
    {"mem", "latency", HW_INT, OFF(mem_latency), 0, 10000, "cycles before the first beat of a burst"},
    {"mem", "burst", HW_INT, OFF(mem_burst), 1, 256, "beats per burst"},

    {"fifo", "depth", HW_FIFO_ALL, 0, 1, 1024, "depth of every FIFO; the per-FIFO keys override it"},
    {"fifo", "ps_su", HW_FIFO, OFF(fifo_ps_su), 1, 1024, "PS -> SU FIFO depth"},
    {"fifo", "su_ps", HW_FIFO, OFF(fifo_su_ps), 1, 1024, "SU -> PS FIFO depth"},
    {"fifo", "su_sg", HW_FIFO, OFF(fifo_su_sg), 1, 1024, "SU -> SG FIFO depth"},
    {"fifo", "sg_zb", HW_FIFO, OFF(fifo_sg_zb), 1, 1024, "SG -> ZB FIFO depth"},

    {"link", "speed", HW_LINK_SPEED, OFF(link_speed), 0, 0,
     "USB link LO feeds: none (no link), full (12 Mbit/s raw) or high (480 Mbit/s raw)"},
    {"link", "efficiency", HW_DOUBLE, OFF(link_efficiency), 0, 1,
     "fraction of the raw bit rate usable for bulk payload (rounded to a millionth)"},
    {"link", "format", HW_LINK_FORMAT, OFF(link_format), 0, 0, "pixels on the wire: rgb565 (2 bytes) or rgb888 (3 bytes)"},
    {"link", "buffer_bytes", HW_INT, OFF(link_buffer_bytes), 1, 16777216,
     "FIFO between LO and the wire in bytes; a larger line goes in only when it is empty"},

    /* Which simulator computes a block (docs/hdl.md); not hardware */
    {"sim", "su", HW_SIM, OFF(sim_su), 0, 0,
     "the SU block: c (rtl_model/su.c) or verilator (the RTL hdl/su.sv, in a build with Verilator)"},
    {"sim", "skip", HW_SKIP, OFF(sim_skip), 0, 0,
     "1: advance quiet stretches at once; 0: tick every clock; lockstep: both, compared after every step "
     "(the same frame and counts in all three)"},
    {"sim", "cycle_cap", HW_U64, OFF(sim_cycle_cap), 1, 1099511627776L,
     "cycles a frame may take; a frame not done by then fails"},

    /* ZB's shader variants (rtl_model/zb_shade.h; read only with --shading phong or blinn) */
    {"shade", "normal_bits", HW_INT, OFF(shade_normal_bits), 6, 20,
     "fraction bits of the unit normals SU sends through SG to ZB (signed, 1 integer bit)"},
    {"shade", "rsqrt_bits", HW_INT, OFF(shade_rsqrt_bits), 4, 12, "index bits of the 1/sqrt table (3/4 of 2^bits entries used)"},
    {"shade", "log_bits", HW_INT, OFF(shade_log_bits), 2, 12, "index bits of the log2 table (2^bits + 1 entries, phong)"},
    {"shade", "exp_bits", HW_INT, OFF(shade_exp_bits), 2, 12, "index bits of the exp2 table (2^bits + 1 entries, phong)"},
    {"shade", "phong_cycles", HW_INT, OFF(shade_phong_cycles), 1, 64, "ZB cycles per pixel with --shading phong"},
    {"shade", "blinn_cycles", HW_INT, OFF(shade_blinn_cycles), 1, 64, "ZB cycles per pixel with --shading blinn"},
    {"shade", "sg_setup_cycles", HW_INT, OFF(shade_sg_cycles), 0, 100,
     "extra SG cycles per edge set-up for the normals' slopes (phong, blinn)"},
};

#define HW_NKEYS (sizeof hw_keys / sizeof hw_keys[0])

/* Indexed by fx_round_t / fx_overflow_t. */
static const char *const round_names[] = {"trunc", "half_up", "half_even", NULL};
static const char *const overflow_names[] = {"saturate", "wrap", NULL};
/* Indexed by rtl_link_speed_t / rtl_link_format_t. */
static const char *const link_speed_names[] = {"none", "full", "high", NULL};
static const char *const link_format_names[] = {"rgb565", "rgb888", NULL};
/* Indexed by rtl_projection_t / rtl_split_form_t. */
static const char *const projection_names[] = {"exact", "affine", NULL};
static const char *const split_form_names[] = {"paper", "halves", NULL};
/* Indexed by rtl_sim_t (sim.*). */
static const char *const sim_names[] = {"c", "verilator", NULL};
/* Indexed by sim.skip's value (RTL_SKIP_OFF, RTL_SKIP_ON, RTL_SKIP_LOCKSTEP). */
static const char *const skip_names[] = {"0", "1", "lockstep", NULL};

/* Rules across keys, checked by hwcfg_check: lhs(c) <= limit. */
typedef struct hw_rule {
    const char *what; /* the left-hand side in key names */
    int (*lhs)(const rtl_config_t *c);
    int limit;
    const char *why;
} hw_rule_t;

static int rule_xy(const rtl_config_t *c) { return fx_width(&c->xy); }
static int rule_w(const rtl_config_t *c) { return fx_width(&c->w); }
static int rule_xy_sg(const rtl_config_t *c) { return fx_width(&c->xy) + c->sg_frac_bits; }
static int rule_z_sg(const rtl_config_t *c) { return fx_width(&c->z) + c->sg_frac_bits; }
static int rule_a(const rtl_config_t *c) { return fx_width(&c->a); }
static int rule_xy_h(const rtl_config_t *c)
{
    return c->su_projection == RTL_PROJ_EXACT ? fx_width(&c->xy) + fx_width(&c->h) : 0;
}
static int rule_sg_xy(const rtl_config_t *c) { return fx_width(&c->xy) + c->xy.frac_bits + c->sg_frac_bits; }
static int rule_sg_z(const rtl_config_t *c) { return fx_width(&c->z) + c->xy.frac_bits + c->sg_frac_bits; }
static int rule_sg_a(const rtl_config_t *c) { return fx_width(&c->a) + c->xy.frac_bits + c->sg_frac_bits; }

static const hw_rule_t hw_rules[] = {
    {"fmt.xy_int_bits + fmt.xy_frac_bits + 1", rule_xy, 40, "width of the x, y datapath"},
    {"fmt.w_int_bits + fmt.w_frac_bits + 1", rule_w, 31,
     "width of the w datapath: the shader's cross products must fit 64 bits"},
    {"1 + fmt.attr_bits", rule_a, 24, "width of the intensity: the shader's product must fit 64 bits"},
    {"su.projection = exact: fmt.xy_int_bits + fmt.xy_frac_bits + 1 + 1 + fmt.h_frac_bits", rule_xy_h, 60,
     "SU's cross-multiplied tests must fit 128 bits"},
    {"fmt.xy_int_bits + 2 * fmt.xy_frac_bits + 1 + sg.frac_bits", rule_sg_xy, 62,
     "the span generator's edge set-up products must fit 64 bits"},
    {"fmt.z_bits + fmt.xy_frac_bits + sg.frac_bits", rule_sg_z, 62,
     "the span generator's depth set-up products must fit 64 bits"},
    {"1 + fmt.attr_bits + fmt.xy_frac_bits + sg.frac_bits", rule_sg_a, 62,
     "the span generator's intensity set-up products must fit 64 bits"},
    {"fmt.xy_int_bits + fmt.xy_frac_bits + 1 + sg.frac_bits", rule_xy_sg, FX_MAX_WIDTH,
     "span x carries sg.frac_bits extra fraction bits in a format of at most 48 bits"},
    {"fmt.z_bits + sg.frac_bits", rule_z_sg, FX_MAX_WIDTH,
     "span z carries sg.frac_bits extra fraction bits in a format of at most 48 bits"},
};

/* ------------------------------------------------------------ text helpers */

static const char *const *enum_names(const hw_key_t *k)
{
    switch (k->type) {
    case HW_ROUND: return round_names;
    case HW_LINK_SPEED: return link_speed_names;
    case HW_LINK_FORMAT: return link_format_names;
    case HW_PROJECTION: return projection_names;
    case HW_SPLIT_FORM: return split_form_names;
    case HW_SIM: return sim_names;
    case HW_SKIP: return skip_names;
    default: return overflow_names;
    }
}

/* The keys set by name: HW_ROUND .. HW_SKIP. */
static bool key_is_enum(const hw_key_t *k) { return k->type >= HW_ROUND && k->type <= HW_SKIP; }

/* An enum key's field as an int, and back. */
static int enum_get(const hw_key_t *k, const void *p)
{
    switch (k->type) {
    case HW_ROUND: return (int)*(const fx_round_t *)p;
    case HW_LINK_SPEED: return (int)*(const rtl_link_speed_t *)p;
    case HW_LINK_FORMAT: return (int)*(const rtl_link_format_t *)p;
    case HW_PROJECTION: return (int)*(const rtl_projection_t *)p;
    case HW_SPLIT_FORM: return (int)*(const rtl_split_form_t *)p;
    case HW_SIM:
    case HW_SKIP: return *(const int *)p;
    default: return (int)*(const fx_overflow_t *)p;
    }
}

static void enum_set(const hw_key_t *k, void *p, int v)
{
    switch (k->type) {
    case HW_ROUND: *(fx_round_t *)p = (fx_round_t)v; break;
    case HW_LINK_SPEED: *(rtl_link_speed_t *)p = (rtl_link_speed_t)v; break;
    case HW_LINK_FORMAT: *(rtl_link_format_t *)p = (rtl_link_format_t)v; break;
    case HW_PROJECTION: *(rtl_projection_t *)p = (rtl_projection_t)v; break;
    case HW_SPLIT_FORM: *(rtl_split_form_t *)p = (rtl_split_form_t)v; break;
    case HW_SIM:
    case HW_SKIP: *(int *)p = v; break;
    default: *(fx_overflow_t *)p = (fx_overflow_t)v; break;
    }
}

static void key_name(const hw_key_t *k, char *buf, size_t n)
{
    snprintf(buf, n, "%s%s%s", k->section, k->section[0] ? "." : "", k->name);
}

/* The inclusive lower bound of a HW_DOUBLE key where the model needs one
 * above the exclusive min: the flatness tolerance (PL_TOL_MIN_PX, which
 * bounds the subdivision work) and the link efficiency (used in millionths:
 * a smaller value would round to nothing). 0 when the exclusive min is all. */
static double key_floor(const hw_key_t *k)
{
    if (k->type == HW_DOUBLE && k->off == OFF(su_flatness_px))
        return PL_TOL_MIN_PX;
    if (k->type == HW_DOUBLE && k->off == OFF(link_efficiency))
        return 1e-6;
    return 0.0;
}

static void key_range(const hw_key_t *k, char *buf, size_t n)
{
    size_t used = 0;
    buf[0] = 0;
    if (key_is_enum(k)) {
        for (const char *const *p = enum_names(k); *p && used < n; p++)
            used += (size_t)snprintf(buf + used, n - used, "%s%s", p == enum_names(k) ? "" : "|", *p);
        return;
    }
    switch (k->type) {
    case HW_POW2:
        for (long v = k->min; v <= k->max && used < n; v *= 2)
            used += (size_t)snprintf(buf + used, n - used, "%s%ld", v == k->min ? "" : "|", v);
        break;
    case HW_DOUBLE:
        if (key_floor(k) == PL_TOL_MIN_PX)
            snprintf(buf, n, "[1/64, %ld]", k->max);
        else if (key_floor(k) > 0.0)
            snprintf(buf, n, "[%g, %ld]", key_floor(k), k->max);
        else
            snprintf(buf, n, "(%ld, %ld]", k->min, k->max);
        break;
    default:
        snprintf(buf, n, "%ld..%ld", k->min, k->max);
        break;
    }
}

/* The shortest %g text that reads back to v. */
static void fmt_double(double v, char *buf, size_t n)
{
    for (int prec = 1; prec <= 17; prec++) {
        snprintf(buf, n, "%.*g", prec, v);
        if (strtod(buf, NULL) == v)
            return;
    }
}

/* fifo.depth as printed: the first FIFO's depth. The per-FIFO keys printed
 * after it carry every real value and win over it on reading back. */
static int fifo_common_depth(const rtl_config_t *c)
{
    return c->fifo_ps_su;
}

/* A key's value in c as INI text. */
static void key_value(const rtl_config_t *c, const hw_key_t *k, char *buf, size_t n)
{
    const char *p = (const char *)c + k->off;
    switch (k->type) {
    case HW_INT:
    case HW_POW2:
    case HW_FIFO: {
        int v;
        memcpy(&v, p, sizeof v);
        snprintf(buf, n, "%d", v);
        break;
    }
    case HW_U8:
        snprintf(buf, n, "%u", (unsigned)*(const uint8_t *)p);
        break;
    case HW_U64: {
        uint64_t v;
        memcpy(&v, p, sizeof v);
        snprintf(buf, n, "%llu", (unsigned long long)v);
        break;
    }
    case HW_DOUBLE: {
        double v;
        memcpy(&v, p, sizeof v);
        fmt_double(v, buf, n);
        break;
    }
    case HW_FIFO_ALL:
        snprintf(buf, n, "%d", fifo_common_depth(c));
        break;
    default: { /* the enum keys */
        int v = enum_get(k, p);
        const char *const *names = enum_names(k);
        int count = 0;
        while (names[count])
            count++;
        if (v >= 0 && v < count)
            snprintf(buf, n, "%s", names[v]);
        else
            snprintf(buf, n, "%d", v); /* not a name: reads back as an error */
        break;
    }
    }
}

/* Untrusted text for a message: at most 40 bytes, non-printables as '?'. */
static void show(const char *s, char out[48])
{
    size_t i = 0;
    for (; s[i] && i < 40; i++)
        out[i] = isprint((unsigned char)s[i]) ? s[i] : '?';
    if (s[i]) {
        memcpy(out + i, "...", 4);
        return;
    }
    out[i] = 0;
}

static int find_key(const char *section, const char *name)
{
    for (size_t i = 0; i < HW_NKEYS; i++)
        if (strcmp(hw_keys[i].section, section) == 0 && strcmp(hw_keys[i].name, name) == 0)
            return (int)i;
    return -1;
}

static bool section_known(const char *section, size_t len)
{
    for (size_t i = 0; i < HW_NKEYS; i++)
        if (strlen(hw_keys[i].section) == len && memcmp(hw_keys[i].section, section, len) == 0)
            return true;
    return false;
}

/* "unknown key 'S.N'", with a hint when N is a key of another section. */
static void unknown_key_msg(const char *section, const char *name, char *buf, size_t n)
{
    char ss[48], sn[48];
    show(section, ss);
    show(name, sn);
    int w = snprintf(buf, n, "unknown key '%s%s%s'", ss, section[0] ? "." : "", sn);
    for (size_t i = 0; i < HW_NKEYS && w > 0 && (size_t)w < n; i++) {
        if (strcmp(hw_keys[i].name, name) == 0) {
            char full[64];
            key_name(&hw_keys[i], full, sizeof full);
            snprintf(buf + w, n - (size_t)w, " (did you mean %s%s?)", full,
                     hw_keys[i].section[0] ? "" : " at the top of the file");
            break;
        }
    }
}

/* ------------------------------------------------------------ values */

/* Parse text for key k and store it in cfg (HW_FIFO_ALL: in *depth). On error
 * writes the reason, without the key name, to why. */
static int key_store(const hw_key_t *k, const char *text, rtl_config_t *cfg, int *depth, char *why, size_t n)
{
    char *p = (char *)cfg + k->off;
    char st[48], range[96];
    show(text, st);
    key_range(k, range, sizeof range);
    switch (k->type) {
    case HW_INT:
    case HW_U8:
    case HW_U64:
    case HW_POW2:
    case HW_FIFO:
    case HW_FIFO_ALL: {
        long v;
        int rc = parse_long(text, LONG_MIN, LONG_MAX, &v);
        if (rc == PL_ERR_USAGE) {
            snprintf(why, n, "'%s' is not an integer", st);
            return PL_ERR_PARSE;
        }
        if (rc != PL_OK || v < k->min || v > k->max) {
            snprintf(why, n, "value %s out of range (%s)", st, range);
            return PL_ERR_RANGE;
        }
        if (k->type == HW_POW2 && (v & (v - 1)) != 0) {
            snprintf(why, n, "value %s is not one of %s", st, range);
            return PL_ERR_RANGE;
        }
        if (k->type == HW_U8) {
            *(uint8_t *)p = (uint8_t)v;
        } else if (k->type == HW_U64) {
            uint64_t u = (uint64_t)v;
            memcpy(p, &u, sizeof u);
        } else if (k->type == HW_FIFO_ALL) {
            *depth = (int)v;
        } else {
            int i = (int)v;
            memcpy(p, &i, sizeof i);
        }
        return PL_OK;
    }
    case HW_DOUBLE: {
        double v;
        int rc = parse_double(text, &v);
        if (rc == PL_ERR_USAGE) {
            snprintf(why, n, "'%s' is not a number", st);
            return PL_ERR_PARSE;
        }
        if (rc != PL_OK || !(v > (double)k->min && v <= (double)k->max) || v < key_floor(k)) {
            snprintf(why, n, "value %s out of range (%s)", st, range);
            return PL_ERR_RANGE;
        }
        memcpy(p, &v, sizeof v);
        return PL_OK;
    }
    default: { /* the enum keys */
        const char *const *names = enum_names(k);
        for (int i = 0; names[i]; i++) {
            if (strcmp(text, names[i]) == 0) {
                enum_set(k, p, i);
                return PL_OK;
            }
        }
        snprintf(why, n, "'%s' is not one of %s", st, range);
        return PL_ERR_PARSE;
    }
    }
    snprintf(why, n, "internal: bad key type");
    return PL_ERR_PARSE;
}

/* ------------------------------------------------------------ sources */

/* One source (a file, an assignment, a list of assignments) applied to a work
 * copy that is committed to the caller only when the whole source is good. */
typedef struct hw_src {
    rtl_config_t cfg;
    const char *name;     /* for diagnostics */
    int line;             /* current 1-based line, 0 outside files */
    bool no_dups;         /* a file: refuse a key given twice */
    int set_at[HW_NKEYS]; /* line (or 1 when no lines) where each key was set; 0 = not set */
    int depth;            /* fifo.depth, applied by src_end; 0 = not given */
    pl_diag_t *d;
    int err, err_line;    /* the first error */
    const char *buf;      /* reader: buf[pos..len) is still to read */
    size_t len, pos;
} hw_src_t;

static void src_begin(hw_src_t *s, const rtl_config_t *c, const char *name, bool no_dups, pl_diag_t *d)
{
    memset(s, 0, sizeof *s);
    memcpy(&s->cfg, c, sizeof s->cfg);
    s->name = name;
    s->no_dups = no_dups;
    s->d = d;
}

static int src_fail(hw_src_t *s, int err, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static int src_fail(hw_src_t *s, int err, const char *fmt, ...)
{
    if (s->err)
        return s->err;
    char msg[sizeof s->d->msg];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    s->err = err;
    s->err_line = s->line;
    return pl_diag_set(s->d, err, s->name, s->line, "%s", msg);
}

static int src_apply(hw_src_t *s, const char *section, const char *name, const char *value)
{
    int i = find_key(section, name);
    if (i < 0) {
        char msg[200];
        unknown_key_msg(section, name, msg, sizeof msg);
        return src_fail(s, PL_ERR_PARSE, "%s", msg);
    }
    const hw_key_t *k = &hw_keys[i];
    char full[64];
    key_name(k, full, sizeof full);
    if (s->no_dups && s->set_at[i])
        return src_fail(s, PL_ERR_PARSE, "duplicate key '%s' (first set on line %d)", full, s->set_at[i]);
    char why[200];
    int rc = key_store(k, value, &s->cfg, &s->depth, why, sizeof why);
    if (rc != PL_OK)
        return src_fail(s, rc, "%s: %s", full, why);
    s->set_at[i] = s->line > 0 ? s->line : 1;
    return PL_OK;
}

/* fifo.depth reaches every FIFO the source did not set by name; then commit. */
static int src_end(hw_src_t *s, rtl_config_t *c)
{
    if (s->err)
        return s->err;
    for (size_t i = 0; i < HW_NKEYS && s->depth > 0; i++)
        if (hw_keys[i].type == HW_FIFO && !s->set_at[i])
            memcpy((char *)&s->cfg + hw_keys[i].off, &s->depth, sizeof s->depth);
    memcpy(c, &s->cfg, sizeof *c);
    return PL_OK;
}

/* ------------------------------------------------------------ INI files */

/* inih reader: one line per call, so inih's line numbers are ours. Leading
 * whitespace is dropped (so inih never sees a continuation line) and section
 * headers are checked here, so an empty unknown section is refused too. */
static char *src_read(char *str, int num, void *stream)
{
    hw_src_t *s = stream;
    if (s->err || s->pos >= s->len || num < 3)
        return NULL;
    const char *p = s->buf + s->pos;
    size_t rest = s->len - s->pos;
    const char *nl = memchr(p, '\n', rest);
    size_t n = nl ? (size_t)(nl - p) : rest;
    s->pos += nl ? n + 1 : n;
    s->line++;
    if (s->line == 1 && n >= 3 && memcmp(p, "\xEF\xBB\xBF", 3) == 0) { /* UTF-8 BOM */
        p += 3;
        n -= 3;
    }
    if (memchr(p, '\0', n)) {
        src_fail(s, PL_ERR_PARSE, "NUL byte in the line");
        return NULL;
    }
    while (n > 0 && isspace((unsigned char)*p)) {
        p++;
        n--;
    }
    if (n > (size_t)num - 2) { /* room for '\n' and '\0' */
        src_fail(s, PL_ERR_PARSE, "line longer than %d characters", num - 2);
        return NULL;
    }
    if (n > 0 && p[0] == '[') {
        const char *close = memchr(p, ']', n);
        if (close) {
            const char *a = p + 1, *b = close;
            while (a < b && isspace((unsigned char)*a))
                a++;
            while (b > a && isspace((unsigned char)b[-1]))
                b--;
            if (a == b || !section_known(a, (size_t)(b - a))) { /* "[]" is not the top level */
                char name[48], raw[64];
                size_t m = (size_t)(b - a) < sizeof raw - 1 ? (size_t)(b - a) : sizeof raw - 1;
                memcpy(raw, a, m);
                raw[m] = 0;
                show(raw, name);
                src_fail(s, PL_ERR_PARSE, "unknown section [%s]", name);
                return NULL;
            }
            const char *t = close + 1, *end = p + n;
            while (t < end && isspace((unsigned char)*t))
                t++;
            if (t < end && *t != ';' && *t != '#') {
                src_fail(s, PL_ERR_PARSE, "text after the section header");
                return NULL;
            }
        }
    }
    memcpy(str, p, n);
    str[n] = '\n';
    str[n + 1] = '\0';
    return str;
}

static int src_pair(void *user, const char *section, const char *name, const char *value)
{
    hw_src_t *s = user;
    if (s->err)
        return 0;
    if (!name) /* a section start, if inih was built to report them: the reader checked it */
        return 1;
    if (!value) /* only with ini_allow_no_value */
        return src_fail(s, PL_ERR_PARSE, "malformed line (expected [section] or key = value)"), 0;
    char sec[64];
    size_t m = 0;
    while (isspace((unsigned char)*section))
        section++;
    while (section[m] && m < sizeof sec - 1) {
        sec[m] = section[m];
        m++;
    }
    while (m > 0 && isspace((unsigned char)sec[m - 1]))
        m--;
    sec[m] = 0;
    if (!section_known(sec, m)) { /* the reader checks headers; kept for safety */
        char ss[48];
        show(sec, ss);
        return src_fail(s, PL_ERR_PARSE, "unknown section [%s]", ss), 0;
    }
    return src_apply(s, sec, name, value) == PL_OK;
}

int hwcfg_load_buffer(rtl_config_t *c, const char *buf, size_t len, const char *name, pl_diag_t *d)
{
    if (!name)
        name = "<buffer>";
    if (!c || (!buf && len))
        return pl_diag_set(d, PL_ERR_USAGE, name, 0, "no configuration or no buffer");
    if (len > HWCFG_MAX_FILE_BYTES)
        return pl_diag_set(d, PL_ERR_NOMEM, name, 0, "larger than the limit of %u bytes", HWCFG_MAX_FILE_BYTES);
    hw_src_t s;
    src_begin(&s, c, name, true, d);
    s.buf = buf;
    s.len = len;
    int rc = ini_parse_stream(src_read, &s, src_pair, &s);
    if (rc > 0 && (!s.err || rc < s.err_line)) {
        /* inih found a line it cannot parse before any error of ours. */
        s.err = 0;
        s.line = rc;
        src_fail(&s, PL_ERR_PARSE, "malformed line (expected [section] or key = value)");
    } else if (rc < 0 && !s.err) {
        src_fail(&s, PL_ERR_NOMEM, "out of memory in the INI parser");
    }
    return src_end(&s, c);
}

int hwcfg_load_file(rtl_config_t *c, const char *path, pl_diag_t *d)
{
    if (!path || !*path)
        return pl_diag_set(d, PL_ERR_IO, path, 0, "cannot open: empty file name");
    char *buf;
    size_t len;
    int rc = pl_read_file(path, HWCFG_MAX_FILE_BYTES, &buf, &len, d);
    if (rc)
        return rc;
    rc = hwcfg_load_buffer(c, buf, len, path, d);
    free(buf);
    return rc;
}

/* ------------------------------------------------------------ --hw-set */

static int src_assign(hw_src_t *s, const char *a)
{
    const char *eq = strchr(a, '=');
    char sa[48];
    show(a, sa);
    if (!eq || eq == a)
        return src_fail(s, PL_ERR_USAGE, "'%s' is not KEY=VALUE", sa);
    char key[64];
    size_t n = (size_t)(eq - a);
    if (n >= sizeof key)
        n = sizeof key - 1; /* too long for any key: stays unknown */
    memcpy(key, a, n);
    key[n] = 0;
    char *dot = strchr(key, '.');
    if (!dot)
        return src_apply(s, "", key, eq + 1);
    *dot = 0;
    return src_apply(s, key, dot + 1, eq + 1);
}

int hwcfg_set(rtl_config_t *c, const char *assignment, pl_diag_t *d)
{
    return hwcfg_set_list(c, 1, &assignment, d);
}

int hwcfg_set_list(rtl_config_t *c, int n, const char *const *assignments, pl_diag_t *d)
{
    if (!c || n < 0 || (n > 0 && !assignments))
        return pl_diag_set(d, PL_ERR_USAGE, "--hw-set", 0, "no configuration or no assignments");
    hw_src_t s;
    src_begin(&s, c, "--hw-set", false, d);
    for (int i = 0; i < n && !s.err; i++) {
        if (!assignments[i])
            src_fail(&s, PL_ERR_USAGE, "missing KEY=VALUE");
        else
            src_assign(&s, assignments[i]);
    }
    return src_end(&s, c);
}

/* ------------------------------------------------------------ checks */

int hwcfg_check(const rtl_config_t *c, pl_diag_t *d)
{
    if (!c)
        return pl_diag_set(d, PL_ERR_USAGE, NULL, 0, "no configuration");
    /* Each key: its value, printed and read back through the same checks. */
    rtl_config_t scratch;
    memcpy(&scratch, c, sizeof scratch);
    for (size_t i = 0; i < HW_NKEYS; i++) {
        const hw_key_t *k = &hw_keys[i];
        if (k->type == HW_FIFO_ALL)
            continue;
        char text[64], why[200], full[64];
        int depth = 0;
        key_value(c, k, text, sizeof text);
        int rc = key_store(k, text, &scratch, &depth, why, sizeof why);
        if (rc != PL_OK) {
            key_name(k, full, sizeof full);
            return pl_diag_set(d, rc, NULL, 0, "%s: %s", full, why);
        }
    }
    /* Parts of the formats that are fixed by the design, not keys. */
    if (c->xy.is_signed != 1 || c->w.is_signed != 1 || c->z.int_bits != 0 || c->z.is_signed != 0 ||
        c->a.int_bits != 1 || c->a.is_signed != 0)
        return pl_diag_set(d, PL_ERR_RANGE, NULL, 0,
                           "formats: xy and w must be signed, z unsigned with 0 integer bits, "
                           "a unsigned with 1 integer bit");
    for (size_t i = 0; i < sizeof hw_rules / sizeof hw_rules[0]; i++) {
        const hw_rule_t *r = &hw_rules[i];
        int v = r->lhs(c);
        if (v > r->limit)
            return pl_diag_set(d, PL_ERR_RANGE, NULL, 0, "%s = %d exceeds %d (%s)", r->what, v, r->limit, r->why);
    }
    /* SU compares against the tolerance in xy units (rtl_model/su.c): one that
     * rounds to 0 there would split every piece to su.max_depth. */
    if (llround(ldexp(c->su_flatness_px, c->xy.frac_bits)) < 1)
        return pl_diag_set(d, PL_ERR_RANGE, NULL, 0,
                           "su.flatness_px = %g rounds to 0 in the xy format (fmt.xy_frac_bits = %d, steps of "
                           "2^-%d px): give at least %g px or more fraction bits",
                           c->su_flatness_px, c->xy.frac_bits, c->xy.frac_bits, ldexp(1.0, -(int)c->xy.frac_bits));
    return PL_OK;
}

/* ------------------------------------------------------------ printers */

void hwcfg_print(FILE *f, const rtl_config_t *c)
{
    rtl_config_t def;
    rtl_config_default(&def);
    fputs("# patchline hardware description (hwcfg). Rules across keys:\n", f);
    for (size_t i = 0; i < sizeof hw_rules / sizeof hw_rules[0]; i++)
        fprintf(f, "#   %s <= %d\n", hw_rules[i].what, hw_rules[i].limit);
    const char *section = "";
    for (size_t i = 0; i < HW_NKEYS; i++) {
        const hw_key_t *k = &hw_keys[i];
        if (strcmp(k->section, section) != 0) {
            fprintf(f, "\n[%s]\n", k->section);
            section = k->section;
        }
        char dv[64], range[96], v[64];
        key_value(&def, k, dv, sizeof dv);
        key_range(k, range, sizeof range);
        key_value(c, k, v, sizeof v);
        fprintf(f, "# %s (default %s, range %s)\n%s = %s\n", k->comment, dv, range, k->name, v);
    }
}

/* Markdown text with '|' escaped, for a table cell. */
static void md_cell(FILE *f, const char *s)
{
    for (; *s; s++) {
        if (*s == '|')
            fputc('\\', f);
        fputc(*s, f);
    }
}

void hwcfg_write_markdown(FILE *f)
{
    rtl_config_t def;
    rtl_config_default(&def);
    fputs("| key | default | range | meaning |\n|---|---|---|---|\n", f);
    for (size_t i = 0; i < HW_NKEYS; i++) {
        const hw_key_t *k = &hw_keys[i];
        char full[64], dv[64], range[96];
        key_name(k, full, sizeof full);
        key_value(&def, k, dv, sizeof dv);
        key_range(k, range, sizeof range);
        fprintf(f, "| `%s` | %s | ", full, dv);
        md_cell(f, range);
        fputs(" | ", f);
        md_cell(f, k->comment);
        fputs(" |\n", f);
    }
    fputs("\nChecked after all sources are applied:\n\n", f);
    for (size_t i = 0; i < sizeof hw_rules / sizeof hw_rules[0]; i++)
        fprintf(f, "- `%s` <= %d: %s\n", hw_rules[i].what, hw_rules[i].limit, hw_rules[i].why);
}
