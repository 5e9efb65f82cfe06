#include "nlocsm/slam/loop_closure_search.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace nlocsm::slam {
namespace {

MatchConfig refinement_config(const SlamConfig& c) {
  // The front end's matcher with its points (all, up to 180): the search only has to find the
  // basin, with loop_closure.max_points; the closure's pose and H come from here.
  MatchConfig m = validated(c).match;
  m.search = SearchMethod::kBruteForce;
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
    case LoopVerdict::kAmbiguous:
      return "ambiguous";
    case LoopVerdict::kFailed:
      return "failed";
  }
  return "unknown";
}

FrozenSubmap::FrozenSubmap(std::shared_ptr<const Submap> submap) : submap_(std::move(submap)) {
  if (!submap_ || submap_->empty()) throw std::invalid_argument("FrozenSubmap: no submap");
  bounds_ = BoundPyramid(submap_->match_map().levels.front());
}

std::size_t FrozenSubmap::memory_bytes() const {
  std::size_t bytes = submap_->memory_bytes();
  for (int h = 0; h <= bounds_.depth(); ++h) bytes += bounds_.level(h).memory_bytes();
  return bytes;
}

LoopClosureSearch::LoopClosureSearch(const SlamConfig& config)
    : config_(config.loop_closure),
      resolution_m_(config.grid.resolution_m),
      max_point_range_m_(config.match.max_point_range_m),
      matcher_(refinement_config(config)) {}

LoopClosureMatch LoopClosureSearch::match(const FrozenSubmap& submap,
                                          const PointScan& robot_points, const Pose2D& guess,
                                          double linear_window_m, double angular_window_rad) {
  LoopClosureMatch out;
  out.pose = guess;
  // The search's points: the matcher's range, fewer of them.
  prepare_scan(robot_points, max_point_range_m_, config_.max_points, prep_);
  if (prep_.points.empty() || !guess.is_finite()) return out;
  buffer_.assign(prep_.points);
  const auto wanted = static_cast<std::uint64_t>(
      std::ceil(config_.min_search_score * ProbabilityGrid::kCellScale *
                static_cast<double>(buffer_.size())));
  const CorrelativeSearchResult found =
      search_.search(submap.bounds(), buffer_, guess,
                     SearchWindow{linear_window_m, angular_window_rad, config_.angular_step_rad},
                     std::max<std::uint64_t>(wanted, 1));
  out.evaluated = found.evaluated;
  if (found.raw_score == 0) {
    out.verdict = LoopVerdict::kLowScore;
    return out;
  }
  const MatchResult r = matcher_.match(submap.submap().match_map(), robot_points, found.pose);
  out.pose = r.pose;
  out.score = r.score;
  out.hessian = r.hessian;
  if (r.status != MatchStatus::kOk && r.status != MatchStatus::kDegenerate) {
    out.verdict = LoopVerdict::kFailed;
  } else if (r.score < config_.min_score) {
    out.verdict = LoopVerdict::kLowScore;
  } else if (r.status == MatchStatus::kDegenerate || r.rank < 3) {
    out.verdict = LoopVerdict::kDegenerate;
  } else if (std::hypot(r.pose.x - found.pose.x, r.pose.y - found.pose.y) >  // translation
             config_.max_refinement_cells * resolution_m_) {
    out.verdict = LoopVerdict::kUnstable;
  } else {
    out.verdict = LoopVerdict::kAccepted;
  }
  if (out.verdict == LoopVerdict::kAccepted && config_.max_ambiguity < 1.0) {
    // The best of the rest of the window, the found pose's neighbourhood left out.
    const SearchExclusion around{found.pose, config_.ambiguity_radius_m,
                                 config_.ambiguity_angle_rad};
    const auto rival_raw = static_cast<std::uint64_t>(
        std::ceil(config_.max_ambiguity * static_cast<double>(found.raw_score)));
    const CorrelativeSearchResult rival =
        search_.search(submap.bounds(), buffer_, guess,
                       SearchWindow{linear_window_m, angular_window_rad, config_.angular_step_rad},
                       std::max<std::uint64_t>(rival_raw, 1), &around);
    out.evaluated += rival.evaluated;
    if (rival.raw_score > 0) out.verdict = LoopVerdict::kAmbiguous;
  }
  return out;
}

}  // namespace nlocsm::slam
