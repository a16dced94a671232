/* usb_bridge.c - see usb_bridge.h. */
#include "usb_bridge.h"

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <linux/usbdevice_fs.h>
#include <umockdev.h>

#include "fileio.h"
#include "line_hex.h"
#include "usbdevfs_mock.h"

#define UB_SYSFS "/sys/devices/usb1/1-1"

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

/* ------------------------------------------------------------- hex */

/* "-" or hex of at most cap bytes: the count, or -1 (also for an empty field). */
static long unhex(const char *s, size_t len, uint8_t *out, size_t cap)
{
    return len ? line_unhex(s, len, out, cap) : -1;
}

static char *tohex(char *o, const uint8_t *p, size_t n)
{
    static const char dig[] = "0123456789abcdef";
    if (!n)
        *o++ = '-';
    for (size_t i = 0; i < n; i++) {
        *o++ = dig[p[i] >> 4];
        *o++ = dig[p[i] & 15];
    }
    *o = 0;
    return o;
}

/* ------------------------------------------------------ the device process */

__attribute__((format(printf, 2, 3))) static int fail(ub_dev_t *d, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(d->msg, sizeof d->msg, fmt, ap);
    va_end(ap);
    return -1;
}

/* The next line from the process into d->line: 0 or -1. */
static int read_line(ub_dev_t *d, double deadline)
{
    if (d->acc_used) { /* drop the previous reply */
        memmove(d->acc, d->acc + d->acc_used, d->acc_len - d->acc_used);
        d->acc_len -= d->acc_used;
        d->acc_used = 0;
    }
    for (;;) {
        char *nl = d->acc ? memchr(d->acc, '\n', d->acc_len) : NULL;
        if (nl) {
            *nl = 0;
            if (nl > d->acc && nl[-1] == '\r')
                nl[-1] = 0;
            d->line = d->acc;
            d->acc_used = (size_t)(nl - d->acc) + 1;
            return 0;
        }
        if (d->acc_len + 65536 > d->acc_cap) {
            if (d->acc_cap >= UB_LINE_MAX)
                return fail(d, "device process: a reply line longer than 1 MiB");
            size_t cap = d->acc_cap ? 2 * d->acc_cap : 131072;
            char *p = realloc(d->acc, cap);
            if (!p)
                return fail(d, "device process: out of memory");
            d->acc = p;
            d->acc_cap = cap;
        }
        double left = deadline - now_s();
        if (left <= 0)
            return fail(d, "device process: no reply within the time limit");
        struct pollfd pf = {d->from_fd, POLLIN, 0};
        int r = poll(&pf, 1, (int)(left * 1000.0) + 1);
        if (r < 0 && errno == EINTR)
            continue;
        if (r <= 0)
            continue;
        ssize_t n = read(d->from_fd, d->acc + d->acc_len, d->acc_cap - d->acc_len - 1);
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0)
            return fail(d, "device process: it exited (end of its output)");
        d->acc_len += (size_t)n;
    }
}

int ub_dev_spawn(ub_dev_t *d, char *const argv[])
{
    memset(d, 0, sizeof *d);
    d->pid = -1;
    d->to_fd = d->from_fd = -1;
    signal(SIGPIPE, SIG_IGN); /* a dead device is an error reply, not a signal */
    int in[2], out[2];
    if (pipe(in))
        return fail(d, "device process: pipe: %s", strerror(errno));
    if (pipe(out)) {
        close(in[0]);
        close(in[1]);
        return fail(d, "device process: pipe: %s", strerror(errno));
    }
    pid_t pid = fork();
    if (pid < 0) {
        close(in[0]), close(in[1]), close(out[0]), close(out[1]);
        return fail(d, "device process: fork: %s", strerror(errno));
    }
    if (pid == 0) {
        dup2(in[0], 0);
        dup2(out[1], 1);
        close(in[0]), close(in[1]), close(out[0]), close(out[1]);
        execv(argv[0], argv);
        fprintf(stderr, "usb_bridge: cannot run %s: %s\n", argv[0], strerror(errno));
        _exit(127);
    }
    close(in[0]);
    close(out[1]);
    fcntl(in[1], F_SETFD, FD_CLOEXEC);
    fcntl(out[0], F_SETFD, FD_CLOEXEC);
    d->pid = pid;
    d->to_fd = in[1];
    d->from_fd = out[0];
    if (read_line(d, now_s() + UB_REPLY_TIMEOUT_S))
        goto bad;
    if (strncmp(d->line, "READY ", 6)) {
        snprintf(d->msg, sizeof d->msg, "device process: it did not start: '%.400s'", d->line);
        goto bad;
    }
    const char *a = d->line + 6, *sp = strchr(a, ' ');
    if (!sp || unhex(a, (size_t)(sp - a), d->dev_desc, sizeof d->dev_desc) != 18 || d->dev_desc[0] != 18 ||
        d->dev_desc[1] != 1) {
        fail(d, "device process: READY without an 18-byte device descriptor");
        goto bad;
    }
    long n = unhex(sp + 1, strlen(sp + 1), d->cfg_desc, sizeof d->cfg_desc);
    if (n < 9 || d->cfg_desc[1] != 2 || (d->cfg_desc[2] | d->cfg_desc[3] << 8) != n) {
        fail(d, "device process: READY without a whole configuration descriptor");
        goto bad;
    }
    d->cfg_len = (size_t)n;
    return 0;
bad:;
    char keep[UB_MSG_MAX];
    memcpy(keep, d->msg, sizeof keep);
    ub_dev_close(d);
    memcpy(d->msg, keep, sizeof keep);
    return -1;
}

