// Test harness (not part of the design): map_memory_parity with LANES map_read_parity units, one
// per read port, as fine_lanes connects them, so that tests/rtl/rtl_fine_lanes_test.cpp can
// compare every lane's four cells with accel::FixedPointDatapath::map_read_controller. Lane l's
// signals are at [l W +: W] of each port (W the signal's width).
module map_parity_harness #(
    parameter int MAP_BYTES = 262144,
    parameter int LANES = 4,
    parameter int COORD_W = 24,
    parameter int COORD_FRAC = 8,
    localparam int AW = $clog2(MAP_BYTES)
) (
    input  logic                      clk,
    input  logic [              31:0] row_len,
    input  logic [              31:0] rows,
    input  logic                      wr_en,
    input  logic [            AW-3:0] wr_word,
    input  logic [              31:0] wr_data,
    input  logic [               3:0] wr_keep,
    input  logic [ LANES*COORD_W-1:0] sx,
    input  logic [ LANES*COORD_W-1:0] sy,
    input  logic [ LANES*COORD_W-1:0] dsx,
    input  logic [ LANES*COORD_W-1:0] dsy,
    output logic [        LANES*32-1:0] cells,  // {cell_11, cell_01, cell_10, cell_00} per lane
    output logic [LANES*COORD_FRAC-1:0] frac_x,
    output logic [LANES*COORD_FRAC-1:0] frac_y,
    output logic [ LANES*COORD_W-1:0] dsx_out,
    output logic [ LANES*COORD_W-1:0] dsy_out
);
  localparam int BAW = AW - 2;
  logic [4*LANES*BAW-1:0] bank_addr;
  logic [4*LANES*8-1:0] bank_cell;
  map_memory_parity #(.MAP_BYTES(MAP_BYTES), .AW(AW), .PORTS(LANES)) u_map (
      .clk, .row_len, .wr_en, .wr_word, .wr_data, .wr_keep,
      .rd_addr(bank_addr), .rd_cell(bank_cell));
  for (genvar l = 0; l < LANES; l++) begin : g_lane
    map_read_parity #(
        .REGISTERED_PRODUCTS(1), .STAGE_CLOCKS(6), .COORD_W(COORD_W), .COORD_FRAC(COORD_FRAC),
        .MAP_BYTES(MAP_BYTES), .AW(AW)
    ) u_read (
        .clk, .row_len, .rows,
        .sx(sx[COORD_W*l+:COORD_W]), .sy(sy[COORD_W*l+:COORD_W]),
        .dsx(dsx[COORD_W*l+:COORD_W]), .dsy(dsy[COORD_W*l+:COORD_W]),
        .bank_addr(bank_addr[4*BAW*l+:4*BAW]), .bank_cell(bank_cell[32*l+:32]),
        .cell_00(cells[32*l+:8]), .cell_10(cells[32*l+8+:8]), .cell_01(cells[32*l+16+:8]),
        .cell_11(cells[32*l+24+:8]),
        .frac_x(frac_x[COORD_FRAC*l+:COORD_FRAC]), .frac_y(frac_y[COORD_FRAC*l+:COORD_FRAC]),
        .dsx_out(dsx_out[COORD_W*l+:COORD_W]), .dsy_out(dsy_out[COORD_W*l+:COORD_W]));
  end
endmodule
