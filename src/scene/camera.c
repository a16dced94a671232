#include "camera.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bezier.h"
#include "grow.h"

static int finite3(vec3 a) { return isfinite(a.x) && isfinite(a.y) && isfinite(a.z); }
static int bounded3(vec3 a, double m) { return fabs(a.x) <= m && fabs(a.y) <= m && fabs(a.z) <= m; }

int camera_init(camera_t *c, const view_t *v, pl_diag_t *d)
{
    memset(c, 0, sizeof *c);
    if (v->width < 1 || v->height < 1 || v->width > VIEW_MAX_SIZE || v->height > VIEW_MAX_SIZE)
        return pl_diag_set(d, PL_ERR_RANGE, NULL, 0, "image size %dx%d out of range (1..%d per side)",
                           v->width, v->height, VIEW_MAX_SIZE);
    if (!isfinite(v->fov_deg) || v->fov_deg <= 0.0 || v->fov_deg >= 180.0)
        return pl_diag_set(d, PL_ERR_RANGE, NULL, 0, "field of view %g must lie in (0, 180) degrees", v->fov_deg);
    const struct { const char *name; vec3 val; } vecs[] = {
        {"eye", v->eye}, {"look-at", v->look_at}, {"up", v->up}, {"light", v->light}};
    for (size_t k = 0; k < sizeof vecs / sizeof vecs[0]; k++)
        if (!finite3(vecs[k].val) || !bounded3(vecs[k].val, VIEW_MAX_COORD))
            return pl_diag_set(d, PL_ERR_RANGE, NULL, 0, "%s out of range: components must be finite with |value| <= %g",
                               vecs[k].name, VIEW_MAX_COORD);
    vec3 fwd = v3_sub(v->look_at, v->eye);
    double dist = v3_len(fwd);
    double scale = fmax(1.0, fmax(v3_len(v->eye), v3_len(v->look_at)));
    if (!(dist > 1e-9 * scale))
        return pl_diag_set(d, PL_ERR_CAMERA, NULL, 0, "eye and look-at point coincide");
    fwd = v3_scale(fwd, 1.0 / dist);
    double ul = v3_len(v->up);
    if (!(ul > 0.0))
        return pl_diag_set(d, PL_ERR_CAMERA, NULL, 0, "up vector is zero");
    vec3 up = v3_scale(v->up, 1.0 / ul);
    vec3 right = v3_cross(fwd, up);
    double rl = v3_len(right);
    if (!(rl > 1e-6))
        return pl_diag_set(d, PL_ERR_CAMERA, NULL, 0, "up vector is parallel to the view direction");
    right = v3_scale(right, 1.0 / rl);
    double ll = v3_len(v->light);
    if (!(ll > 0.0))
        return pl_diag_set(d, PL_ERR_CAMERA, NULL, 0, "light direction is zero");
    c->v = *v;
    c->fwd = fwd;
    c->right = right;
    c->upv = v3_cross(right, fwd);
    c->light_dir = v3_scale(v->light, 1.0 / ll);
    c->f = 0.5 * v->height / tan(v->fov_deg * (PL_PI / 360.0));
    c->cx = 0.5 * v->width;
    c->cy = 0.5 * v->height;
    /* The near plane sits at 1% of the eye-to-look-at distance: zs = 1 - n/ze then
     * spends half its code space within 2n of the eye and keeps ~1/100 of a
     * unit step at the look-at point (see docs/architecture.md, "Depth"). */
    c->znear = 0.01 * dist;
    return PL_OK;
}

/* The nearest eye distance from centre along dir (unit; fwd = -dir) that
 * keeps every control point within 90% of the half-frame at fov_deg: the
 * control hull bounds the surface. */
static double default_dist(const scene_t *s, vec3 centre, double r, vec3 dir, vec3 up, double fov_deg, double aspect)
{
    vec3 fwd = v3_scale(dir, -1.0);
    vec3 right = v3_cross(fwd, up);
    right = v3_scale(right, 1.0 / v3_len(right));
    vec3 upv = v3_cross(right, fwd);
    double ty = 0.9 * tan(fov_deg * (PL_PI / 360.0)), tx = ty * aspect;
    double dist = 0.1 * r;
    for (size_t k = 0; k < s->count; k++)
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) {
                vec3 q = v3_sub(s->patches[k].p[i][j], centre);
                double xr = fabs(v3_dot(q, right)), yr = fabs(v3_dot(q, upv)), dr = v3_dot(q, fwd);
                dist = fmax(dist, fmax(xr / tx, yr / ty) - dr);
                dist = fmax(dist, 0.1 * r - dr);
            }
    return dist;
}

/* How far from c along dir the eye may go and stay within VIEW_MAX_COORD
 * (camera_init's bound on every component). */
static double eye_room(vec3 c, vec3 dir)
{
    double room = INFINITY, cc[3] = {c.x, c.y, c.z}, dd[3] = {dir.x, dir.y, dir.z};
    for (int k = 0; k < 3; k++) {
        if (dd[k] > 0.0)
            room = fmin(room, (VIEW_MAX_COORD - cc[k]) / dd[k]);
        else if (dd[k] < 0.0)
            room = fmin(room, (VIEW_MAX_COORD + cc[k]) / -dd[k]);
    }
    return room;
}

