#pragma once
// Occupancy updates on 8-bit cells (round(255 p), 0 = never observed), as Cartographer does on
// its 16-bit ones: a hit multiplies the odds p / (1 - p) by those of hit_probability, a miss by
// those of miss_probability, clamped to [min_probability, max_probability]; two 256-entry
// tables hold the result for every cell value, so an update is one lookup.

#include <array>
#include <cstdint>

#include "nlocsm/slam/slam_config.hpp"

namespace nlocsm::slam {

class OccupancyUpdateTable {
 public:
  explicit OccupancyUpdateTable(const GridConfig& config);

  /// The cell after a hit / a miss; never 0 (an observed cell stays distinct from unobserved).
  std::uint8_t hit(std::uint8_t cell) const { return hit_[cell]; }
  std::uint8_t miss(std::uint8_t cell) const { return miss_[cell]; }

 private:
  std::array<std::uint8_t, 256> hit_{}, miss_{};
};

}  // namespace nlocsm::slam
