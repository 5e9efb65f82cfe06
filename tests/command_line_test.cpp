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

// Appended rather than "a" + to_string(n): GCC 12's -Wrestrict misfires on the latter.
std::string line_id(const char* prefix, int n) {
  std::string id = prefix;
  id += std::to_string(n);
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

// Threads share the scans but not the answers: every line but time_us equals one thread's, in
// input order, over more lines than one block of the command (2048) and with bad lines among them.
TEST_F(CommandLine, ThreadsGiveOneThreadsResultsInOrder) {
  std::ofstream scans(dir / "case" / "scans.jsonl");
  std::mt19937_64 rng(11);
  std::vector<std::string> lines;
  for (int k = 0; k < 40; ++k) {
    const Pose2D t = testing::random_free_pose(scene.grid, 0.3, rng);
    json pts = json::array();
    const auto all = scene.world.simulate_scan(t, sim::LaserModel{}, &rng);
    for (std::size_t i = 0; i < all.size(); i += 8) pts.push_back({all[i].x(), all[i].y()});
    json j;
    j["points"] = pts;
    j["initial"] = {t.x - 0.08, t.y + 0.1, t.theta - 0.04};
    lines.push_back(j.dump());
  }
  constexpr int kLines = 2300;
  for (int n = 0; n < kLines; ++n) {
    if (n % 700 == 350) {
      scans << "{\"id\": \"bad" << n << "\", \"points\": [[1, 2]]}\n";  // no initial pose
      continue;
    }
    json j = json::parse(lines[static_cast<std::size_t>(n) % lines.size()]);
    j["id"] = line_id("n", n);
    scans << j.dump() << "\n";
  }
  scans.close();
  const auto without_time = [](const fs::path& p) {
    std::vector<json> rs = read_jsonl(p);
    for (auto& r : rs) r.erase("time_us");
    return rs;
  };
  const std::string c = "match " + (dir / "case").string() + " -q 2>/dev/null --out ";
  ASSERT_EQ(run(c + (dir / "one.jsonl").string()), 2);
  const auto one = without_time(dir / "one.jsonl");
  ASSERT_EQ(one.size(), static_cast<std::size_t>(kLines));
  for (int n = 0; n < kLines; ++n) {
    const auto& id = one[static_cast<std::size_t>(n)]["id"];
    EXPECT_EQ(id, line_id(n % 700 == 350 ? "bad" : "n", n));
  }
  for (const std::string threads : {"3", "0"}) {
    const fs::path out = dir / ("threads" + threads + ".jsonl");
    ASSERT_EQ(run(c + out.string() + " --threads " + threads), 2) << threads;
    EXPECT_EQ(without_time(out), one) << "--threads " << threads;
  }
  // The branch and bound reads the first matcher's bounds from the other threads.
  ASSERT_EQ(run(c + (dir / "bnb1.jsonl").string() + " --search bnb"), 2);
  ASSERT_EQ(run(c + (dir / "bnb2.jsonl").string() + " --search bnb --threads 2"), 2);
  EXPECT_EQ(without_time(dir / "bnb2.jsonl"), without_time(dir / "bnb1.jsonl"));
  // The accelerator model is one device.
  EXPECT_EQ(run(c + (dir / "fixed.jsonl").string() + " --engine fixed --threads 2"), 1);
  EXPECT_NE(run(c + (dir / "neg.jsonl").string() + " --threads -1"), 0);
  EXPECT_FALSE(fs::exists(dir / "neg.jsonl"));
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
