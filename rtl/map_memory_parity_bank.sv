// One bank of the parity-banked map memory (map_memory_parity): one cell per word, a true
// dual-port block RAM. Port 0 writes a stream beat's cell while idle and otherwise reads for the
// even lane of its copy; port 1 reads for the odd lane. Reads are registered: a cell comes one
// clock after its address.
module map_memory_parity_bank #(
    parameter int DEPTH = 65536,
    parameter int BAW = $clog2(DEPTH)
) (
    input  logic           clk,
    input  logic           wr_en,
    input  logic [BAW-1:0] wr_addr,
    input  logic [    7:0] wr_cell,
    input  logic [BAW-1:0] rd_addr0,
    input  logic [BAW-1:0] rd_addr1,
    output logic [    7:0] rd_cell0,
    output logic [    7:0] rd_cell1
);
  logic [7:0] mem[DEPTH];
  logic [BAW-1:0] port0_addr;
  assign port0_addr = wr_en ? wr_addr : rd_addr0;
  always_ff @(posedge clk) begin
    if (wr_en) mem[port0_addr] <= wr_cell;
    rd_cell0 <= mem[port0_addr];
  end
  always_ff @(posedge clk) rd_cell1 <= mem[rd_addr1];
endmodule
