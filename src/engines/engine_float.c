/* engine_float.c - the double-precision Lane-Carpenter reference ("float").
 *
 * It follows the paper's display algorithm (CACM 1980, sec. 5) step by step:
 *  1. Y-sort: patches go into the bucket of the first scan line their control
 *     hull reaches (ysort.c, linear time).
 *  2. On each scan line y = j + 0.5, the pieces in bucket j are split by de
 *     Casteljau at 1/2, in u or v, until a piece either no longer reaches the
 *     line (back to the bucket of its own top) or is flat within the tolerance
 *     (it becomes a four-sided polygon in the active list).
 *  3. Active polygons are scan-converted with incremental edge steps: each edge's
 *     dx/dy, dz/dy and dI/dy are computed once when the polygon becomes active.
 *  4. A scanline z-buffer resolves visibility; the finished line goes to the frame.
 *  5. Gouraud shading of corner intensities s * max(0, L.N); or, for the Phong
 *     and Blinn models (render_opts_t.shading, docs/shading.md), the corners'
 *     unit normals (oriented to the eye) interpolated the same way and the
 *     model evaluated per pixel with the renormalised normal.
 * Screen y grows downward, so the paper's "maximum Y" is our minimum y.
 */
#include "engine_float.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "aa_float.h"
#include "bezier.h"
#include "grow.h"
#include "lc_loop.h"
#include "numerics.h"
#include "vis_float.h"
#include "ysort.h"

/* g carries the piece's source patch and dyadic parameter range (spatch_t.pid
 * ...), updated at each split, for the flat-piece records (render_opts_t.on_piece). */
typedef struct piece {
    spatch_t g;
    int depth;
} piece_t;

/* The working store in packed 32-bit words, as a hardware store would hold it
 * (stats.peak_bytes = 4 x its peak; words_per_element at that peak): an
 * inactive piece is its 16 screen control points (x, y, z) and 16 world points
 * (for the normals), 96 words, plus the source patch and parameter box (2
 * words); an active polygon is 4 edges of 8 words (x, z, i and their
 * increments, the last line, the cover offset) plus its last line (1 word).
 * This C model's own structs are larger (doubles). */
enum { LCF_WORDS_INACTIVE = 98, LCF_WORDS_ACTIVE = 33 };

typedef struct edge {
    long j0, j1;         /* first and last scan line the edge crosses */
    double x, z, i;      /* values at the current line's centre */
    double dx, dz, di;   /* per-line increments */
    double n[3], dn[3];  /* world normal and its per-line increment (phong, blinn) */
    double cover;        /* signed x offset of the crossings (edge cover) */
    double cx0, cx1;     /* x range of the boundary curve's control points: the
                            covered crossing's clamp (the curve lies in it) */
    int wind;            /* +1 edge runs down, -1 up (nonzero winding fill) */
} edge_t;

typedef struct poly {
    edge_t e[4];
    int ne;
    long jlast;          /* last scan line any edge crosses */
} poly_t;

typedef struct lcf {
    const camera_t *cam;
    const render_opts_t *o;
    engine_stats_t *st;
    lc_lines_t lc;       /* store, work stack, free ids, scanline z-buffer (lc_loop.h) */
    piece_t *pool;
    size_t pool_n, pool_cap;
    poly_t *act;
    size_t act_n, act_cap;
    int perpix;          /* shade per pixel (phong, blinn) */
    shade_params_t sp;
    long jcur;           /* the scan line being converted */
    /* anti-aliasing (--aa N, aa_float.h): w, h, the patches and jcur are on the
     * N x N sample grid; tol_xy = flat_tol * N (the same tolerance in pixels) */
    int aa;
    double tol_xy;
    int exact;           /* --projection exact: pieces split as homogeneous points (spatch_t.h) */
    aaf_t aaf;
    /* --visibility x-before-z | z-before-x, --alpha (vis_float.h) */
    int use_vis;         /* spans are buffered and resolved per line, not z-buffered */
    lvis_t vis;
    double alpha;
    double *cline;       /* alpha < 1: the blended colour, 3 per pixel */
    double *uline;       /* alpha < 1: the colour beneath the top layer, 3 per pixel */
    double merge_depth;  /* alpha < 1: layers this close in zs are one surface */
    int oom;
    framebuffer_t *fb;   /* the frame (rows out of the anti-aliasing accumulator) */
} lcf_t;


