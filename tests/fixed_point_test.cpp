#include "nlocsm/accel/fixed_point.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace nlocsm::accel {
namespace {

TEST(FixedPoint, QuantizeRoundsHalfUpAndSaturates) {
  const FixedFormat f{10, 8};  // s1.8: [-2, 2 - 1/256]
  EXPECT_EQ(quantize(0.5, f), 128);
  EXPECT_EQ(quantize(1.0 / 512, f), 1);   // half an LSB rounds up
  EXPECT_EQ(quantize(-1.0 / 512, f), 0);  // half up: -0.5 LSB -> 0
  EXPECT_EQ(quantize(-3.0 / 512, f), -1);
  SaturationCount sat;
  EXPECT_EQ(quantize(5.0, f, &sat), 511);
  EXPECT_EQ(quantize(-5.0, f, &sat), -512);
  EXPECT_EQ(sat.events, 2u);
  EXPECT_EQ(quantize(std::numeric_limits<double>::quiet_NaN(), f), 0);
  EXPECT_DOUBLE_EQ(to_double(-384, f), -1.5);
  EXPECT_EQ(f.name(), "s1.8");
}

TEST(FixedPoint, RescaleAndMultiply) {
  EXPECT_EQ(rescale(3, 8, 10), 12);
  EXPECT_EQ(rescale(0x180, 8, 0), 2);    // 1.5 -> 2 (half up)
  EXPECT_EQ(rescale(-0x180, 8, 0), -1);  // -1.5 -> -1 (half up)
  const FixedFormat out{16, 8};
  // 0.75 (Q.8) * 2.5 (Q.13) = 1.875
  EXPECT_EQ(multiply(192, 8, 20480, 13, out), 480);
  SaturationCount sat;
  EXPECT_EQ(multiply(30000, 8, 30000, 8, out, &sat), out.max_raw());
  EXPECT_EQ(sat.events, 1u);
}

}  // namespace
}  // namespace nlocsm::accel
