#include "nlocsm/slam/slam_front_end.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>

namespace nlocsm::slam {

const char* to_string(ScanOutcome o) {
  switch (o) {
    case ScanOutcome::kFirst:
      return "first";
    case ScanOutcome::kMatched:
      return "matched";
    case ScanOutcome::kDegenerate:
      return "degenerate";
    case ScanOutcome::kNoPoints:
      return "no_points";
    case ScanOutcome::kFailed:
      return "failed";
  }
  return "unknown";
}

SlamFrontEnd::SlamFrontEnd(const SlamConfig& config, const Pose2D& laser_mount)
    : config_(validated(config)),
      laser_mount_(laser_mount),
      table_(config.grid),
      matcher_(config.match) {}

Eigen::Vector2d SlamFrontEnd::to_world(const Pose2D& pose, const PointScan& sensor_points,
                                       PointScan& world) const {
  const Pose2D sensor = pose * laser_mount_;
  world.clear();
  for (const auto& p : sensor_points) world.push_back(sensor.transform(p));
  return {sensor.x, sensor.y};
}

void SlamFrontEnd::insert(const Pose2D& pose, const PointScan& sensor_points, ScanResult& r) {
  // Two active submaps: a new one every scans_per_submap scans; the older one is finished
  // (dropped from matching, handed out for loop closure) when it has twice that many.
  const int n = config_.submaps.scans_per_submap;
  if (active_.empty() || active_.back()->scans() >= n) {
    active_.push_back(std::make_shared<Submap>(config_.grid, config_.match, table_));
    ++submaps_started_;
  }
  const Eigen::Vector2d origin = to_world(pose, sensor_points, world_points_);
  for (auto& s : active_) s->insert(origin, world_points_);
  r.submap_count = static_cast<int>(active_.size());
  r.submap_first = static_cast<int>(submaps_started_) - r.submap_count;
  if (active_.size() > 1 && active_.front()->scans() >= 2 * n) {
    r.finished_submap = std::move(active_.front());
    r.finished_submap_id = r.submap_first;
    active_.pop_front();
  }
}

ScanResult SlamFrontEnd::add_scan(const ScanInput& scan) {
  ScanResult r;
  // Only finite points count (a caller's NaN is no reading).
  PointScan points;
  points.reserve(scan.points.size());
  for (const auto& p : scan.points) {
    if (p.allFinite()) points.push_back(p);
  }
  if (!poses_.empty()) {
    const Prediction pred = predict(poses_.back(), scan.odometry, last_motion_, config_.window);
    r.pose = r.predicted = pred.pose;
    r.odometry_rejected = pred.odometry_rejected;
    if (active_.empty()) {
      // No map yet: this scan starts it where the prediction puts it.
      r.outcome = points.empty() ? ScanOutcome::kNoPoints : ScanOutcome::kFirst;
    } else if (points.empty()) {
      r.outcome = ScanOutcome::kNoPoints;
    } else {
      match(points, pred, r);
    }
    last_motion_ = (poses_.back().inverse() * r.pose).normalized();
  } else {
    // The first scan: at the origin; it starts the map when it has points.
    r.outcome = points.empty() ? ScanOutcome::kNoPoints : ScanOutcome::kFirst;
  }
  poses_.push_back(r.pose);
  if (!points.empty()) insert(r.pose, points, r);
  scans_.push_back(std::move(points));
  return r;
}

void SlamFrontEnd::match(const PointScan& points, const Prediction& pred, ScanResult& r) {
  // The matcher works on robot poses: points in the robot frame.
  PointScan in_robot;
  in_robot.reserve(points.size());
  for (const auto& p : points) in_robot.push_back(laser_mount_.transform(p));
  auto usable = [](const MatchResult& m) {
    return m.status == MatchStatus::kOk || m.status == MatchStatus::kDegenerate;
  };
  matcher_.set_window(pred.window);
  const auto t0 = std::chrono::steady_clock::now();
  r.match = matcher_.match(active_.front()->match_map(), in_robot, pred.pose);
  if (config_.window.refine_prediction && usable(r.match)) {
    // Gauss-Newton from the prediction itself; the better fit to the map wins.
    matcher_.set_window(SearchWindow{0.0, 0.0, pred.window.angular_step_rad});
    MatchResult alt = matcher_.match(active_.front()->match_map(), in_robot, pred.pose);
    if (usable(alt) && alt.score > r.match.score) r.match = alt;
  }
  r.match_us =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  if (usable(r.match)) {
    r.pose = r.match.pose;
    r.outcome =
        r.match.status == MatchStatus::kOk ? ScanOutcome::kMatched : ScanOutcome::kDegenerate;
  } else {
    r.outcome = ScanOutcome::kFailed;
  }
}

ProbabilityGrid SlamFrontEnd::render_map() const {
  return render_map(poses_);
}

ProbabilityGrid SlamFrontEnd::render_map(const std::vector<Pose2D>& poses) const {
  if (poses.size() != scans_.size())
    throw std::invalid_argument("render_map: one pose per scan is needed");
  // Two passes: the extent of every scan first, so that the grid is allocated once and fits
  // the observed area exactly.
  Submap all(config_.grid, config_.match, table_, Submap::Levels::kMapOnly);
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(INFINITY), hi = -lo;
  PointScan world;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    if (scans_[k].empty()) continue;
    const Eigen::Vector2d origin = to_world(poses[k], scans_[k], world);
    lo = lo.cwiseMin(origin);
    hi = hi.cwiseMax(origin);
    for (const auto& p : world) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
  all.reserve(lo, hi);
  for (std::size_t k = 0; k < poses.size(); ++k) {
    if (scans_[k].empty()) continue;
    all.insert(to_world(poses[k], scans_[k], world), world);
  }
  return all.probability_grid();
}

}  // namespace nlocsm::slam
