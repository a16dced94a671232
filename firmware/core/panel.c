/* panel.c - see panel.h. */
#include "panel.h"

/* One dimension: source offset, destination offset and extent. */
static void axis(uint16_t frame, uint16_t panel, uint16_t *src, uint16_t *dst, uint16_t *n)
{
    if (frame >= panel) {
        *src = (uint16_t)((frame - panel) / 2u); /* unsigned: floor */
        *dst = 0;
        *n = panel;
    } else {
        *src = 0;
        *dst = (uint16_t)((panel - frame) / 2u);
        *n = frame;
    }
}

void panel_map_init(panel_map_t *m, uint16_t frame_w, uint16_t frame_h, uint16_t panel_w, uint16_t panel_h)
{
    axis(frame_w, panel_w, &m->src_x, &m->dst_x, &m->w);
    axis(frame_h, panel_h, &m->src_y, &m->dst_y, &m->h);
}

uint16_t panel_clip_run(const panel_map_t *m, uint16_t x, uint16_t y, uint16_t n, uint16_t *skip, uint16_t *px,
                        uint16_t *py)
{
    *skip = 0;
    *px = 0;
    *py = 0;
    if (y < m->src_y || (uint32_t)y >= (uint32_t)m->src_y + m->h)
        return 0;
    uint32_t a = x, b = (uint32_t)x + n; /* [a, b) in frame columns */
    uint32_t lo = m->src_x, hi = (uint32_t)m->src_x + m->w;
    if (a < lo)
        a = lo;
    if (b > hi)
        b = hi;
    if (a >= b)
        return 0;
    *skip = (uint16_t)(a - x);
    *px = (uint16_t)(a - lo + m->dst_x);
    *py = (uint16_t)(y - m->src_y + m->dst_y);
    return (uint16_t)(b - a);
}
