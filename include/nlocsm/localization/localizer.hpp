#pragma once
// Localisation on a fixed map, scan by scan: predict from the odometry, match in a window, accept
// or reject the match (score, beams through walls, its Hessian, the prediction), and when there
// is no pose or tracking is lost, a global search over the whole map whose hypotheses the next
// scans and the odometry between them confirm or drop. No I/O.
//
//   nlocsm::localization::Localizer loc(map, config, laser_mount);
//   loc.set_pose(initial);                  // or not: global localisation at the first scan
//   for (each scan) {
//     const LocalizerUpdate u = loc.add_scan({stamp, points, odometry_pose});
//     if (u.state == LocalizationState::kTracking) publish(u.pose, u.covariance, u.map_to_odom);
//   }
//
// Deterministic: the same map, configuration and scans give the same updates.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "nlocsm/branch_and_bound_search.hpp"
#include "nlocsm/localization/localization_state.hpp"
#include "nlocsm/localization/localizer_config.hpp"
#include "nlocsm/point_buffer.hpp"
#include "nlocsm/pose2d.hpp"
#include "nlocsm/probability_grid.hpp"
#include "nlocsm/scan_matcher.hpp"
#include "nlocsm/slam/motion_model.hpp"
#include "nlocsm/slam/slam.hpp"

namespace nlocsm::localization {

/// What the tests of a match said.
enum class MatchVerdict {
  kAccepted,
  kNoPoints,         ///< the scan had no valid reading: carried on by the odometry
  kMatchFailed,      ///< the matcher's status was not ok (too few points, off the map)
  kLowScore,         ///< mean probability below tracking.min_score
  kSeeThrough,       ///< too many beams through walls
  kScoreCollapse,    ///< far below the recent accepted scores
  kOutOfWindow,      ///< the refinement left the window
  kLargeCorrection,  ///< farther from the prediction than tracking.max_correction_m
  kLooseFit,         ///< accepted, but its covariance is wider than the tracking limits
  kNotMatched,       ///< no pose to match from (relocalising, no hypothesis)
};
std::string_view to_string(MatchVerdict verdict);

/// The input: a scan, its stamp and the odometry pose, as nlocsm slam takes them.
using LocalizerScan = slam::SlamScan;

struct LocalizerUpdate {
  std::size_t index = 0;  ///< of the scan, from 0
  LocalizationState state = LocalizationState::kRelocalising;
  /// The robot in the map frame: the match (tracking), the odometry's prediction (uncertain,
  /// lost) or the leading hypothesis (relocalising); the pose before when there is none yet.
  Pose2D pose;
  /// Where the odometry put the robot from the pose reported before (map frame): while
  /// tracking, `pose` less the match's correction.
  Pose2D predicted;
  /// (x m, y m, theta rad; map frame): sigma^2 H^-1 of the match with floors; the unobserved
  /// sigmas where the scan observes nothing and when the pose was not matched.
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();
  /// map = map_to_odom * odometry, when the scan came with finite odometry (ROS's map -> odom).
  std::optional<Pose2D> map_to_odom;
  MatchVerdict verdict = MatchVerdict::kNotMatched;
  /// Mean probability at `pose`, when it was matched (while relocalising: the reported
  /// hypothesis' last match).
  double score = 0.0;
  double see_through = 0.0;  ///< share of the beams through walls, when matched
  /// Alive during global localisation, up to twice global.max_hypotheses (the places the search
  /// found past those it keeps are followed as rivals); 1 while tracking a confirmed pose, and
  /// the count before the fix on the scan that declares one.
  int hypotheses = 0;
  bool global_search = false;  ///< the map-wide search ran for this scan
  double global_search_ms = 0.0;
  double time_us = 0.0;  ///< of add_scan
  bool odometry_rejected = false;
  bool stamp_backwards = false;
};

struct LocalizerStats {
  std::size_t scans = 0;
  std::size_t states[4] = {};  ///< by LocalizationState
  std::size_t global_searches = 0;
  std::size_t lost_events = 0;         ///< tracking given up
  std::size_t relocalised_events = 0;  ///< a hypothesis declared
  std::size_t odometry_rejected = 0;
  std::size_t stamps_backwards = 0;
  std::size_t no_points = 0;
};

/// A match covariance wider than the tracking limits (a loose fit): the translation's widest
/// direction (the largest eigenvalue of its 2x2 block, so that a diagonal corridor is as loose
/// as one along an axis) beyond max_translation_sigma_m, or the rotation's beyond
/// max_rotation_sigma_rad. A covariance with a NaN is loose.
bool is_loose_fit(const Eigen::Matrix3d& covariance, const TrackingConfig& tracking);

/// A pose the localizer takes (set_pose, and odometry): finite and |x|, |y| at most 1e6 m (poses
/// beyond overflow the motions and the map-to-odom correction composed from them).
bool usable_pose(const Pose2D& pose);

class Localizer {
 public:
  /// `laser_mount`: the sensor's pose in the robot frame. Throws std::invalid_argument on a
  /// config validate() refuses, an empty map, a map with no cell of at least
  /// tracking.wall_probability, global search cells (resolution x global.level_factor) over
  /// 10 m, or a mount not finite or more than 100 m from the robot.
  explicit Localizer(ProbabilityGrid map, const LocalizerConfig& config = {},
                     const Pose2D& laser_mount = {});

