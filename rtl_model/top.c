/* top.c - the pipeline's storage, creation, run loop and lockstep check
 * (top.h). The storage is one zeroed allocation carved into the arrays
 * rtl_storage_sizes lists. */
#include "top.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* A pipeline made by rtl_pipe_create: the pipe first, so that the pointer
 * handed out is also the object's. */
typedef struct rtl_top {
    rtl_pipe_t pipe;
    rtl_storage_t s;
    unsigned char *arena;   /* every array of s but the host's slots and framebuffer */
    struct rtl_top *shadow; /* lockstep: the pipeline that ticks every cycle */
    unsigned char *own;     /* the shadow's copy of the slots and its framebuffer */
} rtl_top_t;

int64_t rtl_patch_slots(const rtl_config_t *cfg, int64_t n_host)
{
    int64_t n = (int64_t)cfg->ps_buffer + n_host + (int64_t)cfg->ps_memory_slots;
    return n_host < 0 || n > INT32_MAX ? -1 : n;
}

#define RTL__ALIGN 16u
static uint64_t rtl__round(uint64_t b) { return (b + RTL__ALIGN - 1u) & ~(uint64_t)(RTL__ALIGN - 1u); }

int rtl_storage_sizes(const rtl_config_t *cfg, int32_t n_host, rtl_sizes_t *z)
{
    memset(z, 0, sizeof *z);
    int64_t ns = rtl_patch_slots(cfg, n_host);
    if (ns < 0)
        return -1;
    size_t n = (size_t)aa_n(cfg), w = (size_t)cfg->width, h = (size_t)cfg->height;
    uint64_t b = 0;
    for (int f = 0; f < RTL_NFIFOS; f++) {
        z->fifo_bytes[f] = rtl_fifo_entry_size(f) * (size_t)rtl_fifo_depth(cfg, f);
        b += rtl__round(z->fifo_bytes[f]);
    }
    z->n_slots = (int32_t)ns;
    z->lines = h * n;
    z->sg_entries = (size_t)cfg->sg_max_active;
    z->line_px = w;
    aa_buffer_sizes(cfg, &z->aa_samples, &z->aa_pixels);
    z->aa_tap = n > 1 ? w * h : 0;
    z->vis_spans = cfg->zb_visibility != ZB_VIS_ZBUFFER ? (size_t)cfg->zb_span_buffer : 0;
    z->vis_px = cfg->zb_visibility != ZB_VIS_ZBUFFER ? w : 0;
    b += rtl__round((uint64_t)ns * sizeof(int32_t));                     /* links */
    b += 2 * rtl__round(z->lines * sizeof(uint32_t));                    /* heads, bucket_n */
    b += rtl__round(z->sg_entries * sizeof(sg_entry_t));                 /* the active-quad table */
    b += 2 * (rtl__round(w * sizeof(uint32_t)) + rtl__round(w * 3) + rtl__round(w)); /* ZB's two lines */
    if (n > 1) {
        const aa_buf_t *ab = NULL;
        b += rtl__round(z->aa_samples * sizeof *ab->sdepth) + rtl__round(z->aa_samples * 3) +
             rtl__round(z->aa_samples);
        b += rtl__round(z->aa_pixels * 3 * sizeof *ab->acc) + rtl__round(z->aa_pixels * sizeof *ab->cnt) +
             rtl__round(z->aa_pixels * sizeof *ab->zmin) + rtl__round(z->aa_tap * sizeof *ab->tap_cnt);
    }
    if (z->vis_spans) {
        const zb_vis_store_t *vs = NULL;
        b += rtl__round(z->vis_spans * sizeof *vs->spans) + 2 * rtl__round(z->vis_spans * sizeof *vs->order);
        b += rtl__round(z->vis_px + 1) + rtl__round(z->vis_px * 3);
    }
    z->bytes = b;
    return 0;
}

/* The next n bytes of the arena (aligned as rtl_storage_sizes counted). */
static void *rtl__carve(unsigned char **at, uint64_t n)
{
    void *p = *at;
    *at += rtl__round(n);
    return p;
}

static void rtl__top_free(rtl_top_t *t)
{
    while (t) { /* the pipeline, then its shadow (lockstep) */
        rtl_top_t *next = t->shadow;
        free(t->arena);
        free(t->own);
        free(t);
        t = next;
    }
}

