/* cli_vis.h - the visibility modes' names and the --alpha check, for the
 * subcommands that take --visibility and --alpha (CLI_G_FRAME, docs/visibility.md). */
#ifndef PL_CLI_VIS_H
#define PL_CLI_VIS_H

#include "engine.h"

/* "zbuffer", "x-before-z", "z-before-x": 0 and *m set, or -1. */
int vis_mode_parse(const char *s, vis_mode_t *m);
const char *vis_mode_name(vis_mode_t m);

/* After all options: alpha below 1 needs z-before-x (which engines take the
 * options is ENGINE_CAP_VIS, cli_check_caps). Returns 0 or the exit code after
 * the message. */
int cli_vis_check(const char *cmd, const render_opts_t *ro);

#endif
