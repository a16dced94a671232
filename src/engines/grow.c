#include "grow.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "pl_error.h"

int pl_grow(void **p, size_t *cap, size_t need, size_t elem)
{
    if (need <= *cap)
        return PL_OK;
    size_t nc = *cap ? *cap : 64;
    while (nc < need) {
        if (nc > SIZE_MAX / 2)
            return PL_ERR_NOMEM;
        nc *= 2;
    }
    if (elem && nc > SIZE_MAX / elem)
        return PL_ERR_NOMEM;
    void *np = realloc(*p, nc * elem);
    if (!np)
        return PL_ERR_NOMEM;
    *p = np;
    *cap = nc;
    return PL_OK;
}

void pl_free_zero(void *obj, size_t size, void *const *p, size_t n)
{
    for (size_t k = 0; k < n; k++)
        free(p[k]);
    memset(obj, 0, size);
}
