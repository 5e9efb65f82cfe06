// One multiplier of the datapath: the full signed product, rounded half up to the destination's
// fractional bits and saturated to its width (accel::multiply in the model).
// REGISTERED = 1: the full product is registered and rounded in the clock after (DSP48E1
// MREG/PREG, SB_MAC16 output registers); out is then a clock later. REGISTERED = 0: no register,
// clk unused.
module fx_mul #(
    parameter int AW = 16,
    parameter int AF = 8,
    parameter int BW = 16,
    parameter int BF = 8,
    parameter int OW = 16,
    parameter int OF = 8,
    parameter bit REGISTERED = 1'b0
) (
    input  logic                 clk,
    input  logic signed [AW-1:0] a,
    input  logic signed [BW-1:0] b,
    output logic signed [OW-1:0] out
);
  logic signed [AW+BW-1:0] product;
  generate
    if (REGISTERED) begin : g_registered
      always_ff @(posedge clk) product <= a * b;
    end else begin : g_combinational
      assign product = a * b;
      logic unused;
      assign unused = clk;
    end
  endgenerate
  fx_rescale #(.IW(AW + BW), .IF(AF + BF), .OW(OW), .OF(OF)) u_rescale (.in(product), .out(out));
endmodule
