`default_nettype none
// The read-only ID, version and parameter registers (every configuration): a driver reads them
// to tell which build it talks to (docs/accelerator.md, register map). Constants of the
// elaboration; eight bits per width field (each is below 256).
module build_info #(
    parameter int ADDR_W = 12,
    parameter int SINCOS_BITS = 15,
    parameter int CORDIC_ITERATIONS = 14,
    parameter int ANGLE_FRAC = 17,
    parameter int COORD_INT = 15,
    parameter int COORD_FRAC = 8,
    parameter int VALUE_INT = 2,
    parameter int WEIGHT_FRAC = 8,
    parameter int VALUE_FRAC = 8,
    parameter int GRADIENT_FRAC = 8,
    parameter int RESIDUAL_FRAC = 8,
    parameter int JACOBIAN_INT = 16,
    parameter int JACOBIAN_FRAC = 8,
    parameter int ACCUMULATOR_INT = 41,
    parameter int ACCUMULATOR_FRAC = 8,
    parameter int MAP_BYTES = 262144,
    parameter int SCAN_POINTS = 512,
    parameter int INITIATION_INTERVAL = 6,
    parameter int READ_MASTER = 0,
    parameter int REGISTERED_PRODUCTS = 0,  // FEATURES bit 1
    parameter int MATCH_UNIT = 0,           // FEATURES bit 2
    parameter int M_AXI_DATA_W = 64,
    parameter int M_AXI_ADDR_W = 32,
    parameter int M_AXI_MAX_BURST = 256
) (
    input  wire logic [ADDR_W-1:0] rd_addr,
    output logic [      31:0]      rd_data,
    output logic                   rd_ok
);
  localparam logic [ADDR_W-1:0] ID = 'h98, VERSION = 'h9C, PARAM0 = 'hA0, PARAM1 = 'hA4,
      PARAM2 = 'hA8, PARAM3 = 'hAC, MAP_BYTES_REG = 'hB0, SCAN_POINTS_REG = 'hB4,
      FEATURES = 'hB8;
  localparam logic [31:0] ID_VALUE = 32'h4E4C4353;       // "NLCS"
  localparam logic [31:0] VERSION_VALUE = 32'h0001_0000;  // register map 1.0
  localparam bit MASTER = READ_MASTER != 0;
  localparam logic [31:0] FEATURES_VALUE = {
      MASTER ? 8'(M_AXI_MAX_BURST - 1) : 8'd0, MASTER ? 8'(M_AXI_ADDR_W) : 8'd0,
      MASTER ? 8'(M_AXI_DATA_W) : 8'd0, 5'd0, MATCH_UNIT != 0, REGISTERED_PRODUCTS != 0,
      MASTER};

  always_comb begin
    rd_ok = 1'b1;
    case (rd_addr)
      ID: rd_data = ID_VALUE;
      VERSION: rd_data = VERSION_VALUE;
      PARAM0: rd_data = {8'(INITIATION_INTERVAL), 8'(ANGLE_FRAC), 8'(CORDIC_ITERATIONS),
                         8'(SINCOS_BITS)};
      PARAM1: rd_data = {8'(WEIGHT_FRAC), 8'(VALUE_INT), 8'(COORD_FRAC), 8'(COORD_INT)};
      PARAM2: rd_data = {8'(JACOBIAN_INT), 8'(RESIDUAL_FRAC), 8'(GRADIENT_FRAC), 8'(VALUE_FRAC)};
      PARAM3: rd_data = {8'd0, 8'(ACCUMULATOR_FRAC), 8'(ACCUMULATOR_INT), 8'(JACOBIAN_FRAC)};
      MAP_BYTES_REG: rd_data = 32'(MAP_BYTES);
      SCAN_POINTS_REG: rd_data = 32'(SCAN_POINTS);
      FEATURES: rd_data = FEATURES_VALUE;
      default: begin
        rd_ok = 1'b0;
        rd_data = '0;
      end
    endcase
  end
endmodule
`default_nettype wire
