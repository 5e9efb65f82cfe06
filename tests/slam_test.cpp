// The streaming SLAM object on scans at the sensor's rate: every scan tracked and given a pose,
// only moved scans inserted, the back end never waited for and still deterministic, the
// per-scan outputs (pose, covariance, corrections) consistent, bad input reported and survived.

#include "nlocsm/slam/slam.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <thread>

#include "nlocsm/sim/scenes.hpp"
#include "synthetic_stream.hpp"
#include "test_support.hpp"

namespace nlocsm::slam {
namespace {

using testing::aligned_errors;
using testing::office_stream;
using testing::Stream;
using testing::stream_scan;

constexpr double kCell = 0.05;

struct RunResult {
  std::vector<SlamUpdate> updates;
  std::vector<TrajectoryPose> trajectory;
  SlamStats stats;
};

// Feeds the stream; `pause_every` > 0 sleeps every that many scans, so that the worker idles;
// `in_step` waits for the worker after every scan.
RunResult run(const Stream& s, const SlamConfig& config, std::uint64_t seed, int pause_every = 0,
              bool in_step = false) {
  const sim::PolygonWorld world = sim::office_floor();
  std::mt19937_64 rng(seed);
  Slam slam(config);
  RunResult r;
  for (std::size_t k = 0; k < s.truth.size(); ++k) {
    r.updates.push_back(slam.add_scan(stream_scan(s, k, world, rng)));
    if (pause_every > 0 && k % static_cast<std::size_t>(pause_every) == 0)
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    if (in_step) slam.wait_for_back_end();
  }
  slam.finish();
  r.trajectory = slam.trajectory();
  r.stats = slam.stats();
  return r;
}

// Two trajectories equal to the bit; the first scan where they part, when they do.
::testing::AssertionResult same_poses(const std::vector<TrajectoryPose>& a,
                                      const std::vector<TrajectoryPose>& b) {
  if (a.size() != b.size())
    return ::testing::AssertionFailure() << a.size() << " poses against " << b.size();
  for (std::size_t k = 0; k < a.size(); ++k) {
    const Pose2D& p = a[k].pose;
    const Pose2D& q = b[k].pose;
    if (p.x != q.x || p.y != q.y || p.theta != q.theta) {
      return ::testing::AssertionFailure() << "scan " << k << ": " << p.x << " " << p.y << " "
                                           << p.theta << " against " << q.x << " " << q.y << " "
                                           << q.theta;
    }
  }
  return ::testing::AssertionSuccess();
}

// Position error of each pose after anchoring the estimate at the first truth pose.
std::vector<double> errors(const std::vector<TrajectoryPose>& est, const std::vector<Pose2D>& truth) {
  std::vector<double> e;
  for (std::size_t k = 0; k < est.size(); ++k) {
    const Pose2D p = truth.front() * est[k].pose;
    e.push_back(std::hypot(p.x - truth[k].x, p.y - truth[k].y));
  }
  return e;
}

double distance_to_wall(const sim::PolygonWorld& world, const Eigen::Vector2d& p) {
  double best = INFINITY;
  for (const sim::Wall& w : world.walls()) {
    const Eigen::Vector2d d = w.b - w.a;
    const double t = std::clamp((p - w.a).dot(d) / d.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (w.a + t * d - p).norm());
  }
  return best;
}

double mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

double path_length(const std::vector<Pose2D>& poses) {
  double d = 0.0;
  for (std::size_t k = 1; k < poses.size(); ++k)
    d += std::hypot(poses[k].x - poses[k - 1].x, poses[k].y - poses[k - 1].y);
  return d;
}

TEST(Slam, TracksEveryScanAtTheSensorRateAndInsertsOnlyMovedOnes) {
  const std::uint64_t seed = 20261218;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  const Stream s = office_stream(2, 0, 0, seed);
  const SlamConfig config;
  const RunResult r = run(s, config, seed);
  ASSERT_EQ(r.trajectory.size(), s.truth.size());
  ASSERT_EQ(r.stats.scans, s.truth.size());
  for (std::size_t k = 0; k < s.truth.size(); ++k) EXPECT_EQ(r.trajectory[k].stamp, s.stamps[k]);
  EXPECT_EQ(r.stats.outcomes[static_cast<int>(ScanOutcome::kMatched)], s.truth.size() - 1);
  // Nodes: one per min_translation_m driven or min_rotation_rad turned, give or take the
  // turns and the steps (5 cm, 2 degrees) that overshoot a threshold.
  double turned = 0.0;
  for (std::size_t k = 1; k < s.truth.size(); ++k)
    turned += std::abs(normalize_angle(s.truth[k].theta - s.truth[k - 1].theta));
  const double driven = path_length(s.truth);
  const double most = driven / config.nodes.min_translation_m + turned / config.nodes.min_rotation_rad;
  std::printf("%zu scans, %zu nodes (at most %.0f by the thresholds), %.1f m driven\n",
              r.stats.scans, r.stats.nodes, most, driven);
  EXPECT_LT(static_cast<double>(r.stats.nodes), most + 2);
  EXPECT_GT(static_cast<double>(r.stats.nodes), 0.5 * most);
  EXPECT_LT(r.stats.nodes, r.stats.scans / 3);
  // Accuracy: the loop is closed (the second pass matches the first): the mean error stays
  // under a quarter cell and no pose strays two cells, though the odometry drifts metres.
  const std::vector<double> e = errors(r.trajectory, s.truth);
  double worst = 0.0;
  for (double x : e) worst = std::max(worst, x);
  std::vector<TrajectoryPose> odom;
  for (std::size_t k = 0; k < s.odometry.size(); ++k)
    odom.push_back({s.stamps[k], s.truth.front().inverse() * s.odometry[k]});
  const std::vector<double> eo = errors(odom, s.truth);
  std::printf("position error: mean %.4f m, worst %.4f m; odometry's worst %.3f m; closures %zu\n",
              mean(e), worst, *std::max_element(eo.begin(), eo.end()),
              r.stats.back_end.accepted);
  EXPECT_LT(mean(e), kCell / 4);
  EXPECT_LT(worst, 2 * kCell);
  EXPECT_GT(*std::max_element(eo.begin(), eo.end()), 10 * worst);
  EXPECT_GT(r.stats.back_end.accepted, 0u);
  EXPECT_EQ(r.stats.back_end.nodes_refused, 0u);
  EXPECT_TRUE(r.stats.back_end.error.empty()) << r.stats.back_end.error;
}

// The worker is never waited for, yet the final trajectory does not depend on how far it got:
// a run as fast as possible and one that lets the worker idle give the same poses to the bit.
TEST(Slam, FinalTrajectoryDoesNotDependOnTheWorkersTiming) {
  const std::uint64_t seed = 5;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  const Stream s = office_stream(1, 0, 1, seed);
  const SlamConfig config;
  const RunResult fast = run(s, config, seed);
  const RunResult slow = run(s, config, seed, /*pause_every=*/10);
  ASSERT_TRUE(same_poses(fast.trajectory, slow.trajectory));
  EXPECT_EQ(fast.stats.back_end.accepted, slow.stats.back_end.accepted);
  // The per-call poses carry whatever correction had been published: they may differ, but each
  // is the front end's pose with that correction applied.
  for (const SlamUpdate& u : fast.updates) {
    const Pose2D p = u.map_to_local * u.local_pose;
    ASSERT_NEAR(p.x, u.pose.x, 1e-9);
    ASSERT_NEAR(p.y, u.pose.y, 1e-9);
  }
}

// Handing the heap's free pages back (malloc_trim after trims) changes memory, never a result;
// both runs as fast as they go, trimming heavily.
TEST(Slam, ReleasingMemoryAfterTrimsChangesNoPose) {
  const std::uint64_t seed = 6;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  const Stream s = office_stream(3, 0, 0, seed);
  SlamConfig keep;
  keep.trimming.fresh_submaps = 2;  // trims on the second pass already
  keep.trimming.release_memory_every = 0;
  SlamConfig release = keep;
  release.trimming.release_memory_every = 1;
  const RunResult ra = run(s, keep, seed);
  const RunResult rb = run(s, release, seed);
  ASSERT_GT(ra.stats.back_end.trimmed_submaps, 0u);
  EXPECT_EQ(ra.stats.back_end.trimmed_submaps, rb.stats.back_end.trimmed_submaps);
  ASSERT_TRUE(same_poses(ra.trajectory, rb.trajectory));
}

// Heavy trimming while the worker is far behind: nodes the caller still holds as recent when the
// stream ends are trimmed while finish() drains the queue. Their scans must follow the trim's
// forwarding, as they do when the worker keeps up; a fast caller and one that waits for the
// worker after every scan give the same poses to the bit. (The wide, every-node search keeps the
// worker behind the caller.)
TEST(Slam, TrimmedNodesTheCallerStillHeldFollowTheirForwarding) {
  const std::uint64_t seed = 6;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  const Stream s = office_stream(3, 0, 0, seed);
  SlamConfig config;
  config.trimming.fresh_submaps = 2;
  config.loop_closure.node_stride = 1;
  config.loop_closure.linear_window_m = config.loop_closure.max_linear_window_m;
  const RunResult fast = run(s, config, seed);
  const RunResult step = run(s, config, seed, 0, /*in_step=*/true);
  std::printf("fast caller: at most %zu nodes waiting; trimmed %zu submaps, %zu nodes\n",
              fast.stats.back_end.max_nodes_waiting, fast.stats.back_end.trimmed_submaps,
              fast.stats.back_end.trimmed_nodes);
  ASSERT_GT(fast.stats.back_end.trimmed_nodes, 0u);
  EXPECT_GT(fast.stats.back_end.max_nodes_waiting, 10u);  // the worker was behind
  EXPECT_EQ(fast.stats.back_end.trimmed_nodes, step.stats.back_end.trimmed_nodes);
  ASSERT_TRUE(same_poses(fast.trajectory, step.trajectory));
}

// map = map_to_odom * odometry, and the covariance is a covariance.
TEST(Slam, PerScanOutputsAreConsistent) {
  const std::uint64_t seed = 11;
  const Stream s = office_stream(1, 0, 0, seed);
  const sim::PolygonWorld world = sim::office_floor();
  std::mt19937_64 rng(seed);
  Slam slam;
  for (std::size_t k = 0; k < s.truth.size(); ++k) {
    const SlamScan scan = stream_scan(s, k, world, rng);
    const SlamUpdate u = slam.add_scan(scan);
    ASSERT_EQ(u.index, k);
    ASSERT_TRUE(u.map_to_odom.has_value());
    const Pose2D back = *u.map_to_odom * *scan.odometry;
    ASSERT_NEAR(back.x, u.pose.x, 1e-9);
    ASSERT_NEAR(back.y, u.pose.y, 1e-9);
    ASSERT_NEAR(normalize_angle(back.theta - u.pose.theta), 0.0, 1e-9);
    ASSERT_TRUE(u.covariance.allFinite());
    ASSERT_LT((u.covariance - u.covariance.transpose()).cwiseAbs().maxCoeff(), 1e-12);
    const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(u.covariance).eigenvalues();
    ASSERT_GT(ev.minCoeff(), 0.0) << k;
    if (u.outcome == ScanOutcome::kMatched) {
      // A scan that sees walls all round: within a few cells, and never below the floor.
      const CovarianceConfig& c = slam.config().covariance;
      ASSERT_GE(u.covariance(0, 0), c.min_translation_sigma_m * c.min_translation_sigma_m);
      ASSERT_LT(std::sqrt(u.covariance(0, 0)), 3 * kCell) << k;
      ASSERT_LT(std::sqrt(u.covariance(2, 2)), 3.0 * M_PI / 180) << k;
    }
  }
}

// In a featureless corridor the position along its axis is not observed: the covariance says
// so, metres along and centimetres across.
TEST(Slam, CovarianceIsLargeAlongACorridor) {
  const sim::Scene corridor = sim::corridor();  // 2 m x 30 m along x
  sim::LaserModel laser = testing::stream_laser();
  laser.range_max = 8.0;  // the corridor's ends out of sight
  std::mt19937_64 rng(3);
  SlamConfig config;
  Slam slam(config);
  const Pose2D start{15.0, 1.0, 0.0};
  SlamUpdate u;
  for (int k = 0; k < 20; ++k) {
    const Pose2D truth{15.0 + 0.02 * k, 1.0, 0.0};
    u = slam.add_scan({0.1 * k, corridor.world.simulate_scan(truth, laser, &rng),
                       start.inverse() * truth});
  }
  std::printf("corridor covariance: x %.3g m^2, y %.3g m^2 (outcome %s)\n", u.covariance(0, 0),
              u.covariance(1, 1), to_string(u.outcome));
  EXPECT_EQ(u.outcome, ScanOutcome::kDegenerate);
  EXPECT_GT(u.covariance(0, 0), 100 * u.covariance(1, 1));
  EXPECT_LT(std::sqrt(u.covariance(1, 1)), 2 * kCell);
}

// A robot standing still adds no node (but one when it has waited max_interval_s).
TEST(Slam, StandingStillAddsNothingButAgedNodes) {
  const std::uint64_t seed = 8;
  const Stream s = office_stream(0, 1000, 0, seed);  // 100 s standing
  SlamConfig config;
  config.nodes.max_interval_s = 29.95;
  const RunResult r = run(s, config, seed);
  // The first scan, then one at 30, 60 and 90 s.
  EXPECT_EQ(r.stats.nodes, 4u);
  ASSERT_EQ(r.trajectory.size(), s.truth.size());
  config.nodes.max_interval_s = 0.0;
  EXPECT_EQ(run(s, config, seed).stats.nodes, 1u);
}

// Bad input never stops the run nor loses a scan: each is reported and handled as documented.
TEST(Slam, BadInputIsReportedAndSurvived) {
  const std::uint64_t seed = 17;
  const Stream s = office_stream(1, 0, 0, seed);
  const sim::PolygonWorld world = sim::office_floor();
  std::mt19937_64 rng(seed);
  Slam slam;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::size_t backwards = 0;
  for (std::size_t k = 0; k < s.truth.size(); ++k) {
    SlamScan scan = stream_scan(s, k, world, rng);
    if (k == 50) scan.points.clear();  // no reading
    if (k == 60) {
      for (auto& p : scan.points) p.x() = nan;  // all NaN
    }
    if (k == 70) {
      scan.points[3] = {nan, 1.0};
      scan.points[9] = {INFINITY, 0.0};
    }
    if (k == 80) scan.odometry = Pose2D{nan, 0.0, 0.0};  // not a number
    if (k == 90) scan.odometry = Pose2D{1e6, -1e6, 0.0};  // a jump
    if (k == 100) scan.odometry.reset();                  // none
    if (k == 110) {
      scan.stamp -= 5.0;  // goes back
      ++backwards;
    }
    if (k == 120) scan.stamp = nan;  // not a stamp
    const SlamUpdate u = slam.add_scan(scan);
    ASSERT_TRUE(u.pose.is_finite()) << k;
    ASSERT_TRUE(u.covariance.allFinite()) << k;
    if (k == 50 || k == 60) {
      EXPECT_EQ(u.outcome, ScanOutcome::kNoPoints) << k;
    }
    if (k == 70) {
      EXPECT_EQ(u.outcome, ScanOutcome::kMatched);
    }
    if (k == 80 || k == 90 || k == 91) {
      EXPECT_TRUE(u.odometry_rejected) << k;
    }
    if (k == 110) {
      EXPECT_TRUE(u.stamp_backwards);
    }
  }
  slam.finish();
  const SlamStats st = slam.stats();
  EXPECT_EQ(st.scans, s.truth.size());
  EXPECT_EQ(st.outcomes[static_cast<int>(ScanOutcome::kNoPoints)], 2u);
  // 80 (not a number) and 90 (the jump), and 91, whose increment from 90's glitched pose is the
  // jump back (the last finite odometry is the reference, as after a reset of the odometry).
  EXPECT_EQ(st.odometry_rejected, 3u);
  // 110 goes back 5 s, and the next scan is still before 110's original stamp... but after
  // 110's new one; only 110 itself goes back (120 is not a number, and is not compared).
  EXPECT_EQ(st.stamps_backwards, backwards);
  EXPECT_EQ(st.stamps_not_finite, 1u);
  const auto traj = slam.trajectory();
  ASSERT_EQ(traj.size(), s.truth.size());
  for (const auto& p : traj) ASSERT_TRUE(p.pose.is_finite());
  // The glitches cost a cell at most: the run stays on the truth, and the map on the floor.
  const std::vector<double> e = errors(traj, s.truth);
  EXPECT_LT(mean(e), kCell / 2);
  const ProbabilityGrid map = slam.map();
  EXPECT_LT(map.width() * map.resolution(), 24.0 + 2.0);
  EXPECT_LT(map.height() * map.resolution(), 14.0 + 2.0);
  EXPECT_THROW(slam.add_scan(stream_scan(s, 0, world, rng)), std::logic_error);
}

// map() and trajectory() can be called at any time; the map's walls are where the floor's are.
TEST(Slam, MapAndTrajectoryAtAnyTime) {
  const std::uint64_t seed = 23;
  const Stream s = office_stream(1, 0, 0, seed);
  const sim::PolygonWorld world = sim::office_floor();
  std::mt19937_64 rng(seed);
  Slam slam;
  EXPECT_TRUE(slam.map().empty());
  EXPECT_TRUE(slam.trajectory().empty());
  for (std::size_t k = 0; k < s.truth.size(); ++k) {
    slam.add_scan(stream_scan(s, k, world, rng));
    if (k == s.truth.size() / 2) {
      EXPECT_EQ(slam.trajectory().size(), k + 1);
      EXPECT_FALSE(slam.map().empty());
    }
  }
  slam.finish();
  slam.finish();  // idempotent
  const ProbabilityGrid map = slam.map();
  // Occupied cells (p > 0.65) lie on a wall: within two cells of one, in the truth's frame.
  const Pose2D to_truth = s.truth.front();
  int occupied = 0, off = 0;
  for (int j = 0; j < map.height(); ++j) {
    for (int i = 0; i < map.width(); ++i) {
      if (map.probability({i, j}) <= 0.65f) continue;
      ++occupied;
      const Eigen::Vector2d w = to_truth.transform(map.cell_center({i, j}));
      if (distance_to_wall(world, w) > 2 * kCell) ++off;
    }
  }
  std::printf("occupied cells %d, off the walls %d\n", occupied, off);
  EXPECT_GT(occupied, 1000);
  EXPECT_LT(off, occupied / 100);
}

// A full queue never blocks the caller and loses no scan: the nodes it refuses stay tracked
// scans with poses, and a finished submap still reaches the graph.
TEST(Slam, AFullQueueRefusesNodesButKeepsEveryScan) {
  const std::uint64_t seed = 29;
  const Stream s = office_stream(1, 0, 0, seed);
  SlamConfig config;
  config.back_end.queue_capacity = 1;
  // Every node searches every submap, and every finished submap every older node: the worker
  // falls behind the caller.
  config.loop_closure.node_stride = 1;
  config.loop_closure.max_submaps_per_node = 1000;
  config.loop_closure.max_older_searches = 100000;
  const RunResult r = run(s, config, seed);
  std::printf("nodes %zu, refused %zu, received %zu, at most %zu waiting\n", r.stats.nodes,
              r.stats.back_end.nodes_refused, r.stats.back_end.nodes_received,
              r.stats.back_end.max_nodes_waiting);
  ASSERT_EQ(r.trajectory.size(), s.truth.size());
  EXPECT_EQ(r.stats.back_end.nodes_received, r.stats.nodes);
  // One, and the nodes that finished a submap past it (always taken: a submap must reach the
  // graph).
  const std::size_t made = r.stats.nodes + r.stats.back_end.nodes_refused;
  EXPECT_LE(r.stats.back_end.max_nodes_waiting,
            1 + made / static_cast<std::size_t>(config.submaps.nodes_per_submap));

  for (const auto& p : r.trajectory) ASSERT_TRUE(p.pose.is_finite());
  EXPECT_LT(mean(errors(r.trajectory, s.truth)), kCell);
}

TEST(Slam, RefusesBadConfigAndMount) {
  SlamConfig c;
  c.nodes.min_translation_m = -1;
  EXPECT_THROW(Slam{c}, std::invalid_argument);
  EXPECT_THROW((Slam{SlamConfig{}, Pose2D{NAN, 0, 0}}), std::invalid_argument);
}

// A saved state continues: the second session starts where the first ended and matches its map
// (closures into the old submaps); its poses are as good as those of one session over both.
TEST(Slam, ResumesFromItsState) {
  const std::uint64_t seed = 31;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  const Stream s = office_stream(2, 0, 0, seed);
  const sim::PolygonWorld world = sim::office_floor();
  std::vector<SlamScan> scans;
  {
    std::mt19937_64 rng(seed);
    for (std::size_t k = 0; k < s.truth.size(); ++k) scans.push_back(stream_scan(s, k, world, rng));
  }
  const std::size_t half = s.truth.size() / 2;
  // One session over both loops.
  std::vector<Pose2D> whole;
  {
    Slam one;
    for (const SlamScan& scan : scans) one.add_scan(scan);
    one.finish();
    for (const auto& p : one.trajectory()) whole.push_back(p.pose);
  }
  // Two sessions, the second from the first's state.
  SlamState state;
  {
    Slam first;
    for (std::size_t k = 0; k < half; ++k) first.add_scan(scans[k]);
    first.finish();
    state = first.state();
  }
  ASSERT_FALSE(state.nodes.empty());
  ASSERT_FALSE(state.submaps.empty());
  EXPECT_EQ(state.scans, half);
  Slam second(state);
  for (std::size_t k = half; k < scans.size(); ++k) {
    SlamScan scan = scans[k];
    // The second session's odometry starts anew, at its own origin.
    scan.odometry = s.odometry[half].inverse() * *scan.odometry;
    second.add_scan(scan);
  }
  second.finish();
  const auto traj = second.trajectory();
  ASSERT_EQ(traj.size(), s.truth.size() - half);
  std::vector<Pose2D> resumed, whole_second, truth_second;
  for (std::size_t k = 0; k < traj.size(); ++k) {
    resumed.push_back(traj[k].pose);
    whole_second.push_back(whole[half + k]);
    truth_second.push_back(s.truth[half + k]);
  }
  const double e_resumed = mean(aligned_errors(resumed, truth_second));
  const double e_whole = mean(aligned_errors(whole_second, truth_second));
  const SlamStats st = second.stats();
  std::printf("second half: mean error %.4f m resumed, %.4f m in one session; %zu closures\n",
              e_resumed, e_whole, st.back_end.accepted);
  // Within 10 % of one session, or a tenth of a cell.
  EXPECT_LT(e_resumed, std::max(1.1 * e_whole, e_whole + kCell / 10));
  EXPECT_GT(st.back_end.accepted, 0u);
  // The second session is in the first one's frame: its first pose is where the first ended.
  const Pose2D start = s.truth.front() * traj.front().pose;
  EXPECT_LT(std::hypot(start.x - s.truth[half].x, start.y - s.truth[half].y), 3 * kCell);
  // A different grid resolution cannot continue the saved submaps.
  SlamConfig other;
  other.grid.resolution_m = 0.1;
  EXPECT_THROW((Slam{state, other}), std::invalid_argument);
}

}  // namespace
}  // namespace nlocsm::slam