void camera_default_view(const scene_t *s, view_t *v)
{
    vec3 lo = v3(-1, -1, -1), hi = v3(1, 1, 1);
    scene_bounds(s, &lo, &hi);
    vec3 centre = v3_mid(lo, hi);
    double r = 0.5 * v3_len(v3_sub(hi, lo));
    if (!(r > 0.0))
        r = 1.0;
    v->fov_deg = 40.0;
    double aspect = v->width > 0 && v->height > 0 ? (double)v->width / v->height : 1.0;
    vec3 dir, up;
    if (s->z_up) {
        /* z up: look along +y from the front (-y), a little above; +x is to the right. */
        dir = v3(0.0, -1.0, 0.42);
        up = v3(0, 0, 1);
    } else {
        /* y up: look along -z from +z, a little above; +x is to the right. */
        dir = v3(0.0, 0.42, 1.0);
        up = v3(0, 1, 0);
    }
    dir = v3_scale(dir, 1.0 / v3_len(dir));
    double dist = default_dist(s, centre, r, dir, up, v->fov_deg, aspect);
    /* A scene spread near the coordinate bound (SCENE_MAX_COORD = VIEW_MAX_COORD)
     * would need an eye beyond it: widen the field of view until the eye fits,
     * then look from the other side; at worst keep the eye in bounds. */
    if (!(dist <= eye_room(centre, dir))) {
        static const double fovs[] = {60.0, 90.0, 120.0, 150.0, 170.0};
        /* front, back, then from below at the front and the back */
        vec3 back = s->z_up ? v3(dir.x, -dir.y, dir.z) : v3(dir.x, dir.y, -dir.z);
        vec3 dirs[4] = {dir, back, s->z_up ? v3(dir.x, dir.y, -dir.z) : v3(dir.x, -dir.y, dir.z),
                        s->z_up ? v3(back.x, back.y, -back.z) : v3(back.x, -back.y, back.z)};
        int found = 0;
        for (int k = 0; k < 4 && !found; k++)
            for (size_t f = 0; f < sizeof fovs / sizeof fovs[0] && !found; f++) {
                double dk = default_dist(s, centre, r, dirs[k], up, fovs[f], aspect);
                if (dk <= eye_room(centre, dirs[k])) {
                    dir = dirs[k];
                    dist = dk;
                    v->fov_deg = fovs[f];
                    found = 1;
                }
            }
        if (!found) { /* the direction with the most room, the widest view */
            int best = 0;
            for (int k = 1; k < 4; k++)
                if (eye_room(centre, dirs[k]) > eye_room(centre, dirs[best]))
                    best = k;
            dir = dirs[best];
            v->fov_deg = 170.0;
            dist = fmax(0.0, 0.999 * eye_room(centre, dir));
        }
    }
    vec3 fwd = v3_scale(dir, -1.0);
    vec3 right = v3_cross(fwd, up);
    right = v3_scale(right, 1.0 / v3_len(right));
    v->look_at = centre;
    v->eye = v3_add(centre, v3_scale(dir, dist));
    v->up = up;
    v->light = v3_add(v3_add(dir, v3_scale(up, 0.6)), v3_scale(right, -0.5));
}

vec3 camera_to_eye(const camera_t *c, vec3 w)
{
    vec3 r = v3_sub(w, c->v.eye);
    return v3(v3_dot(r, c->right), v3_dot(r, c->upv), v3_dot(r, c->fwd));
}

vec3 camera_eye_dir(const camera_t *c, double x, double y)
{
    vec3 d = v3_add(c->fwd, v3_sub(v3_scale(c->right, (x - c->cx) / c->f), v3_scale(c->upv, (y - c->cy) / c->f)));
    return v3_scale(d, -1.0 / v3_len(d));
}

vec3 camera_eye_to_screen(const camera_t *c, vec3 e)
{
    double inv = 1.0 / e.z;
    return v3(c->cx + c->f * e.x * inv, c->cy - c->f * e.y * inv, 1.0 - c->znear * inv);
}

vec3 camera_eye_to_homog(const camera_t *c, vec3 e)
{
    return v3(c->cx * e.z + c->f * e.x, c->cy * e.z - c->f * e.y, e.z);
}

void spatch_project(spatch_t *p)
{
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            vec3 q = p->h[i][j];
            double inv = 1.0 / q.z;
            p->s[i][j] = v3(q.x * inv, q.y * inv, 1.0 - p->hn * inv);
        }
}

void spatch_split(const spatch_t *p, int dir, int exact, spatch_t *lo, spatch_t *hi)
{
    bz_split_grid((const vec3(*)[4])p->h, dir, lo->h, hi->h);
    bz_split_grid((const vec3(*)[4])p->w, dir, lo->w, hi->w);
    spatch_split_range(p, dir, lo, hi);
    lo->zscale = hi->zscale = p->zscale;
    lo->hn = hi->hn = p->hn;
    if (exact) {
        spatch_project(lo);
        spatch_project(hi);
    } else {
        bz_split_grid((const vec3(*)[4])p->s, dir, lo->s, hi->s);
    }
}

