`default_nettype none
// The candidates' scores of the whole-match search: two sets of POSITIONS x POSITIONS
// accumulators (row = r + N_MAX, column = q + N_MAX), so that an angle's candidates are compared
// from one set while the next angle accumulates in the other. A row of sums arrives per clock
// (stage 9) and adds into its row of the set; the first point of an angle (first) starts the
// row's scores from its sums instead, so no set needs clearing. Candidates outside the call's
// window (|q| or |r| above SEARCH_STEPS) are never read. The read for the comparison is
// registered.
module candidate_scores #(
    parameter int POSITIONS = 7,
    parameter int SUM_W = 11,
    parameter int SCORE_W = 18,
    parameter int RW = POSITIONS > 1 ? $clog2(POSITIONS) : 1
) (
    input  wire logic                       clk,
    // stage 9: a row of sums
    input  wire logic                       add,
    input  wire logic                       set,
    input  wire logic [             RW-1:0] row,
    input  wire logic                       first,
    input  wire logic [POSITIONS*SUM_W-1:0] sums,
    // the comparison's read: one candidate, out in the next clock
    input  wire logic                       rd_set,
    input  wire logic [             RW-1:0] rd_row,
    input  wire logic [             RW-1:0] rd_col,
    output logic      [        SCORE_W-1:0] rd_score
);
  localparam int ROWS = 2 * POSITIONS;  // (set, row) pairs
  logic [ROWS*POSITIONS*SCORE_W-1:0] score;
  logic [ROWS*SCORE_W-1:0] column;  // each row's candidate in column rd_col
  logic [ROWS-1:0] row_hit;

  for (genvar s = 0; s < 2; s++) begin : g_set
    for (genvar r = 0; r < POSITIONS; r++) begin : g_row
      localparam int SR = s * POSITIONS + r;
      logic row_add;
      assign row_add = add && set == 1'(s) && row == RW'(r);
      for (genvar c = 0; c < POSITIONS; c++) begin : g_candidate
        localparam int E = SR * POSITIONS + c;
        logic [SCORE_W-1:0] base;
        assign base = first ? '0 : score[E*SCORE_W+:SCORE_W];
        always_ff @(posedge clk) begin
          if (row_add) score[E*SCORE_W+:SCORE_W] <= base + SCORE_W'(sums[c*SUM_W+:SUM_W]);
        end
      end
      always_comb begin
        column[SR*SCORE_W+:SCORE_W] = '0;
        for (int c = 0; c < POSITIONS; c++) begin
          if (rd_col == RW'(c)) column[SR*SCORE_W+:SCORE_W] = score[(SR*POSITIONS+c)*SCORE_W+:SCORE_W];
        end
      end
      assign row_hit[SR] = rd_set == 1'(s) && rd_row == RW'(r);
    end
  end

  logic [SCORE_W-1:0] rd_next;
  always_comb begin
    rd_next = '0;
    for (int e = 0; e < ROWS; e++) rd_next = rd_next | (column[e*SCORE_W+:SCORE_W] & {SCORE_W{row_hit[e]}});
  end
  always_ff @(posedge clk) rd_score <= rd_next;
endmodule
`default_nettype wire
