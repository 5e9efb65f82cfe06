`default_nettype none
// The whole-match unit's control and Gauss-Newton state (accel::MatchUnit::run after the search,
// clock for clock accel::match_unit_timing): it starts the search; from the best candidate it
// runs H/K evaluations in the fine lanes, solves, measures and halves steps, updates the pose and
// decides on trials; it counts iterations and evaluations and holds the results.
//
// Phases and their clocks (the first clock of a phase is the one in which the previous one's
// results appear, and where it decides):
//   search        match_search, its done in clock S (search_phase_cycles); search only or no
//                 score: finished in that clock
//   (finished)    done a clock after the clock that finishes (kFinish = 2 with it)
//   evaluation    the CORDIC from its first clock, the fine lanes from the CORDIC's last, done
//                 in the phase's last clock (evaluation_cycles)
//   after one     fixed iterations (or the first evaluation): the solve starts in the clock the
//                 H/K appear, or it finishes if no iteration is left; step control: the
//                 decision (kDecision), then the solve or the finish
//   solve         match_solver (solve clocks); in the clock of its result: not solved or a zero
//                 step, the finish; step control or a cap: the length (kLength); else the update
//   length        step_length, its flags in the phase's next clock: below the tolerance, the
//                 finish (the first length of a step only); beyond the radius, a halving (the
//                 shift, then a length: kHalving); a zero step after halvings, the finish; else
//                 the update
//   update        the trial pose (kUpdate), then an evaluation
// H/K calls (CTRL mode 1) are one evaluation at the registers' pose, done in its last clock.
//
// The results hold from the clock after done (the coarse pose of a search-only call is two
// registers after the search's best; H/K of an H/K call one after the lanes'); a host reads
// them after STATUS.done, at least three clocks later. A start clears them (clear).
module match_sequencer #(
    parameter int COORD_W = 24,
    parameter int COORD_FRAC = 8,
    parameter int ANGLE_W = 20,
    parameter int ANGLE_FRAC = 17,
    parameter int ACC_W = 50,
    parameter int SCORE_W = 18,
    parameter int QW = 6,        // search offsets q, r (signed)
    parameter int A_W = 9,       // angle index a (signed)
    parameter int COUNT_W = 16,  // ITERATIONS and the counts
    parameter int LEN_W = 63,    // squared lengths
    localparam int ACCS_W = 10 * ACC_W  // h11, h22, h33, h12, h13, h23, k1, k2, k3, sum f^2
) (
    input  wire logic                      clk,
    input  wire logic                      rst,
    input  wire logic                      start,
    input  wire logic                      clear,
    input  wire logic                      match,    // mode 3 (else 1, H/K)
    // the request
    input  wire logic signed [COORD_W-1:0] pose_x,
    input  wire logic signed [COORD_W-1:0] pose_y,
    input  wire logic signed [ANGLE_W-1:0] pose_theta,
    input  wire logic        [        2:0] pool_shift,
    input  wire logic        [COUNT_W-1:0] iterations,
    input  wire logic                      step_control,
    input  wire logic                      search_only,
    input  wire logic signed [COORD_W-1:0] tolerance,
    input  wire logic signed [COORD_W-1:0] max_step,
    input  wire logic signed [COORD_W-1:0] length_scale,
    // the search
    output logic                           search_start,
    input  wire logic                      search_done,
    input  wire logic        [SCORE_W-1:0] search_score,
    input  wire logic signed [     QW-1:0] search_q,
    input  wire logic signed [     QW-1:0] search_r,
    input  wire logic signed [    A_W-1:0] search_a,
    input  wire logic signed [ANGLE_W-1:0] search_theta,
    // the evaluation's CORDIC and the fine lanes
    output logic                           cordic_start,
    output logic signed      [ANGLE_W-1:0] cordic_angle,
    input  wire logic                      cordic_finishing,
    output logic                           fine_start,
    output logic signed      [COORD_W-1:0] fine_x,
    output logic signed      [COORD_W-1:0] fine_y,
    input  wire logic                      fine_done,
    input  wire logic        [ ACCS_W-1:0] fine_accs,
    // the solve
    output logic                           solver_start,
    output logic             [6*ACC_W-1:0] solver_h,
    output logic             [3*ACC_W-1:0] solver_k,
    input  wire logic                      solver_valid,
    input  wire logic                      solver_solved,
    input  wire logic signed [COORD_W-1:0] solver_dx,
    input  wire logic signed [COORD_W-1:0] solver_dy,
    input  wire logic signed [ANGLE_W-1:0] solver_dtheta,
    // done (one clock) and the results
    output logic                           done,
    output logic             [ ACCS_W-1:0] accs,       // H, K and sum f^2 at the pose
    output logic             [SCORE_W-1:0] score,
    output logic signed      [     QW-1:0] best_q,
    output logic signed      [     QW-1:0] best_r,
    output logic signed      [    A_W-1:0] best_a,
    output logic signed      [COORD_W-1:0] match_x,
    output logic signed      [COORD_W-1:0] match_y,
    output logic signed      [ANGLE_W-1:0] match_theta,
    output logic             [COUNT_W-1:0] accepted,
    output logic             [COUNT_W-1:0] evaluations,
    output logic                           out_of_map,
    output logic                           singular,
    output logic                           converged
);
  localparam int ACC_E = 9;  // sum f^2's place in accs
  localparam logic [LEN_W-1:0] NO_RADIUS = '1;  // no cap: the model's INT64_MAX
  // The coarse pose's offset: q << (COORD_FRAC + POOL_SHIFT), at most QW + COORD_FRAC + 7 bits.
  localparam int OFF_W = QW + COORD_FRAC + 8;
  localparam int SUM_W = (OFF_W > COORD_W ? OFF_W : COORD_W) + 1;

  generate
    if (ANGLE_W >= SUM_W) begin : g_bad_widths
      ERROR_angle_wider_than_the_coordinates u_error ();
    end
  endgenerate

  typedef enum logic [3:0] {
    IDLE, SEARCH, EVAL_START, EVAL, AFTER_EVAL, NEXT, SOLVE, LENGTH, AFTER_LENGTH, HALVING, HK
  } state_e;
  state_e state_q, state_d;
  logic [1:0] count_q;  // clocks left in LENGTH and HALVING

  // Saturating sums in a format of W bits.
  function automatic logic [SUM_W-1:0] sat(input logic signed [SUM_W-1:0] v, input int w);
    logic signed [SUM_W-1:0] hi, lo;
    hi = (SUM_W'(1) <<< (w - 1)) - 1'b1;
    lo = -(SUM_W'(1) <<< (w - 1));
    sat = v > hi ? hi : v < lo ? lo : v;
  endfunction

  // The Gauss-Newton state.
  logic signed [COORD_W-1:0] trial_x, trial_y;  // the pose evaluated (fine_x, fine_y)
  logic signed [ANGLE_W-1:0] trial_theta;
  logic signed [COORD_W-1:0] step_x, step_y;    // a halved step
  logic signed [ANGLE_W-1:0] step_theta;
  logic first, clipped, stop_q, from_saved, hk_copy, load_coarse;
  logic [COUNT_W-1:0] left;  // iterations left
  logic [LEN_W-1:0] radius2, len2_q, tol2, max2;
  logic radius_full;  // radius2 > top / 4: doubling reaches the cap (registered)
  logic quarter_q;
  // From the registers alone, registered (they are written two clocks or more before a start):
  // whether a cap applies, the radius's cap (the model's INT64_MAX without one) and its quarter.
  logic capped, measured;
  logic [LEN_W-1:0] top, top_quarter;
  always_ff @(posedge clk) begin
    capped <= max_step > 0;
    measured <= step_control || max_step > 0;
    top <= capped ? max2 : NO_RADIUS;
    top_quarter <= top >> 2;
  end
  assign fine_x = trial_x;
  assign fine_y = trial_y;

  // The step in use: the solver's, or its halving once clipped (a registered choice).
  logic signed [COORD_W-1:0] use_x, use_y;
  logic signed [ANGLE_W-1:0] use_theta;
  assign use_x = clipped ? step_x : solver_dx;
  assign use_y = clipped ? step_y : solver_dy;
  assign use_theta = clipped ? step_theta : solver_dtheta;
  // A halved step's zero test, a clock after the halving (read four clocks later).
  logic use_zero, solver_zero;
  always_ff @(posedge clk) use_zero <= step_x == '0 && step_y == '0 && step_theta == '0;
  assign solver_zero = solver_dx == '0 && solver_dy == '0 && solver_dtheta == '0;

  // Its length.
  logic [LEN_W-1:0] len2;
  logic below_tolerance, beyond_radius, quarter_below;
  step_length #(.COORD_W(COORD_W), .ANGLE_W(ANGLE_W), .ANGLE_FRAC(ANGLE_FRAC), .LEN_W(LEN_W))
      u_length (.clk, .dx(use_x), .dy(use_y), .dtheta(use_theta), .length_scale, .tol2,
                .radius2, .len2, .below_tolerance, .beyond_radius,
                .quarter_below_tolerance(quarter_below));
  always_ff @(posedge clk) begin
    tol2 <= LEN_W'(unsigned'(2 * COORD_W)'(tolerance * tolerance));
    max2 <= LEN_W'(unsigned'(2 * COORD_W)'(max_step * max_step));
  end

  // A halving: the magnitude shifted (-((-v) >> 1) for v < 0).
  function automatic logic [COORD_W-1:0] halve_c(input logic signed [COORD_W-1:0] v);
    halve_c = v[COORD_W-1] ? COORD_W'((v + COORD_W'(signed'(1))) >>> 1) : COORD_W'(v >>> 1);
  endfunction
  function automatic logic [ANGLE_W-1:0] halve_a(input logic signed [ANGLE_W-1:0] v);
    halve_a = v[ANGLE_W-1] ? ANGLE_W'((v + ANGLE_W'(signed'(1))) >>> 1) : ANGLE_W'(v >>> 1);
  endfunction

  // The decision: a trial whose sum f^2 is below the accepted one's.
  logic signed [ACC_W-1:0] trial_e, saved_e;
  assign trial_e = fine_accs[ACC_E*ACC_W+:ACC_W];
  assign saved_e = accs[ACC_E*ACC_W+:ACC_W];
  logic better;
  assign better = trial_e < saved_e;

  // The solve reads the lanes' H/K in the clock they appear, or the saved ones after a decision.
  assign solver_h = from_saved ? accs[0+:6*ACC_W] : fine_accs[0+:6*ACC_W];
  assign solver_k = from_saved ? accs[6*ACC_W+:3*ACC_W] : fine_accs[6*ACC_W+:3*ACC_W];

  // Control.
  logic accept_now, update_now, finish, finish_converged;
  always_comb begin
    state_d = state_q;
    finish = 1'b0;
    search_start = 1'b0;
    cordic_start = 1'b0;
    solver_start = 1'b0;
    accept_now = 1'b0;
    update_now = 1'b0;
    finish_converged = 1'b0;
    case (state_q)
      IDLE: begin
        if (start && match) begin
          search_start = 1'b1;
          state_d = SEARCH;
        end else if (start) begin
          cordic_start = 1'b1;
          state_d = HK;
        end
      end
      SEARCH: begin
        if (search_done) begin
          if (search_only || search_score == '0) begin
            finish = 1'b1;
            state_d = IDLE;
          end else begin
            cordic_start = 1'b1;
            state_d = EVAL;
          end
        end
      end
      EVAL_START: begin
        cordic_start = 1'b1;
        state_d = EVAL;
      end
      EVAL: if (fine_done) state_d = AFTER_EVAL;
      HK: if (fine_done) state_d = IDLE;  // done with the lanes' (below)
      AFTER_EVAL: begin
        if (first || !step_control) begin
          accept_now = 1'b1;
          if (left != '0) begin
            solver_start = 1'b1;
            state_d = SOLVE;
          end else begin
            finish = 1'b1;
            state_d = IDLE;
          end
        end else begin
          state_d = NEXT;
        end
      end
      NEXT: begin
        if (stop_q || left == '0) begin
          finish = 1'b1;
          state_d = IDLE;
        end else begin
          solver_start = 1'b1;
          state_d = SOLVE;
        end
      end
      SOLVE: begin
        if (solver_valid) begin
          if (!solver_solved || solver_zero) begin
            finish_converged = solver_solved;
            finish = 1'b1;
            state_d = IDLE;
          end else if (measured) begin
            state_d = LENGTH;
          end else begin
            update_now = 1'b1;
            state_d = EVAL_START;
          end
        end
      end
      LENGTH, HALVING: if (count_q == '0) state_d = AFTER_LENGTH;
      AFTER_LENGTH: begin
        if (!clipped && step_control && below_tolerance) begin
          finish_converged = 1'b1;
          finish = 1'b1;
          state_d = IDLE;
        end else if (beyond_radius) begin
          state_d = HALVING;
        end else if (clipped && use_zero) begin
          finish_converged = 1'b1;
          finish = 1'b1;
          state_d = IDLE;
        end else begin
          update_now = 1'b1;
          state_d = EVAL_START;
        end
      end
      default: state_d = IDLE;
    endcase
  end

  always_ff @(posedge clk) begin
    if (rst) begin
      state_q <= IDLE;
      count_q <= '0;
    end else begin
      state_q <= state_d;
      // LENGTH: clocks 1-3 of the length (0 is the solve's result); HALVING: clocks 0-3 after
      // the shift.
      if (state_q == SOLVE) count_q <= 2'd2;
      else if (state_q == AFTER_LENGTH) count_q <= 2'd3;
      else if (count_q != '0) count_q <= count_q - 1'b1;
    end
  end

  // The coarse pose: two registers after the search's best (q << (COORD_FRAC + POOL_SHIFT)).
  logic signed [OFF_W-1:0] off_x, off_y;
  always_ff @(posedge clk) begin
    off_x <= OFF_W'(search_q) <<< (COORD_FRAC + 32'(pool_shift));
    off_y <= OFF_W'(search_r) <<< (COORD_FRAC + 32'(pool_shift));
  end
  logic signed [COORD_W-1:0] coarse_x, coarse_y;
  assign coarse_x = COORD_W'(sat(SUM_W'(pose_x) + SUM_W'(off_x), COORD_W));
  assign coarse_y = COORD_W'(sat(SUM_W'(pose_y) + SUM_W'(off_y), COORD_W));

  // The trial pose: the coarse one, the registers' (H/K calls), or the accepted one plus the step.
  logic signed [COORD_W-1:0] next_x, next_y;
  logic signed [ANGLE_W-1:0] next_theta;
  assign next_x = COORD_W'(sat(SUM_W'(match_x) + SUM_W'(use_x), COORD_W));
  assign next_y = COORD_W'(sat(SUM_W'(match_y) + SUM_W'(use_y), COORD_W));
  assign next_theta = ANGLE_W'(sat(SUM_W'(match_theta) + SUM_W'(use_theta), ANGLE_W));
  always_ff @(posedge clk) begin
    if (start && !match) begin
      trial_x <= pose_x;
      trial_y <= pose_y;
    end else if (load_coarse) begin
      trial_x <= coarse_x;
      trial_y <= coarse_y;
    end else if (update_now) begin
      trial_x <= next_x;
      trial_y <= next_y;
    end
    if (state_q == IDLE) trial_theta <= pose_theta;  // an H/K call's angle at its start
    else if (state_q == SEARCH && search_done) trial_theta <= search_theta;
    else if (update_now) trial_theta <= next_theta;
  end

  always_ff @(posedge clk) radius_full <= radius2 > top_quarter;

  // The CORDIC's angle: the search's best in the clock the search ends, else the trial's (a
  // register; the choice registered too).
  logic in_search;
  always_ff @(posedge clk) begin
    if (rst) in_search <= 1'b0;
    else in_search <= state_d == SEARCH;
  end
  assign cordic_angle = in_search ? search_theta : trial_theta;

  // The step's halvings: the shift in the clock that finds it beyond the radius.
  always_ff @(posedge clk) begin
    if (state_q == AFTER_LENGTH && state_d == HALVING) begin
      step_x <= halve_c(use_x);
      step_y <= halve_c(use_y);
      step_theta <= halve_a(use_theta);
    end
  end

  // Gauss-Newton state and results.
  always_ff @(posedge clk) begin
    if (rst) begin
      first <= 1'b0;
      clipped <= 1'b0;
      stop_q <= 1'b0;
      from_saved <= 1'b0;
      hk_copy <= 1'b0;
      load_coarse <= 1'b0;
      left <= '0;
      radius2 <= NO_RADIUS;
      len2_q <= '0;
      quarter_q <= 1'b0;
    end else begin
      load_coarse <= state_q == SEARCH && search_done;
      from_saved <= state_q == AFTER_EVAL && state_d == NEXT;
      hk_copy <= state_q == HK && fine_done;
      if (start) begin
        first <= 1'b1;
        stop_q <= 1'b0;
        left <= iterations;
      end
      if (state_q == SEARCH && search_done) begin
        score <= search_score;
        best_q <= search_q;
        best_r <= search_r;
        best_a <= search_a;
        out_of_map <= search_score == '0;
        match_theta <= search_theta;
        radius2 <= top;
      end
      if (load_coarse) begin
        match_x <= coarse_x;
        match_y <= coarse_y;
      end
      if (hk_copy) accs <= fine_accs;
      if (state_q == EVAL && fine_done) evaluations <= evaluations + 1'b1;
      if (solver_start) begin
        left <= left - 1'b1;
        clipped <= 1'b0;
      end
      if (state_q == SOLVE && solver_valid && !solver_solved) singular <= 1'b1;
      if (finish_converged) converged <= 1'b1;
      if (state_q == AFTER_LENGTH) begin
        len2_q <= len2;
        quarter_q <= quarter_below;
        if (state_d == HALVING) clipped <= 1'b1;
      end
      // Accepting: the trial becomes the pose, its H/K the saved ones.
      if (accept_now || (state_q == AFTER_EVAL && state_d == NEXT && better)) begin
        accs <= fine_accs;
        match_x <= trial_x;
        match_y <= trial_y;
        match_theta <= trial_theta;
        if (!first) accepted <= accepted + 1'b1;
        first <= 1'b0;
      end
      // Step control's trust region in squared lengths: doubled (x 4, up to the cap) after an
      // accepted clipped step; after a rejection a quarter of the rejected step's, and below
      // the tolerance the match has converged.
      if (state_q == AFTER_EVAL && state_d == NEXT) begin
        if (better) begin
          if (clipped) radius2 <= radius_full ? top : radius2 << 2;
        end else begin
          radius2 <= len2_q >> 2;
          if (quarter_q) begin
            stop_q <= 1'b1;
            converged <= 1'b1;
          end
        end
      end
    end
    // Reset and a start write clear the results (last: a start write may follow done by one
    // clock, where the results are still being written).
    if (rst || clear) begin
      accs <= '0;
      score <= '0;
      best_q <= '0;
      best_r <= '0;
      best_a <= '0;
      match_x <= '0;
      match_y <= '0;
      match_theta <= '0;
      accepted <= '0;
      evaluations <= '0;
      out_of_map <= 1'b0;
      singular <= 1'b0;
      converged <= 1'b0;
    end
  end

  // The fine lanes start in the CORDIC's last clock of an evaluation.
  assign fine_start = cordic_finishing && (state_q == EVAL || state_q == HK);

  // done: a match's a clock after the clock that finishes it (the results are in by then; a
  // register between the decisions and the register file); an H/K call's with the lanes'.
  logic finished;
  always_ff @(posedge clk) begin
    if (rst) finished <= 1'b0;
    else finished <= finish;
  end
  assign done = finished || (state_q == HK && fine_done);
endmodule
`default_nettype wire
