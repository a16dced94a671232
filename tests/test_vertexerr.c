/* test_vertexerr.c - exact vertex errors (src/prof/vertexerr.h) and the flat-piece
 * records the engines emit (render_opts_t.on_piece):
 *  1. engine rtl's corners against the projected-control-point surface never
 *     exceed vertex_err_bound_px/_z at their level, over the tea set and random
 *     patches, every rounding mode and xy fraction widths 4, 6, 8, 12; and the
 *     bound is tight within a factor 4;
 *  2. engine float's corners are that surface (to 1e-9 px) and differ from the
 *     true perspective image (the projection approximation);
 *  3. the measured quantisation error scales with the xy LSB as the bound does;
 *  4. the records' bookkeeping: valid dyadic boxes, levels, counts, identical
 *     with and without quiet-stretch skipping, and boxes that tile a patch. */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pl_test.h"
#include "bezier.h"
#include "engine.h"
#include "fixture.h"
#include "vertexerr.h"

#define W 256
#define H 256

typedef struct scn {
    scene_t scene;
    camera_t cam;
    screen_scene_t ss;
} scn_t;

/* The scene (built-in name or random:N:SEED) from camera_default_view at W x H. */
static void scn_setup(scn_t *s, const char *name)
{
    memset(s, 0, sizeof *s);
    pl_diag_t d = {0};
    assert_int_equal(scene_load(name, &s->scene, &d), PL_OK);
    view_t v;
    memset(&v, 0, sizeof v);
    v.width = W;
    v.height = H;
    camera_default_view(&s->scene, &v);
    assert_int_equal(camera_init(&s->cam, &v, &d), PL_OK);
    assert_int_equal(camera_project_scene(&s->cam, &s->scene, &s->ss, &d), PL_OK);
}

static void scn_teardown(scn_t *s)
{
    screen_scene_free(&s->ss);
    scene_free(&s->scene);
}

/* ---- a sink that keeps every record ---- */
typedef struct recs {
    piece_rec_t *r;
    size_t n, cap;
} recs_t;

static void recs_sink(void *ctx, const piece_rec_t *r)
{
    recs_t *v = ctx;
    if (v->n == v->cap) {
        v->cap = v->cap ? 2 * v->cap : 4096;
        v->r = realloc(v->r, v->cap * sizeof *v->r);
        assert_non_null(v->r);
    }
    v->r[v->n++] = *r;
}

/* Renders s with eng (hw: NULL for the defaults) into *rec; st filled. */
static void render_recs(const scn_t *s, const engine_t *eng, const rtl_config_t *hw, int tick_each_cycle,
                        recs_t *rec, engine_stats_t *st)
{
    render_opts_t o;
    fixture_opts(&o, hw, tick_each_cycle, NULL, NULL);
    /* float without hw: the paper's approximation, which these tests measure */
    if (!hw)
        o.projection = RENDER_PROJ_AFFINE;
    o.on_piece = recs_sink;
    o.piece_ctx = rec;
    memset(rec, 0, sizeof *rec);
    fixture_stats(st);
    framebuffer_t fb;
    assert_int_equal(fb_alloc(&fb, W, H), PL_OK);
    pl_diag_t d = {0};
    int rc = eng->render(&s->ss, &s->cam, &o, &fb, st, &d);
    if (rc)
        print_message("# render failed: %s\n", d.msg);
    assert_int_equal(rc, PL_OK);
    fb_free(&fb);
}

/* ---- 1. the bound holds and is tight ---- */

static const char *const scenes[] = {"teapot", "teacup", "teaspoon", "random:200:3"};
static const unsigned fracs[] = {4, 6, 8, 12};
static const char *const rnd_names[] = {"trunc", "half_up", "half_even"};

typedef struct meas {
    double max_px, max_z;        /* the largest errors, pixels and zs */
    double ratio_px, ratio_z;    /* the largest error / bound at the corner's level */
    double lsb_at_max;           /* max_px in xy LSB */
    int level_max;               /* deepest record level */
    uint64_t corners, skipped;
} meas_t;

