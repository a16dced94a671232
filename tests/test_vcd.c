/* test_vcd.c - the VCD observer: render the teapot with engine rtl, read the
 * dump back with a small VCD reader written here and check it against the
 * pipeline's own counters, snapshotted by a second observer at the window's
 * start and end. Also: empty windows, window syntax, unwritable files. */
#include <errno.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "pl_test.h"
#include "fixture.h"
#include "vcd.h"

#define SIZE 128

/* ---- scene ---- */

static void render(fixture_t *fx, const rtl_observer_t *o0, const rtl_observer_t *o1, int tick_each_cycle)
{
    framebuffer_t fb;
    engine_stats_t st;
    fixture_render(fx, &engine_rtl, NULL, tick_each_cycle, o0, o1, &fb, &st);
    fb_free(&fb);
}

static void tmp_path(char *buf, size_t n, const char *tag)
{
    int w = snprintf(buf, n, "%s/%s.vcd", fixture_tmp, tag);
    assert_true(w > 0 && (size_t)w < n);
}

/* ---- counting observer: the counters at the window's start and end ---- */

typedef struct {
    unit_stats_t u[RTL_NUNITS];
    uint64_t req[MEM_NPORTS], bytes[MEM_NPORTS];
    uint64_t full[RTL_NFIFOS];
} snap_t;

typedef struct {
    vcd_window_t w;
    int started, done;
    uint64_t c0, c1;  /* the window's first and last cycle */
    snap_t s0, s1;    /* counters before c0, after c1 */
    snap_t prev;
    uint64_t clock_hz, total;
    uint32_t depth[RTL_NFIFOS];
    int max_active;
    /* scouting: quiet stretches of 3 cycles or more */
    uint64_t *st_a, *st_n;
    size_t nst, cap;
} count_t;

/* c's stretches freed. */
static void count_free(count_t *c)
{
    free(c->st_a);
    free(c->st_n);
}

static void take(snap_t *s, const rtl_pipe_t *p)
{
    rtl_report_t r;
    rtl_pipe_report(p, &r);
    for (int u = 0; u < RTL_NUNITS; u++)
        s->u[u] = r.unit[u];
    for (int m = 0; m < MEM_NPORTS; m++) {
        s->req[m] = r.mem[m].requests;
        s->bytes[m] = r.mem[m].read_bytes + r.mem[m].write_bytes;
    }
    for (int f = 0; f < RTL_NFIFOS; f++)
        s->full[f] = r.fifo_full_cycles[f];
}

/* The unit and full-FIFO counters k cycles into a stretch of n from a to b
 * (each grew by 0 or n: the windows start and end in clean stretches, see
 * c_step); memory counters go with the stretch's first cycle. */
static void interp(snap_t *out, const snap_t *a, const snap_t *b, uint64_t n, uint64_t k, int mem_from_b)
{
#define IP(f) (a->f + (b->f - a->f) / n * k)
    for (int u = 0; u < RTL_NUNITS; u++) {
        out->u[u].busy = IP(u[u].busy);
        out->u[u].stall_in = IP(u[u].stall_in);
        out->u[u].stall_out = IP(u[u].stall_out);
        out->u[u].idle = IP(u[u].idle);
    }
    for (int f = 0; f < RTL_NFIFOS; f++)
        out->full[f] = IP(full[f]);
#undef IP
    const snap_t *m = mem_from_b ? b : a;
    memcpy(out->req, m->req, sizeof out->req);
    memcpy(out->bytes, m->bytes, sizeof out->bytes);
}

static void c_begin(void *ctx, const rtl_pipe_t *p)
{
    count_t *c = ctx;
    take(&c->prev, p);
    c->clock_hz = p->cfg.clock_hz;
    c->max_active = p->cfg.sg_max_active;
    for (int f = 0; f < RTL_NFIFOS; f++)
        c->depth[f] = p->fifo[f].depth;
}

