// nlocsm slam LOG: streaming 2D SLAM on a Carmen log or a ROS 1 bag with NLO-CSM as the scan
// matcher. One pass over the file finds what holds for all of it (scan_source.hpp: no-return
// code or transforms, odometry source, laser mount); the second feeds the scans one at a time to
// slam::Slam, as a robot would.

#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "map_preview.hpp"
#include "nlocsm/io/carmen_slam.hpp"
#include "nlocsm/io/map_io.hpp"
#include "nlocsm/io/png_writer.hpp"
#include "nlocsm/io/slam_config_io.hpp"
#include "nlocsm/io/slam_state_io.hpp"
#include "nlocsm/slam/slam.hpp"
#include "scan_source.hpp"

namespace nlocsm::app {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct SlamOptions {
  std::string log;
  std::string out = "slam-out";
  std::string config;
  std::string save_state;
  std::string resume;
  InputOptions input;
  bool no_loop_closure = false;
  bool quiet = false;
  bool print_config = false;
};

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// "[=====     ] 450/910 scans  1234 scans/s  ETA 0.4 s  back end 3 nodes behind", in place.
void progress(std::size_t done, std::size_t total, double elapsed, std::size_t behind) {
  const int width = 30;
  const int filled = total ? static_cast<int>(width * std::min(done, total) / total) : width;
  const double rate = elapsed > 0 ? static_cast<double>(done) / elapsed : 0.0;
  const double eta = rate > 0 && total > done ? static_cast<double>(total - done) / rate : 0.0;
  std::fprintf(stderr, "\r[%s%s] %zu/%zu scans  %.0f scans/s  ETA %.1f s  back end %zu behind ",
               std::string(filled, '=').c_str(), std::string(width - filled, ' ').c_str(), done,
               total, rate, eta, behind);
  std::fflush(stderr);
}

double percentile(std::vector<float> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(k, v.size() - 1)];
}

// The map with the trajectory in red.
void write_preview(const ProbabilityGrid& map, const std::vector<Pose2D>& poses,
                   const fs::path& path) {
  MapPreview preview(map);
  io::draw_path(preview.image(), preview.grid(), preview.scale(), poses, {220, 30, 30},
                preview.path_width());
  io::write_png(path, preview.image());
}