/* Every approx sample of rtl's records against the bound at ul + vl. */
static void measure_rtl(const scn_t *s, const rtl_config_t *hw, meas_t *m)
{
    recs_t rec;
    engine_stats_t st;
    render_recs(s, &engine_rtl, hw, 0, &rec, &st);
    /* The bound assumes in-range values: nothing saturated. */
    for (int k = 0; k < 4; k++)
        assert_int_equal(fixture_rtl(&st)->fmt_overflow[k], 0);
    assert_int_equal(fixture_rtl(&st)->hw.datapath_overflow, 0);
    assert_int_equal(rec.n, st.flat_pieces);
    vertex_err_t ve;
    vertex_err_init(&ve, &s->scene, &s->cam);
    memset(m, 0, sizeof *m);
    double lsb = ldexp(1.0, -(int)hw->xy.frac_bits);
    for (size_t n = 0; n < rec.n; n++) {
        const piece_rec_t *r = &rec.r[n];
        int level = r->ul + r->vl;
        size_t a = ve.approx_px.n;
        vertex_err_sink(&ve, r);
        double bpx = vertex_err_bound_px(hw, level), bz = vertex_err_bound_z(hw, level);
        for (size_t q = a; q < ve.approx_px.n; q++) {
            double epx = ve.approx_px.v[q], ez = ve.approx_z.v[q];
            /* 1e-6 LSB: the double reference's own rounding */
            if (epx > bpx * (1.0 + 1e-6) || ez > bz * (1.0 + 1e-6))
                fail_msg("pid %u box (%u,%u)/2^(%u,%u) level %d: error %.4f LSB xy (bound %.3f), %.4f LSB z "
                         "(bound %.3f)",
                         r->pid, r->u0, r->v0, r->ul, r->vl, level, epx / lsb, bpx / lsb,
                         ldexp(ez, (int)hw->z.frac_bits), ldexp(bz, (int)hw->z.frac_bits));
            m->ratio_px = fmax(m->ratio_px, epx / bpx);
            m->ratio_z = fmax(m->ratio_z, ez / bz);
            m->max_px = fmax(m->max_px, epx);
            m->max_z = fmax(m->max_z, ez);
        }
        if (level > m->level_max)
            m->level_max = level;
    }
    assert_false(ve.oom);
    assert_int_equal(ve.bad_records, 0);
    m->corners = ve.approx_px.n;
    m->skipped = ve.approx_skipped;
    m->lsb_at_max = m->max_px / lsb;
    assert_true(m->corners > 0);
    vertex_err_free(&ve);
    free(rec.r);
}

static void test_bound_holds(void **state)
{
    (void)state;
    double worst = 0.0, worst_mode[3] = {0, 0, 0}, worst_z = 0.0;
    for (size_t sc = 0; sc < sizeof scenes / sizeof scenes[0]; sc++) {
        scn_t s;
        scn_setup(&s, scenes[sc]);
        for (int r = FX_TRUNC; r <= FX_HALF_EVEN; r++)
            for (size_t f = 0; f < sizeof fracs / sizeof fracs[0]; f++) {
                rtl_config_t hw;
                rtl_config_default(&hw);
                hw.su_projection = RTL_PROJ_AFFINE; /* the paper's mode: these values */
                hw.su_rounding = (fx_round_t)r;
                hw.xy.frac_bits = (uint8_t)fracs[f];
                meas_t m;
                measure_rtl(&s, &hw, &m);
                print_message("# %-12s %-9s xy_frac %2u: max level %2d, worst %6.3f LSB xy (bound at the max level %6.2f), "
                              "worst/bound %.3f xy %.3f z; %llu corners, %llu skipped (near plane)\n",
                              scenes[sc], rnd_names[r], fracs[f], m.level_max, m.lsb_at_max,
                              vertex_err_bound_px(&hw, m.level_max) * ldexp(1.0, (int)fracs[f]), m.ratio_px,
                              m.ratio_z, (unsigned long long)m.corners, (unsigned long long)m.skipped);
                worst = fmax(worst, m.ratio_px);
                worst_mode[r] = fmax(worst_mode[r], m.ratio_px);
                worst_z = fmax(worst_z, m.ratio_z);
            }
        scn_teardown(&s);
    }
    print_message("# worst error / bound: trunc %.3f, half_up %.3f, half_even %.3f; z %.3f\n", worst_mode[0],
                  worst_mode[1], worst_mode[2], worst_z);
    /* Tight: the bound is within a factor 4 of what the datapath does. */
    assert_true(worst >= 0.25);
    assert_true(worst <= 1.0);
}

