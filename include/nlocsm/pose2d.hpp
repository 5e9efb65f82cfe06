#pragma once
// A rigid 2D pose (SE(2)): translation in metres, heading in radians.

#include <Eigen/Core>

namespace nlocsm {

/// Wraps an angle to (-pi, pi]. Non-finite input is returned unchanged so callers can detect it.
double normalize_angle(double a);

struct Pose2D {
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;

  /// this (+) other: `other` expressed in this frame, mapped to the parent frame.
  Pose2D operator*(const Pose2D& other) const;
  Pose2D inverse() const;
  /// Maps a point from this pose's frame into the parent frame (eq. 1 of the paper).
  Eigen::Vector2d transform(const Eigen::Vector2d& p) const;
  Pose2D normalized() const { return {x, y, normalize_angle(theta)}; }
  bool is_finite() const;
};

/// Whether x, y and the heading (the difference wrapped to (-pi, pi]) each differ by at most
/// `tolerance` (metres and radians); false when a difference is NaN.
bool near(const Pose2D& a, const Pose2D& b, double tolerance);

}  // namespace nlocsm
