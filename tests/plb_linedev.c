/* plb_linedev.c - a native display board that speaks the emulator runner's
 * line protocol (CONTRACT 2, docs/firmware-e2e.md) on stdin/stdout: the
 * board's portable core (firmware/core/plb.c) behind its own USB descriptors
 * (the firmware's endpoints and strings) and a panel of fixed size that shows
 * each frame as CONTRACT 3 says (firmware/core/panel.c). It is the fast
 * second device of the end-to-end tests (tests/test_usb_emu.c): no Node, no
 * emulated CPU (CYCLES answers 0), no SPI (LCD counts the panel writes this
 * model makes: one window per visible run of a span, one for the background
 * fill at each frame begin).
 *
 *   plb_linedev [--panel WxH] [--no-counters]
 *     --panel WxH      the panel, 1..1024 each (240x240 by default)
 *     --no-counters    stall GET_COUNTERS, as a board older than it does
 *
 * Requests it cannot parse are answered `ERR <reason>`; EOF on stdin ends it.
 */
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "line_hex.h"
#include "panel.h"
#include "plb.h"

#define LD_MAX_PANEL 1024
#define LD_MAX_LINE (2 * 16384 + 64)   /* BULKOUT of 16384 bytes in hex */
#define LD_MAX_FRAME 1024               /* GET_INFO: the largest frame taken */
#define LD_MAX_TRANSFER 16384
#define LD_SERIAL "LINEDEV0001"

typedef struct linedev {
    plb_t core;
    uint16_t pw, ph;    /* the panel */
    uint16_t *gram;     /* pw * ph RGB565 values */
    panel_map_t map;
    uint8_t format;     /* the open frame's */
    /* USB state */
    uint8_t address, configured;
    /* GET_COUNTERS */
    uint32_t bytes_received, frames_begun, bus_resets, usb_errors;
    int no_counters;    /* behave as a board without GET_COUNTERS */
    /* LCD */
    uint64_t windows, ramwr_bytes;
} linedev_t;

static const uint8_t dev_desc[18] = {
    18, 1, 0x00, 0x02, 0x00, 0x00, 0x00, 64, 0x09, 0x12, 0x01, 0x00, 0x00, 0x01, 1, 2, 3, 1,
};
/* One vendor-class interface: bulk OUT 0x01 and bulk IN 0x81, 64-byte packets. */
static const uint8_t cfg_desc[32] = {
    9, 2, 32, 0, 1, 1, 0, 0x80, 50,                /* configuration 1, bus powered, 100 mA */
    9, 4, 0, 0, 2, 0xFF, 0x00, 0x00, 0,            /* interface 0 */
    7, 5, 0x01, 0x02, 64, 0, 0,                    /* bulk OUT 1 */
    7, 5, 0x81, 0x02, 64, 0, 0,                    /* bulk IN 1 */
};
static const char *const strings[] = {NULL, "patchline", "patchline display board", LD_SERIAL};

/* ------------------------------------------------------------- the panel */

static uint16_t to565(uint8_t r, uint8_t g, uint8_t b)
{
    return (uint16_t)((r >> 3) << 11 | (g >> 2) << 5 | (b >> 3)); /* truncation, CONTRACT 3 */
}

static void d_begin(void *ctx, uint16_t w, uint16_t h, uint8_t format, uint32_t bg)
{
    linedev_t *d = ctx;
    d->format = format;
    d->frames_begun++;
    panel_map_init(&d->map, w, h, d->pw, d->ph);
    uint16_t c = to565((uint8_t)(bg >> 16), (uint8_t)(bg >> 8), (uint8_t)bg);
    for (size_t k = 0; k < (size_t)d->pw * d->ph; k++)
        d->gram[k] = c;
    d->windows++;
    d->ramwr_bytes += 2u * (uint64_t)d->pw * d->ph;
}