static int32_t piece_new(lcf_t *L)
{
    return lc_id_new(&L->lc, (void **)&L->pool, &L->pool_n, &L->pool_cap, sizeof *L->pool);
}

static int piece_free(lcf_t *L, int32_t id) { return lc_id_free(&L->lc, id); }

void lcf_deviation(const spatch_t *p, double *dxy, double *dz)
{
    const vec3(*g)[4] = (const vec3(*)[4])p->s;
    double mxy = 0.0, mz = 0.0;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            double wi = i / 3.0, wj = j / 3.0;
            /* The bilinear interpolant of the corners at (i/3, j/3). */
            vec3 b = v3_add(v3_add(v3_scale(g[0][0], (1 - wi) * (1 - wj)), v3_scale(g[3][0], wi * (1 - wj))),
                            v3_add(v3_scale(g[0][3], (1 - wi) * wj), v3_scale(g[3][3], wi * wj)));
            vec3 d = v3_sub(g[i][j], b);
            mxy = fmax(mxy, fmax(fabs(d.x), fabs(d.y)));
            mz = fmax(mz, fabs(d.z));
        }
    *dxy = mxy;
    *dz = mz;
}

int lcf_flat(const spatch_t *p, double tol, double ztol, int *dir)
{
    double dxy, dz;
    lcf_deviation(p, &dxy, &dz);
    int xy_ok = dxy <= tol, z_ok = dz <= ztol;
    if (xy_ok && z_ok)
        return 1;
    /* The u-curves' (and v-curves') interior points against their chords. */
    const vec3(*g)[4] = (const vec3(*)[4])p->s;
    double du = 0.0, dv = 0.0;
    for (int a = 0; a < 4; a++)
        for (int k = 1; k < 3; k++) {
            double t = k / 3.0;
            vec3 u = v3_sub(g[k][a], v3_add(v3_scale(g[0][a], 1 - t), v3_scale(g[3][a], t)));
            vec3 v = v3_sub(g[a][k], v3_add(v3_scale(g[a][0], 1 - t), v3_scale(g[a][3], t)));
            du = fmax(du, xy_ok ? fabs(u.z) : fmax(fabs(u.x), fabs(u.y)));
            dv = fmax(dv, xy_ok ? fabs(v.z) : fmax(fabs(v.x), fabs(v.y)));
        }
    *dir = du >= dv ? 0 : 1;
    return 0;
}

int lcf_flat_exact(const spatch_t *p, double tol, double ztol, int *dir)
{
    static const int pi[12] = {0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3}, pj[12] = {1, 2, 0, 1, 2, 3, 0, 1, 2, 3, 1, 2};
    const vec3(*g)[4] = (const vec3(*)[4])p->h;
    double S[4][4][2], H00 = g[0][0].z, hmin = H00;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            hmin = fmin(hmin, g[i][j].z);
            S[i][j][0] = H00 * g[i][j].x - g[0][0].x * g[i][j].z;
            S[i][j][1] = H00 * g[i][j].y - g[0][0].y * g[i][j].z;
        }
    double hc = fmin(fmin(H00, g[3][0].z), fmin(g[0][3].z, g[3][3].z));
    double dS[2] = {0, 0}, mS[2] = {0, 0}, dH = 0;
    for (int n = 0; n < 12; n++) {
        int i = pi[n], j = pj[n];
        double w00 = (3 - i) * (3 - j), w30 = i * (3 - j), w03 = (3 - i) * j, w33 = i * j;
        for (int c = 0; c < 2; c++)
            dS[c] = fmax(dS[c], fabs(9 * S[i][j][c] - (w00 * S[0][0][c] + w30 * S[3][0][c] + w03 * S[0][3][c] +
                                                      w33 * S[3][3][c])));
        dH = fmax(dH, fabs(9 * g[i][j].z - (w00 * g[0][0].z + w30 * g[3][0].z + w03 * g[0][3].z + w33 * g[3][3].z)));
    }
    for (int n = 1; n < 16; n++)
        for (int c = 0; c < 2; c++)
            mS[c] = fmax(mS[c], fabs(S[n / 4][n % 4][c]));
    double rhs = 9 * tol * H00 * hc * hmin;
    int xy_ok = dS[0] * hmin + mS[0] * dH <= rhs && dS[1] * hmin + mS[1] * dH <= rhs;
    int z_ok = p->hn * dH <= 9 * ztol * hmin * hc;
    if (xy_ok && z_ok)
        return 1;
    double du = 0.0, dv = 0.0;
    for (int c = xy_ok ? 2 : 0; c <= (xy_ok ? 2 : 1); c++)
        for (int b = 0; b < 4; b++)
            for (int a = 1; a <= 2; a++) {
                double pu, pu0, pu3, pv, pv0, pv3;
                if (c == 2) {
                    pu = g[a][b].z, pu0 = g[0][b].z, pu3 = g[3][b].z;
                    pv = g[b][a].z, pv0 = g[b][0].z, pv3 = g[b][3].z;
                } else {
                    pu = S[a][b][c], pu0 = S[0][b][c], pu3 = S[3][b][c];
                    pv = S[b][a][c], pv0 = S[b][0][c], pv3 = S[b][3][c];
                }
                du = fmax(du, fabs(3 * pu - ((3 - a) * pu0 + a * pu3)));
                dv = fmax(dv, fabs(3 * pv - ((3 - a) * pv0 + a * pv3)));
            }
    *dir = du >= dv ? 0 : 1;
    return 0;
}

