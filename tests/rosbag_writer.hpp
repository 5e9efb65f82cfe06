#pragma once
// ROS 1 bags written by the tests themselves with rosbag_storage (uncompressed, bz2 or lz4
// chunks). Plain C++17 like bag_messages.hpp: the writer is compiled as C++17 (ROS headers),
// the tests that use it as C++20.

#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "nlocsm/rosbag/bag_messages.hpp"

namespace nlocsm::testing {

enum class BagCompression { kNone, kBz2, kLz4 };

/// A tf2_msgs/TFMessage.
struct TfRecord {
  std::vector<bag::TransformMessage> transforms;
};
/// A nav_msgs/Odometry: pose.pose from the transform (parent frame_id, child child_frame_id).
struct OdometryRecord {
  bag::TransformMessage pose;
};
/// A message that is none of the above (std_msgs/String), for the topic rules.
struct TextRecord {
  std::string text;
};

struct BagRecord {
  std::string topic;
  bag::Stamp time;  ///< the record time: what orders the bag
  std::variant<bag::LaserScanMessage, TfRecord, OdometryRecord, TextRecord> message;
};

/// Writes the records in their order; small chunks (`chunk_bytes`) so that a bag of a few
/// hundred scans has many. Throws std::runtime_error when it cannot.
void write_bag(const std::string& path, const std::vector<BagRecord>& records,
               BagCompression compression, std::uint32_t chunk_bytes = 16 * 1024);

/// A quaternion about z: qz = sin(yaw / 2), qw = cos(yaw / 2).
bag::TransformMessage planar_transform(const bag::Stamp& stamp, const std::string& parent,
                                       const std::string& child, double x, double y, double yaw);

/// Seconds as a stamp (to the nanosecond).
bag::Stamp stamp_of(double seconds);

}  // namespace nlocsm::testing
