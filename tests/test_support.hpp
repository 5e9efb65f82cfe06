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
  return sim::random_free_pose(grid, clearance, rng);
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
