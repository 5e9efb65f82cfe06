#pragma once
// Loop-closure matching of one scan in one finished submap: the exact branch-and-bound search
// over a wide window around the corrected guess, then Gauss-Newton on the submap's levels, then
// the checks that keep a closure (score, all directions observed, refinement near the search's
// pose). No I/O, no threads: the back end calls it from its worker.

#include <memory>

#include <Eigen/Core>

#include "nlocsm/branch_and_bound_search.hpp"
#include "nlocsm/point_scan.hpp"
#include "nlocsm/pose2d.hpp"
#include "nlocsm/scan_matcher.hpp"
#include "nlocsm/slam/slam_config.hpp"
#include "nlocsm/slam/submap.hpp"

namespace nlocsm::slam {

/// A submap that takes no more scans, with the bounds the search needs (built once).
class FrozenSubmap {
 public:
  explicit FrozenSubmap(std::shared_ptr<const Submap> submap);
  const Submap& submap() const { return *submap_; }
  const std::shared_ptr<const Submap>& shared() const { return submap_; }
  const BoundPyramid& bounds() const { return bounds_; }
  /// Bytes of the submap and its bounds.
  std::size_t memory_bytes() const;

 private:
  std::shared_ptr<const Submap> submap_;
  BoundPyramid bounds_;
};

enum class LoopVerdict {
  kAccepted,
  kLowScore,       ///< no pose of the window fits the submap well enough
  kDegenerate,     ///< the scan does not observe all three directions there
  kUnstable,       ///< Gauss-Newton moved far from the search's pose
  kAmbiguous,      ///< another place of the window fits nearly as well
  kFailed,         ///< no point on the submap, or no usable point
};
const char* to_string(LoopVerdict verdict);

struct LoopClosureMatch {
  LoopVerdict verdict = LoopVerdict::kFailed;
  Pose2D pose;   ///< robot pose in the submap's frame (the front end's map frame)
  double score = 0.0;
  Eigen::Matrix3d hessian = Eigen::Matrix3d::Zero();  ///< of the refined pose, as MatchResult's
  std::size_t evaluated = 0;  ///< bounds and scores the search computed (its work)
};

class LoopClosureSearch {
 public:
  /// Throws std::invalid_argument on a config validate() refuses.
  explicit LoopClosureSearch(const SlamConfig& config);
  /// `robot_points`: the scan in the robot frame; `guess`: the robot pose in the submap's frame;
  /// `window`: +-linear, +-angular around it (the step is the config's; no penalties).
  LoopClosureMatch match(const FrozenSubmap& submap, const PointScan& robot_points,
                         const Pose2D& guess, double linear_window_m, double angular_window_rad);

 private:
  LoopClosureConfig config_;
  double resolution_m_;
  double max_point_range_m_;
  ScanMatcher matcher_;  ///< Gauss-Newton from the search's pose (no search of its own)
  BranchAndBoundSearch search_;
  ScanPreparation prep_;
  PointBuffer buffer_;
};

}  // namespace nlocsm::slam
