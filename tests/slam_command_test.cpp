// `nlocsm slam` as a user runs it: a Carmen log in (plain or gzip), trajectory, map, picture and
// summary out; bad lines reported and skipped; bad options refused with a message.

#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "nlocsm/io/map_io.hpp"
#include "nlocsm/io/slam_config_io.hpp"
#include "synthetic_carmen_log.hpp"
#include "test_support.hpp"

namespace nlocsm {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::Output;
using testing::read_table;
using testing::slurp;

class SlamCommand : public ::testing::Test {
 protected:
  // One folder per test: CTest runs the tests of this file in parallel processes.
  fs::path dir = fs::temp_directory_path() /
                 ("nlocsm_slam_" +
                  std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
  testing::SyntheticLog log = testing::make_log(testing::OdometryStyle::kOdomChain, 11);

  void SetUp() override {
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }

  // Runs nlocsm with `args`; standard error captured (standard error is a file: no progress bar).
  Output run(const std::string& args) const { return testing::run_cli(dir, args); }

  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path p = dir / name;
    std::ofstream(p) << text;
    return p;
  }

  fs::path write_gzip(const std::string& name, const std::string& text) const {
    const fs::path p = dir / name;
    gzFile f = gzopen(p.c_str(), "wb");
    EXPECT_NE(f, nullptr);
    EXPECT_EQ(gzwrite(f, text.data(), static_cast<unsigned>(text.size())),
              static_cast<int>(text.size()));
    gzclose(f);
    return p;
  }
};

TEST_F(SlamCommand, GzipLogGivesEveryOutput) {
  const fs::path gz = write_gzip("run.log.gz", log.text);
  const Output o = run("slam " + gz.string() + " --out " + (dir / "out").string());
  ASSERT_EQ(o.code, 0) << o.err;
  // The one-line summary, no progress bar (standard error is not a terminal).
  EXPECT_NE(o.err.find("nlocsm slam: " + std::to_string(log.truth.size()) + " scans"),
            std::string::npos)
      << o.err;
  EXPECT_EQ(o.err.find('\r'), std::string::npos);

  const auto traj = read_table(dir / "out" / "trajectory.txt");
  ASSERT_EQ(traj.size(), log.truth.size());
  for (std::size_t k = 0; k < traj.size(); ++k) {
    ASSERT_EQ(traj[k].size(), 4u);
    EXPECT_EQ(traj[k][0], static_cast<double>(k));
  }

  // The map, read back as nlocsm match reads maps: the walls the robot saw are occupied where
  // the truth puts them, in the map frame (the first scan's pose is its origin).
  const ProbabilityGrid map = io::load_map(dir / "out" / "map.yaml");
  const Pose2D to_map = log.truth.front().inverse();
  int occupied = 0, checked = 0;
  const sim::PolygonWorld world = testing::building();
  for (const auto& wall : world.walls()) {
    for (double t = 0.1; t < 0.9; t += 0.1) {
      const Eigen::Vector2d w = wall.a + t * (wall.b - wall.a);
      const Eigen::Vector2d m = to_map.transform(w);
      const auto cell = map.world_to_cell(m);
      if (!cell || std::abs(map.probability(*cell) - 0.5) < 0.05) continue;  // never seen
      const CellIndex c = *cell;
      ++checked;
      // Within a cell of the wall (drift is under a few cells; see slam_front_end_test).
      double best = 0.0;
      for (int dj = -2; dj <= 2; ++dj) {
        for (int di = -2; di <= 2; ++di) {
          const CellIndex n{c.i + di, c.j + dj};
          if (map.contains(n)) best = std::max(best, static_cast<double>(map.probability(n)));
        }
      }
      if (best > 0.5) ++occupied;
    }
  }
  EXPECT_GT(checked, 100);
  EXPECT_GT(occupied, 0.9 * checked) << occupied << " of " << checked;

  const std::string png = slurp(dir / "out" / "map.png");
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png.substr(1, 3), "PNG");

  const json s = json::parse(slurp(dir / "out" / "summary.json"));
  EXPECT_EQ(s["scans"], log.truth.size());
  EXPECT_GT(s["scans_per_second"].get<double>(), 0.0);
  EXPECT_GT(s["real_time_factor"].get<double>(), 0.0);
  EXPECT_LE(s["match_us"]["p50"].get<double>(), s["match_us"]["p90"].get<double>());
  EXPECT_LE(s["match_us"]["p90"].get<double>(), s["match_us"]["p99"].get<double>());
  EXPECT_EQ(s["per_scan"].size(), log.truth.size());
  int total = 0;
  for (const auto& [k, v] : s["outcomes"].items()) total += v.get<int>();
  EXPECT_EQ(total, static_cast<int>(log.truth.size()));
  EXPECT_EQ(s["failed"], 0);
  EXPECT_EQ(s["degenerate"], s["outcomes"].value("degenerate", 0));
  EXPECT_EQ(s["odometry"], "ODOM chain");
  EXPECT_EQ(s["bad_lines"], 0);
  // The log's time span: scans 0.5 s .. n - 0.5 s.
  EXPECT_NEAR(s["log_span_seconds"].get<double>(), static_cast<double>(log.truth.size() - 1), 1e-6);
}

