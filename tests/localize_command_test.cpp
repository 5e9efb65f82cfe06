// `nlocsm localize` as a user runs it: a map (a map_server pair, or a state nlocsm slam saved)
// and a Carmen log in; trajectory, per-scan table, picture and summary out; bad options and
// inputs refused with a message.
//
// The map is the synthetic office floor itself at 5 cm (walls on cell centres), so that the
// map frame is the simulation's and the log's true poses are the answer. Range noise is 1 cm,
// a tenth of a cell's width: a match accepted on this map lands within a cell or two of the
// truth, hence the tolerances 10 cm (two cells) and 2 degrees (at 15 m, 2 degrees moves a
// point half a metre: well beyond what a scan that fits its walls allows).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "nlocsm/io/localizer_config_io.hpp"
#include "nlocsm/io/map_io.hpp"
#include "synthetic_carmen_log.hpp"
#include "test_support.hpp"

namespace nlocsm {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::Output;
using testing::slurp;

constexpr double kTranslationTolerance = 0.10;                   // m: two cells
constexpr double kRotationTolerance = 2.0 * testing::kPi / 180;  // rad
constexpr std::uint64_t kSeed = 11;

// A row of trajectory.txt or scans.txt: its words.
using Row = std::vector<std::string>;

std::vector<Row> read_rows(const fs::path& p, bool skip_comments = true) {
  std::vector<Row> rows;
  std::ifstream in(p);
  for (std::string line; std::getline(in, line);) {
    if (skip_comments && line.rfind('#', 0) == 0) continue;
    std::istringstream f(line);
    Row row;
    for (std::string w; f >> w;) row.push_back(w);
    rows.push_back(row);
  }
  return rows;
}

std::string str(const Pose2D& p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.4f, %.4f, %.2f deg)", p.x, p.y, p.theta * 180 / testing::kPi);
  return buf;
}

Pose2D pose_of(const Row& row) {
  return {std::stod(row.at(1)), std::stod(row.at(2)), std::stod(row.at(3))};
}

class LocalizeCommand : public ::testing::Test {
 protected:
  // One folder per test: CTest runs the tests of this file in parallel processes.
  fs::path dir = fs::temp_directory_path() /
                 ("nlocsm_localize_" +
                  std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
  testing::SyntheticLog log = testing::make_log(testing::OdometryStyle::kOdomChain, kSeed);
  fs::path map_yaml, log_path;

  void SetUp() override {
    std::printf("synthetic log seed %llu\n", static_cast<unsigned long long>(kSeed));
    fs::remove_all(dir);
    fs::create_directories(dir);
    // Cell centres on the integer coordinates of the floor's walls.
    const ProbabilityGrid office = testing::building().rasterize(0.05, {-1.025, -1.025}, 521, 321);
    map_yaml = dir / "office.yaml";
    io::save_map(office, map_yaml);
    log_path = write("run.log", log.text);
  }
  void TearDown() override { fs::remove_all(dir); }

  // Runs nlocsm with `args`; standard error captured (a file: no progress bar).
  Output run(const std::string& args) const { return testing::run_cli(dir, args); }

  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path p = dir / name;
    std::ofstream(p) << text;
    return p;
  }

  std::string pose_arg(const Pose2D& p) const {
    char buf[128];
    std::snprintf(buf, sizeof buf, "--initial=%.9g,%.9g,%.9g", p.x, p.y, p.theta);
    return buf;
  }

  // Every localised scan in the state "tracking" lies within the tolerances of the truth
  // (`to_frame` maps the simulation's frame into the map's); returns how many were tracking.
  int expect_tracking_near_truth(const fs::path& out, const Pose2D& to_frame = {}) const {
    const auto scans = read_rows(out / "scans.txt");
    int tracking = 0;
    for (const Row& r : scans) {
      const std::size_t index = std::stoul(r.at(0));
      if (r.at(5) != "tracking") continue;
      ++tracking;
      const Pose2D truth = (to_frame * log.truth.at(index)).normalized();
      const Pose2D got{std::stod(r.at(2)), std::stod(r.at(3)), std::stod(r.at(4))};
      EXPECT_LT(testing::translation_error(got, truth), kTranslationTolerance)
          << "scan " << index << ": " << str(got) << " truth " << str(truth);
      EXPECT_LT(testing::rotation_error(got, truth), kRotationTolerance)
          << "scan " << index << ": " << str(got) << " truth " << str(truth);
    }
    return tracking;
  }
};

