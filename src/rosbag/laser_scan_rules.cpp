#include "nlocsm/rosbag/laser_scan_rules.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <span>

namespace nlocsm::bag {

const char* to_string(ScanFault f) {
  switch (f) {
    case ScanFault::kNone:
      return "none";
    case ScanFault::kBadGeometry:
      return "bad_geometry";
    case ScanFault::kWrongLength:
      return "wrong_length";
  }
  return "unknown";
}

double expected_readings(const LaserScanMessage& s) {
  return (static_cast<double>(s.angle_max) - static_cast<double>(s.angle_min)) /
             static_cast<double>(s.angle_increment) +
         1.0;
}

ScanFault check_laser_scan(const LaserScanMessage& s) {
  for (const float v : {s.angle_min, s.angle_max, s.angle_increment, s.range_min, s.range_max}) {
    if (!std::isfinite(v)) return ScanFault::kBadGeometry;
  }
  if (s.angle_increment == 0.0f || s.range_min > s.range_max) return ScanFault::kBadGeometry;
  const double expected = expected_readings(s);
  if (!(std::abs(static_cast<double>(s.ranges.size()) - expected) <= kReadingsTolerance)) {
    return ScanFault::kWrongLength;
  }
  return ScanFault::kNone;
}

std::string describe_fault(const LaserScanMessage& s, ScanFault fault) {
  switch (fault) {
    case ScanFault::kNone:
      return {};
    case ScanFault::kWrongLength:
      return std::to_string(s.ranges.size()) + " readings where angle_min " + number(s.angle_min) +
             ", angle_max " + number(s.angle_max) + " and angle_increment " +
             number(s.angle_increment) + " give " + number(expected_readings(s));
    case ScanFault::kBadGeometry:
      break;
  }
  bool finite = true;
  for (const float v : {s.angle_min, s.angle_max, s.angle_increment, s.range_min, s.range_max}) {
    finite = finite && std::isfinite(v);
  }
  const char* which = !finite                     ? "an angle or range field is not finite"
                      : s.angle_increment == 0.0f ? "angle_increment is 0"
                                                  : "range_min is above range_max";
  return std::string(which) + ": angle_min " + number(s.angle_min) + ", angle_max " +
         number(s.angle_max) + ", angle_increment " + number(s.angle_increment) + ", range_min " +
         number(s.range_min) + ", range_max " + number(s.range_max);
}

std::string number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

PointScan laser_scan_points(const LaserScanMessage& s, const slam::RangeConfig& range) {
  LaserScanGeometry g;
  g.angle_min = s.angle_min;
  g.angle_increment = s.angle_increment;
  g.range_min = std::max(static_cast<double>(s.range_min), range.min_range_m);
  g.range_max = std::min(static_cast<double>(s.range_max), range.max_range_m);
  return points_from_ranges(g, std::span<const float>(s.ranges));
}

}  // namespace nlocsm::bag
