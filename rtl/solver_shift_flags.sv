// Whether accel::normalise_system's rounded shift of v saturates, for every shift it may take:
// sat[s] = 1 when round_half_up(v 2^-s) does not fit OW signed bits (s = 0: v itself). Computed
// from v alone, so that it runs in the clock that finds the exponents, and the shift's clock only
// selects sat[s]. v >> s fits when v's bits from OW - 1 + s up all equal the sign; the rounding
// carries it out of range when v >= 0 and the OW bits from s - 1 to OW - 2 + s are all ones with
// nothing above them. Combinational.
module solver_shift_flags #(
    parameter int IW = 50,   // v (signed)
    parameter int OW = 18,   // the rounded result (signed)
    parameter int SMAX = 32  // largest shift
) (
    input  logic signed [IW-1:0] v,
    output logic        [SMAX:0] sat
);
  for (genvar s = 0; s <= SMAX; s++) begin : g_shift
    localparam int TOP = OW - 1 + s;  // the lowest bit that must equal the sign
    logic fits, carries_out;
    if (TOP >= IW - 1) begin : g_fits
      assign fits = 1'b1;
    end else begin : g_test
      assign fits = &v[IW-1:TOP] | ~|v[IW-1:TOP];
    end
    if (s >= 1 && OW - 2 + s <= IW - 2) begin : g_round
      assign carries_out = ~|v[IW-1:TOP] & (&v[OW-2+s:s-1]);
    end else begin : g_no_round
      assign carries_out = 1'b0;
    end
    assign sat[s] = ~fits | carries_out;
  end
endmodule
