/* su_capture.c - the PS -> SU stream recorder (su_capture.h). */
#include "su_capture.h"

#include "aa.h"

#include <stdlib.h>
#include <string.h>

static void su_capture__begin(void *ctx, const rtl_pipe_t *p)
{
    su_capture_t *c = ctx;
    aa_sample_config(&p->cfg, &c->cfg); /* SU's configuration: the sample grid */
    c->k = p->su.k;
    c->seen = 0;
}

static void su_capture__step(void *ctx, const rtl_pipe_t *p, uint64_t cycles)
{
    (void)cycles;
    su_capture_t *c = ctx;
    const fifo_t *f = &p->fifo[F_PS_SU];
    if (f->pushes == c->seen)
        return;
    if (f->pushes != c->seen + 1) { /* PS pushes at most one a cycle, never in a skip */
        c->bad = 1;
        return;
    }
    c->seen = f->pushes;
    if (c->n == c->cap) {
        size_t nc = c->cap ? 2 * c->cap : 4096;
        rtl_piece_t *nv = realloc(c->v, nc * sizeof *nv);
        if (!nv) {
            c->bad = 1;
            return;
        }
        c->v = nv;
        c->cap = nc;
    }
    memcpy(&c->v[c->n++], f->buf + (size_t)((f->head + f->count - 1) % f->depth) * f->elem, sizeof(rtl_piece_t));
}

rtl_observer_t su_capture_observer(su_capture_t *c)
{
    rtl_observer_t ob = {su_capture__begin, su_capture__step, NULL, c};
    return ob;
}
