#pragma once
// A laser scan as sensor_msgs/LaserScan carries it (both ROS 1's and ROS 2's), without the
// middleware: the bag reader's plain struct (nlocsm::bag::LaserScanMessage, plain C++17), so that
// the node and nlocsm slam BAG read a scan with the same rules.

#include <cstddef>
#include <optional>
#include <string>

#include "nlocsm/rosbag/bag_messages.hpp"

namespace nlocsm_node {

/// The header's stamp (sec, nsec as they came), frame, geometry and ranges; NaN, inf and readings
/// outside [range_min, range_max] are no return.
using RangeScan = nlocsm::bag::LaserScanMessage;
/// At most this many readings (a guard against a corrupt length, not a sensor's limit).
constexpr std::size_t kMaxReadings = 100000;
/// Why the scan cannot be used, or nothing when it can: no stamp (0: tf would read it as "the
/// latest"), no frame, more than kMaxReadings readings, an angle or range field not finite,
/// angle_increment 0, range_min above range_max, or a reading count off (angle_max - angle_min)
/// / angle_increment + 1 by more than kReadingsTolerance (a negative increment is good when
/// angle_max < angle_min). The geometry and count rules are nlocsm slam BAG's own
/// (nlocsm::bag::check_laser_scan, laser_scan_rules.hpp), not a copy of them.
std::optional<std::string> scan_problem(const RangeScan& scan);

}  // namespace nlocsm_node
