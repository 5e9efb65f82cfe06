// Lifelong mapping's trimmer: a finished submap is dropped once enough newer submaps cover its
// area, never while it is among the freshest somewhere.

#include "nlocsm/slam/submap_trimmer.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "nlocsm/slam/occupancy_update_table.hpp"

namespace nlocsm::slam {
namespace {

// Coverage points on a w x h metre rectangle, one per metre cell (centres).
std::vector<Eigen::Vector2f> rectangle(double x0, double y0, int w, int h) {
  std::vector<Eigen::Vector2f> out;
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      out.emplace_back(static_cast<float>(x0 + i + 0.5), static_cast<float>(y0 + j + 0.5));
    }
  }
  return out;
}

TEST(SubmapTrimmer, KeepsTheFreshestAndDropsTheCoveredOnes) {
  TrimmingConfig config;
  config.cell_m = 1.0;
  config.fresh_submaps = 2;
  config.min_fresh_cells = 5;
  // Five passes over the same 10 m x 4 m room, and one submap of a corridor seen once.
  std::vector<std::vector<Eigen::Vector2f>> coverage;
  for (int pass = 0; pass < 5; ++pass) coverage.push_back(rectangle(0, 0, 10, 4));
  coverage.push_back(rectangle(20, 0, 10, 2));
  std::vector<TrimmerSubmap> finished;
  for (std::size_t k = 0; k < coverage.size(); ++k) {
    finished.push_back({static_cast<int>(k), Pose2D{}, &coverage[k]});
  }
  // The corridor is the newest: the room's two freshest passes are 3 and 4.
  EXPECT_EQ(submaps_to_trim(finished, config), (std::vector<int>{0, 1, 2}));
  // More fresh submaps per cell keep more passes.
  config.fresh_submaps = 4;
  EXPECT_EQ(submaps_to_trim(finished, config), (std::vector<int>{0}));
}

TEST(SubmapTrimmer, AnOldSubmapThatStillSeesAPlaceAloneIsKept) {
  TrimmingConfig config;
  config.fresh_submaps = 1;
  config.min_fresh_cells = 5;
  // The old submap covers the room and a 3 m x 3 m alcove no newer one saw: 9 cells of its own.
  std::vector<Eigen::Vector2f> old = rectangle(0, 0, 10, 4);
  const auto alcove = rectangle(10, 0, 3, 3);
  old.insert(old.end(), alcove.begin(), alcove.end());
  const auto newer = rectangle(0, 0, 10, 4);
  const std::vector<TrimmerSubmap> finished = {{0, Pose2D{}, &old}, {1, Pose2D{}, &newer}};
  EXPECT_TRUE(submaps_to_trim(finished, config).empty());
  config.min_fresh_cells = 10;  // 9 cells of its own are no longer enough
  EXPECT_EQ(submaps_to_trim(finished, config), (std::vector<int>{0}));
}

TEST(SubmapTrimmer, CoverageIsCountedInTheMapFrame) {
  TrimmingConfig config;
  config.fresh_submaps = 1;
  config.min_fresh_cells = 5;
  // The same local coverage; the second submap placed 50 m away covers nothing of the first.
  const auto local = rectangle(0, 0, 6, 6);
  std::vector<TrimmerSubmap> finished = {{0, Pose2D{}, &local}, {1, Pose2D{50, 0, 0}, &local}};
  EXPECT_TRUE(submaps_to_trim(finished, config).empty());
  // Rotated by 90 degrees about the corner it covers x in [-6, 0): still apart from the first.
  finished[1].to_map = Pose2D{0, 0, M_PI / 2};
  EXPECT_TRUE(submaps_to_trim(finished, config).empty());
  // Rotated by 90 degrees about the room's centre it covers the same cells.
  finished[1].to_map = Pose2D{6, 0, M_PI / 2};
  EXPECT_EQ(submaps_to_trim(finished, config), (std::vector<int>{0}));
}

TEST(SubmapTrimmer, CoveragePointsAreTheObservedBlocks) {
  GridConfig grid;
  const MatchConfig match = SlamConfig{}.match;
  const OccupancyUpdateTable table(grid);
  Submap s(grid, match, table);
  // One beam from the origin to (3, 0): the cells along it are observed, nothing else.
  const std::vector<Eigen::Vector2d> hit = {{3.0, 0.0}};
  s.insert({0.0, 0.0}, hit);
  s.shrink_to_observed();
  const auto points = coverage_points(s, 1.0);
  // The beam crosses the metre blocks 0, 1, 2 and ends in block 3.
  ASSERT_EQ(points.size(), 4u);
  for (std::size_t k = 0; k < points.size(); ++k) {
    EXPECT_NEAR(points[k].y(), s.origin().y() + 0.5, 0.51);
    EXPECT_LT(points[k].x(), 4.0f);
  }
}

}  // namespace
}  // namespace nlocsm::slam
