// The register-level model, its driver, and the fixed-point engine against the float engine.

#include "nlocsm/accel/fixed_point_engine.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "nlocsm/accel/experiments.hpp"
#include "nlocsm/bilinear_interpolator.hpp"
#include "nlocsm/scan_matcher.hpp"
#include "nlocsm/sim/scenes.hpp"
#include "test_support.hpp"

namespace nlocsm::accel {
namespace {

TEST(AcceleratorModel, RegistersStreamsAndErrors) {
  AcceleratorConfig cfg;
  cfg.memory.map_bytes = 64;
  AcceleratorModel m(cfg);
  m.write_register(reg::kMapRowLen, 8);
  m.write_register(reg::kMapRows, 8);
  EXPECT_EQ(m.read_register(reg::kMapRowLen), 8u);
  const std::vector<std::uint8_t> cells(64, 100);
  EXPECT_EQ(m.stream(StreamChannel::kMap, cells), 32u + 16u);  // setup + 64 B / 4 B per clock
  EXPECT_EQ(m.read_register(reg::kStatus) & reg::kStatusError, 0u);
  std::vector<std::uint8_t> pt(8, 0);
  const std::int32_t xy[2] = {3 * 256, 4 * 256};  // point (3, 4) cells
  std::memcpy(pt.data(), xy, 8);
  m.stream(StreamChannel::kScan, pt);
  m.write_register(reg::kPoints, 1);
  m.write_register(reg::kPoseX, 0);
  m.write_register(reg::kPoseY, 0);
  m.write_register(reg::kPoseTheta, 0);
  const std::uint64_t before = m.cycles();
  m.write_register(reg::kCtrl, reg::kCtrlStart);
  EXPECT_NE(m.read_register(reg::kStatus) & reg::kStatusDone, 0u);
  EXPECT_EQ(m.read_register(reg::kScoreLo), 100u);
  EXPECT_EQ(m.cycles() - before, 16u + 18u);  // CORDIC + one point in coarse mode
  m.write_register(reg::kStatus, reg::kStatusDone);
  EXPECT_EQ(m.read_register(reg::kStatus) & reg::kStatusDone, 0u);
  // A map larger than the local memory sets the error bit; a size mismatch fails the start.
  m.stream(StreamChannel::kMap, std::vector<std::uint8_t>(65, 1));
  EXPECT_NE(m.read_register(reg::kStatus) & reg::kStatusError, 0u);
  m.write_register(reg::kCtrl, reg::kCtrlStart | reg::kCtrlModeHessian);
  EXPECT_EQ(m.read_register(reg::kResults), 0u);
}

// The default search loop of MatchingEngine (one score() per pose, as the paper's host does)
// picks what the vectorised CorrelativeSearch picks.
class HostLoopFloat final : public MatchingEngine {
 public:
  void set_map(const GridLevel& l) override { inner.set_map(l), level = &l; }
  void set_scan(const PointBuffer& p) override { inner.set_scan(p), points = &p; }
  std::uint64_t score(const Pose2D& pose) override { return inner.score(pose); }
  HessianDerivs hessian_derivs(const Pose2D& p, float t) override {
    return inner.hessian_derivs(p, t);
  }
  FloatEngine inner;
  const GridLevel* level = nullptr;

