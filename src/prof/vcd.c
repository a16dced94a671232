/* vcd.c - Value Change Dump (IEEE 1364) of engine rtl's pipeline.
 *
 * Conventions (see docs/profiling.md):
 *   - time unit 1 ps; period P = round(1e12 / clock_hz) ps, at least 2;
 *     cycle c rises at c*P and falls at c*P + P/2;
 *   - a unit's state over cycle c is the counter that grew in that cycle;
 *     every other signal shows what the observer reads after the cycle's
 *     tick (the registers at the end of the cycle, as fifo_sample sees them);
 *   - req/bytes are the deltas of the port's counters in the cycle (a stretch
 *     of several cycles puts any delta on its first cycle).
 * The counters behind the signals (each unit's states, each port's requests
 * and bytes) and the closing comment's list are the stats registry's
 * (src/prof/stats.h), read by key from the pipeline's report.
 * Memory is bounded: a fixed signal table and one output buffer, written to
 * the stdio stream as it fills.
 */
#include "vcd.h"

#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fileio.h"
#include "stats.h"
#include "pl_config.h"

/* Signal table: clk, line, su_stack, active_quads, the units' states, then per
 * FIFO valid/ready/occupancy, then per memory port req/bytes. */
enum {
    S_CLK = 0,
    S_LINE,
    S_STACK,
    S_ACTIVE,
    S_STATE,
    S_FIFO = S_STATE + RTL_NUNITS,
    S_MEM = S_FIFO + 3 * RTL_NFIFOS,
    S_N = S_MEM + 2 * MEM_NPORTS
};
#define S_VALID(f) (S_FIFO + 3 * (f))
#define S_READY(f) (S_FIFO + 3 * (f) + 1)
#define S_OCC(f) (S_FIFO + 3 * (f) + 2)
#define S_REQ(m) (S_MEM + 2 * (m))
#define S_BYTES(m) (S_MEM + 2 * (m) + 1)

typedef struct vcd_sig {
    unsigned width;
    char id[4];
    uint64_t val; /* last value written */
} vcd_sig_t;

#define OBUF_SIZE 16384
#define OBUF_ROOM 4096 /* more than one cycle's worth of changes */

struct vcd {
    FILE *f;
    char *path;
    vcd_window_t w;
    int err;    /* errno of the first failed write, 0 if none */
    int phase;  /* 0 before begin, 1 in the frame, 2 frame over (later frames ignored) */
    int win;    /* lines window: 0 not reached, 1 open, 2 closed */
    int dumped; /* $dumpvars written */
    uint64_t period, half;
    uint64_t c_max; /* last cycle whose falling edge fits in 64-bit time */
    /* the registered counters the signals are made of: per unit its cycles
     * in each unit_state_t, per port its requests, bytes read and written */
    const hw_stat_def_t *ust[RTL_NUNITS][4], *mreq[MEM_NPORTS], *mrd[MEM_NPORTS], *mwr[MEM_NPORTS];
    uint64_t prev_u[RTL_NUNITS][4];
    uint64_t prev_req[MEM_NPORTS], prev_bytes[MEM_NPORTS];
    int prev_state[RTL_NUNITS];
    uint64_t last[S_N]; /* the values after the previous step */
    vcd_sig_t sig[S_N];
    rtl_observer_t obs;
    size_t olen;
    char obuf[OBUF_SIZE];
};

/* ---- output ---- */

static void out_flush(vcd_t *v)
{
    if (v->olen && !v->err) {
        errno = 0;
        if (fwrite(v->obuf, 1, v->olen, v->f) != v->olen)
            v->err = errno ? errno : EIO;
    }
    v->olen = 0;
}

static void out_room(vcd_t *v)
{
    if (v->olen > OBUF_SIZE - OBUF_ROOM)
        out_flush(v);
}

static void out_ch(vcd_t *v, char c) { v->obuf[v->olen++] = c; }

