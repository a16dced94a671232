/* trace.c - Chrome trace-event JSON of engine rtl's pipeline (see trace.h).
 *
 * The file is streamed: events go out as the clock advances, so memory stays
 * bounded whatever the frame's length, and trace_close appends the tail.
 *
 *   {"traceEvents":[
 *     metadata (process and thread names, sort order),
 *     per unit (tid 1 + unit index): "X" slices "line N",
 *     counters (tid 0): "fifo NAME" occupancy, "mem PORT" bytes per cycle
 *   ],"displayTimeUnit":"ns","otherData":{...}}
 *
 * Times are microseconds of modelled time, cycles * 1e6 / clock_hz, printed as
 * an exact integer count of 10^-digits microseconds (digits chosen so that one
 * unit is at most a cycle). A slice's start and duration are rounded as
 * integers, so consecutive slices of a unit touch exactly.
 *
 * Slices: the observer sees the pipeline after each clock advance. A unit's
 * slice for line N runs from the callback at which rtl_unit_line first reads N
 * to the callback at which it reads another line; the cycles of the advance
 * that changed it belong to the old line (they are the work that finished it).
 * args.busy/stall_in/stall_out/idle are the unit's counter deltas over the
 * slice, so they sum to the slice's length and, over a unit's slices, to the
 * unit's frame totals.
 *
 * Counters, at most one sample per TRACE_INTERVAL cycles each:
 *   FIFO occupancy: sample-and-hold; when the value differs from the last one
 *     written, it is written at the later of the time it took that value and
 *     the last sample + TRACE_INTERVAL (it holds over that whole span).
 *   Memory bandwidth: bytes a port moved over a window of >= TRACE_INTERVAL
 *     cycles, divided by the window's length, written at the window's start
 *     when it differs from the last rate written. A request's bytes are spread
 *     evenly over the cycles it holds the bus (the model counts them at the
 *     request; this shows when the bus carries them).
 */
#include <errno.h>
#include <inttypes.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "prof_file.h"
#include "pipeline.h"
#include "pl_config.h"
#include "trace.h"

#define TRACE_INTERVAL 64 /* cycles: the counters' minimum sampling period */
#define TRACE_TID_COUNTERS 0

__extension__ typedef unsigned __int128 trace_u128;

typedef struct trace_slice {
    int32_t line;
    uint64_t start;      /* cycle */
    unit_stats_t at;     /* the unit's counters at start */
} trace_slice_t;

typedef struct trace_occ {
    uint32_t cur;        /* value now */
    uint64_t since;      /* cycle at which it took that value */
    uint32_t written;    /* last value written */
    uint64_t written_t;  /* cycle of the last sample written */
} trace_occ_t;

typedef struct trace_bw {
    uint64_t win_t;      /* window start, cycle */
    double win_bytes;    /* bytes moved by then */
    double written;      /* last rate written, bytes per cycle; < 0 before any */
} trace_bw_t;

struct trace {
    FILE *f;
    char path[256];
    int err;             /* errno of the first failed write, 0 while fine */
    int began, ended;
    uint64_t clock_hz;
    int digits;          /* fraction digits of a timestamp */
    uint64_t scale;      /* 10^digits */
    uint64_t cycle;      /* last cycle seen */
    uint64_t events;
    trace_slice_t slice[RTL_NUNITS];
    trace_occ_t occ[RTL_NFIFOS];
    trace_bw_t bw[MEM_NPORTS];
    rtl_observer_t obs;
    int width, height;
};

static const unit_stats_t *trace_unit(const rtl_pipe_t *p, int u)
{
    switch (u) {
    case U_PS: return &p->ps.st.u;
    case U_SU: return &p->su.st.u;
    case U_SG: return &p->sg.st.u;
    case U_ZB: return &p->zb.st.u;
    default: return &p->lo.st.u;
    }
}

/* Bytes a port has moved over the bus by now: everything requested, less
 * the part of the outstanding request still to go. */
