`default_nettype none
// The whole-match search's choice, one candidate offered per clock: the highest score, ties to
// the smaller rank q^2 + r^2 + a^2, then to the smaller angle index a, then to the earlier offer
// (the host's rule, BestCandidate, over candidates taken in a, r, q order: the unit offers an
// angle's candidates in r, q order but its angles in the order 0, -1, +1, ..., so a is part of
// the key). The best starts as (score 0, rank 0, a = 0, q = r = 0, theta): the candidate
// (0, 0, 0) itself, which is what the rule picks when every score is 0 and loses to any
// candidate that scores. Score, rank and a are compared as one number.
module search_best #(
    parameter int SCORE_W = 18,
    parameter int RANK_W = 17,
    parameter int A_W = 9,
    parameter int QW = 6,
    parameter int ANGLE_W = 20
) (
    input  wire logic                     clk,
    input  wire logic                     rst,
    input  wire logic                     init,        // a call starts
    input  wire logic signed [ANGLE_W-1:0] init_theta, // theta_0 = the pose's angle
    input  wire logic                     offer,
    input  wire logic        [SCORE_W-1:0] score,
    input  wire logic        [ RANK_W-1:0] rank,
    input  wire logic signed [    A_W-1:0] a,
    input  wire logic signed [     QW-1:0] q,
    input  wire logic signed [     QW-1:0] r,
    input  wire logic signed [ANGLE_W-1:0] theta,
    output logic             [SCORE_W-1:0] best_score,
    output logic signed      [    A_W-1:0] best_a,
    output logic signed      [     QW-1:0] best_q,
    output logic signed      [     QW-1:0] best_r,
    output logic signed      [ANGLE_W-1:0] best_theta
);
  localparam int KW = SCORE_W + RANK_W + A_W;
  // Larger is better: the score, then the complements of the rank and of a in offset binary.
  logic [RANK_W-1:0] best_rank;
  logic [KW-1:0] key, best_key;
  assign key = {score, ~rank, ~{~a[A_W-1], a[A_W-2:0]}};
  assign best_key = {best_score, ~best_rank, ~{~best_a[A_W-1], best_a[A_W-2:0]}};
  logic better;
  assign better = key > best_key;

  always_ff @(posedge clk) begin
    if (rst) begin
      best_score <= '0;
      best_rank <= '0;
      best_a <= '0;
      best_q <= '0;
      best_r <= '0;
      best_theta <= '0;
    end else if (init) begin
      best_score <= '0;
      best_rank <= '0;
      best_a <= '0;
      best_q <= '0;
      best_r <= '0;
      best_theta <= init_theta;
    end else if (offer && better) begin
      best_score <= score;
      best_rank <= rank;
      best_a <= a;
      best_q <= q;
      best_r <= r;
      best_theta <= theta;
    end
  end
endmodule
`default_nettype wire
