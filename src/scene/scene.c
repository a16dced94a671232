/* scene.c - .bpt parser, file loading, built-in tea set, bounds.
 *
 * .bpt format (strict):
 *   line 1:           the patch count N, a decimal integer in 1..SCENE_MAX_PATCHES
 *   per patch:        a degree line "3 3", then 16 lines "x y z" (4 rows of 4
 *                     points; row = u-index i, column = v-index j, see scene.h)
 *   after N patches:  nothing but blank lines.
 * Lines end in LF or CRLF. Blank (whitespace-only) lines are skipped anywhere.
 * Tokens are separated by spaces or tabs. Any other control byte, NUL, or a
 * byte >= 0x80 is rejected. Numbers: decimal only (strtod in the C locale, the
 * whole token consumed); hex floats, nan and inf are rejected, as is any
 * |value| > SCENE_MAX_COORD.
 *
 * Error classes (every one with file, 1-based line and message in the diag):
 *   PL_ERR_PARSE  malformed text (wrong token count, not a number, bad byte,
 *                 missing or trailing data)
 *   PL_ERR_RANGE  well-formed but outside what is allowed (count 0 or negative,
 *                 degree other than 3 3, non-finite or too large coordinate)
 *   PL_ERR_NOMEM  over a size limit (count > SCENE_MAX_PATCHES, file too big)
 *                 or allocation failure
 *   PL_ERR_IO     file cannot be opened or read (line 0)
 */
#include "scene.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "fileio.h"

#include "synth.h"

#include "synth.h"

/* ---- internal helpers, shared with scene_obj.c (declared there too; scene.h
 * is the public API and stays free of them) ---- */
int scene_priv_number(const char *tok, size_t n, double *out, char *why, size_t whylen);
int scene_priv_push(scene_t *s, size_t *cap, const patch_t *p);
void scene_priv_set_name(scene_t *s, const char *fname);
void scene_priv_printable(char *dst, size_t dstlen, const char *src, size_t n);

/* Internal interface of the generated src/scene/teaset_data.c (declared there too). */
int pl_teaset_model(const char *name, const double (**verts)[3], size_t *nverts,
                    const unsigned short (**patches)[16], size_t *npatches);

/* Copy up to n bytes of src for a message, replacing non-printable bytes by '?'
 * and truncating long tokens with "...". */
void scene_priv_printable(char *dst, size_t dstlen, const char *src, size_t n)
{
    if (dstlen == 0)
        return;
    size_t room = dstlen - 1, k = n;
    int cut = 0;
    if (k > room) {
        k = room > 3 ? room - 3 : 0;
        cut = 1;
    }
    for (size_t i = 0; i < k; i++) {
        unsigned char c = (unsigned char)src[i];
        dst[i] = (c >= 0x20 && c < 0x7f) ? (char)c : '?';
    }
    if (cut && room >= 3) {
        memcpy(dst + k, "...", 3);
        k += 3;
    }
    dst[k] = '\0';
}

/* Parse one decimal floating-point token tok[0..n). Returns 0, PL_ERR_PARSE
 * (not a decimal number) or PL_ERR_RANGE (non-finite or |v| > SCENE_MAX_COORD),
 * with a reason in why. */
