#pragma once
// A 2D scan as points in the sensor frame, built from ROS-LaserScan-style ranges or given points.

#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include <Eigen/Core>

namespace nlocsm {

using PointScan = std::vector<Eigen::Vector2d>;

/// The geometry of a sensor_msgs/LaserScan-style range array.
struct LaserScanGeometry {
  double angle_min = 0.0;        ///< angle of ranges[0] in the sensor frame (rad)
  double angle_increment = 0.0;  ///< angle between consecutive readings (rad)
  double range_min = 0.0;        ///< readings below this are "no return"
  double range_max = 0.0;        ///< readings above this are "no return"
};

/// Converts ranges to sensor-frame points. A missing (nullopt), NaN, infinite or out-of-interval
/// reading is skipped, and so is one whose angle angle_min + i * angle_increment overflows.
/// Non-finite geometry yields an empty scan.
PointScan points_from_ranges(const LaserScanGeometry& geometry,
                             std::span<const std::optional<double>> ranges);
/// The same with NaN (or inf) as the missing reading, as sensor_msgs/LaserScan has it.
PointScan points_from_ranges(const LaserScanGeometry& geometry, std::span<const double> ranges);
/// The same on float32 readings (sensor_msgs/LaserScan's), each widened to double exactly.
PointScan points_from_ranges(const LaserScanGeometry& geometry, std::span<const float> ranges);

/// What `prepare_scan` kept and dropped.
struct ScanPreparation {
  PointScan points;
  std::size_t dropped_non_finite = 0;
  std::size_t dropped_far = 0;
};

/// Drops non-finite points and points farther than `max_range_m` from the sensor, then keeps at
/// most `max_points` by uniform index subsampling (0 keeps all).
ScanPreparation prepare_scan(const PointScan& raw, double max_range_m, std::size_t max_points);
/// The same into `out`, reusing its storage (no allocation once it has grown).
void prepare_scan(const PointScan& raw, double max_range_m, std::size_t max_points,
                  ScanPreparation& out);

}  // namespace nlocsm
