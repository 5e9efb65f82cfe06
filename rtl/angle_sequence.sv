`default_nettype none
// The whole-match search's angles in the order the unit takes them: a = 0, -1, +1, -2, +2, ...
// and theta_a = saturate(theta + a angle_step) in the angle format (accel::MatchUnit::run takes
// a = -na .. na; the order only changes which candidate comes first, and the comparison's key
// includes a for that). No multiplier: the exact sums theta - m angle_step and theta + m
// angle_step move by one angle_step when |a| = m grows, and m^2 by 2m + 1.
//
// init: back to a = 0 (theta and angle_step sampled). advance: to the next angle. a, a_squared
// and angle follow the registers in the clock after init or advance; angle_q is angle a clock
// later (registered, for the CORDIC's fold).
module angle_sequence #(
    parameter int ANGLE_W = 20,  // the angle format's width
    parameter int STEPS_W = 8    // na < 2^STEPS_W
) (
    input  wire logic                       clk,
    input  wire logic                       init,
    input  wire logic                       advance,
    input  wire logic signed [ ANGLE_W-1:0] theta,
    input  wire logic signed [ ANGLE_W-1:0] angle_step,
    output logic signed      [   STEPS_W:0] a,
    output logic             [2*STEPS_W:0]  a_squared,
    output logic signed      [ ANGLE_W-1:0] angle,
    output logic signed      [ ANGLE_W-1:0] angle_q
);
  // |theta -+ m angle_step| <= 2^(ANGLE_W - 1) (1 + m) <= 2^(ANGLE_W + STEPS_W - 1) for m up
  // to 2^STEPS_W - 1; m = 2^STEPS_W (an advance past the last angle) is never used.
  localparam int TW = ANGLE_W + STEPS_W + 1;
  logic signed [TW-1:0] t_neg, t_pos, step_ext;
  logic [STEPS_W:0] m;
  logic neg;
  assign step_ext = TW'(angle_step);

  always_ff @(posedge clk) begin
    if (init) begin
      t_neg <= TW'(theta);
      t_pos <= TW'(theta);
      m <= '0;
      a_squared <= '0;
      neg <= 1'b0;
    end else if (advance) begin
      if (neg) begin
        neg <= 1'b0;  // -m to +m
      end else begin
        neg <= 1'b1;  // +m (or 0) to -(m + 1)
        t_neg <= t_neg - step_ext;
        t_pos <= t_pos + step_ext;
        m <= m + 1'b1;
        a_squared <= a_squared + {{(STEPS_W - 1) {1'b0}}, m, 1'b1};  // + 2m + 1
      end
    end
  end

  assign a = neg ? -$signed(m) : $signed(m);
  fx_sat #(.IW(TW), .OW(ANGLE_W)) u_sat (.in(neg ? t_neg : t_pos), .out(angle));
  always_ff @(posedge clk) angle_q <= angle;
endmodule
`default_nettype wire
