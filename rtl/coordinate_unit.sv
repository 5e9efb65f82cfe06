// Subtask 1, the derivative and coordinate calculator (Figure 12a): the point rotated and moved
// to the pose, S_i = R(theta) s_i + t, and its derivative by theta, dS_i/dtheta = R'(theta) s_i,
// which is the rotated point turned by 90 degrees and needs no multiplier of its own.
//
// INITIATION_INTERVAL = 1: four multipliers, three register levels (products, rotated point,
// outputs). INITIATION_INTERVAL >= 6: two multipliers used twice; the point is read during the
// slot, the outputs change only at its last clock (slot_end).
// REGISTERED_PRODUCTS = 1: the full products are registered and rounded in the clock after (four
// levels when pipelined: products, rounded products, rotated point, outputs; shared: the rotated
// point a clock later in the slot).
module coordinate_unit #(
    parameter int INITIATION_INTERVAL = 6,
    parameter int REGISTERED_PRODUCTS = 0,
    parameter int STAGE_CLOCKS = REGISTERED_PRODUCTS != 0 ? 4 : 3,  // levels when pipelined
    parameter int SINCOS_BITS = 15,
    parameter int COORD_W = 24,     // coordinate format: cells, COORD_FRAC fractional bits
    parameter int COORD_FRAC = 8,
    parameter int PH_W = 3
) (
    input  logic                      clk,
    input  logic [          PH_W-1:0] ph,        // clock within the slot (shared datapath)
    input  logic                      slot_end,
    input  logic signed [SINCOS_BITS-1:0] sin_theta,
    input  logic signed [SINCOS_BITS-1:0] cos_theta,
    input  logic signed [   COORD_W-1:0] pose_x,
    input  logic signed [   COORD_W-1:0] pose_y,
    input  logic signed [   COORD_W-1:0] px,
    input  logic signed [   COORD_W-1:0] py,
    output logic signed [   COORD_W-1:0] sx,
    output logic signed [   COORD_W-1:0] sy,
    output logic signed [   COORD_W-1:0] dsx,
    output logic signed [   COORD_W-1:0] dsy
);
  localparam int SF = SINCOS_BITS - 1;
  localparam bit REGISTERED = REGISTERED_PRODUCTS != 0;
  // Register levels of the pipelined unit: products (raw and rounded, or rounded), the rotated
  // point, the outputs.
  localparam int LEVELS = (REGISTERED ? 2 : 1) + 2;
  generate
    if (INITIATION_INTERVAL == 1 && LEVELS != STAGE_CLOCKS) begin : g_bad_levels
      ERROR_coordinate_unit_levels_must_equal_its_stage_clocks u_error ();
    end
  endgenerate

  // The four adders of Figure 12a, on registered products.
  logic signed [COORD_W-1:0] s_px, c_py, c_px, s_py, rx, ry;
  logic signed [COORD_W-1:0] rx_next, ry_next, sx_next, sy_next, dsx_next;
  fx_add_sat #(.W(COORD_W), .SUBTRACT(1)) u_rx (.a(c_px), .b(s_py), .out(rx_next));
  fx_add_sat #(.W(COORD_W)) u_ry (.a(s_px), .b(c_py), .out(ry_next));
  fx_add_sat #(.W(COORD_W)) u_sx (.a(rx), .b(pose_x), .out(sx_next));
  fx_add_sat #(.W(COORD_W)) u_sy (.a(ry), .b(pose_y), .out(sy_next));
  fx_add_sat #(.W(COORD_W), .SUBTRACT(1)) u_dsx (.a('0), .b(ry), .out(dsx_next));

  generate
    if (INITIATION_INTERVAL == 1) begin : g_parallel
      logic signed [COORD_W-1:0] m_spx, m_cpy, m_cpx, m_spy;
      fx_mul #(.AW(SINCOS_BITS), .AF(SF), .BW(COORD_W), .BF(COORD_FRAC), .OW(COORD_W), .OF(COORD_FRAC),
               .REGISTERED(REGISTERED))
          u_m0 (.clk, .a(sin_theta), .b(px), .out(m_spx)),
          u_m1 (.clk, .a(cos_theta), .b(py), .out(m_cpy)),
          u_m2 (.clk, .a(cos_theta), .b(px), .out(m_cpx)),
          u_m3 (.clk, .a(sin_theta), .b(py), .out(m_spy));
      always_ff @(posedge clk) begin
        s_px <= m_spx;
        c_py <= m_cpy;
        c_px <= m_cpx;
        s_py <= m_spy;
        rx <= rx_next;
        ry <= ry_next;
        sx <= sx_next;
        sy <= sy_next;
        dsx <= dsx_next;
        dsy <= rx;
      end
      logic unused;
      assign unused = ^{ph, slot_end};  // the pipelined datapath has no slots
    end else begin : g_shared
      // Clock 0: s.px and c.py; clock 1: c.px and s.py; clock 2: the rotated point. Registered
      // products: each pair is rounded in the clock after its product, the rotated point in
      // clock 3.
      localparam int D = REGISTERED ? 1 : 0;
      logic first;
      logic signed [COORD_W-1:0] m_a, m_b;
      assign first = ph == PH_W'(0);
      fx_mul #(.AW(SINCOS_BITS), .AF(SF), .BW(COORD_W), .BF(COORD_FRAC), .OW(COORD_W), .OF(COORD_FRAC),
               .REGISTERED(REGISTERED))
          u_ma (.clk, .a(first ? sin_theta : cos_theta), .b(px), .out(m_a)),
          u_mb (.clk, .a(first ? cos_theta : sin_theta), .b(py), .out(m_b));
      always_ff @(posedge clk) begin
        if (ph == PH_W'(D)) begin
          s_px <= m_a;
          c_py <= m_b;
        end
        if (ph == PH_W'(1 + D)) begin
          c_px <= m_a;
          s_py <= m_b;
        end
        if (ph == PH_W'(2 + D)) begin
          rx <= rx_next;
          ry <= ry_next;
        end
        if (slot_end) begin
          sx <= sx_next;
          sy <= sy_next;
          dsx <= dsx_next;
          dsy <= rx;
        end
      end
    end
  endgenerate
endmodule
