/* cli_common.c - the options, messages and camera shared by the subcommands
 * (see cli_common.h), and cli_report. */
#include "cli_common.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli.h"
#include "cli_vis.h"
#include "engine_rtl.h"
#include "parse_opt.h"

void cli_report(const pl_diag_t *d)
{
    if (d->file[0] && d->line > 0)
        fprintf(stderr, "patchline: %s:%d: %s\n", d->file, d->line, d->msg);
    else if (d->file[0])
        fprintf(stderr, "patchline: %s: %s\n", d->file, d->msg);
    else
        fprintf(stderr, "patchline: %s\n", d->msg);
}

void cli_stdio_begin(void)
{
    /* stdout gets a read-only /dev/null: every write to it fails (EBADF) and is reported. */
    static const int mode[3] = {O_RDONLY, O_RDONLY, O_WRONLY};
    for (int fd = 0; fd < 3; fd++)
        if (fcntl(fd, F_GETFD) < 0 && errno == EBADF) {
            int nfd = open("/dev/null", mode[fd]);
            if (nfd >= 0 && nfd != fd) {
                dup2(nfd, fd);
                close(nfd);
            }
        }
}

int cli_stdio_end(int status)
{
    errno = 0;
    int bad = fflush(stdout) != 0 || ferror(stdout);
    int e = errno;
    errno = 0;
    if (fclose(stdout) != 0 && !bad) {
        bad = 1;
        e = errno;
    }
    if (bad && status == 0) {
        fprintf(stderr, "patchline: cannot write to standard output: %s\n", strerror(e ? e : EIO));
        return 1;
    }
    return status; /* a failure already reported stands */
}

/* The option table of every subcommand: each entry's group, getopt_long
 * entry and help line(s). */
static const struct {
    unsigned group;
    struct option opt;
    const char *help;
} cli_table[] = {
    {CLI_G_SIZE, {"size", required_argument, NULL, CLI_OPT_SIZE},
     "      --size WxH          image size in pixels, 1..16384 per side (default 512x512)\n"},
    {CLI_G_CAMERA, {"eye", required_argument, NULL, CLI_OPT_EYE}, "      --eye X,Y,Z         eye position, world space\n"},
    {CLI_G_CAMERA, {"look-at", required_argument, NULL, CLI_OPT_LOOK}, "      --look-at X,Y,Z     point looked at\n"},
    {CLI_G_CAMERA, {"up", required_argument, NULL, CLI_OPT_UP},
     "      --up X,Y,Z          up direction (must not be parallel to the view)\n"},
    {CLI_G_CAMERA, {"fov", required_argument, NULL, CLI_OPT_FOV}, "      --fov DEG           vertical field of view, in (0, 180)\n"},
    {CLI_G_CAMERA, {"light", required_argument, NULL, CLI_OPT_LIGHT},
     "      --light X,Y,Z       direction towards the light, world space\n"},
    {CLI_G_HW, {"tolerance", required_argument, NULL, CLI_OPT_TOL},
     "      --tolerance PX      flatness tolerance in pixels, [1/64, 64] (default 0.5; for\n"
     "                          engine rtl it also sets su.flatness_px)\n"},
    {CLI_G_HW, {"hw", required_argument, NULL, CLI_OPT_HW},
     "      --hw FILE.ini       hardware description for engine rtl (see render --print-hw)\n"},
    {CLI_G_HW, {"hw-set", required_argument, NULL, CLI_OPT_HW_SET},
     "      --hw-set KEY=VALUE  set one hardware key, after --hw (repeatable)\n"},
    {CLI_G_HW, {"projection", required_argument, NULL, CLI_OPT_PROJ},
     "      --projection M      exact (default): subdivide homogeneous screen points, the true\n"
     "                          perspective image; affine: the paper's projected control points\n"
     "                          (engines rtl and float; rtl: su.projection)\n"},
    {CLI_G_SHADE, {"shading", required_argument, NULL, CLI_OPT_SHADING},
     "      --shading MODEL     gouraud (default), phong or blinn (every engine; in rtl the\n"
     "                          shader variants of ZB); see docs/shading.md\n"},
    {CLI_G_SHADE, {"reflectance", required_argument, NULL, CLI_OPT_REFL},
     "      --reflectance S     diffuse reflectance s, in [0, 1] (default 1)\n"},
    {CLI_G_SHADE, {"gloss", required_argument, NULL, CLI_OPT_GLOSS},
     "      --gloss G           glossiness g of phong and blinn, in [0, 1] (default 0.5)\n"},
    {CLI_G_SHADE, {"exponent", required_argument, NULL, CLI_OPT_EXPONENT},
     "      --exponent N        highlight exponent n of phong and blinn, in [1, 1000] (default 40)\n"},
    {CLI_G_FRAME, {"cull-backfaces", no_argument, NULL, CLI_OPT_CULL},
     "      --cull-backfaces    drop back-facing pieces (rtl: su.cull_backfaces=1; float,\n"
     "                          combined)\n"},
    {CLI_G_FRAME, {"aa", required_argument, NULL, CLI_OPT_AA},
     "      --aa N              anti-aliasing: N x N samples per pixel as N sub-scan-lines per\n"
     "                          row, N = 1 (off, default), 2, 4, 8 or 16 (engines float and rtl;\n"
     "                          rtl: zb.aa_samples); see docs/antialiasing.md\n"},
    {CLI_G_FRAME, {"visibility", required_argument, NULL, CLI_OPT_VIS},
     "      --visibility MODE   zbuffer (default), x-before-z or z-before-x (paper 2.1.1-2.1.2;\n"
     "                          engines float and rtl); see docs/visibility.md\n"},
    {CLI_G_FRAME, {"alpha", required_argument, NULL, CLI_OPT_ALPHA},
     "      --alpha A           scene-wide opacity in (0, 1] (default 1); below 1 needs\n"
     "                          --visibility z-before-x\n"},
    {CLI_G_QUIET, {"quiet", no_argument, NULL, 'q'}, "  -q, --quiet             print nothing but errors and warnings\n"},
    {CLI_G_HELP, {"help", no_argument, NULL, 'h'}, "  -h, --help              this help\n"},
};
#define CLI_TABLE_N (sizeof cli_table / sizeof cli_table[0])

