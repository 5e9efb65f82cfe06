#pragma once
// The SLAM front end: per scan, predict the pose from odometry (or the previous motion), match
// the scan with NLO-CSM against the older of the two active submaps, within a window sized by
// the prediction; a scan that moved, turned or aged past the node thresholds since the last node
// is inserted at the matched pose into both and becomes a node. A scan without a valid reading
// or whose match fails keeps the prediction and is counted. Holds only its active submaps and
// the last poses: its memory does not grow with the scans. No I/O.

#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "nlocsm/match_status.hpp"
#include "nlocsm/point_scan.hpp"
#include "nlocsm/pose2d.hpp"
#include "nlocsm/scan_matcher.hpp"
#include "nlocsm/slam/motion_model.hpp"
#include "nlocsm/slam/occupancy_update_table.hpp"
#include "nlocsm/slam/slam_config.hpp"
#include "nlocsm/slam/submap.hpp"

namespace nlocsm::slam {

struct ScanInput {
  double stamp = 0.0;              ///< seconds; only differences are used (node ageing)
  PointScan points;                ///< returns in the sensor frame (non-finite ones are dropped)
  std::optional<Pose2D> odometry;  ///< robot motion since the previous scan, when known
};

enum class ScanOutcome {
  kFirst,       ///< the first scan with points: it starts the map
  kMatched,     ///< matched (status ok)
  kDegenerate,  ///< matched in the directions the scan observes, the others from the search
  kNoPoints,    ///< no valid reading: prediction kept, nothing inserted
  kFailed,      ///< the match failed (out of map): prediction kept
};
const char* to_string(ScanOutcome outcome);

struct ScanResult {
  Pose2D pose;       ///< robot pose in the front end's frame
  Pose2D predicted;  ///< before matching
  ScanOutcome outcome = ScanOutcome::kFirst;
  MatchResult match;  ///< when a match ran
  double match_us = 0.0;
  bool odometry_rejected = false;  ///< non-finite or longer than max_odometry_step_m: not used
  /// The direction (unit, map frame) the scan's surfaces do not constrain, along which the
  /// pose is the prediction's (outcome kDegenerate); nothing when they constrain all.
  std::optional<Eigen::Vector2d> unconstrained;
  /// Inserted into the active submaps: a node. Only nodes have the fields below.
  bool node = false;
  PointScan robot_points;  ///< the scan's finite points in the robot frame
  /// The submaps the node went into: ids submap_first .. submap_first + submap_count - 1
  /// (numbered in the order they started, from the front end's first_submap_id).
  int submap_first = -1;
  int submap_count = 0;
  /// The odometry's translation since the previous node (a match that lags in a corridor says
  /// less than it); 0 without odometry.
  double odometry_travel_m = 0.0;
  /// A submap that this node finished (it takes no more scans): for loop closure.
  std::shared_ptr<const Submap> finished_submap;
  int finished_submap_id = -1;
};

class SlamFrontEnd {
 public:
  /// `laser_mount`: the sensor's pose in the robot frame; `start`: the first scan's pose;
  /// `first_submap_id`: the id of its first submap (a resumed run continues the numbering).
  /// Throws std::invalid_argument on a config validate() refuses.
  explicit SlamFrontEnd(const SlamConfig& config, const Pose2D& laser_mount = {},
                        const Pose2D& start = {}, int first_submap_id = 0);
  // The submaps point at table_: not movable or copyable.
  SlamFrontEnd(const SlamFrontEnd&) = delete;
  SlamFrontEnd& operator=(const SlamFrontEnd&) = delete;

  ScanResult add_scan(const ScanInput& scan);
  /// Before the first scan: starts the map with scans of an earlier session (robot poses in
  /// this front end's frame, points in the robot frame), so that the first scans match it.
  void seed(const std::vector<std::pair<Pose2D, const PointScan*>>& scans);

  /// The pose of the last scan (the start before any).
  const Pose2D& pose() const { return pose_; }
  /// Submaps started so far, the first_submap_id's included.
  int submaps_started() const { return submaps_started_; }
  /// The active submaps, oldest first (ids submaps_started() - size() ...).
  const std::deque<std::shared_ptr<Submap>>& active_submaps() const { return active_; }
  const SlamConfig& config() const { return config_; }
  const Pose2D& laser_mount() const { return laser_mount_; }
  const OccupancyUpdateTable& update_table() const { return table_; }
  /// Bytes held by the active submaps.
  std::size_t memory_bytes() const;

 private:
  bool is_node(const Pose2D& pose, double stamp) const;
  /// Most of the last nodes.sparse_window scans moved past the thresholds from the one before.
  bool sparse() const;
  static bool past(const Pose2D& motion, const NodeConfig& n);
  void insert(const Pose2D& pose, const PointScan& sensor_points, ScanResult& r);
  /// Matches `robot_points` around the prediction; fills r's match, pose and outcome.
  void match(const PointScan& robot_points, const Prediction& pred, ScanResult& r);

  SlamConfig config_;
  Pose2D laser_mount_;
  OccupancyUpdateTable table_;
  ScanMatcher matcher_;
  std::deque<std::shared_ptr<Submap>> active_;  // front: the older, matched against
  int submaps_started_ = 0;
  bool started_ = false;  // a scan was seen
  Pose2D pose_;
  Pose2D last_motion_;
  bool have_node_ = false;
  Pose2D node_pose_;  // the last node's
  double node_stamp_ = 0.0;
  Pose2D odometry_since_node_;  // the odometry's motion since the last node
  std::uint32_t far_steps_ = 0;  // bit k: the k-th last scan moved past the node thresholds
  PointScan world_points_;  // reused
};

}  // namespace nlocsm::slam
