/* cli_vis.h - --visibility and --alpha, shared by `patchline render` and
 * `patchline compare` (docs/visibility.md). */
#ifndef PL_CLI_VIS_H
#define PL_CLI_VIS_H

#include "engine.h"

#define CLI_VIS_HELP                                                                                           \
    "      --visibility MODE   zbuffer (default), x-before-z or z-before-x (paper 2.1.1-2.1.2;\n"           \
    "                          engines float and rtl); see docs/visibility.md\n"                             \
    "      --alpha A           scene-wide opacity in (0, 1] (default 1); below 1 needs\n"                    \
    "                          --visibility z-before-x\n"

/* "zbuffer", "x-before-z", "z-before-x": 0 and *m set, or -1. */
int vis_mode_parse(const char *s, vis_mode_t *m);
const char *vis_mode_name(vis_mode_t m);

/* --visibility ARG (is_alpha 0) or --alpha ARG (is_alpha 1) into ro. Returns
 * 0, or the exit code after the message (an unknown mode: usage error; an
 * alpha that is not a number: usage error; outside (0, 1]: exit 1). */
int cli_vis_option(const char *cmd, int is_alpha, const char *arg, render_opts_t *ro);

/* After all options: alpha below 1 needs z-before-x (which engines take the
 * options is ENGINE_CAP_VIS, cli_check_caps). Returns 0 or the exit code after
 * the message. */
int cli_vis_check(const char *cmd, const render_opts_t *ro);

#endif
