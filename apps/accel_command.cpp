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
constexpr double kPaperFps = 111.29;  // the paper's Table 5: 8.98 ms per frame at 100 MHz

struct AccelOptions {
  accel::AcceleratorConfig config;
  std::string out = "accel-report";
  bool json_only = false;
  int poses = 200;
  unsigned seed = 7;
  accel::WidthsOptions widths;   // nlocsm accel widths only
  std::string engine = "fixed";  // nlocsm accel timing only
};

// The engine a timed frame runs on: the C++ model, or the RTL simulation behind the same driver.
accel::EngineFactory engine_factory(const std::string& engine) {
  if (engine == "fixed") return {};
  return [engine](const accel::AcceleratorConfig& c) { return make_accelerator_engine(engine, c); };
}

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
          {"score_poses", l.score_poses},
          {"score_cycles", l.score_cycles},
          {"hessian_calls", l.hessian_calls},
          {"hessian_cycles", l.hessian_cycles},
          {"match_calls", l.match_calls},
          {"match_cycles", l.match_cycles},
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
      {"engine", o.engine},
      {"measured_on_rtl",
       {{"bus_access_cycles", accel::TimingConfig{}.bus_access_cycles},
        {"stream_bytes_per_clock", accel::kStreamBeatBytes}}},
      {"assumptions",
       {{"dma_setup_cycles", accel::TimingConfig{}.dma_setup_cycles},
        {"host_solve_cycles", accel::TimingConfig{}.host_solve_cycles},
        {"interrupt_cycles", accel::TimingConfig{}.interrupt_cycles}}},
      {"power_source",
       "the paper's figures (0.79 W at 100 MHz FPGA, 11.2 mW at 116 MHz ASIC), not measurements"}};
  const accel::EngineFactory make = engine_factory(o.engine);
  // paper: the options' interval (6 clocks per point by default); pipelined: one point per clock;
  // both as the options set them (search mode unless --host-search). paper_host: the paper
  // configuration driven as the paper describes its host, one score call per candidate pose.
  // The legacy configurations without the match unit; with --match-unit its runs follow.
  accel::AcceleratorConfig paper = o.config;
  paper.match_unit.enabled = false;
  accel::AcceleratorConfig pipelined = paper;
  pipelined.timing.initiation_interval = 1;
  accel::AcceleratorConfig paper_host = paper;
  paper_host.driver.hardware_search = false;
  accel::AcceleratorConfig asic = paper;
  asic.power = accel::asic_power();
  auto label = [](const char* window, const accel::AcceleratorConfig& c) {
    std::string s = window;
    const int interval = accel::effective_interval(c.timing);
    s += interval == 1 ? ", 1 point / clock" : ", " + std::to_string(interval) + " clocks / point";
    s += c.driver.hardware_search ? ", search mode" : ", host loop";
    if (c.power.clock_hz != 100e6) s += ", 65 nm at 116 MHz";
    return s;
  };
  // The window behind the paper's 8.98 ms: clocks per extra coarse pose of the host loop, from a
  // second frame with a wider window (the rest of the frame does not change with the window).
  const accel::FrameTiming base =
      accel::time_frame(label("cases window", paper_host), paper_host, 0.25, 0.12, 0.0175, make);
  const accel::FrameTiming wider = accel::time_frame("wider", paper_host, 0.25, 0.24, 0.0175, make);
  const double per_pose = static_cast<double>(wider.ledger.total() - base.ledger.total()) /
                          static_cast<double>(wider.coarse_poses - base.coarse_poses);
  const double target_cycles = 8.98e-3 * paper.power.clock_hz;
  const double poses_needed =
      base.coarse_poses + (target_cycles - static_cast<double>(base.ledger.total())) / per_pose;
  std::vector<accel::FrameTiming> runs;
  for (const auto* c : {&paper, &pipelined, &asic}) {
    runs.push_back(accel::time_frame(label("cases window", *c), *c, 0.25, 0.12, 0.0175, make));
  }
  runs.push_back(base);
  // Windows at 20 cm and 1 deg steps with about poses_needed candidates; on the first, every
  // configuration.
  bool first = true;
  double paper_frame_fps = 0.0, pipelined_frame_fps = 0.0;
  for (int n : {2, 3, 4}) {
    const int side = 2 * n + 1;
    const int na = static_cast<int>(std::lround((poses_needed / (side * side) - 1) / 2));
    if (na < 1) continue;
    runs.push_back(accel::time_frame(label("8.98 ms window", paper_host), paper_host, 0.2 * n,
                                     na * 0.0175, 0.0175, make));
    if (!first) continue;
    first = false;
    paper_frame_fps = runs.back().fps;
    for (const auto* c : {&paper, &pipelined}) {
      runs.push_back(
          accel::time_frame(label("8.98 ms window", *c), *c, 0.2 * n, na * 0.0175, 0.0175, make));
    }
    pipelined_frame_fps = runs.back().fps;
  }
  if (o.config.match_unit.enabled) {
    // The whole match in one call, on both windows (the 8.98 ms one: n = 2, +-32 angle steps).
    runs.push_back(accel::time_frame("cases window, match unit", o.config, 0.25, 0.12, 0.0175, make));
    runs.push_back(
        accel::time_frame("8.98 ms window, match unit", o.config, 0.40, 32 * 0.0175, 0.0175, make));
  }
  j["paper_frame"] = {{"paper_fps", kPaperFps},
                      {"host_loop_fps", paper_frame_fps},
                      {"one_point_per_clock_fps", pipelined_frame_fps},
                      {"one_point_per_clock_over_paper", pipelined_frame_fps / kPaperFps}};
  if (!o.json_only) {
    std::printf(
        "nlocsm accel timing: one frame, paper profile (n = 90, SR = 4, lambda = 50), "
        "corner scene, %s engine\n",
        o.engine.c_str());
    std::printf(
        "  host loop: %.0f clocks per coarse pose (incl. register traffic); %.0f poses land at "
        "8.98 ms\n",
        per_pose, poses_needed);
    std::printf(
        "  on that frame, one point per clock with the %s: %.1f fps = %.2f x the "
        "paper's %.2f fps\n",
        pipelined.driver.hardware_search ? "search mode" : "host loop", pipelined_frame_fps,
        pipelined_frame_fps / kPaperFps, kPaperFps);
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
          "  %-56s +-%.2f m +-%.3f rad: %5d poses, %7llu clocks = %6.3f ms, %6.1f fps, %.3f mJ\n",
          t.name.c_str(), t.linear_window_m, t.angular_window_rad, t.coarse_poses,
          static_cast<unsigned long long>(l.total()), t.frame_ms, t.fps, t.energy_mj);
      std::printf(
          "      map %llu (%llu B), scan %llu, coarse %llu, fine %llu (%llu calls), whole "
          "match %llu (%llu calls), bus %llu, host %llu\n",
          static_cast<unsigned long long>(l.map_transfer_cycles),
          static_cast<unsigned long long>(l.map_bytes),
          static_cast<unsigned long long>(l.scan_transfer_cycles),
          static_cast<unsigned long long>(l.score_cycles),
          static_cast<unsigned long long>(l.hessian_cycles),
          static_cast<unsigned long long>(l.hessian_calls),
          static_cast<unsigned long long>(l.match_cycles),
          static_cast<unsigned long long>(l.match_calls),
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
       accel::pipeline_cycles(pipelined.timing, accel::EngineMode::kHessian, 90)}};
  write_report(o, "timing", j);
  save(o, "pipeline-schedule.png", io::render(g));
  return 0;
}

