/* su_ports.h - the ONE mapping between the C model's messages (rtl_piece_t,
 * rtl_quad_t) and the packed ports of hdl/su.sv (in_data, ps_data,
 * spill_wdata/rdata, cur_data: a piece; sg_data: a quad). The layout is
 * su.sv's localparams OFF_* and Q_*, LSB first; change both together.
 *
 * Piece: kind 1 | depth 8 | line 32 | ztol ZW | pid 32 | u0 32 | v0 32 | ul 8 |
 *        vl 8 | [exact: hn HW] | 16 control points n = 4 i + j ([u][v]), each
 *        x XYW, y XYW, z ZW (exact: H HW), wx WW, wy WW, wz WW.
 * Quad:  kind 1 | line 32 | x[4] XYW | y[4] XYW | z[4] ZW | a[4] AW |
 *        n[4][3] NW | ex[4][2] XYW | ey[4][2] XYW | pid 32 | u0 32 | v0 32 |
 *        ul 8 | vl 8 | [exact: hq[4] HW].
 * x, y, wx..wz and n are signed (two's complement in their width), z, H, hn,
 * hq, ztol and a unsigned. Ports are arrays of 32-bit words (Verilator's VlWide layout).
 */
#ifndef PL_HDL_SU_PORTS_H
#define PL_HDL_SU_PORTS_H

#include <stdint.h>

#include "rtl.h"
#include "su.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Field widths of one configuration (its formats). */
typedef struct su_port_geom {
    unsigned xyw, zw, ww, aw, nw;
    unsigned hw;  /* su.projection = exact: fmt.h_bits; 0 in affine (no hn, no hq) */
    unsigned zcw; /* component C_Z: hw in exact, else zw */
} su_port_geom_t;

void su_port_geom(const su_cfg_t *cfg, su_port_geom_t *g);
unsigned su_port_piece_bits(const su_port_geom_t *g);
unsigned su_port_quad_bits(const su_port_geom_t *g);
/* w holds (su_port_piece_bits + 31) / 32 words; every bit is written. */
void su_port_pack_piece(const su_port_geom_t *g, const rtl_piece_t *p, uint32_t *w);
/* p is cleared first (padding too), so memcmp of two unpacked pieces works. */
void su_port_unpack_piece(const su_port_geom_t *g, const uint32_t *w, rtl_piece_t *p);
void su_port_unpack_quad(const su_port_geom_t *g, const uint32_t *w, rtl_quad_t *q);
/* The shade port's inputs: intensity a (AW bits), normal n (3 x NW bits). */
void su_port_pack_normal(const su_port_geom_t *g, const fx_t n[3], uint32_t *w);

/* Field-by-field equality of two messages (padding ignored): 1 if equal. */
int su_port_piece_eq(const rtl_piece_t *a, const rtl_piece_t *b);
int su_port_quad_eq(const rtl_quad_t *a, const rtl_quad_t *b);

#ifdef __cplusplus
}
#endif

#endif
