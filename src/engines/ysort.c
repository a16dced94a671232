#include "ysort.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "grow.h"
#include "pl_error.h"

int ysort_init(ysort_t *ys, int lines)
{
    memset(ys, 0, sizeof *ys);
    if (lines < 1)
        return PL_ERR_RANGE;
    ys->head = malloc((size_t)lines * sizeof *ys->head);
    ys->tail = malloc((size_t)lines * sizeof *ys->tail);
    if (!ys->head || !ys->tail) {
        ysort_free(ys);
        return PL_ERR_NOMEM;
    }
    for (int k = 0; k < lines; k++)
        ys->head[k] = ys->tail[k] = -1;
    ys->lines = lines;
    return PL_OK;
}

void ysort_free(ysort_t *ys)
{
    PL_FREE_ZERO(ys, ys->head, ys->tail, ys->next);
}

int ysort_push(ysort_t *ys, int line, int32_t id)
{
    if (line < 0 || line >= ys->lines || id < 0)
        return PL_ERR_RANGE;
    if ((size_t)id >= ys->next_cap) {
        size_t nc = ys->next_cap ? ys->next_cap : 256;
        while (nc <= (size_t)id)
            nc *= 2;
        int32_t *nn = realloc(ys->next, nc * sizeof *nn);
        if (!nn)
            return PL_ERR_NOMEM;
        ys->next = nn;
        ys->next_cap = nc;
    }
    ys->next[id] = -1;
    if (ys->tail[line] < 0)
        ys->head[line] = id;
    else
        ys->next[ys->tail[line]] = id;
    ys->tail[line] = id;
    ys->count++;
    return PL_OK;
}

int32_t ysort_pop(ysort_t *ys, int line)
{
    int32_t id = ys->head[line];
    if (id < 0)
        return -1;
    ys->head[line] = ys->next[id];
    if (ys->head[line] < 0)
        ys->tail[line] = -1;
    ys->count--;
    return id;
}

long ysort_line_of(double ytop)
{
    double l = ceil(ytop - 0.5);
    if (!(l > 0.0))
        return 0;
    return l > 1e9 ? 1000000000L : (long)l;
}
