// The NLO-CSM accelerator (Figure 9): preprocessing (pose registers, CORDIC angle calculator),
// local memories (map, scan) and the score / H-K calculation module (five subtasks, Figure 12),
// behind an AXI4-Lite register slave (docs/accelerator.md) and an AXI4-Stream sink for the map
// and the scan (TDEST 0: map, 1: scan). irq is high while STATUS.done is set. One clock, reset
// synchronous and active high. It computes exactly what accel::AcceleratorModel computes, clock
// for clock (tests/rtl).
//
// Two configurations: INITIATION_INTERVAL = 6 (or more), the paper's synchronous pipeline with
// one map read port and shared multipliers; INITIATION_INTERVAL = 1, one point per clock with
// the map memory in two dual-port banks. REGISTERED_PRODUCTS = 1 registers every multiplier's
// full product before its rounding (DSP48E1 MREG/PREG, SB_MAC16 output registers): the same
// results, the same clocks with six or more per point; pipelined, a call's latency grows from 23
// to 26 clocks in fine mode (+3) and from 15 to 16 in coarse mode (+1).
//
// MATCH_UNIT = 1 (configuration "wide") replaces the datapath with the whole-match unit
// (match_unit: the search, Gauss-Newton, the solve and step control on chip; CTRL mode 3), whose
// lanes also run the H/K calls; TDEST is then two bits wide, 2 being the pooled map. It needs the
// pipelined interval and registered products, and no read master.
//
// READ_MASTER = 1 adds an AXI4 read master that fetches the map and the scan from system memory
// (addresses and lengths in registers) into the same memories, through the stream sink; the ID,
// version and parameter registers (build_info) are in every configuration.
module nlocsm_accel #(
    // datapath formats (accel::DatapathConfig; defaults: the paper's widths)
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
    // memories and pipeline
    parameter int MAP_BYTES = 262144,
    parameter int SCAN_POINTS = 512,
    parameter int INITIATION_INTERVAL = 6,
    parameter int REGISTERED_PRODUCTS = 0,  // 1: no multiplier output feeds logic in its clock
    parameter int AXIL_ADDR_W = 12,
    // the AXI4 read master that fetches the map and the scan (fetch_registers, axi_read_master):
    // 0, none (its ports tied off, the rest unchanged); 1, present
    parameter int READ_MASTER = 0,
    parameter int M_AXI_DATA_W = 64,     // 32 or 64
    parameter int M_AXI_ADDR_W = 32,
    parameter int M_AXI_MAX_BURST = 256,  // 16 for AXI3-compatible ports
    // the whole-match unit (match_unit; accel::MatchUnitConfig): 0, none; 1, in place of the
    // datapath
    parameter int MATCH_UNIT = 0,
    parameter int SEARCH_LANES = 8,
    parameter int SEARCH_BANKS = 8,
    parameter int FINE_LANES = 2,
    parameter int POOL_BYTES = 65536,
    parameter int SOLVE_ENTRY_W = 18,
    parameter int SOLVE_RHS_W = 25,
    localparam int TDEST_W = MATCH_UNIT != 0 ? 2 : 1
) (
    input  logic                   clk,
    input  logic                   rst,
    // AXI4-Lite slave
    input  logic [AXIL_ADDR_W-1:0] s_axil_awaddr,
    input  logic                   s_axil_awvalid,
    output logic                   s_axil_awready,
    input  logic [           31:0] s_axil_wdata,
    input  logic [            3:0] s_axil_wstrb,
    input  logic                   s_axil_wvalid,
    output logic                   s_axil_wready,
    output logic [            1:0] s_axil_bresp,
    output logic                   s_axil_bvalid,
    input  logic                   s_axil_bready,
    input  logic [AXIL_ADDR_W-1:0] s_axil_araddr,
    input  logic                   s_axil_arvalid,
    output logic                   s_axil_arready,
    output logic [           31:0] s_axil_rdata,
    output logic [            1:0] s_axil_rresp,
    output logic                   s_axil_rvalid,
    input  logic                   s_axil_rready,
    // AXI4-Stream sink
    input  logic [           31:0] s_axis_tdata,
    input  logic [            3:0] s_axis_tkeep,
    input  logic                   s_axis_tvalid,
    output logic                   s_axis_tready,
    input  logic                   s_axis_tlast,
    input  logic [    TDEST_W-1:0] s_axis_tdest,
    // AXI4 read master (READ_MASTER = 1; otherwise ARVALID and RREADY stay low)
    output logic [M_AXI_ADDR_W-1:0] m_axi_araddr,
    output logic [            7:0] m_axi_arlen,
    output logic [            2:0] m_axi_arsize,
    output logic [            1:0] m_axi_arburst,
    output logic [            3:0] m_axi_arcache,
    output logic [            2:0] m_axi_arprot,
    output logic                   m_axi_arvalid,
    input  logic                   m_axi_arready,
    input  logic [M_AXI_DATA_W-1:0] m_axi_rdata,
    input  logic [            1:0] m_axi_rresp,
    input  logic                   m_axi_rlast,
    input  logic                   m_axi_rvalid,
    output logic                   m_axi_rready,
    output logic                   irq
);
  localparam int COORD_W = 1 + COORD_INT + COORD_FRAC;
  localparam int VALUE_W = 1 + VALUE_INT + VALUE_FRAC;
  localparam int GRAD_W = 1 + VALUE_INT + GRADIENT_FRAC;
  localparam int RES_W = 1 + VALUE_INT + RESIDUAL_FRAC;
  localparam int JAC_W = 1 + JACOBIAN_INT + JACOBIAN_FRAC;
  localparam int ACC_W = 1 + ACCUMULATOR_INT + ACCUMULATOR_FRAC;
  localparam int ANGLE_W = ANGLE_FRAC + 3;
  localparam int MAP_AW = $clog2(MAP_BYTES);
  localparam int PW = $clog2(SCAN_POINTS + 1);
  localparam int PA = $clog2(SCAN_POINTS);
  localparam int SCORE_W = 8 + PW;
  localparam int PH_W = INITIATION_INTERVAL > 1 ? $clog2(INITIATION_INTERVAL) : 1;
  localparam int SEARCH_W = 5;  // search steps n <= 31 (accel::kSearchStepsMax)
  localparam bit PIPELINED = INITIATION_INTERVAL == 1;
  localparam bit REGISTERED = REGISTERED_PRODUCTS != 0;

  // Clocks of the five stages when pipelined (accel::stage_clocks): the paper's 3, 6, 5, 3, 6,
  // plus what registered products add (accel::kRegisteredProductCycles: subtask 1 +1, subtask
  // 3 +2). Each unit checks at elaboration that its register levels are its stage's clocks.
  // The shared datapath holds a point for a slot of INITIATION_INTERVAL clocks in every stage,
  // registered products or not.
  localparam int COORD_CLOCKS = REGISTERED ? 4 : 3;
  localparam int MAP_CLOCKS = 6;
  localparam int GRADIENT_CLOCKS = REGISTERED ? 7 : 5;
  localparam int MULTIPLIER_CLOCKS = 3;
  localparam int MAC_CLOCKS = 6;
  // The pipeline's latency in clocks from the point's fetch to the MAC (the cycle model's, for
  // pipeline_cycles; docs/accelerator.md): fine mode runs all five stages, coarse mode
  // subtasks 1, 2 and 5.
  localparam int FINE_LATENCY = PIPELINED ? (REGISTERED ? 26 : 23) : 5 * INITIATION_INTERVAL;
  localparam int COARSE_LATENCY = PIPELINED ? (REGISTERED ? 16 : 15) : 3 * INITIATION_INTERVAL;
  localparam int FINE_STAGES = PIPELINED ? COORD_CLOCKS + MAP_CLOCKS + GRADIENT_CLOCKS +
      MULTIPLIER_CLOCKS + MAC_CLOCKS : 5 * INITIATION_INTERVAL;
  localparam int COARSE_STAGES = PIPELINED ? COORD_CLOCKS + MAP_CLOCKS + MAC_CLOCKS
                                           : 3 * INITIATION_INTERVAL;

  // Configurations the design implements. An unsupported one fails to elaborate, naming the
  // problem as a missing module (the one message both Verilator and Yosys 0.23 give).
  generate
    if (!(INITIATION_INTERVAL == 1 || INITIATION_INTERVAL >= 6)) begin : g_bad_interval
      ERROR_initiation_interval_must_be_1_or_at_least_6 u_error ();
    end
    if (MAP_BYTES % 4 != 0 || MAP_BYTES < 16) begin : g_bad_map
      ERROR_map_bytes_must_be_a_multiple_of_4_and_at_least_16 u_error ();
    end
    // Operands within 31 bits (the model's limit), the angle and the accumulators readable in
    // 32 and 64 bits, search offsets of +-31 cells inside the coordinate format, the register
    // map (up to 0xD8) inside the address window.
    if (SCAN_POINTS < 2 || COORD_W > 31 || ANGLE_W > 32 || RES_W > JAC_W || ACC_W > 64 ||
        COORD_INT < SEARCH_W || AXIL_ADDR_W < 8) begin : g_bad_widths
      ERROR_unsupported_widths u_error ();
    end
    if (CORDIC_ITERATIONS > ANGLE_FRAC + 1) begin : g_bad_cordic
      ERROR_cordic_iterations_must_not_exceed_angle_frac_plus_1 u_error ();
    end
    if (REGISTERED_PRODUCTS != 0 && REGISTERED_PRODUCTS != 1) begin : g_bad_registered
      ERROR_registered_products_must_be_0_or_1 u_error ();
    end
    if (FINE_LATENCY != FINE_STAGES || COARSE_LATENCY != COARSE_STAGES) begin : g_bad_latency
      ERROR_pipeline_latency_must_equal_the_sum_of_the_stage_clocks u_error ();
    end
    if (MATCH_UNIT != 0 && (!PIPELINED || !REGISTERED || READ_MASTER != 0 ||
                            POOL_BYTES < 16 || POOL_BYTES % 4 != 0)) begin : g_bad_match_unit
      ERROR_match_unit_needs_interval_1_registered_products_no_read_master u_error ();
    end
  endgenerate

  // Registers.
  logic reg_wr_en, reg_wr_ok, reg_rd_ok;
  logic bus_wr_ok, bus_rd_ok, call_irq;  // with the fetch's and the build info's registers
  logic [31:0] bus_rd_data;
  logic [AXIL_ADDR_W-1:0] reg_wr_addr, reg_rd_addr;
  logic [31:0] reg_wr_data, reg_rd_data;
  logic [3:0] reg_wr_strb;
  axi_lite_slave #(.ADDR_W(AXIL_ADDR_W)) u_axil (
      .clk, .rst,
      .s_axil_awaddr, .s_axil_awvalid, .s_axil_awready, .s_axil_wdata, .s_axil_wstrb,
      .s_axil_wvalid, .s_axil_wready, .s_axil_bresp, .s_axil_bvalid, .s_axil_bready,
      .s_axil_araddr, .s_axil_arvalid, .s_axil_arready, .s_axil_rdata, .s_axil_rresp,
      .s_axil_rvalid, .s_axil_rready,
      .reg_wr_en, .reg_wr_addr, .reg_wr_data, .reg_wr_strb, .reg_wr_ok(bus_wr_ok),
      .reg_rd_addr, .reg_rd_data(bus_rd_data), .reg_rd_ok(bus_rd_ok));

  logic [MAP_AW:0] map_bytes;
  logic map_overflow, scan_overflow, overflow_event;
  logic [PW-1:0] scan_points, points;
  logic start, clear, hessian, search, match, done, busy;
  // the whole-match unit's pooled memory and start check (MATCH_UNIT = 1)
  localparam int POOL_AW = MATCH_UNIT != 0 ? $clog2(POOL_BYTES) : 4;
  logic map_beat, pool_wr_en, pool_overflow, pool_cells_ok, map_layout_ok, unit_busy_write;
  logic [POOL_AW-3:0] pool_wr_word;
  logic [POOL_AW:0] pool_bytes;
  logic [2*POOL_AW+1:0] pool_cells;
  logic [SEARCH_W-1:0] search_steps;
  logic signed [SEARCH_W:0] best_q, best_r;
  logic [31:0] map_row_len, map_rows;
  logic signed [COORD_W-1:0] pose_x, pose_y;
  logic signed [ANGLE_W-1:0] pose_theta;
  logic signed [VALUE_W-1:0] target;
  logic signed [ACC_W-1:0] h11, h22, h33, h12, h13, h23, k1, k2, k3, sum_f2;
  logic [SCORE_W-1:0] score;
  register_file #(
      .ADDR_W(AXIL_ADDR_W), .MAP_AW(MAP_AW), .PW(PW), .COORD_W(COORD_W), .ANGLE_W(ANGLE_W),
      .VALUE_W(VALUE_W), .ACC_W(ACC_W), .SCORE_W(SCORE_W), .SEARCH_W(SEARCH_W),
      .MATCH_UNIT(MATCH_UNIT), .POOL_AW(POOL_AW)
  ) u_registers (
      .clk, .rst,
      .wr_en(reg_wr_en), .wr_addr(reg_wr_addr), .wr_data(reg_wr_data), .wr_strb(reg_wr_strb),
      .wr_ok(reg_wr_ok), .rd_addr(reg_rd_addr), .rd_data(reg_rd_data), .rd_ok(reg_rd_ok),
      .map_bytes, .map_overflow, .scan_points, .scan_overflow, .overflow_event,
      .pool_bytes, .pool_overflow, .pool_cells, .pool_cells_ok, .map_layout_ok,
      .extra_error(unit_busy_write), .match,
      .start, .clear, .hessian, .search, .search_steps, .done, .busy, .map_row_len, .map_rows,
      .points,
      .pose_x, .pose_y, .pose_theta, .target,
      .result_h11(h11), .result_h22(h22), .result_h33(h33), .result_h12(h12), .result_h13(h13),
      .result_h23(h23), .result_k1(k1), .result_k2(k2), .result_k3(k3), .result_sum_f2(sum_f2),
      .score, .best_q, .best_r, .irq(call_irq));

  // Local memories' write side.
  logic map_wr_en, point_wr_en;
  logic [MAP_AW-3:0] map_wr_word;
  logic [31:0] map_wr_data;
  logic [3:0] map_wr_keep;
  logic [PA-1:0] point_wr_addr;
  logic [2*COORD_W-1:0] point_wr_data;
  logic sink_tvalid, sink_tready, sink_tlast;
  logic [TDEST_W-1:0] sink_tdest;
  logic [31:0] sink_tdata;
  logic [3:0] sink_tkeep;
  logic sink_map_overflow;
  logic map_open, scan_open, map_poison, scan_poison;
  stream_sink #(
      .MAP_BYTES(MAP_BYTES), .AW(MAP_AW), .SCAN_POINTS(SCAN_POINTS), .PW(PW), .PA(PA),
      .COORD_W(COORD_W), .POOL_BYTES(MATCH_UNIT != 0 ? POOL_BYTES : 0), .POOL_AW(POOL_AW),
      .TDEST_W(TDEST_W)
  ) u_stream (
      .clk, .rst, .busy,
      .s_axis_tdata(sink_tdata), .s_axis_tkeep(sink_tkeep), .s_axis_tvalid(sink_tvalid),
      .s_axis_tready(sink_tready), .s_axis_tlast(sink_tlast), .s_axis_tdest(sink_tdest),
      .map_wr_en, .map_wr_word, .map_wr_data, .map_wr_keep, .map_bytes,
      .map_overflow(sink_map_overflow), .map_beat,
      .pool_wr_en, .pool_wr_word, .pool_bytes, .pool_overflow,
      .point_wr_en, .point_wr_addr, .point_wr_data, .scan_points,
      .scan_overflow, .overflow_event,
      .map_open, .scan_open, .map_poison, .scan_poison);

  // The fetch (READ_MASTER = 1): registers beside the register file (their reads ORed in), and
  // the read master's beats into the stream sink in place of the AXI4-Stream input, which waits
  // (TREADY low) while a fetch is pending or runs. A start during a fetch is refused (the map
  // memory counts as overflowed while fetching).
  logic fetching, fetch_irq;
  logic info_rd_ok;
  logic [31:0] info_rd_data;
  build_info #(
      .ADDR_W(AXIL_ADDR_W), .SINCOS_BITS(SINCOS_BITS), .CORDIC_ITERATIONS(CORDIC_ITERATIONS),
      .ANGLE_FRAC(ANGLE_FRAC), .COORD_INT(COORD_INT), .COORD_FRAC(COORD_FRAC),
      .VALUE_INT(VALUE_INT), .WEIGHT_FRAC(WEIGHT_FRAC), .VALUE_FRAC(VALUE_FRAC),
      .GRADIENT_FRAC(GRADIENT_FRAC), .RESIDUAL_FRAC(RESIDUAL_FRAC), .JACOBIAN_INT(JACOBIAN_INT),
      .JACOBIAN_FRAC(JACOBIAN_FRAC), .ACCUMULATOR_INT(ACCUMULATOR_INT),
      .ACCUMULATOR_FRAC(ACCUMULATOR_FRAC), .MAP_BYTES(MAP_BYTES), .SCAN_POINTS(SCAN_POINTS),
      .INITIATION_INTERVAL(INITIATION_INTERVAL), .REGISTERED_PRODUCTS(REGISTERED_PRODUCTS),
      .READ_MASTER(READ_MASTER), .MATCH_UNIT(MATCH_UNIT),
      .M_AXI_DATA_W(M_AXI_DATA_W), .M_AXI_ADDR_W(M_AXI_ADDR_W), .M_AXI_MAX_BURST(M_AXI_MAX_BURST)
  ) u_info (.rd_addr(reg_rd_addr), .rd_data(info_rd_data), .rd_ok(info_rd_ok));
  assign map_overflow = sink_map_overflow || fetching;
  assign irq = call_irq || fetch_irq;
  generate
    if (READ_MASTER != 0) begin : g_fetch
      logic fetch_wr_ok, fetch_rd_ok, go, go_dest, m_running, m_finished, m_error;
      logic [31:0] fetch_rd_data;
      logic [M_AXI_ADDR_W-1:0] go_addr;
      // The lengths' hardware widths: MAP_BYTES and 8 x SCAN_POINTS fit; LEN_W the wider.
      localparam int MAP_LEN_W = $clog2(MAP_BYTES + 1);
      localparam int SCAN_LEN_W = $clog2(8 * SCAN_POINTS + 1);
      localparam int LEN_W = MAP_LEN_W > SCAN_LEN_W ? MAP_LEN_W : SCAN_LEN_W;
      logic [LEN_W-1:0] go_len;
      logic f_valid, f_last, f_dest;
      logic [31:0] f_data;
      logic [3:0] f_keep;
      fetch_registers #(
          .ADDR_W(AXIL_ADDR_W), .M_ADDR_W(M_AXI_ADDR_W), .MAP_BYTES(MAP_BYTES),
          .SCAN_POINTS(SCAN_POINTS), .MAP_LEN_W(MAP_LEN_W), .SCAN_LEN_W(SCAN_LEN_W), .LEN_W(LEN_W)
      ) u_fetch_registers (
          .clk, .rst, .wr_en(reg_wr_en), .wr_addr(reg_wr_addr), .wr_data(reg_wr_data),
          .wr_strb(reg_wr_strb), .wr_ok(fetch_wr_ok), .rd_addr(reg_rd_addr),
          .rd_data(fetch_rd_data), .rd_ok(fetch_rd_ok), .busy, .map_open, .scan_open,
          .go, .go_addr, .go_len, .go_dest, .m_finished, .m_error,
          .fetching, .map_poison, .scan_poison, .irq(fetch_irq));
      axi_read_master #(
          .DATA_W(M_AXI_DATA_W), .ADDR_W(M_AXI_ADDR_W), .MAX_BURST(M_AXI_MAX_BURST),
          .LEN_W(LEN_W)
      ) u_fetch (
          .clk, .rst, .go, .go_addr, .go_len, .go_dest, .running(m_running),
          .finished(m_finished), .error(m_error),
          .m_axi_araddr, .m_axi_arlen, .m_axi_arsize, .m_axi_arburst, .m_axi_arcache,
          .m_axi_arprot, .m_axi_arvalid, .m_axi_arready, .m_axi_rdata, .m_axi_rresp,
          .m_axi_rlast, .m_axi_rvalid, .m_axi_rready,
          .out_valid(f_valid), .out_data(f_data), .out_keep(f_keep), .out_last(f_last),
          .out_dest(f_dest), .out_ready(sink_tready));
      assign bus_wr_ok = reg_wr_ok || fetch_wr_ok || unit_wr_ok;
      assign bus_rd_ok = reg_rd_ok || info_rd_ok || fetch_rd_ok || unit_rd_ok;
      assign bus_rd_data = reg_rd_data | info_rd_data | fetch_rd_data | unit_rd_data;
      assign sink_tvalid = m_running ? f_valid : s_axis_tvalid && !fetching;
      assign sink_tdata = m_running ? f_data : s_axis_tdata;
      assign sink_tkeep = m_running ? f_keep : s_axis_tkeep;
      assign sink_tlast = m_running ? f_last : s_axis_tlast;
      assign sink_tdest = m_running ? TDEST_W'(f_dest) : s_axis_tdest;
      assign s_axis_tready = sink_tready && !fetching;
    end else begin : g_no_fetch
      assign fetching = 1'b0;
      assign fetch_irq = 1'b0;
      assign map_poison = 1'b0;
      assign scan_poison = 1'b0;
      assign bus_wr_ok = reg_wr_ok || unit_wr_ok;
      assign bus_rd_ok = reg_rd_ok || info_rd_ok || unit_rd_ok;
      assign bus_rd_data = reg_rd_data | info_rd_data | unit_rd_data;
      assign sink_tvalid = s_axis_tvalid;
      assign sink_tdata = s_axis_tdata;
      assign sink_tkeep = s_axis_tkeep;
      assign sink_tlast = s_axis_tlast;
      assign sink_tdest = s_axis_tdest;
      assign s_axis_tready = sink_tready;
      assign m_axi_araddr = '0;
      assign m_axi_arlen = '0;
      assign m_axi_arsize = '0;
      assign m_axi_arburst = '0;
      assign m_axi_arcache = '0;
      assign m_axi_arprot = '0;
      assign m_axi_arvalid = 1'b0;
      assign m_axi_rready = 1'b0;
      // Without the master its inputs and the open flags are not used.
      logic unused;
      assign unused = ^{m_axi_arready, m_axi_rdata, m_axi_rresp, m_axi_rlast, m_axi_rvalid,
                        map_open, scan_open};
    end
  endgenerate

  // The datapath: the whole-match unit, or the paper's pipeline.
  logic unit_wr_ok, unit_rd_ok;
  logic [31:0] unit_rd_data;
  generate
    if (MATCH_UNIT != 0) begin : g_match_unit
      localparam int A_W = 9;
      localparam int COUNT_W = 16;
      logic [31:0] pool_row_len, pool_rows;
      logic [2:0] pool_shift;
      logic [7:0] angle_steps;
      logic signed [ANGLE_W-1:0] angle_step, match_theta;
      logic [COUNT_W-1:0] iterations, accepted, evaluations;
      logic step_control, search_only, out_of_map, singular, converged;
      logic signed [COORD_W-1:0] tolerance, max_step, length_scale, match_x, match_y;
      logic signed [15:0] pool_x, pool_y;
      logic signed [A_W-1:0] best_a;
      logic [10*ACC_W-1:0] accs;
      match_registers #(
          .ADDR_W(AXIL_ADDR_W), .COORD_W(COORD_W), .ANGLE_W(ANGLE_W), .SEARCH_W(SEARCH_W),
          .POOL_AW(POOL_AW), .POOL_BYTES(POOL_BYTES), .SEARCH_LANES(SEARCH_LANES),
          .SEARCH_BANKS(SEARCH_BANKS), .FINE_LANES(FINE_LANES), .ENTRY_W(SOLVE_ENTRY_W),
          .RHS_W(SOLVE_RHS_W), .A_W(A_W), .COUNT_W(COUNT_W)
      ) u_match_registers (
          .clk, .rst, .wr_en(reg_wr_en), .wr_addr(reg_wr_addr), .wr_data(reg_wr_data),
          .wr_strb(reg_wr_strb), .wr_ok(unit_wr_ok), .rd_addr(reg_rd_addr),
          .rd_data(unit_rd_data), .rd_ok(unit_rd_ok), .busy, .busy_write(unit_busy_write),
          .search_steps, .pool_cells, .pool_cells_ok, .pool_row_len, .pool_rows,
          .pool_shift, .angle_steps, .angle_step, .iterations, .step_control, .search_only,
          .tolerance, .max_step, .length_scale, .pool_x, .pool_y, .match_x, .match_y,
          .match_theta, .best_a, .accepted, .evaluations, .out_of_map, .singular, .converged);

      // The full map's banks follow its rows: it is usable with the MAP_ROW_LEN it was
      // streamed with (at its transfer's last beat; a change during a transfer spoils it until
      // the next one).
      // Registered from the values after this clock's beat (MAP_ROW_LEN is written two clocks
      // or more before a start).
      logic [31:0] layout_len, layout_len_d;
      logic layout_mixed, layout_mixed_d, layout_ok;
      // (The comparison from registers alone, the beat only choosing.)
      logic layout_eq;
      assign layout_eq = layout_len == map_row_len;
      always_comb begin
        layout_len_d = layout_len;
        layout_mixed_d = layout_mixed;
        if (map_beat) begin
          layout_len_d = map_row_len;
          layout_mixed_d = map_open && (layout_mixed || !layout_eq);
        end
      end
      always_ff @(posedge clk) begin
        if (rst) begin
          layout_len <= '0;
          layout_mixed <= 1'b0;
          layout_ok <= 1'b1;  // MAP_ROW_LEN 0, as the (empty) map's
        end else begin
          layout_len <= layout_len_d;
          layout_mixed <= layout_mixed_d;
          layout_ok <= (map_beat || layout_eq) && !layout_mixed_d;
        end
      end
      assign map_layout_ok = layout_ok;

      match_unit #(
          .SINCOS_BITS(SINCOS_BITS), .CORDIC_ITERATIONS(CORDIC_ITERATIONS),
          .ANGLE_FRAC(ANGLE_FRAC), .COORD_INT(COORD_INT), .COORD_FRAC(COORD_FRAC),
          .VALUE_INT(VALUE_INT), .WEIGHT_FRAC(WEIGHT_FRAC), .VALUE_FRAC(VALUE_FRAC),
          .GRADIENT_FRAC(GRADIENT_FRAC), .RESIDUAL_FRAC(RESIDUAL_FRAC),
          .JACOBIAN_INT(JACOBIAN_INT), .JACOBIAN_FRAC(JACOBIAN_FRAC),
          .ACCUMULATOR_INT(ACCUMULATOR_INT), .ACCUMULATOR_FRAC(ACCUMULATOR_FRAC),
          .MAP_BYTES(MAP_BYTES), .SCAN_POINTS(SCAN_POINTS), .SEARCH_LANES(SEARCH_LANES),
          .SEARCH_BANKS(SEARCH_BANKS), .FINE_LANES(FINE_LANES), .POOL_BYTES(POOL_BYTES),
          .SOLVE_ENTRY_W(SOLVE_ENTRY_W), .SOLVE_RHS_W(SOLVE_RHS_W), .SEARCH_W(SEARCH_W)
      ) u_match_unit (
          .clk, .rst, .map_wr_en, .map_wr_word, .map_wr_data, .map_wr_keep, .pool_wr_en,
          .pool_wr_word, .point_wr_en, .point_wr_addr, .point_wr_data, .start, .clear, .match,
          .points, .map_row_len, .map_rows, .pose_x, .pose_y, .pose_theta, .target,
          .search_steps, .angle_steps, .angle_step, .pool_shift, .pool_x, .pool_y, .pool_row_len,
          .pool_rows, .iterations, .step_control, .search_only, .tolerance, .max_step,
          .length_scale, .done, .accs, .score, .best_q, .best_r, .best_a, .match_x, .match_y,
          .match_theta, .accepted, .evaluations, .out_of_map, .singular, .converged);
      assign {sum_f2, k3, k2, k1, h23, h13, h12, h33, h22, h11} = accs;
      logic unused_unit;
      assign unused_unit = ^{hessian, search};
    end else begin : g_paper_datapath
      assign unit_wr_ok = 1'b0;
      assign unit_rd_ok = 1'b0;
      assign unit_rd_data = '0;
      assign unit_busy_write = 1'b0;
      assign pool_cells = '0;
      assign pool_cells_ok = 1'b0;
      assign map_layout_ok = 1'b0;
      logic unused_unit;
      assign unused_unit = ^{match, map_beat, pool_wr_en, pool_wr_word, pool_bytes,
                             pool_overflow};
      // Preprocessing: sin and cos of the pose angle.
      logic signed [SINCOS_BITS-1:0] sin_theta, cos_theta;
      logic cordic_finishing;
      cordic #(.SINCOS_BITS(SINCOS_BITS), .ITERATIONS(CORDIC_ITERATIONS), .ANGLE_FRAC(ANGLE_FRAC))
          u_cordic (.clk, .rst, .start, .angle(pose_theta), .sin_out(sin_theta), .cos_out(cos_theta),
                    .finishing(cordic_finishing));

      // Pipeline control and the scan memory's read side.
      logic point_rd_en, slot_end, mac_en, score_en, candidate_end;
      logic [PA-1:0] point_rd_addr;
      logic [PH_W-1:0] ph;
      logic signed [COORD_W-1:0] point_pose_x, point_pose_y;
      pipeline_control #(
          .INITIATION_INTERVAL(INITIATION_INTERVAL), .SCAN_POINTS(SCAN_POINTS), .PW(PW), .PA(PA),
          .PH_W(PH_W), .COORD_W(COORD_W), .COORD_FRAC(COORD_FRAC), .SEARCH_W(SEARCH_W),
          .FINE_LATENCY(FINE_LATENCY), .COARSE_LATENCY(COARSE_LATENCY),
          .POSE_DELAY(COORD_CLOCKS - 1)
      ) u_control (
          .clk, .rst, .start, .hessian, .search, .search_steps, .points, .pose_x, .pose_y,
          .cordic_finishing, .point_rd_en, .point_rd_addr, .point_pose_x, .point_pose_y, .ph,
          .slot_end, .mac_en, .score_en, .candidate_end, .done);
      logic [2*COORD_W-1:0] point;
      point_memory #(.SCAN_POINTS(SCAN_POINTS), .COORD_W(COORD_W), .PA(PA)) u_points (
          .clk, .wr_en(point_wr_en), .wr_addr(point_wr_addr), .wr_point(point_wr_data),
          .rd_en(point_rd_en), .rd_addr(point_rd_addr), .rd_point(point));

      // Subtask 1.
      logic signed [COORD_W-1:0] sx, sy, dsx1, dsy1;
      coordinate_unit #(
          .INITIATION_INTERVAL(INITIATION_INTERVAL), .REGISTERED_PRODUCTS(REGISTERED_PRODUCTS),
          .STAGE_CLOCKS(COORD_CLOCKS), .SINCOS_BITS(SINCOS_BITS), .COORD_W(COORD_W),
          .COORD_FRAC(COORD_FRAC), .PH_W(PH_W)
      ) u_coordinate (
          .clk, .ph, .slot_end, .sin_theta, .cos_theta, .pose_x(point_pose_x), .pose_y(point_pose_y),
          .px(point[2*COORD_W-1:COORD_W]), .py(point[COORD_W-1:0]),
          .sx, .sy, .dsx(dsx1), .dsy(dsy1));

      // Subtask 2.
      logic [7:0] cell_00, cell_10, cell_01, cell_11;
      logic [COORD_FRAC-1:0] frac_x, frac_y;
      logic signed [COORD_W-1:0] dsx2, dsy2;
      map_read_controller #(
          .INITIATION_INTERVAL(INITIATION_INTERVAL), .REGISTERED_PRODUCTS(REGISTERED_PRODUCTS),
          .STAGE_CLOCKS(MAP_CLOCKS), .COORD_W(COORD_W), .COORD_FRAC(COORD_FRAC),
          .MAP_BYTES(MAP_BYTES), .AW(MAP_AW), .PH_W(PH_W)
      ) u_map_read (
          .clk, .ph, .slot_end, .row_len(map_row_len), .rows(map_rows),
          .wr_en(map_wr_en), .wr_word(map_wr_word), .wr_data(map_wr_data), .wr_keep(map_wr_keep),
          .sx, .sy, .dsx(dsx1), .dsy(dsy1),
          .cell_00, .cell_10, .cell_01, .cell_11, .frac_x, .frac_y, .dsx_out(dsx2), .dsy_out(dsy2));

      // Subtask 3.
      logic signed [GRAD_W-1:0] gx, gy;
      logic signed [RES_W-1:0] f3, f4;
      logic signed [COORD_W-1:0] dsx3, dsy3;
      gradient_unit #(
          .INITIATION_INTERVAL(INITIATION_INTERVAL), .REGISTERED_PRODUCTS(REGISTERED_PRODUCTS),
          .STAGE_CLOCKS(GRADIENT_CLOCKS), .COORD_W(COORD_W), .COORD_FRAC(COORD_FRAC),
          .VALUE_INT(VALUE_INT), .WEIGHT_FRAC(WEIGHT_FRAC), .VALUE_FRAC(VALUE_FRAC),
          .GRADIENT_FRAC(GRADIENT_FRAC), .RESIDUAL_FRAC(RESIDUAL_FRAC), .PH_W(PH_W)
      ) u_gradient (
          .clk, .ph, .slot_end, .target, .cell_00, .cell_10, .cell_01, .cell_11, .frac_x, .frac_y,
          .dsx(dsx2), .dsy(dsy2), .gx, .gy, .f(f3), .dsx_out(dsx3), .dsy_out(dsy3));

      // Subtask 4.
      logic signed [JAC_W-1:0] j1, j2, j3;
      matrix_multiplier #(
          .INITIATION_INTERVAL(INITIATION_INTERVAL), .REGISTERED_PRODUCTS(REGISTERED_PRODUCTS),
          .STAGE_CLOCKS(MULTIPLIER_CLOCKS), .COORD_W(COORD_W), .COORD_FRAC(COORD_FRAC),
          .GRAD_W(GRAD_W), .GRADIENT_FRAC(GRADIENT_FRAC), .RES_W(RES_W), .JAC_W(JAC_W),
          .JACOBIAN_FRAC(JACOBIAN_FRAC), .PH_W(PH_W)
      ) u_multiplier (
          .clk, .ph, .slot_end, .gx, .gy, .dsx(dsx3), .dsy(dsy3), .f(f3), .j1, .j2, .j3, .f_out(f4));

      // Subtask 5; in coarse mode it sums the cell that contains S_i (A00 without the half-cell
      // shift of fine mode).
      matrix_mac #(
          .INITIATION_INTERVAL(INITIATION_INTERVAL), .STAGE_CLOCKS(MAC_CLOCKS), .JAC_W(JAC_W),
          .JACOBIAN_FRAC(JACOBIAN_FRAC),
          .RES_W(RES_W), .RESIDUAL_FRAC(RESIDUAL_FRAC), .ACC_W(ACC_W),
          .ACCUMULATOR_FRAC(ACCUMULATOR_FRAC), .SCORE_W(SCORE_W), .SEARCH_W(SEARCH_W), .PH_W(PH_W)
      ) u_mac (
          .clk, .rst, .ph, .clear, .start, .search, .search_steps, .candidate_end, .mac_en, .score_en,
          .j1, .j2, .j3, .f(f4), .score_cell(cell_00),
          .h11, .h22, .h33, .h12, .h13, .h23, .k1, .k2, .k3, .sum_f2, .score, .best_q, .best_r);
    end
  endgenerate
endmodule
