#include "ros_messages.hpp"

#include <utility>

#include <tf2/LinearMath/Quaternion.h>
#include <tf2/utils.h>

#include "nlocsm/rosbag/ros_conversions.hpp"
#include "nlocsm/rosbag/transform_buffer.hpp"

namespace nlocsm_ros1 {

void to_range_scan(const sensor_msgs::LaserScan& msg, nlocsm_node::RangeScan& out) {
  nlocsm::bag::from_ros(msg, out);
  // tf2 refuses frame names with a leading '/' (old bags write "/base_laser"), as the reader does.
  out.frame_id = nlocsm::bag::tf2_frame_name(out.frame_id);
}

nlocsm_node::Pose to_pose(const geometry_msgs::Transform& t) {
  const tf2::Quaternion q(t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w);
  return {t.translation.x, t.translation.y, tf2::getYaw(q)};
}

nlocsm_node::Pose to_pose(const geometry_msgs::Pose& p) {
  const tf2::Quaternion q(p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w);
  return {p.position.x, p.position.y, tf2::getYaw(q)};
}

geometry_msgs::Transform to_transform(const nlocsm_node::Pose& p) {
  tf2::Quaternion q;
  q.setRPY(0.0, 0.0, p.yaw);
  geometry_msgs::Transform t;
  t.translation.x = p.x;
  t.translation.y = p.y;
  t.translation.z = 0.0;
  t.rotation.x = q.x();
  t.rotation.y = q.y();
  t.rotation.z = q.z();
  t.rotation.w = q.w();
  return t;
}

geometry_msgs::Pose to_pose_msg(const nlocsm_node::Pose& p) {
  const geometry_msgs::Transform t = to_transform(p);
  geometry_msgs::Pose out;
  out.position.x = p.x;
  out.position.y = p.y;
  out.position.z = 0.0;
  out.orientation = t.rotation;
  return out;
}

boost::array<double, 36> to_covariance6(const nlocsm_node::Covariance& c) {
  boost::array<double, 36> out{};
  const int index[3] = {0, 1, 5};  // x, y, yaw among x, y, z, roll, pitch, yaw
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) out[6 * index[r] + index[k]] = c[3 * r + k];
  }
  return out;
}

void to_occupancy_msg(nlocsm_node::OccupancyGrid grid, const ros::Time& stamp,
                      const std::string& frame, nav_msgs::OccupancyGrid& out) {
  out.header.stamp = stamp;
  out.header.frame_id = frame;
  out.info.map_load_time = stamp;
  out.info.resolution = static_cast<float>(grid.resolution);
  out.info.width = static_cast<std::uint32_t>(grid.width);
  out.info.height = static_cast<std::uint32_t>(grid.height);
  out.info.origin = to_pose_msg({grid.origin_x, grid.origin_y, 0.0});
  out.data = std::move(grid.cells);
}

}  // namespace nlocsm_ros1
