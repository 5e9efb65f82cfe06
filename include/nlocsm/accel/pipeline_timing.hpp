#pragma once
// Cycle-accurate timing of the five-stage point pipeline (Figure 11), simulated clock by clock.
//
// Paper configuration (initiation interval 0 = the longest stage, 6 clocks): a synchronous
// pipeline whose stages advance together every 6 clocks; stage s of point i runs from clock
// (i + s) * 6 for its own number of clocks, so a point takes 5 x 6 = 30 clocks and one leaves
// every 6. With an initiation interval of 1 every stage is itself pipelined and the map memory
// banked: point i enters stage s at clock i + (clocks of the stages before s).
// Coarse mode runs subtasks 1, 2 and 5 only. Registered products (TimingConfig) lengthen the
// stages of a pipelined datapath (stage_clocks) and leave a synchronous one as it is.

#include <array>
#include <cstdint>
#include <vector>

#include "nlocsm/accel/accelerator_config.hpp"

namespace nlocsm::accel {

enum class EngineMode { kScore, kHessian };

struct StageActivity {
  int point = 0;
  int stage = 0;  ///< 0..4 for subtasks 1..5
  std::int64_t start = 0;
  std::int64_t end = 0;  ///< exclusive
};

struct PipelineRun {
  std::int64_t cycles = 0;              ///< first point in to last point out
  std::int64_t first_latency = 0;       ///< clocks one point spends in the pipeline
  int interval = 0;                     ///< clocks between points
  std::vector<StageActivity> activity;  ///< every stage of every point
};

/// Stages a mode uses (indices into stage_cycles).
std::vector<int> stages_of(EngineMode mode);

/// Clocks that registered products (TimingConfig::registered_products) add to the stages of a
/// pipelined datapath, as the RTL's units take them: subtask 1 +1 (its four products and their
/// rounding in two register levels instead of one), subtask 3 +2 (the same for its two rows of
/// products); subtask 2 (the address product) and subtask 4 use levels that only padded them
/// to the paper's clocks, and the MAC had its products and rounding registered already.
inline constexpr std::array<int, 5> kRegisteredProductCycles{1, 0, 2, 0, 0};

/// The clocks between points: the initiation interval, or for 0 the longest of the five
/// stage_cycles (the paper's 6), as PARAM0 and the RTL's INITIATION_INTERVAL give it. Every
/// function here throws std::invalid_argument for a stage clock below 1 or a negative interval.
int effective_interval(const TimingConfig& timing);
/// Whether the stages advance together, each holding a point for a whole slot of the interval
/// (interval 0, or at least the longest of stage_cycles): the paper's synchronous pipeline.
bool synchronous_pipeline(const TimingConfig& timing);
/// The clocks of each stage that the cycle model uses: stage_cycles, plus
/// kRegisteredProductCycles when the products are registered in a pipelined datapath (in a
/// synchronous one they fit the slots).
std::array<int, 5> stage_clocks(const TimingConfig& timing);

/// Simulates `points` points clock by clock and returns when each stage of each point ran.
PipelineRun simulate_pipeline(const TimingConfig& timing, EngineMode mode, int points);
/// The same count in closed form: (points - 1) * interval + latency (0 for no point).
std::int64_t pipeline_cycles(const TimingConfig& timing, EngineMode mode, std::int64_t points);

}  // namespace nlocsm::accel
