/* engine_raycast.c - ground truth ("raycast"): one eye ray per pixel centre
 * against the object-space patches, in double.
 *
 * It shares nothing with the Lane-Carpenter engines but the interface, the
 * camera conventions and shade_lambert:
 *  1. Every screen-space piece's world control points w (exact sub-patches of
 *     the scene's patches; the projected s points are never used) are split by
 *     de Casteljau at 1/2 until the projected control hull spans at most
 *     RC_LEAF_PX pixels or the level cap is reached. The leaves keep their
 *     parameter range in the piece and the box of their control points, which
 *     holds the sub-patch (convex hull property).
 *  2. A BVH over the leaf boxes (median split on the longest centroid axis).
 *  3. Per pixel, the ray o + t d, o the eye, d = fwd + a right - b upv, visits
 *     the boxes it crosses nearest first; each candidate leaf runs Newton on
 *     F(u,v,t) = P(u,v) - (o + t d) = 0 in the piece's own parameters, from the
 *     leaf's centre and, when that fails or the ray grazes the surface (a leaf
 *     at a silhouette may fold and hold two solutions), also from its corners
 *     and edge midpoints, keeping the nearest. A solution counts when it lies
 *     in the leaf's range (+-1e-9), t > 0 and its eye depth ze >= znear.
 *  4. The nearest hit is shaded with the true normal Pu x Pv (nudged inward
 *     where it vanishes, at a collapsed edge) and written with zs = 1 - znear/ze;
 *     Gouraud is shade_lambert there, Phong and Blinn evaluate their model
 *     (shading.h) with E towards the eye from the hit.
 *
 * Since d . fwd = 1, the ray parameter t is the eye depth ze. Leaves are capped
 * at count * 4^level <= RC_MAX_LEAVES (level <= RC_MAX_LEVEL), so memory grows
 * with the scene, not with the image.
 *
 * Stats: the fields are the Lane-Carpenter engines'; this engine fills
 *     patches, near_splits, near_culled   as the float engine
 *     splits          pre-subdivision de Casteljau splits
 *     flat_pieces     sub-patches kept as leaves (= polygons)
 *     culled_pieces   sub-patches dropped wholly off screen
 *     depth_capped    leaves still larger than RC_LEAF_PX at the level cap
 *     max_depth       deepest leaf level (u splits + v splits)
 *     polygons        sub-patches (leaves) in the BVH
 *     peak_active     most candidate tests for one ray
 *     span_pixels     candidate tests (ray meets a leaf box, Newton is run)
 *     pixels_written  accepted solutions nearer than the ray's best so far
 *     covered_pixels  rays with a hit
 * Rays (width x height), Newton iterations and failed candidates have no field.
 */
#include "engine.h"
#include "engine_raycast.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "bezier.h"
#include "numerics.h"

#define RC_LEAF_PX 4.0        /* target projected size of a leaf's control hull */
#define RC_MAX_LEVEL 8        /* levels (a u and a v split each), at most: 4^8 leaves a piece */
#define RC_MAX_LEAVES (1u << 18) /* leaf budget; per-piece levels shrink to keep it */
#define RC_NODE_LEAVES 2      /* leaves per BVH leaf node, at most */
#define RC_STACK 96           /* traversal stack; median split keeps depth <= log2(n) + 1 */
#define RC_NEWTON_MAX 16
#define RC_PARAM_TOL 1e-10    /* Newton stops when a step moves u and v less than this */
#define RC_RANGE_EPS 1e-9     /* slack on a leaf's parameter range */
#define RC_GRAZE 0.5          /* |cos(ray, normal)| below this: look for a nearer solution */


typedef struct rc_leaf {
    double lo[3], hi[3];  /* box of the sub-patch's control points, padded */
    double u0, u1, v0, v1; /* parameter range in piece pid (dyadic, exact) */
    uint32_t pid;
} rc_leaf_t;

typedef struct rc_node {
    double lo[3], hi[3];
    uint32_t first;  /* count == 0: left child (right is first + 1); else first leaf */
    uint32_t count;
} rc_node_t;

struct rc_bvh {
    const screen_scene_t *ss;
    const camera_t *cam;
    int w, h;
    int level;          /* a leaf has at most 2 * level splits (u and v together) */
    double *scale;      /* per piece: diagonal of its control-point box */
    rc_leaf_t *leaf;
    size_t nleaf, leaf_cap;
    rc_node_t *node;
    size_t nnode;
};

