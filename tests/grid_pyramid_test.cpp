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

// GridLevel::paste: the cells of a smaller level copied to an offset of a bigger one (a grown
// submap keeps its cells), the rest untouched, the border zero, the peak the larger of both.

// All cells of `level` as values, border included (kPad cells on every side).
std::vector<std::uint8_t> all_cells(const GridLevel& level) {
  std::vector<std::uint8_t> out;
  for (int j = -GridLevel::kPad; j < level.height() + GridLevel::kPad; ++j) {
    for (int i = -GridLevel::kPad; i < level.width() + GridLevel::kPad; ++i) {
      out.push_back(*level.cell_ptr(i, j));
    }
  }
  return out;
}

TEST(GridLevel, PasteCopiesEveryCellToTheOffset) {
  const GridLevel from(random_grid(7, 5, 3), 1);
  GridLevel to(1, 0.05, {0.0, 0.0}, 12, 9);
  to.set(0, 0, 10);   // outside the pasted block: kept
  to.set(11, 8, 20);  // outside too
  to.set(4, 3, 30);   // inside: overwritten
  const int di = 3, dj = 2;
  to.paste(from, di, dj);
  for (int j = 0; j < to.height(); ++j) {
    for (int i = 0; i < to.width(); ++i) {
      const bool inside = i >= di && j >= dj && i < di + from.width() && j < dj + from.height();
      std::uint8_t want = 0;
      if (inside) {
        want = from.at(i - di, j - dj);
      } else if (i == 0 && j == 0) {
        want = 10;
      } else if (i == 11 && j == 8) {
        want = 20;
      }
      ASSERT_EQ(to.at(i, j), want) << "cell " << i << "," << j;
    }
  }
  // The border stays zero.
  for (int j = -GridLevel::kPad; j < to.height() + GridLevel::kPad; ++j) {
    for (int i = -GridLevel::kPad; i < to.width() + GridLevel::kPad; ++i) {
      if (i >= 0 && j >= 0 && i < to.width() && j < to.height()) continue;
      ASSERT_EQ(*to.cell_ptr(i, j), 0) << "border " << i << "," << j;
    }
  }
}

TEST(GridLevel, PasteOfAPooledLevel) {
  // A factor-2 level into a factor-2 level (a growth by whole cells of that level), flush with
  // the far corner.
  const GridLevel from(random_grid(9, 6, 4), 2);  // 5 x 3 cells
  GridLevel to(2, 0.1, {-1.0, -1.0}, 8, 7);
  to.paste(from, 8 - from.width(), 7 - from.height());
  for (int j = 0; j < from.height(); ++j) {
    for (int i = 0; i < from.width(); ++i) {
      ASSERT_EQ(to.at(i + 3, j + 4), from.at(i, j)) << "cell " << i << "," << j;
    }
  }
  EXPECT_EQ(to.at(2, 4), 0);
  EXPECT_EQ(to.at(3, 3), 0);
}

TEST(GridLevel, PastePeakIsTheLargerOfBoth) {
  const ProbabilityGrid small(0.05, {0.0, 0.0}, 3, 3, 0.5);  // cells 128
  // The pasted level's peak is higher.
  GridLevel a(1, 0.05, {0.0, 0.0}, 10, 10);
  a.set(9, 9, 40);
  a.paste(GridLevel(small, 1), 0, 0);
  EXPECT_FLOAT_EQ(a.peak(), 128 / 255.0f);
  // The target's is: it stays, although the cell that held it is overwritten.
  GridLevel b(1, 0.05, {0.0, 0.0}, 10, 10);
  b.set(1, 1, 250);
  b.paste(GridLevel(small, 1), 0, 0);
  EXPECT_EQ(b.at(1, 1), 128);
  EXPECT_FLOAT_EQ(b.peak(), 250 / 255.0f);  // the largest ever set (GridLevel::peak)
}

TEST(GridLevel, PasteOutOfRangeThrows) {
  const GridLevel from(random_grid(4, 3, 5), 1);
  GridLevel to(1, 0.05, {0.0, 0.0}, 10, 8);
  to.set(2, 2, 99);
  const std::vector<std::uint8_t> cells = all_cells(to);
  EXPECT_NO_THROW(to.paste(from, 6, 5));  // flush with the far corner: fits
  GridLevel fresh(1, 0.05, {0.0, 0.0}, 10, 8);
  fresh.set(2, 2, 99);
  for (const auto& [di, dj] : std::vector<std::pair<int, int>>{
           {-1, 0}, {0, -1}, {7, 0}, {0, 6}, {7, 6}, {100, 100}, {-100, 2}}) {
    SCOPED_TRACE("offset " + std::to_string(di) + "," + std::to_string(dj));
    EXPECT_THROW(fresh.paste(from, di, dj), std::invalid_argument);
    EXPECT_EQ(all_cells(fresh), cells);  // nothing copied
  }
  // A source larger than the target fits at no offset.
  GridLevel smaller = from;
  EXPECT_THROW(smaller.paste(fresh, 0, 0), std::invalid_argument);
}

}  // namespace
}  // namespace nlocsm
