#pragma once
// A synthetic run with a mounted laser, written both as a ROS 1 bag and as a Carmen log: the
// office floor and drive of synthetic_carmen_log.hpp, 180-reading scans ray-cast from the laser
// (the robot's true pose times the mount) with range noise, and noisy odometry. The log holds
// the same stamps, readings and angles (the bag's float32 values, printed exactly), odometry and
// mount (ROBOTLASER1's laser pose): nlocsm slam must give both the same trajectory, but for the
// last bits of the odometry's yaw (tf2's quaternion round trip) and of the mount.

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "nlocsm/pose2d.hpp"
#include "nlocsm/sim/polygon_world.hpp"
#include "rosbag_writer.hpp"
#include "synthetic_carmen_log.hpp"

namespace nlocsm::testing {

constexpr double kFirstStamp = 1000.0;  // s
constexpr double kScanPeriod = 0.25;    // s: stamps exact in both formats

struct SyntheticRun {
  Pose2D mount;  ///< the laser in the robot frame
  std::vector<Pose2D> truth;
  std::vector<Pose2D> odometry;  ///< noisy increments chained, odometry frame
  std::vector<double> stamps;
  std::vector<std::vector<float>> ranges;  ///< +inf: no return
};

/// Laser and odometry noise per step as make_log's (synthetic_laser, noisy_step).
inline SyntheticRun make_run(std::uint64_t seed, const Pose2D& mount) {
  const sim::PolygonWorld world = building();
  const sim::LaserModel laser = synthetic_laser();
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  SyntheticRun run;
  run.mount = mount;
  run.truth = drive();
  Pose2D odom;
  for (std::size_t k = 0; k < run.truth.size(); ++k) {
    if (k > 0) odom = (odom * noisy_step(run.truth[k - 1], run.truth[k], gauss, rng)).normalized();
    run.odometry.push_back(odom);
    run.stamps.push_back(kFirstStamp + kScanPeriod * static_cast<double>(k));
    std::vector<float> ranges;
    for (const auto& r : world.simulate_ranges(run.truth[k] * mount, laser, &rng)) {
      ranges.push_back(r ? static_cast<float>(*r) : std::numeric_limits<float>::infinity());
    }
    // A dropout in every scan: the floor is closed, and the log's no-return rule needs the code
    // to occur (else it takes a frequent long reading for it).
    ranges.front() = std::numeric_limits<float>::infinity();
    run.ranges.push_back(std::move(ranges));
  }
  return run;
}

/// ROBOTLASER1 lines with the LaserScan's float32 angles (exactly, so that both formats give
/// the same beam angles), the laser's pose (odometry times mount) and the odometry, the no-return
/// code of the intel log for +inf.
inline std::string carmen_log_text(const SyntheticRun& run) {
  const sim::LaserModel laser = synthetic_laser();
  const auto start = static_cast<double>(static_cast<float>(laser.angle_min));
  const auto step = static_cast<double>(static_cast<float>(laser.angle_increment));
  std::string out = "# synthetic run\n";
  char buf[512];
  for (std::size_t k = 0; k < run.truth.size(); ++k) {
    std::snprintf(buf, sizeof buf, "ROBOTLASER1 0 %.17g %.17g %.17g %.17g 0.01 0 %zu", start,
                  step * static_cast<double>(laser.beams - 1), step, laser.range_max,
                  run.ranges[k].size());
    out += buf;
    for (const float r : run.ranges[k]) {
      std::snprintf(buf, sizeof buf, " %.17g", std::isinf(r) ? kNoReturn : static_cast<double>(r));
      out += buf;
    }
    const Pose2D& o = run.odometry[k];
    const Pose2D l = o * run.mount;
    std::snprintf(buf, sizeof buf,
                  " 0 %.17g %.17g %.17g %.17g %.17g %.17g 0 0 0 0 0 %.17g host %.17g\n", l.x, l.y,
                  l.theta, o.x, o.y, o.theta, run.stamps[k], run.stamps[k]);
    out += buf;
  }
  return out;
}

/// Scan k as a LaserScan in `frame`.
inline bag::LaserScanMessage laser_scan_of(const SyntheticRun& run, std::size_t k,
                                           const std::string& frame) {
  const sim::LaserModel laser = synthetic_laser();
  bag::LaserScanMessage s;
  s.stamp = stamp_of(run.stamps[k]);
  s.frame_id = frame;
  s.angle_min = static_cast<float>(laser.angle_min);
  s.angle_increment = static_cast<float>(laser.angle_increment);
  s.angle_max = static_cast<float>(laser.angle_min + (laser.beams - 1) * laser.angle_increment);
  s.range_min = 0.0f;
  s.range_max = static_cast<float>(laser.range_max);
  s.ranges = run.ranges[k];
  return s;
}

/// The run as a robot records it: the mount base_link -> laser on /tf_static, the odometry
/// odom -> base_link on /tf and as nav_msgs/Odometry on /odom at every scan's stamp, each scan
/// on /scan; recorded at their stamps.
inline std::vector<BagRecord> bag_records(const SyntheticRun& run) {
  std::vector<BagRecord> records;
  const bag::Stamp first = stamp_of(run.stamps.front());
  records.push_back({"/tf_static", first,
                     TfRecord{{planar_transform(first, "base_link", "laser", run.mount.x,
                                                run.mount.y, run.mount.theta)}}});
  for (std::size_t k = 0; k < run.truth.size(); ++k) {
    const bag::Stamp s = stamp_of(run.stamps[k]);
    const Pose2D& o = run.odometry[k];
    const bag::TransformMessage t = planar_transform(s, "odom", "base_link", o.x, o.y, o.theta);
    records.push_back({"/tf", s, TfRecord{{t}}});
    records.push_back({"/odom", s, OdometryRecord{t}});
    records.push_back({"/scan", s, laser_scan_of(run, k, "laser")});
  }
  return records;
}

}  // namespace nlocsm::testing
