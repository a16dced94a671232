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

void rtl_config_default(rtl_config_t *c)
{
    /* Zero first so padding is deterministic and two defaulted configs compare
     * equal with memcmp. */
    memset(c, 0, sizeof *c);
    c->width = 512;
    c->height = 512;
    c->clock_hz = 100000000u;

    c->xy = (fx_fmt_t){.int_bits = 15, .frac_bits = 8, .is_signed = 1};
    c->z = (fx_fmt_t){.int_bits = 0, .frac_bits = 24, .is_signed = 0};  /* fmt.z_bits */
    c->w = (fx_fmt_t){.int_bits = 3, .frac_bits = 20, .is_signed = 1};
    c->a = (fx_fmt_t){.int_bits = 1, .frac_bits = 12, .is_signed = 0};  /* fmt.attr_bits */
    c->overflow = FX_SATURATE;

    c->ps_buffer = 64;
    c->ps_memory_slots = 16384;

    c->su_adders = 16;
    c->su_stack_depth = 16;
    c->su_max_depth = 24;
    c->su_rounding = FX_HALF_EVEN;
    c->su_flatness_px = 0.5;
    c->su_shade_cycles = 4;
    c->su_cull_backfaces = 0;
    c->su_projection = RTL_PROJ_EXACT;
    c->su_split_form = RTL_SPLIT_PAPER;
    c->su_multipliers = 32;
    c->su_div_cycles = 1;
    c->h = (fx_fmt_t){.int_bits = 1, .frac_bits = 23, .is_signed = 0}; /* fmt.h_bits = 24 */

    c->sg_max_active = 1024;
    c->sg_setup_cycles = 2;
    c->sg_frac_bits = 16;

    c->zb_pixels_per_clock = 1;
    c->zb_setup_cycles = 2;
    c->colour[0] = 255;
    c->colour[1] = 219;
    c->colour[2] = 158;
    c->zb_aa_samples = 1; /* anti-aliasing off (aa.h) */
    c->zb_aa_resolve_per_clock = 4;
    c->zb_visibility = 0;
    c->zb_alpha = 0;
    c->zb_span_buffer = 1024;
    c->zb_sort_cycles = 1;
    c->zb_test_cycles = 2;
    c->zb_merge_depth = 512;

    c->mem_bus_bytes = 8;
    c->mem_latency = 20;
    c->mem_burst = 8;

    c->fifo_ps_su = 4;
    c->fifo_su_ps = 4;
    c->fifo_su_sg = 4;
    c->fifo_sg_zb = 4;

    c->link_speed = RTL_LINK_NONE;
    c->link_efficiency = 0.8;
    c->link_format = RTL_LINK_RGB565;
    c->link_buffer_bytes = 4096;

    c->shade_model = 0; /* Gouraud */
    c->shade_normal_bits = 14;
    c->shade_rsqrt_bits = 8;
    c->shade_log_bits = 8;
    c->shade_exp_bits = 8;
    c->shade_phong_cycles = 2;
    c->shade_blinn_cycles = 4;
    c->shade_sg_cycles = 1;

    c->sim_su = 0;
    c->sim_skip = 1;
    c->sim_cycle_cap = UINT64_C(1) << 36;
}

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
