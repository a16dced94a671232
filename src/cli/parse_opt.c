#include "parse_opt.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pl_error.h"

/* One number at s; *end set past it. Decimal only: no hex floats, no leading space. */
static int number_at(const char *s, double *out, const char **end)
{
    if (!*s || isspace((unsigned char)*s))
        return PL_ERR_USAGE;
    for (const char *p = s; *p && *p != ','; p++)
        if (*p == 'x' || *p == 'X' || *p == 'p' || *p == 'P')
            return PL_ERR_USAGE;
    char *e;
    errno = 0;
    double v = strtod(s, &e);
    if (e == s)
        return PL_ERR_USAGE;
    *end = e;
    *out = v;
    if (!isfinite(v) || errno == ERANGE)
        return PL_ERR_RANGE;
    return PL_OK;
}

int parse_double(const char *s, double *out)
{
    const char *e;
    int rc = number_at(s, out, &e);
    if (rc == PL_OK && *e)
        return PL_ERR_USAGE;
    if (rc == PL_ERR_RANGE && *e)
        return PL_ERR_USAGE;
    return rc;
}

int parse_long(const char *s, long lo, long hi, long *out)
{
    if (!*s || isspace((unsigned char)*s))
        return PL_ERR_USAGE;
    char *e;
    errno = 0;
    long v = strtol(s, &e, 10);
    if (e == s || *e)
        return PL_ERR_USAGE;
    if (errno == ERANGE || v < lo || v > hi)
        return PL_ERR_RANGE;
    *out = v;
    return PL_OK;
}

int parse_vec3(const char *s, vec3 *out)
{
    double c[3];
    int worst = PL_OK;
    const char *p = s;
    for (int k = 0; k < 3; k++) {
        const char *e;
        int rc = number_at(p, &c[k], &e);
        if (rc == PL_ERR_USAGE)
            return rc;
        if (rc != PL_OK)
            worst = rc;
        if (k < 2) {
            if (*e != ',')
                return PL_ERR_USAGE;
            p = e + 1;
        } else if (*e) {
            return PL_ERR_USAGE;
        }
    }
    if (worst != PL_OK)
        return worst;
    *out = v3(c[0], c[1], c[2]);
    return PL_OK;
}

int parse_size(const char *s, int max, int *w, int *h)
{
    const char *x = strchr(s, 'x');
    if (!x || x == s || !x[1] || strlen(s) > 32)
        return PL_ERR_USAGE;
    char a[33];
    memcpy(a, s, (size_t)(x - s));
    a[x - s] = 0;
    long ww, hh;
    int rc1 = parse_long(a, 1, max, &ww), rc2 = parse_long(x + 1, 1, max, &hh);
    if (rc1 == PL_ERR_USAGE || rc2 == PL_ERR_USAGE)
        return PL_ERR_USAGE;
    if (rc1 || rc2)
        return PL_ERR_RANGE;
    *w = (int)ww;
    *h = (int)hh;
    return PL_OK;
}

int parse_choice(const char *s, const char *const *names)
{
    for (int k = 0; names[k]; k++)
        if (!strcmp(s, names[k]))
            return k;
    return -1;
}
