/* transport.h - how the host reaches a display board: a small core over one
 * backend table per kind of link, as libusb's core over its OS backends.
 *
 *   "VID:PID", "usb:BUS:ADDR"  -> plt_backend_usb  (src/stream/transport_libusb.c, PL_HAVE_USB)
 *   "virtual", "virtual:F.png" -> plt_backend_virtual (src/stream/transport_virtual.c): the
 *                                  board core (firmware/core/plb.h) in process
 *
 * Every call returns 0 (or a byte count) or a negative enum plt_err, with a
 * detailed message in plt_t.msg. Foreign errors (libusb's, errno) are
 * translated where they arise, in the backend; nothing above sees them.
 * Every wait has a deadline: no call blocks longer than its timeout (plus the
 * bounded clean-up of a timed-out transfer).
 *
 * The core functions (plt_parse_spec, plt_open, plt_strerror) live in
 * src/stream/transport_virtual.c, the one backend always built.
 */
#ifndef PL_TRANSPORT_H
#define PL_TRANSPORT_H

#include <stddef.h>
#include <stdint.h>

#include "pl_config.h"
#include "pl_proto.h"

typedef enum plt_err {
    PLT_OK = 0,
    PLT_E_NO_DEVICE = -1,  /* no such device (or no USB at all on this machine) */
    PLT_E_ACCESS = -2,     /* the device exists but may not be opened: the udev rule */
    PLT_E_GONE = -3,       /* the device went away (unplugged mid-frame) */
    PLT_E_STALL = -4,      /* the device stalled the endpoint (halt cleared once) */
    PLT_E_TIMEOUT = -5,    /* a transfer did not complete by its deadline */
    PLT_E_IO = -6,         /* any other transfer or system failure */
    PLT_E_PROTOCOL = -7,   /* not a patchline board: bad GET_INFO, no vendor interface */
    PLT_E_NOMEM = -8,
    PLT_E_SPEC = -9,       /* a device string that is not of the syntax below */
    PLT_E_NOT_SUPPORTED = -10 /* a USB device asked for, but built without libusb */
} plt_err;

/* A short generic sentence for an error; for PLT_E_ACCESS it names the udev
 * rule and how to install it. */
const char *plt_strerror(int err);

#define PLT_CONTROL_TIMEOUT_MS 1000
#define PLT_MSG_MAX 320

/* A parsed device string:
 *   VID:PID       hexadecimal, 1 to 4 digits each, e.g. 1209:0001
 *   usb           the default board, 1209:0001
 *   usb:BUS:ADDR  decimal bus 1..255 and device address 1..127, as lsusb shows
 *   virtual[:OUT.png]  the in-process board; OUT.png receives the last frame */
typedef enum { PLT_SPEC_VIDPID, PLT_SPEC_BUSADDR, PLT_SPEC_VIRTUAL } plt_spec_kind;
typedef struct plt_spec {
    plt_spec_kind kind;
    uint16_t vid, pid;
    uint8_t bus, addr;
    const char *png;        /* virtual: points into the parsed string, or NULL */
} plt_spec_t;

/* 0 or PLT_E_SPEC. */
int plt_parse_spec(const char *s, plt_spec_t *out);

typedef struct plt plt_t;