int run_slam(const SlamOptions& o) {
  std::optional<slam::SlamConfig> given;
  if (!o.config.empty()) given = io::read_slam_config(o.config);
  if (o.print_config) {
    std::cout << io::dump_slam_config(given ? *given : slam::SlamConfig{});
    return 0;
  }
  if (o.log.empty()) throw std::runtime_error("a LOG is needed");
  // Submaps are large and short-lived: keep freed ones in the heap for the next, rather than
  // returning them to the kernel and faulting fresh pages in again (glibc; measured 1.4x on the
  // aces log).
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  const auto t0 = Clock::now();
  // The first pass: what holds for the whole log.
  const std::unique_ptr<ScanSource> source = open_scan_source(o.log, o.input);
  std::unique_ptr<slam::Slam> slam;
  if (!o.resume.empty()) {
    std::optional<slam::SlamConfig> config = given;
    if (o.no_loop_closure) {
      if (!config) config = io::read_slam_state(o.resume).config;
      config->loop_closure.enabled = false;
    }
    slam = io::load_slam(o.resume, config);
  } else {
    slam::SlamConfig config = given ? *given : slam::SlamConfig{};
    if (o.no_loop_closure) config.loop_closure.enabled = false;
    slam = std::make_unique<slam::Slam>(config, source->laser_mount());
  }
  const slam::SlamConfig& config = slam->config();
  fs::create_directories(o.out);  // now, so that an unwritable DIR fails before the run
  const double rules_s = seconds_since(t0);

  // The second pass: scan by scan.
  const bool bar = !o.quiet && isatty(STDERR_FILENO);
  std::vector<float> match_us;
  std::vector<std::uint8_t> outcomes;
  std::vector<double> stamps;
  double read_s = 0.0;
  auto last_bar = Clock::now();
  const auto t_stream = Clock::now();
  for (;;) {
    const auto t_read = Clock::now();
    slam::SlamScan in;
    if (!source->next(in, config.range)) break;
    read_s += seconds_since(t_read);
    const slam::SlamUpdate u = slam->add_scan(in);
    source->after(u.local_pose);
    outcomes.push_back(static_cast<std::uint8_t>(u.outcome));
    stamps.push_back(in.stamp);
    if (u.outcome != slam::ScanOutcome::kFirst && u.outcome != slam::ScanOutcome::kNoPoints) {
      match_us.push_back(static_cast<float>(u.match_us));
    }
    if (bar && seconds_since(last_bar) > 0.1) {
      progress(outcomes.size(), source->scans(), seconds_since(t0), u.lag.nodes_waiting);
      last_bar = Clock::now();
    }
  }
  if (bar) {
    progress(outcomes.size(), source->scans(), seconds_since(t0), 0);
    std::fputc('\n', stderr);
  }
  source->report_problems("nlocsm slam", o.quiet);
  const double front_s = seconds_since(t_stream) - read_s;
  const auto t_finish = Clock::now();
  slam->finish();
  const double finish_s = seconds_since(t_finish);
  const std::vector<slam::TrajectoryPose> trajectory = slam->trajectory();
  // This session's scans (a resumed session's trajectory holds its own scans only).
  std::vector<Pose2D> this_log;
  this_log.reserve(trajectory.size());
  for (const auto& p : trajectory) this_log.push_back(p.pose);
  io::write_trajectory(fs::path(o.out) / "trajectory.txt", this_log);
  io::write_stamped_trajectory(fs::path(o.out) / "trajectory-stamp.txt", stamps, this_log);
  const auto t_map = Clock::now();
  const ProbabilityGrid map = slam->map();
  const double map_s = seconds_since(t_map);
  bool png_written = false;
  if (map.empty()) {
    std::cerr << "nlocsm slam: no scan had a valid reading: no map written\n";
  } else {
    io::save_map(map, fs::path(o.out) / "map.yaml");
    try {
      write_preview(map, this_log, fs::path(o.out) / "map.png");
      png_written = true;
    } catch (const std::exception& e) {
      std::cerr << "nlocsm slam: no map.png: " << e.what() << "\n";
    }
  }
  double state_s = 0.0;
  if (!o.save_state.empty()) {
    const auto t_state = Clock::now();
    io::save_slam(*slam, o.save_state);
    state_s = seconds_since(t_state);
  }
  const slam::SlamStats st = slam->stats();
  const slam::BackEndStats& b = st.back_end;
  const double wall = seconds_since(t0);
  const double span = source->last_stamp() - source->first_stamp();
  const double rate = static_cast<double>(outcomes.size()) / wall;
  std::array<std::size_t, 5> counts{};
  std::vector<std::string> per_scan;
  per_scan.reserve(outcomes.size());
  for (std::uint8_t v : outcomes) {
    ++counts[v];
    per_scan.emplace_back(slam::to_string(static_cast<slam::ScanOutcome>(v)));
  }
  nlohmann::json by_outcome = nlohmann::json::object();
  for (int k = 0; k < 5; ++k) by_outcome[slam::to_string(static_cast<slam::ScanOutcome>(k))] = counts[k];
  const auto& c = counts;
  nlohmann::json summary = {
      {"log", o.log},
      {"scans", outcomes.size()},
      {"nodes", st.nodes},
      {"seconds", wall},
      {"seconds_by_stage",
       {{"rules", rules_s},
        {"read", read_s},
        {"front_end", front_s},
        {"back_end_wait", finish_s},
        {"map", map_s},
        {"state", state_s},
        {"write", wall - rules_s - read_s - front_s - finish_s - map_s - state_s}}},
      {"scans_per_second", rate},
      {"log_span_seconds", span},
      {"real_time_factor", span / wall},
      {"match_us",
       {{"p50", percentile(match_us, 0.5)},
        {"p90", percentile(match_us, 0.9)},
        {"p99", percentile(match_us, 0.99)}}},
      {"outcomes", by_outcome},
      {"degenerate", c[static_cast<int>(slam::ScanOutcome::kDegenerate)]},
      {"failed", c[static_cast<int>(slam::ScanOutcome::kFailed)]},
      {"no_points", c[static_cast<int>(slam::ScanOutcome::kNoPoints)]},
      {"odometry_rejected", st.odometry_rejected},
      {"stamps_backwards", st.stamps_backwards},
      {"per_scan", per_scan},
      {"map_cells", {map.width(), map.height()}},
      {"png", png_written},
      {"memory_bytes", st.memory_bytes},
      {"resumed_from", o.resume},
      {"saved_state", o.save_state},
      {"config", o.config.empty() ? (o.resume.empty() ? "defaults" : "saved state's") : o.config}};
  source->describe(summary);
  summary["back_end"] = {{"nodes_received", b.nodes_received},
                         {"nodes_refused", b.nodes_refused},
                         {"max_nodes_waiting", b.max_nodes_waiting},
                         {"max_seconds_behind", b.max_seconds_behind},
                         {"worker_seconds", b.worker_seconds},
                         {"wait_seconds", b.wait_seconds},
                         {"submaps", b.submaps},
                         {"trimmed_submaps", b.trimmed_submaps},
                         {"trimmed_nodes", b.trimmed_nodes},
                         {"graph_nodes", b.nodes},
                         {"graph_edges", b.edges},
                         {"optimisations", b.optimisations},
                         {"global_optimisations", b.global_optimisations},
                         {"widened_optimisations", b.widened_optimisations},
                         {"trusted_solves_undone", b.trusted_solves_undone},
                         {"optimised_nodes", b.optimised_nodes},
                         {"largest_optimisation_nodes", b.largest_optimisation_nodes},
                         {"optimisation_seconds", b.optimisation_seconds},
                         {"final_optimisation_seconds", b.final_optimisation_seconds},
                         {"error", b.error}};
  summary["loop_closure"] = {{"enabled", config.loop_closure.enabled},
                             {"searches", b.searches},
                             {"search_evaluations", b.search_evaluations},
                             {"wide_searches", b.wide_searches},
                             {"found", b.found},
                             {"accepted", b.accepted},
                             {"rejected", b.rejected},
                             {"down_weighted", b.down_weighted},
                             {"budget_skips", b.budget_skips},
                             {"search_seconds", b.search_seconds}};
  if (!b.error.empty()) std::cerr << "nlocsm slam: " << b.error << "\n";
  // Paths need not be UTF-8: replace what is not, rather than fail at the last step.
  std::ofstream(fs::path(o.out) / "summary.json")
      << summary.dump(1, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
  if (!o.quiet) {
    const std::string closures =
        config.loop_closure.enabled
            ? std::to_string(b.accepted) + " accepted, " + std::to_string(b.rejected) +
                  " rejected of " + std::to_string(b.searches) + " searches"
            : std::string("off");
    std::fprintf(
        stderr,
        "nlocsm slam: %zu scans in %.2f s (%.0f scans/s, %.0fx real time), %zu nodes: matched "
        "%zu, degenerate %zu, failed %zu, no points %zu; stamps backwards %zu; odometry: %s; "
        "loop closures: %s; back end at most %zu nodes / %.2f s behind; outputs in %s\n",
        outcomes.size(), wall, rate, span / wall, st.nodes,
        c[static_cast<int>(slam::ScanOutcome::kMatched)],
        c[static_cast<int>(slam::ScanOutcome::kDegenerate)],
        c[static_cast<int>(slam::ScanOutcome::kFailed)],
        c[static_cast<int>(slam::ScanOutcome::kNoPoints)], st.stamps_backwards,
        source->odometry_source().c_str(), closures.c_str(),
        b.max_nodes_waiting, b.max_seconds_behind, o.out.c_str());
  }
  return 0;
}

}  // namespace

