/* engine_rtl.c - engine "rtl": the host side of the cycle-counted, bit-accurate
 * pipeline in rtl_model/. It quantises the screen-space scene into the
 * configured formats, writes it into the modelled patch memory, loads the frame
 * constants, clocks the pipeline until the frame is out, and reads back the
 * framebuffer and every counter: quantise -> load -> run -> map out. The
 * pipeline's storage, its creation and its run loop are rtl_model's
 * (rtl_model/top.h); the host owns the patch memory's slots (it quantises into
 * them) and the framebuffer.
 *
 * The clock mode is sim.skip (top.h): quiet stretches at once (the default),
 * every clock (0; rtl_opts_t.tick_each_cycle, engine_rtl.h, asks for it too), or
 * lockstep, both compared after every step (tests/test_rtl_skip.c).
 *
 * Memory: each screen-space piece is quantised straight into its patch-memory
 * slot, in the narrow slot records of rtl_model/ps.h when every value fits
 * (about 420 bytes a patch instead of 800), and a streamed screen scene
 * (src/scene/sstream.h) is projected a chunk at a time, so the host never holds
 * all projected patches and their quantised copies at once.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "bezier.h"
#include "engine_rtl.h"
#include "top.h"
#include "rtl_shade.h"
#include "sstream.h"
#include "su_hdl.h"

#define GUARD_MAX_DEPTH 12

typedef struct host {
    const camera_t *cam;
    rtl_config_t cfg;
    double wscale;     /* world -> normalised frame: (w - look_at) * wscale */
    vec3 worigin;
    double tol;
    /* the slot store (ps.h): host patch i in slot base + i of cap slots */
    unsigned char *slots;
    int narrow;
    int32_t base;      /* cfg.ps_buffer: the on-chip slots come first */
    int32_t n, cap;    /* host patches stored; slots allocated */
    rtl_stats_t *rs;        /* engine rtl's counters (the caller's, or rtl_render's own) */
    const rtl_opts_t *x;    /* engine rtl's options (engine_rtl.h) */
    int aa;            /* anti-aliasing: zb.aa_samples N; patches are scaled by N (rtl_model/aa.h) */
} host_t;

static int fits_xy(const host_t *h, const spatch_t *p)
{
    double lim = ldexp(1.0, h->cfg.xy.int_bits) - 2.0;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            if (fabs(p->s[i][j].x) > lim || fabs(p->s[i][j].y) > lim)
                return 0;
    return 1;
}

static int offscreen(const host_t *h, const spatch_t *p)
{
    double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            x0 = fmin(x0, p->s[i][j].x);
            x1 = fmax(x1, p->s[i][j].x);
            y0 = fmin(y0, p->s[i][j].y);
            y1 = fmax(y1, p->s[i][j].y);
        }
    return x1 < 0.5 || y1 < 0.5 || x0 > h->cfg.width * h->aa - 0.5 || y0 > h->cfg.height * h->aa - 0.5;
}

static int guard(host_t *h, const spatch_t *p, int depth);

/* Room for slot base + n, in records of the current width. */
static int slots_reserve(host_t *h, int64_t need)
{
    if (need <= h->cap)
        return PL_OK;
    if (need > INT32_MAX)
        return PL_ERR_NOMEM;
    int64_t nc = h->cap > 0 ? (int64_t)h->cap * 2 : 1024;
    if (nc < need)
        nc = need;
    if (nc > INT32_MAX)
        nc = INT32_MAX;
    unsigned char *ns = realloc(h->slots, (size_t)nc * rtl_slot_stride(h->narrow));
    if (!ns)
        return PL_ERR_NOMEM;
    h->slots = ns;
    h->cap = (int32_t)nc;
    return PL_OK;
}

/* A piece that does not fit a narrow record: make every record wide, in
 * place, from the last down (a wide record i never overlaps a narrow record
 * j < i, and record i itself goes through a copy). */
static int slots_widen(host_t *h)
{
    size_t ws = rtl_slot_stride(0);
    unsigned char *ns = realloc(h->slots, (size_t)(h->cap > 0 ? h->cap : 1) * ws);
    if (!ns)
        return PL_ERR_NOMEM;
    h->slots = ns;
    for (int32_t i = h->base + h->n - 1; i >= h->base; i--) {
        rtl_piece_t pc;
        rtl_slot_get(h->slots, 1, i, &pc);
        rtl_slot_put(h->slots, 0, i, &pc);
    }
    h->narrow = 0;
    return PL_OK;
}

