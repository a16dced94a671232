/* compare.c - one engine's frame against a reference frame (see compare.h).
 *
 * Three renders at most, all of the same projected scene and camera:
 *   the engine     with a piece sink: its vertex errors and deepest level;
 *   the reference  (float or raycast): the pixels to compare against;
 *   engine float   with a piece sink, for the projection error, only when
 *                  neither of the two above is float (float's corners
 *                  against the true image are the paper's projection
 *                  approximation; the engine's own, when it is float).
 *
 * Heat map legend (one RGB pixel per frame pixel, same size as the frame):
 *   black        both empty
 *   dark grey    both cover and agree: |dz| <= CMP_DZ_TOL and every channel
 *                within CMP_RGB_TOL levels
 *   green        the engine only
 *   magenta      the reference only (a coverage mismatch)
 *   red          a crack: reference only, and the engine covers >= 3 of the
 *                4 neighbours
 *   yellow       both cover, |dz| > CMP_DZ_TOL; brighter is larger, full at
 *                1000 * CMP_DZ_TOL (log scale)
 *   blue         both cover, depth agrees, a channel differs by more than
 *                CMP_RGB_TOL; brighter is larger, full at 64 levels
 */
#include "compare.h"

#include <errno.h>
#include <json-c/json.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fileio.h"
#include "image.h"
#include "stats.h"
#include "vertexerr.h"

#define CMP_DZ_TOL 1e-4  /* depth agreement, zs units */
#define CMP_RGB_TOL 2    /* colour agreement, 8-bit levels per channel */
#define CMP_PSNR_INF 999.0 /* written for +inf (identical pixels) */

static const char *const cmp_legend =
    "heat map: black both empty, dark grey agree, green engine only, magenta reference only, red crack,\n"
    "            yellow depth error > 1e-4 (log scale), blue shading difference > 2 levels";

/* fx_round_t by name, as in the hardware description's su.rounding. */
static const char *cmp_round_name(fx_round_t r)
{
    switch (r) {
    case FX_TRUNC: return "trunc";
    case FX_HALF_UP: return "half_up";
    case FX_HALF_EVEN: return "half_even";
    }
    return "?";
}

/* A piece sink that notes the deepest level (ul + vl: splits from the source
 * patch) and hands the record on to the vertex errors. */
typedef struct cmp_sink {
    vertex_err_t ve;
    int max_level;
    const rtl_config_t *hw;   /* engine rtl: check each corner against its bound */
    double bound_px, bound_z; /* the largest per-corner bound */
    uint64_t over_bound;      /* corners whose quantisation error exceeds their bound */
} cmp_sink_t;

static void cmp_on_piece(void *ctx, const piece_rec_t *r)
{
    cmp_sink_t *s = ctx;
    int level = (int)r->ul + (int)r->vl;
    if (level > s->max_level)
        s->max_level = level;
    size_t a = s->ve.approx_px.n;
    vertex_err_sink(&s->ve, r);
    if (!s->hw || s->ve.approx_px.n != a + 4)
        return;
    for (int k = 0; k < 4; k++) {
        double bpx, bz;
        vertex_err_corner_bound(s->hw, r, k, &bpx, &bz);
        s->bound_px = fmax(s->bound_px, bpx);
        s->bound_z = fmax(s->bound_z, bz);
        /* 1e-6: the double reference's own rounding */
        if (s->ve.approx_px.v[a + (size_t)k] > bpx * (1.0 + 1e-6) + 1e-9 ||
            s->ve.approx_z.v[a + (size_t)k] > bz * (1.0 + 1e-6) + 1e-12)
            s->over_bound++;
    }
}

