// Each input of shared/cases/synth-bad, rebuilt on the indoor scene, plus absurd parameters:
// a status or an exception with a message, never a crash, never NaN.

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "nlocsm/scan_matcher.hpp"
#include "nlocsm/sim/scenes.hpp"
#include "test_support.hpp"

namespace nlocsm {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

class BadInput : public ::testing::Test {
 protected:
  sim::Scene scene = sim::indoor_scene();
  ScanMatcher matcher{scene.grid, default_profile()};
  std::mt19937_64 rng{41};
  sim::LaserModel laser;

  Pose2D truth() { return testing::random_free_pose(scene.grid, 0.3, rng); }
  static Pose2D offset(const Pose2D& p) { return {p.x + 0.08, p.y - 0.06, p.theta + 0.05}; }

  MatchResult match(const PointScan& scan, const Pose2D& initial) {
    MatchResult r = matcher.match(scan, initial);
    EXPECT_TRUE(r.pose.is_finite());
    EXPECT_TRUE(r.coarse_pose.is_finite());
    EXPECT_TRUE(std::isfinite(r.score));
    EXPECT_TRUE(r.hessian.allFinite());
    EXPECT_GT(r.pose.theta, -std::numbers::pi);
    EXPECT_LE(r.pose.theta, std::numbers::pi);
    if (r.status != MatchStatus::kOk) {
      EXPECT_FALSE(r.message.empty());
    }
    return r;
  }
  void expect_accurate(const MatchResult& r, const Pose2D& t) {
    EXPECT_EQ(r.status, MatchStatus::kOk);
    EXPECT_LT(testing::translation_error(r.pose, t), 2e-3);
    EXPECT_LT(testing::rotation_error(r.pose, t), 5e-4);
  }
};

TEST_F(BadInput, AllNullRanges) {
  const std::vector<std::optional<double>> ranges(90);
  const PointScan scan = points_from_ranges({-std::numbers::pi, 0.0698, 0.05, 10.0}, ranges);
  EXPECT_EQ(match(scan, {2.1, 2.1, 0.7}).status, MatchStatus::kNoPoints);
}

TEST_F(BadInput, EmptyPoints) {
  EXPECT_EQ(match({}, {2.1, 2.0, 0.7}).status, MatchStatus::kNoPoints);
}

TEST_F(BadInput, OnePointIsDegenerate) {
  const MatchResult r = match({{-1.69, 0.0}}, {7.1, 11.97, -1.15});
  EXPECT_TRUE(r.status == MatchStatus::kDegenerate || r.status == MatchStatus::kOutOfMap);
  EXPECT_LT(r.rank, 3);
}

TEST_F(BadInput, SomePointsAtAGigametre) {
  const Pose2D t = truth();
  PointScan scan = scene.world.simulate_scan(t, laser, &rng);
  for (std::size_t k = 0; k < scan.size(); k += 9) scan[k] *= 1e9 / scan[k].norm();
  const MatchResult r = match(scan, offset(t));
  expect_accurate(r, t);
  EXPECT_GT(r.points_dropped, 0u);
}

TEST_F(BadInput, AllPointsAtAGigametre) {
  PointScan scan = scene.world.simulate_scan(truth(), laser, &rng);
  for (auto& p : scan) p *= 1e9 / p.norm();
  EXPECT_EQ(match(scan, {1.0, 6.7, -0.87}).status, MatchStatus::kNoPoints);
}

TEST_F(BadInput, NonFinitePoints) {
  const Pose2D t = truth();
  PointScan scan = scene.world.simulate_scan(t, laser, &rng);
  scan[0] = {kNaN, 1.0};
  scan[1] = {kInf, -kInf};
  expect_accurate(match(scan, offset(t)), t);
}

TEST_F(BadInput, InitialPoseAKilometreOutside) {
  const PointScan scan = scene.world.simulate_scan(truth(), laser, &rng);
  EXPECT_EQ(match(scan, {1000.0, -1000.0, 0.3}).status, MatchStatus::kOutOfMap);
  EXPECT_EQ(match(scan, {1e300, -1e300, 0.3}).status, MatchStatus::kOutOfMap);
}

TEST_F(BadInput, UnnormalisedInitialTheta) {
  const Pose2D t = truth();
  const PointScan scan = scene.world.simulate_scan(t, laser, &rng);
  Pose2D init = offset(t);
  init.theta += 16 * 2.0 * std::numbers::pi;  // e.g. 100 rad
  expect_accurate(match(scan, init), t);
}

TEST_F(BadInput, NonFiniteInitialPose) {
  const PointScan scan = scene.world.simulate_scan(truth(), laser, &rng);
  EXPECT_EQ(match(scan, {kNaN, 1.0, 0.0}).status, MatchStatus::kInvalidInput);
  EXPECT_EQ(match(scan, {1.0, 1.0, kInf}).status, MatchStatus::kInvalidInput);
}

TEST_F(BadInput, EveryPointRepeatedThreeTimes) {
  const Pose2D t = truth();
  const PointScan once = scene.world.simulate_scan(t, laser, &rng);
  PointScan scan;
  for (const auto& p : once) scan.insert(scan.end(), 3, p);
  expect_accurate(match(scan, offset(t)), t);
}

TEST_F(BadInput, NinetyCopiesOfOnePoint) {
  const PointScan scan(90, Eigen::Vector2d(-0.771, 0.0));
  const MatchResult r = match(scan, {4.65, 11.15, 0.39});
  EXPECT_NE(r.status, MatchStatus::kOk);
  EXPECT_LT(r.rank, 3);
}

TEST_F(BadInput, TwentyThousandPointsAreDecimated) {
  const Pose2D t = truth();
  sim::LaserModel dense = laser;
  dense.beams = 20000;
  dense.angle_increment = 2.0 * std::numbers::pi / 20000;
  const PointScan scan = scene.world.simulate_scan(t, dense, &rng);
  const MatchResult r = match(scan, offset(t));
  expect_accurate(r, t);
  EXPECT_EQ(r.points_used, 90u);
}

TEST_F(BadInput, JunkRangesAreSkipped) {
  const Pose2D t = truth();
  auto ranges = scene.world.simulate_ranges(t, laser, &rng);
  const double junk[] = {kNaN, 0.0, -1.0, 1e9, 0.01, 1e-300, 10.5, kInf};
  for (std::size_t k = 0; k < ranges.size(); k += 6) ranges[k] = junk[(k / 6) % 8];
  ranges[3] = std::nullopt;
  const PointScan scan =
      points_from_ranges({laser.angle_min, laser.angle_increment, 0.05, 10.0}, ranges);
  expect_accurate(match(scan, offset(t)), t);
}

TEST(AbsurdParameters, AreRejectedWithAMessage) {
  const sim::Scene scene = sim::indoor_scene();
  auto expect_rejected = [&](MatchConfig c, const char* what) {
    ASSERT_TRUE(validate(c).has_value()) << what;
    try {
      ScanMatcher m(scene.grid, c);
      ADD_FAILURE() << "accepted " << what;
    } catch (const std::invalid_argument& e) {
      EXPECT_GT(std::string(e.what()).size(), 10u);
    }
  };
  MatchConfig c = default_profile();
  c.window.linear_window_m = -1.0;
  expect_rejected(c, "negative window");
  c = default_profile();
  c.window.linear_window_m = kNaN;
  expect_rejected(c, "NaN window");
  c = default_profile();
  c.window.angular_step_rad = 0.0;
  expect_rejected(c, "zero angular step");
  c = default_profile();
  c.window.angular_window_rad = 3.0;
  c.window.angular_step_rad = 1e-5;
  expect_rejected(c, "300000 angles");
  c = default_profile();
  c.pool_factor = 0;
  expect_rejected(c, "pool factor 0");
  c = default_profile();
  c.pool_factor = 1000;
  expect_rejected(c, "pool factor 1000");
  c = default_profile();
  c.refiner.max_iterations = -5;
  expect_rejected(c, "negative iterations");
  c = default_profile();
  c.max_point_range_m = 0.0;
  expect_rejected(c, "zero range");
  // Enum values that name nothing (a cast, or the Python binding's Algorithm(7)).
  c = default_profile();
  c.algorithm = static_cast<Algorithm>(7);
  expect_rejected(c, "algorithm 7");
  c = default_profile();
  c.search = static_cast<SearchMethod>(9);
  expect_rejected(c, "search method 9");
  c = default_profile();
  c.refiner.gradient = static_cast<GradientFormula>(-1);
  expect_rejected(c, "gradient formula -1");
  EXPECT_FALSE(validate(default_profile()).has_value());
  EXPECT_FALSE(validate(paper_profile()).has_value());
}

TEST(AbsurdParameters, ExtremeButValidSettingsStillGiveFiniteResults) {
  const sim::Scene scene = sim::indoor_scene();
  const PointScan scan = scene.world.simulate_scan({4.0, 7.5, 0.2}, sim::LaserModel{}, nullptr);
  for (int pool : {1, 3, 64}) {
    MatchConfig c = default_profile();
    c.pool_factor = pool;
    c.refiner.max_iterations = 0;
    ScanMatcher m(scene.grid, c);
    EXPECT_TRUE(m.match(scan, {4.1, 7.4, 0.25}).pose.is_finite());
  }
  MatchConfig wide = default_profile();
  wide.window.linear_window_m = 3.0;  // wider than the zero border of the pooled level
  wide.window.angular_window_rad = 0.0;
  ScanMatcher m(scene.grid, wide);
  EXPECT_TRUE(m.match(scan, {4.1, 7.4, 0.2}).pose.is_finite());
}

}  // namespace
}  // namespace nlocsm
