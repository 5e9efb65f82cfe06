// The pipeline control: after the CORDIC, one point enters the datapath every slot of
// INITIATION_INTERVAL clocks, and a tag (valid, last) travels with each point, stage by stage
// (INITIATION_INTERVAL >= 6, the paper's synchronous pipeline: every stage holds a point for a
// whole slot) or register level by level (INITIATION_INTERVAL = 1). The tag at the MAC tells it
// when to accumulate; the last point's tag leaving the MAC ends the call.
//
// Clocks of a call with n points (the cycle model's count, accel::pipeline_cycles):
//   CORDIC ITERATIONS + 2, then II >= 6: II (n - 1) + II x stages (5 fine, 3 coarse);
//   II = 1: n - 1 + 23 fine (stage clocks 3, 6, 5, 3, 6), n - 1 + 15 coarse (3, 6, 6).
module pipeline_control #(
    parameter int INITIATION_INTERVAL = 6,
    parameter int SCAN_POINTS = 512,
    parameter int PW = $clog2(SCAN_POINTS + 1),  // point count width
    parameter int PA = $clog2(SCAN_POINTS),      // point address width
    parameter int PH_W = 3
) (
    input  logic            clk,
    input  logic            rst,
    input  logic            start,             // accepted start, one clock
    input  logic            hessian,           // mode of the call (fixed while busy)
    input  logic [  PW-1:0] points,            // points of the call (fixed while busy)
    input  logic            cordic_finishing,  // last clock of the CORDIC
    output logic            point_rd_en,
    output logic [  PA-1:0] point_rd_addr,
    output logic [PH_W-1:0] ph,
    output logic            slot_end,
    output logic            mac_en,
    output logic            score_en,
    output logic            done               // one clock; the call ends at its edge
);
  localparam bit PIPELINED = INITIATION_INTERVAL == 1;
  // Tag positions: stages (shared datapath) or register levels (pipelined datapath).
  localparam int TAGS = PIPELINED ? 23 : 5;
  localparam int LAST_FINE = PIPELINED ? 22 : 4;
  localparam int LAST_COARSE = PIPELINED ? 14 : 2;

  logic running;
  logic [PW-1:0] next_point;
  logic [TAGS-1:0] tag_valid, tag_last;
  logic boundary;  // a point may enter the datapath at the coming edge

  assign slot_end = running && (PIPELINED || ph == PH_W'(INITIATION_INTERVAL - 1));
  assign boundary = cordic_finishing || (running && slot_end);
  assign point_rd_en = boundary && next_point < points;
  assign point_rd_addr = next_point[PA-1:0];

  logic final_valid, final_last;
  assign final_valid = hessian ? tag_valid[LAST_FINE] : tag_valid[LAST_COARSE];
  assign final_last = hessian ? tag_last[LAST_FINE] : tag_last[LAST_COARSE];
  // Tags past the MAC position stay behind after a coarse call; only a running call counts.
  assign mac_en = running && hessian && tag_valid[LAST_FINE];
  assign score_en = running && !hessian && tag_valid[LAST_COARSE];
  assign done = (cordic_finishing && points == '0) || (running && slot_end && final_valid && final_last);

  always_ff @(posedge clk) begin
    if (rst || start) begin
      running <= 1'b0;
      next_point <= '0;
      tag_valid <= '0;
      tag_last <= '0;
      ph <= '0;
    end else begin
      if (cordic_finishing) begin
        running <= points != '0;
        ph <= '0;
      end else if (running) begin
        ph <= (PIPELINED || ph == PH_W'(INITIATION_INTERVAL - 1)) ? '0 : ph + 1'b1;
      end
      if (done) running <= 1'b0;
      if (boundary) begin
        tag_valid <= {tag_valid[TAGS-2:0], point_rd_en};
        tag_last <= {tag_last[TAGS-2:0], next_point == points - 1'b1};
      end
      if (point_rd_en) next_point <= next_point + 1'b1;
    end
  end
endmodule