TEST_F(SlamCommand, PlainAndGzipGiveTheSameTrajectory) {
  const fs::path plain = write("run.log", log.text), gz = write_gzip("run.log.gz", log.text);
  ASSERT_EQ(run("slam " + plain.string() + " -q --out " + (dir / "a").string()).code, 0);
  ASSERT_EQ(run("slam " + gz.string() + " -q --out " + (dir / "b").string()).code, 0);
  EXPECT_EQ(slurp(dir / "a" / "trajectory.txt"), slurp(dir / "b" / "trajectory.txt"));
}

TEST_F(SlamCommand, BadLinesAreReportedWithTheirNumberAndSkipped) {
  std::istringstream in(log.text);
  std::ostringstream out;
  int line_no = 0, broken_at = 0, flasers = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    if (line.rfind("FLASER ", 0) == 0 && ++flasers == 20) {
      out << "FLASER 180 1.0 2.0 oops\n";  // truncated, with a word among the numbers
      broken_at = line_no;
      ++line_no;
    }
    out << line << "\n";
  }
  const fs::path p = write("broken.log", out.str());
  const Output o = run("slam " + p.string() + " --out " + (dir / "out").string());
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_NE(o.err.find(p.string() + ":" + std::to_string(broken_at) + ":"), std::string::npos)
      << o.err;
  const json s = json::parse(slurp(dir / "out" / "summary.json"));
  EXPECT_EQ(s["bad_lines"], 1);
  EXPECT_EQ(s["scans"], log.truth.size());  // every good scan kept
}

TEST_F(SlamCommand, NoOdometryFlagIsHonoured) {
  const fs::path p = write("run.log", log.text);
  ASSERT_EQ(run("slam " + p.string() + " -q --no-odometry --out " + (dir / "out").string()).code,
            0);
  const json s = json::parse(slurp(dir / "out" / "summary.json"));
  EXPECT_EQ(s["odometry"], "not used");
}

TEST_F(SlamCommand, LoopClosureIsReportedAndCanBeTurnedOff) {
  const fs::path p = write("run.log", log.text);
  ASSERT_EQ(run("slam " + p.string() + " -q --out " + (dir / "on").string()).code, 0);
  const json on = json::parse(slurp(dir / "on" / "summary.json"));
  const json& lc = on["loop_closure"];
  const json& be = on["back_end"];
  EXPECT_TRUE(lc["enabled"].get<bool>());
  // Every field the README names, consistent with each other.
  for (const char* key : {"searches", "wide_searches", "found", "accepted", "rejected",
                          "down_weighted", "budget_skips", "search_seconds"}) {
    EXPECT_TRUE(lc.contains(key)) << key;
  }
  for (const char* key :
       {"nodes_received", "nodes_refused", "max_nodes_waiting", "max_seconds_behind",
        "worker_seconds", "wait_seconds", "submaps", "trimmed_submaps", "trimmed_nodes",
        "graph_nodes", "graph_edges", "optimisations", "global_optimisations",
        "largest_optimisation_nodes", "optimisation_seconds", "final_optimisation_seconds",
        "error"}) {
    EXPECT_TRUE(be.contains(key)) << key;
  }
  EXPECT_EQ(lc["found"].get<int>(), lc["accepted"].get<int>() + lc["rejected"].get<int>());
  EXPECT_GE(be["optimisations"].get<int>(), 1);
  // Every node reached the graph (none refused, none trimmed on one pass of a small floor),
  // with a node for each of its submaps.
  EXPECT_EQ(be["nodes_received"].get<std::size_t>(), on["nodes"].get<std::size_t>());
  EXPECT_EQ(be["nodes_refused"].get<std::size_t>(), 0u);
  EXPECT_EQ(be["graph_nodes"].get<std::size_t>(),
            on["nodes"].get<std::size_t>() + be["submaps"].get<std::size_t>());
  EXPECT_EQ(read_table(dir / "on" / "trajectory.txt").size(), log.truth.size());

  ASSERT_EQ(run("slam " + p.string() + " -q --no-loop-closure --out " + (dir / "off").string())
                .code,
            0);
  const json off = json::parse(slurp(dir / "off" / "summary.json"));
  EXPECT_FALSE(off["loop_closure"]["enabled"].get<bool>());
  EXPECT_EQ(off["loop_closure"]["searches"].get<int>(), 0);
}

TEST_F(SlamCommand, QuietPrintsNothing) {
  const fs::path p = write("run.log", log.text);
  const Output o = run("slam " + p.string() + " -q --out " + (dir / "out").string());
  ASSERT_EQ(o.code, 0);
  EXPECT_TRUE(o.err.empty()) << o.err;
}