int lcf_backfacing(const spatch_t *p)
{
    /* As SU's test (rtl_model/su.h), in double: every control-net quad's
     * projected diagonals d1 = s(i+1,j+1) - s(i,j), d2 = s(i,j+1) - s(i+1,j)
     * have d1 x d2 > 0 (y down: the quad's u, v normal faces away). */
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            vec3 d1 = v3_sub(p->s[i + 1][j + 1], p->s[i][j]), d2 = v3_sub(p->s[i][j + 1], p->s[i + 1][j]);
            if (!(d1.x * d2.y - d1.y * d2.x > 0.0))
                return 0;
        }
    return 1;
}

static int nonzero(vec3 a, double eps) { return v3_dot(a, a) > eps * eps; }

vec3 lcf_corner_normal(const vec3 w[4][4], int ci, int cj)
{
    int si = ci == 0 ? 1 : -1, sj = cj == 0 ? 1 : -1;
    double scale = 0.0;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            scale = fmax(scale, v3_len(v3_sub(w[i][j], w[0][0])));
    double eps = 1e-9 * scale;
    /* Tangent along u from the corner: the first control point that differs, on
     * the corner's own edge first, then on the next edges inward (a collapsed
     * edge of the other family makes every u step start from the same point). */
    vec3 du = v3(0, 0, 0), dv = v3(0, 0, 0);
    for (int r = 0; r < 4 && !nonzero(du, eps); r++) {
        vec3 base = w[ci][cj + sj * r];
        for (int k = 1; k < 4 && !nonzero(du, eps); k++)
            du = v3_scale(v3_sub(w[ci + si * k][cj + sj * r], base), si);
    }
    for (int r = 0; r < 4 && !nonzero(dv, eps); r++) {
        vec3 base = w[ci + si * r][cj];
        for (int k = 1; k < 4 && !nonzero(dv, eps); k++)
            dv = v3_scale(v3_sub(w[ci + si * r][cj + sj * k], base), sj);
    }
    vec3 n = v3_cross(du, dv);
    if (nonzero(n, eps * eps))
        return n;
    /* Tangents parallel (a pole where the edge rows are collinear): take the
     * next row's tangent across. */
    for (int r = 1; r < 4; r++) {
        vec3 dv2 = v3_scale(v3_sub(w[ci + si * r][3 - cj], w[ci + si * r][cj]), sj);
        n = v3_cross(du, dv2);
        if (nonzero(n, eps * eps))
            return n;
        vec3 du2 = v3_scale(v3_sub(w[3 - ci][cj + sj * r], w[ci][cj + sj * r]), si);
        n = v3_cross(du2, dv);
        if (nonzero(n, eps * eps))
            return n;
    }
    return v3_cross(v3_sub(w[3][3], w[0][0]), v3_sub(w[0][3], w[3][0]));
}

