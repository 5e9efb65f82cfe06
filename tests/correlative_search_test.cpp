#include "nlocsm/correlative_search.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "nlocsm/sim/scenes.hpp"
#include "test_support.hpp"

namespace nlocsm {
namespace {

// Score of a pose on the full grid max-pooled by `f`, computed the slow way: every point looks up
// the f x f block of full-resolution cells it falls in (eq. 2 on the pooled map).
std::uint64_t brute_force_score(const ProbabilityGrid& g, int f, const PointScan& pts,
                                const Pose2D& pose) {
  std::uint64_t total = 0;
  const double cell = g.resolution() * f;
  for (const auto& p : pts) {
    const Eigen::Vector2d s = pose.transform(p);
    const double u = std::floor((s.x() - g.origin().x()) / cell);
    const double v = std::floor((s.y() - g.origin().y()) / cell);
    if (!(std::abs(u) < 1e6 && std::abs(v) < 1e6)) continue;
    std::uint8_t best = 0;
    for (int j = static_cast<int>(v) * f; j < static_cast<int>(v) * f + f; ++j) {
      for (int i = static_cast<int>(u) * f; i < static_cast<int>(u) * f + f; ++i) {
        if (g.contains({i, j})) best = std::max(best, g.raw({i, j}));
      }
    }
    total += best;
  }
  return total;
}

struct Brute {
  Pose2D pose;
  std::uint64_t raw = 0;
};

Brute brute_force_search(const ProbabilityGrid& g, int f, const PointScan& pts,
                         const Pose2D& center, const SearchWindow& w) {
  const double cell = g.resolution() * f;
  const int n = search_half_steps(w.linear_window_m, cell);
  const int na = search_half_steps(w.angular_window_rad, w.angular_step_rad);
  Brute best;
  bool first = true;
  for (int a = -na; a <= na; ++a) {
    for (int dy = -n; dy <= n; ++dy) {
      for (int dx = -n; dx <= n; ++dx) {
        const Pose2D p{center.x + dx * cell, center.y + dy * cell,
                       center.theta + a * w.angular_step_rad};
        const std::uint64_t s = brute_force_score(g, f, pts, p);
        if (first || s > best.raw) best = {p, s};
        first = false;
      }
    }
  }
  return best;
}

class CoarseSearchAgainstBruteForce : public ::testing::TestWithParam<int> {};

TEST_P(CoarseSearchAgainstBruteForce, FindsTheSameBestPose) {
  const int f = GetParam();
  const sim::Scene scene = sim::indoor_scene();
  const GridPyramid pyramid(scene.grid, f);
  std::mt19937_64 rng(100 + f);
  std::uniform_real_distribution<double> d(-0.2, 0.2), dt(-0.1, 0.1);
  const SearchWindow w{0.25, 0.12, 0.0175};
  int same_pose = 0;
  const int trials = 12;
  CorrelativeSearch search;
  for (int t = 0; t < trials; ++t) {
    const Pose2D truth = testing::random_free_pose(scene.grid, 0.3, rng);
    const PointScan pts = scene.world.simulate_scan(truth, sim::LaserModel{}, &rng);
    const Pose2D init{truth.x + d(rng), truth.y + d(rng), truth.theta + dt(rng)};
    PointBuffer buf;
    buf.assign(pts);
    const CorrelativeSearchResult got = search.search(pyramid.coarsest(), buf, init, w);
    const Brute want = brute_force_search(scene.grid, f, pts, init, w);
    // Float and double can put a point on either side of a cell line: allow two cells.
    EXPECT_LE(want.raw, got.raw_score + 2 * 255u);
    EXPECT_LE(brute_force_score(scene.grid, f, pts, got.pose), got.raw_score + 2 * 255u);
    EXPECT_GE(brute_force_score(scene.grid, f, pts, got.pose) + 2 * 255u, got.raw_score);
    if (testing::translation_error(got.pose, want.pose) < 1e-9 &&
        testing::rotation_error(got.pose, want.pose) < 1e-9) {
      ++same_pose;
    }
    EXPECT_EQ(got.candidates, static_cast<std::size_t>(
                                  std::pow(2 * search_half_steps(0.25, 0.05 * f) + 1, 2) * 15));
  }
  EXPECT_GE(same_pose, trials - 1);
}

INSTANTIATE_TEST_SUITE_P(PoolFactors, CoarseSearchAgainstBruteForce, ::testing::Values(1, 2, 4));

TEST(CorrelativeSearch, LargeWindowNearTheEdgeUsesCheckedReads) {
  // A 1.5 m window at 5 cm (61 x 61 candidates) is wider than the zero border.
  const sim::Scene scene = sim::indoor_scene();
  const GridPyramid pyramid(scene.grid, 1);
  const Pose2D truth{0.6, 0.6, 0.3};
  const PointScan pts = scene.world.simulate_scan(truth, sim::LaserModel{}, nullptr);
  PointBuffer buf;
  buf.assign(pts);
  const SearchWindow w{1.5, 0.0, 0.0175};
  const Pose2D init{truth.x + 0.4, truth.y - 0.3, truth.theta};
  CorrelativeSearch search;
  const CorrelativeSearchResult got = search.search(pyramid.finest(), buf, init, w);
  const Brute want = brute_force_search(scene.grid, 1, pts, init, w);
  EXPECT_LE(want.raw, got.raw_score + 2 * 255u);
  EXPECT_LT(testing::translation_error(got.pose, truth), 0.051);
}

TEST(CorrelativeSearch, ScanOffTheMapScoresZero) {
  const sim::Scene scene = sim::indoor_scene();
  const GridPyramid pyramid(scene.grid, 4);
  const PointScan pts = scene.world.simulate_scan({4.0, 7.0, 0.0}, sim::LaserModel{}, nullptr);
  PointBuffer buf;
  buf.assign(pts);
  CorrelativeSearch search;
  const auto res = search.search(pyramid.coarsest(), buf, {1000.0, -1000.0, 0.3}, SearchWindow{});
  EXPECT_EQ(res.raw_score, 0u);
}

}  // namespace
}  // namespace nlocsm
