// Compiled as C++17: ROS 1's headers do not compile as C++20.
#include "rosbag_writer.hpp"

#include <cmath>
#include <stdexcept>

#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <sensor_msgs/LaserScan.h>
#include <std_msgs/String.h>
#include <tf2_msgs/TFMessage.h>

#include "nlocsm/rosbag/ros_conversions.hpp"

namespace nlocsm::testing {

namespace {

// The stamps by bag::to_ros: the fields as given, not normalised (the tests write corrupt stamps
// too).
struct Writer {
  rosbag::Bag& bag;
  const BagRecord& record;
  void operator()(const bag::LaserScanMessage& s) const {
    sensor_msgs::LaserScan m;
    m.header.stamp = bag::to_ros(s.stamp);
    m.header.frame_id = s.frame_id;
    m.angle_min = s.angle_min;
    m.angle_max = s.angle_max;
    m.angle_increment = s.angle_increment;
    m.range_min = s.range_min;
    m.range_max = s.range_max;
    m.ranges = s.ranges;
    bag.write(record.topic, bag::to_ros(record.time), m);
  }
  void operator()(const TfRecord& r) const {
    tf2_msgs::TFMessage m;
    for (const bag::TransformMessage& t : r.transforms) m.transforms.push_back(bag::to_ros(t));
    bag.write(record.topic, bag::to_ros(record.time), m);
  }
  void operator()(const OdometryRecord& r) const {
    nav_msgs::Odometry m;
    m.header.stamp = bag::to_ros(r.pose.stamp);
    m.header.frame_id = r.pose.parent;
    m.child_frame_id = r.pose.child;
    m.pose.pose.position.x = r.pose.x;
    m.pose.pose.position.y = r.pose.y;
    m.pose.pose.position.z = r.pose.z;
    m.pose.pose.orientation.x = r.pose.qx;
    m.pose.pose.orientation.y = r.pose.qy;
    m.pose.pose.orientation.z = r.pose.qz;
    m.pose.pose.orientation.w = r.pose.qw;
    bag.write(record.topic, bag::to_ros(record.time), m);
  }
  void operator()(const TextRecord& r) const {
    std_msgs::String m;
    m.data = r.text;
    bag.write(record.topic, bag::to_ros(record.time), m);
  }
};

}  // namespace

void write_bag(const std::string& path, const std::vector<BagRecord>& records,
               BagCompression compression, std::uint32_t chunk_bytes) {
  try {
    rosbag::Bag bag(path, rosbag::bagmode::Write);
    bag.setCompression(compression == BagCompression::kBz2   ? rosbag::compression::BZ2
                       : compression == BagCompression::kLz4 ? rosbag::compression::LZ4
                                                             : rosbag::compression::Uncompressed);
    bag.setChunkThreshold(chunk_bytes);
    for (const BagRecord& r : records) std::visit(Writer{bag, r}, r.message);
    bag.close();
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": cannot write the bag: " + e.what());
  }
}

bag::TransformMessage planar_transform(const bag::Stamp& stamp, const std::string& parent,
                                       const std::string& child, double x, double y, double yaw) {
  bag::TransformMessage t;
  t.stamp = stamp;
  t.parent = parent;
  t.child = child;
  t.x = x;
  t.y = y;
  t.qz = std::sin(yaw / 2);
  t.qw = std::cos(yaw / 2);
  return t;
}

bag::Stamp stamp_of(double seconds) {
  const double whole = std::floor(seconds);
  auto nsec = static_cast<std::uint32_t>(std::llround((seconds - whole) * 1e9));
  auto sec = static_cast<std::uint32_t>(whole);
  if (nsec >= 1000000000u) {
    nsec -= 1000000000u;
    ++sec;
  }
  return {sec, nsec};
}

}  // namespace nlocsm::testing
