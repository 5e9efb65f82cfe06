#include "nlocsm/probability_grid.hpp"

#include <limits>
#include <stdexcept>

#include <gtest/gtest.h>

namespace nlocsm {
namespace {

TEST(ProbabilityGrid, WorldToCellAndBack) {
  const ProbabilityGrid g(0.05, {-1.0, 2.0}, 40, 20);
  const auto c = g.world_to_cell({-1.0 + 0.05 * 7.5, 2.0 + 0.05 * 3.2});
  ASSERT_TRUE(c);
  EXPECT_EQ(*c, (CellIndex{7, 3}));
  const Eigen::Vector2d centre = g.cell_center({7, 3});
  EXPECT_NEAR(centre.x(), -1.0 + 0.375, 1e-12);
  EXPECT_NEAR(centre.y(), 2.0 + 0.175, 1e-12);
  EXPECT_EQ(*g.world_to_cell(centre), (CellIndex{7, 3}));
}

TEST(ProbabilityGrid, OutsideTheMapIsNulloptAndZero) {
  ProbabilityGrid g(0.1, {0.0, 0.0}, 10, 10, 0.7);
  EXPECT_FALSE(g.world_to_cell({-0.001, 0.5}));
  EXPECT_FALSE(g.world_to_cell({1.0, 0.5}));  // the upper edge belongs to no cell
  EXPECT_FALSE(g.world_to_cell({std::numeric_limits<double>::quiet_NaN(), 0.5}));
  EXPECT_FALSE(g.world_to_cell({1e300, 0.5}));
  EXPECT_FLOAT_EQ(g.probability({-1, 0}), 0.0f);
  EXPECT_FLOAT_EQ(g.probability({0, 10}), 0.0f);
  EXPECT_NEAR(g.probability({3, 3}), 0.7, 0.51 / 255.0);  // 8-bit quantisation
}

TEST(ProbabilityGrid, CellsAreEightBitProbabilities) {
  ProbabilityGrid g(0.05, {0.0, 0.0}, 4, 4);
  g.set_probability({1, 2}, 0.9);
  EXPECT_EQ(g.raw({1, 2}), 230);
  g.set_probability({1, 2}, 7.0);
  EXPECT_EQ(g.raw({1, 2}), 255);
  g.set_probability({1, 2}, -3.0);
  EXPECT_EQ(g.raw({1, 2}), 0);
  g.set_probability({1, 2}, std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(g.raw({1, 2}), 0);
  g.set_probability({9, 9}, 1.0);  // ignored
  EXPECT_EQ(probability_to_cell(0.5), 128);
}

TEST(ProbabilityGrid, RejectsBadGeometry) {
  EXPECT_THROW(ProbabilityGrid(0.0, {0.0, 0.0}, 4, 4), std::invalid_argument);
  EXPECT_THROW(ProbabilityGrid(-0.05, {0.0, 0.0}, 4, 4), std::invalid_argument);
  EXPECT_THROW(ProbabilityGrid(std::numeric_limits<double>::quiet_NaN(), {0.0, 0.0}, 4, 4),
               std::invalid_argument);
  EXPECT_THROW(ProbabilityGrid(0.05, {std::numeric_limits<double>::infinity(), 0.0}, 4, 4),
               std::invalid_argument);
  EXPECT_THROW(ProbabilityGrid(0.05, {0.0, 0.0}, 0, 4), std::invalid_argument);
  EXPECT_THROW(ProbabilityGrid(0.05, {0.0, 0.0}, 1 << 16, 1 << 16), std::invalid_argument);
  EXPECT_THROW(ProbabilityGrid(0.05, {0.0, 0.0}, 2, 2, std::vector<std::uint8_t>(3)),
               std::invalid_argument);
}

}  // namespace
}  // namespace nlocsm

namespace nlocsm {
namespace {

TEST(ProbabilityGrid, SubmapKeepsCellsAndWorldPositions) {
  ProbabilityGrid g(0.1, {1.0, 2.0}, 10, 8);
  g.set_probability({4, 3}, 1.0);
  const ProbabilityGrid s = g.submap({2, 1}, 5, 20);  // clipped at the top
  EXPECT_EQ(s.width(), 5);
  EXPECT_EQ(s.height(), 7);
  EXPECT_EQ(s.raw({2, 2}), 255);
  EXPECT_NEAR((s.cell_center({2, 2}) - g.cell_center({4, 3})).norm(), 0.0, 1e-12);
  EXPECT_THROW(g.submap({20, 20}, 3, 3), std::invalid_argument);
}

}  // namespace
}  // namespace nlocsm
