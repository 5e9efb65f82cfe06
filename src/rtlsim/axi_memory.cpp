#include "axi_memory.hpp"

#include <algorithm>
#include <array>
#include <span>

namespace nlocsm::rtlsim {

AxiSlaveMemory::AxiSlaveMemory(const accel::AcceleratorConfig& config,
                               const accel::SystemMemory& memory, AxiMemoryOptions options)
    : config_(config), memory_(memory), options_(options), rng_(options.seed) {}

bool AxiSlaveMemory::chance(double p) {
  return p > 0.0 && std::uniform_real_distribution<double>(0.0, 1.0)(rng_) < p;
}

void AxiSlaveMemory::drive(RtlPins& p) {
  p.m_arready = !chance(options_.ar_stall_probability);
  // A data beat, once offered, stays until taken (AXI); the next may be held back.
  if (!r_offered_ && !pending_.empty() && now_ >= pending_.front().ready_at &&
      !chance(options_.r_stall_probability)) {
    // The beat, read once: it stays on the bus, unchanged, until the master takes it.
    r_offered_ = true;
    const Pending& b = pending_.front();
    const std::size_t bytes = static_cast<std::size_t>(config_.fetch.data_bits / 8);
    const std::uint64_t a = b.address + static_cast<std::uint64_t>(b.next) * bytes;
    std::array<std::uint8_t, 8> lanes{};
    memory_.read(a, std::span<std::uint8_t>(lanes.data(), bytes));
    r_data_ = 0;
    for (std::size_t k = 0; k < bytes; ++k) r_data_ |= std::uint64_t{lanes[k]} << (8 * k);
    r_resp_ = static_cast<std::uint8_t>(memory_.response(a, bytes));
    r_last_ = b.next + 1 == b.beats;
  }
  p.m_rvalid = r_offered_;
  if (r_offered_) {
    p.m_rdata = r_data_;
    p.m_rresp = r_resp_;
    p.m_rlast = r_last_;
  } else {
    // Not valid: anything; keep it changing so that nothing relies on it.
    p.m_rdata = rng_();
    p.m_rresp = static_cast<std::uint8_t>(rng_() & 3);
    p.m_rlast = rng_() & 1;
  }
}

void AxiSlaveMemory::sample(const RtlPins& p) {
  const std::uint64_t bytes = static_cast<std::uint64_t>(config_.fetch.data_bits / 8);
  if (p.m_arvalid && ar_waiting_ && (p.m_araddr != ar_addr_ || p.m_arlen != ar_len_)) {
    violations_.push_back("ARADDR or ARLEN changed while ARVALID waited for ARREADY");
  }
  if (!p.m_arvalid && ar_waiting_) violations_.push_back("ARVALID dropped before ARREADY");
  ar_waiting_ = p.m_arvalid && !p.m_arready;
  ar_addr_ = p.m_araddr;
  ar_len_ = p.m_arlen;
  if (p.m_arvalid && p.m_arready) {
    const int beats = p.m_arlen + 1;
    const Seen s{p.m_araddr, beats};
    seen_.push_back(s);
    const std::uint64_t last = s.address + static_cast<std::uint64_t>(beats) * bytes - 1;
    if (p.m_arburst != 1) violations_.push_back("ARBURST is not INCR");
    if ((1u << p.m_arsize) != bytes) violations_.push_back("ARSIZE is not the data width");
    // What axi_read_master.sv drives: normal, non-cacheable, bufferable; unprivileged, secure,
    // data.
    if (p.m_arcache != 0b0011) violations_.push_back("ARCACHE is not 0011");
    if (p.m_arprot != 0) violations_.push_back("ARPROT is not 000");
    if (beats > config_.fetch.max_burst) violations_.push_back("a burst longer than the limit");
    if (s.address / 4096 != last / 4096) violations_.push_back("a burst crosses 4 KiB");
    if (s.address % bytes != 0) violations_.push_back("an address not aligned to the data width");
    const int latency = std::uniform_int_distribution<int>(
        options_.latency_min, std::max(options_.latency_min, options_.latency_max))(rng_);
    pending_.push_back({s.address, beats, 0, now_ + static_cast<std::uint64_t>(latency)});
    max_outstanding_ = std::max(max_outstanding_, pending_.size());
  }
  if (p.m_rvalid && p.m_rready) {
    r_offered_ = false;
    if (++pending_.front().next == pending_.front().beats) pending_.pop_front();
  }
  ++now_;
}

}  // namespace nlocsm::rtlsim
