#pragma once
// Which sensor_msgs/LaserScan messages are bad, and which readings of a good one are points.
//
// A scan is bad (skipped and counted) when its geometry is not finite, its angle_increment is 0
// or range_min > range_max, or when its number of readings is off the count its angles give,
// (angle_max - angle_min) / angle_increment + 1, by more than kReadingsTolerance. Drivers round
// that count differently (angle_max at the last reading, or one increment past it) and the
// fields are float32, so one reading either way is accepted. A negative increment (a laser that
// sweeps clockwise) is a good scan when angle_max < angle_min.
//
// In a good scan a reading is a point when it is finite and within [max(range_min,
// config min), min(range_max, config max)]: NaN, inf, readings below range_min and above
// range_max are no return, as sensor_msgs/LaserScan defines them. Reading i is at angle_min +
// i * angle_increment whatever angle_max says.

#include <cstddef>
#include <string>
#include <vector>

#include "nlocsm/point_scan.hpp"
#include "nlocsm/rosbag/bag_messages.hpp"
#include "nlocsm/slam/slam_config.hpp"

namespace nlocsm::bag {

inline constexpr double kReadingsTolerance = 1.01;  ///< readings (one, plus float rounding)

enum class ScanFault { kNone, kBadGeometry, kWrongLength };
/// "none", "bad_geometry", "wrong_length".
const char* to_string(ScanFault f);

/// (angle_max - angle_min) / angle_increment + 1, in double.
double expected_readings(const LaserScanMessage& scan);
ScanFault check_laser_scan(const LaserScanMessage& scan);
/// For a log line, what check_laser_scan() found wrong (`fault`, its answer for `scan`): "170
/// readings where angle_min A, angle_max B and angle_increment C give 180", or which field
/// ("angle_increment is 0", "an angle or range field is not finite", "range_min is above
/// range_max") and the geometry; "" for kNone. nlocsm slam BAG and the ROS node say the same of
/// a scan.
std::string describe_fault(const LaserScanMessage& scan, ScanFault fault);

/// `v` as the log lines print a number: printf's %.9g (a float's digits).
std::string number(double v);

/// The readings of a good scan as sensor-frame points (the rules above).
PointScan laser_scan_points(const LaserScanMessage& scan, const slam::RangeConfig& range);

}  // namespace nlocsm::bag
