`default_nettype none
// The whole-match search's scan memory: one bank of distributed RAM per search lane, bank l
// holding points l, l + LANES, l + 2 LANES, ... (point k at index k / LANES of bank k mod
// LANES). Written one point at a time (the stream sink writes point k when both of its words
// have arrived); read asynchronously, every bank at the same index, so that the lanes take
// points j LANES .. j LANES + LANES - 1 together.
module point_banks #(
    parameter int LANES = 8,
    parameter int SCAN_POINTS = 512,
    parameter int COORD_W = 24,
    parameter int PA = $clog2(SCAN_POINTS),
    parameter int DEPTH = (SCAN_POINTS + LANES - 1) / LANES,  // points per bank
    parameter int JW = DEPTH > 1 ? $clog2(DEPTH) : 1
) (
    input  wire logic                         clk,
    input  wire logic                         wr_en,
    input  wire logic [               PA-1:0] wr_addr,
    input  wire logic [        2*COORD_W-1:0] wr_point,  // {x, y}
    input  wire logic [               JW-1:0] rd_index,
    output logic      [LANES*2*COORD_W-1:0]   rd_points  // lane l's {x, y} at [l*2*COORD_W +: 2*COORD_W]
);
  localparam int LW = LANES > 1 ? $clog2(LANES) : 1;
  localparam bit POWER_OF_TWO = (LANES & (LANES - 1)) == 0;

  // The bank and the index of point k: bit fields when LANES is a power of two, otherwise a
  // table (a function of the PA address bits).
  logic [LW-1:0] wr_lane;
  logic [JW-1:0] wr_index;
  generate
    if (LANES == 1) begin : g_one
      assign wr_lane = '0;
      assign wr_index = JW'(wr_addr);
    end else if (POWER_OF_TWO) begin : g_bits
      assign wr_lane = wr_addr[LW-1:0];
      assign wr_index = JW'(wr_addr >> LW);
    end else begin : g_table
      always_comb begin
        wr_lane = '0;
        wr_index = '0;
        for (int k = 0; k < SCAN_POINTS; k++) begin
          if (wr_addr == PA'(k)) begin
            wr_lane = LW'(k % LANES);
            wr_index = JW'(k / LANES);
          end
        end
      end
    end
  endgenerate

  for (genvar l = 0; l < LANES; l++) begin : g_bank
    logic [2*COORD_W-1:0] mem[DEPTH];
    always_ff @(posedge clk) begin
      if (wr_en && wr_lane == LW'(l)) mem[wr_index] <= wr_point;
    end
    assign rd_points[l*2*COORD_W+:2*COORD_W] = mem[rd_index];
  end
endmodule
`default_nettype wire
