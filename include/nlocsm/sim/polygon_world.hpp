#pragma once
// A world of straight walls for synthetic tests, demos and benchmarks: exact ray casting for
// scans and rasterisation into a probability grid.

#include <cstdint>
#include <optional>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "nlocsm/point_scan.hpp"
#include "nlocsm/pose2d.hpp"
#include "nlocsm/probability_grid.hpp"

namespace nlocsm::sim {

struct Wall {
  Eigen::Vector2d a;
  Eigen::Vector2d b;
};

/// A 2D laser: `beams` readings from angle_min in angle_increment steps, Gaussian range noise.
struct LaserModel {
  int beams = 90;
  double angle_min = -3.141592653589793;
  double angle_increment = 2.0 * 3.141592653589793 / 90.0;
  double range_min = 0.05;
  double range_max = 10.0;
  double noise_sigma = 0.0005;
};

class PolygonWorld {
 public:
  void add_wall(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { walls_.push_back({a, b}); }
  /// Axis-aligned rectangle outline.
  void add_rectangle(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi);
  /// Rectangle of `size` centred at `center`, rotated by `angle`.
  void add_box(const Eigen::Vector2d& center, const Eigen::Vector2d& size, double angle);
  const std::vector<Wall>& walls() const { return walls_; }

  /// Distance along the ray to the first wall, nullopt when none within max_range.
  std::optional<double> cast_ray(const Eigen::Vector2d& origin, double angle,
                                 double max_range) const;
  /// Ranges of a scan at `pose` (nullopt = no return); noise from `rng` (nullptr: noise-free).
  std::vector<std::optional<double>> simulate_ranges(const Pose2D& pose, const LaserModel& laser,
                                                     std::mt19937_64* rng) const;
  /// Sensor-frame points of a scan at `pose`.
  PointScan simulate_scan(const Pose2D& pose, const LaserModel& laser, std::mt19937_64* rng) const;
  /// Cells whose centre lies within resolution/2 of a wall get `wall_p`, all others `free_p`.
  ProbabilityGrid rasterize(double resolution, const Eigen::Vector2d& origin, int width, int height,
                            double wall_p = 0.9, double free_p = 0.1) const;

 private:
  std::vector<Wall> walls_;
};

}  // namespace nlocsm::sim
