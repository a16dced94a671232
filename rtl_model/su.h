/* su.h - Bernstein subdivision unit (SU).
 *
 *            +-----------------------------+
 *  ps_su --->| in           out_sg         |---> su_sg (quads, EOL)
 *  (pieces,  |   test / split / shade      |
 *   EOL)     |   depth-first stack         |---> su_ps (pieces back to PS, EOL)
 *            | spill port (mem SPILL)      |
 *            +-----------------------------+
 *
 * Per piece popped (from its stack first, else from the input FIFO):
 *  TEST   hull bounds (x, y min/max over the 16 control points) and the flatness
 *         test; costs ceil(test_adds / su.adders) cycles, see su_test_adds();
 *         with su.cull_backfaces = 1 also the back-face test, ceil((test_adds +
 *         cull_adds) / su.adders) cycles, see su_cull_adds().
 *         With yc = line + 0.5 (cfg.xy units):
 *           cull    if xmax < 0.5, xmin > W - 0.5, ymax < yc or ymin > H - 0.5;
 *           return  if ymin > yc: the piece goes back to PS (out_ps);
 *           back    if su.cull_backfaces and the piece is back-facing (below):
 *                   dropped, counted in backface_culled (not in culled);
 *           flat    if flat, or depth >= su.max_depth (counted as a depth-limit hit);
 *           split   otherwise.
 *  BACK-FACE (integer, exact). The front side of a patch is the side of
 *         dP/du x dP/dv (u = first index); de Casteljau keeps it on subpieces.
 *         For each of the 9 control-net quads (i,j)-(i+1,j+1), i, j in 0..2,
 *         the diagonals d1 = P(i+1,j+1) - P(i,j), d2 = P(i,j+1) - P(i+1,j) in
 *         screen x, y give A = d1.x d2.y - d1.y d2.x (twice the projected
 *         quad's signed area in the u, v sense). Screen y grows downward and
 *         screen (x, y, zs) is right-handed with the eye at -zs, so a quad
 *         whose normal faces the eye has A < 0. Back-facing iff A > 0 for all
 *         9 quads (strict: a quad seen edge-on, A = 0, keeps the piece).
 *  FLATNESS (integer, exact: no rounding). For each control point (i,j) not a
 *         corner, D_ij = 9 P_ij - [(3-i)(3-j) P00 + i(3-j) P30 + (3-i)j P03 + ij P33]
 *         (9 times its deviation from the bilinear interpolant of the corners).
 *         Flat iff for every such point |D.x| <= T, |D.y| <= T and |D.z| <= 9 ztol,
 *         where T = 9 * round(su.flatness_px * 2^xy_frac).
 *         Split direction: U_ij = 3 P_ij - [(3-i) P0j + i P3j] for i in {1,2}, all j
 *         (the u-curves' deviation from their chords) and V_ij likewise along v.
 *         If the xy test failed: du = max |U.x|, |U.y|; dv likewise; else (only z
 *         failed) du = max |U.z|, dv = max |V.z|. Split u if du >= dv, else v.
 *  SPLIT  de Casteljau at 1/2 of the 4 curves of that direction, every component,
 *         su.split_form = paper (default): Q1 = (P0+P1)>>1, R2 = (P2+P3)>>1,
 *         M = (P1+P2)>>2, Q2 = (Q1>>1) + M, R1 = M + (R2>>1), Q3 = R0 =
 *         (Q2+R1)>>1, Q0 = P0, R3 = P3; halves: M = (P1+P2)>>1, Q2 = (Q1+M)>>1,
 *         R1 = (M+R2)>>1, the rest alike:
 *         6 adds and 6 shifts per curve and component, each shift rounded by
 *         su.rounding (fx_shr). 4 * 6 * RTL_NCOMP = 144 adds:
 *         ceil(144 / su.adders) cycles. The low half is tested next; the high
 *         half is pushed on the stack. The validation sideband (rtl.h) halves
 *         its box: direction u gives lo u0 = 2 u0, hi u0 = 2 u0 + 1, both
 *         ul + 1; v likewise. Each quad carries its flat piece's sideband.
 *  SHADE  a flat piece: each corner's intensity, su.shade_cycles per corner
 *         (see su_shade_corner: the normal from the corner's own world-space
 *         control points, skipping differences within the splits' rounding
 *         noise of 4 (depth + 1) LSB, as at a collapsed edge; oriented towards
 *         the eye; s * max(0, L.N) with an integer square root), then the quad
 *         goes to out_sg.
 * EXACT (su.projection = exact, the default; rtl.h): components C_X, C_Y, C_Z
 *         hold X = x H, Y = y H and H, and the piece carries n' (hn). TEST
 *         decides on the rational piece without a division (su.c has the
 *         counts, docs/fixed-point.md the proofs): cull and return as the signs
 *         of X_i - c H_i for every control point (c = 1/2, W - 1/2, yc,
 *         H - 1/2); flat iff, for x and y,
 *           h_min max|D^S| + max|S| max|D^H| <= 9 T H00 hc_min h_min
 *         with S = H00 P - P00 H and D the deviations above of S and of H,
 *         and n' max|D^H| <= 9 ztol h_min hc_min; the direction from the
 *         chords of S (x,y failed) or of H; back-face on the projected net by
 *         cross-multiplication. TEST costs ceil(667 / su.adders) +
 *         ceil(118 / su.multipliers) cycles (721 and 208 with
 *         su.cull_backfaces). SPLIT is the same (H is split like z).
 *  PROJECT a flat piece's corners x = X/H, y = Y/H, zs = 1 - n'/H and its
 *         boundary curves' interior points x, y (28 quotients, rounded to
 *         nearest, ties away from zero), su.div_cycles each, beside SHADE:
 *         max(0, 28 su.div_cycles - 4 su.shade_cycles) cycles of its own
 *         before SHADE. The quad to SG is in screen space in both modes.
 * Stack: entries beyond su.stack_depth on chip are spilled to memory (MEM_SPILL
 * write of rtl_piece_bytes(cfg)) and filled back when the on-chip part is empty.
 * An EOL(j) from PS is taken only when the stack is empty; it is forwarded to
 * out_sg, then to out_ps, and the SU's line register becomes j + 1.
 */