/* One pipeline for cfg and f (its slots and framebuffer as given). */
static int rtl__top_make(const rtl_config_t *cfg, const rtl_frame_t *f, rtl_top_t **out)
{
    *out = NULL;
    rtl_sizes_t z;
    if (aa_check(cfg) || rtl_storage_sizes(cfg, f->n_host, &z))
        return RTL_E_CONFIG;
    if ((uint64_t)(size_t)z.bytes != z.bytes) /* more than the address space */
        return RTL_E_NOMEM;
    rtl_top_t *t = calloc(1, sizeof *t);
    if (!t)
        return RTL_E_NOMEM;
    t->arena = calloc(1, z.bytes > 0 ? (size_t)z.bytes : 1);
    if (!t->arena) {
        free(t);
        return RTL_E_NOMEM;
    }
    unsigned char *at = t->arena;
    rtl_storage_t *s = &t->s;
    for (int k = 0; k < RTL_NFIFOS; k++)
        s->fifo_buf[k] = rtl__carve(&at, z.fifo_bytes[k]);
    s->slots = f->slots;
    s->slots_narrow = f->slots_narrow;
    s->n_slots = z.n_slots;
    s->links = rtl__carve(&at, (uint64_t)z.n_slots * sizeof *s->links);
    s->heads = rtl__carve(&at, z.lines * sizeof *s->heads);
    s->bucket_n = rtl__carve(&at, z.lines * sizeof *s->bucket_n);
    s->sg_table = rtl__carve(&at, z.sg_entries * sizeof *s->sg_table);
    for (int b = 0; b < 2; b++) {
        s->lines[b].depth = rtl__carve(&at, z.line_px * sizeof(uint32_t));
        s->lines[b].rgb = rtl__carve(&at, z.line_px * 3);
        s->lines[b].cov = rtl__carve(&at, z.line_px);
    }
    if (aa_n(cfg) > 1) {
        s->aa.sdepth = rtl__carve(&at, z.aa_samples * sizeof *s->aa.sdepth);
        s->aa.srgb = rtl__carve(&at, z.aa_samples * 3);
        s->aa.scov = rtl__carve(&at, z.aa_samples);
        s->aa.acc = rtl__carve(&at, z.aa_pixels * 3 * sizeof *s->aa.acc);
        s->aa.cnt = rtl__carve(&at, z.aa_pixels * sizeof *s->aa.cnt);
        s->aa.zmin = rtl__carve(&at, z.aa_pixels * sizeof *s->aa.zmin);
        s->aa.tap_cnt = rtl__carve(&at, z.aa_tap * sizeof *s->aa.tap_cnt);
    }
    if (z.vis_spans) {
        s->zb_vis.spans = rtl__carve(&at, z.vis_spans * sizeof *s->zb_vis.spans);
        s->zb_vis.order = rtl__carve(&at, z.vis_spans * sizeof *s->zb_vis.order);
        s->zb_vis.tmp = rtl__carve(&at, z.vis_spans * sizeof *s->zb_vis.tmp);
        s->zb_vis.mark = rtl__carve(&at, z.vis_px + 1);
        s->zb_vis.under = rtl__carve(&at, z.vis_px * 3);
    }
    s->fb_rgb = f->fb_rgb;
    s->tap_depth = f->tap_depth;
    s->tap_cov = f->tap_cov;
    if (!s->slots || rtl_pipe_init(&t->pipe, cfg, s, f->n_host, &f->su)) {
        rtl__top_free(t);
        return RTL_E_CONFIG;
    }
    zbs_load(&t->pipe.zb.sh, &f->zbs);
    t->pipe.skip = cfg->sim_skip != RTL_SKIP_OFF;
    *out = t;
    return RTL_OK;
}

int rtl_pipe_create(const rtl_config_t *cfg, const rtl_frame_t *f, rtl_pipe_t **out)
{
    *out = NULL;
    rtl_top_t *t;
    int rc = rtl__top_make(cfg, f, &t);
    if (rc)
        return rc;
    if (cfg->sim_skip == RTL_SKIP_LOCKSTEP) {
        /* The shadow: its own patch memory (PS writes returned pieces into
         * it) holding the same patches, and its own framebuffer. */
        size_t slot_bytes = (size_t)t->s.n_slots * rtl_slot_stride(f->slots_narrow);
        size_t npx = (size_t)cfg->width * (size_t)cfg->height;
        size_t own = slot_bytes + npx * 3 + (f->tap_depth ? npx * sizeof(uint32_t) : 0) + (f->tap_cov ? npx : 0);
        unsigned char *o = malloc(own > 0 ? own : 1);
        if (!o) {
            rtl__top_free(t);
            return RTL_E_NOMEM;
        }
        memcpy(o, f->slots, slot_bytes);
        rtl_frame_t g = *f;
        g.slots = o;
        g.fb_rgb = o + slot_bytes;
        g.tap_depth = f->tap_depth ? (uint32_t *)(void *)(o + slot_bytes + npx * 3) : NULL;
        g.tap_cov = f->tap_cov ? o + slot_bytes + npx * 3 + (f->tap_depth ? npx * sizeof(uint32_t) : 0) : NULL;
        rtl_config_t sc = *cfg;
        sc.sim_skip = RTL_SKIP_OFF;
        if ((rc = rtl__top_make(&sc, &g, &t->shadow))) {
            free(o);
            rtl__top_free(t);
            return rc;
        }
        t->shadow->own = o;
    }
    *out = &t->pipe;
    return RTL_OK;
}