/* Corner order around the polygon: (0,0) -> (3,0) -> (3,3) -> (0,3); edge k runs
 * from corner k to k+1, and edge_ci/cj name its boundary curve's two interior
 * control points in order along the edge. */
static const int corner_i[4] = {0, 3, 3, 0}, corner_j[4] = {0, 0, 3, 3};
static const int edge_ci[4][2] = {{1, 2}, {3, 3}, {2, 1}, {0, 0}};
static const int edge_cj[4][2] = {{0, 0}, {1, 2}, {3, 3}, {2, 1}};

/* Reports the flat piece pc to o->on_piece: every flat piece, also one that
 * lies between sample lines and draws nothing (so records tile the patches
 * the engine subdivided and their count is stats.flat_pieces). */
static void report_piece(const lcf_t *L, const piece_t *pc)
{
    if (!L->o->on_piece)
        return;
    piece_rec_t r;
    memset(&r, 0, sizeof r);
    PL_SIDEBAND_COPY(&r, &pc->g);
    for (int k = 0; k < 4; k++) {
        vec3 s = pc->g.s[corner_i[k]][corner_j[k]];
        r.x[k] = s.x / L->aa; /* anti-aliasing: samples to pixels */
        r.y[k] = s.y / L->aa;
        r.z[k] = s.z;
    }
    L->o->on_piece(L->o->piece_ctx, &r);
}

static int emit_polygon(lcf_t *L, const piece_t *pc, long jcur)
{
    double vx[4], vy[4], vz[4], vi[4], vn[4][3], sx = 0.0, sy = 0.0;
    report_piece(L, pc);
    for (int k = 0; k < 4; k++) {
        int ci = corner_i[k], cj = corner_j[k];
        vec3 s = pc->g.s[ci][cj];
        vx[k] = s.x;
        vy[k] = s.y;
        vz[k] = s.z;
        vi[k] = shade_lambert(L->cam, L->o, lcf_corner_normal(pc->g.w, ci, cj), pc->g.w[ci][cj]);
        vn[k][0] = vn[k][1] = vn[k][2] = 0.0;
        if (L->perpix) {
            /* Unit, oriented towards the eye at the corner (zero stays zero: shaded 0). */
            vec3 n = lcf_corner_normal(pc->g.w, ci, cj);
            double len = v3_len(n);
            if (len > 0.0 && isfinite(len)) {
                n = v3_scale(n, 1.0 / len);
                if (v3_dot(n, v3_sub(L->cam->v.eye, pc->g.w[ci][cj])) < 0.0)
                    n = v3_scale(n, -1.0);
                vn[k][0] = n.x;
                vn[k][1] = n.y;
                vn[k][2] = n.z;
            }
        }
        sx += s.x;
        sy += s.y;
    }
    poly_t P;
    P.ne = 0;
    P.jlast = -1;
    for (int k = 0; k < 4; k++) {
        int a = k, b = (k + 1) & 3;
        if (vy[a] == vy[b])
            continue; /* horizontal: crosses no sample line under the half-open rule */
        int t = vy[a] < vy[b] ? a : b, u = t == a ? b : a;
        long j0 = ysort_line_of(vy[t]);
        long j1 = (long)ceil(vy[u] - 0.5) - 1; /* centres in [ytop, ybot) */
        if (j1 > L->lc.h - 1)
            j1 = L->lc.h - 1;
        if (j0 < jcur)
            j0 = jcur;
        if (j1 < j0)
            continue;
        double inv = 1.0 / (vy[u] - vy[t]);
        edge_t *e = &P.e[P.ne++];
        e->j0 = j0;
        e->j1 = j1;
        e->wind = t == a ? 1 : -1;
        e->dx = (vx[u] - vx[t]) * inv;
        e->dz = (vz[u] - vz[t]) * inv;
        e->di = (vi[u] - vi[t]) * inv;
        double dy = (double)j0 + 0.5 - vy[t];
        e->x = vx[t] + dy * e->dx;
        e->z = vz[t] + dy * e->dz;
        e->i = vi[t] + dy * e->di;
        for (int m = 0; m < 3; m++) {
            e->dn[m] = (vn[u][m] - vn[t][m]) * inv;
            e->n[m] = vn[t][m] + dy * e->dn[m];
        }
        /* Edge cover: move the crossings out, away from the centroid in x, by
         * the boundary curve's largest outward control-point offset measured
         * along x, so the polygon covers the curve (no T-junction cracks). */
        double ddx = vx[b] - vx[a], ddy = vy[b] - vy[a];
        double D = (4.0 * vx[a] - sx) * ddy + (sy - 4.0 * vy[a]) * ddx;
        double out = (D > 0 ? 1.0 : D < 0 ? -1.0 : 0.0) * (ddy > 0 ? 1.0 : -1.0);
        double cover = 0.0;
        e->cx0 = fmin(vx[a], vx[b]);
        e->cx1 = fmax(vx[a], vx[b]);
        for (int m = 0; m < 2; m++) {
            vec3 q = pc->g.s[edge_ci[k][m]][edge_cj[k][m]];
            double h = (q.x - vx[a]) - (q.y - vy[a]) * ddx / ddy;
            cover = fmax(cover, out * h);
            e->cx0 = fmin(e->cx0, q.x);
            e->cx1 = fmax(e->cx1, q.x);
        }
        e->cover = out * cover;
        if (j1 > P.jlast)
            P.jlast = j1;
    }
    if (P.ne < 2)
        return PL_OK; /* flat, but between sample lines: nothing to draw */
    if (pl_grow((void **)&L->act, &L->act_cap, L->act_n + 1, sizeof *L->act))
        return PL_ERR_NOMEM;
    L->act[L->act_n++] = P;
    L->st->polygons++;
    return PL_OK;
}

