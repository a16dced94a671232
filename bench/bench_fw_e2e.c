/* bench_fw_e2e.c - the end-to-end stream to a display board in another
 * process, as tests/test_usb_emu.c runs it (docs/firmware-e2e.md), measured:
 * the normally built `patchline stream teapot --device usb` under the
 * umockdev preload, its URBs forwarded by the bridge (tests/usb_bridge.c) to
 * the firmware in rp2040js (when PL_NODE, PL_EMU_SERVE and PL_FW_IMAGE are
 * set, CONTRACT 1) and to tests/plb_linedev (PL_LINEDEV).
 *
 * Per device and stream format: host wall time, URBs, bulk bytes, and from
 * the emulator's cycle counter (CYCLES):
 *   - bulk cycles per byte: CPU cycles spent inside the BULKOUT requests
 *     (CYCLES asked before and after each one) over the bytes they carried;
 *   - run cycles per byte and per frame: every cycle of the run (control
 *     requests and the idle loop included) over the bytes and the frames;
 * and whether a 133 MHz RP2040 keeps up with full-speed USB's ~1.0 MB/s of
 * bulk payload: cycles/byte * 1.0e6 < 133e6. plb_linedev has no CPU model
 * (CYCLES is 0): its rows show the bridge's own cost only.
 *
 *   bench_fw_e2e [FRAMES]        (default 3; SIZE 240x240)
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "usb_bridge.h"

#define WATCHDOG_S 900
#define FS_BULK_BPS 1.0e6   /* full-speed bulk payload a host can sustain, bytes/s */
#define RP2040_HZ 133e6

static char out[65536], err[65536];

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

typedef struct row {
    const char *device, *format;
    double wall_s;
    uint64_t urbs, bulk_urbs, bytes, timeouts;
    uint64_t bulk_cycles, run_cycles;
    int frames;
} row_t;

/* One run on an already spawned device: 0 or -1. */
static int run(ub_dev_t *dev, const char *cli, const char *name, const char *fmt, const char *const *extra,
               int frames, row_t *r)
{
    ub_bridge_t b;
    if (ub_bridge_up(&b, dev)) {
        fprintf(stderr, "bench_fw_e2e: %s\n", b.msg);
        return -1;
    }
    b.measure_cycles = 1;
    char nf[16];
    snprintf(nf, sizeof nf, "%d", frames);
    const char *argv[24] = {cli, "stream", "teapot", "--device", "usb", "--size", "240x240", "--frames", nf, "-q"};
    int n = 10;
    for (int k = 0; extra[k]; k++)
        argv[n++] = extra[k];
    argv[n] = NULL;
    uint64_t c0 = 0, c1 = 0;
    int bad = ub_dev_cycles(dev, &c0) != UB_OK;
    double t0 = now_s();
    int rc = ub_run_preloaded(&b, argv, out, sizeof out, err, sizeof err, WATCHDOG_S);
    double t1 = now_s();
    bad |= ub_dev_cycles(dev, &c1) != UB_OK;
    memset(r, 0, sizeof *r);
    r->device = name;
    r->format = fmt;
    r->wall_s = t1 - t0;
    r->urbs = b.urbs;
    r->bulk_urbs = b.bulk_out_urbs;
    r->bytes = b.bulk_out_bytes;
    r->timeouts = b.timeouts;
    r->bulk_cycles = b.bulk_cycles;
    r->run_cycles = c1 - c0;
    r->frames = frames;
    bad |= b.cycles_failed;
    ub_bridge_down(&b);
    if (rc || bad) {
        fprintf(stderr, "bench_fw_e2e: %s %s: patchline stream exit %d%s\n%s%s", name, fmt, rc,
                bad ? " (a CYCLES request failed)" : "", out, err);
        return -1;
    }
    return 0;
}

/* The verdict: from all cycles of the run per byte (an upper bound: it holds
 * the control requests and the idle loop too) when no request timed out
 * (each timeout runs the emulator for its whole budget), else from the
 * BULKOUT windows only (a lower bound: processing of a URB's last packet may
 * fall after its window). */