static void c_step(void *ctx, const rtl_pipe_t *p, uint64_t n)
{
    count_t *c = ctx;
    snap_t cur;
    take(&cur, p);
    uint64_t a = p->cycle - n, b = p->cycle - 1;
    /* Some blocks finish an operation inside a skipped stretch, so two of a
     * unit's counters grow in it; the scout lists only stretches in which
     * every unit spent all n cycles in one state, where interp() is exact. */
    int clean = 1;
    for (int u = 0; u < RTL_NUNITS; u++) {
        const unit_stats_t *x = &c->prev.u[u], *y = &cur.u[u];
        clean &= (y->busy - x->busy == n || y->stall_in - x->stall_in == n || y->stall_out - x->stall_out == n ||
                  y->idle - x->idle == n);
    }
    if (n >= 3 && clean) {
        if (c->nst == c->cap) {
            c->cap = c->cap ? 2 * c->cap : 256;
            c->st_a = realloc(c->st_a, c->cap * sizeof *c->st_a);
            c->st_n = realloc(c->st_n, c->cap * sizeof *c->st_n);
            assert_non_null(c->st_a);
            assert_non_null(c->st_n);
        }
        c->st_a[c->nst] = a;
        c->st_n[c->nst++] = n;
    }
    if (c->w.by_lines) {
        int64_t line = rtl_unit_line(p, U_SU);
        int in = line >= c->w.first && (c->w.last < 0 || line <= c->w.last);
        if (!c->started && in) {
            c->started = 1;
            c->c0 = a;
            c->s0 = c->prev;
        } else if (c->started && !c->done && !in) {
            c->done = 1;
            c->c1 = a - 1;
            c->s1 = c->prev;
        }
    } else {
        uint64_t f = (uint64_t)c->w.first, l = c->w.last < 0 ? UINT64_MAX : (uint64_t)c->w.last;
        if (!c->started && a <= f && f <= b) {
            c->started = 1;
            c->c0 = f;
            interp(&c->s0, &c->prev, &cur, n, f - a, f != a);
        }
        if (c->started && !c->done && a <= l && l <= b) {
            c->done = 1;
            c->c1 = l;
            interp(&c->s1, &c->prev, &cur, n, l - a + 1, 1);
        }
    }
    c->prev = cur;
}

static void c_end(void *ctx, const rtl_pipe_t *p)
{
    count_t *c = ctx;
    c->total = p->cycle;
    if (c->started && !c->done) {
        c->done = 1;
        c->c1 = p->cycle - 1;
        take(&c->s1, p);
    }
}

static rtl_observer_t counter_obs(count_t *c, const vcd_window_t *w)
{
    memset(c, 0, sizeof *c);
    if (w)
        c->w = *w;
    else
        c->w.first = INT64_MAX; /* scouting only */
    rtl_observer_t o = {c_begin, c_step, c_end, c};
    return o;
}

/* ---- a small VCD reader ---- */

#define MAXSIG 64

typedef struct {
    char id[8];
    char path[96]; /* scope.name, e.g. patchline.fifo_ps_su.occupancy */
    unsigned width;
    uint64_t val;
    uint64_t changes;
} rsig_t;

typedef struct {
    char *text;
    char *pos;
    rsig_t sig[MAXSIG];
    int n;
    char timescale[32];
    uint64_t period_comment;
    int has_enddefs;
} vcd_file_t;

static char *read_all(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    size_t cap = 1 << 16, n = 0;
    char *buf = malloc(cap + 1);
    assert_non_null(buf);
    size_t k;
    while ((k = fread(buf + n, 1, cap - n, f)) > 0) {
        n += k;
        if (n == cap) {
            cap *= 2;
            buf = realloc(buf, cap + 1);
            assert_non_null(buf);
        }
    }
    fclose(f);
    buf[n] = 0;
    if (len)
        *len = n;
    return buf;
}

