// nlocsm accel ...: the paper's accelerator experiments on the model, as JSON reports and PNGs.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <numbers>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "nlocsm/accel/experiments.hpp"
#include "nlocsm/accel/pipeline_timing.hpp"
#include "nlocsm/io/plot.hpp"

namespace nlocsm::app {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;
constexpr double kDeg = 180.0 / std::numbers::pi;

struct AccelOptions {
  accel::AcceleratorConfig config;
  std::string out = "accel-report";
  bool json_only = false;
  int poses = 200;
  unsigned seed = 7;
};

void write_report(const AccelOptions& o, const std::string& name, const json& j) {
  if (o.json_only) {
    std::cout << j.dump(1) << "\n";
  }
  fs::create_directories(o.out);
  std::ofstream(fs::path(o.out) / (name + ".json")) << j.dump(1) << "\n";
}

void save(const AccelOptions& o, const std::string& file, const io::RgbImage& img) {
  fs::create_directories(o.out);
  io::write_png(fs::path(o.out) / file, img);
  if (!o.json_only) std::printf("  wrote %s\n", (fs::path(o.out) / file).c_str());
}

json ledger_json(const accel::CycleLedger& l) {
  return {{"map_transfers", l.map_transfers},
          {"map_bytes", l.map_bytes},
          {"map_transfer_cycles", l.map_transfer_cycles},
          {"scan_transfers", l.scan_transfers},
          {"scan_transfer_cycles", l.scan_transfer_cycles},
          {"score_calls", l.score_calls},
          {"score_cycles", l.score_cycles},
          {"hessian_calls", l.hessian_calls},
          {"hessian_cycles", l.hessian_cycles},
          {"bus_cycles", l.bus_cycles},
          {"host_solve_cycles", l.host_solve_cycles},
          {"total_cycles", l.total()}};
}

int run_nrmse_cmd(const AccelOptions& o) {
  const sim::Scene scene = sim::corner_room();
  const accel::NrmseRun r = accel::run_nrmse(scene, sim::corner_truth(), o.poses, o.seed, o.config);
  json j = {{"experiment", "nrmse"},
            {"scene", "corner room 10 m x 16 m, 5 cm, 90-point scan"},
            {"poses", o.poses},
            {"nrmse_h", {{"max", r.h_max}, {"mean", r.h_mean}}},
            {"nrmse_k", {{"max", r.k_max}, {"mean", r.k_mean}}},
            {"paper", {{"nrmse_h_below", 0.05}, {"nrmse_k_below", 0.04}}},
            {"per_pose", {{"h", r.h}, {"k", r.k}}}};
  write_report(o, "nrmse", j);
  io::LinePlot plot;
  plot.title = "NRMSE of H and K, fixed point against float (eqs. 11-12)";
  plot.x_label = "initial pose";
  plot.y_label = "NRMSE";
  io::Series h{"H", {}, r.h, {31, 119, 180}, false}, k{"K", {}, r.k, {255, 127, 14}, false};
  for (int p = 0; p < o.poses; ++p) h.x.push_back(p), k.x.push_back(p);
  plot.series = {h, k};
  plot.hlines = {{0.05, "paper: H < 0.05"}, {0.04, "paper: K < 0.04"}};
  if (!o.json_only) {
    std::printf("nlocsm accel nrmse: %d poses around the corner truth\n", o.poses);
    std::printf("  NRMSE(H): max %.5f, mean %.5f (paper: below 0.05)\n", r.h_max, r.h_mean);
    std::printf("  NRMSE(K): max %.5f, mean %.5f (paper: below 0.04)\n", r.k_max, r.k_mean);
  }
  save(o, "nrmse.png", io::render(plot));
  return 0;
}

int run_corner_cmd(const AccelOptions& o) {
  const accel::CornerRun r = accel::run_corner(o.config);
  json j = {{"experiment", "corner"},
            {"truth", {r.truth.x, r.truth.y, r.truth.theta}},
            {"initial", {r.initial.x, r.initial.y, r.initial.theta}},
            {"paper",
             {{"float_cm_deg", {799.2798, 1402.8616, 0.0594}},
              {"fixed_cm_deg", {799.2294, 1402.9074, 0.0572}}}}};
  if (!o.json_only) std::printf("nlocsm accel corner: Figure 14 on both engines\n");
  for (std::size_t q = 0; q < r.matches.size(); ++q) {
    const auto& m = r.matches[q];
    j["matches"].push_back({{"engine", m.engine},
                            {"profile", m.profile},
                            {"pose", {m.pose.x, m.pose.y, m.pose.theta}},
                            {"status", m.status},
                            {"iterations", m.iterations}});
    if (!o.json_only) {
      std::printf("  %-7s %-5s x = %9.4f cm  y = %9.4f cm  theta = %7.4f deg  (%s)\n",
                  m.profile.c_str(), m.engine.c_str(), m.pose.x * 100, m.pose.y * 100,
                  m.pose.theta * kDeg, m.status.c_str());
    }
  }
  for (std::size_t q = 0; q + 1 < r.matches.size(); q += 2) {
    const Pose2D& a = r.matches[q].pose;
    const Pose2D& b = r.matches[q + 1].pose;
    const double dt = std::hypot(a.x - b.x, a.y - b.y),
                 dr = std::abs(normalize_angle(a.theta - b.theta));
    j["fixed_minus_float"][r.matches[q].profile] = {{"translation_cm", dt * 100},
                                                    {"rotation_deg", dr * kDeg}};
    if (!o.json_only) {
      std::printf("  %s profile: fixed - float = %.4f cm, %.5f deg (paper: 0.05 cm, 0.002 deg)\n",
                  r.matches[q].profile.c_str(), dt * 100, dr * kDeg);
    }
  }
  write_report(o, "corner", j);
  return 0;
}

int run_sweep_cmd(const AccelOptions& o) {
  const std::vector<int> fracs = {4, 5, 6, 7, 8, 9, 10, 12}, sincos = {6, 8, 10, 12, 15, 18};
  const auto pts = accel::run_sweep(fracs, sincos, o.poses);
  json j = {{"experiment", "sweep"}, {"poses", o.poses}};
  if (!o.json_only) {
    std::printf("nlocsm accel sweep (%d poses; pose error = fixed vs float corner match)\n",
                o.poses);
    std::printf("  frac  sincos  NRMSE(H) mean/max     NRMSE(K) mean/max     pose err mm   deg\n");
  }
  io::LinePlot pf, pc;
  pf.title = "What each fractional bit buys (sin/cos 15 bits)";
  pf.x_label = "fractional bits of coordinates .. H/K";
  pc.title = "What each CORDIC bit buys (8 fractional bits)";
  pc.x_label = "sin/cos bits";
  pf.y_label = pc.y_label = "mean NRMSE / pose error (mm)";
  pf.log_y = pc.log_y = true;
  io::Series fh{"NRMSE(H)", {}, {}, {31, 119, 180}}, fk{"NRMSE(K)", {}, {}, {255, 127, 14}},
      fe{"pose error (mm)", {}, {}, {44, 160, 44}};
  io::Series ch = fh, ck = fk, ce = fe;
  for (std::size_t q = 0; q < pts.size(); ++q) {
    const auto& p = pts[q];
    j["points"].push_back({{"frac_bits", p.frac_bits},
                           {"sincos_bits", p.sincos_bits},
                           {"nrmse_h", {{"mean", p.h_mean}, {"max", p.h_max}}},
                           {"nrmse_k", {{"mean", p.k_mean}, {"max", p.k_max}}},
                           {"pose_error_m", p.pose_error_m},
                           {"pose_error_rad", p.pose_error_rad},
                           {"truth_error_m", p.truth_error_m}});
    if (!o.json_only) {
      std::printf("  %4d  %6d  %.5f / %.5f     %.5f / %.5f     %8.4f  %.5f\n", p.frac_bits,
                  p.sincos_bits, p.h_mean, p.h_max, p.k_mean, p.k_max, p.pose_error_m * 1e3,
                  p.pose_error_rad * kDeg);
    }
    const bool frac_part = q < fracs.size();
    io::Series& h = frac_part ? fh : ch;
    io::Series& k = frac_part ? fk : ck;
    io::Series& e = frac_part ? fe : ce;
    const double x = frac_part ? p.frac_bits : p.sincos_bits;
    h.x.push_back(x), h.y.push_back(p.h_mean);
    k.x.push_back(x), k.y.push_back(p.k_mean);
    e.x.push_back(x), e.y.push_back(std::max(p.pose_error_m * 1e3, 1e-4));
  }
  pf.series = {fh, fk, fe};
  pc.series = {ch, ck, ce};
  write_report(o, "sweep", j);
  save(o, "sweep-frac-bits.png", io::render(pf));
  save(o, "sweep-cordic-bits.png", io::render(pc));
  return 0;
}

int run_timing_cmd(const AccelOptions& o) {
  json j = {
      {"experiment", "timing"},
      {"assumptions",
       {{"bus_access_cycles", accel::TimingConfig{}.bus_access_cycles},
        {"dma_bytes_per_cycle", accel::TimingConfig{}.dma_bytes_per_cycle},
        {"dma_setup_cycles", accel::TimingConfig{}.dma_setup_cycles},
        {"host_solve_cycles", accel::TimingConfig{}.host_solve_cycles},
        {"interrupt_cycles", accel::TimingConfig{}.interrupt_cycles}}},
      {"power_source",
       "the paper's figures (0.79 W at 100 MHz FPGA, 11.2 mW at 116 MHz ASIC), not measurements"}};
  accel::AcceleratorConfig paper = o.config;
  accel::AcceleratorConfig fast = paper;
  fast.timing.initiation_interval = 1;
  // The cases' window, then the windows that bring the paper configuration to 8.98 ms.
  const accel::FrameTiming base = accel::time_frame("cases window", paper, 0.25, 0.12);
  // Clocks per extra coarse pose, from a second frame with a wider window (the rest of the
  // frame does not change with the window).
  const accel::FrameTiming wider = accel::time_frame("wider", paper, 0.25, 0.24);
  const double per_pose = static_cast<double>(wider.ledger.total() - base.ledger.total()) /
                          static_cast<double>(wider.coarse_poses - base.coarse_poses);
  const double target_cycles = 8.98e-3 * paper.power.clock_hz;
  const double poses_needed =
      base.coarse_poses + (target_cycles - static_cast<double>(base.ledger.total())) / per_pose;
  std::vector<accel::FrameTiming> runs = {base};
  // Windows at 20 cm and 1 deg steps with about poses_needed candidates.
  for (int n : {2, 3, 4}) {
    const int side = 2 * n + 1;
    const int na = static_cast<int>(std::lround((poses_needed / (side * side) - 1) / 2));
    if (na < 1) continue;
    runs.push_back(accel::time_frame("8.98 ms window", paper, 0.2 * n, na * 0.0175));
  }
  runs.push_back(accel::time_frame("cases window, 1 point / clock", fast, 0.25, 0.12));
  accel::AcceleratorConfig asic = paper;
  asic.power = accel::asic_power();
  runs.push_back(accel::time_frame("cases window, 65 nm ASIC at 116 MHz", asic, 0.25, 0.12));
  if (!o.json_only) {
    std::printf(
        "nlocsm accel timing: one frame, paper profile (n = 90, SR = 4, lambda = 50), "
        "corner scene\n");
    std::printf(
        "  per coarse pose %.0f clocks (incl. register traffic); %.0f poses land at 8.98 ms\n",
        per_pose, poses_needed);
  }
  for (const auto& t : runs) {
    json r = {{"name", t.name},
              {"linear_window_m", t.linear_window_m},
              {"angular_window_rad", t.angular_window_rad},
              {"coarse_poses", t.coarse_poses},
              {"iterations", t.iterations},
              {"clock_hz", t.clock_hz},
              {"frame_ms", t.frame_ms},
              {"energy_mj", t.energy_mj},
              {"fps", t.fps},
              {"cycles", ledger_json(t.ledger)}};
    j["frames"].push_back(r);
    if (!o.json_only) {
      const auto& l = t.ledger;
      std::printf(
          "  %-38s +-%.2f m +-%.3f rad: %5d poses, %7llu clocks = %6.3f ms, %6.1f fps, %.3f mJ\n",
          t.name.c_str(), t.linear_window_m, t.angular_window_rad, t.coarse_poses,
          static_cast<unsigned long long>(l.total()), t.frame_ms, t.fps, t.energy_mj);
      std::printf(
          "      map %llu (%llu B), scan %llu, coarse %llu, fine %llu (%llu calls), bus %llu, host "
          "%llu\n",
          static_cast<unsigned long long>(l.map_transfer_cycles),
          static_cast<unsigned long long>(l.map_bytes),
          static_cast<unsigned long long>(l.scan_transfer_cycles),
          static_cast<unsigned long long>(l.score_cycles),
          static_cast<unsigned long long>(l.hessian_cycles),
          static_cast<unsigned long long>(l.hessian_calls),
          static_cast<unsigned long long>(l.bus_cycles),
          static_cast<unsigned long long>(l.host_solve_cycles));
    }
  }
  // Figure 11 from the simulation: the first six points in fine mode.
  const accel::PipelineRun run =
      accel::simulate_pipeline(paper.timing, accel::EngineMode::kHessian, 6);
  io::GanttChart g;
  g.title =
      "Pipeline schedule, fine mode, first 6 points (simulated; 6 clocks per point, 30 latency)";
  g.x_label = "clock";
  g.rows = {"1 derivative & coordinate", "2 grid map read", "3 gradient", "4 matrix multiplier",
            "5 matrix MAC"};
  const io::Rgb colors[6] = {{31, 119, 180}, {255, 127, 14},  {44, 160, 44},
                             {214, 39, 40},  {148, 103, 189}, {140, 86, 75}};
  for (const auto& a : run.activity) {
    g.boxes.push_back({a.stage, static_cast<double>(a.start), static_cast<double>(a.end),
                       "p" + std::to_string(a.point + 1), colors[a.point % 6]});
    j["schedule"].push_back(
        {{"point", a.point}, {"stage", a.stage + 1}, {"start", a.start}, {"end", a.end}});
  }
  j["per_coarse_pose_cycles"] = per_pose;
  j["coarse_poses_for_8_98_ms"] = poses_needed;
  j["pipeline"] = {
      {"interval", run.interval},
      {"latency", run.first_latency},
      {"cycles_90_points", accel::pipeline_cycles(paper.timing, accel::EngineMode::kHessian, 90)},
      {"cycles_90_points_one_per_clock",
       accel::pipeline_cycles(fast.timing, accel::EngineMode::kHessian, 90)}};
  write_report(o, "timing", j);
  save(o, "pipeline-schedule.png", io::render(g));
  return 0;
}

}  // namespace

