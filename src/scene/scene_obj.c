/* scene_obj.c - Wavefront OBJ free-form surfaces, bicubic Bezier only.
 *
 * Accepted (Wavefront OBJ spec, Appendix B, free-form geometry):
 *   v x y z [w]         geometric vertex; w, if given, must be 1 (rational
 *                       surfaces are not supported)
 *   vt u [v [w]]        texture vertex, vn i j k  normal: counted so that
 *                       v/vt/vn references can be checked, otherwise unused
 *   cstype bezier       (cstype rat bezier and every other type rejected)
 *   deg 3 3
 *   step a [b]          only while cstype is bezier; ignored
 *   surf s0 s1 t0 t1 r1 .. r16
 *                       exactly 16 control-vertex references, each v, v/vt,
 *                       v/vt/vn or v//vn; negative = relative (-1 = the last
 *                       vertex defined so far); positive ones must refer to a
 *                       vertex already defined. s0 s1 t0 t1 must be 0 1 0 1.
 *   parm u 0 1, parm v 0 1   (body of a surf; only the single span 0 1)
 *   end                 closes the surf body
 *   g o s mtllib usemtl ignored, with their arguments
 *   # comment, blank lines; a trailing backslash continues a statement on the
 *   next line (a '#' ends the line's content first, so a backslash inside a
 *   comment does not continue).
 * Anything else (f, l, p, curv, curv2, trim, hole, scrv, sp, bmat, vp, con,
 * ctech, ...) is an error naming the line. Inside a surf body only parm and end
 * are allowed. Lines end in LF or CRLF; NUL and other control bytes (except tab)
 * are rejected anywhere; bytes >= 0x80 are allowed only in comments and in the
 * ignored statements' arguments.
 *
 * Control-vertex order: the spec lists surface control points with the u
 * direction varying fastest, so r1..r4 are the first row in u (v-index 0).
 * Reference k (0-based) goes to p[k % 4][k / 4]: the FIRST index of p (i) is
 * the u-index, as in scene.h, and the second (j) the v-index. A .bpt patch is
 * stored in file order p[k / 4][k % 4], so converting .bpt -> OBJ writes the
 * points j-major: for j in 0..3, for i in 0..3: p[i][j].
 *
 * Errors: PL_ERR_PARSE for malformed or unsupported statements, PL_ERR_RANGE
 * for well-formed values that are not allowed (degree, w, parm/surf ranges,
 * vertex indices, non-finite or too large numbers), PL_ERR_NOMEM for more than
 * 16*SCENE_MAX_PATCHES vertices or SCENE_MAX_PATCHES surfaces, or allocation
 * failure. Every error carries file and 1-based line.
 */
#include "scene.h"

#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Internal helpers defined in scene.c (see there). */
int scene_priv_number(const char *tok, size_t n, double *out, char *why, size_t whylen);
int scene_priv_push(scene_t *s, size_t *cap, const patch_t *p);
void scene_priv_set_name(scene_t *s, const char *fname);
void scene_priv_printable(char *dst, size_t dstlen, const char *src, size_t n);

#define OBJ_MAX_VERTS ((size_t)16 * SCENE_MAX_PATCHES)
#define OBJ_MAXTOK 32 /* tokens kept per statement; more are only counted */

typedef struct obj_tok {
    const char *p;
    size_t n;
    int line;
} obj_tok;

typedef struct obj_reader {
    const char *buf;
    size_t len, pos;
    int nlines;
    const char *fname;
    pl_diag_t *diag;
    obj_tok tok[OBJ_MAXTOK];
    int ntok; /* true count, may exceed OBJ_MAXTOK */
} obj_reader;

/* Read the next statement (a logical line with at least one token).
 * Returns 1, 0 at end of input, or a negative pl_err with the diag set. */
