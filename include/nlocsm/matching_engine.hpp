#pragma once
// The split of Figure 5: the host runs the search loop, the 3x3 solve and the pose update; an
// engine computes, for one pose over all points of the scan, get_score (coarse mode) and
// get_HessianDerivs (fine mode). FloatEngine is the float reference; the fixed-point
// accelerator model (nlocsm/accel) implements the same interface.

#include <cstdint>
#include <optional>

#include "nlocsm/correlative_search.hpp"
#include "nlocsm/gauss_newton_refiner.hpp"
#include "nlocsm/grid_pyramid.hpp"
#include "nlocsm/match_config.hpp"
#include "nlocsm/point_buffer.hpp"
#include "nlocsm/pose2d.hpp"

namespace nlocsm {

/// One scan's whole NLO-CSM match for an engine that runs it in one piece (the accelerator's
/// match unit): the correlative search on `search_level`, Gauss-Newton on `fine_level` only.
struct WholeMatchRequest {
  const GridLevel* search_level = nullptr;
  const GridLevel* fine_level = nullptr;
  Pose2D start;
  const MatchConfig* config = nullptr;
  double length_scale = 1.0;  ///< RMS distance of the scan's points (m), the rotation's weight
};

struct WholeMatchResult {
  CorrelativeSearchResult coarse;
  Pose2D pose;
  HessianDerivs at_pose;  ///< H and K on the fine level at `pose` (world units)
  int iterations = 0;
  int evaluations = 0;
  bool converged = false;
};

class MatchingEngine {
 public:
  virtual ~MatchingEngine() = default;

  /// The map level the next calls read (an accelerator transfers it into its local memory).
  /// The level must outlive the calls.
  virtual void set_map(const GridLevel& level) = 0;
  /// The scan the next calls read (sensor frame, metres). Must outlive the calls.
  virtual void set_scan(const PointBuffer& points) = 0;
  /// get_score: sum of the 8-bit cells containing the points at `pose`.
  virtual std::uint64_t score(const Pose2D& pose) = 0;
  /// get_HessianDerivs: H, K (world units: m, m, rad) and sum f^2 at `pose`, f = target - M.
  virtual HessianDerivs hessian_derivs(const Pose2D& pose, float target) = 0;
  /// The correlative search of Algorithm 1 on the current map. The default is the host loop of
  /// the paper: one score() per pose, best first by score, then by nearness to `center`.
  virtual CorrelativeSearchResult search(const Pose2D& center, const SearchWindow& window);
  /// The whole match of the current scan in one piece, or nullopt when this engine does not run
  /// matches whole or not with this configuration (the default): ScanMatcher then drives the
  /// search and Gauss-Newton through the calls above.
  virtual std::optional<WholeMatchResult> whole_match(const WholeMatchRequest& request) {
    (void)request;
    return std::nullopt;
  }
  /// Points a scan may have (an accelerator's scan memory); 0: no limit.
  virtual std::size_t point_capacity() const { return 0; }

 protected:
  /// Cell size of the current map, for the default search's translation steps.
  virtual double map_cell_size() const = 0;
  /// Points of the current scan, for the default search's penalty.
  virtual std::size_t scan_size() const = 0;
};

/// The float reference: vectorised CorrelativeSearch and compute_hessian_derivs.
class FloatEngine final : public MatchingEngine {
 public:
  explicit FloatEngine(GradientFormula formula = GradientFormula::kCorrected) : formula_(formula) {}

  void set_map(const GridLevel& level) override { level_ = &level; }
  void set_scan(const PointBuffer& points) override { points_ = &points; }
  std::uint64_t score(const Pose2D& pose) override;
  HessianDerivs hessian_derivs(const Pose2D& pose, float target) override;
  CorrelativeSearchResult search(const Pose2D& center, const SearchWindow& window) override;

 protected:
  double map_cell_size() const override { return level_->cell_size(); }
  std::size_t scan_size() const override { return points_->size(); }

 private:
  GradientFormula formula_;
  const GridLevel* level_ = nullptr;
  const PointBuffer* points_ = nullptr;
  CorrelativeSearch search_;
};

}  // namespace nlocsm
