#include "nlocsm/correlative_search.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "nlocsm/scan_matcher.hpp"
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

// ---------------------------------------------------------------- search penalty
// SearchWindow::translation_penalty / rotation_penalty: points x 255 x (tp |dt|^2 + rp dtheta^2)
// off each candidate's sum of cells, so that a direction the map does not observe (a corridor's
// axis) stays at the initial pose instead of sliding to wherever the map has more cells.

SearchWindow penalised(double linear, double tp, double rp) {
  SearchWindow w;
  w.linear_window_m = linear;
  w.translation_penalty = tp;
  w.rotation_penalty = rp;
  return w;
}

TEST(SearchPenalty, Formula) {
  // One point one metre away: 255 per unit of translation penalty.
  EXPECT_DOUBLE_EQ(search_penalty(penalised(1.0, 1.0, 0.0), 1, 1.0, 0.0, 0.0), 255.0);
  // |(0.3, -0.4)|^2 = 0.25 m^2, 10 points: 10 * 255 * 0.25.
  EXPECT_DOUBLE_EQ(search_penalty(penalised(1.0, 1.0, 0.0), 10, 0.3, -0.4, 0.0), 637.5);
  // Rotation alone: 4 / rad^2 * 0.5^2 = 1 per point.
  EXPECT_DOUBLE_EQ(search_penalty(penalised(1.0, 0.0, 4.0), 90, 0.0, 0.0, -0.5), 90 * 255.0);
  // Both add; the sign of an offset does not matter; linear in the points.
  const SearchWindow w = penalised(1.0, 2.0, 0.5);
  const double one = search_penalty(w, 1, 0.1, -0.2, 0.05);
  EXPECT_NEAR(one, 255.0 * (2.0 * 0.05 + 0.5 * 0.0025), 1e-9);
  EXPECT_DOUBLE_EQ(search_penalty(w, 1, -0.1, 0.2, -0.05), one);
  EXPECT_NEAR(search_penalty(w, 180, 0.1, -0.2, 0.05), 180 * one, 1e-9);
  // No penalty without weights, nor at the initial pose.
  EXPECT_EQ(search_penalty(SearchWindow{}, 180, 0.3, 0.3, 0.1), 0.0);
  EXPECT_EQ(search_penalty(w, 180, 0.0, 0.0, 0.0), 0.0);
}

TEST(SearchPenalty, BestCandidateWeighsScoreAgainstPenalty) {
  BestCandidate b;
  EXPECT_TRUE(b.offer(1000, 0));  // the first offer is taken whatever it scores
  EXPECT_EQ(b.raw, 1000u);
  EXPECT_EQ(b.rank, 0);
  // A higher raw score loses when its penalty takes it below: 1100 - 200 < 1000.
  EXPECT_FALSE(b.offer(1100, 5, 200.0));
  EXPECT_EQ(b.raw, 1000u);
  // A much higher raw score still wins over the nearer candidate when the penalty is small.
  EXPECT_TRUE(b.offer(1300, 5, 200.0));
  EXPECT_EQ(b.raw, 1300u);
  EXPECT_DOUBLE_EQ(b.score, 1100.0);
  EXPECT_EQ(b.rank, 5);
  // Ties of the penalised score go to the lower rank.
  EXPECT_FALSE(b.offer(1150, 6, 50.0));
  EXPECT_TRUE(b.offer(1150, 4, 50.0));
  EXPECT_EQ(b.rank, 4);
  // Without a penalty the raw score decides.
  BestCandidate c;
  c.offer(500, 3);
  EXPECT_TRUE(c.offer(501, 9));
  EXPECT_FALSE(c.offer(501, 9));
  EXPECT_TRUE(c.offer(501, 2));
}

