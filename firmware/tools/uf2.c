/* uf2.c - UF2 encoder (block layout from the UF2 specification,
 * github.com/microsoft/uf2, README "File format"): eight little-endian
 * words (magic 0, magic 1, flags, target address, payload size, block
 * number, block count, family ID), 476 data bytes, the end magic. */
#include "uf2.h"

#include <string.h>

static void uf2__wr32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

size_t uf2_blocks(size_t n)
{
    return (n + UF2_PAYLOAD_BYTES - 1) / UF2_PAYLOAD_BYTES;
}

void uf2_encode(const uint8_t *bin, size_t n, uint32_t base, uint32_t family, uint8_t *out)
{
    size_t nb = uf2_blocks(n), i;
    for (i = 0; i < nb; i++) {
        uint8_t *b = out + i * UF2_BLOCK_BYTES;
        size_t off = i * UF2_PAYLOAD_BYTES;
        size_t k = n - off < UF2_PAYLOAD_BYTES ? n - off : UF2_PAYLOAD_BYTES;
        memset(b, 0, UF2_BLOCK_BYTES);
        uf2__wr32(b + 0, UF2_MAGIC_START0);
        uf2__wr32(b + 4, UF2_MAGIC_START1);
        uf2__wr32(b + 8, UF2_FLAG_FAMILY_ID);
        uf2__wr32(b + 12, base + (uint32_t)off);
        uf2__wr32(b + 16, UF2_PAYLOAD_BYTES);
        uf2__wr32(b + 20, (uint32_t)i);
        uf2__wr32(b + 24, (uint32_t)nb);
        uf2__wr32(b + 28, family);
        memcpy(b + 32, bin + off, k);
        uf2__wr32(b + UF2_BLOCK_BYTES - 4, UF2_MAGIC_END);
    }
}
