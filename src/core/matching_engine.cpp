#include "nlocsm/matching_engine.hpp"

#include <cmath>

namespace nlocsm {

CorrelativeSearchResult MatchingEngine::search(const Pose2D& center, const SearchWindow& w) {
  const double cell = map_cell_size();
  const int n = search_half_steps(w.linear_window_m, cell);
  const int na = search_half_steps(w.angular_window_rad, w.angular_step_rad);
  CorrelativeSearchResult best;
  best.pose = center;
  BestCandidate choice;
  const bool penalised = w.translation_penalty > 0.0 || w.rotation_penalty > 0.0;
  const std::size_t points = penalised ? scan_size() : 0;
  // Same candidates and order as CorrelativeSearch: angle, then y, then x.
  for (int a = -na; a <= na; ++a) {
    const double theta = normalize_angle(center.theta + a * w.angular_step_rad);
    for (int r = -n; r <= n; ++r) {
      for (int q = -n; q <= n; ++q) {
        const Pose2D pose{center.x + q * cell, center.y + r * cell, theta};
        const std::uint64_t raw = score(pose);
        const long rank = static_cast<long>(q * q + r * r + a * a);
        const bool better = penalised ? choice.offer(raw, rank,
                                                     search_penalty(w, points, q * cell, r * cell,
                                                                    a * w.angular_step_rad))
                                      : choice.offer(raw, rank);
        if (better) best.pose = pose;
      }
    }
  }
  best.raw_score = choice.raw;
  best.candidates = window_candidates(n, na);
  best.evaluated = best.candidates;
  return best;
}

std::uint64_t FloatEngine::score(const Pose2D& pose) {
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  std::uint64_t total = 0;
  const double ic = level_->inv_cell_size();
  for (std::size_t k = 0; k < points_->size(); ++k) {
    const double x = c * points_->x[k] - s * points_->y[k] + pose.x;
    const double y = s * points_->x[k] + c * points_->y[k] + pose.y;
    const double u = std::floor((x - level_->origin().x()) * ic);
    const double v = std::floor((y - level_->origin().y()) * ic);
    if (u >= 0 && v >= 0 && u < level_->width() && v < level_->height()) {
      total += level_->at(static_cast<int>(u), static_cast<int>(v));
    }
  }
  return total;
}

HessianDerivs FloatEngine::hessian_derivs(const Pose2D& pose, float target) {
  return compute_hessian_derivs(*level_, *points_, pose, formula_, target);
}

CorrelativeSearchResult FloatEngine::search(const Pose2D& center, const SearchWindow& window) {
  return search_.search(*level_, *points_, center, window);
}

}  // namespace nlocsm
