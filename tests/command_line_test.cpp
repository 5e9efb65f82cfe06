// The nlocsm command line as a user runs it: a case directory in, results.jsonl out.

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "nlocsm/io/map_io.hpp"
#include "nlocsm/sim/scenes.hpp"
#include "test_support.hpp"

namespace nlocsm {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

int run(const std::string& args) {
  const std::string cmd = std::string(NLOCSM_CLI) + " " + args;
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::vector<json> read_jsonl(const fs::path& p) {
  std::vector<json> out;
  std::ifstream in(p);
  for (std::string line; std::getline(in, line);) out.push_back(json::parse(line));
  return out;
}

std::string scan_id(int k) {
  std::string id = "s";
  id += std::to_string(k);
  return id;
}

class CommandLine : public ::testing::Test {
 protected:
  // One folder per test: CTest runs the tests of this file in parallel processes.
  fs::path dir = fs::temp_directory_path() /
                 ("nlocsm_cli_" +
                  std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
  sim::Scene scene = sim::indoor_scene();
  std::vector<Pose2D> truths;

  void SetUp() override {
    fs::remove_all(dir);
    fs::create_directories(dir / "case");
    io::save_map(scene.grid, dir / "case" / "map.yaml");
    std::ofstream(dir / "case" / "case.json")
        << R"({"linear_window_m": 0.25, "angular_window_rad": 0.12, "angular_step_rad": 0.0175,
              "pool_factor": 4, "max_points": 90})";
    std::mt19937_64 rng(5);
    std::ofstream scans(dir / "case" / "scans.jsonl");
    for (int k = 0; k < 6; ++k) {
      const Pose2D t = testing::random_free_pose(scene.grid, 0.3, rng);
      truths.push_back(t);
      json j;
      j["id"] = scan_id(k);
      json pts = json::array();
      for (const auto& p : scene.world.simulate_scan(t, sim::LaserModel{}, &rng)) {
        pts.push_back({p.x(), p.y()});
      }
      j["points"] = pts;
      j["initial"] = {t.x + 0.1, t.y - 0.12, t.theta + 0.05};
      scans << j.dump() << "\n";
      if (k == 2) {  // a truncated line, a blank line and a line without 'initial'
        scans << "{\"id\": \"cut\", \"points\": [[1, 2]\n\n{\"id\": \"broken\", \"points\": []}\n";
      }
    }
  }
  void TearDown() override { fs::remove_all(dir); }
};

TEST_F(CommandLine, MatchWritesOneResultPerScanAndFlagsBadLines) {
  const fs::path out = dir / "results.jsonl";
  EXPECT_EQ(run("match " + (dir / "case").string() + " --out " + out.string() + " -q 2>" +
                (dir / "err.txt").string()),
            2);
  const auto results = read_jsonl(out);
  ASSERT_EQ(results.size(), 8u);
  std::ifstream err_in(dir / "err.txt");
  std::stringstream err;
  err << err_in.rdbuf();
  EXPECT_NE(err.str().find("scans.jsonl:4:"), std::string::npos) << err.str();  // names the line
  EXPECT_NE(err.str().find("scans.jsonl:6: missing 'initial'"), std::string::npos) << err.str();
  int good = 0;
  for (const auto& r : results) {
    if (r["status"] == "bad_input") {
      // The unreadable line gets its line number as id; the other keeps its own.
      EXPECT_TRUE(r["id"] == "line-4" || r["id"] == "broken") << r["id"];
      EXPECT_TRUE(r["pose"].is_null());
      EXPECT_FALSE(r["message"].get<std::string>().empty());
      continue;
    }
    const int k = std::stoi(r["id"].get<std::string>().substr(1));
    EXPECT_EQ(r["id"], scan_id(good));
    const Pose2D p{r["pose"][0], r["pose"][1], r["pose"][2]};
    EXPECT_LT(testing::translation_error(p, truths[k]), 1e-3);
    EXPECT_GT(r["time_us"].get<double>(), 0.0);
    EXPECT_EQ(r["status"], "ok");
    ++good;
  }
  EXPECT_EQ(good, 6);
}

TEST_F(CommandLine, ConventionalCsmAndPaperProfileRun) {
  const fs::path out = dir / "csm.jsonl";
  EXPECT_EQ(run("match " + (dir / "case").string() + " --algo csm --out " + out.string() +
                " -q 2>/dev/null"),
            2);
  EXPECT_EQ(read_jsonl(out).size(), 8u);
  EXPECT_EQ(run("match " + (dir / "case").string() + " --profile paper --iterations 5 --out " +
                out.string() + " -q 2>/dev/null"),
            2);
  for (const auto& r : read_jsonl(out)) {
    if (r["status"] != "bad_input") {
      EXPECT_LE(r["iterations"].get<int>(), 5);
    }
  }
}

TEST_F(CommandLine, FatalErrorsExitOneWithAMessage) {
  EXPECT_EQ(run("match " + (dir / "case").string() + " --pool-factor 0 -q 2>/dev/null"), 1);
  EXPECT_EQ(run("match " + (dir / "case").string() + " --angular-step -1 -q 2>/dev/null"), 1);
  EXPECT_NE(run("match " + (dir / "nothere").string() + " 2>/dev/null"), 0);
  fs::remove(dir / "case" / "map.pgm");
  EXPECT_EQ(run("match " + (dir / "case").string() + " -q 2>/dev/null"), 1);
  EXPECT_NE(run("frobnicate 2>/dev/null"), 0);
}

TEST_F(CommandLine, AccelNrmseJsonHasTheKeys) {
  const fs::path out = dir / "nrmse.json";
  EXPECT_EQ(
      run("accel nrmse --poses 20 --json --out " + (dir / "rep").string() + " >" + out.string()),
      0);
  std::ifstream in(out);
  const json j = json::parse(in);
  for (const char* key : {"nrmse_h", "nrmse_k"}) {
    ASSERT_TRUE(j.contains(key)) << key;
    EXPECT_GE(j[key]["max"].get<double>(), j[key]["mean"].get<double>());
  }
  EXPECT_TRUE(fs::exists(dir / "rep" / "nrmse.png"));
  EXPECT_EQ(run("accel timing --out " + (dir / "rep").string() + " >/dev/null"), 0);
  EXPECT_TRUE(fs::exists(dir / "rep" / "pipeline-schedule.png"));
  const fs::path res = dir / "fixed.jsonl";
  EXPECT_EQ(run("match " + (dir / "case").string() + " --engine fixed -q --out " + res.string() +
                " 2>/dev/null"),
            2);
  for (const auto& r : read_jsonl(res)) {
    if (r["status"] != "bad_input") {
      EXPECT_GT(r["accel_cycles"].get<double>(), 0.0);
    }
  }
}

TEST_F(CommandLine, HelpOnEveryCommand) {
  EXPECT_EQ(run("--help >/dev/null"), 0);
  EXPECT_EQ(run("match --help >/dev/null"), 0);
  EXPECT_EQ(run("demo --help >/dev/null"), 0);
  EXPECT_EQ(run("accel --help >/dev/null"), 0);
  EXPECT_EQ(run("accel sweep --help >/dev/null"), 0);
}

TEST_F(CommandLine, DemoPrintsTheMatchAndWritesAPicture) {
  const fs::path png = dir / "demo.png";
  const fs::path txt = dir / "demo.txt";
  EXPECT_EQ(run("demo --repeats 3 --out " + png.string() + " >" + txt.string()), 0);
  std::ifstream in(png, std::ios::binary);
  char sig[8] = {};
  in.read(sig, 8);
  EXPECT_EQ(std::string(sig + 1, 3), "PNG");
  std::ifstream t(txt);
  std::stringstream ss;
  ss << t.rdbuf();
  for (const char* word : {"initial", "coarse", "final", "error", "time"}) {
    EXPECT_NE(ss.str().find(word), std::string::npos) << word;
  }
}

}  // namespace
}  // namespace nlocsm
