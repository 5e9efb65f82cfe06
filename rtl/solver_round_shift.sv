// v 2^-s rounded half up (v unchanged for s = 0) and saturated to OW signed bits: the rounded
// shift of accel::normalise_system. fits (solver_shift_flags, a clock earlier from v) says
// whether v >> s fits OW bits; if it does, the rounding can still carry a positive value out of
// range (v >> s = 2^(OW-1) - 1 and the bit below it set), which shows as a sum whose sign differs
// from v's. Combinational.
module solver_round_shift #(
    parameter int IW = 50,    // v (signed)
    parameter int OW = 18,    // the result (signed)
    parameter int SMAX = 32,  // largest shift
    localparam int SW = SMAX > 0 ? $clog2(SMAX + 1) : 1
) (
    input  logic signed [IW-1:0] v,
    input  logic        [SW-1:0] s,     // 0 .. SMAX
    input  logic        [  SMAX:0] fits,  // solver_shift_flags of v
    output logic signed [OW-1:0] out
);
  localparam int VRW = 1 << SW;
  localparam logic signed [OW-1:0] MAX = {1'b0, {(OW - 1) {1'b1}}};
  localparam logic signed [OW-1:0] MIN = {1'b1, {(OW - 1) {1'b0}}};
  // The low OW bits of v >> s, and the bit below them (v's bit s - 1, 0 for s = 0): half up.
  logic signed [OW-1:0] truncated, rounded;
  logic [VRW-1:0] below;
  logic round_up, negative;
  assign truncated = OW'(v >>> s);
  assign below = VRW'({v, 1'b0});
  assign round_up = below[s];
  assign rounded = truncated + OW'(round_up);
  assign negative = v[IW-1];
  // Not fitting: the end of v's sign. Fitting but carried out (only v >= 0 can): the top.
  assign out = !fits[s] ? (negative ? MIN : MAX) : !negative && rounded[OW-1] ? MAX : rounded;
endmodule
