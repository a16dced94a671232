// su.sv - the Bernstein subdivision unit (SU) of patchline, synthesisable
// SystemVerilog (the subset Verilator 5.006 and Yosys 0.23 both accept).
//
// It is the RTL of rtl_model/su.c in both projection modes (parameter EXACT:
// 0 the paper's affine datapath, 1 exact perspective, the C model's default),
// matched bit for bit and cycle for cycle by the lockstep bench
// (tests/test_hdl.c). docs/hdl.md has
// the design; the port layout of a piece and a quad is written down ONCE, here
// (localparams OFF_* / Q_*), and mirrored once in hdl/su_ports.h.
//
// Ports (one clock, synchronous active-high reset):
//   in_*      PS -> SU FIFO head: in_valid and in_data (the head entry); the SU
//             takes it in a cycle by asserting in_pop (valid/ready: in_pop is
//             the ready of a transfer and is never high without in_valid);
//   sg_*      SU -> SG: sg_valid with sg_data, transferred when sg_ready;
//   ps_*      SU -> PS (returned pieces, EOL): ps_valid/ps_data/ps_ready;
//             the ready inputs are rtl_model/fifo.h's "not full after this
//             cycle's pop" and a pushed entry is visible the next cycle;
//   spill_*   the stack's memory port (mem SPILL): spill_req issues one
//             request of a whole piece (spill_we 1: write spill_wdata at entry
//             spill_addr; 0: read entry spill_addr), spill_busy is the port's
//             mem_busy (high from the request until the transfer is done);
//             spill_rdata holds the entry read while a fill completes;
//   shade_*   the corner shader, served outside (see docs/hdl.md): in a SHADE
//             cycle that shades a corner, shade_req is high with shade_corner
//             (0..3, corners (0,0) (3,0) (3,3) (0,3)) and the piece on cur_data;
//             shade_a / shade_n are that corner's intensity and unit normal,
//             taken at the clock edge;
//   cfg_*     host-loaded registers (the C model's run-time keys);
//   status    ustate (the cycle's accounting: 0 idle, 1 busy, 2 stall_in,
//             3 stall_out, as unit_state_t), phase (su_phase_t), sp, spilled,
//             line, and one-cycle event strobes for the statistics.
module su #(
    parameter int ADDERS      = 16, // su.adders: TEST ceil(519/ADDERS) (+72 ops with cull), SPLIT ceil(144/ADDERS)
    parameter int XY_INT      = 15, // fmt.xy_int_bits (signed)
    parameter int XY_FRAC     = 8,  // fmt.xy_frac_bits
    parameter int Z_BITS      = 24, // fmt.z_bits (unsigned fraction)
    parameter int W_INT       = 3,  // fmt.w_int_bits (signed)
    parameter int W_FRAC      = 20, // fmt.w_frac_bits
    parameter int A_BITS      = 12, // fmt.attr_bits (cfg.a is unsigned 1.A_BITS)
    parameter int N_BITS      = 14, // shade.normal_bits (normals s1.N_BITS)
    parameter int STACK_DEPTH = 16, // su.stack_depth: on-chip entries
    parameter int HAS_CULL    = 1,  // 0: no back-face datapath (cfg_cull must be 0)
    parameter int EXACT       = 0,  // su.projection: 0 affine (the paper's), 1 exact (homogeneous X, Y, H)
    parameter int H_BITS      = 24, // fmt.h_bits (exact: H unsigned, 1 integer bit, H_BITS - 1 fraction bits)
    parameter int MULTS       = 32  // su.multipliers (exact): TEST's multiplier stage, ceil(118/MULTS) cycles
) (
    input  logic clk,
    input  logic rst,
    // configuration registers
    input  logic [1:0]  cfg_rounding,   // 0 trunc, 1 half_up, 2 half_even
    input  logic        cfg_halves,     // su.split_form: 0 paper, 1 halves
    input  logic [9:0]  cfg_div_cycles, // su.div_cycles (exact), 1..1000
    input  logic        cfg_overflow,   // 0 saturate, 1 wrap
    input  logic        cfg_cull,       // su.cull_backfaces
    input  logic [5:0]  cfg_max_depth,  // su.max_depth, 1..48
    input  logic [14:0] cfg_width,      // frame width, 1..16384
    input  logic [14:0] cfg_height,
    input  logic [9:0]  cfg_shade_cycles, // su.shade_cycles, 1..1000
    input  logic [TOLW-1:0] cfg_tol9,   // T = 9 round(flatness 2^frac), clamped to TOLW bits
    // PS -> SU
    input  logic in_valid,
    input  logic [PIECE_W-1:0] in_data,
    output logic in_pop,
    // SU -> SG
    output logic sg_valid,
    output logic [QUAD_W-1:0] sg_data,
    input  logic sg_ready,
    // SU -> PS
    output logic ps_valid,
    output logic [PIECE_W-1:0] ps_data,
    input  logic ps_ready,
    // spill port
    output logic spill_req,
    output logic spill_we,
    output logic [5:0] spill_addr,
    output logic [PIECE_W-1:0] spill_wdata,
    input  logic spill_busy,
    input  logic [PIECE_W-1:0] spill_rdata,
    // corner shader port
    output logic shade_req,
    output logic [1:0] shade_corner,
    output logic [PIECE_W-1:0] cur_data,
    input  logic [AW-1:0] shade_a,
    input  logic [3*NW-1:0] shade_n,
    // status
    output logic [1:0] ustate,
    output logic [3:0] phase_o,
    output logic [6:0] sp_o,
    output logic [6:0] spilled_o,
    output logic [31:0] line_o,
    output logic [7:0] cur_depth_o,
    output logic ev_test, ev_split, ev_flat, ev_depth, ev_cull, ev_back, ev_ret,
    output logic ev_spill, ev_fill, ev_shade, ev_quad, ev_eol,
    output logic [7:0] ovf_inc,
    output logic [7:0] ovf_q     // exact: the PROJECT quotients' overflows, in the TEST cycle that makes a quad
);
    // ---- widths ----
    localparam int XYW = 1 + XY_INT + XY_FRAC;
    localparam int ZW  = Z_BITS;
    localparam int WW  = 1 + W_INT + W_FRAC;
    localparam int AW  = 1 + A_BITS;
    localparam int NW  = N_BITS + 2;
    localparam int HW  = H_BITS;
    localparam int ZC  = EXACT != 0 ? HW : ZW;  // component 2: z (affine) or H (exact), unsigned
    localparam int HNW = EXACT != 0 ? HW : 0;   // n' in the piece header (exact)
    // internal component width: every component sign-extended (z, H zero-extended)
    localparam int CW0 = XYW > ZC + 1 ? XYW : ZC + 1;
    localparam int CW  = CW0 > WW ? CW0 : WW;
    localparam int EW  = CW + 2;     // sums and halvings of the split
    localparam int DW  = CW + 6;     // flatness deviations 9P - (...) and chord deviations
    // T's register: affine |D| <= T with T < 2^(DW-1); exact: the flatness
    // test's left side is below 2^LWX (su_exact_test), so T clamped to LWX
    // bits changes no decision
    localparam int LWX = (XYW + HW + 2) + HW + 5 + (HW - 1);
    localparam int TOLW = EXACT != 0 ? LWX : DW - 1;
    localparam int BW  = 2 * XYW + 4; // back-face area terms
    localparam int CMPA = XYW + 2;
    localparam int CMPB = 36 + XY_FRAC;
    localparam int CMPW = CMPA > CMPB ? CMPA : CMPB;
    localparam int SW = STACK_DEPTH > 1 ? $clog2(STACK_DEPTH) : 1; // stack index bits

    // ---- the message layout (LSB first); hdl/su_ports.h mirrors it ----
    localparam int PTW      = 2 * XYW + ZC + 3 * WW;  // one control point
    localparam int OFF_KIND = 0;
    localparam int OFF_DEPTH = 1;
    localparam int OFF_LINE = 9;
    localparam int OFF_ZTOL = 41;
    localparam int OFF_PID  = OFF_ZTOL + ZW;
    localparam int OFF_U0   = OFF_PID + 32;
    localparam int OFF_V0   = OFF_U0 + 32;
    localparam int OFF_UL   = OFF_V0 + 32;
    localparam int OFF_VL   = OFF_UL + 8;
    localparam int OFF_HN   = OFF_VL + 8;             // exact: n' (HNW bits)
    localparam int OFF_P    = OFF_HN + HNW;
    localparam int PIECE_W  = OFF_P + 16 * PTW;
    localparam int Q_KIND = 0, Q_LINE = 1, Q_X = 33;
    localparam int Q_Y  = Q_X + 4 * XYW;
    localparam int Q_Z  = Q_Y + 4 * XYW;
    localparam int Q_A  = Q_Z + 4 * ZW;
    localparam int Q_N  = Q_A + 4 * AW;
    localparam int Q_EX = Q_N + 12 * NW;
    localparam int Q_EY = Q_EX + 8 * XYW;
    localparam int Q_PID = Q_EY + 8 * XYW;
    localparam int Q_U0 = Q_PID + 32, Q_V0 = Q_U0 + 32, Q_UL = Q_V0 + 32, Q_VL = Q_UL + 8;
    localparam int Q_HQ = Q_VL + 8;                    // exact: each corner's H (sideband)
    localparam int QUAD_W = Q_HQ + (EXACT != 0 ? 4 * HW : 0);

    // ---- cycle costs (rtl_model/su.c) ----
    localparam int TEST_OPS = 519, CULL_OPS = 72, SPLIT_OPS = 144;
    localparam int CT0A = (TEST_OPS + ADDERS - 1) / ADDERS;             // TEST, cull off (affine)
    localparam int CT1A = (TEST_OPS + CULL_OPS + ADDERS - 1) / ADDERS;  // TEST, cull on (affine)
    // exact: 667 adds and 118 multiplies (721 and 208 with back-face culling)
    localparam int CT0X = (667 + ADDERS - 1) / ADDERS + (118 + MULTS - 1) / MULTS;
    localparam int CT1X = (721 + ADDERS - 1) / ADDERS + (208 + MULTS - 1) / MULTS;
    localparam int CT0 = EXACT != 0 ? CT0X : CT0A;
    localparam int CT1 = EXACT != 0 ? CT1X : CT1A;
    localparam int CS  = (SPLIT_OPS + ADDERS - 1) / ADDERS;             // SPLIT
    // Datapath lanes: the TEST walks the 48 point-components (16 control
    // points, x y z) TP at a time in the CT0 - 1 cycles after the one that
    // takes the piece; the SPLIT forms SL of the 24 curve-components a cycle
    // in its CS cycles.
    localparam int TP  = (48 + CT0A - 2) / (CT0A - 1);
    localparam int TG  = (48 + TP - 1) / TP;
    localparam int SL  = (24 + CS - 1) / CS;
    localparam int SGN = (24 + SL - 1) / SL;

    localparam logic [3:0] P_IDLE = 4'd0, P_TEST = 4'd1, P_SPLIT = 4'd2, P_SHADE = 4'd3, P_OUT_SG = 4'd4,
                           P_OUT_PS = 4'd5, P_SPILL = 4'd6, P_FILL = 4'd7, P_EOL_SG = 4'd8, P_EOL_PS = 4'd9,
                           P_PROJECT = 4'd10;
    localparam logic [1:0] U_IDLE = 2'd0, U_BUSY = 2'd1, U_STALL_IN = 2'd2, U_STALL_OUT = 2'd3;

    // synthesis-time checks of the parameters (elaboration fails otherwise)
    if (CT0A < 2 && EXACT == 0) begin : g_bad_adders
        $error("su: ADDERS must be <= 518 so that TEST has a cycle after the take (docs/hdl.md)");
    end
    if (STACK_DEPTH < 1 || STACK_DEPTH > 63) begin : g_bad_depth
        $error("su: STACK_DEPTH must be 1..63");
    end

    // ---- registers ----
    logic [3:0]  phase;
    logic [9:0]  cd;          // countdown of TEST / SPLIT
    logic [15:0] pcd;         // countdown of PROJECT (exact)
    logic        issued;      // SPILL / FILL: the request is out
    logic [9:0]  sub;         // SHADE: cycles into the corner
    logic [1:0]  corner;      // SHADE: corner being shaded
    logic        split_dir;
    logic [6:0]  sp, spilled;
    logic signed [31:0] line, eol_line;
    // the piece being worked on: header and 96 components
    logic [7:0]  c_depth, c_ul, c_vl;
    logic [31:0] c_line, c_pid, c_u0, c_v0;
    logic [ZW-1:0] c_ztol;
    logic [HW-1:0] c_hn;      // exact: n'
    logic [96*CW-1:0] cur;
    // the split's high half (the staging slot), same fields
    logic [OFF_P-1:0] hi_hdr;     // its header (OFF_KIND .. OFF_P)
    logic [96*CW-1:0] hi;
    // quad attributes from the shader
    logic [4*AW-1:0] qa;
    logic [12*NW-1:0] qn;
    // on-chip stack: STACK_DEPTH packed pieces, a circular buffer indexed by
    // the stack position modulo STACK_DEPTH
    logic [PIECE_W-1:0] stk [0:STACK_DEPTH-1];
    // TEST accumulators
    logic signed [XYW-1:0] xmin, xmax, ymin, ymax;
    logic okx, oky, okz, bk;
    logic [DW-1:0] duxy, dvxy, duz, dvz;

    // ---- unpacking / packing of pieces ----
    logic [96*CW-1:0] in_arr, rd_arr, top_arr;
    logic [PIECE_W-1:0] top_piece;
    function automatic integer cwid(input integer c);
        cwid = c < 2 ? XYW : (c == 2 ? ZC : WW);
    endfunction
    function automatic integer coff(input integer c);
        coff = c < 2 ? c * XYW : (c == 2 ? 2 * XYW : 2 * XYW + ZC + (c - 3) * WW);
    endfunction

    logic [6:0] top_idx, bot_idx, push_idx;
    always_comb begin
        top_idx  = 7'((sp - 7'd1) % 7'(STACK_DEPTH));
        bot_idx  = 7'(spilled % 7'(STACK_DEPTH));
        push_idx = 7'(sp % 7'(STACK_DEPTH));
    end
    assign top_piece = stk[top_idx[SW-1:0]];

    // n' of the three sources (exact; 0 in affine)
    logic [HW-1:0] in_hn, top_hn, rd_hn;
    if (EXACT != 0) begin : g_hn
        assign in_hn = HW'(in_data[OFF_HN +: HNW]);
        assign top_hn = HW'(top_piece[OFF_HN +: HNW]);
        assign rd_hn = HW'(spill_rdata[OFF_HN +: HNW]);
    end else begin : g_nohn
        assign in_hn = '0;
        assign top_hn = '0;
        assign rd_hn = '0;
    end
    // PROJECT: 28 quotients of su.div_cycles each beside SHADE's 4 corners
    logic [15:0] pextra;
    always_comb begin : proj_cost
        logic [15:0] pq, sh;
        pq = 16'(cfg_div_cycles) * 16'd28;
        sh = 16'(cfg_shade_cycles) << 2;
        pextra = EXACT != 0 && pq > sh ? pq - sh : 16'd0;
    end
    logic [7:0] q_ovf;

    logic [96*CW-1:0] push_arr;   // what a push writes: hi (SPILL) or hi_next (end of SPLIT)
    logic [PIECE_W-1:0] push_piece, cur_piece;
    logic [96*CW-1:0] hi_next, cur_next;

    for (genvar e = 0; e < 96; e++) begin : g_pack
        localparam int N = e / 6, C = e % 6;
        localparam int W = cwid(C), O = OFF_P + N * PTW + coff(C);
        if (C == 2) begin : g_u
            assign in_arr[e*CW +: CW]  = CW'({{(CW-W){1'b0}}, in_data[O +: W]});
            assign rd_arr[e*CW +: CW]  = CW'({{(CW-W){1'b0}}, spill_rdata[O +: W]});
            assign top_arr[e*CW +: CW] = CW'({{(CW-W){1'b0}}, top_piece[O +: W]});
        end else begin : g_s
            assign in_arr[e*CW +: CW]  = CW'({{(CW-W){in_data[O+W-1]}}, in_data[O +: W]});
            assign rd_arr[e*CW +: CW]  = CW'({{(CW-W){spill_rdata[O+W-1]}}, spill_rdata[O +: W]});
            assign top_arr[e*CW +: CW] = CW'({{(CW-W){top_piece[O+W-1]}}, top_piece[O +: W]});
        end
        assign push_piece[O +: W] = push_arr[e*CW +: W];
        assign cur_piece[O +: W]  = cur[e*CW +: W];
    end
    // the high half's header: depth + 1, its sideband box the upper half
    // (rtl.h); formed at the end of SPLIT, held in hi_hdr through a SPILL
    logic [OFF_P-1:0] hi_hdr_next, hn_hdr;
    if (EXACT != 0) begin : g_hnh
        assign hn_hdr = OFF_P'(c_hn) << OFF_HN;
    end else begin : g_nohnh
        assign hn_hdr = '0;
    end
    always_comb begin
        hi_hdr_next = '0;
        hi_hdr_next[OFF_DEPTH +: 8] = c_depth + 8'd1;
        hi_hdr_next[OFF_LINE +: 32] = c_line;
        hi_hdr_next[OFF_ZTOL +: ZW] = c_ztol;
        hi_hdr_next[OFF_PID +: 32] = c_pid;
        hi_hdr_next[OFF_U0 +: 32] = split_dir ? c_u0 : (c_u0 << 1) | 32'd1;
        hi_hdr_next[OFF_V0 +: 32] = split_dir ? (c_v0 << 1) | 32'd1 : c_v0;
        hi_hdr_next[OFF_UL +: 8] = split_dir ? c_ul : c_ul + 8'd1;
        hi_hdr_next[OFF_VL +: 8] = split_dir ? c_vl + 8'd1 : c_vl;
        hi_hdr_next = hi_hdr_next | hn_hdr;
    end
    assign push_piece[OFF_P-1:0] = phase == P_SPLIT ? hi_hdr_next : hi_hdr;
    if (EXACT != 0) begin : g_hdr_x
        assign cur_piece[OFF_P-1:0] = {HNW'(c_hn), c_vl, c_ul, c_v0, c_u0, c_pid, c_ztol, c_line, c_depth, 1'b0};
    end else begin : g_hdr_a
        assign cur_piece[OFF_P-1:0] = {c_vl, c_ul, c_v0, c_u0, c_pid, c_ztol, c_line, c_depth, 1'b0};
    end
    assign cur_data = cur_piece;

    // ---- SPLIT lanes: curve q = g*SL + l, component q / 4, curve t = q % 4 ----
    logic [9:0] sg_idx;  // the SPLIT group of this cycle
    assign sg_idx = 10'(CS) - cd;
    logic signed [CW-1:0] lane_q [0:SL-1][0:3];
    logic signed [CW-1:0] lane_r [0:SL-1][0:3];
    logic [2:0] lane_ovf [0:SL-1];
    for (genvar l = 0; l < SL; l++) begin : g_split
        logic signed [CW-1:0] p0, p1, p2, p3, q1, q2, q3, r1, r2;
        logic [1:0] kind;
        // the curves this lane forms in each group: points 0..3 of component
        // CC, curve T, in direction u ([k][T]) and v ([T][k])
        logic [4*CW-1:0] cu [0:SGN-1];
        logic [4*CW-1:0] cv [0:SGN-1];
        logic [1:0] ck [0:SGN-1];
        for (genvar gg = 0; gg < SGN; gg++) begin : g_c
            localparam int Q = gg * SL + l;
            if (Q < 24) begin : g_on
                localparam int CC = Q / 4, T = Q % 4;
                for (genvar k = 0; k < 4; k++) begin : g_k
                    assign cu[gg][k*CW +: CW] = cur[((k * 4 + T) * 6 + CC) * CW +: CW];
                    assign cv[gg][k*CW +: CW] = cur[((T * 4 + k) * 6 + CC) * CW +: CW];
                end
                assign ck[gg] = CC < 2 ? 2'd0 : (CC == 2 ? 2'd1 : 2'd2);
            end else begin : g_off
                assign cu[gg] = '0;
                assign cv[gg] = '0;
                assign ck[gg] = 2'd0;
            end
        end
        always_comb begin : pick
            logic [4*CW-1:0] sel;
            sel = '0;
            kind = 2'd0;
            for (int gg = 0; gg < SGN; gg++)
                if (sg_idx == 10'(gg)) begin
                    sel = split_dir ? cv[gg] : cu[gg];
                    kind = ck[gg];
                end
            p0 = sel[0*CW +: CW];
            p1 = sel[1*CW +: CW];
            p2 = sel[2*CW +: CW];
            p3 = sel[3*CW +: CW];
        end
        su_split_lane #(.CW(CW), .XYW(XYW), .ZW(ZC), .WW(WW)) lane (
            .p0(p0), .p1(p1), .p2(p2), .p3(p3), .kind(kind), .rnd(cfg_rounding), .wrap(cfg_overflow),
            .halves(cfg_halves),
            .q1(q1), .q2(q2), .q3(q3), .r1(r1), .r2(r2), .novf(lane_ovf[l]));
        assign lane_q[l][0] = p0;
        assign lane_q[l][1] = q1;
        assign lane_q[l][2] = q2;
        assign lane_q[l][3] = q3;
        assign lane_r[l][0] = q3;
        assign lane_r[l][1] = r1;
        assign lane_r[l][2] = r2;
        assign lane_r[l][3] = p3;
    end
    // write-back: element e = (n, c) belongs in direction d to curve t (u: n % 4,
    // v: n / 4) at position k (u: n / 4, v: n % 4); curve index c*4 + t
    for (genvar e = 0; e < 96; e++) begin : g_wb
        localparam int N = e / 6, C = e % 6;
        localparam int QU = C * 4 + N % 4, KU = N / 4;
        localparam int QV = C * 4 + N / 4, KV = N % 4;
        always_comb begin
            cur_next[e*CW +: CW] = cur[e*CW +: CW];
            hi_next[e*CW +: CW] = hi[e*CW +: CW];
            if (!split_dir) begin
                if (sg_idx == 10'(QU / SL)) begin
                    cur_next[e*CW +: CW] = lane_q[QU % SL][KU];
                    hi_next[e*CW +: CW] = lane_r[QU % SL][KU];
                end
            end else begin
                if (sg_idx == 10'(QV / SL)) begin
                    cur_next[e*CW +: CW] = lane_q[QV % SL][KV];
                    hi_next[e*CW +: CW] = lane_r[QV % SL][KV];
                end
            end
        end
    end
    logic [7:0] split_ovf;
    always_comb begin
        split_ovf = '0;
        for (int l = 0; l < SL; l++) split_ovf = split_ovf + 8'(lane_ovf[l]);
    end

    // ---- TEST lanes: point n = g*TP + l, all of its terms ----
    logic signed [10:0] tg_idx;  // the TEST group of this cycle (negative: none)
    logic [9:0] ct;
    assign ct = cfg_cull ? 10'(CT1) : 10'(CT0);
    assign tg_idx = 11'(ct) - 11'sd1 - 11'(cd);
    logic signed [DW-1:0] ztol9;
    assign ztol9 = DW'(c_ztol) * DW'(9);
    logic t_act [0:TP-1];
    logic [1:0] t_c [0:TP-1];
    logic signed [XYW-1:0] t_v [0:TP-1];
    logic t_ok [0:TP-1];
    logic t_bk [0:TP-1];
    logic [DW-1:0] t_u [0:TP-1];
    logic [DW-1:0] t_w [0:TP-1];
    if (EXACT == 0) begin : g_aff
    for (genvar l = 0; l < TP; l++) begin : g_test
        // item W = g*TP + l of this cycle: component W % 3 of point W / 3, the
        // points its terms need, and for x the back-face quad's x, y
        localparam int CANW = 17 * CW + 7;
        logic [CANW-1:0] cand [0:TG-1];
        logic cact [0:TG-1];
        for (genvar gg = 0; gg < TG; gg++) begin : g_c
            localparam int W = gg * TP + l;
            if (W < 48) begin : g_on
                localparam int N = W / 3, C = W % 3, I = N / 4, J = N % 4;
                localparam int Q = I < 3 && J < 3 && C == 0 ? 1 : 0;   // this item does the back-face quad
                localparam int NB = Q ? N : 0;
                // field by field (one wide concatenation costs Verilator a copy per part)
                assign cand[gg][0 * CW +: CW] = cur[(N * 6 + C) * CW +: CW];
                assign cand[gg][1 * CW +: CW] = cur[(0 * 6 + C) * CW +: CW];
                assign cand[gg][2 * CW +: CW] = cur[(12 * 6 + C) * CW +: CW];
                assign cand[gg][3 * CW +: CW] = cur[(3 * 6 + C) * CW +: CW];
                assign cand[gg][4 * CW +: CW] = cur[(15 * 6 + C) * CW +: CW];
                assign cand[gg][5 * CW +: CW] = cur[((0 * 4 + J) * 6 + C) * CW +: CW];
                assign cand[gg][6 * CW +: CW] = cur[((3 * 4 + J) * 6 + C) * CW +: CW];
                assign cand[gg][7 * CW +: CW] = cur[((I * 4 + 0) * 6 + C) * CW +: CW];
                assign cand[gg][8 * CW +: CW] = cur[((I * 4 + 3) * 6 + C) * CW +: CW];
                assign cand[gg][9 * CW +: 2 * CW] = cur[N * 6 * CW +: 2 * CW];
                assign cand[gg][11 * CW +: 2 * CW] = cur[(NB + 5) * 6 * CW +: 2 * CW];
                assign cand[gg][13 * CW +: 2 * CW] = cur[(NB + 1) * 6 * CW +: 2 * CW];
                assign cand[gg][15 * CW +: 2 * CW] = cur[(NB + 4) * 6 * CW +: 2 * CW];
                assign cand[gg][17 * CW +: 7] = {1'(Q), 2'(C), 2'(I), 2'(J)};
                assign cact[gg] = 1'b1;
            end else begin : g_off
                assign cand[gg] = '0;
                assign cact[gg] = 1'b0;
            end
        end
        logic [CANW-1:0] sel;
        logic signed [CW-1:0] pt, c00, c30, c03, c33, u0, u3, v0, v3;
        logic [8*CW-1:0] bx;
        logic [1:0] pi, pj, pc;
        logic q;
        always_comb begin : pick
            sel = '0;
            t_act[l] = 1'b0;
            for (int gg = 0; gg < TG; gg++)
                if (tg_idx == 11'(gg)) begin
                    sel = cand[gg];
                    t_act[l] = cact[gg];
                end
        end
        assign {q, pc, pi, pj, bx, v3, v0, u3, u0, c33, c03, c30, c00, pt} = sel;
        assign t_c[l] = pc;
        assign t_v[l] = XYW'(pt);
        su_test_lane #(.CW(CW), .XYW(XYW), .HAS_CULL(HAS_CULL)) lane (
            .pt(pt), .c00(c00), .c30(c30), .c03(c03), .c33(c33), .u0(u0), .u3(u3), .v0(v0), .v3(v3),
            .bx(bx), .do_bk(q), .i(pi), .j(pj), .tol(pc == 2'd2 ? TOLW'(ztol9) : cfg_tol9),
            .ok(t_ok[l]), .bk(t_bk[l]), .ud(t_u[l]), .vd(t_w[l]));
    end
    end else begin : g_noaff // exact: the TEST decision is su_exact_test's (below)
        for (genvar l = 0; l < TP; l++) begin : g_z
            assign t_act[l] = 1'b0;
            assign t_c[l] = 2'd0;
            assign t_v[l] = '0;
            assign t_ok[l] = 1'b1;
            assign t_bk[l] = 1'b1;
            assign t_u[l] = '0;
            assign t_w[l] = '0;
        end
    end
    // the accumulators after this cycle's group
    logic signed [XYW-1:0] nxmin, nxmax, nymin, nymax;
    logic nokx, noky, nokz, nbk;
    logic [DW-1:0] nduxy, ndvxy, nduz, ndvz;
    always_comb begin
        nxmin = xmin; nxmax = xmax; nymin = ymin; nymax = ymax;
        nokx = okx; noky = oky; nokz = okz; nbk = bk;
        nduxy = duxy; ndvxy = dvxy; nduz = duz; ndvz = dvz;
        for (int l = 0; l < TP; l++) begin
            if (t_act[l]) begin
                nbk = nbk & t_bk[l];
                if (t_c[l] == 2'd0) begin
                    if (t_v[l] < nxmin) nxmin = t_v[l];
                    if (t_v[l] > nxmax) nxmax = t_v[l];
                    nokx = nokx & t_ok[l];
                end
                if (t_c[l] == 2'd1) begin
                    if (t_v[l] < nymin) nymin = t_v[l];
                    if (t_v[l] > nymax) nymax = t_v[l];
                    noky = noky & t_ok[l];
                end
                if (t_c[l] == 2'd2) begin
                    nokz = nokz & t_ok[l];
                    if (t_u[l] > nduz) nduz = t_u[l];
                    if (t_w[l] > ndvz) ndvz = t_w[l];
                end else begin
                    if (t_u[l] > nduxy) nduxy = t_u[l];
                    if (t_w[l] > ndvxy) ndvxy = t_w[l];
                end
            end
        end
    end
    // the decision: x < (c + 1/2) 2^f  <=>  2x < (2c + 1) 2^f, and likewise
    function automatic logic lt_half(input logic signed [XYW-1:0] x, input logic signed [33:0] c);
        lt_half = (CMPW'(x) <<< 1) < ((CMPW'(c) <<< 1) + CMPW'(1)) <<< XY_FRAC;
    endfunction
    function automatic logic gt_half(input logic signed [XYW-1:0] x, input logic signed [33:0] c);
        gt_half = (CMPW'(x) <<< 1) > ((CMPW'(c) <<< 1) - CMPW'(1)) <<< XY_FRAC;
    endfunction
    logic d_cull, d_ret, d_back, d_flat, d_dir, d_limit;
    if (EXACT == 0) begin : g_dec_a
        always_comb begin : decide
            logic xy_ok;
            logic [DW-1:0] du, dv;
            d_cull = lt_half(nxmax, 34'sd0) | gt_half(nxmin, 34'(cfg_width)) | lt_half(nymax, 34'(line))
                   | gt_half(nymin, 34'(cfg_height));
            d_ret = gt_half(nymin, 34'(line) + 34'sd1);
            d_back = HAS_CULL != 0 && cfg_cull && nbk;
            xy_ok = nokx & noky;
            d_flat = xy_ok & nokz;
            du = xy_ok ? nduz : nduxy;
            dv = xy_ok ? ndvz : ndvxy;
            d_dir = !(du >= dv);
        end
    end else begin : g_dec_x
        // exact: the whole decision on the rational piece in cur, formed in
        // one combinational block and taken in TEST's last cycle
        logic x_back;
        su_exact_test #(.CW(CW), .XYW(XYW), .XY_FRAC(XY_FRAC), .HW(HW), .ZW(ZW), .TOLW(TOLW), .HAS_CULL(HAS_CULL)) xt (
            .cur(cur), .line(line), .width(cfg_width), .height(cfg_height), .tol9(cfg_tol9), .ztol(c_ztol),
            .hn(c_hn), .cull(d_cull), .ret(d_ret), .flat(d_flat), .dir(d_dir), .back(x_back));
        assign d_back = HAS_CULL != 0 && cfg_cull && x_back;
    end
    assign d_limit = c_depth >= 8'(cfg_max_depth) || sp >= 7'd63;

    // ---- the control: one cycle of su_tick ----
    localparam logic [1:0] T_NONE = 2'd0, T_FIFO = 2'd1, T_STACK = 2'd2, T_FILL = 2'd3;
    logic [1:0] take;
    logic start_op;     // start TEST and count its first cycle (take, spill done)
    logic start_test;   // start TEST, first cycle next (end of SPLIT, pushed)
    logic fin_test, fin_split, do_push, shade_now;
    logic [3:0] n_phase;
    always_comb begin
        ustate = U_IDLE;
        n_phase = phase;
        take = T_NONE;
        start_op = 1'b0; start_test = 1'b0; fin_test = 1'b0; fin_split = 1'b0; do_push = 1'b0;
        shade_now = 1'b0;
        in_pop = 1'b0;
        sg_valid = 1'b0; ps_valid = 1'b0;
        spill_req = 1'b0; spill_we = 1'b0; spill_addr = '0;
        ev_test = 1'b0; ev_split = 1'b0; ev_flat = 1'b0; ev_depth = 1'b0; ev_cull = 1'b0; ev_back = 1'b0;
        ev_ret = 1'b0; ev_spill = 1'b0; ev_fill = 1'b0; ev_shade = 1'b0; ev_quad = 1'b0; ev_eol = 1'b0;
        ovf_inc = '0;
        ovf_q = '0;
        case (phase)
            P_IDLE: begin
                if (sp != 0) begin
                    if (sp > spilled) begin
                        take = T_STACK; start_op = 1'b1; ustate = U_BUSY;
                    end else begin
                        n_phase = P_FILL; ustate = U_STALL_IN;
                        if (!spill_busy) begin
                            spill_req = 1'b1; spill_we = 1'b0; spill_addr = 6'(spilled - 7'd1);
                        end
                    end
                end else if (in_valid) begin
                    in_pop = 1'b1; ustate = U_BUSY;
                    if (in_data[OFF_KIND]) n_phase = P_EOL_SG;
                    else begin
                        take = T_FIFO; start_op = 1'b1;
                    end
                end
            end
            P_TEST: begin
                ustate = U_BUSY;
                if (cd == 10'd1) fin_test = 1'b1;
            end
            P_SPLIT: begin
                ustate = U_BUSY;
                ovf_inc = split_ovf;
                if (cd == 10'd1) fin_split = 1'b1;
            end
            P_PROJECT: begin // the divider's cycles beyond SHADE's (exact)
                ustate = U_BUSY;
                if (pcd == 16'd1) n_phase = P_SHADE;
            end
            P_SHADE: begin
                ustate = U_BUSY;
                if (sub + 10'd1 == cfg_shade_cycles) begin
                    shade_now = 1'b1; ev_shade = 1'b1;
                    if (corner == 2'd3) n_phase = P_OUT_SG;
                end
            end
            P_OUT_SG: begin
                sg_valid = 1'b1;
                if (sg_ready) begin
                    ustate = U_BUSY; n_phase = P_IDLE; ev_quad = 1'b1;
                end else ustate = U_STALL_OUT;
            end
            P_OUT_PS: begin
                ps_valid = 1'b1;
                if (ps_ready) begin
                    ustate = U_BUSY; n_phase = P_IDLE; ev_ret = 1'b1;
                end else ustate = U_STALL_OUT;
            end
            P_SPILL: begin
                ustate = U_STALL_OUT;
                if (!issued) begin
                    if (!spill_busy) begin
                        spill_req = 1'b1; spill_we = 1'b1; spill_addr = 6'(spilled);
                    end
                end else if (!spill_busy) begin
                    ustate = U_BUSY; ev_spill = 1'b1; do_push = 1'b1; start_op = 1'b1;
                end
            end
            P_FILL: begin
                ustate = U_STALL_IN;
                if (!issued) begin
                    if (!spill_busy) begin
                        spill_req = 1'b1; spill_we = 1'b0; spill_addr = 6'(spilled - 7'd1);
                    end
                end else if (!spill_busy) begin
                    ustate = U_BUSY; ev_fill = 1'b1; take = T_FILL; start_op = 1'b1;
                end
            end
            P_EOL_SG: begin
                sg_valid = 1'b1;
                if (sg_ready) begin
                    ustate = U_BUSY; n_phase = P_EOL_PS;
                end else ustate = U_STALL_OUT;
            end
            P_EOL_PS: begin
                ps_valid = 1'b1;
                if (ps_ready) begin
                    ustate = U_BUSY; n_phase = P_IDLE; ev_eol = 1'b1;
                end else ustate = U_STALL_OUT;
            end
            default: ;
        endcase
        if (start_op) n_phase = P_TEST;
        if (fin_test) begin
            ev_test = 1'b1;
            if (d_cull) begin
                ev_cull = 1'b1; n_phase = P_IDLE;
            end else if (d_ret) n_phase = P_OUT_PS;
            else if (d_back) begin
                ev_back = 1'b1; n_phase = P_IDLE;
            end else if (d_flat || d_limit) begin
                ev_flat = 1'b1; ev_depth = !d_flat; n_phase = P_SHADE;
                if (EXACT != 0) begin
                    ovf_q = q_ovf;
                    if (pextra != 16'd0) n_phase = P_PROJECT;
                end
            end else n_phase = P_SPLIT;
        end
        if (fin_split) begin
            ev_split = 1'b1;
            if (sp - spilled < 7'(STACK_DEPTH)) begin
                do_push = 1'b1; start_test = 1'b1; n_phase = P_TEST;
            end else begin
                n_phase = P_SPILL;
                if (!spill_busy) begin
                    spill_req = 1'b1; spill_we = 1'b1; spill_addr = 6'(spilled);
                end
            end
        end
        shade_req = shade_now;
        shade_corner = corner;
    end
    assign push_arr = phase == P_SPLIT ? hi_next : hi;
    assign spill_wdata = stk[bot_idx[SW-1:0]];

    // ---- output messages ----
    // the quad of the flat piece in cur: corners (0,0) (3,0) (3,3) (0,3), edge k
    // from corner k to k+1, its two interior control points in order along it
    logic [QUAD_W-1:0] quad_item;
    if (EXACT == 0) begin : g_quad_a
    for (genvar k = 0; k < 4; k++) begin : g_corner
        localparam int CI = k == 1 || k == 2 ? 3 : 0;
        localparam int CJ = k >= 2 ? 3 : 0;
        localparam int BI = k == 0 || k == 1 ? 3 : 0;
        localparam int BJ = k == 1 || k == 2 ? 3 : 0;
        assign quad_item[Q_X + k * XYW +: XYW] = cur[((CI * 4 + CJ) * 6 + 0) * CW +: XYW];
        assign quad_item[Q_Y + k * XYW +: XYW] = cur[((CI * 4 + CJ) * 6 + 1) * CW +: XYW];
        assign quad_item[Q_Z + k * ZW +: ZW] = cur[((CI * 4 + CJ) * 6 + 2) * CW +: ZW];
        for (genvar t = 1; t <= 2; t++) begin : g_edge
            localparam int II = CI + (BI - CI) * t / 3;
            localparam int JJ = CJ + (BJ - CJ) * t / 3;
            assign quad_item[Q_EX + (k * 2 + t - 1) * XYW +: XYW] = cur[((II * 4 + JJ) * 6 + 0) * CW +: XYW];
            assign quad_item[Q_EY + (k * 2 + t - 1) * XYW +: XYW] = cur[((II * 4 + JJ) * 6 + 1) * CW +: XYW];
        end
    end
        assign q_ovf = '0;
    end else begin : g_quad_x
        // PROJECT: x = X/H, y = Y/H (fitted to xy, counted), zs = 1 - n'/H of
        // the corners and x, y of the edges' interior points: 28 quotients,
        // rounded to nearest, ties away from zero (su.c div_xy, div_zs)
        logic [23:0] qo;
        for (genvar k = 0; k < 4; k++) begin : g_corner
            localparam int CI = k == 1 || k == 2 ? 3 : 0;
            localparam int CJ = k >= 2 ? 3 : 0;
            localparam int BI = k == 0 || k == 1 ? 3 : 0;
            localparam int BJ = k == 1 || k == 2 ? 3 : 0;
            localparam int NC = CI * 4 + CJ;
            su_div_xy #(.XYW(XYW), .HW(HW)) dx (.num(cur[(NC * 6 + 0) * CW +: XYW]), .h(cur[(NC * 6 + 2) * CW +: HW]),
                .wrap(cfg_overflow), .q(quad_item[Q_X + k * XYW +: XYW]), .ovf(qo[k * 6 + 0]));
            su_div_xy #(.XYW(XYW), .HW(HW)) dy (.num(cur[(NC * 6 + 1) * CW +: XYW]), .h(cur[(NC * 6 + 2) * CW +: HW]),
                .wrap(cfg_overflow), .q(quad_item[Q_Y + k * XYW +: XYW]), .ovf(qo[k * 6 + 1]));
            su_div_zs #(.ZW(ZW), .HW(HW)) dz (.hn(c_hn), .h(cur[(NC * 6 + 2) * CW +: HW]),
                .zs(quad_item[Q_Z + k * ZW +: ZW]));
            assign quad_item[Q_HQ + k * HW +: HW] = cur[(NC * 6 + 2) * CW +: HW];
            for (genvar t = 1; t <= 2; t++) begin : g_edge
                localparam int II = CI + (BI - CI) * t / 3;
                localparam int JJ = CJ + (BJ - CJ) * t / 3;
                localparam int NE = II * 4 + JJ;
                su_div_xy #(.XYW(XYW), .HW(HW)) ex (.num(cur[(NE * 6 + 0) * CW +: XYW]),
                    .h(cur[(NE * 6 + 2) * CW +: HW]), .wrap(cfg_overflow),
                    .q(quad_item[Q_EX + (k * 2 + t - 1) * XYW +: XYW]), .ovf(qo[k * 6 + 2 * t]));
                su_div_xy #(.XYW(XYW), .HW(HW)) ey (.num(cur[(NE * 6 + 1) * CW +: XYW]),
                    .h(cur[(NE * 6 + 2) * CW +: HW]), .wrap(cfg_overflow),
                    .q(quad_item[Q_EY + (k * 2 + t - 1) * XYW +: XYW]), .ovf(qo[k * 6 + 2 * t + 1]));
            end
        end
        always_comb begin : qcount
            q_ovf = '0;
            for (int b = 0; b < 24; b++) q_ovf = q_ovf + 8'(qo[b]);
        end
    end
    assign quad_item[Q_KIND] = 1'b0;
    assign quad_item[Q_LINE +: 32] = line;
    assign quad_item[Q_A +: 4 * AW] = qa;
    assign quad_item[Q_N +: 12 * NW] = qn;
    assign quad_item[Q_PID +: 32] = c_pid;
    assign quad_item[Q_U0 +: 32] = c_u0;
    assign quad_item[Q_V0 +: 32] = c_v0;
    assign quad_item[Q_UL +: 8] = c_ul;
    assign quad_item[Q_VL +: 8] = c_vl;
    logic [QUAD_W-1:0] quad_eol;
    logic [PIECE_W-1:0] piece_eol;
    always_comb begin
        quad_eol = '0;
        quad_eol[Q_KIND] = 1'b1;
        quad_eol[Q_LINE +: 32] = eol_line;
        piece_eol = '0;
        piece_eol[OFF_KIND] = 1'b1;
        piece_eol[OFF_LINE +: 32] = eol_line;
    end
    assign sg_data = phase == P_EOL_SG ? quad_eol : quad_item;
    assign ps_data = phase == P_EOL_PS ? piece_eol : cur_piece;

    assign phase_o = phase;
    assign sp_o = sp;
    assign spilled_o = spilled;
    assign line_o = line;
    assign cur_depth_o = c_depth;

    // ---- state update ----
    always_ff @(posedge clk) begin
        if (rst) begin
            phase <= P_IDLE; cd <= '0; pcd <= '0; c_hn <= '0; issued <= 1'b0; sub <= '0; corner <= '0; split_dir <= 1'b0;
            sp <= '0; spilled <= '0; line <= '0; eol_line <= '0;
            c_depth <= '0; c_ul <= '0; c_vl <= '0; c_line <= '0; c_pid <= '0; c_u0 <= '0; c_v0 <= '0;
            c_ztol <= '0; cur <= '0; hi <= '0; hi_hdr <= '0; qa <= '0; qn <= '0;
            xmin <= '0; xmax <= '0; ymin <= '0; ymax <= '0; okx <= 1'b1; oky <= 1'b1; okz <= 1'b1; bk <= 1'b1;
            duxy <= '0; dvxy <= '0; duz <= '0; dvz <= '0;
        end else begin
            phase <= n_phase;
            // the piece taken
            case (take)
                T_FIFO, T_STACK, T_FILL: begin : taken
                    logic [PIECE_W-1:0] src;
                    src = take == T_FIFO ? in_data : (take == T_STACK ? top_piece : spill_rdata);
                    cur <= take == T_FIFO ? in_arr : (take == T_STACK ? top_arr : rd_arr);
                    c_depth <= src[OFF_DEPTH +: 8];
                    c_line <= src[OFF_LINE +: 32];
                    c_ztol <= src[OFF_ZTOL +: ZW];
                    c_pid <= src[OFF_PID +: 32];
                    c_u0 <= src[OFF_U0 +: 32];
                    c_v0 <= src[OFF_V0 +: 32];
                    c_ul <= src[OFF_UL +: 8];
                    c_vl <= src[OFF_VL +: 8];
                    c_hn <= take == T_FIFO ? in_hn : (take == T_STACK ? top_hn : rd_hn);
                    if (take != T_FIFO) sp <= sp - 7'd1;
                    if (take == T_FILL) spilled <= spilled - 7'd1;
                end
                default: ;
            endcase
            if (phase == P_IDLE && in_pop && in_data[OFF_KIND]) eol_line <= in_data[OFF_LINE +: 32];
            // TEST
            if (start_op) cd <= 10'(ct) - 10'd1;
            else if (start_test) cd <= 10'(ct);
            else if (phase == P_TEST || phase == P_SPLIT) cd <= cd - 10'd1;
            if (start_op || start_test) begin
                xmin <= {1'b0, {(XYW-1){1'b1}}}; xmax <= {1'b1, {(XYW-1){1'b0}}};
                ymin <= {1'b0, {(XYW-1){1'b1}}}; ymax <= {1'b1, {(XYW-1){1'b0}}};
                okx <= 1'b1; oky <= 1'b1; okz <= 1'b1; bk <= 1'b1;
                duxy <= '0; dvxy <= '0; duz <= '0; dvz <= '0;
            end else if (phase == P_TEST) begin
                xmin <= nxmin; xmax <= nxmax; ymin <= nymin; ymax <= nymax;
                okx <= nokx; oky <= noky; okz <= nokz; bk <= nbk;
                duxy <= nduxy; dvxy <= ndvxy; duz <= nduz; dvz <= ndvz;
            end
            if (fin_test && n_phase == P_SPLIT) begin
                cd <= 10'(CS);
                split_dir <= d_dir;
            end
            if (fin_test && (n_phase == P_SHADE || n_phase == P_PROJECT)) begin
                sub <= '0; corner <= '0; qa <= '0; qn <= '0;
            end
            if (fin_test && n_phase == P_PROJECT) pcd <= pextra;
            else if (phase == P_PROJECT) pcd <= pcd - 16'd1;
            // SPLIT: lo in place, hi to the staging slot
            if (phase == P_SPLIT) begin
                cur <= cur_next;
                hi <= hi_next;
                if (fin_split) begin
                    c_depth <= c_depth + 8'd1;
                    hi_hdr <= hi_hdr_next;
                    if (!split_dir) begin
                        c_u0 <= c_u0 << 1;
                        c_ul <= c_ul + 8'd1;
                    end else begin
                        c_v0 <= c_v0 << 1;
                        c_vl <= c_vl + 8'd1;
                    end
                end
            end
            // the stack
            if (do_push) begin
                sp <= sp + 7'd1;
                if (phase == P_SPILL) spilled <= spilled + 7'd1;
            end
            // SPILL / FILL request state
            if (spill_req) issued <= 1'b1;
            else if (phase != P_SPILL && phase != P_FILL) issued <= 1'b0;
            if (n_phase != P_SPILL && n_phase != P_FILL) issued <= 1'b0;
            // SHADE
            if (phase == P_SHADE) begin
                if (shade_now) begin
                    sub <= '0;
                    corner <= corner + 2'd1;
                    qa[corner * AW +: AW] <= shade_a;
                    qn[corner * 3 * NW +: 3 * NW] <= shade_n;
                end else sub <= sub + 10'd1;
            end
            // EOL
            if (ev_eol) line <= eol_line == 32'sh7fffffff ? eol_line : eol_line + 32'sd1;
        end
    end
    // the stack memory: one write port
    always_ff @(posedge clk) begin
        if (do_push) stk[push_idx[SW-1:0]] <= push_piece;
    end
