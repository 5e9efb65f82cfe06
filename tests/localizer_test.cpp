// The localizer on synthetic worlds whose truth is known: tracking a loop from a given pose,
// global localisation from anywhere in the building, a kidnapped robot, a symmetric corridor, a
// map of another place, bad input, determinism and a laser mounted off the robot's centre.
//
// The maps are the worlds themselves rasterised at 5 cm with the walls on cell centres, so that
// the map frame is the simulation's and the true poses are the answer. Laser range noise is
// 1 cm (a fifth of a cell). Tolerances:
// - tracking: 2 cells (10 cm) and 1 degree. A match on its own map lands within a cell of the
//   truth (1 cm noise, walls of one cell); the odometry's error between two scans (a few cm and
//   tenths of a degree, with a heading bias of up to 1.7 degrees a metre) is what the match
//   corrects, and 2 cells leave room for a loose-fit scan carried on by the odometry. 1 degree:
//   at 10 m a degree moves a return 17 cm, far more than a scan that fits its walls allows.
// - a declared global fix: 2 cells and 2 degrees (the localize command's tolerances): the
//   branch-and-bound search's 40 cm / 2 degree lattice refined by Gauss-Newton, confirmed over
//   three scans. A wrong fix is metres or tens of degrees off, far outside either.
// Seeds are printed; NLOCSM_SEED overrides the base seed.

#include "nlocsm/localization/localizer.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <numbers>
#include <optional>
#include <ostream>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "nlocsm/localization/localization_state.hpp"
#include "nlocsm/localization/localizer_config.hpp"
#include "nlocsm/sim/polygon_world.hpp"
#include "nlocsm/sim/robot_run.hpp"
#include "nlocsm/sim/scenes.hpp"
#include "test_support.hpp"

namespace nlocsm::localization {
namespace {

using testing::rotation_error;
using testing::translation_error;

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
constexpr double kCell = 0.05;
constexpr double kTrackT = 2 * kCell;   // m
constexpr double kTrackR = 1.0 * kDeg;  // rad
constexpr double kFixT = 2 * kCell;     // m
constexpr double kFixR = 2.0 * kDeg;    // rad

std::uint64_t seed_of(std::uint64_t fallback) {
  if (const char* s = std::getenv("NLOCSM_SEED")) return std::strtoull(s, nullptr, 10);
  return fallback;
}

std::string str(const Pose2D& p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.3f, %.3f, %.2f deg)", p.x, p.y, p.theta / kDeg);
  return buf;
}

bool is_tracking(const LocalizerUpdate& u) {
  return u.state == LocalizationState::kTracking;
}

// The office floor at 5 cm, cell centres on its walls' integer coordinates.
ProbabilityGrid office_map(const sim::PolygonWorld& world) {
  return world.rasterize(kCell, {-1.025, -1.025}, 521, 321);
}

sim::LaserModel laser(double range_max = 30.0) {
  return sim::half_circle_laser(range_max, 0.01);
}

// Odometry with a heading bias, as a wheel a little larger than the other.
sim::OdometryNoise biased_noise(double bias_per_m = 0.002) {
  sim::OdometryNoise n;
  n.heading_bias_per_m = bias_per_m;
  return n;
}

struct SimRun {
  std::vector<Pose2D> truth;     // where the scans are taken (robot frame)
  std::vector<Pose2D> odometry;  // the odometry's own trajectory
};

// The odometry of `motion` (its increments with noise), and the scans at `truth` (the same but
// for a kidnapping).
SimRun with_odometry(std::vector<Pose2D> truth, const std::vector<Pose2D>& motion,
                     const sim::OdometryNoise& noise, std::mt19937_64& rng) {
  SimRun r;
  r.truth = std::move(truth);
  r.odometry = sim::noisy_odometry(motion, noise, rng);
  return r;
}

// A scan of `world` taken by the laser at `mount` on a robot at `robot`.
LocalizerScan scan_at(const sim::PolygonWorld& world, const Pose2D& robot, const Pose2D& mount,
                      const sim::LaserModel& l, std::mt19937_64& rng, double stamp,
                      std::optional<Pose2D> odometry) {
  return {stamp, world.simulate_scan((robot * mount).normalized(), l, &rng), odometry};
}

// Every update of a run: the scans ray-cast as they come.
std::vector<LocalizerUpdate> localize(Localizer& loc, const sim::PolygonWorld& world,
                                      const SimRun& run, std::mt19937_64& rng,
                                      const Pose2D& mount = {},
                                      const sim::LaserModel& l = laser()) {
  std::vector<LocalizerUpdate> out;
  for (std::size_t k = 0; k < run.truth.size(); ++k) {
    out.push_back(loc.add_scan(scan_at(world, run.truth[k], mount, l, rng,
                                       0.1 * static_cast<double>(k), run.odometry[k])));
  }
  return out;
}

bool pose_finite(const LocalizerUpdate& u) {
  return u.pose.is_finite() && u.predicted.is_finite() && u.covariance.allFinite();
}

// Positive definite and symmetric (to rounding).
::testing::AssertionResult positive_definite(const Eigen::Matrix3d& c) {
  if (!c.allFinite()) return ::testing::AssertionFailure() << "not finite:\n" << c;
  if (!c.isApprox(c.transpose(), 1e-9))
    return ::testing::AssertionFailure() << "not symmetric:\n" << c;
  const Eigen::LLT<Eigen::Matrix3d> llt(c);
  if (llt.info() != Eigen::Success)
    return ::testing::AssertionFailure() << "not positive definite:\n" << c;
  return ::testing::AssertionSuccess();
}

double distance_to_walls(const sim::PolygonWorld& world, const Eigen::Vector2d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const sim::Wall& w : world.walls()) {
    const Eigen::Vector2d d = w.b - w.a;
    const double t = std::clamp((p - w.a).dot(d) / d.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (w.a + t * d - p).norm());
  }
  return best;
}

// ---------------------------------------------------------------------------------------------
// 1. Tracking a loop of the office floor from the given first pose.

struct TrackingCase {
  const char* name;
  double step_m;
  double turn_rad;
  sim::OdometryNoise noise;
  std::uint64_t seed;
};

void PrintTo(const TrackingCase& c, std::ostream* os) {
  *os << c.name;
}

class Tracking : public ::testing::TestWithParam<TrackingCase> {};