typedef struct rc_count {
    uint64_t tests, accepted, iters, failed, peak;
} rc_count_t;

typedef struct rc_hit {
    size_t pid;
    double u, v, t;
} rc_hit_t;

static void box_of(const vec3 g[4][4], double lo[3], double hi[3])
{
    lo[0] = lo[1] = lo[2] = INFINITY;
    hi[0] = hi[1] = hi[2] = -INFINITY;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            const double c[3] = {g[i][j].x, g[i][j].y, g[i][j].z};
            for (int k = 0; k < 3; k++) {
                lo[k] = fmin(lo[k], c[k]);
                hi[k] = fmax(hi[k], c[k]);
            }
        }
}

static int leaf_push(rc_bvh_t *b, const rc_leaf_t *lf)
{
    if (b->nleaf == b->leaf_cap) {
        size_t nc = b->leaf_cap ? 2 * b->leaf_cap : 256;
        rc_leaf_t *np = realloc(b->leaf, nc * sizeof *np);
        if (!np)
            return PL_ERR_NOMEM;
        b->leaf = np;
        b->leaf_cap = nc;
    }
    b->leaf[b->nleaf++] = *lf;
    return PL_OK;
}

/* Step 1 for one sub-patch g of piece pid, range u in [u0, u0 + 2^-ul], v alike. */
static int subdivide(rc_bvh_t *b, uint32_t pid, const vec3 g[4][4], double u0, double v0, int ul, int vl,
                     engine_stats_t *st)
{
    double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
    vec3 s[4][4];
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            /* Every control point of a piece is in front of the near plane, so
             * the projected hull bounds the projected sub-patch. */
            s[i][j] = camera_eye_to_screen(b->cam, camera_to_eye(b->cam, g[i][j]));
            x0 = fmin(x0, s[i][j].x);
            x1 = fmax(x1, s[i][j].x);
            y0 = fmin(y0, s[i][j].y);
            y1 = fmax(y1, s[i][j].y);
        }
    if (x1 < 0.5 || x0 > b->w - 0.5 || y1 < 0.5 || y0 > b->h - 0.5) {
        st->culled_pieces++;
        return PL_OK;
    }
    int small = fmax(x1 - x0, y1 - y0) <= RC_LEAF_PX;
    if (small || ul + vl >= 2 * b->level) {
        rc_leaf_t lf;
        box_of(g, lf.lo, lf.hi);
        double ext = fmax(lf.hi[0] - lf.lo[0], fmax(lf.hi[1] - lf.lo[1], lf.hi[2] - lf.lo[2]));
        for (int k = 0; k < 3; k++) {
            /* Pad for rounding: a flat sub-patch has a box of zero thickness. */
            double pad = 1e-9 * ext + 1e-12 * fmax(fabs(lf.lo[k]), fabs(lf.hi[k]));
            lf.lo[k] -= pad;
            lf.hi[k] += pad;
        }
        lf.u0 = u0;
        lf.u1 = u0 + ldexp(1.0, -ul);
        lf.v0 = v0;
        lf.v1 = v0 + ldexp(1.0, -vl);
        lf.pid = pid;
        st->flat_pieces++;
        st->depth_capped += (uint64_t)!small;
        if ((uint64_t)(ul + vl) > st->max_depth)
            st->max_depth = (uint64_t)(ul + vl);
        return leaf_push(b, &lf);
    }
    /* Split across the longer projected direction (control polygon length). */
    double lu = 0.0, lv = 0.0;
    for (int a = 0; a < 4; a++)
        for (int k = 0; k < 3; k++) {
            lu = fmax(lu, hypot(s[k + 1][a].x - s[k][a].x, s[k + 1][a].y - s[k][a].y));
            lv = fmax(lv, hypot(s[a][k + 1].x - s[a][k].x, s[a][k + 1].y - s[a][k].y));
        }
    int dir = lu >= lv ? 0 : 1;
    vec3 lo[4][4], hi[4][4];
    bz_split_grid(g, dir, lo, hi);
    st->splits++;
    int rc;
    if (dir == 0) {
        double h = ldexp(1.0, -(ul + 1));
        rc = subdivide(b, pid, (const vec3(*)[4])lo, u0, v0, ul + 1, vl, st);
        if (rc == PL_OK)
            rc = subdivide(b, pid, (const vec3(*)[4])hi, u0 + h, v0, ul + 1, vl, st);
    } else {
        double h = ldexp(1.0, -(vl + 1));
        rc = subdivide(b, pid, (const vec3(*)[4])lo, u0, v0, ul, vl + 1, st);
        if (rc == PL_OK)
            rc = subdivide(b, pid, (const vec3(*)[4])hi, u0, v0 + h, ul, vl + 1, st);
    }
    return rc;
}