static int obj_next(obj_reader *r)
{
    r->ntok = 0;
    int cont = 0;
    while (r->pos < r->len) {
        size_t start = r->pos, end = start;
        while (end < r->len && r->buf[end] != '\n')
            end++;
        r->pos = end < r->len ? end + 1 : end;
        int line = ++r->nlines;
        size_t e = end;
        if (e > start && r->buf[e - 1] == '\r')
            e--;
        size_t content = e; /* end of the part before a comment */
        for (size_t i = start; i < e; i++) {
            unsigned char c = (unsigned char)r->buf[i];
            if (c == 0)
                return pl_diag_set(r->diag, PL_ERR_PARSE, r->fname, line,
                                   "NUL byte at column %zu (binary file?)", i - start + 1);
            if ((c < 0x20 && c != '\t') || c == 0x7f)
                return pl_diag_set(r->diag, PL_ERR_PARSE, r->fname, line,
                                   "invalid control byte 0x%02x at column %zu", c, i - start + 1);
            if (c == '#' && content == e)
                content = i;
        }
        while (content > start && (r->buf[content - 1] == ' ' || r->buf[content - 1] == '\t'))
            content--;
        cont = 0;
        if (content > start && r->buf[content - 1] == '\\') {
            cont = 1;
            content--;
        }
        size_t i = start;
        while (i < content) {
            char c = r->buf[i];
            if (c == ' ' || c == '\t') {
                i++;
                continue;
            }
            size_t t0 = i;
            while (i < content && r->buf[i] != ' ' && r->buf[i] != '\t')
                i++;
            if (r->ntok < OBJ_MAXTOK) {
                r->tok[r->ntok].p = r->buf + t0;
                r->tok[r->ntok].n = i - t0;
                r->tok[r->ntok].line = line;
            }
            if (r->ntok < INT_MAX)
                r->ntok++;
        }
        if (cont)
            continue;
        if (r->ntok > 0)
            return 1;
    }
    return r->ntok > 0 ? 1 : 0; /* a continued statement may end at EOF */
}

static int tok_is(const obj_tok *t, const char *s)
{
    size_t n = strlen(s);
    return t->n == n && memcmp(t->p, s, n) == 0;
}

/* Strict decimal integer p[0..n) with optional sign; magnitude capped so that
 * it cannot overflow (values beyond +-2^40 are reported as out of range). */
static int parse_int(const char *p, size_t n, long long *out)
{
    size_t i = 0;
    int neg = 0;
    if (i < n && (p[i] == '+' || p[i] == '-')) {
        neg = p[i] == '-';
        i++;
    }
    if (i == n)
        return -1;
    long long v = 0;
    for (; i < n; i++) {
        if (p[i] < '0' || p[i] > '9')
            return -1;
        if (v < (1LL << 40))
            v = v * 10 + (p[i] - '0');
    }
    *out = neg ? -v : v;
    return 0;
}

typedef struct obj_state {
    obj_reader r;
    scene_t *out;
    size_t pcap;
    vec3 *verts;
    size_t nv, vcap;
    size_t nvt, nvn;
    int cstype_bezier;   /* 1 after "cstype bezier" */
    int cstype_set;      /* any cstype seen */
    int deg_ok;          /* 1 after "deg 3 3" */
    int in_surf;         /* inside a surf ... end body */
    int surf_line;
    patch_t pending;
} obj_state;

#define ERR(code, line, ...) pl_diag_set(st->r.diag, (code), st->r.fname, (line), __VA_ARGS__)

static int num_tok(obj_state *st, const obj_tok *t, double *v, const char *what)
{
    char why[160];
    int rc = scene_priv_number(t->p, t->n, v, why, sizeof why);
    if (rc < 0)
        return ERR(rc, t->line, "%s in %s", why, what);
    return 0;
}

/* Resolve one component (v, vt or vn) of a reference against count defined. */
static int resolve_index(obj_state *st, const obj_tok *t, const char *p, size_t n, size_t count,
                         const char *kind, size_t *out)
{
    char shown[48];
    scene_priv_printable(shown, sizeof shown, t->p, t->n);
    long long k;
    if (parse_int(p, n, &k) < 0)
        return ERR(PL_ERR_PARSE, t->line, "bad control-vertex reference '%s' (expected v, v/vt, v/vt/vn or v//vn)",
                   shown);
    if (k == 0)
        return ERR(PL_ERR_RANGE, t->line, "%s index 0 in '%s' is invalid (indices start at 1)", kind, shown);
    long long idx = k > 0 ? k : (long long)count + k + 1;
    if (idx < 1 || idx > (long long)count) {
        /* The index as written: parse_int caps the magnitude of a long one. */
        char num[48];
        scene_priv_printable(num, sizeof num, p, n);
        return ERR(PL_ERR_RANGE, t->line, "%s index %s in '%s' out of range (%zu defined so far)", kind, num, shown,
                   count);
    }
    *out = (size_t)(idx - 1);
    return 0;
}

