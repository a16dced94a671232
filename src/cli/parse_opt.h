/* parse_opt.h - strict parsing of command-line values.
 * Each returns PL_OK, PL_ERR_USAGE when the text is not of the form (trailing
 * junk, empty, missing parts), or PL_ERR_RANGE when it parses but is not finite
 * or lies outside the bounds. */
#ifndef PL_PARSE_OPT_H
#define PL_PARSE_OPT_H

#include "vec3.h"

int parse_double(const char *s, double *out);
int parse_long(const char *s, long lo, long hi, long *out);
/* "X,Y,Z" */
int parse_vec3(const char *s, vec3 *out);
/* "WxH", each in 1..max */
int parse_size(const char *s, int max, int *w, int *h);
/* The index of s in names (NULL-terminated), or -1 when it is none of them. */
int parse_choice(const char *s, const char *const *names);

#endif