#ifndef RTL_SU_H
#define RTL_SU_H

#include <stdint.h>

#include "fifo.h"
#include "mem.h"
#include "rtl.h"

#define SU_STACK_MAX 64 /* su.max_depth <= 48, so depth-first never needs more */

/* su_stats_t and its counters, SU_STATS: counters.h (the stats registry). */

/* Frame constants, loaded by the host before the frame (registers). */
typedef struct su_consts {
    fx_t light[3]; /* unit direction towards the light, Q1.15 (15 fraction bits) */
    fx_t eye[3];   /* eye position in the normalised world frame, cfg.w */
    fx_t refl;     /* reflectance s, cfg.a */
} su_consts_t;

typedef enum su_phase { SU_P_IDLE = 0, SU_P_TEST, SU_P_SPLIT, SU_P_SHADE, SU_P_OUT_SG, SU_P_OUT_PS,
                        SU_P_SPILL, SU_P_FILL, SU_P_EOL_SG, SU_P_EOL_PS, SU_P_PROJECT } su_phase_t;

/* The design keys SU reads, with rtl_config_t's names (rtl_su_cfg fills it;
 * the sample grid with anti-aliasing, pipeline.h). */
typedef struct su_cfg {
    int width, height;
    fx_fmt_t xy, z, w, a, h;
    fx_overflow_t overflow;
    int su_adders, su_stack_depth, su_max_depth;
    fx_round_t su_rounding;
    double su_flatness_px;
    int su_shade_cycles, su_cull_backfaces;
    rtl_projection_t su_projection;
    rtl_split_form_t su_split_form;
    int su_multipliers, su_div_cycles;
    int shade_model, shade_normal_bits;
} su_cfg_t;
su_cfg_t rtl_su_cfg(const rtl_config_t *c); /* rtl_config.c */

/* SPLIT's value ranges, from the configuration (su.c): each component's
 * format as lo and span = hi - lo, and the same per lane of the narrow path
 * (lane t * RTL_NCOMP + c), which runs in int32 when every format is at most
 * SU_NARROW_BITS wide (narrow = 1). */
#define SU_NARROW_BITS 29
typedef struct su_lanes {
    fx_t lo[RTL_NCOMP];
    uint64_t span[RTL_NCOMP];
    int32_t lo32[4 * RTL_NCOMP];
    uint32_t span32[4 * RTL_NCOMP];
    int narrow;
} su_lanes_t;

