#include "nlocsm/scan_matcher.hpp"

#include <cmath>
#include <optional>
#include <stdexcept>

namespace nlocsm {

ScanMatcher::ScanMatcher(ProbabilityGrid grid, const MatchConfig& config,
                         std::unique_ptr<MatchingEngine> engine)
    : grid_(std::move(grid)), config_(config), engine_(std::move(engine)) {
  if (!engine_) engine_ = std::make_unique<FloatEngine>(config_.refiner.gradient);
  if (auto err = validate(config_)) throw std::invalid_argument(*err);
  if (grid_.empty()) throw std::invalid_argument("the map is empty");
  pyramid_ = GridPyramid(grid_, config_.pool_factor, config_.cell_exponent);
  if (config_.cell_exponent != 1.0) probabilities_ = GridLevel(grid_, 1);
  if (config_.search == SearchMethod::kBranchAndBound) bounds_ = BoundPyramid(pyramid_.finest());
  if (config_.search == SearchMethod::kBranchAndBoundOnSearchLevel) {
    bounds_ = BoundPyramid(config_.algorithm == Algorithm::kNloCsm ? pyramid_.coarsest()
                                                                     : pyramid_.finest());
  }
}

ScanMatcher::ScanMatcher(const MatchConfig& config, std::unique_ptr<MatchingEngine> engine)
    : config_(config), engine_(std::move(engine)) {
  if (!engine_) engine_ = std::make_unique<FloatEngine>(config_.refiner.gradient);
  if (auto err = validate(config_)) throw std::invalid_argument(*err);
}

void ScanMatcher::set_window(const SearchWindow& window) {
  MatchConfig c = config_;
  c.window = window;
  if (auto err = validate(c)) throw std::invalid_argument(*err);
  config_.window = window;
}

void ScanMatcher::set_prior(const std::optional<PosePrior>& prior) {
  if (prior && (!prior->pose.is_finite() || !(prior->translation_weight >= 0.0) ||
                !(prior->rotation_weight >= 0.0) || !std::isfinite(prior->translation_weight) ||
                !std::isfinite(prior->rotation_weight))) {
    throw std::invalid_argument("ScanMatcher::set_prior: a finite pose and weights >= 0 needed");
  }
  prior_ = prior;
}

MatchResult ScanMatcher::match(const PointScan& scan, const Pose2D& initial) {
  if (grid_.empty()) throw std::logic_error("ScanMatcher::match: this matcher has no map");
  return match(map(), scan, initial);
}

MatchMap ScanMatcher::map() const {
  if (grid_.empty()) throw std::logic_error("ScanMatcher::map: this matcher has no map");
  return MatchMap{pyramid_.levels(),
                  config_.cell_exponent != 1.0 ? &probabilities_ : &pyramid_.finest(),
                  bounds_.empty() ? nullptr : &bounds_};
}

MatchResult ScanMatcher::match(const MatchMap& map, const PointScan& scan, const Pose2D& initial) {
  // Factors 1, 2, 4, ... below the pool factor, then the pool factor (GridPyramid's levels).
  std::size_t expected = 1;
  for (int f = 1; f < config_.pool_factor; f *= 2) ++expected;
  if (map.levels.size() != expected || !map.probabilities ||
      map.levels.back().factor() != config_.pool_factor) {
    throw std::invalid_argument("ScanMatcher::match: the map's levels do not follow pool_factor");
  }
  const bool bnb = config_.search != SearchMethod::kBruteForce;
  if (bnb && (!map.bounds || map.bounds->empty())) {
    throw std::invalid_argument("ScanMatcher::match: the branch-and-bound search needs bounds");
  }
  MatchResult res;
  if (!initial.is_finite()) {
    res.status = MatchStatus::kInvalidInput;
    res.message = "initial pose is not finite";
    auto finite_or_zero = [](double v) { return std::isfinite(v) ? v : 0.0; };
    res.pose = res.coarse_pose = Pose2D{finite_or_zero(initial.x), finite_or_zero(initial.y),
                                        normalize_angle(finite_or_zero(initial.theta))};
    return res;
  }
  const Pose2D start = initial.normalized();
  res.pose = res.coarse_pose = start;
  // A window validate() accepts can still span too many cells of a fine map to search.
  const GridLevel& searched =
      config_.algorithm == Algorithm::kNloCsm && config_.search != SearchMethod::kBranchAndBound
          ? map.levels.back()
          : map.levels.front();
  if (search_half_steps(config_.window.linear_window_m, searched.cell_size()) > kMaxWindowSteps) {
    res.status = MatchStatus::kInvalidInput;
    res.message = "the linear window spans more than " + std::to_string(kMaxWindowSteps) +
                  " cells of the searched map on each side";
    return res;
  }

  ScanPreparation& prep = prep_;
  // An engine with a scan memory (the accelerator) takes at most that many points: the scan is
  // decimated to fit, as to max_points.
  std::size_t max_points = config_.max_points;
  if (const std::size_t cap = engine_->point_capacity(); cap > 0) {
    max_points = max_points == 0 ? cap : std::min(max_points, cap);
  }
  prepare_scan(scan, config_.max_point_range_m, max_points, prep);
  res.points_used = prep.points.size();
  res.points_dropped = prep.dropped_far + prep.dropped_non_finite;
  if (prep.points.empty()) {
    res.status = MatchStatus::kNoPoints;
    res.message = "no valid point in the scan";
    return res;
  }
  buffer_.assign(prep.points);
  double sq = 0.0;
  for (const auto& p : prep.points) sq += p.squaredNorm();
  const double length_scale = std::sqrt(sq / static_cast<double>(prep.points.size()));

  const bool nlo = config_.algorithm == Algorithm::kNloCsm;
  const GridLevel& search_level = nlo ? map.levels.back() : map.levels.front();
  engine_->set_scan(buffer_);
  engine_->set_map(search_level);
  // Branch and bound runs on the host, on its bounds' level: its pose is that level's brute
  // force's.
  const GridLevel& bound_level =
      config_.search == SearchMethod::kBranchAndBound ? map.levels.front() : search_level;
  if (bnb && map.bounds->finest().factor() != bound_level.factor()) {
    throw std::invalid_argument("ScanMatcher::match: the bounds are not of the searched level");
  }
  // An engine that matches whole (the accelerator's match unit) runs the search and the full
  // grid's Gauss-Newton in one call; a prior keeps the matcher on the host's refiner.
  std::optional<WholeMatchResult> whole;
  if (nlo && !bnb && !prior_) {
    whole = engine_->whole_match(
        {&map.levels.back(), &map.levels.front(), start, &config_, length_scale});
  }
  const CorrelativeSearchResult coarse =
      whole  ? whole->coarse
      : bnb  ? bnb_.search(*map.bounds, buffer_, start, config_.window)
             : engine_->search(start, config_.window);
  if (coarse.raw_score == 0) {
    res.status = MatchStatus::kOutOfMap;
    res.message = "no point falls on an occupied cell anywhere in the search window";
    return res;
  }
  res.coarse_pose = coarse.pose;
  res.coarse_score = static_cast<double>(coarse.raw_score) /
                     (ProbabilityGrid::kCellScale * static_cast<double>(buffer_.size()));
  res.pose = coarse.pose;

  std::optional<HessianDerivs> final_hd;  // H, K on the full grid at res.pose, when known
  if (whole) {
    res.pose = whole->pose;
    res.iterations = whole->iterations;
    res.evaluations = whole->evaluations;
    final_hd = whole->at_pose;
  } else if (nlo) {
    const auto& levels = map.levels;
    const std::size_t first = config_.refiner.coarse_to_fine ? levels.size() - 1 : 0;
    RefinerConfig pooled = config_.refiner;
    pooled.convergence_cell_fraction = config_.refiner.pooled_convergence_cell_fraction;
    // The optional prior anchors the pooled levels at the correlative search's pose; the full
    // grid runs without it, so that its result is not pulled toward the search's quantised pose.
    const double n = static_cast<double>(buffer_.size());
    const PosePrior prior{coarse.pose, n * config_.refiner.coarse_prior_translation_weight,
                          n * config_.refiner.coarse_prior_rotation_weight};
    const bool use_prior = prior.translation_weight > 0.0 || prior.rotation_weight > 0.0;
    for (std::size_t l = first + 1; l-- > 0;) {
      const PosePrior* on_level = l > 0 ? (use_prior ? &prior : nullptr)
                                        : (prior_ ? &*prior_ : nullptr);
      const RefinementResult r =
          refiner_.refine(*engine_, levels[l], res.pose, l == 0 ? config_.refiner : pooled,
                          length_scale, on_level);
      res.pose = r.pose;
      res.iterations += r.iterations;
      res.evaluations += r.evaluations;
      if (l == 0) final_hd = r.at_pose;
    }
  }
  if (!final_hd) {
    engine_->set_map(map.levels.front());
    final_hd = engine_->hessian_derivs(res.pose, 1.0f);
  }
  const HessianDerivs& hd = *final_hd;
  res.hessian = hd.H;
  res.score = compute_hessian_derivs(*map.probabilities, buffer_, res.pose).value_sum /
              static_cast<double>(buffer_.size());
  res.rank =
      solve_step(hd.H, hd.K, length_scale, true, config_.refiner.degeneracy_ratio, hd.h_noise).rank;
  if (res.rank < 3) {
    res.status = MatchStatus::kDegenerate;
    res.message = "the scan observes only " + std::to_string(res.rank) +
                  " of 3 pose directions; unobserved ones kept from the coarse pose";
  }
  return res;
}

}  // namespace nlocsm
