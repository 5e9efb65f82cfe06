// nlocsm localize MAP.yaml LOG: localisation of a Carmen log's or a ROS 1 bag's scans on a fixed
// map with localization::Localizer, scan by scan. One pass over the file finds what holds for all
// of it (scan_source.hpp: no-return code or transforms, odometry source, laser mount), as nlocsm
// slam's; the second feeds the scans one at a time.

#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "map_preview.hpp"
#include "nlocsm/io/carmen_slam.hpp"
#include "nlocsm/io/localizer_config_io.hpp"
#include "nlocsm/io/map_io.hpp"
#include "nlocsm/io/png_writer.hpp"
#include "nlocsm/localization/localizer.hpp"
#include "pose_argument.hpp"
#include "scan_source.hpp"

namespace nlocsm::app {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using localization::LocalizationState;

struct LocalizeOptions {
  std::vector<std::string> inputs;  // MAP.yaml LOG, or LOG alone with --state
  std::string state;
  std::string initial;
  bool initial_given = false;  // --initial "" is an error, not "none"
  std::size_t start = 0;
  std::string out = "localize-out";
  std::string config;
  InputOptions input;
  bool print_config = false;
  bool quiet = false;
};

constexpr std::array<LocalizationState, 4> kStates = {
    LocalizationState::kTracking, LocalizationState::kUncertain, LocalizationState::kLost,
    LocalizationState::kRelocalising};

// The trajectory's colour where the later scan of a segment was in this state.
io::Rgb state_colour(LocalizationState s) {
  switch (s) {
    case LocalizationState::kTracking:
      return {30, 160, 60};
    case LocalizationState::kUncertain:
      return {240, 150, 20};
    case LocalizationState::kLost:
      return {220, 30, 30};
    case LocalizationState::kRelocalising:
      return {40, 90, 220};
  }
  return {0, 0, 0};
}

// What the outputs keep of a localised scan (not the whole update: a long log holds millions).
struct ScanRecord {
  ScanRecord(std::size_t log_index, double scan_stamp, const localization::LocalizerUpdate& u)
      : index(log_index),
        stamp(scan_stamp),
        pose(u.pose),
        state(u.state),
        verdict(u.verdict),
        global_search(u.global_search),
        hypotheses(u.hypotheses),
        score(u.score),
        see_through(u.see_through),
        global_search_ms(static_cast<float>(u.global_search_ms)),
        time_us(static_cast<float>(u.time_us)) {}
  std::size_t index;  // in the log
  double stamp;
  Pose2D pose;
  LocalizationState state;
  localization::MatchVerdict verdict;
  bool global_search;
  int hypotheses;
  double score, see_through;
  float global_search_ms, time_us;
};

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// "[=====     ] 450/910 scans  1234 scans/s  ETA 0.4 s  tracking", in place.
void progress(std::size_t done, std::size_t total, double elapsed, std::string_view state) {
  const int width = 30;
  const int filled = total ? static_cast<int>(width * std::min(done, total) / total) : width;
  const double rate = elapsed > 0 ? static_cast<double>(done) / elapsed : 0.0;
  const double eta = rate > 0 && total > done ? static_cast<double>(total - done) / rate : 0.0;
  std::fprintf(stderr, "\r[%s%s] %zu/%zu scans  %.0f scans/s  ETA %.1f s  %-12.*s ",
               std::string(filled, '=').c_str(), std::string(width - filled, ' ').c_str(), done,
               total, rate, eta, static_cast<int>(state.size()), state.data());
  std::fflush(stderr);
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(k, v.size() - 1)];
}


// `index stamp x y theta state verdict score see_through hypotheses global_ms time_us`.
void write_scans(const fs::path& path, const std::vector<ScanRecord>& scans) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error(path.string() + ": cannot write");
  std::fprintf(f,
               "# index stamp x y theta state verdict score see_through hypotheses global_ms "
               "time_us\n");
  for (const ScanRecord& s : scans) {
    const ScanRecord& u = s;
    const std::string_view state = localization::to_string(u.state);
    const std::string verdict = std::string(localization::to_string(u.verdict));
    std::fprintf(f, "%zu %.6f %.6f %.6f %.6f %.*s %.*s %.5f %.5f %d %.3f %.1f\n", s.index, s.stamp,
                 u.pose.x, u.pose.y, u.pose.theta, static_cast<int>(state.size()), state.data(),
                 static_cast<int>(verdict.size()), verdict.c_str(), u.score, u.see_through,
                 u.hypotheses, u.global_search_ms, u.time_us);
  }
  if (std::fclose(f) != 0) throw std::runtime_error(path.string() + ": writing failed");
}

