/* usb_info_host.c - for tests/test_usb_emu.c: what a user's tool (lsusb -v)
 * reads from the board, through libusb: the device descriptor's IDs and the
 * three strings, fetched with control transfers (GET_DESCRIPTOR, string).
 * Prints "manufacturer=...", "product=...", "serial=..." lines; exit 0 when
 * all were read, 1 otherwise. */
#include <stdio.h>

#include "usb_testhost.h"

static int print_strings(libusb_device_handle *h)
{
    struct libusb_device_descriptor dd;
    int bad = libusb_get_device_descriptor(libusb_get_device(h), &dd) != 0;
    const struct {
        const char *name;
        uint8_t index;
    } s[3] = {{"manufacturer", dd.iManufacturer}, {"product", dd.iProduct}, {"serial", dd.iSerialNumber}};
    for (int k = 0; k < 3 && !bad; k++) {
        unsigned char buf[128];
        int n = libusb_get_string_descriptor_ascii(h, s[k].index, buf, sizeof buf);
        if (n < 0) {
            fprintf(stderr, "info host: string %u (%s): %s\n", s[k].index, s[k].name, libusb_error_name(n));
            bad = 1;
        } else {
            printf("%s=%.*s\n", s[k].name, n, (const char *)buf);
        }
    }
    return bad;
}

int main(void) { return th_main("info host", 0, 1, print_strings); }
