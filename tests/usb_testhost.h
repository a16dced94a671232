/* usb_testhost.h - what the small libusb test hosts (usb_broken_host,
 * usb_reset_host, usb_info_host) share: opening the board at
 * PLP_DEFAULT_VID:PLP_DEFAULT_PID, sending bytes on the bulk OUT endpoint,
 * and writing protocol messages into a buffer with pl_proto.h's
 * little-endian helpers. Each function that fails prints a message led by
 * the host's name. */
#ifndef PL_TESTS_USB_TESTHOST_H
#define PL_TESTS_USB_TESTHOST_H

#include <libusb-1.0/libusb.h>
#include <stddef.h>
#include <stdint.h>

/* libusb_init, then opens the board; claims interface 0 when claim is set.
 * NULL (with *ctx released) on failure. */
libusb_device_handle *th_open(libusb_context **ctx, const char *who, int claim);

/* Releases interface 0 when claimed, closes h and exits ctx. */
void th_close(libusb_context *ctx, libusb_device_handle *h, int claimed);

/* A host's main: opens the board (claiming interface 0 when claim is set),
 * runs body on it and closes it. body's result, or open_failed when the board
 * cannot be opened. */
int th_main(const char *who, int claim, int open_failed, int (*body)(libusb_device_handle *h));

/* One bulk OUT transfer of n bytes (2 s timeout); 0 when all n were sent. */
int th_send(libusb_device_handle *h, const char *who, const uint8_t *p, int n);

/* Writes a message header at o (PLP_HDR_BYTES); returns o + PLP_HDR_BYTES. */
uint8_t *th_hdr(uint8_t *o, unsigned type, uint32_t length);

/* Whole messages (header and payload); each returns the byte after it. */
uint8_t *th_frame_begin(uint8_t *o, unsigned width, unsigned height, unsigned format);
uint8_t *th_line(uint8_t *o, unsigned y, unsigned span_count);
/* The SPAN header and x, length; the caller writes pixel_bytes after it. */
uint8_t *th_span(uint8_t *o, unsigned x, unsigned length, uint32_t pixel_bytes);

#endif