// The map with the trajectory: each segment in the colour of its later scan's state, drawn as
// runs of one state.
void write_preview(const ProbabilityGrid& map, const std::vector<ScanRecord>& scans,
                   const fs::path& path) {
  MapPreview preview(map);
  for (std::size_t k = 1; k < scans.size();) {
    const LocalizationState s = scans[k].state;
    std::vector<Pose2D> run = {scans[k - 1].pose};
    for (; k < scans.size() && scans[k].state == s; ++k) run.push_back(scans[k].pose);
    io::draw_path(preview.image(), preview.grid(), preview.scale(), run, state_colour(s),
                  preview.path_width());
  }
  io::write_png(path, preview.image());
}

int run_localize(const LocalizeOptions& o) {
  std::optional<localization::LocalizerConfig> given;
  if (!o.config.empty()) given = io::read_localizer_config(o.config);
  if (o.print_config) {
    std::cout << io::dump_localizer_config(given ? *given : localization::LocalizerConfig{});
    return 0;
  }
  // MAP.yaml LOG, or --state F LOG.
  std::string map_path, log;
  if (!o.state.empty()) {
    if (o.inputs.size() == 2) {
      throw std::runtime_error("give a MAP.yaml or --state, not both (with --state only the LOG)");
    }
    if (o.inputs.size() != 1) throw std::runtime_error("a LOG is needed");
    log = o.inputs[0];
  } else {
    if (o.inputs.size() != 2) {
      throw std::runtime_error("a MAP.yaml and a LOG are needed (or --state F and the LOG), got " +
                               std::to_string(o.inputs.size()) + " file" +
                               (o.inputs.size() == 1 ? "" : "s"));
    }
    map_path = o.inputs[0];
    log = o.inputs[1];
  }
  std::optional<Pose2D> initial;
  if (o.initial_given) {
    initial =
        parse_pose_argument("--initial", o.initial, "metres, metres, radians in the map frame");
  }

  const auto t0 = Clock::now();
  // The first pass: what holds for the whole log.
  const std::unique_ptr<ScanSource> source = open_scan_source(log, o.input);
  const std::size_t log_scans = source->scans();
  if (o.start >= log_scans) {
    throw std::runtime_error("--start " + std::to_string(o.start) + ": " + log + " has " +
                             std::to_string(log_scans) + " scans (0 to " +
                             std::to_string(log_scans - 1) + ")");
  }
  const double rules_s = seconds_since(t0);

  const auto t_map = Clock::now();
  const std::string map_name = o.state.empty() ? map_path : o.state;
  ProbabilityGrid grid = o.state.empty() ? io::load_map(map_path) : io::map_of_slam_state(o.state);
  std::unique_ptr<localization::Localizer> localizer;
  try {
    localizer = std::make_unique<localization::Localizer>(
        std::move(grid), given ? *given : localization::LocalizerConfig{}, source->laser_mount());
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(map_name + ": " + e.what());
  }
  if (initial) localizer->set_pose(*initial);
  const localization::LocalizerConfig& config = localizer->config();
  const double map_s = seconds_since(t_map);
  fs::create_directories(o.out);  // now, so that an unwritable DIR fails before the run

  // The second pass: scan by scan. The skipped scans are passed by without their points, their
  // odometry read too (an ODOM chain is chained from the log's start), though the localizer's
  // first increment is the one after its first scan.
  const bool bar = !o.quiet && isatty(STDERR_FILENO);
  std::vector<ScanRecord> scans;
  scans.reserve(log_scans - o.start);
  nlohmann::json events = nlohmann::json::array();
  // Where the running relocalisation began (a global start's first scan, or the lost scan).
  bool relocalising = !initial;
  std::size_t relocalising_since = o.start;
  double read_s = 0.0;
  auto last_bar = Clock::now();
  const auto t_stream = Clock::now();
  for (std::size_t index = 0;; ++index) {
    const auto t_read = Clock::now();
    if (index < o.start) {
      if (!source->skip()) break;
      read_s += seconds_since(t_read);
      continue;
    }
    localization::LocalizerScan in;
    if (!source->next(in, config.range)) break;
    read_s += seconds_since(t_read);
    const localization::LocalizerStats before = localizer->stats();
    const localization::LocalizerUpdate u = localizer->add_scan(in);
    source->after(u.pose);
    const localization::LocalizerStats& after = localizer->stats();
    if (after.lost_events > before.lost_events) {
      events.push_back({{"event", "lost"}, {"scan", index}});
      relocalising = true;
      relocalising_since = index;
    }
    if (after.relocalised_events > before.relocalised_events) {
      // Inclusive of both ends: a fix on the scan that started the relocalisation took 1.
      nlohmann::json taken = nullptr;
      if (relocalising) taken = index - relocalising_since + 1;
      events.push_back({{"event", "relocalised"}, {"scan", index}, {"scans_taken", taken}});
      relocalising = false;
    }
    scans.emplace_back(index, in.stamp, u);
    if (bar && seconds_since(last_bar) > 0.1) {
      progress(index + 1, log_scans, seconds_since(t0), localization::to_string(u.state));
      last_bar = Clock::now();
    }
  }
  if (bar) {
    progress(log_scans, log_scans, seconds_since(t0),
             scans.empty() ? "" : localization::to_string(scans.back().state));
    std::fputc('\n', stderr);
  }
  source->report_problems("nlocsm localize", o.quiet);
  const double localize_s = seconds_since(t_stream) - read_s;

  std::vector<std::size_t> indices;
  std::vector<Pose2D> poses;
  std::vector<double> stamps, time_us, global_ms;
  std::array<std::size_t, kStates.size()> counts{};
  std::map<std::string, std::size_t> verdicts;
  for (const ScanRecord& s : scans) {
    indices.push_back(s.index);
    poses.push_back(s.pose);
    stamps.push_back(s.stamp);
    time_us.push_back(s.time_us);
    if (s.global_search) global_ms.push_back(s.global_search_ms);
    ++counts[static_cast<std::size_t>(s.state)];
    ++verdicts[std::string(localization::to_string(s.verdict))];
  }
  io::write_indexed_trajectory(fs::path(o.out) / "trajectory.txt", indices, poses);
  io::write_stamped_trajectory(fs::path(o.out) / "trajectory-stamp.txt", stamps, poses);
  write_scans(fs::path(o.out) / "scans.txt", scans);
  bool png_written = false;
  try {
    write_preview(localizer->map(), scans, fs::path(o.out) / "map.png");
    png_written = true;
  } catch (const std::exception& e) {
    std::cerr << "nlocsm localize: no map.png: " << e.what() << "\n";
  }

  const localization::LocalizerStats& st = localizer->stats();
  const double wall = seconds_since(t0);
  const double n = static_cast<double>(scans.size());
  nlohmann::json states = nlohmann::json::object(), shares = nlohmann::json::object();
  for (const LocalizationState s : kStates) {
    const std::string key(localization::to_string(s));
    states[key] = counts[static_cast<std::size_t>(s)];
    shares[key] = n > 0 ? static_cast<double>(counts[static_cast<std::size_t>(s)]) / n : 0.0;
  }
  nlohmann::json global_search_ms = nullptr;
  if (!global_ms.empty()) {
    global_search_ms = {{"p50", percentile(global_ms, 0.5)},
                        {"p99", percentile(global_ms, 0.99)},
                        {"max", *std::max_element(global_ms.begin(), global_ms.end())}};
  }
  nlohmann::json initial_json = nullptr;
  if (initial) initial_json = {initial->x, initial->y, initial->theta};
  const auto path_or_null = [](const std::string& p) {
    return p.empty() ? nlohmann::json(nullptr) : nlohmann::json(p);
  };
  const auto count_of = [&](LocalizationState s) { return counts[static_cast<std::size_t>(s)]; };
  nlohmann::json summary = {
      {"log", log},
      {"map", path_or_null(map_path)},
      {"state", path_or_null(o.state)},
      {"scans", scans.size()},
      {"log_scans", log_scans},
      {"start", o.start},
      {"initial", initial_json},
      {"seconds", wall},
      {"seconds_by_stage",
       {{"rules", rules_s},
        {"map", map_s},
        {"read", read_s},
        {"localize", localize_s},
        {"write", wall - rules_s - map_s - read_s - localize_s}}},
      {"scans_per_second", n / wall},
      {"localize_scans_per_second", localize_s > 0 ? n / localize_s : 0.0},
      {"time_us",
       {{"p50", percentile(time_us, 0.5)},
        {"p90", percentile(time_us, 0.9)},
        {"p99", percentile(time_us, 0.99)}}},
      {"states", states},
      {"shares", shares},
      {"verdicts", verdicts},
      {"events", events},
      {"lost_events", st.lost_events},
      {"relocalised_events", st.relocalised_events},
      {"global_searches", st.global_searches},
      {"global_search_ms", global_search_ms},
      {"stamps_backwards", st.stamps_backwards},
      {"odometry_rejected", st.odometry_rejected},
      {"no_points", st.no_points},
      {"map_cells", {localizer->map().width(), localizer->map().height()}},
      {"png", png_written},
      {"config", o.config.empty() ? std::string("defaults") : o.config}};
  source->describe(summary);
  // Paths need not be UTF-8: replace what is not, rather than fail at the last step.
  std::ofstream(fs::path(o.out) / "summary.json")
      << summary.dump(1, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
  if (!o.quiet) {
    std::fprintf(stderr,
                 "nlocsm localize: %zu scans in %.2f s (%.0f scans/s): tracking %zu, uncertain "
                 "%zu, lost %zu, relocalising %zu; events: lost %zu, relocalised %zu; global "
                 "searches %zu; odometry: %s; outputs in %s\n",
                 scans.size(), wall, n / wall, count_of(LocalizationState::kTracking),
                 count_of(LocalizationState::kUncertain), count_of(LocalizationState::kLost),
                 count_of(LocalizationState::kRelocalising), st.lost_events, st.relocalised_events,
                 st.global_searches, source->odometry_source().c_str(),
                 o.out.c_str());
  }
  return 0;
}

}  // namespace

