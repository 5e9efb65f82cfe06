#include "nlocsm_node/localizer_session.hpp"

#include <mutex>
#include <stdexcept>
#include <utility>

#include "conversions.hpp"
#include "nlocsm/io/localizer_config_io.hpp"
#include "nlocsm/io/map_io.hpp"
#include "nlocsm/localization/localizer.hpp"

namespace nlocsm_node {

namespace loc = nlocsm::localization;

struct LocalizerSession::Impl {
  loc::LocalizerConfig config;
  std::string map_name;
  nlocsm::ProbabilityGrid grid;  // until start() hands it to the Localizer
  OccupancyGrid occupancy;
  mutable std::mutex mutex;
  std::unique_ptr<loc::Localizer> localizer;
  // What was asked before start(): applied to the Localizer when it exists.
  std::optional<nlocsm::Pose2D> pose_before_start;
};

LocalizerSession::LocalizerSession(const LocalizerSessionOptions& o)
    : impl_(std::make_unique<Impl>()) {
  if (o.map_yaml.empty() == o.map_state.empty()) {
    throw std::runtime_error("localization needs a map: a map_server YAML or a saved state (one)");
  }
  if (!o.config_file.empty()) impl_->config = nlocsm::io::read_localizer_config(o.config_file);
  impl_->map_name = o.map_yaml.empty() ? o.map_state : o.map_yaml;
  impl_->grid = o.map_yaml.empty() ? nlocsm::io::map_of_slam_state(o.map_state)
                                   : nlocsm::io::load_map(o.map_yaml);
  impl_->occupancy = to_occupancy_grid(impl_->grid);
}

LocalizerSession::~LocalizerSession() = default;

void LocalizerSession::start(const Pose& laser_mount) {
  std::lock_guard lock(impl_->mutex);
  if (impl_->localizer) throw std::logic_error("localizer session: started twice");
  try {
    impl_->localizer = std::make_unique<loc::Localizer>(std::move(impl_->grid), impl_->config,
                                                        to_pose2d(laser_mount));
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(impl_->map_name + ": " + e.what());
  }
  impl_->grid = {};
  if (impl_->pose_before_start) impl_->localizer->set_pose(*impl_->pose_before_start);
}

bool LocalizerSession::started() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->localizer != nullptr;
}

void LocalizerSession::set_pose(const Pose& pose) {
  std::lock_guard lock(impl_->mutex);
  if (impl_->localizer) {
    impl_->localizer->set_pose(to_pose2d(pose));
    return;
  }
  // The Localizer's own check, before there is one.
  const nlocsm::Pose2D p = to_pose2d(pose);
  if (!loc::usable_pose(p))
    throw std::invalid_argument("the pose is not finite or more than 1e6 m off");
  impl_->pose_before_start = p;
}

void LocalizerSession::relocalise() {
  std::lock_guard lock(impl_->mutex);
  if (impl_->localizer) {
    impl_->localizer->relocalise();
  } else {
    impl_->pose_before_start.reset();  // a new Localizer starts with a global localisation
  }
}

LocalizerResult LocalizerSession::add_scan(const RangeScan& scan,
                                           const std::optional<Pose>& odometry) {
  // Outside the lock (the config is set once, before the threads).
  const nlocsm::slam::SlamScan in = to_slam_scan(scan, impl_->config.range, odometry);
  std::lock_guard lock(impl_->mutex);
  if (!impl_->localizer) throw std::logic_error("localizer session: add_scan before start");
  const loc::LocalizerUpdate u = impl_->localizer->add_scan(in);
  LocalizerResult r;
  r.index = u.index;
  r.state = loc::to_string(u.state);
  r.has_pose =
      u.state == loc::LocalizationState::kTracking || u.state == loc::LocalizationState::kUncertain;
  r.pose = to_pose(u.pose);
  r.covariance = to_covariance(u.covariance);
  if (u.map_to_odom) r.map_to_odom = to_pose(*u.map_to_odom);
  r.time_us = u.time_us;
  return r;
}

const OccupancyGrid& LocalizerSession::map() const {
  return impl_->occupancy;
}

void LocalizerSession::save_map(const std::string& yaml_path) const {
  std::lock_guard lock(impl_->mutex);  // the grid moves into the Localizer at start()
  nlocsm::io::save_map(impl_->localizer ? impl_->localizer->map() : impl_->grid, yaml_path);
}

}  // namespace nlocsm_node
