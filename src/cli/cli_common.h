/* cli_common.h - what the subcommands share: the one option table they draw
 * from (groups: size, camera, hardware description, shading, frame, quiet,
 * help), its parsing and messages, the hardware description and the camera
 * built from the options, the capability check and the warnings after a frame. */
#ifndef PL_CLI_COMMON_H
#define PL_CLI_COMMON_H

#include <getopt.h>
#include <stdio.h>

#include "camera.h"
#include "engine.h"
#include "hwcfg.h"
#include "pl_error.h"
#include "scene.h"
#include "shading.h"
#include "vec3.h"

#define CLI_MAX_HW_SET 256
/* The reference of compare and sweep (--against): the ray-cast ground truth. */
#define CLI_AGAINST_DEFAULT "raycast"

/* The option groups a subcommand draws from, all in one table (cli_common.c:
 * name, value, group and help line); a command takes the groups it names,
 * then its own options numbered from CLI_OPT_OWN. */
enum {
    CLI_G_SIZE = 1u << 6,   /* --size */
    CLI_G_CAMERA = 1u << 0, /* --eye --look-at --up --fov --light */
    CLI_G_VIEW = CLI_G_SIZE | CLI_G_CAMERA,
    CLI_G_HW = 1u << 1,    /* --hw --hw-set --tolerance --projection */
    CLI_G_SHADE = 1u << 2, /* --shading --reflectance --gloss --exponent */
    CLI_G_FRAME = 1u << 3, /* --cull-backfaces --aa --visibility --alpha */
    CLI_G_QUIET = 1u << 4, /* -q, --quiet */
    CLI_G_HELP = 1u << 5,  /* -h, --help */
};
enum { CLI_OPT_SIZE = 256, CLI_OPT_EYE, CLI_OPT_LOOK, CLI_OPT_UP, CLI_OPT_FOV, CLI_OPT_LIGHT, CLI_OPT_TOL,
       CLI_OPT_HW, CLI_OPT_HW_SET, CLI_OPT_PROJ, CLI_OPT_SHADING, CLI_OPT_REFL, CLI_OPT_GLOSS, CLI_OPT_EXPONENT,
       CLI_OPT_CULL, CLI_OPT_AA, CLI_OPT_VIS, CLI_OPT_ALPHA, CLI_OPT_OWN };

/* A getopt_long table in out (room for cap entries): the groups' options, then
 * own's up to its {NULL} end, then the end. Returns out. */
#define CLI_MAX_LONGOPTS 64
struct option *cli_longopts(unsigned groups, const struct option *own, struct option *out, size_t cap);

/* The groups' help lines, in the table's order. */
void cli_groups_help(FILE *f, unsigned groups);

/* The camera options: each given one replaces that part of the default view. */
typedef struct cli_view_opts {
    int w, h;
    int have_eye, have_look, have_up, have_fov, have_light;
    vec3 eye, look, up, light;
    double fov;
} cli_view_opts_t;

/* The hardware description options, applied by cli_hw_build. */
typedef struct cli_hw_opts {
    const char *file;
    const char *set[CLI_MAX_HW_SET];
    int n_set;
    int have_tol;
    double tol;
    int projection; /* --projection: -1 not given, else an rtl_projection_t (su.projection) */
} cli_hw_opts_t;

/* The frame's look: shading model and material, and the CLI_G_FRAME options. */
typedef struct cli_frame_opts {
    shade_params_t shade;  /* --shading, --reflectance, --gloss, --exponent (render_opts_default's) */
    int shade_set;         /* one of them given */
    int cull;              /* --cull-backfaces: su.cull_backfaces = 1 */
    int aa;                /* --aa N: zb.aa_samples = N; 0 not given */
    vis_mode_t visibility; /* --visibility */
    double alpha;          /* --alpha */
} cli_frame_opts_t;

/* Defaults: 512x512, nothing overridden, tolerance 0.5. */
void cli_opts_init(cli_view_opts_t *vo, cli_hw_opts_t *ho);
/* Defaults: render_opts_default's look, nothing given. */
void cli_frame_init(cli_frame_opts_t *fo);
/* fo's look into ro (shading, material, visibility, alpha; cull and aa reach
 * it through the hardware description, cli_hw_build, and rtl_opts_apply). */