json datapath_json(const accel::DatapathConfig& d) {
  return {{"sincos_bits", d.sincos_bits},     {"cordic_iterations", d.cordic_iterations},
          {"angle_frac", d.angle_bits()},     {"coordinate_frac", d.coordinate_frac},
          {"weight_frac", d.weight_frac},     {"value_frac", d.value_frac},
          {"gradient_frac", d.gradient_frac}, {"residual_frac", d.residual_frac},
          {"jacobian_frac", d.jacobian_frac}, {"accumulator_frac", d.accumulator_frac}};
}

bool same_widths(const accel::DatapathConfig& a, const accel::DatapathConfig& b) {
  return datapath_json(a) == datapath_json(b) && a.coordinate_int == b.coordinate_int &&
         a.value_int == b.value_int && a.jacobian_int == b.jacobian_int &&
         a.accumulator_int == b.accumulator_int;
}

json summary_json(const accel::NrmseSummary& s) {
  return {{"poses", s.poses},      {"failing", s.fail}, {"h_failing", s.h_fail},
          {"k_failing", s.k_fail}, {"h_max", s.h_max},  {"k_max", s.k_max}};
}

std::string widths_line(const accel::DatapathConfig& d) {
  char buf[160];
  std::snprintf(buf, sizeof buf,
                "sin/cos %d, CORDIC %d, angle %d | coord %d weight %d value %d grad %d f %d J %d "
                "acc %d",
                d.sincos_bits, d.cordic_iterations, d.angle_bits(), d.coordinate_frac,
                d.weight_frac, d.value_frac, d.gradient_frac, d.residual_frac, d.jacobian_frac,
                d.accumulator_frac);
  return buf;
}

