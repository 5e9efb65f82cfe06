// The local map memory of the one-point-per-clock configuration: the four cells of a bilinear
// read in one clock. Cells alternate between two banks by address parity, so the pair (A, A + 1)
// of each map row always falls in different banks; each bank is a true dual-port block RAM whose
// two ports serve the two rows. A bank word holds the bank's cells 4w + b and 4w + 2 + b, so one
// stream beat (cells 4w .. 4w + 3) writes one word of each bank.
module map_memory_banked #(
    parameter int MAP_BYTES = 262144,
    parameter int AW = $clog2(MAP_BYTES)
) (
    input  logic          clk,
    input  logic          wr_en,
    input  logic [AW-3:0] wr_word,
    input  logic [  31:0] wr_data,
    input  logic [   3:0] wr_keep,
    input  logic [AW-1:0] rd_row0,   // A00; A10 = A00 + 1
    input  logic [AW-1:0] rd_row1,   // A01; A11 = A01 + 1
    output logic [   7:0] cell_00,   // one clock after the addresses
    output logic [   7:0] cell_10,
    output logic [   7:0] cell_01,
    output logic [   7:0] cell_11
);
  logic [AW-1:0] row0_next, row1_next;
  assign row0_next = rd_row0 + 1'b1;
  assign row1_next = rd_row1 + 1'b1;
  // Per row, the address of the pair that falls in the even bank and the one in the odd bank.
  logic [AW-1:0] row0_even, row0_odd, row1_even, row1_odd;
  assign row0_even = rd_row0[0] ? row0_next : rd_row0;
  assign row0_odd = rd_row0[0] ? rd_row0 : row0_next;
  assign row1_even = rd_row1[0] ? row1_next : rd_row1;
  assign row1_odd = rd_row1[0] ? rd_row1 : row1_next;

  logic [7:0] row0_even_cell, row0_odd_cell, row1_even_cell, row1_odd_cell;
  map_memory_bank #(.MAP_BYTES(MAP_BYTES), .AW(AW)) u_even (
      .clk, .wr_en, .wr_word, .wr_data({wr_data[23:16], wr_data[7:0]}),
      .wr_keep({wr_keep[2], wr_keep[0]}), .rd_addr0(row0_even), .rd_addr1(row1_even),
      .rd_cell0(row0_even_cell), .rd_cell1(row1_even_cell));
  map_memory_bank #(.MAP_BYTES(MAP_BYTES), .AW(AW)) u_odd (
      .clk, .wr_en, .wr_word, .wr_data({wr_data[31:24], wr_data[15:8]}),
      .wr_keep({wr_keep[3], wr_keep[1]}), .rd_addr0(row0_odd), .rd_addr1(row1_odd),
      .rd_cell0(row0_odd_cell), .rd_cell1(row1_odd_cell));

  logic parity0_q, parity1_q;
  always_ff @(posedge clk) begin
    parity0_q <= rd_row0[0];
    parity1_q <= rd_row1[0];
  end
  assign cell_00 = parity0_q ? row0_odd_cell : row0_even_cell;
  assign cell_10 = parity0_q ? row0_even_cell : row0_odd_cell;
  assign cell_01 = parity1_q ? row1_odd_cell : row1_even_cell;
  assign cell_11 = parity1_q ? row1_even_cell : row1_odd_cell;
endmodule