static void out_s(vcd_t *v, const char *s)
{
    size_t n = strlen(s);
    if (n > OBUF_SIZE - v->olen) {
        out_flush(v);
        if (n > OBUF_SIZE) { /* only header text; write it through */
            errno = 0;
            if (!v->err && fwrite(s, 1, n, v->f) != n)
                v->err = errno ? errno : EIO;
            return;
        }
    }
    memcpy(v->obuf + v->olen, s, n);
    v->olen += n;
}

static void out_fmt(vcd_t *v, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void out_fmt(vcd_t *v, const char *fmt, ...)
{
    char tmp[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(tmp, sizeof tmp, fmt, ap);
    va_end(ap);
    out_s(v, tmp);
}

static void out_u64(vcd_t *v, uint64_t x)
{
    char tmp[24];
    int n = 0;
    do {
        tmp[n++] = (char)('0' + x % 10);
        x /= 10;
    } while (x);
    while (n)
        out_ch(v, tmp[--n]);
}

static void out_time(vcd_t *v, uint64_t t)
{
    out_ch(v, '#');
    out_u64(v, t);
    out_ch(v, '\n');
}

/* One value: "0!" for a scalar, "b101 !" for a vector (leading zeros dropped;
 * VCD extends a shorter vector value on the left with 0). */
static void out_value(vcd_t *v, int s, uint64_t val)
{
    const vcd_sig_t *g = &v->sig[s];
    if (g->width == 1) {
        out_ch(v, val ? '1' : '0');
    } else {
        out_ch(v, 'b');
        int hi = 63;
        while (hi > 0 && !((val >> hi) & 1))
            hi--;
        for (int b = hi; b >= 0; b--)
            out_ch(v, (char)('0' + (int)((val >> b) & 1)));
        out_ch(v, ' ');
    }
    out_s(v, g->id);
    out_ch(v, '\n');
}

/* ---- the pipeline's signals ---- */

/* Find the registered counters the signals read; -1 if one is missing. */
static int find_counters(vcd_t *v)
{
    static const char *const state_key[4] = {[U_IDLE] = "idle", [U_BUSY] = "busy", [U_STALL_IN] = "stall_in",
                                             [U_STALL_OUT] = "stall_out"};
    char grp[64];
    int bad = 0;
    for (int u = 0; u < RTL_NUNITS; u++) {
        snprintf(grp, sizeof grp, "units.%s", rtl_unit_names[u]);
        for (int s = 0; s < 4; s++)
            bad |= !(v->ust[u][s] = hw_stat_find(grp, state_key[s]));
    }
    for (int m = 0; m < MEM_NPORTS; m++) {
        snprintf(grp, sizeof grp, "memory.ports.%s", mem_port_names[m]);
        bad |= !(v->mreq[m] = hw_stat_find(grp, "requests"));
        bad |= !(v->mrd[m] = hw_stat_find(grp, "read_bytes"));
        bad |= !(v->mwr[m] = hw_stat_find(grp, "write_bytes"));
    }
    return bad ? -1 : 0;
}

static uint64_t port_bytes(const vcd_t *v, const rtl_report_t *r, int m)
{
    return hw_stat_value(r, v->mrd[m]) + hw_stat_value(r, v->mwr[m]);
}

static unsigned bits_for(uint64_t x)
{
    unsigned n = 1;
    while (n < 64 && (x >> n))
        n++;
    return n;
}

static uint64_t mask_to(uint64_t x, unsigned width)
{
    return width >= 64 ? x : x & ((UINT64_C(1) << width) - 1);
}

static void snapshot(vcd_t *v, const rtl_report_t *r)
{
    for (int u = 0; u < RTL_NUNITS; u++)
        for (int s = 0; s < 4; s++)
            v->prev_u[u][s] = hw_stat_value(r, v->ust[u][s]);
    for (int m = 0; m < MEM_NPORTS; m++) {
        v->prev_req[m] = hw_stat_value(r, v->mreq[m]);
        v->prev_bytes[m] = port_bytes(v, r, m);
    }
}

/* The values after the cycles just stepped (req/bytes: the deltas, for the
 * first of them) and each unit's counter deltas d[u][state]; moves the
 * snapshot on. */
static void sample(vcd_t *v, const rtl_pipe_t *p, uint64_t val[S_N], uint64_t d[RTL_NUNITS][4])
{
    rtl_report_t r;
    rtl_pipe_report(p, &r);
    val[S_CLK] = 1;
    val[S_LINE] = (uint64_t)rtl_unit_line(p, U_SU);
    val[S_STACK] = p->su.sp > 0 ? (uint64_t)p->su.sp : 0;
    val[S_ACTIVE] = p->sg.n_active > 0 ? (uint64_t)p->sg.n_active : 0;
    for (int u = 0; u < RTL_NUNITS; u++) {
        for (int s = 0; s < 4; s++)
            d[u][s] = hw_stat_value(&r, v->ust[u][s]) - v->prev_u[u][s];
        val[S_STATE + u] = (uint64_t)v->prev_state[u]; /* set per segment in obs_step */
    }
    for (int f = 0; f < RTL_NFIFOS; f++) {
        const fifo_t *q = &p->fifo[f];
        val[S_VALID(f)] = q->count > 0;
        val[S_READY(f)] = q->count < q->depth;
        val[S_OCC(f)] = q->count;
    }
    for (int m = 0; m < MEM_NPORTS; m++) {
        uint64_t rq = hw_stat_value(&r, v->mreq[m]), by = port_bytes(v, &r, m);
        val[S_REQ(m)] = rq != v->prev_req[m];
        val[S_BYTES(m)] = by - v->prev_bytes[m];
    }
    for (int s = 0; s < S_N; s++)
        val[s] = mask_to(val[s], v->sig[s].width);
    snapshot(v, &r);
}

/* A unit's states over a step of n cycles, in order: normally one counter grew
 * by n. Some blocks finish an operation inside a skipped stretch (a countdown
 * runs out, then the unit waits: SG's set-up, SU's shading), so two counters
 * grow; then the state the unit was in carries on first (busy first if it was
 * in neither), the others follow in the order busy, stall_in, stall_out, idle.
 * Returns the number of segments; st[k] holds for len[k] cycles, sum n. */
static int unit_segments(int prev, const uint64_t d[4], uint64_t n, int st[4], uint64_t len[4])
{
    static const int order[4] = {U_BUSY, U_STALL_IN, U_STALL_OUT, U_IDLE};
    int k = 0, lead = d[prev] ? prev : U_BUSY;
    uint64_t left = n;
    if (d[lead]) {
        st[k] = lead;
        len[k++] = d[lead];
    }
    for (int i = 0; i < 4; i++)
        if (order[i] != lead && d[order[i]]) {
            st[k] = order[i];
            len[k++] = d[order[i]];
        }
    if (k == 0) { /* nothing counted: keep the last state */
        st[0] = prev;
        len[0] = n;
        return 1;
    }
    for (int i = 0; i < k; i++) { /* the counts sum to n; clamp if they do not */
        if (len[i] > left || i == k - 1)
            len[i] = left;
        left -= len[i];
    }
    while (k > 1 && len[k - 1] == 0)
        k--;
    return k;
}

/* ---- header ---- */

static void declare(vcd_t *v, int s, unsigned width, const char *name)
{
    vcd_sig_t *g = &v->sig[s];
    g->width = width;
    /* Identifier codes: printable ASCII '!'..'~', base 94. */
    int k = 0, i = s;
    do {
        g->id[k++] = (char)('!' + i % 94);
        i = i / 94 - 1;
    } while (i >= 0 && k < 3);
    g->id[k] = 0;
    if (width == 1)
        out_fmt(v, "$var wire 1 %s %s $end\n", g->id, name);
    else
        out_fmt(v, "$var wire %u %s %s [%u:0] $end\n", width, g->id, name, width - 1);
}

static void write_header(vcd_t *v, const rtl_config_t *cfg, const uint32_t depth[RTL_NFIFOS], const char *note)
{
    uint64_t hz = cfg->clock_hz ? cfg->clock_hz : 100000000u;
    v->period = (UINT64_C(1000000000000) + hz / 2) / hz;
    if (v->period < 2)
        v->period = 2;
    v->half = v->period / 2;
    v->c_max = (UINT64_MAX - v->half) / v->period;

    char date[64] = "unknown";
    time_t now = time(NULL);
    struct tm tmv;
    if (now != (time_t)-1 && localtime_r(&now, &tmv))
        strftime(date, sizeof date, "%Y-%m-%d %H:%M:%S", &tmv);
    out_fmt(v, "$date\n  %s\n$end\n", date);
    out_s(v, "$version\n  patchline " PL_VERSION "\n$end\n");
    out_fmt(v, "$comment\n  engine rtl, %dx%d, clock %llu Hz: period %llu ps, cycle c rises at c*%llu ps\n", cfg->width,
            cfg->height, (unsigned long long)hz, (unsigned long long)v->period, (unsigned long long)v->period);
    if (v->w.last < 0)
        out_fmt(v, "  window: %s %lld: (to the end)\n", v->w.by_lines ? "lines" : "cycles", (long long)v->w.first);
    else
        out_fmt(v, "  window: %s %lld:%lld\n", v->w.by_lines ? "lines" : "cycles", (long long)v->w.first,
                (long long)v->w.last);
    out_s(v, "  state: 0 idle, 1 busy, 2 stall_in, 3 stall_out; other signals: registers after the cycle's tick\n");
    if (note)
        out_fmt(v, "  %s\n", note);
    out_s(v, "$end\n$timescale 1ps $end\n");

    char name[64];
    out_s(v, "$scope module patchline $end\n");
    declare(v, S_CLK, 1, "clk");
    declare(v, S_LINE, 16, "line");
    declare(v, S_STACK, 8, "su_stack");
    declare(v, S_ACTIVE, bits_for(cfg->sg_max_active > 0 ? (uint64_t)cfg->sg_max_active : 1), "active_quads");
    for (int u = 0; u < RTL_NUNITS; u++) {
        out_fmt(v, "$scope module %s $end\n", rtl_unit_names[u]);
        declare(v, S_STATE + u, 2, "state");
        out_s(v, "$upscope $end\n");
    }
    for (int f = 0; f < RTL_NFIFOS; f++) {
        out_fmt(v, "$scope module fifo_%s $end\n", rtl_fifo_names[f]);
        declare(v, S_VALID(f), 1, "valid");
        declare(v, S_READY(f), 1, "ready");
        declare(v, S_OCC(f), bits_for(depth[f]), "occupancy");
        out_s(v, "$upscope $end\n");
    }
    for (int m = 0; m < MEM_NPORTS; m++) {
        snprintf(name, sizeof name, "mem_%s", mem_port_names[m]);
        out_fmt(v, "$scope module %s $end\n", name);
        declare(v, S_REQ(m), 1, "req");
        declare(v, S_BYTES(m), 32, "bytes");
        out_s(v, "$upscope $end\n");
    }
    out_s(v, "$upscope $end\n$enddefinitions $end\n");
}

/* ---- recording ---- */

/* Rising edge of cycle c with the values val (changes only, or $dumpvars),
 * then its falling edge. */
static void write_cycle(vcd_t *v, uint64_t c, const uint64_t val[S_N])
{
    out_room(v);
    uint64_t t = c * v->period;
    out_time(v, t);
    if (!v->dumped) {
        out_s(v, "$dumpvars\n");
        for (int s = 0; s < S_N; s++) {
            out_value(v, s, val[s]);
            v->sig[s].val = val[s];
        }
        out_s(v, "$end\n");
        v->dumped = 1;
    } else {
        out_value(v, S_CLK, 1);
        for (int s = 1; s < S_N; s++)
            if (val[s] != v->sig[s].val) {
                out_value(v, s, val[s]);
                v->sig[s].val = val[s];
            }
    }
    out_time(v, t + v->half);
    out_value(v, S_CLK, 0);
    v->sig[S_CLK].val = 0;
}

/* Cycles [s, e] hold val; `first` if s is the stretch's first cycle (which
 * carries the memory deltas). */
static void record(vcd_t *v, uint64_t s, uint64_t e, uint64_t val[S_N], int first)
{
    if (e > v->c_max)
        e = v->c_max;
    if (s > e)
        return;
    if (!first)
        for (int m = 0; m < MEM_NPORTS; m++)
            val[S_REQ(m)] = val[S_BYTES(m)] = 0;
    write_cycle(v, s, val);
    if (s == e)
        return;
    for (int m = 0; m < MEM_NPORTS; m++)
        val[S_REQ(m)] = val[S_BYTES(m)] = 0;
    write_cycle(v, s + 1, val);
    /* The rest of a quiet stretch: only the clock moves. */
    for (uint64_t c = s + 2; c <= e && !v->err; c++) {
        out_room(v);
        uint64_t t = c * v->period;
        out_time(v, t);
        out_value(v, S_CLK, 1);
        out_time(v, t + v->half);
        out_value(v, S_CLK, 0);
    }
}

static void obs_begin(void *ctx, const rtl_pipe_t *p)
{
    vcd_t *v = ctx;
    if (v->phase != 0) {
        v->phase = 2; /* one frame per file */
        return;
    }
    v->phase = 1;
    uint32_t depth[RTL_NFIFOS];
    for (int f = 0; f < RTL_NFIFOS; f++)
        depth[f] = p->fifo[f].depth;
    write_header(v, &p->cfg, depth, NULL);
    rtl_report_t r;
    rtl_pipe_report(p, &r);
    snapshot(v, &r);
    for (int u = 0; u < RTL_NUNITS; u++)
        v->prev_state[u] = U_IDLE;
    uint64_t d[RTL_NUNITS][4];
    sample(v, p, v->last, d); /* the state before the first cycle */
}

/* Insert offset c (0 < c < n) into the sorted, distinct cut list. */
static void add_cut(uint64_t *cut, int *ncut, uint64_t c, uint64_t n)
{
    if (c == 0 || c >= n)
        return;
    int i;
    for (i = 0; i < *ncut; i++)
        if (cut[i] == c)
            return;
    for (i = *ncut; i > 0 && cut[i - 1] > c; i--)
        cut[i] = cut[i - 1];
    cut[i] = c;
    (*ncut)++;
}

static void obs_step(void *ctx, const rtl_pipe_t *p, uint64_t cycles)
{
    vcd_t *v = ctx;
    if (v->phase != 1 || cycles == 0 || cycles > p->cycle)
        return;
    uint64_t val[S_N], d[RTL_NUNITS][4];
    sample(v, p, val, d);
    uint64_t a = p->cycle - cycles, b = p->cycle - 1;

    /* Cut the step into segments of constant values: at every change of a
     * unit's state, and where a unit's own signals (SU: line, su_stack; SG:
     * active_quads) change. Within a stretch these can change only when an
     * operation finishes in it, and do so in its last tick: the last cycle of
     * the unit's first segment, as one tick per cycle shows it; before that
     * they hold their values from before the step. FIFOs and the bus do not
     * move in a stretch. */
    int st[RTL_NUNITS][4], nseg[RTL_NUNITS];
    uint64_t len[RTL_NUNITS][4], cut[5 * RTL_NUNITS + 1], sw[RTL_NUNITS];
    int ncut = 0;
    int own_changed[RTL_NUNITS] = {0};
    own_changed[U_SU] = val[S_LINE] != v->last[S_LINE] || val[S_STACK] != v->last[S_STACK];
    own_changed[U_SG] = val[S_ACTIVE] != v->last[S_ACTIVE];
    for (int u = 0; u < RTL_NUNITS; u++) {
        nseg[u] = unit_segments(v->prev_state[u], d[u], cycles, st[u], len[u]);
        v->prev_state[u] = st[u][nseg[u] - 1];
        sw[u] = own_changed[u] ? len[u][0] - 1 : 0;
        add_cut(cut, &ncut, sw[u], cycles);
        uint64_t end = 0;
        for (int k = 0; k + 1 < nseg[u]; k++)
            add_cut(cut, &ncut, end += len[u][k], cycles);
    }
    cut[ncut] = cycles;

    uint64_t s0 = a, e0 = b; /* the part of the step inside the window */
    if (v->w.by_lines) {
        int64_t line = (int64_t)val[S_LINE];
        int in = line >= v->w.first && (v->w.last < 0 || line <= v->w.last);
        if (v->win == 0 && in)
            v->win = 1;
        else if (v->win == 1 && !in)
            v->win = 2; /* SU's line only grows: the window is one interval */
        if (v->win != 1)
            goto keep;
    } else {
        uint64_t f = (uint64_t)v->w.first, l = v->w.last < 0 ? UINT64_MAX : (uint64_t)v->w.last;
        s0 = a > f ? a : f;
        e0 = b < l ? b : l;
        if (s0 > e0)
            goto keep;
    }
    if (v->err)
        goto keep;
    uint64_t o = 0;
    for (int i = 0; i <= ncut; o = cut[i++]) {
        /* Segment [a + o, a + cut[i] - 1]. */
        uint64_t segv[S_N], ss = a + o, se = a + cut[i] - 1;
        memcpy(segv, val, sizeof segv);
        if (o < sw[U_SU]) {
            segv[S_LINE] = v->last[S_LINE];
            segv[S_STACK] = v->last[S_STACK];
        }
        if (o < sw[U_SG])
            segv[S_ACTIVE] = v->last[S_ACTIVE];
        for (int u = 0; u < RTL_NUNITS; u++) {
            uint64_t acc = 0;
            int k = 0;
            while (k + 1 < nseg[u] && acc + len[u][k] <= o)
                acc += len[u][k++];
            segv[S_STATE + u] = (uint64_t)st[u][k];
        }
        for (int m = 0; m < MEM_NPORTS; m++) {
            segv[S_REQ(m)] = i == 0 ? val[S_REQ(m)] : 0;
            segv[S_BYTES(m)] = i == 0 ? val[S_BYTES(m)] : 0;
        }
        uint64_t cs = ss > s0 ? ss : s0, ce = se < e0 ? se : e0;
        if (cs <= ce)
            record(v, cs, ce, segv, cs == a);
    }
keep:
    memcpy(v->last, val, sizeof v->last);
    for (int u = 0; u < RTL_NUNITS; u++)
        v->last[S_STATE + u] = (uint64_t)v->prev_state[u];
}

static void obs_end(void *ctx, const rtl_pipe_t *p)
{
    vcd_t *v = ctx;
    if (v->phase != 1)
        return;
    v->phase = 2;
    if (!v->dumped)
        out_s(v, "$comment\n  no cycle of the frame is in the window: no value changes\n$end\n");
    /* the frame's counters, every one the stats registry has (docs/stats.md) */
    rtl_report_t r;
    rtl_pipe_report(p, &r);
    out_fmt(v, "$comment\n  counters at the frame's end, cycle %llu (docs/stats.md):\n",
            (unsigned long long)r.cycles_total);
    for (size_t k = 0; k < hw_stat_defs_count; k++)
        out_fmt(v, "  %s.%s %llu\n", hw_stat_defs[k].group, hw_stat_defs[k].name,
                (unsigned long long)hw_stat_value(&r, &hw_stat_defs[k]));
    out_s(v, "$end\n");
    out_flush(v);
}

/* ---- API ---- */

static int parse_i64(const char *s, const char *end, int64_t *out)
{
    const char *q = s;
    if (q < end && *q == '-')
        q++;
    if (q == end)
        return PL_ERR_USAGE;
    for (const char *r = q; r < end; r++)
        if (*r < '0' || *r > '9')
            return PL_ERR_USAGE;
    char tmp[32];
    size_t n = (size_t)(end - s);
    if (n >= sizeof tmp)
        return PL_ERR_RANGE; /* digits only, so too many of them */
    memcpy(tmp, s, n);
    tmp[n] = 0;
    char *stop;
    errno = 0;
    long long x = strtoll(tmp, &stop, 10);
    if (*stop)
        return PL_ERR_USAGE;
    if (errno == ERANGE)
        return PL_ERR_RANGE;
    *out = (int64_t)x;
    return PL_OK;
}

int vcd_parse_window(const char *text, int by_lines, vcd_window_t *w)
{
    if (!text || !w)
        return PL_ERR_USAGE;
    const char *colon = strchr(text, ':');
    if (!colon)
        return PL_ERR_USAGE;
    const char *end = colon + strlen(colon);
    int64_t a, b = -1;
    int rc = parse_i64(text, colon, &a);
    if (rc)
        return rc;
    if (colon + 1 < end) {
        rc = parse_i64(colon + 1, end, &b);
        if (rc)
            return rc;
        if (b < 0)
            return PL_ERR_RANGE;
    }
    if (a < 0 || (b >= 0 && b < a))
        return PL_ERR_RANGE;
    w->by_lines = by_lines ? 1 : 0;
    w->first = a;
    w->last = b;
    return PL_OK;
}

int vcd_open(vcd_t **out, const char *path, const vcd_window_t *w, pl_diag_t *d)
{
    if (!out || !path || !w)
        return pl_diag_set(d, PL_ERR_USAGE, path, 0, "vcd: missing file or window");
    *out = NULL;
    if (w->first < 0 || (w->last >= 0 && w->last < w->first))
        return pl_diag_set(d, PL_ERR_RANGE, path, 0, "vcd: bad window %lld:%lld", (long long)w->first,
                           (long long)w->last);
    vcd_t *v = calloc(1, sizeof *v);
    char *pc = v ? malloc(strlen(path) + 1) : NULL;
    if (!v || !pc) {
        free(v);
        return pl_diag_set(d, PL_ERR_NOMEM, path, 0, "vcd: out of memory");
    }
    strcpy(pc, path);
    if (find_counters(v) < 0) {
        free(pc);
        free(v);
        return pl_diag_set(d, PL_ERR_USAGE, path, 0, "vcd: the stats registry lacks a unit's or a port's counters");
    }
    errno = 0;
    v->f = pl_out_open(path, "the waveform", d); /* "-": standard output */
    if (!v->f) {
        free(pc);
        free(v);
        return PL_ERR_IO;
    }
    v->path = pc;
    v->w = *w;
    v->obs.begin = obs_begin;
    v->obs.step = obs_step;
    v->obs.end = obs_end;
    v->obs.ctx = v;
    *out = v;
    return PL_OK;
}

const rtl_observer_t *vcd_observer(vcd_t *v) { return v ? &v->obs : NULL; }

int vcd_close(vcd_t *v, pl_diag_t *d)
{
    if (!v)
        return PL_OK;
    if (v->phase == 0) {
        /* No frame was rendered: still a valid file, with the defaults' header. */
        rtl_config_t cfg;
        rtl_config_default(&cfg);
        uint32_t depth[RTL_NFIFOS];
        for (int f = 0; f < RTL_NFIFOS; f++)
            depth[f] = (uint32_t)rtl_fifo_depth(&cfg, f);
        write_header(v, &cfg, depth, "no frame was rendered: no value changes");
    } else if (v->phase == 1 && !v->dumped) {
        out_s(v, "$comment\n  no cycle of the frame is in the window: no value changes\n$end\n");
    }
    out_flush(v);
    errno = 0;
    if (fflush(v->f) == EOF && !v->err)
        v->err = errno ? errno : EIO;
    if (ferror(v->f) && !v->err)
        v->err = EIO;
    errno = 0;
    if (v->f != stdout && fclose(v->f) == EOF && !v->err)
        v->err = errno ? errno : EIO;
    int e = v->err, rc = PL_OK;
    if (e)
        rc = pl_diag_set(d, PL_ERR_IO, v->path, 0, "cannot write: %s", strerror(e));
    free(v->path);
    free(v);
    return rc;
}