int run_widths_cmd(const AccelOptions& o) {
  accel::WidthsOptions wo = o.widths;
  wo.poses = o.poses;
  wo.seed = o.seed;
  wo.worst_of = o.config.datapath;
  std::vector<std::pair<std::string, accel::DatapathConfig>> cands = {
      {"paper", accel::paper_datapath()},
      {"precise", accel::precise_datapath()},
      {"widest", accel::widest_datapath()},
      {"lean", accel::lean_datapath()}};
  bool given_is_known = false;
  for (const auto& c : cands)
    given_is_known = given_is_known || same_widths(c.second, o.config.datapath);
  if (!given_is_known) cands.emplace_back("options", o.config.datapath);
  const accel::WidthsRun r = accel::run_widths(wo, cands);

  json j = {{"experiment", "widths"},
            {"scene", "corner room 10 m x 16 m, 5 cm, 90-point scan"},
            {"poses", o.poses},
            {"seed", o.seed},
            {"check_seeds", {{"first", wo.first_check_seed}, {"count", wo.check_seeds}}},
            {"bounds", {{"nrmse_h_below", 0.05}, {"nrmse_k_below", 0.04}}},
            {"cost_proxy",
             "multiplier_area: sum over multipliers of operand bits x operand bits; register_bits: "
             "each named signal once; rom_bits: CORDIC arctangent table"},
            {"floor_exact_arithmetic", summary_json(r.floor)},
            {"worst_poses_of", datapath_json(wo.worst_of)}};
  for (const auto& a : r.attribution) {
    j["attribution"].push_back(
        {{"signal", a.signal},
         {"paper_width", a.paper_width},
         {"wide_width", a.wide_width},
         {"paper_with_this_wide", summary_json(a.widened)},
         {"wide_with_this_at_paper", summary_json(a.narrowed)},
         {"cordic_iterations_used", {a.widened_iterations, a.narrowed_iterations}}});
  }
  for (const auto& w : r.worst) {
    j["worst_poses"].push_back({{"pose", w.index},
                                {"offset", {w.offset.x, w.offset.y, w.offset.theta}},
                                {"nrmse_h", w.h},
                                {"nrmse_k", w.k},
                                {"k_range", w.k_range},
                                {"k_float_norm", w.k_norm},
                                {"k_error_norm", w.k_error},
                                {"floor_nrmse_h", w.floor_h},
                                {"floor_nrmse_k", w.floor_k},
                                {"jumped_points", w.jumped_points},
                                {"top_point", w.top_point},
                                {"top_point_share_of_k_error", w.top_share},
                                {"top_point_line_distance_cells", w.top_line_distance}});
  }
  for (const auto& f : r.floors) {
    j["floor_checks"].push_back({{"scene", f.scene},
                                 {"seeds", f.seeds},
                                 {"poses", f.poses},
                                 {"failing_with_exact_arithmetic", f.exact_fail},
                                 {"map_format_alone", f.map_format_fail},
                                 {"float_reference_rounding", f.reference_fail}});
  }
  for (const auto& c : r.candidates) {
    json cj = {{"name", c.name},
               {"datapath", datapath_json(c.datapath)},
               {"cost",
                {{"multiplier_area", c.cost.multiplier_area},
                 {"register_bits", c.cost.register_bits},
                 {"rom_bits", c.cost.rom_bits},
                 {"total", c.cost.total()},
                 {"cordic_latency_cycles", c.cost.cordic_latency}}},
               {"nrmse", summary_json(c.summary)},
               {"meets_bounds_on_every_pose", c.summary.fail == 0},
               {"per_pose", {{"h", c.h}, {"k", c.k}}}};
    for (const auto& ch : c.checks) {
      cj["checks"].push_back({{"scene", ch.scene},
                              {"seeds", ch.seeds},
                              {"nrmse", summary_json(ch.summary)},
                              {"failing_also_with_exact_arithmetic", ch.floor_fail}});
    }
    j["candidates"].push_back(cj);
  }
  for (const auto& k : r.knees) {
    j["knees"].push_back({{"signal", k.signal}, {"widths", k.widths}, {"failing", k.failing}});
  }
  write_report(o, "widths", j);

  if (!o.json_only) {
    std::printf(
        "nlocsm accel widths: %d poses around the corner truth (seed %u); bounds H < 0.05, "
        "K < 0.04\n",
        o.poses, o.seed);
    std::printf("  attribution: failing poses, NRMSE(H) max / NRMSE(K) max\n");
    std::printf("  %-40s paper wide | paper, this one wide     | widest, this one at paper\n",
                "signal");
    const int paper_it = accel::paper_datapath().cordic_iterations;
    const int wide_it = accel::widest_datapath().cordic_iterations;
    bool any_capped = false;
    for (const auto& a : r.attribution) {
      // * : the CORDIC ran fewer iterations than the column's, the most the angle bits allow.
      const bool wc = a.widened_iterations != paper_it && a.widened_iterations != wide_it;
      const bool nc = a.narrowed_iterations != paper_it && a.narrowed_iterations != wide_it;
      any_capped = any_capped || wc || nc;
      std::printf("  %-40s %5d %4d | %3d  %8.4f / %8.4f%s| %3d  %8.4f / %8.4f%s\n",
                  a.signal.c_str(), a.paper_width, a.wide_width, a.widened.fail, a.widened.h_max,
                  a.widened.k_max, wc ? "*" : " ", a.narrowed.fail, a.narrowed.h_max,
                  a.narrowed.k_max, nc ? "*" : "");
    }
    if (any_capped) {
      std::printf(
          "  * CORDIC iterations capped at the angle bits + 1 (the model's limit): see the "
          "JSON's cordic_iterations_used\n");
    }
    std::printf(
        "  floor, exact arithmetic on the map memory's cells (c/256) against the float engine "
        "(c/255): %d failing, H max %.4f, K max %.4f\n",
        r.floor.fail, r.floor.h_max, r.floor.k_max);
    std::printf(
        "  worst poses of %s (offset from the truth; floor K = exact arithmetic; jumped = points "
        "across a cell line)\n",
        widths_line(wo.worst_of).c_str());
    std::printf(
        "   pose   dx cm   dy cm  dth deg  NRMSE H  NRMSE K  K range  |K|float  |dK|  floor K  "
        "jumped  top point share  line dist\n");
    for (const auto& w : r.worst) {
      std::printf(
          "   %4d %7.2f %7.2f %8.3f %8.4f %8.4f %8.2f %9.2f %6.2f %8.4f %7d %9d %5.2f %10.1e\n",
          w.index, w.offset.x * 100, w.offset.y * 100, w.offset.theta * kDeg, w.h, w.k, w.k_range,
          w.k_norm, w.k_error, w.floor_k, w.jumped_points, w.top_point, w.top_share,
          w.top_line_distance);
    }
    for (const auto& f : r.floors) {
      std::printf(
          "  floor, %s, seeds %d-%d: %d of %d poses fail with exact arithmetic on c/256 cells; the "
          "map format alone (exact c/256 vs exact c/255) %d, the float engine's rounding (float vs "
          "exact c/255) %d\n",
          f.scene.c_str(), wo.first_check_seed, wo.first_check_seed + f.seeds - 1, f.exact_fail,
          f.poses, f.map_format_fail, f.reference_fail);
    }
    std::printf("  candidates (cost = multiplier area + register bits + ROM bits)\n");
    for (const auto& c : r.candidates) {
      std::printf("  %-8s %s\n", c.name.c_str(), widths_line(c.datapath).c_str());
      std::printf(
          "           cost %d = %d + %d + %d; these %d poses: %d failing, H max %.4f, K max "
          "%.4f%s\n",
          c.cost.total(), c.cost.multiplier_area, c.cost.register_bits, c.cost.rom_bits,
          c.summary.poses, c.summary.fail, c.summary.h_max, c.summary.k_max,
          c.summary.fail == 0 ? " (every pose meets the bounds)" : "");
      for (const auto& ch : c.checks) {
        std::printf(
            "           %s, seeds %d-%d: %d of %d poses failing (%.2f %%), %d of them also with "
            "exact arithmetic\n",
            ch.scene.c_str(), wo.first_check_seed, wo.first_check_seed + ch.seeds - 1,
            ch.summary.fail, ch.summary.poses,
            100.0 * ch.summary.fail / std::max(1, ch.summary.poses), ch.floor_fail);
      }
    }
    for (const auto& k : r.knees) {
      std::printf("  knee %-18s", k.signal.c_str());
      for (std::size_t q = 0; q < k.widths.size(); ++q)
        std::printf(" %d:%d", k.widths[q], k.failing[q]);
      std::printf("\n");
    }
  }

  io::LinePlot plot;
  plot.title = "NRMSE(K) per pose, fixed point against float (eq. 12)";
  plot.x_label = "pose";
  plot.y_label = "NRMSE(K)";
  plot.log_y = true;
  const io::Rgb colors[5] = {
      {255, 127, 14}, {31, 119, 180}, {44, 160, 44}, {148, 103, 189}, {214, 39, 40}};
  for (std::size_t q = 0; q < r.candidates.size(); ++q) {
    const auto& c = r.candidates[q];
    if (c.name == "lean") continue;  // keeps the plot readable; its numbers are in the JSON
    io::Series s{c.name, {}, {}, colors[q % 5], false};
    for (std::size_t p = 0; p < c.k.size(); ++p) {
      s.x.push_back(static_cast<double>(p));
      s.y.push_back(std::max(c.k[p], 1e-5));
    }
    plot.series.push_back(s);
  }
  plot.hlines = {{0.04, "paper: K < 0.04"}};
  save(o, "widths-poses.png", io::render(plot));
  if (!r.knees.empty()) {
    io::LinePlot kp;
    kp.title = "Failing poses as one width narrows from the widest datapath";
    kp.x_label = "bits (sin/cos: total; CORDIC: iterations; others: fractional)";
    kp.y_label = "failing poses over the check seeds";
    kp.log_y = true;
    const io::Rgb palette[10] = {{31, 119, 180},  {255, 127, 14}, {44, 160, 44},   {214, 39, 40},
                                 {148, 103, 189}, {140, 86, 75},  {227, 119, 194}, {127, 127, 127},
                                 {188, 189, 34},  {23, 190, 207}};
    for (std::size_t q = 0; q < r.knees.size(); ++q) {
      const auto& k = r.knees[q];
      io::Series s{k.signal, {}, {}, palette[q % 10]};
      for (std::size_t w = 0; w < k.widths.size(); ++w) {
        s.x.push_back(k.widths[w]);
        s.y.push_back(std::max(k.failing[w], 1));
      }
      kp.series.push_back(s);
    }
    save(o, "widths-knees.png", io::render(kp));
  }
  return 0;
}

}  // namespace

