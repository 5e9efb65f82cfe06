// Which LaserScans the node refuses (scan_problem): the rules nlocsm slam applies to a bag's.

#include "nlocsm_node/range_scan.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace nlocsm_node {
namespace {

// The intel bag's geometry: 180 readings, -90 to +89 degrees.
RangeScan intel_scan() {
  RangeScan s;
  s.stamp = {976052857u, 337530000u};
  s.frame_id = "base_link";
  s.angle_min = -1.5707963705062866f;
  s.angle_max = 1.5533430576324463f;
  s.angle_increment = 0.01745329238474369f;
  s.range_min = 0.0f;
  s.range_max = 20.0f;
  s.ranges.assign(180, 5.0f);
  return s;
}

TEST(ScanProblem, AGoodScanHasNone) {
  EXPECT_FALSE(scan_problem(intel_scan()));
}

TEST(ScanProblem, OneReadingEitherWayIsAccepted) {
  RangeScan s = intel_scan();
  s.ranges.resize(181);
  EXPECT_FALSE(scan_problem(s));
  s.ranges.resize(179);
  EXPECT_FALSE(scan_problem(s));
  s.ranges.resize(178);
  EXPECT_TRUE(scan_problem(s));
  s.ranges.resize(90);
  ASSERT_TRUE(scan_problem(s));
  EXPECT_NE(scan_problem(s)->find("90 readings"), std::string::npos);
}

TEST(ScanProblem, AClockwiseScanIsGood) {
  RangeScan s = intel_scan();
  std::swap(s.angle_min, s.angle_max);
  s.angle_increment = -s.angle_increment;
  EXPECT_FALSE(scan_problem(s));
  s.angle_increment = -s.angle_increment;  // angles and increment disagree
  EXPECT_TRUE(scan_problem(s));
}

TEST(ScanProblem, BadFieldsAreNamed) {
  RangeScan s = intel_scan();
  s.angle_increment = 0.0f;
  ASSERT_TRUE(scan_problem(s));
  EXPECT_EQ(*scan_problem(s),
            "angle_increment is 0: angle_min -1.57079637, angle_max 1.55334306, angle_increment "
            "0, range_min 0, range_max 20");
  s = intel_scan();
  s.angle_max = std::numeric_limits<float>::quiet_NaN();
  ASSERT_TRUE(scan_problem(s));
  EXPECT_EQ(scan_problem(s)->rfind("an angle or range field is not finite: ", 0), 0u)
      << *scan_problem(s);
  s = intel_scan();
  s.range_min = 30.0f;
  ASSERT_TRUE(scan_problem(s));
  EXPECT_EQ(scan_problem(s)->rfind("range_min is above range_max: ", 0), 0u) << *scan_problem(s);
  s = intel_scan();
  s.frame_id.clear();
  EXPECT_TRUE(scan_problem(s));
  s = intel_scan();
  s.stamp = {};  // tf would read it as "the latest"
  EXPECT_TRUE(scan_problem(s));
  s = intel_scan();
  s.ranges.assign(kMaxReadings + 1, 1.0f);
  s.angle_increment = (s.angle_max - s.angle_min) / static_cast<float>(kMaxReadings);
  EXPECT_TRUE(scan_problem(s));
}

TEST(ScanProblem, NaNAndInfiniteReadingsAreNoReturnNotAProblem) {
  RangeScan s = intel_scan();
  s.ranges[0] = std::numeric_limits<float>::quiet_NaN();
  s.ranges[1] = std::numeric_limits<float>::infinity();
  EXPECT_FALSE(scan_problem(s));
}

}  // namespace
}  // namespace nlocsm_node
