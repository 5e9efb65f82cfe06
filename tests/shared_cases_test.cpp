// Accuracy on the benchmark cases of ../shared/cases: fails when the success rate (error < 5 cm
// and < 1 deg, as eval_matches.py counts it) drops below what was measured when the matcher was
// finished (README, "Accuracy"). Skips when the cases are absent: they are a development aid, the
// project's own tests do not need them.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "nlocsm/io/map_io.hpp"
#include "nlocsm/io/match_batch_io.hpp"
#include "nlocsm/scan_matcher.hpp"
#include "test_support.hpp"

namespace nlocsm {
namespace {

namespace fs = std::filesystem;

struct CaseExpectation {
  const char* name;
  int min_successes;        ///< measured count (one scan of slack for float rounding)
  double max_median_trans;  ///< m, over the scans with truth
};

struct Outcome {
  int truths = 0;
  int successes = 0;
  double median_trans = 0.0;
};

Outcome run_case(const fs::path& dir) {
  MatchConfig config = default_profile();
  io::apply(io::read_case_settings(dir / "case.json"), config);
  ScanMatcher matcher(io::load_map(dir / "map.yaml"), config);
  std::ifstream case_json(dir / "case.json");
  const auto meta = nlohmann::json::parse(case_json);
  const bool corridor = meta.contains("unobservable_axis");
  std::ifstream in(dir / "scans.jsonl");
  Outcome out;
  std::vector<double> errors;
  for (std::string line; std::getline(in, line);) {
    const auto j = nlohmann::json::parse(line);
    const io::ScanRecord rec = io::parse_scan_line(line);
    const MatchResult r = matcher.match(rec.points, rec.initial);
    EXPECT_TRUE(r.pose.is_finite()) << rec.id;
    if (!j.contains("truth")) continue;
    const Pose2D truth{j["truth"][0], j["truth"][1], j["truth"][2]};
    ++out.truths;
    // The corridor is scored across its axis only (the axis is x).
    const double et =
        corridor ? std::abs(r.pose.y - truth.y) : testing::translation_error(r.pose, truth);
    errors.push_back(et);
    out.successes += et < 0.05 && testing::rotation_error(r.pose, truth) < std::numbers::pi / 180.0;
  }
  std::sort(errors.begin(), errors.end());
  if (!errors.empty()) out.median_trans = errors[errors.size() / 2];
  return out;
}

void PrintTo(const CaseExpectation& e, std::ostream* os) {
  *os << e.name;
}

class SharedCases : public ::testing::TestWithParam<CaseExpectation> {};

TEST_P(SharedCases, SuccessRateHolds) {
  const CaseExpectation& e = GetParam();
  const fs::path dir = testing::shared_cases_dir() / e.name;
  if (!fs::exists(dir / "scans.jsonl")) GTEST_SKIP() << "no shared case at " << dir;
  const Outcome o = run_case(dir);
  EXPECT_GE(o.successes, e.min_successes) << o.successes << "/" << o.truths;
  EXPECT_LE(o.median_trans, e.max_median_trans);
  std::printf("%s: %d/%d successes (%.1f %%), median error %.4f m\n", e.name, o.successes, o.truths,
              100.0 * o.successes / std::max(1, o.truths), o.median_trans);
}

// Measured with the default profile (nlocsm match CASE; eval_matches.py), see README.
INSTANTIATE_TEST_SUITE_P(Cases, SharedCases,
                         ::testing::Values(CaseExpectation{"synth-corner", 51, 0.001},
                                           CaseExpectation{"synth-indoor", 200, 0.001},
                                           CaseExpectation{"synth-corridor", 50, 0.001},
                                           CaseExpectation{"synth-bad", 5, 0.001},
                                           CaseExpectation{"intel-perturbed", 155, 0.021},
                                           CaseExpectation{"intel-perturbed-full", 156, 0.021},
                                           CaseExpectation{"intel-odom", 784, 0.021},
                                           CaseExpectation{"aces-perturbed", 186, 0.0165},
                                           CaseExpectation{"aces-perturbed-full", 190, 0.017},
                                           CaseExpectation{"aces-odom", 368, 0.017}),
                         [](const auto& p) {
                           std::string n = p.param.name;
                           for (auto& ch : n) ch = ch == '-' ? '_' : ch;
                           return n;
                         });

// Each input of synth-bad gets the status a user should see.
TEST(SharedCases, BadInputStatuses) {
  const fs::path dir = testing::shared_cases_dir() / "synth-bad";
  if (!fs::exists(dir / "scans.jsonl")) GTEST_SKIP() << "no shared case at " << dir;
  MatchConfig config = default_profile();
  io::apply(io::read_case_settings(dir / "case.json"), config);
  ScanMatcher matcher(io::load_map(dir / "map.yaml"), config);
  const std::map<std::string, MatchStatus> expected = {
      {"bad-all-null", MatchStatus::kNoPoints},    {"bad-empty-points", MatchStatus::kNoPoints},
      {"bad-one-point", MatchStatus::kDegenerate}, {"bad-far-points", MatchStatus::kOk},
      {"bad-all-far", MatchStatus::kNoPoints},     {"bad-initial-outside", MatchStatus::kOutOfMap},
      {"bad-theta-100", MatchStatus::kOk},         {"bad-dup-each", MatchStatus::kOk},
      {"bad-dup-all", MatchStatus::kDegenerate},   {"bad-huge", MatchStatus::kOk},
      {"bad-ranges-junk", MatchStatus::kOk}};
  std::ifstream in(dir / "scans.jsonl");
  int seen = 0;
  for (std::string line; std::getline(in, line);) {
    const io::ScanRecord rec = io::parse_scan_line(line);
    const MatchResult r = matcher.match(rec.points, rec.initial);
    ASSERT_TRUE(expected.count(rec.id)) << rec.id;
    EXPECT_EQ(to_string(r.status), to_string(expected.at(rec.id))) << rec.id;
    EXPECT_TRUE(r.pose.is_finite());
    ++seen;
  }
  EXPECT_EQ(seen, 11);
}

}  // namespace
}  // namespace nlocsm
