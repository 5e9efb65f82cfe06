#pragma once
// A map as nav_msgs/OccupancyGrid carries it (ROS 1 and ROS 2): cells -1 (unknown) or 0..100.

#include <cstdint>
#include <vector>

namespace nlocsm_node {

struct OccupancyGrid {
  int width = 0;
  int height = 0;
  double resolution = 0.05;  ///< metres per cell
  double origin_x = 0.0;     ///< the corner of cell (0, 0), map frame (no rotation)
  double origin_y = 0.0;
  /// Row-major from the bottom row (row 0 at origin_y), as OccupancyGrid: -1 where no scan has
  /// been (probability exactly 0.5), else round(100 p).
  std::vector<std::int8_t> cells;
  bool empty() const { return cells.empty(); }
};

}  // namespace nlocsm_node
