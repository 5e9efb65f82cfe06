#include "nlocsm/scan_matcher.hpp"

#include <algorithm>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/LU>

#include "nlocsm/sim/scenes.hpp"
#include "test_support.hpp"

namespace nlocsm {
namespace {

struct Trial {
  Pose2D truth;
  Pose2D initial;
  PointScan scan;
};

// Truths over free space, initial = truth + an offset anywhere in the search window.
std::vector<Trial> make_trials(const sim::Scene& scene, int count, double noise, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> dxy(-0.25, 0.25), dth(-0.12, 0.12);
  sim::LaserModel laser;
  laser.noise_sigma = noise;
  std::vector<Trial> out;
  for (int k = 0; k < count; ++k) {
    Trial t;
    t.truth = testing::random_free_pose(scene.grid, 0.3, rng);
    t.initial = {t.truth.x + dxy(rng), t.truth.y + dxy(rng), t.truth.theta + dth(rng)};
    t.scan = scene.world.simulate_scan(t.truth, laser, noise > 0.0 ? &rng : nullptr);
    out.push_back(std::move(t));
  }
  return out;
}

struct Errors {
  std::vector<double> trans, rot;
  double median_trans() {
    std::sort(trans.begin(), trans.end());
    return trans[trans.size() / 2];
  }
  double max_trans() const { return *std::max_element(trans.begin(), trans.end()); }
  double max_rot() const { return *std::max_element(rot.begin(), rot.end()); }
  int successes = 0;  // < 5 cm and < 1 deg
};

Errors run(ScanMatcher& m, const std::vector<Trial>& trials) {
  Errors e;
  for (const Trial& t : trials) {
    const MatchResult r = m.match(t.scan, t.initial);
    EXPECT_TRUE(r.pose.is_finite());
    e.trans.push_back(testing::translation_error(r.pose, t.truth));
    e.rot.push_back(testing::rotation_error(r.pose, t.truth));
    e.successes += e.trans.back() < 0.05 && e.rot.back() < 0.01745;
  }
  return e;
}

struct SceneCase {
  const char* name;
  sim::Scene (*make)();
};

void PrintTo(const SceneCase& c, std::ostream* os) {
  *os << c.name;
}

class KnownAnswer : public ::testing::TestWithParam<SceneCase> {};

// 40 window offsets on the scene matched with the default profile.
Errors run_default_profile(const sim::Scene& scene, double noise, unsigned seed) {
  ScanMatcher m(scene.grid, default_profile());
  return run(m, make_trials(scene, 40, noise, seed));
}

// Noise-free scans: every offset within the window is recovered to well under a millimetre
// (the map's walls lie on cell centres, so nothing but the optimiser limits the error).
TEST_P(KnownAnswer, DefaultProfileRecoversWindowOffsetsBelowAMillimetre) {
  Errors e = run_default_profile(GetParam().make(), 0.0, 17);
  EXPECT_EQ(e.successes, 40);
  EXPECT_LT(e.median_trans(), 3e-4);
  EXPECT_LT(e.max_trans(), 1e-3);
  EXPECT_LT(e.max_rot(), 2e-4);  // 0.01 deg
}

// 0.5 mm range noise as in the shipped cases.
TEST_P(KnownAnswer, DefaultProfileWithRangeNoise) {
  Errors e = run_default_profile(GetParam().make(), 0.0005, 18);
  EXPECT_EQ(e.successes, 40);
  EXPECT_LT(e.median_trans(), 1e-3);
}

// Conventional CSM is exact only to its grid: half a cell in x and y, half a step in theta.
TEST_P(KnownAnswer, ConventionalCsmIsExactToItsGrid) {
  const sim::Scene scene = GetParam().make();
  MatchConfig c;
  c.algorithm = Algorithm::kCsm;
  c.window.angular_step_rad = 0.005;
  ScanMatcher m(scene.grid, c);
  const auto trials = make_trials(scene, 10, 0.0, 19);
  Errors e = run(m, trials);
  EXPECT_GE(e.successes, 9);
  EXPECT_LT(e.median_trans(), 0.05);
}

INSTANTIATE_TEST_SUITE_P(Scenes, KnownAnswer,
                         ::testing::Values(SceneCase{"indoor", &sim::indoor_scene},
                                           SceneCase{"corner", &sim::corner_room}),
                         [](const auto& p) { return std::string(p.param.name); });

// Algorithm 2 as written either runs its 50 iterations and ends oscillating around wall peaks,
// biased by millimetres, or meets a singular H (the coarse pose left the points outside the
// one-cell basin of the full grid) and has to stop.
TEST(PaperProfile, FixedIterationsLeaveABiasOrStopOnASingularH) {
  const sim::Scene scene = sim::indoor_scene();
  const auto trials = make_trials(scene, 30, 0.0, 23);
  ScanMatcher paper(scene.grid, paper_profile());
  ScanMatcher best(scene.grid, default_profile());
  Errors full_runs;
  int singular = 0;
  for (const Trial& t : trials) {
    const MatchResult r = paper.match(t.scan, t.initial);
    ASSERT_TRUE(r.pose.is_finite());
    if (r.iterations == 50) {
      full_runs.trans.push_back(testing::translation_error(r.pose, t.truth));
    } else {
      ++singular;
      EXPECT_LT(r.iterations, 50);
    }
  }
  const Errors ed = run(best, trials);
  EXPECT_EQ(ed.successes, 30);
  ASSERT_GE(full_runs.trans.size(), 10u);
  EXPECT_GT(full_runs.median_trans(), 1e-3);
  EXPECT_GT(singular, 0);
}

// From a 20 cm coarse pose the bilinear basin on the full grid (one cell) is often out of reach:
// Gauss-Newton on the pooled levels first fixes it.
TEST(CoarseToFine, PooledLevelsWidenTheBasin) {
  const sim::Scene scene = sim::indoor_scene();
  const auto trials = make_trials(scene, 60, 0.0005, 29);
  MatchConfig fine_only = default_profile();
  fine_only.refiner.coarse_to_fine = false;
  ScanMatcher a(scene.grid, fine_only);
  ScanMatcher b(scene.grid, default_profile());
  const Errors ea = run(a, trials);
  const Errors eb = run(b, trials);
  EXPECT_EQ(eb.successes, 60);
  EXPECT_LE(ea.successes, 57) << "full-grid-only Gauss-Newton should miss some basins";
}

// A featureless corridor: x is unobservable. The pose must stay finite, near the initial x,
// accurate across the corridor, and say it is degenerate.
TEST(Corridor, UnobservableAxisIsReportedNotInvented) {
  const sim::Scene scene = sim::corridor();
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> ux(11.0, 20.0), uy(1.0, 2.0), d(-0.2, 0.2), dt(-0.1, 0.1);
  ScanMatcher m(scene.grid, default_profile());
  for (int k = 0; k < 20; ++k) {
    const Pose2D truth{ux(rng), uy(rng), dt(rng)};
    const PointScan scan = scene.world.simulate_scan(truth, sim::LaserModel{}, &rng);
    const Pose2D init{truth.x + d(rng), truth.y + d(rng), truth.theta + dt(rng)};
    const MatchResult r = m.match(scan, init);
    ASSERT_TRUE(r.pose.is_finite());
    EXPECT_EQ(r.status, MatchStatus::kDegenerate);
    EXPECT_EQ(r.rank, 2);
    EXPECT_LT(std::abs(r.pose.y - truth.y), 1e-3);
    EXPECT_LT(testing::rotation_error(r.pose, truth), 2e-4);
    EXPECT_LT(std::abs(r.pose.x - init.x), 0.25 + 0.2 + 0.05) << "jumped along the corridor";
    EXPECT_TRUE(r.hessian.allFinite());
  }
}

TEST(ScanMatcher, ResultCarriesCoarsePoseScoreAndHessian) {
  const sim::Scene scene = sim::corner_room();
  ScanMatcher m(scene.grid, default_profile());
  const PointScan scan = scene.world.simulate_scan(sim::corner_truth(), sim::LaserModel{}, nullptr);
  const MatchResult r = m.match(scan, sim::corner_initial());
  EXPECT_EQ(r.status, MatchStatus::kOk);
  EXPECT_EQ(r.rank, 3);
  EXPECT_GT(r.score, 0.85);  // points on p = 0.9 walls
  EXPECT_LE(r.score, 0.91);
  EXPECT_GT(r.coarse_score, 0.0);
  EXPECT_LT(testing::translation_error(r.coarse_pose, sim::corner_truth()), 0.2);
  EXPECT_GT(r.iterations, 0);
  EXPECT_GE(r.evaluations, r.iterations);
  // H is symmetric positive definite.
  EXPECT_LT((r.hessian - r.hessian.transpose()).norm(), 1e-9);
  EXPECT_GT(r.hessian.determinant(), 0.0);
  EXPECT_LT(testing::translation_error(r.pose, sim::corner_truth()), 5e-4);
}

TEST(ScanMatcher, DeterministicAcrossCalls) {
  const sim::Scene scene = sim::indoor_scene();
  ScanMatcher m(scene.grid, default_profile());
  const auto trials = make_trials(scene, 3, 0.0005, 37);
  for (const Trial& t : trials) {
    const MatchResult a = m.match(t.scan, t.initial);
    const MatchResult b = m.match(t.scan, t.initial);
    EXPECT_EQ(a.pose.x, b.pose.x);
    EXPECT_EQ(a.pose.theta, b.pose.theta);
  }
}

}  // namespace
}  // namespace nlocsm