typedef lc_xing_t xing_t;

/* Scan-converts the span between crossings l and r on line L->jcur. */
static void fill_span(void *ctx, const xing_t *l, const xing_t *r)
{
    lcf_t *L = ctx;
    long i0, i1;
    if (!lc_span_cols(l->x, r->x, L->lc.w, &i0, &i1))
        return;
    double inv = 1.0 / (r->x - l->x);
    double dz = (r->z - l->z) * inv, di = (r->i - l->i) * inv;
    double off = (double)i0 + 0.5 - l->x;
    double z = l->z + off * dz, in = l->i + off * di;
    double dn[3] = {(r->n.x - l->n.x) * inv, (r->n.y - l->n.y) * inv, (r->n.z - l->n.z) * inv};
    double n[3] = {l->n.x + off * dn[0], l->n.y + off * dn[1], l->n.z + off * dn[2]};
    if (L->use_vis) { /* hook: vis_float.h buffers the span; the line is resolved after scan_active */
        L->st->span_pixels += (uint64_t)(i1 - i0 + 1);
        if (lvis_push(&L->vis, i0, i1, z, dz, in, di, n, dn))
            L->oom = 1;
        return;
    }
    for (long i = i0; i <= i1; i++, z += dz, in += di, n[0] += dn[0], n[1] += dn[1], n[2] += dn[2]) {
        L->st->span_pixels++;
        if (z < L->lc.zline[i]) {
            L->lc.zline[i] = z;
            if (L->perpix)
                L->lc.iline[i] = shade_eval(&L->sp, v3(n[0], n[1], n[2]), L->cam->light_dir,
                                            camera_eye_dir(L->cam, ((double)i + 0.5) / L->aa,
                                                           ((double)L->jcur + 0.5) / L->aa));
            else
                L->lc.iline[i] = in;
            L->lc.mline[i] = 1;
            L->st->pixels_written++;
        }
    }
}

/* vis_float.h's pixel: shade as fill_span does, then write, or blend over
 * what lies behind (c = alpha c_near + (1 - alpha) c_behind). */
