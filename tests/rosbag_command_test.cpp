// `nlocsm slam BAG` and `nlocsm localize MAP BAG` as a user runs them, on a synthetic run the
// test writes both as a ROS 1 bag (laser mounted at (0.2 m, 0.1 m, 0.3 rad) on /tf_static,
// odometry on /tf and /odom) and as a Carmen log: the bag's trajectory follows the truth and the
// log's; bad messages are reported and counted; bad input is refused with a message.
//
// Tolerances: the bag and the log give the same points, and the same odometry and mount but
// for their last bits (1e-16: tf2's quaternion round trip; rosbag_reader_test checks this).
// The SLAM carries such differences on (its matches stop iterating at a tolerance): seed 11's
// runs end up to 8 mm and 0.11 degree apart. The bounds are half a cell (2.5 cm) and half a
// degree. Against the truth, slam_test's bounds after the rigid motion that best aligns the two
// (the first scans, turning on the spot, leave the whole map turned by about a degree): the mean
// position error under a quarter cell, none over two cells (5 cm cells), though the odometry
// drifts metres.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "nlocsm/io/map_io.hpp"
#include "rosbag_synthetic_run.hpp"
#include "rosbag_writer.hpp"
#include "test_support.hpp"

namespace nlocsm {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::aligned_errors;
using testing::BagRecord;
using testing::Output;
using testing::read_table;
using testing::slurp;

constexpr double kCell = 0.05;                                  // m
constexpr double kRunsAgree = kCell / 2;                        // m
constexpr double kRunsAgreeRad = 0.5 * testing::kPi / 180;      // rad
constexpr double kLocalizeTolerance = 0.10;                     // m: localize_command_test's
constexpr double kLocalizeRotation = 2.0 * testing::kPi / 180;  // rad
const Pose2D kMount{0.2, 0.1, 0.3};

Pose2D pose_of(const std::vector<double>& row) {
  return {row.at(1), row.at(2), row.at(3)};
}

class BagCommand : public ::testing::Test {
 protected:
  // One folder per test: CTest runs the tests of this file in parallel processes.
  fs::path dir = fs::temp_directory_path() /
                 ("nlocsm_rosbag_command_" +
                  std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
  std::uint64_t seed = testing::test_seed(11);
  testing::SyntheticRun run;
  std::vector<BagRecord> records;
  fs::path bag, log;

  void SetUp() override {
    std::printf("synthetic run seed %llu\n", static_cast<unsigned long long>(seed));
    fs::remove_all(dir);
    fs::create_directories(dir);
    run = testing::make_run(seed, kMount);
    records = testing::bag_records(run);
    bag = write_bag("run.bag", records);
    log = dir / "run.log";
    std::ofstream(log) << testing::carmen_log_text(run);
  }
  void TearDown() override { fs::remove_all(dir); }

  fs::path write_bag(const std::string& name, const std::vector<BagRecord>& r,
                     testing::BagCompression c = testing::BagCompression::kLz4) const {
    const fs::path p = dir / name;
    testing::write_bag(p.string(), r, c);
    return p;
  }

  // Runs nlocsm with `args`; standard error captured (a file: no progress bar).
  Output run_cli(const std::string& args, const std::string& env = "") const {
    return testing::run_cli(dir, args, env);
  }

  json summary(const std::string& out) const {
    return json::parse(slurp(dir / out / "summary.json"));
  }
};

TEST_F(BagCommand, SlamOnABagFollowsTheTruthAndTheCarmenLog) {
  Output o = run_cli("slam " + bag.string() + " --out " + (dir / "bag").string());
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_NE(o.err.find("odometry: /tf odom -> base_link"), std::string::npos) << o.err;
  ASSERT_EQ(run_cli("slam " + log.string() + " -q --out " + (dir / "log").string()).code, 0);

  const json s = summary("bag");
  EXPECT_EQ(s["input"], "ros1_bag");
  EXPECT_EQ(s["log"], bag.string());
  EXPECT_EQ(s["scans"], run.truth.size());
  EXPECT_EQ(s["odometry"], "/tf odom -> base_link");
  EXPECT_EQ(s["bad_messages"], 0);
  EXPECT_EQ(s["stamps_backwards"], 0);
  const json& b = s["bag"];
  EXPECT_EQ(b["scan_topic"], "/scan");
  EXPECT_EQ(b["frames"]["laser"], "laser");
  EXPECT_EQ(b["frames"]["odom"], "odom");
  EXPECT_EQ(b["frames"]["base"], "base_link");
  EXPECT_EQ(b["mount_source"], "/tf_static");
  EXPECT_NEAR(b["laser_mount"][0].get<double>(), kMount.x, 1e-9);
  EXPECT_NEAR(b["laser_mount"][1].get<double>(), kMount.y, 1e-9);
  EXPECT_NEAR(b["laser_mount"][2].get<double>(), kMount.theta, 1e-9);
  EXPECT_EQ(b["bad_messages"]["wrong_length"], 0);
  EXPECT_EQ(b["scans_without_odometry"]["before_odometry"], 0);
  EXPECT_NEAR(s["log_span_seconds"].get<double>(),
              testing::kScanPeriod * static_cast<double>(run.truth.size() - 1), 1e-9);
  EXPECT_EQ(summary("log")["input"], "carmen_log");

  // Keyed by the header stamps, the same as the log's.
  const auto from_bag = read_table(dir / "bag" / "trajectory-stamp.txt");
  const auto from_log = read_table(dir / "log" / "trajectory-stamp.txt");
  ASSERT_EQ(from_bag.size(), run.truth.size());
  ASSERT_EQ(from_log.size(), run.truth.size());
  double worst_apart = 0.0, worst_apart_rad = 0.0;
  std::vector<Pose2D> poses;
  for (std::size_t k = 0; k < run.truth.size(); ++k) {
    EXPECT_NEAR(from_bag[k][0], run.stamps[k], 5e-7);
    EXPECT_EQ(from_bag[k][0], from_log[k][0]);
    const Pose2D a = pose_of(from_bag[k]), l = pose_of(from_log[k]);
    worst_apart = std::max(worst_apart, testing::translation_error(a, l));
    worst_apart_rad = std::max(worst_apart_rad, testing::rotation_error(a, l));
    poses.push_back(a);
  }
  const std::vector<double> e = aligned_errors(poses, run.truth);
  double mean = 0.0;
  for (const double x : e) mean += x / static_cast<double>(e.size());
  const double worst = *std::max_element(e.begin(), e.end());
  std::printf("bag vs log: %.6f m, %.6f rad at worst; bag vs truth: mean %.4f m, worst %.4f m\n",
              worst_apart, worst_apart_rad, mean, worst);
  EXPECT_LT(worst_apart, kRunsAgree);
  EXPECT_LT(worst_apart_rad, kRunsAgreeRad);
  EXPECT_LT(mean, kCell / 4);
  EXPECT_LT(worst, 2 * kCell);
}

// The same poses from nav_msgs/Odometry as from /tf give the same trajectory; --no-odometry
// and --laser-pose are honoured; ROS's environment variables are not needed.
TEST_F(BagCommand, OdometrySourcesMountOptionAndNoRosEnvironment) {
  ASSERT_EQ(run_cli("slam " + bag.string() + " -q --out " + (dir / "tf").string()).code, 0);
  Output o =
      run_cli("slam " + bag.string() + " -q --odom-topic /odom --out " + (dir / "topic").string());
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_EQ(summary("topic")["odometry"], "/odom (nav_msgs/Odometry odom -> base_link)");
  EXPECT_EQ(summary("topic")["bag"]["odometry_topic"], "/odom");
  EXPECT_EQ(slurp(dir / "tf" / "trajectory.txt"), slurp(dir / "topic" / "trajectory.txt"));

  o = run_cli("slam " + bag.string() + " -q --no-odometry --laser-pose 0.2,0.1,0.3 --out " +
              (dir / "none").string());
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_EQ(summary("none")["odometry"], "not used");
  EXPECT_EQ(summary("none")["bag"]["mount_source"], "--laser-pose");

  // An empty environment: no ROS_*, no AMENT_*, no HOME.
  o = run_cli("slam " + bag.string() + " -q --out " + (dir / "bare").string(), "env -i ");
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_TRUE(o.err.empty()) << o.err;
  EXPECT_EQ(slurp(dir / "tf" / "trajectory.txt"), slurp(dir / "bare" / "trajectory.txt"));

  // Scans before the first odometry: kept, and said so unless -q.
  std::vector<BagRecord> late;
  std::size_t tf_dropped = 0;
  for (const BagRecord& r : records) {
    if (r.topic == "/tf" && tf_dropped < 2) {
      ++tf_dropped;
      continue;
    }
    late.push_back(r);
  }
  o = run_cli("slam " + write_bag("late.bag", late).string() + " --out " + (dir / "late").string());
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_NE(o.err.find("2 scans without odometry (before_odometry 2)"), std::string::npos) << o.err;
  EXPECT_EQ(summary("late")["bag"]["scans_without_odometry"]["before_odometry"], 2);

  // A bag is known by its content, not its name.
  const fs::path renamed = dir / "run.data";
  fs::copy_file(bag, renamed);
  ASSERT_EQ(run_cli("slam " + renamed.string() + " -q --out " + (dir / "renamed").string()).code,
            0);
  EXPECT_EQ(summary("renamed")["input"], "ros1_bag");
}

TEST_F(BagCommand, LocalizeOnABagAndOnASavedState) {
  const ProbabilityGrid office = testing::building().rasterize(0.05, {-1.025, -1.025}, 521, 321);
  const fs::path map = dir / "office.yaml";
  io::save_map(office, map);
  char initial[128];
  const Pose2D& t0 = run.truth.front();
  std::snprintf(initial, sizeof initial, "--initial=%.9g,%.9g,%.9g", t0.x, t0.y, t0.theta);
  Output o = run_cli("localize " + map.string() + " " + bag.string() + " " + initial +
                     " -q --out " + (dir / "loc").string());
  ASSERT_EQ(o.code, 0) << o.err;
  const json s = summary("loc");
  EXPECT_EQ(s["input"], "ros1_bag");
  EXPECT_EQ(s["log_scans"], run.truth.size());
  EXPECT_EQ(s["bag"]["mount_source"], "/tf_static");
  const auto traj = read_table(dir / "loc" / "trajectory-stamp.txt");
  ASSERT_EQ(traj.size(), run.truth.size());
  double worst = 0.0, worst_rad = 0.0;
  for (std::size_t k = 0; k < traj.size(); ++k) {
    EXPECT_EQ(traj[k][0], run.stamps[k]);
    worst = std::max(worst, testing::translation_error(pose_of(traj[k]), run.truth[k]));
    worst_rad = std::max(worst_rad, testing::rotation_error(pose_of(traj[k]), run.truth[k]));
  }
  std::printf("localised on the map: worst %.4f m, %.4f rad\n", worst, worst_rad);
  EXPECT_LT(worst, kLocalizeTolerance);
  EXPECT_LT(worst_rad, kLocalizeRotation);

  // --state F BAG: the map of the session nlocsm slam saved from the same bag.
  const fs::path state = dir / "session.state";
  ASSERT_EQ(run_cli("slam " + bag.string() + " -q --save-state " + state.string() + " --out " +
                    (dir / "slam").string())
                .code,
            0);
  o = run_cli("localize --state " + state.string() + " " + bag.string() +
              " --initial=0,0,0 -q --out " + (dir / "state").string());
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_EQ(read_table(dir / "state" / "trajectory.txt").size(), run.truth.size());
  EXPECT_EQ(summary("state")["state"], state.string());
}

// 25 scans of a wrong length and a transform with a NaN: reported (the first 20, then a count),
// counted by reason, skipped; the other scans run.
TEST_F(BagCommand, BadMessagesAreReportedCountedAndSkipped) {
  std::vector<BagRecord> broken;
  std::size_t scans = 0, cut = 0;
  for (const BagRecord& r : records) {
    broken.push_back(r);
    if (r.topic != "/scan" || scans++ % 10 != 5 || cut == 25) continue;
    ++cut;
    auto& s = std::get<bag::LaserScanMessage>(broken.back().message);
    s.ranges.resize(170);
  }
  ASSERT_EQ(cut, 25u);
  bag::TransformMessage nan = testing::planar_transform(testing::stamp_of(run.stamps[3] + 0.1),
                                                        "odom", "base_link", 0, 0, 0);
  nan.y = std::nan("");
  broken.push_back({"/tf", nan.stamp, testing::TfRecord{{nan}}});
  const fs::path p = write_bag("broken.bag", broken);
  const Output o = run_cli("slam " + p.string() + " -q --out " + (dir / "out").string());
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_NE(o.err.find("nlocsm slam: " + p.string() +
                       ": /scan message 5 at 1001.250000000: 170 "
                       "readings where"),
            std::string::npos)
      << o.err;
  EXPECT_NE(o.err.find("/tf message"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("... and 6 more bad messages"), std::string::npos) << o.err;
  EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 21);
  const json s = summary("out");
  EXPECT_EQ(s["scans"], run.truth.size() - 25);
  EXPECT_EQ(s["bad_messages"], 26);
  EXPECT_EQ(s["bag"]["bad_messages"]["wrong_length"], 25);
  EXPECT_EQ(s["bag"]["bad_messages"]["transform_not_finite"], 1);
  EXPECT_EQ(s["bag"]["scan_messages"], run.truth.size());
}

TEST_F(BagCommand, BadInputIsRefusedWithAMessage) {
  Output o =
      run_cli("slam " + bag.string() + " -q --scan-topic /front --out " + (dir / "o").string());
  EXPECT_EQ(o.code, 1);
  EXPECT_NE(o.err.find("--scan-topic /front: no such topic"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("/scan (sensor_msgs/LaserScan, " + std::to_string(run.truth.size()) +
                       " messages)"),
            std::string::npos)
      << o.err;

  o = run_cli("slam " + bag.string() + " -q --odom-topic /tf --out " + (dir / "o").string());
  EXPECT_EQ(o.code, 1);
  EXPECT_NE(o.err.find("is a tf2_msgs/TFMessage topic, not nav_msgs/Odometry"), std::string::npos)
      << o.err;

  // Two LaserScan topics, neither /scan.
  std::vector<BagRecord> two;
  for (BagRecord r : records) {
    if (r.topic == "/scan") {
      r.topic = "/front";
      two.push_back(r);
      r.topic = "/rear";
    }
    two.push_back(r);
  }
  o = run_cli("slam " + write_bag("two.bag", two).string() + " -q --out " + (dir / "o").string());
  EXPECT_EQ(o.code, 1);
  EXPECT_NE(o.err.find("none is /scan"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("/front"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("/rear"), std::string::npos) << o.err;

  // Cut short, and a .bag that is none: a message naming the file, no crash.
  const std::string bytes = slurp(bag);
  const fs::path cut = dir / "cut.bag";
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  o = run_cli("slam " + cut.string() + " -q --out " + (dir / "o").string());
  EXPECT_EQ(o.code, 1);
  EXPECT_NE(o.err.find(cut.string()), std::string::npos) << o.err;
  const fs::path junk = dir / "junk.bag";
  std::ofstream(junk) << "not a bag\n";
  o = run_cli("localize " + junk.string() + " --state " + junk.string() + " -q");
  EXPECT_EQ(o.code, 1);
  o = run_cli("slam " + junk.string() + " -q --out " + (dir / "o").string());
  EXPECT_EQ(o.code, 1);
  EXPECT_NE(o.err.find("not a ROS 1 bag"), std::string::npos) << o.err;

  // Bag options for a Carmen log, and a bad --laser-pose.
  o = run_cli("slam " + log.string() + " -q --scan-topic /scan --out " + (dir / "o").string());
  EXPECT_EQ(o.code, 1);
  EXPECT_NE(o.err.find("--scan-topic is for ROS bags"), std::string::npos) << o.err;
  o = run_cli("slam " + bag.string() + " -q --laser-pose 1,2 --out " + (dir / "o").string());
  EXPECT_EQ(o.code, 1);
  EXPECT_NE(o.err.find("--laser-pose: expected x,y,theta"), std::string::npos) << o.err;
}

}  // namespace
}  // namespace nlocsm
