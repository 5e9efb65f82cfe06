// A register chain: `out` is `in` from DEPTH clocks earlier (DEPTH >= 0; 0: out = in, clk
// unused). Pads a pipelined unit to its stage's clocks and carries values that later stages
// need.
module delay_line #(
    parameter int WIDTH = 8,
    parameter int DEPTH = 1
) (
    input  logic             clk,
    input  logic [WIDTH-1:0] in,
    output logic [WIDTH-1:0] out
);
  generate
    if (DEPTH < 0) begin : g_bad_depth
      ERROR_delay_line_depth_must_not_be_negative u_error ();
    end else if (DEPTH == 0) begin : g_none
      assign out = in;
      logic unused;
      assign unused = clk;
    end else if (DEPTH == 1) begin : g_one
      always_ff @(posedge clk) out <= in;
    end else begin : g_chain
      logic [WIDTH*DEPTH-1:0] chain;
      always_ff @(posedge clk) chain <= {chain[WIDTH*(DEPTH-1)-1:0], in};
      assign out = chain[WIDTH*DEPTH-1-:WIDTH];
    end
  endgenerate
endmodule
