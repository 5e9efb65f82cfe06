#pragma once
// The paper's accelerator experiments, reproduced on the model: NRMSE of H and K against the
// float engine (eqs. 11-12, Figure 13), the corner match of Figure 14 on both engines, a sweep of
// fractional and CORDIC bits, and the frame timing behind the 8.98 ms at 100 MHz.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "nlocsm/accel/accelerator_config.hpp"
#include "nlocsm/accel/fixed_point_engine.hpp"
#include "nlocsm/pose2d.hpp"
#include "nlocsm/sim/scenes.hpp"

namespace nlocsm::accel {

/// Eqs. (11)/(12): ||A_float - A_fixed||_F / (max(A_float) - min(A_fixed)).
double nrmse(const Eigen::MatrixXd& reference, const Eigen::MatrixXd& fixed);

struct NrmseRun {
  std::vector<double> h;  ///< per pose
  std::vector<double> k;
  double h_max = 0, h_mean = 0, k_max = 0, k_mean = 0;
};

/// H and K of both engines (in cells and radians, the accelerator's units) at `poses` poses drawn
/// around `truth` (+-0.1 m, +-0.035 rad), for one simulated scan with 0.5 mm noise, on the full
/// grid with f = 1 - M.
NrmseRun run_nrmse(const sim::Scene& scene, const Pose2D& truth, int poses, unsigned seed,
                   const AcceleratorConfig& config);

struct EngineMatch {
  std::string engine;
  std::string profile;
  Pose2D pose;
  std::string status;
  int iterations = 0;
  CycleLedger ledger;  ///< fixed engine only
};

struct CornerRun {
  Pose2D truth;
  Pose2D initial;
  std::vector<EngineMatch> matches;  ///< float/fixed x default/paper
};

/// Figure 14: the corner match from (7.90 m, 14.10 m, 0.5 deg) on both engines and profiles.
CornerRun run_corner(const AcceleratorConfig& config, unsigned seed = 1);

struct SweepPoint {
  int frac_bits = 8;
  int sincos_bits = 15;
  double h_mean = 0, h_max = 0, k_mean = 0, k_max = 0;
  double pose_error_m = 0;  ///< fixed vs float corner match (default profile)
  double pose_error_rad = 0;
  double truth_error_m = 0;  ///< fixed vs truth
};

std::vector<SweepPoint> run_sweep(const std::vector<int>& frac_bits,
                                  const std::vector<int>& sincos_bits, int poses);

struct FrameTiming {
  std::string name;
  double linear_window_m = 0;
  double angular_window_rad = 0;
  int coarse_poses = 0;
  int iterations = 0;
  CycleLedger ledger;
  double clock_hz = 0;
  double frame_ms = 0;
  double energy_mj = 0;  ///< from the paper's power figure
  double fps = 0;
};

/// One frame of the paper's configuration (n = 90, SR = 4, lambda = 50, paper profile) on the
/// corner scene with the given window, on the model with `config`.
FrameTiming time_frame(const std::string& name, const AcceleratorConfig& config,
                       double linear_window_m, double angular_window_rad,
                       double angular_step_rad = 0.0175);

}  // namespace nlocsm::accel
