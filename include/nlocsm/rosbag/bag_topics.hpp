#pragma once
// Which of a bag's topics nlocsm reads: the scan topic's default rule and the checks of the
// topics the user names.

#include <string>
#include <vector>

#include "nlocsm/rosbag/bag_file.hpp"

namespace nlocsm::bag {

inline constexpr const char* kLaserScanType = "sensor_msgs/LaserScan";
inline constexpr const char* kOdometryType = "nav_msgs/Odometry";

/// The scan topic: `asked` when given (it must be a LaserScan topic of the bag); else the bag's
/// only LaserScan topic, or /scan among several. Throws std::runtime_error naming the bag's
/// LaserScan topics (or all its topics when it has none) otherwise.
std::string choose_scan_topic(const std::vector<TopicInfo>& topics, const std::string& asked,
                              const std::string& bag_name);

/// Checks that `asked` is a nav_msgs/Odometry topic of the bag; throws std::runtime_error
/// naming the bag's Odometry topics otherwise.
void check_odometry_topic(const std::vector<TopicInfo>& topics, const std::string& asked,
                          const std::string& bag_name);

/// "/a (type, 3 messages), /b (...)".
std::string describe_topics(const std::vector<TopicInfo>& topics);

}  // namespace nlocsm::bag
