#include "nlocsm/point_scan.hpp"

#include <cmath>

namespace nlocsm {

PointScan points_from_ranges(const LaserScanGeometry& g,
                             std::span<const std::optional<double>> ranges) {
  PointScan out;
  if (!std::isfinite(g.angle_min) || !std::isfinite(g.angle_increment) ||
      !std::isfinite(g.range_min) || !std::isfinite(g.range_max)) {
    return out;
  }
  out.reserve(ranges.size());
  for (std::size_t i = 0; i < ranges.size(); ++i) {
    if (!ranges[i]) continue;
    const double r = *ranges[i];
    if (!std::isfinite(r) || r < g.range_min || r > g.range_max || r <= 0.0) continue;
    const double a = g.angle_min + static_cast<double>(i) * g.angle_increment;
    out.emplace_back(r * std::cos(a), r * std::sin(a));
  }
  return out;
}

ScanPreparation prepare_scan(const PointScan& raw, double max_range_m, std::size_t max_points) {
  ScanPreparation prep;
  PointScan valid;
  valid.reserve(raw.size());
  for (const auto& p : raw) {
    if (!std::isfinite(p.x()) || !std::isfinite(p.y())) {
      ++prep.dropped_non_finite;
    } else if (!(p.norm() <= max_range_m)) {
      ++prep.dropped_far;
    } else {
      valid.push_back(p);
    }
  }
  if (max_points == 0 || valid.size() <= max_points) {
    prep.points = std::move(valid);
    return prep;
  }
  // Uniform index subsampling: index k*n/m for k = 0..m-1 keeps the angular spread of the scan.
  prep.points.reserve(max_points);
  const std::size_t n = valid.size();
  for (std::size_t k = 0; k < max_points; ++k) prep.points.push_back(valid[k * n / max_points]);
  return prep;
}

}  // namespace nlocsm