static int quantise(host_t *h, const spatch_t *p)
{
    rtl_piece_t qq, *q = &qq;
    memset(q, 0, sizeof *q);
    const rtl_config_t *c = &h->cfg;
    uint64_t *ov = h->rs->fmt_overflow;
    int exact = c->su_projection == RTL_PROJ_EXACT;
    /* exact: the homogeneous points scaled so that the largest H is 1 (any
     * positive scale leaves the image unchanged); n' at the same scale. */
    double hs = 0.0;
    for (int i = 0; i < 4 && exact; i++)
        for (int j = 0; j < 4; j++)
            hs = fmax(hs, p->h[i][j].z);
    hs = exact ? 1.0 / hs : 0.0;
    if (exact)
        q->hn = fx_from_double(p->hn * hs, &c->h, c->overflow, &ov[1]);
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            vec3 s = p->s[i][j];
            vec3 w = v3_scale(v3_sub(p->w[i][j], h->worigin), h->wscale);
            if (exact) {
                vec3 g = p->h[i][j];
                q->p[i][j][C_X] = fx_from_double(g.x * hs, &c->xy, c->overflow, &ov[0]);
                q->p[i][j][C_Y] = fx_from_double(g.y * hs, &c->xy, c->overflow, &ov[0]);
                fx_t H = fx_from_double(g.z * hs, &c->h, c->overflow, &ov[1]);
                q->p[i][j][C_Z] = H > 0 ? H : 1; /* H > 0: the datapath's contract (su.h) */
            } else {
                q->p[i][j][C_X] = fx_from_double(s.x, &c->xy, c->overflow, &ov[0]);
                q->p[i][j][C_Y] = fx_from_double(s.y, &c->xy, c->overflow, &ov[0]);
                q->p[i][j][C_Z] = fx_from_double(s.z, &c->z, c->overflow, &ov[1]);
            }
            q->p[i][j][C_WX] = fx_from_double(w.x, &c->w, c->overflow, &ov[2]);
            q->p[i][j][C_WY] = fx_from_double(w.y, &c->w, c->overflow, &ov[2]);
            q->p[i][j][C_WZ] = fx_from_double(w.z, &c->w, c->overflow, &ov[2]);
        }
    q->ztol = fx_from_double(h->tol * p->zscale, &c->z, c->overflow, &ov[1]);
    q->kind = K_ITEM;
    /* The validation sideband (rtl.h): not hardware data. */
    PL_SIDEBAND_COPY(q, p);
    int rc;
    if (h->narrow && !rtl_piece_fits_narrow(q) && (rc = slots_widen(h)))
        return rc;
    if ((rc = slots_reserve(h, (int64_t)h->base + h->n + 1)))
        return rc;
    rtl_slot_put(h->slots, h->narrow, h->base + h->n, q);
    h->n++;
    return PL_OK;
}

/* Pass 1: the largest world-space offset from the look-at point. */
typedef struct {
    vec3 origin;
    double m;
} wmax_t;

static int wmax_chunk(void *ctx, const spatch_t *p, size_t n)
{
    wmax_t *w = ctx;
    for (size_t k = 0; k < n; k++)
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) {
                vec3 r = v3_sub(p[k].w[i][j], w->origin);
                w->m = fmax(w->m, fmax(fabs(r.x), fmax(fabs(r.y), fabs(r.z))));
            }
    return PL_OK;
}

/* Pass 2: guard band and quantisation into the slots. */
static int quantise_chunk(void *ctx, const spatch_t *p, size_t n)
{
    host_t *h = ctx;
    for (size_t k = 0; k < n; k++) {
        spatch_t sp = p[k];
        for (int i = 0; i < 4 && h->aa > 1; i++) /* anti-aliasing: to the sample grid */
            for (int j = 0; j < 4; j++) {
                sp.s[i][j].x *= h->aa;
                sp.s[i][j].y *= h->aa;
                sp.h[i][j].x *= h->aa;
                sp.h[i][j].y *= h->aa;
            }
        int rc = guard(h, &sp, 0);
        if (rc)
            return rc;
    }
    return PL_OK;
}

/* Guard band: a patch reaching beyond the xy format's range is split on the
 * host (in double) until each piece fits or lies wholly off screen. */
