// The full map memory of the fine lanes (fine_lanes): two points per clock from each copy of the
// cells, in four banks whose true dual-port block RAMs give each point one port.
//
// A cell (x, y) lives in bank (x + 2y) mod 4 at word a >> 2, a = y row_len + x its row-major
// address. With an even row length this puts
//   - the four cells of every bilinear square (x0 + dx, y0 + dy), dx, dy in {0, 1}, in four
//     different banks (bank (x0 + 2 y0 + dx + 2 dy) mod 4), so one port of each bank reads a
//     point's square in one clock and the two ports serve two points;
//   - the four cells of every stream beat (cells 4j .. 4j + 3, word j in every bank) in four
//     different banks, across a row end too, so a beat is one write per bank, through port 0.
// The bank is a mod 4 when row_len mod 4 = 2, and a mod 4 with bit 1 inverted in odd rows when
// row_len mod 4 = 0: the write side counts beats against row_len / 4 for the row's parity. Each
// bank holds MAP_BYTES / 4 cells, word j of beat j, so every map of up to MAP_BYTES cells with an
// even row length fits (the banks by column and row parity alone do not: the even rows of a map
// with an odd number of rows can hold more than a quarter of its cells).
//
// Writes come from the stream sink while idle (a beat per clock; byte k of beat j is cell
// 4j + k, TKEEP for a partial last beat): registered, then written in the next clock; a new
// transfer starts at word 0. MAP_ROW_LEN must hold the map's row length while its beats arrive.
// Reads: port p (lane p) gives a word address per bank (map_read_parity computes them) and gets
// the four cells one clock later. PORTS = 1, or an even number of ports in PORTS / 2 copies
// written identically.
module map_memory_parity #(
    parameter int MAP_BYTES = 262144,
    parameter int AW = $clog2(MAP_BYTES),
    parameter int PORTS = 2,
    localparam int BAW = AW - 2,  // a bank's word address
    localparam int COPIES = (PORTS + 1) / 2
) (
    input  logic                   clk,
    input  logic [           31:0] row_len,
    // the stream sink's write port
    input  logic                   wr_en,
    input  logic [         AW-3:0] wr_word,
    input  logic [           31:0] wr_data,
    input  logic [            3:0] wr_keep,
    // read ports: port p, bank b at [(4 p + b) BAW +: BAW], its cell at [(4 p + b) 8 +: 8]
    input  logic [4*PORTS*BAW-1:0] rd_addr,
    output logic [  4*PORTS*8-1:0] rd_cell
);
  generate
    if (PORTS < 1 || (PORTS > 1 && PORTS % 2 != 0)) begin : g_bad_ports
      ERROR_map_memory_parity_ports_must_be_1_or_even u_error ();
    end
    if (MAP_BYTES % 4 != 0 || MAP_BYTES < 16) begin : g_bad_map
      ERROR_map_bytes_must_be_a_multiple_of_4_and_at_least_16 u_error ();
    end
  endgenerate

  // The beat, registered.
  logic beat_en, beat_first;
  logic [BAW-1:0] beat_word;
  logic [31:0] beat_data;
  logic [3:0] beat_keep;
  always_ff @(posedge clk) begin
    beat_en <= wr_en;
    beat_first <= wr_word == '0;
    beat_word <= wr_word;
    beat_data <= wr_data;
    beat_keep <= wr_keep;
  end

  // The row parity of the registered beat (row_len mod 4 = 0 only: then no beat crosses a row
  // end): beats counted against row_len / 4 from each transfer's first.
  logic [BAW-1:0] last_column, column_q, column, column_next;
  logic one_column, quad_rows, odd_q, odd, row_end, flip;
  always_ff @(posedge clk) begin
    last_column <= BAW'(row_len[31:2] - 1'b1);
    one_column <= row_len[31:2] == 30'd1;
    quad_rows <= !row_len[1];
  end
  assign column = beat_first ? '0 : column_q;
  assign odd = !beat_first && odd_q;
  assign row_end = beat_first ? one_column : column_q == last_column;
  assign column_next = row_end ? '0 : column + 1'b1;
  always_ff @(posedge clk) begin
    if (beat_en) begin
      column_q <= column_next;
      odd_q <= odd ^ row_end;
    end
  end
  assign flip = odd && quad_rows;
  logic unused;
  assign unused = row_len[0];  // the row length is even (a start is refused otherwise)

  // Bank b takes byte b of the beat, or byte b ^ 2 in an odd row when row_len mod 4 = 0.
  logic [3:0] bank_wr;
  logic [31:0] bank_cells;
  for (genvar b = 0; b < 4; b++) begin : g_route
    assign bank_wr[b] = beat_en && (flip ? beat_keep[b ^ 2] : beat_keep[b]);
    assign bank_cells[8*b+:8] = flip ? beat_data[8*(b^2)+:8] : beat_data[8*b+:8];
  end

  for (genvar c = 0; c < COPIES; c++) begin : g_copy
    for (genvar b = 0; b < 4; b++) begin : g_bank
      localparam int P0 = 2 * c, P1 = PORTS > 1 ? 2 * c + 1 : 0;
      logic [7:0] cell1;
      map_memory_parity_bank #(.DEPTH(MAP_BYTES / 4), .BAW(BAW)) u_bank (
          .clk, .wr_en(bank_wr[b]), .wr_addr(beat_word), .wr_cell(bank_cells[8*b+:8]),
          .rd_addr0(rd_addr[(4*P0+b)*BAW+:BAW]),
          .rd_addr1(PORTS > 1 ? rd_addr[(4*P1+b)*BAW+:BAW] : '0),
          .rd_cell0(rd_cell[(4*P0+b)*8+:8]), .rd_cell1(cell1));
      if (PORTS > 1) begin : g_second
        assign rd_cell[(4*P1+b)*8+:8] = cell1;
      end else begin : g_one_port
        logic unused_port;
        assign unused_port = ^cell1;  // one lane: port 1 reads nothing
      end
    end
  end
endmodule
