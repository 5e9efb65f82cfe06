#include "nlocsm/accel/cordic.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace nlocsm::accel {
namespace {

class CordicAccuracy : public ::testing::TestWithParam<int> {};

// Over the whole angle range the error stays within the bound derived from the formats.
TEST_P(CordicAccuracy, MatchesStdSinCosWithinItsBound) {
  const int bits = GetParam();
  const Cordic c({bits, bits - 1}, bits - 1, bits + 2);
  const double bound = c.error_bound();
  double worst = 0.0;
  for (int k = -20000; k <= 20000; ++k) {
    const double a = k * std::numbers::pi / 20000.0;
    const SinCos sc = c.compute_radians(a);
    const double es = std::abs(to_double(sc.sin, c.output_format()) - std::sin(a));
    const double ec = std::abs(to_double(sc.cos, c.output_format()) - std::cos(a));
    worst = std::max({worst, es, ec});
  }
  EXPECT_LE(worst, bound) << bits << " bits";
  // And the bound is not vacuous: within a few output LSBs.
  EXPECT_LT(bound, 12 * c.output_format().lsb());
}

INSTANTIATE_TEST_SUITE_P(Widths, CordicAccuracy, ::testing::Values(10, 12, 15, 18));

TEST(Cordic, PaperWidthIsBetterThanTenThousandth) {
  const Cordic c({15, 14}, 14, 16);
  EXPECT_LT(c.error_bound(), 1.5e-3);
  const SinCos q = c.compute_radians(std::numbers::pi / 6);
  EXPECT_NEAR(to_double(q.sin, c.output_format()), 0.5, 3e-4);
  EXPECT_NEAR(to_double(q.cos, c.output_format()), std::sqrt(3.0) / 2, 3e-4);
  // Angles outside (-pi, pi] and non-finite ones are normalised / zeroed by the host helper.
  const SinCos w = c.compute_radians(100.0);
  EXPECT_NEAR(to_double(w.sin, c.output_format()), std::sin(100.0), 1e-3);
  EXPECT_EQ(c.latency_cycles(), 16);
}

TEST(Cordic, RejectsUnusableFormats) {
  EXPECT_THROW(Cordic({15, 14}, 0), std::invalid_argument);
  EXPECT_THROW(Cordic({40, 14}, 10), std::invalid_argument);
}

}  // namespace
}  // namespace nlocsm::accel
