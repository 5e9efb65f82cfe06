// sin and cos of the pose angle (the angle calculator of the preprocessing module): CORDIC in
// rotation mode, one micro-rotation per clock, bit for bit accel::Cordic.
//
// start (one clock) -> the angle is folded into [-pi/2, pi/2] and the start vector (K, 0) loaded
// -> ITERATIONS micro-rotations -> the fold is undone, x and y rounded and saturated to the
// output format. sin_out / cos_out are valid from ITERATIONS + 2 clocks after start and hold
// until the next start; `finishing` is high in the last of those clocks.
module cordic #(
    parameter int SINCOS_BITS = 15,  // output width, s0.(SINCOS_BITS - 1)
    parameter int ITERATIONS  = 14,
    parameter int ANGLE_FRAC  = 17   // fractional bits of the angle (radians), range [-4, 4)
) (
    input  logic                          clk,
    input  logic                          rst,
    input  logic                          start,
    input  logic signed [ANGLE_FRAC+2:0]  angle,
    output logic signed [SINCOS_BITS-1:0] sin_out,
    output logic signed [SINCOS_BITS-1:0] cos_out,
    output logic                          finishing
);
  localparam int OF = SINCOS_BITS - 1;  // output fractional bits
  localparam int IF = OF + 2;  // x, y: two guard bits
  localparam int XW = IF + 3;  // |x|, |y| stay below 2
  localparam int ZW = ANGLE_FRAC + 4;  // |z| stays below pi/2 + atan(1)
  localparam int SW = $clog2(ITERATIONS + 1);

  // Constants in 62 fractional bits, rounded here to the widths in use. Exact enough: for every
  // width the model allows, the rounded values equal the model's double-precision ones.
  function automatic logic [63:0] atan_q62(input int i);  // atan(2^-i)
    case (i)
      0: atan_q62 = 64'h3243f6a8885a308d;
      1: atan_q62 = 64'h1dac670561bb4f69;
      2: atan_q62 = 64'h0fadbafc96406eb1;
      3: atan_q62 = 64'h07f56ea6ab0bdb72;
      4: atan_q62 = 64'h03feab76e59fbd39;
      5: atan_q62 = 64'h01ffd55bba97624b;
      6: atan_q62 = 64'h00fffaaadddb94d6;
      7: atan_q62 = 64'h007fff5556eeea5d;
      8: atan_q62 = 64'h003fffeaaab7776e;
      9: atan_q62 = 64'h001ffffd5555bbbc;
      10: atan_q62 = 64'h000fffffaaaaadde;
      11: atan_q62 = 64'h0007fffff555556f;
      12: atan_q62 = 64'h0003fffffeaaaaab;
      13: atan_q62 = 64'h0001ffffffd55555;
      14: atan_q62 = 64'h0000fffffffaaaab;
      15: atan_q62 = 64'h00007fffffff5555;
      16: atan_q62 = 64'h00003fffffffeaab;
      17: atan_q62 = 64'h00001ffffffffd55;
      18: atan_q62 = 64'h00000fffffffffab;
      19: atan_q62 = 64'h000007fffffffff5;
      20: atan_q62 = 64'h000003ffffffffff;
      21: atan_q62 = 64'h0000020000000000;
      22: atan_q62 = 64'h0000010000000000;
      23: atan_q62 = 64'h0000008000000000;
      24: atan_q62 = 64'h0000004000000000;
      25: atan_q62 = 64'h0000002000000000;
      26: atan_q62 = 64'h0000001000000000;
      27: atan_q62 = 64'h0000000800000000;
      28: atan_q62 = 64'h0000000400000000;
      29: atan_q62 = 64'h0000000200000000;
      30: atan_q62 = 64'h0000000100000000;
      31: atan_q62 = 64'h0000000080000000;
      32: atan_q62 = 64'h0000000040000000;
      33: atan_q62 = 64'h0000000020000000;
      34: atan_q62 = 64'h0000000010000000;
      35: atan_q62 = 64'h0000000008000000;
      36: atan_q62 = 64'h0000000004000000;
      37: atan_q62 = 64'h0000000002000000;
      38: atan_q62 = 64'h0000000001000000;
      39: atan_q62 = 64'h0000000000800000;
      default: atan_q62 = 64'h0;
    endcase
  endfunction
  function automatic logic [63:0] gain_q62(input int n);  // prod_{i<n} cos(atan(2^-i))
    case (n)
      1: gain_q62 = 64'h2d413cccfe779921;
      2: gain_q62 = 64'h287a26c490921db6;
      3: gain_q62 = 64'h2744c374daf46d30;
      4: gain_q62 = 64'h26f72283bd67fbdb;
      5: gain_q62 = 64'h26e3b58305ddeb19;
      6: gain_q62 = 64'h26ded9f57b2c3e7b;
      7: gain_q62 = 64'h26dda30d3e4fd186;
      8: gain_q62 = 64'h26dd5552e1641def;
      9: gain_q62 = 64'h26dd41e4454da117;
      10: gain_q62 = 64'h26dd3d089dfa47c8;
      11: gain_q62 = 64'h26dd3bd1b42095cf;
      12: gain_q62 = 64'h26dd3b83f9a9db96;
      13: gain_q62 = 64'h26dd3b708b0c282c;
      14: gain_q62 = 64'h26dd3b6baf64bb04;
      15: gain_q62 = 64'h26dd3b6a787adfb5;
      16: gain_q62 = 64'h26dd3b6a2ac068e1;
      17: gain_q62 = 64'h26dd3b6a1751cb2c;
      18: gain_q62 = 64'h26dd3b6a127623be;
      19: gain_q62 = 64'h26dd3b6a113f39e3;
      20: gain_q62 = 64'h26dd3b6a10f17f6c;
      21: gain_q62 = 64'h26dd3b6a10de10cf;
      22: gain_q62 = 64'h26dd3b6a10d93527;
      23: gain_q62 = 64'h26dd3b6a10d7fe3d;
      24: gain_q62 = 64'h26dd3b6a10d7b083;
      25: gain_q62 = 64'h26dd3b6a10d79d14;
      26: gain_q62 = 64'h26dd3b6a10d79839;
      27: gain_q62 = 64'h26dd3b6a10d79702;
      28: gain_q62 = 64'h26dd3b6a10d796b4;
      29: gain_q62 = 64'h26dd3b6a10d796a0;
      30: gain_q62 = 64'h26dd3b6a10d7969c;
      31: gain_q62 = 64'h26dd3b6a10d7969a;
      32: gain_q62 = 64'h26dd3b6a10d7969a;
      33: gain_q62 = 64'h26dd3b6a10d7969a;
      34: gain_q62 = 64'h26dd3b6a10d7969a;
      35: gain_q62 = 64'h26dd3b6a10d7969a;
      36: gain_q62 = 64'h26dd3b6a10d7969a;
      37: gain_q62 = 64'h26dd3b6a10d7969a;
      38: gain_q62 = 64'h26dd3b6a10d7969a;
      39: gain_q62 = 64'h26dd3b6a10d7969a;
      40: gain_q62 = 64'h26dd3b6a10d7969a;
      default: gain_q62 = 64'h0;
    endcase
  endfunction
  localparam logic [63:0] HALF_PI_Q62 = 64'h6487ed5110b4611a;

  function automatic logic [63:0] round_q62(input logic [63:0] v, input int frac);
    round_q62 = (v + (64'd1 << (61 - frac))) >> (62 - frac);
  endfunction

  localparam logic [63:0] HALF_PI_ROUNDED = round_q62(HALF_PI_Q62, ANGLE_FRAC);
  localparam logic [63:0] GAIN_ROUNDED = round_q62(gain_q62(ITERATIONS), IF);
  localparam logic signed [ZW-1:0] HALF_PI = ZW'(HALF_PI_ROUNDED);
  localparam logic signed [XW-1:0] GAIN = XW'(GAIN_ROUNDED);

  // atan(2^-i) for every micro-rotation, as one packed word per step.
  logic [ITERATIONS*ZW-1:0] atan_rom;
  for (genvar g = 0; g < ITERATIONS; g++) begin : g_atan
    localparam logic [63:0] ENTRY = round_q62(atan_q62(g), ANGLE_FRAC);
    assign atan_rom[g*ZW+:ZW] = ZW'(ENTRY);
  end

  // Fold: sin(a -+ pi) = -sin(a), cos(a -+ pi) = -cos(a).
  logic signed [ZW-1:0] angle_ext, folded;
  logic fold_negates;
  assign angle_ext = {angle[ANGLE_FRAC+2], angle};
  always_comb begin
    folded = angle_ext;
    fold_negates = 1'b0;
    if (angle_ext > HALF_PI) begin
      folded = angle_ext - (HALF_PI <<< 1);
      fold_negates = 1'b1;
    end else if (angle_ext < -HALF_PI) begin
      folded = angle_ext + (HALF_PI <<< 1);
      fold_negates = 1'b1;
    end
  end

  logic active, negate;
  logic [SW-1:0] step;
  logic signed [XW-1:0] x, y;
  logic signed [ZW-1:0] z;
  logic signed [XW-1:0] x_shifted, y_shifted;
  assign x_shifted = x >>> step;
  assign y_shifted = y >>> step;
  assign finishing = active && step == SW'(ITERATIONS);
  // This step's table entry, chosen by comparing (a variable part-select would multiply the
  // index by the entry width, which Yosys 0.23 packs into a DSP48E1 together with the step
  // counter, losing the counter).
  logic signed [ZW-1:0] atan_step;
  always_comb begin
    atan_step = '0;
    for (int k = 0; k < ITERATIONS; k++) begin
      if (step == SW'(k)) atan_step = atan_rom[k*ZW+:ZW];
    end
  end

  always_ff @(posedge clk) begin
    if (rst) begin
      active <= 1'b0;
      step <= '0;
    end else if (start) begin
      active <= 1'b1;
      step <= '0;
    end else if (active) begin
      active <= !finishing;
      step <= step + 1'b1;
    end
  end

  // The rotation registers.
  always_ff @(posedge clk) begin
    if (start) begin
      x <= GAIN;
      y <= '0;
      z <= folded;
      negate <= fold_negates;
    end else if (active && !finishing) begin
      if (!z[ZW-1]) begin
        x <= x - y_shifted;
        y <= y + x_shifted;
        z <= z - atan_step;
      end else begin
        x <= x + y_shifted;
        y <= y - x_shifted;
        z <= z + atan_step;
      end
    end
  end

  // Output: undo the fold, then round and saturate.
  logic signed [XW-1:0] x_unfolded, y_unfolded;
  logic signed [SINCOS_BITS-1:0] cos_rounded, sin_rounded;
  assign x_unfolded = negate ? -x : x;
  assign y_unfolded = negate ? -y : y;
  fx_rescale #(.IW(XW), .IF(IF), .OW(SINCOS_BITS), .OF(OF)) u_cos (.in(x_unfolded), .out(cos_rounded));
  fx_rescale #(.IW(XW), .IF(IF), .OW(SINCOS_BITS), .OF(OF)) u_sin (.in(y_unfolded), .out(sin_rounded));

  always_ff @(posedge clk) begin
    if (rst) begin
      sin_out <= '0;
      cos_out <= '0;
    end else if (finishing) begin
      sin_out <= sin_rounded;
      cos_out <= cos_rounded;
    end
  end
endmodule
