// The big loop: a ring of corridors 60 m x 40 m, driven once round with keyframe spacing (about
// 0.7 m) by a laser that sees 10 m, so that along the corridors only the odometry says how far
// the robot went. The front end drifts metres by the time it is back at the start: the
// loop-closure window, grown with the travel since the last closure, must hold that drift and
// find the closure, and the graph must bring the start and the end together.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "nlocsm/sim/polygon_world.hpp"
#include "nlocsm/sim/robot_run.hpp"
#include "drifting_run.hpp"
#include "nlocsm/slam/slam_back_end.hpp"

namespace nlocsm::slam {
namespace {

// The ring: outer walls 60 x 40 m, an inner block leaving a 3 m corridor, and on each side a
// few alcoves and pillars at irregular places, so that each stretch looks like itself only.
sim::PolygonWorld ring() {
  sim::PolygonWorld w;
  w.add_rectangle({0, 0}, {60, 40});
  w.add_rectangle({3, 3}, {57, 37});
  // Pillars along the corridors' outer walls and boxes against the inner block.
  const double south[] = {7.0, 15.5, 21.0, 33.0, 41.5, 52.0};
  for (double x : south) w.add_box({x, 0.4}, {0.6, 0.6}, 0.0);
  const double north[] = {9.0, 18.0, 30.5, 36.0, 47.0};
  for (double x : north) w.add_box({x, 39.6}, {0.6, 0.6}, 0.0);
  const double east[] = {8.0, 17.0, 24.5, 31.0};
  for (double y : east) w.add_box({59.6, y}, {0.6, 0.6}, 0.0);
  const double west[] = {11.0, 20.0, 28.0};
  for (double y : west) w.add_box({0.4, y}, {0.6, 0.6}, 0.0);
  w.add_box({26.0, 2.7}, {1.2, 0.6}, 0.0);
  w.add_box({44.0, 37.3}, {1.5, 0.6}, 0.0);
  w.add_box({57.3, 12.0}, {0.6, 2.0}, 0.0);
  return w;
}

// Once round the corridor's middle line and 25 m on past the start, a scan every 0.7 m or 20
// degrees (the keyframe logs' spacing).
std::vector<Pose2D> ring_drive() {
  return sim::drive({{5, 1.5}, {58.5, 1.5}, {58.5, 38.5}, {1.5, 38.5}, {1.5, 1.5}, {30, 1.5}},
                    0.0, 0.7, 0.35);
}

struct Outcome {
  double end_error = 0.0;   // the last pose against the truth (the first pose is the truth's)
  double mean_error = 0.0;  // every pose, the same way
  std::size_t closures = 0, wide = 0, ambiguous = 0;
};

Outcome close_ring(const SlamConfig& config, const testing::DriftingRun& run) {
  SlamBackEnd back_end(config);
  for (const NodeJob& job : run.jobs) EXPECT_TRUE(back_end.add_node(job));
  back_end.finish();
  const auto snap = back_end.snapshot();
  Outcome o;
  EXPECT_EQ(snap->nodes.size(), run.truth.size());
  for (std::size_t k = 0; k < snap->nodes.size(); ++k) {
    const Pose2D& p = snap->nodes[k].pose;
    const double e = std::hypot(p.x - run.truth[k].x, p.y - run.truth[k].y);
    o.mean_error += e / static_cast<double>(snap->nodes.size());
    if (std::getenv("NLOCSM_DEBUG") && k % 25 == 0) std::printf("  node %zu error %.2f\n", k, e);
    if (k + 1 == snap->nodes.size()) o.end_error = e;
  }
  const BackEndStats st = back_end.stats();
  o.closures = st.accepted;
  o.wide = st.wide_searches;
  return o;
}

TEST(SlamBigLoop, TheWindowGrownWithTheDriftClosesTheLoop) {
  const std::uint64_t seed = 4;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  const sim::LaserModel laser = sim::half_circle_laser(10.0, 0.01);
  const SlamConfig config;
  // 0.025 degrees a scan: metres off when back at the start, 250 m on, past the base window.
  const testing::DriftingRun run =
      testing::drifting_run(ring(), ring_drive(), laser, config, 0.025 * M_PI / 180, seed);
  double drift = 0.0;
  for (std::size_t k = 0; k < run.truth.size(); ++k) {
    drift = std::max(drift, std::hypot(run.drifted[k].x - run.truth[k].x,
                                       run.drifted[k].y - run.truth[k].y));
  }
  SlamConfig fixed = config;
  fixed.loop_closure.drift_translation_per_m = 0.0;
  fixed.loop_closure.drift_rotation_per_m = 0.0;
  const Outcome narrow = close_ring(fixed, run);
  const Outcome grown = close_ring(config, run);
  SlamConfig unchecked = config;
  unchecked.loop_closure.max_ambiguity = 1.0;
  const Outcome blind = close_ring(unchecked, run);
  std::printf("%zu scans: drift up to %.2f m; error at the end / mean: fixed window %.2f / %.2f m "
              "(%zu closures), grown %.2f / %.2f m (%zu closures, %zu wide searches), grown "
              "without the ambiguity check %.2f / %.2f m (%zu closures)\n",
              run.truth.size(), drift, narrow.end_error, narrow.mean_error, narrow.closures,
              grown.end_error, grown.mean_error, grown.closures, grown.wide, blind.end_error,
              blind.mean_error, blind.closures);
  // The test means something only if the drift is past the fixed window.
  ASSERT_GT(drift, 2.5);
  EXPECT_GT(narrow.end_error, 2.0);
  EXPECT_EQ(narrow.closures, 0u);
  // Closed: the end within a few cells of the truth, and the loop brought at least halfway
  // back everywhere (the closures all lie at its end, 250 m from its middle, where a tenth
  // of a degree of their heading is 0.4 m).
  EXPECT_LT(grown.end_error, 6 * config.grid.resolution_m);
  EXPECT_LT(grown.mean_error, 0.5 * narrow.mean_error);
  EXPECT_GT(grown.wide, 0u);
}

}  // namespace
}  // namespace nlocsm::slam