struct option *cli_longopts(unsigned groups, const struct option *own, struct option *out, size_t cap)
{
    size_t n = 0;
    for (size_t k = 0; k < CLI_TABLE_N && n + 1 < cap; k++)
        if (cli_table[k].group & groups)
            out[n++] = cli_table[k].opt;
    for (; own && own->name && n + 1 < cap; own++)
        out[n++] = *own;
    out[n] = (struct option){NULL, 0, NULL, 0};
    return out;
}

void cli_groups_help(FILE *f, unsigned groups)
{
    for (size_t k = 0; k < CLI_TABLE_N; k++)
        if (cli_table[k].group & groups)
            fputs(cli_table[k].help, f);
}

void cli_frame_init(cli_frame_opts_t *fo)
{
    render_opts_t ro;
    render_opts_default(&ro);
    memset(fo, 0, sizeof *fo);
    fo->shade = render_opts_shade_params(&ro);
    fo->visibility = ro.visibility;
    fo->alpha = ro.alpha;
}

void cli_frame_apply(const cli_frame_opts_t *fo, render_opts_t *ro)
{
    ro->shading = fo->shade.model;
    ro->reflectance = fo->shade.s;
    ro->gloss = fo->shade.g;
    ro->exponent = fo->shade.n;
    ro->visibility = fo->visibility;
    ro->alpha = fo->alpha;
}

void cli_opts_init(cli_view_opts_t *vo, cli_hw_opts_t *ho)
{
    *vo = (cli_view_opts_t){.w = 512, .h = 512};
    ho->file = NULL;
    ho->n_set = 0;
    ho->have_tol = 0;
    ho->tol = 0.5;
    ho->projection = -1;
}

int cli_usage_error(const char *cmd, const char *what, const char *arg)
{
    fprintf(stderr, "patchline %s: %s%s%s%s\nTry 'patchline %s --help'.\n", cmd, what, arg[0] ? " '" : "", arg,
            arg[0] ? "'" : "", cmd);
    return EXIT_USAGE;
}

