// Re-expresses a signed fixed-point value with another number of fractional bits: dropped bits
// round half up (add half an output LSB, shift right arithmetically), then the result saturates
// to the output width. accel::rescale followed by accel::saturate in the model.
module fx_rescale #(
    parameter int IW = 16,  // input width
    parameter int IF = 8,   // input fractional bits
    parameter int OW = 16,  // output width
    parameter int OF = 8    // output fractional bits
) (
    input  logic signed [IW-1:0] in,
    output logic signed [OW-1:0] out
);
  generate
    if (OF == IF) begin : g_same
      fx_sat #(.IW(IW), .OW(OW)) u_sat (.in(in), .out(out));
    end else if (OF > IF) begin : g_left
      logic signed [IW+OF-IF-1:0] shifted;
      assign shifted = {in, {(OF - IF) {1'b0}}};
      fx_sat #(.IW(IW + OF - IF), .OW(OW)) u_sat (.in(shifted), .out(out));
    end else begin : g_round
      localparam int SH = IF - OF;
      localparam logic [IW:0] HALF = {{IW{1'b0}}, 1'b1} << (SH - 1);
      logic signed [IW:0] rounded;
      assign rounded = {in[IW-1], in} + HALF;
      fx_sat #(.IW(IW + 1 - SH), .OW(OW)) u_sat (.in(rounded[IW:SH]), .out(out));
      // The bits below the output LSB only feed the rounding carry.
      logic unused;
      assign unused = ^rounded[SH-1:0];
    end
  endgenerate
endmodule
