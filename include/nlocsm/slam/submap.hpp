#pragma once
// A submap: an occupancy grid that scans are inserted into (hits and ray-cast misses, each cell
// changed at most once per scan, a hit winning over misses), which grows as the robot explores,
// and the levels the scan matcher reads, kept up to date cell by cell: the full-resolution
// probabilities (which are the grid itself, 8 bits a cell), the same raised to the matcher's
// cell exponent, and their max-pooled levels, of which only the blocks a scan changed are pooled
// again (each level from the one below it where the factors double: four reads a block).

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "nlocsm/grid_pyramid.hpp"
#include "nlocsm/match_config.hpp"
#include "nlocsm/probability_grid.hpp"
#include "nlocsm/scan_matcher.hpp"
#include "nlocsm/slam/occupancy_update_table.hpp"

namespace nlocsm::slam {

class Submap {
 public:
  /// A grid larger than this (2^30 cells, about 1.6 km a side at 5 cm) is refused: growing to
  /// it throws std::length_error.
  static constexpr double kMaxCells = 1073741824.0;

  /// kMatchable keeps the matcher's levels; kMapOnly only the probabilities (a map to render).
  enum class Levels { kMatchable, kMapOnly };

  /// Cells of `grid.resolution_m`; levels as `match` wants them (pool factor, cell exponent).
  /// `table` must outlive the submap.
  Submap(const GridConfig& grid, const MatchConfig& match, const OccupancyUpdateTable& table,
         Levels levels = Levels::kMatchable);

  /// Makes the grid cover [lo, hi] (world) without margin, so that inserting scans inside it
  /// never grows it; for a map whose extent is known beforehand.
  void reserve(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi);

  /// One scan: the sensor at `origin`, `hits` the world points of its returns. Non-finite points
  /// are skipped.
  void insert(const Eigen::Vector2d& origin, std::span<const Eigen::Vector2d> hits);

  /// Crops the grid to its observed cells (the margins a growing grid keeps are empty) and
  /// rebuilds the levels from them: for a submap that takes no more scans, whose memory then
  /// follows the area it saw. Inserting still works (the grid grows again).
  void shrink_to_observed();

  /// A submap from saved cells (as cells() gives them: row-major, row 0 at the bottom, 0 =
  /// never observed) with `scans` scans; the levels are rebuilt. Throws std::invalid_argument on
  /// a size mismatch or a non-finite origin.
  static Submap from_cells(const GridConfig& grid, const MatchConfig& match,
                           const OccupancyUpdateTable& table, const Eigen::Vector2d& origin,
                           int width, int height, std::span<const std::uint8_t> cells, int scans);
  /// The cells of the full-resolution grid, row-major, row 0 at the bottom (0 = unobserved).
  std::vector<std::uint8_t> cells() const;
  double resolution() const { return resolution_; }
  /// Bytes of its grids.
  std::size_t memory_bytes() const;

  bool empty() const { return scans_ == 0; }
  int scans() const { return scans_; }
  /// For ScanMatcher::match (kMatchable only); valid until the next insert.
  MatchMap match_map() const { return {levels_, &probabilities_}; }
  /// The probabilities as a map (unobserved cells 0.5); an empty submap gives an empty grid.
  ProbabilityGrid probability_grid() const;
  /// World position of cell (0, 0)'s lower-left corner, and the grid's centre.
  const Eigen::Vector2d& origin() const { return origin_; }
  Eigen::Vector2d centre() const {
    return origin_ + 0.5 * resolution_ * Eigen::Vector2d(width_, height_);
  }
  /// Cells of the full-resolution grid (for tests and statistics).
  int width() const { return width_; }
  int height() const { return height_; }
  /// Times the grid was enlarged (each a copy of every cell).
  int growths() const { return growths_; }

 private:
  struct Cell {
    int i, j;
    bool changed;  // false: a hit on a cell already at the maximum (marked only)
  };

  /// Makes the grid hold [lo, hi] (world), with `margin` to spare on the sides that overflow.
  void ensure_contains(Eigen::Vector2d lo, Eigen::Vector2d hi, double margin);
  /// Replaces the grid by `probabilities` and computes every level from it.
  void reset(GridLevel probabilities);
  /// Empty levels (and their marks) for the grid's size: factors 1, 2, 4, ..., pool factor.
  void make_levels();
  void finish_scan();
  bool marked(std::size_t c) const { return (marks_[c >> 6] >> (c & 63)) & 1u; }
  void flip_mark(std::size_t c) { marks_[c >> 6] ^= std::uint64_t{1} << (c & 63); }

  const OccupancyUpdateTable* table_;
  double resolution_;
  int pool_factor_;
  bool matchable_;
  std::array<std::uint8_t, 256> sharpen_;
  Eigen::Vector2d origin_ = Eigen::Vector2d::Zero();  // world position of cell (0, 0)'s corner
  int width_ = 0, height_ = 0;
  int scans_ = 0;
  int growths_ = 0;
  GridLevel probabilities_;           // the grid: factor 1, 0 = never observed
  std::vector<std::uint64_t> marks_;  // one bit a cell: changed by the current scan
  std::vector<Cell> changed_;         // the marked cells
  std::vector<GridLevel> levels_;     // factors 1, 2, 4, ..., pool factor; sharpened cells
  // Per pooled level (levels_[1..]): marks and list of the blocks the current scan changed.
  std::vector<std::vector<std::uint8_t>> pooled_mark_;
  std::vector<std::vector<Cell>> touched_;
};

}  // namespace nlocsm::slam