// The summary's state counts: each state named, summing to the scans, shares their fractions.
void expect_consistent_counts(const json& s) {
  std::size_t total = 0;
  double shares = 0.0;
  for (const char* state : {"tracking", "uncertain", "lost", "relocalising"}) {
    ASSERT_TRUE(s["states"].contains(state)) << state;
    const auto n = s["states"][state].get<std::size_t>();
    total += n;
    shares += s["shares"][state].get<double>();
    EXPECT_NEAR(s["shares"][state].get<double>(), static_cast<double>(n) / s["scans"].get<double>(),
                1e-12)
        << state;
  }
  EXPECT_EQ(total, s["scans"].get<std::size_t>());
  EXPECT_NEAR(shares, 1.0, 1e-9);
  int lost = 0, relocalised = 0;
  for (const json& e : s["events"]) {
    if (e["event"] == "lost") ++lost;
    if (e["event"] == "relocalised") ++relocalised;
  }
  EXPECT_EQ(lost, s["lost_events"].get<int>());
  EXPECT_EQ(relocalised, s["relocalised_events"].get<int>());
}

TEST_F(LocalizeCommand, FromAGivenPoseTracksAndWritesEveryOutput) {
  const fs::path out = dir / "out";
  const Output o = run("localize " + map_yaml.string() + " " + log_path.string() + " " +
                       pose_arg(log.truth.front()) + " --out " + out.string());
  ASSERT_EQ(o.code, 0) << o.err;
  const std::size_t n = log.truth.size();
  // The one-line summary, no progress bar (standard error is not a terminal).
  EXPECT_NE(o.err.find("nlocsm localize: " + std::to_string(n) + " scans"), std::string::npos)
      << o.err;
  EXPECT_EQ(o.err.find('\r'), std::string::npos);

  const auto traj = read_rows(out / "trajectory.txt");
  ASSERT_EQ(traj.size(), n);
  for (std::size_t k = 0; k < n; ++k) {
    ASSERT_EQ(traj[k].size(), 4u);
    EXPECT_EQ(traj[k][0], std::to_string(k));
  }
  const auto stamped = read_rows(out / "trajectory-stamp.txt");
  ASSERT_EQ(stamped.size(), n);
  for (std::size_t k = 0; k < n; ++k) {
    EXPECT_NEAR(std::stod(stamped[k][0]), static_cast<double>(k) + 0.5, 1e-6);  // the log's
    EXPECT_EQ(pose_of(stamped[k]).x, pose_of(traj[k]).x);
  }
  const auto all_lines = read_rows(out / "scans.txt", false);
  ASSERT_FALSE(all_lines.empty());
  EXPECT_EQ(all_lines.front().at(0), "#");
  const auto scans = read_rows(out / "scans.txt");
  ASSERT_EQ(scans.size(), n);
  for (std::size_t k = 0; k < n; ++k) {
    ASSERT_EQ(scans[k].size(), 12u) << k;
    EXPECT_EQ(scans[k][0], traj[k][0]);
  }
  // A tracked pose from a known start: every scan of a clean log on its own map should be
  // tracking; leave a few for the turns on the spot in front of a single wall.
  const int tracking = expect_tracking_near_truth(out);
  EXPECT_GE(tracking, static_cast<int>(0.9 * static_cast<double>(n)));

  const std::string png = slurp(out / "map.png");
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png.substr(1, 3), "PNG");

  const json s = json::parse(slurp(out / "summary.json"));
  EXPECT_EQ(s["scans"], n);
  EXPECT_EQ(s["start"], 0);
  EXPECT_EQ(s["map"], map_yaml.string());
  EXPECT_TRUE(s["state"].is_null());
  ASSERT_EQ(s["initial"].size(), 3u);
  EXPECT_NEAR(s["initial"][0].get<double>(), log.truth.front().x, 1e-6);
  EXPECT_EQ(s["config"], "defaults");
  EXPECT_EQ(s["odometry"], "ODOM chain");
  EXPECT_EQ(s["bad_lines"], 0);
  EXPECT_EQ(s["states"]["tracking"], tracking);
  expect_consistent_counts(s);
  EXPECT_GT(s["scans_per_second"].get<double>(), 0.0);
  EXPECT_GE(s["localize_scans_per_second"].get<double>(), s["scans_per_second"].get<double>());
  EXPECT_LE(s["time_us"]["p50"].get<double>(), s["time_us"]["p90"].get<double>());
  EXPECT_LE(s["time_us"]["p90"].get<double>(), s["time_us"]["p99"].get<double>());
  double stages = 0.0;
  for (const auto& [k, v] : s["seconds_by_stage"].items()) {
    EXPECT_GE(v.get<double>(), 0.0) << k;
    stages += v.get<double>();
  }
  EXPECT_NEAR(stages, s["seconds"].get<double>(), 1e-6);
}