static void lcf_vis_paint(void *ctx, long i, double z, double in, const double n[3])
{
    lcf_t *L = ctx;
    double I = L->perpix ? shade_eval(&L->sp, v3(n[0], n[1], n[2]), L->cam->light_dir,
                                      camera_eye_dir(L->cam, (double)i + 0.5, (double)L->jcur + 0.5))
                         : in;
    if (L->alpha < 1.0) {
        /* A layer within merge_depth of the top one is the same surface (seams
         * overlap by the edge cover): it replaces the top layer over what lay
         * beneath (uline) instead of stacking on it; as ZB (zb_vis.h). */
        const vec3 c = L->o->colour;
        double *px = &L->cline[3 * i], *beh = &L->uline[3 * i];
        int merge = L->lc.mline[i] && fabs(z - L->lc.zline[i]) <= L->merge_depth;
        if (!merge)
            for (int m = 0; m < 3; m++)
                beh[m] = L->lc.mline[i] ? px[m] : 0.0;
        px[0] = L->alpha * (I * c.x) + (1.0 - L->alpha) * beh[0];
        px[1] = L->alpha * (I * c.y) + (1.0 - L->alpha) * beh[1];
        px[2] = L->alpha * (I * c.z) + (1.0 - L->alpha) * beh[2];
    } else {
        L->lc.iline[i] = I;
    }
    L->lc.zline[i] = z;
    L->lc.mline[i] = 1;
}

/* Scan-convert every active polygon on line j, then step their edges and retire
 * the ones that end here. */
static void scan_active(lcf_t *L, long j)
{
    size_t k = 0;
    L->jcur = j;
    while (k < L->act_n) {
        poly_t *P = &L->act[k];
        xing_t x[4];
        int n = 0;
        for (int e = 0; e < P->ne; e++) {
            edge_t *E = &P->e[e];
            if (j < E->j0 || j > E->j1)
                continue;
            x[n++] = (xing_t){fmin(fmax(E->x + E->cover, E->cx0), E->cx1), E->z, E->i, E->wind,
                              {E->n[0], E->n[1], E->n[2]}};
            E->x += E->dx;
            E->z += E->dz;
            E->i += E->di;
            for (int m = 0; m < 3; m++)
                E->n[m] += E->dn[m];
        }
        /* Sort the crossings by x; fill where the winding number is nonzero (a
         * twisted or self-overlapping outline is filled once). */
        lc_fill_winding(x, n, fill_span, L);
        if (P->jlast <= j)
            L->act[k] = L->act[--L->act_n];
        else
            k++;
    }
}

static void piece_bounds(const spatch_t *g, double *x0, double *x1, double *y0, double *y1)
{
    double a = INFINITY, b = -INFINITY, c = INFINITY, d = -INFINITY;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            vec3 s = g->s[i][j];
            a = fmin(a, s.x);
            b = fmax(b, s.x);
            c = fmin(c, s.y);
            d = fmax(d, s.y);
        }
    *x0 = a;
    *x1 = b;
    *y0 = c;
    *y1 = d;
}

/* Step 2 for one piece popped on line j. Returns 0 or a negative pl_err. */
static int process_piece(lcf_t *L, int32_t id, long j)
{
    double yc = (double)j + 0.5;
    double x0, x1, y0, y1;
    piece_bounds(&L->pool[id].g, &x0, &x1, &y0, &y1);
    if (x1 < 0.5 || x0 > L->lc.w - 0.5 || y1 < yc || y0 > L->lc.h - 0.5) {
        L->st->culled_pieces++;
        return piece_free(L, id);
    }
    if (y0 > yc) {
        /* No longer reaches this line: back to the store, bucket of its own top. */
        L->st->rebucketed++;
        return ysort_push(&L->lc.ys, (int)ysort_line_of(y0), id);
    }
    if (L->o->cull_backfaces && lcf_backfacing(&L->pool[id].g)) {
        L->st->backface_culled++;
        return piece_free(L, id);
    }
    piece_t *pc = &L->pool[id];
    int capped = pc->depth >= L->o->max_depth, dir = 0;
    double ztol = L->o->flat_tol * pc->g.zscale;
    if (capped || (L->exact ? lcf_flat_exact(&pc->g, L->tol_xy, ztol, &dir) : lcf_flat(&pc->g, L->tol_xy, ztol, &dir))) {
        L->st->flat_pieces++;
        L->st->depth_capped += (uint64_t)capped;
        int rc = emit_polygon(L, pc, j);
        return rc ? rc : piece_free(L, id);
    }
    int32_t a = piece_new(L), b = piece_new(L);
    if (a < 0 || b < 0)
        return PL_ERR_NOMEM;
    pc = &L->pool[id]; /* the pool may have moved */
    piece_t *pa = &L->pool[a], *pb = &L->pool[b];
    spatch_split(&pc->g, dir, L->exact, &pa->g, &pb->g);
    pa->depth = pb->depth = pc->depth + 1;
    if ((uint64_t)pa->depth > L->st->max_depth)
        L->st->max_depth = (uint64_t)pa->depth;
    L->st->splits++;
    int rc = piece_free(L, id);
    if (rc)
        return rc;
    if (lc_push(&L->lc, b) || lc_push(&L->lc, a))
        return PL_ERR_NOMEM;
    return PL_OK;
}