void ub_dev_close(ub_dev_t *d)
{
    if (d->pid > 0) {
        if (d->to_fd >= 0 && write(d->to_fd, "QUIT\n", 5) == 5)
            (void)read_line(d, now_s() + 10.0);
        if (d->to_fd >= 0)
            close(d->to_fd); /* EOF: the runner exits */
        d->to_fd = -1;
        double deadline = now_s() + 10.0;
        int st;
        while (waitpid(d->pid, &st, WNOHANG) == 0) {
            if (now_s() > deadline) {
                kill(d->pid, SIGKILL);
                waitpid(d->pid, &st, 0);
                break;
            }
            nanosleep(&(struct timespec){0, 10000000}, NULL);
        }
        d->pid = -1;
    }
    if (d->to_fd >= 0)
        close(d->to_fd);
    if (d->from_fd >= 0)
        close(d->from_fd);
    d->to_fd = d->from_fd = -1;
    free(d->acc);
    d->acc = d->line = NULL;
    d->acc_len = d->acc_cap = d->acc_used = 0;
}

int ub_dev_request(ub_dev_t *d, const char *req)
{
    if (d->pid <= 0 || d->to_fd < 0)
        return fail(d, "device process: not running");
    size_t n = strlen(req);
    const char *p = req;
    int nl = 0;
    while (n || !nl) {
        if (!n) {
            p = "\n";
            n = 1;
            nl = 1;
        }
        ssize_t w = write(d->to_fd, p, n);
        if (w < 0 && errno == EINTR)
            continue;
        if (w <= 0)
            return fail(d, "device process: cannot send a request: %s", strerror(errno));
        p += w;
        n -= (size_t)w;
    }
    d->requests++;
    return read_line(d, now_s() + UB_REPLY_TIMEOUT_S);
}

/* "OK <hex or ->" -> bytes, UB_TIMEOUT, UB_STALL, or UB_FAIL (msg set). */
static int reply_data(ub_dev_t *d, const char *what, uint8_t *in, size_t cap, size_t *got)
{
    if (got)
        *got = 0;
    if (!strcmp(d->line, "TIMEOUT"))
        return UB_TIMEOUT;
    if (!strcmp(d->line, "STALL"))
        return UB_STALL;
    if (!strcmp(d->line, "OK")) /* "OK -" by CONTRACT 2; a bare OK means no data too */
        return UB_OK;
    if (!strncmp(d->line, "OK ", 3)) {
        long n = unhex(d->line + 3, strlen(d->line + 3), in, cap);
        if (n >= 0) {
            if (got)
                *got = (size_t)n;
            return UB_OK;
        }
    }
    snprintf(d->msg, sizeof d->msg, "device process: %s: unexpected reply '%.300s'", what, d->line);
    return UB_FAIL;
}

int ub_dev_ctrl(ub_dev_t *d, const uint8_t setup[8], const uint8_t *out, size_t n, uint8_t *in, size_t cap,
                size_t *got)
{
    char *req = malloc(32 + 2 * n);
    if (!req)
        return fail(d, "out of memory");
    char *o = req + sprintf(req, "CTRL ");
    o = tohex(o, setup, 8);
    *o++ = ' ';
    tohex(o, out, n);
    int rc = ub_dev_request(d, req);
    free(req);
    if (rc)
        return UB_FAIL;
    uint8_t none[1];
    return reply_data(d, "CTRL", in ? in : none, in ? cap : 0, got);
}

