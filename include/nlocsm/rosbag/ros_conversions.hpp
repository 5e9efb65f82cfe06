#pragma once
// C++17 only: includes ROS 1's message headers, which do not compile as C++20. For the C++17
// targets with ROS 1 headers (the bag layer nlocsm_rosbag_messages, the tests' bag writer, the
// ROS node): the plain structs of bag_messages.hpp to and from ROS messages.

#include <geometry_msgs/TransformStamped.h>
#include <ros/time.h>
#include <sensor_msgs/LaserScan.h>

#include "nlocsm/rosbag/bag_messages.hpp"

namespace nlocsm::bag {

/// The stamp as a ros::Time: sec and nsec set as fields, not normalised (ros::Time(sec, nsec)
/// would carry nanoseconds past a second into the seconds) and not through a double.
inline ros::Time to_ros(const Stamp& s) {
  ros::Time t;
  t.sec = s.sec;
  t.nsec = s.nsec;
  return t;
}

/// A ros::Time's sec and nsec as they are.
inline Stamp from_ros(const ros::Time& t) {
  return {t.sec, t.nsec};
}

/// The transform as a geometry_msgs/TransformStamped: the stamp as to_ros(Stamp) sets it, the
/// frame names as given.
inline geometry_msgs::TransformStamped to_ros(const TransformMessage& t) {
  geometry_msgs::TransformStamped m;
  m.header.stamp = to_ros(t.stamp);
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

/// to_ros(TransformMessage)'s inverse: the stamp's fields, the frame names and the transform as
/// they are.
inline void from_ros(const geometry_msgs::TransformStamped& m, TransformMessage& out) {
  out.stamp = from_ros(m.header.stamp);
  out.parent = m.header.frame_id;
  out.child = m.child_frame_id;
  out.x = m.transform.translation.x;
  out.y = m.transform.translation.y;
  out.z = m.transform.translation.z;
  out.qx = m.transform.rotation.x;
  out.qy = m.transform.rotation.y;
  out.qz = m.transform.rotation.z;
  out.qw = m.transform.rotation.w;
}

/// The scan's header, geometry and ranges into `out`; the intensities and timing fields are left
/// out.
inline void from_ros(const sensor_msgs::LaserScan& m, LaserScanMessage& out) {
  out.stamp = from_ros(m.header.stamp);
  out.frame_id = m.header.frame_id;
  out.angle_min = m.angle_min;
  out.angle_max = m.angle_max;
  out.angle_increment = m.angle_increment;
  out.range_min = m.range_min;
  out.range_max = m.range_max;
  out.ranges.assign(m.ranges.begin(), m.ranges.end());
}

}  // namespace nlocsm::bag