typedef struct {
    spatch_t *a;
    size_t n, cap;
} sp_vec;

static int sp_push(sp_vec *v, const spatch_t *p)
{
    if (pl_grow((void **)&v->a, &v->cap, v->n + 1, sizeof *v->a))
        return PL_ERR_NOMEM;
    v->a[v->n++] = *p;
    return PL_OK;
}

void spatch_split_range(const spatch_t *p, int dir, spatch_t *lo, spatch_t *hi)
{
    uint32_t pid = p->pid, u0 = p->u0, v0 = p->v0;
    uint8_t ul = p->ul, vl = p->vl;
    lo->pid = hi->pid = pid;
    if (dir == 0) {
        lo->u0 = 2u * u0;
        hi->u0 = 2u * u0 + 1u;
        lo->v0 = hi->v0 = v0;
        lo->ul = hi->ul = (uint8_t)(ul + 1);
        lo->vl = hi->vl = vl;
    } else {
        lo->u0 = hi->u0 = u0;
        lo->v0 = 2u * v0;
        hi->v0 = 2u * v0 + 1u;
        lo->ul = hi->ul = ul;
        lo->vl = hi->vl = (uint8_t)(vl + 1);
    }
}

/* Resolve one world-space piece against the near plane (recursive, depth-capped).
 * rg carries the piece's source patch and parameter range (its s, w unused). */
static int near_resolve(const camera_t *c, const vec3 w[4][4], const spatch_t *rg, int depth, sp_vec *out,
                        screen_scene_t *ss)
{
    vec3 e[4][4];
    int in_front = 0, behind = 0;
    double zmin = INFINITY, zmax = -INFINITY;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            e[i][j] = camera_to_eye(c, w[i][j]);
            if (e[i][j].z >= c->znear)
                in_front++;
            else
                behind++;
            zmin = fmin(zmin, e[i][j].z);
            zmax = fmax(zmax, e[i][j].z);
        }
    if (behind == 16) {
        ss->near_culled++;
        return PL_OK;
    }
    if (in_front == 16) {
        spatch_t sp;
        memset(&sp, 0, sizeof sp);
        PL_SIDEBAND_COPY(&sp, rg);
        double zmx = 0.0;
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) {
                sp.w[i][j] = w[i][j];
                sp.s[i][j] = camera_eye_to_screen(c, e[i][j]);
                sp.h[i][j] = camera_eye_to_homog(c, e[i][j]);
                zmx = fmax(zmx, sp.s[i][j].z);
            }
        sp.zscale = (1.0 - zmx) / c->f;
        sp.hn = c->znear;
        return sp_push(out, &sp);
    }
    /* The surface itself lies behind wherever its hull does (convex hull property),
     * so a piece whose control points all lie behind is culled; a crossing piece is
     * split in the direction along which eye depth varies most. */
    if (depth >= NEAR_SPLIT_MAX_DEPTH) {
        ss->near_capped++;
        return PL_OK;
    }
    double du = 0.0, dv = 0.0;
    for (int k = 0; k < 4; k++) {
        du = fmax(du, fabs(e[3][k].z - e[0][k].z));
        dv = fmax(dv, fabs(e[k][3].z - e[k][0].z));
    }
    vec3 lo[4][4], hi[4][4];
    int dir = du >= dv ? 0 : 1;
    bz_split_grid(w, dir, lo, hi);
    spatch_t rlo, rhi;
    spatch_split_range(rg, dir, &rlo, &rhi);
    ss->near_splits++;
    int rc = near_resolve(c, (const vec3(*)[4])lo, &rlo, depth + 1, out, ss);
    if (rc == PL_OK)
        rc = near_resolve(c, (const vec3(*)[4])hi, &rhi, depth + 1, out, ss);
    return rc;
}

int camera_project_scene(const camera_t *c, const scene_t *s, screen_scene_t *out, pl_diag_t *d)
{
    memset(out, 0, sizeof *out);
    sp_vec v = {0};
    for (size_t k = 0; k < s->count; k++) {
        spatch_t rg;
        rg.pid = (uint32_t)k; /* SCENE_MAX_PATCHES < 2^32 */
        rg.u0 = rg.v0 = 0;
        rg.ul = rg.vl = 0;
        int rc = near_resolve(c, (const vec3(*)[4])s->patches[k].p, &rg, 0, &v, out);
        if (rc != PL_OK) {
            free(v.a);
            memset(out, 0, sizeof *out);
            return pl_diag_set(d, rc, NULL, 0, "out of memory projecting the scene");
        }
    }
    out->patches = v.a;
    out->count = v.n;
    return PL_OK;
}

void screen_scene_free(screen_scene_t *ss)
{
    free(ss->patches);
    memset(ss, 0, sizeof *ss);
}
