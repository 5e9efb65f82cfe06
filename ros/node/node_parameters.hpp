#pragma once
// The node's ROS parameters (private, ~name), their defaults and checks. docs/ros-node.md lists
// them; keep the two together.

#include <optional>
#include <string>

#include <ros/node_handle.h>

#include "nlocsm_node/geometry.hpp"

namespace nlocsm_ros1 {

enum class Mode { kSlam, kLocalization };

struct NodeParameters {
  Mode mode = Mode::kSlam;
  /// YAML of nlocsm slam --config (slam) or nlocsm localize --config (localization); "": defaults.
  std::string config_file;
  std::string resume_state;  ///< slam: continue this saved session
  std::string map_yaml;      ///< localization: a map_server map, or
  std::string map_state;     ///< localization: the map of a saved SLAM session
  std::optional<nlocsm_node::Pose> initial_pose;  ///< localization; none: global localisation

  std::string map_frame = "map";
  std::string odom_frame = "odom";
  std::string base_frame = "base_link";
  /// false: no odometry (predicted from the previous motion) and map -> base_frame published.
  bool use_odometry = true;
  bool publish_tf = true;
  /// map -> odom is stamped with the scan's stamp plus this (as AMCL's transform_tolerance), so
  /// that tf users can look up the latest data until the next scan.
  double transform_tolerance = 0.1;

  std::string scan_topic = "scan";
  std::string initial_pose_topic = "initialpose";
  std::string map_topic = "map";
  /// The transport's queue (roscpp drops the oldest past it, uncounted): large.
  int scan_subscriber_queue = 1000;
  /// Scans waiting for their transforms: at most this many, at most this long (wall seconds).
  int scan_queue_size = 200;
  double transform_timeout = 1.0;

  double map_update_interval = 5.0;  ///< wall seconds between /map and ~trajectory (slam)
  double diagnostics_period = 1.0;   ///< wall seconds between /diagnostics

  /// Read when a service is called.
  std::string map_file_prefix = "map";      ///< ~save_map writes PREFIX.yaml and PREFIX.pgm
  std::string state_file = "nlocsm.state";  ///< ~save_state writes it

  std::string trajectory_file;  ///< slam: written at shutdown, after the final optimisation
  std::string scan_log_file;    ///< per-scan timing and lag, written at shutdown
};

/// Throws std::runtime_error naming the parameter at fault.
NodeParameters read_parameters(const ros::NodeHandle& private_nh);

}  // namespace nlocsm_ros1
