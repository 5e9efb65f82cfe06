#include "nlocsm_node/range_scan.hpp"

#include <string>

#include "nlocsm/rosbag/laser_scan_rules.hpp"

namespace nlocsm_node {

std::optional<std::string> scan_problem(const RangeScan& s) {
  if (s.stamp == nlocsm::bag::Stamp{}) return "no stamp (0)";
  if (s.frame_id.empty()) return "no frame_id";
  if (s.ranges.size() > kMaxReadings) {
    return std::to_string(s.ranges.size()) + " readings (at most " + std::to_string(kMaxReadings) +
           ")";
  }
  // The bag reader's rules and words: the node and nlocsm slam BAG refuse the same scans.
  if (const auto fault = nlocsm::bag::check_laser_scan(s); fault != nlocsm::bag::ScanFault::kNone) {
    return nlocsm::bag::describe_fault(s, fault);
  }
  return std::nullopt;
}

}  // namespace nlocsm_node
