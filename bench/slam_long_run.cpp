// nlocsm_slam_long_run: the streaming SLAM library over a long synthetic run, the robot of the
// tests on the office floor at 10 Hz: standing still for --still scans, then driving the office
// loop --loops times (and --loops-before loops first, if given). Prints, per tenth of the run,
// the caller's time per scan (add_scan alone; the ray casting of the simulation is not
// counted), the worker's busy time per scan, the resident memory now and at its peak
// (/proc/self/status), the memory the library accounts for, the nodes, submaps and graph size.
//
//   nlocsm_slam_long_run [--still 100000] [--loops 50] [--loops-before 0] [--seed 1]
//                        [--release-every N]   (trimming.release_memory_every; 0: never)

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>
#include <string>

#include "nlocsm/sim/robot_run.hpp"
#include "nlocsm/slam/slam.hpp"

namespace {

using namespace nlocsm;
using Clock = std::chrono::steady_clock;

// VmRSS and VmHWM of this process, in MB.
std::pair<double, double> resident_mb() {
  std::ifstream in("/proc/self/status");
  double rss = 0, hwm = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("VmRSS:", 0) == 0) rss = std::atof(line.c_str() + 6) / 1024.0;
    if (line.rfind("VmHWM:", 0) == 0) hwm = std::atof(line.c_str() + 6) / 1024.0;
  }
  return {rss, hwm};
}

long arg(int argc, char** argv, const char* name, long fallback) {
  for (int k = 1; k + 1 < argc; ++k) {
    if (std::strcmp(argv[k], name) == 0) return std::atol(argv[k + 1]);
  }
  return fallback;
}

}  // namespace

int main(int argc, char** argv) {
  const long still = arg(argc, argv, "--still", 100000);
  const long loops = arg(argc, argv, "--loops", 50);
  const long before = arg(argc, argv, "--loops-before", 0);
  const auto seed = static_cast<std::uint64_t>(arg(argc, argv, "--seed", 1));
  slam::SlamConfig config;
  config.trimming.release_memory_every = static_cast<int>(
      arg(argc, argv, "--release-every", config.trimming.release_memory_every));
  const sim::PolygonWorld world = sim::office_floor();
  const sim::LaserModel laser = sim::half_circle_laser(30.0, 0.01);
  // The truth: loops before, standing, loops after (5 cm and 2 degree steps at most).
  std::vector<Pose2D> truth;
  auto add_loops = [&](long n) {
    for (long k = 0; k < n; ++k) {
      const auto poses = sim::drive(sim::office_loop(), truth.empty() ? M_PI : truth.back().theta,
                                    0.05, 2.0 * M_PI / 180);
      truth.insert(truth.end(), poses.begin() + (truth.empty() ? 0 : 1), poses.end());
    }
  };
  add_loops(before);
  if (truth.empty()) truth.push_back({3, 7, M_PI});
  truth.insert(truth.end(), static_cast<std::size_t>(still), truth.back());
  add_loops(loops);
  std::mt19937_64 rng(seed);
  sim::OdometryNoise noise;
  noise.heading_bias_per_m = 0.002;
  const std::vector<Pose2D> odometry = sim::noisy_odometry(truth, noise, rng);
  std::printf("nlocsm_slam_long_run: %zu scans (%ld loops, %ld standing, %ld loops), seed %llu\n",
              truth.size(), before, still, loops, static_cast<unsigned long long>(seed));
  std::printf("| tenth | scans | add_scan us/scan | worker us/scan | RSS MB | peak RSS MB | "
              "accounted MB | nodes | submaps | graph nodes | graph edges |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
  slam::Slam slam(config);
  const std::size_t n = truth.size();
  double caller_s = 0.0, tenth_caller_s = 0.0, worker_before = 0.0;
  std::size_t tenth_start = 0;
  const auto t0 = Clock::now();
  for (std::size_t k = 0; k < n; ++k) {
    const slam::SlamScan scan{0.1 * static_cast<double>(k),
                              world.simulate_scan(truth[k], laser, &rng), odometry[k]};
    const auto t = Clock::now();
    slam.add_scan(scan);
    const double dt = std::chrono::duration<double>(Clock::now() - t).count();
    caller_s += dt;
    tenth_caller_s += dt;
    if ((k + 1) * 10 / n != k * 10 / n) {
      slam.wait_for_back_end();
      const slam::SlamStats st = slam.stats();
      const auto [rss, hwm] = resident_mb();
      const double scans = static_cast<double>(k + 1 - tenth_start);
      std::printf("| %zu | %zu-%zu | %.1f | %.1f | %.1f | %.1f | %.1f | %zu | %zu | %zu | %zu |\n",
                  (k + 1) * 10 / n, tenth_start, k, 1e6 * tenth_caller_s / scans,
                  1e6 * (st.back_end.worker_seconds - worker_before) / scans, rss, hwm,
                  static_cast<double>(st.memory_bytes) / 1e6, st.nodes, st.back_end.submaps,
                  st.back_end.nodes, st.back_end.edges);
      std::fflush(stdout);
      worker_before = st.back_end.worker_seconds;
      tenth_caller_s = 0.0;
      tenth_start = k + 1;
    }
  }
  slam.finish();
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  const slam::SlamStats st = slam.stats();
  std::printf("add_scan %.1f us/scan on average; %zu nodes, %zu closures, %zu submaps trimmed; "
              "%.1f s in all (the simulation included)\n",
              1e6 * caller_s / static_cast<double>(n), st.nodes, st.back_end.accepted,
              st.back_end.trimmed_submaps, wall);
  return 0;
}