/* Next whitespace-separated token, NUL-terminated in place; NULL at the end. */
static char *tok(vcd_file_t *v)
{
    char *p = v->pos;
    while (*p == ' ' || *p == '\n' || *p == '\t' || *p == '\r')
        p++;
    if (!*p) {
        v->pos = p;
        return NULL;
    }
    char *s = p;
    while (*p && *p != ' ' && *p != '\n' && *p != '\t' && *p != '\r')
        p++;
    if (*p)
        *p++ = 0;
    v->pos = p;
    return s;
}

static int find_sig(const vcd_file_t *v, const char *id)
{
    for (int i = 0; i < v->n; i++)
        if (!strcmp(v->sig[i].id, id))
            return i;
    return -1;
}

static int sig_by_path(const vcd_file_t *v, const char *path)
{
    for (int i = 0; i < v->n; i++)
        if (!strcmp(v->sig[i].path, path))
            return i;
    printf("# no signal %s\n", path);
    fail();
    return -1;
}

static void read_header(vcd_file_t *v, const char *path)
{
    memset(v, 0, sizeof *v);
    v->text = read_all(path, NULL);
    v->pos = v->text;
    char scope[8][32];
    int depth = 0;
    char *t;
    while ((t = tok(v))) {
        if (!strcmp(t, "$enddefinitions")) {
            assert_string_equal(tok(v), "$end");
            v->has_enddefs = 1;
            return;
        } else if (!strcmp(t, "$scope")) {
            assert_non_null(tok(v)); /* module */
            char *name = tok(v);
            assert_non_null(name);
            assert_true(depth < 8);
            snprintf(scope[depth++], sizeof scope[0], "%s", name);
            assert_string_equal(tok(v), "$end");
        } else if (!strcmp(t, "$upscope")) {
            assert_true(depth > 0);
            depth--;
            assert_string_equal(tok(v), "$end");
        } else if (!strcmp(t, "$var")) {
            assert_true(v->n < MAXSIG);
            rsig_t *s = &v->sig[v->n++];
            assert_string_equal(tok(v), "wire");
            s->width = (unsigned)strtoul(tok(v), NULL, 10);
            assert_true(s->width >= 1 && s->width <= 64);
            snprintf(s->id, sizeof s->id, "%s", tok(v));
            assert_int_equal(find_sig(v, s->id), v->n - 1); /* unique */
            char *name = tok(v);
            s->path[0] = 0;
            for (int k = 0; k < depth; k++) {
                strcat(s->path, scope[k]);
                strcat(s->path, ".");
            }
            strcat(s->path, name);
            char *r = tok(v);
            if (strcmp(r, "$end")) {
                char want[24];
                snprintf(want, sizeof want, "[%u:0]", s->width - 1);
                assert_string_equal(r, want);
                assert_string_equal(tok(v), "$end");
            } else {
                assert_int_equal(s->width, 1);
            }
        } else if (!strcmp(t, "$timescale")) {
            char *a = tok(v);
            snprintf(v->timescale, sizeof v->timescale, "%s", a);
            char *b = tok(v);
            if (strcmp(b, "$end")) {
                strncat(v->timescale, b, sizeof v->timescale - strlen(v->timescale) - 1);
                assert_string_equal(tok(v), "$end");
            }
        } else if (!strcmp(t, "$date") || !strcmp(t, "$version") || !strcmp(t, "$comment")) {
            char *prev = NULL;
            while ((t = tok(v)) && strcmp(t, "$end")) {
                if (prev && !strcmp(prev, "period"))
                    v->period_comment = strtoull(t, NULL, 10);
                prev = t;
            }
            assert_non_null(t);
        } else {
            printf("# unexpected header token %s\n", t);
            fail();
        }
    }
    fail_msg("no $enddefinitions");
}

/* What the checks know about the pipeline and the window. */
typedef struct {
    uint64_t period, c0, c1, ncycles;
    uint32_t depth[RTL_NFIFOS];
    /* integrated over the waveform */
    uint64_t state_cycles[RTL_NUNITS][4];
    uint64_t bytes[MEM_NPORTS], req[MEM_NPORTS], full[RTL_NFIFOS];
    uint64_t t_first, t_last, ntimes;
    int any;
} check_t;

