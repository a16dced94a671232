/* sg.c - span generator: edge set-up, per-line crossings and nonzero-winding
 * spans (contract in sg.h).
 *
 * Cycle costs, as modelled (S = sg.setup_cycles):
 *   quad      4 * S busy cycles; the pop cycle is the first of them, the quad
 *             enters the table (or is counted as an overflow) at the end of
 *             the last one.
 *   EOL(j)    sum over the active entries of max(1, n_spans) busy cycles, then
 *             1 cycle pushing EOL(j); the pop cycle does the first entry's work
 *             (or the EOL push when the table is empty). Every cycle a push
 *             finds `out` full is a stall_out on top of these.
 * An entry is retired (dropped, order of the others kept) in the cycle the
 * last entry of the line finishes: those with jlast <= j, i.e. after stepping.
 * A quad none of whose edges crosses a line still takes a slot until the next
 * EOL scans it (jlast = -1 retires it at once).
 *
 * Widths: sg_init refuses formats where width + xy_frac + sg.frac_bits > 62
 * (for cfg.xy, cfg.z and cfg.a), so a slope, a value at j0 and one step past
 * j1 all fit int64; the products before a division are 128-bit.
 */
#include "sg.h"

#include "zb_shade.h"

#include <string.h>

typedef sg_i128 sg__i128;

#define SG__MAX_DIM 16384

fx_t sg_div(sg_i128 n, fx_t d) { return fx_div_round(n, d); }

static int sg__sign(sg__i128 v) { return (v > 0) - (v < 0); }

static void sg__setup(const sg_cfg_t *cfg, const rtl_quad_t *q, sg_entry_t *out)
{
    unsigned f = cfg->xy.frac_bits, e = (unsigned)cfg->sg_frac_bits;
    fx_t pe = (fx_t)1 << e;        /* one raw unit in E extra fraction bits */
    fx_t pfe = (fx_t)1 << (f + e); /* one line, per-line slope scale */
    fx_t sx = 0, sy = 0;
    memset(out, 0, sizeof *out);
    for (int k = 0; k < 4; k++) {
        sx += q->x[k];
        sy += q->y[k];
    }
    out->jlast = -1;
    /* A cover this large already puts any crossing past its clamp, so bounding
     * it changes no result and keeps x + cover in range. */
    sg__i128 cap = (sg__i128)1 << (fx_width(&cfg->xy) + (int)e + 1);
    for (int k = 0; k < 4; k++) {
        sg_edge_t *ed = &out->e[k];
        int b = (k + 1) & 3;
        fx_t xa = q->x[k], ya = q->y[k], xb = q->x[b], yb = q->y[b];
        ed->j0 = 0;
        ed->j1 = -1;
        if (ya == yb)
            continue; /* horizontal: crosses no line under the half-open rule */
        int down = yb > ya;
        int t = down ? k : b, u = down ? b : k;
        /* the first line whose centre is at or below a cfg.xy value */
        int64_t j0 = fx_ceil_centre(q->y[t], f);
        int64_t j1 = fx_ceil_centre(q->y[u], f) - 1; /* centres in [y_t, y_b) */
        if (j0 < q->line)
            j0 = q->line;
        if (j1 > cfg->height - 1)
            j1 = cfg->height - 1;
        if (j1 < j0)
            continue;
        ed->j0 = (int32_t)j0;
        ed->j1 = (int32_t)j1;
        ed->wind = (int8_t)(down ? 1 : -1);
        fx_t dy = q->y[u] - q->y[t];
        /* yc(j0) - y_t at F + 1 fraction bits, against 2 * dy: the same ratio. */
        sg__i128 oy2 = (sg__i128)(2 * j0 + 1) * ((fx_t)1 << f) - 2 * (sg__i128)q->y[t];
        fx_t vt[3] = {q->x[t], q->z[t], q->a[t]}, vu[3] = {q->x[u], q->z[u], q->a[u]};
        fx_t v0[3], dv[3];
        for (int c = 0; c < 3; c++) {
            fx_t d = vu[c] - vt[c];
            dv[c] = fx_muldiv_round(d, pfe, 1, dy);
            v0[c] = vt[c] * pe + fx_muldiv_round(d, oy2, pe, 2 * dy);
        }
        ed->x = v0[0], ed->z = v0[1], ed->a = v0[2];
        ed->dx = dv[0], ed->dz = dv[1], ed->da = dv[2];
        for (int c = 0; c < 3; c++) { /* the normal, as a (all 0 with Gouraud) */
            fx_t d = q->n[u][c] - q->n[t][c];
            if (d == 0) { /* both divisions give 0 (fx_div_round(0, d) = 0) */
                ed->dn[c] = 0;
                ed->n[c] = q->n[t][c] * pe;
                continue;
            }
            ed->dn[c] = fx_muldiv_round(d, pfe, 1, dy);
            ed->n[c] = q->n[t][c] * pe + fx_muldiv_round(d, oy2, pe, 2 * dy);
        }
        /* Edge cover: out is the x direction away from the centroid. */
        sg__i128 D = (sg__i128)(4 * xa - sx) * (yb - ya) + (sg__i128)(sy - 4 * ya) * (xb - xa);
        int dir = sg__sign(D) * (down ? 1 : -1);
        sg__i128 emax = 0;
        fx_t c0 = xa < xb ? xa : xb, c1 = xa < xb ? xb : xa;
        for (int p = 0; p < 2; p++) {
            fx_t px = q->ex[k][p], py = q->ey[k][p];
            c0 = px < c0 ? px : c0;
            c1 = px > c1 ? px : c1;
            /* h: horizontal offset of p from the chord at p's height (rounded
             * by sg_div), E extra fraction bits. */
            sg__i128 h = (sg__i128)(px - xa) * pe - fx_muldiv_round(py - ya, xb - xa, pe, yb - ya);
            sg__i128 o = dir * h;
            if (o > emax)
                emax = o;
        }
        if (emax > cap)
            emax = cap;
        ed->cover = (fx_t)(dir * emax);
        ed->cx0 = c0 * pe; /* x range of the boundary curve's control points */
        ed->cx1 = c1 * pe;
        if (ed->j1 > out->jlast)
            out->jlast = ed->j1;
    }
}

