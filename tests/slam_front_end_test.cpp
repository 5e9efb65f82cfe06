// The SLAM front end end to end on logs the test writes itself: a robot driven through a
// building made of walls, ray-cast FLASER scans with range noise, noisy odometry, written in
// Carmen format and read back by the library's reader. The trajectory's errors must stay
// within bounds derived from the grid resolution and the noise, and below the odometry's.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "nlocsm/io/carmen_log.hpp"
#include "nlocsm/io/carmen_slam.hpp"
#include "nlocsm/sim/polygon_world.hpp"
#include "nlocsm/slam/slam_front_end.hpp"
#include "synthetic_carmen_log.hpp"

namespace nlocsm {
namespace {

using testing::make_log;
using testing::OdometryStyle;
using testing::SyntheticLog;
constexpr double kPi = testing::kPi;

struct SlamRun {
  std::vector<Pose2D> poses;
  std::vector<slam::ScanOutcome> outcomes;
  std::string odometry_source;
};

SlamRun run_slam(const std::string& text, bool use_odometry = true) {
  std::istringstream in(text);
  const io::CarmenLog log = io::parse_carmen_log(in, "synthetic.log");
  EXPECT_TRUE(log.problems.empty()) << log.problems.front();
  const slam::SlamConfig config;
  const io::CarmenSlamInput input = io::carmen_slam_input(log, config, use_odometry);
  slam::SlamFrontEnd fe(config, input.laser_mount);
  SlamRun run;
  for (const auto& s : input.scans) {
    const slam::ScanResult r = fe.add_scan(s);
    run.outcomes.push_back(r.outcome);
    run.poses.push_back(r.pose);
  }
  run.odometry_source = input.odometry_source;
  return run;
}

struct Errors {
  double mean_t = 0, max_t = 0, mean_r = 0, max_r = 0;  // per-step relation errors
  double max_abs = 0;  // largest position error, trajectories anchored at the first pose
};

Errors errors(const std::vector<Pose2D>& truth, const std::vector<Pose2D>& est) {
  Errors e;
  const Pose2D anchor = truth.front() * est.front().inverse();
  for (std::size_t k = 1; k < truth.size(); ++k) {
    const Pose2D d =
        (truth[k - 1].inverse() * truth[k]).inverse() * (est[k - 1].inverse() * est[k]);
    const double t = std::hypot(d.x, d.y), r = std::abs(normalize_angle(d.theta));
    e.mean_t += t;
    e.mean_r += r;
    e.max_t = std::max(e.max_t, t);
    e.max_r = std::max(e.max_r, r);
    const Pose2D a = anchor * est[k];
    e.max_abs = std::max(e.max_abs, std::hypot(a.x - truth[k].x, a.y - truth[k].y));
  }
  e.mean_t /= static_cast<double>(truth.size() - 1);
  e.mean_r /= static_cast<double>(truth.size() - 1);
  return e;
}

void print(const char* what, const Errors& e) {
  std::printf(
      "%s: step error mean %.4f m / %.3f deg, max %.4f m / %.3f deg; max position error "
      "%.3f m\n",
      what, e.mean_t, e.mean_r * 180 / kPi, e.max_t, e.max_r * 180 / kPi, e.max_abs);
}

double path_length(const std::vector<Pose2D>& poses) {
  double d = 0.0;
  for (std::size_t k = 1; k < poses.size(); ++k) {
    d += std::hypot(poses[k].x - poses[k - 1].x, poses[k].y - poses[k - 1].y);
  }
  return d;
}

// Bounds: 5 cm cells and 1 cm range noise. A match is good to well under a cell: the mean step
// error must stay under a quarter cell and one degree, no step off by more than two cells (each
// of its two poses off by up to one) or two degrees. Without loop closure the position drifts:
// four cells plus 1 % of the distance driven (the usual drift of a LiDAR front end; the grid's
// quantisation, not the noise, dominates it).
constexpr double kCell = 0.05;
void expect_within_bounds(const Errors& e, double driven) {
  EXPECT_LT(e.mean_t, kCell / 4);
  EXPECT_LT(e.mean_r, 1.0 * kPi / 180);
  EXPECT_LT(e.max_t, 2 * kCell);
  EXPECT_LT(e.max_r, 2.0 * kPi / 180);
  EXPECT_LT(e.max_abs, 4 * kCell + 0.01 * driven);
}

class SyntheticRun : public ::testing::TestWithParam<OdometryStyle> {};

TEST_P(SyntheticRun, TrajectoryWithinNoiseBoundsAndBetterThanOdometry) {
  // NLOCSM_SEED overrides the seed, to try others.
  const char* env = std::getenv("NLOCSM_SEED");
  const std::uint64_t seed =
      (env ? std::stoull(env) : 20261216) + static_cast<std::uint64_t>(GetParam());
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  const SyntheticLog log = make_log(GetParam(), seed);
  const SlamRun run = run_slam(log.text);
  ASSERT_EQ(run.poses.size(), log.truth.size());
  for (auto o : run.outcomes) {
    EXPECT_TRUE(o == slam::ScanOutcome::kFirst || o == slam::ScanOutcome::kMatched)
        << slam::to_string(o);
  }
  const Errors slam_e = errors(log.truth, run.poses);
  print("slam", slam_e);
  expect_within_bounds(slam_e, path_length(log.truth));
  if (GetParam() == OdometryStyle::kScanFields) {
    EXPECT_EQ(run.odometry_source, "scan odometry fields");
  } else if (GetParam() == OdometryStyle::kOdomChain) {
    EXPECT_EQ(run.odometry_source, "ODOM chain");
  } else {
    EXPECT_EQ(run.odometry_source, "none");
  }
  if (GetParam() != OdometryStyle::kNone) {
    const Errors odom_e = errors(log.truth, log.odometry);
    print("odometry", odom_e);
    EXPECT_LT(slam_e.mean_t, odom_e.mean_t / 2);
    EXPECT_LT(slam_e.max_abs, odom_e.max_abs / 2);
  }
}

INSTANTIATE_TEST_SUITE_P(Odometry, SyntheticRun,
                         ::testing::Values(OdometryStyle::kScanFields, OdometryStyle::kOdomChain,
                                           OdometryStyle::kNone),
                         [](const ::testing::TestParamInfo<OdometryStyle>& p) {
                           switch (p.param) {
                             case OdometryStyle::kScanFields:
                               return std::string("ScanFields");
                             case OdometryStyle::kOdomChain:
                               return std::string("OdomChain");
                             default:
                               return std::string("None");
                           }
                         });

// Replaces the corrected pose (fields 182-184 of a 180-reading FLASER) of every scan.
std::string with_garbage_poses(const std::string& text, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> junk(-1e4, 1e4);
  std::istringstream in(text);
  std::ostringstream out;
  out.precision(9);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("FLASER ", 0) == 0) {
      std::istringstream f(line);
      std::vector<std::string> tok;
      for (std::string t; f >> t;) tok.push_back(t);
      const std::size_t n = std::stoul(tok[1]);
      // Numbers, NaN or not numbers at all: the reader must not even parse them.
      const char* words[] = {"nan", "-", "garbage"};
      for (std::size_t k = 2 + n; k < 5 + n; ++k) {
        const double v = junk(rng);
        tok[k] = v > 5e3 ? std::string(words[static_cast<int>(v) % 3]) : std::to_string(v);
      }
      line.clear();
      for (const auto& t : tok) line += (line.empty() ? "" : " ") + t;
    }
    out << line << "\n";
  }
  return out.str();
}