int cli_value_error(const char *cmd, int rc, const char *opt, const char *arg, const char *range)
{
    if (rc == PL_ERR_USAGE) {
        fprintf(stderr, "patchline %s: invalid value '%s' for %s\nTry 'patchline %s --help'.\n", cmd, arg, opt, cmd);
        return EXIT_USAGE;
    }
    fprintf(stderr, "patchline: %s %s: out of range (%s)\n", opt, arg, range);
    return 1;
}

/* --eye, --look-at, --up, --light: a finite X,Y,Z. */
static int cli_vec3_option(const char *cmd, const char *opt, const char *arg, vec3 *out, int *have)
{
    int rc = parse_vec3(arg, out);
    if (rc)
        return cli_value_error(cmd, rc, opt, arg, "finite X,Y,Z");
    *have = 1;
    return 0;
}

int cli_size_option(const char *cmd, const char *arg, int *w, int *h)
{
    int rc = parse_size(arg, VIEW_MAX_SIZE, w, h);
    return rc ? cli_value_error(cmd, rc, "--size", arg, "WxH, 1..16384 per side") : 0;
}

/* --reflectance, --gloss, --exponent: a finite value in [lo, hi]. */
static int cli_unit_option(const char *cmd, const char *opt, const char *arg, double lo, double hi,
                           const char *range, double *out)
{
    double v;
    int rc = parse_double(arg, &v);
    if (rc || !(v >= lo && v <= hi))
        return cli_value_error(cmd, rc ? rc : PL_ERR_RANGE, opt, arg, range);
    *out = v;
    return 0;
}

/* --aa N (docs/antialiasing.md): N in {1, 2, 4, 8, 16}. */
static int cli_aa_option(const char *cmd, const char *arg, int *n)
{
    long v;
    int rc = parse_long(arg, 1, 16, &v);
    if (rc || (v & (v - 1)) != 0)
        return cli_value_error(cmd, rc ? rc : PL_ERR_RANGE, "--aa", arg, "1 (off), 2, 4, 8 or 16");
    *n = (int)v;
    return 0;
}

/* The shading and frame options (fo not NULL). */
static int cli_frame_option(const char *cmd, int c, const char *arg, cli_frame_opts_t *fo)
{
    int rc = 0;
    switch (c) {
    case CLI_OPT_SHADING:
        if (shade_model_parse(arg, &fo->shade.model))
            return cli_usage_error(cmd, "unknown shading model (gouraud, phong or blinn):", arg);
        break;
    case CLI_OPT_REFL: rc = cli_unit_option(cmd, "--reflectance", arg, 0.0, 1.0, "in [0, 1]", &fo->shade.s); break;
    case CLI_OPT_GLOSS: rc = cli_unit_option(cmd, "--gloss", arg, 0.0, 1.0, "in [0, 1]", &fo->shade.g); break;
    case CLI_OPT_EXPONENT:
        rc = cli_unit_option(cmd, "--exponent", arg, 1.0, 1000.0, "in [1, 1000]", &fo->shade.n);
        break;
    case CLI_OPT_CULL: fo->cull = 1; return 0;
    case CLI_OPT_AA: return cli_aa_option(cmd, arg, &fo->aa);
    case CLI_OPT_VIS:
        if (vis_mode_parse(arg, &fo->visibility))
            return cli_usage_error(cmd, "unknown visibility mode (zbuffer, x-before-z or z-before-x):", arg);
        return 0;
    default: { /* CLI_OPT_ALPHA */
        double a;
        rc = parse_double(arg, &a);
        if (rc || !(a > 0.0 && a <= 1.0))
            return cli_value_error(cmd, rc ? rc : PL_ERR_RANGE, "--alpha", arg, "opacity in (0, 1]");
        fo->alpha = a;
        return 0;
    }
    }
    if (rc == 0)
        fo->shade_set = 1;
    return rc;
}

