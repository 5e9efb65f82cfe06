// Pin-limited harness for placing nlocsm_accel on an iCE40 UP5K (scripts/synth-ice40.sh).
// The accelerator has about 150 AXI ports and the UP5K at most 39 I/O pins, so every input of
// the accelerator comes from a flip-flop of a shift chain fed by one pin, and every output is
// registered and shifted out through another pin. Each port thus has a flip-flop on its far
// side, as in the SoC (the AXI interconnect), nothing of the accelerator can be optimised away,
// and the harness adds no logic level to any path of the accelerator. The accelerator's
// parameters are set on nlocsm_accel itself (Yosys chparam); only the address width reaches the
// harness's ports.
module nlocsm_ice40_harness #(
    parameter int AXIL_ADDR_W = 12
) (
    input  logic clk,
    input  logic rst,       // synchronous, active high, registered here
    input  logic scan_in,   // feeds the chain of accelerator inputs
    input  logic capture,   // 1: load the registered outputs into the shift-out chain
    output logic scan_out
);
  localparam int A = AXIL_ADDR_W;
  localparam int IN_W = 2 * A + 32 + 4 + 5 + 32 + 4 + 3;
  localparam int OUT_W = 7 + 2 + 32 + 2;

  logic rst_q;
  logic [IN_W-1:0] in_chain;
  always_ff @(posedge clk) begin
    rst_q <= rst;
    in_chain <= {in_chain[IN_W-2:0], scan_in};
  end

  logic [A-1:0] awaddr, araddr;
  logic [31:0] wdata, rdata, tdata;
  logic [3:0] wstrb, tkeep;
  logic awvalid, wvalid, bready, arvalid, rready, tvalid, tlast, tdest;
  assign {awaddr, araddr, wdata, wstrb, awvalid, wvalid, bready, arvalid, rready, tdata, tkeep,
          tvalid, tlast, tdest} = in_chain;

  logic awready, wready, bvalid, arready, rvalid, tready, irq;
  logic [1:0] bresp, rresp;
  nlocsm_accel u_accel (
      .clk, .rst(rst_q),
      .s_axil_awaddr(awaddr), .s_axil_awvalid(awvalid), .s_axil_awready(awready),
      .s_axil_wdata(wdata), .s_axil_wstrb(wstrb), .s_axil_wvalid(wvalid),
      .s_axil_wready(wready), .s_axil_bresp(bresp), .s_axil_bvalid(bvalid),
      .s_axil_bready(bready), .s_axil_araddr(araddr), .s_axil_arvalid(arvalid),
      .s_axil_arready(arready), .s_axil_rdata(rdata), .s_axil_rresp(rresp),
      .s_axil_rvalid(rvalid), .s_axil_rready(rready),
      .s_axis_tdata(tdata), .s_axis_tkeep(tkeep), .s_axis_tvalid(tvalid),
      .s_axis_tready(tready), .s_axis_tlast(tlast), .s_axis_tdest(tdest), .irq);

  logic [OUT_W-1:0] out_q, out_chain;
  always_ff @(posedge clk) begin
    out_q <= {awready, wready, bvalid, arready, rvalid, tready, irq, bresp, rdata, rresp};
    out_chain <= capture ? out_q : {out_chain[OUT_W-2:0], 1'b0};
  end
  assign scan_out = out_chain[OUT_W-1];
endmodule
