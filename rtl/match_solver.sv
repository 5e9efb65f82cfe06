// The whole-match unit's 3x3 solve H delta = K in fixed point, bit for bit
// accel::solve_fixed_point and clock for clock accel::match_unit_timing (solve = 6 + divide + 1
// clocks, divide = (max(COORD_W, ANGLE_W) + 2) / 2).
//
// det <= 0 (the rounded H not positive definite) steps each axis alone, K_i / H_ii, an axis with
// H_ii <= 0 staying (`diagonal`); no positive diagonal entry: not solved, a zero step.
// start (one clock, H and K on the inputs in that clock) -> `valid` (one clock) LATENCY clocks
// later, with dx, dy, dtheta, solved, diagonal and saturated, which hold until the next result.
// One solve at a time: a start while busy is ignored (a new solve may start in the clock of
// `valid`, every LATENCY clocks).
//   clocks 1-2      solver_normalise: exponents and fit flags; rounded, saturated shifts
//   clocks 3-6      solver_adjugate: cofactor products; cofactors; det and adj K products; sums
//   clock 7         solver_quotient: |numerator| (or |k_i| when det <= 0), shifted by the
//                   exponent (the first remainder and the dividend bits); the divisor (det,
//                   h_ii or 1) held
//   clocks 8..6+D   two quotient bits a clock per axis (three dividers), 2 (D - 1) bits
//   clock 7+D       the last quotient bit, rounding, sign, saturation: the step registers
// Every multiply is split into DSP48E1-sized partial products, each registered (solver_mul).
module match_solver #(
    parameter int ACC_W = 50,       // the accumulators H, K (accel: accumulator().bits)
    parameter int ENTRY_W = 18,     // normalised H entries (MatchUnitConfig::solve_entry_bits)
    parameter int RHS_W = 25,       // normalised K entries (solve_rhs_bits)
    parameter int COORD_W = 24,     // dx, dy (coordinate format)
    parameter int COORD_FRAC = 8,
    parameter int ANGLE_W = 20,     // dtheta (angle format)
    parameter int ANGLE_FRAC = 17,
    localparam int DIVIDE = ((COORD_W > ANGLE_W ? COORD_W : ANGLE_W) + 2) / 2,
    localparam int LATENCY = 6 + DIVIDE + 1
) (
    input  logic                      clk,
    input  logic                      rst,
    input  logic                      start,
    input  logic [       6*ACC_W-1:0] h,      // h00, h11, h22, h01, h02, h12 (h00 lowest)
    input  logic [       3*ACC_W-1:0] k,      // k0, k1, k2
    output logic                      busy,
    output logic                      valid,  // the clock the step registers take a result
    output logic                      solved,    // det > 0 or a positive diagonal entry
    output logic                      diagonal,  // det <= 0: each axis alone (K_i / H_ii)
    output logic                      saturated,
    output logic signed [COORD_W-1:0] dx,
    output logic signed [COORD_W-1:0] dy,
    output logic signed [ANGLE_W-1:0] dtheta
);
  localparam int EMAX = ACC_W + 1 - ENTRY_W > 0 ? (ACC_W + 1 - ENTRY_W) / 2 : 0;
  localparam int EW = EMAX > 0 ? $clog2(EMAX + 1) : 1;
  localparam int CW = 2 * ENTRY_W;
  localparam int DW = 3 * ENTRY_W + 1;
  localparam int NW = 2 * ENTRY_W + RHS_W + 1;
  // Quotient bits: 2 (DIVIDE - 1) in the divide clocks after clock 7, one in the last clock;
  // >= the output widths, so that the saturation bit and the rounding bit are among them.
  localparam int STEPS = 2 * DIVIDE - 1;
  localparam int FRAC_MAX = COORD_FRAC > ANGLE_FRAC ? COORD_FRAC : ANGLE_FRAC;
  localparam int REM_W = DW - 1 > NW + FRAC_MAX - STEPS ? DW - 1 : NW + FRAC_MAX - STEPS;
  // The model's limits (accel::validate(MatchUnitConfig)).
  generate
    if (ENTRY_W < 4 || 3 * ENTRY_W > 63) begin : g_bad_entry
      ERROR_solve_entry_bits_must_be_in_4_to_21 u_error ();
    end
    if (RHS_W < 4 || 2 * ENTRY_W + RHS_W > 63) begin : g_bad_rhs
      ERROR_solve_rhs_bits_must_be_at_least_4_and_2_entry_plus_rhs_at_most_63 u_error ();
    end
    if (ACC_W < 2 || ACC_W > 63 || COORD_W < 2 || ANGLE_W < 2 || COORD_FRAC < 0 ||
        ANGLE_FRAC < 0) begin : g_bad_format
      ERROR_match_solver_formats_out_of_range u_error ();
    end
    // Clocks 1-7, (STEPS - 1) / 2 clocks of two quotient bits, the last clock.
    if (LATENCY != 7 + (STEPS - 1) / 2 + 1) begin : g_bad_latency
      ERROR_match_solver_latency_must_be_6_plus_divide_plus_1 u_error ();
    end
  endgenerate

  // Control: stage[n] is high in clock n + 1 of a solve (stage[0] in the clock after start).
  // busy: from the clock after an accepted start to the one before `valid`.
  logic [LATENCY-1:0] stage;
  logic accept;
  assign accept = start && !busy;
  always_ff @(posedge clk) begin
    if (rst) begin
      stage <= '0;
      busy <= 1'b0;
    end else begin
      stage <= {stage[LATENCY-2:0], accept};
      busy <= accept || (busy && !stage[LATENCY-2]);
    end
  end
  assign valid = stage[LATENCY-1];

  // Clocks 1-2.
  logic [6*ENTRY_W-1:0] hn;
  logic [3*RHS_W-1:0] kn;
  logic [3*EW-1:0] exponent2, exponent6;
  solver_normalise #(.ACC_W(ACC_W), .ENTRY_W(ENTRY_W), .RHS_W(RHS_W)) u_normalise (
      .clk, .h, .k, .hn, .kn, .exponent(exponent2));
  // Clocks 3-6.
  logic [6*CW-1:0] cofactor;
  logic signed [DW-1:0] det;
  logic [3*NW-1:0] numerator;
  logic [(DW+4)/6-1:0] det_nonzero;
  solver_adjugate #(.ENTRY_W(ENTRY_W), .RHS_W(RHS_W)) u_adjugate (
      .clk, .hn, .kn, .cofactor, .det, .det_nonzero, .numerator);
  logic unused;
  assign unused = ^cofactor;  // the unit tests read them; the quotients need det and adj K
  // The exponents, K and the H diagonal for clock 7 (K_i / H_ii: an axis alone when det <= 0).
  logic [3*RHS_W-1:0] kn6;
  logic [3*ENTRY_W-1:0] diag6;
  delay_line #(.WIDTH(3 * EW + 3 * RHS_W + 3 * ENTRY_W), .DEPTH(4)) u_wait (
      .clk, .in({exponent2, kn, hn[0+:3*ENTRY_W]}), .out({exponent6, kn6, diag6}));
  // Clock 7: whether det > 0 (otherwise each axis alone, `diagonal`) and whether anything is
  // solved (det > 0 or a positive diagonal entry), held for the division.
  logic det_positive, solved_q, diagonal_q;
  logic [2:0] diagonal_positive;
  assign det_positive = !det[DW-1] && |det_nonzero;
  for (genvar i = 0; i < 3; i++) begin : g_positive
    assign diagonal_positive[i] = !diag6[i*ENTRY_W+ENTRY_W-1] && |diag6[i*ENTRY_W+:ENTRY_W-1];
  end
  always_ff @(posedge clk) begin
    if (stage[5]) begin
      solved_q <= det_positive || |diagonal_positive;
      diagonal_q <= !det_positive;
    end
  end
  // Clocks 7 .. 7 + DIVIDE.
  logic signed [COORD_W-1:0] dx_next, dy_next;
  logic signed [ANGLE_W-1:0] dtheta_next;
  logic [2:0] sat_next;
  solver_quotient #(.NUM_W(NW), .DET_W(DW), .EXP_W(EW), .FRAC(COORD_FRAC), .OUT_W(COORD_W),
                    .STEPS(STEPS), .REM_W(REM_W), .RHS_W(RHS_W), .ENTRY_W(ENTRY_W))
      u_dx (.clk, .numerator(numerator[0+:NW]), .det, .det_positive, .rhs(kn6[0+:RHS_W]),
            .diagonal(diag6[0+:ENTRY_W]), .exponent(exponent6[0+:EW]), .load(stage[5]),
            .first(stage[6]), .solved(solved_q), .step_next(dx_next), .sat_next(sat_next[0])),
      u_dy (.clk, .numerator(numerator[NW+:NW]), .det, .det_positive, .rhs(kn6[RHS_W+:RHS_W]),
            .diagonal(diag6[ENTRY_W+:ENTRY_W]), .exponent(exponent6[EW+:EW]), .load(stage[5]),
            .first(stage[6]), .solved(solved_q), .step_next(dy_next), .sat_next(sat_next[1]));
  solver_quotient #(.NUM_W(NW), .DET_W(DW), .EXP_W(EW), .FRAC(ANGLE_FRAC), .OUT_W(ANGLE_W),
                    .STEPS(STEPS), .REM_W(REM_W), .RHS_W(RHS_W), .ENTRY_W(ENTRY_W))
      u_dtheta (.clk, .numerator(numerator[2*NW+:NW]), .det, .det_positive,
                .rhs(kn6[2*RHS_W+:RHS_W]), .diagonal(diag6[2*ENTRY_W+:ENTRY_W]),
                .exponent(exponent6[2*EW+:EW]), .load(stage[5]), .first(stage[6]),
                .solved(solved_q), .step_next(dtheta_next), .sat_next(sat_next[2]));
  // Clock 7 + DIVIDE: the step registers.
  always_ff @(posedge clk) begin
    if (rst) begin
      solved <= 1'b0;
      diagonal <= 1'b0;
      saturated <= 1'b0;
      dx <= '0;
      dy <= '0;
      dtheta <= '0;
    end else if (stage[LATENCY-2]) begin
      solved <= solved_q;
      diagonal <= solved_q && diagonal_q;
      saturated <= |sat_next;
      dx <= dx_next;
      dy <= dy_next;
      dtheta <= dtheta_next;
    end
  end
endmodule
