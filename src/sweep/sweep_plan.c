/* sweep_plan.c - sweep's grid plan: the --grid KEY=SPEC values (each checked
 * through hwcfg_set), the mixed-radix configuration ids, the CSV header and a
 * configuration's label. See sweep.h for the numbering. */
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "cli_common.h"
#include "compare.h"
#include "hwcfg.h"
#include "parse_opt.h"
#include "sweep.h"

/* A usage error of the --grid text, worded as the command's own. */
static int grid_usage(const char *what, const char *arg) { return cli_usage_error("sweep", what, arg); }

void sweep_plan_free(sweep_plan_t *p)
{
    for (int g = 0; g < p->ngrid; g++) {
        for (long k = 0; k < p->grid[g].n; k++)
            free(p->grid[g].val[k]);
        free(p->grid[g].val);
        free(p->grid[g].key);
    }
    for (int s = 0; s < p->nscene; s++)
        scene_free(&p->scene[s]);
    free(p->header);
    memset(p, 0, sizeof *p);
}

/* A --grid value check: KEY=VAL through hwcfg_set on a scratch
 * configuration. Returns the exit code (0, 1, or 2 for malformed text). */
static int sweep_check_value(const sweep_grid_t *g, const char *val)
{
    size_t n = strlen(g->key) + 1 + strlen(val) + 1;
    char *a = malloc(n);
    if (!a) {
        fprintf(stderr, "patchline: out of memory\n");
        return 1;
    }
    snprintf(a, n, "%s=%s", g->key, val);
    rtl_config_t scratch;
    rtl_config_default(&scratch);
    pl_diag_t d = {0};
    int rc = hwcfg_set(&scratch, a, &d);
    free(a);
    if (rc == PL_OK)
        return 0;
    /* hwcfg's messages name the key; say it when one does not. */
    fprintf(stderr, "patchline: --grid '%s': %s%s%s\n", g->arg, strstr(d.msg, g->key) ? "" : g->key,
            strstr(d.msg, g->key) ? "" : ": ", d.msg);
    return rc == PL_ERR_USAGE || rc == PL_ERR_PARSE ? EXIT_USAGE : 1; /* as --hw-set (cli_hw_build) */
}

static int sweep_add_value(sweep_grid_t *g, const char *s, size_t len)
{
    if (g->n == g->cap) { /* doubling: a range of 10^5 values costs no quadratic copying */
        long ncap = g->cap ? 2 * g->cap : 16;
        char **nv = realloc(g->val, (size_t)ncap * sizeof *nv);
        if (!nv)
            return -1;
        g->val = nv;
        g->cap = ncap;
    }
    if (!(g->val[g->n] = malloc(len + 1)))
        return -1;
    memcpy(g->val[g->n], s, len);
    g->val[g->n][len] = 0;
    g->n++;
    return 0;
}

static int sweep_cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* Parse "KEY=SPEC" into g. Returns the exit code: 0, 2 for text that is not
 * of the form, 1 for a value hwcfg refuses or a range that is empty or too
 * long. */