typedef struct {
    int clk, line, stack, active;
    int state[RTL_NUNITS];
    int valid[RTL_NFIFOS], ready[RTL_NFIFOS], occ[RTL_NFIFOS];
    int req[MEM_NPORTS], bytes[MEM_NPORTS];
} ids_t;

static void lookup_ids(const vcd_file_t *v, ids_t *s, const count_t *c)
{
    char p[96];
    s->clk = sig_by_path(v, "patchline.clk");
    s->line = sig_by_path(v, "patchline.line");
    s->stack = sig_by_path(v, "patchline.su_stack");
    s->active = sig_by_path(v, "patchline.active_quads");
    assert_int_equal(v->sig[s->clk].width, 1);
    assert_int_equal(v->sig[s->line].width, 16);
    assert_int_equal(v->sig[s->stack].width, 8);
    assert_true((UINT64_C(1) << v->sig[s->active].width) > (uint64_t)c->max_active);
    assert_true((UINT64_C(1) << (v->sig[s->active].width - 1)) <= (uint64_t)c->max_active);
    for (int u = 0; u < RTL_NUNITS; u++) {
        snprintf(p, sizeof p, "patchline.%s.state", rtl_unit_names[u]);
        s->state[u] = sig_by_path(v, p);
        assert_int_equal(v->sig[s->state[u]].width, 2);
    }
    for (int f = 0; f < RTL_NFIFOS; f++) {
        snprintf(p, sizeof p, "patchline.fifo_%s.valid", rtl_fifo_names[f]);
        s->valid[f] = sig_by_path(v, p);
        snprintf(p, sizeof p, "patchline.fifo_%s.ready", rtl_fifo_names[f]);
        s->ready[f] = sig_by_path(v, p);
        snprintf(p, sizeof p, "patchline.fifo_%s.occupancy", rtl_fifo_names[f]);
        s->occ[f] = sig_by_path(v, p);
        unsigned w = v->sig[s->occ[f]].width;
        assert_true((UINT64_C(1) << w) > c->depth[f]);
        assert_true(w == 1 || (UINT64_C(1) << (w - 1)) <= c->depth[f]);
    }
    for (int m = 0; m < MEM_NPORTS; m++) {
        snprintf(p, sizeof p, "patchline.mem_%s.req", mem_port_names[m]);
        s->req[m] = sig_by_path(v, p);
        snprintf(p, sizeof p, "patchline.mem_%s.bytes", mem_port_names[m]);
        s->bytes[m] = sig_by_path(v, p);
        assert_int_equal(v->sig[s->bytes[m]].width, 32);
    }
    assert_int_equal(v->n, 4 + RTL_NUNITS + 3 * RTL_NFIFOS + 2 * MEM_NPORTS);
}

/* All changes at time t are in; check and integrate. */
static void at_time(vcd_file_t *v, const ids_t *s, check_t *k, uint64_t t, int nonclk_changes, int64_t *last_line)
{
    uint64_t c = t / k->period, ph = t % k->period;
    if (ph == 0) {
        /* rising edge of cycle c: the values hold for the cycle */
        assert_int_equal(v->sig[s->clk].val, 1);
        assert_int_equal(c, k->c0 + k->ncycles); /* every cycle present, in order */
        k->ncycles++;
        for (int u = 0; u < RTL_NUNITS; u++)
            k->state_cycles[u][v->sig[s->state[u]].val]++;
        for (int f = 0; f < RTL_NFIFOS; f++) {
            uint64_t occ = v->sig[s->occ[f]].val;
            assert_true(occ <= k->depth[f]);
            assert_int_equal(v->sig[s->valid[f]].val, occ > 0);
            assert_int_equal(v->sig[s->ready[f]].val, occ < k->depth[f]);
            k->full[f] += occ == k->depth[f];
        }
        for (int m = 0; m < MEM_NPORTS; m++) {
            k->bytes[m] += v->sig[s->bytes[m]].val;
            k->req[m] += v->sig[s->req[m]].val;
        }
        int64_t line = (int64_t)v->sig[s->line].val;
        assert_true(line >= *last_line);
        *last_line = line;
    } else {
        /* falling edge: only the clock moves */
        assert_int_equal(ph, k->period / 2);
        assert_int_equal(c + 1, k->c0 + k->ncycles);
        assert_int_equal(v->sig[s->clk].val, 0);
        assert_int_equal(nonclk_changes, 0);
    }
}

