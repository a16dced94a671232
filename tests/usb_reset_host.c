/* usb_reset_host.c - a host for tests/test_usb_emu.c that resets the board
 * mid-frame through libusb: opens 1209:0001, sends the start of a 240x240
 * RGB565 frame (FRAME_BEGIN, one LINE with one white span of 16 pixels), then
 * calls libusb_reset_device (USBDEVFS_RESET: a bus reset and re-enumeration).
 * Exit 0 when every step succeeded, 1 otherwise, with a message. */
#include <stdio.h>
#include <string.h>

#include "pl_proto.h"
#include "usb_testhost.h"

#define WHO "reset host"

static int reset_mid_frame(libusb_device_handle *h)
{
    uint8_t b[128], *p;
    p = th_frame_begin(b, 240, 240, PLP_FMT_RGB565);
    p = th_line(p, 100, 1);      /* y 100, one span */
    p = th_span(p, 50, 16, 32); /* x 50, 16 white pixels */
    memset(p, 0xFF, 32);
    if (th_send(h, WHO, b, (int)(p + 32 - b)))
        return 1;
    int rc = libusb_reset_device(h);
    if (rc) {
        fprintf(stderr, WHO ": libusb_reset_device: %s\n", libusb_error_name(rc));
        return 1;
    }
    return 0;
}

int main(void) { return th_main(WHO, 1, 1, reset_mid_frame); }