int ub_dev_bulkout(ub_dev_t *d, const uint8_t *p, size_t n, size_t *accepted)
{
    *accepted = 0;
    char *req = malloc(32 + 2 * n);
    if (!req)
        return fail(d, "out of memory");
    tohex(req + sprintf(req, "BULKOUT 1 "), p, n);
    int rc = ub_dev_request(d, req);
    free(req);
    if (rc)
        return UB_FAIL;
    if (!strcmp(d->line, "TIMEOUT"))
        return UB_TIMEOUT;
    char *e;
    unsigned long v;
    if (!strncmp(d->line, "OK ", 3) && (v = strtoul(d->line + 3, &e, 10), !*e && e != d->line + 3) && v <= n) {
        *accepted = v;
        return UB_OK;
    }
    snprintf(d->msg, sizeof d->msg, "device process: BULKOUT: unexpected reply '%.300s'", d->line);
    return UB_FAIL;
}

int ub_dev_bulkin(ub_dev_t *d, uint8_t *p, size_t cap, size_t *got)
{
    char req[48];
    snprintf(req, sizeof req, "BULKIN 1 %zu", cap);
    if (ub_dev_request(d, req))
        return UB_FAIL;
    int rc = reply_data(d, "BULKIN", p, cap, got);
    return rc == UB_STALL ? UB_FAIL : rc;
}

int ub_dev_reset(ub_dev_t *d)
{
    if (ub_dev_request(d, "RESET"))
        return UB_FAIL;
    if (!strcmp(d->line, "OK"))
        return UB_OK;
    snprintf(d->msg, sizeof d->msg, "device process: RESET: '%.300s'", d->line);
    return UB_FAIL;
}

int ub_dev_panel(ub_dev_t *d, const char *path, unsigned *w, unsigned *h, uint32_t *crc)
{
    char req[1100];
    if (strlen(path) > 1000 || strchr(path, ' ') || strchr(path, '\n'))
        return fail(d, "PANEL: unusable path %.200s", path);
    snprintf(req, sizeof req, "PANEL %s", path);
    if (ub_dev_request(d, req))
        return UB_FAIL;
    unsigned c;
    char tail;
    if (sscanf(d->line, "OK %u %u %8x%c", w, h, &c, &tail) == 3) {
        *crc = c;
        return UB_OK;
    }
    snprintf(d->msg, sizeof d->msg, "device process: PANEL: '%.300s'", d->line);
    return UB_FAIL;
}

int ub_dev_cycles(ub_dev_t *d, uint64_t *cycles)
{
    if (ub_dev_request(d, "CYCLES"))
        return UB_FAIL;
    unsigned long long v;
    char tail;
    if (sscanf(d->line, "OK %llu%c", &v, &tail) == 1) {
        *cycles = v;
        return UB_OK;
    }
    snprintf(d->msg, sizeof d->msg, "device process: CYCLES: '%.300s'", d->line);
    return UB_FAIL;
}

int ub_dev_vendor_in(ub_dev_t *d, uint8_t request, uint8_t *in, size_t cap, size_t *got)
{
    uint8_t s[8] = {0xC1, request, 0, 0, 0, 0, (uint8_t)cap, (uint8_t)(cap >> 8)};
    return ub_dev_ctrl(d, s, NULL, 0, in, cap, got);
}

int ub_dev_string(ub_dev_t *d, uint8_t index, char *out, size_t cap)
{
    uint8_t s[8] = {0x80, 6, index, 3, 0x09, 0x04, 255, 0}, b[255];
    size_t n;
    out[0] = 0;
    int rc = ub_dev_ctrl(d, s, NULL, 0, b, sizeof b, &n);
    if (rc)
        return rc;
    if (n < 2 || b[1] != 3 || b[0] != n || n % 2)
        return fail(d, "string descriptor: malformed");
    size_t k = 0;
    for (size_t i = 2; i + 1 < n && k + 1 < cap; i += 2)
        out[k++] = b[i + 1] || b[i] > 0x7E || b[i] < 0x20 ? '?' : (char)b[i];
    out[k] = 0;
    return UB_OK;
}

