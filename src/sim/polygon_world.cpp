#include "nlocsm/sim/polygon_world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace nlocsm::sim {
namespace {

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

double distance_to_segment(const Eigen::Vector2d& p, const Wall& w) {
  const Eigen::Vector2d d = w.b - w.a;
  const double len2 = d.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - w.a).dot(d) / len2, 0.0, 1.0) : 0.0;
  return (p - (w.a + t * d)).norm();
}

}  // namespace

void PolygonWorld::add_rectangle(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
  add_wall({lo.x(), lo.y()}, {hi.x(), lo.y()});
  add_wall({hi.x(), lo.y()}, {hi.x(), hi.y()});
  add_wall({hi.x(), hi.y()}, {lo.x(), hi.y()});
  add_wall({lo.x(), hi.y()}, {lo.x(), lo.y()});
}

void PolygonWorld::add_box(const Eigen::Vector2d& center, const Eigen::Vector2d& size,
                           double angle) {
  const Pose2D frame{center.x(), center.y(), angle};
  const Eigen::Vector2d h = 0.5 * size;
  const Eigen::Vector2d c[4] = {frame.transform({-h.x(), -h.y()}), frame.transform({h.x(), -h.y()}),
                                frame.transform({h.x(), h.y()}), frame.transform({-h.x(), h.y()})};
  for (int k = 0; k < 4; ++k) add_wall(c[k], c[(k + 1) % 4]);
}

std::optional<double> PolygonWorld::cast_ray(const Eigen::Vector2d& origin, double angle,
                                             double max_range) const {
  const Eigen::Vector2d dir(std::cos(angle), std::sin(angle));
  double best = std::numeric_limits<double>::infinity();
  for (const Wall& w : walls_) {
    const Eigen::Vector2d e = w.b - w.a;
    const double denom = cross(dir, e);
    if (std::abs(denom) < 1e-12) continue;  // parallel
    const Eigen::Vector2d q = w.a - origin;
    const double t = cross(q, e) / denom;    // along the ray
    const double u = cross(q, dir) / denom;  // along the wall
    if (t > 1e-9 && u >= 0.0 && u <= 1.0) best = std::min(best, t);
  }
  if (best <= max_range) return best;
  return std::nullopt;
}

std::vector<std::optional<double>> PolygonWorld::simulate_ranges(const Pose2D& pose,
                                                                 const LaserModel& laser,
                                                                 std::mt19937_64* rng) const {
  std::normal_distribution<double> noise(0.0, laser.noise_sigma);
  std::vector<std::optional<double>> ranges(static_cast<std::size_t>(laser.beams));
  for (int k = 0; k < laser.beams; ++k) {
    const double a = laser.angle_min + k * laser.angle_increment;
    auto r = cast_ray({pose.x, pose.y}, pose.theta + a, laser.range_max);
    if (r && rng != nullptr && laser.noise_sigma > 0.0) *r += noise(*rng);
    if (r && (*r < laser.range_min || *r > laser.range_max)) r.reset();
    ranges[static_cast<std::size_t>(k)] = r;
  }
  return ranges;
}

PointScan PolygonWorld::simulate_scan(const Pose2D& pose, const LaserModel& laser,
                                      std::mt19937_64* rng) const {
  const auto ranges = simulate_ranges(pose, laser, rng);
  return points_from_ranges(
      {laser.angle_min, laser.angle_increment, laser.range_min, laser.range_max}, ranges);
}

ProbabilityGrid PolygonWorld::rasterize(double resolution, const Eigen::Vector2d& origin, int width,
                                        int height, double wall_p, double free_p) const {
  ProbabilityGrid grid(resolution, origin, width, height, free_p);
  const double half = 0.5 * resolution + 1e-9;
  for (const Wall& w : walls_) {
    // Only cells near the wall's bounding box can be within half a cell of it.
    const Eigen::Vector2d lo = w.a.cwiseMin(w.b).array() - resolution;
    const Eigen::Vector2d hi = w.a.cwiseMax(w.b).array() + resolution;
    const int i0 = std::max(0, static_cast<int>(std::floor((lo.x() - origin.x()) / resolution)));
    const int j0 = std::max(0, static_cast<int>(std::floor((lo.y() - origin.y()) / resolution)));
    const int i1 =
        std::min(width - 1, static_cast<int>(std::floor((hi.x() - origin.x()) / resolution)));
    const int j1 =
        std::min(height - 1, static_cast<int>(std::floor((hi.y() - origin.y()) / resolution)));
    for (int j = j0; j <= j1; ++j) {
      for (int i = i0; i <= i1; ++i) {
        const CellIndex c{i, j};
        if (distance_to_segment(grid.cell_center(c), w) <= half) grid.set_probability(c, wall_p);
      }
    }
  }
  return grid;
}

}  // namespace nlocsm::sim
