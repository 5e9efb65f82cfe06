// The whole-match unit (configuration wide): its search against the legacy datapath's scores,
// its Gauss-Newton against the solve and the datapath step by step, its clocks against the sum
// of its parts, its registers, and ScanMatcher end to end through the driver.

#include "nlocsm/accel/match_unit.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>

#include <gtest/gtest.h>

#include "nlocsm/accel/fixed_point_engine.hpp"
#include "nlocsm/correlative_search.hpp"
#include "nlocsm/scan_matcher.hpp"
#include "nlocsm/sim/scenes.hpp"
#include "test_support.hpp"

namespace nlocsm::accel {
namespace {

AcceleratorConfig wide_config() {
  AcceleratorConfig c;
  c.match_unit.enabled = true;
  c.timing.initiation_interval = 1;
  c.timing.registered_products = true;
  return c;
}

MapMemory random_memory(std::mt19937_64& rng, int max_side) {
  std::uniform_int_distribution<int> side(1, max_side), cell(0, 255), kind(0, 2);
  MapMemory m;
  m.row_len = side(rng);
  m.rows = side(rng);
  m.cells.resize(static_cast<std::size_t>(m.row_len * m.rows));
  const int k = kind(rng);
  for (auto& c : m.cells) {
    // Dense noise, sparse walls, or a few levels (many ties).
    const int v = cell(rng);
    c = static_cast<std::uint8_t>(k == 0 ? v : k == 1 ? (v > 230 ? 255 : 0) : (v / 64) * 60);
  }
  return m;
}

// The scan and the map of a scene as the driver puts them in the memories: cells c * 256 / 255,
// points in cells of the full map (coordinate format), the pose in the fine-mode convention.
struct Problem {
  MapMemory fine, pooled;
  std::vector<PointRegister> points;
  MatchRequest request;
};

Problem scene_problem(const sim::Scene& scene, const Pose2D& truth, const Pose2D& initial,
                      std::mt19937_64& rng, const DatapathConfig& d) {
  Problem p;
  const ProbabilityGrid& g = scene.grid;
  const GridLevel fine(g, 1), pooled(g, 4);
  auto memory = [](const GridLevel& l) {
    MapMemory m;
    m.row_len = l.width() + (l.width() % 2);
    m.rows = l.height();
    m.cells.resize(static_cast<std::size_t>(m.row_len * m.rows));
    for (int j = 0; j < m.rows; ++j) {
      for (int i = 0; i < m.row_len; ++i) {
        m.cells[static_cast<std::size_t>(j * m.row_len + i)] =
            static_cast<std::uint8_t>(std::min(255, (l.at(i, j) * 256 + 127) / 255));
      }
    }
    return m;
  };
  p.fine = memory(fine);
  p.pooled = memory(pooled);
  const PointScan scan = scene.world.simulate_scan(truth, sim::LaserModel{}, &rng);
  const double cell = g.resolution();
  for (const auto& q : scan) {
    p.points.push_back({quantize(q.x() / cell, d.coordinate()), quantize(q.y() / cell, d.coordinate())});
  }
  MatchRequest& r = p.request;
  r.x = quantize((initial.x - g.origin().x()) / cell - 0.5, d.coordinate());
  r.y = quantize((initial.y - g.origin().y()) / cell - 0.5, d.coordinate());
  r.theta = quantize(initial.theta, d.angle());
  r.target = quantize(1.0, d.value());
  r.pool_shift = 2;
  r.search_steps = 1;
  r.angle_steps = 7;
  r.angle_step = quantize(0.0175, d.angle());
  r.max_iterations = 50;
  return p;
}

// An initial pose a window's candidate away from the truth (a pooled cell, 0.2 m, in x and y,
// two angle steps), plus a little noise: the search then lands within a few centimetres and
// Gauss-Newton on the full grid starts inside its basin.
Pose2D near_candidate(const Pose2D& truth, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-0.02, 0.02), v(-0.003, 0.003);
  return {truth.x + 0.2 + u(rng), truth.y - 0.2 + u(rng), truth.theta + 0.035 + v(rng)};
}

TEST(MatchUnit, SearchPicksWhatTheLegacyScoresPick) {
  const std::uint64_t seed = testing::test_seed(41);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  const AcceleratorConfig cfg = wide_config();
  MatchUnit unit(cfg);
  FixedPointDatapath legacy(cfg.datapath);
  const FixedFormat cf = cfg.datapath.coordinate();
  std::uniform_int_distribution<int> shift_d(0, 3), n_d(0, 3), na_d(0, 3), pts_d(1, 40);
  std::uniform_int_distribution<std::int64_t> pos(-30 * 256, 60 * 256), ang(-400000, 400000);
  for (int t = 0; t < 300; ++t) {
    const MapMemory pooled = random_memory(rng, 24);
    MatchRequest rq;
    rq.pool_shift = shift_d(rng);
    rq.search_steps = n_d(rng);
    rq.angle_steps = na_d(rng);
    rq.angle_step = ang(rng) / 40;
    rq.x = pos(rng), rq.y = pos(rng), rq.theta = ang(rng);
    std::vector<PointRegister> points(static_cast<std::size_t>(pts_d(rng)));
    for (auto& p : points) p = {pos(rng) - 15 * 256, pos(rng) - 15 * 256};
    const MatchOutcome out = unit.run(MapMemory{}, pooled, points, rq);
    // The reference: each candidate scored by the legacy coarse mode on the pooled map blown up
    // to full cells, the pose moved by whole pooled cells.
    MapMemory blown;
    const int f = 1 << rq.pool_shift;
    blown.row_len = pooled.row_len * f;
    blown.rows = pooled.rows * f;
    blown.cells.resize(static_cast<std::size_t>(blown.row_len * blown.rows));
    for (std::int64_t j = 0; j < blown.rows; ++j) {
      for (std::int64_t i = 0; i < blown.row_len; ++i) {
        blown.cells[static_cast<std::size_t>(j * blown.row_len + i)] = pooled.read(i / f, j / f);
      }
    }
    BestCandidate best;
    int ba = 0, bq = 0, br = 0;
    const std::int64_t half = std::int64_t{1} << (cf.frac - 1);
    for (int a = -rq.angle_steps; a <= rq.angle_steps; ++a) {
      const SinCos trig = legacy.cordic().compute(saturate(rq.theta + a * rq.angle_step,
                                                            cfg.datapath.angle()));
      for (int r = -rq.search_steps; r <= rq.search_steps; ++r) {
        for (int q = -rq.search_steps; q <= rq.search_steps; ++q) {
          const PoseRegisters pose{rq.x + half + q * f * 256, rq.y + half + r * f * 256, trig};
          if (best.offer(legacy.score(points, pose, blown), q * q + r * r + a * a)) {
            ba = a, bq = q, br = r;
          }
        }
      }
    }
    ASSERT_EQ(out.raw_score, best.raw) << "trial " << t;
    ASSERT_EQ(out.best_a, ba) << "trial " << t;
    ASSERT_EQ(out.best_q, bq) << "trial " << t;
    ASSERT_EQ(out.best_r, br) << "trial " << t;
    EXPECT_EQ(out.out_of_map, best.raw == 0);
  }
}

// Fixed iterations (the paper profile): the unit's pose is the solve applied step by step to the
// datapath's H and K, from the search's pose.
TEST(MatchUnit, GaussNewtonIsTheSolveStepByStep) {
  const std::uint64_t seed = testing::test_seed(42);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  const sim::Scene scene = sim::indoor_scene();
  AcceleratorConfig cfg = wide_config();
  cfg.match_unit.fine_lanes = 1;  // sums in the datapath's order
  MatchUnit unit(cfg);
  FixedPointDatapath dp(cfg.datapath);
  const FixedFormat cf = cfg.datapath.coordinate(), af = cfg.datapath.angle();
  for (int t = 0; t < 8; ++t) {
    const Pose2D truth = testing::random_free_pose(scene.grid, 0.3, rng);
    const Pose2D initial = near_candidate(truth, rng);
    Problem p = scene_problem(scene, truth, initial, rng, cfg.datapath);
    p.request.max_iterations = 20;
    const MatchOutcome out = unit.run(p.fine, p.pooled, p.points, p.request);
    ASSERT_FALSE(out.out_of_map);
    std::int64_t x = out.coarse_x, y = out.coarse_y, th = out.coarse_theta;
    Accumulators hd = dp.hessian_derivs(p.points, {x, y, dp.cordic().compute(th)}, p.fine,
                                        p.request.target);
    int evaluations = 1, iterations = 0;
    for (int it = 0; it < p.request.max_iterations; ++it) {
      const FixedStep s = solve_fixed_point(hd, cfg.datapath, cfg.match_unit);
      if (!s.solved || (s.dx == 0 && s.dy == 0 && s.dtheta == 0)) break;
      x = saturate(x + s.dx, cf), y = saturate(y + s.dy, cf), th = saturate(th + s.dtheta, af);
      hd = dp.hessian_derivs(p.points, {x, y, dp.cordic().compute(th)}, p.fine, p.request.target);
      ++evaluations, ++iterations;
    }
    EXPECT_EQ(out.x, x) << "scene pose " << t;
    EXPECT_EQ(out.y, y);
    EXPECT_EQ(out.theta, th);
    EXPECT_EQ(out.evaluations, evaluations);
    EXPECT_EQ(out.iterations, iterations);
    EXPECT_EQ(out.at_pose.h_diag, hd.h_diag);
    EXPECT_EQ(out.at_pose.k, hd.k);
    EXPECT_EQ(out.at_pose.e, hd.e);
    // And it lands on the truth: within a cell (5 cm) and a degree after 20 undamped steps.
    const double cell = scene.grid.resolution();
    EXPECT_LT(std::hypot((to_double(x, cf) + 0.5) * cell + scene.grid.origin().x() - truth.x,
                         (to_double(y, cf) + 0.5) * cell + scene.grid.origin().y() - truth.y),
              cell);
  }
}

// Lanes split the points and join their sums by saturating adds: without saturation every
// result is the same, and only the clocks change.
TEST(MatchUnit, LanesChangeOnlyTheClocks) {
  const std::uint64_t seed = testing::test_seed(43);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  const sim::Scene scene = sim::indoor_scene();
  const Pose2D truth = testing::random_free_pose(scene.grid, 0.3, rng);
  AcceleratorConfig base = wide_config();
  Problem p = scene_problem(scene, truth, near_candidate(truth, rng), rng, base.datapath);
  for (const bool step_control : {false, true}) {
    p.request.step_control = step_control;
    p.request.tolerance = 1;
    p.request.max_step = step_control ? 256 : 0;
    p.request.length_scale = 40 * 256;
    std::uint64_t last_cycles = 0;
    MatchOutcome first;
    for (const int lanes : {1, 2, 3, 4, 8}) {
      AcceleratorConfig cfg = base;
      cfg.match_unit.fine_lanes = lanes;
      cfg.match_unit.search_lanes = 2 * lanes;
      MatchUnit unit(cfg);
      const MatchOutcome out = unit.run(p.fine, p.pooled, p.points, p.request);
      if (lanes == 1) {
        first = out;
      } else {
        EXPECT_EQ(out.x, first.x) << lanes;
        EXPECT_EQ(out.y, first.y) << lanes;
        EXPECT_EQ(out.theta, first.theta) << lanes;
        EXPECT_EQ(out.at_pose.h_off, first.at_pose.h_off) << lanes;
        EXPECT_EQ(out.evaluations, first.evaluations) << lanes;
        EXPECT_LT(out.cycles, last_cycles) << lanes;
      }
      last_cycles = out.cycles;
    }
  }
}

TEST(MatchUnit, StepControlNeverRaisesTheCost) {
  const std::uint64_t seed = testing::test_seed(44);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  const sim::Scene scene = sim::indoor_scene();
  const AcceleratorConfig cfg = wide_config();
  MatchUnit unit(cfg);
  for (int t = 0; t < 10; ++t) {
    const Pose2D truth = testing::random_free_pose(scene.grid, 0.3, rng);
    Problem p = scene_problem(scene, truth, near_candidate(truth, rng), rng, cfg.datapath);
    p.request.step_control = true;
    p.request.max_iterations = 30;
    p.request.tolerance = 1;     // 1/256 cell
    p.request.max_step = 256;    // one cell
    p.request.length_scale = 60 * 256;
    const MatchOutcome out = unit.run(p.fine, p.pooled, p.points, p.request);
    const Accumulators at_coarse = unit.evaluate(
        p.points, {out.coarse_x, out.coarse_y, unit.datapath().cordic().compute(out.coarse_theta)},
        p.fine, p.request.target);
    EXPECT_LE(out.at_pose.e, at_coarse.e) << t;
    EXPECT_LE(out.iterations, out.evaluations - 1);
    EXPECT_LE(out.evaluations, 31);
    EXPECT_TRUE(out.converged || out.singular || out.evaluations == 31) << t;
  }
}

TEST(MatchUnit, ClocksAreTheSumOfTheParts) {
  const AcceleratorConfig cfg = wide_config();
  const MatchUnitTiming t = match_unit_timing(cfg);
  // By hand from the formulas (docs/accelerator.md): the CORDIC 14 + 2; the registered
  // coordinate unit 4 + 5 lane clocks; 26 clocks of fine latency; radix 4 over 24 + 2 bits.
  EXPECT_EQ(t.cordic, 16);
  EXPECT_EQ(t.search_lane_latency, 9);
  EXPECT_EQ(t.fine_latency, 26);
  EXPECT_EQ(t.lane_tree, 1);
  EXPECT_EQ(t.divide, 13);
  EXPECT_EQ(t.solve, 20);
  // 90 points, 8 lanes, n = 1, 15 angles: 16 + 14 x max(12 x 3, 16, 9) + 36 + 9 + 9 + 1.
  EXPECT_EQ(search_phase_cycles(cfg, 90, 1, 7), 575u);
  // 10 points (2 x 3 clocks an angle): the CORDIC sets the pace of the angles.
  EXPECT_EQ(search_phase_cycles(cfg, 10, 1, 7), 16u + 14 * 16 + 6 + 9 + 9 + 1);
  // 90 points in two lanes: 45 a lane through 26 clocks of latency, one tree level.
  EXPECT_EQ(evaluation_cycles(cfg, 90), 16u + 44 + 26 + 1);

  std::mt19937_64 rng(45);
  const sim::Scene scene = sim::indoor_scene();
  const Pose2D truth = testing::random_free_pose(scene.grid, 0.3, rng);
  Problem p = scene_problem(scene, truth, {truth.x, truth.y, truth.theta + 0.03}, rng,
                            cfg.datapath);
  MatchUnit unit(cfg);
  const auto n = static_cast<std::int64_t>(p.points.size());
  const MatchOutcome out = unit.run(p.fine, p.pooled, p.points, p.request);
  const std::uint64_t search = search_phase_cycles(cfg, n, 1, 7);
  const std::uint64_t e = static_cast<std::uint64_t>(out.evaluations);
  // Fixed iterations, no cap: a solve and an update before each evaluation after the first,
  // and one more solve when a zero step or a singular H ended the loop; 2 to finish (the
  // results, then done from a register).
  const std::uint64_t solves = e - 1 + (out.converged || out.singular ? 1 : 0);
  EXPECT_EQ(out.cycles, search + e * evaluation_cycles(cfg, n) + solves * 20 + (e - 1) + 2);
  EXPECT_EQ(out.search_cycles, search);
  // Off the map: the search and the finish only.
  p.request.x += 1000 * 256;
  const MatchOutcome off = unit.run(p.fine, p.pooled, p.points, p.request);
  EXPECT_TRUE(off.out_of_map);
  EXPECT_EQ(off.evaluations, 0);
  EXPECT_EQ(off.cycles, search + 2);
}

// The model's registers: mode 3 runs only with a match unit and consistent memories.
TEST(MatchUnit, RegistersAndStartChecks) {
  {
    AcceleratorModel legacy{AcceleratorConfig{}};
    legacy.write_register(reg::kPoolShift, 2);
    EXPECT_EQ(legacy.read_register(reg::kPoolShift), 0u);  // unmapped without a match unit
    EXPECT_EQ(legacy.read_register(reg::kFeatures) & reg::kFeatureMatchUnit, 0u);
    EXPECT_THROW(legacy.stream(StreamChannel::kPooledMap, std::vector<std::uint8_t>(4)),
                 std::invalid_argument);
  }
  AcceleratorConfig cfg = wide_config();
  cfg.memory.map_bytes = 256;
  cfg.match_unit.pooled_bytes = 16;
  AcceleratorModel m(cfg);
  EXPECT_NE(m.read_register(reg::kFeatures) & reg::kFeatureMatchUnit, 0u);
  EXPECT_EQ(m.read_register(reg::kParam4), 8u | 8u << 8 | 2u << 16 | 18u << 24);
  EXPECT_EQ(m.read_register(reg::kParam5), 25u);
  EXPECT_EQ(m.read_register(reg::kPoolBytes), 16u);
  // Widths: POOL_SHIFT 3 bits, ANGLE_STEPS 8, ITERATIONS 16, MATCH_FLAGS 1.
  m.write_register(reg::kPoolShift, 0xFF);
  m.write_register(reg::kAngleSteps, 0x1FF);
  m.write_register(reg::kIterations, 0x12345);
  m.write_register(reg::kMatchFlags, 0xFF);
  EXPECT_EQ(m.read_register(reg::kPoolShift), 7u);
  EXPECT_EQ(m.read_register(reg::kAngleSteps), 0xFFu);
  EXPECT_EQ(m.read_register(reg::kIterations), 0x2345u);
  EXPECT_EQ(m.read_register(reg::kMatchFlags), 3u);
  m.write_register(reg::kPoolShift, 2);
  m.write_register(reg::kAngleSteps, 1);
  m.write_register(reg::kIterations, 3);
  m.write_register(reg::kMatchFlags, 0);
  // A 16 x 16 map with a wall at x = 8, a 4 x 4 pooled map, one point at (1.5, 0) cells.
  std::vector<std::uint8_t> fine(256, 0), pooled(16, 0);
  for (int j = 0; j < 16; ++j) fine[static_cast<std::size_t>(j * 16 + 8)] = 255;
  for (int j = 0; j < 4; ++j) pooled[static_cast<std::size_t>(j * 4 + 2)] = 255;
  m.write_register(reg::kMapRowLen, 16);
  m.write_register(reg::kMapRows, 16);
  m.stream(StreamChannel::kMap, fine);
  std::vector<std::uint8_t> pt(8, 0);
  const std::int32_t xy[2] = {384, 0};
  std::memcpy(pt.data(), xy, 8);
  m.stream(StreamChannel::kScan, pt);
  m.write_register(reg::kPoints, 1);
  m.write_register(reg::kPoseX, 6 * 256);
  m.write_register(reg::kPoseY, 6 * 256);
  m.write_register(reg::kSearchSteps, 1);
  auto start = [&m] {
    m.write_register(reg::kStatus, reg::kStatusDone | reg::kStatusError);
    m.write_register(reg::kCtrl, reg::kCtrlStart | reg::kCtrlModeMatch);
    return m.read_register(reg::kStatus);
  };
  // An empty pooled map is consistent with 0 x 0 (nothing scores: out of map); 4 x 4 without
  // its cells is refused.
  EXPECT_EQ(start() & reg::kStatusError, 0u);
  EXPECT_EQ(m.read_register(reg::kMatchStatus) & reg::kMatchOutOfMap, reg::kMatchOutOfMap);
  m.write_register(reg::kPoolRowLen, 4);
  m.write_register(reg::kPoolRows, 4);
  EXPECT_NE(start() & reg::kStatusError, 0u);
  m.stream(StreamChannel::kPooledMap, pooled);
  const std::uint64_t before = m.cycles();
  EXPECT_EQ(start() & reg::kStatusError, 0u);
  EXPECT_GT(m.cycles(), before);
  EXPECT_EQ(m.read_register(reg::kScoreLo), 255u);
  EXPECT_EQ(m.read_register(reg::kMatchCounts) >> 16, static_cast<std::uint32_t>(m.last_match().evaluations));
  // SEARCH_STEPS beyond the lanes' row (banks 8: n <= 3), an odd row, a pooled overflow.
  m.write_register(reg::kSearchSteps, 4);
  EXPECT_NE(start() & reg::kStatusError, 0u);
  m.write_register(reg::kSearchSteps, 1);
  m.write_register(reg::kMapRowLen, 15);
  m.stream(StreamChannel::kMap, std::vector<std::uint8_t>(15 * 16, 0));
  EXPECT_NE(start() & reg::kStatusError, 0u);
  m.write_register(reg::kMapRowLen, 16);
  m.stream(StreamChannel::kMap, fine);
  EXPECT_EQ(start() & reg::kStatusError, 0u);
  m.stream(StreamChannel::kPooledMap, std::vector<std::uint8_t>(17, 0));
  EXPECT_NE(m.read_register(reg::kStatus) & reg::kStatusError, 0u);
  EXPECT_NE(start() & reg::kStatusError, 0u);
}

// With a match unit the legacy coarse modes are refused (the unit's search alone replaces them)
// and H/K runs in the lanes, with their clocks.
TEST(MatchUnit, ScoreAndSearchModesAreTheUnitsSearch) {
  std::mt19937_64 rng(47);
  const sim::Scene scene = sim::indoor_scene();
  const AcceleratorConfig cfg = wide_config();
  const Pose2D truth = testing::random_free_pose(scene.grid, 0.3, rng);
  Problem p = scene_problem(scene, truth, near_candidate(truth, rng), rng, cfg.datapath);
  AcceleratorModel m(cfg);
  m.write_register(reg::kMapRowLen, static_cast<std::uint32_t>(p.fine.row_len));
  m.write_register(reg::kMapRows, static_cast<std::uint32_t>(p.fine.rows));
  m.stream(StreamChannel::kMap, p.fine.cells);
  std::vector<std::uint8_t> scan(p.points.size() * 8);
  for (std::size_t k = 0; k < p.points.size(); ++k) {
    const std::int32_t xy[2] = {static_cast<std::int32_t>(p.points[k].x),
                                static_cast<std::int32_t>(p.points[k].y)};
    std::memcpy(scan.data() + 8 * k, xy, 8);
  }
  m.stream(StreamChannel::kScan, scan);
  m.write_register(reg::kPoints, static_cast<std::uint32_t>(p.points.size()));
  m.write_register(reg::kPoseX, static_cast<std::uint32_t>(p.request.x));
  m.write_register(reg::kPoseY, static_cast<std::uint32_t>(p.request.y));
  m.write_register(reg::kPoseTheta, static_cast<std::uint32_t>(p.request.theta));
  m.write_register(reg::kTarget, static_cast<std::uint32_t>(p.request.target));
  auto start = [&m](std::uint32_t mode) {
    m.write_register(reg::kStatus, reg::kStatusDone | reg::kStatusError);
    m.write_register(reg::kCtrl, reg::kCtrlStart | mode);
    return m.read_register(reg::kStatus) & reg::kStatusError;
  };
  EXPECT_NE(start(0), 0u);
  EXPECT_NE(start(reg::kCtrlModeSearch), 0u);
  const std::uint64_t before = m.cycles();
  ASSERT_EQ(start(reg::kCtrlModeHessian), 0u);
  const auto n = static_cast<std::int64_t>(p.points.size());
  EXPECT_EQ(m.cycles() - before, evaluation_cycles(cfg, n));
  MatchUnit unit(cfg);
  const Accumulators want = unit.evaluate(
      p.points, {p.request.x, p.request.y, unit.datapath().cordic().compute(p.request.theta)},
      p.fine, p.request.target);
  EXPECT_EQ(static_cast<std::int64_t>(m.read_register(reg::kResults)) |
                (static_cast<std::int64_t>(m.read_register(reg::kResults + 4)) << 32),
            want.h_diag[0]);
  // Search only: the best candidate, no Gauss-Newton, the search's clocks and the finish.
  m.write_register(reg::kPoolRowLen, static_cast<std::uint32_t>(p.pooled.row_len));
  m.write_register(reg::kPoolRows, static_cast<std::uint32_t>(p.pooled.rows));
  m.stream(StreamChannel::kPooledMap, p.pooled.cells);
  m.write_register(reg::kPoolShift, 2);
  m.write_register(reg::kSearchSteps, 1);
  m.write_register(reg::kAngleSteps, 7);
  m.write_register(reg::kAngleStep, static_cast<std::uint32_t>(p.request.angle_step));
  m.write_register(reg::kIterations, 50);
  m.write_register(reg::kMatchFlags, reg::kMatchSearchOnly);
  const std::uint64_t t0 = m.cycles();
  ASSERT_EQ(start(reg::kCtrlModeMatch), 0u);
  EXPECT_EQ(m.cycles() - t0, search_phase_cycles(cfg, n, 1, 7) + 2);
  EXPECT_EQ(m.last_match().evaluations, 0);
  const MatchOutcome full = unit.run(p.fine, p.pooled, p.points, p.request);
  EXPECT_EQ(m.last_match().raw_score, full.raw_score);
  EXPECT_EQ(m.read_register(reg::kMatchPoseX), static_cast<std::uint32_t>(full.coarse_x));
}

// The driver skips parameter writes whose register already holds the value; a call between two
// matches that writes one of them (TARGET, from an H/K call on a pooled level) must not leave
// the second match with a stale one.
TEST(MatchUnit, DriverRewritesWhatOtherCallsChanged) {
  std::mt19937_64 rng(48);
  const sim::Scene scene = sim::indoor_scene();
  const GridPyramid pyramid(scene.grid, 4, 1.0);
  const Pose2D truth = testing::random_free_pose(scene.grid, 0.3, rng);
  PointBuffer points;
  points.assign(prepare_scan(scene.world.simulate_scan(truth, sim::LaserModel{}, &rng), 100.0, 90)
                    .points);
  const MatchConfig config = paper_profile();
  const WholeMatchRequest rq{&pyramid.coarsest(), &pyramid.finest(), near_candidate(truth, rng),
                             &config, 2.0};
  FixedPointEngine engine(wide_config());
  engine.set_scan(points);
  const std::optional<WholeMatchResult> first = engine.whole_match(rq);
  ASSERT_TRUE(first.has_value());
  engine.set_map(pyramid.finest());
  engine.hessian_derivs(truth, 0.5f);
  const std::optional<WholeMatchResult> second = engine.whole_match(rq);
  ASSERT_TRUE(second.has_value());
  EXPECT_EQ(second->pose.x, first->pose.x);
  EXPECT_EQ(second->pose.y, first->pose.y);
  EXPECT_EQ(second->pose.theta, first->pose.theta);
  EXPECT_EQ(second->at_pose.cost, first->at_pose.cost);
}

TEST(MatchUnit, DriverRefusesADifferentBuild) {
  AcceleratorConfig hw = wide_config();
  AcceleratorModel model(hw);
  AcceleratorConfig drv = hw;
  drv.match_unit.search_lanes = 4;
  try {
    AcceleratorDriver d(model, drv);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("SEARCH_LANES"), std::string::npos) << e.what();
  }
  AcceleratorConfig bad = hw;
  bad.timing.initiation_interval = 6;
  EXPECT_THROW(AcceleratorModel{bad}, std::invalid_argument);
  bad = hw;
  bad.match_unit.solve_entry_bits = 22;
  EXPECT_THROW(AcceleratorModel{bad}, std::invalid_argument);
}

