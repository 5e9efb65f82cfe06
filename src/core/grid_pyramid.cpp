#include "nlocsm/grid_pyramid.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace nlocsm {

GridLevel::GridLevel(const ProbabilityGrid& full, int factor)
    : factor_(factor), cell_size_(full.resolution() * factor), origin_(full.origin()) {
  if (factor < 1)
    throw std::invalid_argument("pool factor must be >= 1, got " + std::to_string(factor));
  width_ = (full.width() + factor - 1) / factor;
  height_ = (full.height() + factor - 1) / factor;
  stride_ = width_ + 2 * kPad;
  cells_.assign(static_cast<std::size_t>(stride_) * (height_ + 2 * kPad), 0);
  const auto raw = full.raw_cells();
  for (int j = 0; j < full.height(); ++j) {
    const std::uint8_t* src = raw.data() + static_cast<std::size_t>(j) * full.width();
    std::uint8_t* dst =
        cells_.data() + static_cast<std::size_t>(j / factor + kPad) * stride_ + kPad;
    for (int i = 0; i < full.width(); ++i) {
      std::uint8_t& d = dst[i / factor];
      d = std::max(d, src[i]);
    }
  }
  peak_ = *std::max_element(cells_.begin(), cells_.end());
}

void GridLevel::sharpen(double exponent) {
  if (!(exponent > 0.0)) throw std::invalid_argument("cell exponent must be positive");
  std::uint8_t lut[256];
  for (int v = 0; v < 256; ++v) {
    lut[v] = static_cast<std::uint8_t>(std::lround(255.0 * std::pow(v / 255.0, exponent)));
  }
  for (auto& c : cells_) c = lut[c];
  peak_ = lut[peak_];
}

GridPyramid::GridPyramid(const ProbabilityGrid& full, int pool_factor, double cell_exponent) {
  if (pool_factor < 1)
    throw std::invalid_argument("pool factor must be >= 1, got " + std::to_string(pool_factor));
  for (int f = 1; f < pool_factor; f *= 2) levels_.emplace_back(full, f);
  levels_.emplace_back(full, pool_factor);
  if (cell_exponent != 1.0) {
    for (auto& level : levels_) level.sharpen(cell_exponent);
  }
}

}  // namespace nlocsm