TEST_F(LocalizeCommand, StartSkipsScansAndKeepsTheLogsIndices) {
  const std::size_t start = 40;
  const fs::path out = dir / "out";
  const Output o =
      run("localize " + map_yaml.string() + " " + log_path.string() + " --start " +
          std::to_string(start) + " " + pose_arg(log.truth[start]) + " -q --out " + out.string());
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_TRUE(o.err.empty()) << o.err;  // -q
  const auto traj = read_rows(out / "trajectory.txt");
  ASSERT_EQ(traj.size(), log.truth.size() - start);
  for (std::size_t k = 0; k < traj.size(); ++k) EXPECT_EQ(traj[k][0], std::to_string(start + k));
  const auto scans = read_rows(out / "scans.txt");
  ASSERT_EQ(scans.size(), traj.size());
  EXPECT_EQ(scans.front()[0], std::to_string(start));
  // The stamps are those of the log's scans start, start + 1, ...
  EXPECT_NEAR(std::stod(read_rows(out / "trajectory-stamp.txt").front()[0]),
              static_cast<double>(start) + 0.5, 1e-6);
  // Truth looked up by the log's index: an off-by-start would put every pose metres off.
  const int tracking = expect_tracking_near_truth(out);
  EXPECT_GE(tracking, static_cast<int>(0.9 * static_cast<double>(traj.size())));
  const json s = json::parse(slurp(out / "summary.json"));
  EXPECT_EQ(s["start"], start);
  EXPECT_EQ(s["scans"], traj.size());
  EXPECT_EQ(s["log_scans"], log.truth.size());
  expect_consistent_counts(s);

  // Past the end: refused.
  const Output past =
      run("localize " + map_yaml.string() + " " + log_path.string() + " --start " +
          std::to_string(log.truth.size()) + " -q --out " + (dir / "past").string());
  EXPECT_NE(past.code, 0);
  EXPECT_NE(past.err.find("--start"), std::string::npos) << past.err;
}

TEST_F(LocalizeCommand, GlobalStartFindsThePoseAndEndsTracking) {
  const fs::path out = dir / "out";
  const Output o =
      run("localize " + map_yaml.string() + " " + log_path.string() + " -q --out " + out.string());
  ASSERT_EQ(o.code, 0) << o.err;
  const auto scans = read_rows(out / "scans.txt");
  ASSERT_EQ(scans.size(), log.truth.size());
  EXPECT_EQ(scans.back().at(5), "tracking");
  // No tracked pose anywhere but at the truth (a wrong fix in the floor's repeated offices
  // would be tracked metres away).
  const int tracking = expect_tracking_near_truth(out);
  EXPECT_GE(tracking, static_cast<int>(0.5 * static_cast<double>(scans.size())));
  const json s = json::parse(slurp(out / "summary.json"));
  EXPECT_TRUE(s["initial"].is_null());
  EXPECT_GE(s["global_searches"].get<int>(), 1);
  ASSERT_TRUE(s["global_search_ms"].is_object());
  EXPECT_LE(s["global_search_ms"]["p50"].get<double>(), s["global_search_ms"]["p99"].get<double>());
  EXPECT_LE(s["global_search_ms"]["p99"].get<double>(), s["global_search_ms"]["max"].get<double>());
  expect_consistent_counts(s);
  // The first event is the fix, counted from the first scan: a hypothesis is declared after
  // global.confirm_scans accepted matches in a row, so it takes at least that many scans.
  ASSERT_FALSE(s["events"].empty());
  const json& fix = s["events"][0];
  EXPECT_EQ(fix["event"], "relocalised");
  const int confirm = localization::LocalizerConfig{}.global.confirm_scans;
  EXPECT_GE(fix["scans_taken"].get<int>(), confirm);
  EXPECT_EQ(fix["scan"].get<int>(), fix["scans_taken"].get<int>() - 1);
  // Before the fix no scan is tracking; the fix scan is.
  const int at = fix["scan"].get<int>();
  for (int k = 0; k < at; ++k) EXPECT_NE(scans[static_cast<std::size_t>(k)][5], "tracking") << k;
  EXPECT_EQ(scans[static_cast<std::size_t>(at)][5], "tracking");
}

