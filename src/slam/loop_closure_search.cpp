#include "nlocsm/slam/loop_closure_search.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace nlocsm::slam {
namespace {

MatchConfig refinement_config(const SlamConfig& c) {
  if (auto err = validate(c)) throw std::invalid_argument("slam config: " + *err);
  MatchConfig m = c.match;
  m.max_points = c.loop_closure.max_points;
  // One candidate: Gauss-Newton from the given pose.
  m.window = SearchWindow{0.0, 0.0, c.loop_closure.angular_step_rad};
  return m;
}

}  // namespace

const char* to_string(LoopVerdict v) {
  switch (v) {
    case LoopVerdict::kAccepted:
      return "accepted";
    case LoopVerdict::kLowScore:
      return "low_score";
    case LoopVerdict::kDegenerate:
      return "degenerate";
    case LoopVerdict::kUnstable:
      return "unstable";
    case LoopVerdict::kFailed:
      return "failed";
  }
  return "unknown";
}

FrozenSubmap::FrozenSubmap(std::shared_ptr<const Submap> submap) : submap_(std::move(submap)) {
  if (!submap_ || submap_->empty()) throw std::invalid_argument("FrozenSubmap: no submap");
  bounds_ = BoundPyramid(submap_->match_map().levels.front());
}

MatchMap FrozenSubmap::match_map() const {
  MatchMap m = submap_->match_map();
  m.bounds = &bounds_;
  return m;
}

LoopClosureSearch::LoopClosureSearch(const SlamConfig& config)
    : config_(config.loop_closure),
      resolution_m_(config.grid.resolution_m),
      max_point_range_m_(config.match.max_point_range_m),
      window_{config.loop_closure.linear_window_m, config.loop_closure.angular_window_rad,
              config.loop_closure.angular_step_rad},
      matcher_(refinement_config(config)) {}

LoopClosureMatch LoopClosureSearch::match(const FrozenSubmap& submap,
                                          const PointScan& robot_points, const Pose2D& guess) {
  LoopClosureMatch out;
  out.pose = guess;
  // The points Gauss-Newton will use (same range and decimation as the matcher's).
  prepare_scan(robot_points, max_point_range_m_, config_.max_points, prep_);
  if (prep_.points.empty() || !guess.is_finite()) return out;
  buffer_.assign(prep_.points);
  const auto wanted = static_cast<std::uint64_t>(
      std::ceil(config_.min_search_score * ProbabilityGrid::kCellScale *
                static_cast<double>(buffer_.size())));
  const CorrelativeSearchResult found =
      search_.search(submap.bounds(), buffer_, guess, window_, std::max<std::uint64_t>(wanted, 1));
  if (found.raw_score == 0) {
    out.verdict = LoopVerdict::kLowScore;
    return out;
  }
  const MatchResult r = matcher_.match(submap.match_map(), robot_points, found.pose);
  out.pose = r.pose;
  out.score = r.score;
  out.hessian = r.hessian;
  if (r.status != MatchStatus::kOk && r.status != MatchStatus::kDegenerate) {
    out.verdict = LoopVerdict::kFailed;
  } else if (r.score < config_.min_score) {
    out.verdict = LoopVerdict::kLowScore;
  } else if (r.status == MatchStatus::kDegenerate || r.rank < 3) {
    out.verdict = LoopVerdict::kDegenerate;
  } else if (std::hypot(r.pose.x - found.pose.x, r.pose.y - found.pose.y) >
             config_.max_refinement_cells * resolution_m_) {
    out.verdict = LoopVerdict::kUnstable;
  } else {
    out.verdict = LoopVerdict::kAccepted;
  }
  return out;
}

}  // namespace nlocsm::slam