static double cmp_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int cmp_render(const engine_t *eng, const screen_scene_t *ss, const camera_t *cam, const render_opts_t *ro,
                      framebuffer_t *fb, engine_stats_t *st, pl_diag_t *d)
{
    /* The frame's limits before its allocation (engine rtl: zb.aa_samples, su.flatness_px). */
    const rtl_config_t *hw = (eng->caps & ENGINE_CAP_HW) && rtl_opts_of(ro) ? rtl_opts_of(ro)->hw : NULL;
    int lim = hw ? engine_check_frame(cam->v.width, cam->v.height, hw->zb_aa_samples, hw->su_flatness_px, d)
                 : engine_check_frame(cam->v.width, cam->v.height, ro->aa, ro->flat_tol, d);
    if (lim)
        return lim;
    if (fb_alloc(fb, cam->v.width, cam->v.height))
        return pl_diag_set(d, PL_ERR_NOMEM, NULL, 0, "cannot allocate a %dx%d framebuffer", cam->v.width,
                           cam->v.height);
    engine_ext_t *ext = st->ext;
    memset(st, 0, sizeof *st);
    st->ext = ext;
    int rc = eng->render(ss, cam, ro, fb, st, d);
    if (rc && d && !d->msg[0])
        pl_diag_set(d, rc, NULL, 0, "engine %s: %s", eng->name, pl_strerror(rc));
    return rc;
}

static uint8_t cmp_level(double t) /* t in [0, 1] -> 96..255 */
{
    t = t < 0.0 ? 0.0 : t > 1.0 ? 1.0 : t;
    return (uint8_t)(96.0 + 159.0 * t + 0.5);
}

/* The pixel metrics, and the heat map into heat (w*h*3) when not NULL. */
static void cmp_pixels(const framebuffer_t *fe, const framebuffer_t *fr, compare_result_t *r, uint8_t *heat)
{
    const int w = fe->width, h = fe->height;
    uint64_t both = 0;
    double dz_sum = 0.0, sse = 0.0;
    for (int y = 0; y < h; y++) {
        for (int x = 0; x < w; x++) {
            size_t k = (size_t)y * (size_t)w + (size_t)x;
            int ce = fe->mask[k] != 0, cr = fr->mask[k] != 0;
            uint8_t rgb[3] = {0, 0, 0};
            r->covered_pixels += (uint64_t)ce;
            r->ref_covered_pixels += (uint64_t)cr;
            if (ce != cr) {
                r->mismatch_pixels++;
                int edge = 0;
                for (int dy = -1; dy <= 1 && !edge; dy++)
                    for (int dx = -1; dx <= 1 && !edge; dx++) {
                        int nx = x + dx, ny = y + dy;
                        if (nx >= 0 && nx < w && ny >= 0 && ny < h)
                            edge = (fr->mask[(size_t)ny * (size_t)w + (size_t)nx] != 0) != cr;
                    }
                if (edge)
                    r->mismatch_silhouette++;
                else
                    r->mismatch_interior++;
                if (ce) {
                    rgb[1] = 200;
                } else {
                    int n4 = (x > 0 && fe->mask[k - 1]) + (x + 1 < w && fe->mask[k + 1]) +
                             (y > 0 && fe->mask[k - (size_t)w]) + (y + 1 < h && fe->mask[k + (size_t)w]);
                    if (n4 >= 3) {
                        r->crack_pixels++;
                        rgb[0] = 255;
                    } else {
                        rgb[0] = rgb[2] = 255;
                    }
                }
            } else if (ce) {
                both++;
                double dz = fabs((double)fe->depth[k] - (double)fr->depth[k]);
                dz_sum += dz;
                if (dz > r->depth_err_max)
                    r->depth_err_max = dz;
                int dmax = 0;
                for (int c = 0; c < 3; c++) {
                    int dc = abs((int)fe->rgb[3 * k + (size_t)c] - (int)fr->rgb[3 * k + (size_t)c]);
                    sse += (double)dc * dc;
                    dmax = dc > dmax ? dc : dmax;
                }
                if (dmax > r->max_abs_diff)
                    r->max_abs_diff = dmax;
                if (dz > CMP_DZ_TOL) {
                    rgb[0] = rgb[1] = cmp_level(log10(dz / CMP_DZ_TOL) / 3.0);
                } else if (dmax > CMP_RGB_TOL) {
                    rgb[2] = cmp_level((dmax - CMP_RGB_TOL) / (64.0 - CMP_RGB_TOL));
                } else {
                    rgb[0] = rgb[1] = rgb[2] = 64;
                }
            }
            if (heat)
                memcpy(heat + 3 * k, rgb, 3);
        }
    }
    r->depth_err_mean = both ? dz_sum / (double)both : 0.0;
    /* MSE over the three channels of the pixels both cover; no difference at
     * all (including nothing to compare) is +inf. */
    r->psnr_db = sse > 0.0 ? 10.0 * log10(255.0 * 255.0 / (sse / (3.0 * (double)both))) : INFINITY;
}

