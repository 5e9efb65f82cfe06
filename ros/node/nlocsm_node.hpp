#pragma once
// The ROS 1 node: subscriptions, tf, publishers and services around the node core's SLAM and
// localizer sessions (nlocsm_node/*.hpp), which hold all the algorithm. Two callback queues:
// the scan path (scans, tf, /initialpose, the wait queue's timer) on the global queue, spun by
// spin()'s thread, so that every scan's latency is its own; the map, trajectory, diagnostics
// and services on their own queue and thread, so that building a large map never delays a
// scan.

#include <atomic>
#include <chrono>
#include <cstddef>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <std_srvs/Empty.h>
#include <std_srvs/Trigger.h>
#include <tf2_msgs/TFMessage.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_broadcaster.h>

#include "nlocsm/rosbag/ros_conversions.hpp"
#include "nlocsm_node/localizer_session.hpp"
#include "nlocsm_node/scan_timing_log.hpp"
#include "nlocsm_node/slam_session.hpp"
#include "nlocsm_node/transform_wait_queue.hpp"
#include "node_parameters.hpp"
#include "ros_messages.hpp"

namespace nlocsm_ros1 {

class NlocsmNode {
 public:
  /// Reads the configuration and the map or state the parameters name; throws
  /// std::runtime_error on a bad one.
  NlocsmNode(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh,
             const NodeParameters& params);
  ~NlocsmNode();
  /// Until `stop()` says so or ROS shuts down.
  void spin(const std::function<bool()>& stop);
  /// After spin(): the final optimisation and the files the parameters ask for.
  void finish();

 private:
  using SteadyClock = std::chrono::steady_clock;
  struct PendingScan {
    nlocsm_node::RangeScan scan;
    SteadyClock::time_point entered;  ///< the callback's entry
    /// The header stamp as the ros::Time it came as: tf is looked up at it (in double seconds
    /// it is some 100 ns off at today's epoch, which moves tf's interpolation).
    ros::Time stamp() const { return nlocsm::bag::to_ros(scan.stamp); }
  };
  /// The counters /diagnostics and the shutdown summary report.
  struct Counters {
    std::atomic<std::size_t> received{0}, processed{0}, without_odometry{0}, rejected{0},
        dropped_full{0}, dropped_timeout{0}, dropped_never{0};
    std::size_t dropped() const { return dropped_full + dropped_timeout + dropped_never; }
  };

  // The scan path (global queue).
  void on_scan(const sensor_msgs::LaserScan::ConstPtr& msg);
  void on_tf(const ros::MessageEvent<tf2_msgs::TFMessage const>& event, bool is_static);
  void on_initial_pose(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& msg);
  void drain();
  nlocsm_node::Readiness readiness(const PendingScan& p) const;
  std::optional<nlocsm_node::Pose> mount_of(const std::string& frame) const;
  /// A scan that left the queue unready: processed without odometry when its mount is known,
  /// else dropped.
  void expire(PendingScan p, nlocsm_node::DropReason reason);
  void process(PendingScan p, bool with_odometry = true);
  /// Starts the session at the first scan; false (and logged) when it cannot.
  bool start_session(const nlocsm_node::RangeScan& scan);
  void publish_transform(const nlocsm_node::Pose& parent_to_child, const std::string& child,
                         const ros::Time& stamp);
  void publish_pose(const nlocsm_node::Pose& pose, const nlocsm_node::Covariance& covariance,
                    const ros::Time& stamp);
  void drop(const PendingScan& p, nlocsm_node::DropReason reason);
  void reject(const nlocsm_node::RangeScan& scan, const std::string& why);

  // The map, diagnostics and services (their own queue).
  void on_map_timer(const ros::WallTimerEvent&);
  void publish_map(nlocsm_node::OccupancyGrid grid);
  void on_diagnostics_timer(const ros::WallTimerEvent&);
  bool on_save_map(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res);
  bool on_save_state(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res);
  bool on_global_localization(std_srvs::Empty::Request&, std_srvs::Empty::Response&);

  NodeParameters params_;
  ros::NodeHandle nh_, pnh_;
  ros::CallbackQueue side_queue_;
  ros::NodeHandle side_nh_, side_pnh_;  // on side_queue_
  std::unique_ptr<nlocsm_node::SlamSession> slam_;
  std::unique_ptr<nlocsm_node::LocalizerSession> localizer_;

  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformBroadcaster tf_broadcaster_;
  nlocsm_node::TransformWaitQueue<PendingScan> waiting_;  ///< the scan path's only
  std::atomic<std::size_t> waiting_count_{0};             ///< its size, for /diagnostics' thread
  std::optional<std::string> laser_frame_;  ///< the first processed scan's; the mount is its
  std::optional<nlocsm_node::Pose> last_map_to_odom_;  ///< localization: of the last held pose
  double last_now_ = 0.0;
  nlocsm_node::ScanTimingLog timing_;

  Counters counts_;
  mutable std::mutex status_mutex_;  // what the side queue reads of the scan path
  std::string state_ = "waiting for the first scan";
  bool has_pose_ = false;  ///< localization: state_ holds a pose (tracking or uncertain)
  nlocsm_node::BackEndLag lag_;
  std::vector<float> recent_latency_us_;                         ///< since the last diagnostics
  std::size_t published_map_at_ = static_cast<std::size_t>(-1);  ///< processed count then

  ros::Subscriber scan_sub_, tf_sub_, tf_static_sub_, initial_pose_sub_;
  ros::Publisher pose_pub_, trajectory_pub_, map_pub_, map_metadata_pub_, diagnostics_pub_;
  ros::ServiceServer save_map_srv_, save_state_srv_, global_localization_srv_;
  ros::WallTimer expiry_timer_, map_timer_, diagnostics_timer_;
};

}  // namespace nlocsm_ros1
