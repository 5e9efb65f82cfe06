// The per-scan records of a SLAM session: every scan keeps its place relative to the nearer of
// the nodes before and after it, so that moving the nodes moves the scans with them.

#include "nlocsm/slam/trajectory_store.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>

#include "test_support.hpp"

namespace nlocsm::slam {
namespace {

// The records keep 32-bit floats relative to a node a few metres away at most: 1e-6 m.
constexpr double kFloatTolerance = 1e-5;

void expect_near(const Pose2D& a, const Pose2D& b, double tol = kFloatTolerance) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(normalize_angle(a.theta - b.theta), 0.0, tol);
}

TEST(TrajectoryStore, NodesAtTheirPosesGiveTheFrontEndsTrajectory) {
  TrajectoryStore store;
  std::vector<Pose2D> fe;
  std::map<std::int64_t, Pose2D> node_fe;
  std::int64_t next = 0;
  for (int k = 0; k < 50; ++k) {
    fe.push_back({0.1 * k, 0.02 * k, 0.01 * k});
    const bool node = k % 7 == 3;
    store.add(100.0 + k, fe.back(), node ? std::optional<std::int64_t>(next) : std::nullopt);
    if (node) node_fe[next++] = fe.back();
  }
  ASSERT_EQ(store.size(), fe.size());
  // Before the first node (scans 0-2) the pose is the front end's own; every later scan hangs
  // from a node.
  EXPECT_EQ(store.anchor(0), 0);  // the first node was nearer than nothing
  const auto poses = store.poses([&](std::int64_t id) { return node_fe.at(id); });
  for (std::size_t k = 0; k < fe.size(); ++k) {
    SCOPED_TRACE(k);
    expect_near(poses[k], fe[k]);
    EXPECT_EQ(store.stamp(k), 100.0 + static_cast<double>(k));
  }
}

TEST(TrajectoryStore, ScansHangFromTheNearerNodeAndMoveWithIt) {
  TrajectoryStore store;
  // Nodes at x = 0 and x = 1; scans at 0.2 (nearer the first) and 0.8 (nearer the second).
  store.add(0.0, {0.0, 0.0, 0.0}, 0);
  store.add(1.0, {0.2, 0.0, 0.0}, std::nullopt);
  store.add(2.0, {0.8, 0.0, 0.0}, std::nullopt);
  store.add(3.0, {1.0, 0.0, 0.0}, 1);
  EXPECT_EQ(store.anchor(1), 0);
  EXPECT_EQ(store.anchor(2), 1);
  expect_near(store.relative(2), {-0.2, 0.0, 0.0});
  // The optimiser moves the second node up by 0.5 m and turns it: the scan near it follows it,
  // the scan near the first stays.
  const Pose2D moved{1.0, 0.5, 0.3};
  const auto poses = store.poses([&](std::int64_t id) { return id == 0 ? Pose2D{} : moved; });
  expect_near(poses[1], {0.2, 0.0, 0.0});
  expect_near(poses[2], moved * Pose2D{-0.2, 0.0, 0.0});
  expect_near(poses[3], moved);
}

TEST(TrajectoryStore, RandomRunsKeepEveryScanRelativeToItsNode) {
  const std::uint64_t seed = 20261218;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> step(-0.1, 0.3), turn(-0.1, 0.1), u(0.0, 1.0);
  TrajectoryStore store;
  std::vector<Pose2D> fe;
  std::map<std::int64_t, Pose2D> node_fe, node_opt;
  Pose2D p;
  std::int64_t next = 0;
  for (int k = 0; k < 2000; ++k) {
    p = (p * Pose2D{step(rng), 0.3 * step(rng), turn(rng)}).normalized();
    fe.push_back(p);
    const bool node = u(rng) < 0.2;
    store.add(k, p, node ? std::optional<std::int64_t>(next) : std::nullopt);
    if (node) {
      node_fe[next] = p;
      // The back end's correction of the node: a small rigid change.
      node_opt[next] = (Pose2D{0.01 * u(rng), -0.01 * u(rng), 0.002 * u(rng)} * p).normalized();
      ++next;
    }
  }
  const auto poses = store.poses([&](std::int64_t id) { return node_opt.at(id); });
  for (std::size_t k = 0; k < fe.size(); ++k) {
    const std::int64_t a = store.anchor(k);
    if (a < 0) continue;
    // The optimised scan is where the front end had it relative to its node.
    const Pose2D want = node_opt.at(a) * (node_fe.at(a).inverse() * fe[k]);
    expect_near(poses[k], want);
  }
  EXPECT_EQ(store.memory_bytes(), fe.size() * 24);
}

}  // namespace
}  // namespace nlocsm::slam
