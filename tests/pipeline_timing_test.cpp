#include "nlocsm/accel/pipeline_timing.hpp"

#include <array>
#include <stdexcept>

#include <gtest/gtest.h>

namespace nlocsm::accel {
namespace {

// Counted by hand from Figure 11: a stage every 6 clocks, 5 stages.
TEST(PipelineTiming, PaperFineModeCycles) {
  const TimingConfig t;
  EXPECT_EQ(pipeline_cycles(t, EngineMode::kHessian, 1), 30);  // 4 * 6 + 6
  EXPECT_EQ(pipeline_cycles(t, EngineMode::kHessian, 2), 36);
  EXPECT_EQ(pipeline_cycles(t, EngineMode::kHessian, 90), 564);  // 89 * 6 + 30
  EXPECT_EQ(pipeline_cycles(t, EngineMode::kHessian, 0), 0);
}

TEST(PipelineTiming, CoarseModeUsesThreeStages) {
  const TimingConfig t;
  EXPECT_EQ(stages_of(EngineMode::kScore), (std::vector<int>{0, 1, 4}));
  EXPECT_EQ(pipeline_cycles(t, EngineMode::kScore, 1), 18);
  EXPECT_EQ(pipeline_cycles(t, EngineMode::kScore, 90), 89 * 6 + 18);
}

TEST(PipelineTiming, OnePointPerClock) {
  TimingConfig t;
  t.initiation_interval = 1;
  EXPECT_EQ(pipeline_cycles(t, EngineMode::kHessian, 1), 3 + 6 + 5 + 3 + 6);
  EXPECT_EQ(pipeline_cycles(t, EngineMode::kHessian, 90), 89 + 23);
  EXPECT_EQ(pipeline_cycles(t, EngineMode::kScore, 90), 89 + 3 + 6 + 6);
}

// Registered products lengthen a pipelined datapath's stages (subtask 1 by one clock, subtask 3
// by two) and fit the slots of the synchronous one.
TEST(PipelineTiming, RegisteredProductsLengthenOnlyPipelinedStages) {
  TimingConfig t;
  t.registered_products = true;
  EXPECT_TRUE(synchronous_pipeline(t));
  EXPECT_EQ(stage_clocks(t), t.stage_cycles);
  EXPECT_EQ(pipeline_cycles(t, EngineMode::kHessian, 1), 30);
  EXPECT_EQ(pipeline_cycles(t, EngineMode::kHessian, 90), 564);
  EXPECT_EQ(pipeline_cycles(t, EngineMode::kScore, 90), 89 * 6 + 18);
  t.initiation_interval = 8;
  EXPECT_EQ(pipeline_cycles(t, EngineMode::kHessian, 90), 89 * 8 + 40);
  t.initiation_interval = 1;
  EXPECT_FALSE(synchronous_pipeline(t));
  EXPECT_EQ(stage_clocks(t), (std::array<int, 5>{4, 6, 7, 3, 6}));
  EXPECT_EQ(pipeline_cycles(t, EngineMode::kHessian, 1), 4 + 6 + 7 + 3 + 6);
  EXPECT_EQ(pipeline_cycles(t, EngineMode::kHessian, 90), 89 + 26);
  EXPECT_EQ(pipeline_cycles(t, EngineMode::kScore, 90), 89 + 4 + 6 + 6);
  t.registered_products = false;
  EXPECT_EQ(stage_clocks(t), t.stage_cycles);
}

TEST(PipelineTiming, SimulationAgreesWithTheClosedForm) {
  for (int k = 0; k < 10; ++k) {
    const int ii = std::array<int, 5>{0, 1, 2, 6, 8}[k % 5];
    TimingConfig t;
    t.initiation_interval = ii;
    t.registered_products = k >= 5;
    for (EngineMode m : {EngineMode::kScore, EngineMode::kHessian}) {
      for (int n : {1, 2, 7, 90}) {
        const PipelineRun run = simulate_pipeline(t, m, n);
        EXPECT_EQ(run.cycles, pipeline_cycles(t, m, n)) << ii << " " << n << " " << k;
        EXPECT_EQ(run.activity.size(), static_cast<std::size_t>(n) * stages_of(m).size());
        for (const StageActivity& a : run.activity) {
          EXPECT_EQ(a.end - a.start, stage_clocks(t)[static_cast<std::size_t>(a.stage)]);
        }
      }
    }
  }
}

// A stage clock below 1 and a negative interval are refused by every function, whatever the
// other fields (they used to pass unless the products were registered and the interval non-zero).
TEST(PipelineTiming, RefusesBadStageClocksAndIntervals) {
  TimingConfig negative;
  negative.initiation_interval = -1;
  TimingConfig zero_stage;
  zero_stage.stage_cycles[0] = 0;
  TimingConfig negative_stage;
  negative_stage.stage_cycles[4] = -3;
  negative_stage.initiation_interval = 1;
  for (TimingConfig t : {negative, zero_stage, negative_stage}) {
    for (bool registered : {false, true}) {
      t.registered_products = registered;
      for (EngineMode m : {EngineMode::kScore, EngineMode::kHessian}) {
        EXPECT_THROW(pipeline_cycles(t, m, 90), std::invalid_argument);
        EXPECT_THROW(pipeline_cycles(t, m, 0), std::invalid_argument);
        EXPECT_THROW(simulate_pipeline(t, m, 3), std::invalid_argument);
      }
      EXPECT_THROW(stage_clocks(t), std::invalid_argument);
      EXPECT_THROW(synchronous_pipeline(t), std::invalid_argument);
      EXPECT_THROW(effective_interval(t), std::invalid_argument);
    }
  }
}

// Interval 0 is the longest stage: of all five for the registers (PARAM0) and the RTL, of its
// own stages for a mode's pipeline (the same with the paper's stage clocks).
TEST(PipelineTiming, EffectiveInterval) {
  TimingConfig t;
  EXPECT_EQ(effective_interval(t), 6);
  t.initiation_interval = 1;
  EXPECT_EQ(effective_interval(t), 1);
  t.initiation_interval = 9;
  EXPECT_EQ(effective_interval(t), 9);
  t.initiation_interval = 0;
  t.stage_cycles = {3, 3, 8, 3, 3};
  EXPECT_EQ(effective_interval(t), 8);
  EXPECT_EQ(simulate_pipeline(t, EngineMode::kHessian, 2).interval, 8);
  EXPECT_EQ(simulate_pipeline(t, EngineMode::kScore, 2).interval, 3);
}

TEST(PipelineTiming, ScheduleOfTheFirstPoints) {
  const PipelineRun run = simulate_pipeline(TimingConfig{}, EngineMode::kHessian, 3);
  EXPECT_EQ(run.interval, 6);
  EXPECT_EQ(run.first_latency, 30);
  // Point 1 (index 1): stage 1 at clock 6 for 3 clocks, stage 3 (gradient) at 18 for 5.
  bool seen_s1 = false, seen_s3 = false;
  for (const auto& a : run.activity) {
    if (a.point == 1 && a.stage == 0) {
      EXPECT_EQ(a.start, 6);
      EXPECT_EQ(a.end, 9);
      seen_s1 = true;
    }
    if (a.point == 1 && a.stage == 2) {
      EXPECT_EQ(a.start, 18);
      EXPECT_EQ(a.end, 23);
      seen_s3 = true;
    }
  }
  EXPECT_TRUE(seen_s1 && seen_s3);
}

}  // namespace
}  // namespace nlocsm::accel
