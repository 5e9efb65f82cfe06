#pragma once
// The paper's accelerator experiments, reproduced on the model: NRMSE of H and K against the
// float engine (eqs. 11-12, Figure 13), the corner match of Figure 14 on both engines, a sweep of
// fractional and CORDIC bits, the frame timing behind the 8.98 ms at 100 MHz, and the precision
// of each signal's width against its cost (docs/precision.md).

#include <functional>
#include <memory>
#include <string>
#include <utility>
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

/// The accelerator engine a frame runs on: the C++ model by default; the command line passes one
/// that drives the RTL simulation.
using EngineFactory = std::function<std::unique_ptr<FixedPointEngine>(const AcceleratorConfig&)>;

/// One frame of the paper's configuration (n = 90, SR = 4, lambda = 50, paper profile) on the
/// corner scene with the given window, on the engine `make_engine` builds for `config`.
FrameTiming time_frame(const std::string& name, const AcceleratorConfig& config,
                       double linear_window_m, double angular_window_rad,
                       double angular_step_rad = 0.0175, const EngineFactory& make_engine = {});

/// A cost proxy of a datapath's widths. Area: sum over the model's multipliers of the product of
/// their operand widths (4 sin/cos x coordinate, 10 weight x value, 2 gradient x coordinate,
/// 6 J x J, 3 J x f, 1 f x f); registers: every named signal once (CORDIC x, y, z and the angle,
/// sin, cos, point, pose, S, dS/dtheta, weights, cells, row values, M, target, gradient, f, J,
/// ten accumulators); ROM: the CORDIC arctangent table.
struct DatapathCost {
  int multiplier_area = 0;
  int register_bits = 0;
  int rom_bits = 0;
  int cordic_latency = 0;  ///< clocks per angle (not in total)
  int total() const { return multiplier_area + register_bits + rom_bits; }
};

DatapathCost datapath_cost(const DatapathConfig& d);

/// The widest datapath the model allows: every fractional width 14, sin/cos 24 bits (the command
/// line's limit; more does not help, docs/precision.md), 23 CORDIC iterations.
DatapathConfig widest_datapath();

/// The cheapest widths found that meet the bounds on the nrmse experiment's 200 poses (seed 7)
/// alone: a greedy search from the widest datapath. Close to the paper's cost, but with no margin
/// (NRMSE(K) up to 0.038) and 2-3 % of the poses failing on other seeds (docs/precision.md).
DatapathConfig lean_datapath();

/// H and K of one pose in double precision, in cells and radians (the accelerator's units), with
/// f = 1 - M. `accelerator_cells`: read the cells as the map memory holds them (c/256, 255
/// saturating at 255/256) instead of the float engine's c/255.
HessianDerivs exact_hessian_derivs_in_cells(const GridLevel& level, const PointBuffer& points,
                                            const Pose2D& pose, bool accelerator_cells);

/// Poses of a run against the paper's bounds (H < 0.05, K < 0.04).
struct NrmseSummary {
  int poses = 0;
  int h_fail = 0, k_fail = 0;
  int fail = 0;  ///< either bound missed
  double h_max = 0, k_max = 0;
};

NrmseSummary summarize(const std::vector<double>& h, const std::vector<double>& k);

struct AttributionRow {
  std::string signal;
  int paper_width = 0, wide_width = 0;
  NrmseSummary widened;   ///< paper widths with this signal at its widest
  NrmseSummary narrowed;  ///< widest widths with this signal at the paper's
  /// CORDIC iterations of the two runs: at most the angle bits + 1, which caps them when the
  /// angle register is narrow.
  int widened_iterations = 0, narrowed_iterations = 0;
};

/// One of the worst poses of a configuration, taken apart.
struct WorstPose {
  int index = 0;
  Pose2D offset;  ///< from the truth
  double h = 0, k = 0;
  double k_range = 0;               ///< eq. 12's denominator, max(K_float) - min(K_fixed)
  double k_norm = 0;                ///< |K_float|
  double k_error = 0;               ///< |K_float - K_fixed|
  double floor_h = 0, floor_k = 0;  ///< exact arithmetic on the accelerator's cells vs float
  int jumped_points = 0;  ///< points whose fixed gradient is > 0.1 per cell off the exact one
  int top_point = 0;      ///< the point with the largest share of the K error
  double top_share = 0;   ///< |its K error| / |K_float - K_fixed|
  double top_line_distance = 0;  ///< its exact distance to the nearest cell line, cells
};

/// A configuration on other seeds (and scenes): failing poses, and how many of them fail even
/// with exact arithmetic on the accelerator's map cells (no width can fix those).
struct RobustnessCheck {
  std::string scene;
  int seeds = 0;
  NrmseSummary summary;
  int floor_fail = 0;
};

/// What no width removes, on the check seeds of one scene: poses that miss a bound with exact
/// (double) arithmetic on the map memory's c/256 cells, and the two parts of that: the map format
/// alone (exact on c/256 against exact on c/255) and the float engine's own rounding (float
/// against exact on c/255).
struct FloorCheck {
  std::string scene;
  int seeds = 0, poses = 0;
  int exact_fail = 0;
  int map_format_fail = 0;
  int reference_fail = 0;
};

struct WidthsCandidate {
  std::string name;
  DatapathConfig datapath;
  DatapathCost cost;
  std::vector<double> h, k;  ///< per pose of the nrmse experiment
  NrmseSummary summary;
  std::vector<RobustnessCheck> checks;
};

/// Failing poses over the check seeds as one signal narrows from the widest datapath.
struct KneeSeries {
  std::string signal;
  std::vector<int> widths;
  std::vector<int> failing;
};

struct WidthsOptions {
  int poses = 200;
  unsigned seed = 7;         ///< the nrmse experiment's
  int check_seeds = 100;     ///< seeds for the robustness checks and the knee scan ...
  int first_check_seed = 1;  ///< ... from this one on
  bool indoor = true;        ///< also check on the indoor scene (a free truth pose per seed)
  bool knees = false;        ///< narrow each signal from the widest datapath over the check seeds
  int worst = 5;             ///< worst poses taken apart, by K and by H
  DatapathConfig worst_of = paper_datapath();  ///< the widths whose worst poses are taken apart
};

struct WidthsRun {
  std::vector<AttributionRow> attribution;
  NrmseSummary floor;              ///< exact arithmetic on the accelerator's cells vs float
  std::vector<WorstPose> worst;    ///< of options.worst_of, worst by K then by H
  std::vector<FloorCheck> floors;  ///< per scene of the checks
  std::vector<WidthsCandidate> candidates;
  std::vector<KneeSeries> knees;
};

/// The precision study on the nrmse experiment's scene and poses: per-signal attribution, the
/// floor no width removes, the worst poses of `options.worst_of`, and each candidate on the nrmse
/// poses and on other seeds.
WidthsRun run_widths(const WidthsOptions& options,
                     const std::vector<std::pair<std::string, DatapathConfig>>& candidates);

}  // namespace nlocsm::accel
