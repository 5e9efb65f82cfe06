// Subtask 2, the grid map read controller (Figure 12b) with the local map memory: the integer
// cell (x0, y0) of S_i, the addresses of the four cells around it (eqs. 5-8: A00 = y0 row_len +
// x0, A10 = A00 + 1, A01 = A00 + row_len, A11 = A00 + row_len + 1) and their values. A cell whose
// column or row lies outside the map reads 0, the out-of-map rule of both engines. The
// fractional parts of S_i (the interpolation weights) and dS_i/dtheta pass through to the
// later subtasks.
//
// INITIATION_INTERVAL = 1: banked memory, the four cells in one clock, six register levels.
// INITIATION_INTERVAL >= 6: one read port, one cell per clock, outputs at slot_end.
// REGISTERED_PRODUCTS = 1: the product y0 row_len is registered before x0 is added (pipelined:
// in a level that only padded the unit to its six clocks; shared: A00 is added in the clock of
// its read).
module map_read_controller #(
    parameter int INITIATION_INTERVAL = 6,
    parameter int REGISTERED_PRODUCTS = 0,
    parameter int STAGE_CLOCKS = 6,  // register levels when pipelined
    parameter int COORD_W = 24,
    parameter int COORD_FRAC = 8,
    parameter int MAP_BYTES = 262144,
    parameter int AW = $clog2(MAP_BYTES),
    parameter int PH_W = 3
) (
    input  logic                      clk,
    input  logic [          PH_W-1:0] ph,
    input  logic                      slot_end,
    // map size registers (fixed while busy)
    input  logic [              31:0] row_len,
    input  logic [              31:0] rows,
    // memory write port (the stream sink, while idle)
    input  logic                      wr_en,
    input  logic [            AW-3:0] wr_word,
    input  logic [              31:0] wr_data,
    input  logic [               3:0] wr_keep,
    // from subtask 1
    input  logic signed [  COORD_W-1:0] sx,
    input  logic signed [  COORD_W-1:0] sy,
    input  logic signed [  COORD_W-1:0] dsx,
    input  logic signed [  COORD_W-1:0] dsy,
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
  // Pipelined: the product (when registered), A00, the row addresses, the memory, the cells,
  // then delay to STAGE_CLOCKS (at least one level, so that the cells leave a register).
  localparam int LEVELS = (REGISTERED ? 1 : 0) + 4;
  localparam int PAD = STAGE_CLOCKS - LEVELS;
  generate
    if (INITIATION_INTERVAL == 1 && PAD < 1) begin : g_bad_levels
      ERROR_map_read_controller_levels_must_fit_its_stage_clocks u_error ();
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

  // A00 modulo the memory size: exact whenever the cell is inside the map, and the others are
  // masked.
  logic [AW-1:0] x0_addr, len_addr, base_next;
  generate
    if (AW > XW) begin : g_extend
      assign x0_addr = {{(AW - XW) {x0[XW-1]}}, x0};
    end else begin : g_truncate
      assign x0_addr = x0[AW-1:0];
    end
  endgenerate
  assign len_addr = row_len[AW-1:0];
  // Signed y0 times the unsigned row length, of which the address keeps the low bits.
  logic signed [XW+AW:0] row_start;
  assign row_start = y0 * $signed({1'b0, len_addr});
  logic unused_row_start;
  assign unused_row_start = ^row_start[XW+AW:AW];
  // A00 from the product of this clock, or from the product registered the clock before (with
  // x0 of that clock: x0 and the masks wait with it when pipelined). These registers are written
  // here rather than as delay_lines: Yosys 0.23's synth_xilinx keeps the hierarchy, and a module
  // boundary between the product, these registers and the add of x0 stops the DSP48E1 from
  // absorbing them (into its registers and post-adder), which puts them in the fabric.
  logic [AW-1:0] product_q;
  generate
    if (REGISTERED) begin : g_registered
      always_ff @(posedge clk) product_q <= row_start[AW-1:0];
    end else begin : g_combinational
      assign product_q = row_start[AW-1:0];
    end
  endgenerate

  logic [AW-1:0] base;
  logic v00, v10, v01, v11;

  generate
    if (INITIATION_INTERVAL == 1) begin : g_parallel
      // Level 1: A00 and the masks; level 2: the row addresses; level 3: the memory; level 4: the
      // cells; levels 5 and 6: delay to the stage's six clocks. Registered products: level 1 the
      // product (x0 and the masks beside it), levels 2-5 as levels 1-4 before, level 6 delay.
      logic [AW-1:0] row0, row1, x0_l0;
      logic [3:0] valid_l0;
      if (REGISTERED) begin : g_wait
        always_ff @(posedge clk) begin
          x0_l0 <= x0_addr;
          valid_l0 <= {in_x0 & in_y0, in_x1 & in_y0, in_x0 & in_y1, in_x1 & in_y1};
        end
      end else begin : g_now
        assign x0_l0 = x0_addr;
        assign valid_l0 = {in_x0 & in_y0, in_x1 & in_y0, in_x0 & in_y1, in_x1 & in_y1};
      end
      assign base_next = product_q + x0_l0;
      logic [3:0] valid_l2, valid_l3;
      logic [7:0] m00, m10, m01, m11;
      map_memory_banked #(.MAP_BYTES(MAP_BYTES), .AW(AW)) u_memory (
          .clk, .wr_en, .wr_word, .wr_data, .wr_keep,
          .rd_row0(row0), .rd_row1(row1),
          .cell_00(m00), .cell_10(m10), .cell_01(m01), .cell_11(m11));
      logic [31:0] cells_l4;
      always_ff @(posedge clk) begin
        base <= base_next;
        {v00, v10, v01, v11} <= valid_l0;
        row0 <= base;
        row1 <= base + len_addr;
        valid_l2 <= {v00, v10, v01, v11};
        valid_l3 <= valid_l2;
        cells_l4 <= {valid_l3[3] ? m00 : 8'd0, valid_l3[2] ? m10 : 8'd0,
                     valid_l3[1] ? m01 : 8'd0, valid_l3[0] ? m11 : 8'd0};
      end
      delay_line #(.WIDTH(32), .DEPTH(PAD)) u_cells (
          .clk, .in(cells_l4), .out({cell_00, cell_10, cell_01, cell_11}));
      delay_line #(.WIDTH(2 * COORD_FRAC + 2 * COORD_W), .DEPTH(STAGE_CLOCKS)) u_pass (
          .clk, .in({sx[COORD_FRAC-1:0], sy[COORD_FRAC-1:0], dsx, dsy}),
          .out({frac_x, frac_y, dsx_out, dsy_out}));
      logic unused;
      assign unused = ^{ph, slot_end};  // the pipelined datapath has no slots
    end else begin : g_shared
      // Clock 0: A00 and the masks; clocks 1-4 read A00, A10, A01, A11 through the one port;
      // each cell arrives a clock after its read. From clock 4 on the address stays at A11, so
      // its cell is still on the port at slot_end for any longer interval. Registered products:
      // clock 0 the product, A00 added in clock 1 for its read and kept.
      logic [AW-1:0] rd_addr, a00;
      logic [7:0] rd_cell;
      logic [7:0] c00, c10, c01;
      assign base_next = product_q + x0_addr;
      assign a00 = REGISTERED ? base_next : base;
      always_comb begin
        case (ph)
          PH_W'(1): rd_addr = a00;
          PH_W'(2): rd_addr = base + 1'b1;
          PH_W'(3): rd_addr = base + len_addr;
          default:  rd_addr = base + len_addr + 1'b1;
        endcase
      end
      map_memory_single #(.MAP_BYTES(MAP_BYTES), .AW(AW)) u_memory (
          .clk, .wr_en, .wr_word, .wr_data, .wr_keep, .rd_addr, .rd_cell);
      always_ff @(posedge clk) begin
        if (ph == PH_W'(REGISTERED ? 1 : 0)) base <= base_next;
        if (ph == PH_W'(0)) begin
          {v00, v10, v01, v11} <= {in_x0 & in_y0, in_x1 & in_y0, in_x0 & in_y1, in_x1 & in_y1};
        end
        if (ph == PH_W'(2)) c00 <= v00 ? rd_cell : 8'd0;
        if (ph == PH_W'(3)) c10 <= v10 ? rd_cell : 8'd0;
        if (ph == PH_W'(4)) c01 <= v01 ? rd_cell : 8'd0;
        if (slot_end) begin
          cell_00 <= c00;
          cell_10 <= c10;
          cell_01 <= c01;
          cell_11 <= v11 ? rd_cell : 8'd0;
          frac_x <= sx[COORD_FRAC-1:0];
          frac_y <= sy[COORD_FRAC-1:0];
          dsx_out <= dsx;
          dsy_out <= dsy;
        end
      end
    end
  endgenerate
endmodule
