/* perline.c - per-scan-line cost profile of engine rtl (see perline.h).
 *
 * Attribution. The observer sees the pipeline only after each clock advance,
 * so each advance's counter deltas are charged to the lines read at the
 * previous callback (or at begin): the line each unit was working on while
 * those cycles ran. For a quiet stretch (cycles > 1) that is exact, since no
 * unit's state, and so no rtl_unit_line, changes within it. For a tick it is
 * exact too: the tick that moves a unit to the next line (its line register or
 * line count updates at the end of the tick) did its work on the old line, and
 * it is charged there. Hence every column sums to the frame's counter total:
 *   ps_busy .. lo_busy  each unit's busy-cycle delta -> that unit's line;
 *   splits              su.st.splits delta -> SU's line;
 *   pixels_written      zb.st.pixels_written delta -> ZB's line;
 *   bytes               read + write bytes requested on each memory port ->
 *                       the owning unit's line (patch: PS, spill: SU,
 *                       framebuffer: LO), counted when requested;
 *   active_quads        the largest sg.n_active seen at a callback while SG's
 *                       line (after that callback's advance) was that line.
 *
 * Storage: one row per scan line, allocated at begin (the height is known
 * only then). An allocation failure cannot be reported from a callback; it is
 * recorded and reported by perline_close.
 */
#include <errno.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "perline.h"

#include "prof_file.h"
#include "pipeline.h"

typedef struct perline_row {
    uint64_t busy[RTL_NUNITS];
    uint64_t active_quads, splits, pixels_written, bytes;
} perline_row_t;

/* The counters the profile follows, as of the last callback. */
typedef struct perline_snap {
    uint64_t busy[RTL_NUNITS];
    uint64_t splits, pixels_written;
    uint64_t port_bytes[MEM_NPORTS];
    int32_t line[RTL_NUNITS];
} perline_snap_t;

struct perline {
    FILE *f;
    char path[256];
    int began, nomem;
    int32_t height;
    perline_row_t *rows;
    perline_snap_t prev;
    rtl_observer_t obs;
};

/* The unit whose line a memory port's bytes are charged to. */
static const int perline_port_unit[MEM_NPORTS] = {[MEM_PATCH] = U_PS, [MEM_SPILL] = U_SU, [MEM_FB] = U_LO};

static void perline_snap(const rtl_pipe_t *p, perline_snap_t *s)
{
    s->busy[U_PS] = p->ps.st.u.busy;
    s->busy[U_SU] = p->su.st.u.busy;
    s->busy[U_SG] = p->sg.st.u.busy;
    s->busy[U_ZB] = p->zb.st.u.busy;
    s->busy[U_LO] = p->lo.st.u.busy;
    s->splits = p->su.st.splits;
    s->pixels_written = p->zb.st.pixels_written;
    for (int k = 0; k < MEM_NPORTS; k++)
        s->port_bytes[k] = p->mem.st[k].read_bytes + p->mem.st[k].write_bytes;
    for (int u = 0; u < RTL_NUNITS; u++)
        s->line[u] = rtl_unit_line(p, u);
}

static void perline_note_active(perline_t *pl, const rtl_pipe_t *p, int32_t sg_line)
{
    uint64_t n = p->sg.n_active > 0 ? (uint64_t)p->sg.n_active : 0;
    if (n > pl->rows[sg_line].active_quads)
        pl->rows[sg_line].active_quads = n;
}

static void perline_begin(void *ctx, const rtl_pipe_t *p)
{
    perline_t *pl = ctx;
    if (pl->began)
        return; /* one frame per profile */
    pl->began = 1;
    pl->height = p->cfg.height > 0 ? p->cfg.height : 0;
    pl->rows = pl->height ? calloc((size_t)pl->height, sizeof *pl->rows) : NULL;
    if (!pl->rows) {
        pl->nomem = 1;
        return;
    }
    perline_snap(p, &pl->prev);
    perline_note_active(pl, p, pl->prev.line[U_SG]);
}

static void perline_step(void *ctx, const rtl_pipe_t *p, uint64_t cycles)
{
    perline_t *pl = ctx;
    (void)cycles;
    if (!pl->rows)
        return;
    perline_snap_t now;
    perline_snap(p, &now);
    const perline_snap_t *was = &pl->prev;
    for (int u = 0; u < RTL_NUNITS; u++)
        pl->rows[was->line[u]].busy[u] += now.busy[u] - was->busy[u];
    pl->rows[was->line[U_SU]].splits += now.splits - was->splits;
    pl->rows[was->line[U_ZB]].pixels_written += now.pixels_written - was->pixels_written;
    for (int k = 0; k < MEM_NPORTS; k++)
        pl->rows[was->line[perline_port_unit[k]]].bytes += now.port_bytes[k] - was->port_bytes[k];
    perline_note_active(pl, p, now.line[U_SG]);
    pl->prev = now;
}

int perline_open(perline_t **out, const char *path, pl_diag_t *d)
{
    *out = NULL;
    perline_t *pl = calloc(1, sizeof *pl);
    if (!pl)
        return pl_diag_set(d, PL_ERR_NOMEM, path, 0, "out of memory for the per-line profile");
    if (!(pl->f = prof_file_open(path, "the per-line profile", pl->path, sizeof pl->path, d))) {
        free(pl);
        return PL_ERR_IO;
    }
    /* no end: the last step has charged every cycle */
    pl->obs = (rtl_observer_t){.begin = perline_begin, .step = perline_step, .ctx = pl};
    *out = pl;
    return PL_OK;
}

const rtl_observer_t *perline_observer(perline_t *p) { return &p->obs; }

int perline_close(perline_t *pl, pl_diag_t *d)
{
    if (!pl)
        return PL_OK;
    int e = 0;
    if (fputs("line,ps_busy,su_busy,sg_busy,zb_busy,lo_busy,active_quads,splits,pixels_written,bytes\n", pl->f) < 0)
        e = errno ? errno : EIO;
    for (int32_t j = 0; pl->rows && j < pl->height && !e; j++) {
        const perline_row_t *r = &pl->rows[j];
        if (fprintf(pl->f, "%" PRId32 ",%" PRIu64 ",%" PRIu64 ",%" PRIu64 ",%" PRIu64 ",%" PRIu64 ",%" PRIu64
                    ",%" PRIu64 ",%" PRIu64 ",%" PRIu64 "\n",
                    j, r->busy[U_PS], r->busy[U_SU], r->busy[U_SG], r->busy[U_ZB], r->busy[U_LO], r->active_quads,
                    r->splits, r->pixels_written, r->bytes) < 0)
            e = errno ? errno : EIO;
    }
    e = prof_file_close(pl->f, e);
    int rc = PL_OK;
    if (pl->nomem)
        rc = pl_diag_set(d, PL_ERR_NOMEM, pl->path, 0, "out of memory for %" PRId32 " lines of the per-line profile",
                         pl->height);
    else if (e)
        rc = pl_diag_set(d, PL_ERR_IO, pl->path, 0, "cannot write: %s", strerror(e));
    free(pl->rows);
    free(pl);
    return rc;
}
