// The scan memory: one word of two coordinates (x, y) per point. Simple dual-port block RAM: the
// stream writes, the pipeline control reads (registered, with enable, so a point stays on the
// port for its whole slot).
module point_memory #(
    parameter int SCAN_POINTS = 512,
    parameter int COORD_W = 24,
    parameter int PA = $clog2(SCAN_POINTS)
) (
    input  logic                   clk,
    input  logic                   wr_en,
    input  logic [         PA-1:0] wr_addr,
    input  logic [2*COORD_W-1:0]   wr_point,  // {x, y}
    input  logic                   rd_en,
    input  logic [         PA-1:0] rd_addr,
    output logic [2*COORD_W-1:0]   rd_point
);
  logic [2*COORD_W-1:0] mem[SCAN_POINTS];
  always_ff @(posedge clk) begin
    if (wr_en) mem[wr_addr] <= wr_point;
  end
  always_ff @(posedge clk) begin
    if (rd_en) rd_point <= mem[rd_addr];
  end
endmodule