TEST(SlamNoTruth, GarbageCorrectedPosesGiveTheIdenticalTrajectory) {
  for (OdometryStyle style : {OdometryStyle::kScanFields, OdometryStyle::kOdomChain}) {
    const std::uint64_t seed = 77 + static_cast<std::uint64_t>(style);
    SCOPED_TRACE("seed " + std::to_string(seed));
    const SyntheticLog log = make_log(style, seed);
    const std::string garbled = with_garbage_poses(log.text, seed);
    ASSERT_NE(garbled, log.text);
    const SlamRun a = run_slam(log.text), b = run_slam(garbled);
    ASSERT_EQ(a.poses.size(), b.poses.size());
    EXPECT_EQ(a.odometry_source, b.odometry_source);
    for (std::size_t k = 0; k < a.poses.size(); ++k) {
      ASSERT_EQ(a.poses[k].x, b.poses[k].x) << "scan " << k;
      ASSERT_EQ(a.poses[k].y, b.poses[k].y) << "scan " << k;
      ASSERT_EQ(a.poses[k].theta, b.poses[k].theta) << "scan " << k;
    }
  }
}

TEST(SlamNoOdometry, IgnoringTheLogsOdometryStillTracks) {
  const std::uint64_t seed = 4242;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  const SyntheticLog log = make_log(OdometryStyle::kScanFields, seed);
  const SlamRun run = run_slam(log.text, /*use_odometry=*/false);
  EXPECT_EQ(run.odometry_source, "not used");
  const Errors e = errors(log.truth, run.poses);
  print("slam --no-odometry", e);
  expect_within_bounds(e, path_length(log.truth));
}

