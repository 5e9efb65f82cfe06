#include "nlocsm/slam/submap.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <stdexcept>
#include <string>

namespace nlocsm::slam {

Submap::Submap(const GridConfig& grid, const MatchConfig& match, const OccupancyUpdateTable& table,
               Levels levels)
    : table_(&table),
      resolution_(grid.resolution_m),
      pool_factor_(match.pool_factor),
      matchable_(levels == Levels::kMatchable),
      sharpen_(sharpen_table(match.cell_exponent)) {}

void Submap::reserve(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
  if (lo.allFinite() && hi.allFinite()) ensure_contains(lo, hi, 0.0);
}

void Submap::ensure_contains(Eigen::Vector2d lo, Eigen::Vector2d hi, double margin) {
  const Eigen::Vector2d top = origin_ + Eigen::Vector2d(width_, height_) * resolution_;
  if (width_ > 0 && (lo.array() >= origin_.array()).all() && (hi.array() < top.array()).all()) {
    return;
  }
  // The margin goes only to the sides that overflow (all four for a new grid): a robot
  // leaving to the east needs no room in the west.
  for (int a = 0; a < 2; ++a) {
    if (width_ == 0 || lo[a] < origin_[a]) {
      lo[a] -= margin;
    } else {
      lo[a] = origin_[a];
    }
    if (width_ == 0 || hi[a] >= top[a]) {
      hi[a] += margin + resolution_;  // a point on the upper edge needs the cell above it
    } else {
      hi[a] = top[a];
    }
  }
  if (width_ > 0) ++growths_;
  // Keep the cells where they were: shift the origin by whole pool blocks, so that every
  // level's cells move by whole cells too.
  const double block = resolution_ * pool_factor_;
  Eigen::Vector2d new_origin = lo;
  if (width_ > 0) {
    new_origin = origin_ - ((origin_ - lo) / block).array().ceil().matrix() * block;
  }
  const double wd = std::ceil((hi.x() - new_origin.x()) / resolution_);
  const double hd = std::ceil((hi.y() - new_origin.y()) / resolution_);
  if (!(wd * hd <= kMaxCells)) {
    throw std::length_error(
        "submap: " + std::to_string(wd * resolution_) + " m x " + std::to_string(hd * resolution_) +
        " m is more cells than a submap may hold (" + std::to_string(kMaxCells) + ")");
  }
  const int w = static_cast<int>(wd), h = static_cast<int>(hd);
  const int di = static_cast<int>(std::lround((origin_.x() - new_origin.x()) / resolution_));
  const int dj = static_cast<int>(std::lround((origin_.y() - new_origin.y()) / resolution_));

  GridLevel probabilities(1, resolution_, new_origin, w, h);
  if (width_ > 0) probabilities.paste(probabilities_, di, dj);
  probabilities_ = std::move(probabilities);
  marks_.assign((static_cast<std::size_t>(w) * h + 63) / 64, 0);
  origin_ = new_origin;
  width_ = w;
  height_ = h;
  if (!matchable_) return;

  std::vector<GridLevel> old = std::move(levels_);
  make_levels();
  if (old.empty()) return;  // a new submap: every cell unobserved
  // A level whose factor does not divide the shift (a pool factor not a power of two) is
  // pooled again from the finest.
  for (std::size_t k = 0; k < levels_.size(); ++k) {
    const int f = levels_[k].factor();
    if (di % f == 0 && dj % f == 0) {
      levels_[k].paste(old[k], di / f, dj / f);
    } else {
      for (int j = 0; j < levels_[k].height(); ++j) {
        for (int i = 0; i < levels_[k].width(); ++i) levels_[k].repool(levels_[0], i, j);
      }
    }
  }
}

// The scan's changed cells: clear their marks; with levels, set the sharpened level and pool
// the changed blocks again, level by level.
void Submap::finish_scan() {
  for (const Cell& c : changed_) flip_mark(static_cast<std::size_t>(c.j) * width_ + c.i);
  if (!matchable_) {
    changed_.clear();
    return;
  }
  const std::size_t n = levels_.size();
  // Marks the block of level k holding full-resolution cell (i, j).
  auto touch = [this](std::size_t k, int i, int j) {
    const int f = levels_[k].factor();
    const bool power_of_two = (f & (f - 1)) == 0;  // then a shift, not a division
    const int shift = std::countr_zero(static_cast<unsigned>(f));
    const int bi = power_of_two ? i >> shift : i / f, bj = power_of_two ? j >> shift : j / f;
    std::uint8_t& mark = pooled_mark_[k][static_cast<std::size_t>(bj) * levels_[k].width() + bi];
    if (!mark) {
      mark = 1;
      touched_[k].push_back({bi, bj, true});
    }
  };
  for (const Cell& c : changed_) {
    if (!c.changed) continue;
    levels_[0].set(c.i, c.j, sharpen_[*probabilities_.cell_ptr(c.i, c.j)]);
    if (n > 1) touch(1, c.i, c.j);
  }
  changed_.clear();
  for (std::size_t k = 1; k < n; ++k) {
    GridLevel& level = levels_[k];
    const GridLevel& below = levels_[k - 1];
    const bool doubles = level.factor() == 2 * below.factor();
    for (const Cell& c : touched_[k]) {
      const int i = c.i, j = c.j;
      pooled_mark_[k][static_cast<std::size_t>(j) * level.width() + i] = 0;
      if (doubles) {
        level.set(i, j, below.max_2x2(2 * i, 2 * j));
      } else {
        level.repool(levels_[0], i, j);
      }
      if (k + 1 < n) {
        // A block lies inside one block of a level of twice the factor; of another factor it
        // may straddle up to four.
        const int f = level.factor();
        const int i0 = i * f, j0 = j * f;
        touch(k + 1, i0, j0);
        if (levels_[k + 1].factor() != 2 * f) {
          const int i1 = std::min(i0 + f - 1, width_ - 1), j1 = std::min(j0 + f - 1, height_ - 1);
          touch(k + 1, i1, j0);
          touch(k + 1, i0, j1);
          touch(k + 1, i1, j1);
        }
      }
    }
    touched_[k].clear();
  }
}

void Submap::insert(const Eigen::Vector2d& origin, std::span<const Eigen::Vector2d> hits) {
  if (!origin.allFinite()) return;
  Eigen::Vector2d lo = origin, hi = origin;
  for (const auto& p : hits) {
    if (!p.allFinite()) continue;
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  // Room for about ten metres of travel before the next growth.
  ensure_contains(lo, hi, 10.0);
  ++scans_;
  const double inv = 1.0 / resolution_;
  // Continuous cell coordinates (>= 0: the grid holds every point).
  const double ou = (origin.x() - origin_.x()) * inv, ov = (origin.y() - origin_.y()) * inv;
  const std::ptrdiff_t stride = probabilities_.stride();
  auto change = [&](std::size_t c, const std::uint8_t* cell, int i, int j, bool hit) {
    if (marked(c)) return;
    const std::uint8_t next = hit ? table_->hit(*cell) : table_->miss(*cell);
    // A miss that changes nothing (a cell at the minimum) needs no mark, since no hit comes
    // after the misses; a hit is always marked, so that no later ray takes it back.
    if (next == *cell && !hit) return;
    flip_mark(c);
    changed_.push_back({i, j, next != *cell});
    probabilities_.set(i, j, next);
  };
  const std::uint8_t* const base = probabilities_.cell_ptr(0, 0);
  // The grid holds every point, but a point a rounding error below its upper edge can compute
  // to the cell past it: clamp.
  auto cell_i = [&](double u) { return std::min(static_cast<int>(u), width_ - 1); };
  auto cell_j = [&](double v) { return std::min(static_cast<int>(v), height_ - 1); };
  // Hits first, so that a ray crossing another return's cell leaves it a hit.
  for (const auto& p : hits) {
    if (!p.allFinite()) continue;
    const int i = cell_i((p.x() - origin_.x()) * inv);
    const int j = cell_j((p.y() - origin_.y()) * inv);
    change(static_cast<std::size_t>(j) * width_ + i, base + j * stride + i, i, j, true);
  }
  // Misses: every cell a beam crosses before its return (Amanatides-Woo traversal).
  const int i0 = cell_i(ou), j0 = cell_j(ov);
  for (const auto& p : hits) {
    if (!p.allFinite()) continue;
    const double u1 = (p.x() - origin_.x()) * inv, v1 = (p.y() - origin_.y()) * inv;
    const double du = u1 - ou, dv = v1 - ov;
    const int i1 = cell_i(u1), j1 = cell_j(v1);
    const int si = du > 0 ? 1 : -1, sj = dv > 0 ? 1 : -1;
    const double tdu = du != 0 ? std::abs(1.0 / du) : INFINITY;
    const double tdv = dv != 0 ? std::abs(1.0 / dv) : INFINITY;
    double tu = du != 0 ? ((du > 0 ? (i0 + 1 - ou) : (ou - i0)) * tdu) : INFINITY;
    double tv = dv != 0 ? ((dv > 0 ? (j0 + 1 - ov) : (ov - j0)) * tdv) : INFINITY;
    // Rounding may favour one axis; never step past the end cell's row or column, so that the
    // walk stays between the two cells.
    for (int i = i0, j = j0; i != i1 || j != j1;) {
      change(static_cast<std::size_t>(j) * width_ + i, base + j * stride + i, i, j, false);
      if (j == j1 || (i != i1 && tu < tv)) {
        tu += tdu;
        i += si;
      } else {
        tv += tdv;
        j += sj;
      }
    }
  }
  finish_scan();
}

ProbabilityGrid Submap::probability_grid() const {
  if (width_ == 0) return {};
  std::vector<std::uint8_t> cells(static_cast<std::size_t>(width_) * height_);
  const std::uint8_t unknown = probability_to_cell(0.5);
  for (int j = 0; j < height_; ++j) {
    const std::uint8_t* row = probabilities_.cell_ptr(0, j);
    for (int i = 0; i < width_; ++i) {
      cells[static_cast<std::size_t>(j) * width_ + i] = row[i] ? row[i] : unknown;
    }
  }
  return ProbabilityGrid(resolution_, origin_, width_, height_, std::move(cells));
}

}  // namespace nlocsm::slam

namespace nlocsm::slam {

void Submap::make_levels() {
  levels_.clear();
  pooled_mark_.clear();
  touched_.clear();
  std::vector<int> factors;
  for (int f = 1; f < pool_factor_; f *= 2) factors.push_back(f);
  factors.push_back(pool_factor_);
  for (int f : factors) {
    const int lw = (width_ + f - 1) / f, lh = (height_ + f - 1) / f;
    levels_.emplace_back(f, resolution_ * f, origin_, lw, lh);
    pooled_mark_.emplace_back(static_cast<std::size_t>(lw) * lh, std::uint8_t{0});
    touched_.emplace_back();
  }
}

void Submap::reset(GridLevel probabilities) {
  probabilities_ = std::move(probabilities);
  origin_ = probabilities_.origin();
  width_ = probabilities_.width();
  height_ = probabilities_.height();
  marks_.assign((static_cast<std::size_t>(width_) * height_ + 63) / 64, 0);
  changed_.clear();
  levels_.clear();
  pooled_mark_.clear();
  touched_.clear();
  if (!matchable_) return;
  make_levels();
  for (int j = 0; j < height_; ++j) {
    const std::uint8_t* row = probabilities_.cell_ptr(0, j);
    for (int i = 0; i < width_; ++i) {
      if (row[i]) levels_[0].set(i, j, sharpen_[row[i]]);
    }
  }
  for (std::size_t k = 1; k < levels_.size(); ++k) {
    GridLevel& level = levels_[k];
    const GridLevel& below = levels_[k - 1];
    const bool doubles = level.factor() == 2 * below.factor();
    for (int j = 0; j < level.height(); ++j) {
      for (int i = 0; i < level.width(); ++i) {
        if (doubles) {
          level.set(i, j, below.max_2x2(2 * i, 2 * j));
        } else {
          level.repool(levels_[0], i, j);
        }
      }
    }
  }
}

void Submap::shrink_to_observed() {
  if (width_ == 0) return;
  int i0 = width_, i1 = -1, j0 = height_, j1 = -1;
  for (int j = 0; j < height_; ++j) {
    const std::uint8_t* row = probabilities_.cell_ptr(0, j);
    for (int i = 0; i < width_; ++i) {
      if (!row[i]) continue;
      i0 = std::min(i0, i);
      i1 = std::max(i1, i);
      j0 = std::min(j0, j);
      j1 = std::max(j1, j);
    }
  }
  if (i1 < 0) return;  // nothing observed
  // Whole pool blocks from the old origin, so that the pooled cells keep their place.
  i0 -= i0 % pool_factor_;
  j0 -= j0 % pool_factor_;
  const int w = i1 - i0 + 1, h = j1 - j0 + 1;
  if (w == width_ && h == height_) return;
  GridLevel cropped(1, resolution_, origin_ + resolution_ * Eigen::Vector2d(i0, j0), w, h);
  for (int j = 0; j < h; ++j) {
    const std::uint8_t* row = probabilities_.cell_ptr(i0, j0 + j);
    for (int i = 0; i < w; ++i) {
      if (row[i]) cropped.set(i, j, row[i]);
    }
  }
  reset(std::move(cropped));
}

Submap Submap::from_cells(const GridConfig& grid, const MatchConfig& match,
                          const OccupancyUpdateTable& table, const Eigen::Vector2d& origin,
                          int width, int height, std::span<const std::uint8_t> cells, int scans) {
  if (!origin.allFinite() || width < 1 || height < 1 ||
      static_cast<double>(width) * height > kMaxCells ||
      cells.size() != static_cast<std::size_t>(width) * height || scans < 0) {
    throw std::invalid_argument("submap: saved cells do not match their size");
  }
  Submap s(grid, match, table);
  GridLevel probabilities(1, s.resolution_, origin, width, height);
  for (int j = 0; j < height; ++j) {
    for (int i = 0; i < width; ++i) {
      const std::uint8_t v = cells[static_cast<std::size_t>(j) * width + i];
      if (v) probabilities.set(i, j, v);
    }
  }
  s.reset(std::move(probabilities));
  s.scans_ = scans;
  return s;
}

std::vector<std::uint8_t> Submap::cells() const {
  std::vector<std::uint8_t> out(static_cast<std::size_t>(width_) * height_);
  for (int j = 0; j < height_; ++j) {
    std::copy_n(probabilities_.cell_ptr(0, j), width_,
                out.begin() + static_cast<std::ptrdiff_t>(j) * width_);
  }
  return out;
}

std::size_t Submap::memory_bytes() const {
  std::size_t bytes = probabilities_.memory_bytes() + marks_.capacity() * sizeof(std::uint64_t) +
                      changed_.capacity() * sizeof(Cell);
  for (const auto& l : levels_) bytes += l.memory_bytes();
  for (const auto& m : pooled_mark_) bytes += m.capacity();
  for (const auto& t : touched_) bytes += t.capacity() * sizeof(Cell);
  return bytes;
}

}  // namespace nlocsm::slam
