// synth_top.sv - wrapper tops for synthesis on the iCE40 HX8K (hdl/synth.py).
// The SU's ports (a piece is 2481 bits at the default formats) exceed any
// package, so the inputs come from an LFSR and the outputs are XOR-folded into
// 8 registered pins.
//
// su_synth_dp: the SU's datapath for one su.adders setting: TP TEST lanes (one
// point-component each) and SL SPLIT lanes (su.sv's counts for that setting), with registered inputs and
// outputs, so the reported fmax is the lanes' register-to-register path.
// su_synth_full: the whole SU (its stack and piece registers too).
// su_synth_xdp: the datapath of su.projection = exact for one su.adders
// setting: su_exact_test (the whole TEST decision with its multipliers, one
// block whatever su.adders and su.multipliers), SL SPLIT lanes at H's width,
// and ONE x/y divider and ONE zs divider (what PROJECT needs at su.div_cycles
// = 1, a quotient a cycle; su.sv as written has 28, all reading the piece).
module su_synth_dp #(
    parameter int TP = 1, parameter int SL = 3,
    parameter int CW = 25, parameter int XYW = 24, parameter int ZW = 24, parameter int WW = 24
) (
    input  logic clk,
    output logic [7:0] led
);
    localparam int TIN = 17 * CW + 5;                   // one TEST lane's inputs
    localparam int SIN = 4 * CW + 5;                    // one SPLIT lane's inputs
    localparam int NIN = TP * TIN + SL * SIN;
    localparam int TOUT = 2 + 2 * (CW + 6);
    logic [127:0] lfsr = 128'h1;
    logic [NIN-1:0] in_r;
    always_ff @(posedge clk) begin
        lfsr <= {lfsr[126:0], lfsr[127] ^ lfsr[125] ^ lfsr[100] ^ lfsr[98]};
        in_r <= {in_r[NIN-9:0], lfsr[7:0]};   // a shift register of fresh bits
    end
    logic [TP*TOUT-1:0] t_out;
    logic [SL*(5*CW+3)-1:0] s_out;
    for (genvar l = 0; l < TP; l++) begin : g_t
        localparam int B = l * TIN;
        logic ok, bk;
        logic [CW+5:0] ud, vd;
        su_test_lane #(.CW(CW), .XYW(XYW), .HAS_CULL(0)) lane (
            .pt(in_r[B +: CW]), .c00(in_r[B + CW +: CW]), .c30(in_r[B + 2*CW +: CW]),
            .c03(in_r[B + 3*CW +: CW]), .c33(in_r[B + 4*CW +: CW]), .u0(in_r[B + 5*CW +: CW]),
            .u3(in_r[B + 6*CW +: CW]), .v0(in_r[B + 7*CW +: CW]), .v3(in_r[B + 8*CW +: CW]),
            .bx(in_r[B + 9*CW +: 8*CW]), .do_bk(in_r[B + 17*CW]), .i(in_r[B + 17*CW + 1 +: 2]),
            .j(in_r[B + 17*CW + 3 +: 2]), .tol(lfsr[CW+4:0]),
            .ok(ok), .bk(bk), .ud(ud), .vd(vd));
        assign t_out[l*TOUT +: TOUT] = {ok, bk, ud, vd};
    end
    for (genvar l = 0; l < SL; l++) begin : g_s
        localparam int B = TP * TIN + l * SIN;
        logic signed [CW-1:0] q1, q2, q3, r1, r2;
        logic [2:0] novf;
        su_split_lane #(.CW(CW), .XYW(XYW), .ZW(ZW), .WW(WW)) lane (
            .p0(in_r[B +: CW]), .p1(in_r[B + CW +: CW]), .p2(in_r[B + 2*CW +: CW]), .p3(in_r[B + 3*CW +: CW]),
            .kind(in_r[B + 4*CW +: 2]), .rnd(in_r[B + 4*CW + 2 +: 2]), .wrap(in_r[B + 4*CW + 4]),
            .halves(lfsr[l % 128]), .q1(q1), .q2(q2), .q3(q3), .r1(r1), .r2(r2), .novf(novf));
        assign s_out[l*(5*CW+3) +: 5*CW+3] = {q1, q2, q3, r1, r2, novf};
    end
    logic [TP*TOUT-1:0] t_r;
    logic [SL*(5*CW+3)-1:0] s_r;
    always_ff @(posedge clk) begin
        t_r <= t_out;
        s_r <= s_out;
        led <= ^{t_r, s_r} ? 8'hff : 8'h00;
        led[0] <= ^t_r;
        led[1] <= ^s_r;
        led[2] <= ^t_r[TP*TOUT-1 -: 8];
        led[3] <= ^s_r[SL*(5*CW+3)-1 -: 8];
    end
endmodule

