/* test_uf2.c - the UF2 writer of the board image (firmware/tools): blocks
 * parsed back by an independent reader written from the UF2 specification
 * (magic numbers, flags, family ID, target addresses, block numbering,
 * payload), the built patchline-board.uf2 against patchline-board.bin, and
 * uf2conv's refusals of bad input. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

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

/* The UF2 the build wrote matches the BIN it came from (skipped without a
 * firmware build). */
static void built_image(void **state)
{
    const char *uf2p = getenv("PL_FW_UF2"), *binp = getenv("PL_FW_IMAGE");
    uint8_t *uf2, *bin;
    size_t un, bn;
    (void)state;
    if (!uf2p || !binp) {
        skip();
        return;
    }
    uf2 = slurp(uf2p, &un);
    bin = slurp(binp, &bn);
    check_uf2(uf2, un, bin, bn, 0x20000000u);
    /* the image starts with its vector table: SP in SCRATCH_Y, a Thumb reset handler in the image */
    assert_true(rd32(bin) > 0x20000000u && rd32(bin) <= 0x20042000u);
    assert_true((rd32(bin + 4) & 1u) && (rd32(bin + 4) & ~1u) < 0x20000000u + bn);
    free(uf2);
    free(bin);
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
    assert_int_equal(fixture_tmpdir("uf2", dir, sizeof dir), 0);
    runcli_path(out, sizeof out, dir, "o.uf2");
    {
        const char *a[] = {"missing.bin", "o.uf2", NULL};
        runcli_capture(r, tool, a, dir, NULL, 10000);
        runcli_expect(r, 1, "missing.bin");
    }
    runcli_write_text(dir, "empty.bin", "");
    {
        const char *a[] = {"empty.bin", "o.uf2", NULL};
        runcli_capture(r, tool, a, dir, NULL, 10000);
        runcli_expect(r, 1, "empty");
    }
    runcli_path(path, sizeof path, dir, "big.bin");
    f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fseek(f, 256 * 1024, SEEK_SET), 0);
    assert_int_equal(fputc(1, f), 1);
    fclose(f);
    {
        const char *a[] = {"big.bin", "o.uf2", NULL};
        runcli_capture(r, tool, a, dir, NULL, 10000);
        runcli_expect(r, 1, "too large");
    }
    runcli_write_text(dir, "a.bin", "abc");
    {
        const char *a[] = {"a.bin", "o.uf2", "--base", "0x20000010", NULL};
        runcli_capture(r, tool, a, dir, NULL, 10000);
        runcli_expect(r, 2, "--base");
    }
    {
        const char *a[] = {"a.bin", "o.uf2", "--family", "zebra", NULL};
        runcli_capture(r, tool, a, dir, NULL, 10000);
        runcli_expect(r, 2, "--family");
    }
    {
        const char *a[] = {"a.bin", NULL};
        runcli_capture(r, tool, a, dir, NULL, 10000);
        runcli_expect(r, 2, "usage");
    }
    {
        const char *a[] = {"a.bin", "o.uf2", NULL};
        size_t n;
        uint8_t *u;
        runcli_capture(r, tool, a, dir, NULL, 10000);
        runcli_expect(r, 0, NULL);
        u = slurp(out, &n);
        check_uf2(u, n, (const uint8_t *)"abc", 3, 0x20000000u);
        free(u);
    }
    free(r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(encode_sizes),
        cmocka_unit_test(built_image),
        cmocka_unit_test(cli_refuses_bad_input),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
