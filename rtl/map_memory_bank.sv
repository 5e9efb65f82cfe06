// One bank of the banked map memory: the cells whose address has one parity b, two per 16-bit
// word (cells 4w + b and 4w + 2 + b). A true dual-port block RAM: port 0 writes from the
// stream while idle and reads the cell of the lower map row, port 1 reads the upper row.
module map_memory_bank #(
    parameter int MAP_BYTES = 262144,
    parameter int AW = $clog2(MAP_BYTES)
) (
    input  logic          clk,
    input  logic          wr_en,
    input  logic [AW-3:0] wr_word,
    input  logic [  15:0] wr_data,   // the bank's two cells of the stream beat
    input  logic [   1:0] wr_keep,
    input  logic [AW-1:0] rd_addr0,
    input  logic [AW-1:0] rd_addr1,
    output logic [   7:0] rd_cell0,  // one clock after the addresses
    output logic [   7:0] rd_cell1
);
  logic [15:0] mem[MAP_BYTES/4];
  logic [15:0] q0, q1;
  logic lane0_q, lane1_q;
  logic [AW-3:0] port0_addr;
  assign port0_addr = wr_en ? wr_word : rd_addr0[AW-1:2];
  always_ff @(posedge clk) begin
    if (wr_en && wr_keep[0]) mem[port0_addr][7:0] <= wr_data[7:0];
    if (wr_en && wr_keep[1]) mem[port0_addr][15:8] <= wr_data[15:8];
    q0 <= mem[port0_addr];
    lane0_q <= rd_addr0[1];
  end
  always_ff @(posedge clk) begin
    q1 <= mem[rd_addr1[AW-1:2]];
    lane1_q <= rd_addr1[1];
  end
  assign rd_cell0 = lane0_q ? q0[15:8] : q0[7:0];
  assign rd_cell1 = lane1_q ? q1[15:8] : q1[7:0];
  // Bit 0 selects the bank, which this bank's addresses already have.
  logic unused;
  assign unused = rd_addr0[0] ^ rd_addr1[0];
endmodule