static void print_row(const row_t *r)
{
    double bulk = r->bytes ? (double)r->bulk_cycles / (double)r->bytes : 0.0;
    double all = r->bytes ? (double)r->run_cycles / (double)r->bytes : 0.0;
    printf("%-10s %-8s %8.2f %7llu %7llu %10llu %5llu %9.1f %9.1f %12.0f  ", r->device, r->format, r->wall_s,
           (unsigned long long)r->urbs, (unsigned long long)r->bulk_urbs, (unsigned long long)r->bytes,
           (unsigned long long)r->timeouts, bulk, all, (double)r->run_cycles / r->frames);
    if (!r->run_cycles) {
        printf("n/a (no CPU model)\n");
        return;
    }
    double cpb = r->timeouts ? bulk : all;
    printf("%s%s: %.0f MHz needed for %.1f MB/s (%.0f%% of 133 MHz)\n", cpb * FS_BULK_BPS < RP2040_HZ ? "yes" : "NO",
           r->timeouts ? " (bulk windows only: requests timed out)" : "", cpb * FS_BULK_BPS / 1e6, FS_BULK_BPS / 1e6,
           100.0 * cpb * FS_BULK_BPS / RP2040_HZ);
}

int main(int argc, char **argv)
{
    long frames = 3;
    if (argc > 2) {
        frames = 0; /* usage */
    } else if (argc == 2) {
        char *e;
        frames = strtol(argv[1], &e, 10);
        if (e == argv[1] || *e)
            frames = 0;
    }
    const char *cli = getenv("PL_CLI"), *ld = getenv("PL_LINEDEV");
    const char *node = getenv("PL_NODE"), *serve = getenv("PL_EMU_SERVE"), *img = getenv("PL_FW_IMAGE");
    if (frames < 1 || frames > 1000 || !cli || !ld) {
        fprintf(stderr, "usage: PL_CLI=patchline PL_LINEDEV=plb_linedev [PL_NODE= PL_EMU_SERVE= PL_FW_IMAGE=] "
                        "bench_fw_e2e [FRAMES 1..1000]\n");
        return 2;
    }
    struct {
        const char *name;
        char *argv[6];
    } devs[2] = {
        {"rp2040js", {(char *)(uintptr_t)node, (char *)(uintptr_t)serve, (char *)"--image", (char *)(uintptr_t)img, NULL}},
        {"linedev", {(char *)(uintptr_t)ld, NULL}},
    };
    int have_emu = node && *node && serve && *serve && img && *img;
    static const char *const raw[] = {NULL}, *const rld[] = {"--compress", "rld565", NULL};
    printf("# the teapot streamed %ld times at 240x240 through libusb, umockdev and the bridge\n", frames);
    printf("%-10s %-8s %8s %7s %7s %10s %5s %9s %9s %12s  %s\n", "device", "format", "wall s", "URBs", "bulk", "bytes",
           "t/o", "c/B bulk", "c/B run", "cyc/frame", "133 MHz keeps up with full speed?");
    int fails = 0;
    for (int k = 0; k < 2; k++) {
        if (k == 0 && !have_emu) {
            printf("%-10s skipped: PL_NODE, PL_EMU_SERVE, PL_FW_IMAGE unset (firmware or firmware/emu/node_modules "
                   "missing)\n", devs[k].name);
            continue;
        }
        ub_dev_t dev;
        if (ub_dev_spawn(&dev, devs[k].argv)) {
            fprintf(stderr, "bench_fw_e2e: %s: %s\n", devs[k].name, dev.msg);
            fails++;
            continue;
        }
        row_t r;
        if (!run(&dev, cli, devs[k].name, "rgb565", raw, (int)frames, &r))
            print_row(&r);
        else
            fails++;
        if (!run(&dev, cli, devs[k].name, "rld565", rld, (int)frames, &r))
            print_row(&r);
        else
            fails++;
        ub_dev_close(&dev);
    }
    printf("# c/B bulk: CPU cycles inside BULKOUT requests per bulk byte (a lower bound); c/B run and cyc/frame: all "
           "cycles of the run (control requests, idle loop and any t/o = timed-out request included) per bulk byte "
           "and per frame (an upper bound)\n");
    return fails ? 1 : 0;
}
