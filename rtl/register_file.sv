// The register file of docs/accelerator.md (32-bit registers, byte strobes honoured): control,
// status, map and scan sizes, pose, residual target, search steps, the results and the
// busy-clock counter.
// Registers keep only their hardware widths (the pose in the coordinate format, the angle in
// [-4, 4) rad, the target in the value format) and read back sign-extended. A start is accepted
// when idle and when the memories hold what MAP_ROW_LEN x MAP_ROWS and POINTS describe; else it
// is refused: results zero, done and error at once. While busy, writes other than STATUS are
// refused and set the error bit. The interrupt is the done bit.
module register_file #(
    parameter int ADDR_W = 12,
    parameter int MAP_AW = 18,   // map memory byte address width
    parameter int PW = 10,       // scan point count width
    parameter int COORD_W = 24,
    parameter int ANGLE_W = 20,
    parameter int VALUE_W = 11,
    parameter int ACC_W = 50,
    parameter int SCORE_W = 18,
    parameter int SEARCH_W = 5,
    // 1: the whole-match unit's register file: CTRL mode 3 is the match (when the pooled memory
    // holds POOL_ROW_LEN x POOL_ROWS cells and SEARCH_STEPS fits), modes
    // 0 and 2 are refused, and every start needs an even MAP_ROW_LEN, the one the map was
    // streamed with (map_layout_ok)
    parameter int MATCH_UNIT = 0,
    parameter int POOL_AW = 4    // the pooled memory's byte address width (MATCH_UNIT = 1)
) (
    input  logic              clk,
    input  logic              rst,
    // register bus (axi_lite_slave)
    input  logic              wr_en,
    input  logic [ADDR_W-1:0] wr_addr,
    input  logic [      31:0] wr_data,
    input  logic [       3:0] wr_strb,
    output logic              wr_ok,
    input  logic [ADDR_W-1:0] rd_addr,
    output logic [      31:0] rd_data,
    output logic              rd_ok,
    // memories (stream_sink)
    input  logic [    MAP_AW:0] map_bytes,
    input  logic              map_overflow,
    input  logic [      PW-1:0] scan_points,
    input  logic              scan_overflow,
    input  logic              overflow_event,
    // the whole-match unit (MATCH_UNIT = 1; otherwise unused)
    input  logic [POOL_AW:0]  pool_bytes,      // the pooled memory (stream_sink)
    input  logic              pool_overflow,
    input  logic [2*POOL_AW+1:0] pool_cells,   // POOL_ROW_LEN x POOL_ROWS (match_registers)
    input  logic              pool_cells_ok,
    input  logic              map_layout_ok,
    input  logic              extra_error,    // its registers refused a write while busy
    output logic              match,
    // datapath
    output logic              start,          // accepted start, the call's first clock
    output logic              clear,          // results to zero, one clock
    output logic              hessian,
    output logic              search,
    output logic [SEARCH_W-1:0] search_steps,
    input  logic              done,           // from the pipeline control
    output logic              busy,
    output logic [      31:0] map_row_len,
    output logic [      31:0] map_rows,
    output logic [      PW-1:0] points,       // POINTS as the datapath uses it (valid when accepted)
    output logic signed [COORD_W-1:0] pose_x,
    output logic signed [COORD_W-1:0] pose_y,
    output logic signed [ANGLE_W-1:0] pose_theta,
    output logic signed [VALUE_W-1:0] target,
    input  logic [ACC_W-1:0]  result_h11,
    input  logic [ACC_W-1:0]  result_h22,
    input  logic [ACC_W-1:0]  result_h33,
    input  logic [ACC_W-1:0]  result_h12,
    input  logic [ACC_W-1:0]  result_h13,
    input  logic [ACC_W-1:0]  result_h23,
    input  logic [ACC_W-1:0]  result_k1,
    input  logic [ACC_W-1:0]  result_k2,
    input  logic [ACC_W-1:0]  result_k3,
    input  logic [ACC_W-1:0]  result_sum_f2,
    input  logic [SCORE_W-1:0] score,
    input  logic [SEARCH_W:0] best_q,     // signed
    input  logic [SEARCH_W:0] best_r,
    output logic              irq
);
  localparam logic [ADDR_W-1:0] CTRL = 'h00, STATUS = 'h04, MAP_ROW_LEN = 'h08, MAP_ROWS = 'h0C,
      POINTS = 'h10, POSE_X = 'h14, POSE_Y = 'h18, POSE_THETA = 'h1C, TARGET = 'h20,
      SCORE_LO = 'h24, SCORE_HI = 'h28, SEARCH_STEPS = 'h2C, BEST_OFFSET = 'h30, RESULTS = 'h40,
      CYCLES_LO = 'h90, CYCLES_HI = 'h94;
  localparam int DIM_W = MAP_AW + 1;  // sizes beyond the memory cannot match it

  logic done_bit, error_bit;
  logic [31:0] points_reg;
  logic [63:0] cycles;
  assign points = points_reg[PW-1:0];
  assign irq = done_bit;

  // Byte strobes on a 32-bit register.
  function automatic logic [31:0] merge(input logic [31:0] old, input logic [31:0] data,
                                        input logic [3:0] strb);
    for (int k = 0; k < 4; k++) merge[8*k+:8] = strb[k] ? data[8*k+:8] : old[8*k+:8];
  endfunction

  // Whether the memories hold what the size registers and POINTS describe. What depends on those
  // registers alone is registered: the AXI-Lite slave performs a write at most every other
  // clock, so a start is never checked against a register written in the clock before. The
  // stream sink's counts, which a beat may change in any clock, are compared as they are.
  // sizes_fit: both sizes below 2^DIM_W, or one of them zero (the product of the low bits is
  // then 0 as well, so that map_bytes must be 0).
  // points_fit resets as POINTS does (to 1), so that a start in the first clock after reset gets
  // what comparing POINTS itself gave. The product and sizes_fit are not reset (nor were the
  // product and size flags before them): on the iCE40 a reset takes the product out of the
  // SB_MAC16's output register.
  logic [2*DIM_W-1:0] cells;
  logic sizes_fit, points_fit;
  always_ff @(posedge clk) begin
    cells <= map_row_len[DIM_W-1:0] * map_rows[DIM_W-1:0];
    sizes_fit <= (map_row_len[31:DIM_W] == '0 && map_rows[31:DIM_W] == '0) ||
                 map_row_len == '0 || map_rows == '0;
  end
  always_ff @(posedge clk) begin
    if (rst) points_fit <= 1'b1;
    else points_fit <= points_reg[31:PW] == '0;
  end
  logic consistent;
  assign consistent = !map_overflow && !scan_overflow && sizes_fit &&
                      cells == {{(2 * DIM_W - MAP_AW - 1) {1'b0}}, map_bytes} &&
                      points_fit && points_reg[PW-1:0] <= scan_points;

  logic mapped_write, parameter_write, start_write, status_write;
  assign mapped_write = wr_addr == CTRL || wr_addr == STATUS || wr_addr == MAP_ROW_LEN ||
                        wr_addr == MAP_ROWS || wr_addr == POINTS || wr_addr == POSE_X ||
                        wr_addr == POSE_Y || wr_addr == POSE_THETA || wr_addr == TARGET ||
                        wr_addr == SEARCH_STEPS;
  assign wr_ok = mapped_write;
  assign parameter_write = wr_en && mapped_write && wr_addr != STATUS && wr_addr != CTRL;
  assign start_write = wr_en && wr_addr == CTRL && wr_strb[0] && wr_data[0];
  assign status_write = wr_en && wr_addr == STATUS && wr_strb[0];
  // CTRL[2:1]: 0 score, 1 H/K, 2 search; 3 is refused. With the match unit: 1 H/K in its
  // lanes, 3 the match; 0 and 2 are refused.
  logic mode_valid, accept;
  generate
    if (MATCH_UNIT != 0) begin : g_match_modes
      // The pooled memory as the map: the sizes' product registered, the stream's count as is.
      logic match_ok;
      assign match_ok = pool_cells_ok && !pool_overflow &&
                        pool_cells == {{(POOL_AW + 1) {1'b0}}, pool_bytes};
      assign mode_valid = wr_data[1] && (!wr_data[2] || match_ok) && !map_row_len[0] &&
                          map_layout_ok;
    end else begin : g_paper_modes
      assign mode_valid = wr_data[2:1] != 2'b11;
      logic unused_match;
      assign unused_match = ^{pool_bytes, pool_overflow, pool_cells, pool_cells_ok, map_layout_ok};
    end
  endgenerate
  assign accept = consistent && mode_valid;
  // The datapath starts in the clock after the accepted write: the first of the call's clocks.
  assign clear = start_write && !busy;
  always_ff @(posedge clk) begin
    if (rst) start <= 1'b0;
    else start <= start_write && !busy && accept;
  end

  always_ff @(posedge clk) begin
    if (rst) begin
      busy <= 1'b0;
      done_bit <= 1'b0;
      error_bit <= 1'b0;
      hessian <= 1'b0;
      search <= 1'b0;
      match <= 1'b0;
    end else begin
      if (status_write) begin
        if (wr_data[1]) done_bit <= 1'b0;
        if (wr_data[2]) error_bit <= 1'b0;
      end
      if (done) begin
        busy <= 1'b0;
        done_bit <= 1'b1;
      end
      if (start_write && !busy) begin
        hessian <= wr_data[2:1] == 2'b01;
        search <= wr_data[2:1] == 2'b10;
        match <= wr_data[2:1] == 2'b11;
        busy <= accept;
        done_bit <= !accept;
        if (!accept) error_bit <= 1'b1;
      end
      if (overflow_event || extra_error || (busy && (parameter_write || start_write))) begin
        error_bit <= 1'b1;
      end
    end
  end

  always_ff @(posedge clk) begin
    if (rst) begin
      map_row_len <= '0;
      map_rows <= '0;
      points_reg <= '0;
      pose_x <= '0;
      pose_y <= '0;
      pose_theta <= '0;
      target <= '0;
      search_steps <= '0;
    end else if (parameter_write && !busy) begin
      case (wr_addr)
        MAP_ROW_LEN: map_row_len <= merge(map_row_len, wr_data, wr_strb);
        MAP_ROWS: map_rows <= merge(map_rows, wr_data, wr_strb);
        POINTS: points_reg <= merge(points_reg, wr_data, wr_strb);
        POSE_X: pose_x <= COORD_W'(merge(32'(pose_x), wr_data, wr_strb));
        POSE_Y: pose_y <= COORD_W'(merge(32'(pose_y), wr_data, wr_strb));
        POSE_THETA: pose_theta <= ANGLE_W'(merge(32'(pose_theta), wr_data, wr_strb));
        TARGET: target <= VALUE_W'(merge(32'(target), wr_data, wr_strb));
        SEARCH_STEPS: search_steps <= SEARCH_W'(merge(32'(search_steps), wr_data, wr_strb));
        default: ;
      endcase
    end
  end

  always_ff @(posedge clk) begin
    if (rst) cycles <= '0;
    else if (busy) cycles <= cycles + 1'b1;
  end

  // Reads.
  logic [63:0] result_word;
  always_comb begin
    case (rd_addr[6:3])
      4'h8: result_word = 64'(signed'(result_h11));
      4'h9: result_word = 64'(signed'(result_h22));
      4'ha: result_word = 64'(signed'(result_h33));
      4'hb: result_word = 64'(signed'(result_h12));
      4'hc: result_word = 64'(signed'(result_h13));
      4'hd: result_word = 64'(signed'(result_h23));
      4'he: result_word = 64'(signed'(result_k1));
      4'hf: result_word = 64'(signed'(result_k2));
      4'h0: result_word = 64'(signed'(result_k3));
      default: result_word = 64'(signed'(result_sum_f2));
    endcase
  end
  always_comb begin
    rd_ok = 1'b1;
    rd_data = '0;
    if (rd_addr >= RESULTS && rd_addr < RESULTS + 'h50 && rd_addr[1:0] == 2'b00) begin
      rd_data = rd_addr[2] ? result_word[63:32] : result_word[31:0];
    end else begin
      case (rd_addr)
        CTRL: rd_data = '0;
        STATUS: rd_data = {29'b0, error_bit, done_bit, busy};
        MAP_ROW_LEN: rd_data = map_row_len;
        MAP_ROWS: rd_data = map_rows;
        POINTS: rd_data = points_reg;
        POSE_X: rd_data = 32'(pose_x);
        POSE_Y: rd_data = 32'(pose_y);
        POSE_THETA: rd_data = 32'(pose_theta);
        TARGET: rd_data = 32'(target);
        SCORE_LO: rd_data = 32'(score);
        SCORE_HI: rd_data = '0;
        SEARCH_STEPS: rd_data = 32'(search_steps);
        BEST_OFFSET: rd_data = {16'(signed'(best_r)), 16'(signed'(best_q))};
        CYCLES_LO: rd_data = cycles[31:0];
        CYCLES_HI: rd_data = cycles[63:32];
        default: rd_ok = 1'b0;
      endcase
    end
  end
endmodule
