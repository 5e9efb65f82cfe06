#include "node_observer.hpp"

#include <cstdlib>
#include <thread>

namespace nlocsm_test {

NodeObserver::NodeObserver(const std::string& node) : node_(node) {
  ros::NodeHandle nh;
  diagnostics_sub_ = nh.subscribe("/diagnostics", 100, &NodeObserver::on_diagnostics, this);
  // Large: every pose of a run is counted (the default would drop some under load).
  pose_sub_ = nh.subscribe(node + "/pose", 100000, &NodeObserver::on_pose, this);
}

void NodeObserver::on_diagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& msg) {
  for (const auto& s : msg->status) {
    if (s.name != node_) continue;
    std::lock_guard lock(mutex_);
    status_.clear();
    for (const auto& kv : s.values) status_[kv.key] = kv.value;
    ++statuses_;
  }
}

void NodeObserver::on_pose(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& msg) {
  std::lock_guard lock(mutex_);
  poses_.push_back(*msg);
}

std::map<std::string, std::string> NodeObserver::status() const {
  std::lock_guard lock(mutex_);
  return status_;
}

double NodeObserver::value(const std::string& key) const {
  std::lock_guard lock(mutex_);
  const auto it = status_.find(key);
  return it == status_.end() ? -1.0 : std::strtod(it->second.c_str(), nullptr);
}

std::vector<geometry_msgs::PoseWithCovarianceStamped> NodeObserver::poses() const {
  std::lock_guard lock(mutex_);
  return poses_;
}

std::size_t NodeObserver::statuses() const {
  std::lock_guard lock(mutex_);
  return statuses_;
}

bool wait_until(const std::function<bool()>& done, double seconds) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!done()) {
    if (std::chrono::steady_clock::now() >= deadline || !ros::ok()) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return true;
}

std::optional<nav_msgs::OccupancyGrid> latched_map(const std::string& topic, double seconds) {
  std::mutex m;
  std::optional<nav_msgs::OccupancyGrid> got;
  ros::NodeHandle nh;
  ros::Subscriber sub = nh.subscribe<nav_msgs::OccupancyGrid>(
      topic, 1, [&](const nav_msgs::OccupancyGrid::ConstPtr& msg) {
        std::lock_guard lock(m);
        got = *msg;
      });
  wait_until(
      [&] {
        std::lock_guard lock(m);
        return got.has_value();
      },
      seconds);
  sub.shutdown();  // no callback after `got` is gone
  std::lock_guard lock(m);
  return got;
}

}  // namespace nlocsm_test