static void d_pixels(void *ctx, uint16_t x, uint16_t y, const uint8_t *px, uint16_t n)
{
    linedev_t *d = ctx;
    uint16_t skip, qx, qy;
    uint16_t k = panel_clip_run(&d->map, x, y, n, &skip, &qx, &qy);
    if (!k)
        return;
    uint16_t *o = d->gram + (size_t)qy * d->pw + qx;
    for (uint16_t i = skip; i < skip + k; i++) {
        if (d->format == PLP_FMT_RGB888)
            *o++ = to565(px[3 * i], px[3 * i + 1], px[3 * i + 2]);
        else
            *o++ = (uint16_t)(px[2 * i] | px[2 * i + 1] << 8);
    }
    d->windows++;
    d->ramwr_bytes += 2u * k;
}

static const plb_display_t disp = {d_begin, d_pixels, NULL, NULL};

/* ------------------------------------------------------------------ EP0 */

/* A control request: returns the IN length (0 for OUT) or -1 to stall. */
static int control(linedev_t *d, const uint8_t s[8], uint8_t *in, uint16_t cap)
{
    uint8_t type = s[0], req = s[1];
    uint16_t value = (uint16_t)(s[2] | s[3] << 8), index = (uint16_t)(s[4] | s[5] << 8);
    uint16_t len = (uint16_t)(s[6] | s[7] << 8);
    if (len > cap)
        len = cap;
    const uint8_t *src = NULL;
    int n = 0;
    uint8_t tmp[2 + 2 * 64];
    if (type == 0x80 && req == 6) { /* GET_DESCRIPTOR */
        uint8_t kind = (uint8_t)(value >> 8), idx = (uint8_t)value;
        if (kind == 1 && idx == 0) {
            src = dev_desc;
            n = sizeof dev_desc;
        } else if (kind == 2 && idx == 0) {
            src = cfg_desc;
            n = sizeof cfg_desc;
        } else if (kind == 3 && idx == 0) {
            tmp[0] = 4;
            tmp[1] = 3;
            tmp[2] = 0x09; /* English (US) */
            tmp[3] = 0x04;
            src = tmp;
            n = 4;
        } else if (kind == 3 && idx < sizeof strings / sizeof strings[0]) {
            size_t L = strlen(strings[idx]);
            tmp[0] = (uint8_t)(2 + 2 * L);
            tmp[1] = 3;
            for (size_t i = 0; i < L; i++) {
                tmp[2 + 2 * i] = (uint8_t)strings[idx][i];
                tmp[3 + 2 * i] = 0;
            }
            src = tmp;
            n = tmp[0];
        } else {
            return -1;
        }
        if (n > len)
            n = len;
        memcpy(in, src, (size_t)n);
        return n;
    }
    if (type == 0x00 && req == 5) { /* SET_ADDRESS */
        d->address = (uint8_t)(value & 0x7F);
        return 0;
    }
    if (type == 0x00 && req == 9) { /* SET_CONFIGURATION */
        if (value > 1)
            return -1;
        d->configured = (uint8_t)value;
        return 0;
    }
    if (type == 0x80 && req == 8) { /* GET_CONFIGURATION */
        if (len < 1)
            return 0;
        in[0] = d->configured;
        return 1;
    }
    if ((type == 0x80 || type == 0x81 || type == 0x82) && req == 0) { /* GET_STATUS */
        n = len < 2 ? len : 2;
        memset(in, 0, (size_t)n);
        return n;
    }
    if (type == 0x02 && (req == 1 || req == 3)) /* CLEAR/SET_FEATURE (endpoint halt) */
        return 0;
    if (type == 0x01 && req == 11) /* SET_INTERFACE */
        return value == 0 && index == 0 ? 0 : -1;
    if (type == PLP_REQ_TYPE_IN && index == 0) {
        if (req == PLP_REQ_GET_COUNTERS && !d->no_counters) {
            uint8_t c[PLP_COUNTERS_BYTES];
            plp_put32(c, d->bytes_received);
            plp_put32(c + 4, d->frames_begun);
            plp_put32(c + 8, d->bus_resets);
            plp_put32(c + 12, d->usb_errors);
            n = len < PLP_COUNTERS_BYTES ? len : PLP_COUNTERS_BYTES;
            memcpy(in, c, (size_t)n);
            return n;
        }
        return plb_control(&d->core, req, in, len);
    }
    if (type == PLP_REQ_TYPE_OUT && index == 0) {
        uint8_t none[1];
        int rc = plb_control(&d->core, req, none, 0);
        if (rc >= 0 && req == PLP_REQ_RESET)
            d->bytes_received = d->frames_begun = d->usb_errors = 0;
        return rc < 0 ? -1 : 0;
    }
    return -1;
}

