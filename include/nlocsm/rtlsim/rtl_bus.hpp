#pragma once
// accel::AcceleratorBus on the RTL: a Verilator simulation of rtl/nlocsm_accel.sv driven clock
// by clock. Register accesses are AXI4-Lite transactions, stream() sends AXI4-Stream beats, and
// wait_for_interrupt() clocks until the irq output rises, so accel::AcceleratorDriver and
// everything above it run on the RTL unchanged. Optionally the master inserts random stalls
// (late valid, low ready), and the simulation writes an FST waveform.

#include <cstdint>
#include <memory>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "nlocsm/accel/accelerator_bus.hpp"
#include "nlocsm/accel/accelerator_config.hpp"
#include "nlocsm/accel/read_master.hpp"

namespace nlocsm::rtlsim {

/// The AXI4 slave memory on the read master's port (builds with READ_MASTER = 1; none without):
/// per clock, the chance that ARREADY is low and that a data beat is held back; clocks from an
/// address to its first data beat, uniform in [min, max]; all from one seed. The system memory
/// behind it has `size` bytes (reads beyond: DECERR).
struct AxiMemoryOptions {
  double ar_stall_probability = 0.0;     ///< per clock, ARREADY low
  double r_stall_probability = 0.0;      ///< per clock, a data beat that could go is held back
  int latency_min = 1, latency_max = 1;  ///< clocks from an address to its first beat
  std::uint64_t seed = 1;
  std::uint64_t size = std::uint64_t{1} << 32;
};

struct RtlBusOptions {
  /// Per clock, the chance that the master holds back a valid it could raise, or lowers a ready
  /// (BREADY, RREADY). 0: valid and ready as early as AXI allows.
  double stall_probability = 0.0;
  std::uint64_t stall_seed = 1;
  /// FST waveform of every clock; empty: none.
  std::string trace_path;
  /// wait_for_interrupt() gives up after this many clocks.
  std::uint64_t interrupt_timeout = 50'000'000;
  /// Seed of the random values registers and memories start with before reset.
  std::uint64_t initial_state_seed = 1;
  /// The slave memory on the read master's port and the system memory behind it.
  AxiMemoryOptions memory;
  /// Simulate the configuration's Yosys gate-level netlist (scripts/gate-netlist.sh) instead of
  /// the RTL; only for gate_level_configurations(). No waveform (trace_path must be empty).
  bool gate_level = false;
};

class RtlTop;          // the simulated top (src/rtlsim/rtl_top.hpp)
class AxiSlaveMemory;  // its read master's memory (src/rtlsim/axi_memory.hpp)

class RtlBus final : public accel::AcceleratorBus {
 public:
  /// Simulates the built configuration that implements `config`; throws std::invalid_argument
  /// naming the built ones when there is none.
  explicit RtlBus(const accel::AcceleratorConfig& config, RtlBusOptions options = {});
  ~RtlBus() override;

  void write_register(std::uint32_t address, std::uint32_t value) override;
  std::uint32_t read_register(std::uint32_t address) override;
  /// The clocks of the beats (from the first clock the transfer could start to its last
  /// handshake) after the DMA engine's set-up, TimingConfig::dma_setup_cycles, which is an
  /// assumption about the DMA engine outside the accelerator.
  std::uint64_t stream(accel::StreamChannel channel, std::span<const std::uint8_t> bytes) override;
  void wait_for_interrupt() override;
  /// Into the system memory behind the slave memory model.
  void write_system_memory(std::uint64_t address, std::span<const std::uint8_t> bytes) override;
  accel::SystemMemory& system_memory() { return *system_memory_; }
  /// The slave memory on the read master's port; throws std::logic_error for a build without a
  /// read master (which has none: the master's inputs stay idle).
  AxiSlaveMemory& memory_port();
  /// Clocks the last wait_for_interrupt() took.
  std::uint64_t last_wait_clocks() const { return last_wait_clocks_; }

  /// A write with byte strobes; returns BRESP.
  std::uint32_t write_register_strobed(std::uint32_t address, std::uint32_t value,
                                       std::uint8_t strobes);

  struct RegisterWrite {
    std::uint32_t address = 0, value = 0;
    std::uint8_t strobes = 0xF;
  };
  struct Responses {
    std::vector<std::uint32_t> write_responses;  ///< BRESP of each write, in order
    std::vector<std::uint32_t> read_data, read_responses;
  };
  /// Writes and reads at once, as a master that overlaps them: each next address or data is
  /// offered as soon as the previous one is taken (before its response), reads alongside.
  Responses transact(std::span<const RegisterWrite> writes, std::span<const std::uint32_t> reads);

  struct StreamBeat {
    std::uint32_t data = 0;
    std::uint8_t keep = 0;
    bool last = false;
  };
  /// The beats stream() sends for `bytes`: four bytes a beat, the last one partial and with
  /// TLAST; an empty transfer is one null beat (TKEEP 0) with TLAST.
  static std::vector<StreamBeat> beats_of(std::span<const std::uint8_t> bytes);
  /// Beats as given (TKEEP and TLAST included); returns the clocks they took.
  std::uint64_t stream_beats(accel::StreamChannel channel, std::span<const StreamBeat> beats);
  /// A start written without waiting for the interrupt (tests of a start while busy).
  void start_without_waiting(bool hessian);
  /// Idle clocks.
  void idle(std::uint64_t clocks);

  const std::string& configuration() const { return configuration_; }
  std::uint64_t clocks() const { return clocks_; }
  /// Clocks the last register access took, and its response (0 OKAY, 2 SLVERR).
  std::uint64_t last_access_clocks() const { return last_access_clocks_; }
  std::uint32_t last_response() const { return last_response_; }
  bool interrupt() const;

 private:
  bool stall();
  void clock();   // settles the master's signals, then one rising edge
  void settle();  // the slave memory's outputs, the top's, then the memory sees the handshakes
  void rise();

  accel::AcceleratorConfig config_;
  RtlBusOptions options_;
  std::string configuration_;
  std::unique_ptr<RtlTop> top_;
  std::unique_ptr<accel::SystemMemory> system_memory_;
  std::unique_ptr<AxiSlaveMemory> memory_port_;
  std::uint64_t last_wait_clocks_ = 0;
  std::mt19937_64 rng_;
  std::uint64_t clocks_ = 0;
  std::uint64_t last_access_clocks_ = 0;
  std::uint32_t last_response_ = 0;
};

}  // namespace nlocsm::rtlsim