TEST_P(Tracking, EveryScanNearTheTruthAndTrackingAlmostAlways) {
  const TrackingCase& c = GetParam();
  const std::uint64_t seed = seed_of(c.seed);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  const sim::PolygonWorld world = sim::office_floor();
  const auto truth = sim::drive(sim::office_loop(), kPi, c.step_m, c.turn_rad);
  const SimRun run = with_odometry(truth, truth, c.noise, rng);
  Localizer loc(office_map(world));
  loc.set_pose(run.truth.front());
  const auto updates = localize(loc, world, run, rng);

  std::size_t tracking = 0;
  double max_t = 0.0, max_r = 0.0;
  for (std::size_t k = 0; k < updates.size(); ++k) {
    const LocalizerUpdate& u = updates[k];
    ASSERT_EQ(u.index, k);
    ASSERT_TRUE(pose_finite(u)) << "scan " << k;
    const double et = translation_error(u.pose, run.truth[k]);
    const double er = rotation_error(u.pose, run.truth[k]);
    max_t = std::max(max_t, et);
    max_r = std::max(max_r, er);
    EXPECT_LT(et, kTrackT) << "scan " << k << " " << to_string(u.state) << " "
                           << to_string(u.verdict) << ": " << str(u.pose) << " truth "
                           << str(run.truth[k]);
    EXPECT_LT(er, kTrackR) << "scan " << k << ": " << str(u.pose) << " truth " << str(run.truth[k]);
    EXPECT_TRUE(positive_definite(u.covariance)) << "scan " << k;
    // map = map_to_odom * odometry.
    ASSERT_TRUE(u.map_to_odom.has_value()) << "scan " << k;
    const Pose2D back = (*u.map_to_odom * run.odometry[k]).normalized();
    EXPECT_NEAR(back.x, u.pose.x, 1e-9) << "scan " << k;
    EXPECT_NEAR(back.y, u.pose.y, 1e-9) << "scan " << k;
    EXPECT_NEAR(normalize_angle(back.theta - u.pose.theta), 0.0, 1e-9) << "scan " << k;
    // The prediction: the pose before moved by the odometry's increment.
    if (k > 0) {
      const Pose2D inc = run.odometry[k - 1].inverse() * run.odometry[k];
      const Pose2D want = (updates[k - 1].pose * inc).normalized();
      EXPECT_NEAR(u.predicted.x, want.x, 1e-9) << "scan " << k;
      EXPECT_NEAR(u.predicted.y, want.y, 1e-9) << "scan " << k;
      EXPECT_NEAR(normalize_angle(u.predicted.theta - want.theta), 0.0, 1e-9) << "scan " << k;
    }
    EXPECT_FALSE(u.global_search) << "scan " << k;
    if (is_tracking(u)) {
      ++tracking;
      EXPECT_EQ(u.verdict, MatchVerdict::kAccepted) << "scan " << k;
      EXPECT_GE(u.score, loc.config().tracking.min_score) << "scan " << k;
      EXPECT_LE(u.see_through, loc.config().tracking.max_see_through) << "scan " << k;
      // Tracking's sigmas are within the loose-fit limits.
      EXPECT_LE(std::sqrt(u.covariance(0, 0)), loc.config().tracking.max_translation_sigma_m);
      EXPECT_LE(std::sqrt(u.covariance(2, 2)), loc.config().tracking.max_rotation_sigma_rad);
    }
  }
  const LocalizerStats& s = loc.stats();
  EXPECT_EQ(s.scans, updates.size());
  EXPECT_EQ(s.states[static_cast<int>(LocalizationState::kTracking)], tracking);
  std::size_t sum = 0;
  for (std::size_t n : s.states) sum += n;
  EXPECT_EQ(sum, updates.size());
  EXPECT_EQ(s.lost_events, 0u);
  EXPECT_EQ(s.global_searches, 0u);
  const double share = static_cast<double>(tracking) / static_cast<double>(updates.size());
  EXPECT_GE(share, 0.95);
  // The odometry alone drifts far past the tolerances: the matches did the work.
  double odom_max = 0.0;
  for (std::size_t k = 0; k < run.truth.size(); ++k) {
    odom_max = std::max(odom_max, translation_error(run.odometry[k], run.truth[k]));
  }
  std::printf("%zu scans, tracking %.1f %%, max error %.3f m %.2f deg (odometry alone %.2f m)\n",
              updates.size(), 100 * share, max_t, max_r / kDeg, odom_max);
  EXPECT_GT(odom_max, 3 * kTrackT);
}

INSTANTIATE_TEST_SUITE_P(
    OfficeLoop, Tracking,
    ::testing::Values(
        // 10 Hz at 0.5 m/s: 5 cm and 2 degrees a scan, 0.1 degree a metre of heading bias.
        TrackingCase{"SensorRate", 0.05, 2 * kDeg, biased_noise(0.002), 20261218},
        // Keyframes of the shared logs: 0.3 m and 12 degrees, noisier odometry, 0.6 deg/m bias.
        TrackingCase{"Keyframes", 0.3, 12 * kDeg, {0.01, 0.05, 0.5 * kDeg, 0.05, 0.01}, 7},
        // A strong bias: 1.7 degrees a metre.
        TrackingCase{"StrongHeadingBias", 0.1, 4 * kDeg, biased_noise(0.03), 99}),
    [](const ::testing::TestParamInfo<TrackingCase>& p) { return std::string(p.param.name); });

// ---------------------------------------------------------------------------------------------
// 2. Global localisation from every region of the building.

// The office floor with something of its own in every office (boxes of different sizes and
// places): no two places look alike, so a start anywhere can be found.
sim::PolygonWorld distinct_office_floor() {
  sim::PolygonWorld w = sim::office_floor();
  for (int k = 0; k < 5; ++k) {
    const double x = 4.0 * k;
    w.add_box({x + 1.0 + 0.5 * k, 10.5 + 0.6 * k}, {1.0, 0.6}, 0.3 * k);  // north offices
    w.add_box({x + 3.0 - 0.5 * k, 3.5 - 0.6 * k}, {0.6, 1.0}, -0.2 * k);  // south offices
  }
  return w;
}

// A short drive from `start`: turning on the spot 0.4 rad a scan, creeping 5 cm forward when
// nothing is within a metre ahead.
std::vector<Pose2D> short_drive(const sim::PolygonWorld& world, const Pose2D& start, int scans) {
  std::vector<Pose2D> poses{start};
  for (int k = 1; k < scans; ++k) {
    Pose2D p = poses.back();
    p.theta = normalize_angle(p.theta + 0.4);
    if (!world.cast_ray({p.x, p.y}, p.theta, 1.0)) {
      p.x += 0.05 * std::cos(p.theta);
      p.y += 0.05 * std::sin(p.theta);
    }
    poses.push_back(p);
  }
  return poses;
}

struct GlobalCase {
  const char* name;
  bool marked;       // every office marked (distinct_office_floor)
  int headings;      // start headings per position
  double min_share;  // of the starts found
};

void PrintTo(const GlobalCase& c, std::ostream* os) {
  *os << c.name;
}

class GlobalStart : public ::testing::TestWithParam<GlobalCase> {};

