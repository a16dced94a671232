/* vertexerr.c - exact vertex errors of the flat pieces an engine drew (see
 * vertexerr.h), and the analytical bound on the rtl datapath's quantisation
 * error (derived in docs/fixed-point.md).
 *
 * Both references are evaluated in double at the corners' exact dyadic
 * parameters, from the ORIGINAL object-space patch: no subdivision is
 * repeated here, so an error in an engine's splitting or in its bookkeeping
 * of the parameter range shows as a vertex error.
 */
#include "vertexerr.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bezier.h"

/* ---- distributions ---- */

/* On an allocation failure the sample is dropped whole (n, sum and max stay
 * consistent); vertex_err_sink notices and sets oom. */
void err_dist_add(err_dist_t *d, double x)
{
    if (d->n == d->cap) {
        size_t nc = d->cap ? d->cap * 2 : 1024;
        double *nv = nc > d->cap ? realloc(d->v, nc * sizeof *nv) : NULL;
        if (!nv)
            return;
        d->v = nv;
        d->cap = nc;
    }
    d->v[d->n++] = x;
    d->sum += x;
    if (x > d->max)
        d->max = x;
}

double err_dist_mean(const err_dist_t *d) { return d->n ? d->sum / (double)d->n : 0.0; }

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Nearest rank: the smallest sample with at least 99% of the samples at or below it. */
double err_dist_p99(err_dist_t *d)
{
    if (d->n == 0)
        return 0.0;
    qsort(d->v, d->n, sizeof *d->v, cmp_double);
    size_t rank = (size_t)ceil(0.99 * (double)d->n); /* 1 .. n */
    if (rank < 1)
        rank = 1;
    return d->v[rank - 1];
}

void err_dist_free(err_dist_t *d)
{
    free(d->v);
    memset(d, 0, sizeof *d);
}

/* ---- the references ---- */

void vertex_err_init(vertex_err_t *ve, const scene_t *scene, const camera_t *cam)
{
    memset(ve, 0, sizeof *ve);
    ve->scene = scene;
    ve->cam = cam;
}

void vertex_err_free(vertex_err_t *ve)
{
    err_dist_free(&ve->true_px);
    err_dist_free(&ve->true_z);
    err_dist_free(&ve->approx_px);
    err_dist_free(&ve->approx_z);
    free(ve->proj);
    free(ve->proj_state);
    ve->proj = NULL;
    ve->proj_state = NULL;
}

/* The projected control points of source patch pid, computed once, exactly as
 * camera_project_scene projects a patch it does not split (camera_to_eye, then
 * camera_eye_to_screen), so for such a patch the engines' level-0 control
 * points are these very doubles. NULL when some control point lies behind the
 * near plane (the patch was split in world space: no single projected grid
 * describes what was drawn) or the cache cannot be allocated (oom set). */
static const vec3 (*projected(vertex_err_t *ve, uint32_t pid))[4]
{
    if (!ve->proj) {
        ve->proj = malloc(ve->scene->count * sizeof *ve->proj);
        ve->proj_state = calloc(ve->scene->count, 1);
        if (!ve->proj || !ve->proj_state) {
            free(ve->proj);
            free(ve->proj_state);
            ve->proj = NULL;
            ve->proj_state = NULL;
            ve->oom = 1;
            return NULL;
        }
    }
    if (ve->proj_state[pid] == 0) {
        const patch_t *pt = &ve->scene->patches[pid];
        uint8_t state = 1;
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) {
                vec3 e = camera_to_eye(ve->cam, pt->p[i][j]);
                if (e.z >= ve->cam->znear)
                    ve->proj[pid][i][j] = camera_eye_to_screen(ve->cam, e);
                else
                    state = 2;
            }
        ve->proj_state[pid] = state;
    }
    return ve->proj_state[pid] == 1 ? (const vec3(*)[4])ve->proj[pid] : NULL;
}

/* A dyadic box within [0,1]^2 that a uint32 offset represents exactly. */
static int range_ok(const piece_rec_t *r)
{
    if (r->ul > 32 || r->vl > 32)
        return 0;
    return (r->ul == 32 || r->u0 < (UINT64_C(1) << r->ul)) && (r->vl == 32 || r->v0 < (UINT64_C(1) << r->vl));
}

/* Adds one corner's error against reference point t; returns 0, or -1 when a
 * sample was dropped for lack of memory. */
