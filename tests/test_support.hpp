#pragma once
// Helpers shared by the tests: seeds, random maps, random free-space poses in the synthetic
// scenes, pose errors, the commands' tables and running the command line.

#include <sys/wait.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "nlocsm/pose2d.hpp"
#include "nlocsm/sim/scenes.hpp"

namespace nlocsm::testing {

/// The seed of a random test: NLOCSM_SEED when set (to replay a failure), else `fallback`.
inline std::uint64_t test_seed(std::uint64_t fallback) {
  if (const char* s = std::getenv("NLOCSM_SEED")) return std::strtoull(s, nullptr, 10);
  return fallback;
}

/// A random map for the search tests: blank, sparse walls, dense noise, or a few values only
/// (many exact ties), up to max_side cells a side.
inline ProbabilityGrid random_map(std::mt19937_64& rng, int max_side) {
  std::uniform_int_distribution<int> size(1, max_side), kind(0, 3);
  std::uniform_real_distribution<double> res(0.03, 0.2), org(-3.0, 3.0), unit(0.0, 1.0);
  const int w = size(rng), h = size(rng);
  std::vector<std::uint8_t> cells(static_cast<std::size_t>(w) * h, 0);
  const int k = kind(rng);
  for (auto& c : cells) {
    const double x = unit(rng);
    switch (k) {
      case 0: c = x < 0.02 ? 255 : 0; break;
      case 1: c = x < 0.15 ? static_cast<std::uint8_t>(1 + (rng() % 255)) : 0; break;
      case 2: c = static_cast<std::uint8_t>(rng() % 256); break;
      default: c = x < 0.3 ? 128 : (x < 0.4 ? 255 : 0); break;
    }
  }
  return ProbabilityGrid(res(rng), {org(rng), org(rng)}, w, h, std::move(cells));
}

/// A pose uniformly drawn over cells with `clearance` metres of free space around them.
inline Pose2D random_free_pose(const ProbabilityGrid& grid, double clearance,
                               std::mt19937_64& rng) {
  return sim::random_free_pose(grid, clearance, rng);
}

inline double translation_error(const Pose2D& a, const Pose2D& b) {
  return std::hypot(a.x - b.x, a.y - b.y);
}
inline double rotation_error(const Pose2D& a, const Pose2D& b) {
  return std::abs(normalize_angle(a.theta - b.theta));
}

// Position errors after the rigid motion that best aligns the estimate with the truth (a small
// heading error at the first scan otherwise shifts everything far from it).
inline std::vector<double> aligned_errors(const std::vector<Pose2D>& est,
                                          const std::vector<Pose2D>& truth) {
  Eigen::Vector2d me = Eigen::Vector2d::Zero(), mt = Eigen::Vector2d::Zero();
  for (std::size_t k = 0; k < est.size(); ++k) {
    me += Eigen::Vector2d(est[k].x, est[k].y);
    mt += Eigen::Vector2d(truth[k].x, truth[k].y);
  }
  me /= static_cast<double>(est.size());
  mt /= static_cast<double>(est.size());
  double sc = 0.0, ss = 0.0;
  for (std::size_t k = 0; k < est.size(); ++k) {
    const Eigen::Vector2d a = Eigen::Vector2d(est[k].x, est[k].y) - me;
    const Eigen::Vector2d b = Eigen::Vector2d(truth[k].x, truth[k].y) - mt;
    sc += a.dot(b);
    ss += a.x() * b.y() - a.y() * b.x();
  }
  const double th = std::atan2(ss, sc), c = std::cos(th), sn = std::sin(th);
  std::vector<double> e;
  for (std::size_t k = 0; k < est.size(); ++k) {
    const Eigen::Vector2d a = Eigen::Vector2d(est[k].x, est[k].y) - me;
    const Eigen::Vector2d r(c * a.x() - sn * a.y() + mt.x(), sn * a.x() + c * a.y() + mt.y());
    e.push_back((r - Eigen::Vector2d(truth[k].x, truth[k].y)).norm());
  }
  return e;
}

// The numbers of each line of a table the commands write (`stamp x y theta`, `index x y
// theta`), a row a line.
inline std::vector<std::vector<double>> read_table(const std::filesystem::path& p) {
  std::vector<std::vector<double>> rows;
  std::ifstream in(p);
  for (std::string line; std::getline(in, line);) {
    std::istringstream f(line);
    std::vector<double> row;
    for (double v; f >> v;) row.push_back(v);
    rows.push_back(row);
  }
  return rows;
}

/// The file's bytes ("" when it cannot be read).
inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// How a command run_cli ran ended: its exit code (-1 when it did not exit) and standard error.
struct Output {
  int code = -1;
  std::string err;
};

/// Runs `env` NLOCSM_CLI `args` through the shell (`env` a prefix such as "env -i "), standard
/// error captured in dir/stderr.txt (a file: no progress bar).
inline Output run_cli(const std::filesystem::path& dir, const std::string& args,
                      const std::string& env = "") {
  const std::filesystem::path err = dir / "stderr.txt";
  const std::string cmd = env + std::string(NLOCSM_CLI) + " " + args + " 2>" + err.string();
  const int status = std::system(cmd.c_str());
  Output o;
  o.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  o.err = slurp(err);
  return o;
}

inline std::filesystem::path shared_cases_dir() {
  return std::filesystem::path(NLOCSM_SHARED_DIR) / "cases";
}

}  // namespace nlocsm::testing
