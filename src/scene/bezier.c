#include "bezier.h"

#include <math.h>

void bz_split_curve(const double p[4], double q[4], double r[4])
{
    double q1 = (p[0] + p[1]) * 0.5;
    double r2 = (p[2] + p[3]) * 0.5;
    double m = (p[1] + p[2]) * 0.25;
    double q2 = q1 * 0.5 + m;
    double r1 = m + r2 * 0.5;
    double q3 = (q2 + r1) * 0.5;
    q[0] = p[0]; q[1] = q1; q[2] = q2; q[3] = q3;
    r[0] = q3;   r[1] = r1; r[2] = r2; r[3] = p[3];
}

double bz_eval_curve(const double p[4], double t)
{
    double s = 1.0 - t;
    return s * s * s * p[0] + 3.0 * s * s * t * p[1] + 3.0 * s * t * t * p[2] + t * t * t * p[3];
}

static void split_vec_curve(const vec3 *in[4], vec3 *lo[4], vec3 *hi[4])
{
    double p[4], q[4], r[4];
    for (int c = 0; c < 3; c++) {
        for (int k = 0; k < 4; k++)
            p[k] = c == 0 ? in[k]->x : c == 1 ? in[k]->y : in[k]->z;
        bz_split_curve(p, q, r);
        for (int k = 0; k < 4; k++) {
            double *dl = c == 0 ? &lo[k]->x : c == 1 ? &lo[k]->y : &lo[k]->z;
            double *dh = c == 0 ? &hi[k]->x : c == 1 ? &hi[k]->y : &hi[k]->z;
            *dl = q[k];
            *dh = r[k];
        }
    }
}

void bz_split_grid(const vec3 g[4][4], int dir, vec3 lo[4][4], vec3 hi[4][4])
{
    for (int a = 0; a < 4; a++) {
        const vec3 *in[4];
        vec3 *l[4], *h[4];
        for (int k = 0; k < 4; k++) {
            int i = dir == 0 ? k : a, j = dir == 0 ? a : k;
            in[k] = &g[i][j];
            l[k] = &lo[i][j];
            h[k] = &hi[i][j];
        }
        split_vec_curve(in, l, h);
    }
}

void bz_bernstein(double t, double b[4])
{
    double s = 1.0 - t;
    b[0] = s * s * s;
    b[1] = 3.0 * s * s * t;
    b[2] = 3.0 * s * t * t;
    b[3] = t * t * t;
}

static void bernstein_d(double t, double d[4])
{
    double s = 1.0 - t;
    d[0] = -3.0 * s * s;
    d[1] = 3.0 * s * s - 6.0 * s * t;
    d[2] = 6.0 * s * t - 3.0 * t * t;
    d[3] = 3.0 * t * t;
}

static vec3 combine(const vec3 g[4][4], const double bu[4], const double bv[4])
{
    vec3 r = v3(0, 0, 0);
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            r = v3_add(r, v3_scale(g[i][j], bu[i] * bv[j]));
    return r;
}

vec3 bz_eval_grid(const vec3 g[4][4], double u, double v)
{
    double bu[4], bv[4];
    bz_bernstein(u, bu);
    bz_bernstein(v, bv);
    return combine(g, bu, bv);
}

void bz_deriv_grid(const vec3 g[4][4], double u, double v, vec3 *du, vec3 *dv)
{
    double bu[4], bv[4], du_[4], dv_[4];
    bz_bernstein(u, bu);
    bz_bernstein(v, bv);
    bernstein_d(u, du_);
    bernstein_d(v, dv_);
    *du = combine(g, du_, bv);
    *dv = combine(g, bu, dv_);
}

double bz_dist_point_segment(vec3 p, vec3 a, vec3 b)
{
    vec3 ab = v3_sub(b, a), ap = v3_sub(p, a);
    double l2 = v3_dot(ab, ab);
    if (l2 <= 0.0)
        return v3_len(ap);
    double t = v3_dot(ap, ab) / l2;
    t = t < 0.0 ? 0.0 : t > 1.0 ? 1.0 : t;
    return v3_len(v3_sub(ap, v3_scale(ab, t)));
}
