#include "nlocsm/accel/pipeline_timing.hpp"

#include <algorithm>
#include <stdexcept>

namespace nlocsm::accel {
namespace {

struct Shape {
  std::vector<int> stages;
  std::vector<int> offset;  // clock at which point 0 enters each used stage
  int interval = 1;
  bool synchronous = false;  ///< every stage holds a point for a whole slot of `interval`
  std::int64_t latency = 0;
};

const std::vector<int> kAllStages{0, 1, 2, 3, 4};

// The checks of every entry point, before anything is computed from the configuration.
void check(const TimingConfig& t) {
  for (int c : t.stage_cycles) {
    if (c < 1) throw std::invalid_argument("stage clocks must be >= 1");
  }
  if (t.initiation_interval < 0) throw std::invalid_argument("initiation interval must be >= 0");
}

// The longest of the given stages.
int longest_stage(const TimingConfig& t, const std::vector<int>& stages) {
  int longest = 0;
  for (int s : stages) longest = std::max(longest, t.stage_cycles[static_cast<std::size_t>(s)]);
  return longest;
}

// Interval 0 is the longest stage; `longest` is that of the stages it is the interval of.
int interval_of(const TimingConfig& t, int longest) {
  return t.initiation_interval == 0 ? longest : t.initiation_interval;
}
bool synchronous_with(const TimingConfig& t, int longest) {
  return t.initiation_interval == 0 || t.initiation_interval >= longest;
}

// A mode's pipeline runs its own stages only: its interval 0 and whether it is synchronous are
// those of its stages' longest (with the paper's stage clocks the longest of both modes' stages
// is the longest of all five, 6).
Shape shape_of(const TimingConfig& t, EngineMode mode) {
  check(t);
  Shape sh;
  sh.stages = stages_of(mode);
  const std::array<int, 5> clocks = stage_clocks(t);
  const int longest = longest_stage(t, sh.stages);
  const bool synchronous = synchronous_with(t, longest);
  sh.synchronous = synchronous;
  sh.interval = interval_of(t, longest);
  int at = 0;
  for (int s : sh.stages) {
    sh.offset.push_back(at);
    at += synchronous ? sh.interval : clocks[static_cast<std::size_t>(s)];
  }
  // A synchronous pipeline's stages hold a point for a whole slot: a call ends with the last
  // stage's slot, whatever the stage's own clocks (the RTL's done comes at the slot's end).
  sh.latency =
      synchronous ? at : sh.offset.back() + clocks[static_cast<std::size_t>(sh.stages.back())];
  return sh;
}

}  // namespace

int effective_interval(const TimingConfig& timing) {
  check(timing);
  return interval_of(timing, longest_stage(timing, kAllStages));
}

bool synchronous_pipeline(const TimingConfig& timing) {
  check(timing);
  return synchronous_with(timing, longest_stage(timing, kAllStages));
}

std::array<int, 5> stage_clocks(const TimingConfig& timing) {
  check(timing);
  std::array<int, 5> clocks = timing.stage_cycles;
  if (timing.registered_products && !synchronous_with(timing, longest_stage(timing, kAllStages))) {
    for (std::size_t s = 0; s < clocks.size(); ++s) clocks[s] += kRegisteredProductCycles[s];
  }
  return clocks;
}

std::vector<int> stages_of(EngineMode mode) {
  if (mode == EngineMode::kScore) return {0, 1, 4};
  return {0, 1, 2, 3, 4};
}

PipelineRun simulate_pipeline(const TimingConfig& timing, EngineMode mode, int points) {
  const Shape sh = shape_of(timing, mode);
  PipelineRun run;
  run.interval = sh.interval;
  run.first_latency = sh.latency;
  if (points <= 0) return run;
  const std::size_t ns = sh.stages.size();
  const std::array<int, 5> clocks = stage_clocks(timing);
  // Clock by clock: a point issues every `interval` clocks; a stage's unit takes the next point
  // at its entry clock and works on it for its own number of clocks (with an interval shorter
  // than a stage, that stage is itself pipelined).
  std::vector<int> next_point(ns, 0);  // next point each stage will take
  std::int64_t done_at = 0;
  for (std::int64_t clock = 0; next_point[ns - 1] < points || clock < done_at; ++clock) {
    for (std::size_t k = 0; k < ns; ++k) {
      const int i = next_point[k];
      if (i >= points) continue;
      const std::int64_t entry = static_cast<std::int64_t>(i) * sh.interval + sh.offset[k];
      if (clock != entry) continue;
      const int len = clocks[sh.stages[k]];
      run.activity.push_back({i, sh.stages[k], clock, clock + len});
      ++next_point[k];
      if (k == ns - 1) done_at = std::max(done_at, clock + (sh.synchronous ? sh.interval : len));
    }
  }
  run.cycles = done_at;
  return run;
}

std::int64_t pipeline_cycles(const TimingConfig& timing, EngineMode mode, std::int64_t points) {
  const Shape sh = shape_of(timing, mode);
  if (points <= 0) return 0;
  return static_cast<std::int64_t>(points - 1) * sh.interval + sh.latency;
}

}  // namespace nlocsm::accel