static double centroid(const rc_leaf_t *lf, int axis) { return lf->lo[axis] + lf->hi[axis]; }

/* Reorder leaf[first, end) so that leaf[mid] has the median centroid on axis,
 * smaller ones before it and larger ones after (Hoare partition, middle pivot). */
static void select_mid(rc_leaf_t *leaf, size_t first, size_t end, size_t mid, int axis)
{
    size_t lo = first, hi = end - 1;
    while (lo < hi) {
        double pv = centroid(&leaf[lo + (hi - lo) / 2], axis);
        size_t i = lo, j = hi;
        while (i <= j) {
            while (centroid(&leaf[i], axis) < pv)
                i++;
            while (centroid(&leaf[j], axis) > pv)
                j--;
            if (i <= j) {
                rc_leaf_t t = leaf[i];
                leaf[i] = leaf[j];
                leaf[j] = t;
                i++;
                if (j == 0)
                    break;
                j--;
            }
        }
        if (mid <= j)
            hi = j;
        else if (mid >= i)
            lo = i;
        else
            break;
    }
}

static void build(rc_bvh_t *b, size_t ni, size_t first, size_t count)
{
    rc_node_t *n = &b->node[ni];
    double clo[3] = {INFINITY, INFINITY, INFINITY}, chi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int k = 0; k < 3; k++) {
        n->lo[k] = INFINITY;
        n->hi[k] = -INFINITY;
    }
    for (size_t m = first; m < first + count; m++)
        for (int k = 0; k < 3; k++) {
            n->lo[k] = fmin(n->lo[k], b->leaf[m].lo[k]);
            n->hi[k] = fmax(n->hi[k], b->leaf[m].hi[k]);
            clo[k] = fmin(clo[k], centroid(&b->leaf[m], k));
            chi[k] = fmax(chi[k], centroid(&b->leaf[m], k));
        }
    if (count <= RC_NODE_LEAVES) {
        n->first = (uint32_t)first;
        n->count = (uint32_t)count;
        return;
    }
    int axis = 0;
    for (int k = 1; k < 3; k++)
        if (chi[k] - clo[k] > chi[axis] - clo[axis])
            axis = k;
    size_t mid = first + count / 2;
    select_mid(b->leaf, first, first + count, mid, axis);
    size_t c = b->nnode;
    b->nnode += 2;
    n->first = (uint32_t)c;
    n->count = 0;
    build(b, c, first, mid - first);
    build(b, c + 1, mid, first + count - mid);
}

static void bvh_free(rc_bvh_t *b)
{
    free(b->scale);
    free(b->leaf);
    free(b->node);
    memset(b, 0, sizeof *b);
}

static int bvh_init(rc_bvh_t *b, const screen_scene_t *ss, const camera_t *cam, int width, int height,
                    engine_stats_t *st)
{
    memset(b, 0, sizeof *b);
    b->ss = ss;
    b->cam = cam;
    b->w = width;
    b->h = height;
    /* The leaf budget: count * 4^level <= RC_MAX_LEAVES (one leaf per piece at least). */
    b->level = RC_MAX_LEVEL;
    while (b->level > 0 && (double)ss->count * ldexp(1.0, 2 * b->level) > (double)RC_MAX_LEAVES)
        b->level--;
    if (ss->count > UINT32_MAX / 4)
        return PL_ERR_NOMEM;
    b->scale = malloc((ss->count ? ss->count : 1) * sizeof *b->scale);
    if (!b->scale)
        return PL_ERR_NOMEM;
    for (size_t k = 0; k < ss->count; k++) {
        const vec3(*w)[4] = (const vec3(*)[4])ss->patches[k].w;
        double lo[3], hi[3];
        box_of(w, lo, hi);
        b->scale[k] = v3_len(v3(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]));
        int rc = subdivide(b, (uint32_t)k, w, 0.0, 0.0, 0, 0, st);
        if (rc)
            return rc;
    }
    st->polygons = b->nleaf;
    if (b->nleaf == 0)
        return PL_OK;
    /* A binary tree with at most RC_NODE_LEAVES per leaf node: fewer than 2n nodes. */
    b->node = malloc(2 * b->nleaf * sizeof *b->node);
    if (!b->node)
        return PL_ERR_NOMEM;
    b->nnode = 1;
    build(b, 0, 0, b->nleaf);
    return PL_OK;
}

