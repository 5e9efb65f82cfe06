#pragma once
// Scans at the sensor's rate for the streaming SLAM tests: the office floor of sim::office_floor,
// driven with small steps (5 cm, 2 degrees: 10 Hz at 0.5 m/s), ray-cast 180-beam scans with
// range noise, odometry poses with wheel errors, stamps 0.1 s apart. Stops and repeated loops
// are the caller's: segments are concatenated.

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "nlocsm/pose2d.hpp"
#include "nlocsm/sim/robot_run.hpp"
#include "nlocsm/slam/slam.hpp"

namespace nlocsm::testing {

struct Stream {
  std::vector<Pose2D> truth;
  std::vector<Pose2D> odometry;  // the odometry frame starts at the first truth pose
  std::vector<double> stamps;
};

inline sim::LaserModel stream_laser() { return sim::half_circle_laser(30.0, 0.01); }

// `loops` times round the office loop, then `still` scans standing at the start, then
// `loops_after` loops more.
inline Stream office_stream(int loops, int still, int loops_after, std::uint64_t seed,
                            double step_m = 0.05, double turn_rad = 2.0 * M_PI / 180) {
  Stream s;
  const auto waypoints = sim::office_loop();
  auto add_loops = [&](int n) {
    for (int k = 0; k < n; ++k) {
      const auto poses = sim::drive(waypoints, s.truth.empty() ? M_PI : s.truth.back().theta,
                                    step_m, turn_rad);
      // Each loop's first pose is the last one's end: skip it after the first.
      s.truth.insert(s.truth.end(), poses.begin() + (s.truth.empty() ? 0 : 1), poses.end());
    }
  };
  add_loops(loops);
  if (s.truth.empty()) s.truth.push_back({waypoints[0].x(), waypoints[0].y(), M_PI});
  for (int k = 0; k < still; ++k) s.truth.push_back(s.truth.back());
  add_loops(loops_after);
  std::mt19937_64 rng(seed);
  sim::OdometryNoise noise;
  noise.heading_bias_per_m = 0.002;
  s.odometry = sim::noisy_odometry(s.truth, noise, rng);
  for (std::size_t k = 0; k < s.truth.size(); ++k) s.stamps.push_back(0.1 * static_cast<double>(k));
  return s;
}

// Scan k of the stream (ray-cast now: a long stream is not held in memory).
inline slam::SlamScan stream_scan(const Stream& s, std::size_t k, const sim::PolygonWorld& world,
                                  std::mt19937_64& rng) {
  static const sim::LaserModel laser = stream_laser();
  return {s.stamps[k], world.simulate_scan(s.truth[k], laser, &rng), s.odometry[k]};
}

}  // namespace nlocsm::testing