static int parse_ref(obj_state *st, const obj_tok *t, vec3 *pt)
{
    const char *p = t->p;
    size_t n = t->n;
    const char *s1 = memchr(p, '/', n);
    size_t vlen = s1 ? (size_t)(s1 - p) : n;
    size_t vi = 0, dummy = 0;
    int rc = resolve_index(st, t, p, vlen, st->nv, "vertex", &vi);
    if (rc < 0)
        return rc;
    if (s1) {
        const char *a = s1 + 1;
        size_t rest = n - vlen - 1;
        const char *s2 = memchr(a, '/', rest);
        size_t alen = s2 ? (size_t)(s2 - a) : rest;
        if (!s2 || alen > 0) { /* v/vt or v/vt/vn: vt required */
            rc = resolve_index(st, t, a, alen, st->nvt, "texture vertex", &dummy);
            if (rc < 0)
                return rc;
        }
        if (s2) {
            const char *b = s2 + 1;
            size_t blen = rest - alen - 1;
            if (memchr(b, '/', blen)) {
                char shown[48];
                scene_priv_printable(shown, sizeof shown, t->p, t->n);
                return ERR(PL_ERR_PARSE, t->line,
                           "bad control-vertex reference '%s' (expected v, v/vt, v/vt/vn or v//vn)", shown);
            }
            rc = resolve_index(st, t, b, blen, st->nvn, "normal", &dummy);
            if (rc < 0)
                return rc;
        }
    }
    *pt = st->verts[vi];
    return 0;
}

static int st_vertex(obj_state *st)
{
    obj_reader *r = &st->r;
    int line = r->tok[0].line;
    if (r->ntok != 4 && r->ntok != 5)
        return ERR(PL_ERR_PARSE, line, "'v' needs 3 coordinates and an optional weight (v x y z [w]), found %d",
                   r->ntok - 1);
    double c[4] = {0, 0, 0, 1};
    for (int a = 1; a < r->ntok; a++) {
        int rc = num_tok(st, &r->tok[a], &c[a - 1], "vertex");
        if (rc < 0)
            return rc;
    }
    if (r->ntok == 5 && c[3] != 1.0)
        return ERR(PL_ERR_RANGE, line, "rational surfaces not supported (vertex weight w = %g, must be 1)", c[3]);
    if (st->nv >= OBJ_MAX_VERTS)
        return ERR(PL_ERR_NOMEM, line, "more than %zu vertices", OBJ_MAX_VERTS);
    if (st->nv == st->vcap) {
        size_t ncap = st->vcap ? st->vcap * 2 : 64;
        if (ncap > OBJ_MAX_VERTS)
            ncap = OBJ_MAX_VERTS;
        vec3 *nvp = realloc(st->verts, ncap * sizeof *nvp);
        if (!nvp)
            return ERR(PL_ERR_NOMEM, line, "out of memory after %zu vertices", st->nv);
        st->verts = nvp;
        st->vcap = ncap;
    }
    st->verts[st->nv++] = v3(c[0], c[1], c[2]);
    return 0;
}

static int st_aux_vertex(obj_state *st, int min_args, int max_args, size_t *count, const char *what)
{
    obj_reader *r = &st->r;
    int line = r->tok[0].line;
    int na = r->ntok - 1;
    if (na < min_args || na > max_args) {
        if (min_args == max_args)
            return ERR(PL_ERR_PARSE, line, "'%s' needs %d numbers, found %d", what, min_args, na);
        return ERR(PL_ERR_PARSE, line, "'%s' needs %d to %d numbers, found %d", what, min_args, max_args, na);
    }
    for (int a = 1; a < r->ntok; a++) {
        double v;
        int rc = num_tok(st, &r->tok[a], &v, what);
        if (rc < 0)
            return rc;
    }
    if (*count >= OBJ_MAX_VERTS)
        return ERR(PL_ERR_NOMEM, line, "more than %zu '%s' statements", OBJ_MAX_VERTS, what);
    (*count)++;
    return 0;
}

static int st_cstype(obj_state *st)
{
    obj_reader *r = &st->r;
    int line = r->tok[0].line;
    char shown[48];
    st->cstype_set = 1;
    st->cstype_bezier = 0;
    if (r->ntok == 3 && tok_is(&r->tok[1], "rat")) {
        scene_priv_printable(shown, sizeof shown, r->tok[2].p, r->tok[2].n);
        return ERR(PL_ERR_PARSE, line, "rational surfaces not supported ('cstype rat %s'; use cstype bezier)", shown);
    }
    if (r->ntok != 2)
        return ERR(PL_ERR_PARSE, line, "'cstype' needs one type (cstype bezier), found %d arguments", r->ntok - 1);
    if (!tok_is(&r->tok[1], "bezier")) {
        scene_priv_printable(shown, sizeof shown, r->tok[1].p, r->tok[1].n);
        return ERR(PL_ERR_PARSE, line, "unsupported curve/surface type '%s' (only cstype bezier)", shown);
    }
    st->cstype_bezier = 1;
    return 0;
}

