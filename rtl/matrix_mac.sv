// Subtask 5, the matrix MAC unit (Figure 12e, eq. 10): H += j^T j, K += j^T f, and sum f^2 (the
// cost of the default profile's step control), in three register groups: the H diagonal, the H
// off-diagonal, and K with sum f^2. In coarse mode the same unit sums the cells of each candidate
// pose and keeps the best: the highest score, ties to the smaller q^2 + r^2, then the earlier
// (the host's rule, BestCandidate). A score call is one candidate with (q, r) = (0, 0).
// Every product rounds into the accumulator format and every sum saturates
// (accel::FixedPointDatapath::matrix_mac).
//
// INITIATION_INTERVAL = 1: ten multipliers; the operands wait three clocks, then products, rounded
// products, and the sums in the sixth clock, when mac_en is high. INITIATION_INTERVAL >= 6: three
// multipliers, one per group, serial over four clocks; each group rotates through its single
// adder, so that after a point its registers are back in place. Either way every product is
// registered before it is rounded (nlocsm_accel's REGISTERED_PRODUCTS changes nothing here).
// COARSE = 0 (the fine lanes, fine_lanes): no coarse mode; score and best offset read 0, and
// synthesis removes the logic behind them (the coarse-mode inputs are then unused).
module matrix_mac #(
    parameter int INITIATION_INTERVAL = 6,
    parameter int STAGE_CLOCKS = 6,  // register levels when pipelined: operands wait, 3 to the sums
    parameter int JAC_W = 25,
    parameter int JACOBIAN_FRAC = 8,
    parameter int RES_W = 11,
    parameter int RESIDUAL_FRAC = 8,
    parameter int ACC_W = 50,
    parameter int ACCUMULATOR_FRAC = 8,
    parameter int SCORE_W = 18,
    parameter int SEARCH_W = 5,
    parameter int PH_W = 3,
    parameter int COARSE = 1,
    localparam int QW = SEARCH_W + 1
) (
    input  logic                     clk,
    input  logic                     rst,
    input  logic [         PH_W-1:0] ph,
    input  logic                     clear,     // a start was written: all results to zero
    input  logic                     start,     // the call's first clock
    input  logic                     search,    // (fixed while busy)
    input  logic [     SEARCH_W-1:0] search_steps,
    input  logic                     candidate_end,  // with score_en: the candidate's last point
    input  logic                     mac_en,    // fine mode: this point counts
    input  logic                     score_en,  // coarse mode: this cell counts
    input  logic signed [  JAC_W-1:0] j1,
    input  logic signed [  JAC_W-1:0] j2,
    input  logic signed [  JAC_W-1:0] j3,
    input  logic signed [  RES_W-1:0] f,
    input  logic [               7:0] score_cell,
    output logic signed [  ACC_W-1:0] h11,
    output logic signed [  ACC_W-1:0] h22,
    output logic signed [  ACC_W-1:0] h33,
    output logic signed [  ACC_W-1:0] h12,
    output logic signed [  ACC_W-1:0] h13,
    output logic signed [  ACC_W-1:0] h23,
    output logic signed [  ACC_W-1:0] k1,
    output logic signed [  ACC_W-1:0] k2,
    output logic signed [  ACC_W-1:0] k3,
    output logic signed [  ACC_W-1:0] sum_f2,
    output logic [        SCORE_W-1:0] score,      // the best candidate's
    output logic signed [      QW-1:0] best_q,
    output logic signed [      QW-1:0] best_r
);
  localparam int JF_W = JAC_W + RES_W;
  // The results read 0 after reset and after every start.
  logic zero;
  assign zero = rst || clear;
  // Pipelined: the operands wait, then the products, the rounded products and the sums.
  localparam int WAIT = STAGE_CLOCKS - 3;
  generate
    if (INITIATION_INTERVAL == 1 && WAIT < 1) begin : g_bad_levels
      ERROR_matrix_mac_levels_must_fit_its_stage_clocks u_error ();
    end
  endgenerate

  logic score_step;  // a cell of a candidate is summed this clock
  logic [7:0] score_in;

  generate
    if (INITIATION_INTERVAL == 1) begin : g_parallel
      // Operands wait WAIT (three) clocks, the cell five (it comes straight from subtask 2).
      logic signed [JAC_W-1:0] j1_d, j2_d, j3_d;
      logic signed [RES_W-1:0] f_d;
      logic [7:0] cell_d;
      delay_line #(.WIDTH(3 * JAC_W + RES_W), .DEPTH(WAIT)) u_operands (
          .clk, .in({j1, j2, j3, f}), .out({j1_d, j2_d, j3_d, f_d}));
      delay_line #(.WIDTH(8), .DEPTH(COARSE != 0 ? STAGE_CLOCKS - 1 : 0)) u_cell (
          .clk, .in(score_cell), .out(cell_d));
      // Ten products (H diagonal, H off-diagonal, K, f^2), rounded a clock later, summed in
      // the clock after.
      logic signed [10*ACC_W-1:0] rounded, rounded_q, sums, sums_next;
      fx_mul #(.AW(JAC_W), .AF(JACOBIAN_FRAC), .BW(JAC_W), .BF(JACOBIAN_FRAC), .OW(ACC_W),
               .OF(ACCUMULATOR_FRAC), .REGISTERED(1'b1))
          u_p11 (.clk, .a(j1_d), .b(j1_d), .out(rounded[0*ACC_W+:ACC_W])),
          u_p22 (.clk, .a(j2_d), .b(j2_d), .out(rounded[1*ACC_W+:ACC_W])),
          u_p33 (.clk, .a(j3_d), .b(j3_d), .out(rounded[2*ACC_W+:ACC_W])),
          u_p12 (.clk, .a(j1_d), .b(j2_d), .out(rounded[3*ACC_W+:ACC_W])),
          u_p13 (.clk, .a(j1_d), .b(j3_d), .out(rounded[4*ACC_W+:ACC_W])),
          u_p23 (.clk, .a(j2_d), .b(j3_d), .out(rounded[5*ACC_W+:ACC_W]));
      fx_mul #(.AW(JAC_W), .AF(JACOBIAN_FRAC), .BW(RES_W), .BF(RESIDUAL_FRAC), .OW(ACC_W),
               .OF(ACCUMULATOR_FRAC), .REGISTERED(1'b1))
          u_p1f (.clk, .a(j1_d), .b(f_d), .out(rounded[6*ACC_W+:ACC_W])),
          u_p2f (.clk, .a(j2_d), .b(f_d), .out(rounded[7*ACC_W+:ACC_W])),
          u_p3f (.clk, .a(j3_d), .b(f_d), .out(rounded[8*ACC_W+:ACC_W]));
      fx_mul #(.AW(RES_W), .AF(RESIDUAL_FRAC), .BW(RES_W), .BF(RESIDUAL_FRAC), .OW(ACC_W),
               .OF(ACCUMULATOR_FRAC), .REGISTERED(1'b1))
          u_pff (.clk, .a(f_d), .b(f_d), .out(rounded[9*ACC_W+:ACC_W]));
      for (genvar q = 0; q < 10; q++) begin : g_sum
        fx_add_sat #(.W(ACC_W)) u_add (
            .a(sums[q*ACC_W+:ACC_W]), .b(rounded_q[q*ACC_W+:ACC_W]), .out(sums_next[q*ACC_W+:ACC_W]));
      end
      always_ff @(posedge clk) rounded_q <= rounded;
      always_ff @(posedge clk) begin
        if (zero) sums <= '0;
        else if (mac_en) sums <= sums_next;
      end
      assign {sum_f2, k3, k2, k1, h23, h13, h12, h33, h22, h11} = sums;
      assign score_step = score_en;
      assign score_in = cell_d;
      logic unused;
      assign unused = ^ph;  // no clock phases in the pipelined datapath
    end else begin : g_shared
      // Clock 0: j1j1, j1j2, j1f | 1: j2j2, j1j3, j2f | 2: j3j3, j2j3, j3f | 3: -, -, ff. Each
      // group adds the product of the clock before to its first register and rotates.
      logic signed [JAC_W-1:0] diag_a, off_a, off_b, kf_a;
      always_comb begin
        case (ph)
          PH_W'(0): {diag_a, off_a, off_b, kf_a} = {j1, j1, j2, j1};
          PH_W'(1): {diag_a, off_a, off_b, kf_a} = {j2, j1, j3, j2};
          PH_W'(2): {diag_a, off_a, off_b, kf_a} = {j3, j2, j3, j3};
          default: {diag_a, off_a, off_b, kf_a} = {j3, j2, j3, {{(JAC_W - RES_W) {f[RES_W-1]}}, f}};
        endcase
      end
      // The K group's product is rounded two ways (j.f or f.f), so it is written out here.
      logic signed [JF_W-1:0] p_kf;
      logic f_squared;  // p_kf holds f.f, with the residual's fractional bits twice
      logic signed [ACC_W-1:0] r_diag, r_off, r_jf, r_ff, diag_next, off_next, kf_next;
      fx_mul #(.AW(JAC_W), .AF(JACOBIAN_FRAC), .BW(JAC_W), .BF(JACOBIAN_FRAC), .OW(ACC_W),
               .OF(ACCUMULATOR_FRAC), .REGISTERED(1'b1))
          u_pd (.clk, .a(diag_a), .b(diag_a), .out(r_diag)),
          u_po (.clk, .a(off_a), .b(off_b), .out(r_off));
      fx_rescale #(.IW(JF_W), .IF(JACOBIAN_FRAC + RESIDUAL_FRAC), .OW(ACC_W), .OF(ACCUMULATOR_FRAC))
          u_rjf (.in(p_kf), .out(r_jf));
      fx_rescale #(.IW(JF_W), .IF(2 * RESIDUAL_FRAC), .OW(ACC_W), .OF(ACCUMULATOR_FRAC))
          u_rff (.in(p_kf), .out(r_ff));
      fx_add_sat #(.W(ACC_W)) u_diag (.a(h11), .b(r_diag), .out(diag_next));
      fx_add_sat #(.W(ACC_W)) u_off (.a(h12), .b(r_off), .out(off_next));
      fx_add_sat #(.W(ACC_W)) u_kf (.a(k1), .b(f_squared ? r_ff : r_jf), .out(kf_next));
      always_ff @(posedge clk) begin
        p_kf <= kf_a * f;
        f_squared <= ph == PH_W'(3);
      end
      logic three_group, four_group;
      assign three_group = mac_en && ph >= PH_W'(1) && ph <= PH_W'(3);
      assign four_group = mac_en && ph >= PH_W'(1) && ph <= PH_W'(4);
      always_ff @(posedge clk) begin
        if (zero) begin
          {h11, h22, h33, h12, h13, h23, k1, k2, k3, sum_f2} <= '0;
        end else begin
          if (three_group) begin
            {h11, h22, h33} <= {h22, h33, diag_next};
            {h12, h13, h23} <= {h13, h23, off_next};
          end
          if (four_group) {k1, k2, k3, sum_f2} <= {k2, k3, sum_f2, kf_next};
        end
      end
      assign score_step = score_en && ph == PH_W'(0);
      assign score_in = score_cell;
    end
  endgenerate

  // Coarse mode: the sum of the current candidate, its offset (q, r), and the best so far. The
  // best starts as (0, (0, 0)): equivalent to taking the first candidate, since a candidate only
  // wins with a higher score or, at equal score, a smaller q^2 + r^2.
  // n^2 for the first candidate's rank: each bit of the square an OR over the values whose square
  // sets it, a balanced tree (a loop overwriting the result in turn is a chain of 2^SEARCH_W
  // multiplexers). Only of the step count, which is never negative: Yosys 0.23 / ABC maps
  // v == -QW'(k) as false for every negative v, which squared negative offsets to 0 when the
  // offsets themselves were squared here.
  function automatic logic [2*SEARCH_W-1:0] square(input logic [SEARCH_W-1:0] v);
    logic [(1 << SEARCH_W)-1:0] is_k, sets_bit;
    for (int k = 0; k < (1 << SEARCH_W); k++) is_k[k] = v == SEARCH_W'(k);
    for (int j = 0; j < 2 * SEARCH_W; j++) begin
      for (int k = 0; k < (1 << SEARCH_W); k++) sets_bit[k] = 1'((k * k) >> j);
      square[j] = |(is_k & sets_bit);
    end
  endfunction
  // The candidate counters step as the control's do (from -n at the start, at each candidate's
  // last point); carrying the offsets in every point's tag instead would cost 12 bits per tag.
  logic [SCORE_W-1:0] candidate_sum, sum_next, best_score;
  logic signed [QW-1:0] best_q_r, best_r_r;
  logic signed [QW-1:0] q, r, n, q_next, r_next;
  // q^2 + r^2 of the current candidate, registered when the candidate starts, so that the
  // squares stay off the comparison's path. Kept by differences rather than squared from the
  // offsets (a negation, a square and an adder behind the counters' step, 6 LUT levels): the
  // first candidate (-n, -n) has 2 n^2; the next in a row (q + 1, r) has rank + 2q + 1; the
  // first of the next row (-n, r + 1), after q = n, has n^2 + (r + 1)^2 = rank + 2r + 1.
  localparam int RW = 2 * SEARCH_W + 2;
  logic [RW-1:0] rank, best_rank, rank_first, rank_next;
  logic signed [QW-1:0] stepped;  // the offset that steps: q in a row, r at its end
  logic row_end, better;
  assign n = search ? $signed({1'b0, search_steps}) : '0;
  assign sum_next = candidate_sum + SCORE_W'(score_in);
  assign better = sum_next > best_score || (sum_next == best_score && rank < best_rank);
  assign row_end = q == n;
  assign q_next = start || row_end ? -n : q + 1'b1;
  assign r_next = start ? -n : row_end ? r + 1'b1 : r;
  assign rank_first = search ? {1'b0, square(search_steps), 1'b0} : '0;
  assign stepped = row_end ? r : q;
  assign rank_next = start ? rank_first : rank + {{(RW - QW - 1) {stepped[QW-1]}}, stepped, 1'b1};
  always_ff @(posedge clk) begin
    if (zero) begin
      best_score <= '0;
      best_q_r <= '0;
      best_r_r <= '0;
      best_rank <= '0;
    end else if (score_step && candidate_end && better) begin
      best_score <= sum_next;
      best_q_r <= q;
      best_r_r <= r;
      best_rank <= rank;
    end
  end
  always_ff @(posedge clk) begin
    if (start || (score_step && candidate_end)) begin
      candidate_sum <= '0;
      q <= q_next;
      r <= r_next;
      rank <= rank_next;
    end else if (score_step) begin
      candidate_sum <= sum_next;
    end
  end
  generate
    if (COARSE != 0) begin : g_coarse
      assign score = best_score;
      assign best_q = best_q_r;
      assign best_r = best_r_r;
    end else begin : g_fine_only
      assign score = '0;
      assign best_q = '0;
      assign best_r = '0;
      logic unused_coarse;
      assign unused_coarse = ^{best_score, best_q_r, best_r_r};  // removed by synthesis
    end
  endgenerate
endmodule