TEST_F(LocalizeCommand, StateSavedByNlocsmSlamIsAMap) {
  const fs::path state = dir / "office.state";
  const Output slam = run("slam " + log_path.string() + " -q --save-state " + state.string() +
                          " --out " + (dir / "slam").string());
  ASSERT_EQ(slam.code, 0) << slam.err;
  const fs::path out = dir / "out";
  // The SLAM map's frame: the first scan's pose is its origin.
  const Output o = run("localize --state " + state.string() + " " + log_path.string() +
                       " --initial 0,0,0 -q --out " + out.string());
  ASSERT_EQ(o.code, 0) << o.err;
  const json s = json::parse(slurp(out / "summary.json"));
  EXPECT_EQ(s["state"], state.string());
  EXPECT_TRUE(s["map"].is_null());
  expect_consistent_counts(s);
  // The SLAM map is off the truth by its own drift (within a cell or two of the walls, as
  // slam_command_test checks): compare with the SLAM trajectory, in the same frame, instead.
  const auto slam_traj = read_rows(dir / "slam" / "trajectory.txt");
  const auto scans = read_rows(out / "scans.txt");
  ASSERT_EQ(scans.size(), slam_traj.size());
  int tracking = 0;
  for (std::size_t k = 0; k < scans.size(); ++k) {
    if (scans[k][5] != "tracking") continue;
    ++tracking;
    const Pose2D got{std::stod(scans[k][2]), std::stod(scans[k][3]), std::stod(scans[k][4])};
    const Pose2D slam_pose = pose_of(slam_traj[k]);
    EXPECT_LT(testing::translation_error(got, slam_pose), kTranslationTolerance) << k;
    EXPECT_LT(testing::rotation_error(got, slam_pose), kRotationTolerance) << k;
  }
  EXPECT_GE(tracking, static_cast<int>(0.9 * static_cast<double>(scans.size())));
}

TEST_F(LocalizeCommand, ConfigIsReadAndUnknownKeysAreNamed) {
  const fs::path cfg =
      write("c.yaml", "tracking:\n  min_score: 0.4\nglobal:\n  confirm_scans: 5\n");
  const fs::path dumped = dir / "dumped.yaml";
  ASSERT_EQ(run("localize --config " + cfg.string() + " --print-config > " + dumped.string()).code,
            0);
  const localization::LocalizerConfig c = io::read_localizer_config(dumped);
  EXPECT_EQ(c.tracking.min_score, 0.4);
  EXPECT_EQ(c.global.confirm_scans, 5);

  // And the run uses it: with standard deviations no match reaches, every accepted match is a
  // loose fit (the pose taken, the state uncertain), whose verdict is one word of scans.txt.
  const fs::path strict = write("strict.yaml", "tracking:\n  max_translation_sigma_m: 1e-6\n");
  const fs::path out = dir / "strict";
  const Output o = run("localize " + map_yaml.string() + " " + log_path.string() + " " +
                       pose_arg(log.truth.front()) + " -q --config " + strict.string() + " --out " +
                       out.string());
  ASSERT_EQ(o.code, 0) << o.err;
  const json s = json::parse(slurp(out / "summary.json"));
  EXPECT_EQ(s["config"], strict.string());
  EXPECT_GT(s["states"]["uncertain"].get<int>(), 0);
  EXPECT_GT(s["verdicts"].value("loose_fit", 0), 0);
  std::size_t verdicts = 0;
  for (const auto& [k, v] : s["verdicts"].items()) verdicts += v.get<std::size_t>();
  EXPECT_EQ(verdicts, s["scans"].get<std::size_t>());
  int loose = 0;
  for (const Row& r : read_rows(out / "scans.txt")) {
    ASSERT_EQ(r.size(), 12u);
    if (r[6] == "loose_fit") ++loose;
  }
  EXPECT_EQ(loose, s["verdicts"].value("loose_fit", 0));

  const Output bad =
      run("localize " + map_yaml.string() + " " + log_path.string() + " -q --config " +
          write("bad.yaml", "tracking:\n  min_scroe: 0.4\n").string() + " --out " +
          (dir / "o").string());
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.err.find("tracking.min_scroe"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir / "o"));
}