static void read_body(vcd_file_t *v, const ids_t *s, check_t *k)
{
    char *t;
    int have_time = 0, nonclk = 0, in_dump = 0;
    uint64_t now = 0;
    int64_t last_line = -1;
    while ((t = tok(v))) {
        if (t[0] == '#') {
            char *e;
            uint64_t nt = strtoull(t + 1, &e, 10);
            assert_true(*e == 0 && e != t + 1);
            if (have_time) {
                assert_true(nt > now);
                at_time(v, s, k, now, nonclk, &last_line);
            } else {
                k->t_first = nt;
            }
            have_time = 1;
            now = nt;
            nonclk = 0;
            k->ntimes++;
        } else if (!strcmp(t, "$dumpvars")) {
            assert_true(have_time && !k->any);
            in_dump = 1;
        } else if (!strcmp(t, "$end")) {
            assert_true(in_dump);
            in_dump = 0;
            k->any = 1;
        } else if (!strcmp(t, "$comment")) {
            while ((t = tok(v)) && strcmp(t, "$end"))
                ;
            assert_non_null(t);
        } else if (t[0] == '0' || t[0] == '1' || t[0] == 'b') {
            assert_true(have_time);
            assert_true(k->any || in_dump); /* $dumpvars first */
            uint64_t val;
            int i;
            if (t[0] == 'b') {
                val = 0;
                size_t nd = strlen(t + 1);
                assert_true(nd >= 1 && nd <= 64);
                for (const char *q = t + 1; *q; q++) {
                    assert_true(*q == '0' || *q == '1');
                    val = val << 1 | (uint64_t)(*q - '0');
                }
                char *id = tok(v);
                assert_non_null(id);
                i = find_sig(v, id);
                assert_true(i >= 0);
                assert_true(nd <= v->sig[i].width);
            } else {
                val = (uint64_t)(t[0] - '0');
                i = find_sig(v, t + 1);
                assert_true(i >= 0);
                assert_int_equal(v->sig[i].width, 1);
            }
            if (!in_dump)
                assert_true(val != v->sig[i].val || i == s->clk); /* only changes */
            v->sig[i].val = val;
            v->sig[i].changes++;
            if (i != s->clk)
                nonclk++;
        } else {
            printf("# unexpected token %s\n", t);
            fail();
        }
    }
    assert_false(in_dump);
    if (have_time) {
        at_time(v, s, k, now, nonclk, &last_line);
        k->t_last = now;
    }
}

