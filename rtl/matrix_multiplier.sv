// Subtask 4, the matrix multiplier (Figure 12d, eq. 9): j = grad M . dS/dL. The identity part of
// dS/dL passes the gradient through (j1, j2); j3 = gx dSx/dtheta + gy dSy/dtheta takes two
// products and one adder. The residual f passes through to the MAC.
//
// INITIATION_INTERVAL = 1: two multipliers, three register levels. INITIATION_INTERVAL >= 6: one
// multiplier used twice, outputs at slot_end.
// REGISTERED_PRODUCTS = 1: the full products registered, rounded in the clock after (pipelined:
// still three levels, products, rounded products, j3; shared: gy.dSy/dtheta rounded in clock 2).
module matrix_multiplier #(
    parameter int INITIATION_INTERVAL = 6,
    parameter int REGISTERED_PRODUCTS = 0,
    parameter int STAGE_CLOCKS = 3,  // register levels when pipelined
    parameter int COORD_W = 24,
    parameter int COORD_FRAC = 8,
    parameter int GRAD_W = 11,
    parameter int GRADIENT_FRAC = 8,
    parameter int RES_W = 11,
    parameter int JAC_W = 25,
    parameter int JACOBIAN_FRAC = 8,
    parameter int PH_W = 3
) (
    input  logic                     clk,
    input  logic [         PH_W-1:0] ph,
    input  logic                     slot_end,
    input  logic signed [ GRAD_W-1:0] gx,
    input  logic signed [ GRAD_W-1:0] gy,
    input  logic signed [COORD_W-1:0] dsx,
    input  logic signed [COORD_W-1:0] dsy,
    input  logic signed [  RES_W-1:0] f,
    output logic signed [  JAC_W-1:0] j1,
    output logic signed [  JAC_W-1:0] j2,
    output logic signed [  JAC_W-1:0] j3,
    output logic signed [  RES_W-1:0] f_out
);
  localparam bit REGISTERED = REGISTERED_PRODUCTS != 0;
  // Pipelined: the rounded products (one level, or the product and its rounding), j3, then delay
  // to STAGE_CLOCKS.
  localparam int LEVELS = (REGISTERED ? 2 : 1) + 1;
  localparam int PAD = STAGE_CLOCKS - LEVELS;
  generate
    if (INITIATION_INTERVAL == 1 && PAD < 0) begin : g_bad_levels
      ERROR_matrix_multiplier_levels_must_fit_its_stage_clocks u_error ();
    end
  endgenerate
  logic signed [JAC_W-1:0] j1_next, j2_next, j3_next, p_x, p_y;
  fx_rescale #(.IW(GRAD_W), .IF(GRADIENT_FRAC), .OW(JAC_W), .OF(JACOBIAN_FRAC))
      u_j1 (.in(gx), .out(j1_next)),
      u_j2 (.in(gy), .out(j2_next));
  fx_add_sat #(.W(JAC_W)) u_j3 (.a(p_x), .b(p_y), .out(j3_next));

  generate
    if (INITIATION_INTERVAL == 1) begin : g_parallel
      logic signed [JAC_W-1:0] m_x, m_y, j1_l1, j2_l1, j3_l2;
      fx_mul #(.AW(GRAD_W), .AF(GRADIENT_FRAC), .BW(COORD_W), .BF(COORD_FRAC), .OW(JAC_W), .OF(JACOBIAN_FRAC),
               .REGISTERED(REGISTERED))
          u_mx (.clk, .a(gx), .b(dsx), .out(m_x)),
          u_my (.clk, .a(gy), .b(dsy), .out(m_y));
      always_ff @(posedge clk) begin
        p_x <= m_x;
        p_y <= m_y;
        j1_l1 <= j1_next;
        j2_l1 <= j2_next;
        j3_l2 <= j3_next;
      end
      delay_line #(.WIDTH(JAC_W), .DEPTH(PAD)) u_j3 (.clk, .in(j3_l2), .out(j3));
      delay_line #(.WIDTH(2 * JAC_W), .DEPTH(STAGE_CLOCKS - 1)) u_gradient (
          .clk, .in({j1_l1, j2_l1}), .out({j1, j2}));
      delay_line #(.WIDTH(RES_W), .DEPTH(STAGE_CLOCKS)) u_pass (.clk, .in(f), .out(f_out));
      logic unused;
      assign unused = ^{ph, slot_end};  // the pipelined datapath has no slots
    end else begin : g_shared
      // Clock 0: gx.dSx/dtheta; clock 1: gy.dSy/dtheta. Registered products: each rounded in
      // the clock after its product.
      localparam int D = REGISTERED ? 1 : 0;
      logic signed [JAC_W-1:0] m;
      logic first;
      assign first = ph == PH_W'(0);
      fx_mul #(.AW(GRAD_W), .AF(GRADIENT_FRAC), .BW(COORD_W), .BF(COORD_FRAC), .OW(JAC_W), .OF(JACOBIAN_FRAC),
               .REGISTERED(REGISTERED))
          u_m (.clk, .a(first ? gx : gy), .b(first ? dsx : dsy), .out(m));
      always_ff @(posedge clk) begin
        if (ph == PH_W'(D)) p_x <= m;
        if (ph == PH_W'(1 + D)) p_y <= m;
        if (slot_end) begin
          j1 <= j1_next;
          j2 <= j2_next;
          j3 <= j3_next;
          f_out <= f;
        end
      end
    end
  endgenerate
endmodule