/* Entry distance of the ray into box [lo, hi], or INFINITY when it misses or
 * enters beyond tmax. inv is 1/d per axis (infinite for a zero component). */
static double box_enter(const double lo[3], const double hi[3], const double o[3], const double inv[3], double tmax)
{
    double t0 = 0.0, t1 = tmax;
    for (int k = 0; k < 3; k++) {
        double a = (lo[k] - o[k]) * inv[k], c = (hi[k] - o[k]) * inv[k];
        if (isnan(a) || isnan(c)) {
            /* d[k] == 0 with o on a face: inside the slab exactly. */
            if (o[k] < lo[k] || o[k] > hi[k])
                return INFINITY;
            continue;
        }
        t0 = fmax(t0, fmin(a, c));
        t1 = fmin(t1, fmax(a, c));
    }
    return t0 <= t1 ? t0 : INFINITY;
}

/* Newton on F(u,v,t) = P(u,v) - (o + t d) from (u,v). Returns 1 with the
 * solution when it converges inside the leaf's range with t > 0. */
static int newton(const vec3 w[4][4], double scale, vec3 o, vec3 d, const rc_leaf_t *lf, double u, double v,
                  rc_hit_t *out, rc_count_t *cnt)
{
    double wu = lf->u1 - lf->u0, wv = lf->v1 - lf->v0, dd = v3_dot(d, d);
    vec3 nd = v3_scale(d, -1.0);
    double t = v3_dot(v3_sub(bz_eval_grid(w, u, v), o), d) / dd;
    double step = INFINITY;
    for (int it = 0; it <= RC_NEWTON_MAX; it++) {
        vec3 P = bz_eval_grid(w, u, v), Pu, Pv;
        vec3 F = v3_sub(P, v3_add(o, v3_scale(d, t)));
        /* Rounding in F is ~1e-16 of the coordinates; a converged point is far below this. */
        double ftol = 1e-11 * (scale + fabs(t) * sqrt(dd) + v3_len(o));
        if (step < RC_PARAM_TOL && v3_len(F) <= ftol) {
            if (u < lf->u0 - RC_RANGE_EPS || u > lf->u1 + RC_RANGE_EPS || v < lf->v0 - RC_RANGE_EPS ||
                v > lf->v1 + RC_RANGE_EPS || !(t > 0.0))
                return 0;
            out->u = u;
            out->v = v;
            out->t = t;
            return 1;
        }
        if (it == RC_NEWTON_MAX)
            break;
        cnt->iters++;
        bz_deriv_grid(w, u, v, &Pu, &Pv);
        /* Cramer's rule for [Pu Pv -d] x = -F. */
        vec3 r = v3_scale(F, -1.0), bc = v3_cross(Pv, nd);
        double det = v3_dot(Pu, bc);
        if (det == 0.0)
            return 0;
        double du = v3_dot(r, bc) / det;
        double dv = v3_dot(Pu, v3_cross(r, nd)) / det;
        double dt = v3_dot(Pu, v3_cross(Pv, r)) / det;
        u += du;
        v += dv;
        t += dt;
        if (!isfinite(u) || !isfinite(v) || !isfinite(t))
            return 0;
        /* Wandered off: the leaf is small, so a solution in it is found nearby. */
        if (u < lf->u0 - wu || u > lf->u1 + wu || v < lf->v0 - wv || v > lf->v1 + wv)
            return 0;
        step = fmax(fabs(du), fabs(dv));
    }
    return 0;
}

