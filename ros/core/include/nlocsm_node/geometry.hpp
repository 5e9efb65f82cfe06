#pragma once
// The node core's plain value types: poses, covariances, the back end's lag. C++17 with no
// nlocsm or ROS header, so that a ROS 1 (roscpp) or ROS 2 (rclcpp) layer compiles against it.

#include <array>
#include <cstddef>

namespace nlocsm_node {

/// A 2D pose: metres, radians (yaw about z).
struct Pose {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;
};

/// Row-major 3x3 covariance of (x m, y m, yaw rad).
using Covariance = std::array<double, 9>;

struct StampedPose {
  double stamp = 0.0;  ///< seconds
  Pose pose;
};

/// How far the SLAM back end's worker is behind the scans.
struct BackEndLag {
  std::size_t nodes_waiting = 0;  ///< queued, not yet processed
  double seconds_behind = 0.0;    ///< how long the oldest of them has waited (wall clock)
};

}  // namespace nlocsm_node