TEST(SearchPenalty, ZeroPenaltyIsTheDefaultSearch) {
  // The default window (no penalty) and one that spells out zero penalties: the same search.
  const sim::Scene scene = sim::indoor_scene();
  const GridPyramid pyramid(scene.grid, 4);
  const std::uint64_t seed = 314;
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> d(-0.2, 0.2), dt(-0.1, 0.1);
  const SearchWindow defaults;
  EXPECT_EQ(defaults.translation_penalty, 0.0);
  EXPECT_EQ(defaults.rotation_penalty, 0.0);
  SearchWindow zero = penalised(defaults.linear_window_m, 0.0, 0.0);
  zero.angular_window_rad = defaults.angular_window_rad;
  zero.angular_step_rad = defaults.angular_step_rad;
  CorrelativeSearch search;
  for (int t = 0; t < 8; ++t) {
    const Pose2D truth = testing::random_free_pose(scene.grid, 0.3, rng);
    PointBuffer buf;
    buf.assign(scene.world.simulate_scan(truth, sim::LaserModel{}, &rng));
    const Pose2D init{truth.x + d(rng), truth.y + d(rng), truth.theta + dt(rng)};
    const CorrelativeSearchResult a = search.search(pyramid.coarsest(), buf, init, defaults);
    const CorrelativeSearchResult b = search.search(pyramid.coarsest(), buf, init, zero);
    EXPECT_EQ(a.pose.x, b.pose.x);
    EXPECT_EQ(a.pose.y, b.pose.y);
    EXPECT_EQ(a.pose.theta, b.pose.theta);
    EXPECT_EQ(a.raw_score, b.raw_score);
    EXPECT_EQ(a.candidates, b.candidates);
  }
}

// The penalised search of brute_force_search: the best raw score less the penalty, ties to the
// fewest steps from the centre.
Brute brute_force_penalised(const ProbabilityGrid& g, int f, const PointScan& pts,
                            const Pose2D& center, const SearchWindow& w) {
  const double cell = g.resolution() * f;
  const int n = search_half_steps(w.linear_window_m, cell);
  const int na = search_half_steps(w.angular_window_rad, w.angular_step_rad);
  Brute best;
  double best_score = -INFINITY;
  long best_rank = 0;
  for (int a = -na; a <= na; ++a) {
    for (int dy = -n; dy <= n; ++dy) {
      for (int dx = -n; dx <= n; ++dx) {
        const Pose2D p{center.x + dx * cell, center.y + dy * cell,
                       center.theta + a * w.angular_step_rad};
        const std::uint64_t raw = brute_force_score(g, f, pts, p);
        const double s =
            static_cast<double>(raw) -
            search_penalty(w, pts.size(), dx * cell, dy * cell, a * w.angular_step_rad);
        const long rank = dx * dx + dy * dy + a * a;
        if (s > best_score || (s == best_score && rank < best_rank)) {
          best = {p, raw};
          best_score = s;
          best_rank = rank;
        }
      }
    }
  }
  return best;
}

TEST(SearchPenalty, PenalisedSearchAgainstBruteForce) {
  // A penalty strong enough to move the choice away from the best raw score at times.
  const sim::Scene scene = sim::indoor_scene();
  const int f = 4;
  const GridPyramid pyramid(scene.grid, f);
  const std::uint64_t seed = 2718;
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> d(-0.3, 0.3), dt(-0.1, 0.1);
  const SearchWindow w = penalised(0.6, 3.0, 3.0);
  CorrelativeSearch search;
  int same_pose = 0, moved = 0;
  const int trials = 10;
  for (int t = 0; t < trials; ++t) {
    const Pose2D truth = testing::random_free_pose(scene.grid, 0.3, rng);
    const PointScan pts = scene.world.simulate_scan(truth, sim::LaserModel{}, &rng);
    PointBuffer buf;
    buf.assign(pts);
    const Pose2D init{truth.x + d(rng), truth.y + d(rng), truth.theta + dt(rng)};
    const CorrelativeSearchResult got = search.search(pyramid.coarsest(), buf, init, w);
    const Brute want = brute_force_penalised(scene.grid, f, pts, init, w);
    const Brute unpenalised = brute_force_search(scene.grid, f, pts, init, w);
    if (testing::translation_error(want.pose, unpenalised.pose) > 1e-9 ||
        testing::rotation_error(want.pose, unpenalised.pose) > 1e-9) {
      ++moved;
    }
    // Float and double can put a point on either side of a cell line (as above): two cells.
    EXPECT_LE(brute_force_score(scene.grid, f, pts, got.pose), got.raw_score + 2 * 255u);
    EXPECT_GE(brute_force_score(scene.grid, f, pts, got.pose) + 2 * 255u, got.raw_score);
    const double got_score = static_cast<double>(got.raw_score) -
                             search_penalty(w, pts.size(), got.pose.x - init.x, got.pose.y - init.y,
                                            normalize_angle(got.pose.theta - init.theta));
    const double want_score = static_cast<double>(want.raw) -
                              search_penalty(w, pts.size(), want.pose.x - init.x,
                                             want.pose.y - init.y, want.pose.theta - init.theta);
    EXPECT_GE(got_score + 2 * 255.0, want_score);
    if (testing::translation_error(got.pose, want.pose) < 1e-9 &&
        testing::rotation_error(got.pose, want.pose) < 1e-9) {
      ++same_pose;
    }
  }
  EXPECT_GE(same_pose, trials - 1);
  EXPECT_GE(moved, 1) << "the penalty never changed the choice: the test proves nothing";
}