/* ---- 2. the float reference ---- */

static void test_float_is_the_approximation(void **state)
{
    (void)state;
    const char *const names[] = {"teapot", "random:200:3"};
    for (int sc = 0; sc < 2; sc++) {
        scn_t s;
        scn_setup(&s, names[sc]);
        vertex_err_t ve;
        vertex_err_init(&ve, &s.scene, &s.cam);
        render_opts_t o;
        render_opts_default(&o);
        o.projection = RENDER_PROJ_AFFINE; /* the paper's approximation */
        o.on_piece = vertex_err_sink;
        o.piece_ctx = &ve;
        framebuffer_t fb;
        engine_stats_t st;
        fixture_stats(&st);
        assert_int_equal(fb_alloc(&fb, W, H), PL_OK);
        assert_int_equal(engine_float.render(&s.ss, &s.cam, &o, &fb, &st, NULL), PL_OK);
        assert_false(ve.oom);
        assert_int_equal(ve.bad_records, 0);
        assert_int_equal(ve.pieces, st.flat_pieces);
        assert_true(ve.approx_px.n > 0);
        print_message("# float %-12s %llu corners: vs approx max %.3g px, %.3g z; vs true max %.4f px "
                      "(mean %.4f, p99 %.4f, Euclidean max %.4f), %.3g z; %llu skipped (near plane)\n",
                      names[sc], (unsigned long long)ve.corners, ve.approx_px.max, ve.approx_z.max, ve.true_px.max,
                      err_dist_mean(&ve.true_px), err_dist_p99(&ve.true_px), ve.true_l2_max, ve.true_z.max,
                      (unsigned long long)ve.approx_skipped);
        /* The reference is right: its corners are the approximated surface's. */
        assert_true(ve.approx_px.max < 1e-9);
        assert_true(ve.approx_z.max < 1e-9);
        /* ... and that surface is not the perspective image. */
        assert_true(ve.true_px.max > 1e-6);
        assert_true(ve.true_px.max < 0.25 * W); /* finite and sane */
        assert_true(ve.true_l2_max >= ve.true_px.max && ve.true_l2_max <= sqrt(2.0) * ve.true_px.max * (1 + 1e-12));
        assert_true(err_dist_p99(&ve.true_px) <= ve.true_px.max);
        fb_free(&fb);
        vertex_err_free(&ve);
        scn_teardown(&s);
    }
}

/* ---- 3. the error scales with the LSB ---- */

static void test_error_scales_with_lsb(void **state)
{
    (void)state;
    scn_t s;
    scn_setup(&s, "teapot");
    rtl_config_t hw8, hw2;
    rtl_config_default(&hw8);
    hw8.su_projection = RTL_PROJ_AFFINE; /* the paper's mode: these values */
    hw2 = hw8;
    hw2.xy.frac_bits = 2;
    meas_t m8, m2;
    measure_rtl(&s, &hw8, &m8);
    measure_rtl(&s, &hw2, &m2);
    double g = m2.max_px / m8.max_px;
    print_message("# xy_frac 8: max %.5f px (%.3f LSB, level %d); xy_frac 2: max %.5f px (%.3f LSB, level %d); "
                  "growth %.1f (2^6 = 64)\n",
                  m8.max_px, m8.lsb_at_max, m8.level_max, m2.max_px, m2.lsb_at_max, m2.level_max, g);
    assert_true(g >= 64.0 / 4 && g <= 64.0 * 4);
    scn_teardown(&s);
}