TEST_F(SlamCommand, ConfigRoundTripsThroughPrintConfig) {
  const fs::path cfg =
      write("c.yaml", "grid:\n  resolution_m: 0.1\nsubmaps:\n  nodes_per_submap: 7\n");
  const fs::path dumped = dir / "dumped.yaml";
  ASSERT_EQ(run("slam --config " + cfg.string() + " --print-config > " + dumped.string()).code, 0);
  const slam::SlamConfig c = io::read_slam_config(dumped);
  EXPECT_EQ(c.grid.resolution_m, 0.1);
  EXPECT_EQ(c.submaps.nodes_per_submap, 7);
  // And the run uses it: the map's cells are 10 cm.
  const fs::path p = write("run.log", log.text);
  ASSERT_EQ(run("slam " + p.string() + " -q --config " + cfg.string() + " --out " +
                (dir / "out").string())
                .code,
            0);
  EXPECT_NEAR(io::load_map(dir / "out" / "map.yaml").resolution(), 0.1, 1e-9);
}

TEST_F(SlamCommand, BadInputIsRefusedWithAMessage) {
  Output o = run("slam " + (dir / "missing.log").string() + " -q");
  EXPECT_NE(o.code, 0);
  EXPECT_NE(o.err.find("missing.log"), std::string::npos) << o.err;

  o = run("slam " + write("empty.log", "just text\nno scans here\n").string() + " -q --out " +
          (dir / "o1").string());
  EXPECT_NE(o.code, 0);
  EXPECT_NE(o.err.find("no FLASER"), std::string::npos) << o.err;

  o = run("slam " + write("run.log", log.text).string() + " -q --config " +
          write("bad.yaml", "grid:\n  resolutoin_m: 0.1\n").string());
  EXPECT_NE(o.code, 0);
  EXPECT_NE(o.err.find("grid.resolutoin_m"), std::string::npos) << o.err;

  o = run("slam " + write("run2.log", log.text).string() + " -q --config " +
          write("bad2.yaml", "grid:\n  hit_probability: 0.2\n").string());
  EXPECT_NE(o.code, 0);
  EXPECT_NE(o.err.find("hit_probability"), std::string::npos) << o.err;

  // A gzip file cut halfway: the lines before the cut are used, the cut is reported.
  const fs::path gz = write_gzip("full.log.gz", log.text);
  const std::string bytes = slurp(gz);
  const fs::path cut = write("cut.log.gz", bytes.substr(0, bytes.size() / 2));
  o = run("slam " + cut.string() + " --out " + (dir / "o2").string());
  EXPECT_EQ(o.code, 0) << o.err;
  EXPECT_NE(o.err.find("cut.log.gz"), std::string::npos) << o.err;
}

// The shared real logs, when present: the corrected poses replaced by garbage give the same
// trajectory byte for byte (the first 3000 lines of each, to keep the test short).
TEST_F(SlamCommand, RealLogsWithGarbagePosesGiveTheIdenticalTrajectory) {
  const fs::path datasets = fs::path(NLOCSM_SHARED_DIR) / "datasets";
  int tested = 0;
  for (const char* name : {"intel-corrected.log.gz", "aces-corrected.log.gz"}) {
    if (!fs::exists(datasets / name)) continue;
    gzFile f = gzopen((datasets / name).c_str(), "rb");
    ASSERT_NE(f, nullptr);
    std::ostringstream real, garbled;
    garbled.precision(9);
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> junk(-1e4, 1e4);
    char buf[1 << 16];
    for (int k = 0; k < 3000 && gzgets(f, buf, sizeof buf); ++k) {
      const std::string line = buf;
      real << line;
      if (line.rfind("FLASER ", 0) != 0) {
        garbled << line;
        continue;
      }
      std::istringstream in(line);
      std::vector<std::string> tok;
      for (std::string t; in >> t;) tok.push_back(t);
      const std::size_t n = std::stoul(tok[1]);
      for (std::size_t i = 2 + n; i < 5 + n; ++i) {
        const double v = junk(rng);
        tok[i] = v > 5e3 ? std::string(v > 7.5e3 ? "nan" : "garbage") : std::to_string(v);
      }
      for (std::size_t i = 0; i < tok.size(); ++i) garbled << (i ? " " : "") << tok[i];
      garbled << "\n";
    }
    gzclose(f);
    ASSERT_NE(real.str(), garbled.str());
    const fs::path a = write("real.log", real.str()), b = write("garbled.log", garbled.str());
    ASSERT_EQ(run("slam " + a.string() + " -q --out " + (dir / "a").string()).code, 0);
    ASSERT_EQ(run("slam " + b.string() + " -q --out " + (dir / "b").string()).code, 0);
    const std::string ta = slurp(dir / "a" / "trajectory.txt");
    EXPECT_GT(std::count(ta.begin(), ta.end(), '\n'), 50) << name;
    EXPECT_EQ(ta, slurp(dir / "b" / "trajectory.txt")) << name;
    ++tested;
  }
  if (tested == 0) GTEST_SKIP() << "no shared logs in " << datasets;
}

}  // namespace
}  // namespace nlocsm
