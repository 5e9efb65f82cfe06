`default_nettype none
// Step control's length of a Gauss-Newton step (accel::MatchUnit::step_length2) and its
// comparisons: len2 = max(dx^2 + dy^2, turn^2), turn = rescale(dtheta length_scale, ANGLE_FRAC,
// 0) (rounded half up), in 2 COORD_FRAC fraction bits; whether len2 < tol2, len2 > radius2 and
// (len2 >> 2) < tol2 (a rejection's new radius below the tolerance). A free-running pipeline of
// LATENCY = 4 clocks (accel::MatchUnitTiming::kLength), every product registered: the step in
// clock 0; its products; their sum and the turn; the turn's square; the comparisons, on the
// outputs from clock 4 (of the step's clock 0). tol2 and radius2 are held from clock 3 to 4.
module step_length #(
    parameter int COORD_W = 24,
    parameter int ANGLE_W = 20,
    parameter int ANGLE_FRAC = 17,
    parameter int LEN_W = 63  // radius2 and tol2: non-negative, below 2^LEN_W
) (
    input  wire logic                      clk,
    input  wire logic signed [COORD_W-1:0] dx,
    input  wire logic signed [COORD_W-1:0] dy,
    input  wire logic signed [ANGLE_W-1:0] dtheta,
    input  wire logic signed [COORD_W-1:0] length_scale,
    input  wire logic        [  LEN_W-1:0] tol2,
    input  wire logic        [  LEN_W-1:0] radius2,
    output logic             [  LEN_W-1:0] len2,
    output logic                           below_tolerance,   // len2 < tol2
    output logic                           beyond_radius,     // len2 > radius2
    output logic                           quarter_below_tolerance  // (len2 >> 2) < tol2
);
  localparam int ROT_W = COORD_W + ANGLE_W;      // dtheta length_scale
  localparam int TURN_W = ROT_W - ANGLE_FRAC + 1; // rounded: one bit more
  localparam int SQ_W = 2 * COORD_W;
  localparam int TT_W = 2 * TURN_W;
  generate
    if (SQ_W + 1 > LEN_W || TT_W > LEN_W) begin : g_bad_widths
      ERROR_step_length_wider_than_len_w u_error ();
    end
  endgenerate

  // Clock 0: the products.
  logic signed [SQ_W-1:0] xx, yy;
  logic signed [ROT_W-1:0] rot;
  always_ff @(posedge clk) begin
    xx <= dx * dx;
    yy <= dy * dy;
    rot <= dtheta * length_scale;
  end
  // Clock 1: the translation's square and the turn.
  logic [SQ_W:0] trans2;
  logic signed [TURN_W-1:0] turn;
  localparam logic signed [ROT_W:0] HALF = (ROT_W + 1)'(1) <<< (ANGLE_FRAC - 1);
  logic signed [ROT_W:0] rot_rounded;
  assign rot_rounded = {rot[ROT_W-1], rot} + HALF;
  always_ff @(posedge clk) begin
    trans2 <= (SQ_W + 1)'(unsigned'(xx)) + (SQ_W + 1)'(unsigned'(yy));
    turn <= TURN_W'(rot_rounded >>> ANGLE_FRAC);
  end
  // Clock 2: the turn's square.
  logic [SQ_W:0] trans2_d;
  logic signed [TT_W-1:0] turn2;
  always_ff @(posedge clk) begin
    trans2_d <= trans2;
    turn2 <= turn * turn;
  end
  // Clock 3: the comparisons, each of the two parts (max is monotone).
  logic [LEN_W-1:0] a, b;
  assign a = LEN_W'(trans2_d);
  assign b = LEN_W'(unsigned'(turn2));
  always_ff @(posedge clk) begin
    len2 <= a > b ? a : b;
    below_tolerance <= a < tol2 && b < tol2;
    beyond_radius <= a > radius2 || b > radius2;
    quarter_below_tolerance <= (a >> 2) < tol2 && (b >> 2) < tol2;
  end
endmodule
`default_nettype wire
