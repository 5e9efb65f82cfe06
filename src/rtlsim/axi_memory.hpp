#pragma once
// An AXI4 slave memory on the read master's port of the simulated top (RtlBus): bursts answered
// from an accel::SystemMemory (SLVERR where it fails, DECERR beyond its size), with a random
// latency from each address to its first data beat and random back-pressure (ARREADY low, RVALID
// held back), all from one seed (AxiMemoryOptions, rtl_bus.hpp). It checks the master's side
// of the protocol and records every burst.

#include <cstdint>
#include <deque>
#include <random>
#include <string>
#include <vector>

#include "nlocsm/accel/accelerator_config.hpp"
#include "nlocsm/accel/read_master.hpp"
#include "nlocsm/rtlsim/rtl_bus.hpp"
#include "rtl_top.hpp"

namespace nlocsm::rtlsim {

class AxiSlaveMemory {
 public:
  AxiSlaveMemory(const accel::AcceleratorConfig& config, const accel::SystemMemory& memory,
                 AxiMemoryOptions options);

  /// Before the top settles: ARREADY and the R channel (a beat's data and response read from
  /// the memory once, when it is first offered, and held until taken).
  void drive(RtlPins& pins);
  /// After it settled (the clock's handshakes), then the edge.
  void sample(const RtlPins& pins);

  struct Seen {
    std::uint64_t address = 0;
    int beats = 0;
  };
  const std::vector<Seen>& bursts() const { return seen_; }
  /// Protocol rules the master broke (empty: none).
  const std::vector<std::string>& violations() const { return violations_; }
  std::size_t max_outstanding() const { return max_outstanding_; }
  void clear_log() { seen_.clear(); }

 private:
  struct Pending {
    std::uint64_t address = 0;
    int beats = 0, next = 0;
    std::uint64_t ready_at = 0;
  };
  bool chance(double p);

  accel::AcceleratorConfig config_;
  const accel::SystemMemory& memory_;
  AxiMemoryOptions options_;
  std::mt19937_64 rng_;
  std::deque<Pending> pending_;
  std::vector<Seen> seen_;
  std::vector<std::string> violations_;
  std::uint64_t now_ = 0;
  bool r_offered_ = false;    // RVALID raised, waiting for RREADY
  std::uint64_t r_data_ = 0;  // the offered beat, as read when it was first offered
  std::uint8_t r_resp_ = 0;
  bool r_last_ = false;
  bool ar_waiting_ = false;  // ARVALID seen without its handshake
  std::uint64_t ar_addr_ = 0;
  int ar_len_ = 0;
  std::size_t max_outstanding_ = 0;
};

}  // namespace nlocsm::rtlsim
