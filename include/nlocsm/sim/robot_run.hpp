#pragma once
// A robot driven through a synthetic floor, for the SLAM tests and benchmarks: the floor, a
// loop through it, poses along waypoints at a chosen step (keyframes or the sensor's rate), and
// odometry with the errors of a wheeled robot.

#include <random>
#include <vector>

#include <Eigen/Core>

#include "nlocsm/pose2d.hpp"
#include "nlocsm/sim/polygon_world.hpp"

namespace nlocsm::sim {

/// A 24 m x 14 m floor: outer walls, two rows of offices with doorways, a corridor between
/// them, boxes in a hall. Enough structure that every pose sees walls in two directions.
PolygonWorld office_floor();
/// The shared logs' laser: 180 beams 1 degree apart from -90 degrees, Gaussian range noise.
LaserModel half_circle_laser(double range_max = 30.0, double noise_sigma = 0.01);

/// A loop through office_floor's corridor and two offices, from (3, 7) and back.
std::vector<Eigen::Vector2d> office_loop();

/// Poses along `waypoints` from the first, heading `start_heading`: turn on the spot towards
/// the next waypoint, then drive to it. Steps speed up to max_step_m / max_turn_rad and slow
/// down again (1/3, 2/3, 1, ..., 1, 2/3, 1/3 of the top), as a robot accelerates. The first pose
/// is the start; consecutive loops through the same waypoints join without a jump.
std::vector<Pose2D> drive(const std::vector<Eigen::Vector2d>& waypoints, double start_heading,
                          double max_step_m, double max_turn_rad);

/// Wheel odometry's errors per step (standard deviations): a base plus a fraction of the
/// motion, and a heading bias per metre driven (a wheel a little larger than the other).
struct OdometryNoise {
  double translation_sigma_m = 0.002;
  double translation_fraction = 0.02;
  double rotation_sigma_rad = 0.002;
  double rotation_fraction = 0.02;
  double heading_bias_per_m = 0.0;
};

/// The odometry's own trajectory along `truth` (its increments with noise, chained from the
/// first pose).
std::vector<Pose2D> noisy_odometry(const std::vector<Pose2D>& truth, const OdometryNoise& noise,
                                   std::mt19937_64& rng);

}  // namespace nlocsm::sim
