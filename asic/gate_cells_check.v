// Every simple gate asic/gate_cells.py maps, instantiated once, and some logic that synth turns
// into them: scripts/check-asic.sh proves the mapped netlist equivalent to this (equiv_simple),
// with the cells as their Liberty functions, for each library.
module gate_cells_check (
    input  wire [7:0] a,
    input  wire [7:0] b,
    input  wire [2:0] s,
    output wire [7:0] y,
    output wire       lt,
    output wire [11:0] g
);
  assign y  = s[0] ? a + b : (s[1] ? a ^ ~b : (a & b) | {8{s[2]}});
  assign lt = a < b;
  \$_BUF_ g0 (.A(a[0]), .Y(g[0]));
  \$_NOT_ g1 (.A(a[1]), .Y(g[1]));
  \$_AND_ g2 (.A(a[2]), .B(b[2]), .Y(g[2]));
  \$_NAND_ g3 (.A(a[3]), .B(b[3]), .Y(g[3]));
  \$_OR_ g4 (.A(a[4]), .B(b[4]), .Y(g[4]));
  \$_NOR_ g5 (.A(a[5]), .B(b[5]), .Y(g[5]));
  \$_XOR_ g6 (.A(a[6]), .B(b[6]), .Y(g[6]));
  \$_XNOR_ g7 (.A(a[7]), .B(b[7]), .Y(g[7]));
  \$_ANDNOT_ g8 (.A(a[0]), .B(b[0]), .Y(g[8]));
  \$_ORNOT_ g9 (.A(a[1]), .B(b[1]), .Y(g[9]));
  \$_MUX_ g10 (.A(a[2]), .B(b[2]), .S(s[0]), .Y(g[10]));
  \$_NMUX_ g11 (.A(a[3]), .B(b[3]), .S(s[1]), .Y(g[11]));
endmodule