module su_synth_full #(parameter int ADDERS = 16, parameter int STACK_DEPTH = 16) (
    input  logic clk,
    output logic [7:0] led
);
    localparam int PW = 2481, QW = 1041;   // the default formats' piece and quad widths
    logic [127:0] lfsr = 128'h1;
    logic [PW-1:0] in_r;
    always_ff @(posedge clk) begin
        lfsr <= {lfsr[126:0], lfsr[127] ^ lfsr[125] ^ lfsr[100] ^ lfsr[98]};
        in_r <= {in_r[PW-9:0], lfsr[7:0]};
    end
    logic in_pop, sg_valid, ps_valid, spill_req, spill_we, shade_req;
    logic [QW-1:0] sg_data;
    logic [PW-1:0] ps_data, spill_wdata, cur_data;
    logic [5:0] spill_addr;
    logic [1:0] shade_corner, ustate;
    logic [3:0] phase;
    logic [6:0] sp, spilled;
    logic [31:0] line;
    logic [7:0] depth, ovf;
    logic e0, e1, e2, e3, e4, e5, e6, e7, e8, e9, e10, e11;
    su #(.ADDERS(ADDERS), .STACK_DEPTH(STACK_DEPTH), .HAS_CULL(0)) u (
        .clk(clk), .rst(lfsr[0] & lfsr[1] & lfsr[2] & lfsr[3] & lfsr[4] & lfsr[5]),
        .cfg_rounding(lfsr[9:8]), .cfg_halves(lfsr[15]), .cfg_div_cycles(10'd1), .cfg_overflow(lfsr[10]), .cfg_cull(1'b0), .cfg_max_depth(6'd24),
        .cfg_width(15'd512), .cfg_height(15'd512), .cfg_shade_cycles(10'd4), .cfg_tol9(in_r[29:0]),
        .in_valid(lfsr[11]), .in_data(in_r), .in_pop(in_pop),
        .sg_valid(sg_valid), .sg_data(sg_data), .sg_ready(lfsr[12]),
        .ps_valid(ps_valid), .ps_data(ps_data), .ps_ready(lfsr[13]),
        .spill_req(spill_req), .spill_we(spill_we), .spill_addr(spill_addr), .spill_wdata(spill_wdata),
        .spill_busy(lfsr[14]), .spill_rdata({in_r[PW-2:0], in_r[PW-1]}),
        .shade_req(shade_req), .shade_corner(shade_corner), .cur_data(cur_data), .shade_a(lfsr[26:14]),
        .shade_n(lfsr[75:28]),
        .ustate(ustate), .phase_o(phase), .sp_o(sp), .spilled_o(spilled), .line_o(line), .cur_depth_o(depth),
        .ev_test(e0), .ev_split(e1), .ev_flat(e2), .ev_depth(e3), .ev_cull(e4), .ev_back(e5), .ev_ret(e6),
        .ev_spill(e7), .ev_fill(e8), .ev_shade(e9), .ev_quad(e10), .ev_eol(e11), .ovf_inc(ovf), .ovf_q());
    always_ff @(posedge clk) begin
        led[0] <= ^sg_data;
        led[1] <= ^ps_data;
        led[2] <= ^spill_wdata ^ ^spill_addr ^ spill_we ^ spill_req;
        led[3] <= ^cur_data ^ shade_req ^ ^shade_corner;
        led[4] <= in_pop ^ sg_valid ^ ps_valid ^ ^ustate ^ ^phase;
        led[5] <= ^sp ^ ^spilled ^ ^line ^ ^depth ^ ^ovf;
        led[6] <= e0 ^ e1 ^ e2 ^ e3 ^ e4 ^ e5;
        led[7] <= e6 ^ e7 ^ e8 ^ e9 ^ e10 ^ e11;
    end
endmodule

module su_synth_xdp #(
    parameter int SL = 3, parameter int CW = 25, parameter int XYW = 24, parameter int XY_FRAC = 8,
    parameter int HW = 24, parameter int ZW = 24, parameter int WW = 24, parameter int HAS_CULL = 0
) (
    input  logic clk,
    output logic [7:0] led
);
    localparam int TOLW = (XYW + HW + 2) + HW + 5 + (HW - 1);
    localparam int XIN = 48 * CW;                       // X, Y, H of the 16 control points
    localparam int SIN = 4 * CW + 5;
    localparam int DIN = XYW + 2 * HW;                  // one x/y quotient and one zs
    localparam int NIN = XIN + SL * SIN + DIN;
    logic [127:0] lfsr = 128'h1;
    logic [NIN-1:0] in_r;
    always_ff @(posedge clk) begin
        lfsr <= {lfsr[126:0], lfsr[127] ^ lfsr[125] ^ lfsr[100] ^ lfsr[98]};
        in_r <= {in_r[NIN-9:0], lfsr[7:0]};
    end
    logic [96*CW-1:0] cur;
    for (genvar n = 0; n < 16; n++) begin : g_p
        assign cur[(n * 6) * CW +: 3 * CW] = in_r[n * 3 * CW +: 3 * CW];
        assign cur[(n * 6 + 3) * CW +: 3 * CW] = '0;
    end
    logic cull, ret, flat, dir, back;
    su_exact_test #(.CW(CW), .XYW(XYW), .XY_FRAC(XY_FRAC), .HW(HW), .ZW(ZW), .TOLW(TOLW), .HAS_CULL(HAS_CULL)) xt (
        .cur(cur), .line({16'd0, lfsr[47:32]}), .width(15'd512), .height(15'd512), .tol9(TOLW'(lfsr[63:48])),
        .ztol(ZW'(lfsr[95:64])), .hn(HW'(lfsr[127:96])), .cull(cull), .ret(ret), .flat(flat), .dir(dir),
        .back(back));
    logic [SL*(5*CW+3)-1:0] s_out;
    for (genvar l = 0; l < SL; l++) begin : g_s
        localparam int B = XIN + l * SIN;
        logic signed [CW-1:0] q1, q2, q3, r1, r2;
        logic [2:0] novf;
        su_split_lane #(.CW(CW), .XYW(XYW), .ZW(HW), .WW(WW)) lane (
            .p0(in_r[B +: CW]), .p1(in_r[B + CW +: CW]), .p2(in_r[B + 2*CW +: CW]), .p3(in_r[B + 3*CW +: CW]),
            .kind(in_r[B + 4*CW +: 2]), .rnd(in_r[B + 4*CW + 2 +: 2]), .wrap(in_r[B + 4*CW + 4]),
            .halves(lfsr[l % 128]), .q1(q1), .q2(q2), .q3(q3), .r1(r1), .r2(r2), .novf(novf));
        assign s_out[l*(5*CW+3) +: 5*CW+3] = {q1, q2, q3, r1, r2, novf};
    end
    localparam int DB = XIN + SL * SIN;
    logic signed [XYW-1:0] qx;
    logic qovf;
    logic [ZW-1:0] zs;
    su_div_xy #(.XYW(XYW), .HW(HW)) dxy (.num(in_r[DB +: XYW]), .h(in_r[DB + XYW +: HW]), .wrap(lfsr[3]),
        .q(qx), .ovf(qovf));
    su_div_zs #(.ZW(ZW), .HW(HW)) dzs (.hn(in_r[DB + XYW + HW +: HW]), .h(in_r[DB + XYW +: HW]), .zs(zs));
    logic [4:0] t_r;
    logic [SL*(5*CW+3)-1:0] s_r;
    logic [XYW+ZW:0] d_r;
    always_ff @(posedge clk) begin
        t_r <= {cull, ret, flat, dir, back};
        s_r <= s_out;
        d_r <= {qovf, qx, zs};
        led[0] <= ^t_r;
        led[1] <= ^s_r;
        led[2] <= ^d_r;
        led[3] <= t_r[0] ^ t_r[2];
        led[4] <= ^s_r[SL*(5*CW+3)-1 -: 8];
        led[5] <= ^d_r[XYW+ZW -: 8];
        led[6] <= t_r[1];
        led[7] <= t_r[3] ^ t_r[4];
    end
