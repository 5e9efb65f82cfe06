#include "nlocsm/rtlsim/rtl_bus.hpp"

#include <functional>
#include <stdexcept>
#include <vector>

#include "nlocsm/rtlsim/rtl_configurations.hpp"
#include "rtl_model_headers.inc"
#include "rtl_models.inc"
#include "rtl_top.hpp"

namespace nlocsm::rtlsim {
namespace {

std::unique_ptr<RtlTop> make_top(const std::string& name) {
  static const std::vector<std::pair<std::string, std::function<std::unique_ptr<RtlTop>()>>>
      factories = {
#define NLOCSM_RTL_FACTORY(model, overrides) \
  {#model, [] { return std::unique_ptr<RtlTop>(new VerilatedTop<Vnlocsm_accel_##model>()); }},
          NLOCSM_RTL_MODELS(NLOCSM_RTL_FACTORY)
#undef NLOCSM_RTL_FACTORY
      };
  for (const auto& [n, make] : factories) {
    if (n == name) return make();
  }
  throw std::logic_error("no Verilated model named " + name);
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
  top_ = make_top(c->name);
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

void RtlBus::clock() {
  top_->settle();
  top_->rise();
  ++clocks_;
}

bool RtlBus::interrupt() const {
  return top_->pins.irq;
}

std::uint32_t RtlBus::write_register_strobed(std::uint32_t address, std::uint32_t value,
                                             std::uint8_t strobes) {
  if (address >= kAddressSpace) throw std::out_of_range("register address outside the slave");
  RtlPins& p = top_->pins;
  const std::uint64_t begin = clocks_;
  bool aw_done = false, w_done = false, b_done = false;
  while (!b_done) {
    // A valid, once raised, stays until its handshake; address and data go independently.
    if (!aw_done && !p.awvalid && !stall()) p.awvalid = true;
    if (!w_done && !p.wvalid && !stall()) p.wvalid = true;
    p.awaddr = address;
    p.wdata = value;
    p.wstrb = strobes;
    p.bready = !stall();
    top_->settle();
    const bool aw = p.awvalid && p.awready, w = p.wvalid && p.wready, b = p.bvalid && p.bready;
    if (b) last_response_ = p.bresp;
    top_->rise();
    ++clocks_;
    if (aw) aw_done = true, p.awvalid = false;
    if (w) w_done = true, p.wvalid = false;
    if (b) b_done = true;
  }
  p.bready = false;
  last_access_clocks_ = clocks_ - begin;
  return last_response_;
}

void RtlBus::write_register(std::uint32_t address, std::uint32_t value) {
  write_register_strobed(address, value, 0xF);
}

std::uint32_t RtlBus::read_register(std::uint32_t address) {
  if (address >= kAddressSpace) throw std::out_of_range("register address outside the slave");
  RtlPins& p = top_->pins;
  const std::uint64_t begin = clocks_;
  bool ar_done = false, r_done = false;
  std::uint32_t data = 0;
  while (!r_done) {
    if (!ar_done && !p.arvalid && !stall()) p.arvalid = true;
    p.araddr = address;
    p.rready = !stall();
    top_->settle();
    const bool ar = p.arvalid && p.arready, r = p.rvalid && p.rready;
    if (r) data = p.rdata, last_response_ = p.rresp;
    top_->rise();
    ++clocks_;
    if (ar) ar_done = true, p.arvalid = false;
    if (r) r_done = true;
  }
  p.rready = false;
  last_access_clocks_ = clocks_ - begin;
  return data;
}

std::uint64_t RtlBus::stream(accel::StreamChannel channel, std::span<const std::uint8_t> bytes) {
  RtlPins& p = top_->pins;
  // Four cells or one coordinate word per beat; an empty transfer is one null beat.
  constexpr std::size_t kBeat = accel::kStreamBeatBytes;
  const std::size_t beats = std::max<std::size_t>(1, (bytes.size() + kBeat - 1) / kBeat);
  const std::uint64_t begin = clocks_;
  std::size_t sent = 0;
  while (sent < beats) {
    if (!p.tvalid && !stall()) {
      std::uint32_t word = 0;
      std::uint8_t keep = 0;
      for (std::size_t k = 0; k < kBeat && kBeat * sent + k < bytes.size(); ++k) {
        word |= std::uint32_t{bytes[kBeat * sent + k]} << (8 * k);
        keep |= static_cast<std::uint8_t>(1u << k);
      }
      p.tvalid = true;
      p.tdata = word;
      p.tkeep = keep;
      p.tlast = sent + 1 == beats;
      p.tdest = channel == accel::StreamChannel::kScan;
    }
    top_->settle();
    const bool beat = p.tvalid && p.tready;
    top_->rise();
    ++clocks_;
    if (beat) ++sent, p.tvalid = false;
  }
  return config_.timing.dma_setup_cycles + (clocks_ - begin);
}

void RtlBus::wait_for_interrupt() {
  const std::uint64_t limit = clocks_ + options_.interrupt_timeout;
  while (!top_->pins.irq) {
    if (clocks_ >= limit) throw std::runtime_error("RTL: no interrupt within the timeout");
    clock();
  }
}

void RtlBus::start_without_waiting(bool hessian) {
  write_register(accel::reg::kCtrl,
                 accel::reg::kCtrlStart | (hessian ? accel::reg::kCtrlModeHessian : 0u));
}

void RtlBus::idle(std::uint64_t n) {
  for (std::uint64_t k = 0; k < n; ++k) clock();
}

}  // namespace nlocsm::rtlsim