static int guard(host_t *h, const spatch_t *p, int depth)
{
    if (offscreen(h, p))
        return PL_OK;
    if (fits_xy(h, p))
        return quantise(h, p);
    if (depth >= GUARD_MAX_DEPTH) {
        h->rs->guard_dropped++;
        return PL_OK;
    }
    spatch_t lo, hi;
    double du = 0.0, dv = 0.0;
    for (int k = 0; k < 4; k++) {
        du = fmax(du, hypot(p->s[3][k].x - p->s[0][k].x, p->s[3][k].y - p->s[0][k].y));
        dv = fmax(dv, hypot(p->s[k][3].x - p->s[k][0].x, p->s[k][3].y - p->s[k][0].y));
    }
    int dir = du >= dv ? 0 : 1;
    spatch_split(p, dir, h->cfg.su_projection == RTL_PROJ_EXACT, &lo, &hi);
    h->rs->guard_splits++;
    int rc = guard(h, &lo, depth + 1);
    return rc ? rc : guard(h, &hi, depth + 1);
}

#define RTL_TAP_CAP 8 /* SU sends at most one quad per step: see su.h */

/* Hands the quads SU sent since the last call to o->on_piece, in pixels and
 * zs (fixed point to double is exact: a power-of-two scale of < 2^48). */
static void drain_tap(rtl_pipe_t *p, const render_opts_t *o)
{
    su_t *su = &p->su;
    for (uint32_t n = 0; n < su->tap_n; n++) {
        const rtl_quad_t *q = &su->tap[n];
        piece_rec_t r;
        memset(&r, 0, sizeof r);
        PL_SIDEBAND_COPY(&r, q);
        double sc = aa_n(&p->cfg); /* anti-aliasing: sample coordinates to pixels (exact) */
        for (int k = 0; k < 4; k++) {
            r.x[k] = fx_to_double(q->x[k], &su->cfg.xy) / sc;
            r.y[k] = fx_to_double(q->y[k], &su->cfg.xy) / sc;
            r.z[k] = fx_to_double(q->z[k], &su->cfg.z);
            r.hq[k] = fx_to_double(q->hq[k], &su->cfg.h);
        }
        o->on_piece(o->piece_ctx, &r);
    }
    su->tap_n = 0;
}

static uint8_t to8c(double v) { return v <= 0.0 ? 0 : v >= 1.0 ? 255 : (uint8_t)lrint(v * 255.0); }

/* The design configuration of this frame: the --hw base, the frame and the
 * render options that set keys (--aa, --shading, --visibility, --alpha),
 * checked before anything is allocated. */
