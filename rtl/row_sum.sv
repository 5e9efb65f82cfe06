`default_nettype none
// The lanes' sum of a row of candidates: for each position p, the sum of the LANES cells the
// lanes read for it (each already 0 where it does not count). Two clocks: the lanes in pairs
// (the two lanes of a pooled-map replica, registered with their alignment, stage 7 -> 8), then
// a balanced tree of the pairs (stage 8 -> 9). Sums of cells need no saturation: LANES x 255
// fits SUM_W bits.
module row_sum #(
    parameter int LANES = 8,
    parameter int POSITIONS = 7,
    parameter int SUM_W = 8 + $clog2(LANES)
) (
    input  wire logic                         clk,
    input  wire logic [LANES*POSITIONS*8-1:0] cells,  // lane l, position p: [(l*POSITIONS+p)*8 +: 8]
    output logic      [POSITIONS*SUM_W-1:0]   sums    // two clocks later
);
  localparam int PAIRS = (LANES + 1) / 2;
  localparam int LEAVES = PAIRS > 1 ? 1 << $clog2(PAIRS) : 1;  // the tree padded to a power of two
  localparam int PAIR_W = 9;

  for (genvar p = 0; p < POSITIONS; p++) begin : g_position
    // Stage 8: the pairs.
    logic [PAIRS*PAIR_W-1:0] pair;
    for (genvar j = 0; j < PAIRS; j++) begin : g_pair
      logic [PAIR_W-1:0] pair_next;
      if (2 * j + 1 < LANES) begin : g_two
        assign pair_next = {1'b0, cells[((2*j)*POSITIONS+p)*8+:8]} +
                           {1'b0, cells[((2*j+1)*POSITIONS+p)*8+:8]};
      end else begin : g_single
        assign pair_next = {1'b0, cells[((2*j)*POSITIONS+p)*8+:8]};
      end
      always_ff @(posedge clk) pair[j*PAIR_W+:PAIR_W] <= pair_next;
    end
    // Stage 9: the tree, node i = node 2i + node 2i + 1 (leaves LEAVES .. 2 LEAVES - 1, the
    // pairs and zeros; node 0 unused), worked out from the leaves up.
    logic [2*LEAVES*SUM_W-1:0] node;
    always_comb begin
      node = '0;
      for (int i = 0; i < PAIRS; i++) node[(LEAVES+i)*SUM_W+:SUM_W] = SUM_W'(pair[i*PAIR_W+:PAIR_W]);
      for (int i = LEAVES - 1; i >= 1; i--) begin
        node[i*SUM_W+:SUM_W] = node[(2*i)*SUM_W+:SUM_W] + node[(2*i+1)*SUM_W+:SUM_W];
      end
    end
    logic unused;
    assign unused = ^node[SUM_W-1:0];
    always_ff @(posedge clk) sums[p*SUM_W+:SUM_W] <= node[SUM_W+:SUM_W];  // the root, node 1
  end
endmodule
`default_nettype wire