/* ------------------------------------------------------------ the lines */

/* Hex (or "-") to bytes: the count, or -1. */
static long unhex(const char *s, uint8_t *out, size_t cap) { return line_unhex(s, strlen(s), out, cap); }

static void puthex(const uint8_t *p, size_t n)
{
    if (!n)
        fputc('-', stdout);
    for (size_t i = 0; i < n; i++)
        printf("%02x", p[i]);
}

/* The enumeration a host makes after a bus reset, through control() itself. */
static int enumerate(linedev_t *d, uint8_t *dd, int *ddn, uint8_t *cd, int *cdn)
{
    static const uint8_t get_dev8[8] = {0x80, 6, 0, 1, 0, 0, 8, 0}, get_dev[8] = {0x80, 6, 0, 1, 0, 0, 18, 0};
    static const uint8_t set_addr[8] = {0x00, 5, 2, 0, 0, 0, 0, 0}, get_cfg9[8] = {0x80, 6, 0, 2, 0, 0, 9, 0};
    static const uint8_t set_cfg[8] = {0x00, 9, 1, 0, 0, 0, 0, 0};
    d->address = 0;
    d->configured = 0;
    if (control(d, get_dev8, dd, 64) != 8 || (*ddn = control(d, get_dev, dd, 64)) != 18)
        return -1;
    if (control(d, set_addr, NULL, 0) || control(d, get_cfg9, cd, 64) != 9)
        return -1;
    uint8_t get_cfg[8] = {0x80, 6, 0, 2, 0, 0, cd[2], cd[3]};
    *cdn = control(d, get_cfg, cd, 256);
    if (*cdn != (cd[2] | cd[3] << 8))
        return -1;
    return control(d, set_cfg, NULL, 0);
}

static int parse_panel(const char *s, uint16_t *w, uint16_t *h)
{
    char *e;
    errno = 0;
    long a = strtol(s, &e, 10);
    if (errno || e == s || *e != 'x' || a < 1 || a > LD_MAX_PANEL)
        return -1;
    const char *t = e + 1;
    long b = strtol(t, &e, 10);
    if (errno || e == t || *e || b < 1 || b > LD_MAX_PANEL)
        return -1;
    *w = (uint16_t)a;
    *h = (uint16_t)b;
    return 0;
}

static int write_panel(const linedev_t *d, const char *path, uint32_t *crc)
{
    FILE *f = fopen(path, "wb");
    if (!f)
        return -1;
    uint32_t c = 0;
    int bad = 0;
    for (size_t k = 0; k < (size_t)d->pw * d->ph && !bad; k++) {
        uint8_t b[2] = {(uint8_t)d->gram[k], (uint8_t)(d->gram[k] >> 8)};
        c = plb_crc32(c, b, 2);
        bad = fwrite(b, 1, 2, f) != 2;
    }
    bad |= fclose(f) != 0;
    *crc = c;
    return bad ? -1 : 0;
}