void cli_frame_apply(const cli_frame_opts_t *fo, render_opts_t *ro);

/* "patchline CMD: WHAT 'ARG'" (ARG empty: no quotes) and the --help hint on
 * stderr; returns EXIT_USAGE. */
int cli_usage_error(const char *cmd, const char *what, const char *arg);

/* A value option that failed with rc: bad syntax (PL_ERR_USAGE) is a usage
 * error of CMD (EXIT_USAGE); a value that parses but is out of range or not
 * finite is "patchline: OPT ARG: out of range (RANGE)", exit 1. */
int cli_value_error(const char *cmd, int rc, const char *opt, const char *arg, const char *range);

/* Handle getopt_long's result c when it is not one of the command's own
 * options: a group's option (its value in optarg) is taken into vo, ho or fo
 * (fo may be NULL for a command without CLI_G_SHADE and CLI_G_FRAME); a
 * missing value or an unknown option is a usage error of CMD. Returns 0 when
 * the option was taken, else the exit code after the message. */
int cli_group_option(const char *cmd, int c, char **argv, cli_view_opts_t *vo, cli_hw_opts_t *ho,
                     cli_frame_opts_t *fo);

/* --size WxH (1..16384 per side) into *w, *h: 0, or the exit code after
 * cli_value_error's message. */
int cli_size_option(const char *cmd, const char *arg, int *w, int *h);

/* The hardware description: defaults, then the file, then --hw-set, then
 * --tolerance and --projection, then (fo not NULL) --cull-backfaces and --aa;
 * checked as a whole. Returns 0, or the exit code after the message. */
int cli_hw_build(const cli_hw_opts_t *ho, const cli_frame_opts_t *fo, rtl_config_t *hw);

/* The camera: the scene's default view at vo's size, the options given
 * replacing the matching parts, and without --light the light from over the
 * viewer's left shoulder. Returns camera_init's result (message in d). */
int cli_camera(const scene_t *scene, const cli_view_opts_t *vo, camera_t *cam, pl_diag_t *d);

/* After the options: exactly one operand (SCENE) and a known engine, or a
 * usage error of CMD. Returns 0 with *eng set, or the exit code. */
int cli_scene_and_engine(const char *cmd, int argc, char **argv, const char *engine_name, const engine_t **eng);

/* Load scene_arg and build its camera (cli_camera); on failure reports it,
 * frees the scene and returns 1. */
int cli_load_scene_camera(const char *scene_arg, const cli_view_opts_t *vo, scene_t *scene, camera_t *cam);

/* Outputs named by options opt[k] (path[k] NULL when not given; "-" is
 * standard output): refuse two that name one file (the same text, inode, or
 * directory and base name), and one that is the input file (input may be
 * NULL or a built-in name). Returns 0, or EXIT_USAGE after the message. */
int cli_check_outputs(const char *cmd, const char *input, int n, const char *const *opt, const char *const *path);

/* engine_check_caps(eng, need): 0, or a usage error of CMD naming the option
 * and the engines that have it (EXIT_USAGE). */
int cli_check_caps(const char *cmd, const engine_t *eng, unsigned need);

/* engine_check_frame before anything is allocated; 0, or 1 after the message. */
int cli_frame_check(int w, int h, int aa, double tol);

/* The warnings after a frame: pieces drawn at the depth limit (not for
 * engine raycast, whose capped leaves are solved exactly) and pieces dropped
 * beyond the xy format. */
void cli_warn_pieces(const engine_t *eng, const engine_stats_t *st, int max_depth);

/* 1 when a patch cannot be drawn: its control points coincide, or its extent
 * is below what double precision resolves (1e-12 of its coordinates, or
 * 1e-150 absolute, where squares underflow). */
int cli_patch_degenerate(const patch_t *p);

/* When covered is 0: "patchline CMD: warning: nothing was drawn: WHY" on
 * stderr, WHY being degenerate patches, everything behind the eye, a
 * projection outside the frame or under a pixel, or back-face culling. */
void cli_warn_empty(const char *cmd, const scene_t *scene, const screen_scene_t *ss, const camera_t *cam,
                    const engine_stats_t *st, uint64_t covered);

#endif
