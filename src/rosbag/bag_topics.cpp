#include "nlocsm/rosbag/bag_topics.hpp"

#include <stdexcept>

namespace nlocsm::bag {

namespace {

std::vector<TopicInfo> of_type(const std::vector<TopicInfo>& topics, const std::string& type) {
  std::vector<TopicInfo> out;
  for (const TopicInfo& t : topics) {
    if (t.type == type) out.push_back(t);
  }
  return out;
}

const TopicInfo* find(const std::vector<TopicInfo>& topics, const std::string& name) {
  for (const TopicInfo& t : topics) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

// "its LaserScan topics: /a (...), /b (...)" or "it has no LaserScan topic (topics: ...)".
std::string candidates(const std::vector<TopicInfo>& topics, const std::string& type,
                       const std::string& what) {
  const std::vector<TopicInfo> typed = of_type(topics, type);
  if (!typed.empty()) return "its " + what + " topics: " + describe_topics(typed);
  return "it has no " + type + " topic (" +
         (topics.empty() ? std::string("no topic at all") : "topics: " + describe_topics(topics)) +
         ")";
}

void check_topic(const std::vector<TopicInfo>& topics, const std::string& asked,
                 const std::string& type, const std::string& what, const std::string& option,
                 const std::string& bag_name) {
  const TopicInfo* t = find(topics, asked);
  if (!t) {
    throw std::runtime_error(bag_name + ": " + option + " " + asked + ": no such topic; " +
                             candidates(topics, type, what));
  }
  if (t->type != type) {
    throw std::runtime_error(bag_name + ": " + option + " " + asked + " is a " + t->type +
                             " topic, not " + type + "; " + candidates(topics, type, what));
  }
}

}  // namespace

std::string describe_topics(const std::vector<TopicInfo>& topics) {
  std::string out;
  for (const TopicInfo& t : topics) {
    if (!out.empty()) out += ", ";
    out += t.name + " (" + t.type + ", " + std::to_string(t.messages) + " messages)";
  }
  return out;
}

std::string choose_scan_topic(const std::vector<TopicInfo>& topics, const std::string& asked,
                              const std::string& bag_name) {
  if (!asked.empty()) {
    check_topic(topics, asked, kLaserScanType, "LaserScan", "--scan-topic", bag_name);
    return asked;
  }
  const std::vector<TopicInfo> scans = of_type(topics, kLaserScanType);
  if (scans.size() == 1) return scans.front().name;
  for (const TopicInfo& t : scans) {
    if (t.name == "/scan") return t.name;
  }
  if (scans.empty()) {
    throw std::runtime_error(bag_name + ": " + candidates(topics, kLaserScanType, "LaserScan"));
  }
  throw std::runtime_error(bag_name + ": several LaserScan topics and none is /scan: give " +
                           "--scan-topic; " + candidates(topics, kLaserScanType, "LaserScan"));
}

void check_odometry_topic(const std::vector<TopicInfo>& topics, const std::string& asked,
                          const std::string& bag_name) {
  check_topic(topics, asked, kOdometryType, "Odometry", "--odom-topic", bag_name);
}

}  // namespace nlocsm::bag
