/* sweep_csv.c - sweep's CSV text (RFC 4180): a field written, a line split
 * and its fields counted. CR and LF never appear inside a field, so every row
 * stays one line. */
#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sweep.h"

/* s as one CSV field: CR and LF become blanks; quoted when it holds a
 * comma, a quote, or leading or trailing blanks. */
void csv_put(FILE *f, const char *s)
{
    size_t l = strlen(s);
    int q = strpbrk(s, ",\"") != NULL || (l && (isspace((unsigned char)s[0]) || isspace((unsigned char)s[l - 1])));
    if (q)
        fputc('"', f);
    for (; *s; s++) {
        if (*s == '"')
            fputc('"', f);
        fputc(*s == '\n' || *s == '\r' ? ' ' : *s, f);
    }
    if (q)
        fputc('"', f);
}

/* Split a CSV line (no newline) into at most cap fields, unquoting into buf
 * (at least strlen(line) + 1 bytes). Returns the number of fields, or -1 for
 * a malformed quote or more than cap fields. */
int csv_split(const char *line, char *buf, char **field, int cap)
{
    int n = 0;
    const char *s = line;
    char *o = buf;
    for (;;) {
        if (n == cap)
            return -1;
        field[n++] = o;
        if (*s == '"') {
            s++;
            for (;;) {
                if (!*s)
                    return -1;
                if (*s == '"') {
                    if (s[1] != '"')
                        break;
                    s++;
                }
                *o++ = *s++;
            }
            s++;
            if (*s && *s != ',')
                return -1;
        } else {
            while (*s && *s != ',') {
                if (*s == '"')
                    return -1;
                *o++ = *s++;
            }
        }
        *o++ = 0;
        if (!*s)
            return n;
        s++;
    }
}

int csv_count(const char *line)
{
    char *buf = malloc(strlen(line) + 1);
    char **f = malloc(4096 * sizeof *f);
    int n = buf && f ? csv_split(line, buf, f, 4096) : -1;
    free(buf);
    free(f);
    return n;
}

/* What f wrote, as a string without its trailing newline (owned), or NULL. */
char *memstream_line(char *text, size_t len)
{
    while (text && len && (text[len - 1] == '\n' || text[len - 1] == '\r'))
        text[--len] = 0;
    return text;
}
