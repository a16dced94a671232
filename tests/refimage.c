/* refimage.c - see refimage.h. */
#include "refimage.h"

#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <cmocka.h>

/* ---- The independent reference: its own surface evaluation, its own perspective
 * projection of true surface points, and its own triangle coverage at pixel
 * centres. It shares no code with the engine or the camera. */
static void ref_eval(const patch_t *p, double u, double v, double out[3])
{
    double bu[4] = {(1 - u) * (1 - u) * (1 - u), 3 * u * (1 - u) * (1 - u), 3 * u * u * (1 - u), u * u * u};
    double bv[4] = {(1 - v) * (1 - v) * (1 - v), 3 * v * (1 - v) * (1 - v), 3 * v * v * (1 - v), v * v * v};
    out[0] = out[1] = out[2] = 0.0;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            double b = bu[i] * bv[j];
            out[0] += b * p->p[i][j].x;
            out[1] += b * p->p[i][j].y;
            out[2] += b * p->p[i][j].z;
        }
}

static void norm3(double a[3])
{
    double l = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    a[0] /= l, a[1] /= l, a[2] /= l;
}

static void cross3(const double a[3], const double b[3], double r[3])
{
    r[0] = a[1] * b[2] - a[2] * b[1];
    r[1] = a[2] * b[0] - a[0] * b[2];
    r[2] = a[0] * b[1] - a[1] * b[0];
}

static void fill_tri(uint8_t *m, int w, int h, const double a[2], const double b[2], const double c[2])
{
    double x0 = fmin(a[0], fmin(b[0], c[0])), x1 = fmax(a[0], fmax(b[0], c[0]));
    double y0 = fmin(a[1], fmin(b[1], c[1])), y1 = fmax(a[1], fmax(b[1], c[1]));
    int i0 = (int)fmax(0, ceil(x0 - 0.5)), i1 = (int)fmin(w - 1, floor(x1 - 0.5));
    int j0 = (int)fmax(0, ceil(y0 - 0.5)), j1 = (int)fmin(h - 1, floor(y1 - 0.5));
    double area = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    if (area == 0.0)
        return;
    double s = area > 0 ? 1.0 : -1.0;
    for (int j = j0; j <= j1; j++)
        for (int i = i0; i <= i1; i++) {
            double px = i + 0.5, py = j + 0.5;
            double e0 = s * ((b[0] - a[0]) * (py - a[1]) - (b[1] - a[1]) * (px - a[0]));
            double e1 = s * ((c[0] - b[0]) * (py - b[1]) - (c[1] - b[1]) * (px - b[0]));
            double e2 = s * ((a[0] - c[0]) * (py - c[1]) - (a[1] - c[1]) * (px - c[0]));
            if (e0 >= 0 && e1 >= 0 && e2 >= 0)
                m[(size_t)j * w + i] = 1;
        }
}

uint8_t *reference_mask(const scene_t *s, const view_t *v, int n, int approx)
{
    double fwd[3] = {v->look_at.x - v->eye.x, v->look_at.y - v->eye.y, v->look_at.z - v->eye.z};
    double up[3] = {v->up.x, v->up.y, v->up.z}, right[3], upv[3];
    norm3(fwd);
    cross3(fwd, up, right);
    norm3(right);
    cross3(right, fwd, upv);
    double f = 0.5 * v->height / tan(v->fov_deg * 3.14159265358979323846 / 360.0);
    uint8_t *m = calloc((size_t)v->width * v->height, 1);
    double(*pts)[2] = malloc(sizeof *pts * (size_t)(n + 1) * (n + 1));
    assert_non_null(m);
    assert_non_null(pts);
    for (size_t k = 0; k < s->count; k++) {
        patch_t proj;
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) {
                vec3 q = s->patches[k].p[i][j];
                double r[3] = {q.x - v->eye.x, q.y - v->eye.y, q.z - v->eye.z};
                double ze = r[0] * fwd[0] + r[1] * fwd[1] + r[2] * fwd[2];
                proj.p[i][j].x = 0.5 * v->width + f * (r[0] * right[0] + r[1] * right[1] + r[2] * right[2]) / ze;
                proj.p[i][j].y = 0.5 * v->height - f * (r[0] * upv[0] + r[1] * upv[1] + r[2] * upv[2]) / ze;
                proj.p[i][j].z = 0.0;
            }
        for (int a = 0; a <= n; a++)
            for (int b = 0; b <= n; b++) {
                double p[3];
                if (approx) {
                    ref_eval(&proj, (double)a / n, (double)b / n, p);
                    pts[a * (n + 1) + b][0] = p[0];
                    pts[a * (n + 1) + b][1] = p[1];
                    continue;
                }
                ref_eval(&s->patches[k], (double)a / n, (double)b / n, p);
                double r[3] = {p[0] - v->eye.x, p[1] - v->eye.y, p[2] - v->eye.z};
                double ze = r[0] * fwd[0] + r[1] * fwd[1] + r[2] * fwd[2];
                pts[a * (n + 1) + b][0] = 0.5 * v->width + f * (r[0] * right[0] + r[1] * right[1] + r[2] * right[2]) / ze;
                pts[a * (n + 1) + b][1] = 0.5 * v->height - f * (r[0] * upv[0] + r[1] * upv[1] + r[2] * upv[2]) / ze;
            }
        for (int a = 0; a < n; a++)
            for (int b = 0; b < n; b++) {
                const double *p00 = pts[a * (n + 1) + b], *p10 = pts[(a + 1) * (n + 1) + b];
                const double *p01 = pts[a * (n + 1) + b + 1], *p11 = pts[(a + 1) * (n + 1) + b + 1];
                fill_tri(m, v->width, v->height, p00, p10, p11);
                fill_tri(m, v->width, v->height, p00, p11, p01);
            }
    }
    free(pts);
    return m;
}

/* See refimage.h. */
uint64_t count_missing_interior(const uint8_t *got, const uint8_t *ref, int w, int h)
{
    uint64_t n = 0;
    for (int j = 1; j < h - 1; j++)
        for (int i = 1; i < w - 1; i++) {
            if (got[(size_t)j * w + i])
                continue;
            int all = 1;
            for (int dj = -1; dj <= 1; dj++)
                for (int di = -1; di <= 1; di++)
                    all &= ref[(size_t)(j + dj) * w + i + di] != 0;
            n += (uint64_t)all;
        }
    return n;
}

uint64_t count_stray(const uint8_t *got, const uint8_t *ref, int w, int h)
{
    uint64_t n = 0;
    for (int j = 0; j < h; j++)
        for (int i = 0; i < w; i++) {
            if (!got[(size_t)j * w + i])
                continue;
            int any = 0;
            for (int dj = -1; dj <= 1; dj++)
                for (int di = -1; di <= 1; di++) {
                    int y = j + dj, x = i + di;
                    if (x >= 0 && y >= 0 && x < w && y < h)
                        any |= ref[(size_t)y * w + x] != 0;
                }
            if (!any && getenv("PL_DEBUG_STRAY") && n < 40)
                printf("# stray at %d,%d\n", i, j);
            n += (uint64_t)!any;
        }
    return n;
}

void reference_holes(const scene_t *s, const view_t *v, int n, int approx, const uint8_t *got, uint64_t *holes,
                     uint64_t *strays)
{
    uint8_t *ref = reference_mask(s, v, n, approx);
    *holes = count_missing_interior(got, ref, v->width, v->height);
    *strays = count_stray(got, ref, v->width, v->height);
    free(ref);
}