TEST(SearchPenalty, SmallPenaltyStillFindsTheTruth) {
  // 0.4 m off in a room with features: the raw score at the truth is far higher than near the
  // initial pose, and a penalty of the SLAM front end's size (1 / m^2, 1 / rad^2) keeps it so.
  const sim::Scene scene = sim::indoor_scene();
  const GridPyramid pyramid(scene.grid, 4);
  const std::uint64_t seed = 11;
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937_64 rng(seed);
  const double cell = pyramid.coarsest().cell_size();
  CorrelativeSearch search;
  for (int t = 0; t < 8; ++t) {
    const Pose2D truth = testing::random_free_pose(scene.grid, 0.5, rng);
    PointBuffer buf;
    buf.assign(scene.world.simulate_scan(truth, sim::LaserModel{}, &rng));
    const Pose2D init{truth.x + 0.4, truth.y - 0.2, truth.theta + 0.05};
    const CorrelativeSearchResult got =
        search.search(pyramid.coarsest(), buf, init, penalised(0.6, 1.0, 1.0));
    // The coarse search resolves to a cell of the level (and an angle step).
    EXPECT_LE(std::abs(got.pose.x - truth.x), cell + 1e-9);
    EXPECT_LE(std::abs(got.pose.y - truth.y), cell + 1e-9);
    EXPECT_LE(testing::rotation_error(got.pose, truth), 2 * 0.0175);
  }
}

// The corridor of sim::corridor() with every cell east of x cleared (probability 0):
// the map a SLAM front end has built behind the robot, with nothing yet where it is going.
ProbabilityGrid corridor_mapped_up_to(const ProbabilityGrid& full, double x) {
  ProbabilityGrid g = full;
  for (int j = 0; j < g.height(); ++j) {
    for (int i = 0; i < g.width(); ++i) {
      if (g.cell_center({i, j}).x() > x) g.set_probability({i, j}, 0.0);
    }
  }
  return g;
}

class CorridorPenalty : public ::testing::Test {
 protected:
  const sim::Scene scene = sim::corridor();
  std::uint64_t seed = 1234;
  std::mt19937_64 rng{seed};
  // Mid-corridor (the 10 m laser sees neither end), off the axis and turned a little.
  Pose2D random_truth() {
    std::uniform_real_distribution<double> x(11.0, 19.0), y(1.2, 1.85), th(-0.3, 0.3);
    return {x(rng), y(rng), th(rng)};
  }
  Pose2D near(const Pose2D& p) {
    std::uniform_real_distribution<double> dx(-0.3, 0.3), dy(-0.1, 0.1), dt(-0.05, 0.05);
    return {p.x + dx(rng), p.y + dy(rng), p.theta + dt(rng)};
  }
};

TEST_F(CorridorPenalty, FeaturelessCorridorStaysAtTheInitialX) {
  SCOPED_TRACE("seed " + std::to_string(seed));
  const GridPyramid pyramid(scene.grid, 4);
  const double cell = pyramid.coarsest().cell_size();
  CorrelativeSearch search;
  for (int t = 0; t < 10; ++t) {
    SCOPED_TRACE("trial " + std::to_string(t));
    const Pose2D truth = random_truth();
    const PointScan pts = scene.world.simulate_scan(truth, sim::LaserModel{}, &rng);
    PointBuffer buf;
    buf.assign(pts);
    const Pose2D init = near(truth);
    // A 1 m window: 5 cells either way along the axis.
    const CorrelativeSearchResult got =
        search.search(pyramid.coarsest(), buf, init, penalised(1.0, 1.0, 1.0));
    EXPECT_LE(std::abs(got.pose.x - init.x), cell + 1e-9);
    // Every x of the window scores the same (to the float / double cell lines, two cells): the
    // raw score cannot tell where along the corridor the scan is.
    const std::uint64_t here = brute_force_score(scene.grid, 4, pts, got.pose);
    for (int k = -5; k <= 5; ++k) {
      const Pose2D shifted{got.pose.x + k * cell, got.pose.y, got.pose.theta};
      const std::uint64_t there = brute_force_score(scene.grid, 4, pts, shifted);
      EXPECT_LE(std::max(here, there) - std::min(here, there), 2 * 255u) << "shift " << k;
    }
    // The observed directions are still matched.
    EXPECT_LE(std::abs(got.pose.y - truth.y), cell + 1e-9);
    EXPECT_LE(testing::rotation_error(got.pose, truth), 2 * 0.0175);
  }
}