static int configure(host_t *h, const render_opts_t *o, const framebuffer_t *fb, pl_diag_t *d)
{
    if (h->x->hw)
        h->cfg = *h->x->hw;
    else
        rtl_config_default(&h->cfg);
    rtl_config_t *c = &h->cfg;
    /* Before any allocation: the frame's samples (zb.aa_samples) and su.flatness_px. */
    int lim_rc = engine_check_frame(fb->width, fb->height, c->zb_aa_samples, c->su_flatness_px, d);
    if (lim_rc)
        return lim_rc;
    c->width = fb->width;
    c->height = fb->height;
    c->colour[0] = to8c(o->colour.x);
    c->colour[1] = to8c(o->colour.y);
    c->colour[2] = to8c(o->colour.z);
    if (h->x->tick_each_cycle && c->sim_skip == RTL_SKIP_ON) /* the API's switch for sim.skip = 0 */
        c->sim_skip = RTL_SKIP_OFF;
    if (c->sim_skip == RTL_SKIP_LOCKSTEP && c->sim_su)
        return pl_diag_set(d, PL_ERR_USAGE, NULL, 0,
                           "rtl: sim.skip = lockstep runs two C models side by side; it does not combine with "
                           "sim.su = verilator");
    h->tol = c->su_flatness_px;
    rtl_shade_config(c, o); /* --shading selects ZB's variant */
    /* Anti-aliasing: N x N samples per pixel (rtl_model/aa.h). */
    if (o->aa > 1 && aa_n(c) == 1) /* render_opts_t.aa alone (an API caller) sets the key */
        c->zb_aa_samples = o->aa;
    else if (o->aa > 1 && o->aa != c->zb_aa_samples)
        return pl_diag_set(d, PL_ERR_RANGE, NULL, 0, "rtl: --aa %d but zb.aa_samples = %d; give one of them", o->aa,
                           c->zb_aa_samples);
    h->aa = aa_n(c);
    if (aa_check(c))
        return pl_diag_set(d, PL_ERR_RANGE, NULL, 0,
                           "rtl: --aa/zb.aa_samples %d at %dx%d: N must be 1, 2, 4, 8 or 16 and W*N, H*N at most %d",
                           c->zb_aa_samples, c->width, c->height, AA_MAX_DIM);
    /* The frame itself must fit the xy format: a piece on screen beyond
     * 2^int_bits - 2 can never be split to fit and would be dropped. */
    double lim = ldexp(1.0, c->xy.int_bits) - 2.0;
    double need = (double)(fb->width > fb->height ? fb->width : fb->height) * (h->aa > 0 ? h->aa : 1) + 1.0;
    if (need > lim)
        return pl_diag_set(d, PL_ERR_RANGE, NULL, 0,
                           "rtl: fmt.xy_int_bits = %d holds |x|, |y| <= %.0f, but the %dx%d frame%s needs %.0f; "
                           "raise fmt.xy_int_bits",
                           c->xy.int_bits, lim, fb->width, fb->height, h->aa > 1 ? " (with --aa)" : "", need);
    if (h->aa > 1 && c->shade_model != ZBS_GOURAUD)
        return pl_diag_set(d, PL_ERR_RANGE, NULL, 0,
                           "rtl: --aa with --shading %s is not modelled (ZB's shader variants run per pixel, not per "
                           "sample); use Gouraud, or engine float",
                           shade_model_name(o->shading));
    /* --visibility and --alpha (rtl_model/zb_vis.h): alpha in cfg.a units, rounded to nearest, at least 1 LSB */
    c->zb_visibility = o->visibility == VIS_X_BEFORE_Z   ? ZB_VIS_X_BEFORE_Z
                       : o->visibility == VIS_Z_BEFORE_X ? ZB_VIS_Z_BEFORE_X
                                                         : ZB_VIS_ZBUFFER;
    c->zb_alpha = 0;
    if (o->alpha < 1.0) {
        if (!(o->alpha > 0.0) || o->visibility != VIS_Z_BEFORE_X)
            return pl_diag_set(d, PL_ERR_USAGE, NULL, 0,
                               "rtl: --alpha below 1 needs --visibility z-before-x, and alpha in (0, 1]");
        double q = nearbyint(ldexp(o->alpha, c->a.frac_bits));
        c->zb_alpha = q < 1.0 ? 1u : (uint32_t)q;
    }
    if (c->zb_visibility != ZB_VIS_ZBUFFER && (h->aa > 1 || c->shade_model != ZBS_GOURAUD))
        return pl_diag_set(d, PL_ERR_USAGE, NULL, 0,
                           "rtl: --visibility %s with %s is not modelled (ZB resolves stored spans with Gouraud "
                           "intensities, per pixel); use the z-buffer, or engine float",
                           o->visibility == VIS_X_BEFORE_Z ? "x-before-z" : "z-before-x",
                           h->aa > 1 ? "--aa" : "a Phong or Blinn shader");
    return PL_OK;
}

/* Quantises the scene into the patch memory's slots: on-chip slots first,
 * then the host's patches, then ps.memory_slots more for returned pieces
 * (rtl_patch_slots records, exactly). */
static int quantise_scene(host_t *h, const screen_scene_t *ss, const camera_t *cam, engine_stats_t *st,
                          pl_diag_t *d)
{
    /* Normalised world frame: centred on the look-at point, scaled by a power
     * of two so that the scene and the eye fit half the w format's range. */
    h->worigin = cam->v.look_at;
    wmax_t wm = {h->worigin, v3_len(v3_sub(cam->v.eye, h->worigin))};
    int rc = sstream_each(ss, cam, wmax_chunk, &wm, NULL, d);
    if (rc)
        return rc;
    int e = 0;
    if (wm.m > 0.0)
        e = (int)ceil(log2(wm.m / ldexp(0.5, h->cfg.w.int_bits)));
    h->wscale = ldexp(1.0, -e);

    h->base = h->cfg.ps_buffer;
    h->narrow = !h->x->wide_slots;
    int64_t extra = h->cfg.ps_memory_slots;
    size_t est = sstream_is_lazy(ss) ? ss->src->count : ss->count;
    if (est > (size_t)INT32_MAX - (size_t)h->base - (size_t)extra)
        est = (size_t)INT32_MAX - (size_t)h->base - (size_t)extra;
    sstream_counts_t cnt;
    if ((rc = slots_reserve(h, (int64_t)h->base + (int64_t)est + extra)) ||
        (rc = sstream_each(ss, cam, quantise_chunk, h, &cnt, d)))
        return rc == PL_ERR_NOMEM ? pl_diag_set(d, rc, NULL, 0, "rtl: out of memory quantising the scene") : rc;
    st->patches = cnt.count;
    st->near_splits = cnt.near_splits;
    st->near_culled = cnt.near_culled + cnt.near_capped;
    int64_t n_slots = rtl_patch_slots(&h->cfg, h->n);
    if (n_slots < 0)
        return pl_diag_set(d, PL_ERR_RANGE, NULL, 0,
                           "rtl: %d patches with ps.buffer = %d and ps.memory_slots = %d exceed 2^31 - 1 slots", h->n,
                           h->cfg.ps_buffer, h->cfg.ps_memory_slots);
    if (n_slots != h->cap) { /* exactly the slots the frame can use */
        unsigned char *ns = realloc(h->slots, (size_t)(n_slots > 0 ? n_slots : 1) * rtl_slot_stride(h->narrow));
        if (!ns)
            return pl_diag_set(d, PL_ERR_NOMEM, NULL, 0, "rtl: out of memory for the patch memory");
        h->slots = ns;
        h->cap = (int32_t)n_slots;
    }
    return PL_OK;
}

