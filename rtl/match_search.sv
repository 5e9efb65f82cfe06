`default_nettype none
// The search phase of the whole-match unit (accel::MatchUnit::run's first loop, clock for clock
// accel::search_phase_cycles): every angle a = -na .. na, theta_a = saturate(theta + a
// angle_step); for every point its pooled cell x0 = ((S_x >> COORD_FRAC) >> POOL_SHIFT) +
// POOL_X, y0 likewise, with S from the coordinate unit at the pose (x + half, y + half); every
// candidate (q, r), q, r in -n .. n, adds the pooled cell (x0 + q, y0 + r) (0 outside the pooled
// map) to its score; the best over all candidates by the host's rule (BestCandidate).
//
// Structure (docs/accelerator.md, "The whole-match search in RTL"): SEARCH_LANES lanes, lane l
// taking points l, l + L, ... (point_banks), a new point every W = 2n + 1 clocks and one row r of
// candidates per clock, its W neighbouring pooled cells read in one clock from its port of a
// pooled-map replica banked by cell address mod SEARCH_BANKS (pooled_memory, search_lane); the
// lanes' sum of each candidate of the row (row_sum) into one of two sets of accumulators
// (candidate_scores), the sets alternating between angles; an angle's candidates compared one
// per clock while the next angle accumulates (search_best). The CORDIC of the next angle runs
// while an angle's points stream. Angles are taken in the order 0, -1, +1, -2, ...
// (angle_sequence): the first one's angle is the pose's, known at the start without a multiply.
//
// Clocks (clock 0 = the start pulse; C = CORDIC_ITERATIONS + 2; S = ceil(N / L) W slots of an
// angle; period P = max(S, C, W^2); angle i = 0 .. A - 1, A = 2 na + 1):
//   iP            the CORDIC of angle i starts (angle 0: with the start pulse)
//   C + iP + t    slot t (t < S): the lanes' coordinate units take point t / W, row t mod W
//   ... + 4 .. 9  pooled cell and row product, bank addresses, block RAM, alignment and pairs,
//                 the lanes' sum; + 10: the scores hold the slot
//   X_i + k       X_i = C + iP + S + 9: candidate k (k < W^2, r then q) read, compared at + 1
//   T             done, the results out: X_{A-1} + W^2 + 1 = C + (A - 1) P + S + 9 + W^2 + 1
// The CORDIC of angle i + 1 starts in clock (i + 1) P, so that its result arrives for the first
// slot of angle i + 1 (clock C + (i + 1) P) and not before the last slot of angle i.
//
// Inputs other than start and the memory write ports are fixed from the start to done, and
// meet the start checks of the register file: n <= N_MAX = (SEARCH_BANKS - 1) / 2, points <=
// SCAN_POINTS and stored, POOL_ROW_LEN x POOL_ROWS <= POOL_BYTES cells stored; the memories are
// written only while idle. A start while busy is ignored.
module match_search #(
    // datapath formats (accel::DatapathConfig; the names of nlocsm_accel)
    parameter int SINCOS_BITS = 15,
    parameter int CORDIC_ITERATIONS = 14,
    parameter int ANGLE_FRAC = 17,
    parameter int COORD_INT = 15,
    parameter int COORD_FRAC = 8,
    // memories and lanes (accel::MatchUnitConfig)
    parameter int SCAN_POINTS = 512,
    parameter int SEARCH_LANES = 8,
    parameter int SEARCH_BANKS = 8,
    parameter int POOL_BYTES = 65536,
    // register fields
    parameter int SEARCH_W = 5,       // SEARCH_STEPS
    parameter int ANGLE_STEPS_W = 8,  // ANGLE_STEPS: na <= 255
    parameter int POOL_SHIFT_W = 3,   // POOL_SHIFT: 0 .. 7
    parameter int POOL_OFFSET_W = 16, // POOL_X, POOL_Y (signed)
    localparam int COORD_W = 1 + COORD_INT + COORD_FRAC,
    localparam int ANGLE_W = ANGLE_FRAC + 3,
    localparam int PW = $clog2(SCAN_POINTS + 1),
    localparam int PA = $clog2(SCAN_POINTS),
    localparam int SCORE_W = 8 + PW,
    localparam int PAW = $clog2(POOL_BYTES),
    localparam int QW = SEARCH_W + 1,
    localparam int A_W = ANGLE_STEPS_W + 1
) (
    input  wire logic                      clk,
    input  wire logic                      rst,
    // pooled map memory writes (the stream sink's map port, TDEST 2; while idle)
    input  wire logic                      pool_wr_en,
    input  wire logic [           PAW-3:0] pool_wr_word,
    input  wire logic [              31:0] pool_wr_data,
    input  wire logic [               3:0] pool_wr_keep,
    // scan memory writes (the stream sink's point port; while idle)
    input  wire logic                      point_wr_en,
    input  wire logic [            PA-1:0] point_wr_addr,
    input  wire logic [     2*COORD_W-1:0] point_wr_data,  // {x, y}
    // the call
    input  wire logic                      start,
    input  wire logic [            PW-1:0] points,
    input  wire logic signed [  COORD_W-1:0] pose_x,     // fine-mode pose, coordinate format
    input  wire logic signed [  COORD_W-1:0] pose_y,
    input  wire logic signed [  ANGLE_W-1:0] pose_theta, // angle format
    input  wire logic [      SEARCH_W-1:0] search_steps,
    input  wire logic [ ANGLE_STEPS_W-1:0] angle_steps,
    input  wire logic signed [  ANGLE_W-1:0] angle_step,
    input  wire logic [  POOL_SHIFT_W-1:0] pool_shift,
    input  wire logic signed [POOL_OFFSET_W-1:0] pool_x,
    input  wire logic signed [POOL_OFFSET_W-1:0] pool_y,
    input  wire logic [              31:0] pool_row_len,
    input  wire logic [              31:0] pool_rows,
    output logic                           busy,
    output logic                           done,        // one clock, with the results
    output logic [           SCORE_W-1:0]  score,       // the best candidate's sum of pooled cells
    output logic signed [        A_W-1:0]  best_a,
    output logic signed [         QW-1:0]  best_q,
    output logic signed [         QW-1:0]  best_r,
    output logic signed [    ANGLE_W-1:0]  best_theta   // theta of the best candidate's angle
);
  localparam int L = SEARCH_LANES;
  localparam int B = SEARCH_BANKS;
  localparam int C = CORDIC_ITERATIONS + 2;
  localparam int N_MAX = (B - 1) / 2;
  localparam int POS = 2 * N_MAX + 1;  // positions of a row: q = p - N_MAX
  localparam int RW = POS > 1 ? $clog2(POS) : 1;
  localparam int LB = $clog2(B);
  localparam int BI = PAW - LB;
  localparam int XW = COORD_W - COORD_FRAC;
  localparam int OW = (XW > POOL_OFFSET_W ? XW : POOL_OFFSET_W) + 2;
  localparam int YB = XW + 2;
  localparam int OW2 = OW + 2;
  localparam int DEPTH = (SCAN_POINTS + L - 1) / L;
  localparam int JW = DEPTH > 1 ? $clog2(DEPTH) : 1;
  localparam int LW = L > 1 ? $clog2(L) : 1;
  localparam int SUM_W = 8 + $clog2(L);
  localparam int A_MAX = (1 << ANGLE_STEPS_W) - 1;
  localparam int RANK_W = $clog2(2 * N_MAX * N_MAX + A_MAX * A_MAX + 1);
  localparam int MAX_PERIOD = DEPTH * POS > POS * POS ? DEPTH * POS : POS * POS;
  localparam int CW = $clog2(MAX_PERIOD + 2 * C + 2);
  localparam int LEAD_W = $clog2(C + 1);
  localparam int BW = PW + LW + 1;  // j L + l

  generate
    if (L < 1 || L > 64) begin : g_bad_lanes
      ERROR_search_lanes_must_be_in_1_to_64 u_error ();
    end
    if (B < 1 || B > 64 || (B & (B - 1)) != 0) begin : g_bad_banks
      ERROR_search_banks_must_be_a_power_of_two_in_1_to_64 u_error ();
    end
    if (POOL_BYTES % 4 != 0 || POOL_BYTES < 16 || POOL_BYTES < 2 * B) begin : g_bad_pool
      ERROR_pool_bytes_must_be_a_multiple_of_4_at_least_16_and_2_banks u_error ();
    end
    if (N_MAX >= (1 << SEARCH_W) || CORDIC_ITERATIONS < 1 || SCAN_POINTS < 2 ||
        COORD_W > 31 || ANGLE_W > 32) begin : g_bad_widths
      ERROR_unsupported_widths u_error ();
    end
  endgenerate

  // ---------------------------------------------------------------------------------------
  // The call's constants, registered at the start.
  logic accept;
  assign accept = start && !busy;
  logic read_valid, read_last;  // the comparison's read stage holds a candidate, the call's last
  logic [SEARCH_W-1:0] n;
  logic [QW-1:0] two_n;
  logic [CW-1:0] slots, w_squared;
  logic have_points;
  logic signed [COORD_W-1:0] centre_x, centre_y;
  logic signed [OW-1:0] x_offset, y_base;
  logic [PAW-1:0] x_offset_b;  // modulo 2^PAW, an address term
  logic [RW-1:0] pos_base;
  logic [OW:0] row_len_c, rows_c;
  logic [A_W-1:0] last_angle_index;

  // ceil(points / L): a shift when L is a power of two, a table otherwise.
  logic [PW-1:0] point_sets;
  generate
    if ((L & (L - 1)) == 0) begin : g_sets_shift
      logic [PW:0] rounded_up;
      assign rounded_up = {1'b0, points} + (PW + 1)'(L - 1);
      assign point_sets = PW'(rounded_up >> $clog2(L));
    end else begin : g_sets_table
      always_comb begin
        point_sets = '0;
        for (int v = 0; v <= SCAN_POINTS; v++) begin
          if (points == PW'(v)) point_sets = PW'((v + L - 1) / L);
        end
      end
    end
  endgenerate
  function automatic logic [CW-1:0] window_squared(input logic [SEARCH_W-1:0] steps);
    window_squared = '0;
    for (int k = 0; k <= N_MAX; k++) begin
      if (steps == SEARCH_W'(k)) window_squared = CW'((2 * k + 1) * (2 * k + 1));
    end
  endfunction
  function automatic logic [OW:0] clamp_size(input logic [31:0] v);  // min(v, 2^OW)
    clamp_size = v >= 32'(1 << OW) ? (OW + 1)'(1 << OW) : (OW + 1)'(v);
  endfunction
  logic [QW-1:0] window;  // W = 2n + 1
  assign window = {search_steps, 1'b1};
  logic signed [COORD_W-1:0] half, centre_x_next, centre_y_next;
  assign half = COORD_W'(1 << (COORD_FRAC - 1));
  fx_add_sat #(.W(COORD_W)) u_centre_x (.a(pose_x), .b(half), .out(centre_x_next));
  fx_add_sat #(.W(COORD_W)) u_centre_y (.a(pose_y), .b(half), .out(centre_y_next));

  always_ff @(posedge clk) begin
    if (accept) begin
      n <= search_steps;
      two_n <= {search_steps, 1'b0};
      slots <= CW'(point_sets * window);  // the product, registered
      w_squared <= window_squared(search_steps);
      have_points <= points != '0;
      centre_x <= centre_x_next;
      centre_y <= centre_y_next;
      x_offset <= OW'(pool_x) - OW'(N_MAX);
      x_offset_b <= PAW'(pool_x) - PAW'(N_MAX) + PAW'(B);
      y_base <= OW'(pool_y) - OW'(search_steps);
      pos_base <= RW'(N_MAX) - RW'(search_steps);
      row_len_c <= clamp_size(pool_row_len);
      rows_c <= clamp_size(pool_rows);
      last_angle_index <= {angle_steps, 1'b0};
    end
  end

  // ---------------------------------------------------------------------------------------
  // Periods: angle i's in clocks C + iP .. C + iP + P - 1, pc its clock (pc1 = pc + 1,
  // pcc = pc + C). P is not computed: a period ends when pc + 1 reaches S, C and W^2, and the
  // next angle's CORDIC starts when pc + C reaches S and W^2 (pc = P - C).
  logic [LEAD_W-1:0] lead;
  logic in_period, issued, first_advance;
  logic [CW-1:0] pc1, pcc;
  logic [A_W-1:0] angle_index;
  logic last_angle, period_end, next_period, cordic_go;
  assign last_angle = angle_index == last_angle_index;
  assign period_end = in_period && pc1 >= slots && pc1 >= CW'(C) && pc1 >= w_squared;
  assign next_period = lead == LEAD_W'(1) || (period_end && !last_angle);
  assign cordic_go = in_period && !issued && !last_angle && pcc >= slots && pcc >= w_squared;

  always_ff @(posedge clk) begin
    if (rst) begin
      busy <= 1'b0;
      lead <= '0;
      in_period <= 1'b0;
      issued <= 1'b0;
      first_advance <= 1'b0;
      angle_index <= '0;
    end else begin
      first_advance <= accept;
      if (accept) begin
        // The last angle's period may outlast the previous call (done comes with its last
        // candidate, which can be before the period's end).
        busy <= 1'b1;
        lead <= LEAD_W'(C - 1);
        in_period <= 1'b0;
        angle_index <= '0;
      end else begin
        if (read_valid && read_last) busy <= 1'b0;  // with done
        if (lead != '0) lead <= lead - 1'b1;
        if (next_period) begin
          in_period <= 1'b1;
          issued <= 1'b0;
          if (lead == '0) angle_index <= angle_index + 1'b1;
        end else if (period_end) begin
          in_period <= 1'b0;  // the last angle's period
        end else if (cordic_go) begin
          issued <= 1'b1;
        end
      end
    end
  end
  always_ff @(posedge clk) begin
    if (next_period) begin
      pc1 <= CW'(1);
      pcc <= CW'(C);
    end else begin
      pc1 <= pc1 + 1'b1;
      pcc <= pcc + 1'b1;
    end
  end

  // Slots: from the period's first clock while points remain; lanes in step: point set j
  // (points j L .. j L + L - 1), row r = -n + row_index.
  logic slots_left, slot, last_set, last_slot, last_slot_q;
  logic [JW-1:0] point_set;
  logic [QW-1:0] row_index;
  logic [BW-1:0] set_base;  // j L
  assign slot = in_period && slots_left;
  assign last_set = set_base + BW'(L) >= BW'(points);
  assign last_slot = slot && row_index == two_n && last_set;
  always_ff @(posedge clk) begin
    if (rst) begin
      slots_left <= 1'b0;
      last_slot_q <= 1'b0;
    end else begin
      last_slot_q <= last_slot;
      if (next_period) slots_left <= have_points;
      else if (last_slot) slots_left <= 1'b0;
    end
  end
  always_ff @(posedge clk) begin
    if (next_period) begin
      point_set <= '0;
      row_index <= '0;
      set_base <= '0;
    end else if (slot) begin
      if (row_index == two_n) begin
        row_index <= '0;
        point_set <= point_set + 1'b1;
        set_base <= set_base + BW'(L);
      end else begin
        row_index <= row_index + 1'b1;
      end
    end
  end

  // An angle's stream is done in clock C + iP + S (the clock after its last slot; with no
  // points, the period's first clock); its candidates are read from 9 clocks later, when the
  // last slot's row is in the scores.
  logic stream_done, compare_go;
  assign stream_done = last_slot_q || (in_period && pc1 == CW'(1) && !have_points);
  logic [8:0] done_pipe;
  always_ff @(posedge clk) begin
    if (rst) done_pipe <= '0;
    else done_pipe <= {done_pipe[7:0], stream_done};
  end
  assign compare_go = done_pipe[8];

  // ---------------------------------------------------------------------------------------
  // The angles: the CORDIC's (angle 0 with the start, from the pose's angle while idle, then
  // each at cordic_go from the sequence) and the comparison's.
  logic signed [A_W-1:0] cordic_a, compare_a;
  logic [2*ANGLE_STEPS_W:0] cordic_a2, compare_a2;
  logic signed [ANGLE_W-1:0] cordic_theta, cordic_theta_q, compare_theta, compare_theta_q;
  angle_sequence #(.ANGLE_W(ANGLE_W), .STEPS_W(ANGLE_STEPS_W)) u_cordic_angles (
      .clk, .init(accept), .advance(first_advance || cordic_go), .theta(pose_theta), .angle_step,
      .a(cordic_a), .a_squared(cordic_a2), .angle(cordic_theta), .angle_q(cordic_theta_q));
  logic compare_read, compare_last;
  angle_sequence #(.ANGLE_W(ANGLE_W), .STEPS_W(ANGLE_STEPS_W)) u_compare_angles (
      .clk, .init(accept), .advance(compare_read && compare_last), .theta(pose_theta), .angle_step,
      .a(compare_a), .a_squared(compare_a2), .angle(compare_theta), .angle_q(compare_theta_q));
  logic unused_angles;
  assign unused_angles = ^{cordic_a, cordic_a2, cordic_theta, compare_theta_q, compare_a2[2*ANGLE_STEPS_W]};  // m^2 < 2^16 for m <= 255

  logic signed [SINCOS_BITS-1:0] sin_theta, cos_theta;
  logic cordic_finishing;
  cordic #(.SINCOS_BITS(SINCOS_BITS), .ITERATIONS(CORDIC_ITERATIONS), .ANGLE_FRAC(ANGLE_FRAC)) u_cordic (
      .clk, .rst, .start(accept || cordic_go), .angle(busy ? cordic_theta_q : pose_theta),
      .sin_out(sin_theta), .cos_out(cos_theta), .finishing(cordic_finishing));
  logic unused_finishing;
  assign unused_finishing = cordic_finishing;

  // ---------------------------------------------------------------------------------------
  // The row's control through the lanes' stages: the row offset for stage 4, the scores' row,
  // set and first point for stage 9.
  logic signed [OW-1:0] y_offset_1;
  logic [PAW-1:0] y_offset_2, y_offset_4;  // modulo 2^PAW, an address term
  logic signed [YB-1:0] y_low_2, y_high_2, y_low_4, y_high_4;
  logic signed [OW+1:0] y_low_full, y_high_full;
  function automatic logic signed [YB-1:0] clamp_bound(input logic signed [OW+1:0] v);
    // to [-2^XW, 2^XW]: floor(S_y) >> POOL_SHIFT lies in [-2^(XW-1), 2^(XW-1))
    if (v < -(OW2'(1 << XW))) clamp_bound = -(YB'(1 << XW));
    else if (v > OW2'(1 << XW)) clamp_bound = YB'(1 << XW);
    else clamp_bound = YB'(v);
  endfunction
  assign y_low_full = -(OW2'(y_offset_1));
  assign y_high_full = $signed({1'b0, rows_c}) - OW2'(y_offset_1);
  always_ff @(posedge clk) begin
    y_offset_1 <= y_base + OW'(row_index);
    y_offset_2 <= PAW'(y_offset_1);
    y_low_2 <= clamp_bound(y_low_full);
    y_high_2 <= clamp_bound(y_high_full);
  end
  delay_line #(.WIDTH(PAW + 2 * YB), .DEPTH(2)) u_row_4 (
      .clk, .in({y_offset_2, y_low_2, y_high_2}), .out({y_offset_4, y_low_4, y_high_4}));

  logic [8:0] add_pipe;  // slot flags to stage 9
  always_ff @(posedge clk) begin
    if (rst) add_pipe <= '0;
    else add_pipe <= {add_pipe[7:0], slot};
  end
  logic set_9, first_9;
  logic [RW-1:0] pos_9;
  delay_line #(.WIDTH(RW + 2), .DEPTH(9)) u_row_9 (
      .clk, .in({pos_base + RW'(row_index), angle_index[0], point_set == '0}),
      .out({pos_9, set_9, first_9}));

  // ---------------------------------------------------------------------------------------
  // The lanes.
  logic [L*2*COORD_W-1:0] lane_points;
  point_banks #(.LANES(L), .SCAN_POINTS(SCAN_POINTS), .COORD_W(COORD_W), .PA(PA), .DEPTH(DEPTH),
                .JW(JW)) u_points (
      .clk, .wr_en(point_wr_en), .wr_addr(point_wr_addr), .wr_point(point_wr_data),
      .rd_index(point_set), .rd_points(lane_points));

  logic [L*B*BI-1:0] bank_index;
  logic [L*B*8-1:0] bank_cells;
  pooled_memory #(.LANES(L), .BANKS(B), .POOL_BYTES(POOL_BYTES), .PAW(PAW), .LB(LB), .BI(BI)) u_pooled (
      .clk, .wr_en(pool_wr_en), .wr_word(pool_wr_word), .wr_data(pool_wr_data),
      .wr_keep(pool_wr_keep), .rd_index(bank_index), .rd_cells(bank_cells));

  logic [L*POS*8-1:0] row_cells;
  for (genvar l = 0; l < L; l++) begin : g_lane
    logic valid;
    assign valid = slot && set_base + BW'(l) < BW'(points);
    search_lane #(
        .SINCOS_BITS(SINCOS_BITS), .COORD_W(COORD_W), .COORD_FRAC(COORD_FRAC),
        .POOL_SHIFT_W(POOL_SHIFT_W), .OW(OW), .YB(YB), .PAW(PAW), .BANKS(B), .POSITIONS(POS),
        .LB(LB), .BI(BI)
    ) u_lane (
        .clk, .valid, .sin_theta, .cos_theta, .pose_x(centre_x), .pose_y(centre_y),
        .px(lane_points[l*2*COORD_W+COORD_W+:COORD_W]), .py(lane_points[l*2*COORD_W+:COORD_W]),
        .pool_shift, .x_offset, .x_offset_b, .row_len(pool_row_len[PAW-1:0]), .row_len_c,
        .y_offset(y_offset_4), .y_low(y_low_4), .y_high(y_high_4),
        .bank_index(bank_index[l*B*BI+:B*BI]), .bank_cells(bank_cells[l*B*8+:B*8]),
        .row_cells(row_cells[l*POS*8+:POS*8]));
  end

  logic [POS*SUM_W-1:0] sums;
  row_sum #(.LANES(L), .POSITIONS(POS), .SUM_W(SUM_W)) u_sum (.clk, .cells(row_cells), .sums);

  // ---------------------------------------------------------------------------------------
  // The scores and the comparison: candidate k of an angle read in clock X_i + k, in r then q
  // order, offered in the next clock.
  logic compare_run, compare_set;
  logic signed [QW-1:0] cq, cr, n_signed;
  logic [RW-1:0] cq_pos, cr_pos;
  logic [A_W-1:0] compare_index;
  assign n_signed = $signed({1'b0, n});
  assign compare_read = compare_go || compare_run;
  assign compare_last = cq == n_signed && cr == n_signed;
  always_ff @(posedge clk) begin
    if (rst) begin
      compare_run <= 1'b0;
    end else if (compare_read) begin
      compare_run <= !compare_last;
    end
  end
  always_ff @(posedge clk) begin
    if (accept || (compare_read && compare_last)) begin
      cq <= -$signed({1'b0, accept ? search_steps : n});
      cr <= -$signed({1'b0, accept ? search_steps : n});
      cq_pos <= accept ? RW'(N_MAX) - RW'(search_steps) : pos_base;
      cr_pos <= accept ? RW'(N_MAX) - RW'(search_steps) : pos_base;
    end else if (compare_read) begin
      if (cq == n_signed) begin
        cq <= -n_signed;
        cq_pos <= pos_base;
        cr <= cr + 1'b1;
        cr_pos <= cr_pos + 1'b1;
      end else begin
        cq <= cq + 1'b1;
        cq_pos <= cq_pos + 1'b1;
      end
    end
    if (accept) begin
      compare_set <= 1'b0;
      compare_index <= '0;
    end else if (compare_read && compare_last) begin
      compare_set <= !compare_set;
      compare_index <= compare_index + 1'b1;
    end
  end

  logic [SCORE_W-1:0] read_score;
  candidate_scores #(.POSITIONS(POS), .SUM_W(SUM_W), .SCORE_W(SCORE_W), .RW(RW)) u_scores (
      .clk, .add(add_pipe[8]), .set(set_9), .row(pos_9), .first(first_9), .sums,
      .rd_set(compare_set), .rd_row(cr_pos), .rd_col(cq_pos), .rd_score(read_score));

  // q^2 + r^2 of a position pair: a table over the positions.
  function automatic logic [RANK_W-1:0] offset_squared(input logic [RW-1:0] p);
    offset_squared = '0;
    for (int k = 0; k < POS; k++) begin
      if (p == RW'(k)) offset_squared = RANK_W'((k - N_MAX) * (k - N_MAX));
    end
  endfunction
  logic [RANK_W-1:0] read_rank;
  logic signed [A_W-1:0] read_a;
  logic signed [QW-1:0] read_q, read_r;
  logic signed [ANGLE_W-1:0] read_theta;
  always_ff @(posedge clk) begin
    if (rst) begin
      read_valid <= 1'b0;
      read_last <= 1'b0;
      done <= 1'b0;
    end else begin
      read_valid <= compare_read;
      read_last <= compare_read && compare_last && compare_index == last_angle_index;
      done <= read_valid && read_last;
    end
  end
  always_ff @(posedge clk) begin
    read_rank <= offset_squared(cq_pos) + offset_squared(cr_pos) + RANK_W'(compare_a2);
    read_a <= compare_a;
    read_q <= cq;
    read_r <= cr;
    read_theta <= compare_theta;
  end

  search_best #(.SCORE_W(SCORE_W), .RANK_W(RANK_W), .A_W(A_W), .QW(QW), .ANGLE_W(ANGLE_W)) u_best (
      .clk, .rst, .init(accept), .init_theta(pose_theta), .offer(read_valid && have_points),
      .score(read_score), .rank(read_rank), .a(read_a), .q(read_q), .r(read_r),
      .theta(read_theta), .best_score(score), .best_a, .best_q, .best_r, .best_theta);
endmodule
`default_nettype wire
