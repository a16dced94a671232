/* numerics.c - see numerics.h. */
#include "numerics.h"

#include <math.h>

#include "bezier.h"

uint8_t nm_to8(double v)
{
    if (!(v > 0.0))
        return 0;
    if (v >= 1.0)
        return 255;
    return (uint8_t)lrint(v * 255.0);
}

void nm_put_rgb(uint8_t px[3], double in, vec3 colour)
{
    px[0] = nm_to8(in * colour.x);
    px[1] = nm_to8(in * colour.y);
    px[2] = nm_to8(in * colour.z);
}

double nm_bisect(double (*f)(const void *ctx, double t), const void *ctx, double lo, double hi, double ftol,
                 double width, int max_iter)
{
    double flo = f(ctx, lo);
    for (int it = 0; it < max_iter && hi - lo > width; it++) {
        double m = 0.5 * (lo + hi);
        if (m <= lo || m >= hi)
            break; /* no double strictly inside: m is the answer either way */
        double fm = f(ctx, m);
        if (fabs(fm) <= ftol)
            return m;
        if ((fm < 0.0) == (flo < 0.0)) {
            lo = m;
            flo = fm;
        } else {
            hi = m;
        }
    }
    return 0.5 * (lo + hi);
}

vec3 nm_nudged_normal(const vec3 w[4][4], double u, double v, double tiny, double hmax)
{
    for (double h = 0.0; h <= hmax; h = h == 0.0 ? 1e-6 : h * 10.0) {
        double uu = u < 0.5 ? u + h : u - h, vv = v < 0.5 ? v + h : v - h;
        vec3 pu, pv;
        bz_deriv_grid(w, uu, vv, &pu, &pv);
        vec3 n = v3_cross(pu, pv);
        double l = v3_len(n);
        if (l > tiny && isfinite(l))
            return n;
    }
    return v3(0, 0, 0);
}
