// nlocsm slam LOG: online 2D SLAM on a Carmen log with NLO-CSM as the scan matcher.

#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "nlocsm/grid_pyramid.hpp"
#include "nlocsm/io/carmen_slam.hpp"
#include "nlocsm/io/map_io.hpp"
#include "nlocsm/io/png_writer.hpp"
#include "nlocsm/io/slam_config_io.hpp"
#include "nlocsm/slam/slam_back_end.hpp"
#include "nlocsm/slam/slam_front_end.hpp"

namespace nlocsm::app {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct SlamOptions {
  std::string log;
  std::string out = "slam-out";
  std::string config;
  bool no_odometry = false;
  bool no_loop_closure = false;
  bool quiet = false;
  bool print_config = false;
};

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// "[=====     ] 450/910 scans  1234 scans/s  ETA 0.4 s", rewritten in place.
void progress(std::size_t done, std::size_t total, double elapsed) {
  const int width = 30;
  const int filled = total ? static_cast<int>(width * done / total) : width;
  const double rate = elapsed > 0 ? static_cast<double>(done) / elapsed : 0.0;
  const double eta = rate > 0 ? static_cast<double>(total - done) / rate : 0.0;
  std::fprintf(stderr, "\r[%s%s] %zu/%zu scans  %.0f scans/s  ETA %.1f s ",
               std::string(filled, '=').c_str(), std::string(width - filled, ' ').c_str(), done,
               total, rate, eta);
  std::fflush(stderr);
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(k, v.size() - 1)];
}

// The map with the trajectory: two pixels a cell below 500 cells a side, one up to 4096, and
// above that max-pooled blocks of cells (walls stay visible), so that the PNG stays viewable.
void write_preview(const ProbabilityGrid& map, const std::vector<Pose2D>& poses,
                   const fs::path& path) {
  constexpr int kMaxSide = 4096;
  const int side = std::max(map.width(), map.height());
  const ProbabilityGrid* shown = &map;
  ProbabilityGrid pooled;
  if (side > kMaxSide) {
    const int f = (side + kMaxSide - 1) / kMaxSide;
    const GridLevel level(map, f);
    std::vector<std::uint8_t> cells(static_cast<std::size_t>(level.width()) * level.height());
    for (int j = 0; j < level.height(); ++j) {
      std::copy_n(level.cell_ptr(0, j), level.width(),
                  cells.begin() + static_cast<std::ptrdiff_t>(j) * level.width());
    }
    pooled = ProbabilityGrid(level.cell_size(), map.origin(), level.width(), level.height(),
                             std::move(cells));
    shown = &pooled;
  }
  const int scale = side < 500 ? 2 : 1;
  io::RgbImage img = io::render_grid(*shown, scale);
  io::draw_path(img, *shown, scale, poses, {220, 30, 30}, 2 * scale - 1);
  io::write_png(path, img);
}

