#pragma once
// Max-pooled copies of a probability grid (the paper's down-sampling with factor SR), stored with
// a zero border so the search and interpolation kernels read neighbours without bounds checks.

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "nlocsm/probability_grid.hpp"

namespace nlocsm {

/// round(255 (v / 255)^exponent) for every 8-bit cell value v: the cell exponent's table, shared
/// by GridLevel::sharpen and maps updated cell by cell (slam::Submap). Exponent > 0.
std::array<std::uint8_t, 256> sharpen_table(double exponent);

/// One resolution level: cell (I, J) holds the max of the factor x factor block of full-resolution
/// cells starting at (I*factor, J*factor), clipped to the map. Same origin as the full grid.
class GridLevel {
 public:
  /// Border width in cells on every side: covers +-16 cell offsets of the correlative search
  /// plus its 16-byte row reads and the +1 neighbour of bilinear interpolation.
  static constexpr int kPad = 64;

  GridLevel() = default;
  GridLevel(const ProbabilityGrid& full, int factor);
  /// All cells 0: `width` x `height` cells of `cell_size`, pooling `factor` full cells a side.
  GridLevel(int factor, double cell_size, const Eigen::Vector2d& origin, int width, int height);

  int factor() const { return factor_; }
  /// Replaces every cell value v by p = (v / 255)^exponent (as 8 bits); max pooling commutes with
  /// this monotone map.
  void sharpen(double exponent);
  double cell_size() const { return cell_size_; }
  double inv_cell_size() const { return 1.0 / cell_size_; }
  const Eigen::Vector2d& origin() const { return origin_; }
  int width() const { return width_; }
  int height() const { return height_; }
  int stride() const { return stride_; }
  /// Bytes of the cells, border included.
  std::size_t memory_bytes() const { return cells_.capacity(); }
  /// Largest cell value as a probability (of a level that set() changes: the largest ever set).
  float peak() const { return static_cast<float>(peak_) / ProbabilityGrid::kCellScale; }

  /// Cell (i, j) of the level, which must hold it (0 <= i < width, 0 <= j < height).
  void set(int i, int j, std::uint8_t v) {
    cells_[static_cast<std::size_t>(j + kPad) * stride_ + (i + kPad)] = v;
    if (v > peak_) peak_ = v;
  }
  /// Pooled cell (i, j) again: the max of `full`'s factor x factor block (clipped to `full`).
  void repool(const GridLevel& full, int i, int j);
  /// Copies every cell of `from` to (i + di, j + dj), which must lie in this level; for a grid
  /// that grew by whole cells of this level.
  void paste(const GridLevel& from, int di, int dj);

  /// Pointer to cell (i, j); valid for -kPad <= i < width + kPad, same for j.
  const std::uint8_t* cell_ptr(int i, int j) const {
    return cells_.data() + static_cast<std::ptrdiff_t>(j + kPad) * stride_ + (i + kPad);
  }
  /// The largest of cells (i..i+1, j..j+1), the zero border past the edges: one cell of a 2 x 2
  /// max pool. Valid for -kPad <= i, j and i, j < width, height + kPad - 1.
  std::uint8_t max_2x2(int i, int j) const {
    const std::uint8_t* r0 = cell_ptr(i, j);
    const std::uint8_t* r1 = cell_ptr(i, j + 1);
    return std::max(std::max(r0[0], r0[1]), std::max(r1[0], r1[1]));
  }
  /// Bounds-checked read; 0 outside the map.
  std::uint8_t at(int i, int j) const {
    return (i >= 0 && j >= 0 && i < width_ && j < height_) ? *cell_ptr(i, j) : 0;
  }

 private:
  int factor_ = 1;
  double cell_size_ = 1.0;
  Eigen::Vector2d origin_ = Eigen::Vector2d::Zero();
  int width_ = 0;
  int height_ = 0;
  int stride_ = 0;
  std::uint8_t peak_ = 0;
  std::vector<std::uint8_t> cells_;
};

/// Levels for the factors 1, 2, 4, ... below `pool_factor`, and `pool_factor` itself, with cells
/// raised to `cell_exponent` (1 keeps the probabilities).
class GridPyramid {
 public:
  GridPyramid() = default;
  GridPyramid(const ProbabilityGrid& full, int pool_factor, double cell_exponent = 1.0);

  const GridLevel& finest() const { return levels_.front(); }
  const GridLevel& coarsest() const { return levels_.back(); }
  /// Finest first.
  const std::vector<GridLevel>& levels() const { return levels_; }

 private:
  std::vector<GridLevel> levels_;
};

}  // namespace nlocsm