/* process_piece as lc_loop's process function. */
static int lcf_process(void *ctx, int32_t id, long j) { return process_piece(ctx, id, j); }

/* Step 3 as lc_run's scan function: the peak of the store in words, the
 * scan conversion (and with --visibility the resolve); with anti-aliasing the
 * sub-line goes into the accumulator, and the pixel row out after its last. */
static int lcf_scan(void *ctx, long j)
{
    lcf_t *L = ctx;
    engine_stats_t *st = L->st;
    const render_opts_t *o = L->o;
    uint64_t words = (uint64_t)L->lc.ys.count * LCF_WORDS_INACTIVE + (uint64_t)L->act_n * LCF_WORDS_ACTIVE;
    if (4u * words > st->peak_bytes) {
        uint64_t n = (uint64_t)L->lc.ys.count + (uint64_t)L->act_n;
        st->peak_bytes = 4u * words;
        st->words_per_element = n ? (words + n / 2) / n : 0;
    }
    if (L->cline)
        memset(L->cline, 0, (size_t)L->lc.w * 3 * sizeof *L->cline); /* all-zero bits are 0.0 (IEEE 754) */
    scan_active(L, j);
    if (L->use_vis) {
        if (L->oom)
            return PL_ERR_NOMEM;
        lvis_resolve(&L->vis, lcf_vis_paint, L);
    }
    if (L->aa <= 1)
        return 0;
    aaf_subline(&L->aaf, L->lc.zline, L->lc.iline, L->lc.mline, o->colour);
    if (j % L->aa == L->aa - 1) {
        aaf_row(&L->aaf, L->fb, j / L->aa);
        long r = j / L->aa + 1, hp = L->fb->height, stp = hp / 100 > 0 ? hp / 100 : 1;
        if (o->progress && (r % stp == 0 || r == hp))
            o->progress(o->progress_ctx, (int)r, (int)hp);
    }
    return 1;
}

static void lcf_free(lcf_t *L)
{
    free(L->pool);
    free(L->act);
    free(L->cline);
    free(L->uline);
    lvis_free(&L->vis);
    lc_lines_free(&L->lc);
    aaf_free(&L->aaf);
}

