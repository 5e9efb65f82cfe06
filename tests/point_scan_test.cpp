#include "nlocsm/point_scan.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include <gtest/gtest.h>

namespace nlocsm {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(PointsFromRanges, SkipsEveryKindOfNoReturn) {
  const LaserScanGeometry g{-std::numbers::pi / 2.0, std::numbers::pi / 4.0, 0.1, 10.0};
  const std::vector<std::optional<double>> ranges = {2.0,  std::nullopt, kNaN, kInf,
                                                     0.05, 10.5,         -1.0, 1.0};
  const PointScan pts = points_from_ranges(g, ranges);
  ASSERT_EQ(pts.size(), 2u);
  // ranges[0] at -pi/2, ranges[7] at -pi/2 + 7 pi/4 = 5 pi/4.
  EXPECT_NEAR(pts[0].x(), 0.0, 1e-12);
  EXPECT_NEAR(pts[0].y(), -2.0, 1e-12);
  EXPECT_NEAR(pts[1].x(), std::cos(1.25 * std::numbers::pi), 1e-12);
  EXPECT_NEAR(pts[1].y(), std::sin(1.25 * std::numbers::pi), 1e-12);
}

TEST(PointsFromRanges, RangeLimitsAreInclusive) {
  const LaserScanGeometry g{0.0, 0.1, 0.5, 4.0};
  const std::vector<std::optional<double>> ranges = {0.5, 4.0, 0.4999, 4.0001};
  EXPECT_EQ(points_from_ranges(g, ranges).size(), 2u);
}

TEST(PointsFromRanges, NonFiniteGeometryGivesNoPoints) {
  const std::vector<std::optional<double>> ranges = {1.0, 2.0};
  EXPECT_TRUE(points_from_ranges({kNaN, 0.1, 0.0, 10.0}, ranges).empty());
  EXPECT_TRUE(points_from_ranges({0.0, kInf, 0.0, 10.0}, ranges).empty());
}

TEST(PrepareScan, DropsNonFiniteAndFarPoints) {
  const PointScan raw = {{1.0, 0.0}, {kNaN, 1.0}, {1e9, 0.0}, {0.0, kInf}, {0.0, 2.0}};
  const ScanPreparation prep = prepare_scan(raw, 100.0, 90);
  EXPECT_EQ(prep.points.size(), 2u);
  EXPECT_EQ(prep.dropped_non_finite, 2u);
  EXPECT_EQ(prep.dropped_far, 1u);
}

TEST(PrepareScan, DecimatesUniformlyByIndex) {
  PointScan raw;
  for (int k = 0; k < 270; ++k) raw.emplace_back(1.0, k);
  const ScanPreparation prep = prepare_scan(raw, 1000.0, 90);
  ASSERT_EQ(prep.points.size(), 90u);
  for (int k = 0; k < 90; ++k) EXPECT_EQ(prep.points[k].y(), 3.0 * k);  // every third
}

TEST(PrepareScan, ZeroMaxPointsKeepsAll) {
  PointScan raw(500, Eigen::Vector2d(1.0, 1.0));
  EXPECT_EQ(prepare_scan(raw, 10.0, 0).points.size(), 500u);
  EXPECT_EQ(prepare_scan(raw, 10.0, 600).points.size(), 500u);
}

}  // namespace
}  // namespace nlocsm
