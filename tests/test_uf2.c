/* test_uf2.c - the UF2 writer of the board image (firmware/tools): blocks
 * parsed back by an independent reader written from the UF2 specification
 * (magic numbers, flags, family ID, target addresses, block numbering,
 * payload), the built patchline-board.uf2 against patchline-board.bin, and
 * uf2conv's refusals of bad input. */
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pl_test.h"
#include "fixture.h"
#include "runcli.h"
#include "uf2.h"

static uint32_t rd32(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

/* Checks a UF2 image holds exactly bin at base for the RP2040. */
static void check_uf2(const uint8_t *uf2, size_t uf2_len, const uint8_t *bin, size_t n, uint32_t base)
{
    size_t nb = (n + 255) / 256, i, j;
    assert_int_equal(uf2_len, nb * 512);
    for (i = 0; i < nb; i++) {
        const uint8_t *b = uf2 + 512 * i;
        size_t k = n - 256 * i < 256 ? n - 256 * i : 256;
        assert_int_equal(rd32(b), 0x0A324655u);
        assert_int_equal(rd32(b + 4), 0x9E5D5157u);
        assert_int_equal(rd32(b + 8), 0x00002000u); /* familyID present, nothing else */
        assert_int_equal(rd32(b + 12), base + 256u * (uint32_t)i);
        assert_int_equal(rd32(b + 16), 256);
        assert_int_equal(rd32(b + 20), i);
        assert_int_equal(rd32(b + 24), nb);
        assert_int_equal(rd32(b + 28), 0xe48bff56u);
        assert_memory_equal(b + 32, bin + 256 * i, k);
        for (j = 32 + k; j < 508; j++)
            assert_int_equal(b[j], 0);
        assert_int_equal(rd32(b + 508), 0x0AB16F30u);
    }
}

static void encode_sizes(void **state)
{
    static const size_t sizes[] = {1, 255, 256, 257, 7528, 256 * 1024};
    size_t s;
    (void)state;
    for (s = 0; s < sizeof sizes / sizeof sizes[0]; s++) {
        size_t n = sizes[s], i;
        uint8_t *bin = malloc(n), *uf2;
        assert_non_null(bin);
        for (i = 0; i < n; i++)
            bin[i] = (uint8_t)(i * 7u + (i >> 8) + 1u);
        assert_int_equal(uf2_blocks(n), (n + 255) / 256);
        uf2 = malloc(uf2_blocks(n) * 512);
        assert_non_null(uf2);
        uf2_encode(bin, n, 0x20000000u, 0xe48bff56u, uf2);
        check_uf2(uf2, uf2_blocks(n) * 512, bin, n, 0x20000000u);
        free(uf2);
        free(bin);
    }
}

static uint8_t *slurp(const char *path, size_t *n)
{
    FILE *f = fopen(path, "rb");
    uint8_t *p;
    long len;
    assert_non_null(f);
    assert_int_equal(fseek(f, 0, SEEK_END), 0);
    len = ftell(f);
    assert_true(len > 0 && len < 16L << 20);
    rewind(f);
    p = malloc((size_t)len);
    assert_non_null(p);
    assert_int_equal(fread(p, 1, (size_t)len, f), (size_t)len);
    fclose(f);
    *n = (size_t)len;
    return p;
}

/* The UF2 and the BIN it came from, as the build wrote them (the files the
 * environment variables uf2_env and bin_env name), into *uf2 and *bin (*bn
 * bytes), the UF2 checked against the BIN at base. Returns 0 and skips the
 * test when the variables are not set (a build without firmware). */
static int built_pair(const char *uf2_env, const char *bin_env, uint32_t base, uint8_t **uf2, uint8_t **bin,
                      size_t *bn)
{
    const char *uf2p = getenv(uf2_env), *binp = getenv(bin_env);
    size_t un;
    if (!uf2p || !binp) {
        skip();
        return 0;
    }
    *uf2 = slurp(uf2p, &un);
    *bin = slurp(binp, bn);
    check_uf2(*uf2, un, *bin, *bn, base);
    return 1;
}

/* The UF2 the build wrote matches the BIN it came from (skipped without a
 * firmware build). */
static void built_image(void **state)
{
    uint8_t *uf2, *bin;
    size_t bn;
    (void)state;
    if (!built_pair("PL_FW_UF2", "PL_FW_IMAGE", 0x20000000u, &uf2, &bin, &bn))
        return;
    /* the image starts with its vector table: SP in SCRATCH_Y, a Thumb reset handler in the image */
    assert_true(rd32(bin) > 0x20000000u && rd32(bin) <= 0x20042000u);
    assert_true((rd32(bin + 4) & 1u) && (rd32(bin + 4) & ~1u) < 0x20000000u + bn);
    free(uf2);
    free(bin);
}

/* CRC-32/MPEG-2 (polynomial 0x04c11db7, initial 0xffffffff, MSB first, no
 * final XOR), table-driven: the rule the RP2040 bootrom applies to boot2,
 * written here apart from firmware/tools/boot2crc.h's bitwise loop. */
static uint32_t crc_mpeg2(const uint8_t *p, size_t n)
{
    static uint32_t t[256];
    if (!t[1]) {
        for (uint32_t i = 0; i < 256; i++) {
            uint32_t c = i << 24;
            for (int k = 0; k < 8; k++)
                c = (c << 1) ^ ((c >> 31) ? 0x04c11db7u : 0u);
            t[i] = c;
        }
    }
    uint32_t c = 0xffffffffu;
    for (size_t i = 0; i < n; i++)
        c = (c << 8) ^ t[(c >> 24) ^ p[i]];
    return c;
}

/* The flash image: its UF2 targets flash (0x10000000) block for block; its
 * first 256 bytes are boot2 with the bootrom's checksum over the first 252
 * in the last 4; the vector table follows at 0x10000100 (initial SP in
 * SCRATCH_Y, a Thumb reset handler inside the image). */
static void built_flash_image(void **state)
{
    uint8_t *uf2, *bin;
    size_t bn;
    (void)state;
    /* the catalogue's check value pins the CRC's parameters */
    assert_int_equal(crc_mpeg2((const uint8_t *)"123456789", 9), 0x0376e6e7u);
    if (!built_pair("PL_FW_FLASH_UF2", "PL_FW_FLASH_IMAGE", 0x10000000u, &uf2, &bin, &bn))
        return;
    assert_true(bn > 0x200);
    assert_int_equal(crc_mpeg2(bin, 252), rd32(bin + 252));
    /* boot2 is code, not padding alone */
    assert_true(rd32(bin) != 0 && rd32(bin) != 0xffffffffu);
    assert_true(rd32(bin + 0x100) > 0x20040000u && rd32(bin + 0x100) <= 0x20042000u);
    assert_true((rd32(bin + 0x104) & 1u) && (rd32(bin + 0x104) & ~1u) >= 0x10000100u &&
                (rd32(bin + 0x104) & ~1u) < 0x10000000u + bn);
    assert_int_equal(rd32(bin + 0x1c0), 0x44424c50u); /* "PLBD": the board descriptor */
    free(uf2);
    free(bin);
}

/* Runs tool in dir with the arguments after status and want (argv[1]...) and
 * expects exit status status with want on its stderr (runcli_expect). */
#define TOOL_EXPECT(r, tool, dir, status, want, ...)                                                                \
    do {                                                                                                            \
        runcli_capture((r), (tool), (const char *const[]){__VA_ARGS__, NULL}, (dir), NULL, 10000);                  \
        runcli_expect((r), (status), (want));                                                                       \
    } while (0)

/* dir/name holding the n bytes at p (asserted). */
static void write_bin(const char *dir, const char *name, const uint8_t *p, size_t n)
{
    char path[600];
    FILE *f;
    runcli_path(path, sizeof path, dir, name);
    assert_non_null(f = fopen(path, "wb"));
    assert_int_equal(fwrite(p, 1, n, f), n);
    fclose(f);
}

/* boot2crc refuses what the bootrom could not take, and writes the block. */
static void boot2crc_tool(void **state)
{
    const char *tool = getenv("PL_BOOT2CRC");
    char dir[512], path[600];
    runcli_result_t *r = malloc(sizeof *r);
    uint8_t code[253], blk[256] = {0};
    (void)state;
    assert_non_null(r);
    if (!tool) {
        free(r);
        skip();
        return;
    }
    assert_int_equal(pl_make_tmpdir("boot2", dir, sizeof dir), 0);
    for (int i = 0; i < 253; i++)
        code[i] = (uint8_t)(i * 7 + 1);
    write_bin(dir, "big.bin", code, 253);
    TOOL_EXPECT(r, tool, dir, 1, "253 bytes", "big.bin", "b.S");
    TOOL_EXPECT(r, tool, dir, 1, "missing.bin", "missing.bin", "b.S");
    TOOL_EXPECT(r, tool, dir, 2, "usage", "big.bin");
    /* 100 bytes of code: zeros to 252, then the checksum, little-endian */
    write_bin(dir, "ok.bin", code, 100);
    TOOL_EXPECT(r, tool, dir, 0, NULL, "ok.bin", "b.S");
    memcpy(blk, code, 100);
    uint32_t crc = crc_mpeg2(blk, 252);
    char want[64];
    snprintf(want, sizeof want, "0x%02x, 0x%02x, 0x%02x, 0x%02x\n", (unsigned)(crc & 0xffu),
             (unsigned)(crc >> 8 & 0xffu), (unsigned)(crc >> 16 & 0xffu), (unsigned)(crc >> 24));
    runcli_path(path, sizeof path, dir, "b.S");
    size_t n;
    char *text = (char *)slurp(path, &n);
    text = realloc(text, n + 1);
    assert_non_null(text);
    text[n] = 0;
    assert_non_null(strstr(text, "    .section .boot2"));
    assert_non_null(strstr(text, want));
    free(text);
    free(r);
}

static void cli_refuses_bad_input(void **state)
{
    const char *tool = getenv("PL_UF2CONV");
    char dir[512], path[600], out[600];
    runcli_result_t *r = malloc(sizeof *r);
    FILE *f;
    (void)state;
    assert_non_null(r);
    assert_non_null(tool);
    assert_int_equal(pl_make_tmpdir("uf2", dir, sizeof dir), 0);
    runcli_path(out, sizeof out, dir, "o.uf2");
    TOOL_EXPECT(r, tool, dir, 1, "missing.bin", "missing.bin", "o.uf2");
    runcli_write_text(dir, "empty.bin", "");
    TOOL_EXPECT(r, tool, dir, 1, "empty", "empty.bin", "o.uf2");
    runcli_path(path, sizeof path, dir, "big.bin");
    f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fseek(f, 256 * 1024, SEEK_SET), 0);
    assert_int_equal(fputc(1, f), 1);
    fclose(f);
    TOOL_EXPECT(r, tool, dir, 1, "too large", "big.bin", "o.uf2");
    runcli_write_text(dir, "a.bin", "abc");
    TOOL_EXPECT(r, tool, dir, 2, "--base", "a.bin", "o.uf2", "--base", "0x20000010");
    TOOL_EXPECT(r, tool, dir, 2, "--family", "a.bin", "o.uf2", "--family", "zebra");
    TOOL_EXPECT(r, tool, dir, 2, "usage", "a.bin");
    TOOL_EXPECT(r, tool, dir, 0, NULL, "a.bin", "o.uf2");
    {
        size_t n;
        uint8_t *u = slurp(out, &n);
        check_uf2(u, n, (const uint8_t *)"abc", 3, 0x20000000u);
        free(u);
    }
    free(r);
}

PL_TEST_MAIN(NULL, NULL, encode_sizes, built_image, built_flash_image, boot2crc_tool, cli_refuses_bad_input)