static int lcf_render(const screen_scene_t *ss, const camera_t *cam, const render_opts_t *o,
                      framebuffer_t *fb, engine_stats_t *st, pl_diag_t *d)
{
    struct timespec t0;
    int lim_rc = engine_render_begin(ss, o, fb, st, &t0, d);
    if (lim_rc)
        return lim_rc;
    lcf_t L;
    memset(&L, 0, sizeof L);
    L.cam = cam;
    L.o = o;
    L.st = st;
    /* Anti-aliasing (aa_float.h): the sample grid. */
    if (!aaf_valid(o->aa))
        return pl_diag_set(d, PL_ERR_RANGE, NULL, 0, "float engine: --aa %d: must be 1, 2, 4, 8 or 16", o->aa);
    L.aa = o->aa;
    st->aa_samples = L.aa > 1 ? (uint64_t)L.aa * (uint64_t)L.aa : 0;
    L.tol_xy = o->flat_tol * L.aa;
    L.exact = o->projection == RENDER_PROJ_EXACT;
    L.lc.w = fb->width * L.aa;
    L.lc.h = fb->height * L.aa;
    L.sp = render_opts_shade_params(o);
    L.perpix = o->shading == SHADE_PHONG || o->shading == SHADE_BLINN;
    L.alpha = o->alpha;
    if (!(o->alpha > 0.0 && o->alpha <= 1.0) || (o->alpha < 1.0 && o->visibility != VIS_Z_BEFORE_X))
        return pl_diag_set(d, PL_ERR_USAGE, NULL, 0,
                           "float engine: alpha must be in (0, 1], and below 1 needs --visibility z-before-x");
    if (o->alpha < 1.0 && L.aa > 1) /* the sub-line accumulator takes opaque intensities only */
        return pl_diag_set(d, PL_ERR_USAGE, NULL, 0, "float engine: --alpha below 1 with --aa is not supported");
    L.use_vis = o->visibility == VIS_X_BEFORE_Z || o->visibility == VIS_Z_BEFORE_X;
    if (L.use_vis && lvis_init(&L.vis, L.lc.w, o->visibility, st)) {
        lcf_free(&L);
        return pl_diag_set(d, PL_ERR_NOMEM, NULL, 0, "float engine: out of memory");
    }
    /* the caller sets it from zb.merge_depth, engine rtl's depth (rtl_opts_apply) */
    L.merge_depth = o->merge_depth;
    if (L.alpha < 1.0 && (!(L.cline = malloc((size_t)L.lc.w * 3 * sizeof *L.cline)) ||
                          !(L.uline = malloc((size_t)L.lc.w * 3 * sizeof *L.uline)))) {
        lcf_free(&L);
        return pl_diag_set(d, PL_ERR_NOMEM, NULL, 0, "float engine: out of memory");
    }
    if (lc_lines_init(&L.lc, L.lc.w, L.lc.h) || (L.aa > 1 && aaf_init(&L.aaf, L.aa, fb->width)))
        goto nomem;
    fb_clear(fb);

    /* Step 1: Y-sort the patches by the top of their control hull. */
    for (size_t k = 0; k < ss->count; k++) {
        double x0, x1, y0, y1;
        piece_bounds(&ss->patches[k], &x0, &x1, &y0, &y1);
        x0 *= L.aa, x1 *= L.aa, y0 *= L.aa, y1 *= L.aa; /* anti-aliasing: sample grid (exact) */
        long line = lc_first_line(x0, x1, y0, y1, L.lc.w, L.lc.h);
        if (line < 0) {
            st->culled_pieces++;
            continue;
        }
        int32_t id = piece_new(&L);
        if (id < 0)
            goto nomem;
        L.pool[id].g = ss->patches[k];
        L.pool[id].depth = 0;
        for (int i = 0; i < 4 && L.aa > 1; i++) /* anti-aliasing: to the sample grid */
            for (int m = 0; m < 4; m++) {
                L.pool[id].g.s[i][m].x *= L.aa;
                L.pool[id].g.s[i][m].y *= L.aa;
                L.pool[id].g.h[i][m].x *= L.aa;
                L.pool[id].g.h[i][m].y *= L.aa;
            }
        if (ysort_push(&L.lc.ys, (int)line, id))
            goto nomem;
    }
    if (L.lc.ys.count > st->peak_store)
        st->peak_store = L.lc.ys.count;

    /* Steps 2-4 per line: subdivide this line's pieces until they leave it or
     * are flat (lcf_process), scan-convert into the scanline z-buffer
     * (lcf_scan), then line out. */
    L.fb = fb;
    const lc_engine_t eng = {lcf_process, lcf_scan, &L.act_n, L.cline, 1};
    if (lc_run(&L.lc, &eng, &L, o, st, fb))
        goto nomem;
    st->covered_pixels = fb_covered(fb);
    lcf_free(&L);
    engine_render_time(st, &t0);
    return PL_OK;
nomem:
    lcf_free(&L);
    return pl_diag_set(d, PL_ERR_NOMEM, NULL, 0, "float engine: out of memory");
}

const engine_t engine_float = {
    .name = "float",
    .summary = "double-precision Lane-Carpenter reference (paper sec. 5)",
    .caps = ENGINE_CAP_AA | ENGINE_CAP_CULL | ENGINE_CAP_VIS | ENGINE_CAP_PROJECTION,
    .render = lcf_render,
};
