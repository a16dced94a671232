/* transport_libusb.c - the USB backend (libusb-1.0), built when PL_HAVE_USB.
 *
 * Open: the first device matching VID:PID, or the one at BUS:ADDR; its active
 * configuration's first interface of class 0xFF (vendor) with a bulk OUT
 * endpoint; the kernel driver detached if one is bound (NOT_SUPPORTED ignored)
 * and reattached at close; the interface claimed; GET_INFO read and checked.
 *
 * Bulk OUT: two transfer buffers of up to max_transfer bytes (the board's
 * GET_INFO, capped at VU_MAX_TRANSFER). A write fills the buffer that is not in
 * flight and submits it at once when the link is idle, or when it is full;
 * so while one transfer is on the wire the next one gathers lines, and under
 * load both are in flight. Every wait is libusb_handle_events_timeout_completed
 * against a deadline (no spin). Each transfer also carries a libusb timeout.
 *
 * libusb errors are translated here and nowhere else (usb_err).
 */
#include "pl_config.h"

#if PL_HAVE_USB

#include <libusb.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "stream.h"
#include "transport.h"

#define VU_MAX_TRANSFER (256u * 1024u)
#define VU_TRANSFER_TIMEOUT_MS 2000  /* one bulk transfer */
#define VU_WRITE_WAIT_MS 3000        /* a write waiting for a free buffer */
#define VU_CANCEL_WAIT_MS 1000       /* cancelled transfers coming back */
#define VU_NSLOTS 2

typedef struct vu_slot {
    struct libusb_transfer *xfer;
    uint8_t *buf;
    size_t len;      /* bytes gathered (not in flight) or submitted */
    int in_flight;
    int done;        /* set by the callback; libusb's "completed" flag */
    struct vusb *owner;
} vu_slot_t;

typedef struct vusb {
    plt_t base;
    libusb_context *ctx;
    libusb_device_handle *h;
    int iface;
    uint8_t ep_out;
    int detached;            /* we detached a kernel driver: reattach at close */
    int claimed;
    plp_info_t info;
    size_t max_xfer;
    vu_slot_t slot[VU_NSLOTS];
    int fill;                /* the slot gathering bytes (never in flight) */
    int error;               /* sticky: the first failed transfer's plt_err */
    int halt_cleared;        /* the halt was cleared once already */
} vusb_t;

/* libusb error -> plt_err (the only place that knows libusb's codes). */
static int usb_err(int e)
{
    switch (e) {
    case LIBUSB_SUCCESS: return PLT_OK;
    case LIBUSB_ERROR_NO_DEVICE: return PLT_E_GONE;
    case LIBUSB_ERROR_PIPE: return PLT_E_STALL;
    case LIBUSB_ERROR_TIMEOUT: return PLT_E_TIMEOUT;
    case LIBUSB_ERROR_ACCESS: return PLT_E_ACCESS;
    case LIBUSB_ERROR_NOT_FOUND: return PLT_E_NO_DEVICE;
    case LIBUSB_ERROR_NO_MEM: return PLT_E_NOMEM;
    default: return PLT_E_IO;
    }
}

static int xfer_status_err(enum libusb_transfer_status s)
{
    switch (s) {
    case LIBUSB_TRANSFER_COMPLETED: return PLT_OK;
    case LIBUSB_TRANSFER_TIMED_OUT: return PLT_E_TIMEOUT;
    case LIBUSB_TRANSFER_STALL: return PLT_E_STALL;
    case LIBUSB_TRANSFER_NO_DEVICE: return PLT_E_GONE;
    case LIBUSB_TRANSFER_CANCELLED: return PLT_E_TIMEOUT; /* we cancel only at a deadline */
    default: return PLT_E_IO;
    }
}

