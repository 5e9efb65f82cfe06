// Compiled as C++17: ROS 1's headers do not compile as C++20.
#include "nlocsm/rosbag/bag_file.hpp"
#include "nlocsm/rosbag/bag_file_check.hpp"
#include "nlocsm/rosbag/ros_conversions.hpp"

#include <algorithm>
#include <exception>
#include <map>
#include <stdexcept>
#include <vector>

#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/query.h>
#include <rosbag/view.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2_msgs/TFMessage.h>

namespace nlocsm::bag {

namespace {

// The ranges are moved out of the message, which is read once.
void fill(sensor_msgs::LaserScan& m, LaserScanMessage& out) {
  std::vector<float> ranges;
  ranges.swap(m.ranges);
  from_ros(m, out);
  out.ranges.swap(ranges);
}

void fill(const nav_msgs::Odometry& m, TransformMessage& out) {
  out.stamp = from_ros(m.header.stamp);
  out.parent = m.header.frame_id;
  out.child = m.child_frame_id;
  out.x = m.pose.pose.position.x;
  out.y = m.pose.pose.position.y;
  out.z = m.pose.pose.position.z;
  out.qx = m.pose.pose.orientation.x;
  out.qy = m.pose.pose.orientation.y;
  out.qz = m.pose.pose.orientation.z;
  out.qw = m.pose.pose.orientation.w;
}

const char* type_name(MessageKind kind) {
  switch (kind) {
    case MessageKind::kLaserScan:
      return "sensor_msgs/LaserScan";
    case MessageKind::kTransforms:
      return "tf2_msgs/TFMessage";
    case MessageKind::kOdometry:
      return "nav_msgs/Odometry";
  }
  return "";
}

// Reads `m` as T into `out`; false when it is of another type (instantiate checks the MD5).
template <typename T, typename Out>
bool instantiate_into(const rosbag::MessageInstance& m, Out& out) {
  const boost::shared_ptr<T> msg = m.instantiate<T>();
  if (!msg) return false;
  fill(*msg, out);
  return true;
}

}  // namespace

struct BagFile::Impl {
  std::string path;
  rosbag::Bag bag;
  std::vector<TopicInfo> topics;
};

struct MessageReader::Impl {
  explicit Impl(const rosbag::Bag& bag, const std::vector<std::string>& names)
      : view(bag, rosbag::TopicQuery(names)), at(view.begin()) {}
  std::string path;
  std::map<std::string, MessageKind> kinds;
  rosbag::View view;
  rosbag::View::iterator at;
};

BagFile::BagFile(const std::string& path) : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  // rosbag_storage trusts the lengths in a chunk: a corrupt one would crash it.
  const std::string problem = bag_file_problem(path);
  if (!problem.empty()) {
    throw std::runtime_error(
        path + ": " + (problem.rfind("not a", 0) == 0 ? problem : "corrupt bag (" + problem + ")"));
  }
  try {
    impl_->bag.open(path, rosbag::bagmode::Read);
  } catch (const rosbag::BagUnindexedException&) {
    throw std::runtime_error(path +
                             ": the bag has no index (was its recording cut short? `rosbag "
                             "reindex` rebuilds it)");
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": not a readable ROS 1 bag (" + e.what() + ")");
  }
  try {
    rosbag::View all(impl_->bag);
    std::map<std::string, TopicInfo> by_name;
    for (const rosbag::ConnectionInfo* c : all.getConnections()) {
      TopicInfo& t = by_name[c->topic];
      if (t.name.empty()) {
        t.name = c->topic;
        t.type = c->datatype;
      }
    }
    for (auto& [name, info] : by_name) {
      info.messages = rosbag::View(impl_->bag, rosbag::TopicQuery(name)).size();
      impl_->topics.push_back(info);
    }
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": cannot read the bag's index (" + e.what() + ")");
  }
}

BagFile::~BagFile() = default;

const std::string& BagFile::path() const {
  return impl_->path;
}

const std::vector<TopicInfo>& BagFile::topics() const {
  return impl_->topics;
}

const TopicInfo* BagFile::topic(const std::string& name) const {
  for (const TopicInfo& t : impl_->topics) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

std::unique_ptr<MessageReader> BagFile::read(
    const std::vector<std::pair<std::string, MessageKind>>& topics) const {
  std::vector<std::string> names;
  for (const auto& [name, kind] : topics) {
    if (topic(name)) names.push_back(name);
  }
  auto impl = std::make_unique<MessageReader::Impl>(impl_->bag, names);
  impl->path = impl_->path;
  for (const auto& [name, kind] : topics) impl->kinds[name] = kind;
  // An empty query would read every topic.
  if (names.empty()) impl->at = impl->view.end();
  return std::unique_ptr<MessageReader>(new MessageReader(std::move(impl)));
}

MessageReader::MessageReader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

MessageReader::~MessageReader() = default;

bool MessageReader::next(BagMessage& out) {
  Impl& r = *impl_;
  try {
    if (r.at == r.view.end()) return false;
    const rosbag::MessageInstance& m = *r.at;
    out.topic = m.getTopic();
    out.kind = r.kinds.at(out.topic);
    out.record_time = from_ros(m.getTime());
    out.error.clear();
    // A corrupt record or chunk throws from instantiate (rosbag's or the deserialiser's
    // exceptions, or bad_alloc for a garbled length): that message is unreadable, the rest of
    // the bag may not be.
    try {
      bool ok = false;
      switch (out.kind) {
        case MessageKind::kLaserScan:
          ok = instantiate_into<sensor_msgs::LaserScan>(m, out.scan);
          break;
        case MessageKind::kTransforms: {
          const boost::shared_ptr<tf2_msgs::TFMessage> tf = m.instantiate<tf2_msgs::TFMessage>();
          ok = tf != nullptr;
          if (ok) {
            out.transforms.resize(tf->transforms.size());
            for (std::size_t k = 0; k < tf->transforms.size(); ++k) {
              from_ros(tf->transforms[k], out.transforms[k]);
            }
          }
          break;
        }
        case MessageKind::kOdometry:
          ok = instantiate_into<nav_msgs::Odometry>(m, out.odometry);
          break;
      }
      if (!ok) out.error = "a " + m.getDataType() + ", not a " + type_name(out.kind);
    } catch (const std::exception& e) {
      out.error = std::string("unreadable (") + e.what() + ")";
    }
    ++r.at;
    return true;
  } catch (const std::exception& e) {
    throw std::runtime_error(r.path + ": cannot read the bag further (" + e.what() + ")");
  }
}

}  // namespace nlocsm::bag
