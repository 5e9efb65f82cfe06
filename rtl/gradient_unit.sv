// Subtask 3, the gradient calculator (Figure 12c): bilinear interpolation of the four cells
// (eq. 3: the bottom and top rows interpolated in x, then y), the gradient per cell (eq. 4 with
// the corrected sign) and the residual f = target - M. Value and gradient share the weights and
// cells (Figure 10b). Products round into their destination's format and every register
// saturates, as accel::FixedPointDatapath::gradient_unit.
//
// INITIATION_INTERVAL = 1: ten multipliers, five register levels. INITIATION_INTERVAL >= 6: two
// multipliers over five clocks, outputs at slot_end; their products are registered and rounded
// in the clock after, with or without REGISTERED_PRODUCTS.
// REGISTERED_PRODUCTS = 1 (pipelined): the full products registered before they are rounded,
// seven register levels.
module gradient_unit #(
    parameter int INITIATION_INTERVAL = 6,
    parameter int REGISTERED_PRODUCTS = 0,
    parameter int STAGE_CLOCKS = REGISTERED_PRODUCTS != 0 ? 7 : 5,  // levels when pipelined
    parameter int COORD_W = 24,
    parameter int COORD_FRAC = 8,
    parameter int VALUE_INT = 2,
    parameter int WEIGHT_FRAC = 8,
    parameter int VALUE_FRAC = 8,
    parameter int GRADIENT_FRAC = 8,
    parameter int RESIDUAL_FRAC = 8,
    parameter int PH_W = 3,
    localparam int VALUE_W = 1 + VALUE_INT + VALUE_FRAC,
    localparam int GRAD_W = 1 + VALUE_INT + GRADIENT_FRAC,
    localparam int RES_W = 1 + VALUE_INT + RESIDUAL_FRAC
) (
    input  logic                        clk,
    input  logic [            PH_W-1:0] ph,
    input  logic                        slot_end,
    input  logic signed [   VALUE_W-1:0] target,
    input  logic [                 7:0] cell_00,
    input  logic [                 7:0] cell_10,
    input  logic [                 7:0] cell_01,
    input  logic [                 7:0] cell_11,
    input  logic [      COORD_FRAC-1:0] frac_x,
    input  logic [      COORD_FRAC-1:0] frac_y,
    input  logic signed [   COORD_W-1:0] dsx,
    input  logic signed [   COORD_W-1:0] dsy,
    output logic signed [    GRAD_W-1:0] gx,
    output logic signed [    GRAD_W-1:0] gy,
    output logic signed [     RES_W-1:0] f,
    output logic signed [   COORD_W-1:0] dsx_out,
    output logic signed [   COORD_W-1:0] dsy_out
);
  localparam int WEIGHT_W = 1 + VALUE_INT + WEIGHT_FRAC;
  localparam int OPND_W = VALUE_W + 1;  // value operands: cells, row values, cell differences
  localparam logic signed [WEIGHT_W-1:0] ONE = WEIGHT_W'(1) <<< WEIGHT_FRAC;
  localparam bit REGISTERED = REGISTERED_PRODUCTS != 0;
  localparam int PROD_W = WEIGHT_W + OPND_W;
  localparam int PROD_F = WEIGHT_FRAC + VALUE_FRAC;
  // Pipelined: register levels of a rounded product (the product and its rounding, or both in
  // one), then: x products, row sums and gradient, y products, M, f.
  localparam int PRODUCT_LEVELS = REGISTERED ? 2 : 1;
  localparam int LEVELS = 2 * PRODUCT_LEVELS + 3;
  generate
    if (INITIATION_INTERVAL == 1 && LEVELS != STAGE_CLOCKS) begin : g_bad_levels
      ERROR_gradient_unit_levels_must_equal_its_stage_clocks u_error ();
    end
  endgenerate

  // Weights x - x0, y - y0 and their complements.
  logic signed [WEIGHT_W-1:0] ax, ay, bx, by;
  fx_rescale #(.IW(COORD_FRAC + 1), .IF(COORD_FRAC), .OW(WEIGHT_W), .OF(WEIGHT_FRAC))
      u_ax (.in({1'b0, frac_x}), .out(ax)),
      u_ay (.in({1'b0, frac_y}), .out(ay));
  assign bx = ONE - ax;
  assign by = ONE - ay;

  // Cells c / 256 in the value format, and the differences of eq. (4).
  logic signed [VALUE_W-1:0] m00, m10, m01, m11;
  fx_rescale #(.IW(9), .IF(8), .OW(VALUE_W), .OF(VALUE_FRAC))
      u_m00 (.in({1'b0, cell_00}), .out(m00)),
      u_m10 (.in({1'b0, cell_10}), .out(m10)),
      u_m01 (.in({1'b0, cell_01}), .out(m01)),
      u_m11 (.in({1'b0, cell_11}), .out(m11));
  logic signed [OPND_W-1:0] e00, e10, e01, e11, d_top_x, d_bottom_x, d_right_y, d_left_y;
  assign e00 = {m00[VALUE_W-1], m00};
  assign e10 = {m10[VALUE_W-1], m10};
  assign e01 = {m01[VALUE_W-1], m01};
  assign e11 = {m11[VALUE_W-1], m11};
  assign d_top_x = e11 - e01;
  assign d_bottom_x = e10 - e00;
  assign d_right_y = e11 - e10;
  assign d_left_y = e01 - e00;

  // f = target - M, from the registered M.
  logic signed [VALUE_W-1:0] value;
  logic signed [RES_W-1:0] f_next;
  fx_rescale #(.IW(VALUE_W + 1), .IF(VALUE_FRAC), .OW(RES_W), .OF(RESIDUAL_FRAC)) u_f (
      .in({target[VALUE_W-1], target} - {value[VALUE_W-1], value}), .out(f_next));

  generate
    if (INITIATION_INTERVAL == 1) begin : g_parallel
      // Level 1: eight products; 2: top, bottom, gx, gy; 3: the y products; 4: M; 5: f.
      // Registered products: 1 the eight products, 2 rounded; 3 the sums; 4 the y products, 5
      // rounded; 6 M; 7 f.
      logic signed [VALUE_W-1:0] p_ax11, p_bx01, p_ax10, p_bx00;
      logic signed [GRAD_W-1:0] p_gx_top, p_gx_bottom, p_gy_right, p_gy_left;
      logic signed [WEIGHT_W-1:0] ay_l1, by_l1;
      logic signed [VALUE_W-1:0] top, bottom;
      logic signed [VALUE_W-1:0] p_y_top, p_y_bottom;
      fx_mul #(.AW(WEIGHT_W), .AF(WEIGHT_FRAC), .BW(OPND_W), .BF(VALUE_FRAC), .OW(VALUE_W), .OF(VALUE_FRAC),
               .REGISTERED(REGISTERED))
          u_v0 (.clk, .a(ax), .b(e11), .out(p_ax11)),
          u_v1 (.clk, .a(bx), .b(e01), .out(p_bx01)),
          u_v2 (.clk, .a(ax), .b(e10), .out(p_ax10)),
          u_v3 (.clk, .a(bx), .b(e00), .out(p_bx00));
      fx_mul #(.AW(WEIGHT_W), .AF(WEIGHT_FRAC), .BW(OPND_W), .BF(VALUE_FRAC), .OW(GRAD_W), .OF(GRADIENT_FRAC),
               .REGISTERED(REGISTERED))
          u_g0 (.clk, .a(ay), .b(d_top_x), .out(p_gx_top)),
          u_g1 (.clk, .a(by), .b(d_bottom_x), .out(p_gx_bottom)),
          u_g2 (.clk, .a(ax), .b(d_right_y), .out(p_gy_right)),
          u_g3 (.clk, .a(bx), .b(d_left_y), .out(p_gy_left));
      fx_mul #(.AW(WEIGHT_W), .AF(WEIGHT_FRAC), .BW(VALUE_W), .BF(VALUE_FRAC), .OW(VALUE_W), .OF(VALUE_FRAC),
               .REGISTERED(REGISTERED))
          u_y0 (.clk, .a(ay_l1), .b(top), .out(p_y_top)),
          u_y1 (.clk, .a(by_l1), .b(bottom), .out(p_y_bottom));
      logic signed [VALUE_W-1:0] r_ax11, r_bx01, r_ax10, r_bx00, r_top, r_bottom;
      logic signed [GRAD_W-1:0] r_gx_top, r_gx_bottom, r_gy_right, r_gy_left;
      logic signed [VALUE_W-1:0] top_next, bottom_next, value_next;
      logic signed [GRAD_W-1:0] gx_next, gy_next;
      logic signed [GRAD_W-1:0] gx_l2, gy_l2;
      fx_add_sat #(.W(VALUE_W))
          u_top (.a(r_ax11), .b(r_bx01), .out(top_next)),
          u_bottom (.a(r_ax10), .b(r_bx00), .out(bottom_next)),
          u_value (.a(r_top), .b(r_bottom), .out(value_next));
      fx_add_sat #(.W(GRAD_W))
          u_gx (.a(r_gx_top), .b(r_gx_bottom), .out(gx_next)),
          u_gy (.a(r_gy_right), .b(r_gy_left), .out(gy_next));
      // The y weights wait for the row sums.
      delay_line #(.WIDTH(2 * WEIGHT_W), .DEPTH(PRODUCT_LEVELS + 1)) u_y_weights (
          .clk, .in({ay, by}), .out({ay_l1, by_l1}));
      always_ff @(posedge clk) begin
        // level 1 (registered products: 2)
        {r_ax11, r_bx01, r_ax10, r_bx00} <= {p_ax11, p_bx01, p_ax10, p_bx00};
        {r_gx_top, r_gx_bottom, r_gy_right, r_gy_left} <= {p_gx_top, p_gx_bottom, p_gy_right, p_gy_left};
        // level 2 (3)
        top <= top_next;
        bottom <= bottom_next;
        gx_l2 <= gx_next;
        gy_l2 <= gy_next;
        // level 3 (5)
        r_top <= p_y_top;
        r_bottom <= p_y_bottom;
        // level 4 (6)
        value <= value_next;
        // level 5 (7)
        f <= f_next;
      end
      delay_line #(.WIDTH(2 * GRAD_W), .DEPTH(LEVELS - PRODUCT_LEVELS - 1)) u_gradient (
          .clk, .in({gx_l2, gy_l2}), .out({gx, gy}));
      delay_line #(.WIDTH(2 * COORD_W), .DEPTH(LEVELS)) u_pass (
          .clk, .in({dsx, dsy}), .out({dsx_out, dsy_out}));
      logic unused;
      assign unused = ^{ph, slot_end};  // the pipelined datapath has no slots
    end else begin : g_shared
      // Clock: 0 ax.M11, bx.M01 | 1 ax.M10, bx.M00 | 2 the gx products | 3 ay.top, by.bottom |
      // 4 the gy products. Each pair of raw products is summed in the clock after.
      logic signed [WEIGHT_W-1:0] wa, wb;
      logic signed [OPND_W-1:0] va, vb;
      logic signed [VALUE_W-1:0] top, bottom;
      always_comb begin
        case (ph)
          PH_W'(0): {wa, va, wb, vb} = {ax, e11, bx, e01};
          PH_W'(1): {wa, va, wb, vb} = {ax, e10, bx, e00};
          PH_W'(2): {wa, va, wb, vb} = {ay, d_top_x, by, d_bottom_x};
          PH_W'(3): {wa, va, wb, vb} = {ay, top[VALUE_W-1], top, by, bottom[VALUE_W-1], bottom};
          default: {wa, va, wb, vb} = {ax, d_right_y, bx, d_left_y};
        endcase
      end
      logic signed [PROD_W-1:0] prod_a, prod_b;
      logic signed [VALUE_W-1:0] va_rounded, vb_rounded, sum_value;
      logic signed [GRAD_W-1:0] ga_rounded, gb_rounded, sum_gradient;
      fx_rescale #(.IW(PROD_W), .IF(PROD_F), .OW(VALUE_W), .OF(VALUE_FRAC))
          u_ra (.in(prod_a), .out(va_rounded)),
          u_rb (.in(prod_b), .out(vb_rounded));
      fx_rescale #(.IW(PROD_W), .IF(PROD_F), .OW(GRAD_W), .OF(GRADIENT_FRAC))
          u_ga (.in(prod_a), .out(ga_rounded)),
          u_gb (.in(prod_b), .out(gb_rounded));
      fx_add_sat #(.W(VALUE_W)) u_sum_value (.a(va_rounded), .b(vb_rounded), .out(sum_value));
      fx_add_sat #(.W(GRAD_W)) u_sum_gradient (.a(ga_rounded), .b(gb_rounded), .out(sum_gradient));
      logic signed [GRAD_W-1:0] gx_sum;
      always_ff @(posedge clk) begin
        if (ph < PH_W'(5)) begin
          prod_a <= wa * va;
          prod_b <= wb * vb;
        end
        if (ph == PH_W'(1)) top <= sum_value;
        if (ph == PH_W'(2)) bottom <= sum_value;
        if (ph == PH_W'(3)) gx_sum <= sum_gradient;
        if (ph == PH_W'(4)) value <= sum_value;
        if (slot_end) begin
          gx <= gx_sum;
          gy <= sum_gradient;
          f <= f_next;
          dsx_out <= dsx;
          dsy_out <= dsy;
        end
      end
    end
  endgenerate
endmodule
