/* grow.h - the engines' growable arrays: make *p hold at least `need`
 * elements of `elem` bytes, doubling from 64; PL_OK, or PL_ERR_NOMEM (also on
 * size overflow) with *p and *cap unchanged. */
#ifndef PL_GROW_H
#define PL_GROW_H

#include <stddef.h>

int pl_grow(void **p, size_t *cap, size_t need, size_t elem);

#endif
