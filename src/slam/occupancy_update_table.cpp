#include "nlocsm/slam/occupancy_update_table.hpp"

#include <algorithm>
#include <cmath>

namespace nlocsm::slam {
namespace {

double logit(double p) {
  return std::log(p / (1.0 - p));
}

}  // namespace

OccupancyUpdateTable::OccupancyUpdateTable(const GridConfig& c) {
  const double lo = logit(c.min_probability), hi = logit(c.max_probability);
  auto update = [&](int cell, double by) {
    // Cell 0 is unobserved: p = 0.5. Cells 255 and 1..254 as their probability; the ends are
    // pulled in so that the logit is finite.
    const double p = cell == 0 ? 0.5 : std::clamp(cell / 255.0, 0.5 / 255.0, 254.5 / 255.0);
    const double l = std::clamp(logit(p) + by, lo, hi);
    const long v = std::lround(255.0 / (1.0 + std::exp(-l)));
    return static_cast<std::uint8_t>(std::clamp(v, 1L, 255L));
  };
  for (int v = 0; v < 256; ++v) {
    hit_[static_cast<std::size_t>(v)] = update(v, logit(c.hit_probability));
    miss_[static_cast<std::size_t>(v)] = update(v, logit(c.miss_probability));
  }
}

}  // namespace nlocsm::slam
