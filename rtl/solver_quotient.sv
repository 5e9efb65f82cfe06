// Step 3 of the fixed-point 3x3 solve for one pose axis (accel::scaled_quotient as
// accel::solve_fixed_point calls it): round(n 2^(FRAC - e) / d), half away from zero, saturated
// symmetrically to OUT_W bits, with (n, d) = (numerator, det) when det > 0, otherwise the axis
// alone: (k, h) for a diagonal entry h > 0, (0, 1) for h <= 0. With X = floor(|n| 2^(FRAC + 1 -
// e)) and T = floor(X / d), the result is (T + 1) / 2 (floor), saturating when T >= 2^OUT_W - 1;
// T is found by restoring division, one quotient bit per subtraction, STEPS bits (enough for
// OUT_W), the bits of X above them tested at once (X >= d 2^STEPS: saturation).
//   clock 0 (every clock, the numerator's clock): |numerator| and |k| shifted by the exponent
//            (right: the exponent lowers the result), one chosen by det > 0; its top bits (the
//            first remainder) and low STEPS bits (the dividend bits) registered; with `load`,
//            the divisor held for the division.
//   `first` and the clocks after it ((STEPS - 1) / 2 in all): two quotient bits a clock; in
//            `first`, also whether the first remainder is >= the divisor.
//   the final clock (the one after): the last quotient bit, the rounding, the sign and the
//            saturation (step_next, sat_next: the caller registers them). !solved gives 0.
module solver_quotient #(
    parameter int NUM_W = 62,  // numerator (signed)
    parameter int DET_W = 55,  // determinant (signed; used when > 0)
    parameter int EXP_W = 5,   // the axis' exponent e
    parameter int FRAC = 8,    // fractional bits of the result
    parameter int OUT_W = 24,  // the result (signed)
    parameter int STEPS = 25,  // quotient bits (odd: two a clock, the last in the final clock)
    parameter int REM_W = 54,  // remainder: >= DET_W - 1 and >= NUM_W + FRAC - STEPS
    parameter int RHS_W = 25,  // the normalised k_i (signed)
    parameter int ENTRY_W = 18  // the normalised h_ii (signed)
) (
    input  logic                      clk,
    // Clock 0 (the clock before `first`).
    input  logic signed [  NUM_W-1:0] numerator,
    input  logic signed [  DET_W-1:0] det,
    input  logic                      det_positive,  // det > 0
    input  logic signed [  RHS_W-1:0] rhs,           // k_i
    input  logic signed [ENTRY_W-1:0] diagonal,      // h_ii
    input  logic        [  EXP_W-1:0] exponent,
    input  logic                      load,          // clock 0 of a solve
    input  logic                      first,
    input  logic                      solved,        // held from `first` to the final clock
    output logic signed [  OUT_W-1:0] step_next,
    output logic                      sat_next
);
  localparam int XW = STEPS + REM_W;  // X (NUM_W - 1 + FRAC + 1 bits at most)
  localparam logic signed [OUT_W-1:0] LIMIT = {1'b0, {(OUT_W - 1) {1'b1}}};
  generate
    if (STEPS % 2 != 1 || STEPS < 3 || STEPS < OUT_W || OUT_W < 2) begin : g_bad_steps
      ERROR_solver_quotient_steps_must_be_odd_and_cover_the_output u_error ();
    end
    if (REM_W < DET_W - 1 || XW < NUM_W + FRAC) begin : g_bad_remainder
      ERROR_solver_quotient_remainder_too_narrow u_error ();
    end
  endgenerate

  generate
    if (RHS_W > NUM_W || ENTRY_W > DET_W) begin : g_bad_alone
      ERROR_solver_quotient_axis_alone_wider_than_the_system u_error ();
    end
  endgenerate

  // Clock 0: both dividends shifted, one chosen by det > 0 (det_positive comes from registered
  // partial results: two LUT levels). With `load`: the divisor (det, or h_ii when det <= 0) and
  // whether the step is zero (det <= 0 and h_ii <= 0), held for the division.
  logic neg_num, neg_rhs, diagonal_positive, neg;
  logic [NUM_W-1:0] num_magnitude;
  logic [RHS_W-1:0] rhs_magnitude;
  logic [XW-1:0] x_num, x_rhs, x;
  logic [REM_W-1:0] top;
  logic [STEPS-1:0] low;
  logic neg_first;
  assign neg_num = numerator[NUM_W-1];
  assign neg_rhs = rhs[RHS_W-1];
  assign num_magnitude = (numerator ^ {NUM_W{neg_num}}) + NUM_W'(neg_num);
  assign rhs_magnitude = (rhs ^ {RHS_W{neg_rhs}}) + RHS_W'(neg_rhs);
  // |numerator| < 2^(NUM_W - 1) and |k| <= 2^(RHS_W - 1) (the top bit of |k| only for its
  // minimum).
  assign x_num = XW'({num_magnitude[NUM_W-2:0], {(FRAC + 1) {1'b0}}}) >> exponent;
  assign x_rhs = XW'({rhs_magnitude, {(FRAC + 1) {1'b0}}}) >> exponent;
  assign x = det_positive ? x_num : x_rhs;
  assign neg = det_positive ? neg_num : neg_rhs;
  always_ff @(posedge clk) begin
    top <= x[XW-1:STEPS];
    low <= x[STEPS-1:0];
    neg_first <= neg;
  end
  assign diagonal_positive = !diagonal[ENTRY_W-1] && |diagonal[ENTRY_W-2:0];
  logic [DET_W-2:0] divisor_q;  // det and h_ii > 0: their sign bits are 0
  logic zero_q;
  always_ff @(posedge clk) begin
    if (load) begin
      divisor_q <= det_positive ? det[DET_W-2:0] : (DET_W - 1)'(diagonal[ENTRY_W-2:0]);
      zero_q <= !det_positive && !diagonal_positive;
    end
  end
  logic unused;
  assign unused = num_magnitude[NUM_W-1] ^ det[DET_W-1];  // always 0; det > 0 is det_positive

  // The division: one restoring step takes the remainder r < divisor and the next dividend bit.
  logic [REM_W:0] divisor;
  assign divisor = (REM_W + 1)'(divisor_q);
  function automatic logic [REM_W:0] div_step(input logic [REM_W-1:0] r, input logic dividend_bit,
                                              input logic [REM_W:0] dv);
    logic [REM_W+1:0] diff;
    diff = {1'b0, r, dividend_bit} - {1'b0, dv};
    // {quotient bit, new remainder}: r < dv keeps the remainder below dv (REM_W bits).
    div_step = diff[REM_W+1] ? {1'b0, r[REM_W-2:0], dividend_bit} : {1'b1, diff[REM_W-1:0]};
  endfunction

  logic [REM_W-1:0] rem_q, rem_in;
  logic [STEPS-1:0] bits_q, bits_in;
  logic [STEPS-2:0] quo_q;
  logic ovf_q, neg_q;
  logic [REM_W:0] s1, s2;
  assign rem_in = first ? top : rem_q;
  assign bits_in = first ? low : bits_q;
  assign s1 = div_step(rem_in, bits_in[STEPS-1], divisor);
  assign s2 = div_step(s1[REM_W-1:0], bits_in[STEPS-2], divisor);
  always_ff @(posedge clk) begin
    rem_q <= s2[REM_W-1:0];
    bits_q <= bits_in << 2;
    quo_q <= (STEPS - 1)'({quo_q, s1[REM_W], s2[REM_W]});
    if (first) begin
      ovf_q <= {1'b0, top} >= divisor;
      neg_q <= neg_first;
    end
  end

  // The final clock: T = {quo_q, last}; the result (T + 1) / 2 = quo_q + last, signed.
  logic last, high, ones, sat, round_in;
  logic [OUT_W-1:0] value;
  assign last = {rem_q, bits_q[STEPS-1]} >= divisor;
  generate
    if (STEPS > OUT_W) begin : g_high
      assign high = |quo_q[STEPS-2:OUT_W-1];
    end else begin : g_no_high
      assign high = 1'b0;
    end
  endgenerate
  assign ones = &quo_q[OUT_W-2:0];
  assign sat = ovf_q | high | (ones & last);
  // -(q + last) = ~q + ~last: one adder for both signs.
  assign round_in = last ^ neg_q;
  assign value = ({1'b0, quo_q[OUT_W-2:0]} ^ {OUT_W{neg_q}}) + OUT_W'(round_in);
  assign step_next = !solved || zero_q ? '0 : sat ? (neg_q ? -LIMIT : LIMIT) : value;
  assign sat_next = solved && !zero_q && sat;
endmodule
