#include "scan_source.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <stdexcept>

namespace nlocsm::app {

std::vector<std::string> InputOptions::bag_options_given() const {
  std::vector<std::string> names;
  for (const CLI::Option* o : bag_options) {
    if (o->count() > 0) names.push_back(o->get_name());
  }
  return names;
}

void add_bag_options(CLI::App& cmd, InputOptions& o) {
  const std::string group = "ROS bag input";
  o.bag_options = {
      cmd.add_option("--scan-topic", o.bag.scan_topic,
                     "The sensor_msgs/LaserScan topic (default: the bag's only one, or /scan)")
          ->group(group),
      cmd.add_option("--odom-topic", o.bag.odometry_topic,
                     "Odometry from this nav_msgs/Odometry topic instead of /tf")
          ->group(group),
      cmd.add_option("--odom-frame", o.bag.odom_frame, "The odometry frame in /tf (default odom)")
          ->group(group),
      cmd.add_option("--base-frame", o.bag.base_frame,
                     "The robot's frame: odometry odom -> it, the mount it -> the scan's frame "
                     "(default base_link)")
          ->group(group),
      cmd.add_option("--laser-pose", o.laser_pose,
                     "The laser's pose in the base frame, x,y,theta (m, m, rad), instead of "
                     "/tf_static or /tf")
          ->group(group)};
}

void report_first_problems(const std::string& command, const std::vector<std::string>& problems,
                           std::size_t count, const std::string& what) {
  const std::size_t shown = std::min(problems.size(), kProblemsShown);
  for (std::size_t k = 0; k < shown; ++k) std::cerr << command << ": " << problems[k] << "\n";
  if (count > shown) {
    std::cerr << command << ": ... and " << count - shown << " more " << what << "\n";
  }
}

bool is_ros1_bag(const std::string& path) {
  static constexpr char kMagic[] = "#ROSBAG V";
  char head[sizeof kMagic - 1] = {};
  std::ifstream in(path, std::ios::binary);
  return in.read(head, sizeof head) && std::string(head, sizeof head) == kMagic;
}

std::unique_ptr<ScanSource> open_scan_source(const std::string& path, const InputOptions& o) {
  if (is_ros1_bag(path)) {
#ifdef NLOCSM_HAVE_ROSBAG
    return open_ros1_bag(path, o);
#else
    throw std::runtime_error(path +
                             ": a ROS 1 bag, and this nlocsm was built without ROS 1 bag input "
                             "(scripts/install-deps.sh installs Debian's ROS 1 packages; then "
                             "configure and build again)");
#endif
  }
  if (std::filesystem::path(path).extension() == ".bag") {
    throw std::runtime_error(path + ": not a ROS 1 bag (it does not start with #ROSBAG V2.0)");
  }
  const std::vector<std::string> given = o.bag_options_given();
  if (!given.empty()) {
    throw std::runtime_error(given.front() + " is for ROS bags: " + path + " is a Carmen log");
  }
  return open_carmen_log(path, !o.no_odometry);
}

}  // namespace nlocsm::app