static int st_deg(obj_state *st)
{
    obj_reader *r = &st->r;
    int line = r->tok[0].line;
    long long du = 0, dv = 0;
    st->deg_ok = 0;
    if (r->ntok < 2 || r->ntok > 3 || parse_int(r->tok[1].p, r->tok[1].n, &du) < 0 ||
        (r->ntok == 3 && parse_int(r->tok[2].p, r->tok[2].n, &dv) < 0))
        return ERR(PL_ERR_PARSE, line, "'deg' needs integer degrees (deg 3 3)");
    if (r->ntok == 2)
        return ERR(PL_ERR_RANGE, line, "'deg %lld' has no v degree: surfaces need 'deg 3 3'", du);
    if (du != 3 || dv != 3)
        return ERR(PL_ERR_RANGE, line, "unsupported degree 'deg %lld %lld' (only bicubic 'deg 3 3')", du, dv);
    st->deg_ok = 1;
    return 0;
}

static int st_step(obj_state *st)
{
    obj_reader *r = &st->r;
    int line = r->tok[0].line;
    if (!st->cstype_bezier)
        return ERR(PL_ERR_PARSE, line, "'step' is only supported with cstype bezier (bmat bases are not supported)");
    if (r->ntok < 2 || r->ntok > 3)
        return ERR(PL_ERR_PARSE, line, "'step' needs 1 or 2 integers, found %d arguments", r->ntok - 1);
    for (int a = 1; a < r->ntok; a++) {
        long long v;
        if (parse_int(r->tok[a].p, r->tok[a].n, &v) < 0 || v < 1)
            return ERR(PL_ERR_PARSE, line, "'step' needs positive integers");
    }
    return 0;
}

static int st_surf(obj_state *st)
{
    obj_reader *r = &st->r;
    int line = r->tok[0].line;
    if (st->in_surf)
        return ERR(PL_ERR_PARSE, line, "'surf' inside the body of the surf at line %d (missing 'end')",
                   st->surf_line);
    if (!st->cstype_bezier)
        return ERR(PL_ERR_PARSE, line, "'surf' before 'cstype bezier'");
    if (!st->deg_ok)
        return ERR(PL_ERR_PARSE, line, "'surf' before 'deg 3 3'");
    if (r->ntok < 5)
        return ERR(PL_ERR_PARSE, line, "'surf' needs s0 s1 t0 t1 and 16 control vertices");
    int ncv = r->ntok - 5;
    if (ncv != 16)
        return ERR(PL_ERR_PARSE, line,
                   "'surf' needs exactly 16 control vertices for one bicubic Bezier patch, found %d", ncv);
    double rg[4];
    for (int a = 0; a < 4; a++) {
        int rc = num_tok(st, &r->tok[1 + a], &rg[a], "surf parameter range");
        if (rc < 0)
            return rc;
    }
    if (rg[0] != 0.0 || rg[1] != 1.0 || rg[2] != 0.0 || rg[3] != 1.0)
        return ERR(PL_ERR_RANGE, line, "surf parameter range %g %g %g %g not supported (only 0 1 0 1)", rg[0], rg[1],
                   rg[2], rg[3]);
    for (int k = 0; k < 16; k++) {
        vec3 pt;
        int rc = parse_ref(st, &r->tok[5 + k], &pt);
        if (rc < 0)
            return rc;
        st->pending.p[k % 4][k / 4] = pt; /* u varies fastest: i = k % 4 */
    }
    st->in_surf = 1;
    st->surf_line = line;
    return 0;
}

static int st_parm(obj_state *st)
{
    obj_reader *r = &st->r;
    int line = r->tok[0].line;
    if (!st->in_surf)
        return ERR(PL_ERR_PARSE, line, "'parm' outside a surf body");
    if (r->ntok < 2 || !(tok_is(&r->tok[1], "u") || tok_is(&r->tok[1], "v")))
        return ERR(PL_ERR_PARSE, line, "'parm' needs a direction u or v");
    char dir = r->tok[1].p[0];
    if (r->ntok != 4)
        return ERR(PL_ERR_RANGE, line, "only a single span 'parm %c 0 1' is supported, found %d values", dir,
                   r->ntok - 2);
    double a, b;
    int rc = num_tok(st, &r->tok[2], &a, "parm");
    if (rc < 0)
        return rc;
    rc = num_tok(st, &r->tok[3], &b, "parm");
    if (rc < 0)
        return rc;
    if (a != 0.0 || b != 1.0)
        return ERR(PL_ERR_RANGE, line, "only a single span 'parm %c 0 1' is supported, found %g %g", dir, a, b);
    return 0;
}

