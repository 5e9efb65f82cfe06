#include "nlocsm/rtlsim/rtl_bus.hpp"

#include <algorithm>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "axi_memory.hpp"
#include "nlocsm/rtlsim/rtl_configurations.hpp"
#include "rtl_gate_model_headers.inc"
#include "rtl_gate_models.inc"
#include "rtl_model_headers.inc"
#include "rtl_models.inc"
#include "rtl_top.hpp"

namespace nlocsm::rtlsim {
namespace {

template <class Model>
std::unique_ptr<RtlTop> make_verilated(std::uint64_t seed) {
  return std::make_unique<VerilatedTop<Model>>(seed);
}

// The configuration's model: its RTL, or its gate-level netlist (src/rtlsim/CMakeLists.txt);
// nothing when the build has none.
std::unique_ptr<RtlTop> make_top(const std::string& name, bool gate_level, std::uint64_t seed) {
  struct Factory {
    std::string name;
    bool gate_level;
    std::unique_ptr<RtlTop> (*make)(std::uint64_t);
  };
  static const std::vector<Factory> factories = {
#define NLOCSM_RTL_FACTORY(ident, name, overrides) \
  {name, false, &make_verilated<Vnlocsm_accel_##ident>},
#define NLOCSM_GATE_FACTORY(ident, name) {name, true, &make_verilated<Vnlocsm_gate_##ident>},
      NLOCSM_RTL_MODELS(NLOCSM_RTL_FACTORY) NLOCSM_GATE_MODELS(NLOCSM_GATE_FACTORY)
#undef NLOCSM_RTL_FACTORY
#undef NLOCSM_GATE_FACTORY
  };
  for (const Factory& f : factories) {
    if (f.name == name && f.gate_level == gate_level) return f.make(seed);
  }
  return nullptr;
}

std::string joined(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
  return s.empty() ? "none" : s;
}

// The register window of the AXI4-Lite slave (AXIL_ADDR_W = 12).
constexpr std::uint32_t kAddressSpace = 1u << 12;

}  // namespace

RtlBus::RtlBus(const accel::AcceleratorConfig& config, RtlBusOptions options)
    : config_(config), options_(std::move(options)), rng_(options_.stall_seed) {
  const RtlConfiguration* c = find_rtl_configuration(config);
  if (!c) {
    throw std::invalid_argument(
        "no RTL build implements these accelerator parameters; built: " +
        (rtl_configurations().empty() ? std::string("none") : describe_rtl_configurations()));
  }
  configuration_ = c->name;
  top_ = make_top(c->name, options_.gate_level, options_.initial_state_seed);
  if (!top_ && options_.gate_level) {
    throw std::invalid_argument(
        "no gate-level model of the " + c->name +
        " configuration in this build; built: " + joined(gate_level_configurations()));
  }
  if (!top_) throw std::logic_error("no Verilated model named " + c->name);
  system_memory_ = std::make_unique<accel::SystemMemory>(options_.memory.size);
  // Without a read master the top ignores the master's inputs: they stay idle (RtlPins'
  // defaults: ARREADY, RVALID and the data low), and no slave memory answers.
  if (c->config.fetch.read_master) {
    memory_port_ = std::make_unique<AxiSlaveMemory>(c->config, *system_memory_, options_.memory);
  }
  if (!options_.trace_path.empty()) top_->trace_to(options_.trace_path);
  // Synchronous reset over two clocks.
  top_->pins.rst = true;
  clock();
  clock();
  top_->pins.rst = false;
}

RtlBus::~RtlBus() = default;

bool RtlBus::stall() {
  if (options_.stall_probability <= 0.0) return false;
  return std::uniform_real_distribution<double>(0.0, 1.0)(rng_) < options_.stall_probability;
}

AxiSlaveMemory& RtlBus::memory_port() {
  if (!memory_port_) {
    throw std::logic_error("RTL: the " + configuration_ + " configuration has no read master");
  }
  return *memory_port_;
}

void RtlBus::settle() {
  if (!memory_port_) {
    top_->settle();
    return;
  }
  if (top_->pins.rst) {
    // Before reset the top's outputs are random: the slave memory neither answers nor listens.
    top_->pins.m_arready = top_->pins.m_rvalid = false;
    top_->settle();
    return;
  }
  memory_port_->drive(top_->pins);
  top_->settle();
  memory_port_->sample(top_->pins);
}

void RtlBus::rise() {
  top_->rise();
}

void RtlBus::clock() {
  settle();
  rise();
  ++clocks_;
}

void RtlBus::write_system_memory(std::uint64_t address, std::span<const std::uint8_t> bytes) {
  system_memory_->write(address, bytes);
}

bool RtlBus::interrupt() const {
  return top_->pins.irq;
}

RtlBus::Responses RtlBus::transact(std::span<const RegisterWrite> writes,
                                   std::span<const std::uint32_t> reads) {
  for (const RegisterWrite& w : writes) {
    if (w.address >= kAddressSpace) throw std::out_of_range("register address outside the slave");
  }
  for (std::uint32_t a : reads) {
    if (a >= kAddressSpace) throw std::out_of_range("register address outside the slave");
  }
  RtlPins& p = top_->pins;
  const std::uint64_t begin = clocks_;
  Responses out;
  std::size_t aw = 0, w = 0, ar = 0;  // next address, data, read address to present
  while (out.write_responses.size() < writes.size() || out.read_data.size() < reads.size()) {
    // A valid, once raised, stays until its handshake; the next one may follow at once, and
    // address, data and reads go independently of each other.
    if (aw < writes.size() && !p.awvalid && !stall()) {
      p.awvalid = true;
      p.awaddr = writes[aw].address;
    }
    if (w < writes.size() && !p.wvalid && !stall()) {
      p.wvalid = true;
      p.wdata = writes[w].value;
      p.wstrb = writes[w].strobes;
    }
    if (ar < reads.size() && !p.arvalid && !stall()) {
      p.arvalid = true;
      p.araddr = reads[ar];
    }
    p.bready = !stall();
    p.rready = !stall();
    settle();
    const bool aw_hs = p.awvalid && p.awready, w_hs = p.wvalid && p.wready;
    const bool ar_hs = p.arvalid && p.arready;
    if (p.bvalid && p.bready) out.write_responses.push_back(last_response_ = p.bresp);
    if (p.rvalid && p.rready) {
      out.read_data.push_back(p.rdata);
      out.read_responses.push_back(last_response_ = p.rresp);
    }
    rise();
    ++clocks_;
    if (aw_hs) ++aw, p.awvalid = false;
    if (w_hs) ++w, p.wvalid = false;
    if (ar_hs) ++ar, p.arvalid = false;
  }
  p.bready = p.rready = false;
  last_access_clocks_ = clocks_ - begin;
  return out;
}

std::uint32_t RtlBus::write_register_strobed(std::uint32_t address, std::uint32_t value,
                                             std::uint8_t strobes) {
  const RegisterWrite w{address, value, strobes};
  return transact({&w, 1}, {}).write_responses.front();
}

void RtlBus::write_register(std::uint32_t address, std::uint32_t value) {
  write_register_strobed(address, value, 0xF);
}

std::uint32_t RtlBus::read_register(std::uint32_t address) {
  return transact({}, {&address, 1}).read_data.front();
}

std::vector<RtlBus::StreamBeat> RtlBus::beats_of(std::span<const std::uint8_t> bytes) {
  // Four cells or one coordinate word per beat, the last one partial; an empty transfer is one
  // null beat.
  constexpr std::size_t kBeat = accel::kStreamBeatBytes;
  const std::size_t n = std::max<std::size_t>(1, (bytes.size() + kBeat - 1) / kBeat);
  std::vector<StreamBeat> beats(n);
  for (std::size_t b = 0; b < n; ++b) {
    for (std::size_t k = 0; k < kBeat && kBeat * b + k < bytes.size(); ++k) {
      beats[b].data |= std::uint32_t{bytes[kBeat * b + k]} << (8 * k);
      beats[b].keep |= static_cast<std::uint8_t>(1u << k);
    }
  }
  beats.back().last = true;
  return beats;
}

std::uint64_t RtlBus::stream(accel::StreamChannel channel, std::span<const std::uint8_t> bytes) {
  if (channel == accel::StreamChannel::kPooledMap && !config_.match_unit.enabled) {
    throw std::invalid_argument("RtlBus::stream: no pooled map memory (no match unit)");
  }
  return config_.timing.dma_setup_cycles + stream_beats(channel, beats_of(bytes));
}

std::uint64_t RtlBus::stream_beats(accel::StreamChannel channel,
                                   std::span<const StreamBeat> beats) {
  RtlPins& p = top_->pins;
  const std::uint64_t begin = clocks_;
  std::size_t sent = 0;
  while (sent < beats.size()) {
    if (!p.tvalid && !stall()) {
      p.tvalid = true;
      p.tdata = beats[sent].data;
      p.tkeep = beats[sent].keep;
      p.tlast = beats[sent].last;
      p.tdest = static_cast<std::uint8_t>(channel);
    }
    settle();
    const bool beat = p.tvalid && p.tready;
    rise();
    ++clocks_;
    if (beat) ++sent, p.tvalid = false;
  }
  return clocks_ - begin;
}

void RtlBus::wait_for_interrupt() {
  const std::uint64_t begin = clocks_, limit = clocks_ + options_.interrupt_timeout;
  while (!top_->pins.irq) {
    if (clocks_ >= limit) throw std::runtime_error("RTL: no interrupt within the timeout");
    clock();
  }
  last_wait_clocks_ = clocks_ - begin;
}

void RtlBus::start_without_waiting(bool hessian) {
  write_register(accel::reg::kCtrl,
                 accel::reg::kCtrlStart | (hessian ? accel::reg::kCtrlModeHessian : 0u));
}

void RtlBus::idle(std::uint64_t n) {
  for (std::uint64_t k = 0; k < n; ++k) clock();
}

}  // namespace nlocsm::rtlsim
