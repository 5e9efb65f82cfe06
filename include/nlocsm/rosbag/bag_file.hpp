#pragma once
// A ROS 1 bag opened with Debian's rosbag_storage (uncompressed, bz2 and lz4 chunks): its topics
// and the messages of chosen topics, in the bag's order (rosbag's: by the time each message was
// recorded). Plain C++17 with the ROS objects behind a pointer (see bag_messages.hpp).

#include <cstddef>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "nlocsm/rosbag/bag_messages.hpp"

namespace nlocsm::bag {

struct TopicInfo {
  std::string name;
  std::string type;  ///< of its first connection, e.g. "sensor_msgs/LaserScan"
  std::size_t messages = 0;
};

/// What a topic's messages are read as.
enum class MessageKind { kLaserScan, kTransforms, kOdometry };

/// One message as MessageReader::next gives it: the field of its kind is set, or `error` says
/// why it could not be read.
struct BagMessage {
  std::string topic;
  MessageKind kind = MessageKind::kLaserScan;
  Stamp record_time;                         ///< when the recorder got it (what orders the bag)
  std::string error;                         ///< empty, or why the message is unreadable
  LaserScanMessage scan;                     ///< kLaserScan
  std::vector<TransformMessage> transforms;  ///< kTransforms (tf2_msgs/TFMessage)
  TransformMessage odometry;                 ///< kOdometry (nav_msgs/Odometry's pose)
};

class MessageReader;

class BagFile {
 public:
  /// Opens and indexes the bag; throws std::runtime_error saying what is wrong when it cannot
  /// be opened or is not a readable ROS 1 bag (cut short, corrupt, without an index).
  explicit BagFile(const std::string& path);
  ~BagFile();
  BagFile(const BagFile&) = delete;
  BagFile& operator=(const BagFile&) = delete;

  const std::string& path() const;
  /// Every topic, in name order.
  const std::vector<TopicInfo>& topics() const;
  /// The topic's entry, or null.
  const TopicInfo* topic(const std::string& name) const;
  /// The messages of these topics, each read as its kind, in the bag's order. Topics the bag
  /// does not have are left out. The bag must outlive the reader.
  std::unique_ptr<MessageReader> read(
      const std::vector<std::pair<std::string, MessageKind>>& topics) const;

 private:
  friend class MessageReader;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class MessageReader {
 public:
  ~MessageReader();
  MessageReader(const MessageReader&) = delete;
  MessageReader& operator=(const MessageReader&) = delete;

  /// The next message into `message` (its buffers reused); false at the end. A message that
  /// cannot be read (corrupt, of another type) comes with `error` set; a bag that cannot be
  /// read any further throws std::runtime_error.
  bool next(BagMessage& message);

 private:
  friend class BagFile;
  struct Impl;
  explicit MessageReader(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace nlocsm::bag