/* ---- 4. the records ---- */

static int box_valid(const piece_rec_t *r, size_t count)
{
    if (r->pid >= count || r->ul > 32 || r->vl > 32)
        return 0;
    return (double)r->u0 < ldexp(1.0, r->ul) && (double)r->v0 < ldexp(1.0, r->vl);
}

static void test_rtl_records(void **state)
{
    (void)state;
    scn_t s;
    scn_setup(&s, "teapot");
    recs_t a, b;
    engine_stats_t sa, sb;
    render_recs(&s, &engine_rtl, NULL, 0, &a, &sa);
    assert_int_equal(sa.near_splits, 0);
    assert_int_equal(fixture_rtl(&sa)->guard_splits, 0); /* so every split is SU's */
    assert_int_equal(a.n, sa.flat_pieces);
    assert_int_equal(a.n, fixture_rtl(&sa)->hw.su.quads_out);
    int lmax = 0;
    for (size_t n = 0; n < a.n; n++) {
        const piece_rec_t *r = &a.r[n];
        assert_true(box_valid(r, s.scene.count));
        int l = r->ul + r->vl;
        assert_true((uint64_t)l <= fixture_rtl(&sa)->hw.su.max_level);
        lmax = l > lmax ? l : lmax;
    }
    assert_int_equal(lmax, fixture_rtl(&sa)->hw.su.max_level);
    /* One tick per cycle: the same records in the same order (no quad is
     * skipped over or drained twice). */
    render_recs(&s, &engine_rtl, NULL, 1, &b, &sb);
    assert_int_equal(a.n, b.n);
    assert_memory_equal(a.r, b.r, a.n * sizeof *a.r);
    print_message("# rtl teapot: %zu records, max level %d\n", a.n, lmax);
    free(a.r);
    free(b.r);
    scn_teardown(&s);
}

static int boxes_overlap(const piece_rec_t *a, const piece_rec_t *b)
{
    double au0 = ldexp((double)a->u0, -a->ul), au1 = ldexp(a->u0 + 1.0, -a->ul);
    double av0 = ldexp((double)a->v0, -a->vl), av1 = ldexp(a->v0 + 1.0, -a->vl);
    double bu0 = ldexp((double)b->u0, -b->ul), bu1 = ldexp(b->u0 + 1.0, -b->ul);
    double bv0 = ldexp((double)b->v0, -b->vl), bv1 = ldexp(b->v0 + 1.0, -b->vl);
    return au0 < bu1 && bu0 < au1 && av0 < bv1 && bv0 < av1;
}

/* The boxes of one engine's records of patch 0 (the whole scene) tile [0,1]^2:
 * total area 1 (exact: dyadic) and no two overlap. */
static void check_tiling(const scn_t *s, const engine_t *eng)
{
    recs_t rec;
    engine_stats_t st;
    render_recs(s, eng, NULL, 0, &rec, &st);
    assert_int_equal(st.culled_pieces, 0); /* every piece was drawn: nothing left out of the tiling */
    assert_int_equal(rec.n, st.flat_pieces);
    assert_true(rec.n > 16);
    double area = 0.0;
    for (size_t n = 0; n < rec.n; n++) {
        assert_true(box_valid(&rec.r[n], 1));
        area += ldexp(1.0, -(rec.r[n].ul + rec.r[n].vl));
    }
    print_message("# %s: one patch in %zu pieces, total area %.17g\n", eng->name, rec.n, area);
    assert_true(area == 1.0);
    for (size_t i = 0; i < rec.n; i++)
        for (size_t j = i + 1; j < rec.n; j++)
            if (boxes_overlap(&rec.r[i], &rec.r[j]))
                fail_msg("%s: pieces %zu and %zu overlap", eng->name, i, j);
    free(rec.r);
}