static int add_err(err_dist_t *px, err_dist_t *z, double *l2max, const piece_rec_t *r, int k, vec3 t)
{
    double dx = r->x[k] - t.x, dy = r->y[k] - t.y;
    size_t n0 = px->n, n1 = z->n;
    err_dist_add(px, fmax(fabs(dx), fabs(dy)));
    err_dist_add(z, fabs(r->z[k] - t.z));
    *l2max = fmax(*l2max, hypot(dx, dy));
    return px->n == n0 + 1 && z->n == n1 + 1 ? 0 : -1;
}

void vertex_err_sink(void *ctx, const piece_rec_t *r)
{
    vertex_err_t *ve = ctx;
    if (!ve->scene || r->pid >= ve->scene->count || !range_ok(r)) {
        ve->bad_records++;
        return;
    }
    ve->pieces++;
    const patch_t *pt = &ve->scene->patches[r->pid];
    const vec3(*g)[4] = ve->exact ? NULL : projected(ve, r->pid);
    /* Exact in double: ul, vl <= 32. */
    double ulo = ldexp((double)r->u0, -(int)r->ul), uhi = ldexp((double)r->u0 + 1.0, -(int)r->ul);
    double vlo = ldexp((double)r->v0, -(int)r->vl), vhi = ldexp((double)r->v0 + 1.0, -(int)r->vl);
    const double cu[4] = {ulo, uhi, uhi, ulo}, cv[4] = {vlo, vlo, vhi, vhi};
    for (int k = 0; k < 4; k++) {
        ve->corners++;
        /* True: the surface point through the real perspective. The piece
         * drawn lies in front of the near plane (its world control points do,
         * and the surface is within their hull), so e.z < znear is rounding
         * only: clamped, as camera_eye_to_screen requires e.z >= znear. */
        vec3 e = camera_to_eye(ve->cam, bz_eval_grid(pt->p, cu[k], cv[k]));
        if (!(e.z >= ve->cam->znear))
            e.z = ve->cam->znear;
        vec3 t = camera_eye_to_screen(ve->cam, e);
        if (add_err(&ve->true_px, &ve->true_z, &ve->true_l2_max, r, k, t))
            ve->oom = 1;
        if (ve->exact) {
            if (add_err(&ve->approx_px, &ve->approx_z, &ve->approx_l2_max, r, k, t))
                ve->oom = 1;
            continue;
        }
        if (!g) {
            ve->approx_skipped++;
            continue;
        }
        if (add_err(&ve->approx_px, &ve->approx_z, &ve->approx_l2_max, r, k, bz_eval_grid(g, cu[k], cv[k])))
            ve->oom = 1;
    }
}

/* ---- the bound (docs/fixed-point.md, "The bound") ----
 * Signed error intervals per control-point position, in LSB, propagated
 * through the split's add/shift network by interval arithmetic (every
 * coefficient is positive, so a*[lo, hi] = [a lo, a hi]); each rounded shift
 * adds its own error interval:
 *   trunc      >> 1: [-1/2, 0]   >> 2: [-3/4, 0]
 *   half_up    >> 1: [0, 1/2]    >> 2: [-1/4, 1/2]
 *   half_even  >> 1: [-1/2, 1/2] >> 2: [-1/2, 1/2]
 * A piece made by a split is either half, so a position's interval after the
 * split is the hull of both halves'. B(a, b), the intervals after a splits in
 * u and b in v in any order, is the hull of the two ways to get there. The
 * host's round-to-nearest quantisation starts every position at [-1/2, 1/2].
 * Sound: each step only widens what the datapath can do. A corner's interval
 * only grows from B(a, b) to B(a + 1, b) (a corner of a half is the parent's
 * corner or the new Q3 = R0, and the hull keeps both), so host splits in
 * double, counted in ul and vl, only loosen it. */
typedef struct ivl { double lo, hi; } ivl_t;

static ivl_t iv_add(ivl_t a, ivl_t b) { return (ivl_t){a.lo + b.lo, a.hi + b.hi}; }
static ivl_t iv_scale(ivl_t a, double k) { return (ivl_t){a.lo * k, a.hi * k}; }
static ivl_t iv_hull(ivl_t a, ivl_t b) { return (ivl_t){fmin(a.lo, b.lo), fmax(a.hi, b.hi)}; }