int run_slam(const SlamOptions& o) {
  const slam::SlamConfig config =
      o.config.empty() ? slam::SlamConfig{} : io::read_slam_config(o.config);
  if (o.print_config) {
    std::cout << io::dump_slam_config(config);
    return 0;
  }
  if (o.log.empty()) throw std::runtime_error("a LOG is needed");
  // Submaps are large and short-lived: keep freed ones in the heap for the next, rather than
  // returning them to the kernel and faulting fresh pages in again (glibc; measured 1.4x on the
  // aces log).
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  const auto t0 = Clock::now();
  const io::CarmenLog log = io::read_carmen_log(o.log);
  const std::size_t shown = std::min<std::size_t>(log.problems.size(), 20);
  for (std::size_t k = 0; k < shown; ++k) std::cerr << "nlocsm slam: " << log.problems[k] << "\n";
  if (log.problems.size() > shown) {
    std::cerr << "nlocsm slam: ... and " << log.problems.size() - shown << " more bad lines\n";
  }
  if (log.scans.empty()) throw std::runtime_error(o.log + ": no FLASER or ROBOTLASER1 scan");
  fs::create_directories(o.out);  // now, so that an unwritable DIR fails before the run
  const io::CarmenSlamInput input = io::carmen_slam_input(log, config, !o.no_odometry);
  const double read_s = seconds_since(t0);

  slam::SlamFrontEnd slam(config, input.laser_mount);
  // The back end's worker runs beside the front end from the first scan.
  const bool loop_closure = config.loop_closure.enabled && !o.no_loop_closure;
  std::unique_ptr<slam::SlamBackEnd> back_end;
  if (loop_closure) back_end = std::make_unique<slam::SlamBackEnd>(config, input.laser_mount);
  const bool bar = !o.quiet && isatty(STDERR_FILENO);
  std::vector<double> match_us;
  std::vector<std::string> outcomes;
  std::map<std::string, int> counts;
  int odometry_rejected = 0;
  auto last_bar = Clock::now();
  for (std::size_t k = 0; k < input.scans.size(); ++k) {
    const slam::ScanResult r = slam.add_scan(input.scans[k]);
    if (back_end) back_end->add_scan(r, input.scans[k].points);
    outcomes.emplace_back(slam::to_string(r.outcome));
    if (r.odometry_rejected) ++odometry_rejected;
    ++counts[outcomes.back()];
    if (r.outcome != slam::ScanOutcome::kFirst && r.outcome != slam::ScanOutcome::kNoPoints) {
      match_us.push_back(r.match_us);
    }
    if (bar && std::chrono::duration<double>(Clock::now() - last_bar).count() > 0.1) {
      progress(k + 1, input.scans.size(), seconds_since(t0));
      last_bar = Clock::now();
    }
  }
  if (bar) {
    progress(input.scans.size(), input.scans.size(), seconds_since(t0));
    std::fputc('\n', stderr);
  }

  const double front_s = seconds_since(t0) - read_s;
  const std::vector<Pose2D> poses = back_end ? back_end->finish() : slam.poses();
  const double slam_s = seconds_since(t0) - read_s;
  io::write_trajectory(fs::path(o.out) / "trajectory.txt", poses);
  const auto t_map = Clock::now();
  const ProbabilityGrid map = slam.render_map(poses);
  const double map_s = seconds_since(t_map);
  bool png_written = false;
  if (map.empty()) {
    std::cerr << "nlocsm slam: no scan had a valid reading: no map written\n";
  } else {
    io::save_map(map, fs::path(o.out) / "map.yaml");
    try {
      write_preview(map, poses, fs::path(o.out) / "map.png");
      png_written = true;
    } catch (const std::exception& e) {
      std::cerr << "nlocsm slam: no map.png: " << e.what() << "\n";
    }
  }
  const double wall = seconds_since(t0);
  const double span = input.timestamps.back() - input.timestamps.front();
  const double rate = static_cast<double>(input.scans.size()) / wall;
  nlohmann::json summary = {{"log", o.log},
                            {"scans", input.scans.size()},
                            {"seconds", wall},
                            {"seconds_by_stage",
                             {{"read", read_s},
                              {"slam", slam_s},
                              {"front_end", front_s},
                              {"back_end_wait", slam_s - front_s},
                              {"map", map_s},
                              {"write", wall - read_s - slam_s - map_s}}},
                            {"scans_per_second", rate},
                            {"log_span_seconds", span},
                            {"real_time_factor", span / wall},
                            {"match_us",
                             {{"p50", percentile(match_us, 0.5)},
                              {"p90", percentile(match_us, 0.9)},
                              {"p99", percentile(match_us, 0.99)}}},
                            {"outcomes", counts},
                            {"degenerate", counts["degenerate"]},
                            {"failed", counts["failed"]},
                            {"no_points", counts["no_points"]},
                            {"odometry_rejected", odometry_rejected},
                            {"per_scan", outcomes},
                            {"odometry", input.odometry_source},
                            {"no_return_m", input.no_return},
                            {"bad_lines", log.problems.size()},
                            {"submaps", slam.submaps_started()},
                            {"map_cells", {map.width(), map.height()}},
                            {"png", png_written},
                            {"config", o.config.empty() ? "defaults" : o.config}};
  nlohmann::json loops = {{"enabled", loop_closure}};
  if (back_end) {
    const slam::BackEndStats& b = back_end->stats();
    loops.update({{"searches", b.searches},
                  {"found", b.found},
                  {"accepted", b.accepted},
                  {"rejected", b.rejected},
                  {"down_weighted", b.down_weighted},
                  {"optimisations", b.optimisations},
                  {"optimisation_seconds", b.optimisation_seconds},
                  {"final_optimisation_seconds", b.final_optimisation_seconds},
                  {"search_seconds", b.search_seconds},
                  {"worker_seconds", b.worker_seconds},
                  {"wait_seconds", b.wait_seconds},
                  {"graph_nodes", b.nodes},
                  {"graph_edges", b.edges},
                  {"error", b.error}});
    if (!b.error.empty()) std::cerr << "nlocsm slam: " << b.error << "; front end's poses kept\n";
  }
  summary["loop_closure"] = loops;
  // Paths need not be UTF-8: replace what is not, rather than fail at the last step.
  std::ofstream(fs::path(o.out) / "summary.json")
      << summary.dump(1, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
  if (!o.quiet) {
    std::string closures = "off";
    if (back_end) {
      const slam::BackEndStats& b = back_end->stats();
      closures = std::to_string(b.accepted) + " accepted, " + std::to_string(b.rejected) +
                 " rejected of " + std::to_string(b.searches) + " searches";
    }
    std::fprintf(stderr,
                 "nlocsm slam: %zu scans in %.2f s (%.0f scans/s, %.0fx real time): matched %d, "
                 "degenerate %d, failed %d, no points %d; odometry: %s; loop closures: %s; "
                 "outputs in %s\n",
                 input.scans.size(), wall, rate, span / wall, counts["matched"],
                 counts["degenerate"], counts["failed"], counts["no_points"],
                 input.odometry_source.c_str(), closures.c_str(), o.out.c_str());
  }
  return 0;
}

}  // namespace

void add_slam_command(CLI::App& app, int& exit_code) {
  auto opts = std::make_shared<SlamOptions>();
  CLI::App* cmd = app.add_subcommand(
      "slam",
      "2D SLAM on a Carmen log (plain or gzip) with NLO-CSM as the scan matcher; writes "
      "trajectory.txt, map.yaml + map.pgm, map.png and summary.json into --out");
  cmd->add_option("log", opts->log, "Carmen log (FLASER / ROBOTLASER1, ODOM, PARAM)");
  cmd->add_option("--out,-o", opts->out, "Output folder (default slam-out)");
  cmd->add_option("--config", opts->config, "YAML with any of the parameters of --print-config")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--no-odometry", opts->no_odometry,
                "Ignore the log's odometry: predict from the previous motion");
  cmd->add_flag("--no-loop-closure", opts->no_loop_closure,
                "The front end alone: no loop closure, no pose graph");
  cmd->add_flag("--quiet,-q", opts->quiet, "No progress bar, no summary line");
  cmd->add_flag("--print-config", opts->print_config,
                "Print every parameter (the defaults, or --config's) as YAML and exit");
  cmd->callback([opts, &exit_code] { exit_code = run_slam(*opts); });
}

}  // namespace nlocsm::app
