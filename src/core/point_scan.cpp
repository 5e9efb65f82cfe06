#include "nlocsm/point_scan.hpp"

#include <cmath>

namespace nlocsm {

namespace {

double reading(const std::optional<double>& r) { return r ? *r : NAN; }
double reading(double r) { return r; }
double reading(float r) { return static_cast<double>(r); }

template <typename Range>
PointScan points_of(const LaserScanGeometry& g, std::span<const Range> ranges) {
  PointScan out;
  if (!std::isfinite(g.angle_min) || !std::isfinite(g.angle_increment) ||
      !std::isfinite(g.range_min) || !std::isfinite(g.range_max)) {
    return out;
  }
  out.reserve(ranges.size());
  for (std::size_t i = 0; i < ranges.size(); ++i) {
    const double r = reading(ranges[i]);
    if (!std::isfinite(r) || r < g.range_min || r > g.range_max || r <= 0.0) continue;
    const double a = g.angle_min + static_cast<double>(i) * g.angle_increment;
    if (!std::isfinite(a)) continue;  // finite geometry, but the angle overflowed
    out.emplace_back(r * std::cos(a), r * std::sin(a));
  }
  return out;
}

}  // namespace

PointScan points_from_ranges(const LaserScanGeometry& g,
                             std::span<const std::optional<double>> ranges) {
  return points_of(g, ranges);
}

PointScan points_from_ranges(const LaserScanGeometry& g, std::span<const double> ranges) {
  return points_of(g, ranges);
}

PointScan points_from_ranges(const LaserScanGeometry& g, std::span<const float> ranges) {
  return points_of(g, ranges);
}

void prepare_scan(const PointScan& raw, double max_range_m, std::size_t max_points,
                  ScanPreparation& out) {
  out.points.clear();
  out.dropped_non_finite = out.dropped_far = 0;
  for (const auto& p : raw) {
    if (!std::isfinite(p.x()) || !std::isfinite(p.y())) {
      ++out.dropped_non_finite;
    } else if (!(p.norm() <= max_range_m)) {
      ++out.dropped_far;
    } else {
      out.points.push_back(p);
    }
  }
  const std::size_t n = out.points.size();
  if (max_points == 0 || n <= max_points) return;
  // Uniform index subsampling: index k*n/m for k = 0..m-1 keeps the angular spread of the scan.
  // k*n/m >= k, so compacting in place reads only entries not yet overwritten.
  for (std::size_t k = 0; k < max_points; ++k) out.points[k] = out.points[k * n / max_points];
  out.points.resize(max_points);
}

ScanPreparation prepare_scan(const PointScan& raw, double max_range_m, std::size_t max_points) {
  ScanPreparation prep;
  prepare_scan(raw, max_range_m, max_points, prep);
  return prep;
}

}  // namespace nlocsm
