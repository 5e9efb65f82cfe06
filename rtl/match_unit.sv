`default_nettype none
// The whole-match unit (configuration "wide", accel::MatchUnit): the search over the window on
// the pooled map (match_search), Gauss-Newton on the full map in FINE_LANES lanes (fine_lanes,
// with its own CORDIC and a copy of the scan banked by point index), the fixed-point solve
// (match_solver) and the sequencing, step control and results (match_sequencer). The stream
// sink writes both maps and the scan into it while idle; the register file starts it.
module match_unit #(
    parameter int SINCOS_BITS = 15,
    parameter int CORDIC_ITERATIONS = 14,
    parameter int ANGLE_FRAC = 17,
    parameter int COORD_INT = 15,
    parameter int COORD_FRAC = 8,
    parameter int VALUE_INT = 2,
    parameter int WEIGHT_FRAC = 8,
    parameter int VALUE_FRAC = 8,
    parameter int GRADIENT_FRAC = 8,
    parameter int RESIDUAL_FRAC = 8,
    parameter int JACOBIAN_INT = 16,
    parameter int JACOBIAN_FRAC = 8,
    parameter int ACCUMULATOR_INT = 41,
    parameter int ACCUMULATOR_FRAC = 8,
    parameter int MAP_BYTES = 262144,
    parameter int SCAN_POINTS = 512,
    parameter int SEARCH_LANES = 8,
    parameter int SEARCH_BANKS = 8,
    parameter int FINE_LANES = 2,
    parameter int POOL_BYTES = 65536,
    parameter int SOLVE_ENTRY_W = 18,
    parameter int SOLVE_RHS_W = 25,
    parameter int SEARCH_W = 5,
    localparam int COORD_W = 1 + COORD_INT + COORD_FRAC,
    localparam int VALUE_W = 1 + VALUE_INT + VALUE_FRAC,
    localparam int ACC_W = 1 + ACCUMULATOR_INT + ACCUMULATOR_FRAC,
    localparam int ANGLE_W = ANGLE_FRAC + 3,
    localparam int MAP_AW = $clog2(MAP_BYTES),
    localparam int POOL_AW = $clog2(POOL_BYTES),
    localparam int PW = $clog2(SCAN_POINTS + 1),
    localparam int PA = $clog2(SCAN_POINTS),
    localparam int SCORE_W = 8 + PW,
    localparam int QW = SEARCH_W + 1,
    localparam int A_W = 9,
    localparam int COUNT_W = 16
) (
    input  wire logic                      clk,
    input  wire logic                      rst,
    // memories' write ports (stream_sink; while idle)
    input  wire logic                      map_wr_en,
    input  wire logic [        MAP_AW-3:0] map_wr_word,
    input  wire logic [              31:0] map_wr_data,
    input  wire logic [               3:0] map_wr_keep,
    input  wire logic                      pool_wr_en,
    input  wire logic [       POOL_AW-3:0] pool_wr_word,
    input  wire logic                      point_wr_en,
    input  wire logic [            PA-1:0] point_wr_addr,
    input  wire logic [     2*COORD_W-1:0] point_wr_data,
    // the call (register_file, match_registers)
    input  wire logic                      start,
    input  wire logic                      clear,
    input  wire logic                      match,
    input  wire logic [            PW-1:0] points,
    input  wire logic [              31:0] map_row_len,
    input  wire logic [              31:0] map_rows,
    input  wire logic signed [COORD_W-1:0] pose_x,
    input  wire logic signed [COORD_W-1:0] pose_y,
    input  wire logic signed [ANGLE_W-1:0] pose_theta,
    input  wire logic signed [VALUE_W-1:0] target,
    input  wire logic [      SEARCH_W-1:0] search_steps,
    input  wire logic [               7:0] angle_steps,
    input  wire logic signed [ANGLE_W-1:0] angle_step,
    input  wire logic [               2:0] pool_shift,
    input  wire logic signed [       15:0] pool_x,
    input  wire logic signed [       15:0] pool_y,
    input  wire logic [              31:0] pool_row_len,
    input  wire logic [              31:0] pool_rows,
    input  wire logic [       COUNT_W-1:0] iterations,
    input  wire logic                      step_control,
    input  wire logic                      search_only,
    input  wire logic signed [COORD_W-1:0] tolerance,
    input  wire logic signed [COORD_W-1:0] max_step,
    input  wire logic signed [COORD_W-1:0] length_scale,
    output logic                           done,
    // results
    output logic            [10*ACC_W-1:0] accs,  // h11, h22, h33, h12, h13, h23, k1-3, sum f^2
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
  localparam int LANE_POINTS = (SCAN_POINTS + FINE_LANES - 1) / FINE_LANES;
  localparam int LA = LANE_POINTS > 1 ? $clog2(LANE_POINTS) : 1;

  // The search.
  logic search_start, search_done, search_busy;
  logic [SCORE_W-1:0] search_score;
  logic signed [A_W-1:0] search_a;
  logic signed [QW-1:0] search_q, search_r;
  logic signed [ANGLE_W-1:0] search_theta;
  match_search #(
      .SINCOS_BITS(SINCOS_BITS), .CORDIC_ITERATIONS(CORDIC_ITERATIONS), .ANGLE_FRAC(ANGLE_FRAC),
      .COORD_INT(COORD_INT), .COORD_FRAC(COORD_FRAC), .SCAN_POINTS(SCAN_POINTS),
      .SEARCH_LANES(SEARCH_LANES), .SEARCH_BANKS(SEARCH_BANKS), .POOL_BYTES(POOL_BYTES),
      .SEARCH_W(SEARCH_W)
  ) u_search (
      .clk, .rst, .pool_wr_en, .pool_wr_word, .pool_wr_data(map_wr_data),
      .pool_wr_keep(map_wr_keep), .point_wr_en, .point_wr_addr, .point_wr_data,
      .start(search_start), .points, .pose_x, .pose_y, .pose_theta, .search_steps, .angle_steps,
      .angle_step, .pool_shift, .pool_x, .pool_y, .pool_row_len, .pool_rows, .busy(search_busy),
      .done(search_done), .score(search_score), .best_a(search_a), .best_q(search_q),
      .best_r(search_r), .best_theta(search_theta));

  // The evaluations' sin and cos.
  logic cordic_start, cordic_finishing;
  logic signed [ANGLE_W-1:0] cordic_angle;
  logic signed [SINCOS_BITS-1:0] sin_theta, cos_theta;
  cordic #(.SINCOS_BITS(SINCOS_BITS), .ITERATIONS(CORDIC_ITERATIONS), .ANGLE_FRAC(ANGLE_FRAC))
      u_cordic (.clk, .rst, .start(cordic_start), .angle(cordic_angle), .sin_out(sin_theta),
                .cos_out(cos_theta), .finishing(cordic_finishing));

  // The fine lanes and their copy of the scan (point i in bank i mod FINE_LANES), read a clock
  // after the address as fine_lanes expects.
  logic pt_rd_en;
  logic [LA-1:0] pt_rd_addr;
  logic [FINE_LANES*2*COORD_W-1:0] pt_rd_points, pt_rd_data;
  point_banks #(.LANES(FINE_LANES), .SCAN_POINTS(SCAN_POINTS), .COORD_W(COORD_W), .PA(PA))
      u_fine_points (.clk, .wr_en(point_wr_en), .wr_addr(point_wr_addr), .wr_point(point_wr_data),
                     .rd_index(pt_rd_addr), .rd_points(pt_rd_points));
  always_ff @(posedge clk) if (pt_rd_en) pt_rd_data <= pt_rd_points;

  logic fine_start, fine_done, fine_busy;
  logic signed [COORD_W-1:0] fine_x, fine_y;
  logic [10*ACC_W-1:0] fine_accs;
  fine_lanes #(
      .SINCOS_BITS(SINCOS_BITS), .COORD_INT(COORD_INT), .COORD_FRAC(COORD_FRAC),
      .VALUE_INT(VALUE_INT), .WEIGHT_FRAC(WEIGHT_FRAC), .VALUE_FRAC(VALUE_FRAC),
      .GRADIENT_FRAC(GRADIENT_FRAC), .RESIDUAL_FRAC(RESIDUAL_FRAC), .JACOBIAN_INT(JACOBIAN_INT),
      .JACOBIAN_FRAC(JACOBIAN_FRAC), .ACCUMULATOR_INT(ACCUMULATOR_INT),
      .ACCUMULATOR_FRAC(ACCUMULATOR_FRAC), .MAP_BYTES(MAP_BYTES), .SCAN_POINTS(SCAN_POINTS),
      .FINE_LANES(FINE_LANES), .REGISTERED_PRODUCTS(1)
  ) u_fine (
      .clk, .rst, .row_len(map_row_len), .rows(map_rows), .wr_en(map_wr_en),
      .wr_word(map_wr_word), .wr_data(map_wr_data), .wr_keep(map_wr_keep), .start(fine_start),
      .points, .pose_x(fine_x), .pose_y(fine_y), .sin_theta, .cos_theta, .target, .pt_rd_en,
      .pt_rd_addr, .pt_rd_data, .busy(fine_busy), .done(fine_done),
      .h11(fine_accs[0*ACC_W+:ACC_W]), .h22(fine_accs[1*ACC_W+:ACC_W]),
      .h33(fine_accs[2*ACC_W+:ACC_W]), .h12(fine_accs[3*ACC_W+:ACC_W]),
      .h13(fine_accs[4*ACC_W+:ACC_W]), .h23(fine_accs[5*ACC_W+:ACC_W]),
      .k1(fine_accs[6*ACC_W+:ACC_W]), .k2(fine_accs[7*ACC_W+:ACC_W]),
      .k3(fine_accs[8*ACC_W+:ACC_W]), .sum_f2(fine_accs[9*ACC_W+:ACC_W]));

  // The solve.
  logic solver_start, solver_busy, solver_valid, solver_solved, solver_diagonal, solver_saturated;
  logic [6*ACC_W-1:0] solver_h;
  logic [3*ACC_W-1:0] solver_k;
  logic signed [COORD_W-1:0] solver_dx, solver_dy;
  logic signed [ANGLE_W-1:0] solver_dtheta;
  match_solver #(
      .ACC_W(ACC_W), .ENTRY_W(SOLVE_ENTRY_W), .RHS_W(SOLVE_RHS_W), .COORD_W(COORD_W),
      .COORD_FRAC(COORD_FRAC), .ANGLE_W(ANGLE_W), .ANGLE_FRAC(ANGLE_FRAC)
  ) u_solver (
      .clk, .rst, .start(solver_start), .h(solver_h), .k(solver_k), .busy(solver_busy),
      .valid(solver_valid), .solved(solver_solved), .diagonal(solver_diagonal),
      .saturated(solver_saturated), .dx(solver_dx), .dy(solver_dy), .dtheta(solver_dtheta));

  match_sequencer #(
      .COORD_W(COORD_W), .COORD_FRAC(COORD_FRAC), .ANGLE_W(ANGLE_W), .ANGLE_FRAC(ANGLE_FRAC),
      .ACC_W(ACC_W), .SCORE_W(SCORE_W), .QW(QW), .A_W(A_W), .COUNT_W(COUNT_W)
  ) u_sequencer (
      .clk, .rst, .start, .clear, .match, .pose_x, .pose_y, .pose_theta, .pool_shift, .iterations,
      .step_control, .search_only, .tolerance, .max_step, .length_scale, .search_start,
      .search_done, .search_score, .search_q, .search_r, .search_a, .search_theta, .cordic_start,
      .cordic_angle, .cordic_finishing, .fine_start, .fine_x, .fine_y, .fine_done, .fine_accs,
      .solver_start, .solver_h, .solver_k, .solver_valid, .solver_solved, .solver_dx, .solver_dy,
      .solver_dtheta, .done, .accs, .score, .best_q, .best_r, .best_a, .match_x, .match_y,
      .match_theta, .accepted, .evaluations, .out_of_map, .singular, .converged);

  // Status outputs of the parts that the sequencer's phases make redundant.
  logic unused;
  assign unused = ^{search_busy, fine_busy, solver_busy, solver_diagonal, solver_saturated};
endmodule
`default_nettype wire