// ScanMatcher through the driver: one call a match for the profiles the unit runs, the host's
// calls for the others, and poses near the float engine's.
TEST(MatchUnit, ScanMatcherRunsWholeMatches) {
  const std::uint64_t seed = testing::test_seed(46);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  const sim::Scene scene = sim::indoor_scene();
  for (const MatchConfig& profile : {full_grid_profile(), paper_profile()}) {
    auto engine = std::make_unique<FixedPointEngine>(wide_config());
    FixedPointEngine* e = engine.get();
    ScanMatcher chip(scene.grid, profile, std::move(engine));
    ScanMatcher host(scene.grid, profile);
    for (int t = 0; t < 6; ++t) {
      const Pose2D truth = testing::random_free_pose(scene.grid, 0.3, rng);
      const PointScan scan = scene.world.simulate_scan(truth, sim::LaserModel{}, &rng);
      const Pose2D initial = near_candidate(truth, rng);
      e->driver().reset_ledger();
      const MatchResult a = chip.match(scan, initial);
      const MatchResult b = host.match(scan, initial);
      ASSERT_EQ(a.status, MatchStatus::kOk);
      EXPECT_EQ(e->driver().ledger().match_calls, 1u);
      EXPECT_EQ(e->driver().ledger().hessian_calls, 0u);
      EXPECT_EQ(e->driver().ledger().score_calls, 0u);
      // A tenth of a cell and a tenth of a degree from float: the fixed-point widths' and the
      // chatter of undamped steps on the bilinear map.
      EXPECT_LT(testing::translation_error(a.pose, b.pose), 0.1 * scene.grid.resolution()) << t;
      EXPECT_LT(testing::rotation_error(a.pose, b.pose), 0.1 * 3.14159265 / 180) << t;
      EXPECT_EQ(a.coarse_pose.theta, b.coarse_pose.theta);
    }
    EXPECT_EQ(chip.match(scene.world.simulate_scan({4, 7, 0}, sim::LaserModel{}, nullptr), {1000, -1000, 0}).status, MatchStatus::kOutOfMap);
  }
  // The default profile refines coarse to fine: the driver runs it call by call, the search
  // as the unit's search alone and H/K in its lanes; the poses are the legacy pipelined
  // configuration's (the same arithmetic, sums that do not saturate).
  {
    AcceleratorConfig legacy_cfg = wide_config();
    legacy_cfg.match_unit.enabled = false;
    ScanMatcher wide(scene.grid, default_profile(), std::make_unique<FixedPointEngine>(wide_config()));
    ScanMatcher legacy(scene.grid, default_profile(), std::make_unique<FixedPointEngine>(legacy_cfg));
    for (int t = 0; t < 6; ++t) {
      const Pose2D truth = testing::random_free_pose(scene.grid, 0.3, rng);
      const PointScan scan = scene.world.simulate_scan(truth, sim::LaserModel{}, &rng);
      const Pose2D initial = near_candidate(truth, rng);
      const MatchResult a = wide.match(scan, initial), b = legacy.match(scan, initial);
      EXPECT_EQ(a.status, b.status) << t;
      EXPECT_EQ(a.coarse_pose.x, b.coarse_pose.x) << t;
      EXPECT_EQ(a.coarse_pose.theta, b.coarse_pose.theta) << t;
      EXPECT_EQ(a.pose.x, b.pose.x) << t;
      EXPECT_EQ(a.pose.y, b.pose.y) << t;
      EXPECT_EQ(a.pose.theta, b.pose.theta) << t;
      EXPECT_EQ(a.evaluations, b.evaluations) << t;
    }
  }
  // The default profile refines coarse to fine: the driver runs it with the host's calls.
  auto engine = std::make_unique<FixedPointEngine>(wide_config());
  FixedPointEngine* e = engine.get();
  ScanMatcher chip(scene.grid, default_profile(), std::move(engine));
  const Pose2D truth = testing::random_free_pose(scene.grid, 0.3, rng);
  const MatchResult r =
      chip.match(scene.world.simulate_scan(truth, sim::LaserModel{}, &rng), truth);
  EXPECT_EQ(r.status, MatchStatus::kOk);
  EXPECT_EQ(e->driver().ledger().match_calls, 0u);
  EXPECT_GT(e->driver().ledger().hessian_calls, 0u);
  EXPECT_NE(e->driver().whole_match_refusal(default_profile(), GridLevel(scene.grid, 4),
                                            GridLevel(scene.grid, 1)),
            "");
}

}  // namespace
}  // namespace nlocsm::accel