/* The backend table. Each member's contract holds for every backend. */
typedef struct plt_backend {
    const char *name;
    /* Open the device sp names and read its GET_INFO (checked: magic,
     * version, a nonzero display and max_transfer; else PLT_E_PROTOCOL).
     * On success *out is a new transport; on failure nothing is left open and
     * msg (PLT_MSG_MAX bytes) says what and why. */
    int (*open)(const plt_spec_t *sp, plt_t **out, char *msg);
    /* The GET_INFO read at open (no I/O). Never fails after a good open. */
    int (*get_info)(plt_t *t, plp_info_t *info);
    /* Queue n stream bytes (any split of the message stream). Returns 0 once
     * the bytes are copied into a transfer buffer (the caller's buffer is free
     * at once), possibly before they reach the device; waits, with a deadline,
     * only while every buffer is in flight. After a failure every later write
     * and flush returns the same error: the device's frame is lost. */
    int (*bulk_write)(plt_t *t, const uint8_t *data, size_t n);
    /* Returns when every queued byte has been taken by the device, or
     * PLT_E_TIMEOUT after timeout_ms (the queued transfers are cancelled). */
    int (*flush)(plt_t *t, int timeout_ms);
    /* Vendor request to the board's interface (wValue 0), PLT_CONTROL_TIMEOUT_MS.
     * control_in returns the bytes received (<= len); control_out returns 0.
     * A request the board refuses is PLT_E_STALL. */
    int (*control_in)(plt_t *t, uint8_t request, uint8_t *buf, uint16_t len);
    int (*control_out)(plt_t *t, uint8_t request, const uint8_t *buf, uint16_t len);
    /* Cancel what is in flight (bounded wait), release the device, free t
     * (always). Returns 0 or the error of finishing (virtual: writing
     * OUT.png), described in msg (PLT_MSG_MAX bytes; may be NULL). */
    int (*close)(plt_t *t, char *msg);
} plt_backend_t;

/* The table of backend `label` whose members are prefix_open .. prefix_close. */
#define PLT_BACKEND_TABLE(label, prefix)                                                      \
    {                                                                                         \
        .name = label, .open = prefix##_open, .get_info = prefix##_get_info,                  \
        .bulk_write = prefix##_bulk_write, .flush = prefix##_flush,                           \
        .control_in = prefix##_control_in, .control_out = prefix##_control_out,               \
        .close = prefix##_close,                                                              \
    }

/* The part of every transport the core and callers see; backends embed it
 * first in their own state. */
struct plt {
    const plt_backend_t *be;
    char desc[96];           /* what was opened, e.g. "USB 1209:0001 at 1:4", "virtual board" */
    double link_bytes_per_s; /* bulk payload capacity of the link, 0 if none (virtual) */
    char msg[PLT_MSG_MAX];   /* detail of the last error */
};

extern const plt_backend_t plt_backend_virtual;
#if PL_HAVE_USB
extern const plt_backend_t plt_backend_usb;
#endif

/* Parse s and open it with the right backend. On failure *out is NULL and msg
 * holds the message (PLT_E_SPEC for bad syntax, PLT_E_NOT_SUPPORTED for USB
 * in a build without libusb). */
int plt_open(const char *s, plt_t **out, char *msg);

/* GET_STATUS, decoded; 0 or a negative plt_err (PLT_E_PROTOCOL: short reply). */
int plt_get_status(plt_t *t, plp_status_t *st);

/* GET_COUNTERS (PLP_REQ_GET_COUNTERS), decoded; 0 or a negative plt_err:
 * PLT_E_STALL from a board older than the request, PLT_E_PROTOCOL for a
 * reply that is not PLP_COUNTERS_BYTES long. */
typedef struct plt_counters {
    uint32_t bytes_received; /* bulk OUT stream bytes since the last PLP_REQ_RESET */
    uint32_t frames_begun;   /* FRAME_BEGIN messages taken since then */
    uint32_t bus_resets;     /* USB bus resets seen */
    uint32_t usb_errors;     /* USB-level errors (stalled requests, ...) */
} plt_counters_t;
int plt_get_counters(plt_t *t, plt_counters_t *c);

/* The virtual board's last completed frame (NULL before one): w * h pixels in
 * RGB888, the board's RGB565 expanded by bit replication (r5 -> r5 << 3 |
 * r5 >> 2, g6 -> g6 << 2 | g6 >> 4), and the same frame in its wire format
 * (*format). NULL for a transport that is not virtual. Valid until the next
 * frame or close. */
const uint8_t *plt_virtual_frame(plt_t *t, int *w, int *h, const uint8_t **wire, uint8_t *format);

#endif