int cli_group_option(const char *cmd, int c, char **argv, cli_view_opts_t *vo, cli_hw_opts_t *ho,
                     cli_frame_opts_t *fo)
{
    const char *arg = optarg;
    int rc;
    if (fo && c >= CLI_OPT_SHADING && c <= CLI_OPT_ALPHA)
        return cli_frame_option(cmd, c, arg, fo);
    switch (c) {
    case CLI_OPT_SIZE: return cli_size_option(cmd, arg, &vo->w, &vo->h);
    case CLI_OPT_EYE: return cli_vec3_option(cmd, "--eye", arg, &vo->eye, &vo->have_eye);
    case CLI_OPT_LOOK: return cli_vec3_option(cmd, "--look-at", arg, &vo->look, &vo->have_look);
    case CLI_OPT_UP: return cli_vec3_option(cmd, "--up", arg, &vo->up, &vo->have_up);
    case CLI_OPT_LIGHT: return cli_vec3_option(cmd, "--light", arg, &vo->light, &vo->have_light);
    case CLI_OPT_FOV:
        if ((rc = parse_double(arg, &vo->fov)) || vo->fov <= 0.0 || vo->fov >= 180.0)
            return cli_value_error(cmd, rc ? rc : PL_ERR_RANGE, "--fov", arg, "degrees in (0, 180)");
        vo->have_fov = 1;
        return 0;
    case CLI_OPT_TOL:
        if ((rc = parse_double(arg, &ho->tol)) || !(ho->tol >= PL_TOL_MIN_PX) || ho->tol > 64.0)
            return cli_value_error(cmd, rc ? rc : PL_ERR_RANGE, "--tolerance", arg, "pixels in [1/64, 64]");
        ho->have_tol = 1;
        return 0;
    case CLI_OPT_PROJ:
        if (strcmp(arg, "exact") == 0)
            ho->projection = RTL_PROJ_EXACT;
        else if (strcmp(arg, "affine") == 0)
            ho->projection = RTL_PROJ_AFFINE;
        else
            return cli_usage_error(cmd, "--projection must be exact or affine, not", arg);
        return 0;
    case CLI_OPT_HW: ho->file = arg; return 0;
    case CLI_OPT_HW_SET:
        if (ho->n_set == CLI_MAX_HW_SET)
            return cli_usage_error(cmd, "too many --hw-set options, at most 256:", arg);
        ho->set[ho->n_set++] = arg;
        return 0;
    case ':': return cli_usage_error(cmd, "option needs a value:", argv[optind - 1]);
    default: return cli_usage_error(cmd, "unknown option", argv[optind - 1]);
    }
}

int cli_hw_build(const cli_hw_opts_t *ho, const cli_frame_opts_t *fo, rtl_config_t *hw)
{
    pl_diag_t d = {0};
    int rc;
    rtl_config_default(hw);
    if (ho->file && hwcfg_load_file(hw, ho->file, &d)) {
        cli_report(&d);
        return 1;
    }
    if (ho->n_set && (rc = hwcfg_set_list(hw, ho->n_set, ho->set, &d))) {
        cli_report(&d);
        /* On the command line an unknown key or a value that does not parse is a usage error. */
        return rc == PL_ERR_USAGE || rc == PL_ERR_PARSE ? EXIT_USAGE : 1;
    }
    if (ho->have_tol)
        hw->su_flatness_px = ho->tol;
    if (ho->projection >= 0)
        hw->su_projection = (rtl_projection_t)ho->projection;
    if (fo && fo->cull)
        hw->su_cull_backfaces = 1; /* --cull-backfaces is su.cull_backfaces = 1 */
    if (fo && fo->aa)
        hw->zb_aa_samples = fo->aa; /* --aa N is zb.aa_samples = N */
    if (hwcfg_check(hw, &d)) {
        cli_report(&d);
        return 1;
    }
    return 0;
}

int cli_camera(const scene_t *scene, const cli_view_opts_t *vo, camera_t *cam, pl_diag_t *d)
{
    view_t v = {0};
    v.width = vo->w;
    v.height = vo->h;
    camera_default_view(scene, &v);
    if (vo->have_eye) v.eye = vo->eye;
    if (vo->have_look) v.look_at = vo->look;
    if (vo->have_up) v.up = vo->up;
    if (vo->have_fov) v.fov_deg = vo->fov;
    v.light = vo->have_light ? vo->light : v3(0, 0, 1);
    int rc = camera_init(cam, &v, d);
    if (rc == PL_OK && !vo->have_light) {
        /* Default light: from over the viewer's left shoulder. */
        v.light = v3_add(v3_add(v3_scale(cam->fwd, -1.0), v3_scale(cam->upv, 0.6)), v3_scale(cam->right, -0.5));
        rc = camera_init(cam, &v, d);
    }
    return rc;
}