endmodule

// One curve-component of the SPLIT: de Casteljau at 1/2 with the configured
// rounding of each shift, every result fitted to the component's format
// (kind 0: xy, signed XYW; 1: z, unsigned ZW; 2: w, signed WW) by the
// overflow policy. 6 adds, 6 shifts (rtl_model/su.c split_curve_fit).
module su_split_lane #(
    parameter int CW = 25, parameter int XYW = 24, parameter int ZW = 24, parameter int WW = 24
) (
    input  logic signed [CW-1:0] p0, p1, p2, p3,
    input  logic [1:0] kind,
    input  logic [1:0] rnd,   // 0 trunc, 1 half_up, 2 half_even
    input  logic wrap,
    input  logic halves,      // su.split_form = halves: M = (P1+P2)>>1, Q2 = (Q1+M)>>1, R1 = (M+R2)>>1
    output logic signed [CW-1:0] q1, q2, q3, r1, r2,
    output logic [2:0] novf
);
    localparam int EW = CW + 2;
    logic signed [EW-1:0] lo, hi;   // the format's range
    always_comb begin
        case (kind)
            2'd0: begin lo = -(EW'(1) <<< (XYW - 1)); hi = (EW'(1) <<< (XYW - 1)) - EW'(1); end
            2'd1: begin lo = '0; hi = (EW'(1) <<< ZW) - EW'(1); end
            default: begin lo = -(EW'(1) <<< (WW - 1)); hi = (EW'(1) <<< (WW - 1)) - EW'(1); end
        endcase
    end
    // v / 2^s, s = 1 or 2, rounded (fx_shr)
    function automatic logic signed [EW-1:0] shr(input logic signed [EW-1:0] v, input integer s,
                                                 input logic [1:0] r);
        logic signed [EW-1:0] q;
        logic [1:0] rem, half;
        logic up;
        q = v >>> s;
        rem = s == 1 ? {1'b0, v[0]} : v[1:0];
        half = s == 1 ? 2'd1 : 2'd2;
        up = r != 2'd0 && (rem > half || (rem == half && (r == 2'd1 || q[0])));
        shr = q + EW'(up);
    endfunction
    // fx_fit: saturate to [lo, hi], or wrap modulo the format's width
    function automatic logic signed [CW-1:0] fit(input logic signed [EW-1:0] v, input logic signed [EW-1:0] l,
                                                 input logic signed [EW-1:0] h, input logic w, input logic z);
        logic signed [EW-1:0] r;
        if (v >= l && v <= h) r = v;
        else if (!w) r = v < l ? l : h;
        else if (z) r = v & h;                              // unsigned: the low ZW bits
        else r = (v & h) | ((v & ~h & (h + EW'(1))) != 0 ? l : EW'(0)); // signed: low bits, sign-extended
        fit = CW'(r);
    endfunction
    logic signed [EW-1:0] s1, s2, s3, s4, s5, s6;
    logic signed [CW-1:0] f1, f2, fm, f3, f4, f5;
    logic z;
    assign z = kind == 2'd1;
    always_comb begin
        s1 = shr(EW'(p0) + EW'(p1), 1, rnd);
        f1 = fit(s1, lo, hi, wrap, z);
        s2 = shr(EW'(p2) + EW'(p3), 1, rnd);
        f2 = fit(s2, lo, hi, wrap, z);
        s3 = halves ? shr(EW'(p1) + EW'(p2), 1, rnd) : shr(EW'(p1) + EW'(p2), 2, rnd);
        fm = fit(s3, lo, hi, wrap, z);
        s4 = halves ? shr(EW'(f1) + EW'(fm), 1, rnd) : shr(EW'(f1), 1, rnd) + EW'(fm);
        f3 = fit(s4, lo, hi, wrap, z);
        s5 = halves ? shr(EW'(fm) + EW'(f2), 1, rnd) : EW'(fm) + shr(EW'(f2), 1, rnd);
        f4 = fit(s5, lo, hi, wrap, z);
        s6 = shr(EW'(f3) + EW'(f4), 1, rnd);
        f5 = fit(s6, lo, hi, wrap, z);
        novf = 3'(s1 < lo || s1 > hi) + 3'(s2 < lo || s2 > hi) + 3'(s3 < lo || s3 > hi)
             + 3'(s4 < lo || s4 > hi) + 3'(s5 < lo || s5 > hi) + 3'(s6 < lo || s6 > hi);
        q1 = f1; q2 = f3; q3 = f5; r1 = f4; r2 = f2;
    end
endmodule

// The TEST terms of one component of control point (i, j)
// (rtl_model/su.c finish_test): |9 P - corner combination| <= tol (T for x
// and y, 9 ztol for z); the u and v chord deviations |3 P - ((3-i) P0j + i
// P3j)| and |3 P - ((3-j) Pi0 + j Pi3)|; with do_bk (the x item of a point
// with i, j < 3) the back-face sign of the net quad (i,j)-(i+1,j+1) from bx =
// the x, y of P(i,j), P(i+1,j+1), P(i,j+1), P(i+1,j) (1 otherwise). Exact
// integers; the products by the weights 0..9 are shift-adds.
module su_test_lane #(
    parameter int CW = 25, parameter int XYW = 24, parameter int HAS_CULL = 1
) (
    input  logic signed [CW-1:0] pt, c00, c30, c03, c33, u0, u3, v0, v3,
    input  logic [8*CW-1:0] bx,
    input  logic do_bk,
    input  logic [1:0] i, j,
    input  logic [CW+4:0] tol,
    output logic ok, bk,
    output logic [CW+5:0] ud, vd
);
    localparam int DW = CW + 6, BW = 2 * XYW + 4;
    function automatic logic signed [DW-1:0] dabs(input logic signed [DW-1:0] v);
        dabs = v < 0 ? -v : v;
    endfunction
    function automatic logic signed [DW-1:0] mul4(input logic signed [DW-1:0] v, input logic [3:0] w);
        mul4 = (w[0] ? v : DW'(0)) + (w[1] ? v <<< 1 : DW'(0)) + (w[2] ? v <<< 2 : DW'(0))
             + (w[3] ? v <<< 3 : DW'(0));
    endfunction
    logic [3:0] w00, w30, w03, w33, a3i, ai, a3j, aj;
    logic signed [DW-1:0] p, d;
    always_comb begin
        a3i = 4'(2'd3 - i); ai = 4'(i); a3j = 4'(2'd3 - j); aj = 4'(j);
        w00 = 4'(a3i * a3j);
        w30 = 4'(ai * a3j);
        w03 = 4'(a3i * aj);
        w33 = 4'(ai * aj);
        p = DW'(pt);
        d = mul4(p, 4'd9) - (mul4(DW'(c00), w00) + mul4(DW'(c30), w30) + mul4(DW'(c03), w03)
                            + mul4(DW'(c33), w33));
        ok = dabs(d) <= DW'(tol);
        ud = dabs(mul4(p, 4'd3) - (mul4(DW'(u0), a3i) + mul4(DW'(u3), ai)));
        vd = dabs(mul4(p, 4'd3) - (mul4(DW'(v0), a3j) + mul4(DW'(v3), aj)));
    end
    // back-face: A = d1.x d2.y - d1.y d2.x > 0 with d1 = P(i+1,j+1) - P(i,j), d2 = P(i,j+1) - P(i+1,j)
    logic signed [BW-1:0] d1x, d1y, d2x, d2y, area;
    always_comb begin
        d1x = BW'(signed'(bx[2*CW +: CW])) - BW'(signed'(bx[0 +: CW]));
        d1y = BW'(signed'(bx[3*CW +: CW])) - BW'(signed'(bx[CW +: CW]));
        d2x = BW'(signed'(bx[4*CW +: CW])) - BW'(signed'(bx[6*CW +: CW]));
        d2y = BW'(signed'(bx[5*CW +: CW])) - BW'(signed'(bx[7*CW +: CW]));
        area = HAS_CULL != 0 ? d1x * d2y - d1y * d2x : BW'(1);
        bk = !do_bk || area > 0;
    end