static void shift_err(fx_round_t r, ivl_t *d1, ivl_t *d2)
{
    switch (r) {
    case FX_TRUNC: *d1 = (ivl_t){-0.5, 0.0}; *d2 = (ivl_t){-0.75, 0.0}; break;
    case FX_HALF_UP: *d1 = (ivl_t){0.0, 0.5}; *d2 = (ivl_t){-0.25, 0.5}; break;
    default: *d1 = (ivl_t){-0.5, 0.5}; *d2 = (ivl_t){-0.5, 0.5}; break;
    }
}

/* One curve's positions e[0..3] -> half `half` (0 lo, 1 hi), or with half < 0
 * the hull of both halves' positions. */

static void curve_step_half(const rtl_config_t *c, const ivl_t e[4], ivl_t out[4], int half)
{
    ivl_t d1, d2;
    shift_err(c->su_rounding, &d1, &d2);
    ivl_t q1 = iv_add(iv_scale(iv_add(e[0], e[1]), 0.5), d1), r2 = iv_add(iv_scale(iv_add(e[2], e[3]), 0.5), d1);
    ivl_t m, q2, r1;
    if (c->su_split_form == RTL_SPLIT_HALVES) {
        m = iv_add(iv_scale(iv_add(e[1], e[2]), 0.5), d1);
        q2 = iv_add(iv_scale(iv_add(q1, m), 0.5), d1);
        r1 = iv_add(iv_scale(iv_add(m, r2), 0.5), d1);
    } else {
        m = iv_add(iv_scale(iv_add(e[1], e[2]), 0.25), d2);
        q2 = iv_add(iv_add(iv_scale(q1, 0.5), d1), m);
        r1 = iv_add(iv_add(iv_scale(r2, 0.5), d1), m);
    }
    ivl_t q3 = iv_add(iv_scale(iv_add(q2, r1), 0.5), d1);
    if (half == 0) { /* lo: e0, q1, q2, q3 */
        out[0] = e[0], out[1] = q1, out[2] = q2, out[3] = q3;
        return;
    }
    if (half == 1) { /* hi: q3, r1, r2, e3 */
        out[0] = q3, out[1] = r1, out[2] = r2, out[3] = e[3];
        return;
    }
    out[0] = iv_hull(e[0], q3); /* lo: e0, q1, q2, q3; hi: q3, r1, r2, e3 */
    out[1] = iv_hull(q1, r1);
    out[2] = iv_hull(q2, r2);
    out[3] = iv_hull(q3, e[3]);
}

static void grid_step_half(const rtl_config_t *c, const ivl_t in[4][4], int dir, int half, ivl_t out[4][4])
{
    for (int t = 0; t < 4; t++) {
        ivl_t e[4], o[4];
        for (int k = 0; k < 4; k++)
            e[k] = dir == 0 ? in[k][t] : in[t][k];
        curve_step_half(c, e, o, half);
        for (int k = 0; k < 4; k++) {
            if (dir == 0)
                out[k][t] = o[k];
            else
                out[t][k] = o[k];
        }
    }
}

#define VB_MAX 64 /* levels per direction tabulated; beyond: the level-(VB_MAX-1) growth continued */

/* The largest |corner error| in LSB after a splits in u and b in v. */
/* The DP over (i, j) <= (A, B), two rows kept: with box, the i-th u split
 * took half bit (A - i) of u0 (v likewise), else the hull of both halves.
 * Returns the largest |end| of the corners' intervals. A, B < VB_MAX. */
