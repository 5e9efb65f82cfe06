// Step 2 of the fixed-point 3x3 solve (accel::adjugate_solution): the cofactors of the normalised
// H, its determinant and adj(Hn) Kn, exact.
//   clock 1: the twelve products of the six cofactors (solver_mul: registered)
//   clock 2: the cofactors c00, c11, c22, c01, c02, c12 = differences of those products
//   clock 3: h00 c00, h01 c01, h02 c02 and the nine c_ij k_j (registered partial products)
//   clock 4: det = h00 c00 + h01 c01 + h02 c02, numerator_i = sum_j c_ij k_j
// hn and kn are read every clock; cofactor holds their result two clocks later, det and
// numerator four clocks later. Widths: a cofactor fits 2 ENTRY_W bits, det 3 ENTRY_W + 1, a
// numerator 2 ENTRY_W + RHS_W + 1 (three products, each under 2^(2 ENTRY_W + RHS_W - 2)).
module solver_adjugate #(
    parameter int ENTRY_W = 18,
    parameter int RHS_W = 25,
    localparam int CW = 2 * ENTRY_W,          // a cofactor
    localparam int DW = 3 * ENTRY_W + 1,      // the determinant
    localparam int NW = 2 * ENTRY_W + RHS_W + 1  // a numerator
) (
    input  logic                   clk,
    input  logic [6*ENTRY_W-1:0] hn,  // h00, h11, h22, h01, h02, h12
    input  logic [  3*RHS_W-1:0] kn,
    output logic [     6*CW-1:0] cofactor,  // c00, c11, c22, c01, c02, c12
    output logic signed [DW-1:0] det,
    // With det: the OR of each 6 bits of det's magnitude bits (det > 0 = !sign and any of them,
    // two LUT levels in the clock after).
    output logic [(DW+4)/6-1:0] det_nonzero,
    output logic [     3*NW-1:0] numerator
);
  localparam int E = ENTRY_W;
  localparam int PW = 2 * ENTRY_W;
  // The entries by the model's names: a = h00, b = h11, c = h22, d = h01, e = h02, f = h12.
  logic signed [E-1:0] a, b, c, d, e, f;
  assign {f, e, d, c, b, a} = hn;

  // Clock 1: products p[2 m] - p[2 m + 1] = cofactor m.
  logic [12*E-1:0] left, right;
  assign left = {a, d, e, d, d, e, d, a, e, a, f, b};   // n = 11 .. 0, first factors
  assign right = {f, e, b, f, c, f, d, b, e, c, f, c};  // second factors
  //   m: 0 b c - f f, 1 a c - e e, 2 a b - d d, 3 e f - d c, 4 d f - e b, 5 d e - a f
  logic [12*PW-1:0] p;
  for (genvar n = 0; n < 12; n++) begin : g_cprod
    solver_mul #(.AW(E), .BW(E)) u_mul (
        .clk, .a(left[n*E+:E]), .b(right[n*E+:E]), .product(p[n*PW+:PW]));
  end

  // Clock 2.
  always_ff @(posedge clk) begin
    for (int m = 0; m < 6; m++) cofactor[m*CW+:CW] <= p[(2*m)*PW+:PW] - p[(2*m+1)*PW+:PW];
  end
  // h00, h01, h02 and K for clock 3.
  logic signed [E-1:0] a_d, d_d, e_d;
  logic [3*RHS_W-1:0] k_d;
  delay_line #(.WIDTH(3 * E + 3 * RHS_W), .DEPTH(2)) u_wait (
      .clk, .in({a, d, e, kn}), .out({a_d, d_d, e_d, k_d}));

  // Clock 3.
  logic signed [CW-1:0] c00, c11, c22, c01, c02, c12;
  assign {c12, c02, c01, c22, c11, c00} = cofactor;
  localparam int DPW = E + CW;
  localparam int KPW = CW + RHS_W;
  logic signed [DPW-1:0] d0, d1, d2;
  solver_mul #(.AW(E), .BW(CW))
      u_det0 (.clk, .a(a_d), .b(c00), .product(d0)),
      u_det1 (.clk, .a(d_d), .b(c01), .product(d1)),
      u_det2 (.clk, .a(e_d), .b(c02), .product(d2));
  // Row i of the adjugate times K: adj[i][j] k_j.
  logic [9*CW-1:0] adj;
  assign adj = {c22, c12, c02, c12, c11, c01, c02, c01, c00};  // (i, j) = 3 i + j, (0, 0) lowest
  logic [9*KPW-1:0] q;
  for (genvar n = 0; n < 9; n++) begin : g_nprod
    solver_mul #(.AW(CW), .BW(RHS_W)) u_mul (
        .clk, .a(adj[n*CW+:CW]), .b(k_d[(n%3)*RHS_W+:RHS_W]), .product(q[n*KPW+:KPW]));
  end

  // Clock 4.
  localparam int NG = (DW + 4) / 6;  // groups of the DW - 1 magnitude bits
  logic signed [DW-1:0] det_d;
  logic [6*NG-1:0] magnitude_bits;
  logic [NG-1:0] nonzero_d;
  assign det_d = DW'(d0) + DW'(d1) + DW'(d2);
  assign magnitude_bits = (6 * NG)'(det_d[DW-2:0]);
  for (genvar g = 0; g < NG; g++) begin : g_nonzero
    assign nonzero_d[g] = |magnitude_bits[6*g+:6];
  end
  always_ff @(posedge clk) begin
    det <= det_d;
    det_nonzero <= nonzero_d;
    for (int i = 0; i < 3; i++) begin
      numerator[i*NW+:NW] <= NW'($signed(q[(3*i)*KPW+:KPW])) + NW'($signed(q[(3*i+1)*KPW+:KPW]))
          + NW'($signed(q[(3*i+2)*KPW+:KPW]));
    end
  end
endmodule