typedef struct sg__xing {
    fx_t x, z, a;
    int w;
    const fx_t *n; /* the edge's normal (shader variants) */
} sg__xing_t;

static int sg__spans(const sg_cfg_t *cfg, const sg_entry_t *e, int32_t j, rtl_span_t out[4])
{
    (void)cfg;
    sg__xing_t xs[4];
    int n = 0;
    for (int k = 0; k < 4; k++) {
        const sg_edge_t *ed = &e->e[k];
        if (j < ed->j0 || j > ed->j1)
            continue;
        /* Moved out, then clamped to the x range of the edge's control points
         * (always: a rounded crossing never leaves the curve's hull either). */
        fx_t x = ed->x + ed->cover;
        if (x < ed->cx0)
            x = ed->cx0;
        if (x > ed->cx1)
            x = ed->cx1;
        sg__xing_t c = {x, ed->z, ed->a, ed->wind, ed->n};
        int i = n++;
        for (; i > 0 && xs[i - 1].x > c.x; i--) /* insertion by x; ties keep edge order */
            xs[i] = xs[i - 1];
        xs[i] = c;
    }
    int wn = 0, ns = 0;
    for (int i = 0; i + 1 < n; i++) {
        wn += xs[i].w;
        if (wn == 0 || !(xs[i + 1].x > xs[i].x))
            continue;
        rtl_span_t *s = &out[ns++]; /* every field set below */
        s->kind = K_ITEM;
        s->y = j;
        s->xl = xs[i].x, s->xr = xs[i + 1].x;
        s->zl = xs[i].z, s->zr = xs[i + 1].z;
        s->al = xs[i].a, s->ar = xs[i + 1].a;
        for (int c = 0; c < 3; c++) {
            s->nl[c] = xs[i].n[c];
            s->nr[c] = xs[i + 1].n[c];
        }
    }
    return ns;
}

static int sg__fmt_fits(const fx_fmt_t *f, int xy_frac, int e) { return fx_width(f) + xy_frac + e <= 62; }

void sg_setup(const rtl_config_t *cfg, const rtl_quad_t *q, sg_entry_t *out)
{
    sg_cfg_t c = rtl_sg_cfg(cfg);
    sg__setup(&c, q, out);
}

