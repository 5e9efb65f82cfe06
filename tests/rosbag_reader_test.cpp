// bag::BagScanReader on bags the tests write with rosbag_storage: compression, the bag's order,
// missing transforms, odd LaserScan geometries, the laser mount, odometry interpolated at the
// header stamp, the topic rules, bad transforms and bags that cannot be read.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "nlocsm/io/carmen_log.hpp"
#include "nlocsm/rosbag/bag_scan_reader.hpp"
#include "nlocsm/rosbag/bag_topics.hpp"
#include "nlocsm/rosbag/laser_scan_rules.hpp"
#include "rosbag_synthetic_run.hpp"
#include "rosbag_writer.hpp"
#include "test_support.hpp"

namespace nlocsm {
namespace {

namespace fs = std::filesystem;
using bag::BagInputOptions;
using bag::BagScanReader;
using testing::BagCompression;
using testing::BagRecord;
using testing::OdometryRecord;
using testing::planar_transform;
using testing::stamp_of;
using testing::TfRecord;

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
// Poses from tf2 are computed in double from the written doubles: only rounding differs.
constexpr double kExact = 1e-9;

struct Read {
  bag::BagRules rules;
  bag::BagCounts counts;
  std::vector<slam::SlamScan> scans;
  std::vector<std::string> problems;
};

// Each reason's count in `counts` is the one expected (the reason must be listed).
void expect_counts(const std::map<std::string, std::size_t>& counts,
                   std::initializer_list<std::pair<const char*, std::size_t>> expected) {
  for (const auto& [reason, n] : expected) EXPECT_EQ(counts.at(reason), n) << reason;
}

bool same(const Pose2D& a, const Pose2D& b) {
  return a.x == b.x && a.y == b.y && a.theta == b.theta;
}
bool same(const std::optional<Pose2D>& a, const std::optional<Pose2D>& b) {
  return a.has_value() == b.has_value() && (!a || same(*a, *b));
}

Read read_all(const fs::path& path, const BagInputOptions& options = {},
              const slam::RangeConfig& range = {}) {
  BagScanReader reader(path, options);
  Read r;
  slam::SlamScan s;
  while (reader.next(s, range)) r.scans.push_back(s);
  r.rules = reader.rules();
  r.counts = reader.counts();
  r.problems = reader.problems();
  return r;
}

// Five readings of 2 m from -0.2 to 0.2 rad in `frame`.
bag::LaserScanMessage small_scan(double stamp, const std::string& frame = "laser") {
  bag::LaserScanMessage s;
  s.stamp = stamp_of(stamp);
  s.frame_id = frame;
  s.angle_min = -0.2f;
  s.angle_increment = 0.1f;
  s.angle_max = 0.2f;
  s.range_min = 0.0f;
  s.range_max = 10.0f;
  s.ranges = {2.0f, 2.0f, 2.0f, 2.0f, 2.0f};
  return s;
}

BagRecord scan_record(const bag::LaserScanMessage& s, const std::string& topic = "/scan") {
  return {topic, s.stamp, s};
}

BagRecord static_mount(const std::string& laser, double x, double y, double yaw,
                       const std::string& base = "base_link") {
  return {"/tf_static", stamp_of(1.0),
          TfRecord{{planar_transform(stamp_of(1.0), base, laser, x, y, yaw)}}};
}

BagRecord odom_tf(double stamp, double x, double y, double yaw) {
  return {"/tf", stamp_of(stamp),
          TfRecord{{planar_transform(stamp_of(stamp), "odom", "base_link", x, y, yaw)}}};
}

class BagReader : public ::testing::Test {
 protected:
  // One folder per test: CTest runs the tests of this file in parallel processes.
  fs::path dir = fs::temp_directory_path() /
                 ("nlocsm_rosbag_reader_" +
                  std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
  void SetUp() override {
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }

  fs::path write(const std::string& name, const std::vector<BagRecord>& records,
                 BagCompression c = BagCompression::kNone) const {
    const fs::path p = dir / name;
    testing::write_bag(p.string(), records, c);
    return p;
  }
};

TEST_F(BagReader, CompressionsGiveIdenticalScans) {
  const std::uint64_t seed = testing::test_seed(5);
  std::printf("synthetic run seed %llu\n", static_cast<unsigned long long>(seed));
  const testing::SyntheticRun run = testing::make_run(seed, {0.2, 0.1, 0.3});
  const std::vector<BagRecord> records = testing::bag_records(run);
  const Read plain = read_all(write("plain.bag", records, BagCompression::kNone));
  ASSERT_EQ(plain.scans.size(), run.truth.size());
  // The records are the run's: stamps, mount and odometry as written.
  EXPECT_EQ(plain.rules.mount_source, "/tf_static");
  EXPECT_NEAR(plain.rules.laser_mount.x, 0.2, kExact);
  EXPECT_NEAR(plain.rules.laser_mount.y, 0.1, kExact);
  EXPECT_NEAR(plain.rules.laser_mount.theta, 0.3, kExact);
  EXPECT_EQ(plain.rules.odometry_source, "/tf odom -> base_link");
  EXPECT_EQ(plain.counts.bad_total(), 0u);
  EXPECT_EQ(plain.counts.without_odometry_total(), 0u);
  for (std::size_t k = 0; k < run.truth.size(); ++k) {
    ASSERT_EQ(plain.scans[k].stamp, run.stamps[k]);
    ASSERT_TRUE(plain.scans[k].odometry);
    EXPECT_NEAR(plain.scans[k].odometry->x, run.odometry[k].x, kExact);
    EXPECT_NEAR(plain.scans[k].odometry->y, run.odometry[k].y, kExact);
    EXPECT_NEAR(normalize_angle(plain.scans[k].odometry->theta - run.odometry[k].theta), 0.0,
                kExact);
  }
  for (const BagCompression c : {BagCompression::kBz2, BagCompression::kLz4}) {
    const fs::path p = write(c == BagCompression::kBz2 ? "bz2.bag" : "lz4.bag", records, c);
    EXPECT_LT(fs::file_size(p), fs::file_size(dir / "plain.bag"));  // compressed indeed
    const Read r = read_all(p);
    ASSERT_EQ(r.scans.size(), plain.scans.size());
    for (std::size_t k = 0; k < r.scans.size(); ++k) {
      EXPECT_EQ(r.scans[k].stamp, plain.scans[k].stamp);
      EXPECT_EQ(r.scans[k].points, plain.scans[k].points);
      EXPECT_TRUE(same(r.scans[k].odometry, plain.scans[k].odometry)) << k;
    }
  }
}

// The same run as a bag and as a Carmen log (ROBOTLASER1 with the LaserScan's float32 angles):
// the same stamps and points bit for bit, the same odometry and mount but for tf2's quaternion
// round trip (a few 1e-16).
TEST_F(BagReader, GivesTheScansOfTheSameCarmenLog) {
  const std::uint64_t seed = testing::test_seed(11);
  std::printf("synthetic run seed %llu\n", static_cast<unsigned long long>(seed));
  const testing::SyntheticRun run = testing::make_run(seed, {0.2, 0.1, 0.3});
  const fs::path log = dir / "run.log";
  std::ofstream(log) << testing::carmen_log_text(run);
  BagScanReader bag_reader(write("run.bag", testing::bag_records(run)), {});
  const io::CarmenLogRules rules = io::carmen_log_rules(log);
  io::CarmenLogReader log_reader(log);
  io::CarmenOdometryPoses odometry(true, rules.odometry_chain);
  EXPECT_EQ(rules.odometry_source, "scan odometry fields");
  EXPECT_NEAR(bag_reader.rules().laser_mount.x, rules.laser_mount.x, 1e-15);
  EXPECT_NEAR(bag_reader.rules().laser_mount.y, rules.laser_mount.y, 1e-15);
  EXPECT_NEAR(bag_reader.rules().laser_mount.theta, rules.laser_mount.theta, 1e-15);
  const slam::RangeConfig range;
  slam::SlamScan from_bag;
  io::CarmenScan from_log;
  std::vector<Pose2D> odom_before;
  std::size_t n = 0;
  while (bag_reader.next(from_bag, range)) {
    ASSERT_TRUE(log_reader.next(from_log, odom_before));
    const std::optional<Pose2D> o = odometry.pose(from_log, odom_before);
    ASSERT_EQ(from_bag.stamp, from_log.ipc_timestamp);
    ASSERT_EQ(from_bag.points,
              io::carmen_points(from_log, range.min_range_m, range.max_range_m, rules.no_return))
        << n;
    ASSERT_TRUE(o && from_bag.odometry);
    EXPECT_NEAR(from_bag.odometry->x, o->x, 1e-15);
    EXPECT_NEAR(from_bag.odometry->y, o->y, 1e-15);
    EXPECT_NEAR(from_bag.odometry->theta, o->theta, 1e-15);
    ++n;
  }
  EXPECT_FALSE(log_reader.next(from_log, odom_before));
  EXPECT_EQ(n, run.truth.size());
}

// Header stamps that go backwards while the recorder's times go on (a driver's clock jumping):
// counted, the scans kept, in the bag's order. The bag's order is rosbag's: by record time,
// whatever order the messages were written in.
TEST_F(BagReader, BagOrderIsKeptAndBackwardStampsAreCounted) {
  const std::vector<double> stamps = {1.0, 2.0, 1.5, 3.0, 2.5, 4.0};
  std::vector<BagRecord> records = {static_mount("laser", 0, 0, 0)};
  for (double t = 0.5; t <= 5.5; t += 1.0) records.push_back(odom_tf(t, t, 0, 0));
  for (std::size_t k = 0; k < stamps.size(); ++k) {
    BagRecord r = scan_record(small_scan(stamps[k]));
    r.time = stamp_of(10.0 + static_cast<double>(k));
    records.push_back(r);
  }
  const Read r = read_all(write("backwards.bag", records));
  ASSERT_EQ(r.scans.size(), stamps.size());
  for (std::size_t k = 0; k < stamps.size(); ++k) {
    EXPECT_EQ(r.scans[k].stamp, stamps[k]);
    ASSERT_TRUE(r.scans[k].odometry);
    EXPECT_NEAR(r.scans[k].odometry->x, stamps[k], kExact);  // at the header stamp
  }
  EXPECT_EQ(r.counts.stamps_backwards, 2u);
  EXPECT_EQ(r.counts.bad_total(), 0u);

  // Written in the order 12 s, 10 s, 11 s: read by record time.
  std::vector<BagRecord> shuffled = {static_mount("laser", 0, 0, 0)};
  for (const double t : {12.0, 10.0, 11.0}) {
    BagRecord s = scan_record(small_scan(t));
    s.time = stamp_of(t);
    shuffled.push_back(s);
  }
  BagInputOptions no_odometry;
  no_odometry.use_odometry = false;
  const Read s = read_all(write("shuffled.bag", shuffled), no_odometry);
  ASSERT_EQ(s.scans.size(), 3u);
  EXPECT_EQ(s.scans[0].stamp, 10.0);
  EXPECT_EQ(s.scans[1].stamp, 11.0);
  EXPECT_EQ(s.scans[2].stamp, 12.0);
  EXPECT_EQ(s.counts.stamps_backwards, 0u);
  EXPECT_EQ(s.rules.odometry_source, "not used");
  EXPECT_FALSE(s.scans[0].odometry);
}

// Odometry from 2 s to 8 s; scans before and after it are kept without odometry. Scans in a
// frame without a mount, in a second laser frame mounted elsewhere, or in an upside-down frame
// are skipped.
TEST_F(BagReader, MissingTransformsAreCountedByReason) {
  std::vector<BagRecord> records = {static_mount("laser", 0.2, 0.1, 0.3),
                                    static_mount("laser2", 0.5, 0, 0)};
  bag::TransformMessage upside = planar_transform(stamp_of(1.0), "base_link", "upside", 0, 0, 0);
  upside.qx = 1.0;  // half a turn about x
  upside.qw = 0.0;
  records.push_back({"/tf_static", stamp_of(1.0), TfRecord{{upside}}});
  for (double t = 2.0; t <= 8.0; t += 1.0) records.push_back(odom_tf(t, t, 0, 0));
  for (const double t : {1.0, 3.0, 5.0, 9.0}) records.push_back(scan_record(small_scan(t)));
  BagRecord unstamped = scan_record(small_scan(0.0));  // a driver that leaves the stamp at 0
  unstamped.time = stamp_of(9.5);
  records.push_back(unstamped);
  records.push_back(scan_record(small_scan(4.0, "ghost")));
  records.push_back(scan_record(small_scan(4.5, "laser2")));
  records.push_back(scan_record(small_scan(4.6, "upside")));
  const Read r = read_all(write("missing.bag", records));
  ASSERT_EQ(r.scans.size(), 5u);
  EXPECT_EQ(r.rules.scans, 5u);
  EXPECT_EQ(r.rules.scan_messages, 8u);
  EXPECT_EQ(r.rules.laser_frame, "laser");
  EXPECT_FALSE(r.scans[0].odometry);  // 1 s: before the first odometry
  ASSERT_TRUE(r.scans[1].odometry);
  EXPECT_NEAR(r.scans[1].odometry->x, 3.0, kExact);
  ASSERT_TRUE(r.scans[2].odometry);
  EXPECT_FALSE(r.scans[3].odometry);  // 9 s: after the last
  EXPECT_FALSE(r.scans[4].odometry);  // 0 s: not the latest odometry
  expect_counts(r.counts.without_odometry, {{"zero_stamp", 1},
                                            {"before_odometry", 1},
                                            {"after_odometry", 1},
                                            {"no_odometry_transform", 0}});
  expect_counts(r.counts.bad, {{"no_mount", 1}, {"other_mount", 1}, {"tilted_mount", 1}});
  EXPECT_EQ(r.counts.bad_total(), 3u);
  ASSERT_EQ(r.problems.size(), 3u);
  EXPECT_NE(r.problems[0].find("ghost"), std::string::npos) << r.problems[0];
  EXPECT_NE(r.problems[0].find("/scan message 2 at 4.000000000"), std::string::npos)
      << r.problems[0];

  // Odometry between frames /tf does not connect: every scan without it, and a note why.
  BagInputOptions elsewhere;
  elsewhere.odom_frame = "map";
  const Read e = read_all(dir / "missing.bag", elsewhere);
  EXPECT_EQ(e.counts.without_odometry.at("no_odometry_transform"), 4u);
  EXPECT_NE(e.rules.odometry_note.find("map -> base_link"), std::string::npos)
      << e.rules.odometry_note;

  // skip() passes scans by as next() reads them: the same scans after them, counts and problems.
  for (std::size_t skipped = 0; skipped <= r.scans.size(); ++skipped) {
    BagScanReader reader(dir / "missing.bag", {});
    for (std::size_t k = 0; k < skipped; ++k) ASSERT_TRUE(reader.skip());
    slam::SlamScan scan;
    for (std::size_t k = skipped; k < r.scans.size(); ++k) {
      ASSERT_TRUE(reader.next(scan, {}));
      EXPECT_EQ(scan.stamp, r.scans[k].stamp);
      EXPECT_EQ(scan.points, r.scans[k].points);
      EXPECT_TRUE(same(scan.odometry, r.scans[k].odometry));
    }
    EXPECT_FALSE(reader.skip());
    EXPECT_EQ(reader.counts().bad, r.counts.bad);
    EXPECT_EQ(reader.counts().without_odometry, r.counts.without_odometry);
    EXPECT_EQ(reader.counts().stamps_backwards, r.counts.stamps_backwards);
    EXPECT_EQ(reader.problems(), r.problems);
  }
}

// Wrong lengths and unusable geometry are skipped; one reading off is a driver's rounding; a
// negative increment is a clockwise laser; NaN, inf and out-of-range readings are no return.
TEST_F(BagReader, OddGeometriesAreSkippedOrRead) {
  std::vector<BagRecord> records = {static_mount("laser", 0, 0, 0)};
  const auto add = [&](bag::LaserScanMessage s) { records.push_back(scan_record(s)); };
  bag::LaserScanMessage s = small_scan(1.0);
  add(s);  // good: 5 readings
  s = small_scan(2.0);
  s.ranges.resize(7, 2.0f);  // 2 too many
  add(s);
  s = small_scan(3.0);
  s.ranges.resize(3);  // 2 too few
  add(s);
  s = small_scan(4.0);
  s.ranges.push_back(2.0f);  // 6: angle_max one increment short, as some drivers round
  add(s);
  s = small_scan(5.0);
  s.angle_increment = 0.0f;
  add(s);
  s = small_scan(6.0);
  s.angle_min = kNaN;
  add(s);
  s = small_scan(7.0);
  s.range_min = 20.0f;  // above range_max
  add(s);
  s = small_scan(8.0);  // clockwise: 0.2 down to -0.2
  s.angle_min = 0.2f;
  s.angle_max = -0.2f;
  s.angle_increment = -0.1f;
  s.ranges = {1.0f, 2.0f, 3.0f, 4.0f, 5.0f};
  add(s);
  s = small_scan(9.0);  // no return: NaN, inf, below range_min, above range_max
  s.range_min = 0.5f;
  s.range_max = 4.0f;
  s.ranges = {kNaN, kInf, 0.4f, 4.5f, 4.0f};
  add(s);
  s = small_scan(10.0);  // the clockwise increment with angles that say counter-clockwise
  s.angle_increment = -0.1f;
  add(s);
  BagInputOptions options;
  options.use_odometry = false;
  const Read r = read_all(write("geometry.bag", records), options);
  ASSERT_EQ(r.scans.size(), 4u);
  EXPECT_EQ(r.counts.bad.at("wrong_length"), 3u);
  EXPECT_EQ(r.counts.bad.at("bad_geometry"), 3u);
  EXPECT_EQ(r.counts.bad_total(), 6u);
  EXPECT_NE(r.problems.at(0).find("7 readings"), std::string::npos) << r.problems[0];

  EXPECT_EQ(r.scans[0].stamp, 1.0);
  EXPECT_EQ(r.scans[0].points.size(), 5u);
  EXPECT_EQ(r.scans[1].stamp, 4.0);
  EXPECT_EQ(r.scans[1].points.size(), 6u);
  // Reading i at angle_min + i * angle_increment.
  const slam::SlamScan& cw = r.scans[2];
  ASSERT_EQ(cw.points.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    const double a = static_cast<double>(0.2f) + i * static_cast<double>(-0.1f);
    const double range = static_cast<double>(static_cast<float>(i + 1));
    EXPECT_NEAR(cw.points[i].x(), range * std::cos(a), 1e-12);
    EXPECT_NEAR(cw.points[i].y(), range * std::sin(a), 1e-12);
  }
  // Only the reading at range_max itself is a point.
  const slam::SlamScan& gaps = r.scans[3];
  ASSERT_EQ(gaps.points.size(), 1u);
  EXPECT_NEAR(gaps.points[0].norm(), 4.0, 1e-6);

  // The configuration's range limits apply on top of the scan's.
  slam::RangeConfig range;
  range.min_range_m = 2.5;
  range.max_range_m = 4.5;
  const Read c = read_all(dir / "geometry.bag", options, range);
  EXPECT_EQ(c.scans[0].points.size(), 0u);  // 2 m < 2.5 m
  EXPECT_EQ(c.scans[2].points.size(), 2u);  // 3 and 4 m
}

TEST_F(BagReader, TheRulesOfALaserScan) {
  bag::LaserScanMessage s = small_scan(1.0);
  EXPECT_NEAR(bag::expected_readings(s), 5.0, 1e-6);
  EXPECT_EQ(bag::check_laser_scan(s), bag::ScanFault::kNone);
  s.ranges.resize(4);  // one short: rounding
  EXPECT_EQ(bag::check_laser_scan(s), bag::ScanFault::kNone);
  s.ranges.resize(3);
  EXPECT_EQ(bag::check_laser_scan(s), bag::ScanFault::kWrongLength);
  s = small_scan(1.0);
  s.range_max = kInf;
  EXPECT_EQ(bag::check_laser_scan(s), bag::ScanFault::kBadGeometry);
  s = small_scan(1.0);
  s.ranges.clear();
  s.angle_max = s.angle_min;  // a one-reading geometry with none: empty, not wrong
  EXPECT_EQ(bag::check_laser_scan(s), bag::ScanFault::kNone);
}

TEST_F(BagReader, MountFromTfStaticFromTfAndAChain) {
  BagInputOptions options;
  options.use_odometry = false;
  {
    const Read r = read_all(
        write("static.bag", {static_mount("laser", 0.2, 0.1, 0.3), scan_record(small_scan(2.0))}),
        options);
    EXPECT_EQ(r.rules.mount_source, "/tf_static");
    EXPECT_NEAR(r.rules.laser_mount.x, 0.2, kExact);
    EXPECT_NEAR(r.rules.laser_mount.y, 0.1, kExact);
    EXPECT_NEAR(r.rules.laser_mount.theta, 0.3, kExact);
  }
  {
    std::vector<BagRecord> records;
    for (const double t : {1.0, 2.0, 3.0}) {
      records.push_back(
          {"/tf", stamp_of(t),
           TfRecord{{planar_transform(stamp_of(t), "base_link", "laser", 0.2, 0.1, 0.3)}}});
    }
    records.push_back(scan_record(small_scan(2.0)));
    const Read r = read_all(write("dynamic.bag", records), options);
    EXPECT_EQ(r.rules.mount_source, "/tf");
    EXPECT_NEAR(r.rules.laser_mount.x, 0.2, kExact);
    EXPECT_NEAR(r.rules.laser_mount.y, 0.1, kExact);
    EXPECT_NEAR(r.rules.laser_mount.theta, 0.3, kExact);
  }
  {
    // base_link -> plate -> laser, and a leading '/' as old bags write frames.
    const Pose2D plate{0.1, 0.0, 0.5}, laser{0.1, 0.05, -0.2};
    const Pose2D expected = plate * laser;
    const Read r = read_all(
        write("chain.bag", {static_mount("plate", plate.x, plate.y, plate.theta, "/base_link"),
                            {"/tf_static", stamp_of(1.0),
                             TfRecord{{planar_transform(stamp_of(1.0), "plate", "/laser", laser.x,
                                                        laser.y, laser.theta)}}},
                            scan_record(small_scan(2.0, "/laser"))}),
        options);
    EXPECT_NEAR(r.rules.laser_mount.x, expected.x, kExact);
    EXPECT_NEAR(r.rules.laser_mount.y, expected.y, kExact);
    EXPECT_NEAR(r.rules.laser_mount.theta, expected.theta, kExact);
  }
  {
    // Scans in the base frame: the identity, nothing looked up.
    const Read r =
        read_all(write("base.bag", {scan_record(small_scan(2.0, "base_link"))}), options);
    EXPECT_EQ(r.rules.mount_source, "identity");
    EXPECT_TRUE(same(r.rules.laser_mount, Pose2D()));
  }
  {
    // --laser-pose: given, whatever the frames.
    options.laser_pose = Pose2D{1.0, -0.5, 0.25};
    const Read r = read_all(write("given.bag", {scan_record(small_scan(2.0, "nowhere"))}), options);
    EXPECT_EQ(r.rules.mount_source, "--laser-pose");
    EXPECT_TRUE(same(r.rules.laser_mount, Pose2D{1.0, -0.5, 0.25}));
    EXPECT_EQ(r.scans.size(), 1u);
  }
}

// Two samples 1 s apart and a scan a quarter of the way: translation linear, the rotation about
// z slerped (its angle linear), as tf2 interpolates; looked up at the header stamp, not the
// record time. Across +-pi the shorter way round.
TEST_F(BagReader, OdometryIsInterpolatedAtTheHeaderStampFromTfOrATopic) {
  const double t0 = 10.0, t1 = 11.0;
  const Pose2D a{1.0, 2.0, 0.1}, b{2.0, 4.0, 0.5};
  const Pose2D c{0.0, 0.0, 3.0}, d{1.0, 0.0, -3.0};  // 0.283 rad apart across pi
  for (const bool topic : {false, true}) {
    std::vector<BagRecord> records = {static_mount("laser", 0, 0, 0)};
    const auto sample = [&](double t, const Pose2D& p) {
      const bag::TransformMessage m =
          planar_transform(stamp_of(t), "odom", "base_link", p.x, p.y, p.theta);
      if (topic) {
        records.push_back({"/odom", stamp_of(t), OdometryRecord{m}});
      } else {
        records.push_back({"/tf", stamp_of(t), TfRecord{{m}}});
      }
    };
    sample(t0, a);
    sample(t1, b);
    sample(20.0, c);
    sample(21.0, d);
    BagRecord s = scan_record(small_scan(t0 + 0.25));
    s.time = stamp_of(t1 + 0.5);  // recorded later
    records.push_back(s);
    records.push_back(scan_record(small_scan(20.5)));
    BagInputOptions options;
    if (topic) options.odometry_topic = "/odom";
    const Read r = read_all(write(topic ? "topic.bag" : "tf.bag", records), options);
    ASSERT_EQ(r.scans.size(), 2u);
    ASSERT_TRUE(r.scans[0].odometry) << topic;
    EXPECT_NEAR(r.scans[0].odometry->x, 1.25, kExact);
    EXPECT_NEAR(r.scans[0].odometry->y, 2.5, kExact);
    EXPECT_NEAR(r.scans[0].odometry->theta, 0.2, kExact);
    ASSERT_TRUE(r.scans[1].odometry) << topic;
    EXPECT_NEAR(r.scans[1].odometry->x, 0.5, kExact);
    EXPECT_NEAR(std::abs(normalize_angle(r.scans[1].odometry->theta)), testing::kPi, kExact);
    EXPECT_EQ(r.rules.odometry_source,
              topic ? "/odom (nav_msgs/Odometry odom -> base_link)" : "/tf odom -> base_link");
    EXPECT_EQ(topic ? r.rules.odometry_messages : r.rules.transforms, 4u);
  }
}

TEST_F(BagReader, TopicRules) {
  using bag::TopicInfo;
  const TopicInfo scan{"/scan", "sensor_msgs/LaserScan", 3},
      front{"/front", "sensor_msgs/LaserScan", 2}, rear{"/rear", "sensor_msgs/LaserScan", 2},
      odom{"/odom", "nav_msgs/Odometry", 9}, text{"/text", "std_msgs/String", 1};
  EXPECT_EQ(bag::choose_scan_topic({front, odom}, "", "b"), "/front");  // the only one
  EXPECT_EQ(bag::choose_scan_topic({front, scan, rear}, "", "b"), "/scan");
  EXPECT_EQ(bag::choose_scan_topic({front, scan, rear}, "/rear", "b"), "/rear");
  const auto error = [](const std::vector<TopicInfo>& topics, const std::string& asked) {
    try {
      bag::choose_scan_topic(topics, asked, "run.bag");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  // Several, none /scan: an error that lists them.
  std::string e = error({front, rear, odom}, "");
  EXPECT_NE(e.find("--scan-topic"), std::string::npos) << e;
  EXPECT_NE(e.find("/front (sensor_msgs/LaserScan, 2 messages), /rear"), std::string::npos) << e;
  e = error({odom, text}, "");
  EXPECT_NE(e.find("no sensor_msgs/LaserScan topic"), std::string::npos) << e;
  EXPECT_NE(e.find("/odom (nav_msgs/Odometry"), std::string::npos) << e;
  e = error({front, scan}, "/missing");
  EXPECT_NE(e.find("/missing: no such topic"), std::string::npos) << e;
  EXPECT_NE(e.find("/front"), std::string::npos) << e;
  e = error({front, odom}, "/odom");
  EXPECT_NE(e.find("is a nav_msgs/Odometry topic"), std::string::npos) << e;
  EXPECT_NO_THROW(bag::check_odometry_topic({front, odom}, "/odom", "b"));
  EXPECT_THROW(bag::check_odometry_topic({front, odom}, "/front", "b"), std::runtime_error);

  // In a bag: /scan of another type beside one LaserScan topic.
  const Read r =
      read_all(write("topics.bag", {{"/scan", stamp_of(1.0), testing::TextRecord{"hi"}},
                                    scan_record(small_scan(2.0, "base_link"), "/base_scan")}));
  EXPECT_EQ(r.rules.scan_topic, "/base_scan");
  EXPECT_EQ(r.scans.size(), 1u);
}

// What tf2 would refuse with a warning on standard error is counted, and nothing printed.
TEST_F(BagReader, BadTransformsAreCountedNotPrinted) {
  bag::TransformMessage nan = planar_transform(stamp_of(2.0), "odom", "base_link", 0, 0, 0);
  nan.x = std::numeric_limits<double>::quiet_NaN();
  bag::TransformMessage unnormalised =
      planar_transform(stamp_of(2.5), "odom", "base_link", 0, 0, 0);
  unnormalised.qw = 2.0;
  const bag::TransformMessage self = planar_transform(stamp_of(2.0), "odom", "odom", 0, 0, 0);
  const bag::TransformMessage orphan = planar_transform(stamp_of(2.0), "odom", "", 0, 0, 0);
  // A corrupt stamp at the end of time: ros::Time would throw normalising it, and its span
  // would overflow the buffer's cache length.
  bag::TransformMessage garbled = planar_transform(stamp_of(2.0), "odom", "base_link", 0, 0, 0);
  garbled.stamp = {4294967295u, 1999999999u};
  const std::vector<BagRecord> records = {
      static_mount("laser", 0, 0, 0),
      odom_tf(1.0, 1.0, 0, 0),
      {"/tf", stamp_of(2.0), TfRecord{{nan, self, orphan, unnormalised, garbled}}},
      odom_tf(3.0, 3.0, 0, 0),
      odom_tf(3.0, 30.0, 0, 0),  // the same stamp again: tf2 keeps the first
      scan_record(small_scan(2.0))};
  ::testing::internal::CaptureStderr();
  const Read r = read_all(write("bad-tf.bag", records));
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_TRUE(err.empty()) << err;
  expect_counts(r.counts.bad, {{"transform_not_finite", 1},
                               {"transform_bad_quaternion", 1},
                               {"transform_to_itself", 1},
                               {"transform_without_frame", 1},
                               {"transform_repeated_stamp", 1},
                               {"transform_bad_stamp", 1}});
  EXPECT_EQ(r.rules.transforms, 2u);
  ASSERT_EQ(r.scans.size(), 1u);
  ASSERT_TRUE(r.scans[0].odometry);
  EXPECT_NEAR(r.scans[0].odometry->x, 2.0, kExact);  // between 1 s and the first 3 s
}

TEST_F(BagReader, BagsThatCannotBeReadThrowWithTheirName) {
  const std::vector<BagRecord> records = {
      static_mount("laser", 0, 0, 0), scan_record(small_scan(1.0)), scan_record(small_scan(2.0))};
  const fs::path good = write("good.bag", records);
  std::ifstream in(good, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto file = [&](const std::string& name, const std::string& content) {
    const fs::path p = dir / name;
    std::ofstream(p, std::ios::binary) << content;
    return p;
  };
  for (const fs::path& p :
       {file("cut.bag", bytes.substr(0, bytes.size() / 2)), file("magic.bag", "#ROSBAG V2.0\nxyz"),
        file("empty.bag", ""), file("junk.bag", std::string(5000, 'j')), dir / "missing.bag"}) {
    try {
      BagScanReader reader(p, {});
      ADD_FAILURE() << p << " was read";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
    }
  }
  // No usable scan: an error, not an empty run.
  try {
    BagScanReader reader(write("no-mount.bag", {scan_record(small_scan(1.0, "ghost"))}), {});
    ADD_FAILURE() << "no-mount.bag was read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no scan frame has a mount"), std::string::npos)
        << e.what();
  }
}

// Bytes overwritten inside the chunks of a bag: whatever rosbag makes of them, the reader
// throws a std::runtime_error or counts unreadable messages; it never crashes.
TEST_F(BagReader, CorruptChunksAreRefusedOrCountedWithoutCrashing) {
  std::vector<BagRecord> records = {static_mount("laser", 0, 0, 0)};
  for (int k = 0; k < 400; ++k) {
    records.push_back(odom_tf(k + 1, k, 0, 0));
    records.push_back(scan_record(small_scan(k + 1.5)));
  }
  for (const BagCompression c :
       {BagCompression::kNone, BagCompression::kLz4, BagCompression::kBz2}) {
    const fs::path p = write("corrupt.bag", records, c);
    std::fstream f(p, std::ios::in | std::ios::out | std::ios::binary);
    const auto size = static_cast<std::streamoff>(fs::file_size(p));
    for (int k = 1; k < 8; ++k) {  // 64 bytes at seven places through the data
      f.seekp(size * k / 10);
      f.write(std::string(64, '\x7f').data(), 64);
    }
    f.close();
    try {
      const Read r = read_all(p);
      std::printf("compression %d: %zu scans, %zu bad\n", static_cast<int>(c), r.scans.size(),
                  r.counts.bad_total());
      EXPECT_LE(r.scans.size(), 400u);
    } catch (const std::runtime_error& e) {
      std::printf("compression %d: %s\n", static_cast<int>(c), e.what());
      EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
    }
  }
}

// Random bytes at random places, many times over: each bag is refused or read, none crashes.
TEST_F(BagReader, RandomCorruptionNeverCrashes) {
  const std::uint64_t seed = testing::test_seed(17);
  std::printf("corruption seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  std::vector<BagRecord> records = {static_mount("laser", 0.1, 0, 0)};
  for (int k = 0; k < 40; ++k) {
    records.push_back(odom_tf(k + 1, k, 0, 0));
    records.push_back(scan_record(small_scan(k + 1.5)));
  }
  int refused = 0, read = 0;
  for (const BagCompression c : {BagCompression::kNone, BagCompression::kLz4}) {
    const fs::path clean = write("clean.bag", records, c);
    std::ifstream in(clean, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::uniform_int_distribution<std::size_t> where(0, bytes.size() - 1), how_many(1, 4);
    std::uniform_int_distribution<int> byte(0, 255);
    for (int trial = 0; trial < 150; ++trial) {
      std::string broken = bytes;
      for (std::size_t k = how_many(rng); k > 0; --k)
        broken[where(rng)] = static_cast<char>(byte(rng));
      const fs::path p = dir / "broken.bag";
      std::ofstream(p, std::ios::binary | std::ios::trunc) << broken;
      try {
        const Read r = read_all(p);
        EXPECT_LE(r.scans.size(), 40u);
        ++read;
      } catch (const std::runtime_error& e) {
        ++refused;
      }
    }
  }
  std::printf("%d corrupt bags read, %d refused\n", read, refused);
}

}  // namespace
}  // namespace nlocsm