void add_accelerator_options(CLI::App& cmd, accel::AcceleratorConfig& c) {
  // CLI11 runs option callbacks in the order they are defined: --frac-bits sets every signal,
  // then a per-signal option overrides its own.
  cmd.add_option_function<int>(
         "--frac-bits", [&c](int f) { c.datapath.set_frac_bits(f); },
         "Accelerator: fractional bits of every signal, coordinates .. H/K (paper 8)")
      ->check(CLI::Range(2, 14));
  const std::pair<const char*, int accel::DatapathConfig::*> signals[] = {
      {"--coordinate-frac", &accel::DatapathConfig::coordinate_frac},
      {"--weight-frac", &accel::DatapathConfig::weight_frac},
      {"--value-frac", &accel::DatapathConfig::value_frac},
      {"--gradient-frac", &accel::DatapathConfig::gradient_frac},
      {"--residual-frac", &accel::DatapathConfig::residual_frac},
      {"--jacobian-frac", &accel::DatapathConfig::jacobian_frac},
      {"--accumulator-frac", &accel::DatapathConfig::accumulator_frac}};
  for (const auto& [flag, field] : signals) {
    cmd.add_option(flag, c.datapath.*field,
                   std::string("Accelerator: fractional bits of one signal (default 8); see "
                               "docs/accelerator.md"))
        ->check(CLI::Range(2, 14));
  }
  cmd.add_option("--sincos-bits", c.datapath.sincos_bits, "Accelerator: sin/cos bits (paper 15)")
      ->check(CLI::Range(4, 24));
  cmd.add_option("--cordic-iterations", c.datapath.cordic_iterations,
                 "Accelerator: CORDIC micro-rotations")
      ->check(CLI::Range(1, 30));
  cmd.add_option("--initiation-interval", c.timing.initiation_interval,
                 "Accelerator: clocks per point, 0 = longest stage (paper: 6), 1 = fully pipelined")
      ->check(CLI::Range(0, 64));
  cmd.add_option_function<double>(
         "--clock-mhz", [&c](double mhz) { c.power.clock_hz = mhz * 1e6; },
         "Accelerator clock for frame times (paper: 100)")
      ->check(CLI::Range(1.0, 10000.0));
  cmd.add_option("--power-w", c.power.power_w, "Power for energy per frame (paper: 0.79 W)")
      ->check(CLI::Range(0.0, 1000.0));
}

