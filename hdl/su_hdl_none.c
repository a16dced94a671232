/* su_hdl_none.c - su_hdl.h in a build without Verilator: no models, and
 * every attach refuses with a message saying why. */
#include <stdio.h>

#include "pipeline.h"
#include "su_hdl.h"

const su_hdl_model_t su_hdl_models[1] = {{.name = NULL, .create = NULL}}; /* none: su_hdl_n_models is 0 */
const int su_hdl_n_models = 0;

int su_hdl_available(void) { return 0; }

const su_hdl_model_t *su_hdl_find(const rtl_config_t *cfg, char *msg, size_t cap)
{
    (void)cfg;
    if (msg && cap)
        snprintf(msg, cap, "this patchline was built without Verilator (install verilator and reconfigure: "
                           "scripts/setup.sh)");
    return NULL;
}

su_hdl_t *su_hdl_attach(su_t *s, const su_hdl_model_t *m, char *msg, size_t cap)
{
    (void)s;
    (void)m;
    return su_hdl_find(NULL, msg, cap) ? NULL : NULL;
}

void su_hdl_free(su_hdl_t *h) { (void)h; }
void su_hdl_tick(su_hdl_t *h) { (void)h; }

static void none_tick(void *ctx) { (void)ctx; }
static uint64_t none_quiet(const void *ctx)
{
    (void)ctx;
    return 0;
}
static void none_skip(void *ctx, uint64_t k)
{
    (void)ctx;
    (void)k;
}
const struct rtl_su_ops su_hdl_ops = {none_tick, none_quiet, none_skip};
