/* cli.h - subcommands of the patchline CLI. Each returns the process exit code:
 * 0 success, 2 usage error, 1 any other failure. Messages go to stderr as
 * "patchline: FILE:LINE: what is wrong" where a file is involved. */
#ifndef PL_CLI_H
#define PL_CLI_H

#include "pl_error.h"

#define EXIT_USAGE 2

int cmd_render(int argc, char **argv);
/* patchline compare SCENE [options]: an engine against float or the ray-cast truth */
int cmd_compare(int argc, char **argv);
/* patchline plot per-line FILE.csv -o FILE.png (gnuplot) */
int cmd_plot(int argc, char **argv);
/* patchline sweep SCENE... --grid KEY=SPEC ... (compare over a grid; src/cli/sweep_cmd.c) */
int cmd_sweep(int argc, char **argv);
/* patchline stream SCENE --device DEV ...: stream lines to a display board (src/cli/stream_cmd.c) */
int cmd_stream(int argc, char **argv);
/* Before anything runs: a standard stream the caller closed (`>&-`) is
 * opened on /dev/null, stdout and stdin read-only, so that no file opened
 * later takes its number and a write to stdout fails instead of landing in
 * it. */
void cli_stdio_begin(void);
/* After the subcommand: flush and close stdout; a write to it that failed
 * (disk full, closed, a closed pipe) is reported and turns status 0 into 1.
 * Returns the exit status. */
int cli_stdio_end(int status);
/* Print a diag as "patchline: FILE:LINE: msg" (parts omitted when empty). */
void cli_report(const pl_diag_t *d);

#endif
