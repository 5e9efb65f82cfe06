#pragma once
// Brute-force correlative scan matching (the paper's Algorithm 1 and the coarse step of
// Algorithm 2) on one grid level.
//
// Steps: (1) for each angle of the window rotate the scan once; (2) turn every rotated point into
// an integer cell of the level; (3) every translation candidate is that cell plus an integer
// offset, so the score of all candidates (eq. 2, sum of cell probabilities) is accumulated row by
// row with 8-wide 8-bit -> 16-bit additions; (4) keep the best candidate (ties: nearest to the
// initial pose).

#include <cstdint>
#include <vector>

#include "nlocsm/grid_pyramid.hpp"
#include "nlocsm/match_config.hpp"
#include "nlocsm/point_buffer.hpp"
#include "nlocsm/pose2d.hpp"

namespace nlocsm {

struct CorrelativeSearchResult {
  Pose2D pose;
  std::uint64_t raw_score = 0;  ///< sum of 8-bit cells (p * 255) at `pose`
  std::size_t candidates = 0;   ///< poses scored
};

/// Number of steps on each side of the centre: round(window / step).
int search_half_steps(double window, double step);

/// Poses of a window with n translation steps and na angle steps on each side.
inline std::size_t window_candidates(int n, int na) {
  return static_cast<std::size_t>(2 * n + 1) * (2 * n + 1) * (2 * na + 1);
}

/// The search's choice among candidates: the highest score (the sum of cells less the window's
/// penalty), ties to the lowest rank (squared steps from the initial pose).
struct BestCandidate {
  std::uint64_t raw = 0;  ///< the chosen candidate's sum of cells
  double score = 0.0;     ///< raw less its penalty
  long rank = -1;         ///< -1 until the first offer
  /// Without a penalty (every offer of a search either has one or not): integer comparisons.
  bool offer(std::uint64_t candidate_raw, long candidate_rank) {
    if (rank >= 0 && !(candidate_raw > raw || (candidate_raw == raw && candidate_rank < rank))) {
      return false;
    }
    raw = candidate_raw;
    score = static_cast<double>(candidate_raw);
    rank = candidate_rank;
    return true;
  }
  bool offer(std::uint64_t candidate_raw, long candidate_rank, double penalty) {
    const double s = static_cast<double>(candidate_raw) - penalty;
    if (rank >= 0 && !(s > score || (s == score && candidate_rank < rank))) return false;
    raw = candidate_raw;
    score = s;
    rank = candidate_rank;
    return true;
  }
};

/// The penalty of a candidate (dx, dy, dtheta) from the initial pose for a scan of `points`.
inline double search_penalty(const SearchWindow& w, std::size_t points, double dx, double dy,
                             double dtheta) {
  return static_cast<double>(points) * 255.0 *
         (w.translation_penalty * (dx * dx + dy * dy) + w.rotation_penalty * dtheta * dtheta);
}

class CorrelativeSearch {
 public:
  /// Translation steps are the level's cell size. Keeps its buffers between calls; not
  /// thread-safe.
  CorrelativeSearchResult search(const GridLevel& level, const PointBuffer& points,
                                 const Pose2D& center, const SearchWindow& window);

 private:
  std::vector<std::uint32_t> acc32_;
  std::vector<std::ptrdiff_t> offsets_;
  std::vector<float> us_;
  std::vector<float> vs_;
};

}  // namespace nlocsm