static const char *status_name(enum libusb_transfer_status s)
{
    switch (s) {
    case LIBUSB_TRANSFER_COMPLETED: return "completed short";
    case LIBUSB_TRANSFER_TIMED_OUT: return "LIBUSB_TRANSFER_TIMED_OUT";
    case LIBUSB_TRANSFER_STALL: return "LIBUSB_TRANSFER_STALL";
    case LIBUSB_TRANSFER_NO_DEVICE: return "LIBUSB_TRANSFER_NO_DEVICE";
    case LIBUSB_TRANSFER_CANCELLED: return "LIBUSB_TRANSFER_CANCELLED at the deadline";
    case LIBUSB_TRANSFER_OVERFLOW: return "LIBUSB_TRANSFER_OVERFLOW";
    default: return "LIBUSB_TRANSFER_ERROR";
    }
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

/* Set the transport's message: "DESC: what: libusb's name". */
static int fail(vusb_t *u, int rc, const char *what, int lerr)
{
    if (lerr)
        snprintf(u->base.msg, PLT_MSG_MAX, "%s: %s: %s (%s)", u->base.desc, what, plt_strerror(rc),
                 libusb_error_name(lerr));
    else
        snprintf(u->base.msg, PLT_MSG_MAX, "%s: %s: %s", u->base.desc, what, plt_strerror(rc));
    return rc;
}

static void LIBUSB_CALL on_done(struct libusb_transfer *x)
{
    vu_slot_t *s = x->user_data;
    vusb_t *u = s->owner;
    s->in_flight = 0;
    s->done = 1;
    int rc = xfer_status_err(x->status);
    if (rc == PLT_OK && x->actual_length != x->length)
        rc = PLT_E_IO; /* bulk OUT short: the device took part of it */
    if (rc && !u->error) {
        u->error = rc;
        snprintf(u->base.msg, PLT_MSG_MAX, "%s: bulk OUT transfer of %d bytes: %s (%s, %d bytes sent)",
                 u->base.desc, x->length, plt_strerror(rc), status_name(x->status), x->actual_length);
        if (rc == PLT_E_STALL && !u->halt_cleared) {
            /* Clear the halt once so the board can be used again; the frame
             * is reported lost either way. */
            u->halt_cleared = 1;
            libusb_clear_halt(u->h, u->ep_out);
        }
    }
    s->len = 0;
}

/* Handle events until *flag is set or the deadline passes: 0 or PLT_E_TIMEOUT. */
static int wait_flag(vusb_t *u, int *flag, double deadline)
{
    while (!*flag) {
        double left = deadline - now_s();
        if (left <= 0.0)
            return PLT_E_TIMEOUT;
        struct timeval tv = {(time_t)left, (long)((left - (double)(time_t)left) * 1e6)};
        int e = libusb_handle_events_timeout_completed(u->ctx, &tv, flag);
        if (e && e != LIBUSB_ERROR_INTERRUPTED && e != LIBUSB_ERROR_TIMEOUT)
            return usb_err(e);
    }
    return PLT_OK;
}

/* Reap what completed, without blocking. */
static void poll_events(vusb_t *u)
{
    struct timeval zero = {0, 0};
    libusb_handle_events_timeout_completed(u->ctx, &zero, NULL);
}

/* Cancel every transfer in flight and wait (bounded) for them to return. */
static void cancel_all(vusb_t *u)
{
    for (int k = 0; k < VU_NSLOTS; k++)
        if (u->slot[k].in_flight)
            libusb_cancel_transfer(u->slot[k].xfer);
    double deadline = now_s() + VU_CANCEL_WAIT_MS / 1000.0;
    for (int k = 0; k < VU_NSLOTS; k++)
        if (u->slot[k].in_flight)
            wait_flag(u, &u->slot[k].done, deadline);
}

static int submit(vusb_t *u, vu_slot_t *s)
{
    libusb_fill_bulk_transfer(s->xfer, u->h, u->ep_out, s->buf, (int)s->len, on_done, s, VU_TRANSFER_TIMEOUT_MS);
    s->done = 0;
    s->in_flight = 1;
    int e = libusb_submit_transfer(s->xfer);
    if (e) {
        s->in_flight = 0;
        s->done = 1;
        s->len = 0;
        u->error = usb_err(e);
        return fail(u, u->error, "submitting a bulk OUT transfer", e);
    }
    return PLT_OK;
}

static int in_flight(const vusb_t *u)
{
    int n = 0;
    for (int k = 0; k < VU_NSLOTS; k++)
        n += u->slot[k].in_flight;
    return n;
}

/* The filling slot goes out; afterwards fill is a slot not in flight (waited
 * for, with a deadline, when both are). */
static int send_fill(vusb_t *u)
{
    vu_slot_t *s = &u->slot[u->fill];
    if (s->len) {
        int rc = submit(u, s);
        if (rc)
            return rc;
    }
    int other = (u->fill + 1) % VU_NSLOTS;
    vu_slot_t *o = &u->slot[other];
    if (o->in_flight) {
        int rc = wait_flag(u, &o->done, now_s() + VU_WRITE_WAIT_MS / 1000.0);
        if (rc) {
            cancel_all(u);
            if (!u->error) {
                u->error = rc;
                fail(u, rc, "waiting for a bulk OUT transfer", 0);
            }
            return u->error;
        }
        if (u->error)
            return u->error;
    }
    u->fill = other;
    return PLT_OK;
}

static int vu_bulk_write(plt_t *t, const uint8_t *data, size_t n)
{
    vusb_t *u = (vusb_t *)t;
    if (u->error)
        return u->error;
    poll_events(u);
    while (n) {
        vu_slot_t *s = &u->slot[u->fill];
        size_t k = u->max_xfer - s->len;
        if (k > n)
            k = n;
        memcpy(s->buf + s->len, data, k);
        s->len += k;
        data += k;
        n -= k;
        /* Full, or the link idle: send now. */
        if (s->len == u->max_xfer || !in_flight(u)) {
            int rc = send_fill(u);
            if (rc)
                return rc;
        }
        if (u->error)
            return u->error;
    }
    return PLT_OK;
}

static int vu_flush(plt_t *t, int timeout_ms)
{
    vusb_t *u = (vusb_t *)t;
    if (u->error)
        return u->error;
    vu_slot_t *s = &u->slot[u->fill];
    if (s->len) {
        /* fill is never in flight, so this submits without waiting */
        int rc = submit(u, s);
        if (rc)
            return rc;
        u->fill = (u->fill + 1) % VU_NSLOTS; /* may be in flight: waited for below */
    }
    double deadline = now_s() + timeout_ms / 1000.0;
    for (int k = 0; k < VU_NSLOTS; k++) {
        if (!u->slot[k].in_flight)
            continue;
        int rc = wait_flag(u, &u->slot[k].done, deadline);
        if (rc) {
            cancel_all(u);
            if (!u->error) {
                u->error = rc;
                snprintf(u->base.msg, PLT_MSG_MAX, "%s: the board did not take the frame within %d ms: %s",
                         u->base.desc, timeout_ms, plt_strerror(rc));
            }
            return u->error;
        }
    }
    /* fill must not be in flight for the next write */
    if (u->slot[u->fill].in_flight)
        u->fill = (u->fill + 1) % VU_NSLOTS;
    return u->error;
}

/* One vendor control transfer of the interface; the bytes moved, or the
 * failure (recorded, naming the request and its direction). */
static int vu_control(vusb_t *u, uint8_t type, uint8_t request, uint8_t *buf, uint16_t len)
{
    int e = libusb_control_transfer(u->h, type, request, 0, (uint16_t)u->iface, buf, len, PLT_CONTROL_TIMEOUT_MS);
    if (e < 0) {
        char what[48];
        snprintf(what, sizeof what, "control request %u (%s)", request, type == PLP_REQ_TYPE_IN ? "IN" : "OUT");
        return fail(u, usb_err(e), what, e);
    }
    return e;
}

static int vu_control_in(plt_t *t, uint8_t request, uint8_t *buf, uint16_t len)
{
    return vu_control((vusb_t *)t, PLP_REQ_TYPE_IN, request, buf, len);
}

static int vu_control_out(plt_t *t, uint8_t request, const uint8_t *buf, uint16_t len)
{
    vusb_t *u = (vusb_t *)t;
    uint8_t tmp[64];
    if (len > sizeof tmp)
        return fail(u, PLT_E_IO, "control request too long", 0);
    if (len)
        memcpy(tmp, buf, len); /* libusb takes a non-const buffer */
    int e = vu_control(u, PLP_REQ_TYPE_OUT, request, tmp, len);
    return e < 0 ? e : PLT_OK;
}

static int vu_get_info(plt_t *t, plp_info_t *info)
{
    *info = ((vusb_t *)t)->info;
    return PLT_OK;
}

static int vu_close(plt_t *t, char *msg)
{
    (void)msg;
    vusb_t *u = (vusb_t *)t;
    int leak = 0;
    if (u->h) {
        cancel_all(u);
        leak = in_flight(u); /* still owned by libusb: do not free them */
    }
    for (int k = 0; k < VU_NSLOTS; k++) {
        if (u->slot[k].in_flight)
            continue;
        if (u->slot[k].xfer)
            libusb_free_transfer(u->slot[k].xfer);
        free(u->slot[k].buf);
    }
    if (u->h) {
        if (u->claimed)
            libusb_release_interface(u->h, u->iface);
        if (u->detached)
            libusb_attach_kernel_driver(u->h, u->iface);
        libusb_close(u->h);
    }
    if (u->ctx && !leak)
        libusb_exit(u->ctx);
    free(u);
    return PLT_OK;
}

/* The device sp names, referenced (libusb_unref_device), or NULL. */
static libusb_device *find_device(vusb_t *u, const plt_spec_t *sp, int *matches)
{
    libusb_device **list = NULL, *found = NULL;
    ssize_t n = libusb_get_device_list(u->ctx, &list);
    *matches = 0;
    for (ssize_t i = 0; i < n; i++) {
        libusb_device *dev = list[i];
        int hit;
        if (sp->kind == PLT_SPEC_BUSADDR) {
            hit = libusb_get_bus_number(dev) == sp->bus && libusb_get_device_address(dev) == sp->addr;
        } else {
            struct libusb_device_descriptor dd;
            hit = libusb_get_device_descriptor(dev, &dd) == 0 && dd.idVendor == sp->vid && dd.idProduct == sp->pid;
        }
        if (hit && !(*matches)++)
            found = libusb_ref_device(dev);
    }
    if (n >= 0)
        libusb_free_device_list(list, 1);
    return found;
}

/* The vendor interface and its bulk OUT endpoint: 0 or PLT_E_PROTOCOL. */
static int find_endpoint(vusb_t *u, libusb_device *dev)
{
    struct libusb_config_descriptor *cfg = NULL;
    int e = libusb_get_active_config_descriptor(dev, &cfg);
    if (e && e != LIBUSB_ERROR_NO_DEVICE) /* e.g. not configured yet: the first one */
        e = libusb_get_config_descriptor(dev, 0, &cfg);
    if (e)
        return fail(u, usb_err(e), "reading the configuration descriptor", e);
    int rc = PLT_E_PROTOCOL;
    for (int i = 0; i < cfg->bNumInterfaces && rc; i++) {
        if (cfg->interface[i].num_altsetting < 1)
            continue;
        const struct libusb_interface_descriptor *id = &cfg->interface[i].altsetting[0];
        if (id->bInterfaceClass != LIBUSB_CLASS_VENDOR_SPEC)
            continue;
        for (int k = 0; k < id->bNumEndpoints; k++) {
            const struct libusb_endpoint_descriptor *ep = &id->endpoint[k];
            if ((ep->bmAttributes & LIBUSB_TRANSFER_TYPE_MASK) == LIBUSB_TRANSFER_TYPE_BULK &&
                (ep->bEndpointAddress & LIBUSB_ENDPOINT_DIR_MASK) == LIBUSB_ENDPOINT_OUT) {
                u->iface = id->bInterfaceNumber;
                u->ep_out = ep->bEndpointAddress;
                rc = PLT_OK;
                break;
            }
        }
    }
    libusb_free_config_descriptor(cfg);
    if (rc)
        snprintf(u->base.msg, PLT_MSG_MAX, "%s: no vendor-class (0xFF) interface with a bulk OUT endpoint: %s",
                 u->base.desc, plt_strerror(rc));
    return rc;
}

static double link_capacity(libusb_device *dev)
{
    /* Bulk payload a link can carry at best: full speed 19 x 64 B a 1 ms
     * frame; high speed 13 x 512 B a 125 us microframe. */
    switch (libusb_get_device_speed(dev)) {
    case LIBUSB_SPEED_FULL: return 19.0 * 64.0 * 1000.0;
    case LIBUSB_SPEED_HIGH: return 13.0 * 512.0 * 8000.0;
    case LIBUSB_SPEED_SUPER: return 400e6;
    default: return 0.0;
    }
}

static int vu_open(const plt_spec_t *sp, plt_t **out, char *msg)
{
    vusb_t *u = calloc(1, sizeof *u);
    if (!u) {
        snprintf(msg, PLT_MSG_MAX, "USB: out of memory");
        return PLT_E_NOMEM;
    }
    u->base.be = &plt_backend_usb;
    if (sp->kind == PLT_SPEC_BUSADDR)
        snprintf(u->base.desc, sizeof u->base.desc, "USB device at bus %u address %u", sp->bus, sp->addr);
    else
        snprintf(u->base.desc, sizeof u->base.desc, "USB device %04x:%04x", sp->vid, sp->pid);
    int rc = PLT_OK, e = libusb_init(&u->ctx);
    libusb_device *dev = NULL;
    if (e) {
        /* No usbfs at all (a machine or container without USB). */
        u->ctx = NULL;
        rc = PLT_E_NO_DEVICE;
        snprintf(u->base.msg, PLT_MSG_MAX, "no device: %s not found: USB is not available here (libusb_init: %s)",
                 u->base.desc, libusb_error_name(e));
        goto out;
    }
    int matches;
    dev = find_device(u, sp, &matches);
    if (!dev) {
        rc = PLT_E_NO_DEVICE;
        snprintf(u->base.msg, PLT_MSG_MAX, "no device: %s not found (is the board plugged in? lsusb lists devices)",
                 u->base.desc);
        goto out;
    }
    {
        struct libusb_device_descriptor dd;
        if (libusb_get_device_descriptor(dev, &dd) == 0)
            snprintf(u->base.desc, sizeof u->base.desc, "USB device %04x:%04x at usb:%u:%u", dd.idVendor,
                     dd.idProduct, libusb_get_bus_number(dev), libusb_get_device_address(dev));
    }
    u->base.link_bytes_per_s = link_capacity(dev);
    if ((e = libusb_open(dev, &u->h))) {
        u->h = NULL;
        rc = fail(u, usb_err(e), "opening", e);
        goto out;
    }
    if ((rc = find_endpoint(u, dev)))
        goto out;
    e = libusb_kernel_driver_active(u->h, u->iface);
    if (e == 1) {
        e = libusb_detach_kernel_driver(u->h, u->iface);
        if (e && e != LIBUSB_ERROR_NOT_FOUND && e != LIBUSB_ERROR_NOT_SUPPORTED) {
            rc = fail(u, usb_err(e), "detaching the kernel driver", e);
            goto out;
        }
        u->detached = e == 0;
    } else if (e < 0 && e != LIBUSB_ERROR_NOT_SUPPORTED) {
        rc = fail(u, usb_err(e), "querying the kernel driver", e);
        goto out;
    }
    if ((e = libusb_claim_interface(u->h, u->iface))) {
        rc = fail(u, usb_err(e) == PLT_E_NO_DEVICE ? PLT_E_GONE : usb_err(e), "claiming the interface", e);
        goto out;
    }
    u->claimed = 1;
    uint8_t buf[PLP_INFO_BYTES];
    int n = vu_control_in(&u->base, PLP_REQ_GET_INFO, buf, sizeof buf);
    if (n < 0) {
        rc = n;
        goto out;
    }
    if (pls_info_decode(buf, n, &u->info)) {
        rc = PLT_E_PROTOCOL;
        snprintf(u->base.msg, PLT_MSG_MAX, "%s: bad GET_INFO (%d bytes; magic, version, size or max_transfer): %s",
                 u->base.desc, n, plt_strerror(rc));
        goto out;
    }
    u->max_xfer = u->info.max_transfer < VU_MAX_TRANSFER ? u->info.max_transfer : VU_MAX_TRANSFER;
    for (int k = 0; k < VU_NSLOTS; k++) {
        u->slot[k].owner = u;
        u->slot[k].done = 1;
        u->slot[k].xfer = libusb_alloc_transfer(0);
        u->slot[k].buf = malloc(u->max_xfer);
        if (!u->slot[k].xfer || !u->slot[k].buf) {
            rc = PLT_E_NOMEM;
            snprintf(u->base.msg, PLT_MSG_MAX, "%s: out of memory for the transfer buffers", u->base.desc);
            goto out;
        }
    }
out:
    if (dev)
        libusb_unref_device(dev);
    if (rc) {
        snprintf(msg, PLT_MSG_MAX, "%s", u->base.msg);
        vu_close(&u->base, NULL);
        return rc;
    }
    *out = &u->base;
    return PLT_OK;
}

const plt_backend_t plt_backend_usb = PLT_BACKEND_TABLE("usb", vu);

#endif /* PL_HAVE_USB */