TEST_F(LocalizeCommand, MapAndStateTogetherAreRefused) {
  // Any existing file passes --state's own check: the refusal comes before it is read.
  Output o = run("localize " + map_yaml.string() + " " + log_path.string() + " --state " +
                 log_path.string() + " -q --out " + (dir / "o").string());
  EXPECT_NE(o.code, 0);
  EXPECT_NE(o.err.find("not both"), std::string::npos) << o.err;
  // And neither: a LOG alone.
  o = run("localize " + log_path.string() + " -q --out " + (dir / "o").string());
  EXPECT_NE(o.code, 0);
  EXPECT_NE(o.err.find("MAP.yaml"), std::string::npos) << o.err;
  EXPECT_FALSE(fs::exists(dir / "o"));
}

TEST_F(LocalizeCommand, BadInputIsRefusedWithAMessage) {
  const fs::path out = dir / "o";
  // A missing log, named; nothing written.
  const fs::path missing = dir / "missing.log";
  Output o =
      run("localize " + map_yaml.string() + " " + missing.string() + " -q --out " + out.string());
  EXPECT_EQ(o.code, 1);
  EXPECT_NE(o.err.find("missing.log"), std::string::npos) << o.err;
  EXPECT_FALSE(fs::exists(out));
  // A missing map, named.
  o = run("localize " + (dir / "nomap.yaml").string() + " " + log_path.string() + " -q --out " +
          out.string());
  EXPECT_EQ(o.code, 1);
  EXPECT_NE(o.err.find("nomap.yaml"), std::string::npos) << o.err;
  // A map with no wall: the localizer's refusal, with the map's name.
  const ProbabilityGrid blank(0.05, {0.0, 0.0}, 50, 50, 0.1);
  io::save_map(blank, dir / "blank.yaml");
  o = run("localize " + (dir / "blank.yaml").string() + " " + log_path.string() + " -q --out " +
          out.string());
  EXPECT_EQ(o.code, 1);
  EXPECT_NE(o.err.find("blank.yaml"), std::string::npos) << o.err;
  // A log with no scan.
  o = run("localize " + map_yaml.string() + " " + write("empty.log", "no scans\n").string() +
          " -q --out " + out.string());
  EXPECT_EQ(o.code, 1);
  EXPECT_NE(o.err.find("no FLASER"), std::string::npos) << o.err;
  // --initial: not three finite numbers.
  for (const char* initial :
       {"1,2", "1,2,3,4", "1,2,nan", "1,inf,0", "a,b,c", "1,,2", "", "1 2 3"}) {
    SCOPED_TRACE(initial);
    o = run("localize " + map_yaml.string() + " " + log_path.string() + " --initial='" + initial +
            "' -q --out " + out.string());
    EXPECT_EQ(o.code, 1);
    EXPECT_NE(o.err.find("--initial"), std::string::npos) << o.err;
  }
  // Negative and signed numbers are numbers.
  o = run("localize " + map_yaml.string() + " " + log_path.string() +
          " --initial=-1.5,+2,-0.25 --start " + std::to_string(log.truth.size()) + " -q --out " +
          out.string());
  EXPECT_NE(o.err.find("--start"), std::string::npos) << o.err;  // past the initial's check
  EXPECT_EQ(o.err.find("--initial"), std::string::npos) << o.err;
}

TEST_F(LocalizeCommand, BadLinesAreReportedAndSkipped) {
  std::istringstream in(log.text);
  std::ostringstream text;
  int line_no = 0, broken_at = 0, flasers = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    if (line.rfind("FLASER ", 0) == 0 && ++flasers == 20) {
      text << "FLASER 180 1.0 2.0 oops\n";
      broken_at = line_no;
      ++line_no;
    }
    text << line << "\n";
  }
  const fs::path p = write("broken.log", text.str());
  const fs::path out = dir / "out";
  const Output o = run("localize " + map_yaml.string() + " " + p.string() + " " +
                       pose_arg(log.truth.front()) + " --out " + out.string());
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_NE(o.err.find("nlocsm localize: " + p.string() + ":" + std::to_string(broken_at) + ":"),
            std::string::npos)
      << o.err;
  const json s = json::parse(slurp(out / "summary.json"));
  EXPECT_EQ(s["bad_lines"], 1);
  EXPECT_EQ(s["scans"], log.truth.size());
  // Indices count the log's scans, not its lines: the truth still matches.
  expect_tracking_near_truth(out);
}

}  // namespace
}  // namespace nlocsm
