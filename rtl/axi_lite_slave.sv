// AXI4-Lite slave port: turns the five channels into one-clock register writes and reads, for
// any valid/ready pattern of the master. Address and data of a write may come in either order or
// together; each is held until both are there and the previous response has been taken. A read
// is answered in the clock after its address, and the response is held until taken. With a
// master that holds the ready signals high, a write and a read each take two clocks. A write
// is performed at most every other clock (never while its response waits), which the register
// file relies on. (AWPROT and ARPROT are not used and therefore not ports; reads have no side
// effects, so the register file needs no read strobe.)
module axi_lite_slave #(
    parameter int ADDR_W = 12
) (
    input  logic              clk,
    input  logic              rst,
    input  logic [ADDR_W-1:0] s_axil_awaddr,
    input  logic              s_axil_awvalid,
    output logic              s_axil_awready,
    input  logic [      31:0] s_axil_wdata,
    input  logic [       3:0] s_axil_wstrb,
    input  logic              s_axil_wvalid,
    output logic              s_axil_wready,
    output logic [       1:0] s_axil_bresp,
    output logic              s_axil_bvalid,
    input  logic              s_axil_bready,
    input  logic [ADDR_W-1:0] s_axil_araddr,
    input  logic              s_axil_arvalid,
    output logic              s_axil_arready,
    output logic [      31:0] s_axil_rdata,
    output logic [       1:0] s_axil_rresp,
    output logic              s_axil_rvalid,
    input  logic              s_axil_rready,
    // register side
    output logic              reg_wr_en,
    output logic [ADDR_W-1:0] reg_wr_addr,
    output logic [      31:0] reg_wr_data,
    output logic [       3:0] reg_wr_strb,
    input  logic              reg_wr_ok,    // address mapped
    output logic [ADDR_W-1:0] reg_rd_addr,
    input  logic [      31:0] reg_rd_data,
    input  logic              reg_rd_ok
);
  localparam logic [1:0] OKAY = 2'b00, SLVERR = 2'b10;

  // Write: hold address and data until both are present.
  logic aw_held, w_held;
  logic [ADDR_W-1:0] aw_addr_q;
  logic [31:0] w_data_q;
  logic [3:0] w_strb_q;
  logic aw_now, w_now;
  assign s_axil_awready = !aw_held;
  assign s_axil_wready = !w_held;
  assign aw_now = s_axil_awvalid && s_axil_awready;
  assign w_now = s_axil_wvalid && s_axil_wready;
  assign reg_wr_en = (aw_held || aw_now) && (w_held || w_now) && !s_axil_bvalid;
  assign reg_wr_addr = aw_held ? aw_addr_q : s_axil_awaddr;
  assign reg_wr_data = w_held ? w_data_q : s_axil_wdata;
  assign reg_wr_strb = w_held ? w_strb_q : s_axil_wstrb;

  always_ff @(posedge clk) begin
    if (rst) begin
      aw_held <= 1'b0;
      w_held <= 1'b0;
      s_axil_bvalid <= 1'b0;
      s_axil_bresp <= OKAY;
    end else begin
      if (reg_wr_en) begin
        aw_held <= 1'b0;
        w_held <= 1'b0;
        s_axil_bvalid <= 1'b1;
        s_axil_bresp <= reg_wr_ok ? OKAY : SLVERR;
      end else begin
        if (aw_now) aw_held <= 1'b1;
        if (w_now) w_held <= 1'b1;
        if (s_axil_bvalid && s_axil_bready) s_axil_bvalid <= 1'b0;
      end
    end
  end
  always_ff @(posedge clk) begin
    if (aw_now) aw_addr_q <= s_axil_awaddr;
    if (w_now) begin
      w_data_q <= s_axil_wdata;
      w_strb_q <= s_axil_wstrb;
    end
  end

  // Read: one outstanding response.
  logic ar_now;
  assign s_axil_arready = !s_axil_rvalid;
  assign ar_now = s_axil_arvalid && s_axil_arready;
  assign reg_rd_addr = s_axil_araddr;
  always_ff @(posedge clk) begin
    if (rst) begin
      s_axil_rvalid <= 1'b0;
      s_axil_rresp <= OKAY;
      s_axil_rdata <= '0;
    end else if (ar_now) begin
      s_axil_rvalid <= 1'b1;
      s_axil_rdata <= reg_rd_data;
      s_axil_rresp <= reg_rd_ok ? OKAY : SLVERR;
    end else if (s_axil_rready) begin
      s_axil_rvalid <= 1'b0;
    end
  end
endmodule
