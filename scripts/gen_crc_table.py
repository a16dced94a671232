#!/usr/bin/env python3
"""Write firmware/core/plb_crc_table.h: the CRC-32 tables (reflected
polynomial 0xEDB88320, as zlib's crc32) for slicing by four, used by the
board's portable core (firmware/core/plb.c)."""
import os, sys

POLY = 0xEDB88320


def tables():
    t = [[0] * 256 for _ in range(4)]
    for i in range(256):
        c = i
        for _ in range(8):
            c = (c >> 1) ^ (POLY if c & 1 else 0)
        t[0][i] = c
    for i in range(256):
        for k in range(1, 4):
            t[k][i] = (t[k - 1][i] >> 8) ^ t[0][t[k - 1][i] & 0xFF]
    return t


def main():
    top = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    out = ["/* plb_crc_table.h - CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320)",
           " * tables for slicing by four: plb__crc_t[0][b] is the CRC of byte b,",
           " * plb__crc_t[k][b] = (t[k-1][b] >> 8) ^ t[0][t[k-1][b] & 0xFF]. Generated",
           " * by a few lines of arithmetic (scripts/gen_crc_table.py); checked against",
           " * zlib's crc32 by tests/test_board.c. */",
           "#ifndef PLB_CRC_TABLE_H", "#define PLB_CRC_TABLE_H", "", "#include <stdint.h>", "",
           "static const uint32_t plb__crc_t[4][256] = {"]
    for row in tables():
        out.append("    {")
        for r in range(0, 256, 6):
            out.append("        " + " ".join("0x%08Xu," % v for v in row[r:r + 6]))
        out.append("    },")
    out += ["};", "", "#endif", ""]
    with open(os.path.join(top, "firmware", "core", "plb_crc_table.h"), "w") as f:
        f.write("\n".join(out))


if __name__ == "__main__":
    sys.exit(main())
