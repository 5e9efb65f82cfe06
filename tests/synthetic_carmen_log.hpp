#pragma once
// A Carmen log written by the tests themselves: a robot driven through a building made of walls
// (24 m x 14 m: a corridor, offices with doorways, boxes), ray-cast 180-reading FLASER scans with
// range noise, and noisy odometry in one of the styles real logs use.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "nlocsm/pose2d.hpp"
#include "nlocsm/sim/polygon_world.hpp"
#include "nlocsm/sim/robot_run.hpp"

namespace nlocsm::testing {

constexpr double kPi = 3.14159265358979323846;
constexpr double kNoReturn = 81.83;   // the intel log's code
constexpr double kRangeSigma = 0.01;  // m

// The office floor of sim::office_floor().
inline sim::PolygonWorld building() { return sim::office_floor(); }

// Poses up to 0.3 m and 12 degrees apart (the keyframe spacing of the shared logs) along the
// office loop through the corridor and two offices: turn on the spot, then drive. The first
// scan faces the west wall: a map that starts with a scan down the corridor alone leaves the
// first steps' x to the distant doorways.
inline std::vector<Pose2D> drive() {
  std::vector<Eigen::Vector2d> waypoints = sim::office_loop();
  waypoints.pop_back();  // one loop, ending beside the start
  return sim::drive(waypoints, kPi, 0.3, 12.0 * kPi / 180);
}

// The laser of the synthetic logs and runs: 180 readings over half a turn, 30 m, kRangeSigma.
inline sim::LaserModel synthetic_laser() {
  sim::LaserModel laser;
  laser.beams = 180;
  laser.angle_min = -kPi / 2;
  laser.angle_increment = kPi / 180;
  laser.range_max = 30.0;
  laser.noise_sigma = kRangeSigma;
  return laser;
}

// The odometry's increment from `from` to `to`, with noise (sigma): 1 cm + 5 % of the distance,
// 0.5 degree + 5 % of the turn; three draws of `gauss`, for x, y and theta in that order.
inline Pose2D noisy_step(const Pose2D& from, const Pose2D& to,
                         std::normal_distribution<double>& gauss, std::mt19937_64& rng) {
  const Pose2D inc = from.inverse() * to;
  const double d = std::hypot(inc.x, inc.y), r = std::abs(inc.theta);
  const double st = 0.01 + 0.05 * d, sr = 0.5 * kPi / 180 + 0.05 * r;
  return {inc.x + st * gauss(rng), inc.y + st * gauss(rng), inc.theta + sr * gauss(rng)};
}

enum class OdometryStyle {
  kScanFields,  // odometry in the FLASER odom fields
  kOdomChain,   // as the shared corrected logs: odom fields copy the pose, ODOM restarts there
  kNone,        // odom fields constant, no ODOM
};

struct SyntheticLog {
  std::string text;
  std::vector<Pose2D> truth;
  std::vector<Pose2D> odometry;  // the odometry's own trajectory (noisy increments chained)
};

// Odometry noise per step: noisy_step's.
inline SyntheticLog make_log(OdometryStyle style, std::uint64_t seed) {
  const sim::PolygonWorld world = building();
  const sim::LaserModel laser = synthetic_laser();
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  SyntheticLog log;
  log.truth = drive();
  std::ostringstream out;
  out.precision(9);
  out << "# synthetic log\nPARAM robot_frontlaser_offset 0.0 nohost 0\n";
  Pose2D odom;
  for (std::size_t k = 0; k < log.truth.size(); ++k) {
    if (k > 0) {
      const Pose2D noisy = noisy_step(log.truth[k - 1], log.truth[k], gauss, rng);
      const Pose2D next = (odom * noisy).normalized();
      if (style == OdometryStyle::kOdomChain) {
        // Restart at the previous scan's corrected pose, then integrate in two messages.
        const Pose2D start = log.truth[k - 1];
        const Pose2D half{noisy.x / 2, noisy.y / 2, noisy.theta / 2};
        for (const Pose2D& p : {start, (start * half).normalized(), (start * noisy).normalized()}) {
          out << "ODOM " << p.x << " " << p.y << " " << p.theta << " 0 0 0 " << k << " host " << k
              << "\n";
        }
      }
      odom = next;
    }
    log.odometry.push_back(odom);
    const Pose2D& t = log.truth[k];
    const auto ranges = world.simulate_ranges(t, laser, &rng);
    out << "FLASER " << ranges.size();
    for (const auto& r : ranges) out << " " << (r ? *r : kNoReturn);
    Pose2D fields = odom;
    if (style == OdometryStyle::kOdomChain) fields = t;
    if (style == OdometryStyle::kNone) fields = {};
    out << " " << t.x << " " << t.y << " " << t.theta << " " << fields.x << " " << fields.y << " "
        << fields.theta << " " << static_cast<double>(k) + 0.5 << " host "
        << static_cast<double>(k) + 0.5 << "\n";
  }
  log.text = out.str();
  return log;
}

}  // namespace nlocsm::testing
