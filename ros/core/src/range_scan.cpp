#include "nlocsm_node/range_scan.hpp"

#include <cmath>
#include <cstdio>
#include <string>

namespace nlocsm_node {

std::optional<std::string> scan_problem(const RangeScan& s) {
  if (!(std::isfinite(s.stamp) && s.stamp > 0.0)) return "no stamp (0 or not finite)";
  if (s.frame_id.empty()) return "no frame_id";
  if (s.ranges.size() > kMaxReadings) {
    return std::to_string(s.ranges.size()) + " readings (at most " + std::to_string(kMaxReadings) +
           ")";
  }
  if (!std::isfinite(s.angle_min) || !std::isfinite(s.angle_max) ||
      !std::isfinite(s.angle_increment)) {
    return "an angle field is not finite";
  }
  if (s.angle_increment == 0.0f) return "angle_increment is 0";
  if (!std::isfinite(s.range_min) || !std::isfinite(s.range_max) || s.range_min > s.range_max) {
    return "range_min is above range_max or a range field is not finite";
  }
  // In double: the float fields' own rounding leaves the quotient a hair off an integer.
  const double expected =
      (static_cast<double>(s.angle_max) - static_cast<double>(s.angle_min)) /
          static_cast<double>(s.angle_increment) +
      1.0;
  const double given = static_cast<double>(s.ranges.size());
  if (!(std::abs(given - expected) <= kReadingsTolerance)) {
    char text[96];
    std::snprintf(text, sizeof text, "%zu readings where the angles give %.1f", s.ranges.size(),
                  expected);
    return std::string(text);
  }
  return std::nullopt;
}

}  // namespace nlocsm_node