static void test_pieces_tile_a_patch(void **state)
{
    (void)state;
    /* A teapot body patch alone, framed by the default view: fully visible. */
    scene_t tp;
    assert_int_equal(scene_builtin("teapot", &tp), PL_OK);
    scn_t s;
    memset(&s, 0, sizeof s);
    s.scene.count = 1;
    s.scene.z_up = tp.z_up;
    s.scene.patches = malloc(sizeof *s.scene.patches);
    assert_non_null(s.scene.patches);
    s.scene.patches[0] = tp.patches[8];
    scene_free(&tp);
    view_t v;
    memset(&v, 0, sizeof v);
    v.width = W;
    v.height = H;
    camera_default_view(&s.scene, &v);
    assert_int_equal(camera_init(&s.cam, &v, NULL), PL_OK);
    assert_int_equal(camera_project_scene(&s.cam, &s.scene, &s.ss, NULL), PL_OK);
    assert_int_equal(s.ss.count, 1);
    check_tiling(&s, &engine_float);
    check_tiling(&s, &engine_rtl);
    scn_teardown(&s);
}

/* ---- near-plane splits ---- */

/* The host piece (of camera_project_scene) holding r's box, or NULL. */
static const spatch_t *host_piece(const screen_scene_t *ss, const piece_rec_t *r)
{
    for (size_t k = 0; k < ss->count; k++) {
        const spatch_t *h = &ss->patches[k];
        if (h->pid == r->pid && h->ul <= r->ul && h->vl <= r->vl && (r->u0 >> (r->ul - h->ul)) == h->u0 &&
            (r->v0 >> (r->vl - h->vl)) == h->v0)
            return h;
    }
    return NULL;
}

/* The largest distance (max norm, pixels) of r's corners from the surface
 * of its host piece's projected control points: the approximation a
 * near-split piece is drawn from, at the box's local parameters. *levels:
 * the splits since the host piece (the engine's). */
static double host_err(const screen_scene_t *ss, const piece_rec_t *r, int *levels)
{
    const spatch_t *h = host_piece(ss, r);
    assert_non_null(h);
    *levels = r->ul + r->vl - h->ul - h->vl;
    int du = r->ul - h->ul, dv = r->vl - h->vl;
    double lu = (double)(r->u0 - (h->u0 << du)), lv = (double)(r->v0 - (h->v0 << dv));
    const double cu[4] = {lu, lu + 1, lu + 1, lu}, cv[4] = {lv, lv, lv + 1, lv + 1};
    double m = 0.0;
    for (int k = 0; k < 4; k++) {
        vec3 p = bz_eval_grid(h->s, ldexp(cu[k], -du), ldexp(cv[k], -dv));
        m = fmax(m, fmax(fabs(r->x[k] - p.x), fabs(r->y[k] - p.y)));
    }
    return m;
}

/* The eye inside the teapot, looking at the spout: patches cross the near
 * plane and camera_project_scene splits them in world space, projecting each
 * piece. Their records are left out of the approximation (counted as
 * skipped) and still carry exact boxes: each record's corners lie on its
 * host piece's projected surface at the box's parameters, within 1e-9 px for
 * float and the bound for rtl (a box off by one split would be pixels away). */
