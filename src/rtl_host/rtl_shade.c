/* rtl_shade.c - host side of engine rtl's shader variants (see rtl_shade.h). */
#include "rtl_shade.h"

#include <math.h>
#include <string.h>

void rtl_shade_config(rtl_config_t *cfg, const render_opts_t *o)
{
    cfg->shade_model = o->shading == SHADE_PHONG ? ZBS_PHONG : o->shading == SHADE_BLINN ? ZBS_BLINN : ZBS_GOURAUD;
}

static int64_t q(double v, int frac) { return (int64_t)llrint(ldexp(v, frac)); }

void rtl_shade_consts(const camera_t *cam, const render_opts_t *o, zbs_consts_t *k)
{
    memset(k, 0, sizeof *k);
    /* The float engine's eye ray at screen (x, y) is fwd + right (x - cx)/f - upv (y - cy)/f:
     * affine in x and y, so ZB needs its value at (0, 0) and its two steps. */
    vec3 ddx = v3_scale(cam->right, 1.0 / cam->f), ddy = v3_scale(cam->upv, -1.0 / cam->f);
    vec3 d0 = v3_sub(v3_add(cam->fwd, v3_scale(cam->upv, cam->cy / cam->f)), v3_scale(cam->right, cam->cx / cam->f));
    double l[3] = {cam->light_dir.x, cam->light_dir.y, cam->light_dir.z};
    double a0[3] = {d0.x, d0.y, d0.z}, ax[3] = {ddx.x, ddx.y, ddx.z}, ay[3] = {ddy.x, ddy.y, ddy.z};
    for (int c = 0; c < 3; c++) {
        k->light[c] = q(l[c], ZBS_F);
        k->d0[c] = q(a0[c], ZBS_RAY_F);
        k->ddx[c] = q(ax[c], ZBS_RAY_F);
        k->ddy[c] = q(ay[c], ZBS_RAY_F);
    }
    k->s = q(o->reflectance, ZBS_F);
    k->g = q(o->gloss, ZBS_F);
    k->g1s = q(o->gloss * (1.0 - o->reflectance), ZBS_F);
    k->n = q(o->exponent, ZBS_N_F);
    k->c2 = q(2.0 / (o->exponent + 2.0), ZBS_F);
}