static double trace_port_bytes(const rtl_pipe_t *p, int port)
{
    const mem_t *m = &p->mem;
    double b = (double)m->st[port].read_bytes + (double)m->st[port].write_bytes;
    if (m->port[port].pending) {
        uint64_t cost = mem_cost(m, m->port[port].bytes);
        if (cost)
            b -= (double)m->port[port].bytes * (double)m->port[port].cycles_left / (double)cost;
    }
    return b;
}

static void trace_printf(trace_t *t, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void trace_printf(trace_t *t, const char *fmt, ...)
{
    if (t->err)
        return;
    va_list ap;
    va_start(ap, fmt);
    int n = vfprintf(t->f, fmt, ap);
    va_end(ap);
    if (n < 0)
        t->err = errno ? errno : EIO;
}

/* Separator and common fields of one event. */
static void trace_event_head(trace_t *t, const char *ph, int tid)
{
    trace_printf(t, "%s\n{\"ph\":\"%s\",\"pid\":1,\"tid\":%d", t->events ? "," : "", ph, tid);
    t->events++;
}

/* Cycles as a count of 10^-digits microseconds, rounded to nearest. */
static uint64_t trace_units(const trace_t *t, uint64_t cycles)
{
    return (uint64_t)(((trace_u128)cycles * 1000000u * t->scale + t->clock_hz / 2) / t->clock_hz);
}

static void trace_key_units(trace_t *t, const char *key, uint64_t units)
{
    if (t->digits)
        trace_printf(t, ",\"%s\":%" PRIu64 ".%0*" PRIu64, key, units / t->scale, t->digits, units % t->scale);
    else
        trace_printf(t, ",\"%s\":%" PRIu64, key, units);
}

static void trace_time(trace_t *t, const char *key, uint64_t cycles) { trace_key_units(t, key, trace_units(t, cycles)); }

/* The duration as the difference of the rounded ends, so slices touch exactly. */
static void trace_dur(trace_t *t, uint64_t start, uint64_t end)
{
    trace_key_units(t, "dur", trace_units(t, end) - trace_units(t, start));
}

static void trace_meta(trace_t *t, const char *what, int tid, const char *name, int sort)
{
    trace_event_head(t, "M", tid);
    trace_printf(t, ",\"name\":\"%s\",\"args\":{\"name\":\"%s\"}}", what, name);
    if (sort >= 0) {
        trace_event_head(t, "M", tid);
        trace_printf(t, ",\"name\":\"%s_sort_index\",\"args\":{\"sort_index\":%d}}",
                     !strcmp(what, "thread_name") ? "thread" : "process", sort);
    }
}

static void trace_end_slice(trace_t *t, const rtl_pipe_t *p, int u, uint64_t now)
{
    const trace_slice_t *s = &t->slice[u];
    const unit_stats_t *c = trace_unit(p, u);
    trace_event_head(t, "X", 1 + u);
    trace_printf(t, ",\"name\":\"line %" PRId32 "\"", s->line);
    trace_time(t, "ts", s->start);
    trace_dur(t, s->start, now);
    trace_printf(t,
                 ",\"args\":{\"line\":%" PRId32 ",\"cycles\":%" PRIu64 ",\"busy\":%" PRIu64
                 ",\"stall_in\":%" PRIu64 ",\"stall_out\":%" PRIu64 ",\"idle\":%" PRIu64 "}}",
                 s->line, now - s->start, c->busy - s->at.busy, c->stall_in - s->at.stall_in,
                 c->stall_out - s->at.stall_out, c->idle - s->at.idle);
}

static void trace_start_slice(trace_t *t, const rtl_pipe_t *p, int u, uint64_t now)
{
    t->slice[u].line = rtl_unit_line(p, u);
    t->slice[u].start = now;
    t->slice[u].at = *trace_unit(p, u);
}

static void trace_counter(trace_t *t, const char *kind, const char *name, uint64_t at, const char *key,
                          double v)
{
    trace_event_head(t, "C", TRACE_TID_COUNTERS);
    trace_printf(t, ",\"name\":\"%s %s\"", kind, name);
    trace_time(t, "ts", at);
    trace_printf(t, ",\"args\":{\"%s\":%.6g}}", key, v);
}

static void trace_occ_write(trace_t *t, int f, uint64_t at)
{
    trace_occ_t *o = &t->occ[f];
    trace_counter(t, "fifo", rtl_fifo_names[f], at, "entries", (double)o->cur);
    o->written = o->cur;
    o->written_t = at;
}

/* Write the FIFO's current value if it differs from the last written and the
 * interval allows a sample at a cycle < until (the value holds up to then).
 * final: the frame is over; a pending value goes out at the cycle it was taken. */
static void trace_occ_poll(trace_t *t, int f, uint64_t until, int final)
{
    trace_occ_t *o = &t->occ[f];
    if (o->cur == o->written)
        return;
    uint64_t at = o->written_t + TRACE_INTERVAL;
    if (at < o->since)
        at = o->since;
    if (at < until)
        trace_occ_write(t, f, at);
    else if (final)
        trace_occ_write(t, f, o->since);
}

/* Rates are compared as written (%.6g), so rounding noise writes nothing. */
static int trace_same_rate(double a, double b)
{
    char sa[32], sb[32];
    snprintf(sa, sizeof sa, "%.6g", a);
    snprintf(sb, sizeof sb, "%.6g", b);
    return !strcmp(sa, sb);
}

static void trace_bw_window(trace_t *t, const rtl_pipe_t *p, int port, uint64_t now)
{
    trace_bw_t *b = &t->bw[port];
    double bytes = trace_port_bytes(p, port);
    double rate = (bytes - b->win_bytes) / (double)(now - b->win_t);
    if (rate < 0.0)
        rate = 0.0;
    if (b->written < 0.0 || !trace_same_rate(rate, b->written)) {
        trace_counter(t, "mem", mem_port_names[port], b->win_t, "bytes_per_cycle", rate);
        b->written = rate;
    }
    b->win_t = now;
    b->win_bytes = bytes;
}

static void trace_begin(void *ctx, const rtl_pipe_t *p)
{
    trace_t *t = ctx;
    if (t->began)
        return; /* one frame per trace */
    t->began = 1;
    t->clock_hz = p->cfg.clock_hz ? p->cfg.clock_hz : 1;
    t->width = p->cfg.width;
    t->height = p->cfg.height;
    t->digits = 0;
    t->scale = 1;
    while (t->digits < 9 && (trace_u128)1000000u * t->scale < t->clock_hz) {
        t->digits++;
        t->scale *= 10;
    }
    t->cycle = p->cycle;
    char pname[64];
    snprintf(pname, sizeof pname, "patchline rtl %dx%d", p->cfg.width, p->cfg.height);
    trace_meta(t, "process_name", 0, pname, 0);
    for (int u = 0; u < RTL_NUNITS; u++) {
        trace_meta(t, "thread_name", 1 + u, rtl_unit_names[u], 1 + u);
        trace_start_slice(t, p, u, p->cycle);
    }
    for (int f = 0; f < RTL_NFIFOS; f++) {
        t->occ[f].cur = p->fifo[f].count;
        t->occ[f].since = p->cycle;
        trace_occ_write(t, f, p->cycle);
    }
    for (int k = 0; k < MEM_NPORTS; k++) {
        t->bw[k].win_t = p->cycle;
        t->bw[k].win_bytes = trace_port_bytes(p, k);
        t->bw[k].written = -1.0;
    }
}

static void trace_step(void *ctx, const rtl_pipe_t *p, uint64_t cycles)
{
    trace_t *t = ctx;
    (void)cycles;
    if (!t->began || t->ended)
        return;
    uint64_t now = p->cycle;
    t->cycle = now;
    for (int u = 0; u < RTL_NUNITS; u++)
        if (rtl_unit_line(p, u) != t->slice[u].line) {
            trace_end_slice(t, p, u, now);
            trace_start_slice(t, p, u, now);
        }
    for (int f = 0; f < RTL_NFIFOS; f++) {
        if (p->fifo[f].count != t->occ[f].cur) {
            /* The old value held until now; give it its sample first. */
            trace_occ_poll(t, f, now, 0);
            t->occ[f].cur = p->fifo[f].count;
            t->occ[f].since = now;
        }
        trace_occ_poll(t, f, now + 1, 0);
    }
    for (int k = 0; k < MEM_NPORTS; k++)
        if (now - t->bw[k].win_t >= TRACE_INTERVAL)
            trace_bw_window(t, p, k, now);
}

static void trace_end(void *ctx, const rtl_pipe_t *p)
{
    trace_t *t = ctx;
    if (!t->began || t->ended)
        return;
    uint64_t now = p->cycle;
    t->cycle = now;
    for (int u = 0; u < RTL_NUNITS; u++)
        trace_end_slice(t, p, u, now);
    for (int f = 0; f < RTL_NFIFOS; f++)
        trace_occ_poll(t, f, now + 1, 1);
    for (int k = 0; k < MEM_NPORTS; k++) {
        if (now > t->bw[k].win_t)
            trace_bw_window(t, p, k, now);
        trace_counter(t, "mem", mem_port_names[k], now, "bytes_per_cycle", 0.0);
    }
    t->ended = 1;
}

int trace_open(trace_t **out, const char *path, pl_diag_t *d)
{
    *out = NULL;
    trace_t *t = calloc(1, sizeof *t);
    if (!t)
        return pl_diag_set(d, PL_ERR_NOMEM, path, 0, "out of memory for the trace");
    if (!(t->f = prof_file_open(path, "the trace", t->path, sizeof t->path, d))) {
        free(t);
        return PL_ERR_IO;
    }
    if (t->f != stdout) /* stdout may have been written already */
        setvbuf(t->f, NULL, _IOFBF, 1 << 16);
    t->clock_hz = 1;
    t->scale = 1;
    trace_printf(t, "{\"traceEvents\":[");
    t->obs = (rtl_observer_t){.begin = trace_begin, .step = trace_step, .end = trace_end, .ctx = t};
    *out = t;
    return PL_OK;
}

const rtl_observer_t *trace_observer(trace_t *t) { return &t->obs; }

int trace_close(trace_t *t, pl_diag_t *d)
{
    if (!t)
        return PL_OK;
    /* A frame that stopped early (an error) still gives a well-formed file:
     * the open slices end at the last cycle seen. */
    if (t->began && !t->ended) {
        for (int u = 0; u < RTL_NUNITS; u++) {
            trace_slice_t *s = &t->slice[u];
            trace_event_head(t, "X", 1 + u);
            trace_printf(t, ",\"name\":\"line %" PRId32 "\"", s->line);
            trace_time(t, "ts", s->start);
            trace_dur(t, s->start, t->cycle);
            trace_printf(t, ",\"args\":{\"line\":%" PRId32 ",\"cycles\":%" PRIu64 ",\"incomplete\":1}}", s->line,
                         t->cycle - s->start);
        }
    }
    trace_printf(t,
                 "\n],\"displayTimeUnit\":\"ns\",\"otherData\":{\"generator\":\"patchline " PL_VERSION
                 "\",\"engine\":\"rtl\",\"width\":%d,\"height\":%d,\"clock_hz\":%" PRIu64
                 ",\"cycles_total\":%" PRIu64 ",\"complete\":%s,\"time_unit\":\"us of modelled time\""
                 ",\"counter_interval_cycles\":%d,\"events\":%" PRIu64 "}}\n",
                 t->width, t->height, t->clock_hz, t->cycle, t->ended ? "true" : "false", TRACE_INTERVAL,
                 t->events);
    int e = prof_file_close(t->f, t->err);
    int rc = PL_OK;
    if (e)
        rc = pl_diag_set(d, PL_ERR_IO, t->path, 0, "cannot write: %s", strerror(e));
    free(t);
    return rc;
}