int cli_scene_and_engine(const char *cmd, int argc, char **argv, const char *engine_name, const engine_t **eng)
{
    if (optind >= argc)
        return cli_usage_error(cmd, "missing SCENE", "");
    if (optind + 1 < argc)
        return cli_usage_error(cmd, "unexpected argument", argv[optind + 1]);
    if (!(*eng = engine_find(engine_name)))
        return cli_usage_error(cmd, "unknown engine", engine_name);
    return 0;
}

int cli_load_scene_camera(const char *scene_arg, const cli_view_opts_t *vo, scene_t *scene, camera_t *cam)
{
    pl_diag_t d = {0};
    if (scene_load(scene_arg, scene, &d)) {
        cli_report(&d);
        return 1;
    }
    if (cli_camera(scene, vo, cam, &d)) {
        cli_report(&d);
        scene_free(scene);
        return 1;
    }
    return 0;
}

/* 1 when a and b name one regular file: the same text, the same inode, or
 * (files not yet made) the same base name in the same directory; "-" is
 * standard output. */
static int cli_same_path(const char *a, const char *b)
{
    if (!strcmp(a, "-") || !strcmp(b, "-"))
        return !strcmp(a, b);
    struct stat sa, sb;
    /* A device or FIFO (/dev/null, /dev/stdout) may take several outputs. */
    if ((stat(a, &sa) == 0 && !S_ISREG(sa.st_mode)) || (stat(b, &sb) == 0 && !S_ISREG(sb.st_mode)))
        return 0;
    if (!strcmp(a, b))
        return 1;
    if (stat(a, &sa) == 0 && stat(b, &sb) == 0)
        return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
    const char *ba = strrchr(a, '/'), *bb = strrchr(b, '/');
    ba = ba ? ba + 1 : a;
    bb = bb ? bb + 1 : b;
    if (strcmp(ba, bb) != 0)
        return 0;
    char da[4096], db[4096];
    int la = (int)(ba - a), lb = (int)(bb - b);
    snprintf(da, sizeof da, "%.*s", la ? la : 1, la ? a : ".");
    snprintf(db, sizeof db, "%.*s", lb ? lb : 1, lb ? b : ".");
    return stat(da, &sa) == 0 && stat(db, &sb) == 0 && sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

int cli_check_outputs(const char *cmd, const char *input, int n, const char *const *opt, const char *const *path)
{
    for (int i = 0; i < n; i++) {
        if (!path[i])
            continue;
        if (input && strcmp(path[i], "-") != 0 && cli_same_path(path[i], input)) {
            char what[300];
            snprintf(what, sizeof what, "%s would overwrite the input", opt[i]);
            return cli_usage_error(cmd, what, path[i]);
        }
        for (int j = 0; j < i; j++)
            if (path[j] && cli_same_path(path[i], path[j])) {
                char what[300];
                snprintf(what, sizeof what, "%s and %s name one file:", opt[j], opt[i]);
                return cli_usage_error(cmd, what, path[i]);
            }
    }
    return 0;
}

int cli_check_caps(const char *cmd, const engine_t *eng, unsigned need)
{
    pl_diag_t d = {0};
    if (engine_check_caps(eng, need, &d) == PL_OK)
        return 0;
    return cli_usage_error(cmd, d.msg, "");
}

int cli_frame_check(int w, int h, int aa, double tol)
{
    pl_diag_t d = {0};
    if (engine_check_frame(w, h, aa, tol, &d)) {
        cli_report(&d);
        return 1;
    }
    return 0;
}

void cli_warn_pieces(const engine_t *eng, const engine_stats_t *st, int max_depth)
{
    /* raycast's capped leaves are exact (Newton on the true surface within
     * each); only the subdividing engines draw a capped piece approximately. */
    if (st->depth_capped && !(eng->caps & ENGINE_CAP_EXACT_LEAVES))
        fprintf(stderr,
                "patchline: warning: %llu pieces reached the subdivision depth limit (%d) and were drawn as they "
                "were; see depth_capped in the stats\n",
                (unsigned long long)st->depth_capped, max_depth);
    const rtl_stats_t *rs = rtl_stats_of(st);
    if (rs && rs->guard_dropped)
        fprintf(stderr, "patchline: warning: %llu pieces lay beyond the xy format's range and were dropped\n",
                (unsigned long long)rs->guard_dropped);
}

/* The largest extent of a patch's control net, and its largest |coordinate|. */
static void patch_extent(const patch_t *p, double *ext, double *mag)
{
    vec3 lo = p->p[0][0], hi = lo;
    double m = 0.0;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            vec3 q = p->p[i][j];
            lo = v3(fmin(lo.x, q.x), fmin(lo.y, q.y), fmin(lo.z, q.z));
            hi = v3(fmax(hi.x, q.x), fmax(hi.y, q.y), fmax(hi.z, q.z));
            m = fmax(m, fmax(fabs(q.x), fmax(fabs(q.y), fabs(q.z))));
        }
    *ext = fmax(hi.x - lo.x, fmax(hi.y - lo.y, hi.z - lo.z));
    *mag = m;
}

