/* test_usb.c - end to end through real libusb, without hardware: a umockdev
 * testbed holds a USB device (sysfs attributes, descriptors, /dev node) whose
 * usbdevfs ioctls this harness answers, feeding bulk OUT data into the board's
 * portable core (firmware/core/plb.c) and answering the vendor control
 * requests from it. The normally built `patchline` binary runs under the
 * umockdev preload and streams the teapot; the frame the device reconstructs
 * must equal the rtl engine's framebuffer bit for bit, and the CRCs agree.
 * Faults: the device removed mid-frame, a stalled endpoint, a device that
 * stops answering, a pixel byte flipped on the wire (the CRC must tell), and
 * a malformed stream from a deliberately broken host (each error kind counted
 * as expected).
 */
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stddef.h>
#include <stdint.h>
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
#include "image.h"
#include "plb.h"
#include "usbdevfs_mock.h"

#define WATCHDOG_S 90

/* F_CORRUPT: the first pixel byte of the first SPAN after fault_after bytes
 * is flipped on the wire, so only the frame's CRC can tell. */
typedef enum fault { F_NONE = 0, F_REMOVE, F_STALL, F_SILENT, F_CORRUPT } fault_t;

typedef struct mock {
    UMockdevTestbed *tb;
    UMockdevIoctlBase *handler;
    plb_t board;
    uint8_t *frame; /* RGB888 of the last frame drawn, fw * fh */
    int fw, fh;
    uint8_t fmt;
    um_urbs_t urbq;   /* reapable, flying (a silent device) and discarded URBs */
    fault_t fault;
    uint64_t fault_after; /* bulk bytes before the fault strikes */
    uint64_t bulk_bytes;
    int removed;
    int frames_ok;
    /* the message framing of the bulk stream, for F_CORRUPT: an 8-byte
     * header ('P' 'L' type 0, length LE32), then length payload bytes */
    uint8_t hdr[8];
    int hdr_fill;
    uint32_t remaining, payload_pos;
    int corrupted; /* bytes flipped */
} mock_t;

static mock_t g_mock;

/* ---- the board's display: an RGB888 framebuffer ---- */
static void d_begin(void *ctx, uint16_t w, uint16_t h, uint8_t format, uint32_t bg)
{
    mock_t *m = ctx;
    free(m->frame);
    m->fw = w;
    m->fh = h;
    m->fmt = format;
    m->frame = malloc((size_t)w * h * 3);
    for (size_t k = 0; m->frame && k < (size_t)w * h; k++) {
        m->frame[3 * k] = (uint8_t)(bg >> 16);
        m->frame[3 * k + 1] = (uint8_t)(bg >> 8);
        m->frame[3 * k + 2] = (uint8_t)bg;
    }
}

static void d_pixels(void *ctx, uint16_t x, uint16_t y, const uint8_t *px, uint16_t n)
{
    mock_t *m = ctx;
    if (!m->frame || y >= m->fh || x + n > m->fw)
        return;
    uint8_t *o = m->frame + ((size_t)y * m->fw + x) * 3;
    for (uint16_t k = 0; k < n; k++, o += 3) {
        if (m->fmt == PLP_FMT_RGB888) {
            memcpy(o, px + 3 * k, 3);
        } else {
            unsigned v = px[2 * k] | (unsigned)px[2 * k + 1] << 8;
            unsigned r = v >> 11, g = (v >> 5) & 63, b = v & 31;
            o[0] = (uint8_t)(r << 3 | r >> 2);
            o[1] = (uint8_t)(g << 2 | g >> 4);
            o[2] = (uint8_t)(b << 3 | b >> 2);
        }
    }
}

static void d_end(void *ctx, int ok, uint32_t crc)
{
    (void)crc;
    mock_t *m = ctx;
    m->frames_ok += ok;
}

static const plb_display_t g_disp = {d_begin, d_pixels, NULL, d_end};

