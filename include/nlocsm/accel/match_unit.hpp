#pragma once
// The whole-match unit (MatchUnitConfig, configuration "wide"): one call runs the coarse search
// over the window on the pooled map and Gauss-Newton with the fixed-point solve and step control
// on the full map, bit-accurate and with its clocks (docs/accelerator.md, "The whole match on
// chip"). The datapath functions are FixedPointDatapath's; lanes change the clocks and the order
// of the saturating sums (each lane sums its points, a tree of saturating adds joins the lanes).

#include <cstdint>
#include <string>
#include <vector>

#include "nlocsm/accel/accelerator_config.hpp"
#include "nlocsm/accel/fixed_point_datapath.hpp"
#include "nlocsm/accel/fixed_point_solver.hpp"

namespace nlocsm::accel {

/// Throws std::invalid_argument naming the field when `m` (enabled) is not a unit the RTL builds.
void validate(const MatchUnitConfig& m, const AcceleratorConfig& config);

/// The call's inputs, as the registers hold them.
struct MatchRequest {
  std::int64_t x = 0, y = 0;  ///< fine-mode pose (coordinate format, cells of the full map)
  std::int64_t theta = 0;     ///< angle format
  std::int64_t target = 0;    ///< value format
  int pool_shift = 2;         ///< the pooled map's cell is 2^pool_shift full cells
  std::int64_t pool_x = 0, pool_y = 0;  ///< the full window's origin in pooled-window cells
  int search_steps = 0;       ///< translations -n .. n pooled cells
  int angle_steps = 0;        ///< angles -na .. na
  std::int64_t angle_step = 0;  ///< angle format
  int max_iterations = 0;     ///< H/K evaluations after the first (rejected trials included)
  bool step_control = false;
  bool search_only = false;   ///< the search alone: the best candidate, no Gauss-Newton
  std::int64_t tolerance = 0;    ///< coordinate format: a step shorter than this converges
  std::int64_t max_step = 0;     ///< coordinate format, the trust radius's start and cap; 0: none
  std::int64_t length_scale = 0; ///< coordinate format: rotation's weight in a step's length
};

struct MatchOutcome {
  std::uint64_t raw_score = 0;  ///< the best candidate's sum of pooled cells
  int best_a = 0, best_q = 0, best_r = 0;
  std::int64_t coarse_x = 0, coarse_y = 0, coarse_theta = 0;
  std::int64_t x = 0, y = 0, theta = 0;  ///< the refined pose, the request's formats
  Accumulators at_pose;                  ///< H, K, sum f^2 at the refined pose
  int iterations = 0;   ///< accepted steps
  int evaluations = 0;  ///< H/K evaluations
  bool out_of_map = false;  ///< no candidate scored: no refinement
  bool singular = false;    ///< a solve found det <= 0 and stopped
  bool converged = false;   ///< a zero step (fixed iterations) or the tolerance (step control)
  std::uint64_t cycles = 0;
  // Where the clocks went.
  std::uint64_t search_cycles = 0, evaluation_cycles = 0, solve_cycles = 0;
};

/// Clocks of the unit's parts (the RTL's, clock for clock).
struct MatchUnitTiming {
  int cordic = 0;              ///< CORDIC_ITERATIONS + 2
  int search_lane_latency = 0; ///< a point's angle to its cells summed into the candidates
  int fine_latency = 0;        ///< a point through the fine datapath (pipeline latency)
  int lane_tree = 0;           ///< levels of the lanes' saturating adder tree
  int solve = 0;               ///< normalise, adjugate, divide, into the step registers
  int divide = 0;              ///< of which the division (two quotient bits per clock)
  static constexpr int kUpdate = 1;        ///< pose += step
  /// Step control: the step's squared length (products; sum and rescale; the turn's square;
  /// the comparisons with the radius and the tolerance), every product registered.
  static constexpr int kLength = 4;
  /// Step control: one halving of a clipped step (the shift, then its length).
  static constexpr int kHalving = 1 + kLength;
  static constexpr int kDecision = 1;      ///< step control: accept or reject a trial
  /// The clock that finishes a match (the results into their registers), and done registered.
  static constexpr int kFinish = 2;
};
MatchUnitTiming match_unit_timing(const AcceleratorConfig& config);

/// Clocks of the search phase alone for `points` points (data-independent).
std::uint64_t search_phase_cycles(const AcceleratorConfig& config, std::int64_t points,
                                  int search_steps, int angle_steps);
/// Clocks of one H/K evaluation of `points` points.
std::uint64_t evaluation_cycles(const AcceleratorConfig& config, std::int64_t points);

class MatchUnit {
 public:
  explicit MatchUnit(const AcceleratorConfig& config);

  /// The call: fine and pooled maps, the points, the registers.
  MatchOutcome run(const MapMemory& fine, const MapMemory& pooled,
                   const std::vector<PointRegister>& points, const MatchRequest& request);
  /// H, K and sum f^2 at one pose as the lanes sum them (points l, l + lanes, ... in lane l).
  Accumulators evaluate(const std::vector<PointRegister>& points, const PoseRegisters& pose,
                        const MapMemory& fine, std::int64_t target);
  /// The squared length of a step (2 x coordinate fraction bits): the larger of dx^2 + dy^2 and
  /// (dtheta length_scale)^2.
  std::int64_t step_length2(const FixedStep& s, std::int64_t length_scale) const;

  FixedPointDatapath& datapath() { return datapath_; }

 private:
  AcceleratorConfig config_;
  FixedPointDatapath datapath_;
  MatchUnitTiming timing_;
  std::vector<Accumulators> lanes_;
  std::vector<std::uint64_t> scores_;
};

}  // namespace nlocsm::accel
