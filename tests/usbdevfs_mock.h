/* usbdevfs_mock.h - what the two umockdev devices of the tests (the board
 * model in tests/test_usb.c and the bridge of tests/usb_bridge.c) answer
 * alike on the usbdevfs ioctls: the capabilities, the requests that only
 * succeed, and the URB queues (reap, discard). Each device handles its own
 * requests (SUBMITURB, RESET, ...) first and hands the rest here. */
#ifndef PL_TESTS_USBDEVFS_MOCK_H
#define PL_TESTS_USBDEVFS_MOCK_H

#include <linux/usbdevice_fs.h>
#include <umockdev.h>

/* The node both devices stand at, and their sysfs record up to "H:
 * descriptors=", which the caller follows with the device and configuration
 * descriptors in hex: bus 1, device 2 (major 189, minor 1), full speed, with
 * the vendor and product ids, the configuration value and the number of
 * interfaces spelled vid, pid, cfg and nif (string literals: digits or printf
 * conversions). */
#define UM_DEVNODE "/dev/bus/usb/001/002"
#define UM_SYSFS_RECORD(vid, pid, cfg, nif)                                                                         \
    "P: /devices/usb1/1-1\n"                                                                                        \
    "N: bus/usb/001/002\n"                                                                                          \
    "E: SUBSYSTEM=usb\n"                                                                                            \
    "E: DEVTYPE=usb_device\n"                                                                                       \
    "E: BUSNUM=001\n"                                                                                               \
    "E: DEVNUM=002\n"                                                                                               \
    "E: DEVNAME=" UM_DEVNODE "\n"                                                                                   \
    "E: MAJOR=189\n"                                                                                                \
    "E: MINOR=1\n"                                                                                                  \
    "A: busnum=1\\n\n"                                                                                              \
    "A: devnum=2\\n\n"                                                                                              \
    "A: dev=189:1\\n\n"                                                                                             \
    "A: idVendor=" vid "\\n\n"                                                                                      \
    "A: idProduct=" pid "\\n\n"                                                                                     \
    "A: speed=12\\n\n"                                                                                              \
    "A: bConfigurationValue=" cfg "\\n\n"                                                                           \
    "A: bNumInterfaces=" nif "\\n\n"                                                                                \
    "H: descriptors="

/* The URBs of a device (GList of UMockdevIoctlData *): completed and waiting
 * to be reaped, accepted and not answered, discarded and waiting to be reaped
 * with -ENOENT. */
typedef struct um_urbs {
    GList *done, *flying, *discarded;
} um_urbs_t;

/* Answers request when it is GET_CAPABILITIES (bulk continuation, no packet
 * size limit, reap after disconnect, zero packet: no scatter-gather, so
 * libusb splits bulk transfers into URBs of at most 16 KiB), CLAIMINTERFACE,
 * RELEASEINTERFACE, CLEAR_HALT, RESETEP, SETCONFIGURATION (success),
 * GETDRIVER, IOCTL (ENODATA: no kernel driver), REAPURB, REAPURBNDELAY
 * (discarded URBs first; none: ENODEV when gone, else EAGAIN) or DISCARDURB
 * (of a flying URB; EINVAL otherwise). TRUE when it answered. */
gboolean um_ioctl(um_urbs_t *q, UMockdevIoctlClient *client, gulong request, UMockdevIoctlData *arg, int gone);

/* The URB of a SUBMITURB (arg: the ioctl's argument) with its data in *ud
 * (queue it, or unref it) and its buffer in *buf (NULL when it cannot be
 * resolved; unref it). */
struct usbdevfs_urb *um_submitted(UMockdevIoctlData *arg, UMockdevIoctlData **ud, UMockdevIoctlData **buf);

/* Drops every queued URB. */
void um_urbs_free(um_urbs_t *q);

#endif