static int st_end(obj_state *st)
{
    obj_reader *r = &st->r;
    int line = r->tok[0].line;
    if (!st->in_surf)
        return ERR(PL_ERR_PARSE, line, "'end' without a surf");
    if (r->ntok != 1)
        return ERR(PL_ERR_PARSE, line, "'end' takes no arguments");
    int rc = scene_priv_push(st->out, &st->pcap, &st->pending);
    if (rc < 0)
        return ERR(rc, line, "more than %d surfaces or out of memory", SCENE_MAX_PATCHES);
    st->in_surf = 0;
    return 0;
}

/* Statements of the OBJ spec that we recognise but do not support. */
static const char *const obj_unsupported[] = {
    "vp", "p", "l", "f", "fo", "curv", "curv2", "trim", "hole", "scrv", "sp", "con", "bmat", "mg",
    "bevel", "c_interp", "d_interp", "lod", "shadow_obj", "trace_obj", "ctech", "stech", "call",
    "csh", "res", "bsp", "bzp", "cdc", "cdp", NULL,
};

static int statement(obj_state *st)
{
    obj_reader *r = &st->r;
    const obj_tok *k = &r->tok[0];
    int line = k->line;
    if (tok_is(k, "parm"))
        return st_parm(st);
    if (tok_is(k, "end"))
        return st_end(st);
    char shown[48];
    scene_priv_printable(shown, sizeof shown, k->p, k->n);
    if (st->in_surf)
        return ERR(PL_ERR_PARSE, line, "'%s' inside the body of the surf at line %d (expected parm or end)", shown,
                   st->surf_line);
    if (tok_is(k, "v"))
        return st_vertex(st);
    if (tok_is(k, "vt"))
        return st_aux_vertex(st, 1, 3, &st->nvt, "vt");
    if (tok_is(k, "vn"))
        return st_aux_vertex(st, 3, 3, &st->nvn, "vn");
    if (tok_is(k, "cstype"))
        return st_cstype(st);
    if (tok_is(k, "deg"))
        return st_deg(st);
    if (tok_is(k, "step"))
        return st_step(st);
    if (tok_is(k, "surf"))
        return st_surf(st);
    if (tok_is(k, "g") || tok_is(k, "o") || tok_is(k, "s") || tok_is(k, "mtllib") || tok_is(k, "usemtl"))
        return 0;
    for (int i = 0; obj_unsupported[i]; i++) {
        if (tok_is(k, obj_unsupported[i]))
            return ERR(PL_ERR_PARSE, line,
                       "unsupported statement '%s' (only bicubic Bezier surfaces: v, cstype bezier, deg 3 3, surf, "
                       "parm, end)",
                       shown);
    }
    return ERR(PL_ERR_PARSE, line, "unknown statement '%s'", shown);
}

int scene_parse_obj(const char *buf, size_t len, const char *fname, scene_t *out, pl_diag_t *diag)
{
    if (!out)
        return pl_diag_set(diag, PL_ERR_USAGE, fname, 0, "no output scene");
    memset(out, 0, sizeof *out);
    obj_state *st = calloc(1, sizeof *st);
    if (!st)
        return pl_diag_set(diag, PL_ERR_NOMEM, fname, 0, "out of memory");
    st->r.buf = buf;
    st->r.len = buf ? len : 0;
    st->r.fname = fname;
    st->r.diag = diag;
    st->out = out;
    int rc;
    for (;;) {
        rc = obj_next(&st->r);
        if (rc < 0)
            goto fail;
        if (rc == 0)
            break;
        rc = statement(st);
        if (rc < 0)
            goto fail;
    }
    if (st->in_surf) {
        rc = ERR(PL_ERR_PARSE, st->r.nlines + 1, "unexpected end of file: missing 'end' for the surf at line %d",
                 st->surf_line);
        goto fail;
    }
    if (out->count == 0) {
        rc = ERR(PL_ERR_PARSE, st->r.nlines + 1, "no bicubic Bezier surfaces ('surf') in the file");
        goto fail;
    }
    free(st->verts);
    free(st);
    out->z_up = 0; /* OBJ is y-up by convention */
    scene_priv_set_name(out, fname);
    return 0;

fail:
    free(st->verts);
    free(st);
    scene_free(out);
    return rc;
}
