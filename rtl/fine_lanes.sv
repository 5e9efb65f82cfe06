// The fine lanes of the whole-match unit (accel::MatchUnit::evaluate): H, K and sum f^2 at one
// pose, summed in FINE_LANES lanes of the pipelined datapath (subtasks 1-5, one point per clock
// each), joined by a tree of saturating adds. Lane l takes points l, l + P, l + 2P, ... (P =
// FINE_LANES) and accumulates them with saturation (matrix_mac); then at each tree level lane i
// takes lane i + stride (stride 1, 2, 4, ...; a lane without a partner passes), each level a
// register. All lanes read the full map from one map_memory_parity: two lanes per copy, P / 2
// copies (one for P = 1), written identically from the stream sink's beats while idle.
//
// A call: `start` for one clock (only while not busy) with `points` = N; the pose, sin/cos and
// the target are held from start to done, the map size registers and the memory too. Clocks,
// counted from start's clock (0) to done's: pipeline_cycles(timing, kHessian, ceil(N / P)) +
// ceil(log2 P), i.e. ceil(N / P) - 1 + FINE_LATENCY + ceil(log2 P) (FINE_LATENCY 26 with
// registered products: stage clocks 4, 6, 7, 3, 6; 23 without: 3, 6, 5, 3, 6), and ceil(log2 P)
// for N = 0 (done in start's clock when P = 1): accel::evaluation_cycles minus the CORDIC's
// clocks. Start plays the part of the CORDIC's last clock in the legacy pipeline (the first
// point is read in it). `done` is high for one clock; the edge that ends it writes the results,
// which the outputs hold from the next clock until the clock after the next start.
//
// The point memory is outside (banked by point index: point i in bank i mod P at word i / P):
// in clock t the lanes read word pt_rd_addr of every bank when pt_rd_en is high, and expect
// lane l's point, {x, y}, on pt_rd_data[l] in clock t + 1 (a registered read, as point_memory's);
// words past N may hold anything. The first read is in start's clock (pt_rd_en and pt_rd_addr
// are combinational in start and points there), the others in the clocks after, one a clock.
module fine_lanes #(
    // datapath formats (nlocsm_accel's; defaults: the paper's widths)
    parameter int SINCOS_BITS = 15,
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
    parameter int FINE_LANES = 2,          // 1 or even
    parameter int REGISTERED_PRODUCTS = 1,
    localparam int COORD_W = 1 + COORD_INT + COORD_FRAC,
    localparam int VALUE_W = 1 + VALUE_INT + VALUE_FRAC,
    localparam int ACC_W = 1 + ACCUMULATOR_INT + ACCUMULATOR_FRAC,
    localparam int AW = $clog2(MAP_BYTES),
    localparam int PW = $clog2(SCAN_POINTS + 1),
    localparam int LANE_POINTS = (SCAN_POINTS + FINE_LANES - 1) / FINE_LANES,
    localparam int LA = LANE_POINTS > 1 ? $clog2(LANE_POINTS) : 1  // a point bank's word address
) (
    input  logic                                clk,
    input  logic                                rst,
    // map size registers
    input  logic [                        31:0] row_len,
    input  logic [                        31:0] rows,
    // the stream sink's map write port (while idle)
    input  logic                                wr_en,
    input  logic [                        AW-3:0] wr_word,
    input  logic [                        31:0] wr_data,
    input  logic [                         3:0] wr_keep,
    // the call
    input  logic                                start,
    input  logic [                        PW-1:0] points,
    input  logic signed [              COORD_W-1:0] pose_x,
    input  logic signed [              COORD_W-1:0] pose_y,
    input  logic signed [          SINCOS_BITS-1:0] sin_theta,
    input  logic signed [          SINCOS_BITS-1:0] cos_theta,
    input  logic signed [              VALUE_W-1:0] target,
    // the point memory: one read port per lane, lane l's {x, y} at [2 COORD_W l +: 2 COORD_W]
    output logic                                pt_rd_en,
    output logic [                        LA-1:0] pt_rd_addr,
    input  logic [FINE_LANES*2*COORD_W-1:0]     pt_rd_data,
    output logic                                busy,  // from the clock after start to done
    output logic                                done,
    output logic signed [                ACC_W-1:0] h11,
    output logic signed [                ACC_W-1:0] h22,
    output logic signed [                ACC_W-1:0] h33,
    output logic signed [                ACC_W-1:0] h12,
    output logic signed [                ACC_W-1:0] h13,
    output logic signed [                ACC_W-1:0] h23,
    output logic signed [                ACC_W-1:0] k1,
    output logic signed [                ACC_W-1:0] k2,
    output logic signed [                ACC_W-1:0] k3,
    output logic signed [                ACC_W-1:0] sum_f2
);
  localparam int GRAD_W = 1 + VALUE_INT + GRADIENT_FRAC;
  localparam int RES_W = 1 + VALUE_INT + RESIDUAL_FRAC;
  localparam int JAC_W = 1 + JACOBIAN_INT + JACOBIAN_FRAC;
  localparam int P = FINE_LANES;
  localparam bit REGISTERED = REGISTERED_PRODUCTS != 0;
  // The pipelined datapath's stage clocks (accel::stage_clocks, nlocsm_accel's) and latency.
  localparam int COORD_CLOCKS = REGISTERED ? 4 : 3;
  localparam int MAP_CLOCKS = 6;
  localparam int GRADIENT_CLOCKS = REGISTERED ? 7 : 5;
  localparam int MULTIPLIER_CLOCKS = 3;
  localparam int MAC_CLOCKS = 6;
  localparam int FINE_LATENCY = REGISTERED ? 26 : 23;
  localparam int TREE = $clog2(P);  // ceil(log2 P) levels
  localparam int E = 10 * ACC_W;    // one lane's ten accumulators

  generate
    if (P < 1 || P > 16 || (P > 1 && P % 2 != 0)) begin : g_bad_lanes
      ERROR_fine_lanes_must_be_1_or_even_up_to_16 u_error ();
    end
    if (REGISTERED_PRODUCTS != 0 && REGISTERED_PRODUCTS != 1) begin : g_bad_registered
      ERROR_registered_products_must_be_0_or_1 u_error ();
    end
    if (FINE_LATENCY != COORD_CLOCKS + MAP_CLOCKS + GRADIENT_CLOCKS + MULTIPLIER_CLOCKS +
        MAC_CLOCKS) begin : g_bad_latency
      ERROR_pipeline_latency_must_equal_the_sum_of_the_stage_clocks u_error ();
    end
    if (SCAN_POINTS < 2 || COORD_W > 31 || RES_W > JAC_W || ACC_W > 64) begin : g_bad_widths
      ERROR_unsupported_widths u_error ();
    end
  endgenerate

  // Point reads: a group of P points (word pt_rd_addr of every bank) per clock, from start's
  // clock on; `left` is the points not yet read before this clock's group.
  logic fetching;
  logic [PW-1:0] left_q, left;
  logic [LA-1:0] group_q;
  logic group_last;
  logic [P-1:0] group_valid;
  assign left = start ? points : left_q;
  assign pt_rd_en = start ? points != '0 : fetching;
  assign pt_rd_addr = start ? '0 : group_q;
  assign group_last = left <= PW'(P);
  for (genvar l = 0; l < P; l++) begin : g_valid
    assign group_valid[l] = pt_rd_en && left > PW'(l);
  end
  always_ff @(posedge clk) begin
    if (rst) begin
      fetching <= 1'b0;
    end else if (start || fetching) begin
      fetching <= pt_rd_en && !group_last;
    end
    left_q <= left - PW'(P);
    group_q <= pt_rd_addr + 1'b1;
  end

  // Tags, one register level each, from the read to the MAC's sums: which lanes' points count,
  // and the call's last group.
  logic [FINE_LATENCY*P-1:0] tag_valid;
  logic [FINE_LATENCY-1:0] tag_last;
  always_ff @(posedge clk) begin
    if (rst) begin
      tag_valid <= '0;
      tag_last <= '0;
    end else begin
      tag_valid <= {tag_valid[(FINE_LATENCY-1)*P-1:0], group_valid};
      tag_last <= {tag_last[FINE_LATENCY-2:0], pt_rd_en && group_last};
    end
  end
  logic [P-1:0] mac_en;
  assign mac_en = tag_valid[FINE_LATENCY*P-1-:P];

  // done: the last group's sums, then the tree's levels (none for N = 0).
  logic finish;
  assign finish = tag_last[FINE_LATENCY-1] || (start && points == '0);
  generate
    if (TREE == 0) begin : g_done_now
      assign done = finish;
    end else begin : g_done_later
      logic [TREE-1:0] finishing;
      always_ff @(posedge clk) begin
        if (rst) finishing <= '0;
        else finishing <= TREE'({finishing, finish});
      end
      assign done = finishing[TREE-1];
    end
  endgenerate
  always_ff @(posedge clk) begin
    if (rst) busy <= 1'b0;
    else busy <= (busy || start) && !done;
  end

  // The lanes, each with a read port of the map memory.
  localparam int BAW = AW - 2;
  logic [4*P*BAW-1:0] bank_addr;
  logic [4*P*8-1:0] bank_cell;
  map_memory_parity #(.MAP_BYTES(MAP_BYTES), .AW(AW), .PORTS(P)) u_map (
      .clk, .row_len, .wr_en, .wr_word, .wr_data, .wr_keep,
      .rd_addr(bank_addr), .rd_cell(bank_cell));

  // Tree entries, level by level in one vector: level s has ceil(P / 2^s) entries, from
  // entry offset(s); level 0 is the lanes' sums.
  function automatic int entries(input int level);
    entries = (P + (1 << level) - 1) >> level;
  endfunction
  function automatic int offset(input int level);
    offset = 0;
    for (int s = 0; s < level; s++) offset = offset + entries(s);
  endfunction
  logic [offset(TREE + 1)*E-1:0] tree;

  for (genvar l = 0; l < P; l++) begin : g_lane
    logic signed [COORD_W-1:0] px, py, sx, sy, dsx1, dsy1, dsx2, dsy2, dsx3, dsy3;
    assign {px, py} = pt_rd_data[2*COORD_W*l+:2*COORD_W];
    coordinate_unit #(
        .INITIATION_INTERVAL(1), .REGISTERED_PRODUCTS(REGISTERED_PRODUCTS),
        .STAGE_CLOCKS(COORD_CLOCKS), .SINCOS_BITS(SINCOS_BITS), .COORD_W(COORD_W),
        .COORD_FRAC(COORD_FRAC), .PH_W(1)
    ) u_coordinate (
        .clk, .ph(1'b0), .slot_end(1'b0), .sin_theta, .cos_theta, .pose_x, .pose_y, .px, .py,
        .sx, .sy, .dsx(dsx1), .dsy(dsy1));

    logic [7:0] cell_00, cell_10, cell_01, cell_11;
    logic [COORD_FRAC-1:0] frac_x, frac_y;
    map_read_parity #(
        .REGISTERED_PRODUCTS(REGISTERED_PRODUCTS), .STAGE_CLOCKS(MAP_CLOCKS), .COORD_W(COORD_W),
        .COORD_FRAC(COORD_FRAC), .MAP_BYTES(MAP_BYTES), .AW(AW)
    ) u_map_read (
        .clk, .row_len, .rows, .sx, .sy, .dsx(dsx1), .dsy(dsy1),
        .bank_addr(bank_addr[4*BAW*l+:4*BAW]), .bank_cell(bank_cell[32*l+:32]),
        .cell_00, .cell_10, .cell_01, .cell_11, .frac_x, .frac_y, .dsx_out(dsx2), .dsy_out(dsy2));

    logic signed [GRAD_W-1:0] gx, gy;
    logic signed [RES_W-1:0] f3, f4;
    gradient_unit #(
        .INITIATION_INTERVAL(1), .REGISTERED_PRODUCTS(REGISTERED_PRODUCTS),
        .STAGE_CLOCKS(GRADIENT_CLOCKS), .COORD_W(COORD_W), .COORD_FRAC(COORD_FRAC),
        .VALUE_INT(VALUE_INT), .WEIGHT_FRAC(WEIGHT_FRAC), .VALUE_FRAC(VALUE_FRAC),
        .GRADIENT_FRAC(GRADIENT_FRAC), .RESIDUAL_FRAC(RESIDUAL_FRAC), .PH_W(1)
    ) u_gradient (
        .clk, .ph(1'b0), .slot_end(1'b0), .target, .cell_00, .cell_10, .cell_01, .cell_11,
        .frac_x, .frac_y, .dsx(dsx2), .dsy(dsy2), .gx, .gy, .f(f3), .dsx_out(dsx3),
        .dsy_out(dsy3));

    logic signed [JAC_W-1:0] j1, j2, j3;
    matrix_multiplier #(
        .INITIATION_INTERVAL(1), .REGISTERED_PRODUCTS(REGISTERED_PRODUCTS),
        .STAGE_CLOCKS(MULTIPLIER_CLOCKS), .COORD_W(COORD_W), .COORD_FRAC(COORD_FRAC),
        .GRAD_W(GRAD_W), .GRADIENT_FRAC(GRADIENT_FRAC), .RES_W(RES_W), .JAC_W(JAC_W),
        .JACOBIAN_FRAC(JACOBIAN_FRAC), .PH_W(1)
    ) u_multiplier (
        .clk, .ph(1'b0), .slot_end(1'b0), .gx, .gy, .dsx(dsx3), .dsy(dsy3), .f(f3), .j1, .j2,
        .j3, .f_out(f4));

    logic signed [ACC_W-1:0] a11, a22, a33, a12, a13, a23, b1, b2, b3, e2;
    logic [17:0] score;
    logic signed [5:0] best_q, best_r;
    matrix_mac #(
        .INITIATION_INTERVAL(1), .STAGE_CLOCKS(MAC_CLOCKS), .JAC_W(JAC_W),
        .JACOBIAN_FRAC(JACOBIAN_FRAC), .RES_W(RES_W), .RESIDUAL_FRAC(RESIDUAL_FRAC),
        .ACC_W(ACC_W), .ACCUMULATOR_FRAC(ACCUMULATOR_FRAC), .SCORE_W(18), .SEARCH_W(5),
        .PH_W(1), .COARSE(0)
    ) u_mac (
        .clk, .rst, .ph(1'b0), .clear(start), .start, .search(1'b0), .search_steps(5'd0),
        .candidate_end(1'b0), .mac_en(mac_en[l]), .score_en(1'b0), .j1, .j2, .j3, .f(f4),
        .score_cell(8'd0), .h11(a11), .h22(a22), .h33(a33), .h12(a12), .h13(a13), .h23(a23),
        .k1(b1), .k2(b2), .k3(b3), .sum_f2(e2), .score, .best_q, .best_r);
    assign tree[E*l+:E] = {e2, b3, b2, b1, a23, a13, a12, a33, a22, a11};
    logic unused;
    assign unused = ^{score, best_q, best_r};  // no coarse mode in the lanes
  end

  // The tree: entry k of level s + 1 is entries 2k and 2k + 1 of level s summed with saturation,
  // or entry 2k alone when it has no partner; registered (reset: the results are readable).
  for (genvar s = 0; s < TREE; s++) begin : g_level
    for (genvar k = 0; k < entries(s + 1); k++) begin : g_entry
      localparam int A = offset(s) + 2 * k;
      localparam int OUT = offset(s + 1) + k;
      logic [E-1:0] joined, joined_q;
      if (2 * k + 1 < entries(s)) begin : g_join
        for (genvar q = 0; q < 10; q++) begin : g_acc
          fx_add_sat #(.W(ACC_W)) u_add (
              .a(tree[E*A+ACC_W*q+:ACC_W]), .b(tree[E*(A+1)+ACC_W*q+:ACC_W]),
              .out(joined[ACC_W*q+:ACC_W]));
        end
      end else begin : g_pass
        assign joined = tree[E*A+:E];
      end
      always_ff @(posedge clk) begin
        if (rst) joined_q <= '0;
        else joined_q <= joined;
      end
      assign tree[E*OUT+:E] = joined_q;
    end
  end
  assign {sum_f2, k3, k2, k1, h23, h13, h12, h33, h22, h11} = tree[E*offset(TREE)+:E];
endmodule
