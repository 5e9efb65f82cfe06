// The shared intel bag against the Carmen recording it was made from (../shared/datasets; the
// test skips without them): what the bag reader gives, scan by scan, and where it differs from
// what nlocsm slam reads in intel-raw.log.gz (docs/ros-bags.md, "Measured").
//
// - Order: rosbag orders a bag by record time, which the converter set to the header stamps, so
//   the bag holds the log's scans sorted by stamp (the log's 631 backward stamps are gone).
// - Points: the log's readings in [0.1 m, 20 m] (the bag's range_max is 20 m), to float32's
//   rounding of readings and angles (under 1e-5 m at 20 m).
// - Odometry: the ODOM lines (stamps sorted, interpolated at the scan's stamp by tf2), not the
//   FLASER's odometry fields the log run uses; they differ wherever the log's ODOM stamps are out
//   of order.

#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "nlocsm/rosbag/bag_scan_reader.hpp"

namespace nlocsm {
namespace {

namespace fs = std::filesystem;

struct LogScan {
  double stamp = 0.0;
  std::vector<double> ranges;
  Pose2D odometry;  // the FLASER's odometry fields
};

struct OdomLine {
  double stamp = 0.0;
  Pose2D pose;
};

// FLASER and ODOM lines of a (gzip) Carmen log.
bool read_log(const fs::path& path, std::vector<LogScan>& scans, std::vector<OdomLine>& odom) {
  gzFile f = gzopen(path.c_str(), "rb");
  if (!f) return false;
  std::vector<char> buf(1 << 16);
  while (gzgets(f, buf.data(), static_cast<int>(buf.size()))) {
    std::istringstream in(buf.data());
    std::string kind;
    in >> kind;
    if (kind == "ODOM") {
      OdomLine o;
      double tv = 0, rv = 0, accel = 0;
      in >> o.pose.x >> o.pose.y >> o.pose.theta >> tv >> rv >> accel >> o.stamp;
      odom.push_back(o);
    } else if (kind == "FLASER") {
      LogScan s;
      std::size_t n = 0;
      in >> n;
      s.ranges.resize(n);
      for (double& r : s.ranges) in >> r;
      double x = 0, y = 0, theta = 0;
      in >> x >> y >> theta >> s.odometry.x >> s.odometry.y >> s.odometry.theta >> s.stamp;
      scans.push_back(s);
    }
  }
  gzclose(f);
  return true;
}

// Linear in position, the shorter way round in heading (tf2's slerp about z).
Pose2D interpolate(const std::vector<OdomLine>& sorted, double stamp) {
  const auto after = std::upper_bound(sorted.begin(), sorted.end(), stamp,
                                      [](double t, const OdomLine& o) { return t < o.stamp; });
  const OdomLine& b = *after;
  const OdomLine& a = *(after - 1);
  const double u = (stamp - a.stamp) / (b.stamp - a.stamp);
  return {a.pose.x + u * (b.pose.x - a.pose.x), a.pose.y + u * (b.pose.y - a.pose.y),
          a.pose.theta + u * normalize_angle(b.pose.theta - a.pose.theta)};
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

TEST(IntelBag, HoldsTheLogsReadingsInStampOrderAndTheOdomLinesOdometry) {
  const fs::path datasets = fs::path(NLOCSM_SHARED_DIR) / "datasets";
  const fs::path xz = datasets / "intel-ros1.bag.xz", log = datasets / "intel-raw.log.gz";
  if (!fs::exists(xz) || !fs::exists(log)) GTEST_SKIP() << "no " << xz << " or " << log;
  const fs::path bag = fs::temp_directory_path() / "nlocsm_rosbag_intel_test.bag";
  const std::string unpack = "xz -dc '" + xz.string() + "' > '" + bag.string() + "'";
  if (std::system(unpack.c_str()) != 0) GTEST_SKIP() << "cannot run: " << unpack;

  std::vector<LogScan> scans;
  std::vector<OdomLine> odom;
  ASSERT_TRUE(read_log(log, scans, odom));
  std::size_t log_backwards = 0;
  for (std::size_t k = 1; k < scans.size(); ++k)
    log_backwards += scans[k].stamp < scans[k - 1].stamp;
  std::stable_sort(scans.begin(), scans.end(),
                   [](const LogScan& a, const LogScan& b) { return a.stamp < b.stamp; });
  std::sort(odom.begin(), odom.end(),
            [](const OdomLine& a, const OdomLine& b) { return a.stamp < b.stamp; });

  bag::BagScanReader reader(bag, {});
  EXPECT_EQ(reader.rules().scans, scans.size());
  EXPECT_EQ(reader.rules().mount_source, "identity");
  const slam::RangeConfig range;  // 0.1 m to 30 m
  const double bag_range_max = 20.0;
  slam::SlamScan s;
  std::size_t k = 0, capped = 0;
  double worst_point = 0.0, worst_interpolation = 0.0;
  std::vector<double> off_fields;
  while (reader.next(s, range)) {
    ASSERT_LT(k, scans.size());
    const LogScan& l = scans[k];
    ASSERT_NEAR(s.stamp, l.stamp, 1e-6) << k;
    PointScan expected;
    bool lost = false;
    for (std::size_t i = 0; i < l.ranges.size(); ++i) {
      const double r = l.ranges[i];
      if (r >= range.min_range_m && r < 30.0 && r > bag_range_max) lost = true;
      if (!(r >= range.min_range_m && r <= bag_range_max)) continue;
      const double a = -M_PI / 2 + static_cast<double>(i) * M_PI / 180;
      expected.emplace_back(r * std::cos(a), r * std::sin(a));
    }
    capped += lost;
    ASSERT_EQ(s.points.size(), expected.size()) << k;
    for (std::size_t i = 0; i < expected.size(); ++i) {
      worst_point = std::max(worst_point, (s.points[i] - expected[i]).norm());
    }
    if (s.odometry) {
      const Pose2D o = *s.odometry, i = interpolate(odom, s.stamp);
      worst_interpolation = std::max({worst_interpolation, std::hypot(o.x - i.x, o.y - i.y),
                                      std::abs(normalize_angle(o.theta - i.theta))});
      off_fields.push_back(std::hypot(o.x - l.odometry.x, o.y - l.odometry.y));
    }
    ++k;
  }
  fs::remove(bag);
  EXPECT_EQ(k, scans.size());
  EXPECT_EQ(reader.counts().stamps_backwards, 0u);
  EXPECT_EQ(reader.counts().bad_total(), 0u);
  const auto over = [&](double d) {
    return std::count_if(off_fields.begin(), off_fields.end(), [d](double x) { return x > d; });
  };
  std::printf(
      "%zu scans (the log's %zu backward stamps sorted); %zu lose readings over 20 m; points "
      "within %.1e m of the log's; odometry within %.1e of the ODOM lines interpolated, and off "
      "the FLASER odometry fields by median %.4f m, p99 %.4f m, > 1 cm at %td scans, > 10 cm "
      "at %td\n",
      k, log_backwards, capped, worst_point, worst_interpolation, quantile(off_fields, 0.5),
      quantile(off_fields, 0.99), over(0.01), over(0.1));
  EXPECT_EQ(log_backwards, 631u);
  EXPECT_LT(worst_point, 1e-5);
  EXPECT_LT(worst_interpolation, 1e-5);  // the log's stamps as doubles: 1e-7 s at 1e9 s
  EXPECT_GT(over(0.1), 100);             // the difference from the log run's odometry is real
}

}  // namespace
}  // namespace nlocsm