int scene_priv_number(const char *tok, size_t n, double *out, char *why, size_t whylen)
{
    char tmp[80];
    char shown[40];
    scene_priv_printable(shown, sizeof shown, tok, n);
    if (n == 0) {
        snprintf(why, whylen, "empty number");
        return PL_ERR_PARSE;
    }
    if (n >= sizeof tmp) {
        snprintf(why, whylen, "number too long '%s'", shown);
        return PL_ERR_PARSE;
    }
    memcpy(tmp, tok, n);
    tmp[n] = '\0';
    /* Explicit rejections before strtod, which would accept them. */
    const char *q = tmp;
    if (*q == '+' || *q == '-')
        q++;
    if ((q[0] == 'n' || q[0] == 'N') && (q[1] == 'a' || q[1] == 'A')) {
        snprintf(why, whylen, "non-finite value '%s' not allowed (nan)", shown);
        return PL_ERR_RANGE;
    }
    if ((q[0] == 'i' || q[0] == 'I') && (q[1] == 'n' || q[1] == 'N')) {
        snprintf(why, whylen, "non-finite value '%s' not allowed (inf)", shown);
        return PL_ERR_RANGE;
    }
    if (q[0] == '0' && (q[1] == 'x' || q[1] == 'X')) {
        snprintf(why, whylen, "hexadecimal number '%s' not allowed", shown);
        return PL_ERR_PARSE;
    }
    for (size_t i = 0; i < n; i++) {
        char c = tmp[i];
        if (!((c >= '0' && c <= '9') || c == '.' || c == 'e' || c == 'E' || c == '+' || c == '-')) {
            snprintf(why, whylen, "not a number '%s'", shown);
            return PL_ERR_PARSE;
        }
    }
    char *end = NULL;
    errno = 0;
    double v = strtod(tmp, &end);
    if (end == tmp || *end != '\0') {
        snprintf(why, whylen, "not a number '%s'", shown);
        return PL_ERR_PARSE;
    }
    if (!isfinite(v) || (errno == ERANGE && fabs(v) > 1.0) || fabs(v) > SCENE_MAX_COORD) {
        snprintf(why, whylen, "value '%s' out of range (|value| <= %g)", shown, SCENE_MAX_COORD);
        return PL_ERR_RANGE;
    }
    /* Underflow (ERANGE with a tiny result) is accepted: the value is ~0. */
    *out = v;
    return 0;
}

/* Append one patch, growing by doubling; never beyond SCENE_MAX_PATCHES. */
int scene_priv_push(scene_t *s, size_t *cap, const patch_t *p)
{
    if (s->count >= SCENE_MAX_PATCHES)
        return PL_ERR_NOMEM;
    if (s->count == *cap) {
        size_t ncap = *cap ? *cap * 2 : 16;
        if (ncap > SCENE_MAX_PATCHES)
            ncap = SCENE_MAX_PATCHES;
        patch_t *np = realloc(s->patches, ncap * sizeof *np);
        if (!np)
            return PL_ERR_NOMEM;
        s->patches = np;
        *cap = ncap;
    }
    s->patches[s->count++] = *p;
    return 0;
}

/* scene->name = base name of fname (directory part removed, extension kept). */
void scene_priv_set_name(scene_t *s, const char *fname)
{
    const char *b = fname ? fname : "";
    const char *slash = strrchr(b, '/');
    if (slash)
        b = slash + 1;
    snprintf(s->name, sizeof s->name, "%s", b);
}

/* ---- line reader for .bpt ---- */

typedef struct bpt_reader {
    const char *buf;
    size_t len, pos;
    int line;      /* number of the line last returned */
    int nlines;    /* lines seen so far */
    const char *fname;
    pl_diag_t *diag;
} bpt_reader;

typedef struct bpt_tok {
    const char *p;
    size_t n;
} bpt_tok;

/* Next non-blank line, split into at most maxtok tokens (ntok = the true count).
 * Returns 1 with a line, 0 at end of input, or a negative pl_err (diag set). */
static int bpt_next(bpt_reader *r, bpt_tok *tok, int maxtok, int *ntok)
{
    while (r->pos < r->len) {
        size_t start = r->pos, end = start;
        while (end < r->len && r->buf[end] != '\n')
            end++;
        r->pos = end < r->len ? end + 1 : end;
        r->line = ++r->nlines;
        size_t e = end;
        if (e > start && r->buf[e - 1] == '\r')
            e--;
        int nt = 0;
        size_t i = start;
        while (i < e) {
            unsigned char c = (unsigned char)r->buf[i];
            if (c == ' ' || c == '\t') {
                i++;
                continue;
            }
            size_t t0 = i;
            while (i < e) {
                c = (unsigned char)r->buf[i];
                if (c == ' ' || c == '\t')
                    break;
                if (c == 0)
                    return pl_diag_set(r->diag, PL_ERR_PARSE, r->fname, r->line,
                                       "NUL byte at column %zu (binary file?)", i - start + 1);
                if (c < 0x20 || c >= 0x7f)
                    return pl_diag_set(r->diag, PL_ERR_PARSE, r->fname, r->line,
                                       "invalid byte 0x%02x at column %zu", c, i - start + 1);
                i++;
            }
            if (nt < maxtok) {
                tok[nt].p = r->buf + t0;
                tok[nt].n = i - t0;
            }
            nt++;
        }
        if (nt == 0)
            continue; /* blank line */
        *ntok = nt;
        return 1;
    }
    return 0;
}