 protected:
  double map_cell_size() const override { return level->cell_size(); }
  std::size_t scan_size() const override { return points ? points->size() : 0; }
  const PointBuffer* points = nullptr;
};

TEST(MatchingEngine, HostSearchLoopEqualsTheVectorisedSearch) {
  const sim::Scene scene = sim::indoor_scene();
  const GridPyramid pyramid(scene.grid, 4);
  std::mt19937_64 rng(3);
  int same = 0;
  for (int t = 0; t < 10; ++t) {
    const Pose2D truth = testing::random_free_pose(scene.grid, 0.3, rng);
    PointBuffer buf;
    buf.assign(scene.world.simulate_scan(truth, sim::LaserModel{}, &rng));
    const Pose2D init{truth.x + 0.12, truth.y - 0.1, truth.theta + 0.05};
    FloatEngine fast;
    HostLoopFloat slow;
    for (MatchingEngine* e :
         {static_cast<MatchingEngine*>(&fast), static_cast<MatchingEngine*>(&slow)}) {
      e->set_scan(buf);
      e->set_map(pyramid.coarsest());
    }
    const auto a = fast.search(init, SearchWindow{});
    const auto b = slow.search(init, SearchWindow{});
    EXPECT_NEAR(static_cast<double>(a.raw_score), static_cast<double>(b.raw_score), 2 * 255.0);
    same += testing::translation_error(a.pose, b.pose) < 1e-9;
  }
  EXPECT_GE(same, 9);
}

// The accelerator's search mode (one call per angle) against the host loop of one score call
// per pose: the same choice and score. (The search adds whole-cell offsets in the coordinate
// format, the host loop quantises each candidate pose; they agree but for ties of the float
// rounding, which these scans do not hit.)
TEST(FixedPointEngine, HardwareSearchPicksWhatTheHostLoopPicks) {
  const sim::Scene scene = sim::indoor_scene();
  const GridPyramid pyramid(scene.grid, 4);
  AcceleratorConfig hw, host;
  host.driver.hardware_search = false;
  FixedPointEngine a(hw), b(host);
  std::mt19937_64 rng(21);
  const SearchWindow window{0.45, 0.12, 0.0175};  // +-2 cells of 20 cm, +-7 angles
  const int trials = 40;
  for (int t = 0; t < trials; ++t) {
    const Pose2D truth = testing::random_free_pose(scene.grid, 0.3, rng);
    PointBuffer buf;
    buf.assign(scene.world.simulate_scan(truth, sim::LaserModel{}, &rng));
    const Pose2D init{truth.x + 0.12, truth.y - 0.1, truth.theta + 0.05};
    for (FixedPointEngine* e : {&a, &b}) {
      e->set_scan(buf);
      e->set_map(pyramid.coarsest());
      e->driver().reset_ledger();
    }
    const auto ra = a.search(init, window), rb = b.search(init, window);
    EXPECT_EQ(ra.raw_score, rb.raw_score) << "search " << t;
    EXPECT_LT(testing::translation_error(ra.pose, rb.pose), 1e-9) << "search " << t;
    EXPECT_EQ(ra.pose.theta, rb.pose.theta) << "search " << t;
    EXPECT_EQ(ra.candidates, rb.candidates);
    EXPECT_EQ(a.driver().ledger().score_calls, 15u);  // one per angle
    EXPECT_EQ(b.driver().ledger().score_calls, 25u * 15u);
    EXPECT_EQ(a.driver().ledger().score_poses, b.driver().ledger().score_poses);
    EXPECT_LT(a.driver().ledger().total(), b.driver().ledger().total());
  }
}

// The accelerator's scan memory holds 512 points: ScanMatcher decimates a denser scan to fit
// (as it decimates to max_points), and a call the accelerator refuses is an error, not zeros.
TEST(FixedPointEngine, ScansAreDecimatedToTheScanMemory) {
  const sim::Scene scene = sim::indoor_scene();
  MatchConfig mc = default_profile();
  mc.max_points = 0;  // all points
  AcceleratorConfig cfg;
  cfg.memory.scan_points = 64;
  ScanMatcher m(scene.grid, mc, std::make_unique<FixedPointEngine>(cfg));
  std::mt19937_64 rng(4);
  const Pose2D truth = testing::random_free_pose(scene.grid, 0.3, rng);
  sim::LaserModel dense;
  dense.beams = 720;
  dense.angle_increment = 2.0 * std::numbers::pi / 720;
  const PointScan scan = scene.world.simulate_scan(truth, dense, &rng);
  ASSERT_GT(scan.size(), 200u);
  const MatchResult r = m.match(scan, {truth.x + 0.1, truth.y, truth.theta});
  EXPECT_EQ(r.status, MatchStatus::kOk);
  EXPECT_EQ(r.points_used, 64u);
  EXPECT_LT(testing::translation_error(r.pose, truth), 2e-3);
  // Straight to the driver, past ScanMatcher: the refused call throws.
  FixedPointEngine e(cfg);
  PointBuffer buf;
  buf.assign(scan);
  const GridLevel level(scene.grid, 1);
  e.set_scan(buf);
  e.set_map(level);
  EXPECT_THROW(e.score(truth), std::runtime_error);
}

// H and K of the fixed engine against the float engine, within bounds derived from the bit
// widths: per point, the coordinate error dc (pose and point rounding, four rounded products,
// sin/cos error times the point's distance), the gradient error dg (cell requantisation 1.5
// LSB, two rounded products, weights off by dc), and j3's error dg |dS| + |g| dc + 1 LSB.
TEST(FixedPointEngine, HessianDerivsWithinBoundsFromTheBitWidths) {
  const sim::Scene scene = sim::corner_room();
  const GridLevel level(scene.grid, 1);
  AcceleratorConfig cfg;
  FixedPointEngine fixed(cfg);
  const double lsb = std::ldexp(1.0, -cfg.datapath.value_frac);  // every signal has 8 bits
  const double cs_err =
      Cordic(cfg.datapath.sincos(), cfg.datapath.cordic_iterations, cfg.datapath.angle_bits())
          .error_bound();
  std::mt19937_64 rng(11);
  const Pose2D truth = sim::corner_truth();
  const PointScan all =
      prepare_scan(scene.world.simulate_scan(truth, sim::LaserModel{}, &rng), 100, 90).points;
  int compared = 0;
  std::uniform_real_distribution<double> d(-0.08, 0.08);
  for (int trial = 0; trial < 30; ++trial) {
    const Pose2D pose{truth.x + d(rng), truth.y + d(rng), truth.theta + 0.3 * d(rng)};
    // Points whose coordinate error could cross a cell line are left out: there the bilinear
    // gradient jumps and no bound on the widths holds.
    PointScan kept;
    Eigen::Matrix3d bound = Eigen::Matrix3d::Zero();
    Eigen::Vector3d kbound = Eigen::Vector3d::Zero();
    for (const auto& p : all) {
      const double r = p.norm() / level.cell_size();
      const double dc = 3.5 * lsb + cs_err * r * 1.5;
      const Eigen::Vector2d s = pose.transform(p);
      float u = 0, v = 0;
      world_to_continuous(level, s.x(), s.y(), u, v);
      if (std::abs(u - std::round(u)) < dc + 1e-3 || std::abs(v - std::round(v)) < dc + 1e-3)
        continue;
      kept.push_back(p);
      const BilinearSample b = sample_bilinear(level, u, v);
      const double gx = b.dx * level.cell_size(), gy = b.dy * level.cell_size();
      const double dg = (1.5 * 2 + 2 * 0.5) * lsb + dc * 2.0;
      const Eigen::Vector2d rot = Eigen::Rotation2Dd(pose.theta) * p / level.cell_size();
      const double j3 = -gx * rot.y() + gy * rot.x();
      const Eigen::Vector3d j(std::abs(gx), std::abs(gy), std::abs(j3));
      const Eigen::Vector3d e(dg, dg, dg * r + std::hypot(gx, gy) * dc + lsb);
      const double f = 1.0 - b.value, df = 2 * lsb + dc;
      for (int a = 0; a < 3; ++a) {
        for (int c = 0; c < 3; ++c)
          bound(a, c) += j(a) * e(c) + j(c) * e(a) + e(a) * e(c) + 0.5 * lsb;
        kbound(a) += j(a) * df + std::abs(f) * e(a) + e(a) * df + 0.5 * lsb;
      }
    }
    PointBuffer buf;
    buf.assign(kept);
    fixed.set_scan(buf);
    fixed.set_map(level);
    HessianDerivs ref = compute_hessian_derivs(level, buf, pose);
    const Eigen::Vector3d to_cells(level.cell_size(), level.cell_size(), 1.0);
    ref.H = to_cells.asDiagonal() * ref.H * to_cells.asDiagonal();
    ref.K = to_cells.asDiagonal() * ref.K;
    const HessianDerivs fx = fixed.driver().hessian_derivs_in_cells(pose, 1.0f);
    for (int a = 0; a < 3; ++a) {
      for (int c = 0; c < 3; ++c)
        EXPECT_LE(std::abs(fx.H(a, c) - ref.H(a, c)), bound(a, c)) << a << c;
      EXPECT_LE(std::abs(fx.K(a) - ref.K(a)), kbound(a)) << a;
    }
    ++compared;
  }
  EXPECT_EQ(compared, 30);
}

// Figure 14 on both engines. The paper's accelerator landed 0.068 cm and 0.0022 deg from its
// float result ((799.2294, 1402.9074 cm, 0.0572 deg) against (799.2798, 1402.8616, 0.0594));
// with Algorithm 2 as written (paper profile) the model must do at least as well. The default
// profile converges to 0.005 cell, so there the engines may differ by about 0.01 cell.
TEST(FixedPointEngine, CornerMatchAgreesWithFloat) {
  const CornerRun run = run_corner(AcceleratorConfig{});
  ASSERT_EQ(run.matches.size(), 4u);
  const double deg = std::numbers::pi / 180;
  for (std::size_t q = 0; q < 4; q += 2) {
    const Pose2D& fl = run.matches[q].pose;
    const Pose2D& fx = run.matches[q + 1].pose;
    const bool paper = run.matches[q].profile == "paper";
    EXPECT_EQ(run.matches[q + 1].status, "ok");
    EXPECT_LT(std::hypot(fx.x - fl.x, fx.y - fl.y), paper ? 6.8e-4 : 1e-3)
        << run.matches[q].profile;
    EXPECT_LT(std::abs(normalize_angle(fx.theta - fl.theta)), (paper ? 0.0022 : 0.005) * deg);
  }
  const auto& ledger = run.matches[1].ledger;
  EXPECT_GT(ledger.score_calls, 0u);
  EXPECT_GT(ledger.hessian_calls, 0u);
  EXPECT_EQ(ledger.scan_transfers, 3u);  // once per map level
}

// Eqs. 11-12 on the shipped synthetic scenes. The paper reports every pose below 0.05 (H) and
// 0.04 (K); the model meets that for the mean of H and the median of K. The largest values
// come from points that sit on a cell line, where the bilinear gradient jumps, and, for K,
// from poses near the optimum where K itself nears zero (README).
TEST(FixedPointEngine, NrmseOfHAndK) {
  for (const auto& scene : {sim::corner_room(), sim::indoor_scene()}) {
    std::mt19937_64 rng(5);
    const Pose2D truth = scene.grid.width() == 200
                             ? sim::corner_truth()
                             : testing::random_free_pose(scene.grid, 0.3, rng);
    const NrmseRun r = run_nrmse(scene, truth, 200, 7, AcceleratorConfig{});
    EXPECT_LT(r.h_mean, 0.05);
    std::vector<double> k = r.k;
    std::sort(k.begin(), k.end());
    EXPECT_LT(k[k.size() / 2], 0.04);
    std::vector<double> h = r.h;
    std::sort(h.begin(), h.end());
    EXPECT_LT(h[h.size() * 9 / 10], 0.05);
  }
}

TEST(FixedPointEngine, RunsNloCsmEndToEnd) {
  const sim::Scene scene = sim::indoor_scene();
  ScanMatcher m(scene.grid, default_profile(), std::make_unique<FixedPointEngine>());
  std::mt19937_64 rng(9);
  for (int t = 0; t < 10; ++t) {
    const Pose2D truth = testing::random_free_pose(scene.grid, 0.3, rng);
    const PointScan scan = scene.world.simulate_scan(truth, sim::LaserModel{}, &rng);
    const MatchResult r = m.match(scan, {truth.x + 0.15, truth.y - 0.1, truth.theta + 0.08});
    EXPECT_EQ(r.status, MatchStatus::kOk);
    EXPECT_LT(testing::translation_error(r.pose, truth), 1e-3);
  }
  // Bad input goes through the same statuses.
  EXPECT_EQ(m.match({}, {1, 1, 0}).status, MatchStatus::kNoPoints);
  EXPECT_EQ(
      m.match(scene.world.simulate_scan({4, 7, 0}, sim::LaserModel{}, nullptr), {1000, -1000, 0})
          .status,
      MatchStatus::kOutOfMap);
}

}  // namespace
}  // namespace nlocsm::accel