/* A candidate leaf. Newton from the centre settles it unless the ray grazes the
 * surface there (|cos| to the normal below RC_GRAZE) or Newton fails: near a
 * silhouette the leaf may fold over and hold two solutions, so then the corners
 * and edge midpoints are tried as well and the nearest solution is kept. */
static int leaf_test(const rc_bvh_t *b, const rc_leaf_t *lf, vec3 o, vec3 d, rc_hit_t *out, rc_count_t *cnt)
{
    const vec3(*w)[4] = (const vec3(*)[4])b->ss->patches[lf->pid].w;
    double sc = b->scale[lf->pid];
    double um = 0.5 * (lf->u0 + lf->u1), vm = 0.5 * (lf->v0 + lf->v1);
    const double su[9] = {um, lf->u0, lf->u1, lf->u1, lf->u0, um, lf->u1, um, lf->u0};
    const double sv[9] = {vm, lf->v0, lf->v0, lf->v1, lf->v1, lf->v0, vm, lf->v1, vm};
    int found = 0;
    for (int s = 0; s < 9; s++) {
        rc_hit_t h;
        if (!newton(w, sc, o, d, lf, su[s], sv[s], &h, cnt))
            continue;
        if (!found || h.t < out->t)
            *out = h;
        found = 1;
        if (s == 0) {
            vec3 pu, pv;
            bz_deriv_grid(w, h.u, h.v, &pu, &pv);
            vec3 n = v3_cross(pu, pv);
            if (fabs(v3_dot(n, d)) >= RC_GRAZE * v3_len(n) * v3_len(d))
                break;
        }
    }
    if (!found) {
        cnt->failed++;
        return 0;
    }
    out->pid = lf->pid;
    return 1;
}

/* Step 3: the nearest hit along o + t d with eye depth >= znear. */
static int cast(const rc_bvh_t *b, vec3 d, rc_hit_t *best, rc_count_t *cnt)
{
    if (b->nleaf == 0)
        return 0;
    vec3 o = b->cam->v.eye;
    const double od[3] = {o.x, o.y, o.z}, dv[3] = {d.x, d.y, d.z};
    const double inv[3] = {1.0 / dv[0], 1.0 / dv[1], 1.0 / dv[2]};
    double dfw = v3_dot(d, b->cam->fwd), tbest = INFINITY;
    uint64_t tests = 0;
    int hit = 0;
    uint32_t stack[RC_STACK];
    int sp = 0;
    if (box_enter(b->node[0].lo, b->node[0].hi, od, inv, tbest) < INFINITY)
        stack[sp++] = 0;
    while (sp > 0) {
        const rc_node_t *n = &b->node[stack[--sp]];
        if (n->count == 0) {
            const rc_node_t *l = &b->node[n->first], *r = l + 1;
            double tl = box_enter(l->lo, l->hi, od, inv, tbest), tr = box_enter(r->lo, r->hi, od, inv, tbest);
            /* Push the farther child first, so the nearer one is visited next. */
            if (tl <= tr) {
                if (tr < tbest)
                    stack[sp++] = n->first + 1;
                if (tl < tbest)
                    stack[sp++] = n->first;
            } else {
                if (tl < tbest)
                    stack[sp++] = n->first;
                if (tr < tbest)
                    stack[sp++] = n->first + 1;
            }
            continue;
        }
        if (box_enter(n->lo, n->hi, od, inv, tbest) == INFINITY)
            continue; /* tbest shrank since it was pushed */
        for (uint32_t m = n->first; m < n->first + n->count; m++) {
            const rc_leaf_t *lf = &b->leaf[m];
            if (box_enter(lf->lo, lf->hi, od, inv, tbest) == INFINITY)
                continue;
            tests++;
            rc_hit_t h;
            if (!leaf_test(b, lf, o, d, &h, cnt))
                continue;
            if (h.t * dfw < b->cam->znear || !(h.t < tbest))
                continue;
            *best = h;
            tbest = h.t;
            hit = 1;
            cnt->accepted++;
        }
    }
    cnt->tests += tests;
    if (tests > cnt->peak)
        cnt->peak = tests;
    return hit;
}

static vec3 ray_dir(const camera_t *cam, int i, int j)
{
    double a = ((double)i + 0.5 - cam->cx) / cam->f, c = ((double)j + 0.5 - cam->cy) / cam->f;
    return v3_add(cam->fwd, v3_sub(v3_scale(cam->right, a), v3_scale(cam->upv, c)));
}