typedef struct su {
    su_cfg_t cfg;
    su_lanes_t lanes;     /* SPLIT's ranges, from cfg at su_init */
    su_consts_t k;
    fifo_t *in, *out_sg, *out_ps;
    mem_t *mem;
    fx_t tol9;            /* T of the flatness test (su.h), from cfg at su_init */
    uint32_t test_adds, test_muls, test_cycles; /* TEST's operations and cycles, from cfg */
    uint32_t project_extra; /* exact: PROJECT cycles beyond SHADE's, from cfg */
    uint32_t piece_bytes; /* rtl_piece_bytes(cfg): a stack entry in memory */
    /* registers */
    int32_t line;         /* current scan line */
    su_phase_t phase;
    uint32_t countdown;   /* cycles left in the current phase's operation */
    rtl_piece_t cur;      /* piece being worked on */
    rtl_quad_t quad;      /* quad being shaded / sent */
    int split_dir;        /* decided by TEST */
    rtl_piece_t stack[SU_STACK_MAX];
    int sp;               /* entries in stack[0 .. sp) */
    /* Model state, not hardware: 1 if every control point of cur (of
     * stack[i]) is known to lie in its format, 0 if not known. A split of a
     * piece in range makes two pieces in range (su.c), so the check is made
     * once per piece taken from PS, where it is first needed. */
    int8_t cur_in, stack_in[SU_STACK_MAX];
    int spilled;          /* the bottom `spilled` entries are in memory */
    int32_t eol_line;
    su_stats_t st;
    uint64_t ovf;         /* values that did not fit their format */
    /* Validation tap (not hardware): when tap != NULL, every quad pushed to
     * out_sg is also appended to tap[tap_n++] while tap_n < tap_cap; beyond
     * that it is counted in tap_lost. The caller owns the buffer, sets tap and
     * tap_cap after su_init and empties it (tap_n = 0) when it likes: SU pushes
     * at most one quad per tick and none within a skipped stretch, so a host
     * that drains after every rtl_pipe_step never loses one with tap_cap >= 1. */
    rtl_quad_t *tap;
    uint32_t tap_cap, tap_n;
    uint64_t tap_lost;
} su_t;

/* Reads rtl_su_cfg(cfg). Returns 0, or -1 if the configuration is out of
 * range for this block. */
int su_init(su_t *s, const rtl_config_t *cfg, fifo_t *in, fifo_t *out_sg, fifo_t *out_ps, mem_t *mem);
void su_reset(su_t *s);
void su_tick(su_t *s);
/* Idle-stretch skipping, see rtl.h. */
uint64_t su_quiet(const su_t *s);
void su_skip(su_t *s, uint64_t k);

/* ---- the datapath, exposed for test benches and the float twin's tests ---- */
/* One curve split with the configured rounding; counts nothing. */
void su_split_curve(const fx_t p[4], fx_t q[4], fx_t r[4], fx_round_t rnd);
/* Split a piece in direction dir (0 = u, 1 = v) into lo and hi (depth + 1). */
void su_split_piece(const rtl_piece_t *in, int dir, fx_round_t rnd, rtl_piece_t *lo, rtl_piece_t *hi);
/* The block's SPLIT as cfg configures it: su.rounding, su.split_form, every
 * value fitted to its component's format by fmt.overflow and counted into
 * *ovf (may be NULL). */
void su_split_piece_cfg(const rtl_piece_t *in, int dir, const rtl_config_t *cfg, rtl_piece_t *lo, rtl_piece_t *hi,
                        uint64_t *ovf);
/* The flatness test; returns 1 if flat, else 0 and sets *dir. tol9 = T above. */
int su_flat(const rtl_piece_t *p, fx_t tol9, int *dir);
/* Adds the TEST phase performs (bounds compares + flatness), a constant. */
uint32_t su_test_adds(void);
/* Datapath operations the back-face test adds to TEST with su.cull_backfaces
 * (each multiply counted as one operation), a constant: 72. */
uint32_t su_cull_adds(void);
/* The back-face test above: 1 if every control-net quad faces away. */
int su_backfacing(const rtl_piece_t *p);
/* su.projection = exact: TEST's adder and multiplier operations for cfg
 * (affine: *muls = 0), the flatness test on the rational piece, the back-face
 * test on the projected net, and PROJECT's quotients (28). */
void su_test_ops(const rtl_config_t *cfg, uint32_t *adds, uint32_t *muls);
int su_flat_exact(const rtl_piece_t *p, const rtl_config_t *cfg, int *dir);
int su_backfacing_exact(const rtl_piece_t *p);
uint32_t su_project_quotients(void);
/* One curve split in the given su.split_form. */
void su_split_curve_form(const fx_t p[4], fx_t q[4], fx_t r[4], fx_round_t rnd, rtl_split_form_t form);
/* Corner intensity in cfg.a format (clamped to [0, 1]) of corner (ci, cj). */
fx_t su_shade_corner(const rtl_piece_t *p, int ci, int cj, const su_consts_t *k, const rtl_config_t *cfg);
/* The same, and when nout != NULL the corner's unit normal (oriented to the
 * eye; 0 when degenerate) at cfg->shade_normal_bits fraction bits, for ZB's
 * Phong and Blinn variants (zb_shade.h). */
fx_t su_shade_corner_n(const rtl_piece_t *p, int ci, int cj, const su_consts_t *k, const su_cfg_t *cfg,
                       fx_t nout[3]);
/* Bytes of one piece in memory (stack spill, patch memory); the validation
 * sideband (rtl.h) is not counted. */
uint32_t rtl_piece_bytes(const rtl_config_t *cfg);

#endif