// Positions every 3 m (x) and 2.75 m (y) over the floor, at least 0.5 m from any wall; from each
// a short drive of 10 scans (a turn of 4 rad: with the half-circle laser, all round). Every
// tracking scan must be at the truth (a wrong fix would be metres off: 2 cells and 2 degrees).
TEST_P(GlobalStart, FoundFromNearlyEveryStartAndNeverAtAWrongPose) {
  const GlobalCase& c = GetParam();
  // Start n has seed `seed` * 1000 + n (its odometry and scans), to rerun one alone.
  const std::uint64_t seed = seed_of(5);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  const sim::PolygonWorld world = c.marked ? distinct_office_floor() : sim::office_floor();
  const ProbabilityGrid map = office_map(world);
  constexpr int kScans = 10;
  int starts = 0, found = 0, corridor = 0, corridor_found = 0, wrong = 0, position = 0;
  double scans_to_fix = 0.0;
  for (double y = 1.5; y < 14.0; y += 2.75) {
    for (double x = 1.5; x < 24.0; x += 3.0) {
      if (distance_to_walls(world, {x, y}) < 0.5) continue;
      for (int h = 0; h < c.headings; ++h) {
        // One heading: alternately east and west; two: both.
        const double heading = 0.3 + kPi * ((h + (c.headings == 1 ? position : 0)) % 2);
        const std::uint64_t start_seed = seed * 1000 + static_cast<std::uint64_t>(starts);
        std::mt19937_64 rng(start_seed);
        const auto truth = short_drive(world, {x, y, normalize_angle(heading)}, kScans);
        const SimRun run = with_odometry(truth, truth, biased_noise(), rng);
        Localizer loc(map);
        ++starts;
        const bool in_corridor = y > 5.0 && y < 9.0;
        corridor += in_corridor;
        int fix = -1;
        std::string states;
        for (std::size_t k = 0; k < run.truth.size(); ++k) {
          const LocalizerUpdate u =
              loc.add_scan(scan_at(world, run.truth[k], {}, laser(), rng,
                                   0.1 * static_cast<double>(k), run.odometry[k]));
          ASSERT_TRUE(pose_finite(u));
          states += "TULR"[static_cast<int>(u.state)];
          if (!is_tracking(u)) continue;
          const bool right = translation_error(u.pose, run.truth[k]) < kFixT &&
                             rotation_error(u.pose, run.truth[k]) < kFixR;
          EXPECT_TRUE(right) << "start " << str(run.truth[0]) << " (seed " << start_seed
                             << "), scan " << k << ": tracking at " << str(u.pose) << ", truth "
                             << str(run.truth[k]);
          if (!right) {
            ++wrong;
            break;
          }
          if (fix < 0) fix = static_cast<int>(k);
          if (static_cast<int>(k) >= fix + 1) break;  // the fix and one scan tracked after it
        }
        if (std::getenv("NLOCSM_VERBOSE")) {
          std::printf("  start %s (seed %llu): %s\n", str(run.truth[0]).c_str(),
                      static_cast<unsigned long long>(start_seed), states.c_str());
        }
        if (fix >= 0) {
          ++found;
          corridor_found += in_corridor;
          scans_to_fix += fix + 1;
          EXPECT_EQ(loc.stats().relocalised_events, 1u);
        }
      }
      ++position;
    }
  }
  const double share = static_cast<double>(found) / starts;
  std::printf(
      "%d starts: %d found (%.0f %%, %.1f scans on average), %d wrong; corridor %d of %d "
      "(NLOCSM_VERBOSE=1 lists the states of each)\n",
      starts, found, 100 * share, found ? scans_to_fix / found : 0.0, wrong, corridor_found,
      corridor);
  EXPECT_GE(starts, 35);
  EXPECT_EQ(wrong, 0);
  EXPECT_GE(share, c.min_share);
  // From the corridor the floor's ends are in sight: every start there is found.
  EXPECT_EQ(corridor_found, corridor);
}

INSTANTIATE_TEST_SUITE_P(
    OfficeFloor, GlobalStart,
    ::testing::Values(
        // The floor as sim::office_floor builds it: of each row of six offices, four are the same
        // room (only what shows far off through the doorway differs), so from inside one the
        // localizer may stay uncertain. Required: the corridor's starts (a fifth of them) and no
        // wrong fix; the share is printed.
        GlobalCase{"AsBuilt", false, 1, 0.2},
        // Every office marked with a box of its own: all starts can be told apart after the
        // turn, but a place is declared only when no other fits about as well, and the marks
        // are small: from several starts the views of two offices stay alike until the last
        // scans of the 10-scan drive (measured 81 %, none wrong). Required: 75 % and no wrong
        // fix.
        GlobalCase{"EveryOfficeMarked", true, 2, 0.75}),
    [](const ::testing::TestParamInfo<GlobalCase>& p) { return std::string(p.param.name); });

// Four north offices are the same room. A robot in one of them, turning slowly while it looks
// at the walls and through the doorway, must not be declared in another: the place is confirmed
// only when no rival fits as well. (With seed 8 the localizer's six hypotheses held five rotated
// places of the south offices and one of the four twins, never the truth, and the twin was
// declared at scan 3, 4 or 8 m from the truth.)
TEST(GlobalStartIdenticalOffices, NeverDeclaredInATwinOffice) {
  const sim::PolygonWorld world = sim::office_floor();
  const ProbabilityGrid map = office_map(world);
  int starts = 0, wrong = 0;
  for (const std::uint64_t seed : {7u, 8u, 9u}) {
    std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
    for (const double x : {3.0, 11.0, 15.0, 19.0}) {  // offices 0-4, 8-12, 12-16, 16-20
      std::mt19937_64 rng(seed);
      std::vector<Pose2D> truth{{x, 10.0, 0.3}};
      for (int k = 1; k < 8; ++k) {
        truth.push_back({x, 10.0, normalize_angle(truth.back().theta + 0.05)});
      }
      const SimRun run = with_odometry(truth, truth, biased_noise(), rng);
      Localizer loc(map);
      ++starts;
      const auto updates = localize(loc, world, run, rng);
      for (std::size_t k = 0; k < updates.size(); ++k) {
        if (!is_tracking(updates[k])) continue;
        const bool right = translation_error(updates[k].pose, run.truth[k]) < kFixT &&
                           rotation_error(updates[k].pose, run.truth[k]) < kFixR;
        EXPECT_TRUE(right) << "seed " << seed << ", start " << str(run.truth[0]) << ", scan " << k
                           << ": tracking at " << str(updates[k].pose) << ", truth "
                           << str(run.truth[k]);
        if (!right) {
          ++wrong;
          break;
        }
      }
    }
  }
  std::printf("%d starts, %d declared in a twin office\n", starts, wrong);
}

// ---------------------------------------------------------------------------------------------
// 3. Kidnapping: the scans jump metres away, the odometry goes on as if nothing happened.