void rtl_pipe_destroy(rtl_pipe_t *p) { rtl__top_free((rtl_top_t *)(void *)p); }

const uint16_t *rtl_pipe_aa_tap(const rtl_pipe_t *p)
{
    return aa_n(&p->cfg) > 1 ? ((const rtl_top_t *)(const void *)p)->s.aa.tap_cnt : NULL;
}

/* ---- lockstep ---- */

#define RTL__DIFF(cond, ...)                                                                                 \
    do {                                                                                                     \
        if (cond) {                                                                                          \
            if (why && n)                                                                                    \
                snprintf(why, n, __VA_ARGS__);                                                               \
            return 1;                                                                                        \
        }                                                                                                    \
    } while (0)

/* 0 when the skipping pipeline a and the ticking one b agree on every counter,
 * every FIFO's state and every block's phase and line; else 1 and why. */
static int rtl__compare(const rtl_pipe_t *a, const rtl_pipe_t *b, char *why, size_t n)
{
    unsigned long long cyc = (unsigned long long)a->cycle;
    RTL__DIFF(a->cycle != b->cycle, "cycle %llu against %llu", cyc, (unsigned long long)b->cycle);
    rtl_report_t ra, rb;
    rtl_pipe_report(a, &ra);
    rtl_pipe_report(b, &rb);
    for (int u = 0; u < RTL_NUNITS; u++)
        RTL__DIFF(memcmp(&ra.unit[u], &rb.unit[u], sizeof ra.unit[u]),
                  "cycle %llu: %s's cycle states (busy %llu stall_in %llu stall_out %llu idle %llu against %llu %llu "
                  "%llu %llu)",
                  cyc, rtl_unit_names[u], (unsigned long long)ra.unit[u].busy, (unsigned long long)ra.unit[u].stall_in,
                  (unsigned long long)ra.unit[u].stall_out, (unsigned long long)ra.unit[u].idle,
                  (unsigned long long)rb.unit[u].busy, (unsigned long long)rb.unit[u].stall_in,
                  (unsigned long long)rb.unit[u].stall_out, (unsigned long long)rb.unit[u].idle);
    for (int f = 0; f < RTL_NFIFOS; f++) {
        const fifo_t *fa = &a->fifo[f], *fb = &b->fifo[f];
        RTL__DIFF(fa->count != fb->count || fa->head != fb->head || fa->pushes != fb->pushes || fa->pops != fb->pops,
                  "cycle %llu: FIFO %s (count %u head %u pushes %llu pops %llu against %u %u %llu %llu)", cyc,
                  rtl_fifo_names[f], fa->count, fa->head, (unsigned long long)fa->pushes,
                  (unsigned long long)fa->pops, fb->count, fb->head, (unsigned long long)fb->pushes,
                  (unsigned long long)fb->pops);
    }
    RTL__DIFF(a->ps.phase != b->ps.phase, "cycle %llu: PS phase %d against %d", cyc, (int)a->ps.phase, (int)b->ps.phase);
    RTL__DIFF(a->su.phase != b->su.phase, "cycle %llu: SU phase %d against %d", cyc, (int)a->su.phase, (int)b->su.phase);
    RTL__DIFF(a->sg.phase != b->sg.phase, "cycle %llu: SG phase %d against %d", cyc, (int)a->sg.phase, (int)b->sg.phase);
    RTL__DIFF(a->zb.phase != b->zb.phase, "cycle %llu: ZB phase %d against %d", cyc, (int)a->zb.phase, (int)b->zb.phase);
    RTL__DIFF(a->lo.active != b->lo.active, "cycle %llu: LO active %d against %d", cyc, a->lo.active, b->lo.active);
    for (int u = 0; u < RTL_NUNITS; u++)
        RTL__DIFF(rtl_unit_line(a, u) != rtl_unit_line(b, u), "cycle %llu: %s's line %d against %d", cyc,
                  rtl_unit_names[u], (int)rtl_unit_line(a, u), (int)rtl_unit_line(b, u));
    static const struct {
        const char *name;
        size_t off, len;
    } parts[] = {
        {"PS's counters", offsetof(rtl_report_t, ps), sizeof(ps_stats_t)},
        {"SU's counters", offsetof(rtl_report_t, su), sizeof(su_stats_t)},
        {"SG's counters", offsetof(rtl_report_t, sg), sizeof(sg_stats_t)},
        {"ZB's counters", offsetof(rtl_report_t, zb), sizeof(zb_stats_t)},
        {"LO's counters", offsetof(rtl_report_t, lo), sizeof(lo_stats_t)},
        {"the memory ports' counters", offsetof(rtl_report_t, mem), sizeof ra.mem},
        {"the link's counters", offsetof(rtl_report_t, link), sizeof(link_stats_t)},
    };
    for (size_t k = 0; k < sizeof parts / sizeof parts[0]; k++)
        RTL__DIFF(memcmp((const char *)&ra + parts[k].off, (const char *)&rb + parts[k].off, parts[k].len),
                  "cycle %llu: %s", cyc, parts[k].name);
    RTL__DIFF(memcmp(&ra, &rb, sizeof ra), "cycle %llu: the frame report (bus, FIFO statistics or link)", cyc);
    return 0;
}

