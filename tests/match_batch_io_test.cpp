#include "nlocsm/io/match_batch_io.hpp"

#include <filesystem>
#include <fstream>
#include <numbers>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace nlocsm::io {
namespace {

TEST(ScanLine, ReadsPoints) {
  const ScanRecord r = parse_scan_line(
      R"({"id":"a-1","stamp":3.5,"points":[[1.0,2.0],[-0.5,0.25]],"initial":[1,2,0.5],"truth":[9,9,9]})");
  EXPECT_EQ(r.id, "a-1");
  ASSERT_EQ(r.points.size(), 2u);
  EXPECT_DOUBLE_EQ(r.points[1].x(), -0.5);
  EXPECT_DOUBLE_EQ(r.initial.theta, 0.5);
  EXPECT_EQ(r.raw_readings, 2u);
}

TEST(ScanLine, ReadsRangesSkippingNoReturns) {
  const ScanRecord r = parse_scan_line(
      R"({"id":"b","angle_min":0.0,"angle_increment":1.5707963267948966,"range_min":0.1,)"
      R"("range_max":5.0,"ranges":[1.0,null,7.0,0.05,2.0],"initial":[0,0,0]})");
  ASSERT_EQ(r.points.size(), 2u);
  EXPECT_NEAR(r.points[0].x(), 1.0, 1e-12);
  EXPECT_NEAR(r.points[1].x(), 2.0, 1e-12);  // ranges[4] at 2 pi
  EXPECT_EQ(r.raw_readings, 5u);
}

void expect_error(const std::string& line, const std::string& needle, const std::string& id = "") {
  std::string got_id;
  try {
    parse_scan_line(line, &got_id);
    ADD_FAILURE() << "accepted: " << line;
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
  EXPECT_EQ(got_id, id);
}

TEST(ScanLine, MalformedLinesSayWhatIsWrong) {
  expect_error("{not json", "invalid JSON");
  expect_error(R"({"id":"x","points":[[1,2]],"initial":[1,2,3])", "invalid JSON");  // truncated
  expect_error("[1,2]", "expected a JSON object");
  expect_error(R"({"points":[],"initial":[0,0,0]})", "missing 'id'");
  expect_error(R"({"id":{},"points":[],"initial":[0,0,0]})", "'id' must be a string");
  expect_error(R"({"id":"x","points":[]})", "missing 'initial'", "x");
  expect_error(R"({"id":"x","points":[],"initial":[0,0]})", "initial must be", "x");
  expect_error(R"({"id":"x","points":[],"initial":[0,null,0]})", "initial[1] must be a number",
               "x");
  expect_error(R"({"id":"x","initial":[0,0,0]})", "exactly one of", "x");
  expect_error(R"({"id":"x","points":[[1]],"initial":[0,0,0]})", "points[0] must be [x, y]", "x");
  expect_error(R"({"id":"x","points":[[1,"a"]],"initial":[0,0,0]})", "points[0]", "x");
  expect_error(R"({"id":"x","points":{},"initial":[0,0,0]})", "'points' must be an array", "x");
  expect_error(R"({"id":"x","ranges":[1],"initial":[0,0,0]})", "needs 'angle_min'", "x");
  expect_error(
      R"({"id":"x","ranges":[1,"z"],"angle_min":0,"angle_increment":0.1,"range_min":0,"range_max":9,"initial":[0,0,0]})",
      "ranges[1] must be a number or null", "x");
  // Finite geometry whose last beam's angle overflows (found beside a Carmen fuzz finding).
  expect_error(
      R"({"id":"x","ranges":[1,1,1],"angle_min":0,"angle_increment":1e308,"range_min":0,"range_max":10,"initial":[0,0,0]})",
      "the beams' angles overflow", "x");
  expect_error(R"({"id":"x","points":[[1,1e999]],"initial":[0,0,0]})", "", "");  // overflow
}

TEST(ResultLine, HasTheSpecKeysAndExtras) {
  MatchResult r;
  r.pose = {1.0, 2.0, -0.5};
  r.coarse_pose = {1.1, 2.1, -0.4};
  r.score = 0.8;
  r.status = MatchStatus::kDegenerate;
  r.message = "why";
  r.hessian = Eigen::Matrix3d::Identity();
  const auto j = nlohmann::json::parse(format_result_line("s-7", r, 12.5));
  EXPECT_EQ(j["id"], "s-7");
  EXPECT_EQ(j["pose"].size(), 3u);
  EXPECT_DOUBLE_EQ(j["pose"][2].get<double>(), -0.5);
  EXPECT_DOUBLE_EQ(j["score"].get<double>(), 0.8);
  EXPECT_DOUBLE_EQ(j["time_us"].get<double>(), 12.5);
  EXPECT_EQ(j["status"], "degenerate");
  EXPECT_EQ(j["hessian"][1][1], 1.0);
  EXPECT_EQ(j["coarse_pose"][0], 1.1);
  EXPECT_EQ(j["message"], "why");
  const auto e = nlohmann::json::parse(format_error_line("line-3", "bad"));
  EXPECT_TRUE(e["pose"].is_null());
  EXPECT_EQ(e["status"], "bad_input");
}

TEST(CaseSettings, ReadAndApply) {
  const auto dir = std::filesystem::temp_directory_path() / "nlocsm_case_settings";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "case.json")
      << R"({"linear_window_m": 0.5, "angular_window_rad": 0.35, "angular_step_rad": 0.01,
            "pool_factor": 2, "max_points": 0, "notes": "x"})";
  const CaseSettings s = read_case_settings(dir / "case.json");
  MatchConfig c = default_profile();
  apply(s, c);
  EXPECT_DOUBLE_EQ(c.window.linear_window_m, 0.5);
  EXPECT_DOUBLE_EQ(c.window.angular_window_rad, 0.35);
  EXPECT_DOUBLE_EQ(c.window.angular_step_rad, 0.01);
  EXPECT_EQ(c.pool_factor, 2);
  EXPECT_EQ(c.max_points, 0u);
  EXPECT_FALSE(read_case_settings(dir / "absent.json").linear_window_m);
  std::ofstream(dir / "case.json") << R"({"pool_factor": "four"})";
  EXPECT_THROW(read_case_settings(dir / "case.json"), std::runtime_error);
  std::ofstream(dir / "case.json") << "{";
  EXPECT_THROW(read_case_settings(dir / "case.json"), std::runtime_error);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace nlocsm::io
