#pragma once
// The SLAM front end: per scan, predict the pose from odometry (or the previous motion), match
// the scan with NLO-CSM against the older of the two active submaps, within a window sized by
// the prediction, and insert it at the matched pose into both. A scan without a valid reading
// or whose match fails keeps the prediction and is counted. No I/O.

#include <cstddef>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "nlocsm/match_status.hpp"
#include "nlocsm/point_scan.hpp"
#include "nlocsm/pose2d.hpp"
#include "nlocsm/probability_grid.hpp"
#include "nlocsm/scan_matcher.hpp"
#include "nlocsm/slam/motion_model.hpp"
#include "nlocsm/slam/occupancy_update_table.hpp"
#include "nlocsm/slam/slam_config.hpp"
#include "nlocsm/slam/submap.hpp"

namespace nlocsm::slam {

struct ScanInput {
  PointScan points;                ///< returns in the sensor frame (valid readings only)
  std::optional<Pose2D> odometry;  ///< robot motion since the previous scan, when known
};

enum class ScanOutcome {
  kFirst,       ///< the first scan with points: it starts the map
  kMatched,     ///< matched (status ok)
  kDegenerate,  ///< matched in the directions the scan observes, the others from the search
  kNoPoints,    ///< no valid reading: prediction kept, nothing inserted
  kFailed,      ///< the match failed (out of map): prediction kept, scan inserted
};
const char* to_string(ScanOutcome outcome);

struct ScanResult {
  Pose2D pose;       ///< robot pose in the map frame
  Pose2D predicted;  ///< before matching
  ScanOutcome outcome = ScanOutcome::kFirst;
  MatchResult match;  ///< when a match ran
  double match_us = 0.0;
  bool odometry_rejected = false;  ///< non-finite or longer than max_odometry_step_m: not used
  /// The submaps the scan went into: ids submap_first .. submap_first + submap_count - 1
  /// (numbered from 0 in the order they started; none for a scan without points).
  int submap_first = -1;
  int submap_count = 0;
  /// A submap that this scan finished (it takes no more scans): for loop closure.
  std::shared_ptr<const Submap> finished_submap;
  int finished_submap_id = -1;
};

class SlamFrontEnd {
 public:
  /// `laser_mount`: the sensor's pose in the robot frame. Throws std::invalid_argument on a
  /// config validate() refuses.
  explicit SlamFrontEnd(const SlamConfig& config, const Pose2D& laser_mount = {});
  // The submaps point at table_: not movable or copyable.
  SlamFrontEnd(const SlamFrontEnd&) = delete;
  SlamFrontEnd& operator=(const SlamFrontEnd&) = delete;

  ScanResult add_scan(const ScanInput& scan);

  /// The pose of every scan so far.
  const std::vector<Pose2D>& poses() const { return poses_; }
  /// Scans inserted into each submap so far (one entry per submap started).
  std::size_t submaps_started() const { return submaps_started_; }
  /// The map of all scans so far at their poses, in one grid (unobserved cells 0.5).
  ProbabilityGrid render_map() const;
  /// The same for given poses of the scans (a back end's corrected ones).
  ProbabilityGrid render_map(const std::vector<Pose2D>& poses) const;
  const SlamConfig& config() const { return config_; }

 private:
  /// `sensor_points` of a scan at robot `pose` in the map frame, into `world`; returns the
  /// sensor's position.
  Eigen::Vector2d to_world(const Pose2D& pose, const PointScan& sensor_points,
                           PointScan& world) const;
  void insert(const Pose2D& pose, const PointScan& sensor_points, ScanResult& r);
  /// Matches `points` (sensor frame) around the prediction; fills r's match, pose and outcome.
  void match(const PointScan& points, const Prediction& pred, ScanResult& r);

  SlamConfig config_;
  Pose2D laser_mount_;
  OccupancyUpdateTable table_;
  ScanMatcher matcher_;
  std::deque<std::shared_ptr<Submap>> active_;  // front: the older, matched against
  std::size_t submaps_started_ = 0;
  std::vector<Pose2D> poses_;
  std::vector<PointScan> scans_;  // sensor-frame points of every scan, for the final map
  Pose2D last_motion_;
  PointScan world_points_;  // reused
};

}  // namespace nlocsm::slam
