#pragma once
// Counts, for every net bit of a Verilated gate-level netlist (its nets made public by
// asic/harness/CMakeLists.txt), how often it changes between consecutive evaluations and in how many clocks it is high: the
// switching activity that OpenSTA's power analysis needs, streamed instead of a VCD (a frame is
// hundreds of thousands of clocks of ~50,000 nets).

#include <cstdint>
#include <cstring>
#include <ostream>
#include <string>
#include <vector>

#include <verilated.h>
#include <verilated_syms.h>

namespace nlocsm::asic {

/// Verilator's encoding of an escaped identifier back to the netlist's name: "__DOT__" is '.',
/// "__0XX" the character 0xXX (Yosys names such as \u_mac.$abc$123$n45 keep their characters).
std::string netlist_name(const std::string& v);

class ToggleCounter {
 public:
  /// The scalar and packed variables of `top_scope` (the flattened netlist's top) and the
  /// access counters (n_reads, n_writes) of every memory model below it.
  ToggleCounter(VerilatedContext& context, const std::string& top_scope);
  /// Starts counting from the current values, every count at zero.
  void start();
  /// After every evaluation: changes since the previous one. `rising` marks the evaluation
  /// after a rising clock edge, which also counts a clock and the high bits (duty).
  void sample(bool rising);
  std::uint64_t clocks() const { return clocks_; }
  /// Before the model goes away: the access counters read one last time, no pointer into the
  /// model kept (write() works after it).
  void detach();
  /// "clocks N" then "net NAME BIT TOGGLES HIGH_CLOCKS" for every bit that toggled or was high,
  /// then "memory SCOPE READS WRITES".
  void write(std::ostream& out) const;

 private:
  struct Signal {
    std::string name;
    const std::uint32_t* data;  // little-endian words (Verilator's layout on x86-64)
    int bits;
    int lsb;  // the declared index of bit 0
    std::size_t first;  // offset into previous_, counts
  };
  struct Memory {
    std::string scope;
    const std::uint64_t* reads;
    const std::uint64_t* writes;
    std::uint64_t reads0 = 0, writes0 = 0;
    std::uint64_t reads_final = 0, writes_final = 0;
  };
  std::vector<Signal> signals_;
  std::vector<Memory> memories_;
  std::vector<std::uint32_t> previous_;
  std::vector<std::uint64_t> toggles_, high_;
  std::uint64_t clocks_ = 0;
  bool running_ = false;
  bool detached_ = false;
};

}  // namespace nlocsm::asic