  /// The robot is at `pose` (map frame), trusted: tracking from the next scan. Throws
  /// std::invalid_argument on a pose not finite or with |x| or |y| over 1e6 m.
  void set_pose(const Pose2D& pose);
  /// Forgets the pose: global localisation from the next scan.
  void relocalise();

  /// Never throws on bad scans: the verdict and the state say what happened.
  LocalizerUpdate add_scan(const LocalizerScan& scan);

  const LocalizerStats& stats() const { return stats_; }
  const ProbabilityGrid& map() const { return matcher_.grid(); }
  const LocalizerConfig& config() const { return config_; }
  const Pose2D& laser_mount() const { return laser_mount_; }

 private:
  struct Hypothesis {
    Pose2D pose;  ///< robot, map frame
    /// Found past the max_hypotheses the search keeps: followed, a rival, but not a leader
    /// while another is alive.
    bool shadow = false;
    int accepted = 0;  ///< matches accepted in a row
    double score_sum = 0.0;
    double last_score = 0.0;
    double see_through = 0.0;
    double see_through_sum = 0.0;
    Eigen::Matrix3d hessian = Eigen::Matrix3d::Zero();
    double mean() const { return accepted > 0 ? score_sum / accepted : 0.0; }
    double mean_see_through() const { return accepted > 0 ? see_through_sum / accepted : 1.0; }
    /// How well the place explains the recent scans: score times the share of beams not through
    /// walls, a running mean weighing the last scans most (the first, ambiguous views of a run
    /// would otherwise dilute the distinctive ones).
    double recent_fit = 0.0;
    void add_fit(double match_score, double beams_through) {
      const double f = match_score * (1.0 - beams_through);
      recent_fit = accepted <= 1 ? f : 0.5 * recent_fit + 0.5 * f;
    }
  };
  struct Check {
    MatchVerdict verdict = MatchVerdict::kNotMatched;
    Pose2D pose;  ///< robot, matched
    double score = 0.0;
    double see_through = 0.0;
    Eigen::Matrix3d hessian = Eigen::Matrix3d::Zero();
  };

  /// The tests of a match: its status, score and beams through walls.
  Check test(const MatchResult& m) const;
  /// Matches this scan's points from the prediction in its window, and tests the match.
  Check match_from(const slam::Prediction& pred);
  /// The map-wide search: refined candidates that pass the tests, best first.
  std::vector<Hypothesis> global_candidates();
  /// global_candidates() into the hypotheses (new places only); timed into `u`.
  void run_global_search(LocalizerUpdate& u);
  /// A scan with a confirmed pose.
  void track(const slam::Prediction& pred, bool empty, LocalizerUpdate& u);
  /// A scan of global localisation: the hypotheses moved, matched, kept or dropped, joined by
  /// the search's, and the leader declared when it has earned it.
  void relocalise_step(const slam::Prediction& pred, bool empty, LocalizerUpdate& u);
  double see_through(const Pose2D& robot) const;

  LocalizerConfig config_;
  Pose2D laser_mount_;
  ScanMatcher matcher_;
  slam::WindowConfig window_;  ///< the front end's window rule with the tracking numbers
  std::uint8_t wall_cell_ = 166;
  BoundPyramid global_bounds_;
  BranchAndBoundSearch global_search_;
  Pose2D map_center_;
  double map_half_extent_m_ = 0.0;
  std::vector<CorrelativeSearchResult> found_;  ///< the last global search's
  // This scan's returns: robot frame (matched) and sensor frame (beams); reused.
  PointScan robot_points_;
  PointScan sensor_points_;
  ScanPreparation global_prep_;
  PointBuffer global_points_;

  // The pose: confirmed (tracking, or carried on by the odometry), or the hypotheses.
  bool confirmed_ = false;
  /// The pose tracking lost, carried on by the odometry while relocalising (none after a global
  /// start or relocalise()).
  std::optional<Pose2D> lost_pose_;
  bool fresh_pose_ = false;  ///< set_pose() since the last scan
  Pose2D pose_;
  int rejections_ = 0;
  double recent_score_ = 0.0;  ///< running mean of the accepted scores
  std::vector<Hypothesis> hypotheses_;
  int scans_since_search_ = 0;

  std::optional<Pose2D> last_odometry_;
  Pose2D last_motion_;
  bool have_stamp_ = false;
  double last_stamp_ = 0.0;
  LocalizerStats stats_;
};

}  // namespace nlocsm::localization
