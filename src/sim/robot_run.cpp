#include "nlocsm/sim/robot_run.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace nlocsm::sim {
namespace {

// Steps of at most `top` that speed up and slow down over `total` (their sum).
std::vector<double> ramp(double total, double top) {
  std::vector<double> steps;
  const double a = top / 3, b = 2 * top / 3;
  if (total <= 2 * (a + b)) {
    const int n = std::max(1, static_cast<int>(std::ceil(total / a)));
    steps.assign(static_cast<std::size_t>(n), total / n);
    return steps;
  }
  const double middle = total - 2 * (a + b);
  const int n = static_cast<int>(std::ceil(middle / top));
  steps = {a, b};
  for (int k = 0; k < n; ++k) steps.push_back(middle / n);
  steps.push_back(b);
  steps.push_back(a);
  return steps;
}

}  // namespace

PolygonWorld office_floor() {
  PolygonWorld w;
  w.add_rectangle({0, 0}, {24, 14});
  for (double x = 0; x < 24; x += 4) {
    w.add_wall({x, 9}, {x + 1.5, 9});  // offices north of the corridor, 2.5 m doorways
    w.add_wall({x, 5}, {x + 1.5, 5});  // and south
    if (x > 0) {
      w.add_wall({x, 9}, {x, 14});
      w.add_wall({x, 0}, {x, 5});
    }
  }
  w.add_box({6, 11.5}, {0.8, 0.6}, 0.3);
  w.add_box({14, 2.5}, {1.0, 0.5}, -0.4);
  w.add_box({21, 11}, {0.6, 0.6}, 0.8);
  return w;
}

LaserModel half_circle_laser(double range_max, double noise_sigma) {
  LaserModel laser;
  laser.beams = 180;
  laser.angle_min = -std::numbers::pi / 2;
  laser.angle_increment = std::numbers::pi / 180;
  laser.range_max = range_max;
  laser.noise_sigma = noise_sigma;
  return laser;
}

std::vector<Eigen::Vector2d> office_loop() {
  return {{3, 7},       {10, 7},    {10.75, 11.5}, {10.75, 7}, {18, 7},
          {18.75, 2.5}, {18.75, 7}, {22, 7},       {22, 7.5},  {3, 7.5}, {3, 7}};
}

std::vector<Pose2D> drive(const std::vector<Eigen::Vector2d>& waypoints, double start_heading,
                          double max_step_m, double max_turn_rad) {
  double heading = start_heading;
  std::vector<Pose2D> poses = {{waypoints[0].x(), waypoints[0].y(), heading}};
  for (std::size_t k = 0; k + 1 < waypoints.size(); ++k) {
    const Eigen::Vector2d a = waypoints[k], b = waypoints[k + 1];
    if ((b - a).norm() < 1e-9) continue;
    const double turn = normalize_angle(std::atan2(b.y() - a.y(), b.x() - a.x()) - heading);
    if (std::abs(turn) > 1e-9) {
      for (double step : ramp(std::abs(turn), max_turn_rad)) {
        heading = normalize_angle(heading + std::copysign(step, turn));
        poses.push_back({a.x(), a.y(), heading});
      }
    }
    double done = 0.0;
    const double length = (b - a).norm();
    for (double step : ramp(length, max_step_m)) {
      done += step;
      const Eigen::Vector2d p = a + (b - a) * (done / length);
      poses.push_back({p.x(), p.y(), heading});
    }
  }
  return poses;
}

std::vector<Pose2D> noisy_odometry(const std::vector<Pose2D>& truth, const OdometryNoise& n,
                                   std::mt19937_64& rng) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::vector<Pose2D> odom;
  if (truth.empty()) return odom;
  odom.push_back(truth.front());
  for (std::size_t k = 1; k < truth.size(); ++k) {
    const Pose2D inc = truth[k - 1].inverse() * truth[k];
    const double d = std::hypot(inc.x, inc.y), r = std::abs(inc.theta);
    const double st = n.translation_sigma_m + n.translation_fraction * d;
    const double sr = n.rotation_sigma_rad + n.rotation_fraction * r;
    const Pose2D noisy{inc.x + st * gauss(rng), inc.y + st * gauss(rng),
                       inc.theta + sr * gauss(rng) + n.heading_bias_per_m * d};
    odom.push_back((odom.back() * noisy).normalized());
  }
  return odom;
}

}  // namespace nlocsm::sim
