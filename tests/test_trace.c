/* test_trace.c - the Chrome trace of engine rtl (src/prof/trace.c): render the
 * teapot with the trace observer, parse the file with json-c and check its
 * structure and that it agrees with the frame's counters: per unit, slices in
 * order that tile [0, frame end] and whose busy cycles sum to the unit's busy
 * counter; thread names for the five units; numeric counters; a bounded size;
 * the same slices whether quiet stretches are skipped or not. */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <json-c/json.h>
#include <sys/stat.h>
#include <unistd.h>

#include "pl_test.h"
#include "fixture.h"
#include "pipeline.h"
#include "trace.h"

#define MAX_SLICES 20000

/* Render name at w x h with engine rtl and a trace into path. */
static void render_traced(const char *name, int w, int h, int tick_each_cycle, const char *path, engine_stats_t *st)
{
    fixture_t fx;
    fixture_setup(&fx, name, w, h);
    trace_t *t = NULL;
    pl_diag_t d = {0};
    assert_int_equal(trace_open(&t, path, &d), PL_OK);
    framebuffer_t fb;
    fixture_render(&fx, &engine_rtl, NULL, tick_each_cycle, trace_observer(t), NULL, &fb, st);
    assert_int_equal(trace_close(t, &d), PL_OK);
    fb_free(&fb);
    fixture_teardown(&fx);
}

static json_object *get(json_object *o, const char *key)
{
    json_object *v = NULL;
    if (!json_object_object_get_ex(o, key, &v))
        return NULL;
    return v;
}

static int is_number(json_object *v)
{
    return v && (json_object_is_type(v, json_type_int) || json_object_is_type(v, json_type_double));
}

static int is_int(json_object *v) { return v && json_object_is_type(v, json_type_int); }

typedef struct slice {
    double ts, dur;
    int64_t line, busy, cycles;
} slice_t;

typedef struct parsed {
    slice_t *slices[RTL_NUNITS];
    int n[RTL_NUNITS];
    int named[RTL_NUNITS];
    int64_t counters;
} parsed_t;

static void parsed_free(parsed_t *p)
{
    for (int u = 0; u < RTL_NUNITS; u++)
        free(p->slices[u]);
    memset(p, 0, sizeof *p);
}