TEST_F(CorridorPenalty, PartlyMappedCorridorPullsOnlyTheUnpenalisedSearchBack) {
  SCOPED_TRACE("seed " + std::to_string(seed));
  CorrelativeSearch search;
  for (int t = 0; t < 8; ++t) {
    SCOPED_TRACE("trial " + std::to_string(t));
    const Pose2D truth = random_truth();
    // Mapped up to 2 m ahead: moving the scan back puts more of its points on walls.
    const GridPyramid pyramid(corridor_mapped_up_to(scene.grid, truth.x + 2.0), 4);
    const double cell = pyramid.coarsest().cell_size();
    PointBuffer buf;
    buf.assign(scene.world.simulate_scan(truth, sim::LaserModel{}, &rng));
    const Pose2D init = near(truth);
    const CorrelativeSearchResult free =
        search.search(pyramid.coarsest(), buf, init, penalised(1.0, 0.0, 0.0));
    const CorrelativeSearchResult held =
        search.search(pyramid.coarsest(), buf, init, penalised(1.0, 1.0, 1.0));
    EXPECT_LT(free.pose.x, init.x - cell - 1e-9) << "the unpenalised search did not slide";
    EXPECT_GT(free.raw_score, held.raw_score);  // it slid for a higher raw score
    EXPECT_LE(std::abs(held.pose.x - init.x), cell + 1e-9);
    EXPECT_LE(std::abs(held.pose.y - truth.y), cell + 1e-9);
  }
}

TEST_F(CorridorPenalty, ScanMatcherPassesThePenaltyToItsSearch) {
  SCOPED_TRACE("seed " + std::to_string(seed));
  const Pose2D truth = random_truth();
  const ProbabilityGrid map = corridor_mapped_up_to(scene.grid, truth.x + 2.0);
  const PointScan scan = scene.world.simulate_scan(truth, sim::LaserModel{}, &rng);
  const Pose2D init = near(truth);
  MatchConfig config = default_profile();
  config.window = penalised(1.0, 0.0, 0.0);
  ScanMatcher matcher(map, config);
  const double cell = matcher.pyramid().coarsest().cell_size();
  const MatchResult free = matcher.match(scan, init);
  matcher.set_window(penalised(1.0, 1.0, 1.0));
  const MatchResult held = matcher.match(scan, init);
  EXPECT_LT(free.coarse_pose.x, init.x - cell - 1e-9);
  EXPECT_LE(std::abs(held.coarse_pose.x - init.x), cell + 1e-9);
}

TEST(SearchPenalty, ValidateRefusesBadPenalties) {
  for (const double bad :
       {-1.0, -1e-9, std::nan(""), std::numeric_limits<double>::infinity(), 2e6}) {
    SCOPED_TRACE(bad);
    MatchConfig c = default_profile();
    c.window.translation_penalty = bad;
    EXPECT_TRUE(validate(c).has_value());
    c.window.translation_penalty = 0.0;
    c.window.rotation_penalty = bad;
    EXPECT_TRUE(validate(c).has_value());
    // A matcher refuses such a window too.
    ScanMatcher matcher(default_profile());
    SearchWindow w;
    w.rotation_penalty = bad;
    EXPECT_THROW(matcher.set_window(w), std::invalid_argument);
  }
  for (const double good : {0.0, 1.0, 1e6}) {
    MatchConfig c = default_profile();
    c.window.translation_penalty = good;
    c.window.rotation_penalty = good;
    EXPECT_FALSE(validate(c).has_value()) << good;
  }
}

}  // namespace
}  // namespace nlocsm