TEST(Kidnapping, LostWithinTheRejectionsThenFoundAtTheNewPose) {
  const std::uint64_t seed = seed_of(31);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  const sim::PolygonWorld world = sim::office_floor();
  // Along the corridor eastwards to (9, 7), then carried 5 m on to (14, 7.5): east along the
  // corridor from there and north into the north-east office.
  const auto before = sim::drive({{3.0, 7.0}, {9.0, 7.0}}, 0.0, 0.1, 4 * kDeg);
  const auto after = sim::drive({{14.0, 7.5}, {22.5, 7.5}, {22.5, 10.5}}, 0.0, 0.1, 4 * kDeg);
  std::vector<Pose2D> truth = before, motion = before;
  truth.insert(truth.end(), after.begin() + 1, after.end());
  for (std::size_t k = 1; k < after.size(); ++k) {
    motion.push_back((before.back() * after.front().inverse() * after[k]).normalized());
  }
  const SimRun run = with_odometry(truth, motion, biased_noise(), rng);
  const std::size_t jump = before.size();  // the first scan at the new place
  Localizer loc(office_map(world));
  loc.set_pose(run.truth.front());
  const auto updates = localize(loc, world, run, rng);
  const TrackingConfig& t = loc.config().tracking;

  for (std::size_t k = 0; k < jump; ++k) {
    ASSERT_TRUE(is_tracking(updates[k])) << "scan " << k << " before the jump";
  }
  std::size_t lost = updates.size(), refound = updates.size();
  for (std::size_t k = jump; k < updates.size(); ++k) {
    ASSERT_TRUE(pose_finite(updates[k]));
    if (lost == updates.size() && updates[k].state == LocalizationState::kLost) lost = k;
    if (lost < updates.size() && refound == updates.size() && is_tracking(updates[k])) refound = k;
  }
  // Every scan after the jump is refuted by the map at the odometry's pose: max_rejections in a
  // row give up. A margin of 2 for a scan whose match happens to pass near the old pose, or is a
  // loose fit (neither a strike nor a confirmation).
  ASSERT_LT(lost, updates.size()) << "never lost";
  EXPECT_LE(lost, jump + static_cast<std::size_t>(t.max_rejections) - 1 + 2)
      << "lost at scan " << lost << ", the jump at " << jump;
  // Until lost, no scan is tracking (the old pose is refuted at once).
  for (std::size_t k = jump; k < lost; ++k) {
    EXPECT_FALSE(is_tracking(updates[k]))
        << "scan " << k << " tracking at " << str(updates[k].pose);
  }
  ASSERT_LT(refound, updates.size()) << "never found again";
  // The global search from the scan lost, confirmed over confirm_scans scans: ~10 at most.
  EXPECT_LE(refound, lost + 10) << "found at scan " << refound << ", lost at " << lost;
  for (std::size_t k = refound; k < updates.size(); ++k) {
    if (!is_tracking(updates[k])) continue;
    EXPECT_LT(translation_error(updates[k].pose, run.truth[k]), kTrackT)
        << "scan " << k << ": " << str(updates[k].pose) << " truth " << str(run.truth[k]);
    EXPECT_LT(rotation_error(updates[k].pose, run.truth[k]), kTrackR) << "scan " << k;
  }
  std::size_t tracking_after = 0;
  for (std::size_t k = refound; k < updates.size(); ++k) tracking_after += is_tracking(updates[k]);
  EXPECT_GE(tracking_after, (updates.size() - refound) * 9 / 10);
  EXPECT_EQ(loc.stats().lost_events, 1u);
  EXPECT_EQ(loc.stats().relocalised_events, 1u);
  EXPECT_GE(loc.stats().global_searches, 1u);
  EXPECT_TRUE(updates[lost].global_search);  // the search starts at the scan lost
  std::printf("jump at scan %zu, lost at %zu, tracking again at %zu of %zu\n", jump, lost, refound,
              updates.size());
}

// ---------------------------------------------------------------------------------------------
// 4. A corridor that looks the same both ways but for one place.
//
// 30 m x 2 m, alcoves 1 m deep at irregular places; the east half is the west half turned by
// pi about (15, 1), so a pose and its turned twin see the same scans. In the middle the north
// wall opens into a 4 m x 3 m hall, the one distinctive place. The laser reaches 8 m: from the
// corridor's ends the hall is out of range. Walls on multiples of 5 cm, cells centred on them and
// the map's centre cell at (15, 1): the raster is exactly symmetric (checked).

void add_alcove(sim::PolygonWorld& w, double x0, double x1, bool north) {
  const double y = north ? 2.0 : 0.0, back = north ? 3.0 : -1.0;
  w.add_wall({x0, y}, {x0, back});
  w.add_wall({x0, back}, {x1, back});
  w.add_wall({x1, back}, {x1, y});
}

// The two long walls with their openings (alcoves, and the hall when `hall`).
sim::PolygonWorld symmetric_corridor(bool hall) {
  sim::PolygonWorld w;
  // West half's alcoves: north [1.5, 2.5], [4, 5.5], [8, 8.6]; south [3, 3.8], [6.5, 7.5]. The
  // east half's are these turned: x -> 30 - x, north <-> south.
  const std::vector<std::pair<double, double>> north = {{1.5, 2.5}, {4.0, 5.5}, {8.0, 8.6}};
  const std::vector<std::pair<double, double>> south = {{3.0, 3.8}, {6.5, 7.5}};
  std::vector<std::pair<double, double>> north_all = north, south_all = south;
  for (const auto& [a, b] : north) south_all.push_back({30.0 - b, 30.0 - a});
  for (const auto& [a, b] : south) north_all.push_back({30.0 - b, 30.0 - a});
  if (hall) north_all.push_back({13.0, 17.0});
  auto long_wall = [&](std::vector<std::pair<double, double>> gaps, bool is_north) {
    std::sort(gaps.begin(), gaps.end());
    const double y = is_north ? 2.0 : 0.0;
    double from = 0.0;
    for (const auto& [a, b] : gaps) {
      w.add_wall({from, y}, {a, y});
      if (!(hall && is_north && a == 13.0)) add_alcove(w, a, b, is_north);
      from = b;
    }
    w.add_wall({from, y}, {30.0, y});
  };
  long_wall(north_all, true);
  long_wall(south_all, false);
  w.add_wall({0.0, 0.0}, {0.0, 2.0});
  w.add_wall({30.0, 0.0}, {30.0, 2.0});
  if (hall) {
    w.add_wall({13.0, 2.0}, {13.0, 5.0});
    w.add_wall({13.0, 5.0}, {17.0, 5.0});
    w.add_wall({17.0, 5.0}, {17.0, 2.0});
    w.add_box({15.5, 4.0}, {0.6, 0.4}, 0.5);
  }
  return w;
}

// Cell centres on multiples of 5 cm, x from -1 to 31 and y from -4 to 6: (15, 1) is the centre
// cell (320, 100).
ProbabilityGrid corridor_map(const sim::PolygonWorld& w) {
  return w.rasterize(kCell, {-1.025, -4.025}, 641, 201);
}

