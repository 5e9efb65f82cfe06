// v 2^-s rounded half up (v unchanged for s = 0) and saturated to OW signed bits, with the
// saturation decided by the flags of solver_shift_flags (sat[s], computed a clock earlier from v):
// the rounded shift of accel::normalise_system. Combinational.
module solver_round_shift #(
    parameter int IW = 50,   // v (signed)
    parameter int OW = 18,   // the result (signed)
    parameter int SMAX = 32,  // largest shift
    localparam int SW = SMAX > 0 ? $clog2(SMAX + 1) : 1
) (
    input  logic signed [  IW-1:0] v,
    input  logic        [  SW-1:0] s,    // 0 .. SMAX
    input  logic        [    SMAX:0] sat,  // solver_shift_flags of v
    output logic signed [  OW-1:0] out
);
  localparam int VRW = 1 << SW;
  localparam logic signed [OW-1:0] MAX = {1'b0, {(OW - 1) {1'b1}}};
  localparam logic signed [OW-1:0] MIN = {1'b1, {(OW - 1) {1'b0}}};
  // The low OW bits of v >> s, and the bit below them (v's bit s - 1, 0 for s = 0): half up.
  logic signed [OW-1:0] truncated;
  logic [VRW-1:0] below;
  logic round_up;
  assign truncated = OW'(v >>> s);
  assign below = VRW'({v, 1'b0});
  assign round_up = below[s];
  assign out = sat[s] ? (v[IW-1] ? MIN : MAX) : truncated + OW'(round_up);
endmodule
