/* transport_virtual.c - the transport core (device strings, dispatch,
 * strerror, GET_STATUS) and the virtual board: the board core
 * (firmware/core/plb.h) run in process on the bytes the host writes, drawing
 * into an RGB888 framebuffer of each frame's announced size.
 *
 * The virtual board takes any frame up to 16384 x 16384 in RGB565 or RGB888,
 * with or without RLD565. An RGB565 frame is shown expanded back to RGB888 by
 * bit replication (r5 << 3 | r5 >> 2, g6 << 2 | g6 >> 4), as a panel driver
 * would; so only an RGB888 frame can equal the host's render bit for bit. The
 * wire-format copy of the last frame is kept as well, for exact checks.
 * "virtual:OUT.png" writes the last completed frame to OUT.png at close.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "engine.h"
#include "image.h"
#include "plb.h"
#include "stream.h"
#include "transport.h"

/* ------------------------------------------------------------------ core */

const char *plt_strerror(int err)
{
    switch (err) {
    case PLT_OK: return "success";
    case PLT_E_NO_DEVICE: return "no such device (is the board plugged in?)";
    case PLT_E_ACCESS:
        return "permission denied opening the USB device; install the udev rule scripts/99-patchline.rules "
               "(README, install: sudo cp scripts/99-patchline.rules /etc/udev/rules.d/ && sudo udevadm "
               "control --reload), then re-plug the board";
    case PLT_E_GONE: return "the device is gone (removed or reset)";
    case PLT_E_STALL: return "the device stalled the endpoint (a stall)";
    case PLT_E_TIMEOUT: return "timed out: the device did not respond in time";
    case PLT_E_IO: return "input/output error";
    case PLT_E_PROTOCOL: return "not a patchline board (bad GET_INFO or descriptors)";
    case PLT_E_NOMEM: return "out of memory";
    case PLT_E_SPEC: return "bad device: use VID:PID (hex, e.g. 1209:0001), usb, usb:BUS:ADDR or virtual[:OUT.png]";
    case PLT_E_NOT_SUPPORTED: return "this patchline was built without libusb (meson option usb)";
    default: return "unknown transport error";
    }
}

/* Strict unsigned number of 1..maxdig digits in base; 0 or -1. */
static int num(const char *s, size_t n, int base, size_t maxdig, unsigned long lo, unsigned long hi,
               unsigned long *out)
{
    if (n == 0 || n > maxdig)
        return -1;
    unsigned long v = 0;
    for (size_t i = 0; i < n; i++) {
        int c = (unsigned char)s[i], d;
        if (c >= '0' && c <= '9')
            d = c - '0';
        else if (base == 16 && c >= 'a' && c <= 'f')
            d = c - 'a' + 10;
        else if (base == 16 && c >= 'A' && c <= 'F')
            d = c - 'A' + 10;
        else
            return -1;
        v = v * (unsigned long)base + (unsigned long)d;
    }
    if (v < lo || v > hi)
        return -1;
    *out = v;
    return 0;
}

/* "A:B", each a num of base and maxdig digits, A in [alo, ahi], B in [blo, bhi]; 0 or -1. */
static int num_pair(const char *s, int base, size_t maxdig, unsigned long alo, unsigned long ahi, unsigned long blo,
                    unsigned long bhi, unsigned long *a, unsigned long *b)
{
    const char *c = strchr(s, ':');
    if (!c || num(s, (size_t)(c - s), base, maxdig, alo, ahi, a) || num(c + 1, strlen(c + 1), base, maxdig, blo, bhi, b))
        return -1;
    return 0;
}

