// count_see_through on grids drawn by hand: a beam that crosses a wall before its return counts,
// one that ends on the wall does not (the margin), short beams and non-finite points are not
// checked, cells off the map are no wall, the sensor's pose (translation and heading) is applied.
//
// The grids are 10 cm cells at the origin; the wall is one column of cells (x in [3.0, 3.1)) of
// probability 0.9 in free space of 0.1. The wall cell threshold 204 is the localizer's for
// tracking.wall_probability 0.8 (ceil(0.8 * 255)).

#include "nlocsm/localization/see_through.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>

namespace nlocsm::localization {
namespace {

constexpr double kRes = 0.1;
constexpr std::uint8_t kWall = 204;
constexpr double kMargin = 0.3;

// 50 x 50 cells of free space with the column i = 30 (x in [3.0, 3.1)) a wall.
ProbabilityGrid wall_grid(double wall_p = 0.9) {
  ProbabilityGrid g(kRes, {0.0, 0.0}, 50, 50, 0.1);
  for (int j = 0; j < 50; ++j) g.set_probability({30, j}, wall_p);
  return g;
}

SeeThroughCount count(const ProbabilityGrid& g, const Pose2D& sensor, const PointScan& pts,
                      double margin = kMargin) {
  return count_see_through(g, sensor, pts, kWall, margin);
}

// The sensor at (1.05, 2.55) looking along +x: the wall's near side is 1.95 m ahead.
const Pose2D kSensor{1.05, 2.55, 0.0};

TEST(SeeThrough, ABeamThroughTheWallCounts) {
  const ProbabilityGrid g = wall_grid();
  const SeeThroughCount c = count(g, kSensor, {{3.0, 0.0}});  // returns at x = 4.05, past it
  EXPECT_EQ(c.beams, 1u);
  EXPECT_EQ(c.through, 1u);
  EXPECT_DOUBLE_EQ(c.fraction(), 1.0);
}

TEST(SeeThrough, ABeamEndingOnTheWallDoesNotCount) {
  const ProbabilityGrid g = wall_grid();
  // Returns on the wall's near side, inside the wall cell and on its far side (x = 3.1): the
  // walk stops margin_m short of each, before the wall.
  for (const double x : {3.0, 3.05, 3.1}) {
    const SeeThroughCount c = count(g, kSensor, {{x - kSensor.x, 0.0}});
    EXPECT_EQ(c.beams, 1u) << x;
    EXPECT_EQ(c.through, 0u) << x;
  }
  // Without a margin the return inside the wall cell reaches it: the margin is what spares it.
  EXPECT_EQ(count(g, kSensor, {{3.05 - kSensor.x, 0.0}}, 0.0).through, 1u);
  // A return a margin and a cell past the wall's far side: the walk crosses the wall.
  EXPECT_EQ(count(g, kSensor, {{3.1 + kMargin + kRes - kSensor.x, 0.0}}).through, 1u);
}

TEST(SeeThrough, ShortBeamsAreNotChecked) {
  // A wall cell right in front of the sensor (x in [1.2, 1.3), the sensor at x = 1.05) and
  // returns beyond it: one shorter than twice the margin is not checked although its walk
  // (0.25 m, to x = 1.30) crosses the cell; one just longer is checked and counts.
  ProbabilityGrid g(kRes, {0.0, 0.0}, 50, 50, 0.1);
  g.set_probability({12, 25}, 0.9);
  const SeeThroughCount short_beam = count(g, kSensor, {{0.55, 0.0}});
  EXPECT_EQ(short_beam.beams, 0u);
  EXPECT_EQ(short_beam.through, 0u);
  EXPECT_DOUBLE_EQ(short_beam.fraction(), 0.0);  // no beams: 0, not NaN
  const SeeThroughCount longer = count(g, kSensor, {{0.65, 0.0}});
  EXPECT_EQ(longer.beams, 1u);
  EXPECT_EQ(longer.through, 1u);
  // The threshold scales with the margin: with 0.1 m the 0.25 m beam is checked (and its walk
  // to x = 1.20 reaches the cell).
  EXPECT_EQ(count(g, kSensor, {{0.25, 0.0}}, 0.1).beams, 1u);
  EXPECT_EQ(count(g, kSensor, {{0.19, 0.0}}, 0.1).beams, 0u);
}

TEST(SeeThrough, OffMapCellsAreNoWallAndTheWalkGoesOn) {
  const ProbabilityGrid g = wall_grid();
  // A sensor off the map (x = -2): the beam crosses 2 m of no map, then the wall: counts.
  EXPECT_EQ(count(g, {-2.0, 2.55, 0.0}, {{7.0, 0.0}}).through, 1u);
  // A beam leaving the map without meeting a wall, its return far off the map: checked, clean.
  const SeeThroughCount away = count(g, kSensor, {{-20.0, 0.0}});
  EXPECT_EQ(away.beams, 1u);
  EXPECT_EQ(away.through, 0u);
  // Past the top of the map, across where the wall column would go on: no wall there.
  EXPECT_EQ(count(g, {3.05, 6.0, 0.0}, {{3.0, 0.0}}).through, 0u);
}

TEST(SeeThrough, NonFinitePointsAreSkipped) {
  const ProbabilityGrid g = wall_grid();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const PointScan pts = {{nan, 0.0}, {0.0, nan}, {inf, 0.0}, {-inf, 1.0}, {nan, inf}, {3.0, 0.0}};
  const SeeThroughCount c = count(g, kSensor, pts);
  EXPECT_EQ(c.beams, 1u);  // the finite one only
  EXPECT_EQ(c.through, 1u);
  // A non-finite sensor or an empty map: nothing checked.
  EXPECT_EQ(count(g, {nan, 0.0, 0.0}, {{3.0, 0.0}}).beams, 0u);
  EXPECT_EQ(count(ProbabilityGrid{}, kSensor, {{3.0, 0.0}}).beams, 0u);
}

TEST(SeeThrough, TheWallThresholdIsTheCellValue) {
  // Cell 203 is below the threshold 204: not a wall; 204 is one.
  EXPECT_EQ(count(wall_grid(203.0 / 255.0), kSensor, {{3.0, 0.0}}).through, 0u);
  EXPECT_EQ(count(wall_grid(204.0 / 255.0), kSensor, {{3.0, 0.0}}).through, 1u);
}

TEST(SeeThrough, TheSensorsHeadingAndPositionAreApplied) {
  // A wall row j = 30 (y in [3.0, 3.1)); the sensor at (2.55, 1.05) facing +y: a point straight
  // ahead in the sensor frame (+x) goes up through the row.
  ProbabilityGrid g(kRes, {0.0, 0.0}, 50, 50, 0.1);
  for (int i = 0; i < 50; ++i) g.set_probability({i, 30}, 0.9);
  const Pose2D up{2.55, 1.05, std::numbers::pi / 2};
  EXPECT_EQ(count(g, up, {{3.0, 0.0}}).through, 1u);
  EXPECT_EQ(count(g, up, {{1.5, 0.0}}).through, 0u);   // ends 0.45 m short of the row
  EXPECT_EQ(count(g, up, {{0.0, 3.0}}).through, 0u);   // sensor's +y is map -x: no wall
  EXPECT_EQ(count(g, up, {{0.0, -3.0}}).through, 0u);  // map +x: none either
  // Facing -y: its +x goes down, away from the row; its -x goes up through it.
  const Pose2D down{2.55, 1.05, -std::numbers::pi / 2};
  EXPECT_EQ(count(g, down, {{3.0, 0.0}}).through, 0u);
  EXPECT_EQ(count(g, down, {{-3.0, 0.0}}).through, 1u);
}

TEST(SeeThrough, EveryBeamAcrossAWallOfOneCellCountsAndNoneShortOfIt) {
  // Random beams from the left of the wall (x < 2.5) to returns right of it (past its far side
  // by more than the margin, plus a cell) or short of it (the return's walk ending before
  // x = 3.0): a column of cells is crossed over at least a cell's width, so half-cell steps
  // cannot step over it.
  const ProbabilityGrid g = wall_grid();
  const std::uint64_t seed = 20261218;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> sx(0.2, 2.5), sy(0.5, 4.5), rx(3.1 + kMargin + kRes, 4.8),
      ry(0.2, 4.8), heading(-std::numbers::pi, std::numbers::pi);
  PointScan across, short_of;
  std::vector<Pose2D> sensors;
  for (int t = 0; t < 500; ++t) {
    const Pose2D s{sx(rng), sy(rng), heading(rng)};
    const Eigen::Vector2d far_end(rx(rng), ry(rng));
    // A return short of the wall: at least a margin and a cell before x = 3.0 along the beam.
    const Eigen::Vector2d dir = (far_end - Eigen::Vector2d(s.x, s.y)).normalized();
    const double to_wall = (3.0 - s.x) / dir.x();
    const double r = (to_wall - kRes) * std::uniform_real_distribution<double>(0.0, 1.0)(rng);
    const Eigen::Vector2d near_end = Eigen::Vector2d(s.x, s.y) + (r + kMargin) * dir;
    const Pose2D inv = s.inverse();
    const SeeThroughCount a = count(g, s, {inv.transform(far_end)});
    ASSERT_EQ(a.beams, 1u);
    ASSERT_EQ(a.through, 1u) << "sensor " << s.x << " " << s.y << " " << s.theta << " return "
                             << far_end.transpose();
    const Eigen::Vector2d local = inv.transform(near_end);
    const SeeThroughCount b = count(g, s, {local});
    ASSERT_EQ(b.through, 0u) << "sensor " << s.x << " " << s.y << " " << s.theta << " return "
                             << near_end.transpose();
    ASSERT_EQ(b.beams, local.norm() >= 2 * kMargin ? 1u : 0u);
  }
}

TEST(SeeThrough, CountsEachBeamOnceAndTheFractionIsTheirShare) {
  // Two walls in a row and 4 beams: 2 through (both walls crossed: still one each), 1 ending on
  // the first wall, 1 short beam.
  ProbabilityGrid g = wall_grid();
  for (int j = 0; j < 50; ++j) g.set_probability({40, j}, 0.9);  // x in [4.0, 4.1)
  const PointScan pts = {{3.9, 0.0}, {3.9, 0.3}, {1.95, 0.0}, {0.4, 0.0}};
  const SeeThroughCount c = count(g, kSensor, pts);
  EXPECT_EQ(c.beams, 3u);
  EXPECT_EQ(c.through, 2u);
  EXPECT_DOUBLE_EQ(c.fraction(), 2.0 / 3.0);
}

TEST(SeeThrough, SensorsFarOffTheMapSeeTheWallTheirBeamsCross) {
  // The walk covers only the part of a beam over the map: a sensor kilometres away whose beam
  // crosses the whole map still meets the wall, one whose beam misses the map meets nothing.
  const ProbabilityGrid g = wall_grid();
  const double d = 1000.0;
  EXPECT_EQ(count(g, {-d, 2.55, 0.0}, {{d + 4.0, 0.0}}).through, 1u);         // from the left
  EXPECT_EQ(count(g, {d, 2.55, std::numbers::pi}, {{d - 1.0, 0.0}}).through, 1u);  // from the right
  EXPECT_EQ(count(g, {-d, 2.55, 0.0}, {{d + 2.5, 0.0}}).through, 0u);  // returns short of it
  EXPECT_EQ(count(g, {-d, 7.0, 0.0}, {{d + 4.0, 0.0}}).through, 0u);   // passes above the map
  // Diagonally from below the map: enters at its bottom edge, crosses the wall at y = 0.5.
  const Pose2D diag{1.5, -1.0, std::numbers::pi / 4};
  EXPECT_EQ(count(g, diag, {{4.0, 0.0}}).through, 1u);
}

}  // namespace
}  // namespace nlocsm::localization