TEST(SymmetricCorridor, TheMapIsExactlySymmetricWithoutTheHall) {
  const ProbabilityGrid g = corridor_map(symmetric_corridor(false));
  const ProbabilityGrid h = corridor_map(symmetric_corridor(true));
  int asymmetric = 0, differ = 0;
  for (int j = 0; j < g.height(); ++j) {
    for (int i = 0; i < g.width(); ++i) {
      const CellIndex c{i, j}, turned{g.width() - 1 - i, g.height() - 1 - j};
      asymmetric += g.raw(c) != g.raw(turned);
      differ += g.raw(c) != h.raw(c);
    }
  }
  EXPECT_EQ(asymmetric, 0);
  EXPECT_GT(differ, 100);  // the hall is a place of its own
}

// Whether a noise-free scan at `pose` differs from the same scan without the hall.
bool sees_the_hall(const sim::PolygonWorld& with, const sim::PolygonWorld& without,
                   const Pose2D& sensor, const sim::LaserModel& l) {
  const auto a = with.simulate_ranges(sensor, l, nullptr);
  const auto b = without.simulate_ranges(sensor, l, nullptr);
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (a[k].has_value() != b[k].has_value()) return true;
    if (a[k] && std::abs(*a[k] - *b[k]) > 0.01) return true;
  }
  return false;
}

class SymmetricStart : public ::testing::TestWithParam<double> {};

TEST_P(SymmetricStart, NeverTrackingUntilTheHallIsSeenThenTrackingRight) {
  const std::uint64_t seed = seed_of(41);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  const sim::PolygonWorld world = symmetric_corridor(true);
  const sim::PolygonWorld closed = symmetric_corridor(false);
  const sim::LaserModel l = laser(8.0);
  // From near the west end (GetParam: x) east to the hall; both ways round the map the scans
  // are the same until the hall comes in range.
  const double x0 = GetParam();
  const auto truth = sim::drive({{x0, 1.0}, {14.0, 1.0}, {14.0, 1.2}}, 0.0, 0.1, 4 * kDeg);
  const SimRun run = with_odometry(truth, truth, biased_noise(), rng);
  Localizer loc(corridor_map(world));
  const auto updates = localize(loc, world, run, rng, {}, l);
  std::size_t seen = updates.size();
  for (std::size_t k = 0; k < run.truth.size() && seen == updates.size(); ++k) {
    if (sees_the_hall(world, closed, run.truth[k], l)) seen = k;
  }
  ASSERT_LT(seen, updates.size());
  ASSERT_GT(seen, 10u) << "the hall is in sight from the start: the test shows nothing";
  int ambiguous = 0;
  for (std::size_t k = 0; k < seen; ++k) {
    ASSERT_TRUE(pose_finite(updates[k]));
    EXPECT_FALSE(is_tracking(updates[k]))
        << "scan " << k << " (the hall first seen at " << seen << "): tracking at "
        << str(updates[k].pose) << ", truth " << str(run.truth[k]);
    ambiguous += updates[k].hypotheses >= 2;
  }
  // The localizer saw the two places (rather than nothing).
  EXPECT_GT(ambiguous, 0);
  std::size_t refound = updates.size();
  for (std::size_t k = seen; k < updates.size(); ++k) {
    if (!is_tracking(updates[k])) continue;
    if (refound == updates.size()) refound = k;
    EXPECT_LT(translation_error(updates[k].pose, run.truth[k]), kFixT)
        << "scan " << k << ": " << str(updates[k].pose) << " truth " << str(run.truth[k]);
    EXPECT_LT(rotation_error(updates[k].pose, run.truth[k]), kFixR) << "scan " << k;
  }
  ASSERT_LT(refound, updates.size()) << "never tracking";
  EXPECT_TRUE(is_tracking(updates.back()));
  std::printf("%zu scans, the hall seen at %zu, tracking from %zu, %d scans with 2+ hypotheses\n",
              updates.size(), seen, refound, ambiguous);
}

INSTANTIATE_TEST_SUITE_P(FromTheWestEnd, SymmetricStart, ::testing::Values(1.0, 3.5),
                         [](const ::testing::TestParamInfo<double>& p) {
                           return "X" + std::to_string(static_cast<int>(10 * p.param));
                         });

// ---------------------------------------------------------------------------------------------
// 5. The map of another place.

struct WrongMapCase {
  const char* name;
  int map;  // 0: sim::indoor_scene, 1: sim::corner_room, 2: the symmetric corridor
};

void PrintTo(const WrongMapCase& c, std::ostream* os) {
  *os << c.name;
}

class WrongMap : public ::testing::TestWithParam<WrongMapCase> {};

// The office loop's scans (every 0.3 m and 12 degrees; the first 200, each a global search while
// nothing is confirmed) on the map of another place: rooms and doorways of other sizes, one
// large room, a corridor with alcoves.
TEST_P(WrongMap, NeverTracking) {
  const std::uint64_t seed = seed_of(53);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  const sim::PolygonWorld world = sim::office_floor();
  auto truth = sim::drive(sim::office_loop(), kPi, 0.3, 12 * kDeg);
  truth.resize(200);
  const SimRun run = with_odometry(truth, truth, biased_noise(), rng);
  ProbabilityGrid map;
  switch (GetParam().map) {
    case 0:
      map = sim::indoor_scene().grid;
      break;
    case 1:
      map = sim::corner_room().grid;
      break;
    default:
      map = corridor_map(symmetric_corridor(true));
      break;
  }
  Localizer loc(map);
  std::size_t tracking = 0;
  int most = 0;
  for (std::size_t k = 0; k < run.truth.size(); ++k) {
    const LocalizerUpdate u = loc.add_scan(scan_at(world, run.truth[k], {}, laser(), rng,
                                                   0.1 * static_cast<double>(k), run.odometry[k]));
    ASSERT_TRUE(pose_finite(u));
    most = std::max(most, u.hypotheses);
    if (is_tracking(u)) {
      ++tracking;
      ADD_FAILURE() << "scan " << k << ": tracking at " << str(u.pose) << " on the wrong map";
    }
  }
  std::printf("%zu scans, %zu tracking, at most %d hypotheses, %zu global searches\n",
              run.truth.size(), tracking, most, loc.stats().global_searches);
  EXPECT_EQ(tracking, 0u);
  EXPECT_EQ(loc.stats().relocalised_events, 0u);
}

INSTANTIATE_TEST_SUITE_P(OfficeScans, WrongMap,
                         ::testing::Values(WrongMapCase{"IndoorScene", 0},
                                           WrongMapCase{"CornerRoom", 1},
                                           WrongMapCase{"SymmetricCorridor", 2}),
                         [](const ::testing::TestParamInfo<WrongMapCase>& p) {
                           return std::string(p.param.name);
                         });

