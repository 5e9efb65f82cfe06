#include "nlocsm_node.hpp"

#include <algorithm>
#include <exception>
#include <utility>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <nav_msgs/MapMetaData.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Path.h>
#include <tf2/exceptions.h>

#include "ros_messages.hpp"

namespace nlocsm_ros1 {
namespace {

using nlocsm_node::Pose;
using nlocsm_node::Readiness;

// The first few of a kind one by one, then at most one line every 5 s with the count.
constexpr std::size_t kLoggedOneByOne = 10;

double microseconds(std::chrono::steady_clock::duration d) {
  return std::chrono::duration<double, std::micro>(d).count();
}

// The wait queue's clock: the wall's, not ROS time. A bag played fast moves /clock in steps
// (0.1 s of the bag per tick at 10x, 2 s at 200x) on a connection of its own, ahead of the tf
// that a scan waits for: a timeout in ROS time would drop scans whose odometry is on its way.
double wall_seconds(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(t.time_since_epoch()).count();
}

double percentile(std::vector<float> v, double q) {
  if (v.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

diagnostic_msgs::KeyValue key_value(const std::string& key, const std::string& value) {
  diagnostic_msgs::KeyValue kv;
  kv.key = key;
  kv.value = value;
  return kv;
}

// A Trigger's answer: `save` returns what it wrote, or throws why it could not.
bool answer(const char* service, std_srvs::Trigger::Response& res,
            const std::function<std::string()>& save) {
  try {
    res.message = "wrote " + save();
    res.success = true;
    ROS_INFO("nlocsm_node: %s", res.message.c_str());
  } catch (const std::exception& e) {
    res.success = false;
    res.message = e.what();
    ROS_ERROR("nlocsm_node: ~%s: %s", service, e.what());
  }
  return true;
}

}  // namespace

NlocsmNode::NlocsmNode(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh,
                       const NodeParameters& params)
    : params_(params),
      nh_(nh),
      pnh_(private_nh),
      side_nh_(nh),
      side_pnh_(private_nh),
      // Long enough for the stamps a log sends backwards and for the scans waiting.
      tf_buffer_(ros::Duration(30.0)),
      waiting_(static_cast<std::size_t>(params.scan_queue_size), params.transform_timeout) {
  side_nh_.setCallbackQueue(&side_queue_);
  side_pnh_.setCallbackQueue(&side_queue_);
  const bool slam = params_.mode == Mode::kSlam;
  if (slam) {
    slam_ = std::make_unique<nlocsm_node::SlamSession>(
        nlocsm_node::SlamSessionOptions{params_.config_file, params_.resume_state});
  } else {
    localizer_ =
        std::make_unique<nlocsm_node::LocalizerSession>(nlocsm_node::LocalizerSessionOptions{
            params_.config_file, params_.map_yaml, params_.map_state});
    if (params_.initial_pose) localizer_->set_pose(*params_.initial_pose);
  }

  map_pub_ = nh_.advertise<nav_msgs::OccupancyGrid>(params_.map_topic, 1, true);
  map_metadata_pub_ =
      nh_.advertise<nav_msgs::MapMetaData>(params_.map_topic + "_metadata", 1, true);
  pose_pub_ = pnh_.advertise<geometry_msgs::PoseWithCovarianceStamped>("pose", 10);
  diagnostics_pub_ = nh_.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", 10);
  if (slam) {
    trajectory_pub_ = pnh_.advertise<nav_msgs::Path>("trajectory", 1, true);
    save_state_srv_ = side_pnh_.advertiseService("save_state", &NlocsmNode::on_save_state, this);
    map_timer_ = side_nh_.createWallTimer(ros::WallDuration(params_.map_update_interval),
                                          &NlocsmNode::on_map_timer, this);
  } else {
    publish_map(localizer_->map());  // fixed: once, latched
    global_localization_srv_ = side_pnh_.advertiseService(
        "global_localization", &NlocsmNode::on_global_localization, this);
    initial_pose_sub_ =
        nh_.subscribe(params_.initial_pose_topic, 10, &NlocsmNode::on_initial_pose, this);
  }
  save_map_srv_ = side_pnh_.advertiseService("save_map", &NlocsmNode::on_save_map, this);
  diagnostics_timer_ = side_nh_.createWallTimer(ros::WallDuration(params_.diagnostics_period),
                                                &NlocsmNode::on_diagnostics_timer, this);

  // tf by hand rather than a tf2_ros::TransformListener: its own thread would fill the buffer
  // behind the scan path's back; here each tf message is in before the next callback, and the
  // scans it makes ready are processed at once.
  tf_sub_ = nh_.subscribe<tf2_msgs::TFMessage>(
      "/tf", 1000,
      [this](const ros::MessageEvent<tf2_msgs::TFMessage const>& e) { on_tf(e, false); });
  tf_static_sub_ = nh_.subscribe<tf2_msgs::TFMessage>(
      "/tf_static", 100,
      [this](const ros::MessageEvent<tf2_msgs::TFMessage const>& e) { on_tf(e, true); });
  scan_sub_ =
      nh_.subscribe(params_.scan_topic, static_cast<std::uint32_t>(params_.scan_subscriber_queue),
                    &NlocsmNode::on_scan, this, ros::TransportHints().tcpNoDelay());
  // Scans whose transforms never come leave the queue on time even when nothing arrives.
  expiry_timer_ = nh_.createWallTimer(ros::WallDuration(params_.transform_timeout / 2.0),
                                      [this](const ros::WallTimerEvent&) { drain(); });

  ROS_INFO("nlocsm_node: %s, scans on %s, odometry %s -> %s%s; map frame %s",
           slam ? "SLAM" : "localization", scan_sub_.getTopic().c_str(), params_.odom_frame.c_str(),
           params_.base_frame.c_str(), params_.use_odometry ? "" : " (not used)",
           params_.map_frame.c_str());
}

NlocsmNode::~NlocsmNode() = default;

void NlocsmNode::spin(const std::function<bool()>& stop) {
  ros::AsyncSpinner side_spinner(1, &side_queue_);
  side_spinner.start();
  // The scan path, this thread: each callback as soon as it is queued (the wait only bounds
  // how late a stop is seen).
  ros::CallbackQueue& queue = *ros::getGlobalCallbackQueue();
  while (ros::ok() && !stop()) queue.callAvailable(ros::WallDuration(0.1));
  side_spinner.stop();
}

void NlocsmNode::finish() {
  const std::size_t dropped = counts_.dropped();
  ROS_INFO(
      "nlocsm_node: %zu scans received, %zu processed (%zu without odometry), %zu "
      "skipped, %zu dropped (queue full %zu, timeout %zu, transform gone %zu), %zu still "
      "waiting",
      counts_.received.load(), counts_.processed.load(), counts_.without_odometry.load(),
      counts_.rejected.load(), dropped, counts_.dropped_full.load(), counts_.dropped_timeout.load(),
      counts_.dropped_never.load(), waiting_.size());
  if (slam_) {
    slam_->finish();
    const nlocsm_node::SlamCounts c = slam_->counts();
    ROS_INFO(
        "nlocsm_node: SLAM %zu scans, %zu nodes, %zu stamps backwards; back end at most "
        "%zu nodes / %.2f s behind, %zu nodes refused",
        c.scans, c.nodes, c.stamps_backwards, c.max_nodes_waiting, c.max_seconds_behind,
        c.nodes_refused);
    if (!params_.trajectory_file.empty()) {
      slam_->write_trajectory(params_.trajectory_file);
      ROS_INFO("nlocsm_node: wrote %s", params_.trajectory_file.c_str());
    }
  }
  if (!params_.scan_log_file.empty()) {
    timing_.write(params_.scan_log_file);
    ROS_INFO("nlocsm_node: wrote %s", params_.scan_log_file.c_str());
  }
}

// ---- The scan path ----

void NlocsmNode::on_scan(const sensor_msgs::LaserScan::ConstPtr& msg) {
  const auto entered = SteadyClock::now();
  ++counts_.received;
  nlocsm_node::RangeScan scan;
  to_range_scan(*msg, scan);
  if (const auto problem = nlocsm_node::scan_problem(scan)) {
    reject(scan, *problem);
    return;
  }
  if (auto full = waiting_.push({std::move(scan), entered}, wall_seconds(entered))) {
    drop(*full, nlocsm_node::DropReason::kQueueFull);
  }
  drain();
}

void NlocsmNode::on_tf(const ros::MessageEvent<tf2_msgs::TFMessage const>& event, bool is_static) {
  const std::string& authority = event.getPublisherName();
  if (authority == ros::this_node::getName()) return;  // our own map -> odom
  // A clock that went back (a bag played again) leaves the buffer's data in the future.
  const double now = ros::Time::now().toSec();
  if (now + 1.0 < last_now_) {
    ROS_WARN("nlocsm_node: the clock went back %.1f s: the tf buffer is cleared", last_now_ - now);
    tf_buffer_.clear();
  }
  last_now_ = now;
  for (const geometry_msgs::TransformStamped& t : event.getMessage()->transforms) {
    tf_buffer_.setTransform(t, authority, is_static);  // logs and refuses a bad one
  }
  drain();
}

void NlocsmNode::on_initial_pose(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& msg) {
  const std::string& frame = msg->header.frame_id;
  if (!frame.empty() && frame != params_.map_frame) {
    ROS_WARN("nlocsm_node: initial pose in frame '%s' ignored: it must be in '%s'", frame.c_str(),
             params_.map_frame.c_str());
    return;
  }
  const Pose pose = to_pose(msg->pose.pose);
  try {
    localizer_->set_pose(pose);
  } catch (const std::exception& e) {
    ROS_WARN("nlocsm_node: initial pose ignored: %s", e.what());
    return;
  }
  ROS_INFO("nlocsm_node: initial pose (%.3f, %.3f, %.3f): tracking from the next scan", pose.x,
           pose.y, pose.yaw);
  {
    std::lock_guard lock(status_mutex_);
    state_ = "pose set";
    has_pose_ = false;
  }
  // Shown at once, as AMCL does; the next scan's match follows.
  geometry_msgs::PoseWithCovarianceStamped out = *msg;
  out.header.frame_id = params_.map_frame;
  pose_pub_.publish(out);
}

void NlocsmNode::drain() {
  waiting_.drain(
      wall_seconds(SteadyClock::now()), [this](const PendingScan& p) { return readiness(p); },
      [this](PendingScan p) { process(std::move(p)); },
      [this](PendingScan p, nlocsm_node::DropReason r) { expire(std::move(p), r); });
  waiting_count_ = waiting_.size();
}

std::optional<Pose> NlocsmNode::mount_of(const std::string& frame) const {
  if (frame == params_.base_frame) return Pose{};
  // A mount is static: the latest transform.
  try {
    return to_pose(tf_buffer_.lookupTransform(params_.base_frame, frame, ros::Time(0)).transform);
  } catch (const tf2::TransformException&) {
    return std::nullopt;
  }
}

Readiness NlocsmNode::readiness(const PendingScan& p) const {
  if (laser_frame_) {
    if (p.scan.frame_id != *laser_frame_) return Readiness::kReady;  // process() rejects it
  } else if (!mount_of(p.scan.frame_id)) {
    return Readiness::kWait;
  }
  if (!params_.use_odometry) return Readiness::kReady;
  std::string error;
  if (tf_buffer_.canTransform(params_.odom_frame, params_.base_frame, p.stamp(), &error)) {
    return Readiness::kReady;
  }
  // tf2's words for a stamp older than its buffer ("Lookup would require extrapolation
  // 0.5s into the past"): waiting cannot help.
  return error.find("into the past") != std::string::npos ? Readiness::kNever : Readiness::kWait;
}

bool NlocsmNode::start_session(const nlocsm_node::RangeScan& scan) {
  const std::optional<Pose> mount = mount_of(scan.frame_id);
  if (!mount) return false;  // readiness() found it; a buffer cleared since
  try {
    if (slam_) {
      if (slam_->resumed_mount_differs(*mount)) {
        const Pose saved = *slam_->resumed_laser_mount();
        ROS_WARN(
            "nlocsm_node: the resumed session's laser mount (%.3f, %.3f, %.3f) differs from "
            "tf's (%.3f, %.3f, %.3f): the session keeps its own",
            saved.x, saved.y, saved.yaw, mount->x, mount->y, mount->yaw);
      }
      slam_->start(*mount);
    } else {
      localizer_->start(*mount);
    }
  } catch (const std::exception& e) {
    ROS_ERROR("nlocsm_node: cannot start with the laser frame '%s': %s", scan.frame_id.c_str(),
              e.what());
    return false;
  }
  laser_frame_ = scan.frame_id;
  ROS_INFO("nlocsm_node: laser frame '%s' at (%.3f, %.3f, %.3f) in '%s'", scan.frame_id.c_str(),
           mount->x, mount->y, mount->yaw, params_.base_frame.c_str());
  return true;
}

void NlocsmNode::expire(PendingScan p, nlocsm_node::DropReason reason) {
  const bool mount_known =
      laser_frame_ ? p.scan.frame_id == *laser_frame_ : mount_of(p.scan.frame_id).has_value();
  if (!mount_known) {
    drop(p, reason);
    return;
  }
  // Only the odometry is missing (after the last, before the first, or late): the scan still
  // counts, predicted from the previous motion, as nlocsm slam keeps such a scan.
  const std::size_t n = ++counts_.without_odometry;
  if (n <= kLoggedOneByOne) {
    ROS_WARN("nlocsm_node: scan at %.6f processed without odometry: %s (%s -> %s); %zu so far",
             p.scan.stamp.seconds(), nlocsm_node::to_string(reason), params_.odom_frame.c_str(),
             params_.base_frame.c_str(), n);
  } else {
    ROS_WARN_THROTTLE(5.0, "nlocsm_node: %zu scans processed without odometry so far", n);
  }
  process(std::move(p), false);
}

void NlocsmNode::process(PendingScan p, bool with_odometry) {
  const auto ready = SteadyClock::now();
  const nlocsm_node::RangeScan& scan = p.scan;
  if (laser_frame_ && scan.frame_id != *laser_frame_) {
    reject(scan, "frame '" + scan.frame_id + "' is not the laser's ('" + *laser_frame_ +
                     "', whose mount the session took at the first scan)");
    return;
  }
  std::optional<Pose> odometry;
  if (params_.use_odometry && with_odometry) {
    try {
      odometry = to_pose(
          tf_buffer_.lookupTransform(params_.odom_frame, params_.base_frame, p.stamp()).transform);
    } catch (const tf2::TransformException& e) {
      expire(std::move(p), nlocsm_node::DropReason::kNever);  // the buffer was cleared since
      return;
    }
  }
  if (!laser_frame_ && !start_session(scan)) {
    reject(scan, "the session could not start");
    return;
  }

  nlocsm_node::ScanTiming timing;
  timing.stamp = scan.stamp.seconds();
  nlocsm_node::Pose pose;
  nlocsm_node::Covariance covariance{};
  bool has_pose = true;
  std::string state;
  // map -> odom, or map -> base without odometry: what this scan gives of it.
  std::optional<Pose> transform;
  try {
    if (slam_) {
      const nlocsm_node::SlamResult r = slam_->add_scan(scan, odometry);
      transform = params_.use_odometry ? r.map_to_odom : std::optional<Pose>(r.pose);
      timing.index = r.index;
      timing.lag = r.lag;
      timing.node = r.node;
      timing.match_us = static_cast<float>(r.match_us);
      pose = r.pose;
      covariance = r.covariance;
      state = "mapping";
    } else {
      const nlocsm_node::LocalizerResult r = localizer_->add_scan(scan, odometry);
      has_pose = r.has_pose;
      // A scan without odometry has a pose but no map_to_odom: the last one stays.
      if (r.has_pose && (r.map_to_odom || !params_.use_odometry)) {
        last_map_to_odom_ = params_.use_odometry ? r.map_to_odom : std::optional<Pose>(r.pose);
      }
      // The last held pose's transform again: tf users keep a map frame while it is lost.
      transform = last_map_to_odom_;
      timing.index = r.index;
      timing.match_us = static_cast<float>(r.time_us);
      pose = r.pose;
      covariance = r.covariance;
      state = r.state;
    }
  } catch (const std::exception& e) {
    reject(scan, e.what());
    return;
  }
  if (params_.publish_tf && transform) {
    publish_transform(*transform, params_.use_odometry ? params_.odom_frame : params_.base_frame,
                      p.stamp());
  }
  const auto published = SteadyClock::now();
  if (has_pose) publish_pose(pose, covariance, p.stamp());
  ++counts_.processed;
  timing.wait_us = static_cast<float>(microseconds(ready - p.entered));
  timing.process_us = static_cast<float>(microseconds(published - ready));
  timing_.add(timing);
  std::string previous;
  bool had_pose = false;
  {
    std::lock_guard lock(status_mutex_);
    previous = state_;
    had_pose = has_pose_;
    state_ = state;
    has_pose_ = has_pose;
    lag_ = timing.lag;
    recent_latency_us_.push_back(timing.wait_us + timing.process_us);
  }
  // Between tracking and uncertain a corridor flips often: only a pose gained or lost is news.
  if (localizer_ && previous != state && !(had_pose && has_pose)) {
    ROS_INFO("nlocsm_node: %s at scan %zu (%.3f, %.3f, %.3f)", state.c_str(), timing.index, pose.x,
             pose.y, pose.yaw);
  }
}

void NlocsmNode::publish_transform(const Pose& parent_to_child, const std::string& child,
                                   const ros::Time& stamp) {
  geometry_msgs::TransformStamped t;
  t.header.stamp = stamp + ros::Duration(params_.transform_tolerance);
  t.header.frame_id = params_.map_frame;
  t.child_frame_id = child;
  t.transform = to_transform(parent_to_child);
  tf_broadcaster_.sendTransform(t);
}

void NlocsmNode::publish_pose(const Pose& pose, const nlocsm_node::Covariance& covariance,
                              const ros::Time& stamp) {
  geometry_msgs::PoseWithCovarianceStamped msg;
  msg.header.stamp = stamp;
  msg.header.frame_id = params_.map_frame;
  msg.pose.pose = to_pose_msg(pose);
  msg.pose.covariance = to_covariance6(covariance);
  pose_pub_.publish(msg);
}

void NlocsmNode::drop(const PendingScan& p, nlocsm_node::DropReason reason) {
  std::size_t n = 0;
  switch (reason) {
    case nlocsm_node::DropReason::kQueueFull:
      ++counts_.dropped_full;
      break;
    case nlocsm_node::DropReason::kTimeout:
      ++counts_.dropped_timeout;
      break;
    case nlocsm_node::DropReason::kNever:
      ++counts_.dropped_never;
      break;
  }
  n = counts_.dropped();
  const std::string needs = params_.use_odometry ? params_.odom_frame + " -> " +
                                                       params_.base_frame + " -> " + p.scan.frame_id
                                                 : params_.base_frame + " -> " + p.scan.frame_id;
  if (n <= kLoggedOneByOne) {
    ROS_WARN("nlocsm_node: scan at %.6f dropped: %s (%s, waited up to %.2f s); %zu dropped so far",
             p.scan.stamp.seconds(), nlocsm_node::to_string(reason), needs.c_str(),
             waiting_.timeout_s(), n);
  } else {
    ROS_WARN_THROTTLE(5.0, "nlocsm_node: %zu scans dropped so far (the last: %s)", n,
                      nlocsm_node::to_string(reason));
  }
}

void NlocsmNode::reject(const nlocsm_node::RangeScan& scan, const std::string& why) {
  const std::size_t n = ++counts_.rejected;
  if (n <= kLoggedOneByOne) {
    ROS_WARN("nlocsm_node: scan at %.6f (frame '%s', %zu readings) skipped: %s; %zu skipped so far",
             scan.stamp.seconds(), scan.frame_id.c_str(), scan.ranges.size(), why.c_str(), n);
  } else {
    ROS_WARN_THROTTLE(5.0, "nlocsm_node: %zu bad scans skipped so far (the last: %s)", n,
                      why.c_str());
  }
}

// ---- The side queue: map, diagnostics, services ----

void NlocsmNode::on_map_timer(const ros::WallTimerEvent&) {
  const std::size_t processed = counts_.processed;
  if (processed == published_map_at_ || !slam_->started()) return;
  published_map_at_ = processed;
  nlocsm_node::OccupancyGrid grid = slam_->map();
  if (!grid.empty()) publish_map(std::move(grid));
  const std::vector<nlocsm_node::StampedPose> poses = slam_->trajectory();
  nav_msgs::Path path;
  path.header.stamp = poses.empty() ? ros::Time::now() : ros::Time(poses.back().stamp);
  path.header.frame_id = params_.map_frame;
  path.poses.resize(poses.size());
  for (std::size_t k = 0; k < poses.size(); ++k) {
    path.poses[k].header.stamp = ros::Time(poses[k].stamp);
    path.poses[k].header.frame_id = params_.map_frame;
    path.poses[k].pose = to_pose_msg(poses[k].pose);
  }
  trajectory_pub_.publish(path);
}

void NlocsmNode::publish_map(nlocsm_node::OccupancyGrid grid) {
  nav_msgs::OccupancyGrid msg;
  to_occupancy_msg(std::move(grid), ros::Time::now(), params_.map_frame, msg);
  map_metadata_pub_.publish(msg.info);
  map_pub_.publish(msg);
}

void NlocsmNode::on_diagnostics_timer(const ros::WallTimerEvent&) {
  std::string state;
  nlocsm_node::BackEndLag lag;
  std::vector<float> latency;
  {
    std::lock_guard lock(status_mutex_);
    state = state_;
    lag = lag_;
    latency.swap(recent_latency_us_);
  }
  if (slam_) lag = slam_->lag();  // now, not at the last scan
  const std::size_t dropped = counts_.dropped(), rejected = counts_.rejected,
                    without_odometry = counts_.without_odometry;
  diagnostic_msgs::DiagnosticStatus s;
  s.name = ros::this_node::getName();
  s.hardware_id = params_.scan_topic;
  s.level = dropped > 0 || rejected > 0 || without_odometry > 0
                ? diagnostic_msgs::DiagnosticStatus::WARN
                : diagnostic_msgs::DiagnosticStatus::OK;
  char line[256];
  std::snprintf(line, sizeof line,
                "%s: %zu scans (%zu without odometry), %zu dropped, %zu skipped; back end %zu "
                "nodes / %.2f s behind",
                state.c_str(), counts_.processed.load(), without_odometry, dropped, rejected,
                lag.nodes_waiting, lag.seconds_behind);
  s.message = line;
  auto num = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.6g", v);
    return std::string(b);
  };
  s.values = {
      key_value("mode", slam_ ? "slam" : "localization"),
      key_value("state", state),
      key_value("scans_received", std::to_string(counts_.received.load())),
      key_value("scans_processed", std::to_string(counts_.processed.load())),
      key_value("scans_waiting_for_transforms", std::to_string(waiting_count_.load())),
      key_value("scans_dropped", std::to_string(dropped)),
      key_value("dropped_queue_full", std::to_string(counts_.dropped_full.load())),
      key_value("dropped_transform_timeout", std::to_string(counts_.dropped_timeout.load())),
      key_value("dropped_transform_gone", std::to_string(counts_.dropped_never.load())),
      key_value("scans_skipped_bad", std::to_string(rejected)),
      key_value("scans_without_odometry", std::to_string(without_odometry)),
      key_value("back_end_nodes_waiting", std::to_string(lag.nodes_waiting)),
      key_value("back_end_seconds_behind", num(lag.seconds_behind)),
      key_value("latency_p50_ms", num(percentile(latency, 0.5) / 1000.0)),
      key_value("latency_p99_ms", num(percentile(latency, 0.99) / 1000.0))};
  diagnostic_msgs::DiagnosticArray msg;
  msg.header.stamp = ros::Time::now();
  msg.status.push_back(s);
  diagnostics_pub_.publish(msg);
}

bool NlocsmNode::on_save_map(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  return answer("save_map", res, [this] {
    std::string prefix = params_.map_file_prefix;
    pnh_.getParam("map_file_prefix", prefix);  // at call time: set it before calling
    const std::string yaml = prefix + ".yaml";
    if (slam_) {
      slam_->save_map(yaml);
    } else {
      localizer_->save_map(yaml);
    }
    return yaml + " and " + prefix + ".pgm";
  });
}

bool NlocsmNode::on_save_state(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  return answer("save_state", res, [this] {
    std::string path = params_.state_file;
    pnh_.getParam("state_file", path);
    slam_->save_state(path);
    return path;
  });
}

bool NlocsmNode::on_global_localization(std_srvs::Empty::Request&, std_srvs::Empty::Response&) {
  localizer_->relocalise();
  ROS_INFO("nlocsm_node: global localization from the next scan");
  return true;
}

}  // namespace nlocsm_ros1
