`default_nettype none
// The AXI4 read master of the fetch (READ_MASTER = 1): reads LEN bytes from system memory at
// ADDR (a multiple of 4) in INCR bursts and hands them to the stream sink as the beats a DMA
// engine would send on AXI4-Stream: one 32-bit word per beat, TKEEP all ones but in the last
// beat (its low bytes), TLAST on the last; a zero length is one null beat with TLAST (an empty
// transfer). Bursts start at ADDR rounded down to the bus width, have at most MAX_BURST beats and
// never cross a 4 KiB boundary; words before ADDR and after ADDR + LEN in the first and last bus
// beats are dropped. Up to OUTSTANDING bursts are in flight; RREADY never depends on RVALID. Any
// RRESP other than OKAY is recorded (error, with finished); the fetch still reads every beat.
module axi_read_master #(
    parameter int DATA_W = 64,       // 32 or 64
    parameter int ADDR_W = 32,
    parameter int MAX_BURST = 256,   // 16 (AXI3-compatible ports) or 256
    parameter int OUTSTANDING = 4,   // bursts in flight
    parameter int LEN_W = 19         // byte length width (the largest memory's bytes fit)
) (
    input  wire logic              clk,
    input  wire logic              rst,
    // command (fetch_registers): taken when go is high and the master is idle
    input  wire logic              go,
    input  wire logic [ADDR_W-1:0] go_addr,
    input  wire logic [ LEN_W-1:0] go_len,
    input  wire logic              go_dest,   // 0 map, 1 scan (the sink's TDEST)
    output logic                   running,
    output logic                   finished,  // one clock: the last beat went to the sink
    output logic                   error,     // with finished: an RRESP was not OKAY
    // AXI4 read address channel
    output logic [ADDR_W-1:0]      m_axi_araddr,
    output logic [         7:0]    m_axi_arlen,
    output logic [         2:0]    m_axi_arsize,
    output logic [         1:0]    m_axi_arburst,
    output logic [         3:0]    m_axi_arcache,
    output logic [         2:0]    m_axi_arprot,
    output logic                   m_axi_arvalid,
    input  wire logic              m_axi_arready,
    // AXI4 read data channel
    input  wire logic [DATA_W-1:0] m_axi_rdata,
    input  wire logic [       1:0] m_axi_rresp,
    input  wire logic              m_axi_rlast,
    input  wire logic              m_axi_rvalid,
    output logic                   m_axi_rready,
    // beats to the stream sink
    output logic                   out_valid,  // registered
    output logic [          31:0]  out_data,
    output logic [           3:0]  out_keep,
    output logic                   out_last,
    output logic                   out_dest,
    input  wire logic              out_ready
);
  localparam int BYTES = DATA_W / 8;
  localparam int BSH = $clog2(BYTES);          // byte offset bits of a bus beat
  localparam int LANES = DATA_W / 32;          // sink words per bus beat
  localparam int LANE_W = LANES > 1 ? $clog2(LANES) : 1;
  localparam int CW = LEN_W + 1;               // beat and word counts
  localparam int OUT_W = $clog2(OUTSTANDING + 1);

  generate
    if (!(DATA_W == 32 || DATA_W == 64)) begin : g_bad_data
      ERROR_read_master_data_width_must_be_32_or_64 u_error ();
    end
    if (!(MAX_BURST == 16 || MAX_BURST == 256)) begin : g_bad_burst
      ERROR_read_master_max_burst_must_be_16_or_256 u_error ();
    end
    if (ADDR_W < 13 || ADDR_W > 64) begin : g_bad_addr
      ERROR_read_master_address_width_must_be_13_to_64 u_error ();
    end
    if (OUTSTANDING < 1) begin : g_bad_outstanding
      ERROR_read_master_outstanding_must_be_at_least_1 u_error ();
    end
  endgenerate

  assign m_axi_arsize = 3'(BSH);
  assign m_axi_arburst = 2'b01;   // INCR
  assign m_axi_arcache = 4'b0011; // normal, non-cacheable, bufferable
  assign m_axi_arprot = 3'b000;

  // The command, held for the run.
  logic [3:0] last_keep_q;
  logic dest_q, err_q;
  logic [CW-1:0] first_beats;
  logic [LANE_W-1:0] first_lead;
  assign first_beats = CW'(({1'b0, go_len} + CW'(go_addr[BSH-1:0]) + CW'(BYTES - 1)) >> BSH);
  assign first_lead = LANES > 1 ? LANE_W'(go_addr[BSH-1:0] >> 2) : '0;
  logic take;
  assign take = go && !running;

  // Address side: the next burst's address and the beats still to request.
  logic [ADDR_W-1:0] ar_addr_q;
  logic [CW-1:0] ar_left_q;
  logic [OUT_W-1:0] outstanding_q;
  // The next burst has min(MAX_BURST, ar_left_q, to_page) beats, to_page = 4096 / BYTES - beat
  // being the rest of the address's 4 KiB page (beat: its bus beat in the page). The three are
  // compared side by side rather than in a chain (6 LUT levels and 5 CARRY4 into ARLEN): both
  // limits are powers of 2, so to_page - 1 is ~beat, to_page <= ar_left_q is ~beat < ar_left_q,
  // and to_page <= MAX_BURST is beat's bits above the burst's all ones. A tie may go either way
  // (the same length). burst_len is ARLEN: the beats - 1 (0 beats, never requested, give 255).
  localparam int BEAT_W = 12 - BSH;
  localparam int MAX_W = $clog2(MAX_BURST);
  logic [BEAT_W-1:0] page_beat, page_rest;  // page_rest = to_page - 1
  logic page_first, left_first;
  logic [7:0] burst_len;
  assign page_beat = ar_addr_q[11:BSH];
  assign page_rest = ~page_beat;
  assign page_first = &page_beat[BEAT_W-1:MAX_W] && CW'(page_rest) < ar_left_q;
  assign left_first = ar_left_q[CW-1:MAX_W] == '0;
  always_comb begin
    if (page_first) burst_len = 8'(page_rest);
    else if (left_first) burst_len = 8'(ar_left_q - 1'b1);
    else burst_len = 8'(MAX_BURST - 1);
  end
  logic ar_hs, r_hs, r_end;
  assign ar_hs = m_axi_arvalid && m_axi_arready;

  always_ff @(posedge clk) begin
    if (rst) begin
      m_axi_arvalid <= 1'b0;
      ar_left_q <= '0;
      outstanding_q <= '0;
    end else begin
      if (take) begin
        ar_left_q <= go_len == '0 ? '0 : first_beats;
      end else if (ar_hs) begin
        ar_left_q <= ar_left_q - CW'(m_axi_arlen) - 1'b1;
      end
      if (ar_hs) m_axi_arvalid <= 1'b0;
      else if (!m_axi_arvalid && !take && ar_left_q != '0 && outstanding_q != OUT_W'(OUTSTANDING))
        m_axi_arvalid <= 1'b1;
      outstanding_q <= outstanding_q + OUT_W'(ar_hs) - OUT_W'(r_end);
    end
  end
  always_ff @(posedge clk) begin
    if (take) ar_addr_q <= {go_addr[ADDR_W-1:BSH], {BSH{1'b0}}};
    else if (ar_hs) ar_addr_q <= ar_addr_q + ((ADDR_W'(m_axi_arlen) + 1'b1) << BSH);
    if (!m_axi_arvalid) begin
      m_axi_araddr <= ar_addr_q;
      m_axi_arlen <= burst_len;
    end
  end

  // Data side: one bus beat held, its lanes taken one per clock (lanes before ADDR skipped,
  // lanes after the end dropped) into a registered output beat.
  logic hold_q;
  logic [DATA_W-1:0] hold_data_q;
  logic [LANE_W-1:0] lane_q, skip_q;
  logic [CW-1:0] r_left_q;     // bus beats still to receive
  logic [CW-1:0] left_q;       // words still to hand on
  logic emit, lane_done, last_lane, out_free;
  assign out_free = !out_valid || out_ready;
  assign emit = hold_q && skip_q == '0 && left_q != '0;
  assign lane_done = hold_q && (!emit || out_free);
  assign last_lane = LANES == 1 || lane_q == LANE_W'(LANES - 1);
  assign m_axi_rready = running && r_left_q != '0 && (!hold_q || (lane_done && last_lane));
  assign r_hs = m_axi_rvalid && m_axi_rready;
  assign r_end = r_hs && m_axi_rlast;
  assign out_dest = dest_q;
  // The run ends when its last beat (TLAST) is taken; the last bus beat's dropped lanes are
  // consumed by then (one clock each, unconditionally).
  assign finished = out_valid && out_last && out_ready;
  assign error = err_q;

  always_ff @(posedge clk) begin
    if (rst) begin
      running <= 1'b0;
      hold_q <= 1'b0;
      err_q <= 1'b0;
      r_left_q <= '0;
      out_valid <= 1'b0;
    end else begin
      if (take) begin
        running <= 1'b1;
        err_q <= 1'b0;
        r_left_q <= go_len == '0 ? '0 : first_beats;
      end else if (finished) begin
        running <= 1'b0;
      end
      if (r_hs) begin
        r_left_q <= r_left_q - 1'b1;
        if (m_axi_rresp != 2'b00) err_q <= 1'b1;
      end
      if (r_hs) hold_q <= 1'b1;
      else if (lane_done && last_lane) hold_q <= 1'b0;
      if ((take && go_len == '0) || (emit && lane_done)) out_valid <= 1'b1;
      else if (out_ready) out_valid <= 1'b0;
    end
  end
  always_ff @(posedge clk) begin
    if (take) begin
      left_q <= CW'(({1'b0, go_len} + CW'(3)) >> 2);
      last_keep_q <= go_len[1:0] == 2'd1 ? 4'b0001 : go_len[1:0] == 2'd2 ? 4'b0011
                   : go_len[1:0] == 2'd3 ? 4'b0111 : 4'b1111;
      skip_q <= first_lead;
      dest_q <= go_dest;
      lane_q <= '0;
      // An empty transfer: one null beat with TLAST.
      out_keep <= 4'b0000;
      out_last <= 1'b1;
    end else if (lane_done) begin
      lane_q <= last_lane ? '0 : lane_q + 1'b1;
      if (emit) begin
        left_q <= left_q - 1'b1;
        out_data <= hold_data_q[32*lane_q+:32];
        out_keep <= left_q == CW'(1) ? last_keep_q : 4'b1111;
        out_last <= left_q == CW'(1);
      end else if (skip_q != '0) begin
        skip_q <= skip_q - 1'b1;
      end
    end
    if (r_hs) hold_data_q <= m_axi_rdata;
  end
endmodule
`default_nettype wire