void compare_frames(const framebuffer_t *fe, const framebuffer_t *fr, compare_result_t *r)
{
    memset(r, 0, sizeof *r);
    r->width = fe->width;
    r->height = fe->height;
    cmp_pixels(fe, fr, r, NULL);
}

int compare_run(const scene_t *scene, const camera_t *cam, const compare_opts_t *o, compare_result_t *r,
                const char *heatmap_path, pl_diag_t *d)
{
    double t0 = cmp_now();
    const engine_t *eng = o->engine ? o->engine : &engine_rtl;
    const engine_t *ref = o->against ? o->against : &engine_raycast;
    rtl_config_t hw;
    if (o->hw)
        hw = *o->hw;
    else
        rtl_config_default(&hw);
    double tol = o->flat_tol > 0.0 ? o->flat_tol : 0.5;

    memset(r, 0, sizeof *r);
    r->width = cam->v.width;
    r->height = cam->v.height;

    screen_scene_t ss;
    int rc = camera_project_scene(cam, scene, &ss, d);
    if (rc)
        return rc;
    framebuffer_t fe = {0}, fr = {0}, ff = {0};
    engine_stats_t rst = {0}, fst = {0};
    cmp_sink_t es = {0}, fs = {0};
    vertex_err_init(&es.ve, scene, cam);
    vertex_err_init(&fs.ve, scene, cam);
    /* Only rtl and float subdivide the homogeneous points; the others draw
     * the projected-control-point surface (their approx_* measure that). */
    es.ve.exact = hw.su_projection == RTL_PROJ_EXACT && (eng->caps & ENGINE_CAP_PROJECTION);
    fs.ve.exact = hw.su_projection == RTL_PROJ_EXACT;
    if (eng->caps & ENGINE_CAP_HW)
        es.hw = &hw;

    render_opts_t ro;
    render_opts_default(&ro);
    rtl_opts_t rx;
    rtl_opts_apply(&ro, &rx, &hw); /* --projection, --aa and zb.merge_depth set both engines */
    ro.flat_tol = tol;
    if (o->shade) { /* the same model and material for the engine and the reference */
        ro.shading = o->shade->model;
        ro.reflectance = o->shade->s;
        ro.gloss = o->shade->g;
        ro.exponent = o->shade->n;
    }
    /* --aa: engines float and rtl anti-alias alike; raycast ignores it */
    ro.on_piece = cmp_on_piece;
    ro.piece_ctx = &es;
    /* --visibility, --alpha (docs/visibility.md); alpha 0 (zero-initialised options) is opaque */
    ro.visibility = o->visibility;
    ro.alpha = o->alpha > 0.0 ? o->alpha : 1.0;
    rtl_stats_attach(&r->st, &r->rtl);
    if ((rc = cmp_render(eng, &ss, cam, &ro, &fe, &r->st, d)))
        goto done;
    r->st.ext = NULL; /* r->rtl stands for itself: r may be copied */
    ro.cull_backfaces = 0; /* --cull-backfaces: the engine's; the reference draws every piece */

    /* The reference; float also gives the projection error. */
    const cmp_sink_t *proj = eng == &engine_float ? &es : NULL;
    ro.on_piece = NULL;
    ro.piece_ctx = NULL;
    if (ref == &engine_float && !proj) {
        ro.on_piece = cmp_on_piece;
        ro.piece_ctx = &fs;
        proj = &fs;
    }
    if (!(ref->caps & ENGINE_CAP_VIS)) { /* the ground truth is opaque and has no scan lines */
        ro.visibility = VIS_ZBUFFER;
        ro.alpha = 1.0;
    }
    if ((rc = cmp_render(ref, &ss, cam, &ro, &fr, &rst, d)))
        goto done;
    if (!proj) {
        ro.on_piece = cmp_on_piece;
        ro.piece_ctx = &fs;
        proj = &fs;
        if ((rc = cmp_render(&engine_float, &ss, cam, &ro, &ff, &fst, d)))
            goto done;
    }
    if (es.ve.oom || fs.ve.oom) {
        rc = pl_diag_set(d, PL_ERR_NOMEM, NULL, 0, "out of memory recording the vertex errors");
        goto done;
    }

    /* Vertex errors of the engine's pieces. */
    r->pieces = es.ve.pieces;
    r->vertex_err_max_px = es.ve.true_px.max;
    r->vertex_err_mean_px = err_dist_mean(&es.ve.true_px);
    r->vertex_err_p99_px = err_dist_p99(&es.ve.true_px);
    r->quant_err_max_px = es.ve.approx_px.max;
    r->quant_err_mean_px = err_dist_mean(&es.ve.approx_px);
    r->quant_err_p99_px = err_dist_p99(&es.ve.approx_px);
    r->vertex_err_max_z = es.ve.true_z.max;
    r->quant_err_max_z = es.ve.approx_z.max;
    r->proj_err_max_px = proj->ve.true_px.max;
    /* The deepest level drawn; an engine that recorded no pieces reports its
     * own deepest subdivision level. */
    r->max_level = es.ve.pieces ? es.max_level : (int)r->st.max_depth;
    if (r->rtl.ext.filled) {
        /* The largest per-corner bound (its own ul, vl; exact: through the
         * divide at its H), and the corners beyond their own bound. */
        r->vertex_err_bound_px = es.bound_px;
        r->vertex_err_bound_z = es.bound_z;
        r->bound_violations = es.over_bound;
    }

    uint8_t *heat = NULL;
    if (heatmap_path) {
        heat = malloc((size_t)fe.width * (size_t)fe.height * 3);
        if (!heat) {
            rc = pl_diag_set(d, PL_ERR_NOMEM, heatmap_path, 0, "out of memory");
            goto done;
        }
    }
    cmp_pixels(&fe, &fr, r, heat);
    if (heat) {
        framebuffer_t hm = {fe.width, fe.height, heat, NULL, NULL, NULL};
        rc = image_write_rgb(heatmap_path, &hm, d);
        free(heat);
    }
done:
    vertex_err_free(&es.ve);
    vertex_err_free(&fs.ve);
    fb_free(&fe);
    fb_free(&fr);
    fb_free(&ff);
    screen_scene_free(&ss);
    r->seconds = cmp_now() - t0;
    return rc;
}