/* Read path and check it against the counting observer's window. */
static void check_vcd(const char *path, const count_t *c, int expect_empty)
{
    vcd_file_t v;
    read_header(&v, path);
    assert_true(v.has_enddefs);
    assert_string_equal(v.timescale, "1ps");
    uint64_t period = (UINT64_C(1000000000000) + c->clock_hz / 2) / c->clock_hz;
    if (period < 2)
        period = 2;
    assert_int_equal(v.period_comment, period);
    ids_t s;
    lookup_ids(&v, &s, c);
    check_t k;
    memset(&k, 0, sizeof k);
    k.period = period;
    k.c0 = c->c0;
    memcpy(k.depth, c->depth, sizeof k.depth);
    read_body(&v, &s, &k);
    if (expect_empty) {
        assert_false(c->started);
        assert_int_equal(k.ntimes, 0);
        assert_false(k.any);
        free(v.text);
        return;
    }
    assert_true(c->started && c->done);
    uint64_t n = c->c1 - c->c0 + 1;
    assert_true(k.any);
    assert_int_equal(k.t_first, c->c0 * period);
    assert_int_equal(k.t_last, c->c1 * period + period / 2);
    assert_int_equal(k.ncycles, n);
    assert_int_equal(v.sig[s.clk].changes, 2 * n);
    for (int u = 0; u < RTL_NUNITS; u++) {
        const unit_stats_t *a = &c->s0.u[u], *b = &c->s1.u[u];
        assert_int_equal(k.state_cycles[u][U_IDLE], b->idle - a->idle);
        assert_int_equal(k.state_cycles[u][U_BUSY], b->busy - a->busy);
        assert_int_equal(k.state_cycles[u][U_STALL_IN], b->stall_in - a->stall_in);
        assert_int_equal(k.state_cycles[u][U_STALL_OUT], b->stall_out - a->stall_out);
    }
    uint64_t allbytes = 0;
    for (int m = 0; m < MEM_NPORTS; m++) {
        assert_int_equal(k.bytes[m], c->s1.bytes[m] - c->s0.bytes[m]);
        assert_int_equal(k.req[m], c->s1.req[m] - c->s0.req[m]);
        allbytes += k.bytes[m];
    }
    for (int f = 0; f < RTL_NFIFOS; f++)
        assert_int_equal(k.full[f], c->s1.full[f] - c->s0.full[f]);
    printf("# %s window %lld:%lld -> cycles %llu..%llu (%llu), %llu bytes on the bus; su busy %llu, zb busy %llu\n",
           c->w.by_lines ? "lines" : "cycles", (long long)c->w.first, (long long)c->w.last,
           (unsigned long long)c->c0, (unsigned long long)c->c1, (unsigned long long)n,
           (unsigned long long)allbytes, (unsigned long long)k.state_cycles[U_SU][U_BUSY],
           (unsigned long long)k.state_cycles[U_ZB][U_BUSY]);
    free(v.text);
}

/* Render with a VCD of window w into path; fills c. */
static void render_vcd(fixture_t *fx, const char *path, const vcd_window_t *w, count_t *c, int tick_each_cycle)
{
    vcd_t *v = NULL;
    pl_diag_t d = {0};
    assert_int_equal(vcd_open(&v, path, w, &d), PL_OK);
    rtl_observer_t co = counter_obs(c, w);
    render(fx, vcd_observer(v), &co, tick_each_cycle);
    assert_int_equal(vcd_close(v, &d), PL_OK);
}

/* The file without its $date section (for comparing two dumps). */
static char *strip_date(const char *path)
{
    char *s = read_all(path, NULL);
    char *a = strstr(s, "$date"), *b = a ? strstr(a, "$end") : NULL;
    if (a && b)
        memmove(a, b + 4, strlen(b + 4) + 1);
    return s;
}

/* Renders fx into path2 with window w again, ticking every cycle, and
 * asserts the dump is path's but for its $date. */
static void assert_same_ticked(fixture_t *fx, const char *path, const char *path2, const vcd_window_t *w)
{
    count_t c;
    render_vcd(fx, path2, w, &c, 1);
    count_free(&c);
    char *a = strip_date(path), *b = strip_date(path2);
    assert_string_equal(a, b);
    free(a);
    free(b);
}

/* ---- tests ---- */

