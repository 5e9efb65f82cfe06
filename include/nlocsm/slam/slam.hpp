#pragma once
// Streaming 2D SLAM, scan by scan, at the sensor's rate, for hours: one object that owns the
// front end (tracking every scan against the local submaps, inserting the scans that moved) and
// the back end (the pose graph, loop closure and trimming on a worker thread). No I/O: a robot
// program feeds it scans and odometry and reads poses and maps; io::write_slam_state and
// io::read_slam_state keep a session for the next.
//
//   nlocsm::slam::Slam slam(config, laser_mount);
//   for (each scan) {
//     const SlamUpdate u = slam.add_scan({stamp, points, odometry_pose});   // never waits
//     publish(u.pose, u.covariance, u.map_to_odom);
//   }
//   slam.finish();                       // the final optimisation
//   auto poses = slam.trajectory();      // one per scan, deterministic
//   ProbabilityGrid map = slam.map();
//
// The pose add_scan returns carries the latest correction the worker has published, so it
// depends on how far the worker has got: two runs of one log may differ there. The trajectory
// after finish() does not (the back end is deterministic, as long as its queue never fills).
// The methods may be called from any thread, one call at a time (they lock).

#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "nlocsm/point_scan.hpp"
#include "nlocsm/pose2d.hpp"
#include "nlocsm/probability_grid.hpp"
#include "nlocsm/slam/slam_back_end.hpp"
#include "nlocsm/slam/slam_config.hpp"
#include "nlocsm/slam/slam_front_end.hpp"
#include "nlocsm/slam/slam_state.hpp"
#include "nlocsm/slam/trajectory_store.hpp"

namespace nlocsm::slam {

struct SlamScan {
  /// Seconds. Only differences are used; a stamp earlier than the previous scan's is counted
  /// (SlamStats::stamps_backwards) and the scan is processed as any other.
  double stamp = 0.0;
  /// Returns in the sensor frame; a non-finite point is no return.
  PointScan points;
  /// The robot's pose in the odometry frame at `stamp`. A scan with it is predicted from the
  /// last scan that had it, by the odometry's motion since (a scan without it, or the first
  /// one, by the previous scan's motion).
  std::optional<Pose2D> odometry;
};

/// A LaserScan's ranges as a SlamScan: NaN, inf and readings outside [range_min, range_max]
/// are no return.
SlamScan scan_from_ranges(double stamp, const LaserScanGeometry& geometry,
                          std::span<const double> ranges,
                          std::optional<Pose2D> odometry = std::nullopt);

struct SlamUpdate {
  std::size_t index = 0;  ///< of the scan, from 0
  /// The robot in the map frame: the front end's pose with the latest correction applied.
  Pose2D pose;
  /// Its covariance (x m, y m, theta rad; map frame): sigma^2 H^-1 of the match against the
  /// local submap, floored (CovarianceConfig); directions the scan does not observe, and scans
  /// that were not matched, get the unobserved sigmas.
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();
  /// map = map_to_local * front end: the back end's correction.
  Pose2D map_to_local;
  /// map = map_to_odom * odometry, when the scan came with finite odometry (ROS's map -> odom).
  std::optional<Pose2D> map_to_odom;
  Pose2D local_pose;  ///< the front end's
  ScanOutcome outcome = ScanOutcome::kFirst;
  bool node = false;  ///< inserted into the submaps and given to the back end
  bool odometry_rejected = false;
  bool stamp_backwards = false;
  double score = 0.0;  ///< of the match (mean probability at the pose), when one ran
  double match_us = 0.0;
  BackEndLag lag;
};

struct SlamStats {
  std::size_t scans = 0;
  std::size_t nodes = 0;              ///< scans that became nodes
  std::size_t outcomes[5] = {};       ///< by ScanOutcome
  std::size_t odometry_rejected = 0;  ///< increments not finite or longer than the limit
  std::size_t stamps_backwards = 0;
  std::size_t stamps_not_finite = 0;
  BackEndStats back_end;
  std::size_t memory_bytes = 0;  ///< submaps, node points, trajectory records
};

struct TrajectoryPose {
  double stamp = 0.0;
  Pose2D pose;
};

class Slam {
 public:
  /// `laser_mount`: the sensor's pose in the robot frame. Throws std::invalid_argument on a
  /// config validate() refuses or a mount not finite or more than 100 m from the robot. Starts
  /// the back end's worker.
  explicit Slam(const SlamConfig& config = {}, const Pose2D& laser_mount = {});
  /// Continues a saved session: its submaps and graph, the robot starting at its last pose.
  /// `config` replaces the saved one (same grid resolution); throws std::invalid_argument on a
  /// state validate() refuses or a different resolution.
  explicit Slam(const SlamState& state, const std::optional<SlamConfig>& config = std::nullopt);
  ~Slam();
  Slam(const Slam&) = delete;
  Slam& operator=(const Slam&) = delete;

  /// Tracks the scan; inserts it when it moved. Never waits for the back end; throws
  /// std::logic_error after finish().
  SlamUpdate add_scan(const SlamScan& scan);
  /// Waits until the back end has processed every node given so far (a snapshot, stats or a
  /// map that must include them; the tests' deterministic checkpoints). add_scan never does.
  void wait_for_back_end() const;
  /// Waits for the back end and optimises every node a last time. Idempotent.
  void finish();
  bool finished() const;

  /// A pose per scan given, in order, with the poses optimised so far (every one after
  /// finish()): nodes at theirs, other scans where they were relative to the nearer node.
  std::vector<TrajectoryPose> trajectory() const;
  /// The map so far: every node's scan at its optimised pose (unobserved cells 0.5). Empty
  /// before the first scan with points; std::length_error past 2^30 cells (50 km^2 at 5 cm).
  ProbabilityGrid map() const;
  SlamStats stats() const;
  BackEndLag lag() const;
  /// For io::write_slam_state; waits for the back end's queue.
  SlamState state() const;
  const SlamConfig& config() const { return config_; }
  const Pose2D& laser_mount() const { return laser_mount_; }

 private:
  struct RecentNode {  ///< queued, not yet in a snapshot
    std::int64_t id;
    Pose2D front_end;
    std::shared_ptr<const PointScan> robot_points;
  };
  /// Node poses by id from the snapshot, the recent nodes and the forwarding of trimmed ones.
  std::function<Pose2D(std::int64_t)> node_poses(const BackEndSnapshot& snap) const;
  Eigen::Matrix3d covariance(const ScanResult& r, const Pose2D& correction) const;

  SlamConfig config_;
  Pose2D laser_mount_;
  mutable std::mutex mutex_;
  std::unique_ptr<SlamFrontEnd> front_end_;
  std::unique_ptr<SlamBackEnd> back_end_;
  TrajectoryStore trajectory_;
  std::deque<RecentNode> recent_;
  std::int64_t next_node_ = 0;
  std::optional<Pose2D> last_odometry_;  ///< of the last scan that had finite odometry
  Pose2D last_odometry_pose_;            ///< that scan's front-end pose
  bool have_stamp_ = false;
  double last_stamp_ = 0.0;
  std::size_t scans_before_ = 0;  ///< of the sessions this one resumes
  SlamStats stats_;
  bool finished_ = false;
};

}  // namespace nlocsm::slam
