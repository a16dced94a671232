/* fixture.c - the render tests' shared scene fixture (see fixture.h). */
#include "fixture.h"
#include "runcli.h"
#include "synth.h"

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>
#include <unistd.h>

const vec3 fixture_light = {-0.5, -1.0, 1.0};

void fixture_setup(fixture_t *fx, const char *scene, int w, int h)
{
    fixture_setup_ex(fx, scene, w, h, &fixture_light, NULL);
}

void fixture_setup_ex(fixture_t *fx, const char *scene, int w, int h, const vec3 *light, const view_t *over)
{
    memset(fx, 0, sizeof *fx);
    if (strcmp(scene, "sphere") == 0) /* synth.h: not in scene_builtin's list */
        assert_int_equal(scene_sphere(&fx->scene), PL_OK);
    else
        assert_int_equal(scene_builtin(scene, &fx->scene), PL_OK);
    fx->view.width = w;
    fx->view.height = h;
    camera_default_view(&fx->scene, &fx->view);
    if (light)
        fx->view.light = *light;
    if (over) {
        fx->view.eye = over->eye;
        fx->view.look_at = over->look_at;
    }
    assert_int_equal(camera_init(&fx->cam, &fx->view, NULL), PL_OK);
    assert_int_equal(camera_project_scene(&fx->cam, &fx->scene, &fx->ss, NULL), PL_OK);
}

void fixture_compare(const char *scene, int w, int h, const view_t *over, const compare_opts_t *o,
                     compare_result_t *r, const char *heat)
{
    fixture_t fx;
    fixture_setup_ex(&fx, scene, w, h, &fixture_light, over);
    pl_diag_t d = {0};
    int rc = compare_run(&fx.scene, &fx.cam, o, r, heat, &d);
    if (rc)
        print_message("# compare_run: %s\n", d.msg);
    assert_int_equal(rc, PL_OK);
    fixture_teardown(&fx);
}

char fixture_tmp[256];

int fixture_tmp_setup(void **state)
{
    (void)state;
    return pl_make_tmpdir("pl-test", fixture_tmp, sizeof fixture_tmp);
}

int fixture_tmp_teardown(void **state)
{
    (void)state;
    return runcli_rmtree(fixture_tmp);
}

void fixture_on_progress(void *ctx, int done, int total)
{
    fixture_progress_t *p = ctx;
    assert_true(done > p->last && done <= total);
    p->calls++;
    p->last = done;
}

void fixture_teardown(fixture_t *fx)
{
    screen_scene_free(&fx->ss);
    scene_free(&fx->scene);
}

void fixture_opts(render_opts_t *o, const rtl_config_t *hw, int tick_each_cycle, const rtl_observer_t *o0,
                  const rtl_observer_t *o1)
{
    static rtl_opts_t ring[FIXTURE_RING];
    static unsigned next;
    rtl_opts_t *x = &ring[next++ % FIXTURE_RING];
    render_opts_default(o);
    rtl_opts_init(x, hw);
    o->ext = &x->ext;
    if (hw) {
        o->flat_tol = hw->su_flatness_px;
        o->projection = (render_proj_t)hw->su_projection; /* the twin subdivides the same points */
    }
    x->tick_each_cycle = tick_each_cycle;
    x->observers[0] = o0;
    x->observers[1] = o1;
}

void fixture_stats(engine_stats_t *st)
{
    static rtl_stats_t ring[FIXTURE_RING];
    static unsigned next;
    memset(st, 0, sizeof *st);
    rtl_stats_attach(st, &ring[next++ % FIXTURE_RING]);
}

const rtl_stats_t *fixture_rtl(const engine_stats_t *st)
{
    const rtl_stats_t *rs = rtl_stats_of(st);
    assert_non_null(rs);
    return rs;
}

int fixture_render_diag(const fixture_t *fx, const engine_t *eng, const render_opts_t *o, framebuffer_t *fb,
                        engine_stats_t *st, pl_diag_t *d)
{
    if (eng->caps & ENGINE_CAP_HW) /* engine rtl: room for its counters */
        fixture_stats(st);
    else
        memset(st, 0, sizeof *st);
    assert_int_equal(fb_alloc(fb, fx->view.width, fx->view.height), PL_OK);
    memset(d, 0, sizeof *d);
    return eng->render(&fx->ss, &fx->cam, o, fb, st, d);
}

int fixture_render_opts(const fixture_t *fx, const engine_t *eng, const render_opts_t *o, framebuffer_t *fb,
                        engine_stats_t *st)
{
    pl_diag_t d;
    int rc = fixture_render_diag(fx, eng, o, fb, st, &d);
    if (rc)
        print_message("# render failed: %s\n", d.msg);
    return rc;
}

void fixture_render(const fixture_t *fx, const engine_t *eng, const rtl_config_t *hw, int tick_each_cycle,
                    const rtl_observer_t *o0, const rtl_observer_t *o1, framebuffer_t *fb, engine_stats_t *st)
{
    render_opts_t o;
    fixture_opts(&o, hw, tick_each_cycle, o0, o1);
    assert_int_equal(fixture_render_opts(fx, eng, &o, fb, st), PL_OK);
}

void fixture_need_dev_full(void)
{
    if (access("/dev/full", W_OK) != 0)
        skip();
}
