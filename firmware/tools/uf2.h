/* uf2.h - UF2 images (Microsoft's USB flashing format, as the RP2040 bootrom
 * takes them): 512-byte blocks, each carrying 256 payload bytes for one
 * target address. Pure C99, no I/O: uf2conv.c is the command-line wrapper. */
#ifndef UF2_H
#define UF2_H

#include <stddef.h>
#include <stdint.h>

#define UF2_BLOCK_BYTES 512u
#define UF2_PAYLOAD_BYTES 256u
#define UF2_MAGIC_START0 0x0A324655u /* "UF2\n" */
#define UF2_MAGIC_START1 0x9E5D5157u
#define UF2_MAGIC_END 0x0AB16F30u
#define UF2_FLAG_FAMILY_ID 0x00002000u
#define UF2_FAMILY_RP2040 0xe48bff56u
#define UF2_RP2040_SRAM 0x20000000u
#define UF2_RP2040_SRAM_BYTES (256u * 1024u) /* SRAM0-3 */

/* Blocks needed for n payload bytes. */
size_t uf2_blocks(size_t n);
/* Writes uf2_blocks(n) blocks for bin[0..n) loaded at base into out (which
 * holds uf2_blocks(n) * UF2_BLOCK_BYTES bytes). The last block's payload is
 * padded with zeros. */
void uf2_encode(const uint8_t *bin, size_t n, uint32_t base, uint32_t family, uint8_t *out);

#endif