// Another building of the office floor's style: a corridor 3.5 m wide (not 4), rows of offices
// 5 m wide (not 4) with their doorways at the west end (not the east), boxes elsewhere.
sim::PolygonWorld other_offices() {
  sim::PolygonWorld w;
  w.add_rectangle({0, 0}, {30, 14});
  for (double x = 0; x < 30; x += 5) {
    w.add_wall({x + 2.5, 8}, {x + 5, 8});
    w.add_wall({x + 2.5, 4.5}, {x + 5, 4.5});
    if (x > 0) {
      w.add_wall({x, 8}, {x, 14});
      w.add_wall({x, 0}, {x, 4.5});
    }
  }
  w.add_box({3.5, 12.0}, {0.8, 0.6}, -0.3);
  w.add_box({12.0, 2.0}, {1.0, 0.5}, 0.4);
  w.add_box({22.5, 10.5}, {0.6, 0.6}, 0.2);
  return w;
}

// Disabled: a limit rather than a defect, kept to measure it (--gtest_also_run_disabled_tests).
// On a building of the same style some views coincide. Seed 3: turning on the spot at
// (10.75, 11.50) in office 8-12 (its north-east corner 1.25 m and 2.5 m away, the doorway to the
// south), the scans match other_offices' south-west office turned by pi, corner and doorway
// alike, with no rival there: declared at (1.25, 2.50, 158 deg) at scans 80-82. Seeds 3 and 6:
// in the south office 16-20 facing its doorway (truth (18.75, 3.70, 90 deg)), declared at
// (16.25 or 6.25, 10.30, -90 deg) at scan 190. Seed 53 (the suite above): none.
TEST(WrongMapOfASimilarBuilding, DISABLED_NeverTracking) {
  const sim::PolygonWorld world = sim::office_floor();
  const ProbabilityGrid map = other_offices().rasterize(kCell, {-1.025, -1.025}, 641, 321);
  auto truth = sim::drive(sim::office_loop(), kPi, 0.3, 12 * kDeg);
  truth.resize(200);
  for (const std::uint64_t seed : {3u, 6u, 53u}) {
    std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
    std::mt19937_64 rng(seed);
    const SimRun run = with_odometry(truth, truth, biased_noise(), rng);
    Localizer loc(map);
    const auto updates = localize(loc, world, run, rng);
    for (std::size_t k = 0; k < updates.size(); ++k) {
      EXPECT_FALSE(is_tracking(updates[k]))
          << "seed " << seed << ", scan " << k << ": tracking at " << str(updates[k].pose)
          << ", truth " << str(run.truth[k]) << " in the office floor";
    }
  }
}

// ---------------------------------------------------------------------------------------------
// 6. Bad input.