/* bpt_next with up to 4 tokens, where the file must go on: at its end, a
 * PL_ERR_PARSE at the line after the last, worded by eof_fmt. */
static int bpt_need(bpt_reader *r, bpt_tok *tok, int *ntok, const char *eof_fmt, ...)
    __attribute__((format(printf, 4, 5)));
static int bpt_need(bpt_reader *r, bpt_tok *tok, int *ntok, const char *eof_fmt, ...)
{
    int rc = bpt_next(r, tok, 4, ntok);
    if (rc != 0)
        return rc;
    char msg[160];
    va_list ap;
    va_start(ap, eof_fmt);
    vsnprintf(msg, sizeof msg, eof_fmt, ap);
    va_end(ap);
    return pl_diag_set(r->diag, PL_ERR_PARSE, r->fname, r->nlines + 1, "%s", msg);
}

/* Strict decimal integer token (optional sign). Returns 0, or PL_ERR_PARSE.
 * Magnitudes beyond LONG range saturate (*overflow set). */
static int parse_long_tok(const bpt_tok *t, long *out, int *overflow)
{
    size_t i = 0;
    int neg = 0;
    *overflow = 0;
    if (i < t->n && (t->p[i] == '+' || t->p[i] == '-')) {
        neg = t->p[i] == '-';
        i++;
    }
    if (i == t->n)
        return PL_ERR_PARSE;
    long v = 0;
    for (; i < t->n; i++) {
        char c = t->p[i];
        if (c < '0' || c > '9')
            return PL_ERR_PARSE;
        if (v > (LONG_MAX - (c - '0')) / 10) {
            *overflow = 1;
            v = LONG_MAX;
        } else if (!*overflow) {
            v = v * 10 + (c - '0');
        }
    }
    *out = neg ? -v : v;
    return 0;
}

