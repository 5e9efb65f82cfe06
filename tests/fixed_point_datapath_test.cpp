// Each unit of Figure 12 against an example computed by hand (8 fractional bits, Q0.8 cells).

#include "nlocsm/accel/fixed_point_datapath.hpp"

#include <numbers>

#include <gtest/gtest.h>

namespace nlocsm::accel {
namespace {

class Datapath : public ::testing::Test {
 protected:
  FixedPointDatapath dp{DatapathConfig{}};
  PoseRegisters pose_at(double theta) {
    return {25600, 12800, dp.cordic().compute_radians(theta)};  // (100, 50) cells
  }
};

TEST_F(Datapath, CoordinateUnitAtZeroAndNinetyDegrees) {
  const PointRegister p{2560, 640};  // (10, 2.5) cells
  const CoordinateOutput a = dp.coordinate_unit(p, pose_at(0.0));
  EXPECT_EQ(a.sx, 25600 + 2560);  // cos saturates at 1 - 2^-14: still rounds to 2560
  EXPECT_EQ(a.sy, 12800 + 640);
  EXPECT_EQ(a.dsx, -640);  // -sin*sx - cos*sy
  EXPECT_EQ(a.dsy, 2560);  // cos*sx - sin*sy
  const CoordinateOutput b = dp.coordinate_unit(p, pose_at(std::numbers::pi / 2));
  EXPECT_NEAR(static_cast<double>(b.sx), 25600 - 640, 1.0);  // (-2.5, 10) + (100, 50)
  EXPECT_NEAR(static_cast<double>(b.sy), 12800 + 2560, 1.0);
  EXPECT_NEAR(static_cast<double>(b.dsx), -2560, 1.0);
  EXPECT_NEAR(static_cast<double>(b.dsy), -640, 1.0);
}

TEST_F(Datapath, MapReadControllerAddressesAndOutOfMapRule) {
  MapMemory map{200, 100, std::vector<std::uint8_t>(200 * 100, 7)};
  CoordinateOutput c;
  c.sx = 28224;  // 110.25 cells
  c.sy = 13504;  // 52.75
  const MapReadOutput m = dp.map_read_controller(c, map);
  EXPECT_EQ(m.x0, 110);
  EXPECT_EQ(m.y0, 52);
  EXPECT_EQ(m.address, (std::array<std::int64_t, 4>{10510, 10511, 10710, 10711}));  // eqs. 5-8
  EXPECT_EQ(m.cells, (std::array<std::uint8_t, 4>{7, 7, 7, 7}));
  c.sx = 199 * 256 + 10;  // x0 + 1 = 200 is off the map
  c.sy = -1;              // y0 = -1: below the map
  const MapReadOutput e = dp.map_read_controller(c, map);
  EXPECT_EQ(e.y0, -1);
  EXPECT_EQ(e.cells, (std::array<std::uint8_t, 4>{0, 0, 7, 0}));
}

TEST_F(Datapath, GradientUnitEquationsThreeAndFour) {
  CoordinateOutput c;
  c.sx = 28224;  // ax = 0.25
  c.sy = 13440;  // ay = 0.5
  MapReadOutput m;
  m.x0 = 110;
  m.y0 = 52;
  m.cells = {51, 153, 255, 0};  // P00, P10, P01, P11
  const GradientOutput g = dp.gradient_unit(c, m, 256);
  // top = 0.25*0 + 0.75*255 -> 191; bottom = 38 + 38 = 76; M = 96 + 38 = 134 (exact 133.9)
  EXPECT_EQ(g.value, 134);
  EXPECT_EQ(g.gx, -127 + 51);  // 0.5*(0 - 255) + 0.5*(153 - 51), each rounded half up
  EXPECT_EQ(g.gy, -38 + 153);  // 0.25*(0 - 153) + 0.75*(255 - 51)
  EXPECT_EQ(g.f, 256 - 134);
}

TEST_F(Datapath, MatrixMultiplierAndMac) {
  GradientOutput g;
  g.gx = -76;
  g.gy = 115;
  g.f = 122;
  CoordinateOutput c;
  c.dsx = -640;
  c.dsy = 2560;
  const Jacobian j = dp.matrix_multiplier(g, c);
  EXPECT_EQ(j.j[0], -76);
  EXPECT_EQ(j.j[1], 115);
  EXPECT_EQ(j.j[2], 190 + 1150);  // -76 * -2.5 + 115 * 10 (in 1/256)
  Accumulators acc;
  dp.matrix_mac(j, g.f, acc);
  EXPECT_EQ(acc.h_diag, (std::array<std::int64_t, 3>{23, 52, 7014}));
  EXPECT_EQ(acc.h_off, (std::array<std::int64_t, 3>{-34, -398, 602}));
  EXPECT_EQ(acc.k, (std::array<std::int64_t, 3>{-36, 55, 639}));
  EXPECT_EQ(acc.e, 58);
  dp.matrix_mac(j, g.f, acc);  // serial accumulation
  EXPECT_EQ(acc.h_diag[2], 2 * 7014);
}

TEST_F(Datapath, ScoreSumsTheCellsContainingThePoints) {
  MapMemory map{4, 4, std::vector<std::uint8_t>(16, 0)};
  map.cells[1 * 4 + 2] = 200;  // cell (2, 1)
  const PoseRegisters pose{0, 0, dp.cordic().compute_radians(0.0)};
  const std::vector<PointRegister> pts = {{2 * 256 + 100, 1 * 256 + 5}, {9999, 0}, {-5, 0}};
  EXPECT_EQ(dp.score(pts, pose, map), 200u);
}

}  // namespace
}  // namespace nlocsm::accel
