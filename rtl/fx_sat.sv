// Saturates a signed value to a narrower signed width (or sign-extends it to a wider one): the
// clamp every register of the datapath applies, as accel::saturate does in the model.
module fx_sat #(
    parameter int IW = 16,  // input width
    parameter int OW = 8    // output width
) (
    input  logic signed [IW-1:0] in,
    output logic signed [OW-1:0] out
);
  generate
    if (OW >= IW) begin : g_extend
      if (OW == IW) begin : g_same
        assign out = in;
      end else begin : g_wider
        assign out = {{(OW - IW){in[IW-1]}}, in};
      end
    end else begin : g_clamp
      // In range when the bits above the output's sign bit all equal it.
      logic fits;
      assign fits = (&in[IW-1:OW-1]) | ~(|in[IW-1:OW-1]);
      assign out  = fits ? in[OW-1:0] : {in[IW-1], {(OW - 1) {~in[IW-1]}}};
    end
  endgenerate
endmodule