/* ------------------------------------- usbdevfs, both mocks (usbdevfs_mock.h) */

static int cmp_addr(const void *data, const void *addr)
{
    return ((const UMockdevIoctlData *)data)->client_addr != (gulong)addr;
}

struct usbdevfs_urb *um_submitted(UMockdevIoctlData *arg, UMockdevIoctlData **ud, UMockdevIoctlData **buf)
{
    *ud = umockdev_ioctl_data_resolve(arg, 0, sizeof(struct usbdevfs_urb), NULL);
    struct usbdevfs_urb *urb = (struct usbdevfs_urb *)(*ud)->data;
    *buf = umockdev_ioctl_data_resolve(*ud, G_STRUCT_OFFSET(struct usbdevfs_urb, buffer), urb->buffer_length, NULL);
    return urb;
}

gboolean um_ioctl(um_urbs_t *q, UMockdevIoctlClient *client, gulong request, UMockdevIoctlData *arg, int gone)
{
    switch (request) {
    case USBDEVFS_GET_CAPABILITIES: {
        UMockdevIoctlData *d = umockdev_ioctl_data_resolve(arg, 0, sizeof(guint32), NULL);
        *(guint32 *)d->data = USBDEVFS_CAP_BULK_CONTINUATION | USBDEVFS_CAP_NO_PACKET_SIZE_LIM |
                              USBDEVFS_CAP_REAP_AFTER_DISCONNECT | USBDEVFS_CAP_ZERO_PACKET;
        g_object_unref(d);
        umockdev_ioctl_client_complete(client, 0, 0);
        return TRUE;
    }
    case USBDEVFS_CLAIMINTERFACE:
    case USBDEVFS_RELEASEINTERFACE:
    case USBDEVFS_CLEAR_HALT:
    case USBDEVFS_RESETEP:
    case USBDEVFS_SETCONFIGURATION:
        umockdev_ioctl_client_complete(client, 0, 0);
        return TRUE;
    case USBDEVFS_GETDRIVER:
    case USBDEVFS_IOCTL:
        umockdev_ioctl_client_complete(client, -1, ENODATA);
        return TRUE;
    case USBDEVFS_REAPURB:
    case USBDEVFS_REAPURBNDELAY: {
        GList **from = q->discarded ? &q->discarded : q->done ? &q->done : NULL;
        if (!from) {
            umockdev_ioctl_client_complete(client, -1, gone ? ENODEV : EAGAIN);
            return TRUE;
        }
        UMockdevIoctlData *ud = (*from)->data;
        if (from == &q->discarded)
            ((struct usbdevfs_urb *)ud->data)->status = -ENOENT;
        *from = g_list_delete_link(*from, *from);
        UMockdevIoctlData *p = umockdev_ioctl_data_resolve(arg, 0, sizeof(gpointer), NULL);
        umockdev_ioctl_data_set_ptr(p, 0, ud);
        g_object_unref(p);
        g_object_unref(ud);
        umockdev_ioctl_client_complete(client, 0, 0);
        return TRUE;
    }
    case USBDEVFS_DISCARDURB: {
        GList *l = g_list_find_custom(q->flying, *(void **)arg->data, cmp_addr);
        if (l) {
            q->discarded = g_list_append(q->discarded, l->data);
            q->flying = g_list_delete_link(q->flying, l);
            umockdev_ioctl_client_complete(client, 0, 0);
        } else {
            umockdev_ioctl_client_complete(client, -1, EINVAL);
        }
        return TRUE;
    }
    default:
        return FALSE;
    }
}

void um_urbs_free(um_urbs_t *q)
{
    g_list_free_full(q->done, g_object_unref);
    g_list_free_full(q->flying, g_object_unref);
    g_list_free_full(q->discarded, g_object_unref);
    memset(q, 0, sizeof *q);
}

/* ----------------------------------------------------------- the bridge */

static void queue(GList **l, UMockdevIoctlData *ud) { *l = g_list_append(*l, ud); }

