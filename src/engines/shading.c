/* shading.c - the intensity models of sec. 2.2 (see shading.h, docs/shading.md). */
#include "shading.h"

#include <string.h>

int shade_model_parse(const char *name, shade_model_t *m)
{
    if (strcmp(name, "gouraud") == 0)
        *m = SHADE_GOURAUD;
    else if (strcmp(name, "phong") == 0)
        *m = SHADE_PHONG;
    else if (strcmp(name, "blinn") == 0)
        *m = SHADE_BLINN;
    else
        return -1;
    return 0;
}

const char *shade_model_name(shade_model_t m)
{
    switch (m) {
    case SHADE_PHONG: return "phong";
    case SHADE_BLINN: return "blinn";
    default: return "gouraud";
    }
}

static double clamp01(double v)
{
    if (!(v > 0.0)) /* also NaN */
        return 0.0;
    return v < 1.0 ? v : 1.0;
}

/* Unit a into *u; 0 when a is zero or not finite. */
static int unit(vec3 a, vec3 *u)
{
    double len = v3_len(a);
    if (!(len > 1e-300) || !isfinite(len))
        return 0;
    *u = v3_scale(a, 1.0 / len);
    return 1;
}

/* The unit vectors N (oriented towards E), L, E and the cosines N.L, N.E.
 * Returns 0 when any vector is degenerate. */
typedef struct frame {
    vec3 n, l, e;
    double nl, ne;
} frame_t;

static int make_frame(vec3 n, vec3 l, vec3 e, frame_t *f)
{
    if (!unit(n, &f->n) || !unit(l, &f->l) || !unit(e, &f->e))
        return 0;
    f->ne = v3_dot(f->n, f->e);
    if (f->ne < 0.0) {
        f->n = v3_scale(f->n, -1.0);
        f->ne = -f->ne;
    }
    f->nl = v3_dot(f->n, f->l);
    return 1;
}

/* The halfway vector H = normalize(L + E); 0 when L = -E. */
static int halfway(const frame_t *f, vec3 *h) { return unit(v3_add(f->l, f->e), h); }

double shade_eval_lambert(double s, vec3 n, vec3 l, vec3 e)
{
    frame_t f;
    if (!make_frame(n, l, e, &f) || !(f.nl > 0.0))
        return 0.0;
    return clamp01(s * f.nl);
}

double shade_eval_phong(double s, double g, double n_exp, vec3 n, vec3 l, vec3 e)
{
    frame_t f;
    if (!make_frame(n, l, e, &f) || !(f.nl > 0.0))
        return 0.0; /* light behind the surface: no diffuse, no highlight */
    double in = s * f.nl;
    vec3 h;
    if (g > 0.0 && f.ne > 0.0 && halfway(&f, &h)) {
        double nh = v3_dot(f.n, h);
        if (nh > 0.0)
            in += g * pow(nh < 1.0 ? nh : 1.0, n_exp);
    }
    return clamp01(in);
}

double shade_blinn_d(double nh, double n_exp)
{
    /* Trowbridge-Reitz, Blinn's D3: (c^2 / ((N.H)^2 (c^2 - 1) + 1))^2, which is
     * 1 at N.H = 1. c^2 = 2 / (n + 2) in (0, 2/3] keeps the denominator >= c^2 > 0. */
    double c2 = 2.0 / (n_exp + 2.0);
    double den = nh * nh * (c2 - 1.0) + 1.0;
    if (!(den > 0.0))
        return 0.0;
    double q = c2 / den;
    return q * q;
}

double shade_blinn_g(double nh, double ne, double nl, double eh)
{
    if (!(eh > 0.0))
        return 0.0;
    double gm = 2.0 * nh * ne / eh, gs = 2.0 * nh * nl / eh;
    double g = 1.0;
    if (gm < g)
        g = gm;
    if (gs < g)
        g = gs;
    return g > 0.0 ? g : 0.0;
}

double shade_blinn_f(double eh)
{
    /* Schlick: F0 + (1 - F0)(1 - E.H)^5 */
    double c = eh < 0.0 ? 0.0 : eh > 1.0 ? 1.0 : eh;
    double m = 1.0 - c, m2 = m * m;
    return SHADE_FRESNEL_F0 + (1.0 - SHADE_FRESNEL_F0) * m2 * m2 * m;
}

double shade_eval_blinn(double s, double g, double n_exp, vec3 n, vec3 l, vec3 e)
{
    frame_t f;
    if (!make_frame(n, l, e, &f) || !(f.nl > 0.0))
        return 0.0;
    double in = s * f.nl;
    vec3 h;
    if (g > 0.0 && s < 1.0 && f.ne > 1e-12 && halfway(&f, &h)) {
        double nh = v3_dot(f.n, h), eh = v3_dot(f.e, h);
        if (nh > 0.0 && eh > 0.0) {
            double spec = shade_blinn_d(nh, n_exp) * shade_blinn_g(nh, f.ne, f.nl, eh) * shade_blinn_f(eh) / f.ne;
            if (isfinite(spec) && spec > 0.0)
                in += g * (1.0 - s) * spec;
        }
    }
    return clamp01(in);
}

double shade_eval(const shade_params_t *p, vec3 n, vec3 l, vec3 e)
{
    switch (p->model) {
    case SHADE_PHONG: return shade_eval_phong(p->s, p->g, p->n, n, l, e);
    case SHADE_BLINN: return shade_eval_blinn(p->s, p->g, p->n, n, l, e);
    default: return shade_eval_lambert(p->s, n, l, e);
    }
}
