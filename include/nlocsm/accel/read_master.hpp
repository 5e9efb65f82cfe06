#pragma once
// What the AXI4 read master needs beside the registers: the system memory it reads (the model's
// and RtlBus's AXI4 slave memory hold one each), the fetch's rules (alignment, lengths, bursts),
// and the build-information registers that a configuration answers (ID, version, parameters),
// which the model returns and the driver checks (docs/accelerator.md, "The read master").

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "nlocsm/accel/accelerator_bus.hpp"
#include "nlocsm/accel/accelerator_config.hpp"

namespace nlocsm::accel {

/// AXI read responses.
inline constexpr std::uint32_t kRespOkay = 0, kRespSlvErr = 2, kRespDecErr = 3;

/// Byte-addressed system memory of `size` bytes (sparse, 4 KiB pages; unwritten bytes read 0).
/// Reads at or beyond the size answer DECERR; ranges marked failing answer SLVERR.
class SystemMemory {
 public:
  explicit SystemMemory(std::uint64_t size = std::uint64_t{1} << 32) : size_(size) {}

  /// Throws std::out_of_range when the bytes do not fit below the size.
  void write(std::uint64_t address, std::span<const std::uint8_t> bytes);
  std::uint8_t byte(std::uint64_t address) const;
  /// The bytes from `address` into `out` (unwritten ones and those at or beyond the size: 0).
  void read(std::uint64_t address, std::span<std::uint8_t> out) const;
  /// Reads of [address, address + length) answer SLVERR from now on.
  void fail(std::uint64_t address, std::uint64_t length);
  void clear_failures() { failures_.clear(); }
  /// The response to a read of the bytes [address, address + length).
  std::uint32_t response(std::uint64_t address, std::uint64_t length) const;
  std::uint64_t size() const { return size_; }

 private:
  std::uint64_t size_;
  std::unordered_map<std::uint64_t, std::vector<std::uint8_t>> pages_;
  std::vector<std::pair<std::uint64_t, std::uint64_t>> failures_;  // [begin, end)
};

/// Throws std::invalid_argument, naming the field, unless the fields describe a read master
/// (checked whether or not the build has one): data_bits 32 or 64, max_burst 1 to 256,
/// address_bits 13 to 64 (axi_read_master.sv's range), memory_latency_cycles >= 0.
void validate(const FetchConfig& fetch);
/// `config` once validate(config.fetch) passed: for constructors' initialiser lists.
inline const AcceleratorConfig& validated(const AcceleratorConfig& config) {
  validate(config.fetch);
  return config;
}

/// The bytes a channel's local memory holds: MAP_BYTES, or 8 x SCAN_POINTS.
std::uint64_t local_memory_bytes(const AcceleratorConfig& config, StreamChannel channel);

/// Why a fetch of one memory is refused, or empty when it may run: the address a multiple of 4,
/// the length at most the local memory's (MAP_BYTES; 8 x SCAN_POINTS) and inside the master's
/// address space.
std::string fetch_refusal(const AcceleratorConfig& config, StreamChannel channel,
                          std::uint64_t address, std::uint64_t length);

/// The bytes a fetch hands to the local memory, and whether any bus beat answered an error:
/// the beats of fetch_bursts() (from `address` rounded down to the data width to the end; none
/// for a zero length), each checked.
struct FetchedBytes {
  std::vector<std::uint8_t> bytes;
  bool error = false;
};
FetchedBytes fetch_bytes(const AcceleratorConfig& config, const SystemMemory& memory,
                         std::uint64_t address, std::uint64_t length);

/// One burst of the read master: its first beat's address and its beats (at most max_burst,
/// never across a 4 KiB boundary), in the order the master issues them.
struct Burst {
  std::uint64_t address = 0;
  int beats = 0;
};
std::vector<Burst> fetch_bursts(const AcceleratorConfig& config, std::uint64_t address,
                                std::uint64_t length);

/// The clocks the driver's ledger counts for a fetch of `length` bytes (an estimate; the RTL's
/// depend on the memory): the assumed memory latency once (the master keeps bursts in flight),
/// a clock per burst, then one 32-bit word per clock (the stream sink's rate).
std::uint64_t estimated_fetch_cycles(const AcceleratorConfig& config, std::uint64_t length);

/// The build-information registers a configuration answers: PARAM0..3, MAP_BYTES, SCAN_POINTS
/// and FEATURES, at reg::kParam0 + 4 k (ID and VERSION are the constants).
std::array<std::uint32_t, 7> build_registers(const AcceleratorConfig& config);
/// Empty when the registers read from a bus describe `config`; otherwise what differs, field by
/// field ("COORD_FRAC: the hardware has 14, the driver's configuration 8").
std::string build_mismatch(const AcceleratorConfig& config, std::uint32_t id, std::uint32_t version,
                           const std::array<std::uint32_t, 7>& read);

}  // namespace nlocsm::accel