int plt_parse_spec(const char *s, plt_spec_t *out)
{
    memset(out, 0, sizeof *out);
    unsigned long a, b;
    if (!strcmp(s, "virtual") || !strncmp(s, "virtual:", 8)) {
        out->kind = PLT_SPEC_VIRTUAL;
        if (s[7] == ':') {
            if (!s[8])
                return PLT_E_SPEC;
            out->png = s + 8;
        }
        return PLT_OK;
    }
    if (!strcmp(s, "usb")) {
        out->kind = PLT_SPEC_VIDPID;
        out->vid = PLP_DEFAULT_VID;
        out->pid = PLP_DEFAULT_PID;
        return PLT_OK;
    }
    if (!strncmp(s, "usb:", 4)) {
        if (num_pair(s + 4, 10, 3, 1, 255, 1, 127, &a, &b))
            return PLT_E_SPEC;
        out->kind = PLT_SPEC_BUSADDR;
        out->bus = (uint8_t)a;
        out->addr = (uint8_t)b;
        return PLT_OK;
    }
    if (num_pair(s, 16, 4, 0, 0xFFFF, 0, 0xFFFF, &a, &b))
        return PLT_E_SPEC;
    out->kind = PLT_SPEC_VIDPID;
    out->vid = (uint16_t)a;
    out->pid = (uint16_t)b;
    return PLT_OK;
}

int plt_open(const char *s, plt_t **out, char *msg)
{
    *out = NULL;
    plt_spec_t sp;
    int rc = plt_parse_spec(s, &sp);
    if (rc) {
        snprintf(msg, PLT_MSG_MAX, "bad device '%s': use VID:PID (hex, e.g. 1209:0001), usb, usb:BUS:ADDR "
                                   "(decimal, e.g. usb:1:4) or virtual[:OUT.png]", s);
        return rc;
    }
    if (sp.kind == PLT_SPEC_VIRTUAL)
        return plt_backend_virtual.open(&sp, out, msg);
#if PL_HAVE_USB
    return plt_backend_usb.open(&sp, out, msg);
#else
    snprintf(msg, PLT_MSG_MAX, "cannot open '%s': %s", s, plt_strerror(PLT_E_NOT_SUPPORTED));
    return PLT_E_NOT_SUPPORTED;
#endif
}

int plt_get_status(plt_t *t, plp_status_t *st)
{
    uint8_t buf[PLP_STATUS_BYTES];
    int n = t->be->control_in(t, PLP_REQ_GET_STATUS, buf, (uint16_t)sizeof buf);
    if (n < 0)
        return n;
    if (pls_status_decode(buf, n, st)) {
        snprintf(t->msg, PLT_MSG_MAX, "%s: GET_STATUS replied %d bytes, not %u", t->desc, n,
                 (unsigned)PLP_STATUS_BYTES);
        return PLT_E_PROTOCOL;
    }
    return PLT_OK;
}

int plt_get_counters(plt_t *t, plt_counters_t *c)
{
    uint8_t buf[PLP_COUNTERS_BYTES];
    memset(c, 0, sizeof *c);
    int n = t->be->control_in(t, PLP_REQ_GET_COUNTERS, buf, (uint16_t)sizeof buf);
    if (n < 0)
        return n;
    if (n != PLP_COUNTERS_BYTES) {
        snprintf(t->msg, PLT_MSG_MAX, "%s: GET_COUNTERS replied %d bytes, not %u", t->desc, n,
                 (unsigned)PLP_COUNTERS_BYTES);
        return PLT_E_PROTOCOL;
    }
    c->bytes_received = plp_get32(buf);
    c->frames_begun = plp_get32(buf + 4);
    c->bus_resets = plp_get32(buf + 8);
    c->usb_errors = plp_get32(buf + 12);
    return PLT_OK;
}

/* --------------------------------------------------------- virtual board */

#define VB_MAX_DIM 16384

typedef struct vboard {
    plt_t base;
    plb_t plb;
    plp_info_t info;
    char *png;             /* owned copy of OUT.png, or NULL */
    int w, h;              /* the open (or last) frame's size */
    uint8_t format;
    uint8_t *work_rgb;     /* w * h * 3: the frame being drawn */
    uint8_t *work_wire;    /* w * h * bpp */
    uint8_t *last_rgb;     /* the last completed frame, or NULL */
    uint8_t *last_wire;
    int last_w, last_h;
    uint8_t last_format;
    int nomem;             /* a frame could not be allocated */
    uint32_t bytes_received, frames_begun; /* GET_COUNTERS, cleared by PLP_REQ_RESET */
} vboard_t;

