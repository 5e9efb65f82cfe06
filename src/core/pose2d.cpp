#include "nlocsm/pose2d.hpp"

#include <cmath>
#include <numbers>

namespace nlocsm {

double normalize_angle(double a) {
  if (!std::isfinite(a)) return a;
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  double r = std::remainder(a, kTwoPi);  // in [-pi, pi]
  if (r <= -std::numbers::pi) r += kTwoPi;
  return r;
}

Pose2D Pose2D::operator*(const Pose2D& o) const {
  const double c = std::cos(theta), s = std::sin(theta);
  return {x + c * o.x - s * o.y, y + s * o.x + c * o.y, normalize_angle(theta + o.theta)};
}

Pose2D Pose2D::inverse() const {
  const double c = std::cos(theta), s = std::sin(theta);
  return {-c * x - s * y, s * x - c * y, normalize_angle(-theta)};
}

Eigen::Vector2d Pose2D::transform(const Eigen::Vector2d& p) const {
  const double c = std::cos(theta), s = std::sin(theta);
  return {c * p.x() - s * p.y() + x, s * p.x() + c * p.y() + y};
}

bool Pose2D::is_finite() const {
  return std::isfinite(x) && std::isfinite(y) && std::isfinite(theta);
}

bool near(const Pose2D& a, const Pose2D& b, double tolerance) {
  return std::abs(a.x - b.x) <= tolerance && std::abs(a.y - b.y) <= tolerance &&
         std::abs(normalize_angle(a.theta - b.theta)) <= tolerance;
}

}  // namespace nlocsm