int sweep_parse_grid(const char *arg, sweep_grid_t *g)
{
    memset(g, 0, sizeof *g);
    g->arg = arg;
    const char *eq = strchr(arg, '=');
    if (!eq || eq == arg)
        return grid_usage("--grid needs KEY=SPEC, not", arg);
    if (!(g->key = malloc((size_t)(eq - arg) + 1)))
        goto nomem;
    memcpy(g->key, arg, (size_t)(eq - arg));
    g->key[eq - arg] = 0;
    const char *spec = eq + 1;
    if (!*spec) {
        fprintf(stderr, "patchline sweep: --grid '%s': empty SPEC for key %s\nTry 'patchline sweep --help'.\n",
                arg, g->key);
        return EXIT_USAGE;
    }
    const char *dots = strstr(spec, "..");
    if (dots) {
        /* A..B: integers, A <= B, step 1. */
        char a_txt[32], b_txt[32];
        size_t la = (size_t)(dots - spec), lb = strlen(dots + 2);
        long a, b;
        if (la == 0 || lb == 0 || la >= sizeof a_txt || lb >= sizeof b_txt) {
            fprintf(stderr, "patchline sweep: --grid '%s': %s: the range must be A..B with integers A <= B\n"
                    "Try 'patchline sweep --help'.\n", arg, g->key);
            return EXIT_USAGE;
        }
        memcpy(a_txt, spec, la);
        a_txt[la] = 0;
        memcpy(b_txt, dots + 2, lb + 1);
        if (parse_long(a_txt, LONG_MIN / 4, LONG_MAX / 4, &a) || parse_long(b_txt, LONG_MIN / 4, LONG_MAX / 4, &b)) {
            fprintf(stderr, "patchline sweep: --grid '%s': %s: the range must be A..B with integers A <= B\n"
                    "Try 'patchline sweep --help'.\n", arg, g->key);
            return EXIT_USAGE;
        }
        if (a > b) {
            fprintf(stderr, "patchline: --grid '%s': %s: empty range %ld..%ld (A must be <= B)\n", arg, g->key, a,
                    b);
            return 1;
        }
        if (b - a >= SWEEP_MAX_CONFIGS) {
            fprintf(stderr, "patchline: --grid '%s': %s: %ld values, at most %ld configurations in all\n", arg,
                    g->key, b - a + 1, SWEEP_MAX_CONFIGS);
            return 1;
        }
        for (long v = a; v <= b; v++) {
            char t[32];
            int n = snprintf(t, sizeof t, "%ld", v);
            if (sweep_add_value(g, t, (size_t)n))
                goto nomem;
        }
    } else {
        for (const char *s = spec;;) {
            const char *c = strchr(s, ',');
            size_t l = c ? (size_t)(c - s) : strlen(s);
            if (l == 0) {
                fprintf(stderr, "patchline sweep: --grid '%s': %s: empty value in the list\n"
                        "Try 'patchline sweep --help'.\n", arg, g->key);
                return EXIT_USAGE;
            }
            if (g->n >= SWEEP_MAX_CONFIGS) {
                fprintf(stderr, "patchline: --grid '%s': %s: more than %ld values\n", arg, g->key,
                        SWEEP_MAX_CONFIGS);
                return 1;
            }
            if (sweep_add_value(g, s, l))
                goto nomem;
            if (!c)
                break;
            s = c + 1;
        }
        /* A value given twice, found in sorted order: n log n, not n^2. */
        char **sorted = malloc((size_t)g->n * sizeof *sorted);
        if (!sorted)
            goto nomem;
        memcpy(sorted, g->val, (size_t)g->n * sizeof *sorted);
        qsort(sorted, (size_t)g->n, sizeof *sorted, sweep_cmp_str);
        for (long k = 1; k < g->n; k++)
            if (!strcmp(sorted[k - 1], sorted[k])) {
                fprintf(stderr, "patchline: --grid '%s': %s: value '%s' given twice\n", arg, g->key, sorted[k]);
                free(sorted);
                return 1;
            }
        free(sorted);
    }
    for (long k = 0; k < g->n; k++) {
        int rc = sweep_check_value(g, g->val[k]);
        if (rc)
            return rc;
    }
    return 0;
nomem:
    fprintf(stderr, "patchline: out of memory\n");
    return 1;
}

/* The id's scene, size and value indices (see the top of the file). */
void sweep_decode(const sweep_plan_t *p, long id, int *si, int *zi, long *gi)
{
    for (int g = p->ngrid - 1; g >= 0; g--) {
        gi[g] = id % p->grid[g].n;
        id /= p->grid[g].n;
    }
    *zi = (int)(id % p->nsize);
    *si = (int)(id / p->nsize);
}

int sweep_make_header(sweep_plan_t *p)
{
    char *cmp = NULL, *text = NULL;
    size_t clen = 0, len = 0;
    FILE *f = open_memstream(&cmp, &clen);
    if (!f)
        return -1;
    compare_csv_header(f);
    if (fclose(f) != 0)
        return -1;
    memstream_line(cmp, clen);
    if (strchr(cmp, '\n') || (p->ncompare = csv_count(cmp)) < 1) {
        fprintf(stderr, "patchline: compare_csv_header wrote no single header line\n");
        free(cmp);
        return -1;
    }
    if (!(f = open_memstream(&text, &len))) {
        free(cmp);
        return -1;
    }
    fputs("config_id,scene,width,height", f);
    for (int g = 0; g < p->ngrid; g++) {
        fputc(',', f);
        csv_put(f, p->grid[g].key);
    }
    fprintf(f, ",%s,error", cmp);
    free(cmp);
    if (fclose(f) != 0)
        return -1;
    p->header = text;
    return 0;
}

void sweep_put_key(FILE *f, const sweep_plan_t *p, long id)
{
    int si, zi;
    long gi[SWEEP_MAX_GRIDS];
    sweep_decode(p, id, &si, &zi, gi);
    fprintf(f, "%ld,", id);
    csv_put(f, p->scene[si].name);
    fprintf(f, ",%d,%d", p->w[zi], p->h[zi]);
    for (int g = 0; g < p->ngrid; g++) {
        fputc(',', f);
        csv_put(f, p->grid[g].val[gi[g]]);
    }
}

/* "SCENE WxH key=value ...", the configuration's canonical label. */
void sweep_label(const sweep_plan_t *p, long id, char *out, size_t cap)
{
    int si, zi;
    long gi[SWEEP_MAX_GRIDS];
    sweep_decode(p, id, &si, &zi, gi);
    size_t n = (size_t)snprintf(out, cap, "%s %dx%d", p->scene[si].name, p->w[zi], p->h[zi]);
    for (int g = 0; g < p->ngrid && n < cap; g++)
        n += (size_t)snprintf(out + n, cap - n, " %s=%s", p->grid[g].key, p->grid[g].val[gi[g]]);
}