// Scans and odometry a log should never hold: each keeps the prediction, is counted, and no
// pose becomes NaN.
TEST(SlamBadInput, EmptyScansGlitchesAndNaNsKeepThePrediction) {
  const SyntheticLog log = make_log(OdometryStyle::kScanFields, 5);
  std::istringstream in(log.text);
  const io::CarmenLog carmen = io::parse_carmen_log(in, "synthetic.log");
  const slam::SlamConfig config;
  io::CarmenSlamInput input = io::carmen_slam_input(carmen, config, true);
  ASSERT_GT(input.scans.size(), 40u);
  input.scans[10].points.clear();                               // no valid reading
  input.scans[20].odometry = Pose2D{1e9, -1e9, 0.0};            // an absurd jump
  input.scans[25].odometry = Pose2D{std::nan(""), 0.0, 0.0};    // not a number
  input.scans[30].points.assign(input.scans[30].points.size(),  // all points NaN
                                Eigen::Vector2d(std::nan(""), 0.0));
  input.scans[35].odometry.reset();  // no odometry: the previous motion
  slam::SlamFrontEnd fe(config, input.laser_mount);
  std::vector<slam::ScanResult> results;
  std::vector<Pose2D> poses;
  for (const auto& s : input.scans) {
    results.push_back(fe.add_scan(s));
    poses.push_back(results.back().pose);
  }
  EXPECT_EQ(results[10].outcome, slam::ScanOutcome::kNoPoints);
  EXPECT_EQ(results[10].pose.x, results[10].predicted.x);
  EXPECT_TRUE(results[20].odometry_rejected);
  EXPECT_TRUE(results[25].odometry_rejected);
  EXPECT_EQ(results[30].outcome, slam::ScanOutcome::kNoPoints);
  EXPECT_EQ(results[30].pose.x, results[30].predicted.x);
  EXPECT_EQ(results[30].pose.theta, results[30].predicted.theta);
  EXPECT_FALSE(results[35].odometry_rejected);
  EXPECT_EQ(results[35].outcome, slam::ScanOutcome::kMatched);
  for (const auto& p : poses) ASSERT_TRUE(p.is_finite());
  // The glitches cost at most a cell or so: the run stays on the truth.
  const Errors e = errors(log.truth, poses);
  print("slam with bad scans", e);
  EXPECT_LT(e.max_abs, 4 * kCell + 0.01 * path_length(log.truth));
  // The absurd jump did not stretch the map: the submaps hold the 24 m x 14 m floor and their
  // margins (10 m a side at most).
  ASSERT_FALSE(fe.active_submaps().empty());
  for (const auto& submap : fe.active_submaps()) {
    EXPECT_LT(submap->width() * 0.05, 24.0 + 2 * 10.0 + 30.0);
    EXPECT_LT(submap->height() * 0.05, 14.0 + 2 * 10.0 + 30.0);
  }
}

