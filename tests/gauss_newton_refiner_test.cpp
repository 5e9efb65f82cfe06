#include "nlocsm/gauss_newton_refiner.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "nlocsm/bilinear_interpolator.hpp"
#include "nlocsm/sim/scenes.hpp"
#include "test_support.hpp"

namespace nlocsm {
namespace {

// Residuals f_i = 1 - M(S_i(L)) evaluated independently of the kernel (double pose maths).
std::vector<double> residuals(const GridLevel& level, const PointScan& pts, const Pose2D& pose) {
  std::vector<double> f;
  for (const auto& p : pts) {
    const Eigen::Vector2d s = pose.transform(p);
    float u = 0, v = 0;
    world_to_continuous(level, s.x(), s.y(), u, v);
    f.push_back(1.0 - sample_bilinear(level, u, v).value);
  }
  return f;
}

TEST(HessianDerivs, MatchNumericallyDifferentiatedJacobian) {
  const sim::Scene scene = sim::indoor_scene();
  const GridLevel level(scene.grid, 1);
  std::mt19937_64 rng(21);
  int compared = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const Pose2D truth = testing::random_free_pose(scene.grid, 0.3, rng);
    const PointScan all = scene.world.simulate_scan(truth, sim::LaserModel{}, &rng);
    std::uniform_real_distribution<double> d(-0.02, 0.02);
    const Pose2D pose{truth.x + d(rng), truth.y + d(rng), truth.theta + d(rng)};
    // J_i = -df_i/dL by central differences (f decreases along J). Steps large enough that float
    // rounding of the cell coordinates (~1e-6 cells) stays far below them.
    const double h_xy = 1e-3, h_theta = 1e-4;
    // Keep points whose differences do not cross a cell line, where the bilinear surface has a
    // kink and finite differences mean nothing.
    PointScan pts;
    for (const auto& p : all) {
      const Eigen::Vector2d s = pose.transform(p);
      const double u = (s.x() - level.origin().x()) / level.cell_size() - 0.5;
      const double v = (s.y() - level.origin().y()) / level.cell_size() - 0.5;
      const double r = (h_xy + p.norm() * h_theta) / level.cell_size() + 1e-3;
      if (std::abs(u - std::round(u)) > r && std::abs(v - std::round(v)) > r) pts.push_back(p);
    }
    PointBuffer buf;
    buf.assign(pts);
    const HessianDerivs hd = compute_hessian_derivs(level, buf, pose);

    const std::vector<double> f0 = residuals(level, pts, pose);
    Eigen::MatrixXd J(pts.size(), 3);
    for (int a = 0; a < 3; ++a) {
      Pose2D plus = pose, minus = pose;
      const double h = a < 2 ? h_xy : h_theta;
      (a == 0 ? plus.x : a == 1 ? plus.y : plus.theta) += h;
      (a == 0 ? minus.x : a == 1 ? minus.y : minus.theta) -= h;
      const auto fp = residuals(level, pts, plus), fm = residuals(level, pts, minus);
      for (std::size_t k = 0; k < pts.size(); ++k) J(k, a) = -(fp[k] - fm[k]) / (2 * h);
    }
    const Eigen::Matrix3d H = J.transpose() * J;
    const Eigen::Vector3d K =
        J.transpose() * Eigen::Map<const Eigen::VectorXd>(f0.data(), f0.size());
    if (H.norm() < 1.0) continue;  // no point on a wall
    ++compared;
    EXPECT_LT((hd.H - H).norm(), 1e-3 * H.norm()) << "H\n" << hd.H << "\nnumeric\n" << H;
    EXPECT_LT((hd.K - K).norm(), 1e-3 * K.norm() + 1e-6);
    double cost = 0;
    for (double f : f0) cost += f * f;
    // The kernel rotates in float: ~1e-5 cells of coordinate error, ~1e-5 in M per point.
    EXPECT_NEAR(hd.cost, cost, 2e-5 * static_cast<double>(pts.size()));
  }
  EXPECT_GE(compared, 15);
}

TEST(SolveStep, FullRankSolvesTheNormalEquations) {
  Eigen::Matrix3d H;
  H << 4, 1, 0.5, 1, 3, 0.2, 0.5, 0.2, 2;
  const Eigen::Vector3d K(1, -2, 0.5);
  for (bool pinv : {true, false}) {
    const StepSolution s = solve_step(H, K, 1.0, pinv, 1e-3);
    ASSERT_TRUE(s.solved);
    EXPECT_EQ(s.rank, 3);
    EXPECT_LT((H * s.delta - K).norm(), 1e-9);
  }
}

TEST(SolveStep, SingularHStepsOnlyInObservedDirections) {
  // A corridor along x: nothing observes x.
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  H(1, 1) = 50.0;
  H(2, 2) = 30.0;
  H(1, 2) = H(2, 1) = 5.0;
  const Eigen::Vector3d K(3.0, 1.0, 0.5);
  const StepSolution pinv = solve_step(H, K, 2.0, true, 1e-3);
  ASSERT_TRUE(pinv.solved);
  EXPECT_EQ(pinv.rank, 2);
  EXPECT_EQ(pinv.delta(0), 0.0);
  EXPECT_TRUE(pinv.delta.allFinite());
  EXPECT_LT((H.bottomRightCorner<2, 2>() * pinv.delta.tail<2>() - K.tail<2>()).norm(), 1e-9);
  const StepSolution plain = solve_step(H, K, 2.0, false, 1e-3);
  EXPECT_FALSE(plain.solved);
  EXPECT_EQ(plain.delta.norm(), 0.0);
}

TEST(SolveStep, ZeroOrNonFiniteHGivesNoStep) {
  const StepSolution zero =
      solve_step(Eigen::Matrix3d::Zero(), Eigen::Vector3d::Ones(), 1, true, 1e-3);
  EXPECT_FALSE(zero.solved);
  Eigen::Matrix3d bad = Eigen::Matrix3d::Identity();
  bad(0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(solve_step(bad, Eigen::Vector3d::Ones(), 1, true, 1e-3).solved);
}

// Algorithm 2 as written takes every step: at a wall peak below 1 the step overshoots and the
// pose ends in a two-step oscillation. Step control converges to the peak.
TEST(GaussNewtonRefiner, StepControlEndsTheOscillationAtAWallPeak) {
  const sim::Scene scene = sim::corner_room();
  const Pose2D truth = sim::corner_truth();
  const PointScan pts = scene.world.simulate_scan(truth, sim::LaserModel{}, nullptr);
  PointBuffer buf;
  buf.assign(pts);
  const GridLevel level(scene.grid, 1);
  const Pose2D start{truth.x + 0.02, truth.y - 0.015, truth.theta + 0.004};
  const double radius = 6.0;

  const RefinerConfig paper = paper_profile().refiner;
  const RefinementResult a = GaussNewtonRefiner().refine(level, buf, start, paper, radius);
  RefinerConfig one_more = paper;
  one_more.max_iterations = paper.max_iterations + 1;
  const RefinementResult b = GaussNewtonRefiner().refine(level, buf, start, one_more, radius);
  EXPECT_EQ(a.iterations, 50);
  // The paper's loop neither converges nor gets close: it jumps between two poses several
  // millimetres apart, both biased by millimetres to a centimetre.
  EXPECT_GT(testing::translation_error(a.pose, b.pose), 1e-3);
  EXPECT_GT(std::max(testing::translation_error(a.pose, truth),
                     testing::translation_error(b.pose, truth)),
            2e-3);

  const RefinementResult c =
      GaussNewtonRefiner().refine(level, buf, start, RefinerConfig{}, radius);
  EXPECT_TRUE(c.converged);
  EXPECT_LT(testing::translation_error(c.pose, truth), 5e-4);
  EXPECT_LT(testing::rotation_error(c.pose, truth), 1e-4);
  EXPECT_LT(c.at_pose.cost, std::min(a.at_pose.cost, b.at_pose.cost));
}

}  // namespace
}  // namespace nlocsm
