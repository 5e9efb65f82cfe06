// Whether v >> s fits OW signed bits, for every shift s accel::normalise_system's rounded shift
// of v may take: fits[s] = 1 when v's bits from OW - 1 + s up all equal its sign. Computed from v
// alone, so that it runs in the clock that finds the exponents and the shift's clock only selects
// fits[s] (solver_round_shift). Combinational.
module solver_shift_flags #(
    parameter int IW = 50,   // v (signed)
    parameter int OW = 18,   // the rounded result (signed)
    parameter int SMAX = 32  // largest shift
) (
    input  logic signed [IW-1:0] v,
    output logic        [SMAX:0] fits
);
  for (genvar s = 0; s <= SMAX; s++) begin : g_shift
    localparam int TOP = OW - 1 + s;  // the lowest bit that must equal the sign
    if (TOP >= IW - 1) begin : g_fits
      assign fits[s] = 1'b1;
    end else begin : g_test
      assign fits[s] = &v[IW-1:TOP] | ~|v[IW-1:TOP];
    end
  end
  // The low bits stay within OW bits after any shift.
  logic unused;
  generate
    if (OW - 1 >= IW) begin : g_all_low
      assign unused = ^v;
    end else begin : g_low
      assign unused = ^v[OW-2:0];
    end
  endgenerate
endmodule