FIXTURE_TEST(test_cycles_window, "teapot", SIZE, SIZE)
{
    /* Scout the frame: a window from the middle of one quiet stretch to the
     * middle of another, so both ends clip a stretch. */
    count_t scout;
    rtl_observer_t so = counter_obs(&scout, NULL);
    render(fx, &so, NULL, 0);
    uint64_t c0 = 0, c1 = 0;
    size_t i = 0;
    while (i < scout.nst && scout.st_a[i] < scout.total * 2 / 5)
        i++;
    assert_true(i < scout.nst);
    c0 = scout.st_a[i] + scout.st_n[i] / 2;
    while (i < scout.nst && scout.st_a[i] < c0 + 20000)
        i++;
    assert_true(i < scout.nst);
    c1 = scout.st_a[i] + scout.st_n[i] / 2;
    printf("# frame: %llu cycles, %zu stretches of 3+ cycles\n", (unsigned long long)scout.total, scout.nst);
    count_free(&scout);

    char path[4200], path2[4200], text[64];
    tmp_path(path, sizeof path, "cycles");
    tmp_path(path2, sizeof path2, "cycles_tick");
    snprintf(text, sizeof text, "%llu:%llu", (unsigned long long)c0, (unsigned long long)c1);
    vcd_window_t w;
    assert_int_equal(vcd_parse_window(text, 0, &w), PL_OK);
    count_t c;
    render_vcd(fx, path, &w, &c, 0);
    assert_int_equal(c.c0, c0);
    assert_int_equal(c.c1, c1);
    check_vcd(path, &c, 0);
    count_free(&c);

    /* Ticking every cycle gives the same dump. */
    assert_same_ticked(fx, path, path2, &w);

    /* The whole frame, both ways: skipped stretches in which a block
     * finishes an operation (two of its counters grow) come out as ticking
     * shows them. */
    assert_int_equal(vcd_parse_window("0:", 0, &w), PL_OK);
    render_vcd(fx, path, &w, &c, 0);
    assert_int_equal(c.c0, 0);
    assert_int_equal(c.c1, scout.total - 1);
    check_vcd(path, &c, 0);
    count_free(&c);
    assert_same_ticked(fx, path, path2, &w);

    /* To the end of the frame. */
    snprintf(text, sizeof text, "%llu:", (unsigned long long)(scout.total - 5000));
    assert_int_equal(vcd_parse_window(text, 0, &w), PL_OK);
    render_vcd(fx, path, &w, &c, 0);
    assert_int_equal(c.c1, scout.total - 1);
    check_vcd(path, &c, 0);
    count_free(&c);

    remove(path);
    remove(path2);
}

FIXTURE_TEST(test_lines_window, "teapot", SIZE, SIZE)
{
    char path[4200];
    tmp_path(path, sizeof path, "lines");
    const char *wins[] = {"60:63", "0:0", "120:"};
    for (size_t q = 0; q < sizeof wins / sizeof wins[0]; q++) {
        vcd_window_t w;
        assert_int_equal(vcd_parse_window(wins[q], 1, &w), PL_OK);
        count_t c;
        render_vcd(fx, path, &w, &c, 0);
        check_vcd(path, &c, 0);
        count_free(&c);
    }
    remove(path);
}

FIXTURE_TEST(test_empty_window, "teapot", SIZE, SIZE)
{
    char path[4200];
    tmp_path(path, sizeof path, "empty");
    const char *wins[] = {"200:210", "1000000000:"};
    for (int by_lines = 1; by_lines >= 0; by_lines--) {
        vcd_window_t w;
        assert_int_equal(vcd_parse_window(wins[by_lines ? 0 : 1], by_lines, &w), PL_OK);
        count_t c;
        render_vcd(fx, path, &w, &c, 0);
        check_vcd(path, &c, 1);
        char *s = read_all(path, NULL);
        assert_non_null(strstr(s, "no cycle of the frame is in the window"));
        free(s);
        count_free(&c);
    }
    /* Closed without a frame: still a valid, empty dump. */
    vcd_t *v;
    pl_diag_t d = {0};
    vcd_window_t w = {0, 0, -1};
    assert_int_equal(vcd_open(&v, path, &w, &d), PL_OK);
    assert_int_equal(vcd_close(v, &d), PL_OK);
    vcd_file_t f;
    read_header(&f, path);
    assert_true(f.has_enddefs);
    assert_null(tok(&f));
    free(f.text);
    remove(path);
}

