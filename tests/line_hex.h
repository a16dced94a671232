/* line_hex.h - the hex fields of the runner's line protocol
 * (docs/firmware-e2e.md), decoded alike by both of its ends in the tests: the
 * bridge (usb_bridge.c) and the native board (plb_linedev.c). */
#ifndef PL_TESTS_LINE_HEX_H
#define PL_TESTS_LINE_HEX_H

#include <stddef.h>
#include <stdint.h>

/* The value of the hex digit c, or -1. The protocol writes lowercase; taking
 * both cases costs nothing. */
static inline int line_hexval(int c)
{
    if (c >= '0' && c <= '9')
        return c - '0';
    if (c >= 'a' && c <= 'f')
        return c - 'a' + 10;
    if (c >= 'A' && c <= 'F')
        return c - 'A' + 10;
    return -1;
}

/* The len characters at s, "-" (no bytes) or hex of at most cap bytes, into
 * out: the count of bytes, or -1 (an odd length, too long, not hex). */
static inline long line_unhex(const char *s, size_t len, uint8_t *out, size_t cap)
{
    if (len == 1 && s[0] == '-')
        return 0;
    if (len % 2 || len / 2 > cap)
        return -1;
    for (size_t i = 0; i < len / 2; i++) {
        int a = line_hexval(s[2 * i]), b = line_hexval(s[2 * i + 1]);
        if (a < 0 || b < 0)
            return -1;
        out[i] = (uint8_t)(a << 4 | b);
    }
    return (long)(len / 2);
}

#endif
