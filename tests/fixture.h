/* fixture.h - the scene, view, camera and projected scene the render tests
 * share, and one render of it. */
#ifndef PL_TESTS_FIXTURE_H
#define PL_TESTS_FIXTURE_H

#include <stddef.h>

#include "camera.h"
#include "compare.h"
#include "engine.h"
#include "fileio.h" /* pl_make_tmpdir, pl_make_tmpfile: the tests' temporary files */
#include "engine_rtl.h"
#include "scene.h"

typedef struct {
    scene_t scene;
    view_t view;
    camera_t cam;
    screen_scene_t ss;
} fixture_t;

/* The light most render tests use, in place of camera_default_view's. */
extern const vec3 fixture_light;

/* Built-in scene `scene` seen at w x h from camera_default_view, lit from
 * fixture_light, projected; asserts every step succeeds. */
void fixture_setup(fixture_t *fx, const char *scene, int w, int h);

/* As fixture_setup, with the light *light (NULL: camera_default_view's own)
 * and, when over is not NULL, over's eye and look-at point in place of the
 * default ones. */
void fixture_setup_ex(fixture_t *fx, const char *scene, int w, int h, const vec3 *light, const view_t *over);

void fixture_teardown(fixture_t *fx);

/* FIXTURE_TEST(test_x, "teapot", w, h) { ... } defines the cmocka test
 * test_x: its body sees fx, a fixture_t * set up as fixture_setup(fx,
 * "teapot", w, h) sets it up before the body, and torn down after it. */
#define FIXTURE_TEST(name, scene, w, h)                                                                             \
    static void name##_body(fixture_t *fx);                                                                         \
    static void name(void **state)                                                                                  \
    {                                                                                                               \
        (void)state;                                                                                                \
        fixture_t fx_;                                                                                              \
        fixture_setup(&fx_, (scene), (w), (h));                                                                     \
        name##_body(&fx_);                                                                                          \
        fixture_teardown(&fx_);                                                                                     \
    }                                                                                                               \
    static void name##_body(fixture_t *fx)

/* compare_run with o on the built-in scene seen as fixture_setup_ex sees it
 * (fixture_light; over's eye and look-at when over is not NULL), into r and
 * the heat map heat (NULL: none); asserts it succeeds. */
void fixture_compare(const char *scene, int w, int h, const view_t *over, const compare_opts_t *o,
                     compare_result_t *r, const char *heat);

/* The cmocka group set-up and tear-down of a test whose files live in a
 * private temporary directory: fixture_tmp_setup makes $TMPDIR/pl-test-XXXXXX
 * (pl_make_tmpdir) into fixture_tmp; fixture_tmp_teardown removes it with
 * everything in it. */
extern char fixture_tmp[256];
int fixture_tmp_setup(void **state);
int fixture_tmp_teardown(void **state);

/* Skips the test when /dev/full, which accepts an open and fails every
 * write, cannot be opened for writing. */
void fixture_need_dev_full(void);

/* FIXTURE_CLI_GROUP(fx, "teapot", w, h) defines the cmocka group set-up and
 * tear-down group_setup and group_teardown of a test whose cases share the
 * fixture fx, set up once as fixture_setup(&fx, "teapot", w, h) sets it up,
 * and run the CLI (runcli_setup, runcli_teardown: the file includes
 * runcli.h). */
#define FIXTURE_CLI_GROUP(fx, scene, w, h)                                                                          \
    static int group_setup(void **state)                                                                            \
    {                                                                                                               \
        fixture_setup(&(fx), (scene), (w), (h));                                                                    \
        return runcli_setup(state);                                                                                 \
    }                                                                                                               \
    static int group_teardown(void **state)                                                                         \
    {                                                                                                               \
        fixture_teardown(&(fx));                                                                                    \
        return runcli_teardown(state);                                                                              \
    }

/* A render_opts_t.progress callback (ctx: a fixture_progress_t) that asserts
 * each call advances: done grows and stays <= total. */
typedef struct {
    int calls, last; /* calls so far, the last done */
} fixture_progress_t;
void fixture_on_progress(void *ctx, int done, int total);

/* render_opts_default's options with hw (NULL: engine rtl's defaults; when
 * given, its flatness is also flat_tol, as the CLI does), tick_each_cycle
 * and the observers o0, o1 (either may be NULL). Engine rtl's options
 * (rtl_opts_t at o->ext) live in a ring of FIXTURE_RING slots here: o stays
 * good for the next FIXTURE_RING - 1 calls. */
#define FIXTURE_RING 16
void fixture_opts(render_opts_t *o, const rtl_config_t *hw, int tick_each_cycle, const rtl_observer_t *o0,
                  const rtl_observer_t *o1);

/* st zeroed, with storage for engine rtl's counters (rtl_stats_t at st->ext)
 * from a ring of FIXTURE_RING slots, as fixture_opts keeps the options. */
void fixture_stats(engine_stats_t *st);
/* st's rtl counters; fails the test when engine rtl did not fill them. */
const rtl_stats_t *fixture_rtl(const engine_stats_t *st);

/* Renders fx with eng and options o into fb, allocated here at the view's
 * size, with st zeroed first (and for engine rtl, fixture_stats). Returns the engine's status and prints its
 * message when that is not PL_OK. */
int fixture_render_opts(const fixture_t *fx, const engine_t *eng, const render_opts_t *o, framebuffer_t *fb,
                        engine_stats_t *st);

/* As fixture_render_opts, with the engine's message in *d (zeroed first) and
 * nothing printed: for a render that is to fail. */
int fixture_render_diag(const fixture_t *fx, const engine_t *eng, const render_opts_t *o, framebuffer_t *fb,
                        engine_stats_t *st, pl_diag_t *d);

/* fixture_opts, then fixture_render_opts, asserting the render succeeds. */
void fixture_render(const fixture_t *fx, const engine_t *eng, const rtl_config_t *hw, int tick_each_cycle,
                    const rtl_observer_t *o0, const rtl_observer_t *o1, framebuffer_t *fb, engine_stats_t *st);

#endif