/* Follow the message framing over one bulk transfer; under F_CORRUPT flip
 * the first pixel byte of a SPAN once the fault is due. */
static void wire_walk(mock_t *m, uint8_t *p, size_t n)
{
    for (size_t k = 0; k < n; k++) {
        if (m->remaining == 0) {
            m->hdr[m->hdr_fill++] = p[k];
            if (m->hdr_fill == 8) {
                m->hdr_fill = 0;
                m->remaining = m->hdr[4] | (uint32_t)m->hdr[5] << 8 | (uint32_t)m->hdr[6] << 16 |
                               (uint32_t)m->hdr[7] << 24;
                m->payload_pos = 0;
            }
            continue;
        }
        if (m->fault == F_CORRUPT && !m->corrupted && m->hdr[2] == PLP_SPAN && m->payload_pos == 4 &&
            m->bulk_bytes + k >= m->fault_after) {
            p[k] ^= 0x01;
            m->corrupted++;
        }
        m->remaining--;
        m->payload_pos++;
    }
}

/* ---- usbdevfs ---- */
static void control_urb(mock_t *m, struct usbdevfs_urb *urb, UMockdevIoctlData *buf)
{
    uint8_t *s = buf->data; /* the 8-byte setup packet, then the data stage */
    uint8_t type = s[0], req = s[1];
    uint16_t wlen = (uint16_t)(s[6] | s[7] << 8);
    urb->status = 0;
    urb->actual_length = 0;
    if (type == PLP_REQ_TYPE_IN) {
        int n = plb_control(&m->board, req, s + 8, wlen);
        if (n < 0)
            urb->status = -EPIPE;
        else
            urb->actual_length = n;
    } else if (type == PLP_REQ_TYPE_OUT) {
        if (plb_control(&m->board, req, NULL, 0) < 0)
            urb->status = -EPIPE;
    } else {
        urb->status = -EPIPE; /* a request this device does not know: stall */
    }
}

static gboolean on_ioctl(UMockdevIoctlBase *h, UMockdevIoctlClient *client, gpointer user)
{
    (void)h;
    mock_t *m = user;
    gulong request = umockdev_ioctl_client_get_request(client);
    UMockdevIoctlData *arg = umockdev_ioctl_client_get_arg(client);
    if (m->removed && request != USBDEVFS_REAPURB && request != USBDEVFS_REAPURBNDELAY &&
        request != USBDEVFS_DISCARDURB && request != USBDEVFS_RELEASEINTERFACE) {
        umockdev_ioctl_client_complete(client, -1, ENODEV);
        return TRUE;
    }
    switch (request) {
    case USBDEVFS_RESET:
        umockdev_ioctl_client_complete(client, 0, 0);
        return TRUE;
    case USBDEVFS_SUBMITURB: {
        UMockdevIoctlData *ud, *buf;
        struct usbdevfs_urb *urb = um_submitted(arg, &ud, &buf);
        if (urb->type == USBDEVFS_URB_TYPE_CONTROL) {
            control_urb(m, urb, buf);
            m->urbq.done = g_list_append(m->urbq.done, ud);
        } else if (urb->type == USBDEVFS_URB_TYPE_BULK && urb->endpoint == 0x01) {
            int strike = m->fault != F_NONE && m->bulk_bytes >= m->fault_after;
            if (strike && m->fault == F_REMOVE) {
                m->removed = 1;
                umockdev_testbed_remove_device(m->tb, "/sys/devices/usb1/1-1");
                g_object_unref(buf);
                g_object_unref(ud);
                umockdev_ioctl_client_complete(client, -1, ENODEV);
                return TRUE;
            }
            if (strike && m->fault == F_SILENT) {
                m->urbq.flying = g_list_append(m->urbq.flying, ud); /* never answered */
            } else if (strike && m->fault == F_STALL) {
                urb->status = -EPIPE;
                urb->actual_length = 0;
                m->urbq.done = g_list_append(m->urbq.done, ud);
            } else {
                wire_walk(m, buf->data, (size_t)urb->buffer_length);
                plb_feed(&m->board, buf->data, (size_t)urb->buffer_length);
                m->bulk_bytes += (uint64_t)urb->buffer_length;
                urb->status = 0;
                urb->actual_length = urb->buffer_length;
                m->urbq.done = g_list_append(m->urbq.done, ud);
            }
        } else {
            g_object_unref(buf);
            g_object_unref(ud);
            umockdev_ioctl_client_complete(client, -1, EINVAL);
            return TRUE;
        }
        g_object_unref(buf);
        umockdev_ioctl_client_complete(client, 0, 0);
        return TRUE;
    }
    default:
        return um_ioctl(&m->urbq, client, request, arg, m->removed);
    }
}

