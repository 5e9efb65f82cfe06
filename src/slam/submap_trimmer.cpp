#include "nlocsm/slam/submap_trimmer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

namespace nlocsm::slam {

std::vector<Eigen::Vector2f> coverage_points(const Submap& submap, double cell_m) {
  std::vector<Eigen::Vector2f> out;
  if (submap.width() == 0) return out;
  const GridLevel& cells = *submap.match_map().probabilities;
  const double res = submap.resolution();
  const int b = std::max(1, static_cast<int>(std::lround(cell_m / res)));
  for (int j0 = 0; j0 < submap.height(); j0 += b) {
    for (int i0 = 0; i0 < submap.width(); i0 += b) {
      bool seen = false;
      for (int j = j0; j < std::min(j0 + b, submap.height()) && !seen; ++j) {
        const std::uint8_t* row = cells.cell_ptr(0, j);
        for (int i = i0; i < std::min(i0 + b, submap.width()); ++i) {
          if (row[i]) {
            seen = true;
            break;
          }
        }
      }
      if (seen) {
        const Eigen::Vector2d c = submap.origin() + res * Eigen::Vector2d(i0 + 0.5 * b, j0 + 0.5 * b);
        out.emplace_back(static_cast<float>(c.x()), static_cast<float>(c.y()));
      }
    }
  }
  return out;
}

std::vector<int> submaps_to_trim(std::span<const TrimmerSubmap> finished,
                                 const TrimmingConfig& config) {
  std::unordered_map<std::int64_t, int> covered;  // cell -> submaps counted there
  std::vector<int> trim;
  const double inv = 1.0 / config.cell_m;
  for (auto it = finished.rbegin(); it != finished.rend(); ++it) {  // newest first
    int fresh = 0;
    const double c = std::cos(it->to_map.theta), s = std::sin(it->to_map.theta);
    for (const Eigen::Vector2f& p : *it->coverage) {
      const double x = it->to_map.x + c * p.x() - s * p.y();
      const double y = it->to_map.y + s * p.x() + c * p.y();
      const auto cx = static_cast<std::int64_t>(std::floor(x * inv));
      const auto cy = static_cast<std::int64_t>(std::floor(y * inv));
      int& n = covered[(cx << 32) ^ (cy & 0xffffffff)];
      if (n < config.fresh_submaps) {
        ++n;
        ++fresh;
      }
    }
    if (fresh < config.min_fresh_cells) trim.push_back(it->id);
  }
  std::sort(trim.begin(), trim.end());
  return trim;
}

}  // namespace nlocsm::slam
