#pragma once
// Two ScanMatchers on the same scans: random free poses of a scene, a scan simulated at each,
// both matched from the same offset initial pose, and their results required to be equal (the
// engines behind them must compute exactly the same).

#include <functional>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "nlocsm/pose2d.hpp"
#include "nlocsm/scan_matcher.hpp"
#include "nlocsm/sim/scenes.hpp"
#include "test_support.hpp"

namespace nlocsm::testing {

struct MatcherComparison {
  int scans = 3;
  /// Added to the true pose to give the initial one.
  Pose2D offset{0.12, -0.08, 0.05};
  /// Named in the failure messages (e.g. the profile).
  std::string what;
  /// Before each scan is matched (e.g. to reset cycle ledgers).
  std::function<void()> before;
  /// After each scan's results compared equal (status, pose, iterations): more checks.
  std::function<void(const Pose2D& truth, const MatchResult& a, const MatchResult& b, int scan)>
      after;
};

/// Matches `c.scans` scans with `a`, then `b`, and expects the same status, pose and iterations.
inline void compare_matchers(const sim::Scene& scene, ScanMatcher& a, ScanMatcher& b,
                             std::mt19937_64& rng, const MatcherComparison& c) {
  for (int t = 0; t < c.scans; ++t) {
    const Pose2D truth = random_free_pose(scene.grid, 0.3, rng);
    const PointScan scan = scene.world.simulate_scan(truth, sim::LaserModel{}, &rng);
    const Pose2D initial{truth.x + c.offset.x, truth.y + c.offset.y, truth.theta + c.offset.theta};
    if (c.before) c.before();
    const MatchResult ra = a.match(scan, initial);
    const MatchResult rb = b.match(scan, initial);
    EXPECT_EQ(ra.status, rb.status) << c.what << " scan " << t;
    EXPECT_EQ(ra.pose.x, rb.pose.x) << c.what << " scan " << t;
    EXPECT_EQ(ra.pose.y, rb.pose.y) << c.what << " scan " << t;
    EXPECT_EQ(ra.pose.theta, rb.pose.theta) << c.what << " scan " << t;
    EXPECT_EQ(ra.iterations, rb.iterations) << c.what << " scan " << t;
    if (c.after) c.after(truth, ra, rb, t);
  }
}

}  // namespace nlocsm::testing