static void mock_up(mock_t *m, fault_t fault, uint64_t after)
{
    memset(m, 0, sizeof *m);
    m->fault = fault;
    m->fault_after = after;
    plb_config_t cfg = {640, 480, 3, PLP_FEAT_RLD565, 16384};
    plb_init(&m->board, &cfg, &g_disp, m);
    m->tb = umockdev_testbed_new();
    m->handler = umockdev_ioctl_base_new();
    g_signal_connect(m->handler, "handle-ioctl", G_CALLBACK(on_ioctl), m);
    if (!umockdev_testbed_attach_ioctl(m->tb, UM_DEVNODE, m->handler, NULL)) {
        fprintf(stderr, "test_usb: cannot attach the ioctl handler\n");
        exit(1);
    }
    /* Device descriptor: USB 2.0, class in the interface, EP0 64, 1209:0001,
     * strings 1..3, one configuration. Configuration: one vendor-class
     * interface (0xFF) with bulk OUT 0x01 and bulk IN 0x81, 64-byte packets. */
    umockdev_testbed_add_from_string(m->tb,
                                     UM_SYSFS_RECORD("1209", "0001", "1", "1")
                                     "12010002000000400912010000010102030109022000010100803209"
                                     "04000002ff0000000705010240000007058102400000\n",
                                     NULL);
}

static void mock_down(mock_t *m)
{
    um_urbs_free(&m->urbq);
    g_object_unref(m->handler);
    g_object_unref(m->tb);
    free(m->frame);
    m->frame = NULL;
}

/* Run argv under the umockdev preload while serving the device; returns the
 * exit status (or 128 + signal), with stderr captured into err. */