void add_localize_command(CLI::App& app, int& exit_code) {
  auto opts = std::make_shared<LocalizeOptions>();
  CLI::App* cmd = app.add_subcommand(
      "localize",
      "Localisation of a Carmen log's (plain or gzip) or a ROS 1 bag's scans on a fixed map, "
      "scan by scan: "
      "nlocsm localize MAP.yaml LOG, or nlocsm localize --state F LOG on the map of a state "
      "nlocsm slam --save-state wrote; writes trajectory.txt, trajectory-stamp.txt, scans.txt, "
      "map.png and summary.json into --out");
  // Two positionals rather than a list, for a plain usage line; with --state the first is the
  // LOG.
  auto first = std::make_shared<std::string>(), second = std::make_shared<std::string>();
  cmd->add_option("map", *first, "MAP.yaml (a ROS map_server map); with --state, the LOG");
  cmd->add_option("log", *second,
                  "Carmen log (FLASER / ROBOTLASER1, ODOM, PARAM; plain or gzip) or ROS 1 bag");
  cmd->add_option("--state", opts->state,
                  "Localise on the map of this state (nlocsm slam --save-state) instead of a "
                  "MAP.yaml")
      ->check(CLI::ExistingFile);
  CLI::Option* initial =
      cmd->add_option("--initial", opts->initial,
                      "The robot's pose at the first localised scan, x,y,theta (m, m, rad; map "
                      "frame; --initial=-1,2,0 for a negative x); without it, global localisation");
  cmd->add_option("--start", opts->start,
                  "Localise from the log's scan N (from 0); the scans before are read, not "
                  "localised");
  cmd->add_option("--out,-o", opts->out, "Output folder (default localize-out)");
  cmd->add_option("--config", opts->config, "YAML with any of the parameters of --print-config")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--no-odometry", opts->input.no_odometry,
                "Ignore the log's odometry: predict from the previous motion");
  cmd->add_flag("--print-config", opts->print_config,
                "Print every parameter (the defaults, or --config's) as YAML and exit");
  cmd->add_flag("--quiet,-q", opts->quiet, "No progress bar, no summary line");
  add_bag_options(*cmd, opts->input);
  cmd->callback([opts, first, second, initial, &exit_code] {
    for (const auto& given : {first, second}) {
      if (!given->empty()) opts->inputs.push_back(*given);
    }
    opts->initial_given = initial->count() > 0;
    exit_code = run_localize(*opts);
  });
}

}  // namespace nlocsm::app
