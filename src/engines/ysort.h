/* ysort.h - the float engine's Y-sorted store: one FIFO bucket per scan line.
 *
 * Items are caller-owned indices (0 .. INT32_MAX-1). Filling is a bucket sort:
 * each push is O(1) and a frame's sort is linear in items + lines, as the paper's
 * radix sort. Within one bucket items come out in the order they went in.
 */
#ifndef PL_YSORT_H
#define PL_YSORT_H

#include <stddef.h>
#include <stdint.h>

typedef struct ysort {
    int lines;
    int32_t *head, *tail; /* per line; -1 when empty */
    int32_t *next;        /* per item link */
    size_t next_cap;
    size_t count;         /* items now stored */
} ysort_t;

int ysort_init(ysort_t *ys, int lines);
void ysort_free(ysort_t *ys);
/* Append id to bucket line (0 <= line < lines). Returns 0 or PL_ERR_NOMEM. */
int ysort_push(ysort_t *ys, int line, int32_t id);
/* Remove and return the first item of bucket line, or -1 when it is empty. */
int32_t ysort_pop(ysort_t *ys, int line);
/* The scan line whose sample centre y = line + 0.5 is the first at or below ytop:
 * ceil(ytop - 0.5), clamped to 0 from above. May be >= the number of lines. */
long ysort_line_of(double ytop);

#endif
