`default_nettype none
// One lane of the whole-match search: a point's pooled cell and, one row of candidates per
// clock, the row of POSITIONS neighbouring pooled cells it adds to the candidates' scores.
// Stage k is the clock k after the point and the row enter (stage 0); every stage is one clock:
//
//   0-4  the coordinate unit (pipelined, registered products): S = R(theta) s + pose
//   4    x0 = (floor(S_x) >> POOL_SHIFT) + POOL_X, y = (floor(S_y) >> POOL_SHIFT) + POOL_Y + r:
//        -> 5: y POOL_ROW_LEN (the product, registered), the row's leftmost column
//        x_left = x0 - N_MAX, whether the row is inside the map
//   5    the leftmost cell's address A = y POOL_ROW_LEN + x_left and from it each bank's
//        cell index (A / BANKS, or + 1 for the banks before A mod BANKS), the columns inside
//        the map -> 6 (registered: the bank addresses)
//   6    the block RAM read -> 7
//   7    the row's alignment: position p (q = p - N_MAX) is bank (A + p) mod BANKS, 0 when
//        outside the map or when the lane has no point (valid low); out combinationally, the
//        lanes' sum registers it (row_sum)
//
// A cell outside the map reads 0: column x0 + q outside [0, POOL_ROW_LEN) or row outside
// [0, POOL_ROWS) (the model's MapMemory::read).
module search_lane #(
    parameter int SINCOS_BITS = 15,
    parameter int COORD_W = 24,
    parameter int COORD_FRAC = 8,
    parameter int POOL_SHIFT_W = 3,
    parameter int OW = 18,        // signed: pooled columns and rows, offsets included
    parameter int YB = 18,        // signed: the row bounds in floor(S_y) >> POOL_SHIFT units
    parameter int PAW = 16,       // cell address width
    parameter int BANKS = 8,
    parameter int POSITIONS = 7,  // 2 N_MAX + 1 <= BANKS
    parameter int LB = $clog2(BANKS),
    parameter int BI = PAW - LB,
    parameter int PSW = $clog2(POSITIONS + 1)  // a count of positions, 0 .. POSITIONS
) (
    input  wire logic                          clk,
    // stage 0
    input  wire logic                          valid,      // the lane has a point in this slot
    input  wire logic signed [SINCOS_BITS-1:0] sin_theta,
    input  wire logic signed [SINCOS_BITS-1:0] cos_theta,
    input  wire logic signed [    COORD_W-1:0] pose_x,     // x + half (fixed while busy)
    input  wire logic signed [    COORD_W-1:0] pose_y,
    input  wire logic signed [    COORD_W-1:0] px,
    input  wire logic signed [    COORD_W-1:0] py,
    // fixed while busy
    input  wire logic        [POOL_SHIFT_W-1:0] pool_shift,
    input  wire logic signed [         OW-1:0] x_offset,    // POOL_X - N_MAX
    input  wire logic        [        PAW-1:0] x_offset_b,  // POOL_X - N_MAX + BANKS mod 2^PAW
    input  wire logic        [        PAW-1:0] row_len,     // POOL_ROW_LEN mod 2^PAW
    input  wire logic        [           OW:0] row_len_c,   // min(POOL_ROW_LEN, 2^OW)
    // stage 4, the row (the same for every lane)
    input  wire logic        [        PAW-1:0] y_offset,    // POOL_Y + r mod 2^PAW
    input  wire logic signed [         YB-1:0] y_low,       // the row is inside the map when
    input  wire logic signed [         YB-1:0] y_high,      // y_low <= floor(S_y) >> shift < y_high
    // stage 6: each bank's cell index
    output logic             [   BANKS*BI-1:0] bank_index,
    // stage 7
    input  wire logic        [    BANKS*8-1:0] bank_cells,
    output logic             [POSITIONS*8-1:0] row_cells
);
  localparam int XW = COORD_W - COORD_FRAC;  // signed integer part of a coordinate
  localparam int RW = LB > 0 ? LB : 1;
  localparam int OW2 = OW + 2;

  // Stages 0-4.
  logic signed [COORD_W-1:0] sx, sy, dsx, dsy;
  coordinate_unit #(
      .INITIATION_INTERVAL(1), .REGISTERED_PRODUCTS(1), .STAGE_CLOCKS(4),
      .SINCOS_BITS(SINCOS_BITS), .COORD_W(COORD_W), .COORD_FRAC(COORD_FRAC), .PH_W(1)
  ) u_coordinate (
      .clk, .ph(1'b0), .slot_end(1'b0), .sin_theta, .cos_theta, .pose_x, .pose_y, .px, .py,
      .sx, .sy, .dsx, .dsy);
  logic unused_coordinate;
  assign unused_coordinate = ^{dsx, dsy, sx[COORD_FRAC-1:0], sy[COORD_FRAC-1:0]};  // S's cell only
  logic valid_4;
  delay_line #(.WIDTH(1), .DEPTH(4)) u_valid_4 (.clk, .in(valid), .out(valid_4));

  // Stage 4: the pooled cell (arithmetic shifts: floor).
  logic signed [XW-1:0] xs, ys;
  assign xs = $signed(sx[COORD_W-1:COORD_FRAC]) >>> pool_shift;
  assign ys = $signed(sy[COORD_W-1:COORD_FRAC]) >>> pool_shift;
  logic signed [OW-1:0] x_left_next;
  assign x_left_next = OW'(xs) + x_offset;
  // Addresses modulo 2^PAW: exact for every cell inside the map.
  logic [PAW-1:0] x_left_b_next, y_addr;
  assign x_left_b_next = PAW'(xs) + x_offset_b;
  assign y_addr = PAW'(ys) + y_offset;

  logic [PAW-1:0] row_base;  // y POOL_ROW_LEN mod 2^PAW
  logic signed [OW-1:0] x_left;
  logic [PAW-1:0] x_left_b;
  logic ok_5;
  always_ff @(posedge clk) begin
    row_base <= y_addr * row_len;
    x_left <= x_left_next;
    x_left_b <= x_left_b_next;
    ok_5 <= valid_4 && YB'(ys) >= y_low && YB'(ys) < y_high;
  end

  // Stage 5: the bank addresses. A + BANKS is the next row of banks: banks before A mod BANKS
  // hold the row's cells from there.
  logic [PAW-1:0] addr, addr_b;
  assign addr = row_base + PAW'(x_left);
  assign addr_b = row_base + x_left_b;
  logic [RW-1:0] rot_next;
  logic [BANKS*BI-1:0] bank_index_next;
  generate
    if (LB > 0) begin : g_rot
      assign rot_next = addr[LB-1:0];
      for (genvar b = 0; b < BANKS - 1; b++) begin : g_bank
        assign bank_index_next[b*BI+:BI] = LB'(b) < rot_next ? addr_b[PAW-1:LB] : addr[PAW-1:LB];
      end
      assign bank_index_next[(BANKS-1)*BI+:BI] = addr[PAW-1:LB];  // never before A's bank
      logic unused;
      assign unused = ^addr_b[LB-1:0];  // A + BANKS has A's bank bits
    end else begin : g_one_bank
      assign rot_next = 1'b0;  // one bank: every cell's index is A itself
      assign bank_index_next = addr;
      logic unused;
      assign unused = ^addr_b;
    end
  endgenerate
  // The columns inside the map: positions lo .. hi - 1 (x_left + p in [0, POOL_ROW_LEN)).
  logic signed [OW+1:0] hi_full;
  logic [PSW-1:0] lo_next, hi_next;
  assign hi_full = $signed({1'b0, row_len_c}) - OW2'(x_left);
  always_comb begin
    if (!x_left[OW-1]) lo_next = '0;
    else if (x_left <= -(OW'(POSITIONS))) lo_next = PSW'(POSITIONS);
    else lo_next = PSW'(-x_left);
    if (hi_full <= 0) hi_next = '0;
    else if (hi_full >= OW2'(POSITIONS)) hi_next = PSW'(POSITIONS);
    else hi_next = PSW'(hi_full);
  end
  logic [RW-1:0] rot_6, rot_7;
  logic [PSW-1:0] lo_6, hi_6;
  logic ok_6;
  always_ff @(posedge clk) begin
    bank_index <= bank_index_next;
    rot_6 <= rot_next;
    lo_6 <= lo_next;
    hi_6 <= hi_next;
    ok_6 <= ok_5;
  end

  // Stage 6: the read; the mask of the positions that count.
  logic [POSITIONS-1:0] mask_7;
  always_ff @(posedge clk) begin
    for (int p = 0; p < POSITIONS; p++) begin
      mask_7[p] <= ok_6 && PSW'(p) >= lo_6 && PSW'(p) < hi_6;
    end
    rot_7 <= rot_6;
  end

  // Stage 7: the banks' cells in position order.
  always_comb begin
    for (int p = 0; p < POSITIONS; p++) begin
      row_cells[p*8+:8] = '0;
      for (int b = 0; b < BANKS; b++) begin
        if (mask_7[p] && rot_7 == RW'((b - p + BANKS) % BANKS)) row_cells[p*8+:8] = bank_cells[b*8+:8];
      end
    end
  end
endmodule
`default_nettype wire