/* Parse and validate the structure of the trace at path against st. */
static void check_trace(const char *path, const engine_stats_t *st, parsed_t *out)
{
    memset(out, 0, sizeof *out);
    for (int u = 0; u < RTL_NUNITS; u++) {
        out->slices[u] = calloc(MAX_SLICES, sizeof(slice_t));
        assert_non_null(out->slices[u]);
    }
    json_object *root = json_object_from_file(path);
    if (!root)
        fail_msg("%s: not valid JSON: %s", path, json_util_get_last_err());
    assert_true(json_object_is_type(root, json_type_object));
    json_object *evs = get(root, "traceEvents");
    assert_non_null(evs);
    assert_true(json_object_is_type(evs, json_type_array));
    json_object *dtu = get(root, "displayTimeUnit");
    assert_non_null(dtu);
    assert_string_equal(json_object_get_string(dtu), "ns");
    json_object *other = get(root, "otherData");
    assert_non_null(other);
    assert_true(is_int(get(other, "cycles_total")));
    assert_int_equal(json_object_get_int64(get(other, "cycles_total")), (int64_t)fixture_rtl(st)->hw.cycles_total);

    const double hz = (double)fixture_rtl(st)->hw_cfg.clock_hz;
    const double frame_end = (double)fixture_rtl(st)->hw.cycles_total / hz * 1e6;
    const double eps = 1e-6 * fmax(1.0, frame_end); /* the values printed are exact decimals */
    size_t n = json_object_array_length(evs);
    assert_true(n > 0);
    for (size_t k = 0; k < n; k++) {
        json_object *e = json_object_array_get_idx(evs, k);
        assert_true(json_object_is_type(e, json_type_object));
        json_object *ph = get(e, "ph");
        assert_non_null(ph);
        assert_true(json_object_is_type(ph, json_type_string));
        const char *phs = json_object_get_string(ph);
        json_object *pid = get(e, "pid"), *tid = get(e, "tid"), *args = get(e, "args"), *name = get(e, "name");
        assert_true(is_int(pid));
        assert_true(is_int(tid));
        assert_int_equal(json_object_get_int(pid), 1);
        assert_non_null(name);
        assert_non_null(args);
        assert_true(json_object_is_type(args, json_type_object));
        int t = json_object_get_int(tid);
        if (!strcmp(phs, "M")) {
            if (!strcmp(json_object_get_string(name), "thread_name")) {
                assert_true(t >= 1 && t <= RTL_NUNITS);
                json_object *nm = get(args, "name");
                assert_non_null(nm);
                assert_string_equal(json_object_get_string(nm), rtl_unit_names[t - 1]);
                out->named[t - 1]++;
            }
            continue;
        }
        json_object *ts = get(e, "ts");
        assert_true(is_number(ts));
        double tsv = json_object_get_double(ts);
        assert_true(tsv >= 0.0);
        assert_true(tsv <= frame_end + eps);
        if (!strcmp(phs, "X")) {
            assert_true(t >= 1 && t <= RTL_NUNITS);
            json_object *dur = get(e, "dur");
            assert_true(is_number(dur));
            double dv = json_object_get_double(dur);
            assert_true(dv >= 0.0);
            assert_true(is_int(get(args, "line")));
            assert_true(is_int(get(args, "busy")));
            assert_true(is_int(get(args, "cycles")));
            int u = t - 1;
            assert_true(out->n[u] < MAX_SLICES);
            slice_t *s = &out->slices[u][out->n[u]++];
            s->ts = tsv;
            s->dur = dv;
            s->line = json_object_get_int64(get(args, "line"));
            s->busy = json_object_get_int64(get(args, "busy"));
            s->cycles = json_object_get_int64(get(args, "cycles"));
            char want[48];
            snprintf(want, sizeof want, "line %lld", (long long)s->line);
            assert_string_equal(json_object_get_string(name), want);
            assert_true(s->line >= 0 && s->line < fixture_rtl(st)->hw_cfg.height);
            assert_true(s->busy >= 0 && s->busy <= s->cycles);
            /* busy + stalls + idle = the slice's cycles */
            int64_t parts = 0;
            static const char *const keys[] = {"busy", "stall_in", "stall_out", "idle"};
            for (int q = 0; q < 4; q++) {
                assert_true(is_int(get(args, keys[q])));
                parts += json_object_get_int64(get(args, keys[q]));
            }
            assert_int_equal(parts, s->cycles);
            assert_true(fabs(dv - (double)s->cycles / hz * 1e6) <= 1.0 / hz * 1e6);
        } else if (!strcmp(phs, "C")) {
            out->counters++;
            assert_true(t == 0);
            int nargs = 0;
            json_object_object_foreach(args, key, val)
            {
                (void)key;
                assert_true(is_number(val));
                assert_true(json_object_get_double(val) >= 0.0);
                nargs++;
            }
            assert_true(nargs >= 1);
        } else {
            fail_msg("unexpected event phase '%s'", phs);
        }
    }
    json_object_put(root);

    for (int u = 0; u < RTL_NUNITS; u++) {
        assert_int_equal(out->named[u], 1);
        assert_true(out->n[u] >= 1);
        /* ordered, non-overlapping, covering [0, frame end] without gaps */
        double at = 0.0;
        int64_t busy = 0, cycles = 0;
        for (int k = 0; k < out->n[u]; k++) {
            const slice_t *s = &out->slices[u][k];
            if (fabs(s->ts - at) > eps)
                fail_msg("unit %s slice %d (line %lld) starts at %.9g us, previous ended at %.9g us",
                         rtl_unit_names[u], k, (long long)s->line, s->ts, at);
            at = s->ts + s->dur;
            busy += s->busy;
            cycles += s->cycles;
        }
        if (fabs(at - frame_end) > eps)
            fail_msg("unit %s: last slice ends at %.9g us, frame at %.9g us", rtl_unit_names[u], at, frame_end);
        assert_int_equal(cycles, (int64_t)fixture_rtl(st)->hw.cycles_total);
        assert_int_equal(busy, (int64_t)fixture_rtl(st)->hw.unit[u].busy);
    }
    assert_true(out->counters > 0);
}

/* The path of a trace file in fixture_tmp. */
enum { TRACE_PATH = 300 };

/* Built-in scene at size x size rendered by engine rtl (tick_each_cycle) with
 * its trace written to fixture_tmp/name, whose path goes to path; st filled;
 * the trace checked against st and parsed into p (check_trace). */