/* The frame constants SU and ZB's shader load. */
static void frame_consts(const host_t *h, const camera_t *cam, const render_opts_t *o, rtl_frame_t *f)
{
    const rtl_config_t *c = &h->cfg;
    su_consts_t *k = &f->su;
    k->light[0] = (fx_t)lrint(cam->light_dir.x * 32768.0);
    k->light[1] = (fx_t)lrint(cam->light_dir.y * 32768.0);
    k->light[2] = (fx_t)lrint(cam->light_dir.z * 32768.0);
    vec3 eye = v3_scale(v3_sub(cam->v.eye, h->worigin), h->wscale);
    k->eye[0] = fx_from_double(eye.x, &c->w, c->overflow, &h->rs->fmt_overflow[2]);
    k->eye[1] = fx_from_double(eye.y, &c->w, c->overflow, &h->rs->fmt_overflow[2]);
    k->eye[2] = fx_from_double(eye.z, &c->w, c->overflow, &h->rs->fmt_overflow[2]);
    k->refl = fx_from_double(o->reflectance, &c->a, c->overflow, &h->rs->fmt_overflow[3]);
    rtl_shade_consts(cam, o, &f->zbs);
}

/* The run's per-step hook: the SU tap, the observers, the progress. */
typedef struct run_ctx {
    const render_opts_t *o;
    const rtl_observer_t *steps[RENDER_MAX_OBSERVERS]; /* the observers with a step hook, in order */
    int nsteps;
    uint64_t last_lines;
    int32_t rows_told; /* rows given to o->rows_done */
} run_ctx_t;

static int on_step(void *ctx, rtl_pipe_t *p, uint64_t adv)
{
    run_ctx_t *r = ctx;
    if (p->su.tap_n)
        drain_tap(p, r->o);
    for (int q = 0; q < r->nsteps; q++)
        r->steps[q]->step(r->steps[q]->ctx, p, adv);
    if (p->cycle >= p->cfg.sim_cycle_cap || p->sg.st.overflow || p->ps.st.slots_full) /* the run stops here */
        return 0;
    int h = p->cfg.height;
    /* finished rows to the host in batches of 32 (a few mutex calls a frame) */
    if (r->o->rows_done && p->lo.rows_out != r->rows_told && (p->lo.rows_out - r->rows_told >= 32 || p->lo.rows_out == h)) {
        r->rows_told = p->lo.rows_out;
        r->o->rows_done(r->o->rows_ctx, (int)r->rows_told);
    }
    if (r->o->progress && p->lo.st.lines != r->last_lines) {
        r->last_lines = p->lo.st.lines;
        int step = h / 100 > 0 ? h / 100 : 1;
        if (r->last_lines % (uint64_t)step == 0 || r->last_lines == (uint64_t)h)
            r->o->progress(r->o->progress_ctx, (int)r->last_lines, h);
    }
    return 0;
}