static void test_parse_window(void **state)
{
    (void)state;
    vcd_window_t w;
    assert_int_equal(vcd_parse_window("100:200", 0, &w), PL_OK);
    assert_int_equal(w.by_lines, 0);
    assert_int_equal(w.first, 100);
    assert_int_equal(w.last, 200);
    assert_int_equal(vcd_parse_window("5:", 1, &w), PL_OK);
    assert_int_equal(w.by_lines, 1);
    assert_int_equal(w.first, 5);
    assert_true(w.last < 0);
    assert_int_equal(vcd_parse_window("7:7", 1, &w), PL_OK);
    assert_int_equal(w.first, 7);
    assert_int_equal(w.last, 7);
    assert_int_equal(vcd_parse_window("0:", 0, &w), PL_OK);
    static const char *usage[] = {"abc", "5", ":5", ":", "", "1:2:3", " 5:6", "5 :6", "5: 6", "5:6 ", "+5:6",
                                  "5:+6", "0x10:20", "1e3:2000", "5:abc", "-:3", "5:-"};
    for (size_t i = 0; i < sizeof usage / sizeof usage[0]; i++) {
        w.first = 42;
        if (vcd_parse_window(usage[i], 0, &w) != PL_ERR_USAGE) {
            printf("# '%s' not rejected as usage\n", usage[i]);
            fail();
        }
        assert_int_equal(w.first, 42); /* untouched */
    }
    static const char *range[] = {"-1:3", "9:3", "5:-2", "99999999999999999999:", "1:99999999999999999999"};
    for (size_t i = 0; i < sizeof range / sizeof range[0]; i++)
        if (vcd_parse_window(range[i], 1, &w) != PL_ERR_RANGE) {
            printf("# '%s' not rejected as range\n", range[i]);
            fail();
        }
    assert_int_equal(vcd_parse_window(NULL, 0, &w), PL_ERR_USAGE);
}

static void test_unwritable(void **state)
{
    (void)state;
    vcd_t *v = (vcd_t *)&v;
    pl_diag_t d = {0};
    vcd_window_t w = {0, 0, 100};
    const char *bad = "/nonexistent-dir-for-test-vcd/t.vcd";
    assert_int_equal(vcd_open(&v, bad, &w, &d), PL_ERR_IO);
    assert_null(v);
    assert_string_equal(d.file, bad);
    assert_non_null(strstr(d.msg, strerror(ENOENT)));
    vcd_window_t badw = {0, 10, 5};
    char never[4200];
    tmp_path(never, sizeof never, "never-written");
    assert_int_equal(vcd_open(&v, never, &badw, &d), PL_ERR_RANGE);

    /* A full disk: the error surfaces at close, with the path. */
    FILE *probe = fopen("/dev/full", "w");
    if (!probe) {
        printf("# no /dev/full: skipping the write-error case\n");
        return;
    }
    fclose(probe);
    fixture_t fx;
    fixture_setup(&fx, "teapot", SIZE, SIZE);
    memset(&d, 0, sizeof d);
    assert_int_equal(vcd_open(&v, "/dev/full", &w, &d), PL_OK);
    render(&fx, vcd_observer(v), NULL, 0);
    assert_int_equal(vcd_close(v, &d), PL_ERR_IO);
    assert_string_equal(d.file, "/dev/full");
    char want[128];
    snprintf(want, sizeof want, "cannot write: %s", strerror(ENOSPC));
    assert_string_equal(d.msg, want);
    /* Also when nothing was recorded (the header alone fails at close). */
    assert_int_equal(vcd_open(&v, "/dev/full", &w, &d), PL_OK);
    assert_int_equal(vcd_close(v, &d), PL_ERR_IO);
    assert_string_equal(d.msg, want);
    assert_int_equal(vcd_close(NULL, &d), PL_OK);
    fixture_teardown(&fx);
}

PL_TEST_MAIN(fixture_tmp_setup, fixture_tmp_teardown, test_parse_window, test_unwritable, test_empty_window,
             test_cycles_window, test_lines_window)