void add_slam_command(CLI::App& app, int& exit_code) {
  auto opts = std::make_shared<SlamOptions>();
  CLI::App* cmd = app.add_subcommand(
      "slam",
      "2D SLAM on a Carmen log (plain or gzip) or a ROS 1 bag with NLO-CSM as the scan matcher, "
      "scan by scan; writes trajectory.txt, trajectory-stamp.txt, map.yaml + map.pgm, map.png "
      "and summary.json into --out");
  cmd->add_option("log", opts->log,
                  "Carmen log (FLASER / ROBOTLASER1, ODOM, PARAM) or ROS 1 bag (LaserScan, /tf "
                  "or Odometry)");
  cmd->add_option("--out,-o", opts->out, "Output folder (default slam-out)");
  cmd->add_option("--config", opts->config, "YAML with any of the parameters of --print-config")
      ->check(CLI::ExistingFile);
  cmd->add_option("--save-state", opts->save_state,
                  "Save the session (map, graph, configuration) to this file at the end");
  cmd->add_option("--resume", opts->resume,
                  "Continue a saved session: its map and graph, the robot starting where it "
                  "ended; its configuration unless --config is given")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--no-odometry", opts->input.no_odometry,
                "Ignore the log's odometry: predict from the previous motion");
  cmd->add_flag("--no-loop-closure", opts->no_loop_closure,
                "No loop closure: the front end's poses, the graph only trims");
  cmd->add_flag("--quiet,-q", opts->quiet, "No progress bar, no summary line");
  cmd->add_flag("--print-config", opts->print_config,
                "Print every parameter (the defaults, or --config's) as YAML and exit");
  add_bag_options(*cmd, opts->input);
  cmd->callback([opts, &exit_code] { exit_code = run_slam(*opts); });
}

}  // namespace nlocsm::app