int main(int argc, char **argv)
{
    static linedev_t d;
    static char line[LD_MAX_LINE + 2];
    static uint8_t data[LD_MAX_TRANSFER];
    d.pw = 240;
    d.ph = 240;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--panel") && i + 1 < argc && !parse_panel(argv[i + 1], &d.pw, &d.ph)) {
            i++;
        } else if (!strcmp(argv[i], "--no-counters")) {
            d.no_counters = 1;
        } else {
            fprintf(stderr,
                    "plb_linedev: bad argument '%s'; usage: plb_linedev [--panel WxH, 1..%d each] [--no-counters]\n",
                    argv[i], LD_MAX_PANEL);
            printf("FAIL bad arguments\n");
            return 2;
        }
    }
    d.gram = calloc((size_t)d.pw * d.ph, sizeof *d.gram); /* black before any frame */
    if (!d.gram) {
        printf("FAIL out of memory\n");
        return 1;
    }
    plb_config_t cfg = {LD_MAX_FRAME, LD_MAX_FRAME, 1u << PLP_FMT_RGB565 | 1u << PLP_FMT_RGB888, PLP_FEAT_RLD565,
                        LD_MAX_TRANSFER};
    plb_init(&d.core, &cfg, &disp, &d);
    uint8_t dd[64], cd[256];
    int ddn = 0, cdn = 0;
    if (enumerate(&d, dd, &ddn, cd, &cdn)) {
        printf("FAIL enumeration\n");
        return 1;
    }
    printf("READY ");
    puthex(dd, (size_t)ddn);
    putchar(' ');
    puthex(cd, (size_t)cdn);
    putchar('\n');
    fflush(stdout);
    while (fgets(line, sizeof line, stdin)) {
        size_t L = strlen(line);
        if (L && line[L - 1] == '\n')
            line[--L] = 0;
        else if (!feof(stdin)) { /* too long: drop the rest of it */
            int c;
            while ((c = getchar()) != EOF && c != '\n')
                ;
            d.usb_errors++;
            printf("ERR request longer than %d characters\n", LD_MAX_LINE);
            fflush(stdout);
            continue;
        }
        char *save = NULL, *cmd = strtok_r(line, " ", &save);
        char *a1 = strtok_r(NULL, " ", &save), *a2 = strtok_r(NULL, " ", &save);
        if (!cmd) {
            printf("ERR empty request\n");
        } else if (!strcmp(cmd, "CTRL") && a1 && a2) {
            uint8_t setup[8];
            long n = unhex(a2, data, sizeof data);
            if (unhex(a1, setup, 8) != 8 || n < 0) {
                printf("ERR CTRL: bad setup packet or data\n");
            } else {
                uint16_t wlen = (uint16_t)(setup[6] | setup[7] << 8);
                int r = control(&d, setup, data, (setup[0] & 0x80) ? (wlen < sizeof data ? wlen : sizeof data) : 0);
                if (r < 0) {
                    d.usb_errors++;
                    printf("STALL");
                } else {
                    printf("OK ");
                    puthex(data, (setup[0] & 0x80) ? (size_t)r : 0);
                }
                putchar('\n');
            }
        } else if (!strcmp(cmd, "BULKOUT") && a1 && a2) {
            long n = unhex(a2, data, sizeof data);
            if (n < 0)
                printf("ERR BULKOUT: bad data (hex, up to %d bytes)\n", LD_MAX_TRANSFER);
            else if (strcmp(a1, "1") || !d.configured)
                printf("TIMEOUT\n"); /* no such endpoint armed: the host sees silence */
            else {
                plb_feed(&d.core, data, (size_t)n);
                d.bytes_received += (uint32_t)n;
                printf("OK %ld\n", n);
            }
        } else if (!strcmp(cmd, "BULKIN") && a1 && a2) {
            printf("TIMEOUT\n"); /* the bulk IN endpoint is reserved: it never sends */
        } else if (!strcmp(cmd, "RESET")) {
            d.bus_resets++;
            if (enumerate(&d, dd, &ddn, cd, &cdn))
                printf("FAIL enumeration after the reset\n");
            else
                printf("OK\n");
        } else if (!strcmp(cmd, "PANEL") && a1) {
            uint32_t crc;
            if (write_panel(&d, a1, &crc))
                printf("ERR PANEL: cannot write %s: %s\n", a1, strerror(errno));
            else
                printf("OK %u %u %08x\n", d.pw, d.ph, (unsigned)crc);
        } else if (!strcmp(cmd, "LCD")) {
            printf("OK cmds=%llu ramwr_bytes=%llu windows=%llu errors=0 inits=1\n",
                   (unsigned long long)(3 * d.windows), (unsigned long long)d.ramwr_bytes,
                   (unsigned long long)d.windows);
        } else if (!strcmp(cmd, "CYCLES")) {
            printf("OK 0\n");
        } else if (!strcmp(cmd, "QUIT")) {
            printf("OK\n");
            fflush(stdout);
            break;
        } else {
            printf("ERR unknown or incomplete request '%s'\n", cmd);
        }
        fflush(stdout);
    }
    free(d.gram);
    return 0;
}
