/* usb_broken_host.c - a deliberately broken host for tests/test_usb.c: opens
 * 1209:0001 through libusb and sends garbage, a header with a bad length, a
 * span beyond the width and a frame that stops half-way. Exit 0 when every
 * transfer was accepted (the board must survive it). */
#include <stdio.h>
#include <string.h>

#include "pl_proto.h"
#include "usb_testhost.h"

#define WHO "broken host"

static int broken(libusb_device_handle *h)
{
    uint8_t b[256], *p;
    int bad = 0;
    /* garbage with no magic */
    memset(b, 0xA5, 64);
    bad |= th_send(h, WHO, b, 64);
    /* a frame begin with a wrong length */
    p = th_hdr(b, PLP_FRAME_BEGIN, 3);
    memset(p, 0, 3);
    bad |= th_send(h, WHO, b, (int)(p + 3 - b));
    /* a valid begin (8x2 RGB888), then a span beyond the width */
    p = th_frame_begin(b, 8, 2, PLP_FMT_RGB888);
    p = th_line(p, 0, 1);
    p = th_span(p, 6, 4, 3 * 4); /* x 6 + 4 > 8 */
    memset(p, 0x7F, 12);
    bad |= th_send(h, WHO, b, (int)(p + 12 - b));
    /* a frame that stops half-way: begin, one line, then a new begin */
    p = th_frame_begin(b, 8, 2, PLP_FMT_RGB888);
    p = th_line(p, 0, 0);
    p = th_frame_begin(p, 8, 2, PLP_FMT_RGB888);
    bad |= th_send(h, WHO, b, (int)(p - b));
    return bad;
}

int main(void) { return th_main(WHO, 1, 2, broken); }