int scene_parse_bpt(const char *buf, size_t len, const char *fname, scene_t *out, pl_diag_t *diag)
{
    if (!out)
        return pl_diag_set(diag, PL_ERR_USAGE, fname, 0, "no output scene");
    memset(out, 0, sizeof *out);
    if (!buf)
        len = 0;
    bpt_reader r = {buf, len, 0, 0, 0, fname, diag};
    bpt_tok tok[4];
    int nt = 0;
    char shown[40];
    char why[160];
    int rc = bpt_need(&r, tok, &nt, "empty file: expected a patch count");
    if (rc < 0)
        goto fail;
    if (nt != 1) {
        rc = pl_diag_set(diag, PL_ERR_PARSE, fname, r.line,
                         "expected a single patch count on the first line, found %d fields", nt);
        goto fail;
    }
    long declared = 0;
    int ovf = 0;
    scene_priv_printable(shown, sizeof shown, tok[0].p, tok[0].n);
    if (parse_long_tok(&tok[0], &declared, &ovf) < 0) {
        rc = pl_diag_set(diag, PL_ERR_PARSE, fname, r.line, "patch count '%s' is not an integer", shown);
        goto fail;
    }
    if (declared > SCENE_MAX_PATCHES) {
        rc = pl_diag_set(diag, PL_ERR_NOMEM, fname, r.line, "patch count %s exceeds the limit of %d",
                         shown, SCENE_MAX_PATCHES);
        goto fail;
    }
    if (declared < 1) {
        rc = pl_diag_set(diag, PL_ERR_RANGE, fname, r.line, "patch count %s out of range (1..%d)", shown,
                         SCENE_MAX_PATCHES);
        goto fail;
    }

    size_t cap = 0;
    for (long k = 0; k < declared; k++) {
        rc = bpt_need(&r, tok, &nt, "unexpected end of file: expected the degree line of patch %ld of %ld", k + 1,
                      declared);
        if (rc < 0)
            goto fail;
        long du = 0, dv = 0;
        int o1 = 0, o2 = 0;
        if (nt != 2 || parse_long_tok(&tok[0], &du, &o1) < 0 || parse_long_tok(&tok[1], &dv, &o2) < 0) {
            rc = pl_diag_set(diag, PL_ERR_PARSE, fname, r.line,
                             "expected the degree line '3 3' of patch %ld, found %d field%s", k + 1, nt,
                             nt == 1 ? "" : "s");
            goto fail;
        }
        if (du != 3 || dv != 3 || o1 || o2) {
            char s2[40];
            scene_priv_printable(shown, sizeof shown, tok[0].p, tok[0].n);
            scene_priv_printable(s2, sizeof s2, tok[1].p, tok[1].n);
            rc = pl_diag_set(diag, PL_ERR_RANGE, fname, r.line,
                             "unsupported degree '%s %s' in patch %ld (only bicubic '3 3')", shown, s2, k + 1);
            goto fail;
        }
        patch_t p;
        for (int q = 0; q < 16; q++) {
            rc = bpt_need(&r, tok, &nt, "unexpected end of file: patch %ld of %ld has %d of 16 points", k + 1,
                          declared, q);
            if (rc < 0)
                goto fail;
            if (nt != 3) {
                rc = pl_diag_set(diag, PL_ERR_PARSE, fname, r.line,
                                 "expected 3 coordinates 'x y z' (point %d of patch %ld), found %d field%s",
                                 q + 1, k + 1, nt, nt == 1 ? "" : "s");
                goto fail;
            }
            double c[3];
            for (int a = 0; a < 3; a++) {
                rc = scene_priv_number(tok[a].p, tok[a].n, &c[a], why, sizeof why);
                if (rc < 0) {
                    pl_diag_set(diag, rc, fname, r.line, "%s (point %d of patch %ld)", why, q + 1, k + 1);
                    goto fail;
                }
            }
            p.p[q / 4][q % 4] = v3(c[0], c[1], c[2]);
        }
        rc = scene_priv_push(out, &cap, &p);
        if (rc < 0) {
            pl_diag_set(diag, rc, fname, r.line, "out of memory after %zu patches", out->count);
            goto fail;
        }
    }
    rc = bpt_next(&r, tok, 4, &nt);
    if (rc < 0)
        goto fail;
    if (rc > 0) {
        rc = pl_diag_set(diag, PL_ERR_PARSE, fname, r.line, "trailing data after the %ld declared patches",
                         declared);
        goto fail;
    }
    /* z_up: a .bpt file carries no axis convention; the classic .bpt teapots are
     * z-up, so every .bpt is taken as z-up (the y-up teacup/teaspoon .bpt files
     * are better served by the built-ins, which know their axis). */
    out->z_up = 1;
    scene_priv_set_name(out, fname);
    return 0;

fail:
    scene_free(out);
    return rc;
}

/* ---- files ---- */

static int has_ext(const char *path, const char *ext)
{
    size_t n = strlen(path), e = strlen(ext);
    if (n <= e)
        return 0;
    const char *s = path + n - e;
    for (size_t i = 0; i < e; i++) {
        char c = s[i];
        if (c >= 'A' && c <= 'Z')
            c = (char)(c - 'A' + 'a');
        if (c != ext[i])
            return 0;
    }
    /* the extension must belong to the base name, not be the whole of it */
    return s[-1] != '/';
}

/* Content sniffing: a .bpt starts (after blank space) with a digit or sign;
 * anything else is handed to the OBJ parser. */
static int looks_like_bpt(const char *buf, size_t len)
{
    for (size_t i = 0; i < len; i++) {
        char c = buf[i];
        if (c == ' ' || c == '\t' || c == '\r' || c == '\n')
            continue;
        return (c >= '0' && c <= '9') || c == '+' || c == '-';
    }
    return 1;
}

