/* su_hdl.h - the Verilated SU (hdl/su.sv) behind a C interface.
 *
 * A su_hdl_t drives one Verilated model in place of rtl_model/su.c. It is bound
 * to a su_t that serves as its container: the ports (s->in, s->out_sg,
 * s->out_ps, s->mem), the configuration (s->cfg, s->tol9) and the frame
 * constants (s->k) are read from it, and su_hdl_tick keeps its observable
 * registers (phase, line, sp, spilled), its statistics (s->st, s->ovf) and the
 * validation tap (s->tap) as su_tick would. So a pipeline (or a test bench)
 * sees no difference but the one that matters: the cycle is computed by the RTL.
 *
 * What stays in C: the corner shader (su_shade_corner_n) serves the RTL's shade
 * port, and the spill memory's contents live here (mem_t models only time).
 *
 * Models are compiled in by meson (hdl/meson.build: one Verilator build per
 * parameter set). Without Verilator su_hdl_models is empty and every attach
 * fails with a message saying so.
 */
#ifndef PL_HDL_SU_HDL_H
#define PL_HDL_SU_HDL_H

#include <stddef.h>
#include <stdint.h>

#include "su.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct su_hdl su_hdl_t;

/* The structural parameters of one Verilated model (su.sv's parameters). */
typedef struct su_hdl_model {
    const char *name;
    int adders, xy_int, xy_frac, z_bits, w_int, w_frac, attr_bits, normal_bits, stack_depth, has_cull;
    int exact;       /* su.projection: 0 affine, 1 exact */
    int h_bits;      /* exact: fmt.h_bits */
    int multipliers; /* exact: su.multipliers */
    su_hdl_t *(*create)(void);
} su_hdl_model_t;

extern const su_hdl_model_t su_hdl_models[];
extern const int su_hdl_n_models;

/* 1 if this build has Verilated models. */
int su_hdl_available(void);
/* The model whose parameters match cfg (su.projection, su.adders, the formats,
 * su.stack_depth, shade.normal_bits, and in exact mode fmt.h_bits and
 * su.multipliers; su.cull_backfaces needs has_cull), or NULL with a message in
 * msg naming what is missing. su.rounding, fmt.overflow, su.split_form,
 * su.div_cycles and the other run-time keys are registers of every model. */
const su_hdl_model_t *su_hdl_find(const rtl_config_t *cfg, char *msg, size_t cap);
/* Binds model m to the initialised su_t s (su_init done; s->k loaded). NULL
 * with a message when m does not fit s->cfg or the model cannot be made. */
su_hdl_t *su_hdl_attach(su_t *s, const su_hdl_model_t *m, char *msg, size_t cap);
void su_hdl_free(su_hdl_t *h);
/* One clock of the RTL, with su_tick's effects on the container. */
void su_hdl_tick(su_hdl_t *h);
/* The function table for rtl_pipe_t.su_ops (pipeline.h): ctx is the su_hdl_t. */
extern const struct rtl_su_ops su_hdl_ops;

#ifdef __cplusplus
}
#endif

#endif