/* Clocks the loaded pipeline to the end of the frame, with the observers. */
static int run(rtl_pipe_t *pipe, const render_opts_t *o, const rtl_opts_t *x, pl_diag_t *d)
{
    const rtl_config_t *c = &pipe->cfg;
    run_ctx_t r;
    memset(&r, 0, sizeof r);
    r.o = o;
    rtl_quad_t tap[RTL_TAP_CAP];
    if (o->on_piece) {
        pipe->su.tap = tap;
        pipe->su.tap_cap = RTL_TAP_CAP;
    }
    for (int q = 0; q < RENDER_MAX_OBSERVERS; q++)
        if (x->observers[q] && x->observers[q]->begin)
            x->observers[q]->begin(x->observers[q]->ctx, pipe);
    for (int q = 0; q < RENDER_MAX_OBSERVERS; q++)
        if (x->observers[q] && x->observers[q]->step)
            r.steps[r.nsteps++] = x->observers[q];
    if (r.nsteps) /* a step observer sees no FIFO move within a step (rtl_observer_t) */
        pipe->runs = 0;
    char why[256] = "";
    /* No tap, step observer, progress or rows to hand on: no hook (the run
     * checks the cycle cap and a lost quad or piece itself). */
    int hooked = o->on_piece || r.nsteps || o->progress || o->rows_done;
    rtl_run_t rr = rtl_pipe_run(pipe, hooked ? on_step : NULL, &r, why, sizeof why);
    pipe->su.tap = NULL; /* the buffer goes with this frame */
    pipe->su.tap_cap = 0;
    if (rr == RTL_RUN_CAP)
        return pl_diag_set(d, PL_ERR_RANGE, NULL, 0,
                           "rtl: frame not finished after %llu cycles (sim.cycle_cap), at scan line %llu of %d: the "
                           "design is too slow for this frame%s; see su.adders, mem.*, zb.pixels_per_clock, or a "
                           "smaller --size",
                           (unsigned long long)pipe->cycle, (unsigned long long)pipe->lo.st.lines, c->height,
                           c->link_speed != RTL_LINK_NONE ? " (the USB link: link.speed, link.efficiency)" : "");
    if (rr == RTL_RUN_MISMATCH)
        return pl_diag_set(d, PL_ERR_RANGE, NULL, 0, "rtl: sim.skip = lockstep: skipping and ticking differ: %s",
                           why);
    for (int q = 0; q < RENDER_MAX_OBSERVERS; q++)
        if (x->observers[q] && x->observers[q]->end)
            x->observers[q]->end(x->observers[q]->ctx, pipe);
    return PL_OK;
}

/* 1024 depth words (below 2^31) to floats, far (1.0) where the mask is 0,
 * in a fixed-length loop the compiler vectorises. */
static void depth_block(float *dq, const uint8_t *mq, float zs)
{
    uint32_t raw[1024], out[1024];
    uint32_t one;
    float f1 = 1.0f;
    memcpy(&one, &f1, sizeof one);
    memcpy(raw, dq, sizeof raw);
    for (int k = 0; k < 1024; k++) {
        float v = (float)(int32_t)raw[k] * zs;
        uint32_t vb;
        memcpy(&vb, &v, sizeof vb);
        uint32_t m = 0u - (uint32_t)(mq[k] != 0);
        out[k] = (vb & m) | (one & ~m);
    }
    memcpy(dq, out, sizeof out);
}

/* The frame and the counters back to the host: depth words to floats,
 * coverage, the engine's statistics, and a failed frame's reason. */