int cli_patch_degenerate(const patch_t *p)
{
    double ext, mag;
    patch_extent(p, &ext, &mag);
    /* Below 1e-150 the squares in the normals and the projection underflow. */
    return !(ext > 1e-12 * mag) || !(ext > 1e-150);
}

void cli_warn_empty(const char *cmd, const scene_t *scene, const screen_scene_t *ss, const camera_t *cam,
                    const engine_stats_t *st, uint64_t covered)
{
    if (covered)
        return;
    size_t degen = 0;
    for (size_t k = 0; k < scene->count; k++)
        degen += (size_t)cli_patch_degenerate(&scene->patches[k]);
    char why[320];
    if (scene->count && degen == scene->count) {
        snprintf(why, sizeof why,
                 "every patch (%zu) is degenerate: its 16 control points coincide, or its extent is too small "
                 "for double precision",
                 scene->count);
    } else if (cam->f > 1e9 * cam->v.height) {
        snprintf(why, sizeof why, "the field of view (--fov %g) is too narrow: one pixel spans %.3g radians",
                 cam->v.fov_deg, 1.0 / cam->f);
    } else if (!ss || ss->count == 0) {
        snprintf(why, sizeof why, "%s",
                 ss && ss->src && !ss->patches ? "no piece in view was drawn (the scene was streamed)"
                                               : "every patch lies behind the eye or the near plane (--eye, --look-at)");
    } else {
        double w = cam->v.width, h = cam->v.height, big = 0.0;
        size_t in_frame = 0;
        for (size_t k = 0; k < ss->count; k++) {
            double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
            for (int i = 0; i < 4; i++)
                for (int j = 0; j < 4; j++) {
                    vec3 q = ss->patches[k].s[i][j];
                    x0 = fmin(x0, q.x);
                    x1 = fmax(x1, q.x);
                    y0 = fmin(y0, q.y);
                    y1 = fmax(y1, q.y);
                }
            if (x1 < 0.0 || y1 < 0.0 || x0 > w || y0 > h)
                continue;
            in_frame++;
            big = fmax(big, fmax(x1 - x0, y1 - y0));
        }
        if (cam->f > 1e9 * h)
            snprintf(why, sizeof why, "the field of view (--fov %g) is too narrow: one pixel spans %.3g radians",
                     cam->v.fov_deg, 1.0 / cam->f);
        else if (!in_frame)
            snprintf(why, sizeof why, "no patch projects into the %gx%g frame (--eye, --look-at, --fov)", w, h);
        else if (big < 1.0)
            snprintf(why, sizeof why,
                     "every patch in the frame projects to less than a pixel (the largest %.3g px across): the "
                     "scene is too small for the view (--fov, --eye)",
                     big);
        else if (rtl_stats_of(st) && rtl_stats_of(st)->guard_dropped)
            snprintf(why, sizeof why, "the pieces in view lay beyond the xy format's range and were dropped");
        else if (st->backface_culled)
            snprintf(why, sizeof why, "every piece in view was culled as back-facing (--cull-backfaces)");
        else
            snprintf(why, sizeof why, "no piece in view covers a pixel centre (%zu of %zu patches degenerate)",
                     degen, scene->count);
    }
    fprintf(stderr, "patchline %s: warning: nothing was drawn: %s\n", cmd, why);
}
