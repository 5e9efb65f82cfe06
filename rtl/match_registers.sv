`default_nettype none
// The whole-match unit's registers (0x100 - 0x150, docs/accelerator.md "The whole match on
// chip"), beside the register file: the search window, the Gauss-Newton limits and step control,
// the pooled map's size and placement, the match's results and the unit's build parameters. As
// the register file's, they keep their hardware widths and read back sign-extended; writes while
// busy are refused and set the error bit. pool_cells and pool_cells_ok are the register side
// of accel::AcceleratorModel's match_inputs_consistent, which the register file completes with
// the pooled memory's size as the legacy start check does with the map's.
module match_registers #(
    parameter int ADDR_W = 12,
    parameter int COORD_W = 24,
    parameter int ANGLE_W = 20,
    parameter int SEARCH_W = 5,
    parameter int POOL_AW = 16,   // pooled memory byte address width
    parameter int POOL_BYTES = 65536,
    parameter int SEARCH_LANES = 8,
    parameter int SEARCH_BANKS = 8,
    parameter int FINE_LANES = 2,
    parameter int ENTRY_W = 18,
    parameter int RHS_W = 25,
    parameter int A_W = 9,        // BEST_ANGLE (signed)
    parameter int COUNT_W = 16
) (
    input  wire logic              clk,
    input  wire logic              rst,
    input  wire logic              wr_en,
    input  wire logic [ADDR_W-1:0] wr_addr,
    input  wire logic [      31:0] wr_data,
    input  wire logic [       3:0] wr_strb,
    output logic                   wr_ok,
    input  wire logic [ADDR_W-1:0] rd_addr,
    output logic      [      31:0] rd_data,
    output logic                   rd_ok,
    input  wire logic              busy,
    output logic                   busy_write,  // a write refused while busy (the error bit)
    // the pooled memory (stream_sink) and SEARCH_STEPS (register_file)
    input  wire logic [SEARCH_W-1:0] search_steps,
    // what the register file compares with the pooled memory's size at a start (registered)
    output logic [2*POOL_AW+1:0]   pool_cells,     // POOL_ROW_LEN x POOL_ROWS (their low bits)
    output logic                   pool_cells_ok,  // the sizes fit those bits, SEARCH_STEPS fits
    // the call's inputs
    output logic      [      31:0] pool_row_len,
    output logic      [      31:0] pool_rows,
    output logic      [       2:0] pool_shift,
    output logic      [       7:0] angle_steps,
    output logic signed [ANGLE_W-1:0] angle_step,
    output logic      [COUNT_W-1:0] iterations,
    output logic                   step_control,
    output logic                   search_only,
    output logic signed [COORD_W-1:0] tolerance,
    output logic signed [COORD_W-1:0] max_step,
    output logic signed [COORD_W-1:0] length_scale,
    output logic signed [      15:0] pool_x,
    output logic signed [      15:0] pool_y,
    // the results
    input  wire logic signed [COORD_W-1:0] match_x,
    input  wire logic signed [COORD_W-1:0] match_y,
    input  wire logic signed [ANGLE_W-1:0] match_theta,
    input  wire logic signed [    A_W-1:0] best_a,
    input  wire logic [COUNT_W-1:0] accepted,
    input  wire logic [COUNT_W-1:0] evaluations,
    input  wire logic              out_of_map,
    input  wire logic              singular,
    input  wire logic              converged
);
  localparam logic [ADDR_W-1:0] POOL_ROW_LEN = 'h100, POOL_ROWS = 'h104, POOL_SHIFT = 'h108,
      ANGLE_STEPS = 'h10C, ANGLE_STEP = 'h110, ITERATIONS = 'h114, MATCH_FLAGS = 'h118,
      TOLERANCE = 'h11C, MAX_STEP = 'h120, LENGTH_SCALE = 'h124, MATCH_POSE_X = 'h128,
      MATCH_POSE_Y = 'h12C, MATCH_POSE_THETA = 'h130, BEST_ANGLE = 'h134, MATCH_COUNTS = 'h138,
      MATCH_STATUS = 'h13C, PARAM4 = 'h140, PARAM5 = 'h144, POOL_BYTES_REG = 'h148,
      POOL_X = 'h14C, POOL_Y = 'h150;
  localparam int DIM_W = POOL_AW + 1;  // sizes beyond the memory cannot match it
  localparam int MAX_STEPS = (SEARCH_BANKS - 1) / 2;

  function automatic logic [31:0] merge(input logic [31:0] old, input logic [31:0] data,
                                        input logic [3:0] strb);
    for (int k = 0; k < 4; k++) merge[8*k+:8] = strb[k] ? data[8*k+:8] : old[8*k+:8];
  endfunction

  // 0x100 .. 0x150, aligned: two six-input functions of the address (a LUT each).
  function automatic logic window(input logic [ADDR_W-1:0] a);
    window = a[ADDR_W-1:8] == (ADDR_W - 8)'(1) && a[1:0] == 2'b00 && a[7:2] <= 6'h14;
  endfunction
  logic in_window;
  assign in_window = window(wr_addr);
  assign wr_ok = in_window;
  logic write;
  assign write = wr_en && in_window && !busy;
  // A refused write sets the error bit a clock later.
  always_ff @(posedge clk) begin
    if (rst) busy_write <= 1'b0;
    else busy_write <= wr_en && in_window && busy;
  end

  logic [1:0] flags;
  assign step_control = flags[0];
  assign search_only = flags[1];
  always_ff @(posedge clk) begin
    if (rst) begin
      pool_row_len <= '0;
      pool_rows <= '0;
      pool_shift <= '0;
      angle_steps <= '0;
      angle_step <= '0;
      iterations <= '0;
      flags <= '0;
      tolerance <= '0;
      max_step <= '0;
      length_scale <= '0;
      pool_x <= '0;
      pool_y <= '0;
    end else if (write) begin
      case (wr_addr)
        POOL_ROW_LEN: pool_row_len <= merge(pool_row_len, wr_data, wr_strb);
        POOL_ROWS: pool_rows <= merge(pool_rows, wr_data, wr_strb);
        POOL_SHIFT: pool_shift <= 3'(merge(32'(pool_shift), wr_data, wr_strb));
        ANGLE_STEPS: angle_steps <= 8'(merge(32'(angle_steps), wr_data, wr_strb));
        ANGLE_STEP: angle_step <= ANGLE_W'(merge(32'(angle_step), wr_data, wr_strb));
        ITERATIONS: iterations <= COUNT_W'(merge(32'(iterations), wr_data, wr_strb));
        MATCH_FLAGS: flags <= 2'(merge(32'(flags), wr_data, wr_strb));
        TOLERANCE: tolerance <= COORD_W'(merge(32'(tolerance), wr_data, wr_strb));
        MAX_STEP: max_step <= COORD_W'(merge(32'(max_step), wr_data, wr_strb));
        LENGTH_SCALE: length_scale <= COORD_W'(merge(32'(length_scale), wr_data, wr_strb));
        POOL_X: pool_x <= 16'(merge(32'(pool_x), wr_data, wr_strb));
        POOL_Y: pool_y <= 16'(merge(32'(pool_y), wr_data, wr_strb));
        default: ;  // the read-only registers ignore writes
      endcase
    end
  end

  // Registered from the registers (a start comes at least two clocks after a write); reset to
  // the registers' reset values' (0 x 0 cells, consistent with the empty memory).
  localparam int CELLS_W = 2 * DIM_W;
  logic [CELLS_W-1:0] cells;
  logic sizes_fit, steps_fit;
  always_ff @(posedge clk) begin
    if (rst) begin
      cells <= '0;
      sizes_fit <= 1'b1;
      steps_fit <= 1'b1;
    end else begin
      cells <= pool_row_len[DIM_W-1:0] * pool_rows[DIM_W-1:0];
      sizes_fit <= (pool_row_len[31:DIM_W] == '0 && pool_rows[31:DIM_W] == '0) ||
                   pool_row_len == '0 || pool_rows == '0;
      steps_fit <= 32'(search_steps) <= 32'(MAX_STEPS);
    end
  end
  assign pool_cells = cells;
  assign pool_cells_ok = sizes_fit && steps_fit;

  always_comb begin
    rd_ok = window(rd_addr);
    case (rd_addr)
      POOL_ROW_LEN: rd_data = pool_row_len;
      POOL_ROWS: rd_data = pool_rows;
      POOL_SHIFT: rd_data = 32'(pool_shift);
      ANGLE_STEPS: rd_data = 32'(angle_steps);
      ANGLE_STEP: rd_data = 32'(angle_step);
      ITERATIONS: rd_data = 32'(iterations);
      MATCH_FLAGS: rd_data = 32'(flags);
      TOLERANCE: rd_data = 32'(tolerance);
      MAX_STEP: rd_data = 32'(max_step);
      LENGTH_SCALE: rd_data = 32'(length_scale);
      MATCH_POSE_X: rd_data = 32'(match_x);
      MATCH_POSE_Y: rd_data = 32'(match_y);
      MATCH_POSE_THETA: rd_data = 32'(match_theta);
      BEST_ANGLE: rd_data = 32'(best_a);
      MATCH_COUNTS: rd_data = {16'(evaluations), 16'(accepted)};
      MATCH_STATUS: rd_data = {29'b0, converged, singular, out_of_map};
      PARAM4: rd_data = {8'(ENTRY_W), 8'(FINE_LANES), 8'(SEARCH_BANKS), 8'(SEARCH_LANES)};
      PARAM5: rd_data = 32'(RHS_W);
      POOL_BYTES_REG: rd_data = 32'(POOL_BYTES);
      POOL_X: rd_data = 32'(pool_x);
      POOL_Y: rd_data = 32'(pool_y);
      default: rd_data = '0;
    endcase
  end
endmodule
`default_nettype wire
