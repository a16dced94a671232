/* hwcfg.h - the hardware description: an INI file and --hw-set KEY=VALUE
 * assignments applied over the defaults (rtl_config_default) into an
 * rtl_config_t.
 *
 * Keys: clock_hz at the top level (before any section), then
 *   [su]   adders stack_depth max_depth rounding flatness_px shade_cycles
 *   [fmt]  xy_int_bits xy_frac_bits z_bits w_int_bits w_frac_bits attr_bits overflow
 *   [ps]   buffer memory_slots
 *   [sg]   max_active setup_cycles frac_bits
 *   [zb]   pixels_per_clock setup_cycles
 *   [mem]  bus_bytes latency burst
 *   [fifo] depth (all four FIFOs) and ps_su su_ps su_sg sg_zb (one FIFO each)
 *   [link] speed efficiency format buffer_bytes (the USB link LO feeds)
 *   [sim]  su skip cycle_cap (how the model runs, not hardware: rtl_model/top.h)
 *   [shade] normal_bits rsqrt_bits log_bits exp_bits phong_cycles blinn_cycles sg_setup_cycles
 * Key KEY of section S is named "S.KEY" in messages and in --hw-set. Every key,
 * its range, default and meaning is registered once in hwcfg.c; hwcfg_print and
 * hwcfg_write_markdown read that table.
 *
 * Sources. A file, one hwcfg_set, or one hwcfg_set_list is a "source". Within a
 * source a per-FIFO key wins over fifo.depth whatever their order; a later
 * source overrides an earlier one key by key (fifo.depth in a later source sets
 * all four FIFOs). Each value is range-checked as it is read; rules that tie
 * keys together (format widths) are checked by hwcfg_check, which the caller
 * runs once after all sources are applied.
 *
 * File syntax (inih): "[section]" lines, "key = value" (or "key: value"),
 * whole-line comments starting with ';' or '#', inline comments " ; text".
 * Leading whitespace is ignored (no continuation lines). Refused: unknown
 * sections or keys, a key given twice in one file, malformed lines, NUL bytes,
 * lines longer than inih's line buffer, files over HWCFG_MAX_FILE_BYTES.
 *
 * Every function returns PL_OK or a negative pl_err and then fills *d (may be
 * NULL): file is the path, "<buffer name>" or "--hw-set", line the 1-based
 * line in a file (0 otherwise), msg e.g.
 *   unknown key 'su.adderz'
 *   unknown section [foo]
 *   su.adders: value 0 out of range (1..1024)
 *   su.adders: 'x' is not an integer
 *   duplicate key 'su.adders' (first set on line 3)
 * Codes: PL_ERR_PARSE (syntax, unknown or duplicate key, not a number or
 * name), PL_ERR_RANGE (out of range, cross-field rules), PL_ERR_USAGE (not
 * KEY=VALUE), PL_ERR_IO (open/read), PL_ERR_NOMEM (over the size limit).
 * On failure *c is left unchanged.
 */
#ifndef PL_HWCFG_H
#define PL_HWCFG_H

#include <stddef.h>
#include <stdio.h>

#include "pl_error.h"
#include "rtl.h"

/* The smallest flatness tolerance, in pixels, any engine takes (--tolerance,
 * su.flatness_px). The subdivision work grows as 1/tolerance; below 1/64 px
 * a piece is flat to far less than the depth and colour formats resolve. */
#define PL_TOL_MIN_PX (1.0 / 64.0)

#define HWCFG_MAX_FILE_BYTES (1024u * 1024u) /* a larger description is refused */

/* Apply the INI text buf[0..len) (need not be NUL-terminated) over *c. name is
 * used only in diagnostics. */
int hwcfg_load_buffer(rtl_config_t *c, const char *buf, size_t len, const char *name, pl_diag_t *d);

/* Read path (at most HWCFG_MAX_FILE_BYTES) and apply it as hwcfg_load_buffer.
 * A missing, unreadable or directory path is PL_ERR_IO with the OS message. */
int hwcfg_load_file(rtl_config_t *c, const char *path, pl_diag_t *d);

/* One "KEY=VALUE" (e.g. "su.adders=32", "clock_hz=200000000"); diagnostics
 * name the file "--hw-set". */
int hwcfg_set(rtl_config_t *c, const char *assignment, pl_diag_t *d);

/* n assignments as one source: a per-FIFO key wins over fifo.depth whatever
 * the order; a key repeated in the list takes its last value. */
int hwcfg_set_list(rtl_config_t *c, int n, const char *const *assignments, pl_diag_t *d);

/* Every key's range, then the cross-field rules (format widths). */
int hwcfg_check(const rtl_config_t *c, pl_diag_t *d);

/* The effective configuration as an INI file that hwcfg_load_buffer reads back
 * to the same configuration; each key is preceded by
 * "# <meaning> (default <default>, range <range>)". */
void hwcfg_print(FILE *f, const rtl_config_t *c);

/* A Markdown table of every key (key | default | range | meaning) followed by
 * the cross-field rules, for docs. */
void hwcfg_write_markdown(FILE *f);

#endif
