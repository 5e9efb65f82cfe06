#include "nlocsm/accel/experiments.hpp"

#include <algorithm>
#include <cmath>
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
  const PointBuffer buf = corner_scan_buffer(scene, truth, seed);
  FixedPointEngine fixed(config);
  fixed.set_scan(buf);
  fixed.set_map(level);
  std::mt19937_64 rng(seed + 1);
  std::uniform_real_distribution<double> dxy(-0.1, 0.1), dth(-0.035, 0.035);
  const double cell = level.cell_size();
  const Eigen::Vector3d to_cells(cell, cell, 1.0);  // J_cell = diag(cell, cell, 1) J_world
  NrmseRun run;
  for (int p = 0; p < poses; ++p) {
    const Pose2D pose{truth.x + dxy(rng), truth.y + dxy(rng), truth.theta + dth(rng)};
    HessianDerivs ref = compute_hessian_derivs(level, buf, pose);
    ref.H = to_cells.asDiagonal() * ref.H * to_cells.asDiagonal();
    ref.K = to_cells.asDiagonal() * ref.K;
    const HessianDerivs fx = fixed.driver().hessian_derivs_in_cells(pose, 1.0f);
    run.h.push_back(nrmse(as_matrix(ref.H), as_matrix(fx.H)));
    run.k.push_back(nrmse(as_matrix(ref.K), as_matrix(fx.K)));
  }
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
                       double linear_window_m, double angular_window_rad, double angular_step_rad) {
  const sim::Scene scene = sim::corner_room();
  std::mt19937_64 rng(1);
  const PointScan scan = scene.world.simulate_scan(sim::corner_truth(), sim::LaserModel{}, &rng);
  MatchConfig mc = paper_profile();
  mc.window = {linear_window_m, angular_window_rad, angular_step_rad};
  auto engine = std::make_unique<FixedPointEngine>(config);
  FixedPointEngine* fx = engine.get();
  ScanMatcher matcher(scene.grid, mc, std::move(engine));
  const MatchResult r = matcher.match(scan, sim::corner_initial());
  FrameTiming t;
  t.name = name;
  t.linear_window_m = linear_window_m;
  t.angular_window_rad = angular_window_rad;
  t.ledger = fx->driver().ledger();
  t.coarse_poses = static_cast<int>(t.ledger.score_calls);
  t.iterations = r.iterations;
  t.clock_hz = config.power.clock_hz;
  const double seconds = static_cast<double>(t.ledger.total()) / t.clock_hz;
  t.frame_ms = seconds * 1e3;
  t.energy_mj = seconds * config.power.power_w * 1e3;
  t.fps = 1.0 / seconds;
  return t;
}

}  // namespace nlocsm::accel
