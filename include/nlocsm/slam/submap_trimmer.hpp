#pragma once
// Which finished submaps lifelong mapping drops: those whose area newer submaps cover (the rule
// of Cartographer's overlapping-submaps trimmer). Each submap is a set of coverage points (the
// centres of the coarse blocks it observed); in the map frame, every cell of a coarse grid keeps
// the `fresh_submaps` newest submaps that cover it, and a submap that is among those in fewer
// than `min_fresh_cells` cells is trimmed. Pure functions, no state.

#include <span>
#include <vector>

#include <Eigen/Core>

#include "nlocsm/pose2d.hpp"
#include "nlocsm/slam/slam_config.hpp"
#include "nlocsm/slam/submap.hpp"

namespace nlocsm::slam {

/// The centres of the `cell_m` blocks of `submap` that hold an observed cell, in the
/// submap's own coordinates.
std::vector<Eigen::Vector2f> coverage_points(const Submap& submap, double cell_m);

struct TrimmerSubmap {
  int id = 0;
  Pose2D to_map;  ///< the submap's coordinates to the map frame
  const std::vector<Eigen::Vector2f>* coverage = nullptr;
};

/// The ids to trim, ascending. `finished` in the order they were made (oldest first).
std::vector<int> submaps_to_trim(std::span<const TrimmerSubmap> finished,
                                 const TrimmingConfig& config);

}  // namespace nlocsm::slam
