// One multiplier of the datapath: the full signed product, rounded half up to the destination's
// fractional bits and saturated to its width (accel::multiply in the model).
module fx_mul #(
    parameter int AW = 16,
    parameter int AF = 8,
    parameter int BW = 16,
    parameter int BF = 8,
    parameter int OW = 16,
    parameter int OF = 8
) (
    input  logic signed [AW-1:0] a,
    input  logic signed [BW-1:0] b,
    output logic signed [OW-1:0] out
);
  logic signed [AW+BW-1:0] product;
  assign product = a * b;
  fx_rescale #(.IW(AW + BW), .IF(AF + BF), .OW(OW), .OF(OF)) u_rescale (.in(product), .out(out));
endmodule
