// The AXI4-Stream sink that fills the local memories (the DMA path of Figure 15). TDEST selects
// the memory: 0 the map (four cells per beat, row-major from the bottom row), 1 the scan (two
// beats per point: x, then y, each a 32-bit word of which the memory keeps the coordinate
// format's low bits). TLAST ends a transfer; the next beat on that channel starts a new one at
// address 0. TKEEP is all ones but in a transfer's last data beat, where it marks the cells
// present (the low ones, as a DMA engine sends them); byte k of data beat j of a map transfer is
// cell 4j + k, and the map size is one past the last cell written. A null beat (TKEEP 0) carries
// nothing: it only ends a transfer with TLAST, and alone it is an empty transfer (size 0). A
// point is stored when both of its beats are whole. Beats past a memory's end are dropped and
// flag an overflow, which clears with the next transfer into that memory. TREADY is low while
// the datapath is busy (it reads the memories). With POOL_BYTES > 0 (the whole-match unit,
// TDEST_W = 2) TDEST 2 is the pooled map, a channel like the map's; beats to TDEST 3 are dropped
// and flag an overflow event (the error bit).
module stream_sink #(
    parameter int MAP_BYTES = 262144,
    parameter int AW = $clog2(MAP_BYTES),
    parameter int SCAN_POINTS = 512,
    parameter int PW = $clog2(SCAN_POINTS + 1),
    parameter int PA = $clog2(SCAN_POINTS),
    parameter int COORD_W = 24,
    parameter int POOL_BYTES = 0,  // 0: no pooled map channel
    parameter int POOL_AW = POOL_BYTES > 0 ? $clog2(POOL_BYTES) : 4,
    parameter int TDEST_W = POOL_BYTES > 0 ? 2 : 1
) (
    input  logic                 clk,
    input  logic                 rst,
    input  logic                 busy,
    input  logic [         31:0] s_axis_tdata,
    input  logic [          3:0] s_axis_tkeep,
    input  logic                 s_axis_tvalid,
    output logic                 s_axis_tready,
    input  logic                 s_axis_tlast,
    input  logic [  TDEST_W-1:0] s_axis_tdest,
    // map memory write port
    output logic                 map_wr_en,
    output logic [         AW-3:0] map_wr_word,
    output logic [         31:0] map_wr_data,
    output logic [          3:0] map_wr_keep,
    output logic [           AW:0] map_bytes,    // cells of the last (or current) map transfer
    output logic                 map_overflow,
    output logic                 map_beat,       // a beat of a map transfer (not a stray null beat)
    // pooled map memory write port (POOL_BYTES > 0; the data and keep are the map port's)
    output logic                 pool_wr_en,
    output logic [    POOL_AW-3:0] pool_wr_word,
    output logic [      POOL_AW:0] pool_bytes,
    output logic                 pool_overflow,
    // scan memory write port
    output logic                 point_wr_en,
    output logic [         PA-1:0] point_wr_addr,
    output logic [2*COORD_W-1:0] point_wr_data,
    output logic [         PW-1:0] scan_points,  // points of the last (or current) transfer
    output logic                 scan_overflow,
    output logic                 overflow_event,  // a beat was dropped this clock
    // the read master (fetch_registers): a transfer is open; a fetch's transfer went bad
    output logic                 map_open,
    output logic                 scan_open,
    input  logic                 map_poison,      // sets the overflow until the next transfer
    input  logic                 scan_poison
);
  assign s_axis_tready = !busy;
  logic beat, null_beat, to_map, to_scan, to_pool, to_none;
  assign beat = s_axis_tvalid && s_axis_tready;
  assign null_beat = s_axis_tkeep == 4'b0;
  assign to_map = s_axis_tdest == TDEST_W'(0);
  assign to_scan = s_axis_tdest == TDEST_W'(1);
  logic scan_beat, scan_null;
  assign scan_beat = beat && to_scan && !null_beat;
  assign scan_null = beat && to_scan && null_beat;
  // Data beats, and null beats that end a transfer or fall inside one (a null beat alone without
  // TLAST is no transfer).
  assign map_beat = beat && to_map && (!null_beat || s_axis_tlast || map_open);

  // Map channel.
  logic map_fits;
  assign map_wr_data = s_axis_tdata;
  assign map_wr_keep = s_axis_tkeep;
  cell_channel #(.BYTES(MAP_BYTES), .AW(AW)) u_map (
      .clk, .rst, .data_beat(beat && to_map && !null_beat), .null_beat(beat && to_map && null_beat),
      .last(s_axis_tlast), .keep(s_axis_tkeep), .poison(map_poison),
      .wr_en(map_wr_en), .wr_word(map_wr_word), .bytes(map_bytes), .overflow(map_overflow),
      .word_fits(map_fits), .open(map_open));

  // Pooled map channel, and the destinations nothing listens to.
  logic pool_fits;
  generate
    if (POOL_BYTES > 0) begin : g_pool
      logic pool_open;
      assign to_pool = s_axis_tdest == TDEST_W'(2);
      cell_channel #(.BYTES(POOL_BYTES), .AW(POOL_AW)) u_pool (
          .clk, .rst, .data_beat(beat && to_pool && !null_beat),
          .null_beat(beat && to_pool && null_beat), .last(s_axis_tlast), .keep(s_axis_tkeep),
          .poison(1'b0), .wr_en(pool_wr_en), .wr_word(pool_wr_word), .bytes(pool_bytes),
          .overflow(pool_overflow), .word_fits(pool_fits), .open(pool_open));
      logic unused_pool;
      assign unused_pool = pool_open;
    end else begin : g_no_pool
      assign to_pool = 1'b0;
      assign pool_wr_en = 1'b0;
      assign pool_wr_word = '0;
      assign pool_bytes = '0;
      assign pool_overflow = 1'b0;
      assign pool_fits = 1'b1;
    end
  endgenerate
  assign to_none = !to_map && !to_scan && !to_pool;

  // Scan channel.
  logic scan_fresh, y_next, x_whole;
  logic [COORD_W-1:0] x_held;
  logic point_fits, y_beat;
  assign y_beat = scan_beat && !scan_fresh && y_next;
  assign point_fits = scan_points < PW'(SCAN_POINTS);
  assign point_wr_en = y_beat && x_whole && s_axis_tkeep == 4'hf && point_fits;
  assign point_wr_addr = scan_points[PA-1:0];
  assign point_wr_data = {x_held, s_axis_tdata[COORD_W-1:0]};

  always_ff @(posedge clk) begin
    if (rst) begin
      scan_fresh <= 1'b1;
      y_next <= 1'b0;
      x_whole <= 1'b0;
      scan_points <= '0;
      scan_overflow <= 1'b0;
    end else if (scan_beat) begin
      scan_fresh <= s_axis_tlast;
      if (scan_fresh || !y_next) begin
        x_held <= s_axis_tdata[COORD_W-1:0];
        x_whole <= s_axis_tkeep == 4'hf;
        y_next <= 1'b1;
        if (scan_fresh) begin
          scan_points <= '0;
          scan_overflow <= 1'b0;
        end
      end else begin
        y_next <= 1'b0;
        if (point_wr_en) scan_points <= scan_points + 1'b1;
        if (x_whole && s_axis_tkeep == 4'hf && !point_fits) scan_overflow <= 1'b1;
      end
    end else if (scan_null && s_axis_tlast) begin
      scan_fresh <= 1'b1;
      y_next <= 1'b0;
      if (scan_fresh) begin  // an empty transfer
        scan_points <= '0;
        scan_overflow <= 1'b0;
      end
    end else if (scan_poison) begin
      scan_overflow <= 1'b1;
    end
  end
  assign scan_open = !scan_fresh;

  assign overflow_event = (beat && to_map && !null_beat && !map_fits) ||
                          (beat && to_pool && !null_beat && !pool_fits) || (beat && to_none) ||
                          (y_beat && x_whole && s_axis_tkeep == 4'hf && !point_fits);
  // A coordinate word's bits above the format are dropped, as the model's memory drops them.
  logic unused;
  assign unused = ^s_axis_tdata[31:COORD_W];
endmodule