/* Forward one URB; returns 1 if it completed (done), 0 if it stays in flight. */
static int forward(ub_bridge_t *b, struct usbdevfs_urb *urb, UMockdevIoctlData *buf)
{
    ub_dev_t *d = b->dev;
    int rc = UB_FAIL;
    size_t got = 0;
    urb->status = 0;
    urb->actual_length = 0;
    if (b->dev_failed) {
        urb->status = -EPROTO;
        return 1;
    }
    if (urb->type == USBDEVFS_URB_TYPE_CONTROL) {
        b->ctrl_urbs++;
        uint8_t *s = buf->data;
        size_t wlen = (size_t)(s[6] | s[7] << 8);
        if (urb->buffer_length < 8 || wlen > (size_t)urb->buffer_length - 8) {
            urb->status = -EINVAL;
            return 1;
        }
        if (s[0] & 0x80) {
            rc = ub_dev_ctrl(d, s, NULL, 0, s + 8, wlen, &got);
        } else {
            rc = ub_dev_ctrl(d, s, s + 8, wlen, NULL, 0, &got);
            got = wlen; /* an OUT data stage is taken whole */
        }
    } else if (urb->type == USBDEVFS_URB_TYPE_BULK && urb->endpoint == 0x01) {
        b->bulk_out_urbs++;
        size_t n = (size_t)urb->buffer_length;
        if (b->fault == UB_FAULT_RESET && !b->fault_struck && b->bulk_out_bytes + n > b->fault_after) {
            size_t part = (size_t)(b->fault_after - b->bulk_out_bytes);
            b->fault_struck = 1;
            size_t acc = 0;
            rc = part ? ub_dev_bulkout(d, buf->data, part, &acc) : UB_OK;
            b->bulk_out_bytes += acc;
            if (rc == UB_OK)
                rc = ub_dev_reset(d);
            if (rc == UB_OK) {
                b->resets++;
                urb->status = -EPROTO; /* the bus reset cut the transfer */
                urb->actual_length = (int)acc;
                return 1;
            }
        } else {
            uint64_t c0 = 0, c1 = 0;
            if (b->measure_cycles && ub_dev_cycles(d, &c0) != UB_OK)
                b->cycles_failed = 1;
            rc = ub_dev_bulkout(d, buf->data, n, &got);
            b->bulk_out_bytes += got;
            if (b->measure_cycles && rc == UB_OK) {
                if (ub_dev_cycles(d, &c1) != UB_OK || c1 < c0)
                    b->cycles_failed = 1;
                else
                    b->bulk_cycles += c1 - c0;
            }
        }
    } else if (urb->type == USBDEVFS_URB_TYPE_BULK && urb->endpoint == 0x81) {
        b->bulk_in_urbs++;
        rc = ub_dev_bulkin(d, buf->data, (size_t)urb->buffer_length, &got);
    } else {
        urb->status = -EINVAL;
        return 1;
    }
    switch (rc) {
    case UB_OK: urb->actual_length = (int)got; return 1;
    case UB_STALL: b->stalls++; urb->status = -EPIPE; return 1;
    case UB_TIMEOUT: b->timeouts++; return 0;
    default:
        b->dev_failed = 1;
        snprintf(b->msg, sizeof b->msg, "%s", d->msg);
        fprintf(stderr, "usb_bridge: %s\n", d->msg);
        urb->status = -EPROTO;
        return 1;
    }
}

static gboolean on_ioctl(UMockdevIoctlBase *h, UMockdevIoctlClient *client, gpointer user)
{
    (void)h;
    ub_bridge_t *b = user;
    gulong request = umockdev_ioctl_client_get_request(client);
    UMockdevIoctlData *arg = umockdev_ioctl_client_get_arg(client);
    switch (request) {
    case USBDEVFS_RESET: {
        int rc = b->dev_failed ? UB_FAIL : ub_dev_reset(b->dev);
        b->resets += rc == UB_OK;
        umockdev_ioctl_client_complete(client, rc == UB_OK ? 0 : -1, rc == UB_OK ? 0 : EIO);
        return TRUE;
    }
    case USBDEVFS_SUBMITURB: {
        UMockdevIoctlData *ud, *buf;
        struct usbdevfs_urb *urb = um_submitted(arg, &ud, &buf);
        b->urbs++;
        if (!buf) {
            g_object_unref(ud);
            umockdev_ioctl_client_complete(client, -1, EINVAL);
            return TRUE;
        }
        if (forward(b, urb, buf))
            queue(&b->urbq.done, ud);
        else
            queue(&b->urbq.flying, ud);
        g_object_unref(buf);
        umockdev_ioctl_client_complete(client, 0, 0);
        return TRUE;
    }
    default:
        /* the capabilities (no BULK_SCATTER_GATHER: URBs of at most 16 KiB,
         * the longest BULKOUT CONTRACT 2 takes), the no-ops, reaping */
        return um_ioctl(&b->urbq, client, request, arg, 0);
    }
}