static void wire_to_rgb(uint8_t format, const uint8_t *px, uint8_t *rgb)
{
    if (format == PLP_FMT_RGB565) {
        unsigned v = (unsigned)px[0] | (unsigned)px[1] << 8;
        unsigned r = v >> 11 & 31, g = v >> 5 & 63, b = v & 31;
        rgb[0] = (uint8_t)(r << 3 | r >> 2);
        rgb[1] = (uint8_t)(g << 2 | g >> 4);
        rgb[2] = (uint8_t)(b << 3 | b >> 2);
    } else {
        memcpy(rgb, px, 3);
    }
}

static void vb_frame_begin(void *ctx, uint16_t width, uint16_t height, uint8_t format, uint32_t background)
{
    vboard_t *v = ctx;
    v->frames_begun++;
    size_t npx = (size_t)width * height;
    int bpp = pls_bpp(format);
    if (width != v->w || height != v->h || format != v->format || !v->work_rgb) {
        free(v->work_rgb);
        free(v->work_wire);
        v->work_rgb = malloc(npx * 3);
        v->work_wire = malloc(npx * (size_t)bpp);
        v->w = width;
        v->h = height;
        v->format = format;
    }
    v->nomem = !v->work_rgb || !v->work_wire;
    if (v->nomem)
        return;
    uint8_t bg[3], rgb[3];
    uint8_t r = (uint8_t)(background >> 16), g = (uint8_t)(background >> 8), b = (uint8_t)background;
    if (format == PLP_FMT_RGB565) {
        uint16_t c = pls_rgb565(r, g, b);
        bg[0] = (uint8_t)c;
        bg[1] = (uint8_t)(c >> 8);
    } else {
        bg[0] = r;
        bg[1] = g;
        bg[2] = b;
    }
    wire_to_rgb(format, bg, rgb);
    for (size_t i = 0; i < npx; i++) {
        memcpy(v->work_wire + i * (size_t)bpp, bg, (size_t)bpp);
        memcpy(v->work_rgb + i * 3, rgb, 3);
    }
}

static void vb_pixels(void *ctx, uint16_t x, uint16_t y, const uint8_t *px, uint16_t n)
{
    vboard_t *v = ctx;
    if (v->nomem || x + (int)n > v->w || y >= v->h) /* the core checked; a bug if hit */
        return;
    int bpp = pls_bpp(v->format);
    size_t at = (size_t)y * (size_t)v->w + x;
    memcpy(v->work_wire + at * (size_t)bpp, px, (size_t)n * (size_t)bpp);
    for (uint16_t i = 0; i < n; i++)
        wire_to_rgb(v->format, px + (size_t)i * (size_t)bpp, v->work_rgb + (at + i) * 3);
}

static void vb_frame_end(void *ctx, int ok, uint32_t crc)
{
    (void)crc;
    vboard_t *v = ctx;
    if (!ok || v->nomem)
        return;
    /* Swap the finished frame in; the next frame_begin reallocates work. */
    free(v->last_rgb);
    free(v->last_wire);
    v->last_rgb = v->work_rgb;
    v->last_wire = v->work_wire;
    v->last_w = v->w;
    v->last_h = v->h;
    v->last_format = v->format;
    v->work_rgb = NULL;
    v->work_wire = NULL;
}

static const plb_display_t vb_display = {
    .frame_begin = vb_frame_begin,
    .pixels = vb_pixels,
    .line_end = NULL,
    .frame_end = vb_frame_end,
};

static int vb_control_in(plt_t *t, uint8_t request, uint8_t *buf, uint16_t len)
{
    vboard_t *v = (vboard_t *)t;
    if (request == PLP_REQ_GET_COUNTERS) { /* the board's own counters, not the core's */
        uint8_t c[PLP_COUNTERS_BYTES] = {0};
        plp_put32(c, v->bytes_received);
        plp_put32(c + 4, v->frames_begun);
        int n = len < PLP_COUNTERS_BYTES ? len : PLP_COUNTERS_BYTES;
        memcpy(buf, c, (size_t)n);
        return n;
    }
    int n = plb_control(&v->plb, request, buf, len);
    if (n < 0) {
        snprintf(t->msg, PLT_MSG_MAX, "virtual board: request %u stalled", request);
        return PLT_E_STALL;
    }
    return n;
}

