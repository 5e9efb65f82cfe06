#include "nlocsm/grid_pyramid.hpp"

#include <algorithm>
#include <random>

#include <gtest/gtest.h>

namespace nlocsm {
namespace {

ProbabilityGrid random_grid(int w, int h, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<std::uint8_t> cells(static_cast<std::size_t>(w) * h);
  for (auto& c : cells) c = static_cast<std::uint8_t>(rng() % 256);
  return ProbabilityGrid(0.05, {1.0, -2.0}, w, h, std::move(cells));
}

class MaxPooling : public ::testing::TestWithParam<int> {};

TEST_P(MaxPooling, EachCellIsTheMaxOfItsBlock) {
  const int f = GetParam();
  const ProbabilityGrid g = random_grid(37, 23, 11);  // sizes not divisible by the factor
  const GridLevel level(g, f);
  EXPECT_EQ(level.width(), (37 + f - 1) / f);
  EXPECT_EQ(level.height(), (23 + f - 1) / f);
  EXPECT_DOUBLE_EQ(level.cell_size(), 0.05 * f);
  for (int J = 0; J < level.height(); ++J) {
    for (int I = 0; I < level.width(); ++I) {
      std::uint8_t expected = 0;
      for (int j = J * f; j < std::min(23, J * f + f); ++j) {
        for (int i = I * f; i < std::min(37, I * f + f); ++i) {
          expected = std::max(expected, g.raw({i, j}));
        }
      }
      ASSERT_EQ(level.at(I, J), expected) << "cell " << I << "," << J << " factor " << f;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Factors, MaxPooling, ::testing::Values(1, 2, 3, 4, 8));

TEST(GridLevel, BorderReadsZero) {
  const ProbabilityGrid g(0.05, {0.0, 0.0}, 10, 10, 1.0);
  const GridLevel level(g, 1);
  EXPECT_EQ(level.at(-1, 0), 0);
  EXPECT_EQ(level.at(10, 0), 0);
  EXPECT_EQ(*level.cell_ptr(-GridLevel::kPad, -GridLevel::kPad), 0);
  EXPECT_EQ(*level.cell_ptr(10 + GridLevel::kPad - 1, 10 + GridLevel::kPad - 1), 0);
  EXPECT_EQ(*level.cell_ptr(9, 9), 255);
}

TEST(GridPyramid, LevelsArePowersOfTwoUpToThePoolFactor) {
  const ProbabilityGrid g(0.05, {0.0, 0.0}, 64, 64);
  const GridPyramid p4(g, 4);
  ASSERT_EQ(p4.levels().size(), 3u);
  EXPECT_EQ(p4.levels()[0].factor(), 1);
  EXPECT_EQ(p4.levels()[1].factor(), 2);
  EXPECT_EQ(p4.coarsest().factor(), 4);
  const GridPyramid p3(g, 3);
  ASSERT_EQ(p3.levels().size(), 3u);
  EXPECT_EQ(p3.coarsest().factor(), 3);
  EXPECT_EQ(GridPyramid(g, 1).levels().size(), 1u);
  EXPECT_THROW(GridPyramid(g, 0), std::invalid_argument);
}

}  // namespace
}  // namespace nlocsm
