#!/usr/bin/env python3
"""panel2png.py - a panel dump (raw RGB565 little-endian, row-major, as the
emulator runner's PANEL request and tests/test_usb_emu.c's PL_E2E_KEEP_PANELS
write it) to an RGB PNG, expanding 5/6 bits by bit replication.

    scripts/panel2png.py IN.raw WIDTH HEIGHT OUT.png [SCALE]

Standard library only (zlib, struct)."""
import struct
import sys
import zlib


def main(argv):
    if len(argv) not in (5, 6):
        sys.exit("usage: panel2png.py IN.raw WIDTH HEIGHT OUT.png [SCALE 1..8]")
    src, out = argv[1], argv[4]
    try:
        w, h = int(argv[2]), int(argv[3])
        scale = int(argv[5]) if len(argv) == 6 else 1
    except ValueError:
        sys.exit("panel2png.py: WIDTH, HEIGHT and SCALE are integers")
    if not (1 <= w <= 4096 and 1 <= h <= 4096 and 1 <= scale <= 8):
        sys.exit("panel2png.py: WIDTH and HEIGHT 1..4096, SCALE 1..8")
    try:
        with open(src, "rb") as f:
            raw = f.read(2 * w * h + 1)
    except OSError as e:
        sys.exit("panel2png.py: %s: %s" % (src, e.strerror))
    if len(raw) != 2 * w * h:
        sys.exit("panel2png.py: %s: %d bytes, not %d (WIDTH x HEIGHT x 2)" % (src, len(raw), 2 * w * h))
    rows = []
    for y in range(h):
        line = bytearray()
        for x in range(w):
            v = raw[2 * (y * w + x)] | raw[2 * (y * w + x) + 1] << 8
            r, g, b = v >> 11, (v >> 5) & 63, v & 31
            px = bytes(((r << 3) | (r >> 2), (g << 2) | (g >> 4), (b << 3) | (b >> 2)))
            line += px * scale
        for _ in range(scale):
            rows.append(b"\0" + bytes(line))

    def chunk(tag, data):
        c = struct.pack(">I", len(data)) + tag + data
        return c + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)

    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w * scale, h * scale, 8, 2, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(b"".join(rows), 9)) + chunk(b"IEND", b"")
    try:
        with open(out, "wb") as f:
            f.write(png)
    except OSError as e:
        sys.exit("panel2png.py: %s: %s" % (out, e.strerror))


if __name__ == "__main__":
    main(sys.argv)