static int vb_control_out(plt_t *t, uint8_t request, const uint8_t *buf, uint16_t len)
{
    (void)buf;
    (void)len;
    vboard_t *v = (vboard_t *)t;
    uint8_t none[1];
    if (plb_control(&v->plb, request, none, 0) < 0) {
        snprintf(t->msg, PLT_MSG_MAX, "virtual board: request %u stalled", request);
        return PLT_E_STALL;
    }
    if (request == PLP_REQ_RESET)
        v->bytes_received = v->frames_begun = 0;
    return PLT_OK;
}

static int vb_close(plt_t *t, char *msg)
{
    vboard_t *v = (vboard_t *)t;
    int rc = PLT_OK;
    if (v->png) {
        if (!v->last_rgb) {
            if (msg)
                snprintf(msg, PLT_MSG_MAX, "virtual board: no frame completed; %s not written", v->png);
            rc = PLT_E_IO;
        } else {
            framebuffer_t fb = {v->last_w, v->last_h, v->last_rgb, NULL, NULL, NULL};
            pl_diag_t d = {0};
            if (image_write_rgb(v->png, &fb, &d)) {
                if (msg)
                    snprintf(msg, PLT_MSG_MAX, "virtual board: %s: %s", v->png, d.msg);
                rc = PLT_E_IO;
            }
        }
    }
    free(v->png);
    free(v->work_rgb);
    free(v->work_wire);
    free(v->last_rgb);
    free(v->last_wire);
    free(v);
    return rc;
}

static int vb_get_info(plt_t *t, plp_info_t *info)
{
    *info = ((vboard_t *)t)->info;
    return PLT_OK;
}

static int vb_bulk_write(plt_t *t, const uint8_t *data, size_t n)
{
    vboard_t *v = (vboard_t *)t;
    v->bytes_received += (uint32_t)n; /* wraps, as a board's u32 counter */
    plb_feed(&v->plb, data, n);
    return PLT_OK;
}

static int vb_flush(plt_t *t, int timeout_ms)
{
    (void)t;
    (void)timeout_ms;
    return PLT_OK; /* bulk_write fed the board already */
}

static int vb_open(const plt_spec_t *sp, plt_t **out, char *msg)
{
    vboard_t *v = calloc(1, sizeof *v);
    if (!v || (sp->png && !(v->png = strdup(sp->png)))) {
        free(v);
        snprintf(msg, PLT_MSG_MAX, "virtual board: out of memory");
        return PLT_E_NOMEM;
    }
    v->base.be = &plt_backend_virtual;
    snprintf(v->base.desc, sizeof v->base.desc, "virtual board");
    v->base.link_bytes_per_s = 0.0;
    plb_config_t cfg = {
        .width = VB_MAX_DIM,
        .height = VB_MAX_DIM,
        .formats = 1u << PLP_FMT_RGB565 | 1u << PLP_FMT_RGB888,
        .features = PLP_FEAT_RLD565,
        .max_transfer = 65536,
    };
    plb_init(&v->plb, &cfg, &vb_display, v);
    /* GET_INFO through the core, as the host reads a real board. */
    uint8_t buf[PLP_INFO_BYTES];
    int n = plb_control(&v->plb, PLP_REQ_GET_INFO, buf, sizeof buf);
    if (n < 0 || pls_info_decode(buf, n, &v->info)) {
        snprintf(msg, PLT_MSG_MAX, "virtual board: bad GET_INFO from the board core (%d bytes)", n);
        vb_close(&v->base, NULL);
        return PLT_E_PROTOCOL;
    }
    *out = &v->base;
    return PLT_OK;
}

const plt_backend_t plt_backend_virtual = PLT_BACKEND_TABLE("virtual", vb);

const uint8_t *plt_virtual_frame(plt_t *t, int *w, int *h, const uint8_t **wire, uint8_t *format)
{
    if (!t || t->be != &plt_backend_virtual)
        return NULL;
    vboard_t *v = (vboard_t *)t;
    if (!v->last_rgb)
        return NULL;
    *w = v->last_w;
    *h = v->last_h;
    if (wire)
        *wire = v->last_wire;
    if (format)
        *format = v->last_format;
    return v->last_rgb;
}