static void test_near_plane(void **state)
{
    (void)state;
    scn_t s;
    memset(&s, 0, sizeof s);
    assert_int_equal(scene_builtin("teapot", &s.scene), PL_OK);
    vec3 lo, hi;
    assert_int_equal(scene_bounds(&s.scene, &lo, &hi), PL_OK);
    view_t v;
    memset(&v, 0, sizeof v);
    v.width = W;
    v.height = H;
    camera_default_view(&s.scene, &v);
    v.eye = v3_mid(lo, hi);
    v.look_at = v3_add(v.eye, v3(3.0, 0.0, 0.0));
    assert_int_equal(camera_init(&s.cam, &v, NULL), PL_OK);
    assert_int_equal(camera_project_scene(&s.cam, &s.scene, &s.ss, NULL), PL_OK);
    assert_true(s.ss.near_splits > 0);
    /* The host pieces themselves: their corner control points are surface
     * points (projected exactly), so as records they have no true error. */
    vertex_err_t vh;
    vertex_err_init(&vh, &s.scene, &s.cam);
    for (size_t k = 0; k < s.ss.count; k++) {
        const spatch_t *h = &s.ss.patches[k];
        piece_rec_t r = {.pid = h->pid, .u0 = h->u0, .v0 = h->v0, .ul = h->ul, .vl = h->vl};
        static const int ci[4] = {0, 3, 3, 0}, cj[4] = {0, 0, 3, 3};
        for (int c = 0; c < 4; c++) {
            r.x[c] = h->s[ci[c]][cj[c]].x;
            r.y[c] = h->s[ci[c]][cj[c]].y;
            r.z[c] = h->s[ci[c]][cj[c]].z;
        }
        vertex_err_sink(&vh, &r);
    }
    print_message("# near plane: %zu host pieces, corners vs true max %.3g px, %.3g z\n", s.ss.count, vh.true_px.max,
                  vh.true_z.max);
    assert_int_equal(vh.bad_records, 0);
    assert_true(vh.true_px.max < 1e-6 && vh.true_z.max < 1e-9);
    vertex_err_free(&vh);
    for (int e = 0; e < 2; e++) {
        const engine_t *eng = e ? &engine_rtl : &engine_float;
        recs_t rec;
        engine_stats_t st;
        /* rtl: a narrow xy range, so that the host's guard band splits too */
        rtl_config_t hw;
        rtl_config_default(&hw);
        hw.su_projection = RTL_PROJ_AFFINE; /* the paper's mode: these values */
        hw.xy.int_bits = 9;
        render_recs(&s, eng, e ? &hw : NULL, 0, &rec, &st);
        if (e)
            assert_true(fixture_rtl(&st)->guard_splits > 0);
        vertex_err_t ve, vs; /* all records; those of near-split patches */
        vertex_err_init(&ve, &s.scene, &s.cam);
        vertex_err_init(&vs, &s.scene, &s.cam);
        double hmax = 0.0, hratio = 0.0;
        for (size_t n = 0; n < rec.n; n++) {
            uint64_t k0 = ve.approx_skipped;
            vertex_err_sink(&ve, &rec.r[n]);
            if (ve.approx_skipped == k0)
                continue;
            vertex_err_sink(&vs, &rec.r[n]);
            int levels;
            double he = host_err(&s.ss, &rec.r[n], &levels);
            hmax = fmax(hmax, he);
            if (e) /* the bound at the piece's SU levels, its host splits being exact */
                hratio = fmax(hratio, he / vertex_err_bound_px(&fixture_rtl(&st)->hw_cfg, levels));
        }
        assert_false(ve.oom || vs.oom);
        assert_int_equal(ve.bad_records, 0);
        print_message("# near plane, %s: %llu near splits, %llu guard splits, %llu corners, %llu skipped in approx; true max %.4f px "
                      "(near-split pieces %.4f px); approx max %.3g px; near-split pieces vs their host piece "
                      "%.3g px (%.3f of the bound)\n",
                      eng->name, (unsigned long long)st.near_splits, (unsigned long long)(e ? fixture_rtl(&st)->guard_splits : 0),
                      (unsigned long long)ve.corners,
                      (unsigned long long)ve.approx_skipped, ve.true_px.max, vs.true_px.max, ve.approx_px.max, hmax,
                      hratio);
        assert_true(ve.approx_skipped > 0 && ve.approx_skipped < ve.corners);
        assert_int_equal(ve.approx_skipped, vs.corners);
        assert_int_equal(ve.approx_px.n + ve.approx_skipped, ve.corners);
        assert_int_equal(ve.true_px.n, ve.corners);
        if (!e)
            assert_true(hmax < 1e-9);
        else
            assert_true(hratio <= 1.0 + 1e-6);
        if (!e)
            assert_true(ve.approx_px.max < 1e-9);
        else
            assert_true(ve.approx_px.max <= vertex_err_bound_px(&fixture_rtl(&st)->hw_cfg, (int)fixture_rtl(&st)->hw.su.max_level));
        vertex_err_free(&ve);
        vertex_err_free(&vs);
        free(rec.r);
    }
    scn_teardown(&s);
}