int sg_spans(const rtl_config_t *cfg, const sg_entry_t *e, int32_t j, rtl_span_t out[4])
{
    sg_cfg_t c = rtl_sg_cfg(cfg);
    return sg__spans(&c, e, j, out);
}

int sg_init(sg_t *g, const rtl_config_t *cfg, fifo_t *in, fifo_t *out, sg_entry_t *table)
{
    if (!g || !cfg || !in || !out || !table)
        return -1;
    if (cfg->sg_max_active < 1 || cfg->sg_max_active > (1 << 20))
        return -1;
    if (cfg->sg_setup_cycles < 1 || cfg->sg_setup_cycles > 100)
        return -1;
    if (cfg->sg_frac_bits < 0 || cfg->sg_frac_bits > 24)
        return -1;
    if (cfg->width < 1 || cfg->width > SG__MAX_DIM || cfg->height < 1 || cfg->height > SG__MAX_DIM)
        return -1;
    int f = cfg->xy.frac_bits, e = cfg->sg_frac_bits;
    if (!sg__fmt_fits(&cfg->xy, f, e) || !sg__fmt_fits(&cfg->z, f, e) || !sg__fmt_fits(&cfg->a, f, e))
        return -1;
    fx_fmt_t nf = {.int_bits = 1, .frac_bits = (uint8_t)cfg->shade_normal_bits, .is_signed = 1};
    if (cfg->shade_model != 0 && (cfg->shade_normal_bits < 6 || cfg->shade_normal_bits > 20 || !sg__fmt_fits(&nf, f, e) ||
                                  cfg->shade_sg_cycles < 0 || cfg->shade_sg_cycles > 100))
        return -1;
    memset(g, 0, sizeof *g);
    g->cfg = rtl_sg_cfg(cfg);
    g->shade_extra = zbs_sg_extra_cycles(cfg);
    g->in = in;
    g->out = out;
    g->table = table;
    sg_reset(g);
    return 0;
}

void sg_reset(sg_t *g)
{
    g->n_active = 0;
    g->phase = SG_P_IDLE;
    g->countdown = 0;
    g->line = 0;
    g->scan_idx = 0;
    memset(g->pend, 0, sizeof g->pend);
    g->n_pend = -1;
    g->i_pend = 0;
    memset(&g->st, 0, sizeof g->st);
}

/* End of SETUP: the entry built in table[n_active] becomes active, or the
 * quad is dropped because the table was full. */
static void sg__insert(sg_t *g)
{
    if (g->n_active < g->cfg.sg_max_active) {
        g->n_active++;
        if ((uint64_t)g->n_active > g->st.max_active)
            g->st.max_active = (uint64_t)g->n_active;
    } else {
        g->st.overflow++;
    }
    g->phase = SG_P_IDLE;
}

/* Drop the entries whose last line was this one, keeping the others' order. */
static void sg__retire(sg_t *g)
{
    int w = 0;
    for (int k = 0; k < g->n_active; k++) {
        if (g->table[k].jlast <= g->line) {
            g->st.retired++;
            continue;
        }
        if (w != k)
            g->table[w] = g->table[k];
        w++;
    }
    g->n_active = w;
}

/* One cycle of SCAN or EOL. */
static unit_state_t sg__scan(sg_t *g)
{
    if (g->phase == SG_P_EOL) {
        if (!fifo_ready(g->out))
            return U_STALL_OUT;
        rtl_span_t t;
        memset(&t, 0, sizeof t);
        t.kind = K_EOL;
        t.y = g->line;
        fifo_push(g->out, &t);
        g->st.eol++;
        g->phase = SG_P_IDLE;
        return U_BUSY;
    }
    sg_entry_t *en = &g->table[g->scan_idx];
    if (g->n_pend < 0) { /* first cycle on this entry */
        g->n_pend = sg__spans(&g->cfg, en, g->line, g->pend);
        g->i_pend = 0;
    }
    if (g->i_pend < g->n_pend) {
        if (!fifo_ready(g->out))
            return U_STALL_OUT;
        fifo_push(g->out, &g->pend[g->i_pend++]);
        g->st.spans_out++;
        if (g->i_pend < g->n_pend)
            return U_BUSY;
    }
    /* Entry done on this line: step the edges that crossed it. */
    for (int k = 0; k < 4; k++) {
        sg_edge_t *ed = &en->e[k];
        if (g->line < ed->j0 || g->line > ed->j1)
            continue;
        ed->x += ed->dx;
        ed->z += ed->dz;
        ed->a += ed->da;
        if (g->cfg.shade_model != ZBS_GOURAUD) /* the normals' steps are 0 with Gouraud */
            for (int c = 0; c < 3; c++)
                ed->n[c] += ed->dn[c];
    }
    g->st.quad_lines++;
    g->n_pend = -1;
    g->scan_idx++;
    if (g->scan_idx >= g->n_active) {
        sg__retire(g);
        g->phase = SG_P_EOL;
    }
    return U_BUSY;
}

