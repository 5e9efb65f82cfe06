#pragma once
// Between the node core's plain types and nlocsm's (C++20: only the core's sources include it).

#include <optional>

#include <Eigen/Core>

#include "nlocsm/pose2d.hpp"
#include "nlocsm/probability_grid.hpp"
#include "nlocsm/slam/slam.hpp"
#include "nlocsm_node/geometry.hpp"
#include "nlocsm_node/occupancy_grid.hpp"
#include "nlocsm_node/range_scan.hpp"

namespace nlocsm_node {

inline nlocsm::Pose2D to_pose2d(const Pose& p) {
  return {p.x, p.y, p.yaw};
}
inline Pose to_pose(const nlocsm::Pose2D& p) {
  return {p.x, p.y, p.theta};
}

inline Covariance to_covariance(const Eigen::Matrix3d& m) {
  Covariance c{};
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) c[static_cast<std::size_t>(3 * r + k)] = m(r, k);
  return c;
}

/// The readings as points in the laser frame: finite and within [max(range_min, range.min),
/// min(range_max, range.max)], by nlocsm slam BAG's own function (bag::laser_scan_points), so that
/// the node and the CLI give the SLAM the same points.
nlocsm::slam::SlamScan to_slam_scan(const RangeScan& scan, const nlocsm::slam::RangeConfig& range,
                                    const std::optional<Pose>& odometry);

/// -1 for the unobserved cells (exactly 0.5), round(100 p) for the others.
OccupancyGrid to_occupancy_grid(const nlocsm::ProbabilityGrid& grid);

}  // namespace nlocsm_node
