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

GridLevel::GridLevel(int factor, double cell_size, const Eigen::Vector2d& origin, int width,
                     int height)
    : factor_(factor), cell_size_(cell_size), origin_(origin), width_(width), height_(height) {
  if (factor < 1 || !(cell_size > 0.0) || width < 1 || height < 1) {
    throw std::invalid_argument("a grid level needs a factor >= 1, a positive cell size and size");
  }
  stride_ = width_ + 2 * kPad;
  cells_.assign(static_cast<std::size_t>(stride_) * (height_ + 2 * kPad), 0);
}

void GridLevel::repool(const GridLevel& full, int i, int j) {
  const int i0 = i * factor_, j0 = j * factor_;
  const int i1 = std::min(i0 + factor_, full.width()), j1 = std::min(j0 + factor_, full.height());
  std::uint8_t m = 0;
  for (int v = j0; v < j1; ++v) {
    const std::uint8_t* row = full.cell_ptr(0, v);
    for (int u = i0; u < i1; ++u) m = std::max(m, row[u]);
  }
  set(i, j, m);
}

void GridLevel::paste(const GridLevel& from, int di, int dj) {
  if (di < 0 || dj < 0 || di + from.width_ > width_ || dj + from.height_ > height_)
    throw std::invalid_argument("paste: the source does not fit at the offset");
  for (int j = 0; j < from.height_; ++j) {
    std::copy_n(from.cell_ptr(0, j), from.width_,
                cells_.data() + static_cast<std::size_t>(j + dj + kPad) * stride_ + (di + kPad));
  }
  peak_ = std::max(peak_, from.peak_);
}

std::array<std::uint8_t, 256> sharpen_table(double exponent) {
  if (!(exponent > 0.0)) throw std::invalid_argument("cell exponent must be positive");
  std::array<std::uint8_t, 256> lut{};
  for (int v = 0; v < 256; ++v) {
    lut[static_cast<std::size_t>(v)] =
        static_cast<std::uint8_t>(std::lround(255.0 * std::pow(v / 255.0, exponent)));
  }
  return lut;
}

void GridLevel::sharpen(double exponent) {
  const auto lut = sharpen_table(exponent);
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
