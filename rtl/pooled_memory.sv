`default_nettype none
// The pooled map memory of the whole-match search: ceil(LANES / 2) replicas, all written
// identically, each of BANKS true dual-port block RAM banks serving two lanes (port 0 lane 2j,
// port 1 lane 2j + 1). A cell's address is y POOL_ROW_LEN + x; bank b holds the cells whose
// address is b mod BANKS, so that any BANKS consecutive cells of a row lie in distinct banks and
// a lane reads a row of them in one clock.
//
// Writes come as the stream sink gives them (TDEST 2): byte k of 32-bit beat j is cell 4j + k,
// TKEEP marking the cells present; with BANKS >= 4 a beat writes one cell into each of four
// banks, with BANKS < 4 a bank word holds 4 / BANKS cells of a beat.
module pooled_memory #(
    parameter int LANES = 8,
    parameter int BANKS = 8,
    parameter int POOL_BYTES = 65536,
    parameter int PAW = $clog2(POOL_BYTES),  // cell address width
    parameter int LB = $clog2(BANKS),
    parameter int BI = PAW - LB  // a bank's cell index width
) (
    input  wire logic                     clk,
    input  wire logic                     wr_en,
    input  wire logic [          PAW-3:0] wr_word,   // beat index j
    input  wire logic [             31:0] wr_data,
    input  wire logic [              3:0] wr_keep,
    input  wire logic [LANES*BANKS*BI-1:0] rd_index, // lane l, bank b: [(l*BANKS+b)*BI +: BI]
    output logic      [LANES*BANKS*8-1:0] rd_cells   // one clock later, the same order
);
  localparam int CELLS = BANKS >= 4 ? 1 : 4 / BANKS;  // cells per bank word
  localparam int LC = CELLS > 1 ? $clog2(CELLS) : 0;
  localparam int SW = CELLS > 1 ? LC : 1;
  localparam int WAW = BI - LC;  // word address width
  localparam int WORDS = (POOL_BYTES + BANKS * CELLS - 1) / (BANKS * CELLS);
  localparam int GROUPS = BANKS >= 4 ? BANKS / 4 : 1;  // beats per row of banks
  localparam int LG = GROUPS > 1 ? $clog2(GROUPS) : 0;
  localparam int REPLICAS = (LANES + 1) / 2;

  // Each bank's share of the beat.
  logic [BANKS-1:0] bank_wr;
  logic [BANKS*WAW-1:0] bank_word;
  logic [BANKS*8*CELLS-1:0] bank_data;
  logic [BANKS*CELLS-1:0] bank_keep;
  for (genvar b = 0; b < BANKS; b++) begin : g_write
    if (BANKS >= 4) begin : g_wide
      // Beat j fills banks 4 (j mod GROUPS) .. 4 (j mod GROUPS) + 3, at word j / GROUPS.
      if (GROUPS > 1) begin : g_groups
        assign bank_wr[b] = wr_en && wr_word[LG-1:0] == LG'(b / 4);
      end else begin : g_all
        assign bank_wr[b] = wr_en;
      end
      assign bank_word[b*WAW+:WAW] = WAW'(wr_word >> LG);
      assign bank_data[b*8+:8] = wr_data[8*(b%4)+:8];
      assign bank_keep[b] = wr_keep[b%4];
    end else begin : g_narrow
      // Cells b, b + BANKS, ... of every beat, at word j.
      assign bank_wr[b] = wr_en;
      assign bank_word[b*WAW+:WAW] = WAW'(wr_word);
      for (genvar c = 0; c < CELLS; c++) begin : g_cell
        assign bank_data[(b*CELLS+c)*8+:8] = wr_data[8*(b+BANKS*c)+:8];
        assign bank_keep[b*CELLS+c] = wr_keep[b+BANKS*c];
      end
    end
  end

  for (genvar j = 0; j < REPLICAS; j++) begin : g_replica
    localparam int L0 = 2 * j;
    localparam int L1 = 2 * j + 1 < LANES ? 2 * j + 1 : 2 * j;  // an odd lane count: port 1 idle
    for (genvar b = 0; b < BANKS; b++) begin : g_bank
      logic [BI-1:0] index0, index1;
      logic [SW-1:0] sel0, sel1;
      logic [7:0] cell0, cell1;
      assign index0 = rd_index[(L0*BANKS+b)*BI+:BI];
      assign index1 = rd_index[(L1*BANKS+b)*BI+:BI];
      if (CELLS > 1) begin : g_sel
        assign sel0 = index0[LC-1:0];
        assign sel1 = index1[LC-1:0];
      end else begin : g_nosel
        assign sel0 = 1'b0;
        assign sel1 = 1'b0;
      end
      pooled_bank #(.CELLS(CELLS), .WORDS(WORDS), .WAW(WAW), .SW(SW)) u_bank (
          .clk, .wr_en(bank_wr[b]), .wr_word(bank_word[b*WAW+:WAW]),
          .wr_data(bank_data[b*8*CELLS+:8*CELLS]), .wr_keep(bank_keep[b*CELLS+:CELLS]),
          .rd_word0(index0[BI-1:LC]), .rd_sel0(sel0), .rd_word1(index1[BI-1:LC]), .rd_sel1(sel1),
          .rd_cell0(cell0), .rd_cell1(cell1));
      assign rd_cells[(L0*BANKS+b)*8+:8] = cell0;
      if (2 * j + 1 < LANES) begin : g_port1
        assign rd_cells[(L1*BANKS+b)*8+:8] = cell1;
      end else begin : g_idle
        logic unused;
        assign unused = ^cell1;
      end
    end
  end
endmodule
`default_nettype wire
