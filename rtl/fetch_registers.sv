`default_nettype none
// The fetch's registers and sequence (READ_MASTER = 1; docs/accelerator.md, "The read master"):
// MAP_ADDR, MAP_LENGTH, SCAN_ADDR, SCAN_LENGTH, the FETCH command (bit 0 map, bit 1 scan; both:
// the map, then the scan), STATUS bits 5:3 (fetching, fetch done, fetch error) and the fetch's
// own share of bit 2 (error), which the top ORs into the register file's STATUS. A command is
// checked in the clock after its write (so that a stream beat taken in the write's clock is
// seen): while a call or a fetch runs it is refused with the error bit only; an address that is
// not a multiple of 4, a length beyond the memory (MAP_BYTES, 8 x SCAN_POINTS; the length
// registers keep the bits that hold these) or past the end of the address space, or a stream
// transfer still open on a channel it would fill, refuse it with fetch done and error at once.
// An RRESP error sets fetch error and error and marks that memory bad (poison: as an overflow,
// the next start is refused until a new transfer into it). Writes to the address and length
// registers during a fetch are refused (error bit). irq is also high while fetch done is set.
module fetch_registers #(
    parameter int ADDR_W = 12,      // register bus address width
    parameter int M_ADDR_W = 32,    // the master's address width
    parameter int MAP_BYTES = 262144,
    parameter int SCAN_POINTS = 512,
    // the lengths' hardware widths, set by the top (nlocsm_accel): MAP_BYTES and
    // 8 x SCAN_POINTS fit; LEN_W the wider, the master's
    parameter int MAP_LEN_W,
    parameter int SCAN_LEN_W,
    parameter int LEN_W
) (
    input  wire logic                clk,
    input  wire logic                rst,
    // register bus (axi_lite_slave)
    input  wire logic                wr_en,
    input  wire logic [ADDR_W-1:0]   wr_addr,
    input  wire logic [      31:0]   wr_data,
    input  wire logic [       3:0]   wr_strb,
    output logic                     wr_ok,
    input  wire logic [ADDR_W-1:0]   rd_addr,
    output logic [      31:0]        rd_data,    // 0 where not ours
    output logic                     rd_ok,
    // state of the rest
    input  wire logic                busy,       // a call runs
    input  wire logic                map_open,   // a stream transfer is open on the channel
    input  wire logic                scan_open,
    // the master
    output logic                     go,
    output logic [M_ADDR_W-1:0]      go_addr,
    output logic [   LEN_W-1:0]      go_len,
    output logic                     go_dest,
    input  wire logic                m_finished,
    input  wire logic                m_error,
    // to the top
    output logic                     fetching,   // a command pending or running
    output logic                     map_poison,
    output logic                     scan_poison,
    output logic                     irq
);
  localparam logic [ADDR_W-1:0] STATUS = 'h04, MAP_ADDR_LO = 'hC0, MAP_ADDR_HI = 'hC4,
      MAP_LENGTH = 'hC8, SCAN_ADDR_LO = 'hCC, SCAN_ADDR_HI = 'hD0, SCAN_LENGTH = 'hD4,
      FETCH = 'hD8;
  localparam logic [63:0] ADDR_MASK = M_ADDR_W >= 64 ? '1 : (64'd1 << M_ADDR_W) - 1'b1;

  function automatic logic [31:0] merge(input logic [31:0] old, input logic [31:0] data,
                                        input logic [3:0] strb);
    for (int k = 0; k < 4; k++) merge[8*k+:8] = strb[k] ? data[8*k+:8] : old[8*k+:8];
  endfunction
  // A 64-bit address register's low or high word; the master's address width kept.
  function automatic logic [63:0] merge_lo(input logic [63:0] old, input logic [31:0] data,
                                           input logic [3:0] strb);
    merge_lo = {old[63:32], merge(old[31:0], data, strb)} & ADDR_MASK;
  endfunction
  function automatic logic [63:0] merge_hi(input logic [63:0] old, input logic [31:0] data,
                                           input logic [3:0] strb);
    merge_hi = {merge(old[63:32], data, strb), old[31:0]} & ADDR_MASK;
  endfunction

  logic [63:0] map_addr_q, scan_addr_q;
  logic [MAP_LEN_W-1:0] map_len_q;
  logic [SCAN_LEN_W-1:0] scan_len_q;
  logic [1:0] pending_q;      // a command written in the clock before
  logic active_q, scan_next_q, done_q, fetch_err_q;
  // The fetch's own share of STATUS.error (ORed into the register file's bit when read, cleared
  // with it), so that its events need not reach the register file in the same clock.
  logic error_q, error_event;
  logic go_q, dest_q;

  logic reg_write, fetch_write, status_write;
  assign reg_write = wr_en && (wr_addr == MAP_ADDR_LO || wr_addr == MAP_ADDR_HI ||
                               wr_addr == MAP_LENGTH || wr_addr == SCAN_ADDR_LO ||
                               wr_addr == SCAN_ADDR_HI || wr_addr == SCAN_LENGTH);
  assign fetch_write = wr_en && wr_addr == FETCH && wr_strb[0] && wr_data[1:0] != 2'b00;
  assign status_write = wr_en && wr_addr == STATUS && wr_strb[0];
  assign wr_ok = wr_addr == MAP_ADDR_LO || wr_addr == MAP_ADDR_HI || wr_addr == MAP_LENGTH ||
                 wr_addr == SCAN_ADDR_LO || wr_addr == SCAN_ADDR_HI || wr_addr == SCAN_LENGTH ||
                 wr_addr == FETCH;
  assign fetching = active_q || pending_q != 2'b00;

  always_ff @(posedge clk) begin
    if (rst) begin
      map_addr_q <= '0;
      scan_addr_q <= '0;
      map_len_q <= '0;
      scan_len_q <= '0;
    end else if (reg_write && !fetching) begin
      case (wr_addr)
        MAP_ADDR_LO: map_addr_q <= merge_lo(map_addr_q, wr_data, wr_strb);
        MAP_ADDR_HI: map_addr_q <= merge_hi(map_addr_q, wr_data, wr_strb);
        MAP_LENGTH: map_len_q <= MAP_LEN_W'(merge(32'(map_len_q), wr_data, wr_strb));
        SCAN_ADDR_LO: scan_addr_q <= merge_lo(scan_addr_q, wr_data, wr_strb);
        SCAN_ADDR_HI: scan_addr_q <= merge_hi(scan_addr_q, wr_data, wr_strb);
        SCAN_LENGTH: scan_len_q <= SCAN_LEN_W'(merge(32'(scan_len_q), wr_data, wr_strb));
        default: ;
      endcase
    end
  end

  // The command's checks.
  function automatic logic fits(input logic [63:0] addr, input logic [LEN_W-1:0] len,
                                input logic [LEN_W:0] capacity);
    logic [64:0] end_addr;
    end_addr = {1'b0, addr} + 65'(len);
    fits = addr[1:0] == 2'b00 && {1'b0, len} <= capacity &&
           (M_ADDR_W >= 64 || end_addr <= (65'd1 << M_ADDR_W));
  endfunction
  // Registered: a command is checked at least two clocks after the registers' last write (the
  // AXI-Lite slave writes at most every other clock).
  logic map_fits_q, scan_fits_q;
  always_ff @(posedge clk) begin
    map_fits_q <= fits(map_addr_q, LEN_W'(map_len_q), (LEN_W + 1)'(MAP_BYTES));
    scan_fits_q <= fits(scan_addr_q, LEN_W'(scan_len_q), (LEN_W + 1)'(8 * SCAN_POINTS));
  end
  logic valid_cmd, open_cmd;
  assign valid_cmd = (!pending_q[0] || map_fits_q) && (!pending_q[1] || scan_fits_q);
  assign open_cmd = (pending_q[0] && map_open) || (pending_q[1] && scan_open);
  logic checking, refuse_busy, refuse, accept;
  assign checking = pending_q != 2'b00;
  assign refuse_busy = checking && (busy || active_q);
  assign refuse = checking && !refuse_busy && (!valid_cmd || open_cmd);
  assign accept = checking && !refuse_busy && !refuse;
  // A channel finished (registered, so that the master's last beat and the register file's
  // error bit are a clock apart): the scan follows the map when both were asked for.
  logic phase_end, phase_err;
  always_ff @(posedge clk) begin
    if (rst) begin
      phase_end <= 1'b0;
      phase_err <= 1'b0;
    end else begin
      phase_end <= active_q && m_finished;
      phase_err <= active_q && m_finished && m_error;
    end
  end

  always_ff @(posedge clk) begin
    if (rst) begin
      pending_q <= '0;
      active_q <= 1'b0;
      scan_next_q <= 1'b0;
      done_q <= 1'b0;
      fetch_err_q <= 1'b0;
      error_q <= 1'b0;
      go_q <= 1'b0;
      dest_q <= 1'b0;
    end else begin
      pending_q <= fetch_write ? wr_data[1:0] : 2'b00;
      go_q <= 1'b0;
      if (status_write) begin
        if (wr_data[4]) done_q <= 1'b0;
        if (wr_data[5]) fetch_err_q <= 1'b0;
        if (wr_data[2]) error_q <= 1'b0;
      end
      if (error_event) error_q <= 1'b1;
      if (refuse) done_q <= 1'b1;
      if (accept) begin
        active_q <= 1'b1;
        done_q <= 1'b0;
        go_q <= 1'b1;
        dest_q <= !pending_q[0];
        scan_next_q <= pending_q[0] && pending_q[1];
      end
      if (phase_end) begin
        if (phase_err) fetch_err_q <= 1'b1;
        if (scan_next_q) begin
          go_q <= 1'b1;
          dest_q <= 1'b1;
          scan_next_q <= 1'b0;
        end else begin
          active_q <= 1'b0;
          done_q <= 1'b1;
        end
      end
    end
  end
  // go_q is high only with the master idle: after an accept (no fetch active, so the master is
  // not running), or at phase_end, a clock after finished ended its run.
  assign go = go_q;
  assign go_dest = dest_q;
  assign go_addr = M_ADDR_W'(dest_q ? scan_addr_q : map_addr_q);
  assign go_len = dest_q ? LEN_W'(scan_len_q) : LEN_W'(map_len_q);
  assign map_poison = phase_err && !dest_q;
  assign scan_poison = phase_err && dest_q;
  assign error_event = refuse_busy || refuse || phase_err ||
                       (reg_write && fetching);
  assign irq = done_q;

  always_comb begin
    rd_ok = 1'b1;
    rd_data = '0;
    case (rd_addr)
      STATUS: begin
        rd_ok = 1'b0;  // the register file answers; these are bits 5:3 and a share of bit 2
        rd_data = {26'b0, fetch_err_q, done_q, fetching, error_q, 2'b00};
      end
      MAP_ADDR_LO: rd_data = map_addr_q[31:0];
      MAP_ADDR_HI: rd_data = map_addr_q[63:32];
      MAP_LENGTH: rd_data = 32'(map_len_q);
      SCAN_ADDR_LO: rd_data = scan_addr_q[31:0];
      SCAN_ADDR_HI: rd_data = scan_addr_q[63:32];
      SCAN_LENGTH: rd_data = 32'(scan_len_q);
      FETCH: rd_data = '0;
      default: rd_ok = 1'b0;
    endcase
  end
endmodule
`default_nettype wire