/* ---- guard-band splits ---- */

/* The teapot through a 10 degree field of view (4 times the default view's
 * scale), with a 9-bit xy integer part (|x|, |y| < 510 px): the host splits
 * patches in double until they fit, and the pieces' records must still be
 * exact. */
static void test_guard_band(void **state)
{
    (void)state;
    scn_t s;
    memset(&s, 0, sizeof s);
    assert_int_equal(scene_builtin("teapot", &s.scene), PL_OK);
    view_t v;
    memset(&v, 0, sizeof v);
    v.width = W;
    v.height = H;
    camera_default_view(&s.scene, &v);
    v.fov_deg = 4.0;
    assert_int_equal(camera_init(&s.cam, &v, NULL), PL_OK);
    assert_int_equal(camera_project_scene(&s.cam, &s.scene, &s.ss, NULL), PL_OK);
    assert_int_equal(s.ss.near_splits, 0);
    rtl_config_t hw;
    rtl_config_default(&hw);
    hw.su_projection = RTL_PROJ_AFFINE; /* the paper's mode: these values */
    hw.xy.int_bits = 9;
    meas_t m;
    recs_t rec;
    engine_stats_t st;
    render_recs(&s, &engine_rtl, &hw, 0, &rec, &st);
    assert_true(fixture_rtl(&st)->guard_splits > 0);
    assert_int_equal(fixture_rtl(&st)->guard_dropped, 0);
    free(rec.r);
    measure_rtl(&s, &hw, &m); /* every corner within the bound */
    print_message("# guard band: %llu guard splits, %llu corners; worst/bound %.3f\n",
                  (unsigned long long)fixture_rtl(&st)->guard_splits, (unsigned long long)m.corners, m.ratio_px);
    scn_teardown(&s);
}

/* ---- the distribution and the bound's arithmetic ---- */

static void test_err_dist(void **state)
{
    (void)state;
    err_dist_t d = {0};
    assert_true(err_dist_mean(&d) == 0.0 && err_dist_p99(&d) == 0.0);
    for (int k = 200; k >= 1; k--)
        err_dist_add(&d, (double)k);
    assert_true(d.max == 200.0);
    assert_true(fabs(err_dist_mean(&d) - 100.5) < 1e-12);
    assert_true(err_dist_p99(&d) == 198.0); /* nearest rank: ceil(0.99 * 200) = 198th */
    err_dist_free(&d);
    rtl_config_t c;
    rtl_config_default(&c);
    c.su_projection = RTL_PROJ_AFFINE; /* the paper's mode: these values */
    /* The interval recurrence (docs/fixed-point.md), worked by hand: one
     * split of a curve whose points all err in [-1/2, 1/2] leaves Q3 in
     * [-1/2 - 7/4, 1/2 + 7/4] for the half modes (2.5 d1 + d2 with d1, d2 of
     * half_even in [-1/2, 1/2]) and [-1/2 - 2, 1/2] for trunc. */
    assert_true(vertex_err_bound_px(&c, 0) == 0.5 / 256);
    assert_true(vertex_err_bound_px(&c, 1) == 2.25 / 256);
    assert_true(vertex_err_bound_z(&c, 1) == 2.25 / (1 << 24));
    assert_true(vertex_err_bound_px(&c, 4) <= (0.5 + 1.75 * 4) / 256); /* never looser than E + r L */
    c.zb_aa_samples = 4; /* sample units are a quarter pixel */
    assert_true(vertex_err_bound_px(&c, 1) == 2.25 / 256 / 4);
    c.zb_aa_samples = 1;
    c.su_rounding = FX_TRUNC;
    assert_true(vertex_err_bound_px(&c, 1) == 2.5 / 256);
    assert_true(vertex_err_bound_px(&c, 4) <= (0.5 + 2.0 * 4) / 256);
    /* the per-piece bound never exceeds the worst over all boxes of its level */
    for (uint32_t u = 0; u < 8; u++)
        assert_true(vertex_err_bound_lsb_box(&c, u, 3, 1, 1) <= vertex_err_bound_lsb(&c, 3, 1) + 1e-12);
    c.su_split_form = RTL_SPLIT_HALVES; /* every shift >> 1: Q3 = 2 d1 + ..., 3/2 for trunc */
    assert_true(vertex_err_bound_px(&c, 1) == 2.0 / 256);
}