static double bound_dp(const rtl_config_t *c, int A, int B, int box, uint32_t u0, uint32_t v0)
{
    static __thread ivl_t row[2][VB_MAX][4][4];
    for (int i = 0; i <= A; i++) {
        ivl_t(*cur)[4][4] = row[i & 1], (*prev)[4][4] = row[(i + 1) & 1];
        for (int j = 0; j <= B; j++) {
            if (i == 0 && j == 0) {
                for (int p = 0; p < 16; p++)
                    cur[0][p / 4][p % 4] = (ivl_t){-0.5, 0.5};
                continue;
            }
            ivl_t g[4][4], h[4][4];
            int have = 0;
            if (i > 0) {
                grid_step_half(c, (const ivl_t(*)[4])prev[j], 0, box ? (int)((u0 >> (A - i)) & 1u) : -1, g);
                have = 1;
            }
            if (j > 0) {
                grid_step_half(c, (const ivl_t(*)[4])cur[j - 1], 1, box ? (int)((v0 >> (B - j)) & 1u) : -1, h);
                for (int p = 0; p < 16; p++)
                    g[p / 4][p % 4] = have ? iv_hull(g[p / 4][p % 4], h[p / 4][p % 4]) : h[p / 4][p % 4];
            }
            memcpy(cur[j], g, sizeof g);
        }
    }
    const ivl_t(*fin)[4] = (const ivl_t(*)[4])row[A & 1][B];
    double best = 0.0;
    for (int ci = 0; ci < 4; ci += 3)
        for (int cj = 0; cj < 4; cj += 3)
            best = fmax(best, fmax(fabs(fin[ci][cj].lo), fabs(fin[ci][cj].hi)));
    return best;
}

double vertex_err_bound_lsb(const rtl_config_t *c, int a, int b)
{
    if (a < 0)
        a = 0;
    if (b < 0)
        b = 0;
    int A = a < VB_MAX - 1 ? a : VB_MAX - 1, B = b < VB_MAX - 1 ? b : VB_MAX - 1;
    /* Beyond the table: each further level adds at most the per-split loss
     * of the new corner (the recurrence E + r of a single split, r <= 2). */
    return bound_dp(c, A, B, 0, 0, 0) + 2.0 * ((a - A) + (b - B));
}

/* The same for one piece whose halves are known: the a-th u split (a = 1 ..
 * ul) took half bit (ul - a) of u0, v likewise; only the order of the u and v
 * splits is unknown (the hull of both, as above). ul, vl <= 32. */
double vertex_err_bound_lsb_box(const rtl_config_t *c, uint32_t u0, int ul, uint32_t v0, int vl)
{
    if (ul < 0 || vl < 0 || ul > 32 || vl > 32)
        return vertex_err_bound_lsb(c, ul, vl);
    return bound_dp(c, ul, vl, 1, u0, v0);
}

/* The worst over the ways to make `level` splits. */
static double bound_lsb_level(const rtl_config_t *c, int level)
{
    double m = 0.0;
    if (level < 0)
        level = 0;
    for (int a = 0; a <= level; a++)
        m = fmax(m, vertex_err_bound_lsb(c, a, level - a));
    return m;
}

double vertex_err_bound_px(const rtl_config_t *c, int level)
{
    double n = c->zb_aa_samples > 1 ? c->zb_aa_samples : 1; /* --aa: sample units to pixels */
    return bound_lsb_level(c, level) * ldexp(1.0, -(int)c->xy.frac_bits) / n;
}

double vertex_err_bound_z(const rtl_config_t *c, int level)
{
    return bound_lsb_level(c, level) * ldexp(1.0, -(int)c->z.frac_bits);
}

void vertex_err_corner_bound(const rtl_config_t *c, const piece_rec_t *r, int k, double *bpx, double *bz)
{
    double n = c->zb_aa_samples > 1 ? c->zb_aa_samples : 1;
    double e = vertex_err_bound_lsb_box(c, r->u0, r->ul, r->v0, r->vl);
    double lxy = ldexp(1.0, -(int)c->xy.frac_bits), lz = ldexp(1.0, -(int)c->z.frac_bits);
    if (c->su_projection != RTL_PROJ_EXACT || !(r->hq[k] > 0.0)) {
        *bpx = e * lxy / n;
        *bz = e * lz;
        return;
    }
    /* exact: x = X/H with |eX| <= e LSB_xy, |eH| <= e LSB_h, then the
     * divider's rounding (1/2 LSB): |x~ - x| <= (e lxy + |x| e lh) / H~ + lxy/2,
     * in sample units (|x| bounded by the drawn corner plus 1 sample);
     * zs = 1 - n'/H with n' within 1/2 LSB_h: (1/2 + e) lh / H~ + lz / 2. */
    double lh = ldexp(1.0, -(int)c->h.frac_bits), H = r->hq[k];
    double ax = fmax(fabs(r->x[k]), fabs(r->y[k])) * n + 1.0;
    *bpx = ((e * lxy + ax * e * lh) / H + 0.5 * lxy) / n;
    *bz = (0.5 + e) * lh / H + 0.5 * lz;
}
