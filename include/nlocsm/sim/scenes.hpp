#pragma once
// Built-in synthetic scenes (5 cm grids, walls on cell centres so the grid has no half-cell bias).

#include <random>

#include "nlocsm/sim/polygon_world.hpp"

namespace nlocsm::sim {

struct Scene {
  PolygonWorld world;
  ProbabilityGrid grid;
};

/// 10 m x 16 m rectangular room, the corner match of the paper's Figure 14.
Scene corner_room();
/// The paper's true pose for the corner match (its float result) and initial pose.
Pose2D corner_truth();
Pose2D corner_initial();
/// 8 m x 15 m indoor scene (the size of the paper's Figure 6 test): rooms, doorways, a slanted
/// wall, a free-standing wall and boxes.
Scene indoor_scene();
/// 2 m x 30 m featureless corridor along x: the x position is unobservable mid-corridor.
Scene corridor();

/// A pose uniformly drawn over cells with `clearance` metres of free space around them.
Pose2D random_free_pose(const ProbabilityGrid& grid, double clearance, std::mt19937_64& rng);

}  // namespace nlocsm::sim
