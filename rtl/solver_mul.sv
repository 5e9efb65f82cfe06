// A signed product a * b of any width from partial products that each fit one DSP48E1 (25 x 18
// bits signed), every partial product registered (MREG/PREG), so that no multiply shares a clock
// with what uses it. The operand on the 25-bit port is cut into 24-bit unsigned chunks and a
// signed top chunk, the other into 17-bit chunks likewise; the operands go to the ports that need
// fewer partial products. `product` is the sum of the registered partial products (its adders
// belong to the clock after the multiply): a * b of the clock before, exact (AW + BW bits).
module solver_mul #(
    parameter int AW = 18,
    parameter int BW = 18
) (
    input  logic                    clk,
    input  logic signed [   AW-1:0] a,
    input  logic signed [   BW-1:0] b,
    output logic signed [AW+BW-1:0] product
);
  localparam int PA = 25;  // DSP48E1 ports (signed)
  localparam int PB = 18;
  // Chunks of a W-bit operand on a P-bit port: P - 1 unsigned bits each, the top one signed.
  function automatic int chunks(input int w, input int p);
    chunks = w <= p ? 1 : 1 + (w - p + p - 2) / (p - 1);
  endfunction
  localparam bit SWAP = chunks(BW, PA) * chunks(AW, PB) < chunks(AW, PA) * chunks(BW, PB);
  localparam int XW = SWAP ? BW : AW;  // on the 25-bit port
  localparam int YW = SWAP ? AW : BW;  // on the 18-bit port
  localparam int NX = chunks(XW, PA);
  localparam int NY = chunks(YW, PB);
  localparam int PW = AW + BW;
  localparam int MW = PA + PB;  // a partial product

  logic signed [XW-1:0] x;
  logic signed [YW-1:0] y;
  generate
    if (SWAP) begin : g_swap
      assign x = b;
      assign y = a;
    end else begin : g_keep
      assign x = a;
      assign y = b;
    end
  endgenerate

  logic [NX*PA-1:0] xc;
  logic [NY*PB-1:0] yc;
  for (genvar i = 0; i < NX; i++) begin : g_x
    if (i < NX - 1) begin : g_low
      assign xc[i*PA+:PA] = {1'b0, x[i*(PA-1)+:PA-1]};
    end else begin : g_top
      assign xc[i*PA+:PA] = PA'($signed(x[XW-1:i*(PA-1)]));
    end
  end
  for (genvar j = 0; j < NY; j++) begin : g_y
    if (j < NY - 1) begin : g_low
      assign yc[j*PB+:PB] = {1'b0, y[j*(PB-1)+:PB-1]};
    end else begin : g_top
      assign yc[j*PB+:PB] = PB'($signed(y[YW-1:j*(PB-1)]));
    end
  end

  logic [NX*NY*MW-1:0] partial;
  for (genvar i = 0; i < NX; i++) begin : g_pi
    for (genvar j = 0; j < NY; j++) begin : g_pj
      always_ff @(posedge clk)
        partial[(i*NY+j)*MW+:MW] <= $signed(xc[i*PA+:PA]) * $signed(yc[j*PB+:PB]);
    end
  end
  always_comb begin
    product = '0;
    for (int i = 0; i < NX; i++) begin
      for (int j = 0; j < NY; j++) begin
        product = product + (PW'($signed(partial[(i*NY+j)*MW+:MW])) <<< (i * (PA - 1) + j * (PB - 1)));
      end
    end
  end
endmodule
