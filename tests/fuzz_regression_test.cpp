// The fuzz targets (fuzz/) in the normal build: every committed input is replayed through the
// same target bodies libFuzzer runs, the seeds of fuzz/corpus/<target>/ and the findings of
// tests/data/fuzz/<target>/ (each once a crash, an out-of-memory or a broken invariant). Then
// each finding's fix on its own, and the checks the targets rely on.

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <optional>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../fuzz/fuzz_targets.hpp"
#include "nlocsm/io/carmen_log.hpp"
#include "nlocsm/io/map_io.hpp"
#include "nlocsm/io/match_batch_io.hpp"
#include "nlocsm/match_config.hpp"
#include "nlocsm/point_scan.hpp"
#include "nlocsm/probability_grid.hpp"
#include "nlocsm/scan_matcher.hpp"

namespace nlocsm::fuzz {
namespace {

namespace fs = std::filesystem;

// The source tree, from this file's path (CMake compiles it by its absolute path).
const fs::path kSourceDir = fs::path(__FILE__).parent_path().parent_path();

std::vector<fs::path> files_in(const fs::path& dir) {
  std::vector<fs::path> out;
  if (!fs::is_directory(dir)) return out;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.is_regular_file()) out.push_back(entry.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string bytes_of(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void replay(const FuzzTarget& target, const fs::path& input) {
  SCOPED_TRACE(input.string());
  const std::string bytes = bytes_of(input);
  EXPECT_NO_THROW(target.run(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()));
}

}  // namespace

// Test names and failures show the target's name.
void PrintTo(const FuzzTarget& target, std::ostream* out) {
  *out << target.name;
}

namespace {

class FuzzReplay : public ::testing::TestWithParam<FuzzTarget> {};

TEST_P(FuzzReplay, EverySeedPasses) {
  const auto seeds = files_in(kSourceDir / "fuzz" / "corpus" / GetParam().name);
  ASSERT_FALSE(seeds.empty()) << "no seeds in fuzz/corpus/" << GetParam().name;
  for (const auto& seed : seeds) replay(GetParam(), seed);
}

TEST_P(FuzzReplay, EveryFindingPasses) {
  // Not every target has findings; an empty input is the smallest one each must take.
  replay(GetParam(), kSourceDir / "tests" / "data" / "fuzz" / "empty-input");
  for (const auto& finding : files_in(kSourceDir / "tests" / "data" / "fuzz" / GetParam().name)) {
    replay(GetParam(), finding);
  }
}

// Lower-case suite names: `ctest -R fuzz` selects every test of this file.
INSTANTIATE_TEST_SUITE_P(fuzz, FuzzReplay, ::testing::ValuesIn(kFuzzTargets),
                         [](const auto& target_info) {
                           return std::string(target_info.param.name);
                         });

// ------------------------------------------------------------------------ the fixes, one by one

TEST(fuzz, FindingErrorLineOfInvalidUtf8IsJson) {
  // nlohmann's parse error quotes the bad byte; the results line must still be JSON.
  std::string message;
  try {
    io::parse_scan_line("\xc9");
  } catch (const std::runtime_error& e) {
    message = e.what();
  }
  ASSERT_FALSE(message.empty());
  std::string line;
  ASSERT_NO_THROW(line = io::format_error_line("line-1", message));
  const auto j = nlohmann::json::parse(line);
  EXPECT_EQ(j["id"], "line-1");
  EXPECT_EQ(j["status"], "bad_input");
}

TEST(fuzz, FindingPoolFactorBeyondIntIsAnErrorNotCut) {
  // get<int>() made 4294967300 a pool factor of 4.
  EXPECT_THROW(io::parse_case_settings(R"({"pool_factor": 4294967300})", "case.json"),
               std::runtime_error);
  EXPECT_THROW(io::parse_case_settings(R"({"pool_factor": -2147483649})", "case.json"),
               std::runtime_error);
  EXPECT_EQ(io::parse_case_settings(R"({"pool_factor": -3})", "case.json").pool_factor, -3);
  EXPECT_EQ(io::parse_case_settings(R"({"pool_factor": 8})", "case.json").pool_factor, 8);
}

TEST(fuzz, FindingPgmHeaderAskingForGigabytesIsRefusedBeforeAllocating) {
  // 65536 x 65536 16-bit pixels would be 8 GB; the bytes are not there.
  EXPECT_THROW(io::parse_pgm("P5 65536 65536 65535\n\x01\x02"), std::runtime_error);
  EXPECT_THROW(io::parse_pgm("P2 65536 65536 255\n1 2 3"), std::runtime_error);
  // Exactly enough data is still an image.
  EXPECT_EQ(io::parse_pgm("P2 2 1 255\n1 2").pixels.size(), 2u);
  EXPECT_EQ(io::parse_pgm(std::string("P5 2 1 255\n\x01\x02")).pixels.size(), 2u);
}

TEST(fuzz, FindingResolutionBeyondTheFloatKernelsIsRefused) {
  const std::vector<std::uint8_t> cells(4, 200);
  EXPECT_THROW(ProbabilityGrid(7.9e-24, {0.0, 0.0}, 2, 2, cells), std::invalid_argument);
  EXPECT_THROW(ProbabilityGrid(1e7, {0.0, 0.0}, 2, 2, cells), std::invalid_argument);
  EXPECT_NO_THROW(ProbabilityGrid(1e-6, {0.0, 0.0}, 2, 2, cells));
  EXPECT_NO_THROW(ProbabilityGrid(1e6, {0.0, 0.0}, 2, 2, cells));
  // The map reader reports it as its error.
  io::MapYaml yaml;
  yaml.resolution = 1e-9;
  EXPECT_THROW(io::map_from_pgm(yaml, io::parse_pgm("P2 1 1 255\n0")), std::runtime_error);
}

TEST(fuzz, FindingPointRangeBeyondFloatIsRefused) {
  MatchConfig c = default_profile();
  c.max_point_range_m = 1e6;
  EXPECT_FALSE(validate(c));
  c.max_point_range_m = 1.5e6;
  EXPECT_TRUE(validate(c));
}

TEST(fuzz, FindingWindowOfTooManyCellsIsInvalidInputNotAnAllocation) {
  // 50 m at 10 um cells: 5 million steps a side; the brute force would want petabytes.
  MatchConfig c = default_profile();
  c.algorithm = Algorithm::kCsm;
  c.window.linear_window_m = 50.0;
  ScanMatcher matcher(ProbabilityGrid(1e-5, {0.0, 0.0}, 8, 8, 0.9), c);
  const MatchResult r = matcher.match({{1e-5, 0.0}, {0.0, 2e-5}}, {4e-5, 4e-5, 0.0});
  EXPECT_EQ(r.status, MatchStatus::kInvalidInput);
  EXPECT_NE(r.message.find("linear window"), std::string::npos);
  // One step more than the limit is refused, a usual window is searched.
  SearchWindow just_over = c.window;
  just_over.linear_window_m = (kMaxWindowSteps + 1) * 1e-5;
  matcher.set_window(just_over);
  EXPECT_EQ(matcher.match({{1e-5, 0.0}}, {4e-5, 4e-5, 0.0}).status, MatchStatus::kInvalidInput);
  c.window.linear_window_m = 0.25;
  ScanMatcher coarse(ProbabilityGrid(0.05, {0.0, 0.0}, 8, 8, 0.9), c);
  EXPECT_NE(coarse.match({{0.1, 0.0}}, {0.2, 0.2, 0.0}).status, MatchStatus::kInvalidInput);
}

TEST(fuzz, FindingRobotlaserAnglesThatOverflowAreAProblemNotNaNPoints) {
  // Resolution 7.51e307: the fifth beam's angle is inf, its point was NaN.
  std::istringstream in(
      "ROBOTLASER1 0 -1.5 3.0 0.751e308 8.0 0.01 0 5 1 2 3 8 4 0 "
      "1.1 2.05 0.32 1 2 0.3 0 0 0.1 0.05 0.02 12.5 host 12.5\n");
  const io::CarmenLog log = io::parse_carmen_log(in, "log");
  EXPECT_TRUE(log.scans.empty());
  ASSERT_EQ(log.problems.size(), 1u);
  EXPECT_NE(log.problems[0].find("angles overflow"), std::string::npos) << log.problems[0];
  // A scan built by hand keeps its beams with finite angles only.
  io::CarmenScan s;
  s.ranges = {1.0, 1.0, 1.0};
  s.angle_increment = 1e308;
  const PointScan points = io::carmen_points(s, 0.0, 10.0, 10.0);
  EXPECT_EQ(points.size(), 2u);
  for (const auto& p : points) EXPECT_TRUE(p.allFinite());
}

TEST(fuzz, FindingRangesWhoseAnglesOverflowGiveNoNaNPoints) {
  // Found by review beside the Carmen finding: the same sum in points_from_ranges. The
  // scans.jsonl reader refuses such a line (match_batch_io_test); the conversion stays safe.
  const std::vector<std::optional<double>> ranges = {1.0, 1.0, 1.0};
  const PointScan points = points_from_ranges({0.0, 1e308, 0.0, 10.0}, ranges);
  EXPECT_EQ(points.size(), 2u);
  for (const auto& p : points) EXPECT_TRUE(p.allFinite());
}

TEST(fuzz, FindingWindowStepsDoNotOverflowInt) {
  EXPECT_GT(search_half_steps(50.0, 1e-300), kMaxWindowSteps);
  EXPECT_EQ(search_half_steps(1.0, 0.25), 4);
}

// ------------------------------------------------------------------- the targets' own checks

TEST(fuzz, CheckTheClearErrorOfAReaderIsItsMessage) {
  const auto err = reader_error([] { throw std::runtime_error("map.yaml: bad"); }, "map.yaml");
  ASSERT_TRUE(err);
  EXPECT_EQ(*err, "map.yaml: bad");
  EXPECT_FALSE(reader_error([] {}));
}

TEST(fuzz, CheckAnyOtherFailureOfAReaderIsAFinding) {
  // A subclass of runtime_error (as YAML::Exception is) leaking through.
  EXPECT_THROW(reader_error([] { throw std::range_error("x"); }), Finding);
  // A message that does not name the file.
  EXPECT_THROW(reader_error([] { throw std::runtime_error("bad"); }, "map.yaml"), Finding);
  EXPECT_THROW(reader_error([] { throw std::invalid_argument(""); }), Finding);
  // Other exceptions pass through unchanged.
  EXPECT_THROW(reader_error([] { throw std::out_of_range("x"); }), std::out_of_range);
  EXPECT_THROW(must_not_throw("step", [] { throw std::runtime_error("x"); }), Finding);
}

TEST(fuzz, CheckBrokenMatchPromisesAreFindings) {
  MatchResult r;
  r.pose.theta = -3.2;  // not normalised
  EXPECT_THROW(check_match(r, 0, default_profile()), Finding);
  r.pose.theta = 0.0;
  r.status = MatchStatus::kOutOfMap;  // a failure without a message
  EXPECT_THROW(check_match(r, 0, default_profile()), Finding);
  r.message = "out";
  r.score = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(check_match(r, 0, default_profile()), Finding);
  r.score = 0.5;
  EXPECT_NO_THROW(check_match(r, 0, default_profile()));
}

TEST(fuzz, CheckInputPastTheEndReadsAsZero) {
  const std::uint8_t bytes[] = {2, 0, 0, 0, 0, 0, 0, 0xf0, 0x3f};  // tag 2 + the double 1.0
  FuzzInput in(bytes, sizeof bytes);
  EXPECT_EQ(in.real(), 1.0);
  EXPECT_EQ(in.remaining(), 0u);
  EXPECT_EQ(in.byte(), 0);
  EXPECT_EQ(in.real(), 0.0);  // tag 0: the first special, 0
  EXPECT_EQ(in.integer(), 0);
}

}  // namespace
}  // namespace nlocsm::fuzz