/* su.projection = exact (the default): every corner of the tea set and of
 * random patches, against the true image, within its own bound through the
 * divide (vertex_err_corner_bound), at 8 and 6 fraction bits. */
static void test_bound_holds_exact(void **state)
{
    (void)state;
    const unsigned fr[] = {8, 6};
    for (size_t sc = 0; sc < sizeof scenes / sizeof scenes[0]; sc++)
        for (int f = 0; f < 2; f++)
            for (int rnd = 0; rnd < 3; rnd++) {
                scn_t s;
                scn_setup(&s, scenes[sc]);
                rtl_config_t hw;
                rtl_config_default(&hw);
                hw.xy.frac_bits = (uint8_t)fr[f];
                hw.su_rounding = (fx_round_t)rnd;
                recs_t rec;
                engine_stats_t st;
                render_recs(&s, &engine_rtl, &hw, 0, &rec, &st);
                vertex_err_t ve;
                vertex_err_init(&ve, &s.scene, &s.cam);
                ve.exact = 1;
                double worst = 0.0, ratio = 0.0;
                for (size_t n = 0; n < rec.n; n++) {
                    size_t a = ve.approx_px.n;
                    vertex_err_sink(&ve, &rec.r[n]);
                    assert_int_equal(ve.approx_px.n, a + 4);
                    for (int k = 0; k < 4; k++) {
                        double bpx, bz;
                        vertex_err_corner_bound(&hw, &rec.r[n], k, &bpx, &bz);
                        double e = ve.approx_px.v[a + (size_t)k], ez = ve.approx_z.v[a + (size_t)k];
                        if (e > bpx * (1.0 + 1e-6) || ez > bz * (1.0 + 1e-6))
                            fail_msg("%s frac %u rounding %d: corner error %.5g px (bound %.5g), z %.3g (bound %.3g)",
                                     scenes[sc], fr[f], rnd, e, bpx, ez, bz);
                        worst = fmax(worst, e);
                        ratio = fmax(ratio, e / bpx);
                    }
                }
                print_message("# exact %-12s frac %u %-9s: %llu corners vs true max %.4f px, worst/bound %.2f\n",
                              scenes[sc], fr[f], rnd_names[rnd], (unsigned long long)ve.corners, worst, ratio);
                assert_true(ve.corners > 0);
                assert_true(ratio > 0.05); /* the bound is not vacuous */
                vertex_err_free(&ve);
                free(rec.r);
                scn_teardown(&s);
            }
}

PL_TEST_MAIN(NULL, NULL, test_err_dist, test_bound_holds, test_bound_holds_exact, test_float_is_the_approximation,
             test_error_scales_with_lsb, test_rtl_records, test_pieces_tile_a_patch, test_near_plane, test_guard_band)