static uint64_t cmp_bytes(const compare_result_t *r)
{
    uint64_t b = 0;
    if (r->rtl.ext.filled)
        for (int p = 0; p < MEM_NPORTS; p++)
            b += r->rtl.hw.mem[p].read_bytes + r->rtl.hw.mem[p].write_bytes;
    return b;
}

static uint64_t cmp_cycles(const compare_result_t *r) { return r->rtl.ext.filled ? r->rtl.hw.cycles_total : 0; }

static double cmp_psnr_num(const compare_result_t *r) { return isinf(r->psnr_db) ? CMP_PSNR_INF : r->psnr_db; }

/* The hardware description the engine used (defaults when it has none). */
static rtl_config_t cmp_hw(const compare_result_t *r, const compare_opts_t *o)
{
    rtl_config_t c;
    if (r->rtl.ext.filled)
        c = r->rtl.hw_cfg;
    else if (o->hw)
        c = *o->hw;
    else
        rtl_config_default(&c);
    return c;
}

static const char *cmp_name(const engine_t *e, const engine_t *dflt) { return (e ? e : dflt)->name; }

/* --visibility and --alpha as run (docs/visibility.md); alpha 0 means 1. */
static const char *cmp_vis_name(vis_mode_t m)
{
    return m == VIS_X_BEFORE_Z ? "x-before-z" : m == VIS_Z_BEFORE_X ? "z-before-x" : "zbuffer";
}
static double cmp_alpha(const compare_opts_t *o) { return o->alpha > 0.0 ? o->alpha : 1.0; }

static json_object *cmp_u64(uint64_t v) { return json_object_new_int64((int64_t)v); }

