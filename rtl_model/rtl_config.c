/* rtl_config.c - the default design configuration (the values listed in rtl.h
 * and docs/architecture.md), and each block's part of it (rtl_X_cfg: the
 * fields the block reads, under their rtl_config_t names). Pure: no host I/O,
 * no allocation. */
#include <string.h>

#include "rtl.h"
#include "lo.h"
#include "ps.h"
#include "sg.h"
#include "su.h"
#include "zb.h"

/* The default design; every field not named here is 0. Each default is a
 * byte copy of this one object, so two defaulted configs compare equal with
 * memcmp, padding included. */
static const rtl_config_t rtl__default = {
    .width = 512,
    .height = 512,
    .clock_hz = 100000000u,

    .xy = {.int_bits = 15, .frac_bits = 8, .is_signed = 1},
    .z = {.int_bits = 0, .frac_bits = 24, .is_signed = 0}, /* fmt.z_bits */
    .w = {.int_bits = 3, .frac_bits = 20, .is_signed = 1},
    .a = {.int_bits = 1, .frac_bits = 12, .is_signed = 0}, /* fmt.attr_bits */
    .overflow = FX_SATURATE,

    .ps_buffer = 64,
    .ps_memory_slots = 16384,

    .su_adders = 16,
    .su_stack_depth = 16,
    .su_max_depth = 24,
    .su_rounding = FX_HALF_EVEN,
    .su_flatness_px = 0.5,
    .su_shade_cycles = 4,
    .su_cull_backfaces = 0,
    .su_projection = RTL_PROJ_EXACT,
    .su_split_form = RTL_SPLIT_PAPER,
    .su_multipliers = 32,
    .su_div_cycles = 1,
    .h = {.int_bits = 1, .frac_bits = 23, .is_signed = 0}, /* fmt.h_bits = 24 */

    .sg_max_active = 1024,
    .sg_setup_cycles = 2,
    .sg_frac_bits = 16,

    .zb_pixels_per_clock = 1,
    .zb_setup_cycles = 2,
    .colour = {255, 219, 158},
    .zb_aa_samples = 1, /* anti-aliasing off (aa.h) */
    .zb_aa_resolve_per_clock = 4,
    .zb_visibility = 0,
    .zb_alpha = 0,
    .zb_span_buffer = 1024,
    .zb_sort_cycles = 1,
    .zb_test_cycles = 2,
    .zb_merge_depth = 512,

    .mem_bus_bytes = 8,
    .mem_latency = 20,
    .mem_burst = 8,

    .fifo_ps_su = 4,
    .fifo_su_ps = 4,
    .fifo_su_sg = 4,
    .fifo_sg_zb = 4,

    .link_speed = RTL_LINK_NONE,
    .link_efficiency = 0.8,
    .link_format = RTL_LINK_RGB565,
    .link_buffer_bytes = 4096,

    .shade_model = 0, /* Gouraud */
    .shade_normal_bits = 14,
    .shade_rsqrt_bits = 8,
    .shade_log_bits = 8,
    .shade_exp_bits = 8,
    .shade_phong_cycles = 2,
    .shade_blinn_cycles = 4,
    .shade_sg_cycles = 1,

    .sim_su = 0,
    .sim_skip = 1,
    .sim_cycle_cap = UINT64_C(1) << 36,
};

void rtl_config_default(rtl_config_t *c) { memcpy(c, &rtl__default, sizeof *c); }

/* ---- each block's part of the configuration (the same field names) ----
 * Each starts from zeros (deterministic padding) and copies its fields. */
#define RTL__TAKE(f) (s.f = c->f)

su_cfg_t rtl_su_cfg(const rtl_config_t *c)
{
    su_cfg_t s;
    memset(&s, 0, sizeof s);
    RTL__TAKE(width), RTL__TAKE(height), RTL__TAKE(xy), RTL__TAKE(z), RTL__TAKE(w), RTL__TAKE(a),
    RTL__TAKE(h), RTL__TAKE(overflow), RTL__TAKE(su_adders), RTL__TAKE(su_stack_depth),
    RTL__TAKE(su_max_depth), RTL__TAKE(su_rounding), RTL__TAKE(su_flatness_px), RTL__TAKE(su_shade_cycles),
    RTL__TAKE(su_cull_backfaces), RTL__TAKE(su_projection), RTL__TAKE(su_split_form),
    RTL__TAKE(su_multipliers), RTL__TAKE(su_div_cycles), RTL__TAKE(shade_model), RTL__TAKE(shade_normal_bits);
    return s;
}

ps_cfg_t rtl_ps_cfg(const rtl_config_t *c)
{
    ps_cfg_t s;
    memset(&s, 0, sizeof s);
    RTL__TAKE(height), RTL__TAKE(xy), RTL__TAKE(h), RTL__TAKE(ps_buffer), RTL__TAKE(su_projection);
    return s;
}

sg_cfg_t rtl_sg_cfg(const rtl_config_t *c)
{
    sg_cfg_t s;
    memset(&s, 0, sizeof s);
    RTL__TAKE(width), RTL__TAKE(height), RTL__TAKE(xy), RTL__TAKE(z), RTL__TAKE(a), RTL__TAKE(sg_max_active),
    RTL__TAKE(sg_setup_cycles), RTL__TAKE(sg_frac_bits), RTL__TAKE(shade_model), RTL__TAKE(shade_normal_bits),
    RTL__TAKE(shade_sg_cycles);
    return s;
}

zb_cfg_t rtl_zb_cfg(const rtl_config_t *c)
{
    zb_cfg_t s;
    memset(&s, 0, sizeof s);
    RTL__TAKE(width), RTL__TAKE(height), RTL__TAKE(xy), RTL__TAKE(z), RTL__TAKE(a), RTL__TAKE(sg_frac_bits),
    RTL__TAKE(zb_pixels_per_clock), RTL__TAKE(zb_setup_cycles), RTL__TAKE(zb_aa_samples),
    RTL__TAKE(zb_aa_resolve_per_clock), RTL__TAKE(zb_visibility), RTL__TAKE(zb_alpha),
    RTL__TAKE(zb_span_buffer), RTL__TAKE(zb_sort_cycles), RTL__TAKE(zb_test_cycles),
    RTL__TAKE(zb_merge_depth), RTL__TAKE(shade_model);
    memcpy(s.colour, c->colour, sizeof s.colour);
    return s;
}

lo_cfg_t rtl_lo_cfg(const rtl_config_t *c)
{
    lo_cfg_t s;
    memset(&s, 0, sizeof s);
    RTL__TAKE(width), RTL__TAKE(height), RTL__TAKE(z);
    return s;
}
#undef RTL__TAKE