int ub_bridge_up(ub_bridge_t *b, ub_dev_t *dev)
{
    memset(b, 0, sizeof *b);
    b->dev = dev;
    const uint8_t *dd = dev->dev_desc;
    unsigned vid = dd[8] | dd[9] << 8, pid = dd[10] | dd[11] << 8;
    unsigned nif = dev->cfg_desc[4], cfgval = dev->cfg_desc[5];
    size_t cap = 1024 + 2 * (18 + dev->cfg_len);
    char *rec = malloc(cap);
    if (!rec) {
        snprintf(b->msg, sizeof b->msg, "out of memory");
        return -1;
    }
    int n = snprintf(rec, cap,
                     UM_SYSFS_RECORD("%04x", "%04x", "%u", "%u"),
                     vid, pid, cfgval, nif);
    char *o = tohex(rec + n, dd, 18);
    o = tohex(o, dev->cfg_desc, dev->cfg_len);
    strcpy(o, "\n");
    b->tb = umockdev_testbed_new();
    b->handler = umockdev_ioctl_base_new();
    g_signal_connect(b->handler, "handle-ioctl", G_CALLBACK(on_ioctl), b);
    GError *err = NULL;
    int ok = umockdev_testbed_attach_ioctl(b->tb, UM_DEVNODE, b->handler, &err) &&
             umockdev_testbed_add_from_string(b->tb, rec, &err);
    free(rec);
    if (!ok) {
        snprintf(b->msg, sizeof b->msg, "umockdev: %s", err ? err->message : "cannot set up the testbed");
        if (err)
            g_error_free(err);
        ub_bridge_down(b);
        return -1;
    }
    return 0;
}

void ub_bridge_down(ub_bridge_t *b)
{
    um_urbs_free(&b->urbq);
    if (b->handler)
        g_object_unref(b->handler);
    if (b->tb)
        g_object_unref(b->tb);
    b->handler = b->tb = NULL;
}

static void slurp(int fd, char *buf, size_t cap)
{
    size_t k = 0;
    lseek(fd, 0, SEEK_SET);
    while (k + 1 < cap) {
        ssize_t n = read(fd, buf + k, cap - 1 - k);
        if (n <= 0)
            break;
        k += (size_t)n;
    }
    buf[k] = 0;
}

int ub_run_preloaded(ub_bridge_t *b, const char *const *argv, char *out, size_t outcap, char *err, size_t errcap,
                     int watchdog_s)
{
    (void)b;
    char opath[4096], epath[4096];
    int ofd = pl_make_tmpfile("ub_out", opath, sizeof opath), efd = pl_make_tmpfile("ub_err", epath, sizeof epath);
    if (ofd < 0 || efd < 0) {
        if (ofd >= 0)
            close(ofd), unlink(opath);
        if (efd >= 0)
            close(efd), unlink(epath);
        return -1;
    }
    unlink(opath);
    unlink(epath);
    pid_t pid = fork();
    if (pid < 0) {
        close(ofd);
        close(efd);
        return -1;
    }
    if (pid == 0) {
        dup2(ofd, 1);
        dup2(efd, 2);
        setenv("LD_PRELOAD", "libumockdev-preload.so.0", 1);
        /* Under AddressSanitizer the preload comes first in the library list. */
        setenv("ASAN_OPTIONS", "verify_asan_link_order=0:detect_leaks=1:abort_on_error=1", 1);
        execv(argv[0], (char *const *)(uintptr_t)argv);
        _exit(127);
    }
    int status = 0, rc;
    double t0 = now_s();
    for (;;) {
        while (g_main_context_iteration(NULL, FALSE))
            ;
        if (waitpid(pid, &status, WNOHANG) == pid) {
            rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
            break;
        }
        if (now_s() - t0 > watchdog_s) {
            kill(pid, SIGKILL);
            waitpid(pid, &status, 0);
            rc = 124;
            break;
        }
        nanosleep(&(struct timespec){0, 200000}, NULL);
    }
    slurp(ofd, out, outcap);
    slurp(efd, err, errcap);
    close(ofd);
    close(efd);
    if (rc == 124) {
        size_t k = strlen(err);
        snprintf(err + k, errcap - k, "usb_bridge: watchdog: killed after %d s\n", watchdog_s);
    }
    return rc;
}
