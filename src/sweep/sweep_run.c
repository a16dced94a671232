/* sweep_run.c - one configuration of a sweep: the hardware (defaults, the
 * base configuration, the grid's assignments, the cross-field rules), the
 * scene's default camera, compare_run, and its CSV row or error row. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "camera.h"
#include "cli_common.h"
#include "compare.h"
#include "hwcfg.h"
#include "sweep.h"

static void sweep_diag_text(const pl_diag_t *d, char *out, size_t cap)
{
    if (d->file[0] && d->line > 0)
        snprintf(out, cap, "%s:%d: %s", d->file, d->line, d->msg);
    else if (d->file[0])
        snprintf(out, cap, "%s: %s", d->file, d->msg);
    else
        snprintf(out, cap, "%s", d->msg[0] ? d->msg : "failed");
}

/* Run configuration id; *row gets its CSV row (owned, no newline). Returns 0
 * when it compared, 1 when the row is an error row, -1 out of memory. */
int sweep_run_one(const sweep_plan_t *p, long id, char **row)
{
    int si, zi;
    long gi[SWEEP_MAX_GRIDS];
    sweep_decode(p, id, &si, &zi, gi);
    char err[600] = "";
    pl_diag_t d = {0};
    compare_result_t r;
    memset(&r, 0, sizeof r);

    /* The hardware: defaults, then the grid's assignments as one source
     * (a per-FIFO key wins over fifo.depth), then the cross-field rules. */
    rtl_config_t hw = p->base; /* --hw, --hw-set, --tolerance, --projection; a --grid key wins */
    char *assign[SWEEP_MAX_GRIDS] = {0};
    int rc = PL_OK;
    for (int g = 0; g < p->ngrid && rc == PL_OK; g++) {
        size_t n = strlen(p->grid[g].key) + strlen(p->grid[g].val[gi[g]]) + 2;
        if (!(assign[g] = malloc(n)))
            rc = pl_diag_set(&d, PL_ERR_NOMEM, NULL, 0, "out of memory");
        else
            snprintf(assign[g], n, "%s=%s", p->grid[g].key, p->grid[g].val[gi[g]]);
    }
    if (rc == PL_OK && p->ngrid)
        rc = hwcfg_set_list(&hw, p->ngrid, (const char *const *)assign, &d);
    for (int g = 0; g < p->ngrid; g++)
        free(assign[g]);
    if (rc == PL_OK)
        rc = hwcfg_check(&hw, &d);

    /* The camera: the scene's default view at this size, lit as render
     * lights it by default (over the viewer's left shoulder). */
    camera_t cam;
    if (rc == PL_OK) {
        cli_view_opts_t vo = p->view;
        vo.w = p->w[zi];
        vo.h = p->h[zi];
        rc = cli_camera(&p->scene[si], &vo, &cam, &d);
    }
    if (rc == PL_OK) {
        compare_opts_t o;
        memset(&o, 0, sizeof o);
        o.engine = p->engine;
        o.against = p->against;
        o.hw = &hw;
        o.flat_tol = hw.su_flatness_px; /* the reference subdivides to the same tolerance */
        rc = compare_run(&p->scene[si], &cam, &o, &r, NULL, &d);
    }
    if (rc != PL_OK)
        sweep_diag_text(&d, err, sizeof err);

    char *cmp = NULL;
    size_t clen = 0;
    if (rc == PL_OK) {
        FILE *cf = open_memstream(&cmp, &clen);
        if (!cf)
            return -1;
        compare_csv_row(cf, &r);
        if (fclose(cf) != 0)
            return -1;
        memstream_line(cmp, clen);
        int nc = strchr(cmp, '\n') ? -1 : csv_count(cmp);
        if (nc != p->ncompare) {
            snprintf(err, sizeof err, "compare_csv_row wrote %d columns, its header has %d", nc, p->ncompare);
            rc = PL_ERR_RANGE;
        }
    }
    char *text = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&text, &len);
    if (!f) {
        free(cmp);
        return -1;
    }
    sweep_put_key(f, p, id);
    if (rc == PL_OK) {
        fprintf(f, ",%s,", cmp);
    } else {
        for (int k = 0; k < p->ncompare; k++)
            fputc(',', f);
        fputc(',', f);
        csv_put(f, err);
    }
    free(cmp);
    if (fclose(f) != 0)
        return -1;
    *row = text;
    return rc == PL_OK ? 0 : 1;
}
