// The local map memory of the paper configuration: 32-bit words with byte enables (the stream
// writes a beat of four cells per clock) and one read port that returns one cell per clock.
// Block RAM: no reset on the array, registered read.
module map_memory_single #(
    parameter int MAP_BYTES = 262144,
    parameter int AW = $clog2(MAP_BYTES)  // byte address width
) (
    input  logic          clk,
    input  logic          wr_en,
    input  logic [AW-3:0] wr_word,
    input  logic [  31:0] wr_data,
    input  logic [   3:0] wr_keep,
    input  logic [AW-1:0] rd_addr,  // cell (byte) address
    output logic [   7:0] rd_cell   // the cell at rd_addr one clock earlier
);
  localparam int WORDS = MAP_BYTES / 4;
  logic [31:0] mem[WORDS];
  logic [31:0] word_q;
  logic [ 1:0] lane_q;
  // One port: the stream writes only while the datapath is idle, so the address is shared.
  logic [AW-3:0] word_addr;
  assign word_addr = wr_en ? wr_word : rd_addr[AW-1:2];
  always_ff @(posedge clk) begin
    for (int k = 0; k < 4; k++) begin
      if (wr_en && wr_keep[k]) mem[word_addr][8*k+:8] <= wr_data[8*k+:8];
    end
    word_q <= mem[word_addr];
    lane_q <= rd_addr[1:0];
  end
  assign rd_cell = word_q[8*lane_q+:8];
endmodule
