`default_nettype none
// One map-like channel of the stream sink: a transfer of cells, four per beat, into a memory of
// BYTES cells. TLAST ends a transfer; the next beat starts a new one at word 0. The size is one
// past the last cell written (TKEEP marks the low cells present in a transfer's last beat); a null
// beat (TKEEP 0) only ends a transfer, and alone it is an empty one (size 0). Beats past the
// memory's end are dropped (word_fits low; the sink raises its overflow event) and flag an
// overflow, which clears with the next transfer.
module cell_channel #(
    parameter int BYTES = 262144,
    parameter int AW = $clog2(BYTES)
) (
    input  wire logic          clk,
    input  wire logic          rst,
    input  wire logic          data_beat,   // an accepted beat with cells on this channel
    input  wire logic          null_beat,   // an accepted beat without cells on this channel
    input  wire logic          last,
    input  wire logic [   3:0] keep,
    input  wire logic          poison,      // sets the overflow until the next transfer
    output logic               wr_en,
    output logic      [AW-3:0] wr_word,
    output logic      [  AW:0] bytes,       // cells of the last (or current) transfer
    output logic               overflow,
    output logic               word_fits,   // a data beat now is written (else dropped)
    output logic               open         // a transfer is open
);
  localparam int WORDS = BYTES / 4;
  localparam int WW = AW - 1;  // word index width: 0 .. WORDS

  logic fresh;  // the next beat starts a transfer
  logic [WW-1:0] next_word, word;
  logic next_fits;  // next_word < WORDS, registered with it
  assign word = fresh ? '0 : next_word;
  assign word_fits = fresh || next_fits;
  assign wr_en = data_beat && word_fits;
  assign wr_word = word[AW-3:0];
  assign open = !fresh;
  logic [1:0] last_kept;  // highest cell present in the beat
  always_comb begin
    casez (keep)
      4'b1???: last_kept = 2'd3;
      4'b01??: last_kept = 2'd2;
      4'b001?: last_kept = 2'd1;
      default: last_kept = 2'd0;
    endcase
  end

  logic fresh_d, overflow_d;
  logic [WW-1:0] next_word_d;
  logic [AW:0] bytes_d;
  always_comb begin
    fresh_d = fresh;
    next_word_d = next_word;
    bytes_d = bytes;
    overflow_d = overflow;
    if (data_beat) begin
      fresh_d = last;
      next_word_d = word_fits ? word + 1'b1 : word;
      overflow_d = (!fresh && overflow) || !word_fits;
      if (word_fits) bytes_d = {word, last_kept} + 1'b1;
    end else if (null_beat && last) begin
      fresh_d = 1'b1;
      if (fresh) begin  // an empty transfer
        bytes_d = '0;
        overflow_d = 1'b0;
      end
    end else if (poison) begin
      overflow_d = 1'b1;
    end
  end
  always_ff @(posedge clk) begin
    if (rst) begin
      fresh <= 1'b1;
      next_word <= '0;
      next_fits <= 1'b1;
      bytes <= '0;
      overflow <= 1'b0;
    end else begin
      fresh <= fresh_d;
      next_word <= next_word_d;
      next_fits <= next_word_d < WW'(WORDS);
      bytes <= bytes_d;
      overflow <= overflow_d;
    end
  end
endmodule
`default_nettype wire
