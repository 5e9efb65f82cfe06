#include "nlocsm/accel/experiments.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

#include "nlocsm/scan_matcher.hpp"

namespace nlocsm::accel {
namespace {

PointBuffer corner_scan_buffer(const sim::Scene& scene, const Pose2D& truth, unsigned seed) {
  std::mt19937_64 rng(seed);
  PointBuffer buf;
  buf.assign(
      prepare_scan(scene.world.simulate_scan(truth, sim::LaserModel{}, &rng), 100.0, 90).points);
  return buf;
}

Eigen::MatrixXd as_matrix(const Eigen::Matrix3d& m) {
  return m;
}
Eigen::MatrixXd as_matrix(const Eigen::Vector3d& v) {
  return v;
}

constexpr double kHBound = 0.05, kKBound = 0.04;  // the paper's, eqs. 11-12

// The nrmse experiment's scan and poses for one seed, with the float reference in cells.
struct PoseSet {
  const GridLevel* level = nullptr;
  Pose2D truth;
  PointBuffer buf;
  std::vector<Pose2D> poses;
  std::vector<HessianDerivs> ref;  // float engine, cells and radians
  std::vector<char> floor_fail;    // exact arithmetic on the accelerator's cells misses a bound
  int map_format_fail = 0;         // exact on c/256 against exact on c/255
  int reference_fail = 0;          // float against exact on c/255
};

bool misses(const HessianDerivs& ref, const HessianDerivs& other) {
  return !(nrmse(as_matrix(ref.H), as_matrix(other.H)) < kHBound) ||
         !(nrmse(as_matrix(ref.K), as_matrix(other.K)) < kKBound);
}

PoseSet make_pose_set(const sim::Scene& scene, const GridLevel& level, const Pose2D& truth,
                      int poses, unsigned seed, bool with_floor) {
  PoseSet set;
  set.level = &level;
  set.truth = truth;
  set.buf = corner_scan_buffer(scene, truth, seed);
  std::mt19937_64 rng(seed + 1);
  std::uniform_real_distribution<double> dxy(-0.1, 0.1), dth(-0.035, 0.035);
  const double cell = level.cell_size();
  const Eigen::Vector3d to_cells(cell, cell, 1.0);  // J_cell = diag(cell, cell, 1) J_world
  for (int p = 0; p < poses; ++p) {
    const Pose2D pose{truth.x + dxy(rng), truth.y + dxy(rng), truth.theta + dth(rng)};
    HessianDerivs ref = compute_hessian_derivs(level, set.buf, pose);
    ref.H = to_cells.asDiagonal() * ref.H * to_cells.asDiagonal();
    ref.K = to_cells.asDiagonal() * ref.K;
    if (with_floor) {
      const HessianDerivs ex = exact_hessian_derivs_in_cells(level, set.buf, pose, true);
      const HessianDerivs ex255 = exact_hessian_derivs_in_cells(level, set.buf, pose, false);
      set.floor_fail.push_back(misses(ref, ex));
      set.map_format_fail += misses(ex255, ex);
      set.reference_fail += misses(ex255, ref);
    }
    set.poses.push_back(pose);
    set.ref.push_back(ref);
  }
  return set;
}

// NRMSE(H), NRMSE(K) per pose of the fixed engine with `config` against the float reference.
void evaluate(const PoseSet& set, const AcceleratorConfig& config, std::vector<double>& h,
              std::vector<double>& k) {
  FixedPointEngine fixed(config);
  fixed.set_scan(set.buf);
  fixed.set_map(*set.level);
  h.clear();
  k.clear();
  for (std::size_t p = 0; p < set.poses.size(); ++p) {
    const HessianDerivs fx = fixed.driver().hessian_derivs_in_cells(set.poses[p], 1.0f);
    h.push_back(nrmse(as_matrix(set.ref[p].H), as_matrix(fx.H)));
    k.push_back(nrmse(as_matrix(set.ref[p].K), as_matrix(fx.K)));
  }
}

AcceleratorConfig with_datapath(const DatapathConfig& d) {
  AcceleratorConfig c;
  c.datapath = d;
  return c;
}


}  // namespace

double nrmse(const Eigen::MatrixXd& reference, const Eigen::MatrixXd& fixed) {
  const double range = reference.maxCoeff() - fixed.minCoeff();
  const double err = (reference - fixed).norm();
  if (!(range > 0.0)) return err == 0.0 ? 0.0 : std::numeric_limits<double>::infinity();
  return err / range;
}

NrmseRun run_nrmse(const sim::Scene& scene, const Pose2D& truth, int poses, unsigned seed,
                   const AcceleratorConfig& config) {
  const GridLevel level(scene.grid, 1);
  const PoseSet set = make_pose_set(scene, level, truth, poses, seed, false);
  NrmseRun run;
  evaluate(set, config, run.h, run.k);
  for (std::size_t q = 0; q < run.h.size(); ++q) {
    run.h_max = std::max(run.h_max, run.h[q]);
    run.k_max = std::max(run.k_max, run.k[q]);
    run.h_mean += run.h[q] / static_cast<double>(run.h.size());
    run.k_mean += run.k[q] / static_cast<double>(run.k.size());
  }
  return run;
}

CornerRun run_corner(const AcceleratorConfig& config, unsigned seed) {
  const sim::Scene scene = sim::corner_room();
  CornerRun run;
  run.truth = sim::corner_truth();
  run.initial = sim::corner_initial();
  std::mt19937_64 rng(seed);
  const PointScan scan = scene.world.simulate_scan(run.truth, sim::LaserModel{}, &rng);
  for (const char* profile : {"default", "paper"}) {
    for (const char* engine : {"float", "fixed"}) {
      auto fixed = std::make_unique<FixedPointEngine>(config);
      FixedPointEngine* fx = std::string(engine) == "fixed" ? fixed.get() : nullptr;
      ScanMatcher matcher(scene.grid, *profile_by_name(profile), fx ? std::move(fixed) : nullptr);
      const MatchResult r = matcher.match(scan, run.initial);
      EngineMatch m{engine, profile, r.pose, std::string(to_string(r.status)), r.iterations, {}};
      if (fx) m.ledger = fx->driver().ledger();
      run.matches.push_back(m);
    }
  }
  return run;
}

std::vector<SweepPoint> run_sweep(const std::vector<int>& frac_bits,
                                  const std::vector<int>& sincos_bits, int poses) {
  const sim::Scene scene = sim::corner_room();
  std::vector<SweepPoint> out;
  auto one = [&](int frac, int sc) {
    AcceleratorConfig c;
    c.datapath.set_frac_bits(frac);
    c.datapath.sincos_bits = sc;
    c.datapath.cordic_iterations = std::max(1, sc - 1);
    SweepPoint p;
    p.frac_bits = frac;
    p.sincos_bits = sc;
    const NrmseRun n = run_nrmse(scene, sim::corner_truth(), poses, 3, c);
    p.h_mean = n.h_mean, p.h_max = n.h_max, p.k_mean = n.k_mean, p.k_max = n.k_max;
    const CornerRun corner = run_corner(c);
    const Pose2D& fl = corner.matches[0].pose;  // default profile, float
    const Pose2D& fx = corner.matches[1].pose;  // default profile, fixed
    p.pose_error_m = std::hypot(fx.x - fl.x, fx.y - fl.y);
    p.pose_error_rad = std::abs(normalize_angle(fx.theta - fl.theta));
    p.truth_error_m = std::hypot(fx.x - corner.truth.x, fx.y - corner.truth.y);
    out.push_back(p);
  };
  for (int f : frac_bits) one(f, 15);
  for (int s : sincos_bits) one(8, s);
  return out;
}

FrameTiming time_frame(const std::string& name, const AcceleratorConfig& config,
                       double linear_window_m, double angular_window_rad, double angular_step_rad,
                       const EngineFactory& make_engine) {
  const sim::Scene scene = sim::corner_room();
  std::mt19937_64 rng(1);
  const PointScan scan = scene.world.simulate_scan(sim::corner_truth(), sim::LaserModel{}, &rng);
  MatchConfig mc = paper_profile();
  mc.window = {linear_window_m, angular_window_rad, angular_step_rad};
  auto engine = make_engine ? make_engine(config) : std::make_unique<FixedPointEngine>(config);
  FixedPointEngine* fx = engine.get();
  ScanMatcher matcher(scene.grid, mc, std::move(engine));
  const MatchResult r = matcher.match(scan, sim::corner_initial());
  FrameTiming t;
  t.name = name;
  t.linear_window_m = linear_window_m;
  t.angular_window_rad = angular_window_rad;
  t.ledger = fx->driver().ledger();
  t.coarse_poses = static_cast<int>(t.ledger.score_poses);
  if (t.ledger.match_calls > 0) {
    // The match unit searches the whole window in its one call.
    t.coarse_poses += static_cast<int>(window_candidates(
        search_half_steps(linear_window_m, scene.grid.resolution() * mc.pool_factor),
        search_half_steps(angular_window_rad, angular_step_rad)));
  }
  t.iterations = r.iterations;
  t.clock_hz = config.power.clock_hz;
  const double seconds = static_cast<double>(t.ledger.total()) / t.clock_hz;
  t.frame_ms = seconds * 1e3;
  t.energy_mj = seconds * config.power.power_w * 1e3;
  t.fps = 1.0 / seconds;
  return t;
}

DatapathCost datapath_cost(const DatapathConfig& d) {
  const int s = d.sincos_bits, a = d.angle().bits, c = d.coordinate().bits, w = d.weight().bits,
            v = d.value().bits, g = d.gradient().bits, r = d.residual().bits, j = d.jacobian().bits,
            q = d.accumulator().bits;
  const int cordic_xy = s + 3;  // sin/cos fraction, 2 guard bits, sign and one integer bit
  DatapathCost cost;
  cost.multiplier_area = 4 * s * c + 10 * w * v + 2 * g * c + 6 * j * j + 3 * j * r + r * r;
  cost.register_bits =
      2 * cordic_xy + 2 * a + 2 * s + 8 * c + 2 * w + 8 * v + 2 * g + r + 3 * j + 10 * q;
  cost.rom_bits = d.cordic_iterations * a;
  cost.cordic_latency = d.cordic_iterations + 2;
  return cost;
}

DatapathConfig widest_datapath() {
  DatapathConfig d;
  d.set_frac_bits(14);
  d.sincos_bits = 24;
  d.cordic_iterations = 23;
  return d;
}

DatapathConfig lean_datapath() {
  DatapathConfig d;
  d.sincos_bits = 19;
  d.cordic_iterations = 20;
  d.angle_frac = 21;
  d.coordinate_frac = 14;
  d.jacobian_frac = 5;
  d.accumulator_frac = 5;
  return d;
}

HessianDerivs exact_hessian_derivs_in_cells(const GridLevel& level, const PointBuffer& points,
                                            const Pose2D& pose, bool accelerator_cells) {
  const double ic = level.inv_cell_size(), c = std::cos(pose.theta), s = std::sin(pose.theta);
  const double tx = (pose.x - level.origin().x()) * ic - 0.5;  // between cell centres
  const double ty = (pose.y - level.origin().y()) * ic - 0.5;
  auto cell = [&](std::int64_t i, std::int64_t j) {
    const int raw = (i < 0 || j < 0 || i >= level.width() || j >= level.height())
                        ? 0
                        : level.at(static_cast<int>(i), static_cast<int>(j));
    // The driver's conversion into the map memory, or the float engine's c/255.
    return accelerator_cells ? std::min(255, (raw * 256 + 127) / 255) / 256.0 : raw / 255.0;
  };
  HessianDerivs out;
  for (std::size_t k = 0; k < points.size(); ++k) {
    const double x = points.x[k] * ic, y = points.y[k] * ic;
    const double rx = c * x - s * y, ry = s * x + c * y;
    const double sx = rx + tx, sy = ry + ty;
    const double fx = std::floor(sx), fy = std::floor(sy);
    const auto i0 = static_cast<std::int64_t>(fx), j0 = static_cast<std::int64_t>(fy);
    const double ax = sx - fx, ay = sy - fy;
    const double m00 = cell(i0, j0), m10 = cell(i0 + 1, j0), m01 = cell(i0, j0 + 1),
                 m11 = cell(i0 + 1, j0 + 1);
    const double m = (1 - ay) * ((1 - ax) * m00 + ax * m10) + ay * ((1 - ax) * m01 + ax * m11);
    const double gx = ay * (m11 - m01) + (1 - ay) * (m10 - m00);
    const double gy = ax * (m11 - m10) + (1 - ax) * (m01 - m00);
    const Eigen::Vector3d j(gx, gy, -gx * ry + gy * rx);
    const double f = 1.0 - m;
    out.H += j * j.transpose();
    out.K += j * f;
    out.cost += f * f;
    out.value_sum += m;
  }
  return out;
}

NrmseSummary summarize(const std::vector<double>& h, const std::vector<double>& k) {
  NrmseSummary r;
  r.poses = static_cast<int>(h.size());
  for (std::size_t p = 0; p < h.size(); ++p) {
    // A NaN or infinite NRMSE (zero range) counts as a miss.
    const bool hf = !(h[p] < kHBound), kf = !(k[p] < kKBound);
    r.h_fail += hf;
    r.k_fail += kf;
    r.fail += hf || kf;
    r.h_max = std::max(r.h_max, h[p]);
    r.k_max = std::max(r.k_max, k[p]);
  }
  return r;
}

namespace {

// One width of the datapath (or a group moved together), for the attribution and the knees.
struct Signal {
  const char* name;
  std::vector<int DatapathConfig::*> fields;
  int lowest;  // narrowest width the knee scan tries
};

const std::vector<Signal>& signals() {
  using D = DatapathConfig;
  static const std::vector<Signal> list = {
      {"sincos_bits", {&D::sincos_bits}, 12},    {"cordic_iterations", {&D::cordic_iterations}, 12},
      {"angle_frac", {&D::angle_frac}, 12},      {"coordinate_frac", {&D::coordinate_frac}, 6},
      {"weight_frac", {&D::weight_frac}, 4},     {"value_frac", {&D::value_frac}, 5},
      {"gradient_frac", {&D::gradient_frac}, 5}, {"residual_frac", {&D::residual_frac}, 4},
      {"jacobian_frac", {&D::jacobian_frac}, 2}, {"accumulator_frac", {&D::accumulator_frac}, 2},
  };
  return list;
}

// The angle register's width follows sin/cos unless set: pin it so that one signal moves alone.
DatapathConfig pinned(DatapathConfig d) {
  d.angle_frac = d.angle_bits();
  return d;
}

int width_of(const DatapathConfig& d, int DatapathConfig::*field) {
  return field == &DatapathConfig::angle_frac ? d.angle_bits() : d.*field;
}

// The CORDIC takes at most angle bits + 1 micro-rotations (a later one's angle rounds to
// nothing): a narrower angle register caps the iterations.
DatapathConfig capped(DatapathConfig d) {
  d.cordic_iterations = std::min(d.cordic_iterations, d.angle_bits() + 1);
  return d;
}

DatapathConfig with_widths(DatapathConfig d, const DatapathConfig& from,
                           const std::vector<int DatapathConfig::*>& fields) {
  for (auto f : fields) d.*f = width_of(from, f);
  return d;
}

NrmseSummary run_on(const PoseSet& set, const DatapathConfig& d) {
  std::vector<double> h, k;
  evaluate(set, with_datapath(d), h, k);
  return summarize(h, k);
}

int failing_over(const std::vector<PoseSet>& sets, const DatapathConfig& d) {
  int fail = 0;
  for (const PoseSet& set : sets) fail += run_on(set, d).fail;
  return fail;
}

double line_distance(double v) {
  return std::abs(v - std::round(v));
}

WorstPose take_apart(const PoseSet& set, int index, const std::vector<double>& h,
                     const std::vector<double>& k, const DatapathConfig& d) {
  const GridLevel& level = *set.level;
  const Pose2D& pose = set.poses[static_cast<std::size_t>(index)];
  const HessianDerivs& ref = set.ref[static_cast<std::size_t>(index)];
  FixedPointEngine fixed(with_datapath(d));
  fixed.set_map(level);
  fixed.set_scan(set.buf);
  const HessianDerivs fx = fixed.driver().hessian_derivs_in_cells(pose, 1.0f);
  const HessianDerivs ex = exact_hessian_derivs_in_cells(level, set.buf, pose, true);
  WorstPose w;
  w.index = index;
  w.offset = {pose.x - set.truth.x, pose.y - set.truth.y, pose.theta - set.truth.theta};
  w.h = h[static_cast<std::size_t>(index)];
  w.k = k[static_cast<std::size_t>(index)];
  w.k_range = ref.K.maxCoeff() - fx.K.minCoeff();
  w.k_norm = ref.K.norm();
  w.k_error = (ref.K - fx.K).norm();
  w.floor_h = nrmse(as_matrix(ref.H), as_matrix(ex.H));
  w.floor_k = nrmse(as_matrix(ref.K), as_matrix(ex.K));
  // Point by point: the accelerator on a one-point scan against exact arithmetic.
  const double ic = level.inv_cell_size(), c = std::cos(pose.theta), s = std::sin(pose.theta);
  double top = -1.0;
  PointBuffer one;
  one.x.resize(1);
  one.y.resize(1);
  for (std::size_t q = 0; q < set.buf.size(); ++q) {
    one.x[0] = set.buf.x[q];
    one.y[0] = set.buf.y[q];
    fixed.set_scan(one);
    const HessianDerivs pf = fixed.driver().hessian_derivs_in_cells(pose, 1.0f);
    const HessianDerivs pe = exact_hessian_derivs_in_cells(level, one, pose, false);
    // A gradient component whose square moves by > 0.1 has jumped across a cell line: with 8 or
    // more fractional bits, rounding alone moves it by less than 0.01.
    if (std::abs(pf.H(0, 0) - pe.H(0, 0)) > 0.1 || std::abs(pf.H(1, 1) - pe.H(1, 1)) > 0.1)
      ++w.jumped_points;
    const double err = (pf.K - pe.K).norm();
    if (err > top) {
      top = err;
      w.top_point = static_cast<int>(q);
      const double x = one.x[0] * ic, y = one.y[0] * ic;
      const double sx = c * x - s * y + (pose.x - level.origin().x()) * ic - 0.5;
      const double sy = s * x + c * y + (pose.y - level.origin().y()) * ic - 0.5;
      w.top_line_distance = std::min(line_distance(sx), line_distance(sy));
    }
  }
  w.top_share = w.k_error > 0 ? top / w.k_error : 0.0;
  return w;
}

}  // namespace

WidthsRun run_widths(const WidthsOptions& o,
                     const std::vector<std::pair<std::string, DatapathConfig>>& candidates) {
  const sim::Scene corner = sim::corner_room();
  const GridLevel corner_level(corner.grid, 1);
  const Pose2D truth = sim::corner_truth();
  const PoseSet main = make_pose_set(corner, corner_level, truth, o.poses, o.seed, true);
  const DatapathConfig paper = pinned(paper_datapath()), wide = pinned(widest_datapath());
  WidthsRun run;

  // The floor: exact arithmetic on the map memory's cells.
  {
    std::vector<double> h, k;
    for (std::size_t p = 0; p < main.poses.size(); ++p) {
      const HessianDerivs ex =
          exact_hessian_derivs_in_cells(corner_level, main.buf, main.poses[p], true);
      h.push_back(nrmse(as_matrix(main.ref[p].H), as_matrix(ex.H)));
      k.push_back(nrmse(as_matrix(main.ref[p].K), as_matrix(ex.K)));
    }
    run.floor = summarize(h, k);
  }

  // Attribution: one signal (or group) at a time, in both directions.
  std::vector<Signal> rows = signals();
  using D = DatapathConfig;
  rows.push_back({"CORDIC (sincos, iterations, angle)",
                  {&D::sincos_bits, &D::cordic_iterations, &D::angle_frac},
                  0});
  rows.push_back({"coordinate path (CORDIC + coordinate)",
                  {&D::sincos_bits, &D::cordic_iterations, &D::angle_frac, &D::coordinate_frac},
                  0});
  rows.push_back({"interpolation (weight, value, residual)",
                  {&D::weight_frac, &D::value_frac, &D::residual_frac},
                  0});
  rows.push_back({"coordinate path + interpolation",
                  {&D::sincos_bits, &D::cordic_iterations, &D::angle_frac, &D::coordinate_frac,
                   &D::weight_frac, &D::value_frac, &D::residual_frac},
                  0});
  for (const Signal& sig : rows) {
    AttributionRow r;
    r.signal = sig.name;
    r.paper_width = width_of(paper, sig.fields.front());
    r.wide_width = width_of(wide, sig.fields.front());
    const DatapathConfig widened = with_widths(paper, wide, sig.fields);
    const DatapathConfig narrowed = with_widths(wide, paper, sig.fields);
    r.widened_iterations = capped(widened).cordic_iterations;
    r.narrowed_iterations = capped(narrowed).cordic_iterations;
    r.widened = run_on(main, capped(widened));
    r.narrowed = run_on(main, capped(narrowed));
    run.attribution.push_back(r);
  }

  // The worst poses, by K then by H.
  {
    std::vector<double> h, k;
    evaluate(main, with_datapath(o.worst_of), h, k);
    std::vector<int> order(h.size());
    for (std::size_t p = 0; p < order.size(); ++p) order[p] = static_cast<int>(p);
    std::vector<int> picked;
    for (const std::vector<double>* v : {&k, &h}) {
      std::vector<int> by = order;
      std::sort(by.begin(), by.end(), [v](int a, int b) {
        return (*v)[static_cast<std::size_t>(a)] > (*v)[static_cast<std::size_t>(b)];
      });
      int added = 0;
      for (int p : by) {
        if (added == o.worst) break;
        if (std::find(picked.begin(), picked.end(), p) != picked.end()) continue;
        picked.push_back(p);
        ++added;
      }
    }
    for (int p : picked) run.worst.push_back(take_apart(main, p, h, k, o.worst_of));
  }

  // Other seeds, and the indoor scene with a free truth pose per seed.
  std::vector<PoseSet> corner_sets, indoor_sets;
  const sim::Scene indoor = sim::indoor_scene();
  const GridLevel indoor_level(indoor.grid, 1);
  for (int s = 0; s < o.check_seeds; ++s) {
    const auto seed = static_cast<unsigned>(o.first_check_seed + s);
    corner_sets.push_back(make_pose_set(corner, corner_level, truth, o.poses, seed, true));
    if (o.indoor) {
      std::mt19937_64 rng(seed + 1000);
      const Pose2D t = sim::random_free_pose(indoor.grid, 0.3, rng);
      indoor_sets.push_back(make_pose_set(indoor, indoor_level, t, o.poses, seed, true));
    }
  }
  for (const auto* sets : {&corner_sets, &indoor_sets}) {
    if (sets->empty()) continue;
    FloorCheck f;
    f.scene = sets == &corner_sets ? "corner" : "indoor";
    f.seeds = static_cast<int>(sets->size());
    for (const PoseSet& set : *sets) {
      f.poses += static_cast<int>(set.poses.size());
      f.exact_fail += static_cast<int>(std::count(set.floor_fail.begin(), set.floor_fail.end(), 1));
      f.map_format_fail += set.map_format_fail;
      f.reference_fail += set.reference_fail;
    }
    run.floors.push_back(f);
  }
  for (const auto& [name, d] : candidates) {
    WidthsCandidate c;
    c.name = name;
    c.datapath = d;
    c.cost = datapath_cost(d);
    evaluate(main, with_datapath(d), c.h, c.k);
    c.summary = summarize(c.h, c.k);
    for (const auto* sets : {&corner_sets, &indoor_sets}) {
      if (sets->empty()) continue;
      RobustnessCheck check;
      check.scene = sets == &corner_sets ? "corner" : "indoor";
      check.seeds = static_cast<int>(sets->size());
      std::vector<double> h, k, all_h, all_k;
      for (const PoseSet& set : *sets) {
        evaluate(set, with_datapath(d), h, k);
        for (std::size_t p = 0; p < h.size(); ++p) {
          const bool fail = !(h[p] < kHBound) || !(k[p] < kKBound);
          check.floor_fail += fail && set.floor_fail[p];
        }
        all_h.insert(all_h.end(), h.begin(), h.end());
        all_k.insert(all_k.end(), k.begin(), k.end());
      }
      check.summary = summarize(all_h, all_k);
      c.checks.push_back(check);
    }
    run.candidates.push_back(c);
  }

  // Knees: each signal narrowed alone from the widest datapath, failing poses over the seeds.
  if (o.knees && !corner_sets.empty()) {
    for (const Signal& sig : signals()) {
      KneeSeries ks;
      ks.signal = sig.name;
      const auto field = sig.fields.front();
      const int limit = static_cast<int>(corner_sets.size()) * o.poses / 20;  // 5 % of the poses
      for (int width = width_of(wide, field); width >= sig.lowest; --width) {
        DatapathConfig d = wide;
        d.*field = width;
        const int fail = failing_over(corner_sets, capped(d));
        ks.widths.push_back(width);
        ks.failing.push_back(fail);
        if (fail > limit) break;
      }
      run.knees.push_back(ks);
    }
  }
  return run;
}

}  // namespace nlocsm::accel
