#pragma once
// C++17 only: includes ROS 1's message headers, which do not compile as C++20. For the C++17
// targets that link nlocsm_ros1_bag (the bag layer nlocsm_rosbag_messages, the tests' bag
// writer, the ROS node): the plain structs of bag_messages.hpp to and from ROS messages.

#include <geometry_msgs/TransformStamped.h>
#include <sensor_msgs/LaserScan.h>

#include "nlocsm/rosbag/bag_messages.hpp"

namespace nlocsm::bag {

/// The transform as a geometry_msgs/TransformStamped: the stamp's sec and nsec set as fields,
/// not normalised (ros::Time(sec, nsec) would carry nanoseconds past a second into the seconds),
/// the frame names as given.
inline geometry_msgs::TransformStamped to_ros(const TransformMessage& t) {
  geometry_msgs::TransformStamped m;
  m.header.stamp.sec = t.stamp.sec;
  m.header.stamp.nsec = t.stamp.nsec;
  m.header.frame_id = t.parent;
  m.child_frame_id = t.child;
  m.transform.translation.x = t.x;
  m.transform.translation.y = t.y;
  m.transform.translation.z = t.z;
  m.transform.rotation.x = t.qx;
  m.transform.rotation.y = t.qy;
  m.transform.rotation.z = t.qz;
  m.transform.rotation.w = t.qw;
  return m;
}

/// The scan's header, geometry and ranges into `out` (its buffers reused); the intensities and
/// timing fields are left out.
inline void from_ros(const sensor_msgs::LaserScan& m, LaserScanMessage& out) {
  out.stamp = {m.header.stamp.sec, m.header.stamp.nsec};
  out.frame_id = m.header.frame_id;
  out.angle_min = m.angle_min;
  out.angle_max = m.angle_max;
  out.angle_increment = m.angle_increment;
  out.range_min = m.range_min;
  out.range_max = m.range_max;
  out.ranges.assign(m.ranges.begin(), m.ranges.end());
}

}  // namespace nlocsm::bag
