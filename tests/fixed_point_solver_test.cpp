// The match unit's fixed-point 3x3 solve against Eigen's double solve of the same H and K.

#include "nlocsm/accel/fixed_point_solver.hpp"

#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "test_support.hpp"

namespace nlocsm::accel {
namespace {

// H and K as the MAC sums them (accumulator format, 8 fractional bits) from random rows of J
// with the scales of a scan: x and y per cell, theta per radian (times the point's distance in
// cells), and residuals f in [-1, 1].
struct System {
  Accumulators acc;
  Eigen::Matrix3d h;
  Eigen::Vector3d k;
};

System random_system(std::mt19937_64& rng, int points, double radius) {
  std::uniform_real_distribution<double> g(-1.0, 1.0), r(0.1, 1.0);
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  Eigen::Vector3d k = Eigen::Vector3d::Zero();
  for (int i = 0; i < points; ++i) {
    const double gx = g(rng), gy = g(rng), d = radius * r(rng);
    const Eigen::Vector3d j(gx, gy, d * (gx * g(rng) + gy * g(rng)));
    h += j * j.transpose();
    k += j * (0.3 * g(rng));
  }
  System s;
  auto raw = [](double v) { return static_cast<std::int64_t>(std::llround(v * 256.0)); };
  s.acc.h_diag = {raw(h(0, 0)), raw(h(1, 1)), raw(h(2, 2))};
  s.acc.h_off = {raw(h(0, 1)), raw(h(0, 2)), raw(h(1, 2))};
  s.acc.k = {raw(k(0)), raw(k(1)), raw(k(2))};
  // The double reference solves what the registers hold.
  auto v = [](std::int64_t q) { return static_cast<double>(q) / 256.0; };
  const auto& hd = s.acc.h_diag;
  const auto& ho = s.acc.h_off;
  s.h << v(hd[0]), v(ho[0]), v(ho[1]), v(ho[0]), v(hd[1]), v(ho[2]), v(ho[1]), v(ho[2]), v(hd[2]);
  s.k << v(s.acc.k[0]), v(s.acc.k[1]), v(s.acc.k[2]);
  return s;
}

TEST(FixedPointSolver, NormalisedEntriesFitTheirBits) {
  const std::uint64_t seed = testing::test_seed(31);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  MatchUnitConfig m;
  for (int t = 0; t < 2000; ++t) {
    const System s = random_system(rng, 1 + t % 200, 1.0 + t % 400);
    const NormalisedSystem n = normalise_system(s.acc, m);
    const std::int64_t top = (std::int64_t{1} << (m.solve_entry_bits - 1)) - 1;
    for (int i = 0; i < 3; ++i) {
      EXPECT_LE(n.h[i], top);
      // A diagonal that needed a shift keeps at least solve_entry_bits - 3 bits.
      if (n.exponent[i] > 0) {
        EXPECT_GE(n.h[i], std::int64_t{1} << (m.solve_entry_bits - 3));
      }
    }
    for (int i = 3; i < 6; ++i) EXPECT_LE(std::abs(n.h[i]), top);
  }
}

// The step's error comes from rounding Hn and Kn to integers (half an LSB per entry: |dHn| <= 1.5,
// |dKn| <= 0.87), amplified by the normalised system (perturbation bound: cond |dHn| / |Hn|
// |delta_n| + |dKn| / lambda_min), scaled back by 2^-e_i, plus the quotient's rounding (an LSB of
// the pose registers); twice that is the tolerance.
TEST(FixedPointSolver, StepMatchesTheDoubleSolveWithinTheWidths) {
  const std::uint64_t seed = testing::test_seed(32);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  const DatapathConfig d;
  for (const int bits : {14, 18, 21}) {
    MatchUnitConfig m;
    m.solve_entry_bits = bits;
    m.solve_rhs_bits = 63 - 2 * bits < 25 ? 63 - 2 * bits : 25;
    int checked = 0;
    for (int t = 0; t < 3000; ++t) {
      const System s = random_system(rng, 3 + t % 150, 2.0 + t % 300);
      const FixedStep st = solve_fixed_point(s.acc, d, m);
      const Eigen::Vector3d ref = s.h.ldlt().solve(s.k);
      const NormalisedSystem n = normalise_system(s.acc, m);
      Eigen::Matrix3d hn;
      hn << double(n.h[0]), double(n.h[3]), double(n.h[4]), double(n.h[3]), double(n.h[1]),
          double(n.h[5]), double(n.h[4]), double(n.h[5]), double(n.h[2]);
      const Eigen::Vector3d lambda = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(hn).eigenvalues();
      if (!(lambda(0) > 0.0) || st.saturated) continue;
      ASSERT_TRUE(st.solved) << "bits " << bits << " trial " << t;
      ++checked;
      const double cond = lambda(2) / lambda(0);
      Eigen::Vector3d ref_n;  // delta_n = D^-1 delta
      for (int i = 0; i < 3; ++i) ref_n(i) = std::ldexp(ref(i), n.exponent[i]);
      const double err_n = cond * 1.5 / lambda(2) * ref_n.norm() + 0.87 / lambda(0);
      const int frac[3] = {d.coordinate_frac, d.coordinate_frac, d.angle_bits()};
      const std::int64_t raw[3] = {st.dx, st.dy, st.dtheta};
      for (int i = 0; i < 3; ++i) {
        const double lsb = std::ldexp(1.0, -frac[i]);
        const double tol = 2.0 * (std::ldexp(err_n, -n.exponent[i]) + lsb);
        EXPECT_NEAR(std::ldexp(double(raw[i]), -frac[i]), ref(i), tol)
            << "bits " << bits << " trial " << t << " axis " << i << " cond " << cond;
      }
    }
    EXPECT_GT(checked, 2500) << "bits " << bits;
  }
}

TEST(FixedPointSolver, DiagonalSystemsAreExactQuotients) {
  // H = diag(4, 16, 64) (raw x 256), K = (1, -2, 3): delta = (0.25, -0.125, 0.046875).
  Accumulators a;
  a.h_diag = {4 * 256, 16 * 256, 64 * 256};
  a.k = {256, -2 * 256, 3 * 256};
  const DatapathConfig d;
  const FixedStep s = solve_fixed_point(a, d, MatchUnitConfig{});
  ASSERT_TRUE(s.solved);
  EXPECT_EQ(s.dx, 64);    // 0.25 x 2^8
  EXPECT_EQ(s.dy, -32);   // -0.125 x 2^8
  EXPECT_EQ(s.dtheta, 6144);  // 0.046875 x 2^17
  EXPECT_FALSE(s.saturated);
}

TEST(FixedPointSolver, SingularAndSaturatingSystems) {
  const DatapathConfig d;
  const MatchUnitConfig m;
  Accumulators zero;
  EXPECT_FALSE(solve_fixed_point(zero, d, m).solved);
  // Rank 2 (the third axis equals the first): each axis alone, K_i / H_ii.
  Accumulators rank2;
  rank2.h_diag = {1000, 500, 1000};
  rank2.h_off = {0, 1000, 0};
  rank2.k = {10, 10, 10};
  const FixedStep r2 = solve_fixed_point(rank2, d, m);
  ASSERT_TRUE(r2.solved);
  EXPECT_TRUE(r2.diagonal);
  EXPECT_EQ(r2.dx, 3);        // 10 / 1000 cells = 2.56 LSB -> 3
  EXPECT_EQ(r2.dy, 5);        // 10 / 500 = 5.12 LSB -> 5
  EXPECT_EQ(r2.dtheta, 1311);  // 10 / 1000 rad = 1310.72 LSB -> 1311
  // Rounding made H indefinite: H_yy = 0 beside a nonzero H_xy (a case seen on synth-indoor).
  // y has no curvature and stays; x and theta step alone.
  Accumulators indefinite;
  indefinite.h_diag = {146, 0, 92575};
  indefinite.h_off = {-2, -3415, 24};
  indefinite.k = {-292, -7, 4492};
  const FixedStep in = solve_fixed_point(indefinite, d, m);
  ASSERT_TRUE(in.solved);
  EXPECT_TRUE(in.diagonal);
  EXPECT_EQ(in.dx, -512);  // -292 / 146 = -2 cells
  EXPECT_EQ(in.dy, 0);
  EXPECT_EQ(in.dtheta, 6360);  // 4492 / 92575 rad = 6359.9 LSB
  // A tiny H and a large K: a step beyond the registers saturates, keeping its sign.
  Accumulators big;
  big.h_diag = {1, 1, 1};
  big.k = {std::int64_t{1} << 40, -(std::int64_t{1} << 40), std::int64_t{1} << 40};
  const FixedStep s = solve_fixed_point(big, d, m);
  ASSERT_TRUE(s.solved);
  EXPECT_TRUE(s.saturated);
  EXPECT_EQ(s.dx, d.coordinate().max_raw());
  EXPECT_EQ(s.dy, -d.coordinate().max_raw());
  EXPECT_EQ(s.dtheta, d.angle().max_raw());
  // The accumulators' extremes do not overflow the 63-bit intermediate products.
  Accumulators top;
  const std::int64_t hi = d.accumulator().max_raw();
  top.h_diag = {hi, hi, hi};
  top.h_off = {hi, -hi, hi};
  top.k = {hi, d.accumulator().min_raw(), hi};
  const FixedStep t = solve_fixed_point(top, d, m);
  EXPECT_FALSE(t.solved && (t.dx == 0 && t.dy == 0 && t.dtheta == 0 && !t.saturated));
}

TEST(FixedPointSolver, QuotientRoundsHalfAwayFromZero) {
  const FixedFormat f{24, 8};
  bool sat = false;
  EXPECT_EQ(scaled_quotient(3, 2, 0, 0, f, &sat), 2);    // 1.5 -> 2
  EXPECT_EQ(scaled_quotient(-3, 2, 0, 0, f, &sat), -2);  // -1.5 -> -2
  EXPECT_EQ(scaled_quotient(5, 4, 0, 0, f, &sat), 1);    // 1.25 -> 1
  EXPECT_EQ(scaled_quotient(5, 4, 2, 0, f, &sat), 5);    // 1.25 x 4
  EXPECT_EQ(scaled_quotient(5, 4, 2, 3, f, &sat), 1);    // 1.25 x 4 / 8 = 0.625 -> 1
  EXPECT_EQ(scaled_quotient(5, 4, 0, 3, f, &sat), 0);    // 0.15625 -> 0
  EXPECT_FALSE(sat);
}

}  // namespace
}  // namespace nlocsm::accel
