#pragma once
// What the tests see of a running nlocsm_node through the middleware: its /diagnostics status
// and its ~pose messages, collected by the test's own roscpp node (spun by the test's main).

#include <chrono>
#include <cstddef>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <nav_msgs/OccupancyGrid.h>
#include <ros/ros.h>

namespace nlocsm_test {

class NodeObserver {
 public:
  /// `node`: the node's full name, e.g. "/nlocsm".
  explicit NodeObserver(const std::string& node);

  /// The latest status's values (empty before the first).
  std::map<std::string, std::string> status() const;
  /// A value of the latest status as a number (-1 when absent).
  double value(const std::string& key) const;
  std::vector<geometry_msgs::PoseWithCovarianceStamped> poses() const;
  std::size_t statuses() const;

 private:
  void on_diagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& msg);
  void on_pose(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& msg);

  std::string node_;
  mutable std::mutex mutex_;
  std::map<std::string, std::string> status_;
  std::size_t statuses_ = 0;
  std::vector<geometry_msgs::PoseWithCovarianceStamped> poses_;
  ros::Subscriber diagnostics_sub_, pose_sub_;
};

/// Polls `done` every 50 ms until it holds or `seconds` (of the wall clock) have passed: a guard
/// against a hang, not a measure of speed.
bool wait_until(const std::function<bool()>& done, double seconds);

/// A latched topic's message, as a subscriber that comes late gets it.
std::optional<nav_msgs::OccupancyGrid> latched_map(const std::string& topic, double seconds);

}  // namespace nlocsm_test