void add_accelerator_options(CLI::App& cmd, accel::AcceleratorConfig& c) {
  // CLI11 runs option callbacks in the order they are defined: --datapath picks the base,
  // --frac-bits sets every signal, then a per-signal option overrides its own.
  cmd.add_option_function<std::string>(
         "--datapath",
         [&c](const std::string& name) {
           c.datapath = name == "precise" ? accel::precise_datapath() : accel::paper_datapath();
         },
         "Accelerator widths to start from: paper (default) or precise (docs/precision.md); the "
         "options below change them")
      ->check(CLI::IsMember({"paper", "precise"}));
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
  // Integer bits: operands stay within 31 bits (a multiplier's product within 62).
  cmd.add_option("--coordinate-int", c.datapath.coordinate_int,
                 "Accelerator: integer bits of coordinates (15: maps up to 32768 cells)")
      ->check(CLI::Range(5, 16));
  cmd.add_option("--value-int", c.datapath.value_int,
                 "Accelerator: integer bits of weights, values, gradient, f (2)")
      ->check(CLI::Range(1, 4));
  cmd.add_option("--jacobian-int", c.datapath.jacobian_int, "Accelerator: integer bits of J (16)")
      ->check(CLI::Range(2, 16));
  cmd.add_option("--accumulator-int", c.datapath.accumulator_int,
                 "Accelerator: integer bits of H, K, sum f^2 (41)")
      ->check(CLI::Range(8, 49));
  cmd.add_option("--map-bytes", c.memory.map_bytes,
                 "Accelerator: map memory in bytes (262144; larger maps are windowed)")
      ->check(CLI::Range(16, 1 << 28));
  cmd.add_option("--host-solve-cycles", c.timing.host_solve_cycles,
                 "Accelerator: assumed host clocks per Gauss-Newton iteration (400)")
      ->check(CLI::Range(0, 1000000));
  cmd.add_option("--sincos-bits", c.datapath.sincos_bits, "Accelerator: sin/cos bits (paper 15)")
      ->check(CLI::Range(4, 24));
  cmd.add_option("--cordic-iterations", c.datapath.cordic_iterations,
                 "Accelerator: CORDIC micro-rotations, at most the angle bits + 1")
      ->check(CLI::Range(1, 30));
  // 29 keeps the angle register (3 integer bits) within the 32-bit POSE_THETA register.
  cmd.add_option("--angle-frac", c.datapath.angle_frac,
                 "Accelerator: fractional bits of the pose angle register (0: sin/cos bits + 2)")
      ->check(CLI::Range(0, 29));
  cmd.add_option("--initiation-interval", c.timing.initiation_interval,
                 "Accelerator: clocks per point, 0 = longest stage (paper: 6), 1 = fully pipelined")
      ->check(CLI::Range(0, 64));
  cmd.add_flag("--registered-products", c.timing.registered_products,
               "Accelerator: every multiplier's product registered before its rounding (the "
               "RTL's REGISTERED_PRODUCTS; with --initiation-interval 1 the stages take "
               "4 + 6 + 7 + 3 + 6 clocks, at 0 or >= 6 they are unchanged)");
  // The match unit's lanes are the pipelined datapath with registered products: the flag sets
  // both, as the configuration "wide" does (rtl/configurations.txt).
  cmd.add_flag_callback(
      "--match-unit",
      [&c] {
        c.match_unit.enabled = true;
        c.timing.registered_products = true;
        // Only the default interval becomes 1: an explicit other one is refused by validate().
        if (c.timing.initiation_interval == 0) c.timing.initiation_interval = 1;
      },
      "Accelerator: the whole-match unit (configuration wide): search and Gauss-Newton with its "
      "solve in one call; implies --initiation-interval 1 --registered-products");
  cmd.add_option("--search-lanes", c.match_unit.search_lanes,
                 "Match unit: points scored at once in the search (8)")
      ->check(CLI::Range(1, 64));
  cmd.add_option("--search-banks", c.match_unit.search_banks,
                 "Match unit: banks of the pooled map, a row of that many candidates per read "
                 "(8: windows up to +-3 pooled cells)")
      ->check(CLI::IsMember({1, 2, 4, 8, 16, 32, 64}));
  cmd.add_option("--fine-lanes", c.match_unit.fine_lanes,
                 "Match unit: points per clock in Gauss-Newton (2)")
      ->check(CLI::Range(1, 16));
  cmd.add_option("--pooled-bytes", c.match_unit.pooled_bytes,
                 "Match unit: the pooled map memory in bytes (65536)")
      ->check(CLI::Range(16, 1 << 24));
  cmd.add_option("--solve-entry-bits", c.match_unit.solve_entry_bits,
                 "Match unit: bits of the normalised H entries in the solve (18)")
      ->check(CLI::Range(4, 21));
  cmd.add_option("--solve-rhs-bits", c.match_unit.solve_rhs_bits,
                 "Match unit: bits of the normalised K entries in the solve (25)")
      ->check(CLI::Range(4, 55));
  cmd.add_flag_callback(
      "--host-search", [&c] { c.driver.hardware_search = false; },
      "Accelerator driver: the coarse search as one score call per pose (the paper's host loop) "
      "instead of the search mode");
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
    cmd->add_option("--poses", opts->poses, "Initial poses (nrmse, sweep, widths)")
        ->check(CLI::Range(1, 100000));
    cmd->add_option("--seed", opts->seed, "Seed of the scan noise and the poses");
    if (std::string(name) != "sweep") add_accelerator_options(*cmd, opts->config);
    if (std::string(name) == "timing") {
      cmd->add_option("--engine", opts->engine,
                      "fixed (the C++ model) or rtl (the Verilator simulation: the calls' and the "
                      "streams' clocks are the RTL's own)")
          ->check(CLI::IsMember({"fixed", "rtl"}));
    }
    if (std::string(name) == "widths") {
      accel::WidthsOptions& w = opts->widths;
      cmd->add_option("--check-seeds", w.check_seeds,
                      "Other seeds on which the candidates are checked (0: none)")
          ->check(CLI::Range(0, 10000));
      cmd->add_option("--first-check-seed", w.first_check_seed, "First of those seeds")
          ->check(CLI::Range(0, 1000000));
      cmd->add_flag("!--no-indoor", w.indoor, "Skip the check on the indoor scene");
      cmd->add_flag("--knees", w.knees,
                    "Also narrow each width alone from the widest datapath over the check seeds");
      cmd->add_option("--worst", w.worst,
                      "Worst poses (by K, then by H) to take apart, of the widths the options "
                      "above set (default the paper's)")
          ->check(CLI::Range(0, 100));
    }
    cmd->callback([opts, fn, &exit_code] { exit_code = fn(*opts); });
  };
  add("nrmse", "NRMSE of H and K, fixed against float, over initial poses (eqs. 11-12, Fig. 13)",
      &run_nrmse_cmd);
  add("corner", "The corner match of Figure 14 on both engines and both profiles", &run_corner_cmd);
  add("sweep", "Fractional bits and CORDIC bits against NRMSE and pose error", &run_sweep_cmd);
  add("timing", "Cycle breakdown per frame, frame time, energy, the 8.98 ms window, Figure 11",
      &run_timing_cmd);
  add("widths",
      "Which signal's width limits NRMSE(H)/NRMSE(K), the worst poses, and the paper, precise "
      "and widest widths on these and other seeds (docs/precision.md)",
      &run_widths_cmd);
}

}  // namespace nlocsm::app