endmodule

// su_synth_mul: one multiplier of the exact TEST's stage at the default
// formats (an xy value times an H value, S = H00 P - P00 H), registered in and
// out: what one of su.multipliers costs on a part without DSP blocks.
// su_synth_div: one PROJECT divider (su_div_xy: X 2^fh / H, rounded, fitted),
// registered in and out: a quotient a cycle, su.div_cycles = 1.
module su_synth_mul #(parameter int AW = 24, parameter int BW = 25) (
    input  logic clk,
    output logic [7:0] led
);
    logic [127:0] lfsr = 128'h1;
    logic signed [AW-1:0] a;
    logic signed [BW-1:0] b;
    logic signed [AW+BW-1:0] p;
    always_ff @(posedge clk) begin
        lfsr <= {lfsr[126:0], lfsr[127] ^ lfsr[125] ^ lfsr[100] ^ lfsr[98]};
        a <= lfsr[AW-1:0];
        b <= lfsr[64 +: BW];
        p <= a * b;
        led <= p[AW+BW-1 -: 8] ^ p[7:0];
    end
endmodule

module su_synth_div #(parameter int XYW = 24, parameter int HW = 24) (
    input  logic clk,
    output logic [7:0] led
);
    logic [127:0] lfsr = 128'h1;
    logic signed [XYW-1:0] x;
    logic [HW-1:0] h;
    logic signed [XYW-1:0] q, q_r;
    logic ovf, ovf_r;
    always_ff @(posedge clk) begin
        lfsr <= {lfsr[126:0], lfsr[127] ^ lfsr[125] ^ lfsr[100] ^ lfsr[98]};
        x <= lfsr[XYW-1:0];
        h <= lfsr[64 +: HW];
        q_r <= q;
        ovf_r <= ovf;
        led <= q_r[XYW-1 -: 8] ^ q_r[7:0] ^ {7'd0, ovf_r};
    end
    su_div_xy #(.XYW(XYW), .HW(HW)) d (.num(x), .h(h), .wrap(lfsr[100]), .q(q), .ovf(ovf));
endmodule
