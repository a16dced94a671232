/* rtl_shade.h - the host side of engine rtl's shader variants: the
 * model choice in the configuration, and the frame constants ZB's shader
 * (rtl_model/zb_shade.h) is loaded with: the light, the eye ray's plane
 * (camera basis over the focal length) and the material. */
#ifndef PL_RTL_SHADE_H
#define PL_RTL_SHADE_H

#include "camera.h"
#include "engine.h"
#include "zb_shade.h"

/* cfg->shade_model from o->shading. */
void rtl_shade_config(rtl_config_t *cfg, const render_opts_t *o);
/* The constants for camera cam and o's material, quantised as zb_shade.h says
 * (each rounded to nearest). */
void rtl_shade_consts(const camera_t *cam, const render_opts_t *o, zbs_consts_t *k);

#endif
