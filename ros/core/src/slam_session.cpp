#include "nlocsm_node/slam_session.hpp"

#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <utility>

#include "conversions.hpp"
#include "nlocsm/io/carmen_slam.hpp"
#include "nlocsm/io/map_io.hpp"
#include "nlocsm/io/slam_config_io.hpp"
#include "nlocsm/io/slam_state_io.hpp"
#include "nlocsm/slam/slam.hpp"

namespace nlocsm_node {

struct SlamSession::Impl {
  std::optional<nlocsm::slam::SlamConfig> config;  // the file's; none: defaults or the state's
  std::optional<nlocsm::slam::SlamState> resume;
  // Set once by start() on the scan path, read by the other threads: the pointer under a lock,
  // the Slam itself locks its calls.
  mutable std::mutex mutex;
  std::shared_ptr<nlocsm::slam::Slam> slam;

  std::shared_ptr<nlocsm::slam::Slam> get() const {
    std::lock_guard lock(mutex);
    return slam;
  }
};

SlamSession::SlamSession(const SlamSessionOptions& o) : impl_(std::make_unique<Impl>()) {
  if (!o.config_file.empty()) impl_->config = nlocsm::io::read_slam_config(o.config_file);
  if (!o.resume_state.empty()) impl_->resume = nlocsm::io::read_slam_state(o.resume_state);
}

SlamSession::~SlamSession() = default;

std::optional<Pose> SlamSession::resumed_laser_mount() const {
  if (!impl_->resume) return std::nullopt;
  return to_pose(impl_->resume->laser_mount);
}

bool SlamSession::resumed_mount_differs(const Pose& mount) const {
  return impl_->resume && !nlocsm::near(impl_->resume->laser_mount, to_pose2d(mount), 1e-3);
}

void SlamSession::start(const Pose& laser_mount) {
  std::shared_ptr<nlocsm::slam::Slam> slam;
  if (impl_->resume) {
    slam = std::make_shared<nlocsm::slam::Slam>(*impl_->resume, impl_->config);
    impl_->resume.reset();  // its submaps now live in the Slam
  } else {
    slam = std::make_shared<nlocsm::slam::Slam>(impl_->config.value_or(nlocsm::slam::SlamConfig{}),
                                                to_pose2d(laser_mount));
  }
  std::lock_guard lock(impl_->mutex);
  if (impl_->slam) throw std::logic_error("slam session: started twice");
  impl_->slam = std::move(slam);
}

bool SlamSession::started() const {
  return impl_->get() != nullptr;
}

SlamResult SlamSession::add_scan(const RangeScan& scan, const std::optional<Pose>& odometry) {
  const auto slam = impl_->get();
  if (!slam) throw std::logic_error("slam session: add_scan before start");
  const nlocsm::slam::SlamUpdate u =
      slam->add_scan(to_slam_scan(scan, slam->config().range, odometry));
  SlamResult r;
  r.index = u.index;
  r.pose = to_pose(u.pose);
  r.covariance = to_covariance(u.covariance);
  if (u.map_to_odom) r.map_to_odom = to_pose(*u.map_to_odom);
  r.node = u.node;
  r.match_us = u.match_us;
  r.lag = {u.lag.nodes_waiting, u.lag.seconds_behind};
  return r;
}

OccupancyGrid SlamSession::map() const {
  const auto slam = impl_->get();
  if (!slam) return {};
  return to_occupancy_grid(slam->map());
}

std::vector<StampedPose> SlamSession::trajectory() const {
  const auto slam = impl_->get();
  std::vector<StampedPose> out;
  if (!slam) return out;
  const auto poses = slam->trajectory();
  out.reserve(poses.size());
  for (const auto& p : poses) out.push_back({p.stamp, to_pose(p.pose)});
  return out;
}

BackEndLag SlamSession::lag() const {
  const auto slam = impl_->get();
  if (!slam) return {};
  const auto l = slam->lag();
  return {l.nodes_waiting, l.seconds_behind};
}

SlamCounts SlamSession::counts() const {
  const auto slam = impl_->get();
  if (!slam) return {};
  const nlocsm::slam::SlamStats s = slam->stats();
  SlamCounts c;
  c.scans = s.scans;
  c.nodes = s.nodes;
  c.stamps_backwards = s.stamps_backwards;
  c.nodes_refused = s.back_end.nodes_refused;
  c.max_nodes_waiting = s.back_end.max_nodes_waiting;
  c.max_seconds_behind = s.back_end.max_seconds_behind;
  return c;
}

void SlamSession::save_map(const std::string& yaml_path) const {
  const auto slam = impl_->get();
  if (!slam) throw std::runtime_error("no map yet: no scan has been processed");
  const nlocsm::ProbabilityGrid map = slam->map();
  if (map.empty()) throw std::runtime_error("no map yet: no scan had a valid reading");
  nlocsm::io::save_map(map, yaml_path);
}

void SlamSession::save_state(const std::string& path) const {
  const auto slam = impl_->get();
  if (!slam) throw std::runtime_error("nothing to save: no scan has been processed");
  nlocsm::io::save_slam(*slam, path);
}

void SlamSession::write_trajectory(const std::string& path) const {
  std::vector<double> stamps;
  std::vector<nlocsm::Pose2D> poses;
  if (const auto slam = impl_->get()) {
    for (const auto& p : slam->trajectory()) {
      stamps.push_back(p.stamp);
      poses.push_back(p.pose);
    }
  }
  nlocsm::io::write_stamped_trajectory(path, stamps, poses);
}

void SlamSession::finish() {
  if (const auto slam = impl_->get()) slam->finish();
}

}  // namespace nlocsm_node
