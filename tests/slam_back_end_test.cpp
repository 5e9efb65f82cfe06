// The back end on a loop driven with a drifting front end: a test-local front end inserts the
// simulated scans into submaps (as SlamFrontEnd does: two active, a new one every N scans) at
// dead-reckoned poses whose heading drifts, so that the submaps are locally right and globally
// bent; loop closure must bring the trajectory back.

#include "nlocsm/slam/slam_back_end.hpp"

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <deque>
#include <iostream>
#include <memory>
#include <random>
#include <thread>

#include <gtest/gtest.h>

#include "nlocsm/slam/occupancy_update_table.hpp"
#include "nlocsm/slam/submap.hpp"
#include "synthetic_carmen_log.hpp"
#include "test_support.hpp"

namespace nlocsm::slam {
namespace {

std::uint64_t test_seed(std::uint64_t fallback) {
  if (const char* s = std::getenv("NLOCSM_SEED")) return std::strtoull(s, nullptr, 10);
  return fallback;
}

struct DriftingRun {
  std::vector<Pose2D> truth;
  std::vector<Pose2D> drifted;
  std::vector<NodeJob> jobs;  // every scan a node
};

// Heading drift of `bias` rad per scan plus noise: the front end's error on a long loop.
DriftingRun drive_with_drift(const SlamConfig& config, double bias, std::uint64_t seed) {
  DriftingRun run;
  run.truth = testing::drive();
  const sim::PolygonWorld world = testing::building();
  sim::LaserModel laser;
  laser.beams = 180;
  laser.angle_min = -testing::kPi / 2;
  laser.angle_increment = testing::kPi / 180;
  laser.range_max = 30.0;
  laser.noise_sigma = testing::kRangeSigma;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  static const OccupancyUpdateTable table(config.grid);
  std::deque<std::shared_ptr<Submap>> active;
  int started = 0;
  const int n = config.submaps.nodes_per_submap;
  for (std::size_t k = 0; k < run.truth.size(); ++k) {
    if (k == 0) {
      run.drifted.push_back(run.truth[0]);
    } else {
      Pose2D inc = run.truth[k - 1].inverse() * run.truth[k];
      inc.x += 0.003 * gauss(rng);
      inc.y += 0.003 * gauss(rng);
      inc.theta += bias + 0.0005 * gauss(rng);
      run.drifted.push_back((run.drifted.back() * inc).normalized());
    }
    PointScan scan = world.simulate_scan(run.truth[k], laser, &rng);
    NodeJob job;
    job.id = static_cast<std::int64_t>(k);
    job.stamp = static_cast<double>(k);
    job.pose = run.drifted.back();
    if (active.empty() || active.back()->scans() >= n) {
      active.push_back(std::make_shared<Submap>(config.grid, config.match, table));
      ++started;
    }
    PointScan hits;
    for (const auto& p : scan) hits.push_back(job.pose.transform(p));
    for (auto& s : active) s->insert({job.pose.x, job.pose.y}, hits);
    job.submap_count = static_cast<int>(active.size());
    job.submap_first = started - job.submap_count;
    if (active.size() > 1 && active.front()->scans() >= 2 * n) {
      job.finished = std::move(active.front());
      job.finished_id = job.submap_first;
      active.pop_front();
    }
    job.robot_points = std::make_shared<const PointScan>(std::move(scan));
    run.jobs.push_back(std::move(job));
  }
  return run;
}

SlamConfig test_config() {
  SlamConfig c;
  c.submaps.nodes_per_submap = 15;  // a 24 m floor: a submap every ~4 m of travel
  c.loop_closure.linear_window_m = 2.0;
  return c;
}

// Every node's pose as the back end published it last.
std::vector<Pose2D> node_poses(const SlamBackEnd& back_end) {
  std::vector<Pose2D> out;
  for (const auto& n : back_end.snapshot()->nodes) out.push_back(n.pose);
  return out;
}

std::vector<Pose2D> run_back_end(SlamBackEnd& back_end, const DriftingRun& run) {
  for (const NodeJob& job : run.jobs) EXPECT_TRUE(back_end.add_node(job));
  back_end.finish();
  return node_poses(back_end);
}

double end_error(const std::vector<Pose2D>& poses, const std::vector<Pose2D>& truth) {
  return testing::translation_error(poses.back(), truth.back());
}

TEST(SlamBackEnd, ClosesTheLoopOfADriftingFrontEnd) {
  const std::uint64_t seed = test_seed(42);
  std::cout << "seed " << seed << "\n";
  const SlamConfig config = test_config();
  // 0.02 deg per scan: about 1 m off at the end of the ~60 m loop.
  const DriftingRun run = drive_with_drift(config, 0.02 * testing::kPi / 180, seed);
  SlamBackEnd back_end(config);
  const std::vector<Pose2D> poses = run_back_end(back_end, run);
  ASSERT_EQ(poses.size(), run.truth.size());
  ASSERT_TRUE(back_end.stats().error.empty()) << back_end.stats().error;
  const double before = end_error(run.drifted, run.truth);
  const double after = end_error(poses, run.truth);
  const BackEndStats stats = back_end.stats();
  std::cout << "end-point error: front end " << before << " m, with loop closure " << after
            << " m; closures " << stats.accepted << " of " << stats.searches << " searches\n";
  ASSERT_GT(before, 0.5) << "the test's drift must be large for the test to mean anything";
  EXPECT_GT(stats.accepted, 0u);
  // Back within 3 cells of the truth (the closures are accurate to about a cell; the first
  // pose is the truth's, so no alignment is needed).
  EXPECT_LT(after, 3.0 * config.grid.resolution_m);
  double worst = 0.0;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    worst = std::max(worst, testing::translation_error(poses[k], run.truth[k]));
  }
  EXPECT_LT(worst, 6.0 * config.grid.resolution_m) << "worst pose along the loop";
  // Each found closure counted once, where it was accepted or refused.
  EXPECT_EQ(stats.found, stats.accepted + stats.rejected);
  EXPECT_GE(stats.optimisations, 2);
  // The robust loss may set aside a few closures (a doorway matched one cell off); most fit.
  EXPECT_LT(stats.down_weighted, stats.accepted / 10 + 1);
}

// The worker's queue is taken in order and nothing depends on timing: two runs, one of them
// fed slowly so that the worker idles between scans, give the same poses to the bit.
TEST(SlamBackEnd, IsDeterministicHoweverTheThreadsAreScheduled) {
  const SlamConfig config = test_config();
  const DriftingRun run = drive_with_drift(config, 0.02 * testing::kPi / 180, 7);
  std::vector<std::vector<Pose2D>> results;
  for (int pass = 0; pass < 2; ++pass) {
    SlamBackEnd back_end(config);
    for (std::size_t k = 0; k < run.jobs.size(); ++k) {
      ASSERT_TRUE(back_end.add_node(run.jobs[k]));
      if (pass == 1 && k % 20 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    back_end.finish();
    results.push_back(node_poses(back_end));
    ASSERT_TRUE(back_end.stats().error.empty()) << back_end.stats().error;
    ASSERT_GT(back_end.stats().accepted, 0u);
  }
  ASSERT_EQ(results[0].size(), results[1].size());
  for (std::size_t k = 0; k < results[0].size(); ++k) {
    EXPECT_EQ(results[0][k].x, results[1][k].x);
    EXPECT_EQ(results[0][k].y, results[1][k].y);
    EXPECT_EQ(results[0][k].theta, results[1][k].theta);
  }
}

TEST(SlamBackEnd, WithoutClosuresKeepsTheFrontEndsPoses) {
  SlamConfig config = test_config();
  config.loop_closure.enabled = false;
  const DriftingRun run = drive_with_drift(config, 0.02 * testing::kPi / 180, 3);
  SlamBackEnd back_end(config);
  const std::vector<Pose2D> poses = run_back_end(back_end, run);
  ASSERT_TRUE(back_end.stats().error.empty()) << back_end.stats().error;
  EXPECT_EQ(back_end.stats().searches, 0u);
  // The graph of front-end edges alone is consistent: its optimum is the input.
  for (std::size_t k = 0; k < poses.size(); ++k) {
    EXPECT_LT(testing::translation_error(poses[k], run.drifted[k]), 1e-6);
  }
  EXPECT_THROW(back_end.finish(), std::logic_error);
}

// Destroyed without finish() (the caller failed mid-run): returns promptly, the queue dropped.
TEST(SlamBackEnd, CanBeAbandonedWithScansQueued) {
  const SlamConfig config = test_config();
  const DriftingRun run = drive_with_drift(config, 0.0, 9);
  const auto t0 = std::chrono::steady_clock::now();
  {
    SlamBackEnd back_end(config);
    for (const NodeJob& job : run.jobs) EXPECT_TRUE(back_end.add_node(job));
  }
  std::cout << "abandoned in "
            << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()
            << " s\n";
}

}  // namespace
}  // namespace nlocsm::slam
