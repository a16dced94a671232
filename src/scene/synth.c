/* synth.c - synthetic scenes: n gently curved random bicubic patches.
 *
 * Each patch is a square sheet of side L = SYNTH_SIDE / sqrt(n) centred at a
 * uniform point of the cube [-1,1]^3, in a uniformly random orientation. Its
 * control points are the bilinear (here planar) sheet p[i][j] = c + (i/3 - 1/2)
 * L e1 + (j/3 - 1/2) L e2, each moved along the sheet's normal by a uniform
 * bump in [-0.2 L, 0.2 L]. The total area n L^2 is thus the same for every n,
 * so a fixed view's covered pixels stay roughly constant while the patch count
 * grows: the patch-count sweep varies n alone.
 *
 * Determinism: the generator is splitmix64, written here; orientations come
 * from rejection sampling in the unit ball and Gram-Schmidt (only +, *, / and
 * sqrt, all correctly rounded in IEEE 754), so a given (n, seed) gives the same
 * bytes on every conforming platform. Every coordinate is finite and within
 * |2.5| (centre 1 + half diagonal 0.71 L + bump 0.2 L, L <= 1.5), far inside
 * SCENE_MAX_COORD.
 */
#include "synth.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define SYNTH_SIDE 1.5   /* side of the single patch when n = 1 */
#define SYNTH_BUMP 0.2   /* bump amplitude, fraction of the side */

/* splitmix64 (Steele, Lea and Flood): one 64-bit state, full period. */
static uint64_t synth_next(uint64_t *s)
{
    uint64_t z = (*s += UINT64_C(0x9e3779b97f4a7c15));
    z = (z ^ (z >> 30)) * UINT64_C(0xbf58476d1ce4e5b9);
    z = (z ^ (z >> 27)) * UINT64_C(0x94d049bb133111eb);
    return z ^ (z >> 31);
}

/* Uniform in [-1, 1): the top 53 bits as a fraction, exactly representable. */
static double synth_sym(uint64_t *s)
{
    return (double)(synth_next(s) >> 11) * (2.0 / 9007199254740992.0) - 1.0;
}

/* A uniform unit vector: rejection sampling in the unit ball (acceptance pi/6). */
static vec3 synth_unit(uint64_t *s)
{
    for (;;) {
        vec3 v = v3(synth_sym(s), synth_sym(s), synth_sym(s));
        double l2 = v3_dot(v, v);
        if (l2 > 1e-4 && l2 <= 1.0)
            return v3_scale(v, 1.0 / sqrt(l2));
    }
}

static void synth_patch(uint64_t *s, double side, patch_t *p)
{
    vec3 c = v3(synth_sym(s), synth_sym(s), synth_sym(s));
    vec3 nrm = synth_unit(s);
    /* e1: a second uniform direction made orthogonal to the normal; its angle
     * about the normal is uniform. Retry when nearly parallel. */
    vec3 e1;
    for (;;) {
        vec3 t = synth_unit(s);
        e1 = v3_sub(t, v3_scale(nrm, v3_dot(t, nrm)));
        double l = v3_len(e1);
        if (l > 1e-3) {
            e1 = v3_scale(e1, 1.0 / l);
            break;
        }
    }
    vec3 e2 = v3_cross(nrm, e1);
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            double u = (i / 3.0 - 0.5) * side, v = (j / 3.0 - 0.5) * side;
            double b = SYNTH_BUMP * side * synth_sym(s);
            p->p[i][j] = v3_add(c, v3_add(v3_add(v3_scale(e1, u), v3_scale(e2, v)), v3_scale(nrm, b)));
        }
}

int scene_synthetic(size_t n, uint64_t seed, scene_t *out)
{
    if (!out)
        return PL_ERR_USAGE;
    memset(out, 0, sizeof *out);
    if (n < 1 || n > SCENE_MAX_PATCHES)
        return PL_ERR_RANGE;
    out->patches = malloc(n * sizeof *out->patches);
    if (!out->patches)
        return PL_ERR_NOMEM;
    /* Mix the seed once so that neighbouring seeds start far apart. */
    uint64_t st = seed;
    st = synth_next(&st) ^ (uint64_t)n;
    double side = SYNTH_SIDE / sqrt((double)n);
    for (size_t k = 0; k < n; k++)
        synth_patch(&st, side, &out->patches[k]);
    out->count = n;
    out->z_up = 0;
    snprintf(out->name, sizeof out->name, "random-%zu-%llu", n, (unsigned long long)seed);
    return 0;
}

/* The sphere: 8 patches, 2 hemispheres x 4 quadrants of longitude, each the
 * tensor product of two cubic Bezier quarter circles (not rational, so not
 * exact: the radius deviates from 1 by at most about 2.7e-4 on each arc).
 * The quarter circle from angle 0 to 90 degrees has control points
 *     C0 = (1, 0), C1 = (1, K), C2 = (K, 1), C3 = (0, 1),  K = 4 (sqrt 2 - 1) / 3
 * (0.5523, the arc whose midpoint lies on the circle). A patch of the upper
 * hemisphere in quadrant q (longitude from 90 q to 90 q + 90 degrees) is
 *     P[i][j] = (rho_j * R_q(C_i), zeta_j),   (rho_j, zeta_j) = C_j,
 * R_q the rotation by 90 q degrees about z: i runs along the longitude
 * (counter-clockwise seen from +z), j from the equator (j = 0) to the pole
 * (j = 3, a collapsed edge: rho_3 = 0). At the equator dP/du is along the
 * longitude's tangent and dP/dv along +z, so dP/du x dP/dv points outward;
 * elsewhere it stays so (at the pole's collapsed edge the cross product
 * vanishes, its limit is outward). The lower hemisphere mirrors z (which
 * flips the orientation) and runs i backwards (which flips it back). The
 * patches share their boundary curves exactly, so the surface is closed. */
int scene_sphere(scene_t *out)
{
    if (!out)
        return PL_ERR_USAGE;
    memset(out, 0, sizeof *out);
    out->patches = malloc(8 * sizeof *out->patches);
    if (!out->patches)
        return PL_ERR_NOMEM;
    const double K = 4.0 * (sqrt(2.0) - 1.0) / 3.0;
    const double c[4][2] = {{1, 0}, {1, K}, {K, 1}, {0, 1}};
    size_t n = 0;
    for (int h = 0; h < 2; h++)
        for (int q = 0; q < 4; q++) {
            patch_t *p = &out->patches[n++];
            /* rotation by 90 q degrees, exactly: (x, y) -> (cs x - sn y, sn x + cs y) */
            const int cs[4] = {1, 0, -1, 0}, sn[4] = {0, 1, 0, -1};
            for (int i = 0; i < 4; i++)
                for (int j = 0; j < 4; j++) {
                    int a = h ? 3 - i : i;
                    double x = c[a][0], y = c[a][1], rho = c[j][0], zeta = c[j][1];
                    p->p[i][j] = v3(rho * (cs[q] * x - sn[q] * y), rho * (sn[q] * x + cs[q] * y), h ? -zeta : zeta);
                }
        }
    out->count = n;
    out->z_up = 1;
    snprintf(out->name, sizeof out->name, "sphere");
    return 0;
}
