#include "nlocsm_node/range_scan.hpp"

#include <cmath>
#include <cstdio>
#include <string>

#include "conversions.hpp"
#include "nlocsm/rosbag/laser_scan_rules.hpp"

namespace nlocsm_node {

std::optional<std::string> scan_problem(const RangeScan& s) {
  if (!(std::isfinite(s.stamp) && s.stamp > 0.0)) return "no stamp (0 or not finite)";
  if (s.frame_id.empty()) return "no frame_id";
  if (s.ranges.size() > kMaxReadings) {
    return std::to_string(s.ranges.size()) + " readings (at most " + std::to_string(kMaxReadings) +
           ")";
  }
  // The bag's rules decide, so that the node and nlocsm slam BAG refuse the same scans.
  switch (nlocsm::bag::check_laser_scan(to_laser_scan_message(s))) {
    case nlocsm::bag::ScanFault::kNone:
      break;
    case nlocsm::bag::ScanFault::kBadGeometry:  // which field, for the log
      for (const float v : {s.angle_min, s.angle_max, s.angle_increment, s.range_min, s.range_max}) {
        if (!std::isfinite(v)) return "an angle or range field is not finite";
      }
      if (s.angle_increment == 0.0f) return "angle_increment is 0";
      return "range_min is above range_max";
    case nlocsm::bag::ScanFault::kWrongLength: {
      char text[96];
      std::snprintf(text, sizeof text, "%zu readings where the angles give %.1f",
                    s.ranges.size(),
                    nlocsm::bag::expected_readings(to_laser_scan_message(s)));
      return std::string(text);
    }
  }
  return std::nullopt;
}

}  // namespace nlocsm_node
