#pragma once
// What a SLAM session leaves for the next one: the configuration, the graph's nodes and edges
// with their optimised poses, each node's points and each submap's cells. Plain data; the file
// format (versioned, checksummed) is io::write_slam_state / io::read_slam_state.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "nlocsm/point_scan.hpp"
#include "nlocsm/pose2d.hpp"
#include "nlocsm/slam/pose_graph.hpp"
#include "nlocsm/slam/slam_config.hpp"

namespace nlocsm::slam {

struct SlamState {
  struct Node {
    std::int64_t id = 0;
    double stamp = 0.0;
    Pose2D pose;  ///< optimised robot pose, map frame
    PointScan robot_points;
    std::vector<int> submaps;  ///< ids of the submaps it went into
  };
  struct Submap {
    int id = 0;
    Pose2D pose;    ///< optimised pose of its frame, map frame
    Pose2D anchor;  ///< its frame in the coordinates of its cells (the front end's then)
    std::int64_t first_node = -1, last_node = -1;
    int scans = 0;
    Eigen::Vector2d origin = Eigen::Vector2d::Zero();  ///< of cell (0, 0), cells' coordinates
    int width = 0, height = 0;
    std::vector<std::uint8_t> cells;  ///< row-major, row 0 at the bottom, 0 = unobserved
  };
  /// An edge between graph vertices: nodes[0..N) are vertices 0..N-1, submaps[k] is N + k.
  struct Edge {
    int from = 0, to = 0;
    Pose2D relative;
    Eigen::Matrix3d information = Eigen::Matrix3d::Identity();
    EdgeKind kind = EdgeKind::kFrontEnd;
    bool robust = false;
  };

  SlamConfig config;
  Pose2D laser_mount;
  std::vector<Node> nodes;  ///< by id
  std::vector<Submap> submaps;  ///< by id
  std::vector<Edge> edges;
  std::int64_t next_node_id = 0;
  int next_submap_id = 0;
  /// The robot's last pose, map frame: a resumed run starts there.
  Pose2D last_pose;
  double last_stamp = 0.0;
  std::size_t scans = 0;  ///< scans the sessions so far were given
};

/// Empty when the state is consistent (ids ordered and unique, edges within the vertices,
/// cells matching their size, finite numbers, a valid config), else what is wrong. A loaded
/// state is checked with it before anything uses it.
std::optional<std::string> validate(const SlamState& state);

}  // namespace nlocsm::slam
