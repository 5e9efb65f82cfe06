// NLO-CSM end to end on the RTL: the ScanMatcher with the accelerator driver on the Verilated
// top gives exactly the poses and the cycle ledger of the driver on the C++ model, and the
// command line's --engine rtl writes the same results as --engine fixed.

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "matcher_comparison.hpp"
#include "nlocsm/accel/fixed_point_engine.hpp"
#include "nlocsm/io/map_io.hpp"
#include "nlocsm/rtlsim/rtl_bus.hpp"
#include "nlocsm/rtlsim/rtl_configurations.hpp"
#include "nlocsm/scan_matcher.hpp"
#include "nlocsm/sim/scenes.hpp"
#include "rtl_test_support.hpp"
#include "test_support.hpp"

namespace nlocsm::rtlsim {
namespace {

namespace fs = std::filesystem;

class RtlEngine : public ::testing::TestWithParam<std::string> {
 protected:
  const accel::AcceleratorConfig& config() const {
    return rtltest::configuration(GetParam()).config;
  }
};

TEST_P(RtlEngine, MatchesExactlyAsTheModel) {
  const sim::Scene scene = sim::indoor_scene();
  // The whole-match configuration runs paper and full-grid whole, default call by call.
  std::vector<const char*> profiles{"default", "paper"};
  if (config().match_unit.enabled) profiles.push_back("full-grid");
  for (const char* profile : profiles) {
    auto model_engine = std::make_unique<accel::FixedPointEngine>(config());
    auto rtl_engine =
        std::make_unique<accel::FixedPointEngine>(std::make_unique<RtlBus>(config()), config());
    accel::FixedPointEngine* fm = model_engine.get();
    accel::FixedPointEngine* fr = rtl_engine.get();
    MatchConfig mc = *profile_by_name(profile);
    ScanMatcher on_model(scene.grid, mc, std::move(model_engine));
    ScanMatcher on_rtl(scene.grid, mc, std::move(rtl_engine));
    const std::uint64_t seed = testing::test_seed(31);
    std::printf("profile %s, seed %llu\n", profile, static_cast<unsigned long long>(seed));
    std::mt19937_64 rng(seed);
    testing::MatcherComparison c;
    c.what = std::string(profile) + ", seed " + std::to_string(seed);
    c.before = [&] {
      fm->driver().reset_ledger();
      fr->driver().reset_ledger();
    };
    c.after = [&](const Pose2D& truth, const MatchResult&, const MatchResult& b, int t) {
      EXPECT_EQ(fm->driver().ledger().total(), fr->driver().ledger().total());
      EXPECT_EQ(fm->driver().ledger().hessian_cycles, fr->driver().ledger().hessian_cycles);
      EXPECT_EQ(fm->driver().ledger().match_calls, fr->driver().ledger().match_calls);
      EXPECT_EQ(fm->driver().ledger().match_cycles, fr->driver().ledger().match_cycles);
      EXPECT_EQ(fm->driver().ledger().map_transfer_cycles,
                fr->driver().ledger().map_transfer_cycles);
      // The default profile recovers the synthetic pose (the paper profile's fixed 50 steps need
      // not: README, "Profiles").
      if (std::string(profile) == "default") {
        EXPECT_LT(testing::translation_error(b.pose, truth), 2e-3) << "scan " << t;
      }
    };
    testing::compare_matchers(scene, on_model, on_rtl, rng, c);
  }
}

INSTANTIATE_TEST_SUITE_P(Configurations, RtlEngine,
                         ::testing::ValuesIn(rtltest::configuration_names()),
                         [](const auto& param_info) {
                           return rtltest::test_name(param_info.param);
                         });

// Each named set of parameters finds its own build, told apart by every parameter (the build may
// verilate only some configurations: NLOCSM_RTL_CONFIGURATIONS, as the sanitizer preset does).
TEST(RtlConfigurations, NamedDatapathsAreBuilt) {
  auto built = [](const std::string& name) {
    for (const RtlConfiguration& r : rtl_configurations()) {
      if (r.name == name) return true;
    }
    std::printf("%s is not verilated in this build: not checked\n", name.c_str());
    return false;
  };
  auto expect_found = [&](const accel::AcceleratorConfig& c, const std::string& name) {
    if (!built(name)) return;
    const RtlConfiguration* r = find_rtl_configuration(c);
    ASSERT_NE(r, nullptr) << name << "; built: " << describe_rtl_configurations();
    EXPECT_EQ(r->name, name);
    EXPECT_EQ(r->config.timing.registered_products, c.timing.registered_products);
  };
  accel::AcceleratorConfig c;
  c.datapath = accel::paper_datapath();
  expect_found(c, "paper");
  c.timing.initiation_interval = 1;
  expect_found(c, "pipelined");
  c.timing.registered_products = true;
  expect_found(c, "pipelined-registered");
  c.timing.initiation_interval = 0;
  expect_found(c, "paper-registered");
  c.timing.registered_products = false;
  c.datapath = accel::precise_datapath();
  expect_found(c, "precise");
  // Not implementable: an interval between 1 and 6, or other stage clocks.
  c.timing.initiation_interval = 3;
  EXPECT_FALSE(rtl_parameters(c).has_value());
  c.timing.initiation_interval = 0;
  c.timing.stage_cycles[2] = 4;
  EXPECT_FALSE(rtl_parameters(c).has_value());
}

int run(const std::string& args) {
  const int status = std::system((std::string(NLOCSM_CLI) + " " + args).c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// The command line on a case written here (and on the shared synthetic cases when present).
TEST(RtlCommandLine, EngineRtlWritesWhatEngineFixedWrites) {
  const fs::path dir = fs::temp_directory_path() / "nlocsm_rtl_cli";
  fs::remove_all(dir);
  fs::create_directories(dir / "case");
  const sim::Scene scene = sim::corner_room();
  io::save_map(scene.grid, dir / "case" / "map.yaml");
  std::ofstream(dir / "case" / "case.json") << R"({"max_points": 90})";
  {
    std::ofstream scans(dir / "case" / "scans.jsonl");
    std::mt19937_64 rng(8);
    for (int k = 0; k < 3; ++k) {
      const Pose2D t = sim::corner_truth();
      nlohmann::json j;
      std::string id = "c";  // appended: GCC 12 warns falsely on "c" + std::string
      id += std::to_string(k);
      j["id"] = id;
      for (const auto& p : scene.world.simulate_scan(t, sim::LaserModel{}, &rng))
        j["points"].push_back({p.x(), p.y()});
      j["initial"] = {t.x - 0.09 + 0.02 * k, t.y + 0.07, t.theta + 0.01};
      scans << j.dump() << "\n";
    }
  }
  std::vector<fs::path> cases = {dir / "case"};
  for (const char* name : {"synth-corner"}) {
    if (fs::exists(testing::shared_cases_dir() / name / "scans.jsonl"))
      cases.push_back(testing::shared_cases_dir() / name);
  }
  // The paper configuration, and the whole-match unit (configuration wide) when it is built.
  std::vector<std::string> flag_sets{""};
  for (const RtlConfiguration& r : rtl_configurations()) {
    if (r.name == "wide") {
      flag_sets.push_back(" --match-unit --profile paper");
      flag_sets.push_back(" --match-unit --profile full-grid");
    }
  }
  for (const fs::path& c : cases) {
    for (const std::string& flags : flag_sets) {
      const fs::path fixed = dir / "fixed.jsonl", rtl = dir / "rtl.jsonl";
      ASSERT_EQ(run("match " + c.string() + flags + " --engine fixed -q -o " + fixed.string()), 0);
      ASSERT_EQ(run("match " + c.string() + flags + " --engine rtl -q -o " + rtl.string()), 0);
      std::ifstream a(fixed), b(rtl);
      int lines = 0;
      for (std::string la, lb; std::getline(a, la) && std::getline(b, lb); ++lines) {
        nlohmann::json ja = nlohmann::json::parse(la), jb = nlohmann::json::parse(lb);
        ja.erase("time_us");
        jb.erase("time_us");
        EXPECT_EQ(ja, jb) << c << flags;
      }
      EXPECT_GE(lines, 3) << c << flags;
    }
  }
  // A waveform of every clock, for debugging.
  const fs::path fst = dir / "run.fst";
  ASSERT_EQ(run("match " + (dir / "case").string() + " --engine rtl --trace " + fst.string() +
                " -q -o " + (dir / "t.jsonl").string()),
            0);
  EXPECT_GT(fs::file_size(fst), 10000u);
  EXPECT_NE(run("match " + (dir / "case").string() + " --trace " + fst.string() + " -q -o " +
                (dir / "t.jsonl").string() + " 2>/dev/null"),
            0);  // --trace without --engine rtl
  // Parameters no RTL build implements: a clear error, exit status 1.
  EXPECT_EQ(run("match " + (dir / "case").string() + " --engine rtl --frac-bits 7 -q -o " +
                (dir / "x.jsonl").string() + " 2>" + (dir / "err.txt").string()),
            1);
  std::ifstream err(dir / "err.txt");
  const std::string message((std::istreambuf_iterator<char>(err)), {});
  EXPECT_NE(message.find("no RTL build"), std::string::npos) << message;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace nlocsm::rtlsim