static void trace_checked(const char *scene, int size, int tick_each_cycle, const char *name, char path[TRACE_PATH],
                          engine_stats_t *st, parsed_t *p)
{
    snprintf(path, TRACE_PATH, "%s/%s", fixture_tmp, name);
    render_traced(scene, size, size, tick_each_cycle, path, st);
    check_trace(path, st, p);
}

static long file_size(const char *path)
{
    struct stat sb;
    assert_int_equal(stat(path, &sb), 0);
    return (long)sb.st_size;
}

static void test_trace_teapot_128(void **state)
{
    (void)state;
    char path[TRACE_PATH];
    engine_stats_t st;
    parsed_t p;
    trace_checked("teapot", 128, 0, "teapot128.json", path, &st, &p);
    /* SU moves through every line; its slices name each once, in order. */
    assert_int_equal(p.n[U_SU], 128);
    for (int k = 0; k < p.n[U_SU]; k++)
        assert_int_equal(p.slices[U_SU][k].line, k);
    parsed_free(&p);
    unlink(path);
}

/* The slices do not depend on whether quiet stretches are skipped. */
static void test_trace_skip_invariant(void **state)
{
    (void)state;
    char a[TRACE_PATH], b[TRACE_PATH];
    engine_stats_t sa, sb;
    parsed_t pa, pb;
    trace_checked("teacup", 64, 0, "cup_skip.json", a, &sa, &pa);
    trace_checked("teacup", 64, 1, "cup_tick.json", b, &sb, &pb);
    assert_int_equal(fixture_rtl(&sa)->hw.cycles_total, fixture_rtl(&sb)->hw.cycles_total);
    for (int u = 0; u < RTL_NUNITS; u++) {
        assert_int_equal(pa.n[u], pb.n[u]);
        for (int k = 0; k < pa.n[u]; k++) {
            assert_int_equal(pa.slices[u][k].line, pb.slices[u][k].line);
            assert_int_equal(pa.slices[u][k].busy, pb.slices[u][k].busy);
            assert_int_equal(pa.slices[u][k].cycles, pb.slices[u][k].cycles);
        }
    }
    parsed_free(&pa);
    parsed_free(&pb);
    unlink(a);
    unlink(b);
}

static void test_trace_teapot_512_size(void **state)
{
    (void)state;
    char path[TRACE_PATH];
    engine_stats_t st;
    parsed_t p;
    trace_checked("teapot", 512, 0, "teapot512.json", path, &st, &p);
    long size = file_size(path);
    print_message("# teapot 512x512: %llu cycles, trace %ld bytes\n", (unsigned long long)fixture_rtl(&st)->hw.cycles_total, size);
    assert_true(size < 8L * 1024 * 1024);
    parsed_free(&p);
    unlink(path);
}

static void test_trace_open_fails(void **state)
{
    (void)state;
    trace_t *t = (trace_t *)&t; /* must be reset */
    pl_diag_t d = {0};
    assert_int_equal(trace_open(&t, "/nonexistent-dir/x/trace.json", &d), PL_ERR_IO);
    assert_null(t);
    assert_string_equal(d.file, "/nonexistent-dir/x/trace.json");
    assert_non_null(strstr(d.msg, "cannot open"));
}

/* /dev/full accepts the open and fails the writes: trace_close reports it. */
static void test_trace_write_error(void **state)
{
    (void)state;
    fixture_need_dev_full();
    trace_t *t = NULL;
    pl_diag_t d = {0};
    assert_int_equal(trace_open(&t, "/dev/full", &d), PL_OK);
    engine_stats_t st;
    fixture_t fx;
    fixture_setup(&fx, "teacup", 32, 32);
    framebuffer_t fb;
    fixture_render(&fx, &engine_rtl, NULL, 0, trace_observer(t), NULL, &fb, &st);
    assert_int_equal(trace_close(t, &d), PL_ERR_IO);
    assert_non_null(strstr(d.msg, "cannot write"));
    fb_free(&fb);
    fixture_teardown(&fx);
}

PL_TEST_MAIN(fixture_tmp_setup, fixture_tmp_teardown, test_trace_teapot_128, test_trace_skip_invariant,
             test_trace_teapot_512_size, test_trace_open_fails, test_trace_write_error)
