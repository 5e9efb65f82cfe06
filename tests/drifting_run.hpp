#pragma once
// A front end's drift on demand, for the back-end tests: the pose graph's input without a real
// front end in the way.

#include <cstdint>
#include <deque>
#include <memory>
#include <random>
#include <vector>

#include "nlocsm/sim/polygon_world.hpp"
#include "nlocsm/slam/occupancy_update_table.hpp"
#include "nlocsm/slam/slam_back_end.hpp"
#include "nlocsm/slam/submap.hpp"

namespace nlocsm::testing {

struct DriftingRun {
  std::vector<Pose2D> truth;
  std::vector<Pose2D> drifted;
  std::vector<slam::NodeJob> jobs;  // every scan a node
};

// Scans ray-cast at the `truth` poses, inserted into submaps (as SlamFrontEnd does: two active, a
// new one every nodes_per_submap scans) at dead-reckoned poses whose heading drifts by `bias`
// rad a scan plus noise: submaps locally right and globally bent, as a front end's on a long
// loop. Every scan a node.
inline DriftingRun drifting_run(const sim::PolygonWorld& world, std::vector<Pose2D> truth,
                                const sim::LaserModel& laser, const slam::SlamConfig& config,
                                double bias, std::uint64_t seed) {
  using namespace slam;
  DriftingRun run;
  run.truth = std::move(truth);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  static const OccupancyUpdateTable table(config.grid);  // the tests' grids share the defaults
  std::deque<std::shared_ptr<Submap>> active;
  int started = 0;
  const int n = config.submaps.nodes_per_submap;
  for (std::size_t k = 0; k < run.truth.size(); ++k) {
    if (k == 0) {
      run.drifted.push_back(run.truth[0]);
    } else {
      Pose2D inc = run.truth[k - 1].inverse() * run.truth[k];
      inc.x += 0.003 * gauss(rng);
      inc.y += 0.003 * gauss(rng);
      inc.theta += bias + 0.0005 * gauss(rng);
      run.drifted.push_back((run.drifted.back() * inc).normalized());
    }
    PointScan scan = world.simulate_scan(run.truth[k], laser, &rng);
    NodeJob job;
    job.id = static_cast<std::int64_t>(k);
    job.stamp = static_cast<double>(k);
    job.pose = run.drifted.back();
    if (active.empty() || active.back()->scans() >= n) {
      active.push_back(std::make_shared<Submap>(config.grid, config.match, table));
      ++started;
    }
    PointScan hits;
    for (const auto& p : scan) hits.push_back(job.pose.transform(p));
    for (auto& s : active) s->insert({job.pose.x, job.pose.y}, hits);
    job.submap_count = static_cast<int>(active.size());
    job.submap_first = started - job.submap_count;
    if (active.size() > 1 && active.front()->scans() >= 2 * n) {
      job.finished = std::move(active.front());
      job.finished_id = job.submap_first;
      active.pop_front();
    }
    job.robot_points = std::make_shared<const PointScan>(std::move(scan));
    run.jobs.push_back(std::move(job));
  }
  return run;
}

}  // namespace nlocsm::testing
