#pragma once
// Cycle-accurate timing of the five-stage point pipeline (Figure 11), simulated clock by clock.
//
// Paper configuration (initiation interval 0 = the longest stage, 6 clocks): a synchronous
// pipeline whose stages advance together every 6 clocks; stage s of point i runs from clock
// (i + s) * 6 for its own number of clocks, so a point takes 5 x 6 = 30 clocks and one leaves
// every 6. With an initiation interval of 1 every stage is itself pipelined and the map memory
// banked: point i enters stage s at clock i + (clocks of the stages before s).
// Coarse mode runs subtasks 1, 2 and 5 only.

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

/// Simulates `points` points clock by clock and returns when each stage of each point ran.
PipelineRun simulate_pipeline(const TimingConfig& timing, EngineMode mode, int points);
/// The same count in closed form: (points - 1) * interval + latency (0 for no point).
std::int64_t pipeline_cycles(const TimingConfig& timing, EngineMode mode, std::int64_t points);

}  // namespace nlocsm::accel
