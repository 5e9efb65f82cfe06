#include "conversions.hpp"

#include <algorithm>
#include <cstdint>
#include <vector>

#include "nlocsm/point_scan.hpp"
#include "nlocsm/rosbag/laser_scan_rules.hpp"

namespace nlocsm_node {

nlocsm::bag::LaserScanMessage to_laser_scan_message(const RangeScan& scan) {
  nlocsm::bag::LaserScanMessage m;
  m.frame_id = scan.frame_id;
  m.angle_min = scan.angle_min;
  m.angle_max = scan.angle_max;
  m.angle_increment = scan.angle_increment;
  m.range_min = scan.range_min;
  m.range_max = scan.range_max;
  m.ranges = scan.ranges;
  return m;
}

nlocsm::slam::SlamScan to_slam_scan(const RangeScan& scan, const nlocsm::slam::RangeConfig& range,
                                    const std::optional<Pose>& odometry) {
  std::vector<double> scratch;
  nlocsm::slam::SlamScan out;
  out.stamp = scan.stamp;
  out.points = nlocsm::bag::laser_scan_points(to_laser_scan_message(scan), range, scratch);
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
