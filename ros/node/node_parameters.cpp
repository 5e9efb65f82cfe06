#include "node_parameters.hpp"

#include <cmath>
#include <stdexcept>
#include <vector>

#include "nlocsm/rosbag/transform_buffer.hpp"

namespace nlocsm_ros1 {
namespace {

[[noreturn]] void fail(const std::string& name, const std::string& what) {
  throw std::runtime_error("parameter ~" + name + ": " + what);
}

void positive(double v, const std::string& name) {
  if (!(std::isfinite(v) && v > 0.0)) fail(name, "must be a positive number");
}

}  // namespace

NodeParameters read_parameters(const ros::NodeHandle& nh) {
  NodeParameters p;
  std::string mode = "slam";
  nh.param<std::string>("mode", mode, mode);
  if (mode == "slam") {
    p.mode = Mode::kSlam;
  } else if (mode == "localization") {
    p.mode = Mode::kLocalization;
  } else {
    fail("mode", "'" + mode + "': expected slam or localization");
  }
  nh.param<std::string>("config_file", p.config_file, p.config_file);
  nh.param<std::string>("resume_state", p.resume_state, p.resume_state);
  nh.param<std::string>("map_yaml", p.map_yaml, p.map_yaml);
  nh.param<std::string>("map_state", p.map_state, p.map_state);
  if (p.mode == Mode::kLocalization && p.map_yaml.empty() == p.map_state.empty()) {
    fail("map_yaml", "localization needs ~map_yaml or ~map_state (one of them)");
  }
  if (p.mode == Mode::kSlam && (!p.map_yaml.empty() || !p.map_state.empty())) {
    fail("map_yaml", "~map_yaml and ~map_state are for mode localization (slam: ~resume_state)");
  }
  if (p.mode == Mode::kLocalization && !p.resume_state.empty()) {
    fail("resume_state", "is for mode slam (localization: ~map_state)");
  }
  if (nh.hasParam("initial_pose")) {
    std::vector<double> v;
    if (!nh.getParam("initial_pose", v) || v.size() != 3 || !std::isfinite(v[0]) ||
        !std::isfinite(v[1]) || !std::isfinite(v[2])) {
      fail("initial_pose", "expected [x, y, yaw]: three finite numbers (m, m, rad; map frame)");
    }
    if (p.mode != Mode::kLocalization) fail("initial_pose", "is for mode localization");
    p.initial_pose = nlocsm_node::Pose{v[0], v[1], v[2]};
  }

  nh.param<std::string>("map_frame", p.map_frame, p.map_frame);
  nh.param<std::string>("odom_frame", p.odom_frame, p.odom_frame);
  nh.param<std::string>("base_frame", p.base_frame, p.base_frame);
  for (auto* f : {&p.map_frame, &p.odom_frame, &p.base_frame}) {
    *f = nlocsm::bag::tf2_frame_name(*f);  // tf2 refuses a leading '/'
    if (f->empty()) fail("map_frame", "the frames may not be empty");
  }
  nh.param("use_odometry", p.use_odometry, p.use_odometry);
  nh.param("publish_tf", p.publish_tf, p.publish_tf);
  nh.param("transform_tolerance", p.transform_tolerance, p.transform_tolerance);
  if (!(std::isfinite(p.transform_tolerance) && p.transform_tolerance >= 0.0)) {
    fail("transform_tolerance", "must be a number of seconds, at least 0");
  }

  nh.param<std::string>("scan_topic", p.scan_topic, p.scan_topic);
  nh.param<std::string>("initial_pose_topic", p.initial_pose_topic, p.initial_pose_topic);
  nh.param<std::string>("map_topic", p.map_topic, p.map_topic);
  nh.param("scan_subscriber_queue", p.scan_subscriber_queue, p.scan_subscriber_queue);
  if (p.scan_subscriber_queue < 1) fail("scan_subscriber_queue", "must be at least 1");
  nh.param("scan_queue_size", p.scan_queue_size, p.scan_queue_size);
  if (p.scan_queue_size < 1) fail("scan_queue_size", "must be at least 1");
  nh.param("transform_timeout", p.transform_timeout, p.transform_timeout);
  positive(p.transform_timeout, "transform_timeout");
  nh.param("map_update_interval", p.map_update_interval, p.map_update_interval);
  positive(p.map_update_interval, "map_update_interval");
  nh.param("diagnostics_period", p.diagnostics_period, p.diagnostics_period);
  positive(p.diagnostics_period, "diagnostics_period");

  nh.param<std::string>("map_file_prefix", p.map_file_prefix, p.map_file_prefix);
  nh.param<std::string>("state_file", p.state_file, p.state_file);
  nh.param<std::string>("trajectory_file", p.trajectory_file, p.trajectory_file);
  nh.param<std::string>("scan_log_file", p.scan_log_file, p.scan_log_file);
  return p;
}

}  // namespace nlocsm_ros1
