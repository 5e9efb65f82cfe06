#pragma once
// How to read a ROS 1 bag as SLAM or localisation input: which topic, which odometry, which
// frames, and the laser's mount when the bag does not give it.

#include <optional>
#include <string>

#include "nlocsm/pose2d.hpp"

namespace nlocsm::bag {

struct BagInputOptions {
  /// sensor_msgs/LaserScan topic; empty: the bag's only LaserScan topic, or /scan.
  std::string scan_topic;
  bool use_odometry = true;
  /// nav_msgs/Odometry topic to take the odometry from; empty: /tf (odom_frame -> base_frame).
  std::string odometry_topic;
  std::string odom_frame = "odom";
  std::string base_frame = "base_link";
  /// The laser's pose in the base frame; without it, from /tf_static or /tf (base frame to the
  /// scan's frame_id).
  std::optional<Pose2D> laser_pose;

  /// Whether the odometry comes from odometry_topic (not /tf).
  bool uses_odometry_topic() const { return use_odometry && !odometry_topic.empty(); }
};

}  // namespace nlocsm::bag