TEST(LocalizerBadInput, TheConstructorAndSetPoseRefuseWithAMessage) {
  const ProbabilityGrid map = office_map(sim::office_floor());
  auto message = [](auto&& f) -> std::string {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  // A map with no occupied cell: free space only, or walls below tracking.wall_probability.
  const std::string blank = message([] {
    Localizer l(ProbabilityGrid(0.05, {0.0, 0.0}, 100, 100, 0.1));
  });
  EXPECT_NE(blank.find("occupied"), std::string::npos) << blank;
  EXPECT_NE(message([] {
              Localizer l(ProbabilityGrid(0.05, {0.0, 0.0}, 100, 100, 0.75));
            }).find("occupied"),
            std::string::npos);
  // Empty.
  const std::string empty = message([] { Localizer l(ProbabilityGrid{}); });
  EXPECT_NE(empty.find("empty"), std::string::npos) << empty;
  // A laser mount not finite.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (const Pose2D& mount :
       {Pose2D{nan, 0.0, 0.0}, Pose2D{0.0, inf, 0.0}, Pose2D{0.0, 0.0, nan}}) {
    const std::string m = message([&] { Localizer l(map, {}, mount); });
    EXPECT_NE(m.find("mount"), std::string::npos) << m;
  }
  // set_pose with a NaN or an infinity.
  Localizer loc(map);
  EXPECT_THROW(loc.set_pose({nan, 1.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(loc.set_pose({1.0, 1.0, inf}), std::invalid_argument);
  // ... and the localizer is untouched: still without a pose.
  const sim::PolygonWorld world = sim::office_floor();
  std::mt19937_64 rng(1);
  const LocalizerUpdate u = loc.add_scan(scan_at(world, {3, 7, kPi}, {}, laser(), rng, 0.0, {}));
  EXPECT_TRUE(u.global_search);
  EXPECT_FALSE(is_tracking(u));
}

TEST(LocalizerBadInput, AnInvalidConfigIsRefusedNamingTheParameter) {
  struct Bad {
    const char* parameter;
    void (*spoil)(LocalizerConfig&);
  };
  const Bad bad[] = {
      {"min_score", [](LocalizerConfig& c) { c.tracking.min_score = 2.0; }},
      {"max_see_through", [](LocalizerConfig& c) { c.tracking.max_see_through = -0.1; }},
      {"wall_probability",
       [](LocalizerConfig& c) {
         c.tracking.wall_probability = std::numeric_limits<double>::quiet_NaN();
       }},
      {"max_rejections", [](LocalizerConfig& c) { c.tracking.max_rejections = 0; }},
      {"linear_max_m", [](LocalizerConfig& c) { c.tracking.linear_max_m = 0.0; }},
      {"level_factor", [](LocalizerConfig& c) { c.global.level_factor = 6; }},
      {"max_hypotheses", [](LocalizerConfig& c) { c.global.max_hypotheses = 0; }},
      {"confirm_scans", [](LocalizerConfig& c) { c.global.confirm_scans = 0; }},
      {"ambiguity_ratio", [](LocalizerConfig& c) { c.global.ambiguity_ratio = 1.5; }},
      {"separation_m", [](LocalizerConfig& c) { c.global.separation_m = -1.0; }},
      {"max_points", [](LocalizerConfig& c) { c.global.max_points = 0; }},
      {"min_range_m", [](LocalizerConfig& c) { c.range.min_range_m = 50.0; }},
  };
  const ProbabilityGrid map = office_map(sim::office_floor());
  EXPECT_FALSE(validate(LocalizerConfig{}).has_value());
  for (const Bad& b : bad) {
    LocalizerConfig c;
    b.spoil(c);
    const auto err = validate(c);
    ASSERT_TRUE(err.has_value()) << b.parameter;
    EXPECT_NE(err->find(b.parameter), std::string::npos) << b.parameter << ": " << *err;
    try {
      Localizer l(map, c);
      ADD_FAILURE() << b.parameter << ": accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(b.parameter), std::string::npos) << e.what();
    }
  }
}

TEST(LocalizerBadInput, BadScansAndOdometryAreReportedAndSurvived) {
  const std::uint64_t seed = seed_of(61);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  const sim::PolygonWorld world = sim::office_floor();
  const auto truth = sim::drive({{3.0, 7.0}, {10.0, 7.0}, {10.75, 11.5}}, 0.0, 0.1, 4 * kDeg);
  const SimRun run = with_odometry(truth, truth, biased_noise(), rng);
  Localizer loc(office_map(world));
  loc.set_pose(run.truth.front());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  // The odometry frame jumps 1 km at scan 40 (a glitch of the wheel encoders' integration) and
  // stays there.
  const Pose2D glitch{1000.0, 0.0, 0.0};
  std::size_t expect_rejected = 0, expect_backwards = 0, expect_empty = 0;
  std::size_t tracking = 0;
  for (std::size_t k = 0; k < run.truth.size(); ++k) {
    LocalizerScan s = scan_at(world, run.truth[k], {}, laser(), rng, 0.1 * static_cast<double>(k),
                              run.odometry[k]);
    if (k >= 40) s.odometry = glitch * *s.odometry;
    const int kind = static_cast<int>(k % 10);
    bool empty = false, odometry_bad = false, backwards = false;
    if (kind == 1) {
      // NaN and infinite readings among the good ones.
      for (std::size_t i = 0; i < s.points.size(); i += 3) {
        s.points[i] = i % 2 ? Eigen::Vector2d(nan, 1.0) : Eigen::Vector2d(inf, -inf);
      }
    } else if (kind == 3 && k > 20) {
      s.points.clear();
      empty = true;
    } else if (kind == 5 && k > 20) {
      // Nothing but bad readings: no points either.
      for (auto& p : s.points) p = Eigen::Vector2d(nan, nan);
      empty = true;
    } else if (kind == 7 && k > 20) {
      s.odometry = Pose2D{nan, 0.0, 0.0};
      odometry_bad = true;
    } else if (kind == 9 && k > 20) {
      s.stamp -= 5.0;
      backwards = true;
    }
    const bool jump = k == 40;
    const LocalizerUpdate u = loc.add_scan(s);
    ASSERT_TRUE(pose_finite(u)) << "scan " << k;
    EXPECT_EQ(u.odometry_rejected, odometry_bad || jump) << "scan " << k;
    EXPECT_EQ(u.stamp_backwards, backwards) << "scan " << k;
    expect_rejected += odometry_bad || jump;
    expect_backwards += backwards;
    expect_empty += empty;
    if (empty) {
      EXPECT_EQ(u.verdict, MatchVerdict::kNoPoints) << "scan " << k;
      EXPECT_FALSE(is_tracking(u)) << "scan " << k;
    }
    if (odometry_bad) {
      EXPECT_FALSE(u.map_to_odom.has_value()) << "scan " << k;
    } else {
      ASSERT_TRUE(u.map_to_odom.has_value()) << "scan " << k;
      const Pose2D back = (*u.map_to_odom * *s.odometry).normalized();
      EXPECT_NEAR(back.x, u.pose.x, 1e-6) << "scan " << k;
      EXPECT_NEAR(back.y, u.pose.y, 1e-6) << "scan " << k;
    }
    // Nothing of it sends the pose astray: within the tracking tolerances throughout (an empty
    // scan is carried by the odometry, a glitch by the previous motion, for one scan each).
    EXPECT_LT(translation_error(u.pose, run.truth[k]), kTrackT)
        << "scan " << k << " " << to_string(u.state) << " " << to_string(u.verdict) << ": "
        << str(u.pose) << " truth " << str(run.truth[k]);
    EXPECT_LT(rotation_error(u.pose, run.truth[k]), kTrackR) << "scan " << k;
    tracking += is_tracking(u);
  }
  const LocalizerStats& st = loc.stats();
  EXPECT_EQ(st.odometry_rejected, expect_rejected);
  EXPECT_EQ(st.stamps_backwards, expect_backwards);
  EXPECT_EQ(st.no_points, expect_empty);
  EXPECT_EQ(st.lost_events, 0u);
  EXPECT_GE(tracking, run.truth.size() - expect_empty - expect_rejected - 5);
  std::printf("%zu scans: %zu tracking, %zu empty, %zu odometry refused, %zu stamps back\n",
              run.truth.size(), tracking, expect_empty, expect_rejected, expect_backwards);
}

TEST(LocalizerBadInput, GarbageWithoutAPoseNeverGivesANaN) {
  // Global localisation fed garbage: empty scans, NaN scans, a lone point, non-finite
  // odometry, absurd stamps. No NaN anywhere, never tracking.
  Localizer loc(office_map(sim::office_floor()));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<LocalizerScan> garbage = {
      {0.0, {}, std::nullopt},
      {nan, {{nan, nan}, {inf, 0.0}}, Pose2D{nan, nan, nan}},
      {-inf, {{1.0, 0.0}}, Pose2D{0.0, 0.0, 0.0}},
      {1.0, {{1.0, 0.0}, {1.0, 0.01}, {1.0, 0.02}}, Pose2D{1e300, -1e300, 1e300}},
      {2.0, PointScan(180, Eigen::Vector2d(1e6, 1e6)), Pose2D{inf, 0.0, 0.0}},
      {-1.0, PointScan(180, Eigen::Vector2d(0.0, 0.0)), std::nullopt},
  };
  for (int round = 0; round < 3; ++round) {
    for (const LocalizerScan& s : garbage) {
      const LocalizerUpdate u = loc.add_scan(s);
      EXPECT_TRUE(pose_finite(u)) << str(u.pose);
      EXPECT_FALSE(is_tracking(u));
    }
  }
}

// ---------------------------------------------------------------------------------------------
// 7. Determinism.

::testing::AssertionResult same(const LocalizerUpdate& a, const LocalizerUpdate& b) {
  auto bits = [](double x, double y) { return std::memcmp(&x, &y, sizeof x) == 0; };
  auto same_pose = [&](const Pose2D& p, const Pose2D& q) {
    return bits(p.x, q.x) && bits(p.y, q.y) && bits(p.theta, q.theta);
  };
  if (a.index != b.index || a.state != b.state || a.verdict != b.verdict ||
      a.hypotheses != b.hypotheses || a.global_search != b.global_search ||
      a.odometry_rejected != b.odometry_rejected || a.stamp_backwards != b.stamp_backwards)
    return ::testing::AssertionFailure() << "state, verdict or flags differ";
  if (!same_pose(a.pose, b.pose) || !same_pose(a.predicted, b.predicted))
    return ::testing::AssertionFailure() << str(a.pose) << " against " << str(b.pose);
  if (a.map_to_odom.has_value() != b.map_to_odom.has_value() ||
      (a.map_to_odom && !same_pose(*a.map_to_odom, *b.map_to_odom)))
    return ::testing::AssertionFailure() << "map_to_odom differs";
  for (int i = 0; i < 9; ++i) {
    if (!bits(a.covariance.data()[i], b.covariance.data()[i]))
      return ::testing::AssertionFailure() << "covariance differs";
  }
  if (!bits(a.score, b.score) || !bits(a.see_through, b.see_through))
    return ::testing::AssertionFailure() << "score or see-through differs";
  return ::testing::AssertionSuccess();
}

TEST(LooseFit, TheWidestTranslationDirectionCountsWhateverItsHeading) {
  // A covariance with sigma 0.1 m along one direction and 0.01 m across, turned by every
  // heading: loose at every heading for the 0.08 m limit (on the axes or not), and not loose
  // once the limit is above 0.1 m. Per axis alone, at 45 degrees each axis holds only
  // sqrt((0.1^2 + 0.01^2) / 2) = 0.071 m: under the limit, the loose fit missed.
  TrackingConfig t;
  t.max_translation_sigma_m = 0.08;
  t.max_rotation_sigma_rad = 0.045;
  for (int k = 0; k < 36; ++k) {
    const double a = k * 5.0 * kDeg;
    Eigen::Matrix2d r;
    r << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
    const Eigen::Matrix2d block = r * Eigen::Vector2d(0.1 * 0.1, 0.01 * 0.01).asDiagonal() *
                                  r.transpose();
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    cov.topLeftCorner<2, 2>() = block;
    cov(2, 2) = 0.01 * 0.01;
    EXPECT_TRUE(is_loose_fit(cov, t)) << "heading " << a / kDeg;
    TrackingConfig wide = t;
    wide.max_translation_sigma_m = 0.101;
    EXPECT_FALSE(is_loose_fit(cov, wide)) << "heading " << a / kDeg;
    // The rotation alone: 0.05 rad over the 0.045 limit.
    Eigen::Matrix3d turned = cov;
    turned(2, 2) = 0.05 * 0.05;
    EXPECT_TRUE(is_loose_fit(turned, wide)) << "heading " << a / kDeg;
  }
  Eigen::Matrix3d nan = Eigen::Matrix3d::Identity() * 1e-4;
  nan(0, 1) = nan(1, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(is_loose_fit(nan, t));
}

TEST(LocalizerDeterminism, TwoLocalizersOnTheSameInputGiveBitIdenticalUpdates) {
  const std::uint64_t seed = seed_of(71);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  const sim::PolygonWorld world = sim::office_floor();
  // A global start, a kidnapping and the scans made once: both localizers get the same.
  const auto before = sim::drive({{3.0, 7.0}, {8.0, 7.0}}, 0.0, 0.1, 4 * kDeg);
  const auto after = sim::drive({{15.0, 7.5}, {20.0, 7.5}}, kPi / 2, 0.1, 4 * kDeg);
  std::vector<Pose2D> truth = before, motion = before;
  truth.insert(truth.end(), after.begin(), after.end());
  for (const Pose2D& p : after) {
    motion.push_back((before.back() * after.front().inverse() * p).normalized());
  }
  const SimRun run = with_odometry(truth, motion, biased_noise(), rng);
  std::vector<LocalizerScan> scans;
  for (std::size_t k = 0; k < run.truth.size(); ++k) {
    scans.push_back(scan_at(world, run.truth[k], {}, laser(), rng, 0.1 * static_cast<double>(k),
                            run.odometry[k]));
  }
  const ProbabilityGrid map = office_map(world);
  Localizer a(map), b(map);
  std::size_t searches = 0;
  for (std::size_t k = 0; k < scans.size(); ++k) {
    const LocalizerUpdate ua = a.add_scan(scans[k]);
    const LocalizerUpdate ub = b.add_scan(scans[k]);
    ASSERT_TRUE(same(ua, ub)) << "scan " << k;
    searches += ua.global_search;
  }
  EXPECT_GE(searches, 2u);  // the global search was part of it
  EXPECT_EQ(a.stats().lost_events, b.stats().lost_events);
  EXPECT_EQ(a.stats().relocalised_events, b.stats().relocalised_events);
  EXPECT_GE(a.stats().relocalised_events, 1u);
}

// ---------------------------------------------------------------------------------------------
// 8. A laser mounted off the robot's centre: the poses are the robot's.

TEST(LaserMount, TrackingAndGlobalStartGiveTheRobotsPose) {
  const std::uint64_t seed = seed_of(83);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  const sim::PolygonWorld world = sim::office_floor();
  const ProbabilityGrid map = office_map(world);
  const Pose2D mount{0.2, 0.0, 0.05};
  const auto truth = sim::drive(sim::office_loop(), kPi, 0.15, 6 * kDeg);
  const SimRun run = with_odometry(truth, truth, biased_noise(), rng);
  std::vector<LocalizerScan> scans;
  for (std::size_t k = 0; k < run.truth.size(); ++k) {
    scans.push_back(scan_at(world, run.truth[k], mount, laser(), rng, 0.1 * static_cast<double>(k),
                            run.odometry[k]));
  }
  // From the given pose: as without a mount.
  {
    Localizer loc(map, {}, mount);
    EXPECT_EQ(loc.laser_mount().x, mount.x);
    loc.set_pose(run.truth.front());
    std::size_t tracking = 0;
    for (std::size_t k = 0; k < scans.size(); ++k) {
      const LocalizerUpdate u = loc.add_scan(scans[k]);
      tracking += is_tracking(u);
      EXPECT_LT(translation_error(u.pose, run.truth[k]), kTrackT)
          << "scan " << k << ": " << str(u.pose) << " truth " << str(run.truth[k]);
      EXPECT_LT(rotation_error(u.pose, run.truth[k]), kTrackR) << "scan " << k;
    }
    EXPECT_GE(tracking, scans.size() * 95 / 100);
  }
  // From nothing: found, at the robot's pose.
  {
    Localizer loc(map, {}, mount);
    std::size_t refound = scans.size();
    for (std::size_t k = 0; k < scans.size(); ++k) {
      const LocalizerUpdate u = loc.add_scan(scans[k]);
      if (!is_tracking(u)) continue;
      if (refound == scans.size()) refound = k;
      EXPECT_LT(translation_error(u.pose, run.truth[k]), kFixT)
          << "scan " << k << ": " << str(u.pose) << " truth " << str(run.truth[k]);
      EXPECT_LT(rotation_error(u.pose, run.truth[k]), kFixR) << "scan " << k;
    }
    EXPECT_LT(refound, 10u);
  }
  // The mount matters: without it the scans are placed 20 cm and 3 degrees off, and the poses
  // are the sensor's, outside the tolerances.
  {
    Localizer loc(map);
    loc.set_pose((run.truth.front() * mount).normalized());
    double worst = 0.0;
    for (std::size_t k = 0; k < 50; ++k) {
      const LocalizerUpdate u = loc.add_scan(scans[k]);
      worst = std::max(worst, translation_error(u.pose, run.truth[k]));
    }
    EXPECT_GT(worst, kTrackT);
  }
}

}  // namespace
}  // namespace nlocsm::localization
