#pragma once
// The ROS 1 messages nlocsm reads from a bag, as plain structs: what the C++17 bag layer (the
// only code that sees ROS types: ROS 1's message headers do not compile as C++20) hands to the
// nlocsm side. Plain C++17, no ROS and no nlocsm types, so that both sides include it.

#include <cstdint>
#include <string>
#include <vector>

namespace nlocsm::bag {

/// A ROS time as a message header holds it.
struct Stamp {
  std::uint32_t sec = 0;
  std::uint32_t nsec = 0;
  /// As ros::Time::toSec() computes it (the ROS node's stamps are the same doubles).
  double seconds() const { return static_cast<double>(sec) + 1e-9 * static_cast<double>(nsec); }
  friend bool operator==(const Stamp& a, const Stamp& b) {
    return a.sec == b.sec && a.nsec == b.nsec;
  }
  friend bool operator<(const Stamp& a, const Stamp& b) {
    return a.sec < b.sec || (a.sec == b.sec && a.nsec < b.nsec);
  }
};

/// A pose in the plane: metres, metres, radians.
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;
};

/// sensor_msgs/LaserScan without its intensities and timing fields.
struct LaserScanMessage {
  Stamp stamp;  ///< header.stamp
  std::string frame_id;
  float angle_min = 0.0f;
  float angle_max = 0.0f;
  float angle_increment = 0.0f;
  float range_min = 0.0f;
  float range_max = 0.0f;
  std::vector<float> ranges;
};

/// geometry_msgs/TransformStamped (of /tf, /tf_static), or a nav_msgs/Odometry's pose: the
/// child frame's pose in the parent frame.
struct TransformMessage {
  Stamp stamp;
  std::string parent;  ///< header.frame_id
  std::string child;   ///< child_frame_id
  double x = 0.0, y = 0.0, z = 0.0;
  double qx = 0.0, qy = 0.0, qz = 0.0, qw = 1.0;
};

}  // namespace nlocsm::bag