static int map_out(const host_t *h, const rtl_pipe_t *pipe, framebuffer_t *fb, engine_stats_t *st, pl_diag_t *d)
{
    const rtl_config_t *c = &h->cfg;
    rtl_stats_t *rs = h->rs;
    rtl_pipe_report(pipe, &rs->hw);
    rs->ext.filled = 1;
    rs->hw_cfg = *c;
    size_t npx = (size_t)c->width * (size_t)c->height;
    /* depth * 2^-frac: a power-of-two scale is exact (as ldexp) for these
     * 32-bit depths, whatever the format. */
    double zscale = ldexp(1.0, -(int)c->z.frac_bits);
    size_t q0 = 0;
    if (c->z.frac_bits <= 31) {
        /* Below 2^31 the words convert as signed, in float and in blocks the
         * compiler vectorises: (float)raw * 2^-f is the double path's value
         * (rounding before or after a power-of-two scale is the same, and
         * 2^-32 is far from float's subnormals). */
        for (; q0 + 1024 <= npx; q0 += 1024)
            depth_block(fb->depth + q0, fb->mask + q0, (float)zscale);
    }
    for (; q0 < npx; q0++) { /* the tail, and words of 32 bits */
        uint32_t raw;
        memcpy(&raw, &fb->depth[q0], sizeof raw);
        fb->depth[q0] = fb->mask[q0] ? (float)((double)raw * zscale) : 1.0f;
    }
    const uint16_t *tap_cnt = rtl_pipe_aa_tap(pipe);
    if (fb->cov) /* coverage: covered samples / N^2 (exact in float), or the mask */
        for (size_t q = 0; q < npx; q++)
            fb->cov[q] = tap_cnt ? (float)tap_cnt[q] / (float)(h->aa * h->aa) : (float)(fb->mask[q] != 0);
    st->splits = rs->hw.su.splits;
    st->flat_pieces = rs->hw.su.flat;
    st->culled_pieces = rs->hw.su.culled + rs->hw.ps.dropped;
    st->backface_culled = rs->hw.su.backface_culled;
    st->rebucketed = rs->hw.su.returned;
    st->depth_capped = rs->hw.su.depth_limit_hits;
    st->max_depth = rs->hw.su.max_level;
    st->polygons = rs->hw.sg.quads_in - rs->hw.sg.overflow;
    st->peak_active = rs->hw.sg.max_active;
    st->peak_store = rs->hw.ps.max_bucket;
    /* a piece record in patch memory (rtl_piece_bytes: control points in the formats, link) */
    st->words_per_element = (rtl_piece_bytes(c) + 3u) / 4u;
    st->aa_samples = h->aa > 1 ? (uint64_t)h->aa * (uint64_t)h->aa : 0; /* span_pixels etc. count samples */
    st->span_pixels = rs->hw.zb.pixels_tested;
    st->pixels_written = rs->hw.zb.pixels_written;
    if (c->zb_visibility != ZB_VIS_ZBUFFER) { /* zb_vis.h: painted, not depth-tested */
        const zb_vis_stats_t *v = &rs->hw.zb.vis;
        st->pixels_written = v->painted;
        st->vis_spans = v->spans_buffered;
        st->vis_sort_compares = v->sort_compares + v->seg_compares;
        st->vis_isect_tests = v->isect_tests;
        st->vis_depth_compares = v->depth_compares;
        st->vis_segments = v->segments;
        st->vis_overdraw = v->overdraw;
    }
    st->covered_pixels = fb_covered(fb);
    if (rs->hw.sg.overflow)
        return pl_diag_set(d, PL_ERR_RANGE, NULL, 0,
                           "rtl: the span generator's table overflowed at scan line %llu of %d (sg.max_active = "
                           "%d); the frame stops at the first quad dropped: raise sg.max_active or --tolerance "
                           "(su.flatness_px = %g)",
                           (unsigned long long)pipe->lo.st.lines, c->height, c->sg_max_active, c->su_flatness_px);
    if (rs->hw.zb.vis.span_overflow)
        return pl_diag_set(d, PL_ERR_RANGE, NULL, 0,
                           "rtl: ZB's span buffer overflowed: %llu spans dropped (zb.span_buffer = %d, most on a "
                           "line %llu); raise zb.span_buffer",
                           (unsigned long long)rs->hw.zb.vis.span_overflow, c->zb_span_buffer,
                           (unsigned long long)rs->hw.zb.vis.max_spans);
    if (rs->hw.ps.slots_full)
        return pl_diag_set(d, PL_ERR_RANGE, NULL, 0,
                           "rtl: patch memory full at scan line %llu of %d: the frame stops at the first subpatch "
                           "lost: raise ps.memory_slots (%d) or --tolerance (su.flatness_px = %g), or lower --size",
                           (unsigned long long)pipe->lo.st.lines, c->height, c->ps_memory_slots, c->su_flatness_px);
    return PL_OK;
}

