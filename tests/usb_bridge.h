/* usb_bridge.h - the umockdev-to-device bridge (docs/firmware-e2e.md):
 *
 *   patchline -> libusb -> umockdev preload -> (socket) -> this bridge
 *     -> (pipe, one line a request) -> device process: serve.mjs running the
 *        firmware in rp2040js, or tests/plb_linedev
 *
 * ub_dev_* talk to a device process that speaks CONTRACT 2 (the runner's line
 * protocol) on its stdin/stdout. ub_bridge_* build a umockdev testbed whose
 * USB device has the descriptors the device process reported in its READY
 * line, and forward each usbdevfs URB to it: control -> CTRL, bulk OUT ->
 * BULKOUT, bulk IN -> BULKIN, USBDEVFS_RESET -> RESET. A STALL completes the
 * URB with -EPIPE; a TIMEOUT leaves it in flight, so libusb times out and
 * discards it (reaped with -ENOENT), as with a silent real device.
 *
 * Test-harness code: a failure of the device process (death, a garbled reply,
 * no reply within UB_REPLY_TIMEOUT_S) is reported, never hangs the caller.
 */
#ifndef PL_USB_BRIDGE_H
#define PL_USB_BRIDGE_H

#include <stddef.h>
#include <stdint.h>
#include <sys/types.h>

#include "usbdevfs_mock.h"

#define UB_REPLY_TIMEOUT_S 120 /* wall time the device process may take for one reply */
#define UB_MSG_MAX 512
#define UB_LINE_MAX (1u << 20) /* longest reply line accepted */

typedef struct ub_dev {
    pid_t pid;
    int to_fd, from_fd;       /* its stdin, its stdout */
    char *line;               /* the last reply, NUL-terminated (owned; points into acc) */
    char *acc;                /* bytes read from the process (owned, up to UB_LINE_MAX) */
    size_t acc_len, acc_cap, acc_used; /* acc_used: bytes of acc the last reply took */
    uint8_t dev_desc[18];
    uint8_t cfg_desc[1024];
    size_t cfg_len;
    uint64_t requests;        /* lines sent */
    char msg[UB_MSG_MAX];     /* what went wrong */
} ub_dev_t;

/* Start argv[0] (PATH not searched) with argv; read and check its READY line
 * (an 18-byte device descriptor, a configuration descriptor whose
 * wTotalLength matches). 0, or -1 with msg set (the process is reaped). */
int ub_dev_spawn(ub_dev_t *d, char *const argv[]);
/* QUIT, then wait for the process (killed if it does not exit in 10 s). */
void ub_dev_close(ub_dev_t *d);

/* One request line (no newline) and its reply (in d->line, no newline).
 * 0, or -1 (process gone, no reply in time) with msg set. */
int ub_dev_request(ub_dev_t *d, const char *req);

enum { UB_OK = 0, UB_STALL = 1, UB_TIMEOUT = 2, UB_FAIL = -1 };
/* CTRL: setup packet, OUT data (n bytes) or the IN buffer (cap bytes);
 * returns UB_OK (*got: IN bytes), UB_STALL, UB_TIMEOUT or UB_FAIL. */
int ub_dev_ctrl(ub_dev_t *d, const uint8_t setup[8], const uint8_t *out, size_t n, uint8_t *in, size_t cap,
                size_t *got);
/* BULKOUT on ep 1: UB_OK (*accepted), UB_TIMEOUT or UB_FAIL. n <= 16384. */
int ub_dev_bulkout(ub_dev_t *d, const uint8_t *p, size_t n, size_t *accepted);
/* BULKIN on ep 1: UB_OK (*got), UB_TIMEOUT or UB_FAIL. */
int ub_dev_bulkin(ub_dev_t *d, uint8_t *p, size_t cap, size_t *got);
/* RESET: UB_OK or UB_FAIL. */
int ub_dev_reset(ub_dev_t *d);
/* PANEL into path: UB_OK with the size and the device's CRC of the file. */
int ub_dev_panel(ub_dev_t *d, const char *path, unsigned *w, unsigned *h, uint32_t *crc);
/* CYCLES: UB_OK with the CPU cycles so far. */
int ub_dev_cycles(ub_dev_t *d, uint64_t *cycles);
/* A vendor IN request to interface 0 (GET_INFO, GET_STATUS, GET_COUNTERS). */
int ub_dev_vendor_in(ub_dev_t *d, uint8_t request, uint8_t *in, size_t cap, size_t *got);
/* A string descriptor in ASCII (language 0x0409); UB_OK or else. */
int ub_dev_string(ub_dev_t *d, uint8_t index, char *out, size_t cap);

/* Faults the bridge can inject on bulk OUT. */
typedef enum ub_fault {
    UB_FAULT_NONE = 0,
    /* After fault_after bulk OUT bytes: the URB crossing it delivers only the
     * bytes up to fault_after, then the device gets a bus RESET and the URB
     * completes with -EPROTO (as an URB cut by a bus reset does). Once. */
    UB_FAULT_RESET,
} ub_fault_t;

typedef struct ub_bridge {
    ub_dev_t *dev;
    void *tb;                 /* UMockdevTestbed * */
    void *handler;            /* UMockdevIoctlBase * */
    um_urbs_t urbq;           /* the URBs in flight and to reap (usbdevfs_mock.h) */
    ub_fault_t fault;
    uint64_t fault_after;
    int fault_struck;
    int dev_failed;           /* a device request failed: every URB gets -EPROTO */
    /* Bench: ask the device's CYCLES before and after each BULKOUT and add
     * the difference to bulk_cycles (the CPU cycles the firmware spent
     * taking the bulk data). cycles_failed: a CYCLES request failed. */
    int measure_cycles, cycles_failed;
    uint64_t bulk_cycles;
    /* counts */
    uint64_t urbs, ctrl_urbs, bulk_out_urbs, bulk_in_urbs, resets, timeouts, stalls;
    uint64_t bulk_out_bytes;
    char msg[UB_MSG_MAX];
} ub_bridge_t;

/* The testbed with the device dev described (bus 1, address 2), its ioctl
 * handler attached. 0, or -1 with msg. */
int ub_bridge_up(ub_bridge_t *b, ub_dev_t *dev);
void ub_bridge_down(ub_bridge_t *b);

/* Run argv (argv[0] a path) under LD_PRELOAD=libumockdev-preload.so.0 while
 * serving the device; stdout and stderr captured (NUL-terminated, truncated
 * to the caps). Returns the exit status, 128 + signal, or 124 when the
 * watchdog (watchdog_s of wall time) killed it; -1 if it could not start. */
int ub_run_preloaded(ub_bridge_t *b, const char *const *argv, char *out, size_t outcap, char *err, size_t errcap,
                     int watchdog_s);

#endif
