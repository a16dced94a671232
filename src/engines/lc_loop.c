/* lc_loop.c - see lc_loop.h. */
#include "lc_loop.h"

#include "grow.h"
#include "numerics.h"
#include "pl_error.h"

long lc_first_line(double x0, double x1, double y0, double y1, int w, int h)
{
    long line = ysort_line_of(y0);
    if (x1 < 0.5 || x0 > w - 0.5 || y1 < 0.5 || line >= h)
        return -1;
    return line;
}

int lc_subdivide_line(ysort_t *ys, long j, int32_t **stack, size_t *stack_n, size_t *stack_cap,
                      lc_process_fn process, void *ctx)
{
    int32_t id;
    while ((id = ysort_pop(ys, (int)j)) >= 0) {
        if (pl_grow((void **)stack, stack_cap, *stack_n + 1, sizeof **stack))
            return PL_ERR_NOMEM;
        (*stack)[(*stack_n)++] = id;
        while (*stack_n) {
            int rc = process(ctx, (*stack)[--*stack_n], j);
            if (rc)
                return rc;
        }
    }
    return PL_OK;
}

void lc_line_clear(double *z, double *in, uint8_t *m, int w)
{
    for (int i = 0; i < w; i++) {
        z[i] = 1.0;
        in[i] = 0.0;
        m[i] = 0;
    }
}

void lc_line_out(framebuffer_t *fb, long j, const double *z, const double *in, const uint8_t *m,
                 const double *rgb, vec3 colour, int cov)
{
    size_t w = (size_t)fb->width, base = (size_t)j * w;
    uint8_t *row = fb->rgb + base * 3;
    for (size_t i = 0; i < w; i++) {
        if (!m[i])
            continue;
        if (rgb) {
            row[3 * i + 0] = nm_to8(rgb[3 * i + 0]);
            row[3 * i + 1] = nm_to8(rgb[3 * i + 1]);
            row[3 * i + 2] = nm_to8(rgb[3 * i + 2]);
        } else {
            nm_put_rgb(&row[3 * i], in[i], colour);
        }
        fb->depth[base + i] = (float)z[i];
        fb->mask[base + i] = 1;
        if (cov && fb->cov)
            fb->cov[base + i] = 1.0f;
    }
}
