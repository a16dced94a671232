/* grow.h - the host's heap arrays: growing one, and freeing a struct's. */
#ifndef PL_GROW_H
#define PL_GROW_H

#include <stddef.h>

/* Make *p hold at least `need` elements of `elem` bytes, doubling from 64;
 * PL_OK, or PL_ERR_NOMEM (also on size overflow) with *p and *cap unchanged. */
int pl_grow(void **p, size_t *cap, size_t need, size_t elem);

/* free() each of the n pointers in p, then zero the size bytes at obj. */
void pl_free_zero(void *obj, size_t size, void *const *p, size_t n);
/* The teardown of a struct *s that owns heap arrays: frees each array named
 * (s->a, s->b, ...) and zeroes *s, e.g. PL_FREE_ZERO(ys, ys->head, ys->tail). */
#define PL_FREE_ZERO(s, ...)                                                                                  \
    pl_free_zero((s), sizeof *(s), (void *const[]){__VA_ARGS__},                                              \
                 sizeof((void *const[]){__VA_ARGS__}) / sizeof(void *))

#endif
