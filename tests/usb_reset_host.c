/* usb_reset_host.c - a host for tests/test_usb_emu.c that resets the board
 * mid-frame through libusb: opens 1209:0001, sends the start of a 240x240
 * RGB565 frame (FRAME_BEGIN, one LINE with one white span of 16 pixels), then
 * calls libusb_reset_device (USBDEVFS_RESET: a bus reset and re-enumeration).
 * Exit 0 when every step succeeded, 1 otherwise, with a message. */
#include <libusb-1.0/libusb.h>
#include <stdio.h>
#include <string.h>

#include "pl_proto.h"

static void hdr(unsigned char *o, unsigned type, unsigned len)
{
    o[0] = 'P';
    o[1] = 'L';
    o[2] = (unsigned char)type;
    o[3] = 0;
    o[4] = (unsigned char)len;
    o[5] = (unsigned char)(len >> 8);
    o[6] = (unsigned char)(len >> 16);
    o[7] = (unsigned char)(len >> 24);
}

int main(void)
{
    libusb_context *ctx;
    if (libusb_init(&ctx))
        return 1;
    libusb_device_handle *h = libusb_open_device_with_vid_pid(ctx, PLP_DEFAULT_VID, PLP_DEFAULT_PID);
    if (!h || libusb_claim_interface(h, 0)) {
        fprintf(stderr, "reset host: cannot open the device\n");
        return 1;
    }
    unsigned char b[128];
    memset(b, 0, sizeof b);
    hdr(b, PLP_FRAME_BEGIN, PLP_FRAME_BEGIN_BYTES);
    b[12] = 240; /* width */
    b[14] = 240; /* height */
    b[16] = PLP_FMT_RGB565;
    hdr(b + 24, PLP_LINE, PLP_LINE_BYTES);
    b[32] = 100; /* y 100, one span */
    b[34] = 1;
    hdr(b + 36, PLP_SPAN, PLP_SPAN_BYTES + 32);
    b[44] = 50; /* x 50, 16 pixels */
    b[46] = 16;
    memset(b + 48, 0xFF, 32);
    int done = 0, rc = libusb_bulk_transfer(h, 0x01, b, 80, &done, 2000);
    if (rc || done != 80) {
        fprintf(stderr, "reset host: bulk transfer: %s (%d bytes)\n", libusb_error_name(rc), done);
        return 1;
    }
    rc = libusb_reset_device(h);
    if (rc) {
        fprintf(stderr, "reset host: libusb_reset_device: %s\n", libusb_error_name(rc));
        return 1;
    }
    libusb_release_interface(h, 0);
    libusb_close(h);
    libusb_exit(ctx);
    return 0;
}
