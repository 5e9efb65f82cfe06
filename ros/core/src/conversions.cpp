#include "conversions.hpp"

#include <algorithm>
#include <cstdint>
#include <vector>

#include "nlocsm/point_scan.hpp"
#include "nlocsm/rosbag/laser_scan_rules.hpp"

namespace nlocsm_node {

nlocsm::slam::SlamScan to_slam_scan(const RangeScan& scan, const nlocsm::slam::RangeConfig& range,
                                    const std::optional<Pose>& odometry) {
  nlocsm::slam::SlamScan out;
  out.stamp = scan.stamp.seconds();
  out.points = nlocsm::bag::laser_scan_points(scan, range);
  if (odometry) out.odometry = to_pose2d(*odometry);
  return out;
}

OccupancyGrid to_occupancy_grid(const nlocsm::ProbabilityGrid& grid) {
  OccupancyGrid out;
  if (grid.empty()) return out;
  out.width = grid.width();
  out.height = grid.height();
  out.resolution = grid.resolution();
  out.origin_x = grid.origin().x();
  out.origin_y = grid.origin().y();
  // Both are row-major from the bottom row: a lookup table over the 256 cell values.
  const std::uint8_t unknown = nlocsm::probability_to_cell(0.5);
  std::int8_t table[256];
  for (int v = 0; v < 256; ++v) {
    table[v] = v == unknown ? std::int8_t{-1}
                            : static_cast<std::int8_t>((v * 100 + 127) / 255);  // round(100 v/255)
  }
  const auto cells = grid.raw_cells();
  out.cells.resize(cells.size());
  for (std::size_t k = 0; k < cells.size(); ++k) out.cells[k] = table[cells[k]];
  return out;
}

}  // namespace nlocsm_node