int scene_load_file(const char *path, scene_t *out, pl_diag_t *diag)
{
    if (!out)
        return pl_diag_set(diag, PL_ERR_USAGE, path, 0, "no output scene");
    memset(out, 0, sizeof *out);
    if (!path || !*path)
        return pl_diag_set(diag, PL_ERR_IO, path, 0, "cannot open: empty file name");
    char *buf;
    size_t len;
    /* Neither parser takes a control byte: the read stops at the first. */
    int frc = pl_read_file_flags(path, SCENE_MAX_FILE_BYTES, PL_READ_NO_CONTROL, &buf, &len, diag);
    if (frc)
        return frc;
    int rc;
    if (has_ext(path, ".bpt"))
        rc = scene_parse_bpt(buf, len, path, out, diag);
    else if (has_ext(path, ".obj"))
        rc = scene_parse_obj(buf, len, path, out, diag);
    else if (looks_like_bpt(buf, len))
        rc = scene_parse_bpt(buf, len, path, out, diag);
    else
        rc = scene_parse_obj(buf, len, path, out, diag);
    free(buf);
    return rc;
}

/* ---- built-ins ---- */

const char *const scene_builtin_names[] = {"teapot", "teapot28", "teacup", "teaspoon", NULL};

int scene_builtin(const char *name, scene_t *out)
{
    if (!out)
        return PL_ERR_USAGE;
    memset(out, 0, sizeof *out);
    if (!name)
        return PL_ERR_NOTFOUND;
    const char *model = NULL;
    size_t limit = 0; /* 0: all patches */
    int z_up = 0;
    if (strcmp(name, "teapot") == 0) {
        model = "teapot";
        z_up = 1;
    } else if (strcmp(name, "teapot28") == 0) {
        model = "teapot"; /* the 4 bottom patches come last in the 32-patch set */
        limit = 28;
        z_up = 1;
    } else if (strcmp(name, "teacup") == 0) {
        model = "teacup";
    } else if (strcmp(name, "teaspoon") == 0) {
        model = "teaspoon";
    } else {
        return PL_ERR_NOTFOUND;
    }
    const double (*verts)[3] = NULL;
    const unsigned short (*idx)[16] = NULL;
    size_t nv = 0, np = 0;
    if (pl_teaset_model(model, &verts, &nv, &idx, &np) != 0)
        return PL_ERR_NOTFOUND;
    if (limit && limit < np)
        np = limit;
    out->patches = malloc(np * sizeof *out->patches);
    if (!out->patches)
        return PL_ERR_NOMEM;
    for (size_t k = 0; k < np; k++) {
        for (int q = 0; q < 16; q++) {
            size_t vi = idx[k][q];
            if (vi >= nv) { /* cannot happen with the generated tables */
                scene_free(out);
                return PL_ERR_RANGE;
            }
            out->patches[k].p[q / 4][q % 4] = v3(verts[vi][0], verts[vi][1], verts[vi][2]);
        }
    }
    out->count = np;
    out->z_up = z_up;
    snprintf(out->name, sizeof out->name, "%s", name);
    return 0;
}

/* Strict unsigned decimal s[0..n): digits only, at least one. Returns 0,
 * PL_ERR_PARSE (empty or a non-digit) or PL_ERR_RANGE (above max). */
static int parse_u64_field(const char *s, size_t n, uint64_t max, uint64_t *out)
{
    if (n == 0)
        return PL_ERR_PARSE;
    uint64_t v = 0;
    int over = 0;
    for (size_t i = 0; i < n; i++) {
        if (s[i] < '0' || s[i] > '9')
            return PL_ERR_PARSE;
        unsigned d = (unsigned)(s[i] - '0');
        if (v > (max - d) / 10)
            over = 1; /* keep scanning: a later non-digit is still a parse error */
        else
            v = v * 10 + d;
    }
    if (over)
        return PL_ERR_RANGE;
    *out = v;
    return 0;
}

/* "random:N" or "random:N:SEED" (N in 1..SCENE_MAX_PATCHES, SEED a uint64,
 * default 1): a synthetic scene (synth.h). arg is the whole name. */
