#pragma once
// The host side of the accelerator (the driver) as a MatchingEngine: it converts the map and the
// scan into the local-memory formats and streams them, writes the pose registers, starts the
// score or H/K computation, waits for the interrupt and reads the results back, counting the
// clocks of every step. NLO-CSM runs end to end on it through ScanMatcher.

#include <array>
#include <bitset>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>

#include "nlocsm/accel/accelerator_bus.hpp"
#include "nlocsm/accel/accelerator_config.hpp"
#include "nlocsm/accel/accelerator_model.hpp"
#include "nlocsm/matching_engine.hpp"

namespace nlocsm::accel {

/// Where the clocks of a frame went, on the accelerator's clock.
struct CycleLedger {
  std::uint64_t map_transfers = 0, map_transfer_cycles = 0, map_bytes = 0;
  std::uint64_t scan_transfers = 0, scan_transfer_cycles = 0;
  std::uint64_t score_calls = 0, score_cycles = 0;      ///< accelerator work, coarse mode
  std::uint64_t score_poses = 0;                        ///< candidate poses scored
  std::uint64_t hessian_calls = 0, hessian_cycles = 0;  ///< accelerator work, fine mode
  std::uint64_t match_calls = 0, match_cycles = 0;      ///< accelerator work, whole matches
  std::uint64_t bus_cycles = 0;                         ///< register accesses and interrupts
  std::uint64_t host_solve_cycles = 0;                  ///< 3x3 solve and pose update per iteration
  std::uint64_t total() const {
    return map_transfer_cycles + scan_transfer_cycles + score_cycles + hessian_cycles +
           match_cycles + bus_cycles + host_solve_cycles;
  }
};

class AcceleratorDriver final : public MatchingEngine {
 public:
  /// `bus` must outlive the driver. Reads the ID, version and parameter registers and throws
  /// std::runtime_error, naming every field that differs, when the accelerator is not the build
  /// `config` describes, and std::invalid_argument when config.fetch is not a valid read master
  /// (validate(const FetchConfig&)). With a read master (config.fetch) the map and the scan are
  /// fetched from system memory instead of streamed.
  AcceleratorDriver(AcceleratorBus& bus, const AcceleratorConfig& config);

  void set_map(const GridLevel& level) override;
  void set_scan(const PointBuffer& points) override;
  std::uint64_t score(const Pose2D& pose) override;
  HessianDerivs hessian_derivs(const Pose2D& pose, float target) override;
  /// The correlative search with the accelerator's search mode: one call per angle scores all
  /// translations of the window; the host keeps the best over the angles by the same rule
  /// (BestCandidate). Windows wider than kSearchStepsMax cells run the host loop of score().
  CorrelativeSearchResult search(const Pose2D& center, const SearchWindow& window) override;
  std::size_t point_capacity() const override { return config_.memory.scan_points; }
  /// With a match unit (config.match_unit): the whole match in one call, both levels resident
  /// (uploaded when the pose leaves the window's middle half); nullopt when the unit cannot run
  /// this configuration (whole_match_refusal says why).
  std::optional<WholeMatchResult> whole_match(const WholeMatchRequest& request) override;
  /// Why the match unit cannot run `config` on these levels; empty when it can.
  std::string whole_match_refusal(const MatchConfig& config, const GridLevel& search_level,
                                  const GridLevel& fine_level) const;
  /// H and K exactly as the accelerator returns them: cells and radians (no host scaling).
  HessianDerivs hessian_derivs_in_cells(const Pose2D& pose, float target);

  const CycleLedger& ledger() const { return ledger_; }
  void reset_ledger() { ledger_ = {}; }

 protected:
  double map_cell_size() const override { return level_->cell_size(); }
  std::size_t scan_size() const override { return points_->size(); }

