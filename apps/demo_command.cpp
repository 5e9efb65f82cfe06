// nlocsm demo: the corner match of the paper's Figure 14 on a scene built in code.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "commands.hpp"
#include "nlocsm/io/png_writer.hpp"
#include "nlocsm/scan_matcher.hpp"
#include "nlocsm/sim/scenes.hpp"

namespace nlocsm::app {
namespace {

struct DemoOptions {
  std::string out = "nlocsm-demo.png";
  std::string profile = "default";
  unsigned seed = 1;
  int repeats = 200;
};

void print_pose(const char* label, const Pose2D& p) {
  std::printf("  %-8s x = %9.4f cm  y = %9.4f cm  theta = %8.4f deg\n", label, p.x * 100.0,
              p.y * 100.0, p.theta * 180.0 / std::numbers::pi);
}

int run_demo(const DemoOptions& o) {
  const sim::Scene scene = sim::corner_room();
  const Pose2D truth = sim::corner_truth();
  const Pose2D initial = sim::corner_initial();
  std::mt19937_64 rng(o.seed);
  const PointScan scan = scene.world.simulate_scan(truth, sim::LaserModel{}, &rng);

  MatchConfig config = *profile_by_name(o.profile);
  ScanMatcher matcher(scene.grid, config);
  const MatchResult res = matcher.match(scan, initial);
  std::vector<double> times;
  for (int k = 0; k < o.repeats; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    const MatchResult again = matcher.match(scan, initial);
    const auto t1 = std::chrono::steady_clock::now();
    times.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    if (again.pose.x != res.pose.x) throw std::runtime_error("match is not deterministic");
  }
  std::sort(times.begin(), times.end());

  std::printf(
      "nlocsm demo: corner of a 10 m x 16 m room, 5 cm grid, %zu-point scan "
      "(noise 0.5 mm), %s profile\n",
      res.points_used, o.profile.c_str());
  print_pose("initial", initial);
  print_pose("coarse", res.coarse_pose);
  print_pose("final", res.pose);
  print_pose("truth", truth);
  const double err_t = std::hypot(res.pose.x - truth.x, res.pose.y - truth.y);
  const double err_r = std::abs(normalize_angle(res.pose.theta - truth.theta));
  std::printf("  error    %.4f mm, %.5f deg; status %s, score %.4f, %d Gauss-Newton steps\n",
              err_t * 1000.0, err_r * 180.0 / std::numbers::pi,
              std::string(to_string(res.status)).c_str(), res.score, res.iterations);
  if (!times.empty()) {
    std::printf("  time     %.1f us median over %d matches (the match alone)\n",
                times[times.size() / 2], o.repeats);
  }

  if (!o.out.empty()) {
    // The 6 m x 6 m around the sensor, 6 pixels per 5 cm cell: the 9 cm offset shows.
    constexpr int kScale = 6;
    const auto c = scene.grid.world_to_cell({truth.x, truth.y});
    const ProbabilityGrid view = scene.grid.submap({c->i - 80, c->j - 60}, 120, 120);
    io::RgbImage img = io::render_grid(view, kScale);
    io::draw_scan(img, view, kScale, scan, initial, {230, 40, 40}, 3);
    io::draw_pose(img, view, kScale, initial, {230, 40, 40});
    io::draw_scan(img, view, kScale, scan, res.pose, {20, 90, 230}, 3);
    io::draw_pose(img, view, kScale, res.pose, {20, 90, 230});
    io::write_png(o.out, img);
    std::printf(
        "  picture  %s (6 m x 6 m at the corner; red: scan at the initial pose, blue: at "
        "the matched pose)\n",
        o.out.c_str());
  }
  return res.status == MatchStatus::kOk ? 0 : 1;
}

}  // namespace

void add_demo_command(CLI::App& app, int& exit_code) {
  auto opts = std::make_shared<DemoOptions>();
  CLI::App* cmd = app.add_subcommand(
      "demo",
      "Match a simulated scan in the corner of a 10 m x 16 m room (the paper's Figure 14) "
      "and write a picture of the scan at the initial and the matched pose");
  cmd->add_option("--out,-o", opts->out, "PNG to write ('' for none)");
  cmd->add_option("--profile", opts->profile, "default or paper")
      ->check(CLI::IsMember({"default", "paper"}));
  cmd->add_option("--seed", opts->seed, "Seed of the range noise");
  cmd->add_option("--repeats", opts->repeats, "Matches timed for the median")
      ->check(CLI::Range(0, 1000000));
  cmd->callback([opts, &exit_code] { exit_code = run_demo(*opts); });
}

}  // namespace nlocsm::app
