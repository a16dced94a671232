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

int nm_quad_roots(double a, double b, double c, double tiny, double r[2])
{
    int n = 0;
    if (fabs(a) <= tiny) {
        if (fabs(b) > tiny)
            r[n++] = -c / b;
        return n;
    }
    double disc = b * b - 4.0 * a * c;
    if (disc > 0.0) {
        double q = -0.5 * (b + (b >= 0.0 ? 1.0 : -1.0) * sqrt(disc)); /* no cancellation */
        r[n++] = q / a;
        if (q != 0.0)
            r[n++] = c / q;
    }
    if (n == 2 && r[1] < r[0]) {
        double x = r[0];
        r[0] = r[1];
        r[1] = x;
    }
    return n;
}

double nm_bisect(double (*eval)(const double c[4], double t), const double c[4], double level, double lo,
                 double hi, double ftol, double width, int max_iter)
{
    double flo = eval(c, lo) - level;
    for (int it = 0; it < max_iter && hi - lo > width; it++) {
        double m = 0.5 * (lo + hi);
        if (m <= lo || m >= hi)
            break; /* no double strictly inside: m is the answer either way */
        double fm = eval(c, m) - level;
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
