#include "nlocsm/bilinear_interpolator.hpp"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

namespace nlocsm {
namespace {

ProbabilityGrid random_grid(unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<std::uint8_t> cells(30 * 20);
  for (auto& c : cells) c = static_cast<std::uint8_t>(rng() % 256);
  return ProbabilityGrid(0.05, {0.3, -0.2}, 30, 20, std::move(cells));
}

TEST(BilinearInterpolator, EqualsTheCellAtItsCentre) {
  const ProbabilityGrid g = random_grid(3);
  const GridLevel level(g, 1);
  for (int j = 0; j < 20; j += 3) {
    for (int i = 0; i < 30; i += 4) {
      const Eigen::Vector2d c = g.cell_center({i, j});
      float u = 0, v = 0;
      world_to_continuous(level, c.x(), c.y(), u, v);
      EXPECT_NEAR(sample_bilinear(level, u, v).value, g.probability({i, j}), 1e-5);
    }
  }
}

TEST(BilinearInterpolator, ValueIsEquationThreeByHand) {
  // Cells: P00 = 0.2 (i0, j0), P10 = 0.6, P01 = 1.0, P11 = 0.0; point at (ax, ay) = (0.25, 0.5).
  ProbabilityGrid g(1.0, {0.0, 0.0}, 2, 2);
  g.set_probability({0, 0}, 51.0 / 255);
  g.set_probability({1, 0}, 153.0 / 255);
  g.set_probability({0, 1}, 1.0);
  g.set_probability({1, 1}, 0.0);
  const GridLevel level(g, 1);
  const BilinearSample s = sample_bilinear(level, 0.25f, 0.5f);
  const double expected = 0.5 * (0.25 * 0.0 + 0.75 * 1.0) + 0.5 * (0.25 * 0.6 + 0.75 * 0.2);
  EXPECT_NEAR(s.value, expected, 1e-6);
  // dM/dx = ay (P11 - P01) + (1 - ay)(P10 - P00); dM/dy = ax (P11 - P10) + (1 - ax)(P01 - P00).
  EXPECT_NEAR(s.dx, 0.5 * (0.0 - 1.0) + 0.5 * (0.6 - 0.2), 1e-6);
  EXPECT_NEAR(s.dy, 0.25 * (0.0 - 0.6) + 0.75 * (1.0 - 0.2), 1e-6);
}

// Finite differences in world units of the interpolated map, away from cell lines where the
// bilinear surface has kinks.
TEST(BilinearInterpolator, GradientMatchesFiniteDifferencesInWorldUnits) {
  const ProbabilityGrid g = random_grid(5);
  const GridLevel level(g, 1);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> frac(0.1, 0.9);
  const double h = 1e-3;  // m, 1/50 of a cell
  for (int n = 0; n < 200; ++n) {
    const double x = 0.3 + 0.05 * (2 + static_cast<int>(rng() % 25) + 0.5 + frac(rng));
    const double y = -0.2 + 0.05 * (2 + static_cast<int>(rng() % 15) + 0.5 + frac(rng));
    auto value = [&](double px, double py) {
      float u = 0, v = 0;
      world_to_continuous(level, px, py, u, v);
      return static_cast<double>(sample_bilinear(level, u, v).value);
    };
    float u = 0, v = 0;
    world_to_continuous(level, x, y, u, v);
    const BilinearSample s = sample_bilinear(level, u, v);
    const double fdx = (value(x + h, y) - value(x - h, y)) / (2 * h);
    const double fdy = (value(x, y + h) - value(x, y - h)) / (2 * h);
    // Float rounding of the cell coordinate (~2e-6 cells) over 2h gives ~1e-3 per metre;
    // gradients are up to 20 per metre.
    EXPECT_NEAR(s.dx, fdx, 3e-3) << "at " << x << ", " << y;
    EXPECT_NEAR(s.dy, fdy, 3e-3) << "at " << x << ", " << y;
  }
}

// The paper's eq. (4) printed with "±" read as "+" and without 1/resolution: wrong in sign and
// scale, which is why the project uses the corrected form.
TEST(BilinearInterpolator, LiteralEquationFourDisagreesWithFiniteDifferences) {
  ProbabilityGrid g(0.05, {0.0, 0.0}, 4, 4);
  g.set_probability({1, 1}, 0.1);
  g.set_probability({2, 1}, 0.9);
  g.set_probability({1, 2}, 0.1);
  g.set_probability({2, 2}, 0.9);
  const GridLevel level(g, 1);
  const BilinearSample good = sample_bilinear(level, 1.3f, 1.4f, GradientFormula::kCorrected);
  const BilinearSample lit = sample_bilinear(level, 1.3f, 1.4f, GradientFormula::kPaperLiteral);
  // The map varies only along x: dM/dy is 0, dM/dx is 0.8 per cell = 16 per metre.
  EXPECT_NEAR(good.dy, 0.0, 1e-4);
  EXPECT_NEAR(good.dx, 0.8 / 0.05, 1e-3);
  EXPECT_GT(std::abs(lit.dy), 0.5);  // "+" adds the two cells
  EXPECT_NEAR(lit.dx, 0.8, 1e-5);    // per cell, 20x too small in metres
  EXPECT_NEAR(good.value, lit.value, 1e-7);
}

TEST(BilinearInterpolator, OutsideAndNonFiniteReadZero) {
  const ProbabilityGrid g(0.05, {0.0, 0.0}, 4, 4, 1.0);
  const GridLevel level(g, 1);
  for (float u : {-1e9f, 1e9f, std::numeric_limits<float>::quiet_NaN(),
                  std::numeric_limits<float>::infinity()}) {
    const BilinearSample s = sample_bilinear(level, u, 1.0f);
    EXPECT_EQ(s.value, 0.0f);
    EXPECT_EQ(s.dx, 0.0f);
    EXPECT_EQ(s.dy, 0.0f);
  }
  // Half a cell outside the map: interpolates towards the zero border.
  EXPECT_NEAR(sample_bilinear(level, -0.5f, 1.0f).value, 0.5f, 1e-6);
}

}  // namespace
}  // namespace nlocsm
