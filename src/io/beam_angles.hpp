#pragma once
// Shared by the readers of laser scans (Carmen logs, scans.jsonl lines).

#include <cmath>
#include <cstddef>

namespace nlocsm::io {

/// Whether every beam angle angle_min + k * angle_increment, k < count, is finite: two finite
/// numbers can still overflow (a resolution of 1e308), and a reader refuses such a scan.
inline bool beam_angles_finite(double angle_min, double angle_increment, std::size_t count) {
  return count == 0 ||
         std::isfinite(angle_min + static_cast<double>(count - 1) * angle_increment);
}

}  // namespace nlocsm::io
