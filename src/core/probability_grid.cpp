#include "nlocsm/probability_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace nlocsm {
namespace {

void check_geometry(double resolution, const Eigen::Vector2d& origin, int width, int height) {
  if (!std::isfinite(resolution) || resolution <= 0.0) {
    throw std::invalid_argument("grid resolution must be a positive number, got " +
                                std::to_string(resolution));
  }
  // The matching kernels compute in float: finer cells overflow the gradients (1 / cell) and
  // the Hessian, coarser ones the pooled levels' cell sizes and the cell centres.
  if (resolution < 1e-6 || resolution > 1e6) {
    throw std::invalid_argument("grid resolution must be in [1e-6, 1e6] m, got " +
                                std::to_string(resolution));
  }
  if (!origin.allFinite()) throw std::invalid_argument("grid origin must be finite");
  if (width <= 0 || height <= 0) {
    throw std::invalid_argument("grid size must be positive, got " + std::to_string(width) + "x" +
                                std::to_string(height));
  }
  // Keeps cell indices of points within the map and its surroundings well inside int range.
  constexpr long long kMaxCells = 1LL << 28;
  if (static_cast<long long>(width) * height > kMaxCells) {
    throw std::invalid_argument("grid of " + std::to_string(width) + "x" + std::to_string(height) +
                                " cells is larger than supported (2^28 cells)");
  }
}

}  // namespace

std::uint8_t probability_to_cell(double p) {
  if (!(p > 0.0)) return 0;  // also NaN
  if (p >= 1.0) return 255;
  return static_cast<std::uint8_t>(std::lround(p * ProbabilityGrid::kCellScale));
}

ProbabilityGrid::ProbabilityGrid(double resolution, Eigen::Vector2d origin, int width, int height,
                                 double fill)
    : resolution_(resolution), origin_(origin), width_(width), height_(height) {
  check_geometry(resolution, origin, width, height);
  cells_.assign(static_cast<std::size_t>(width) * height, probability_to_cell(fill));
}

ProbabilityGrid::ProbabilityGrid(double resolution, Eigen::Vector2d origin, int width, int height,
                                 std::vector<std::uint8_t> cells)
    : resolution_(resolution),
      origin_(origin),
      width_(width),
      height_(height),
      cells_(std::move(cells)) {
  check_geometry(resolution, origin, width, height);
  if (cells_.size() != static_cast<std::size_t>(width) * height) {
    throw std::invalid_argument("grid needs " + std::to_string(width * height) + " cells, got " +
                                std::to_string(cells_.size()));
  }
}

std::optional<CellIndex> ProbabilityGrid::world_to_cell(const Eigen::Vector2d& p) const {
  const double u = (p.x() - origin_.x()) / resolution_;
  const double v = (p.y() - origin_.y()) / resolution_;
  if (!(u >= 0.0 && v >= 0.0 && u < width_ && v < height_)) return std::nullopt;  // NaN too
  CellIndex c{static_cast<int>(u), static_cast<int>(v)};
  if (!contains(c)) return std::nullopt;  // u just below width rounding up
  return c;
}

Eigen::Vector2d ProbabilityGrid::cell_center(const CellIndex& c) const {
  return origin_ + resolution_ * Eigen::Vector2d(c.i + 0.5, c.j + 0.5);
}

void ProbabilityGrid::set_probability(const CellIndex& c, double p) {
  if (!contains(c)) return;
  cells_[static_cast<std::size_t>(c.j) * width_ + c.i] = probability_to_cell(p);
}

ProbabilityGrid ProbabilityGrid::submap(const CellIndex& lo, int width, int height) const {
  const int i0 = std::max(0, lo.i), j0 = std::max(0, lo.j);
  const int i1 = std::min(width_, lo.i + width), j1 = std::min(height_, lo.j + height);
  if (i1 <= i0 || j1 <= j0) throw std::invalid_argument("submap outside the map");
  std::vector<std::uint8_t> cells;
  cells.reserve(static_cast<std::size_t>(i1 - i0) * (j1 - j0));
  for (int j = j0; j < j1; ++j) {
    for (int i = i0; i < i1; ++i) cells.push_back(raw({i, j}));
  }
  return ProbabilityGrid(resolution_, origin_ + resolution_ * Eigen::Vector2d(i0, j0), i1 - i0,
                         j1 - j0, std::move(cells));
}

}  // namespace nlocsm
