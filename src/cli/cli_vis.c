/* cli_vis.c - the visibility modes' names and the --alpha check (cli_vis.h). */
#include "cli_vis.h"

#include <string.h>

#include "cli_common.h"

static const char *const vis_names[] = {"zbuffer", "x-before-z", "z-before-x"};

int vis_mode_parse(const char *s, vis_mode_t *m)
{
    for (int k = 0; k < 3; k++)
        if (!strcmp(s, vis_names[k])) {
            *m = (vis_mode_t)k;
            return 0;
        }
    return -1;
}

const char *vis_mode_name(vis_mode_t m) { return (int)m >= 0 && (int)m < 3 ? vis_names[m] : "?"; }

int cli_vis_check(const char *cmd, const render_opts_t *ro)
{
    if (ro->alpha < 1.0 && ro->visibility != VIS_Z_BEFORE_X)
        return cli_usage_error(cmd, "--alpha below 1 needs --visibility z-before-x (painting far to near); got",
                               vis_mode_name(ro->visibility));
    return 0;
}
