// nlocsm match CASE_DIR: matches every scan of a match-batch case and writes results.jsonl.

#include <algorithm>
#include <atomic>
#include <exception>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "commands.hpp"
#include "nlocsm/accel/fixed_point_engine.hpp"
#include "nlocsm/io/map_io.hpp"
#include "nlocsm/io/match_batch_io.hpp"
#include "nlocsm/scan_matcher.hpp"

namespace nlocsm::app {
namespace {

struct MatchOptions {
  std::string case_dir;
  std::string algo = "nlo-csm";
  std::string profile = "default";
  std::string out = "-";
  std::string gradient;
  std::optional<double> linear_window;
  std::optional<double> angular_window;
  std::optional<double> angular_step;
  std::optional<int> pool_factor;
  std::optional<int> iterations;
  std::optional<std::size_t> max_points;
  std::optional<double> cell_exponent;
  std::string pooled_residual;
  std::string search = "brute";
  bool global = false;
  std::string engine = "float";
  std::string trace;
  accel::AcceleratorConfig accel_config;
  int threads = 1;
  bool quiet = false;
};

int run_match(const MatchOptions& o) {
  const std::filesystem::path dir = o.case_dir;
  std::optional<MatchConfig> config = profile_by_name(o.profile);
  if (!config) throw std::runtime_error("unknown profile '" + o.profile + "'");
  io::apply(io::read_case_settings(dir / "case.json"), *config);
  config->algorithm = o.algo == "csm" ? Algorithm::kCsm : Algorithm::kNloCsm;
  if (o.linear_window) config->window.linear_window_m = *o.linear_window;
  if (o.angular_window) config->window.angular_window_rad = *o.angular_window;
  if (o.angular_step) config->window.angular_step_rad = *o.angular_step;
  if (o.pool_factor) config->pool_factor = *o.pool_factor;
  if (o.iterations) config->refiner.max_iterations = *o.iterations;
  if (o.max_points) config->max_points = *o.max_points;
  if (o.gradient == "paper-literal") config->refiner.gradient = GradientFormula::kPaperLiteral;
  if (o.cell_exponent) config->cell_exponent = *o.cell_exponent;
  if (!o.pooled_residual.empty()) {
    config->refiner.pooled_residual_to_map_peak = o.pooled_residual == "peak";
  }
  if (auto err = validate(*config)) throw std::runtime_error("bad parameter: " + *err);

  accel::FixedPointEngine* fixed = nullptr;
  std::unique_ptr<MatchingEngine> engine;
  if (o.engine == "fixed" || o.engine == "rtl") {
    auto e = make_accelerator_engine(o.engine, o.accel_config, o.trace);
    fixed = e.get();
    engine = std::move(e);
  } else if (!o.trace.empty()) {
    throw std::runtime_error("--trace needs --engine rtl");
  }
  if (o.search != "brute" && o.engine != "float") {
    // The branch and bound runs on the host: an accelerator's cycles would leave the search out.
    throw std::runtime_error("--search " + o.search + " runs on the host: use --engine float");
  }
  if (o.search == "bnb") config->search = SearchMethod::kBranchAndBound;
  if (o.search == "bnb-pooled") config->search = SearchMethod::kBranchAndBoundOnSearchLevel;
  ProbabilityGrid grid = io::load_map(dir / "map.yaml");
  // Global localisation: every scan searched from the map's centre over the whole map and all
  // angles; the case's initial poses are not used.
  const Pose2D map_centre{grid.origin().x() + 0.5 * grid.width() * grid.resolution(),
                          grid.origin().y() + 0.5 * grid.height() * grid.resolution(), 0.0};
  if (o.global) {
    config->window.linear_window_m = 0.5 * std::max(grid.width(), grid.height()) * grid.resolution();
    config->window.angular_window_rad = M_PI;
    if (auto err = validate(*config)) throw std::runtime_error("--global: " + *err);
  }
  if (o.threads != 1 && fixed) {
    throw std::runtime_error("--threads needs --engine float (the accelerator model is one device)");
  }
  const int threads = o.threads == 0 ? std::max(1, static_cast<int>(std::thread::hardware_concurrency()))
                                     : o.threads;
  ScanMatcher matcher(std::move(grid), *config, std::move(engine));
  // The other threads match on the first matcher's map: one pyramid in memory.
  std::vector<std::unique_ptr<ScanMatcher>> helpers;
  for (int t = 1; t < threads; ++t) helpers.push_back(std::make_unique<ScanMatcher>(*config));
  const MatchMap shared_map = matcher.map();
  const double clock_hz = o.accel_config.power.clock_hz;
  if (fixed && o.accel_config.match_unit.enabled && !o.quiet) {
    // Say once why the match unit will not run these matches whole (they then take the per-pose
    // calls), rather than leave a user to find it in the clock counts.
    const std::string why = fixed->driver().whole_match_refusal(
        *config, shared_map.levels.back(), shared_map.levels.front());
    if (!why.empty()) {
      std::fprintf(stderr, "nlocsm match: the match unit cannot run these matches whole (they take the per-pose "
                   "calls): %s\n",
                   why.c_str());
    }
  }

  std::ifstream scans(dir / "scans.jsonl");
  if (!scans) throw std::runtime_error((dir / "scans.jsonl").string() + ": cannot open");
  std::ofstream file;
  if (o.out != "-") {
    file.open(o.out);
    if (!file) throw std::runtime_error(o.out + ": cannot write");
  }
  std::ostream& out = o.out == "-" ? std::cout : file;

  // One line's outcome, computed on any thread and written in input order.
  struct LineOutcome {
    int line_no = 0;
    std::string line;
    std::string result;
    std::string error;  ///< why the line could not be read (empty: matched)
    std::string status;
    double time_us = 0.0;
    double cycles = -1.0;
  };
  const auto match_line = [&](ScanMatcher& m, LineOutcome& l) {
    std::string id = "line-" + std::to_string(l.line_no);
    io::ScanRecord rec;
    try {
      rec = io::parse_scan_line(l.line, &id);
    } catch (const std::exception& e) {
      l.error = e.what();
      l.result = io::format_error_line(id, e.what());
      l.status = "bad_input";
      return;
    }
    if (fixed) fixed->driver().reset_ledger();
    const Pose2D initial = o.global ? map_centre : rec.initial;
    const auto t0 = std::chrono::steady_clock::now();
    const MatchResult res = &m == &matcher ? m.match(rec.points, initial)
                                           : m.match(shared_map, rec.points, initial);
    const auto t1 = std::chrono::steady_clock::now();
    l.time_us = std::chrono::duration<double, std::micro>(t1 - t0).count();
    std::vector<std::pair<std::string, double>> extra;
    if (fixed) {
      const accel::CycleLedger& ledger = fixed->driver().ledger();
      l.cycles = static_cast<double>(ledger.total());
      // The map's upload apart (once a window, not once a scan), and the accelerator's own busy
      // clocks.
      extra = {{"accel_cycles", l.cycles},
               {"accel_time_us", l.cycles / clock_hz * 1e6},
               {"accel_map_cycles", static_cast<double>(ledger.map_transfer_cycles)},
               {"accel_busy_cycles", static_cast<double>(ledger.score_cycles + ledger.hessian_cycles +
                                                         ledger.match_cycles)}};
    }
    l.result = io::format_result_line(rec.id, res, l.time_us, extra);
    l.status = std::string(to_string(res.status));
    l.line.clear();
  };

  std::map<std::string, int> statuses;
  std::vector<double> times;
  std::vector<double> frame_cycles;
  int bad_lines = 0;
  // Blocks of lines keep the memory bounded on long files; each block is matched by every
  // thread taking the next line, then written in order. One thread writes each line at once.
  const std::size_t block_lines = threads == 1 ? 1 : 2048;
  std::vector<LineOutcome> block;
  const auto wall0 = std::chrono::steady_clock::now();
  int line_no = 0;
  for (bool more = true; more;) {
    block.clear();
    std::string line;
    while (block.size() < block_lines && (more = static_cast<bool>(std::getline(scans, line)))) {
      ++line_no;
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      block.push_back({line_no, std::move(line), {}, {}, {}, 0.0, -1.0});
    }
    std::atomic<std::size_t> next{0};
    std::vector<std::exception_ptr> failures(helpers.size() + 1);
    const auto work = [&](ScanMatcher& m, std::exception_ptr& failure) {
      try {
        for (std::size_t i; (i = next.fetch_add(1)) < block.size();) match_line(m, block[i]);
      } catch (...) {
        failure = std::current_exception();
        next = block.size();  // the others stop at their next line
      }
    };
    {
      // jthreads join when this scope ends, also when starting one of them throws.
      std::vector<std::jthread> pool;
      if (block.size() > 1) {
        for (std::size_t t = 0; t < helpers.size(); ++t) {
          pool.emplace_back([&, t] { work(*helpers[t], failures[t + 1]); });
        }
      }
      work(matcher, failures[0]);
    }
    for (const auto& f : failures) {
      if (f) std::rethrow_exception(f);
    }
    for (const LineOutcome& l : block) {
      if (!l.error.empty()) {
        std::cerr << "nlocsm match: " << (dir / "scans.jsonl").string() << ":" << l.line_no
                  << ": " << l.error << "\n";
        ++bad_lines;
      } else {
        times.push_back(l.time_us);
        if (l.cycles >= 0.0) frame_cycles.push_back(l.cycles);
      }
      out << l.result << "\n";
      ++statuses[l.status];
    }
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  out.flush();
  if (!out) throw std::runtime_error("writing results failed");
  if (!o.quiet) {
    std::sort(times.begin(), times.end());
    std::cerr << "nlocsm match: " << times.size() + bad_lines << " scans (" << o.algo << ", "
              << o.profile << " profile):";
    for (const auto& [name, count] : statuses) std::cerr << " " << name << "=" << count;
    if (!times.empty()) std::cerr << "; median time " << times[times.size() / 2] << " us";
    std::cerr << "; " << wall_s << " s in all on " << threads
              << (threads == 1 ? " thread" : " threads");
    if (!frame_cycles.empty()) {
      std::sort(frame_cycles.begin(), frame_cycles.end());
      const double c = frame_cycles[frame_cycles.size() / 2];
      std::cerr << "; accelerator model: median " << c << " clocks = " << c / clock_hz * 1e3
                << " ms per frame at " << clock_hz / 1e6 << " MHz";
    }
    std::cerr << "\n";
  }
  return bad_lines > 0 ? 2 : 0;
}

}  // namespace

void add_match_command(CLI::App& app, int& exit_code) {
  auto opts = std::make_shared<MatchOptions>();
  CLI::App* cmd = app.add_subcommand(
      "match",
      "Match every scan of a case directory (map.yaml, map.pgm, scans.jsonl, case.json) and "
      "write one results.jsonl line per scan. Exit status 2 when some lines of scans.jsonl "
      "could not be read (they get status bad_input), 1 on a fatal error.");
  cmd->add_option("case_dir", opts->case_dir, "Case directory")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--algo", opts->algo, "nlo-csm (default) or csm (brute force at full resolution)")
      ->check(CLI::IsMember({"nlo-csm", "csm"}));
  cmd->add_option("--profile", opts->profile,
                  "default (best settings), paper (Algorithm 2 as written: 50 fixed iterations) or "
                  "full-grid (default with Gauss-Newton on the full grid only and a plain inverse: "
                  "what the accelerator's match unit runs)")
      ->check(CLI::IsMember({"default", "paper", "full-grid"}));
  cmd->add_option("--out,-o", opts->out, "Results file ('-' = standard output, the default)");
  cmd->add_option("--linear-window", opts->linear_window,
                  "Search +- this in x and y (m); default from case.json");
  cmd->add_option("--angular-window", opts->angular_window, "Search +- this in theta (rad)");
  cmd->add_option("--angular-step", opts->angular_step, "Angular step of the search (rad)");
  cmd->add_option("--pool-factor", opts->pool_factor,
                  "SR, the max-pooling factor of the coarse grid");
  cmd->add_option("--iterations", opts->iterations,
                  "Gauss-Newton iterations per level (paper: lambda)");
  cmd->add_option("--max-points", opts->max_points,
                  "Decimate each scan to at most this many points (0: all)");
  cmd->add_option("--gradient", opts->gradient,
                  "corrected (default) or paper-literal (eq. 4 as printed)")
      ->check(CLI::IsMember({"corrected", "paper-literal"}));
  cmd->add_option("--cell-exponent", opts->cell_exponent,
                  "Search and refine on p^X (default profile 4, paper 1)");
  cmd->add_option("--pooled-residual", opts->pooled_residual,
                  "Residual on the pooled levels: peak - M (default profile) or one: 1 - M")
      ->check(CLI::IsMember({"peak", "one"}));
  cmd->add_option("--search", opts->search,
                  "brute (every candidate of the window; default), bnb (branch and bound at "
                  "full resolution: the full-resolution brute force's pose) or bnb-pooled (branch "
                  "and bound on the searched level: brute's pose, faster on wide windows)")
      ->check(CLI::IsMember({"brute", "bnb", "bnb-pooled"}));
  cmd->add_flag("--global", opts->global,
                "Global localisation: search every scan over the whole map and all angles from "
                "the map's centre, ignoring the initial poses and any window option (use with "
                "--search bnb or bnb-pooled)");
  cmd->add_option("--engine", opts->engine,
                  "float (reference), fixed (the bit-accurate accelerator model) or rtl (the "
                  "Verilator simulation of rtl/nlocsm_accel.sv behind the same driver)")
      ->check(CLI::IsMember({"float", "fixed", "rtl"}));
  cmd->add_option("--trace", opts->trace,
                  "With --engine rtl: write every clock of the simulation to this FST file");
  add_accelerator_options(*cmd, opts->accel_config);
  cmd->add_option("--threads,-j", opts->threads,
                  "Match scans on this many threads (0: one per core). Results come in input "
                  "order and equal one thread's in everything but time_us; the default 1 keeps "
                  "time_us comparable with single-threaded matchers")
      ->check(CLI::Range(0, 1024));
  cmd->add_flag("--quiet,-q", opts->quiet, "No summary on standard error");
  cmd->callback([opts, &exit_code] { exit_code = run_match(*opts); });
}

}  // namespace nlocsm::app
