#pragma once
// SLAM for a middleware node: nlocsm::slam::Slam behind a plain C++17 interface (no nlocsm
// header, no std::span), so that a C++17 ROS layer links it without C++20 and a ROS 2 node
// would use it as the ROS 1 node does.
//
// Threads: add_scan from one thread (the scan path); map, trajectory, lag, save_map and
// save_state from any other, concurrently with it (Slam locks; map() builds outside its lock,
// state() holds it while the back end's queue drains). start() before the first add_scan.

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "nlocsm_node/geometry.hpp"
#include "nlocsm_node/occupancy_grid.hpp"
#include "nlocsm_node/range_scan.hpp"

namespace nlocsm_node {

struct SlamSessionOptions {
  std::string config_file;   ///< YAML of nlocsm slam --config (io::read_slam_config); "": defaults
  std::string resume_state;  ///< a state saved by save_state / nlocsm slam --save-state; "": none
};

struct SlamResult {
  std::size_t index = 0;  ///< of the scan in this session, from 0
  Pose pose;              ///< the robot, map frame
  Covariance covariance{};
  std::optional<Pose> map_to_odom;  ///< when the scan came with odometry
  bool node = false;                ///< inserted into the map (a graph node)
  double match_us = 0.0;
  BackEndLag lag;
};

struct SlamCounts {
  std::size_t scans = 0;
  std::size_t nodes = 0;
  std::size_t stamps_backwards = 0;
  std::size_t nodes_refused = 0;  ///< the back end's queue was full (the result then timing-bound)
  std::size_t max_nodes_waiting = 0;
  double max_seconds_behind = 0.0;
};

class SlamSession {
 public:
  /// Reads the config and the state to resume; throws std::runtime_error naming the file.
  explicit SlamSession(const SlamSessionOptions& options);
  ~SlamSession();
  SlamSession(const SlamSession&) = delete;
  SlamSession& operator=(const SlamSession&) = delete;

  /// The saved state's laser mount when resuming (the session keeps it), else nothing.
  std::optional<Pose> resumed_laser_mount() const;
  /// When resuming, whether the saved laser mount is not `mount` (x, y or the yaw, wrapped, more
  /// than 1e-3 m or rad apart: nlocsm::near); false when not resuming.
  bool resumed_mount_differs(const Pose& mount) const;
  /// Starts the session with the laser's pose in the robot frame (ignored when resuming).
  /// Throws std::invalid_argument on a mount Slam refuses.
  void start(const Pose& laser_mount);
  bool started() const;

  /// The scan (its frame the laser's) with the robot's odometry pose at its stamp. Throws
  /// std::logic_error before start() or after finish().
  SlamResult add_scan(const RangeScan& scan, const std::optional<Pose>& odometry);

  /// The map so far (empty before the first scan with readings). Slow on a large map.
  OccupancyGrid map() const;
  /// A pose per scan, optimised so far (every one after finish()).
  std::vector<StampedPose> trajectory() const;
  BackEndLag lag() const;
  SlamCounts counts() const;

  /// map_server's pair: `yaml_path` and the PGM beside it (io::save_map). Throws
  /// std::runtime_error when there is no map yet or a file cannot be written.
  void save_map(const std::string& yaml_path) const;
  /// The session (io::save_slam), to resume later. Throws std::runtime_error.
  void save_state(const std::string& path) const;
  /// `stamp x y yaw` per scan, as nlocsm slam's trajectory-stamp.txt. Throws std::runtime_error.
  void write_trajectory(const std::string& path) const;
  /// The final optimisation (waits for the back end). Idempotent; nothing before start().
  void finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace nlocsm_node
