// The normalising exponent of one H diagonal (accel::normalise_system, step 1): the power of two
// e = max(0, (bit_width(max(0, h)) - ENTRY_W + 2) / 2) that brings h 2^-2e to at most
// ENTRY_W - 1 magnitude bits. A bit-width pair (2k + ENTRY_W - 3, 2k + ENTRY_W - 2) gives e = k,
// so e is a priority encoder over EMAX pairs. Combinational.
module solver_exponent #(
    parameter int ACC_W = 50,    // the accumulator (signed)
    parameter int ENTRY_W = 18,  // normalised entries (signed)
    localparam int EMAX = ACC_W + 1 - ENTRY_W > 0 ? (ACC_W + 1 - ENTRY_W) / 2 : 0,
    localparam int EW = EMAX > 0 ? $clog2(EMAX + 1) : 1
) (
    input  logic signed [ACC_W-1:0] h,
    output logic        [   EW-1:0] e
);
  generate
    if (EMAX == 0) begin : g_none
      assign e = '0;
      logic unused;
      assign unused = ^h;  // no accumulator value needs a shift
    end else begin : g_encode
      // pair[k - 1]: h has a bit set at 2k + ENTRY_W - 3 or 2k + ENTRY_W - 2 (the top pair may
      // reach the sign bit, which is 0 for every h that counts).
      logic [EMAX-1:0] pair;
      for (genvar k = 1; k <= EMAX; k++) begin : g_pair
        localparam int LO = 2 * k + ENTRY_W - 3;
        localparam int HI = LO + 1 < ACC_W ? LO + 1 : LO;
        assign pair[k-1] = |h[HI:LO];
      end
      // The highest pair wins; h <= 0 (a sum of squares that saturated low) gives 0.
      always_comb begin
        e = '0;
        for (int k = 1; k <= EMAX; k++) begin
          if (pair[k-1]) e = EW'(k);
        end
        if (h[ACC_W-1]) e = '0;
      end
      logic unused;
      assign unused = ^h[ENTRY_W-2:0];  // below the lowest pair: never a shift
    end
  endgenerate
endmodule
