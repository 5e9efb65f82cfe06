#pragma once
// Helpers shared by the tests: random free-space poses in the synthetic scenes and pose errors.

#include <cmath>
#include <filesystem>
#include <random>
#include <vector>

#include "nlocsm/pose2d.hpp"
#include "nlocsm/sim/scenes.hpp"

namespace nlocsm::testing {

/// A pose uniformly drawn over cells with `clearance` metres of free space around them.
inline Pose2D random_free_pose(const ProbabilityGrid& grid, double clearance,
                               std::mt19937_64& rng) {
  std::uniform_real_distribution<double> ux(grid.origin().x(),
                                            grid.origin().x() + grid.width() * grid.resolution());
  std::uniform_real_distribution<double> uy(grid.origin().y(),
                                            grid.origin().y() + grid.height() * grid.resolution());
  std::uniform_real_distribution<double> ut(-3.14159, 3.14159);
  const int r = static_cast<int>(std::ceil(clearance / grid.resolution()));
  for (;;) {
    const Pose2D p{ux(rng), uy(rng), ut(rng)};
    const auto c = grid.world_to_cell({p.x, p.y});
    if (!c || c->i < r || c->j < r || c->i >= grid.width() - r || c->j >= grid.height() - r)
      continue;
    bool clear = true;
    for (int dj = -r; clear && dj <= r; ++dj) {
      for (int di = -r; clear && di <= r; ++di)
        clear = grid.probability({c->i + di, c->j + dj}) < 0.5f;
    }
    if (clear) return p;
  }
}

inline double translation_error(const Pose2D& a, const Pose2D& b) {
  return std::hypot(a.x - b.x, a.y - b.y);
}
inline double rotation_error(const Pose2D& a, const Pose2D& b) {
  return std::abs(normalize_angle(a.theta - b.theta));
}

inline std::filesystem::path shared_cases_dir() {
  return std::filesystem::path(NLOCSM_SHARED_DIR) / "cases";
}

}  // namespace nlocsm::testing