/* Quantise -> load -> run -> map out. */
static int rtl_render(const screen_scene_t *ss, const camera_t *cam, const render_opts_t *o, framebuffer_t *fb,
                      engine_stats_t *st, pl_diag_t *d)
{
    static const rtl_opts_t no_opts = {{&engine_rtl, 0}, NULL, 0, 0, {NULL}};
    const rtl_opts_t *x = rtl_opts_of(o) ? rtl_opts_of(o) : &no_opts;
    rtl_stats_t own, *rs = st->ext && st->ext->engine == &engine_rtl ? (rtl_stats_t *)st->ext : &own;
    memset(rs, 0, sizeof *rs); /* filled when the frame is done */
    rs->ext.engine = &engine_rtl;
    host_t h;
    memset(&h, 0, sizeof h);
    h.cam = cam;
    h.rs = rs;
    h.x = x;
    struct timespec t0;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    int rc = configure(&h, o, fb, d);
    if (rc)
        return rc;
    rtl_pipe_t *pipe = NULL;
    su_hdl_t *hdl = NULL; /* sim.su = verilator: the RTL SU in place of su.c */
    int depth_raw = 0;    /* fb->depth holds LO's raw depth words, not yet floats */
    if ((rc = quantise_scene(&h, ss, cam, st, d)))
        goto done;

    /* Load: the patch memory, LO's framebuffer and taps, the frame constants.
     * LO's depth tap writes its 32-bit depth words into fb->depth itself (the
     * same size), converted to float in place by map_out: no second plane. */
    _Static_assert(sizeof(float) == sizeof(uint32_t), "fb->depth doubles as the depth tap");
    rtl_frame_t f;
    memset(&f, 0, sizeof f);
    f.slots = h.slots;
    f.slots_narrow = h.narrow;
    f.n_host = h.n;
    f.fb_rgb = fb->rgb;
    f.tap_depth = (uint32_t *)(void *)fb->depth;
    f.tap_cov = fb->mask;
    frame_consts(&h, cam, o, &f);
    /* LO writes every row of fb->rgb, fb->mask (the coverage tap) and fb->depth
     * once: nothing to clear first (on a failure, done: clears them) */
    depth_raw = 1;
    rc = rtl_pipe_create(&h.cfg, &f, &pipe);
    if (rc) {
        rc = rc == RTL_E_NOMEM ? pl_diag_set(d, PL_ERR_NOMEM, NULL, 0, "rtl: out of memory for the model's storage")
                               : pl_diag_set(d, PL_ERR_RANGE, NULL, 0, "rtl: a block refused the hardware configuration");
        goto done;
    }
    if (h.cfg.sim_su) {
        char why[512];
        rtl_config_t sc; /* SU's configuration: the sample grid (rtl_model/aa.h) */
        aa_sample_config(&pipe->cfg, &sc);
        const su_hdl_model_t *hm = su_hdl_find(&sc, why, sizeof why);
        if (hm)
            hdl = su_hdl_attach(&pipe->su, hm, why, sizeof why);
        if (!hdl) {
            rc = pl_diag_set(d, PL_ERR_RANGE, NULL, 0, "rtl: sim.su=verilator: %s", why);
            goto done;
        }
        pipe->su_ops = &su_hdl_ops;
        pipe->su_ctx = hdl;
    }
    if ((rc = run(pipe, o, h.x, d)))
        goto done;
    rc = map_out(&h, pipe, fb, st, d);
    depth_raw = 0;
done:
    if (rc && o->rows_done) /* whoever reads the rows stops before they are cleared */
        o->rows_done(o->rows_ctx, -1);
    if (depth_raw) { /* failed after LO began: an empty frame, no raw depth words left behind */
        size_t npx = (size_t)fb->width * (size_t)fb->height;
        memset(fb->rgb, 0, npx * 3);
        memset(fb->mask, 0, npx);
        for (size_t q = 0; q < npx; q++)
            fb->depth[q] = 1.0f;
    }
    su_hdl_free(hdl);
    rtl_pipe_destroy(pipe);
    free(h.slots);
    engine_render_time(st, &t0);
    return rc;
}

const engine_t engine_rtl = {
    .name = "rtl",
    .summary = "cycle-counted, bit-accurate fixed-point pipeline (rtl_model/)",
    .caps = ENGINE_CAP_AA | ENGINE_CAP_CULL | ENGINE_CAP_VIS | ENGINE_CAP_OBSERVE | ENGINE_CAP_HW | ENGINE_CAP_STREAM |
            ENGINE_CAP_PROJECTION,
    .render = rtl_render,
};

_Static_assert((int)RENDER_PROJ_EXACT == (int)RTL_PROJ_EXACT && (int)RENDER_PROJ_AFFINE == (int)RTL_PROJ_AFFINE,
               "render_proj_t and su.projection share their values");

void rtl_opts_init(rtl_opts_t *x, const rtl_config_t *hw)
{
    memset(x, 0, sizeof *x);
    x->ext.engine = &engine_rtl;
    x->hw = hw;
}

const rtl_opts_t *rtl_opts_of(const render_opts_t *o)
{
    return o->ext && o->ext->engine == &engine_rtl ? (const rtl_opts_t *)o->ext : NULL;
}

void rtl_stats_attach(engine_stats_t *st, rtl_stats_t *rs)
{
    memset(rs, 0, sizeof *rs);
    rs->ext.engine = &engine_rtl;
    st->ext = &rs->ext;
}

const rtl_stats_t *rtl_stats_of(const engine_stats_t *st)
{
    return st->ext && st->ext->engine == &engine_rtl && st->ext->filled ? (const rtl_stats_t *)st->ext : NULL;
}

void rtl_opts_apply(render_opts_t *o, rtl_opts_t *x, const rtl_config_t *hw)
{
    rtl_opts_init(x, hw);
    o->ext = &x->ext;
    if (!hw)
        return;
    o->projection = (render_proj_t)hw->su_projection;
    o->cull_backfaces = hw->su_cull_backfaces;
    o->aa = hw->zb_aa_samples;
    o->merge_depth = ldexp((double)hw->zb_merge_depth, -(int)hw->z.frac_bits);
}
