// Subtask 2 of a fine lane (fine_lanes): map_read_controller's arithmetic and clocks, for the
// shared parity-banked memory (map_memory_parity) instead of a memory of its own. The integer
// cell (x0, y0) of S_i, the row-major addresses of the four cells around it (eqs. 5-8: A00 = y0
// row_len + x0, A10 = A00 + 1, A01 = A00 + row_len, A11 = A00 + row_len + 1), the word of each in
// its bank, and the four cells; a cell whose column or row lies outside the map reads 0. The
// fractional parts of S_i and dS_i/dtheta pass through.
//
// Cell (x0 + dx, y0 + dy) is in bank (s + dx + 2 dy) mod 4, s = (x0 + 2 y0) mod 4, at word
// A >> 2 (map_memory_parity): bank b reads the cell d = (b - s) mod 4 (dx = d[0], dy = d[1]).
// Register levels (REGISTERED_PRODUCTS = 1): the product y0 row_len; A00; the four addresses;
// the memory (bank words out combinationally from level 3, through one multiplexer); the cells,
// back from the banks and masked; then delay to STAGE_CLOCKS (6, as map_read_controller's).
// REGISTERED_PRODUCTS = 0: A00 from the product in the first level.
module map_read_parity #(
    parameter int REGISTERED_PRODUCTS = 1,
    parameter int STAGE_CLOCKS = 6,
    parameter int COORD_W = 24,
    parameter int COORD_FRAC = 8,
    parameter int MAP_BYTES = 262144,
    parameter int AW = $clog2(MAP_BYTES),
    localparam int BAW = AW - 2
) (
    input  logic                      clk,
    // map size registers (fixed while busy)
    input  logic [              31:0] row_len,
    input  logic [              31:0] rows,
    // from subtask 1
    input  logic signed [  COORD_W-1:0] sx,
    input  logic signed [  COORD_W-1:0] sy,
    input  logic signed [  COORD_W-1:0] dsx,
    input  logic signed [  COORD_W-1:0] dsy,
    // the memory port: a word per bank (bank b at [b BAW +: BAW]), the cells a clock later
    output logic [         4*BAW-1:0] bank_addr,
    input  logic [              31:0] bank_cell,
    // to subtask 3
    output logic [               7:0] cell_00,
    output logic [               7:0] cell_10,
    output logic [               7:0] cell_01,
    output logic [               7:0] cell_11,
    output logic [    COORD_FRAC-1:0] frac_x,
    output logic [    COORD_FRAC-1:0] frac_y,
    output logic signed [  COORD_W-1:0] dsx_out,
    output logic signed [  COORD_W-1:0] dsy_out
);
  localparam int XW = COORD_W - COORD_FRAC;  // signed integer part of a coordinate
  localparam bit REGISTERED = REGISTERED_PRODUCTS != 0;
  localparam int LEVELS = (REGISTERED ? 1 : 0) + 4;
  localparam int PAD = STAGE_CLOCKS - LEVELS;
  generate
    if (PAD < 0) begin : g_bad_levels
      ERROR_map_read_parity_levels_must_fit_its_stage_clocks u_error ();
    end
  endgenerate

  logic signed [XW-1:0] x0, y0;
  assign x0 = sx[COORD_W-1:COORD_FRAC];
  assign y0 = sy[COORD_W-1:COORD_FRAC];

  // Inside [0, limit) for a signed cell index and the 32-bit size register.
  function automatic logic index_in_range(input logic signed [XW:0] index, input logic [31:0] limit);
    index_in_range = !index[XW] && {{(32 - XW) {1'b0}}, index[XW-1:0]} < limit;
  endfunction
  logic in_x0, in_x1, in_y0, in_y1;
  assign in_x0 = index_in_range({x0[XW-1], x0}, row_len);
  assign in_x1 = index_in_range({x0[XW-1], x0} + 1'b1, row_len);
  assign in_y0 = index_in_range({y0[XW-1], y0}, rows);
  assign in_y1 = index_in_range({y0[XW-1], y0} + 1'b1, rows);

  // A00 modulo 2^AW: exact whenever the cell is inside the map, and the others are masked.
  logic [AW-1:0] x0_addr, len_addr;
  generate
    if (AW > XW) begin : g_extend
      assign x0_addr = {{(AW - XW) {x0[XW-1]}}, x0};
    end else begin : g_truncate
      assign x0_addr = x0[AW-1:0];
    end
  endgenerate
  assign len_addr = row_len[AW-1:0];
  logic signed [XW+AW:0] row_start;
  assign row_start = y0 * $signed({1'b0, len_addr});
  logic unused_row_start;
  assign unused_row_start = ^row_start[XW+AW:AW];
  // The product registered (or not) with x0, the masks and s beside it; as in
  // map_read_controller, not a delay_line, so that a DSP48E1 can absorb the register and the add.
  logic [AW-1:0] product_q, x0_l0, len_plus_1;
  logic [3:0] valid_l0;
  logic [1:0] s_l0;
  logic [1:0] s_next;
  logic [3:0] valid_next;
  assign s_next = x0[1:0] + {y0[0], 1'b0};
  assign valid_next = {in_x1 & in_y1, in_x0 & in_y1, in_x1 & in_y0, in_x0 & in_y0};  // cell d, bit d
  generate
    if (REGISTERED) begin : g_registered
      always_ff @(posedge clk) begin
        product_q <= row_start[AW-1:0];
        x0_l0 <= x0_addr;
        valid_l0 <= valid_next;
        s_l0 <= s_next;
      end
    end else begin : g_combinational
      assign product_q = row_start[AW-1:0];
      assign x0_l0 = x0_addr;
      assign valid_l0 = valid_next;
      assign s_l0 = s_next;
    end
  endgenerate
  // row_len + 1 for A11, registered (the register is fixed while busy).
  always_ff @(posedge clk) len_plus_1 <= len_addr + 1'b1;

  // Level 1 (2 with a registered product): A00; level 2: the four addresses, cell d's at
  // [d AW +: AW], and which cell each bank reads; then the bank words out through one
  // multiplexer; level 4: the cells, each from its bank, masked. The selections are registered
  // a level early, so that only a 4:1 multiplexer lies between the registers and the memory's
  // address (and between its data and the cells' registers).
  logic [AW-1:0] base;
  logic [4*AW-1:0] address;
  logic [3:0] valid_l1, valid_l2, valid_l3;
  logic [1:0] s_l1, s_l2;
  // Bank b reads cell (b - s) mod 4; cell d is in bank (s + d) mod 4.
  logic [7:0] bank_reads, cell_banks;
  always_ff @(posedge clk) begin
    base <= product_q + x0_l0;
    valid_l1 <= valid_l0;
    s_l1 <= s_l0;
    address <= {base + len_plus_1, base + len_addr, base + 1'b1, base};
    valid_l2 <= valid_l1;
    s_l2 <= s_l1;
    valid_l3 <= valid_l2;
  end
  for (genvar b = 0; b < 4; b++) begin : g_bank_addr
    always_ff @(posedge clk) begin
      bank_reads[2*b+:2] <= 2'(b) - s_l1;
      cell_banks[2*b+:2] <= s_l2 + 2'(b);
    end
    logic [1:0] d;
    assign d = bank_reads[2*b+:2];
    assign bank_addr[b*BAW+:BAW] = d[1] ? (d[0] ? address[3*AW+2+:BAW] : address[2*AW+2+:BAW])
                                        : (d[0] ? address[AW+2+:BAW] : address[2+:BAW]);
  end
  logic [31:0] cells_l4;
  logic [31:0] cells_next;
  for (genvar d = 0; d < 4; d++) begin : g_cell
    logic [1:0] b;
    logic [7:0] from_bank;
    assign b = cell_banks[2*d+:2];
    assign from_bank = b[1] ? (b[0] ? bank_cell[24+:8] : bank_cell[16+:8])
                       : (b[0] ? bank_cell[8+:8] : bank_cell[0+:8]);
    assign cells_next[8*d+:8] = valid_l3[d] ? from_bank : 8'd0;
  end
  always_ff @(posedge clk) cells_l4 <= cells_next;
  logic unused;
  assign unused = ^{address[1:0], address[AW+1:AW], address[2*AW+1:2*AW], address[3*AW+1:3*AW]};
  delay_line #(.WIDTH(32), .DEPTH(PAD)) u_cells (
      .clk, .in(cells_l4), .out({cell_11, cell_01, cell_10, cell_00}));
  delay_line #(.WIDTH(2 * COORD_FRAC + 2 * COORD_W), .DEPTH(STAGE_CLOCKS)) u_pass (
      .clk, .in({sx[COORD_FRAC-1:0], sy[COORD_FRAC-1:0], dsx, dsy}),
      .out({frac_x, frac_y, dsx_out, dsy_out}));
endmodule
