#pragma once
// The pins of nlocsm_accel and one Verilated configuration behind a small interface, so that
// RtlBus drives every configuration with the same code (one virtual call per clock).

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>

#include <verilated.h>
#include <verilated_fst_c.h>

namespace nlocsm::rtlsim {

struct RtlPins {
  // driven by the master (the bus)
  bool rst = true;
  std::uint32_t awaddr = 0;
  bool awvalid = false;
  std::uint32_t wdata = 0;
  std::uint8_t wstrb = 0;
  bool wvalid = false;
  bool bready = false;
  std::uint32_t araddr = 0;
  bool arvalid = false;
  bool rready = false;
  std::uint32_t tdata = 0;
  std::uint8_t tkeep = 0;
  bool tvalid = false;
  bool tlast = false;
  std::uint8_t tdest = 0;  ///< 0 map, 1 scan, 2 pooled map (TDEST_W = 2)
  // the AXI4 read master's port: driven by the slave memory (AxiSlaveMemory)
  bool m_arready = false;
  std::uint64_t m_rdata = 0;
  std::uint8_t m_rresp = 0;
  bool m_rlast = false, m_rvalid = false;
  // ... and by the accelerator
  std::uint64_t m_araddr = 0;
  std::uint8_t m_arlen = 0, m_arsize = 0, m_arburst = 0, m_arcache = 0, m_arprot = 0;
  bool m_arvalid = false, m_rready = false;
  // driven by the accelerator
  bool awready = false, wready = false, bvalid = false;
  std::uint8_t bresp = 0;
  bool arready = false, rvalid = false;
  std::uint32_t rdata = 0;
  std::uint8_t rresp = 0;
  bool tready = false;
  bool irq = false;
};

class RtlTop {
 public:
  virtual ~RtlTop() = default;
  /// Applies the master's signals of `pins` with the clock low; the accelerator's outputs in
  /// `pins` settle.
  virtual void settle() = 0;
  /// The rising edge; the outputs in `pins` as they are after it.
  virtual void rise() = 0;
  virtual void trace_to(const std::string& path) = 0;

  RtlPins pins;
};

template <class Model>
class VerilatedTop final : public RtlTop {
 public:
  /// Registers and memories start with random values (`--x-initial unique`), so that nothing
  /// relies on a zero that hardware does not give.
  explicit VerilatedTop(std::uint64_t seed) {
    context_.randReset(2);
    context_.randSeed(static_cast<int>(seed % 1000000007u));
    model_ = std::make_unique<Model>(&context_, "nlocsm_accel");
  }
  ~VerilatedTop() override {
    if (trace_) trace_->close();
    model_->final();
  }

  void settle() override {
    const RtlPins& p = pins;
    Model& m = *model_;
    m.clk = 0;
    m.rst = p.rst;
    m.s_axil_awaddr = static_cast<std::decay_t<decltype(m.s_axil_awaddr)>>(p.awaddr);
    m.s_axil_awvalid = p.awvalid;
    m.s_axil_wdata = p.wdata;
    m.s_axil_wstrb = p.wstrb;
    m.s_axil_wvalid = p.wvalid;
    m.s_axil_bready = p.bready;
    m.s_axil_araddr = static_cast<std::decay_t<decltype(m.s_axil_araddr)>>(p.araddr);
    m.s_axil_arvalid = p.arvalid;
    m.s_axil_rready = p.rready;
    m.s_axis_tdata = p.tdata;
    m.s_axis_tkeep = p.tkeep;
    m.s_axis_tvalid = p.tvalid;
    m.s_axis_tlast = p.tlast;
    m.s_axis_tdest = p.tdest;
    m.m_axi_arready = p.m_arready;
    m.m_axi_rdata = static_cast<std::decay_t<decltype(m.m_axi_rdata)>>(p.m_rdata);
    m.m_axi_rresp = p.m_rresp;
    m.m_axi_rlast = p.m_rlast;
    m.m_axi_rvalid = p.m_rvalid;
    m.eval();
    dump();
    read();
  }

  void rise() override {
    model_->clk = 1;
    model_->eval();
    dump();
    read();
  }

  void trace_to(const std::string& path) override {
    // The gate-level models are Verilated without waveforms (src/rtlsim/CMakeLists.txt).
    if constexpr (requires(Model& m, VerilatedFstC* t) { m.trace(t, 99); }) {
      context_.traceEverOn(true);
      trace_ = std::make_unique<VerilatedFstC>();
      model_->trace(trace_.get(), 99);
      trace_->open(path.c_str());
    } else {
      throw std::invalid_argument("this model writes no waveform (a gate-level model): " + path);
    }
  }

 private:
  void read() {
    RtlPins& p = pins;
    const Model& m = *model_;
    p.awready = m.s_axil_awready;
    p.wready = m.s_axil_wready;
    p.bvalid = m.s_axil_bvalid;
    p.bresp = m.s_axil_bresp;
    p.arready = m.s_axil_arready;
    p.rvalid = m.s_axil_rvalid;
    p.rdata = m.s_axil_rdata;
    p.rresp = m.s_axil_rresp;
    p.tready = m.s_axis_tready;
    p.irq = m.irq;
    p.m_araddr = m.m_axi_araddr;
    p.m_arlen = m.m_axi_arlen;
    p.m_arsize = m.m_axi_arsize;
    p.m_arburst = m.m_axi_arburst;
    p.m_arcache = m.m_axi_arcache;
    p.m_arprot = m.m_axi_arprot;
    p.m_arvalid = m.m_axi_arvalid;
    p.m_rready = m.m_axi_rready;
  }
  void dump() {
    if (trace_) trace_->dump(time_);
    ++time_;
  }

  VerilatedContext context_;
  std::unique_ptr<Model> model_;
  std::unique_ptr<VerilatedFstC> trace_;
  std::uint64_t time_ = 0;
};

}  // namespace nlocsm::rtlsim