endmodule

// PROJECT: q = X / H (X in xy units, H unsigned 1.(HW-1)), i.e. round(X
// 2^(HW-1) / H) to nearest with ties away from zero, H = 0 dividing as 1, then
// fitted to the xy format by the overflow policy (ovf: it did not fit).
// rtl_model/su.c div_xy. Combinational; the FSM charges su.div_cycles a quotient.
module su_div_xy #(parameter int XYW = 24, parameter int HW = 24) (
    input  logic signed [XYW-1:0] num,
    input  logic [HW-1:0] h,
    input  logic wrap,
    output logic signed [XYW-1:0] q,
    output logic ovf
);
    localparam int NW = XYW + HW, NW1 = NW + 1;
    logic neg;
    logic [XYW-1:0] an;
    logic [NW-1:0] mag, d, qm, r;
    logic signed [NW:0] qs, lo, hi;
    always_comb begin
        neg = num[XYW-1];
        an = neg ? XYW'(-num) : XYW'(num);
        mag = NW'(an) << (HW - 1);
        d = h == '0 ? NW'(1) : NW'(h);
        qm = mag / d;
        r = mag % d;
        qm = qm + NW'(r >= d - r);
        qs = NW1'(qm);
        if (neg) qs = -qs;
        lo = NW1'(1) <<< (XYW - 1);
        lo = -lo;
        hi = (NW1'(1) <<< (XYW - 1)) - NW1'(1);
        ovf = qs < lo || qs > hi;
        if (!ovf || wrap) q = XYW'(qs);
        else q = qs < lo ? XYW'(lo) : XYW'(hi);
    end
endmodule

// PROJECT: zs = 1 - n'/H in the z format (unsigned pure fraction of ZW bits):
// 2^ZW - round(n' 2^ZW / H) (ties away from zero, H = 0 as 1), clamped to
// [0, 2^ZW - 1]. rtl_model/su.c div_zs.
module su_div_zs #(parameter int ZW = 24, parameter int HW = 24) (
    input  logic [HW-1:0] hn,
    input  logic [HW-1:0] h,
    output logic [ZW-1:0] zs
);
    localparam int NW = ZW + HW + 1, NW2 = NW + 2;
    logic [NW-1:0] n, d, qm, r;
    logic signed [NW+1:0] v;
    always_comb begin
        n = NW'(hn) << ZW;
        d = h == '0 ? NW'(1) : NW'(h);
        qm = n / d;
        r = n % d;
        qm = qm + NW'(r >= d - r);
        v = (NW2'(1) <<< ZW) - NW2'(qm);
        if (v < 0) zs = '0;
        else if (v > (NW2'(1) <<< ZW) - NW2'(1)) zs = {ZW{1'b1}};
        else zs = ZW'(v);
    end
endmodule

// TEST of su.projection = exact on the rational piece (rtl_model/su.c
// exact_bounds, flat_exact64/128, su_backfacing_exact; docs/fixed-point.md
// "Exact perspective"): every decision by cross-multiplication, no division,
// in integers wide enough for every input of the formats (widths below), so
// the decisions are the C model's for each of its two integer widths.
//   cull/return: sign(X_i 2^(FH+1) - (2k+1) H_i 2^FX) for k = 0, W-1, line, H-1;
//   flat: for x and y  (h_min max|D^S| + max|S| max|D^H|) 2^FH <= T H00 hc_min h_min,
//         and (max|D^H| n') 2^ZW <= 9 ztol h_min hc_min, S = H00 P - P00 H;
//   direction: the chords' deviations of S (x, y failed) or of H;
//   back: every projected net quad's area numerator N1 x N2 > 0.
module su_exact_test #(
    parameter int CW = 26, parameter int XYW = 24, parameter int XY_FRAC = 8, parameter int HW = 24,
    parameter int ZW = 24, parameter int TOLW = 100,
    parameter int HAS_CULL = 1                  // 0: no back-face datapath (back = 0)
) (
    input  logic [96*CW-1:0] cur,
    input  logic signed [31:0] line,
    input  logic [14:0] width, height,
    input  logic [TOLW-1:0] tol9,
    input  logic [ZW-1:0] ztol,
    input  logic [HW-1:0] hn,
    output logic cull, ret, flat, dir, back
);
    localparam int FH = HW - 1, FX = XY_FRAC;
    localparam int SW = XYW + HW + 2;           // S, |S| < 2^(SW-2); also N of the back-face test
    localparam int DSW = SW + 5;                // deviations 9 S - (...) and chords
    localparam int HDW = HW + 6;                // deviations of H
    localparam int BA = XYW + FH + 3, BB = 36 + HW + FX;
    localparam int BXW = (BA > BB ? BA : BB) + 2;
    localparam int LW0 = DSW + HW + FH + 3, RW0 = TOLW + 3 * HW + 1;
    localparam int PW = (LW0 > RW0 ? LW0 : RW0) + 1;
    localparam int ZA = HDW + HW + ZW + 1, ZB = ZW + 4 + 2 * HW + 1;
    localparam int PZ = (ZA > ZB ? ZA : ZB) + 1;
    localparam int XW = 2 * SW + 2;

    logic signed [XYW-1:0] X [0:15];
    logic signed [XYW-1:0] Y [0:15];
    logic [HW-1:0] H [0:15];
    for (genvar n = 0; n < 16; n++) begin : g_pt
        assign X[n] = cur[(n * 6 + 0) * CW +: XYW];
        assign Y[n] = cur[(n * 6 + 1) * CW +: XYW];
        assign H[n] = cur[(n * 6 + 2) * CW +: HW];
    end

    // ---- hull decisions ----
    always_comb begin : bounds
        logic signed [BXW-1:0] xs, ys, hs, kl, kr, ky, kb;
        logic al, ar, aa, ab, bl;
        kl = BXW'(1);
        kr = (BXW'(width) <<< 1) - BXW'(1);
        kb = (BXW'(height) <<< 1) - BXW'(1);
        ky = ({{(BXW - 32){line[31]}}, line} <<< 1) + BXW'(1);
        al = 1'b1; ar = 1'b1; aa = 1'b1; ab = 1'b1; bl = 1'b1;
        for (int n = 0; n < 16; n++) begin
            xs = {{(BXW - XYW){X[n][XYW-1]}}, X[n]} <<< (FH + 1);
            ys = {{(BXW - XYW){Y[n][XYW-1]}}, Y[n]} <<< (FH + 1);
            hs = BXW'(H[n]) <<< FX;
            al = al & (xs < kl * hs);
            ar = ar & (xs > kr * hs);
            aa = aa & (ys < ky * hs);
            bl = bl & (ys > ky * hs);
            ab = ab & (ys > kb * hs);
        end
        cull = al | ar | aa | ab;
        ret = bl;
    end

    // ---- S = H00 P - P00 H (x and y) ----
    logic signed [SW-1:0] S [0:2][0:15];   // [0] x, [1] y, [2] H itself (the H chords)
    always_comb begin : form_s
        logic signed [SW-1:0] h00, x00, y00, hv, xv, yv;
        h00 = SW'(H[0]);
        x00 = {{(SW - XYW){X[0][XYW-1]}}, X[0]};
        y00 = {{(SW - XYW){Y[0][XYW-1]}}, Y[0]};
        for (int n = 0; n < 16; n++) begin
            hv = SW'(H[n]);
            xv = {{(SW - XYW){X[n][XYW-1]}}, X[n]};
            yv = {{(SW - XYW){Y[n][XYW-1]}}, Y[n]};
            S[0][n] = h00 * xv - x00 * hv;
            S[1][n] = h00 * yv - y00 * hv;
            S[2][n] = hv;
        end
    end

    // ---- flatness ----
    logic xy_ok, z_ok;
    always_comb begin : flatness
        logic signed [DSW-1:0] d, a;
        logic [DSW-1:0] ds [0:1];
        logic [SW-1:0] ms [0:1];
        logic [HDW-1:0] dh;
        logic [HW-1:0] hmin, hc;
        logic [PW-1:0] lhs, rhs;
        logic [PZ-1:0] lz, rz;
        int w00, w30, w03, w33;
        ds[0] = '0; ds[1] = '0; ms[0] = '0; ms[1] = '0; dh = '0;
        d = '0; a = '0; w00 = 0; w30 = 0; w03 = 0; w33 = 0;
        hmin = H[0];
        for (int n = 1; n < 16; n++) if (H[n] < hmin) hmin = H[n];
        hc = H[0];
        if (H[12] < hc) hc = H[12];
        if (H[3] < hc) hc = H[3];
        if (H[15] < hc) hc = H[15];
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++)
                if (!((i == 0 || i == 3) && (j == 0 || j == 3))) begin
                    w00 = (3 - i) * (3 - j); w30 = i * (3 - j); w03 = (3 - i) * j; w33 = i * j;
                    for (int c = 0; c < 3; c++) begin
                        d = DSW'(9) * DSW'(S[c][i * 4 + j])
                          - (DSW'(w00) * DSW'(S[c][0]) + DSW'(w30) * DSW'(S[c][12]) + DSW'(w03) * DSW'(S[c][3])
                             + DSW'(w33) * DSW'(S[c][15]));
                        a = d < 0 ? -d : d;
                        if (c < 2) begin
                            if (DSW'(a) > ds[c]) ds[c] = DSW'(a);
                        end else if (HDW'(a) > dh) dh = HDW'(a);
                    end
                end
        for (int n = 1; n < 16; n++)
            for (int c = 0; c < 2; c++) begin
                a = DSW'(S[c][n]);
                a = a < 0 ? -a : a;
                if (SW'(a) > ms[c]) ms[c] = SW'(a);
            end
        rhs = PW'(tol9) * PW'(H[0]) * PW'(hc) * PW'(hmin);
        xy_ok = 1'b1;
        for (int c = 0; c < 2; c++) begin
            lhs = (PW'(ds[c]) * PW'(hmin) + PW'(ms[c]) * PW'(dh)) << FH;
            xy_ok = xy_ok & (lhs <= rhs);
        end
        lz = (PZ'(dh) * PZ'(hn)) << ZW;
        rz = PZ'(ztol) * PZ'(9) * PZ'(hmin) * PZ'(hc);
        z_ok = lz <= rz;
    end
    assign flat = xy_ok & z_ok;

    // ---- split direction: chord deviations of S (x, y failed) or of H ----
    always_comb begin : direction
        logic signed [DSW-1:0] du, dv, p, p0, p3, q, q0, q3;
        logic [DSW-1:0] m0, m1;
        m0 = '0; m1 = '0;
        du = '0; dv = '0; p = '0; p0 = '0; p3 = '0; q = '0; q0 = '0; q3 = '0;
        for (int c = 0; c < 3; c++)
            if ((xy_ok && c == 2) || (!xy_ok && c < 2))
                for (int b = 0; b < 4; b++)
                    for (int a = 1; a <= 2; a++) begin
                        p = DSW'(S[c][a * 4 + b]); p0 = DSW'(S[c][b]); p3 = DSW'(S[c][12 + b]);
                        q = DSW'(S[c][b * 4 + a]); q0 = DSW'(S[c][b * 4]); q3 = DSW'(S[c][b * 4 + 3]);
                        du = DSW'(3) * p - (DSW'(3 - a) * p0 + DSW'(a) * p3);
                        dv = DSW'(3) * q - (DSW'(3 - a) * q0 + DSW'(a) * q3);
                        du = du < 0 ? -du : du;
                        dv = dv < 0 ? -dv : dv;
                        if (DSW'(du) > m0) m0 = DSW'(du);
                        if (DSW'(dv) > m1) m1 = DSW'(dv);
                    end
        dir = !(m0 >= m1);
    end

    // ---- back-face on the projected net ----
    always_comb begin : backface
        logic signed [SW-1:0] xa, ya, ha, xb, yb, hb, xc, yc, hc2, xd, yd, hd, n1x, n1y, n2x, n2y;
        logic signed [XW-1:0] cr;
        int na, nb, nc, nd;
        back = 1'b1;
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) begin
                na = i * 4 + j; nb = (i + 1) * 4 + j + 1; nc = i * 4 + j + 1; nd = (i + 1) * 4 + j;
                xa = {{(SW - XYW){X[na][XYW-1]}}, X[na]}; ya = {{(SW - XYW){Y[na][XYW-1]}}, Y[na]}; ha = SW'(H[na]);
                xb = {{(SW - XYW){X[nb][XYW-1]}}, X[nb]}; yb = {{(SW - XYW){Y[nb][XYW-1]}}, Y[nb]}; hb = SW'(H[nb]);
                xc = {{(SW - XYW){X[nc][XYW-1]}}, X[nc]}; yc = {{(SW - XYW){Y[nc][XYW-1]}}, Y[nc]}; hc2 = SW'(H[nc]);
                xd = {{(SW - XYW){X[nd][XYW-1]}}, X[nd]}; yd = {{(SW - XYW){Y[nd][XYW-1]}}, Y[nd]}; hd = SW'(H[nd]);
                n1x = xb * ha - xa * hb;
                n1y = yb * ha - ya * hb;
                n2x = xc * hd - xd * hc2;
                n2y = yc * hd - yd * hc2;
                cr = XW'(n1x) * XW'(n2y) - XW'(n1y) * XW'(n2x);
                back = back & (cr > 0);
            end
        if (HAS_CULL == 0) back = 1'b0;
    end
endmodule
