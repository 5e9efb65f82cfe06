#include "nlocsm/localization/see_through.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace nlocsm::localization {
namespace {

// Narrows [t_in, t_out] to where start + dir * t lies in [0, extent) on one axis.
void clip_to_extent(double start, double dir, int extent, double& t_in, double& t_out) {
  if (dir == 0.0) {
    if (!(start >= 0.0 && start < extent)) t_out = -1.0;
    return;
  }
  double a = (0.0 - start) / dir, b = (extent - start) / dir;
  if (a > b) std::swap(a, b);
  t_in = std::max(t_in, a);
  t_out = std::min(t_out, b);
}

}  // namespace

SeeThroughCount count_see_through(const ProbabilityGrid& map, const Pose2D& sensor,
                                  const PointScan& points, std::uint8_t wall_cell,
                                  double margin_m) {
  SeeThroughCount count;
  if (map.empty() || !sensor.is_finite()) return count;
  const double inv = 1.0 / map.resolution();
  const double c = std::cos(sensor.theta), s = std::sin(sensor.theta);
  // The sensor in cell units, from the map's origin.
  const double su = (sensor.x - map.origin().x()) * inv, sv = (sensor.y - map.origin().y()) * inv;
  const int w = map.width(), h = map.height();
  const std::span<const std::uint8_t> cells = map.raw_cells();
  for (const Eigen::Vector2d& p : points) {
    if (!p.allFinite()) continue;
    const double range = p.norm();
    if (range < 2.0 * margin_m) continue;
    ++count.beams;
    const double du = (c * p.x() - s * p.y()) / range, dv = (s * p.x() + c * p.y()) / range;
    const double walk = (range - margin_m) * inv;  // cells
    // Only the part of the walk over the map: a pose far off it costs no steps.
    double t_in = 0.0, t_out = walk;
    clip_to_extent(su, du, w, t_in, t_out);
    clip_to_extent(sv, dv, h, t_in, t_out);
    if (t_in > t_out) continue;
    const int first = std::max(1, static_cast<int>(std::floor(t_in * 2.0)));
    const int steps = static_cast<int>(t_out * 2.0);
    for (int k = first; k <= steps; ++k) {
      const double t = 0.5 * k;
      const double u = su + du * t, v = sv + dv * t;
      if (!(u >= 0.0 && v >= 0.0 && u < w && v < h)) continue;
      const std::size_t at = static_cast<std::size_t>(static_cast<int>(v)) * w +
                             static_cast<std::size_t>(static_cast<int>(u));
      if (cells[at] >= wall_cell) {
        ++count.through;
        break;
      }
    }
  }
  return count;
}

}  // namespace nlocsm::localization