void add_accel_command(CLI::App& app, int& exit_code) {
  CLI::App* accel =
      app.add_subcommand("accel",
                         "Experiments on the fixed-point, cycle-accurate accelerator model (paper "
                         "Sections 3-4); each writes a JSON report and PNG plots into --out");
  accel->require_subcommand(1);
  auto add = [&](const char* name, const char* help, int (*fn)(const AccelOptions&)) {
    auto opts = std::make_shared<AccelOptions>();
    CLI::App* cmd = accel->add_subcommand(name, help);
    cmd->add_option("--out,-o", opts->out, "Folder for the JSON report and PNGs");
    cmd->add_flag("--json", opts->json_only, "Print the JSON report instead of the summary");
    cmd->add_option("--poses", opts->poses, "Initial poses (nrmse, sweep)")
        ->check(CLI::Range(1, 100000));
    cmd->add_option("--seed", opts->seed, "Seed of the scan noise and the poses");
    if (std::string(name) != "sweep") add_accelerator_options(*cmd, opts->config);
    cmd->callback([opts, fn, &exit_code] { exit_code = fn(*opts); });
  };
  add("nrmse", "NRMSE of H and K, fixed against float, over initial poses (eqs. 11-12, Fig. 13)",
      &run_nrmse_cmd);
  add("corner", "The corner match of Figure 14 on both engines and both profiles", &run_corner_cmd);
  add("sweep", "Fractional bits and CORDIC bits against NRMSE and pose error", &run_sweep_cmd);
  add("timing", "Cycle breakdown per frame, frame time, energy, the 8.98 ms window, Figure 11",
      &run_timing_cmd);
}

}  // namespace nlocsm::app