 private:
  /// Makes the map memory hold the level, or, when the level is larger than the memory, the
  /// largest window of it the memory holds, centred near `pose` (moved only when the pose
  /// leaves the window's middle half).
  void upload_map_around(const Pose2D& pose);
  void upload_scan_if_needed();
  /// Both levels' windows for the match unit: the full one with an even row and its origin on a
  /// pooled cell's corner, the pooled one as large as its memory holds, both around the pose.
  void upload_match_maps(const Pose2D& pose, const GridLevel& pooled);
  /// `level` in the pooled memory, as large a window as it holds around cell (cx, cy); kept
  /// while (cx, cy) stays in its middle half.
  void upload_pooled_around(const GridLevel& level, double cx, double cy);
  /// With a match unit the coarse calls are its search alone, on the current level in the
  /// pooled memory (POOL_SHIFT 0): one call for the window (na angles) or for one pose.
  CorrelativeSearchResult unit_search(const Pose2D& center, int n, int na, double angular_step);
  /// The pose registers relative to cell (x0, y0) of the current level.
  void write_pose_at(const Pose2D& pose, double centre_offset, int x0, int y0);
  /// A register write the driver skips when the register already holds the value.
  void write_cached(std::uint32_t address, std::uint32_t value);
  void check_build();
  /// A map or scan into local memory: streamed, or placed in system memory and fetched.
  std::uint64_t transfer(StreamChannel channel, std::span<const std::uint8_t> bytes);
  void write_pose(const Pose2D& pose, double centre_offset);
  std::uint64_t read64(std::uint32_t address);
  std::uint32_t read32(std::uint32_t address);
  /// BEST_OFFSET as (q, r).
  std::pair<int, int> read_best_offset();
  /// RESULTS as the accelerator holds them (cells and radians).
  HessianDerivs read_results_in_cells();
  /// H and K scaled to metres for the current level, with the noise floor of their rounding.
  HessianDerivs in_world_units(HessianDerivs in_cells) const;
  void count_map_transfer(std::uint64_t cycles, std::size_t bytes);
  std::uint64_t device_cycles();
  void write(std::uint32_t address, std::uint32_t value);
  void start_and_wait(CallMode mode);
  /// The interrupt handler: waits for the interrupt, reads STATUS, writes `clear` to it and
  /// returns what it read (the ledger counts the interrupt and both accesses).
  std::uint32_t acknowledge(std::uint32_t clear);

  AcceleratorBus& bus_;
  AcceleratorConfig config_;
  const GridLevel* level_ = nullptr;
  const PointBuffer* points_ = nullptr;
  // What the map memory holds: the window_w_ x window_h_ cells of resident_level_ from cell
  // (window_x_, window_y_).
  const GridLevel* resident_level_ = nullptr;
  int window_x_ = 0, window_y_ = 0, window_w_ = 0, window_h_ = 0;
  const PointBuffer* resident_scan_ = nullptr;
  double resident_scan_cell_ = 0.0;
  std::size_t resident_scan_size_ = 0;
  CycleLedger ledger_;
  // The match unit's pooled window: of pooled_level_, from its cell (pool_x_, pool_y_).
  const GridLevel* pooled_level_ = nullptr;
  const GridLevel* pooled_fine_level_ = nullptr;  // the fine level it was uploaded with
  int pool_x_ = 0, pool_y_ = 0, pool_w_ = 0, pool_h_ = 0;
  // The value last written to each register word (every write()), for write_cached.
  static constexpr std::size_t kRegisterWords = 1024;  // the 4 KiB register window
  std::array<std::uint32_t, kRegisterWords> written_{};
  std::bitset<kRegisterWords> written_valid_;
};

/// The driver and the accelerator behind its bus in one engine: the C++ model
/// (`nlocsm match --engine fixed`), or any other implementation of the bus, such as the RTL
/// simulation (`--engine rtl`).
class FixedPointEngine final : public MatchingEngine {
 public:
  explicit FixedPointEngine(const AcceleratorConfig& config = {});
  FixedPointEngine(std::unique_ptr<AcceleratorBus> bus, const AcceleratorConfig& config);

  void set_map(const GridLevel& level) override { driver_->set_map(level); }
  void set_scan(const PointBuffer& points) override { driver_->set_scan(points); }
  std::uint64_t score(const Pose2D& pose) override { return driver_->score(pose); }
  HessianDerivs hessian_derivs(const Pose2D& pose, float target) override {
    return driver_->hessian_derivs(pose, target);
  }
  CorrelativeSearchResult search(const Pose2D& center, const SearchWindow& window) override {
    return driver_->search(center, window);
  }
  std::size_t point_capacity() const override { return driver_->point_capacity(); }
  std::optional<WholeMatchResult> whole_match(const WholeMatchRequest& request) override {
    return driver_->whole_match(request);
  }

  AcceleratorDriver& driver() { return *driver_; }
  AcceleratorBus& bus() { return *bus_; }

 protected:
  double map_cell_size() const override { return 0.0; }  // search() is the driver's
  std::size_t scan_size() const override { return 0; }

 private:
  std::unique_ptr<AcceleratorBus> bus_;
  std::unique_ptr<AcceleratorDriver> driver_;
};

}  // namespace nlocsm::accel