int compare_write_json(const char *path, const compare_result_t *r, const char *scene, const compare_opts_t *o,
                       pl_diag_t *d)
{
    rtl_config_t hw = cmp_hw(r, o);
    json_object *root = json_object_new_object();
#define U(key, v) json_object_object_add(root, key, cmp_u64(v))
#define F(key, v) json_object_object_add(root, key, json_object_new_double(v))
#define I(key, v) json_object_object_add(root, key, json_object_new_int(v))
#define S(key, v) json_object_object_add(root, key, json_object_new_string(v))
    S("scene", scene ? scene : "");
    S("engine", cmp_name(o->engine, &engine_rtl));
    S("against", cmp_name(o->against, &engine_raycast));
    I("width", r->width);
    I("height", r->height);
    I("xy_frac_bits", hw.xy.frac_bits);
    I("z_bits", hw.z.frac_bits);
    S("rounding", cmp_round_name(hw.su_rounding));
    F("flatness_px", hw.su_flatness_px);
    F("flat_tol_px", o->flat_tol > 0.0 ? o->flat_tol : 0.5);
    if (o->shade) {
        S("shading", shade_model_name(o->shade->model));
        F("reflectance", o->shade->s);
        F("gloss", o->shade->g);
        F("exponent", o->shade->n);
    }
    S("visibility", cmp_vis_name(o->visibility));
    F("alpha", cmp_alpha(o));
    U("covered_pixels", r->covered_pixels);
    U("ref_covered_pixels", r->ref_covered_pixels);
    U("mismatch_pixels", r->mismatch_pixels);
    U("mismatch_silhouette", r->mismatch_silhouette);
    U("mismatch_interior", r->mismatch_interior);
    U("crack_pixels", r->crack_pixels);
    F("depth_err_max", r->depth_err_max);
    F("depth_err_mean", r->depth_err_mean);
    F("psnr_db", cmp_psnr_num(r));
    I("max_abs_diff", r->max_abs_diff);
    U("pieces", r->pieces);
    F("vertex_err_max_px", r->vertex_err_max_px);
    F("vertex_err_mean_px", r->vertex_err_mean_px);
    F("vertex_err_p99_px", r->vertex_err_p99_px);
    F("quant_err_max_px", r->quant_err_max_px);
    F("quant_err_mean_px", r->quant_err_mean_px);
    F("quant_err_p99_px", r->quant_err_p99_px);
    F("vertex_err_max_z", r->vertex_err_max_z);
    F("quant_err_max_z", r->quant_err_max_z);
    F("vertex_err_bound_px", r->vertex_err_bound_px);
    F("vertex_err_bound_z", r->vertex_err_bound_z);
    U("bound_violations", r->bound_violations);
    F("proj_err_max_px", r->proj_err_max_px);
    I("max_level", r->max_level);
    U("cycles_total", cmp_cycles(r));
    U("bytes", cmp_bytes(r));
    F("seconds", r->seconds);
#undef U
#undef F
#undef I
#undef S
    return stats_json_out(path, root, "the comparison", d);
}

