/* shading.h - the paper's three intensity models (sec. 2.2), evaluated at one
 * point from unit-or-not vectors. docs/shading.md gives the formulas and how
 * the paper is read.
 *
 *   L  direction towards the light (unit; the camera's light_dir)
 *   E  direction towards the eye from the surface point
 *   N  surface normal (any length; oriented here towards E)
 *
 * Every function returns a finite intensity in [0, 1] (0 for a zero or
 * non-finite normal, or for a light behind the surface). */
#ifndef PL_SHADING_H
#define PL_SHADING_H

#include "vec3.h"

typedef enum shade_model {
    SHADE_GOURAUD = 0, /* s max(0, N.L) at the corners, interpolated (the default) */
    SHADE_PHONG,       /* per pixel: s max(0, N.L) + g max(0, N.H)^n */
    SHADE_BLINN,       /* per pixel: s max(0, N.L) + g (1 - s) D G F / (N.E) */
} shade_model_t;

/* The parameters: s reflectance in [0, 1], g gloss in [0, 1], n exponent >= 1. */
typedef struct shade_params {
    shade_model_t model;
    double s, g, n;
} shade_params_t;

#define SHADE_FRESNEL_F0 0.04 /* Schlick's F0: a dielectric of index 1.5 */

/* "gouraud", "phong", "blinn" -> *m; returns 0, or -1 for another name. */
int shade_model_parse(const char *name, shade_model_t *m);
const char *shade_model_name(shade_model_t m);

/* s max(0, N.L): the Lambert term (N oriented to E, normalised here). */
double shade_eval_lambert(double s, vec3 n, vec3 l, vec3 e);
/* Phong with Blinn's halfway vector H = normalize(L + E) as the paper's V. */
double shade_eval_phong(double s, double g, double n_exp, vec3 n, vec3 l, vec3 e);
/* Blinn 1977 with the Trowbridge-Reitz distribution, c^2 = 2 / (n + 2). */
double shade_eval_blinn(double s, double g, double n_exp, vec3 n, vec3 l, vec3 e);
/* The Blinn model's factors at cosines nh = N.H, ne = N.E, nl = N.L, eh = E.H
 * (exposed for the tests). */
double shade_blinn_d(double nh, double n_exp);
double shade_blinn_g(double nh, double ne, double nl, double eh);
double shade_blinn_f(double eh);

/* p->model at one point: Lambert (SHADE_GOURAUD), Phong or Blinn. */
double shade_eval(const shade_params_t *p, vec3 n, vec3 l, vec3 e);

#endif
