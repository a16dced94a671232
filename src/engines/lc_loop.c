/* lc_loop.c - see lc_loop.h. */
#include "lc_loop.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "grow.h"
#include "numerics.h"
#include "pl_error.h"

int lc_lines_init(lc_lines_t *l, int w, int h)
{
    memset(l, 0, sizeof *l);
    l->w = w;
    l->h = h;
    int rc = ysort_init(&l->ys, h);
    l->zline = malloc((size_t)w * sizeof *l->zline);
    l->iline = malloc((size_t)w * sizeof *l->iline);
    l->mline = malloc((size_t)w);
    return rc || !l->zline || !l->iline || !l->mline ? PL_ERR_NOMEM : PL_OK;
}

void lc_lines_free(lc_lines_t *l)
{
    free(l->stack);
    free(l->free_ids);
    free(l->zline);
    free(l->iline);
    free(l->mline);
    ysort_free(&l->ys);
}

int32_t lc_id_new(lc_lines_t *l, void **pool, size_t *pool_n, size_t *pool_cap, size_t elem)
{
    if (l->free_n)
        return l->free_ids[--l->free_n];
    if (*pool_n >= INT32_MAX)
        return -1;
    if (pl_grow(pool, pool_cap, *pool_n + 1, elem))
        return -1;
    return (int32_t)(*pool_n)++;
}

int lc_id_free(lc_lines_t *l, int32_t id)
{
    if (pl_grow((void **)&l->free_ids, &l->free_cap, l->free_n + 1, sizeof *l->free_ids))
        return PL_ERR_NOMEM;
    l->free_ids[l->free_n++] = id;
    return PL_OK;
}

int lc_push(lc_lines_t *l, int32_t id)
{
    if (pl_grow((void **)&l->stack, &l->stack_cap, l->stack_n + 1, sizeof *l->stack))
        return PL_ERR_NOMEM;
    l->stack[l->stack_n++] = id;
    return PL_OK;
}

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

int lc_run(lc_lines_t *l, const lc_engine_t *e, void *ctx, const render_opts_t *o, engine_stats_t *st,
           framebuffer_t *fb)
{
    int step = l->h / 100 > 0 ? l->h / 100 : 1;
    for (long j = 0; j < l->h; j++) {
        if (lc_subdivide_line(&l->ys, j, &l->stack, &l->stack_n, &l->stack_cap, e->process, ctx))
            return PL_ERR_NOMEM;
        if (l->ys.count > st->peak_store)
            st->peak_store = l->ys.count;
        if (*e->act_n > st->peak_active)
            st->peak_active = *e->act_n;
        lc_line_clear(l->zline, l->iline, l->mline, l->w);
        int rc = e->scan(ctx, j);
        if (rc < 0)
            return rc;
        if (rc > 0)
            continue;
        lc_line_out(fb, j, l->zline, l->iline, l->mline, e->rgb, o->colour, e->cov);
        if (o->progress && ((j + 1) % step == 0 || j + 1 == l->h))
            o->progress(o->progress_ctx, (int)j + 1, l->h);
    }
    return PL_OK;
}