TEST(SlamFrontEnd, RefusesABadConfig) {
  slam::SlamConfig c;
  c.grid.resolution_m = -1;
  EXPECT_THROW(slam::SlamFrontEnd{c}, std::invalid_argument);
}

// Values that pass a plain range check but would make a run fail late or need absurd memory.
TEST(SlamConfig, RefusesValuesThatWouldFailLate) {
  auto refused = [](auto change) {
    slam::SlamConfig c;
    change(c);
    return slam::validate(c).has_value();
  };
  EXPECT_FALSE(refused([](slam::SlamConfig&) {}));
  EXPECT_TRUE(refused([](slam::SlamConfig& c) { c.grid.resolution_m = 0.001; }));
  EXPECT_TRUE(refused([](slam::SlamConfig& c) { c.range.max_range_m = 5000; }));
  EXPECT_TRUE(refused([](slam::SlamConfig& c) { c.window.linear_max_m = 20; }));
  EXPECT_TRUE(refused([](slam::SlamConfig& c) { c.window.angular_step_rad = 1e-6; }));
  EXPECT_TRUE(refused([](slam::SlamConfig& c) { c.window.angular_step_rad = 4e-5; }));
  EXPECT_TRUE(refused([](slam::SlamConfig& c) { c.window.max_odometry_step_m = 1000; }));
  // 0.49: a miss on a cell at the 0.97 clamp rounds back to the same 8-bit value.
  EXPECT_TRUE(refused([](slam::SlamConfig& c) { c.grid.miss_probability = 0.49; }));
  EXPECT_FALSE(refused([](slam::SlamConfig& c) { c.grid.miss_probability = 0.45; }));
}

// The first scans without a reading: the first with one starts the map (outcome kFirst), and
// matching starts after it.
TEST(SlamFrontEnd, MapStartsAtTheFirstScanWithPoints) {
  const SyntheticLog log = make_log(OdometryStyle::kScanFields, 9);
  std::istringstream in(log.text);
  const io::CarmenLog carmen = io::parse_carmen_log(in, "synthetic.log");
  const slam::SlamConfig config;
  io::CarmenSlamInput input = io::carmen_slam_input(carmen, config, true);
  input.scans[0].points.clear();
  input.scans[1].points.clear();
  slam::SlamFrontEnd fe(config, input.laser_mount);
  std::vector<slam::ScanOutcome> outcomes;
  std::vector<Pose2D> poses;
  for (const auto& s : input.scans) {
    const slam::ScanResult r = fe.add_scan(s);
    outcomes.push_back(r.outcome);
    poses.push_back(r.pose);
  }
  EXPECT_EQ(outcomes[0], slam::ScanOutcome::kNoPoints);
  EXPECT_EQ(outcomes[1], slam::ScanOutcome::kNoPoints);
  EXPECT_EQ(outcomes[2], slam::ScanOutcome::kFirst);
  EXPECT_EQ(outcomes[3], slam::ScanOutcome::kMatched);
  // Scan 2 sits where odometry put it; the run stays within the bounds after it.
  const Errors e = errors(log.truth, poses);
  print("slam from scan 2", e);
  EXPECT_LT(e.mean_t, kCell / 4);
}

