#pragma once
// The accelerator behind the bus: register file, map and scan local memories, CORDIC angle
// calculator, the bit-accurate datapath and the cycle counter of the pipeline timing. It
// behaves as the RTL (rtl/nlocsm_accel.sv) does at its registers: registers hold only their
// hardware widths, memories only their capacity, and CYCLES counts the clocks spent busy.

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "nlocsm/accel/accelerator_bus.hpp"
#include "nlocsm/accel/accelerator_config.hpp"
#include "nlocsm/accel/fixed_point_datapath.hpp"
#include "nlocsm/accel/match_unit.hpp"
#include "nlocsm/accel/pipeline_timing.hpp"
#include "nlocsm/accel/read_master.hpp"

namespace nlocsm::accel {

class AcceleratorModel final : public AcceleratorBus {
 public:
  /// Throws std::invalid_argument when config.fetch does not describe a read master
  /// (validate(const FetchConfig&)).
  explicit AcceleratorModel(const AcceleratorConfig& config);

  void write_register(std::uint32_t address, std::uint32_t value) override;
  std::uint32_t read_register(std::uint32_t address) override;
  std::uint64_t stream(StreamChannel channel, std::span<const std::uint8_t> bytes) override;
  void wait_for_interrupt() override {}  // the model finishes within write_register(kCtrl)
  /// With a read master (config.fetch.read_master): the memory it fetches from. A fetch runs
  /// within write_register(kFetch), as a call does.
  void write_system_memory(std::uint64_t address, std::span<const std::uint8_t> bytes) override;
  SystemMemory& system_memory() { return system_memory_; }

  const AcceleratorConfig& config() const { return config_; }
  /// The CYCLES register: clocks spent computing since reset.
  std::uint64_t cycles() const { return cycles_; }
  const FixedPointDatapath& datapath() const { return datapath_; }
  /// Clocks one call takes: CORDIC, then the pipeline for `points` points per candidate
  /// ((2 steps + 1)^2 candidates in search mode, one otherwise).
  std::uint64_t call_cycles(CallMode mode, std::uint32_t points, int search_steps = 0) const;
  /// With a match unit: the last match call's outcome (its clocks included).
  const MatchOutcome& last_match() const { return match_; }

 private:
  void start(std::uint32_t ctrl);
  /// Whether the memories hold what MAP_ROW_LEN, MAP_ROWS and POINTS describe.
  bool inputs_consistent() const;
  /// The memory's part of a transfer (stream or fetch): contents, size, overflow.
  void load(StreamChannel channel, std::vector<std::uint8_t> bytes);
  static constexpr StreamChannel kChannels[2] = {StreamChannel::kMap, StreamChannel::kScan};
  static constexpr std::size_t index(StreamChannel channel) {
    return channel == StreamChannel::kMap ? 0 : 1;
  }
  void fetch(std::uint32_t command);
  bool match_write(std::uint32_t address, std::uint32_t value);
  bool match_read(std::uint32_t address, std::uint32_t& value) const;
  /// The match mode's own start conditions: the pooled memory holds what POOL_ROW_LEN and
  /// POOL_ROWS describe, and SEARCH_STEPS fits the lanes' row.
  bool match_inputs_consistent() const;
  void run_match(const std::vector<PointRegister>& points);
  bool fetch_write(std::uint32_t address, std::uint32_t value);
  bool fetch_read(std::uint32_t address, std::uint32_t& value) const;

  AcceleratorConfig config_;
  FixedPointDatapath datapath_;
  MapMemory map_;  // the cells of the last map transfer, at most map_bytes of them
  std::vector<PointRegister> scan_;  // at most scan_points
  // By channel (index()): the last transfer overflowed its memory, or its fetch failed.
  std::array<bool, 2> overflow_{};
  std::uint32_t status_ = 0;
  std::uint32_t map_row_len_ = 0, map_rows_ = 0, points_ = 0;
  std::uint32_t map_layout_row_len_ = 0;  ///< MAP_ROW_LEN at the map's last transfer
  // As the registers hold them: the hardware widths, sign-extended.
  std::int64_t pose_x_ = 0, pose_y_ = 0, pose_theta_ = 0, target_ = 0;
  std::uint32_t search_steps_ = 0;
  std::int32_t best_q_ = 0, best_r_ = 0;  // search result
  Accumulators result_;
  std::uint64_t cycles_ = 0;
  // The read master: its registers (addresses keep M_AXI_ADDR_W bits) and the system memory.
  // By channel (index()).
  std::array<std::uint64_t, 2> fetch_address_{};
  std::array<std::uint32_t, 2> fetch_length_{};
  SystemMemory system_memory_;
  // The whole-match unit (config.match_unit.enabled): its memory, registers and last outcome.
  std::unique_ptr<MatchUnit> match_unit_;
  MapMemory pooled_;
  bool pooled_overflow_ = false;
  std::uint32_t pool_row_len_ = 0, pool_rows_ = 0, pool_shift_ = 0, angle_steps_ = 0;
  std::uint32_t iterations_ = 0, match_flags_ = 0;
  std::int64_t angle_step_ = 0, tolerance_ = 0, max_step_ = 0, length_scale_ = 0;
  std::int64_t pool_x_ = 0, pool_y_ = 0;
  MatchOutcome match_;
};

}  // namespace nlocsm::accel