/* The frames of a and b (framebuffer, taps) at the end. */
static int rtl__compare_frame(const rtl_top_t *a, const rtl_top_t *b, char *why, size_t n)
{
    const rtl_config_t *c = &a->pipe.cfg;
    size_t npx = (size_t)c->width * (size_t)c->height;
    unsigned long long cyc = (unsigned long long)a->pipe.cycle;
    RTL__DIFF(memcmp(a->s.fb_rgb, b->s.fb_rgb, npx * 3), "frame end (cycle %llu): the framebuffers differ", cyc);
    RTL__DIFF(a->s.tap_depth && memcmp(a->s.tap_depth, b->s.tap_depth, npx * sizeof *a->s.tap_depth),
              "frame end (cycle %llu): the depth taps differ", cyc);
    RTL__DIFF(a->s.tap_cov && memcmp(a->s.tap_cov, b->s.tap_cov, npx), "frame end (cycle %llu): the coverage taps differ",
              cyc);
    RTL__DIFF(a->s.aa.tap_cnt && memcmp(a->s.aa.tap_cnt, b->s.aa.tap_cnt, npx * sizeof *a->s.aa.tap_cnt),
              "frame end (cycle %llu): the anti-aliasing sample counts differ", cyc);
    return 0;
}
#undef RTL__DIFF

rtl_run_t rtl_pipe_run(rtl_pipe_t *p, rtl_step_fn hook, void *ctx, char *why, size_t why_len)
{
    rtl_top_t *t = (rtl_top_t *)(void *)p;
    rtl_pipe_t *sh = t->shadow ? &t->shadow->pipe : NULL;
    if (sh && p->su_ops) {
        if (why && why_len)
            snprintf(why, why_len, "sim.skip = lockstep runs the C model of every block (not sim.su)");
        return RTL_RUN_MISMATCH;
    }
    uint64_t cap = p->cfg.sim_cycle_cap;
    while (!rtl_pipe_done(p)) {
        uint64_t adv = rtl_pipe_step(p, cap - p->cycle); /* >= 1: the cap is checked below */
        if (sh) {
            for (uint64_t k = 0; k < adv; k++)
                rtl_pipe_tick(sh);
            if (rtl__compare(p, sh, why, why_len))
                return RTL_RUN_MISMATCH;
        }
        if (hook && hook(ctx, p, adv))
            return RTL_RUN_STOPPED;
        if (p->cycle >= cap)
            return RTL_RUN_CAP;
        /* A frame that has lost a quad or a piece is failed: stop at once
         * rather than run it to the end. */
        if (p->sg.st.overflow || p->ps.st.slots_full)
            return RTL_RUN_LOST;
    }
    if (sh && !rtl_pipe_done(sh)) {
        if (why && why_len)
            snprintf(why, why_len, "cycle %llu: the skipping pipeline is done, the ticking one is not",
                     (unsigned long long)p->cycle);
        return RTL_RUN_MISMATCH;
    }
    if (sh && rtl__compare_frame(t, t->shadow, why, why_len))
        return RTL_RUN_MISMATCH;
    return RTL_RUN_DONE;
}
