#pragma once
// Target "carmen_log": a Carmen log's text, then what nlocsm slam makes of it: the no-return
// code, odometry increments, the laser mount and each scan's points. A bad line is a problem
// of the log, never an exception; every number that comes out is finite.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "fuzz_checks.hpp"
#include "fuzz_input.hpp"
#include "nlocsm/io/carmen_log.hpp"
#include "nlocsm/io/carmen_slam.hpp"

namespace nlocsm::fuzz {

inline void check_points(const PointScan& points, std::size_t readings) {
  check(points.size() <= readings, "carmen points: more points than readings");
  for (const auto& p : points) check(p.allFinite(), "carmen points: a non-finite point");
}

inline int fuzz_carmen_log(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(as_text(data, size));
  io::CarmenLog log;
  must_not_throw("parse_carmen_log", [&] { log = io::parse_carmen_log(in, "log"); });
  check(log.odom_between.size() == log.scans.size(), "carmen: odom_between is not per scan");
  for (const auto& problem : log.problems) {
    check(problem.rfind("log:", 0) == 0, "carmen: a problem that does not name the log");
  }
  for (const auto& s : log.scans) {
    check(s.line >= 1 && static_cast<std::size_t>(s.line) <= log.lines, "carmen: bad line number");
    check(std::isfinite(s.angle_min) && std::isfinite(s.angle_increment) &&
              std::isfinite(s.max_range) && std::isfinite(s.timestamp),
          "carmen: a scan with a non-finite field");
    check(s.odometry.is_finite() && normalized_angle(s.odometry.theta),
          "carmen: a scan's odometry is not finite and normalised");
    if (s.laser_mount) {
      check(s.laser_mount->is_finite() && normalized_angle(s.laser_mount->theta),
            "carmen: a laser mount that is not finite and normalised");
    }
    for (const double r : s.ranges) check(std::isfinite(r), "carmen: a non-finite range");
  }
  for (const auto& chain : log.odom_between) {
    for (const auto& p : chain) check(p.is_finite(), "carmen: a non-finite ODOM pose");
  }

  const double no_return = io::carmen_no_return_threshold(log);
  check(!std::isnan(no_return), "carmen_no_return_threshold is NaN");
  const io::CarmenOdometry odometry = io::carmen_odometry(log);
  check(odometry.increments.size() == log.scans.size(), "carmen_odometry: not one per scan");
  check(odometry.increments.empty() || !odometry.increments.front(),
        "carmen_odometry: the first scan has an increment");
  check(odometry.source == "ODOM chain" || odometry.source == "scan odometry fields" ||
            odometry.source == "none",
        "carmen_odometry: unknown source");
  for (const auto& inc : odometry.increments) {
    if (inc) {
      check(inc->is_finite() && normalized_angle(inc->theta),
            "carmen_odometry: an increment that is not finite and normalised");
    }
  }
  const Pose2D mount = io::carmen_laser_mount(log);
  check(mount.is_finite() && normalized_angle(mount.theta), "carmen_laser_mount: not finite");

  // The ranges nlocsm slam uses, and every reading.
  const slam::SlamConfig config;
  for (const auto& s : log.scans) {
    check_points(
        io::carmen_points(s, config.range.min_range_m, config.range.max_range_m, no_return),
        s.ranges.size());
    check_points(io::carmen_points(s, 0.0, INFINITY, INFINITY), s.ranges.size());
  }
  for (const bool use_odometry : {true, false}) {
    const io::CarmenSlamInput input = io::carmen_slam_input(log, config, use_odometry);
    check(input.scans.size() == log.scans.size() && input.timestamps.size() == log.scans.size(),
          "carmen_slam_input: not one input per scan");
    check(input.laser_mount.is_finite(), "carmen_slam_input: a non-finite laser mount");
    for (std::size_t i = 0; i < input.scans.size(); ++i) {
      check_points(input.scans[i].points, log.scans[i].ranges.size());
      if (input.scans[i].odometry) {
        check(input.scans[i].odometry->is_finite(), "carmen_slam_input: non-finite odometry");
      }
    }
  }
  return 0;
}

}  // namespace nlocsm::fuzz