// Which scans become nodes: in a sparse stream (a keyframe log: most scans past the node
// thresholds from the one before) every scan, even one that barely moved; at the sensor's rate
// only the moved ones, and one long step among short ones does not make the stream sparse.
TEST(SlamFrontEnd, EveryScanOfASparseStreamIsANode) {
  const std::uint64_t seed = 17;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  const sim::PolygonWorld world = testing::building();
  const sim::LaserModel laser = sim::half_circle_laser(30.0, testing::kRangeSigma);
  const std::vector<Pose2D> loop = testing::drive();  // 0.3 m, 12 deg a step
  auto nodes_of = [&](const std::vector<Pose2D>& truth, int sparse_window) {
    slam::SlamConfig config;
    config.nodes.sparse_window = sparse_window;
    slam::SlamFrontEnd fe(config, Pose2D{});
    std::mt19937_64 rng(seed);
    std::vector<bool> node;
    for (std::size_t k = 0; k < truth.size(); ++k) {
      slam::ScanInput in;
      in.stamp = static_cast<double>(k);
      in.points = world.simulate_scan(truth[k], laser, &rng);
      if (k > 0) in.odometry = (truth[k - 1].inverse() * truth[k]).normalized();
      node.push_back(fe.add_scan(in).node);
    }
    return node;
  };
  // Keyframes 0.6 m apart, one of them 2 cm after the one before.
  std::vector<Pose2D> sparse;
  for (std::size_t k = 0; k < 48; k += 2) {
    sparse.push_back(loop[k]);
    if (k == 22) sparse.push_back((loop[k] * Pose2D{0.02, 0.0, 0.0}).normalized());
  }
  const std::vector<bool> all = nodes_of(sparse, 8);
  EXPECT_EQ(std::count(all.begin(), all.end(), true), static_cast<long>(sparse.size()));
  EXPECT_FALSE(nodes_of(sparse, 0)[12]) << "without the rule the short step is no node";
  // The sensor's rate: each keyframe step in six, then one step of 0.6 m, then short ones.
  std::vector<Pose2D> dense;
  for (std::size_t k = 0; k + 1 < 12; ++k) {
    const Pose2D step = (loop[k].inverse() * loop[k + 1]).normalized();
    for (int i = 0; i < 6; ++i)
      dense.push_back(
          (loop[k] * Pose2D{step.x * i / 6, step.y * i / 6, step.theta * i / 6}).normalized());
  }
  const std::size_t jump = dense.size();
  dense.push_back((dense.back() * Pose2D{0.6, 0.0, 0.0}).normalized());
  for (int i = 1; i <= 3; ++i)
    dense.push_back((dense[jump] * Pose2D{0.05 * i, 0.0, 0.0}).normalized());
  const std::vector<bool> d = nodes_of(dense, 8);
  const auto count = std::count(d.begin(), d.end(), true);
  std::printf("sensor's rate: %ld nodes of %zu scans\n", static_cast<long>(count), dense.size());
  // One node per keyframe step (six short steps make one), the jump, the first scan, rounding.
  EXPECT_LE(count, static_cast<long>(dense.size() / 6 + 3));
  EXPECT_TRUE(d[jump]);
  EXPECT_FALSE(d[jump + 1]);
  EXPECT_FALSE(d[jump + 2]);
}

// A corrected log whose restart ODOM line after one scan is broken: still the ODOM chain (never
// the odometry fields, which are the corrected poses), and that scan has no odometry.
TEST(SlamOdometry, OneBrokenRestartLineKeepsTheOdomChain) {
  const SyntheticLog log = make_log(OdometryStyle::kOdomChain, 13);
  std::istringstream in(log.text);
  std::ostringstream out;
  int flasers = 0;
  bool broke = false;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("FLASER ", 0) == 0) ++flasers;
    if (!broke && flasers == 10 && line.rfind("ODOM ", 0) == 0) {
      line = line.substr(0, line.find(' ', 5));  // "ODOM x": a bad line, skipped
      broke = true;
    }
    out << line << "\n";
  }
  ASSERT_TRUE(broke);
  std::istringstream in2(out.str());
  const io::CarmenLog carmen = io::parse_carmen_log(in2, "broken.log");
  EXPECT_EQ(carmen.problems.size(), 1u);
  const slam::SlamConfig config;
  const io::CarmenSlamInput input = io::carmen_slam_input(carmen, config, true);
  EXPECT_EQ(input.odometry_source, "ODOM chain");
  EXPECT_FALSE(input.scans[10].odometry.has_value());
  EXPECT_TRUE(input.scans[11].odometry.has_value());
  slam::SlamFrontEnd fe(config, input.laser_mount);
  std::vector<Pose2D> poses;
  for (const auto& s : input.scans) poses.push_back(fe.add_scan(s).pose);
  expect_within_bounds(errors(log.truth, poses), path_length(log.truth));
}

}  // namespace
}  // namespace nlocsm