static int scene_load_random(const char *arg, scene_t *out, pl_diag_t *diag)
{
    if (!out)
        return pl_diag_set(diag, PL_ERR_USAGE, arg, 0, "no output scene");
    memset(out, 0, sizeof *out);
    const char *fmt = "expected random:N or random:N:SEED";
    char shown[40];
    const char *ns = arg + strlen("random:");
    const char *colon = strchr(ns, ':');
    size_t nlen = colon ? (size_t)(colon - ns) : strlen(ns);
    uint64_t n = 0, seed = 1;
    scene_priv_printable(shown, sizeof shown, ns, nlen);
    if (nlen == 0)
        return pl_diag_set(diag, PL_ERR_PARSE, arg, 0, "missing patch count (%s)", fmt);
    int rc = parse_u64_field(ns, nlen, UINT64_MAX, &n);
    if (rc == PL_ERR_PARSE)
        return pl_diag_set(diag, rc, arg, 0, "patch count '%s' is not a decimal integer (%s)", shown,
                           fmt);
    if (rc < 0 || n < 1 || n > SCENE_MAX_PATCHES)
        return pl_diag_set(diag, PL_ERR_RANGE, arg, 0, "patch count %s out of range (1..%d)", shown,
                           SCENE_MAX_PATCHES);
    if (colon) {
        const char *ss = colon + 1;
        scene_priv_printable(shown, sizeof shown, ss, strlen(ss));
        if (*ss == '\0')
            return pl_diag_set(diag, PL_ERR_PARSE, arg, 0, "missing seed after the second ':' (%s)", fmt);
        rc = parse_u64_field(ss, strlen(ss), UINT64_MAX, &seed);
        if (rc == PL_ERR_PARSE)
            return pl_diag_set(diag, rc, arg, 0, "seed '%s' is not a decimal integer (%s)", shown, fmt);
        if (rc < 0)
            return pl_diag_set(diag, rc, arg, 0, "seed %s out of range (0..%llu)", shown,
                               (unsigned long long)UINT64_MAX);
    }
    rc = scene_synthetic((size_t)n, seed, out);
    if (rc < 0)
        pl_diag_set(diag, rc, arg, 0, "cannot build the synthetic scene: %s", pl_strerror(rc));
    return rc;
}

int scene_load(const char *name_or_path, scene_t *out, pl_diag_t *diag)
{
    if (name_or_path && strncmp(name_or_path, "random:", strlen("random:")) == 0)
        return scene_load_random(name_or_path, out, diag);
    if (name_or_path && strcmp(name_or_path, "sphere") == 0) {
        int rc = scene_sphere(out); /* synth.h */
        if (rc < 0)
            pl_diag_set(diag, rc, name_or_path, 0, "cannot build the sphere: %s", pl_strerror(rc));
        return rc;
    }
    if (name_or_path) {
        for (int i = 0; scene_builtin_names[i]; i++) {
            if (strcmp(name_or_path, scene_builtin_names[i]) == 0) {
                int rc = scene_builtin(name_or_path, out);
                if (rc < 0)
                    pl_diag_set(diag, rc, name_or_path, 0, "cannot build the built-in scene: %s",
                                pl_strerror(rc));
                return rc;
            }
        }
    }
    return scene_load_file(name_or_path, out, diag);
}

void scene_free(scene_t *s)
{
    if (!s)
        return;
    free(s->patches);
    s->patches = NULL;
    s->count = 0;
}

int scene_bounds(const scene_t *s, vec3 *lo, vec3 *hi)
{
    if (!s || !s->patches || s->count == 0)
        return PL_ERR_RANGE;
    vec3 a = s->patches[0].p[0][0], b = a;
    for (size_t k = 0; k < s->count; k++) {
        for (int i = 0; i < 4; i++) {
            for (int j = 0; j < 4; j++) {
                vec3 p = s->patches[k].p[i][j];
                a.x = fmin(a.x, p.x);
                a.y = fmin(a.y, p.y);
                a.z = fmin(a.z, p.z);
                b.x = fmax(b.x, p.x);
                b.y = fmax(b.y, p.y);
                b.z = fmax(b.z, p.z);
            }
        }
    }
    if (lo)
        *lo = a;
    if (hi)
        *hi = b;
    return 0;
}