/* The true normal Pu x Pv at (u,v); where it vanishes (a collapsed edge, a
 * pole), the parameters move inward by 1e-6, then 1e-5 ..., until it does not.
 * Returns the zero vector only when every nudge fails (shaded 0, never NaN). */
static vec3 true_normal(const vec3 w[4][4], double scale, double u, double v)
{
    return nm_nudged_normal(w, fmin(fmax(u, 0.0), 1.0), fmin(fmax(v, 0.0), 1.0), 1e-10 * scale * scale, 1e-3);
}

int rc_bvh_build(const screen_scene_t *ss, const camera_t *cam, int width, int height, engine_stats_t *st,
                 rc_bvh_t **out)
{
    *out = NULL;
    rc_bvh_t *b = malloc(sizeof *b);
    if (!b)
        return PL_ERR_NOMEM;
    int rc = bvh_init(b, ss, cam, width, height, st);
    if (rc) {
        bvh_free(b);
        free(b);
        return rc;
    }
    *out = b;
    return PL_OK;
}

int rc_bvh_cast(const rc_bvh_t *b, int i, int j, size_t *pid, double *u, double *v, double *t)
{
    rc_count_t cnt = {0};
    rc_hit_t h;
    if (!cast(b, ray_dir(b->cam, i, j), &h, &cnt))
        return 0;
    *pid = h.pid;
    *u = h.u;
    *v = h.v;
    *t = h.t;
    return 1;
}

void rc_bvh_free(rc_bvh_t *b)
{
    if (!b)
        return;
    bvh_free(b);
    free(b);
}

static int rc_render(const screen_scene_t *ss, const camera_t *cam, const render_opts_t *o, framebuffer_t *fb,
                     engine_stats_t *st, pl_diag_t *d)
{
    struct timespec t0;
    int lim_rc = engine_render_begin(ss, o, fb, st, &t0, d);
    if (lim_rc)
        return lim_rc;
    fb_clear(fb);
    rc_bvh_t b;
    if (bvh_init(&b, ss, cam, fb->width, fb->height, st)) {
        bvh_free(&b);
        return pl_diag_set(d, PL_ERR_NOMEM, NULL, 0, "raycast engine: out of memory");
    }
    rc_count_t cnt = {0};
    int step = fb->height / 100 > 0 ? fb->height / 100 : 1;
    for (int j = 0; j < fb->height; j++) {
        for (int i = 0; i < fb->width; i++) {
            rc_hit_t h;
            if (!cast(&b, ray_dir(cam, i, j), &h, &cnt))
                continue;
            const vec3(*w)[4] = (const vec3(*)[4])ss->patches[h.pid].w;
            vec3 p = bz_eval_grid(w, h.u, h.v);
            double ze = h.t * v3_dot(ray_dir(cam, i, j), cam->fwd);
            vec3 tn = true_normal(w, b.scale[h.pid], h.u, h.v);
            double in;
            if (o->shading == SHADE_PHONG || o->shading == SHADE_BLINN) {
                shade_params_t sp = render_opts_shade_params(o);
                in = shade_eval(&sp, tn, cam->light_dir, v3_sub(cam->v.eye, p));
            } else {
                in = shade_lambert(cam, o, tn, p);
            }
            size_t k = (size_t)j * (size_t)fb->width + (size_t)i;
            nm_put_rgb(&fb->rgb[3 * k], in, o->colour);
            fb->depth[k] = (float)(1.0 - cam->znear / ze);
            fb->mask[k] = 1;
        }
        if (o->progress && ((j + 1) % step == 0 || j + 1 == fb->height))
            o->progress(o->progress_ctx, j + 1, fb->height);
    }
    st->span_pixels = cnt.tests;
    st->pixels_written = cnt.accepted;
    st->peak_active = cnt.peak;
    st->covered_pixels = fb_covered(fb);
    bvh_free(&b);
    engine_render_time(st, &t0);
    return PL_OK;
}

const engine_t engine_raycast = {
    .name = "raycast",
    .summary = "ground truth: eye rays against the object-space patches",
    .caps = ENGINE_CAP_EXACT_LEAVES,
    .render = rc_render,
};
