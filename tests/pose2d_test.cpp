#include "nlocsm/pose2d.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include <gtest/gtest.h>

namespace nlocsm {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(NormalizeAngle, WrapsIntoHalfOpenInterval) {
  EXPECT_DOUBLE_EQ(normalize_angle(0.0), 0.0);
  EXPECT_DOUBLE_EQ(normalize_angle(kPi), kPi);
  EXPECT_DOUBLE_EQ(normalize_angle(-kPi), kPi);  // (-pi, pi]
  EXPECT_NEAR(normalize_angle(3.0 * kPi), kPi, 1e-12);
  EXPECT_NEAR(normalize_angle(2.0 * kPi + 0.1), 0.1, 1e-12);
  EXPECT_NEAR(normalize_angle(-2.0 * kPi - 0.1), -0.1, 1e-12);
  // The synth-bad case: 100 rad is -0.5310 rad.
  EXPECT_NEAR(normalize_angle(100.0), 100.0 - 16.0 * 2.0 * kPi, 1e-12);
  EXPECT_NEAR(normalize_angle(100.0), -0.5310, 1e-4);
}

TEST(NormalizeAngle, LeavesNonFiniteForTheCallerToSee) {
  EXPECT_TRUE(std::isnan(normalize_angle(std::numeric_limits<double>::quiet_NaN())));
  EXPECT_TRUE(std::isinf(normalize_angle(std::numeric_limits<double>::infinity())));
}

TEST(Pose2D, ComposeWithInverseIsIdentity) {
  const Pose2D a{1.5, -2.0, 2.8};
  const Pose2D id = a * a.inverse();
  EXPECT_NEAR(id.x, 0.0, 1e-12);
  EXPECT_NEAR(id.y, 0.0, 1e-12);
  EXPECT_NEAR(id.theta, 0.0, 1e-12);
  const Pose2D id2 = a.inverse() * a;
  EXPECT_NEAR(id2.x, 0.0, 1e-12);
  EXPECT_NEAR(id2.y, 0.0, 1e-12);
}

TEST(Pose2D, ComposeMatchesTransformOfPoints) {
  const Pose2D a{1.0, 2.0, 0.5}, b{-0.3, 0.7, 2.9};
  const Eigen::Vector2d p(0.4, -1.1);
  const Eigen::Vector2d direct = (a * b).transform(p);
  const Eigen::Vector2d chained = a.transform(b.transform(p));
  EXPECT_NEAR((direct - chained).norm(), 0.0, 1e-12);
  EXPECT_GT((a * b).theta, -kPi);
  EXPECT_LE((a * b).theta, kPi);
}

TEST(Pose2D, TransformIsEquationOne) {
  const Pose2D l{2.0, 3.0, kPi / 2.0};
  const Eigen::Vector2d s = l.transform({1.0, 0.0});
  EXPECT_NEAR(s.x(), 2.0, 1e-12);
  EXPECT_NEAR(s.y(), 4.0, 1e-12);
}

TEST(Pose2D, FiniteCheck) {
  EXPECT_TRUE((Pose2D{1, 2, 3}).is_finite());
  EXPECT_FALSE((Pose2D{std::numeric_limits<double>::quiet_NaN(), 0, 0}).is_finite());
  EXPECT_FALSE((Pose2D{0, 0, std::numeric_limits<double>::infinity()}).is_finite());
}

}  // namespace
}  // namespace nlocsm
