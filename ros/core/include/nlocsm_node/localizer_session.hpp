#pragma once
// Localisation on a fixed map for a middleware node: nlocsm::localization::Localizer behind a
// plain C++17 interface (see slam_session.hpp for why). Every method may be called from any
// thread: they lock (set_pose and relocalise from a service thread, add_scan from the scan
// path).

#include <cstddef>
#include <memory>
#include <optional>
#include <string>

#include "nlocsm_node/geometry.hpp"
#include "nlocsm_node/occupancy_grid.hpp"
#include "nlocsm_node/range_scan.hpp"

namespace nlocsm_node {

struct LocalizerSessionOptions {
  std::string config_file;  ///< YAML of nlocsm localize --config; "": defaults
  std::string map_yaml;     ///< a map_server map, or
  std::string map_state;    ///< the map of a saved SLAM state (one of the two)
};

struct LocalizerResult {
  std::size_t index = 0;  ///< of the scan, from 0
  /// "tracking", "uncertain", "lost" or "relocalising" (LocalizationState).
  std::string state;
  /// A pose is held (tracking or uncertain): `pose` and `map_to_odom` are the robot's.
  bool has_pose = false;
  Pose pose;  ///< map frame (while relocalising: the leading hypothesis)
  Covariance covariance{};
  std::optional<Pose> map_to_odom;
  double time_us = 0.0;
};

class LocalizerSession {
 public:
  /// Reads the config and the map; throws std::runtime_error naming the file.
  explicit LocalizerSession(const LocalizerSessionOptions& options);
  ~LocalizerSession();
  LocalizerSession(const LocalizerSession&) = delete;
  LocalizerSession& operator=(const LocalizerSession&) = delete;

  /// Starts localising with the laser's pose in the robot frame. Throws std::runtime_error on a
  /// map or mount the Localizer refuses.
  void start(const Pose& laser_mount);
  bool started() const;

  /// The robot is at `pose` (map frame): tracking from the next scan (before start(): from the
  /// first). Throws std::invalid_argument on a pose not finite or off by more than 1e6 m.
  void set_pose(const Pose& pose);
  /// Global localisation from the next scan.
  void relocalise();

  /// Throws std::logic_error before start().
  LocalizerResult add_scan(const RangeScan& scan, const std::optional<Pose>& odometry);

  /// The fixed map, converted once.
  const OccupancyGrid& map() const;
  /// map_server's pair of the fixed map. Throws std::runtime_error.
  void save_map(const std::string& yaml_path) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace nlocsm_node