void compare_print(FILE *f, const compare_result_t *r, const char *scene, const compare_opts_t *o)
{
    rtl_config_t hw = cmp_hw(r, o);
    double ref = r->ref_covered_pixels ? (double)r->ref_covered_pixels : 1.0;
    fprintf(f, "patchline compare: scene %s, engine %s against %s, %dx%d\n", scene ? scene : "",
            cmp_name(o->engine, &engine_rtl), cmp_name(o->against, &engine_raycast), r->width, r->height);
    if (r->rtl.ext.filled)
        fprintf(f, "  hardware      xy %d.%d, z 0.%d, rounding %s, flatness %.3g px\n", hw.xy.int_bits,
                hw.xy.frac_bits, hw.z.frac_bits, cmp_round_name(hw.su_rounding), hw.su_flatness_px);
    else
        fprintf(f, "  tolerance     %.3g px\n", o->flat_tol > 0.0 ? o->flat_tol : 0.5);
    if (o->shade)
        fprintf(f, "  model         %s, s %.3g, g %.3g, n %.4g (both renders)\n", shade_model_name(o->shade->model),
                o->shade->s, o->shade->g, o->shade->n);
    if (o->visibility != VIS_ZBUFFER || cmp_alpha(o) < 1.0)
        fprintf(f, "  visibility    %s, alpha %.3g\n", cmp_vis_name(o->visibility), cmp_alpha(o));
    fprintf(f, "  coverage      engine %llu px, reference %llu px\n", (unsigned long long)r->covered_pixels,
            (unsigned long long)r->ref_covered_pixels);
    fprintf(f, "  mismatch      %llu px (%.3f%% of the reference): %llu at silhouettes, %llu interior; cracks %llu\n",
            (unsigned long long)r->mismatch_pixels, 100.0 * (double)r->mismatch_pixels / ref,
            (unsigned long long)r->mismatch_silhouette, (unsigned long long)r->mismatch_interior,
            (unsigned long long)r->crack_pixels);
    fprintf(f, "  depth error   max %.3g, mean %.3g (zs, pixels both cover)\n", r->depth_err_max, r->depth_err_mean);
    if (isinf(r->psnr_db))
        fprintf(f, "  shading       PSNR inf dB, max channel difference %d\n", r->max_abs_diff);
    else
        fprintf(f, "  shading       PSNR %.2f dB, max channel difference %d\n", r->psnr_db, r->max_abs_diff);
    fprintf(f, "  vertices      %llu pieces, deepest level %d\n", (unsigned long long)r->pieces, r->max_level);
    fprintf(f, "    vs true     max %.4g px, mean %.4g, p99 %.4g; z max %.3g\n", r->vertex_err_max_px,
            r->vertex_err_mean_px, r->vertex_err_p99_px, r->vertex_err_max_z);
    fprintf(f, "    quantised   max %.4g px, mean %.4g, p99 %.4g; z max %.3g\n", r->quant_err_max_px,
            r->quant_err_mean_px, r->quant_err_p99_px, r->quant_err_max_z);
    if (r->rtl.ext.filled)
        fprintf(f, "    bound       %.4g px, z %.3g (level %d)\n", r->vertex_err_bound_px, r->vertex_err_bound_z,
                r->max_level);
    fprintf(f, "  projection    float's corners vs true: max %.4g px\n", r->proj_err_max_px);
    if (r->rtl.ext.filled)
        fprintf(f, "  cost          %llu cycles, %llu bytes of memory traffic\n", (unsigned long long)cmp_cycles(r),
                (unsigned long long)cmp_bytes(r));
    fprintf(f, "  time          %.3f s\n", r->seconds);
    fprintf(f, "  %s\n", cmp_legend);
}

void compare_csv_header(FILE *f)
{
    fputs("covered_pixels,ref_covered_pixels,mismatch_pixels,mismatch_silhouette,mismatch_interior,"
          "crack_pixels,depth_err_max,depth_err_mean,psnr_db,max_abs_diff,pieces,vertex_err_max_px,"
          "vertex_err_mean_px,vertex_err_p99_px,quant_err_max_px,quant_err_mean_px,quant_err_p99_px,"
          "vertex_err_max_z,quant_err_max_z,vertex_err_bound_px,vertex_err_bound_z,proj_err_max_px,max_level,"
          "cycles_total,bytes,seconds\n",
          f);
}

void compare_csv_row(FILE *f, const compare_result_t *r)
{
    fprintf(f, "%llu,%llu,%llu,%llu,%llu,%llu,%.9g,%.9g,%.6g,%d,%llu,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,"
               "%.9g,%.9g,%.9g,%d,%llu,%llu,%.6f\n",
            (unsigned long long)r->covered_pixels, (unsigned long long)r->ref_covered_pixels,
            (unsigned long long)r->mismatch_pixels, (unsigned long long)r->mismatch_silhouette,
            (unsigned long long)r->mismatch_interior, (unsigned long long)r->crack_pixels, r->depth_err_max,
            r->depth_err_mean, cmp_psnr_num(r), r->max_abs_diff, (unsigned long long)r->pieces,
            r->vertex_err_max_px, r->vertex_err_mean_px, r->vertex_err_p99_px, r->quant_err_max_px,
            r->quant_err_mean_px, r->quant_err_p99_px, r->vertex_err_max_z, r->quant_err_max_z,
            r->vertex_err_bound_px, r->vertex_err_bound_z, r->proj_err_max_px, r->max_level,
            (unsigned long long)cmp_cycles(r), (unsigned long long)cmp_bytes(r), r->seconds);
}
