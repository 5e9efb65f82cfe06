#pragma once
// Gauss-Newton fine matching on a grid level (the fine step of the paper's Algorithm 2).
//
// Per point i at pose L: S_i = R(theta) s_i + t (eq. 1); M, grad M by bilinear interpolation
// (eqs. 3-4); residual f_i = 1 - M(S_i) (or target - M); J_i = grad M * dS_i/dL (line 26, eq. 9);
// H = sum J_i^T J_i, K = sum J_i^T f_i (eq. 10); step dL = H^-1 K.

#include <Eigen/Core>

#include "nlocsm/grid_pyramid.hpp"
#include "nlocsm/match_config.hpp"
#include "nlocsm/point_buffer.hpp"
#include "nlocsm/pose2d.hpp"

namespace nlocsm {

struct HessianDerivs {
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();  ///< sum J^T J, in (m, m, rad)
  Eigen::Vector3d K = Eigen::Vector3d::Zero();  ///< sum J^T f
  double cost = 0.0;                            ///< sum f^2
  double value_sum = 0.0;                       ///< sum M(S_i)
  /// Rounding noise of the entries of H (0 for float): an eigenvalue below it observes nothing.
  double h_noise = 0.0;
};

/// get_HessianDerivs of Algorithm 2 for one pose, over all points, with f_i = target - M(S_i)
/// (the paper's target is 1).
HessianDerivs compute_hessian_derivs(const GridLevel& level, const PointBuffer& points,
                                     const Pose2D& pose,
                                     GradientFormula formula = GradientFormula::kCorrected,
                                     float target = 1.0f);

struct StepSolution {
  Eigen::Vector3d delta = Eigen::Vector3d::Zero();
  int rank = 0;         ///< directions stepped in (3 when H is well conditioned)
  bool solved = false;  ///< false: H singular (plain inverse) or zero
};

/// Solves H dL = K. `length_scale` (m) makes theta comparable with x, y when judging how well a
/// direction is observed. With `pseudo_inverse`, directions whose normalised eigenvalue is below
/// degeneracy_ratio * largest, or below the arithmetic's `noise_floor`, get no step; without it
/// a singular H gives solved = false.
StepSolution solve_step(const Eigen::Matrix3d& H, const Eigen::Vector3d& K, double length_scale,
                        bool pseudo_inverse, double degeneracy_ratio, double noise_floor = 0.0);

struct RefinementResult {
  Pose2D pose;
  HessianDerivs at_pose;  ///< H, K, cost at `pose`
  int iterations = 0;     ///< steps taken
  int evaluations = 0;    ///< get_HessianDerivs calls, rejected trial steps included
  bool converged = false;
};

class MatchingEngine;

/// A quadratic pull towards `pose`: cost += w_t |t - t_p|^2 + w_r (theta - theta_p)^2.
struct PosePrior {
  Pose2D pose;
  double translation_weight = 0.0;
  double rotation_weight = 0.0;
};

class GaussNewtonRefiner {
 public:
  /// Refines on `level` through `engine` (whose scan is already set; the level becomes its map).
  /// `length_scale`: RMS distance of the points from the sensor (m). With `prior`, steps
  /// minimise the map's cost plus the prior's; `at_pose` stays the map's alone.
  RefinementResult refine(MatchingEngine& engine, const GridLevel& level, const Pose2D& start,
                          const RefinerConfig& config, double length_scale,
                          const PosePrior* prior = nullptr) const;
  /// The same with the float reference engine.
  RefinementResult refine(const GridLevel& level, const PointBuffer& points, const Pose2D& start,
                          const RefinerConfig& config, double length_scale) const;
};

}  // namespace nlocsm
