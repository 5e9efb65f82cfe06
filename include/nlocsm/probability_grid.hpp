#pragma once
// An occupancy probability grid: square cells holding P(occupied) in [0, 1] as 8-bit values.
//
// Cell (i, j) covers world [ox + i*res, ox + (i+1)*res) x [oy + j*res, oy + (j+1)*res); j = 0 is
// the bottom row. Probabilities are stored as round(p * 255): exact for map_server PGM maps and
// the same 8-bit cells the accelerator holds in its local memory.

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include <Eigen/Core>

namespace nlocsm {

struct CellIndex {
  int i = 0;
  int j = 0;
  bool operator==(const CellIndex&) const = default;
};

class ProbabilityGrid {
 public:
  static constexpr float kCellScale = 255.0f;

  ProbabilityGrid() = default;
  /// All cells set to `fill` (clamped to [0, 1]). Throws std::invalid_argument on a resolution
  /// outside [1e-6, 1e6] m (or not finite), a non-finite origin or a non-positive size.
  ProbabilityGrid(double resolution, Eigen::Vector2d origin, int width, int height,
                  double fill = 0.0);
  /// From 8-bit cells (row-major, row 0 at the bottom); throws on a size mismatch.
  ProbabilityGrid(double resolution, Eigen::Vector2d origin, int width, int height,
                  std::vector<std::uint8_t> cells);

  double resolution() const { return resolution_; }
  const Eigen::Vector2d& origin() const { return origin_; }
  int width() const { return width_; }
  int height() const { return height_; }
  bool empty() const { return cells_.empty(); }

  bool contains(const CellIndex& c) const {
    return c.i >= 0 && c.j >= 0 && c.i < width_ && c.j < height_;
  }
  /// Cell containing a world point; nullopt outside the map or for non-finite input.
  std::optional<CellIndex> world_to_cell(const Eigen::Vector2d& p) const;
  Eigen::Vector2d cell_center(const CellIndex& c) const;

  /// Probability of a cell; 0 outside the map (the one out-of-map rule of the project).
  float probability(const CellIndex& c) const {
    return contains(c) ? static_cast<float>(raw(c)) / kCellScale : 0.0f;
  }
  std::uint8_t raw(const CellIndex& c) const {
    return cells_[static_cast<std::size_t>(c.j) * width_ + c.i];
  }
  /// Sets a cell (p clamped to [0, 1], NaN read as 0); ignored outside the map.
  void set_probability(const CellIndex& c, double p);
  std::span<const std::uint8_t> raw_cells() const { return cells_; }
  /// The cells [lo, lo + size) clipped to the map, with the matching origin; throws
  /// std::invalid_argument when nothing is left.
  ProbabilityGrid submap(const CellIndex& lo, int width, int height) const;

 private:
  double resolution_ = 0.05;
  Eigen::Vector2d origin_ = Eigen::Vector2d::Zero();
  int width_ = 0;
  int height_ = 0;
  std::vector<std::uint8_t> cells_;
};

/// Quantises a probability to the 8-bit cell value (clamped, NaN -> 0).
std::uint8_t probability_to_cell(double p);

}  // namespace nlocsm
