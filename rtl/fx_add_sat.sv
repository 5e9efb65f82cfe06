// a + b (or a - b) of two signed values of one width, saturated to that width: every adder of
// the datapath (accel::saturate(a + b) in the model).
module fx_add_sat #(
    parameter int W = 16,
    parameter bit SUBTRACT = 1'b0
) (
    input  logic signed [W-1:0] a,
    input  logic signed [W-1:0] b,
    output logic signed [W-1:0] out
);
  logic signed [W:0] sum;
  assign sum = SUBTRACT ? {a[W-1], a} - {b[W-1], b} : {a[W-1], a} + {b[W-1], b};
  fx_sat #(.IW(W + 1), .OW(W)) u_sat (.in(sum), .out(out));
endmodule