static int run_preloaded(const char *const *argv, char *err, size_t errcap)
{
    char errpath[4096];
    int efd = pl_make_tmpfile("test_usb_err", errpath, sizeof errpath);
    if (efd < 0)
        return -1;
    pid_t pid = fork();
    if (pid == 0) {
        dup2(efd, 2);
        int nul = open("/dev/null", O_WRONLY);
        if (nul >= 0)
            dup2(nul, 1);
        setenv("LD_PRELOAD", "libumockdev-preload.so.0", 1);
        /* Under AddressSanitizer the preload comes first in the library list. */
        setenv("ASAN_OPTIONS", "verify_asan_link_order=0:detect_leaks=1:abort_on_error=1", 1);
        execv(argv[0], (char *const *)(uintptr_t)argv);
        _exit(127);
    }
    int status = 0;
    time_t t0 = time(NULL);
    for (;;) {
        while (g_main_context_iteration(NULL, FALSE))
            ;
        pid_t r = waitpid(pid, &status, WNOHANG);
        if (r == pid)
            break;
        if (time(NULL) - t0 > WATCHDOG_S) {
            kill(pid, SIGKILL);
            waitpid(pid, &status, 0);
            fprintf(stderr, "test_usb: watchdog: the program hung\n");
            status = 0x100 * 124;
            break;
        }
        nanosleep(&(struct timespec){0, 200000}, NULL);
    }
    lseek(efd, 0, SEEK_SET);
    ssize_t n = read(efd, err, errcap - 1);
    err[n > 0 ? n : 0] = 0;
    close(efd);
    unlink(errpath);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

static int failures;
#define CHECK(cond, ...)                                                                                               \
    do {                                                                                                               \
        if (!(cond)) {                                                                                                 \
            fprintf(stderr, "FAIL %s:%d: ", __FILE__, __LINE__);                                                       \
            fprintf(stderr, __VA_ARGS__);                                                                              \
            fputc('\n', stderr);                                                                                       \
            failures++;                                                                                                \
        }                                                                                                              \
    } while (0)

int main(void)
{
    const char *cli = getenv("PL_CLI");
    const char *broken = getenv("PL_BROKEN_HOST");
    if (!cli || !broken) {
        fprintf(stderr, "test_usb: PL_CLI and PL_BROKEN_HOST must be set\n");
        return 1;
    }
    char err[8192], tmp[4096], ref[4200];
    if (pl_make_tmpdir("test_usb", tmp, sizeof tmp))
        return 1;
    snprintf(ref, sizeof ref, "%s/ref.png", tmp);

    /* 1. The teapot streamed through libusb equals the rtl render bit for bit. */
    {
        const char *rargv[] = {cli, "render", "teapot", "--size", "160x120", "-q", "-o", ref, NULL};
        pid_t pid = fork();
        if (pid == 0) {
            execv(cli, (char *const *)(uintptr_t)rargv);
            _exit(127);
        }
        int st;
        waitpid(pid, &st, 0);
        CHECK(WIFEXITED(st) && WEXITSTATUS(st) == 0, "render failed");
        mock_up(&g_mock, F_NONE, 0);
        const char *sargv[] = {cli, "stream", "teapot", "--device", "1209:0001", "--size", "160x120", "--format",
                               "rgb888", "--frames", "2", NULL};
        int rc = run_preloaded(sargv, err, sizeof err);
        CHECK(rc == 0, "stream over libusb: exit %d: %s", rc, err);
        CHECK(g_mock.frames_ok == 2, "the board showed %d frames, not 2", g_mock.frames_ok);
        CHECK(g_mock.board.st.frames_shown == 2, "frames_shown %u", (unsigned)g_mock.board.st.frames_shown);
        int w = 0, h = 0;
        void *px = NULL;
        pl_diag_t d;
        CHECK(image_read_png(ref, 3, &w, &h, &px, &d) == PL_OK, "cannot read %s", ref);
        /* Frame 2 has the same view (no orbit): it equals the render. */
        CHECK(px && g_mock.frame && w == g_mock.fw && h == g_mock.fh &&
                  memcmp(px, g_mock.frame, (size_t)w * h * 3) == 0,
              "the board's frame differs from the rtl render");
        free(px);
        mock_down(&g_mock);
        unlink(ref);
        printf("# streamed the teapot 160x120 rgb888 twice through libusb: identical to render, CRCs agreed\n");
    }

    /* 2. Faults: each gives a clear error, a non-zero exit, and no hang. */
    struct {
        fault_t f;
        uint64_t after;
        const char *want;
        const char *name;
    } faults[] = {
        {F_REMOVE, 4000, "gone", "device removed mid-frame"},
        {F_STALL, 4000, "stall", "stalled endpoint"},
        {F_SILENT, 4000, "timed out", "device stops answering"},
    };
    for (size_t k = 0; k < sizeof faults / sizeof faults[0]; k++) {
        mock_up(&g_mock, faults[k].f, faults[k].after);
        const char *sargv[] = {cli, "stream", "teapot", "--device", "1209:0001", "--size", "160x120", NULL};
        time_t t0 = time(NULL);
        int rc = run_preloaded(sargv, err, sizeof err);
        long secs = (long)(time(NULL) - t0);
        CHECK(rc == 1, "%s: exit %d, want 1: %s", faults[k].name, rc, err);
        CHECK(strstr(err, faults[k].want) != NULL, "%s: message lacks '%s': %s", faults[k].name, faults[k].want,
              err);
        CHECK(secs < 30, "%s: took %ld s", faults[k].name, secs);
        printf("# %s: exit %d in %ld s: %s", faults[k].name, rc, secs, err);
        mock_down(&g_mock);
    }

    /* 2b. One pixel byte flipped on the wire: every message still parses, so
     * only the frame's CRC tells. The board counts one CRC error and the host,
     * reading the board's CRC back, fails the frame. */
    {
        mock_up(&g_mock, F_CORRUPT, 4000);
        const char *sargv[] = {cli, "stream", "teapot", "--device", "1209:0001", "--size", "160x120", "--format",
                               "rgb888", NULL};
        int rc = run_preloaded(sargv, err, sizeof err);
        CHECK(g_mock.corrupted == 1, "the fault flipped %d bytes, not 1", g_mock.corrupted);
        CHECK(rc == 1, "a corrupted frame: exit %d, want 1: %s", rc, err);
        CHECK(strstr(err, "CRC") != NULL, "a corrupted frame: message lacks 'CRC': %s", err);
        CHECK(g_mock.board.st.errors[PLP_E_CRC] == 1, "the board counted %u CRC errors, not 1",
              (unsigned)g_mock.board.st.errors[PLP_E_CRC]);
        uint32_t other = 0;
        for (int e = 0; e < PLP_E_COUNT; e++)
            other += e == PLP_E_CRC ? 0 : g_mock.board.st.errors[e];
        CHECK(other == 0, "the board counted %u errors besides the CRC", (unsigned)other);
        printf("# one flipped pixel byte through libusb: exit %d: %s", rc, err);
        mock_down(&g_mock);
    }

    /* 3. A deliberately broken host sends garbage and a frame cut short; the
     * board counts the errors and then shows a good stream. */
    {
        mock_up(&g_mock, F_NONE, 0);
        const char *bargv[] = {broken, NULL};
        int rc = run_preloaded(bargv, err, sizeof err);
        CHECK(rc == 0, "broken host: exit %d: %s", rc, err);
        uint32_t bad = 0;
        for (int e = 0; e < PLP_E_COUNT; e++)
            bad += g_mock.board.st.errors[e];
        /* What usb_broken_host.c sends, kind by kind: 64 bytes without magic
         * (one MAGIC error; while out of sync the 11-byte FRAME_BEGIN of
         * length 3 is skipped as more garbage, so no LENGTH error), a span
         * at x 6 + 4 > width 8 (one SPAN error, its 12 pixel bytes skipped),
         * and a FRAME_BEGIN inside an open frame (one TRUNCATED error). */
        static const uint32_t want[PLP_E_COUNT] = {[0] = 64 + 11 + 12, [PLP_E_MAGIC] = 1, [PLP_E_SPAN] = 1,
                                                   [PLP_E_TRUNCATED] = 1};
        for (int e = 0; e < PLP_E_COUNT; e++)
            CHECK(g_mock.board.st.errors[e] == want[e], "broken host: error kind %d counted %u times, want %u", e,
                  (unsigned)g_mock.board.st.errors[e], (unsigned)want[e]);
        const char *sargv[] = {cli, "stream", "teapot", "--device", "1209:0001", "--size", "96x64", NULL};
        rc = run_preloaded(sargv, err, sizeof err);
        CHECK(rc == 0, "a good stream after the broken host: exit %d: %s", rc, err);
        CHECK(g_mock.frames_ok >= 1, "no frame shown after the broken host");
        printf("# broken host: the board counted %u errors, then showed the next stream\n", (unsigned)bad);
        mock_down(&g_mock);
    }
    rmdir(tmp);
    printf("%s\n", failures ? "FAILED" : "all USB cases passed");
    return failures ? 1 : 0;
}