void sg_tick(sg_t *g)
{
    unit_state_t s = U_BUSY;
    switch (g->phase) {
    case SG_P_IDLE: {
        if (!fifo_valid(g->in)) {
            s = U_IDLE;
            break;
        }
        rtl_quad_t q;
        fifo_pop(g->in, &q);
        if (q.kind == K_EOL) {
            g->line = q.line;
            g->scan_idx = 0;
            g->n_pend = -1;
            g->i_pend = 0;
            g->phase = g->n_active > 0 ? SG_P_SCAN : SG_P_EOL;
            s = sg__scan(g); /* the pop cycle does the first step */
            break;
        }
        g->st.quads_in++;
        /* The divider writes the free slot past the active region; with the
         * table full the edges are still set up (and counted), then dropped. */
        sg_entry_t spare;
        sg_entry_t *en = g->n_active < g->cfg.sg_max_active ? &g->table[g->n_active] : &spare;
        sg__setup(&g->cfg, &q, en);
        for (int k = 0; k < 4; k++)
            g->st.edges_setup += (uint64_t)(en->e[k].j1 >= en->e[k].j0);
        g->countdown = 4u * (uint32_t)(g->cfg.sg_setup_cycles + g->shade_extra) - 1u;
        g->phase = SG_P_SETUP;
        if (g->countdown == 0)
            sg__insert(g);
        break;
    }
    case SG_P_SETUP:
        if (--g->countdown == 0)
            sg__insert(g);
        break;
    case SG_P_SCAN:
    case SG_P_EOL:
        s = sg__scan(g);
        break;
    default:
        s = U_IDLE;
        break;
    }
    unit_count(&g->st.u, s);
}

/* Skip proof obligations (against sg_tick and sg__scan):
 *  - IDLE with the input empty: idle, changes nothing (SU, the producer, is
 *    quiet in a skip).
 *  - SETUP with countdown c: c busy ticks, the c-th inserting the entry
 *    (sg__insert: the table, counters, phase IDLE; nothing outside SG), then
 *    IDLE as above if the input is empty now.
 *  - SCAN with the entry's spans computed (n_pend >= 0) and one still to
 *    send, or EOL, while the output is full: stall_out, changes nothing (ZB,
 *    the consumer, is quiet, so the FIFO stays full).
 *  - anything else (a pop, the first cycle on an entry, a push): 0. */
uint64_t sg_quiet(const sg_t *g)
{
    switch (g->phase) {
    case SG_P_IDLE:
        return fifo_valid(g->in) ? 0 : RTL_QUIET_FOREVER;
    case SG_P_SETUP:
        return fifo_valid(g->in) ? g->countdown : RTL_QUIET_FOREVER;
    case SG_P_SCAN:
        return g->n_pend >= 0 && g->i_pend < g->n_pend && !fifo_ready(g->out) ? RTL_QUIET_FOREVER : 0;
    case SG_P_EOL:
        return fifo_ready(g->out) ? 0 : RTL_QUIET_FOREVER;
    default:
        return 0;
    }
}

void sg_skip(sg_t *g, uint64_t k)
{
    switch (g->phase) {
    case SG_P_IDLE:
        unit_count_n(&g->st.u, U_IDLE, k);
        break;
    case SG_P_SETUP: {
        uint64_t t = k < g->countdown ? k : g->countdown;
        g->countdown -= (uint32_t)t;
        unit_count_n(&g->st.u, U_BUSY, t);
        if (g->countdown == 0) {
            sg__insert(g);
            unit_count_n(&g->st.u, U_IDLE, k - t);
        }
        break;
    }
    default: /* SCAN or EOL, stalled on the output */
        unit_count_n(&g->st.u, U_STALL_OUT, k);
        break;
    }
}
