#pragma once
// Matches a scan against a probability grid: NLO-CSM (Algorithm 2) or conventional CSM
// (Algorithm 1), composed of the pieces in this folder:
//   prepare_scan -> CorrelativeSearch on the pooled level -> GaussNewtonRefiner per level.

#include <memory>
#include <optional>
#include <span>
#include <string>

#include <Eigen/Core>

#include "nlocsm/branch_and_bound_search.hpp"
#include "nlocsm/correlative_search.hpp"
#include "nlocsm/gauss_newton_refiner.hpp"
#include "nlocsm/grid_pyramid.hpp"
#include "nlocsm/match_config.hpp"
#include "nlocsm/match_status.hpp"
#include "nlocsm/matching_engine.hpp"
#include "nlocsm/point_buffer.hpp"
#include "nlocsm/point_scan.hpp"
#include "nlocsm/pose2d.hpp"
#include "nlocsm/probability_grid.hpp"

namespace nlocsm {

struct MatchResult {
  Pose2D pose;                ///< matched sensor pose in the map frame, theta in (-pi, pi]
  Pose2D coarse_pose;         ///< best pose of the correlative search
  double score = 0.0;         ///< mean interpolated probability (map as given) at `pose`
  double coarse_score = 0.0;  ///< mean pooled cell of the search map (p^cell_exponent)
  int iterations = 0;         ///< Gauss-Newton steps over all levels
  int evaluations = 0;        ///< H/K evaluations over all levels (rejected trials included)
  MatchStatus status = MatchStatus::kOk;
  /// H = sum J^T J at `pose` on the full grid of the objective (p^cell_exponent), in
  /// (m, m, rad); sigma^2 * H^-1 approximates the covariance for a residual noise sigma.
  Eigen::Matrix3d hessian = Eigen::Matrix3d::Zero();
  int rank = 0;                    ///< directions of `pose` that H observes (3 = all)
  std::size_t points_used = 0;     ///< after filtering and decimation
  std::size_t points_dropped = 0;  ///< non-finite or farther than max_point_range_m
  std::string message;             ///< why, when status is not ok
};

/// The map a match reads, owned elsewhere (a SLAM submap keeps one up to date): the levels of
/// factors 1, 2, 4, ..., pool_factor, finest first, with cells raised to cell_exponent, and the
/// full-resolution probabilities as they are, for the reported score.
struct MatchMap {
  std::span<const GridLevel> levels;
  const GridLevel* probabilities = nullptr;
  /// The bounds of the searched level: levels.front() for SearchMethod::kBranchAndBound, the
  /// search level (levels.back() for NLO-CSM) for kBranchAndBoundOnSearchLevel; else unused.
  const BoundPyramid* bounds = nullptr;
};

class ScanMatcher {
 public:
  /// Throws std::invalid_argument when `config` is unusable (see validate()) or the grid is empty.
  /// `engine` computes scores and H/K (nullptr: the float reference).
  ScanMatcher(ProbabilityGrid grid, const MatchConfig& config,
              std::unique_ptr<MatchingEngine> engine = nullptr);
  /// A matcher without a map of its own: match(map, ...) only.
  explicit ScanMatcher(const MatchConfig& config, std::unique_ptr<MatchingEngine> engine = nullptr);

  /// Never throws on bad scans or poses; the status says what went wrong. Reuses internal buffers:
  /// one matcher per thread. The first form needs the map given to the constructor.
  MatchResult match(const PointScan& scan, const Pose2D& initial);
  /// On `map`: throws std::invalid_argument when its levels do not follow the pool factor or a
  /// branch-and-bound search has no bounds.
  MatchResult match(const MatchMap& map, const PointScan& scan, const Pose2D& initial);

  /// The map given to the constructor, prepared for matching: other matchers of the same config
  /// (one per thread) match on it with match(map, ...) while this matcher lives. Throws
  /// std::logic_error on a matcher without a map.
  MatchMap map() const;

  /// The search window of the next matches (a SLAM front end sizes it per scan). Throws
  /// std::invalid_argument on a window validate() refuses.
  void set_window(const SearchWindow& window);
  /// A prior on the full-resolution refinement of the next matches (a SLAM front end's
  /// odometry: where the scan does not constrain the pose, the prior does); nothing: none.
  /// Throws std::invalid_argument on a non-finite pose or negative weights.
  void set_prior(const std::optional<PosePrior>& prior);

  const ProbabilityGrid& grid() const { return grid_; }
  const GridPyramid& pyramid() const { return pyramid_; }
  const MatchConfig& config() const { return config_; }
  MatchingEngine& engine() { return *engine_; }

 private:
  ProbabilityGrid grid_;
  MatchConfig config_;
  GridPyramid pyramid_;
  GridLevel probabilities_;  ///< the full grid as given, when the search map is sharpened
  BoundPyramid bounds_;      ///< for the branch-and-bound search
  std::unique_ptr<MatchingEngine> engine_;
  GaussNewtonRefiner refiner_;
  BranchAndBoundSearch bnb_;
  std::optional<PosePrior> prior_;
  ScanPreparation prep_;
  PointBuffer buffer_;
};

}  // namespace nlocsm
