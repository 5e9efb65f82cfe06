// Step 1 of the fixed-point 3x3 solve (accel::normalise_system): H and K scaled by a power of two
// per pose axis, D H D and D K with D = diag(2^-e_i), each entry rounded half up and saturated.
//   clock 1: the exponents e_i from the H diagonal, the shift of each entry (2 e_i, e_i + e_j,
//            e_i) and, for every shift an entry may take, whether the shifted entry fits (from
//            the accumulators alone); the accumulators registered.
//   clock 2: each entry shifted, rounded and saturated (the flag of its shift selected).
// Entries in the model's order: h00, h11, h22, h01, h02, h12 (packed, h00 lowest), k0, k1, k2.
// The inputs are read in the clock of a start; hn, kn and exponent hold the result two clocks
// later (one clock; the registers take new inputs every clock).
module solver_normalise #(
    parameter int ACC_W = 50,
    parameter int ENTRY_W = 18,
    parameter int RHS_W = 25,
    localparam int EMAX = ACC_W + 1 - ENTRY_W > 0 ? (ACC_W + 1 - ENTRY_W) / 2 : 0,
    localparam int EW = EMAX > 0 ? $clog2(EMAX + 1) : 1
) (
    input  logic                   clk,
    input  logic [  6*ACC_W-1:0] h,         // accumulators: h00, h11, h22, h01, h02, h12
    input  logic [  3*ACC_W-1:0] k,         // accumulators: k0, k1, k2
    output logic [6*ENTRY_W-1:0] hn,        // normalised (ENTRY_W bits each)
    output logic [  3*RHS_W-1:0] kn,        // normalised (RHS_W bits each)
    output logic [     3*EW-1:0] exponent   // e0, e1, e2
);
  localparam int SMAX = 2 * EMAX;  // H entries shift by 2 e_i or e_i + e_j
  localparam int SW = SMAX > 0 ? $clog2(SMAX + 1) : 1;

  // Clock 1.
  logic [3*EW-1:0] e_d, e_q;
  logic [6*SW-1:0] sh_d, sh_q;  // shifts of the H entries
  logic [6*(SMAX+1)-1:0] hfits_d, hfits_q;
  logic [3*(EMAX+1)-1:0] kfits_d, kfits_q;
  logic [6*ACC_W-1:0] h_q;
  logic [3*ACC_W-1:0] k_q;
  for (genvar i = 0; i < 3; i++) begin : g_exponent
    solver_exponent #(.ACC_W(ACC_W), .ENTRY_W(ENTRY_W)) u_exponent (
        .h(h[i*ACC_W+:ACC_W]), .e(e_d[i*EW+:EW]));
  end
  always_comb begin
    for (int i = 0; i < 3; i++) sh_d[i*SW+:SW] = SW'(e_d[i*EW+:EW]) << 1;
    sh_d[3*SW+:SW] = SW'(e_d[0+:EW]) + SW'(e_d[EW+:EW]);
    sh_d[4*SW+:SW] = SW'(e_d[0+:EW]) + SW'(e_d[2*EW+:EW]);
    sh_d[5*SW+:SW] = SW'(e_d[EW+:EW]) + SW'(e_d[2*EW+:EW]);
  end
  for (genvar m = 0; m < 6; m++) begin : g_hflags
    solver_shift_flags #(.IW(ACC_W), .OW(ENTRY_W), .SMAX(SMAX)) u_flags (
        .v(h[m*ACC_W+:ACC_W]), .fits(hfits_d[m*(SMAX+1)+:SMAX+1]));
  end
  for (genvar i = 0; i < 3; i++) begin : g_kflags
    solver_shift_flags #(.IW(ACC_W), .OW(RHS_W), .SMAX(EMAX)) u_flags (
        .v(k[i*ACC_W+:ACC_W]), .fits(kfits_d[i*(EMAX+1)+:EMAX+1]));
  end
  always_ff @(posedge clk) begin
    e_q <= e_d;
    sh_q <= sh_d;
    hfits_q <= hfits_d;
    kfits_q <= kfits_d;
    h_q <= h;
    k_q <= k;
  end

  // Clock 2.
  logic [6*ENTRY_W-1:0] hn_d;
  logic [3*RHS_W-1:0] kn_d;
  for (genvar m = 0; m < 6; m++) begin : g_hshift
    solver_round_shift #(.IW(ACC_W), .OW(ENTRY_W), .SMAX(SMAX)) u_shift (
        .v(h_q[m*ACC_W+:ACC_W]), .s(sh_q[m*SW+:SW]), .fits(hfits_q[m*(SMAX+1)+:SMAX+1]),
        .out(hn_d[m*ENTRY_W+:ENTRY_W]));
  end
  for (genvar i = 0; i < 3; i++) begin : g_kshift
    solver_round_shift #(.IW(ACC_W), .OW(RHS_W), .SMAX(EMAX)) u_shift (
        .v(k_q[i*ACC_W+:ACC_W]), .s(e_q[i*EW+:EW]), .fits(kfits_q[i*(EMAX+1)+:EMAX+1]),
        .out(kn_d[i*RHS_W+:RHS_W]));
  end
  always_ff @(posedge clk) begin
    hn <= hn_d;
    kn <= kn_d;
    exponent <= e_q;
  end
endmodule
