// A register chain: `out` is `in` from DEPTH clocks earlier (DEPTH >= 1). Pads a pipelined unit
// to its stage's clocks and carries values that later stages need.
module delay_line #(
    parameter int WIDTH = 8,
    parameter int DEPTH = 1
) (
    input  logic             clk,
    input  logic [WIDTH-1:0] in,
    output logic [WIDTH-1:0] out
);
  generate
    if (DEPTH == 1) begin : g_one
      always_ff @(posedge clk) out <= in;
    end else begin : g_chain
      logic [WIDTH*DEPTH-1:0] chain;
      always_ff @(posedge clk) chain <= {chain[WIDTH*(DEPTH-1)-1:0], in};
      assign out = chain[WIDTH*DEPTH-1-:WIDTH];
    end
  endgenerate
endmodule
