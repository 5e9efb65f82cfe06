// Cost that follows the area, not the time: a robot drives the office loop again and again,
// stands still for an hour, and drives on. The work per scan (loop-closure search work, the
// nodes each optimisation frees, nodes inserted) and the memory (submaps, bounds, node points,
// trajectory records) are counted, not timed, at checkpoints where the worker has caught up:
// deterministic numbers (bench/slam_long_run measures the seconds and the resident memory).

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <random>

#include "nlocsm/slam/slam.hpp"
#include "synthetic_stream.hpp"

namespace nlocsm::slam {
namespace {

struct Checkpoint {
  std::size_t scans = 0;
  std::size_t nodes = 0;
  std::size_t search_evaluations = 0;
  std::size_t optimised_nodes = 0;
  std::size_t memory_bytes = 0;
  std::size_t submaps = 0;
  std::size_t graph_nodes = 0;
  int global_optimisations = 0;
  int optimisations = 0;
  int widened = 0;
};

Checkpoint checkpoint(const Slam& slam) {
  slam.wait_for_back_end();
  const SlamStats s = slam.stats();
  return {s.scans,
          s.nodes,
          s.back_end.search_evaluations,
          s.back_end.optimised_nodes,
          s.memory_bytes,
          s.back_end.submaps,
          s.back_end.nodes,
          s.back_end.global_optimisations,
          s.back_end.optimisations,
          s.back_end.widened_optimisations};
}

// Work of the scans between two checkpoints, per scan: the search's bounds and scores, and the
// nodes the optimisations freed (each a 3x3 block of the solve).
double search_work(const Checkpoint& a, const Checkpoint& b) {
  return static_cast<double>(b.search_evaluations - a.search_evaluations) /
         static_cast<double>(b.scans - a.scans);
}
double solve_work(const Checkpoint& a, const Checkpoint& b) {
  return static_cast<double>(b.optimised_nodes - a.optimised_nodes) /
         static_cast<double>(b.scans - a.scans);
}
double node_rate(const Checkpoint& a, const Checkpoint& b) {
  return static_cast<double>(b.nodes - a.nodes) / static_cast<double>(b.scans - a.scans);
}

TEST(SlamLongRun, CostPerScanAndMemoryStayFlat) {
  const std::uint64_t seed = 20261218;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  // 16 loops, 36,000 scans standing (an hour at 10 Hz), 16 loops: about 75,000 scans. The
  // first and the last tenth both drive the loop; the first includes the map's first pass.
  const int loops = 16, still = 36000;
  const testing::Stream s = testing::office_stream(loops, still, loops, seed);
  const sim::PolygonWorld world = sim::office_floor();
  std::mt19937_64 rng(seed);
  Slam slam;
  const std::size_t n = s.truth.size();
  const std::size_t still_from = (n - still) / 2, still_to = still_from + still;
  std::vector<Checkpoint> tenths = {checkpoint(slam)};
  std::size_t peak_before = 0, peak_during = 0, peak_after = 0;
  for (std::size_t k = 0; k < n; ++k) {
    slam.add_scan(testing::stream_scan(s, k, world, rng));
    const bool tenth = (k + 1) * 10 / n != k * 10 / n;
    if (tenth || (k + 1) % 2000 == 0 || k + 1 == still_from || k + 1 == still_to) {
      const Checkpoint c = checkpoint(slam);
      if (k + 1 <= still_from) peak_before = std::max(peak_before, c.memory_bytes);
      else if (k + 1 <= still_to) peak_during = std::max(peak_during, c.memory_bytes);
      else peak_after = std::max(peak_after, c.memory_bytes);
      if (tenth) tenths.push_back(c);
    }
  }
  slam.finish();
  ASSERT_EQ(tenths.size(), 11u);
  std::printf("tenth  scans  nodes/scan  search work/scan  solve work/scan  memory MB  submaps  graph nodes  optimisations (global, widened)\n");
  for (std::size_t t = 1; t < tenths.size(); ++t) {
    std::printf("%5zu %6zu %11.4f %17.1f %16.2f %10.2f %8zu %12zu %6d (%d, %d)\n", t, tenths[t].scans,
                node_rate(tenths[t - 1], tenths[t]), search_work(tenths[t - 1], tenths[t]),
                solve_work(tenths[t - 1], tenths[t]), static_cast<double>(tenths[t].memory_bytes) / 1e6,
                tenths[t].submaps, tenths[t].graph_nodes,
                tenths[t].optimisations - tenths[t - 1].optimisations,
                tenths[t].global_optimisations - tenths[t - 1].global_optimisations,
                tenths[t].widened - tenths[t - 1].widened);
  }
  std::printf("peak memory: before standing %.2f MB, standing %.2f MB, after %.2f MB\n",
              static_cast<double>(peak_before) / 1e6, static_cast<double>(peak_during) / 1e6,
              static_cast<double>(peak_after) / 1e6);
  const SlamStats st = slam.stats();
  std::printf("trimmed %zu submaps, %zu nodes; %zu closures\n", st.back_end.trimmed_submaps,
              st.back_end.trimmed_nodes, st.back_end.accepted);
  // The last tenth costs at most 20 % more per scan than the first.
  const Checkpoint &f0 = tenths[0], &f1 = tenths[1], &l0 = tenths[9], &l1 = tenths[10];
  EXPECT_LE(search_work(l0, l1), 1.2 * search_work(f0, f1));
  EXPECT_LE(solve_work(l0, l1), 1.2 * solve_work(f0, f1));
  EXPECT_LE(node_rate(l0, l1), 1.2 * node_rate(f0, f1));
  // Peak memory after the stationary part within 10 % of the peak before it: the hour of
  // standing adds only its trajectory records (24 bytes a scan) and an aged node a minute.
  EXPECT_LE(static_cast<double>(peak_during), 1.1 * static_cast<double>(peak_before));
  EXPECT_LE(static_cast<double>(peak_after), 1.1 * static_cast<double>(peak_before));
  // And the map is bounded: the trimmer keeps a few passes, not 24.
  EXPECT_GT(st.back_end.trimmed_submaps, 0u);
  EXPECT_LT(tenths.back().submaps, 3 * tenths[2].submaps);
}

}  // namespace
}  // namespace nlocsm::slam
