/* usb_testhost.c - the test hosts' shared libusb and message code
 * (usb_testhost.h). */
#include "usb_testhost.h"

#include <stdio.h>
#include <string.h>

#include "pl_proto.h"

libusb_device_handle *th_open(libusb_context **ctx, const char *who, int claim)
{
    if (libusb_init(ctx)) {
        fprintf(stderr, "%s: libusb_init failed\n", who);
        return NULL;
    }
    libusb_device_handle *h = libusb_open_device_with_vid_pid(*ctx, PLP_DEFAULT_VID, PLP_DEFAULT_PID);
    if (!h || (claim && libusb_claim_interface(h, 0))) {
        fprintf(stderr, "%s: cannot open the device %04x:%04x\n", who, PLP_DEFAULT_VID, PLP_DEFAULT_PID);
        if (h)
            libusb_close(h);
        libusb_exit(*ctx);
        return NULL;
    }
    return h;
}

void th_close(libusb_context *ctx, libusb_device_handle *h, int claimed)
{
    if (claimed)
        libusb_release_interface(h, 0);
    libusb_close(h);
    libusb_exit(ctx);
}

int th_main(const char *who, int claim, int open_failed, int (*body)(libusb_device_handle *h))
{
    libusb_context *ctx;
    libusb_device_handle *h = th_open(&ctx, who, claim);
    if (!h)
        return open_failed;
    int rc = body(h);
    th_close(ctx, h, claim);
    return rc;
}

int th_send(libusb_device_handle *h, const char *who, const uint8_t *p, int n)
{
    int done = 0;
    int rc = libusb_bulk_transfer(h, 0x01, (unsigned char *)(uintptr_t)p, n, &done, 2000);
    if (rc || done != n) {
        fprintf(stderr, "%s: bulk transfer: %s (%d of %d bytes)\n", who, libusb_error_name(rc), done, n);
        return 1;
    }
    return 0;
}

uint8_t *th_hdr(uint8_t *o, unsigned type, uint32_t length)
{
    plp_put16(o, PLP_MAGIC);
    o[2] = (uint8_t)type;
    o[3] = 0;
    plp_put32(o + 4, length);
    return o + PLP_HDR_BYTES;
}

uint8_t *th_frame_begin(uint8_t *o, unsigned width, unsigned height, unsigned format)
{
    uint8_t *p = th_hdr(o, PLP_FRAME_BEGIN, PLP_FRAME_BEGIN_BYTES);
    memset(p, 0, PLP_FRAME_BEGIN_BYTES); /* frame 0, no compression, background 0 */
    plp_put16(p + 4, width);
    plp_put16(p + 6, height);
    p[8] = (uint8_t)format;
    return p + PLP_FRAME_BEGIN_BYTES;
}

uint8_t *th_line(uint8_t *o, unsigned y, unsigned span_count)
{
    uint8_t *p = th_hdr(o, PLP_LINE, PLP_LINE_BYTES);
    plp_put16(p, y);
    plp_put16(p + 2, span_count);
    return p + PLP_LINE_BYTES;
}

uint8_t *th_span(uint8_t *o, unsigned x, unsigned length, uint32_t pixel_bytes)
{
    uint8_t *p = th_hdr(o, PLP_SPAN, PLP_SPAN_BYTES + pixel_bytes);
    plp_put16(p, x);
    plp_put16(p + 2, length);
    return p + PLP_SPAN_BYTES;
}
