`default_nettype none
// One bank of one replica of the pooled map memory: a true dual-port block RAM of WORDS words
// of CELLS cells each (byte enables). Port 0 writes from the stream while idle and reads for
// one search lane, port 1 reads for another. Reads are registered: a cell is out one clock
// after its word and cell select.
module pooled_bank #(
    parameter int CELLS = 1,  // cells per word: 1, 2 or 4
    parameter int WORDS = 8192,
    parameter int WAW = $clog2(WORDS),  // word address width (addresses past WORDS never read a cell that counts)
    parameter int SW = CELLS > 1 ? $clog2(CELLS) : 1
) (
    input  wire logic                 clk,
    input  wire logic                 wr_en,
    input  wire logic [      WAW-1:0] wr_word,
    input  wire logic [  8*CELLS-1:0] wr_data,
    input  wire logic [    CELLS-1:0] wr_keep,
    input  wire logic [      WAW-1:0] rd_word0,
    input  wire logic [       SW-1:0] rd_sel0,
    input  wire logic [      WAW-1:0] rd_word1,
    input  wire logic [       SW-1:0] rd_sel1,
    output logic      [          7:0] rd_cell0,
    output logic      [          7:0] rd_cell1
);
  logic [8*CELLS-1:0] mem[WORDS];
  logic [8*CELLS-1:0] q0, q1;
  logic [WAW-1:0] port0_word;
  assign port0_word = wr_en ? wr_word : rd_word0;
  always_ff @(posedge clk) begin
    for (int c = 0; c < CELLS; c++) begin
      if (wr_en && wr_keep[c]) mem[port0_word][8*c+:8] <= wr_data[8*c+:8];
    end
    q0 <= mem[port0_word];
  end
  always_ff @(posedge clk) q1 <= mem[rd_word1];

  generate
    if (CELLS == 1) begin : g_one
      assign rd_cell0 = q0;
      assign rd_cell1 = q1;
      logic unused;
      assign unused = ^{rd_sel0, rd_sel1};  // one cell per word: nothing to select
    end else begin : g_select
      logic [SW-1:0] sel0_q, sel1_q;
      always_ff @(posedge clk) begin
        sel0_q <= rd_sel0;
        sel1_q <= rd_sel1;
      end
      assign rd_cell0 = q0[8*sel0_q+:8];
      assign rd_cell1 = q1[8*sel1_q+:8];
    end
  endgenerate
endmodule
`default_nettype wire
