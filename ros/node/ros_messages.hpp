#pragma once
// ROS 1 messages to and from the node core's plain types (C++17: ROS 1's headers are not C++20).

#include <string>

#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/OccupancyGrid.h>
#include <sensor_msgs/LaserScan.h>

#include "nlocsm_node/geometry.hpp"
#include "nlocsm_node/occupancy_grid.hpp"
#include "nlocsm_node/range_scan.hpp"

namespace nlocsm_ros1 {

/// The scan as the bag reader reads one (nlocsm::bag::from_ros), its frame as tf2 names it.
void to_range_scan(const sensor_msgs::LaserScan& msg, nlocsm_node::RangeScan& out);

/// x, y and the yaw of a transform (tf2::getYaw: the part of the rotation about z).
nlocsm_node::Pose to_pose(const geometry_msgs::Transform& t);
nlocsm_node::Pose to_pose(const geometry_msgs::Pose& p);
geometry_msgs::Transform to_transform(const nlocsm_node::Pose& p);
geometry_msgs::Pose to_pose_msg(const nlocsm_node::Pose& p);

/// The 3x3 (x, y, yaw) into PoseWithCovariance's 6x6 (x, y, z, roll, pitch, yaw); z, roll and
/// pitch 0, as AMCL leaves them.
boost::array<double, 36> to_covariance6(const nlocsm_node::Covariance& c);

/// The grid (its cells moved) and its metadata; `stamp` and `frame` into both.
void to_occupancy_msg(nlocsm_node::OccupancyGrid grid, const ros::Time& stamp,
                      const std::string& frame, nav_msgs::OccupancyGrid& out);

}  // namespace nlocsm_ros1
