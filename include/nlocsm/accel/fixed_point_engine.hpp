#pragma once
// The host side of the accelerator (the driver) as a MatchingEngine: it converts the map and the
// scan into the local-memory formats and streams them, writes the pose registers, starts the
// score or H/K computation, waits for the interrupt and reads the results back, counting the
// clocks of every step. NLO-CSM runs end to end on it through ScanMatcher.

#include <cstdint>
#include <memory>
#include <string>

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
  std::uint64_t bus_cycles = 0;                         ///< register accesses and interrupts
  std::uint64_t host_solve_cycles = 0;                  ///< 3x3 solve and pose update per iteration
  std::uint64_t total() const {
    return map_transfer_cycles + scan_transfer_cycles + score_cycles + hessian_cycles + bus_cycles +
           host_solve_cycles;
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
  void check_build();
  /// A map or scan into local memory: streamed, or placed in system memory and fetched.
  std::uint64_t transfer(StreamChannel channel, std::span<const std::uint8_t> bytes);
  void write_pose(const Pose2D& pose, double centre_offset);
  std::uint64_t read64(std::uint32_t address);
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
