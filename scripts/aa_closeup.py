#!/usr/bin/env python3
"""Make docs/aa_closeup.png: the teapot's spout and handle without and with
anti-aliasing, side by side, enlarged 4x by nearest neighbour.

Usage (from the project root; see docs/antialiasing.md):
    patchline render teapot --size 512x512 -o off.png -q
    patchline render teapot --size 512x512 --aa 8 -o on.png -q
    python3 scripts/aa_closeup.py off.png on.png docs/aa_closeup.png

Reads and writes 8-bit RGB PNGs without any library (zlib only). The output
keeps the renders' linear data and their gAMA 1.0 chunk. With ImageMagick's
`convert` on PATH a caption strip is added on top.
"""
import os
import shutil
import struct
import subprocess
import sys
import tempfile
import zlib

ZOOM = 4
CROP_W, CROP_H = 88, 64
CROPS = [(390, 176), (28, 214)]  # spout, handle (512x512 default view)
SEP = (128, 128, 128)
CAPTION = ('without anti-aliasing (1 sample / pixel)', '--aa 8 (8 x 8 samples / pixel)')


def read_png(path):
    """Returns (w, h, rows of (r, g, b)) of a non-interlaced 8-bit PNG."""
    data = open(path, 'rb').read()
    if data[:8] != b'\x89PNG\r\n\x1a\n':
        sys.exit(f'{path}: not a PNG')
    pos, idat, w, h, ch = 8, b'', 0, 0, 0
    while pos < len(data):
        n, = struct.unpack('>I', data[pos:pos + 4])
        kind, body = data[pos + 4:pos + 8], data[pos + 8:pos + 8 + n]
        pos += 12 + n
        if kind == b'IHDR':
            w, h, depth, ctype, _, _, inter = struct.unpack('>IIBBBBB', body)
            if depth != 8 or inter != 0 or ctype not in (0, 2, 6):
                sys.exit(f'{path}: only 8-bit, non-interlaced grey/RGB/RGBA PNGs')
            ch = {0: 1, 2: 3, 6: 4}[ctype]
        elif kind == b'IDAT':
            idat += body
    raw, stride, rows, prev, p = zlib.decompress(idat), w * ch, [], bytearray(w * ch), 0
    for _ in range(h):
        filt, line = raw[p], bytearray(raw[p + 1:p + 1 + stride])
        p += 1 + stride
        for i in range(stride):
            a = line[i - ch] if i >= ch else 0
            b = prev[i]
            c = prev[i - ch] if i >= ch else 0
            if filt == 1:
                line[i] = (line[i] + a) & 255
            elif filt == 2:
                line[i] = (line[i] + b) & 255
            elif filt == 3:
                line[i] = (line[i] + ((a + b) >> 1)) & 255
            elif filt == 4:
                pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append([tuple(line[x * ch:x * ch + 3]) if ch >= 3 else (line[x],) * 3 for x in range(w)])
        prev = line
    return w, h, rows


def write_png(path, rows):
    h, w = len(rows), len(rows[0])
    raw = b''.join(b'\x00' + bytes(v for px in row for v in px) for row in rows)

    def chunk(kind, body):
        return struct.pack('>I', len(body)) + kind + body + struct.pack('>I', zlib.crc32(kind + body) & 0xffffffff)

    png = b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', w, h, 8, 2, 0, 0, 0))
    png += chunk(b'gAMA', struct.pack('>I', 100000))  # linear, as patchline's renders
    png += chunk(b'IDAT', zlib.compress(raw, 9)) + chunk(b'IEND', b'')
    open(path, 'wb').write(png)


def panel(rows, x0, y0):
    return [[rows[y0 + y // ZOOM][x0 + x // ZOOM] for x in range(CROP_W * ZOOM)] for y in range(CROP_H * ZOOM)]


def caption(width):
    """The caption strip from ImageMagick, or [] without it."""
    if not shutil.which('convert'):
        return []
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, 'caption.png')
        half = width // 2 + 2
        subprocess.run(['convert', '-size', f'{width}x26', 'xc:rgb(40,40,40)', '-fill', 'white', '-pointsize', '16',
                        '-annotate', '+8+19', CAPTION[0], '-annotate', f'+{half + 8}+19', CAPTION[1],
                        '-depth', '8', '-type', 'TrueColor', '-interlace', 'none', 'PNG24:' + out], check=True)
        return read_png(out)[2]


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    _, _, off = read_png(sys.argv[1])
    _, _, on = read_png(sys.argv[2])
    width = 2 * CROP_W * ZOOM + 4
    out = [list(r) for r in caption(width)]
    for k, (x0, y0) in enumerate(CROPS):
        if k:
            out += [[SEP] * width for _ in range(4)]
        out += [a + [SEP] * 4 + b for a, b in zip(panel(off, x0, y0), panel(on, x0, y0))]
    write_png(sys.argv[3], out)


if __name__ == '__main__':
    main()
