// Submaps: the 8-bit occupancy updates, hits and ray-cast misses against the geometry of the
// beams, growth that keeps every cell where it was, and the matcher's levels, kept up to date
// cell by cell, against the same levels computed from scratch.

#include "nlocsm/slam/submap.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <ostream>
#include <random>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include <gtest/gtest.h>

#include "nlocsm/grid_pyramid.hpp"
#include "nlocsm/slam/occupancy_update_table.hpp"

namespace nlocsm::slam {
namespace {

using Eigen::Vector2d;
constexpr double kPi = std::numbers::pi;

// A probability read back from an 8-bit cell: within half a cell (and float rounding).
constexpr double kHalfCell = 0.5 / 255.0 + 1e-6;

int cell_of(double p) {
  return static_cast<int>(std::lround(255.0 * p));
}

// ---------------------------------------------------------------- update table

struct TableCase {
  const char* name;
  GridConfig grid;
};
void PrintTo(const TableCase& c, std::ostream* os) {
  *os << c.name;
}

class UpdateTable : public ::testing::TestWithParam<TableCase> {};

TEST_P(UpdateTable, HitsRiseMissesFallWithinTheClamp) {
  const GridConfig g = GetParam().grid;
  const OccupancyUpdateTable t(g);
  // From unobserved (p = 0.5) one update gives the update's own probability.
  EXPECT_EQ(t.hit(0), cell_of(g.hit_probability));
  EXPECT_EQ(t.miss(0), cell_of(g.miss_probability));
  // The clamp, as cells (8-bit rounding: half a cell).
  const double lo = 255.0 * g.min_probability - 0.5, hi = 255.0 * g.max_probability + 0.5;
  const int top = t.hit(255), bottom = t.miss(1);
  EXPECT_GE(bottom, lo);
  EXPECT_LE(top, hi);
  for (int v = 0; v < 256; ++v) {
    SCOPED_TRACE("cell " + std::to_string(v));
    const auto c = static_cast<std::uint8_t>(v);
    EXPECT_NE(t.hit(c), 0);  // an observed cell never reads as unobserved
    EXPECT_NE(t.miss(c), 0);
    EXPECT_GE(t.hit(c), lo);
    EXPECT_LE(t.hit(c), hi);
    EXPECT_GE(t.miss(c), lo);
    EXPECT_LE(t.miss(c), hi);
    if (v == 0) continue;
    // A hit raises an observed cell until the clamp, a miss lowers it; both are monotone.
    if (v < top) {
      EXPECT_GT(t.hit(c), v);
    } else {
      EXPECT_EQ(t.hit(c), top);
    }
    if (v > bottom) {
      EXPECT_LT(t.miss(c), v);
    } else {
      EXPECT_EQ(t.miss(c), bottom);
    }
    if (v > 1) {
      EXPECT_GE(t.hit(c), t.hit(static_cast<std::uint8_t>(v - 1)));
      EXPECT_GE(t.miss(c), t.miss(static_cast<std::uint8_t>(v - 1)));
    }
  }
  // Repeated hits from unobserved reach the top and stay; misses the bottom.
  std::uint8_t h = 0, m = 0;
  for (int k = 0; k < 200; ++k) {
    h = t.hit(h);
    m = t.miss(m);
  }
  EXPECT_EQ(h, top);
  EXPECT_EQ(m, bottom);
}

GridConfig grid_with(double hit, double miss, double min, double max) {
  GridConfig g;
  g.hit_probability = hit;
  g.miss_probability = miss;
  g.min_probability = min;
  g.max_probability = max;
  return g;
}

INSTANTIATE_TEST_SUITE_P(
    Configs, UpdateTable,
    ::testing::Values(TableCase{"defaults", GridConfig{}},
                      TableCase{"milder", grid_with(0.6, 0.45, 0.12, 0.9)},
                      TableCase{"strong_wide_clamp", grid_with(0.9, 0.2, 0.001, 0.999)},
                      TableCase{"weak_narrow_clamp", grid_with(0.55, 0.49, 0.3, 0.7)}),
    [](const ::testing::TestParamInfo<TableCase>& tpi) { return std::string(tpi.param.name); });

// ---------------------------------------------------------------- helpers

MatchConfig match_with(int pool_factor, double cell_exponent) {
  MatchConfig m = default_profile();
  m.pool_factor = pool_factor;
  m.cell_exponent = cell_exponent;
  return m;
}

struct Scan {
  Vector2d origin;
  std::vector<Vector2d> hits;
};

// `beams` returns at uniform angles and ranges in [0.2, max_range] from an origin uniform in
// [lo, hi]^2.
Scan random_scan(std::mt19937_64& rng, double lo, double hi, int beams, double max_range) {
  std::uniform_real_distribution<double> at(lo, hi), angle(-kPi, kPi), range(0.2, max_range);
  Scan s;
  s.origin = {at(rng), at(rng)};
  for (int k = 0; k < beams; ++k) {
    const double a = angle(rng), r = range(rng);
    s.hits.push_back(s.origin + r * Vector2d(std::cos(a), std::sin(a)));
  }
  return s;
}

// The raw cell of the submap holding world point p (0: unobserved), from the kMatchable
// probabilities (probability_grid() shows unobserved cells as 0.5).
std::uint8_t raw_at(const Submap& s, const Vector2d& p) {
  const GridLevel& g = *s.match_map().probabilities;
  const Vector2d u = (p - g.origin()) / g.cell_size();
  return g.at(static_cast<int>(std::floor(u.x())), static_cast<int>(std::floor(u.y())));
}

// Signed length (in cells) of segment a-b (cell units) inside the square of cell (i, j): > 0
// crossing it, <= 0 apart (Liang-Barsky clipping).
double chord(const Vector2d& a, const Vector2d& b, int i, int j) {
  double t0 = 0.0, t1 = 1.0;
  const Vector2d d = b - a;
  const double lo[2] = {static_cast<double>(i), static_cast<double>(j)};
  for (int k = 0; k < 2; ++k) {
    if (d[k] == 0.0) {
      if (a[k] < lo[k] || a[k] > lo[k] + 1.0) return -1.0;
      continue;
    }
    double ta = (lo[k] - a[k]) / d[k], tb = (lo[k] + 1.0 - a[k]) / d[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return (t1 - t0) * d.norm();
}

// What one scan does to each cell, from the geometry alone: a hit where a return lies, a miss
// where a beam crosses (before its return), "unsure" where a beam only grazes a corner or edge
// (within 1e-6 cells, where either answer is right).
enum class Update : std::uint8_t { kNone, kUnsure, kMiss, kHit };

// Cell keys independent of the grid's origin, which moves by whole cells when the grid grows.
struct CellKeys {
  Vector2d first_origin;
  double res;
  std::int64_t key(const GridLevel& g, int i, int j) const {
    const long di = std::lround((g.origin().x() - first_origin.x()) / res);
    const long dj = std::lround((g.origin().y() - first_origin.y()) / res);
    return (static_cast<std::int64_t>(i + di) << 32) + (j + dj);
  }
};

std::unordered_map<std::int64_t, Update> scan_updates(const GridLevel& g, const CellKeys& keys,
                                                      const Scan& scan) {
  std::unordered_map<std::int64_t, Update> out;
  auto raise = [&](std::int64_t k, Update u) {
    Update& have = out[k];
    have = std::max(have, u);
  };
  const double inv = 1.0 / g.cell_size();
  const Vector2d a = (scan.origin - g.origin()) * inv;
  for (const Vector2d& p : scan.hits) {
    const Vector2d b = (p - g.origin()) * inv;
    // The cell convention of the grid: (p - origin) / resolution, truncated (all >= 0 here).
    const int ei = static_cast<int>(b.x()), ej = static_cast<int>(b.y());
    raise(keys.key(g, ei, ej), Update::kHit);
    const int i0 = static_cast<int>(std::floor(std::min(a.x(), b.x()))) - 1;
    const int i1 = static_cast<int>(std::floor(std::max(a.x(), b.x()))) + 1;
    const int j0 = static_cast<int>(std::floor(std::min(a.y(), b.y()))) - 1;
    const int j1 = static_cast<int>(std::floor(std::max(a.y(), b.y()))) + 1;
    for (int j = j0; j <= j1; ++j) {
      for (int i = i0; i <= i1; ++i) {
        if (i == ei && j == ej) continue;
        const double c = chord(a, b, i, j);
        if (c > 1e-6) {
          raise(keys.key(g, i, j), Update::kMiss);
        } else if (c > -1e-6) {
          raise(keys.key(g, i, j), Update::kUnsure);
        }
      }
    }
  }
  return out;
}

// ---------------------------------------------------------------- hits and misses

GridConfig kGrid{};  // 5 cm cells

TEST(Submap, EmptySubmap) {
  const OccupancyUpdateTable table(kGrid);
  Submap s(kGrid, default_profile(), table);
  EXPECT_TRUE(s.empty());
  EXPECT_EQ(s.scans(), 0);
  EXPECT_TRUE(s.probability_grid().empty());
  // A scan from a non-finite origin is no scan.
  const std::vector<Vector2d> hits = {{1.0, 1.0}};
  s.insert({std::numeric_limits<double>::quiet_NaN(), 0.0}, hits);
  EXPECT_TRUE(s.empty());
}

TEST(Submap, OneBeamMarksItsHitAndTheCellsBefore) {
  const OccupancyUpdateTable table(kGrid);
  Submap s(kGrid, default_profile(), table);
  s.reserve({0.0, 0.0}, {4.0, 4.0});  // cell (0, 0)'s corner at the world origin
  const double r = kGrid.resolution_m;
  // From the centre of a cell along +x to the centre of the cell 20 cells on; a NaN return is
  // skipped.
  const Vector2d o{0.5 * r, 0.5 * r};
  const std::vector<Vector2d> hits = {o + Vector2d(20 * r, 0.0),
                                      {std::numeric_limits<double>::quiet_NaN(), 1.0}};
  s.insert(o, hits);
  EXPECT_EQ(s.scans(), 1);
  EXPECT_FALSE(s.empty());
  EXPECT_EQ(raw_at(s, hits[0]), table.hit(0));
  for (int k = 0; k < 20; ++k) {
    EXPECT_EQ(raw_at(s, o + Vector2d(k * r, 0.0)), table.miss(0)) << "cell " << k;
    // The rows beside the beam and the cells past the return are not observed.
    EXPECT_EQ(raw_at(s, o + Vector2d(k * r, r)), 0) << "cell " << k;
    EXPECT_EQ(raw_at(s, o + Vector2d(k * r, -r)), 0) << "cell " << k;
  }
  EXPECT_EQ(raw_at(s, o + Vector2d(21 * r, 0.0)), 0);
  // probability_grid(): the same cells as probabilities, unobserved ones 0.5 (to 8 bits).
  const ProbabilityGrid g = s.probability_grid();
  const auto at = [&](const Vector2d& p) { return g.probability(*g.world_to_cell(p)); };
  EXPECT_NEAR(at(hits[0]), kGrid.hit_probability, kHalfCell);
  EXPECT_NEAR(at(o + Vector2d(5 * r, 0.0)), kGrid.miss_probability, kHalfCell);
  EXPECT_NEAR(at(o + Vector2d(5 * r, r)), 0.5, kHalfCell);
  EXPECT_NEAR(at(o + Vector2d(21 * r, 0.0)), 0.5, kHalfCell);
}

TEST(Submap, HitWinsOverAMissAndACellChangesOncePerScan) {
  const OccupancyUpdateTable table(kGrid);
  Submap s(kGrid, default_profile(), table);
  s.reserve({0.0, 0.0}, {4.0, 4.0});  // cell (0, 0)'s corner at the world origin
  const double r = kGrid.resolution_m;
  const Vector2d o{0.5 * r, 0.5 * r};
  // Beam B passes through cell C, where beam A ends; two returns in B's end cell; B listed
  // first, so that the order of the beams does not decide.
  const Vector2d c = o + Vector2d(10 * r, 0.0), b_end = o + Vector2d(20 * r, 0.0);
  const std::vector<Vector2d> hits = {b_end, c, b_end + Vector2d(0.2 * r, 0.1 * r)};
  for (int scan = 1; scan <= 3; ++scan) {
    SCOPED_TRACE("after scan " + std::to_string(scan));
    s.insert(o, hits);
    std::uint8_t hit = 0, miss = 0;
    for (int k = 0; k < scan; ++k) {
      hit = table.hit(hit);
      miss = table.miss(miss);
    }
    EXPECT_EQ(raw_at(s, c), hit);
    EXPECT_EQ(raw_at(s, b_end), hit);
    // Crossed by both beams (cells 0-9) or by B alone (11-19): one miss a scan.
    for (int k : {0, 5, 9, 11, 15, 19}) {
      EXPECT_EQ(raw_at(s, o + Vector2d(k * r, 0.0)), miss) << "cell " << k;
    }
  }
}

TEST(Submap, OneScanMatchesTheBeamGeometry) {
  const std::uint64_t seed = 20240611;
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937_64 rng(seed);
  const OccupancyUpdateTable table(kGrid);
  Submap s(kGrid, default_profile(), table);
  const Scan scan = random_scan(rng, -2.0, 2.0, 180, 6.0);
  s.insert(scan.origin, scan.hits);
  const GridLevel& g = *s.match_map().probabilities;
  const CellKeys keys{g.origin(), g.cell_size()};
  const auto updates = scan_updates(g, keys, scan);
  int hits = 0, misses = 0, unsure = 0;
  for (int j = 0; j < g.height(); ++j) {
    for (int i = 0; i < g.width(); ++i) {
      const auto it = updates.find(keys.key(g, i, j));
      const Update u = it == updates.end() ? Update::kNone : it->second;
      const std::uint8_t v = g.at(i, j);
      switch (u) {
        case Update::kHit:
          ++hits;
          ASSERT_EQ(v, table.hit(0)) << "hit cell " << i << "," << j;
          break;
        case Update::kMiss:
          ++misses;
          ASSERT_EQ(v, table.miss(0)) << "crossed cell " << i << "," << j;
          break;
        case Update::kUnsure:
          ++unsure;
          ASSERT_TRUE(v == 0 || v == table.miss(0)) << "grazed cell " << i << "," << j;
          break;
        case Update::kNone:
          ASSERT_EQ(v, 0) << "cell " << i << "," << j << " away from every beam";
          break;
      }
    }
  }
  // The scan did reach many cells (the test is not vacuous).
  EXPECT_GT(hits, 100);
  EXPECT_GT(misses, 1000);
  EXPECT_LT(unsure, misses / 100);
}

TEST(Submap, ManyScansMatchAModelOfTheUpdates) {
  // Every cell, after each of many scans (with growth), is the table applied to its history of
  // hits and misses, one update a scan.
  const std::uint64_t seed = 77;
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937_64 rng(seed);
  const OccupancyUpdateTable table(kGrid);
  Submap s(kGrid, match_with(4, 2.0), table);
  std::unordered_map<std::int64_t, std::uint8_t> model;
  std::unordered_set<std::int64_t> unknown;  // a grazed cell: either value, so no model
  CellKeys keys{};
  for (int n = 0; n < 25; ++n) {
    // The first scans in one corner, then across 20 m: the grid grows on every side.
    const Scan scan =
        n < 3 ? random_scan(rng, 5.0, 6.0, 120, 2.0) : random_scan(rng, -10.0, 10.0, 120, 6.0);
    s.insert(scan.origin, scan.hits);
    const GridLevel& g = *s.match_map().probabilities;
    if (n == 0) keys = {g.origin(), g.cell_size()};
    for (const auto& [k, u] : scan_updates(g, keys, scan)) {
      std::uint8_t& v = model[k];
      if (u == Update::kHit) v = table.hit(v);
      if (u == Update::kMiss) v = table.miss(v);
      if (u == Update::kUnsure) unknown.insert(k);
    }
    if (n % 6 != 5 && n != 24) continue;
    SCOPED_TRACE("after scan " + std::to_string(n));
    std::size_t observed = 0;
    for (int j = 0; j < g.height(); ++j) {
      for (int i = 0; i < g.width(); ++i) {
        const std::int64_t k = keys.key(g, i, j);
        if (unknown.count(k)) continue;
        const auto it = model.find(k);
        const std::uint8_t want = it == model.end() ? 0 : it->second;
        observed += want != 0;
        ASSERT_EQ(g.at(i, j), want) << "cell " << i << "," << j;
      }
    }
    // Every observed cell of the model lies in the grid.
    const auto modelled = std::count_if(model.begin(), model.end(), [&](const auto& kv) {
      return kv.second != 0 && !unknown.count(kv.first);
    });
    EXPECT_EQ(observed, static_cast<std::size_t>(modelled));
  }
  EXPECT_GE(s.growths(), 1);
  EXPECT_LT(unknown.size(), model.size() / 100);
}

// ---------------------------------------------------------------- growth

TEST(Submap, GrowthKeepsEveryCellAtItsWorldPosition) {
  const std::uint64_t seed = 5;
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937_64 rng(seed);
  const OccupancyUpdateTable table(kGrid);
  Submap s(kGrid, default_profile(), table);
  for (int k = 0; k < 3; ++k) {
    const Scan scan = random_scan(rng, -1.0, 1.0, 90, 4.0);
    s.insert(scan.origin, scan.hits);
  }
  EXPECT_EQ(s.growths(), 0);
  const double r = kGrid.resolution_m;
  // Scans 50 m away, east and north, then west and south, beyond the 10 m margin; their beams
  // stay far from the first scans.
  int growths = 0;
  for (const Vector2d& far : {Vector2d(50.0, 0.0), Vector2d(0.0, 50.0), Vector2d(-50.0, -50.0)}) {
    SCOPED_TRACE("scan at " + std::to_string(far.x()) + ", " + std::to_string(far.y()));
    const ProbabilityGrid before = s.probability_grid();
    const std::vector<Vector2d> hits = {far + Vector2d(1.0, 0.3), far + Vector2d(-0.5, 1.0)};
    s.insert(far, hits);
    EXPECT_EQ(s.growths(), ++growths);
    const ProbabilityGrid after = s.probability_grid();
    // The origin moved by whole cells.
    const Vector2d shift = (before.origin() - after.origin()) / r;
    EXPECT_NEAR(shift.x(), std::round(shift.x()), 1e-6);
    EXPECT_NEAR(shift.y(), std::round(shift.y()), 1e-6);
    for (int j = 0; j < before.height(); ++j) {
      for (int i = 0; i < before.width(); ++i) {
        const auto c = after.world_to_cell(before.cell_center({i, j}));
        ASSERT_TRUE(c.has_value()) << "cell " << i << "," << j << " left the grid";
        ASSERT_EQ(after.raw(*c), before.raw({i, j})) << "cell " << i << "," << j;
      }
    }
    EXPECT_NEAR(after.probability(*after.world_to_cell(hits[0])), kGrid.hit_probability, kHalfCell);
  }
  // Inside the grid now: no growth.
  const std::vector<Vector2d> inside = {{1.0, 1.0}};
  s.insert({0.0, 0.0}, inside);
  EXPECT_EQ(s.growths(), growths);
}

TEST(Submap, ReservedGridNeverGrows) {
  const std::uint64_t seed = 9;
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937_64 rng(seed);
  const OccupancyUpdateTable table(kGrid);
  Submap s(kGrid, match_with(6, 2.0), table);
  const Vector2d lo{-10.0, -8.0}, hi{10.0, 12.0};
  s.reserve(lo, hi);
  const int w = s.width(), h = s.height();
  EXPECT_GE(w * kGrid.resolution_m, hi.x() - lo.x());
  EXPECT_GE(h * kGrid.resolution_m, hi.y() - lo.y());
  for (int k = 0; k < 30; ++k) {
    Scan scan = random_scan(rng, -9.0, 9.0, 90, 8.0);
    for (auto& p : scan.hits) p = p.cwiseMax(lo).cwiseMin(hi);  // the box's edges included
    scan.hits.push_back(lo);
    scan.hits.push_back(hi);
    s.insert(scan.origin, scan.hits);
  }
  EXPECT_EQ(s.growths(), 0);
  EXPECT_EQ(s.width(), w);
  EXPECT_EQ(s.height(), h);
  const ProbabilityGrid g = s.probability_grid();
  EXPECT_LE(g.origin().x(), lo.x());
  EXPECT_LE(g.origin().y(), lo.y());
  EXPECT_NEAR(g.probability(*g.world_to_cell(hi)), kGrid.max_probability, kHalfCell);
}

// Regression: a return a rounding error below the grid's upper edge (so the grid does not grow)
// computed its cell as width, one past the last column: written into the zero border, its mark
// aliasing another cell (past the end of the marks on the top row).
TEST(Submap, ReturnAtTheUpperEdgeStaysInsideTheGrid) {
  const std::uint64_t seed = 3;
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> at(-20.0, 20.0);
  const OccupancyUpdateTable table(kGrid);
  for (int trial = 0; trial < 100; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    Submap s(kGrid, default_profile(), table);
    const Vector2d lo{at(rng), at(rng)};
    s.reserve(lo, lo + Vector2d(3.0, 3.0));
    const GridLevel& before = *s.match_map().probabilities;
    const int w = before.width();
    // The largest x inside the grid (cells cover [origin, origin + width * cell)).
    const double edge = before.origin().x() + w * before.cell_size();
    const Vector2d hit{std::nextafter(edge, -std::numeric_limits<double>::infinity()),
                       lo.y() + 1.0};
    const std::vector<Vector2d> hits = {hit};
    s.insert(lo + Vector2d(1.5, 1.0), hits);
    const MatchMap mm = s.match_map();
    if (s.growths() > 0) continue;  // a grid grown to hold the point is fine too
    const int j = static_cast<int>(
        std::floor((hit.y() - mm.probabilities->origin().y()) / kGrid.resolution_m));
    ASSERT_EQ(*mm.probabilities->cell_ptr(w, j), 0) << "hit written into the border";
    ASSERT_EQ(*mm.levels[0].cell_ptr(w, j), 0) << "hit written into level 0's border";
    ASSERT_EQ(mm.probabilities->at(w - 1, j), table.hit(0)) << "hit not in the last column";
  }
}

// ---------------------------------------------------------------- matcher levels

struct LevelsCase {
  int pool_factor;
  double cell_exponent;
};

void PrintTo(const LevelsCase& c, std::ostream* os) {
  *os << "pool factor " << c.pool_factor << ", cell exponent " << c.cell_exponent;
}

class SubmapLevels : public ::testing::TestWithParam<LevelsCase> {};

// The levels of match_map() against the probabilities: level 0 sharpened cell by cell, each
// pooled level the max of its blocks of level 0, unobserved cells 0, zero borders.
void expect_levels_from_scratch(const Submap& s, const LevelsCase& c) {
  const MatchMap mm = s.match_map();
  ASSERT_NE(mm.probabilities, nullptr);
  const GridLevel& prob = *mm.probabilities;
  const ProbabilityGrid pg = s.probability_grid();
  const int w = s.width(), h = s.height();
  ASSERT_EQ(prob.width(), w);
  ASSERT_EQ(prob.height(), h);
  ASSERT_EQ(pg.width(), w);
  ASSERT_EQ(pg.height(), h);
  std::vector<int> factors;
  for (int f = 1; f < c.pool_factor; f *= 2) factors.push_back(f);
  factors.push_back(c.pool_factor);
  ASSERT_EQ(mm.levels.size(), factors.size());
  const GridLevel& l0 = mm.levels[0];
  std::vector<std::uint8_t> raw(static_cast<std::size_t>(w) * h);
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      const std::uint8_t v = prob.at(i, j);
      raw[static_cast<std::size_t>(j) * w + i] = v;
      const auto sharp =
          static_cast<std::uint8_t>(std::lround(255.0 * std::pow(v / 255.0, c.cell_exponent)));
      ASSERT_EQ(l0.at(i, j), v == 0 ? 0 : sharp) << "level 0 cell " << i << "," << j;
      // The map shows observed cells as they are, the rest as 0.5.
      ASSERT_EQ(pg.raw({i, j}), v == 0 ? probability_to_cell(0.5) : v) << i << "," << j;
    }
  }
  // The library's own pyramid of the same cells, from scratch.
  const GridPyramid scratch(ProbabilityGrid(pg.resolution(), pg.origin(), w, h, raw), c.pool_factor,
                            c.cell_exponent);
  ASSERT_EQ(scratch.levels().size(), factors.size());
  for (std::size_t k = 0; k < factors.size(); ++k) {
    SCOPED_TRACE("level " + std::to_string(k) + " (factor " + std::to_string(factors[k]) + ")");
    const GridLevel& level = mm.levels[k];
    const int f = factors[k];
    ASSERT_EQ(level.factor(), f);
    ASSERT_EQ(level.width(), (w + f - 1) / f);
    ASSERT_EQ(level.height(), (h + f - 1) / f);
    EXPECT_NEAR(level.cell_size(), kGrid.resolution_m * f, 1e-12);
    EXPECT_NEAR((level.origin() - prob.origin()).norm(), 0.0, 1e-12);
    std::uint8_t top = 0;
    for (int J = 0; J < level.height(); ++J) {
      for (int I = 0; I < level.width(); ++I) {
        std::uint8_t m = 0;
        for (int j = J * f; j < J * f + f; ++j) {
          for (int i = I * f; i < I * f + f; ++i) m = std::max(m, l0.at(i, j));
        }
        top = std::max(top, m);
        ASSERT_EQ(level.at(I, J), m) << "block " << I << "," << J;
        ASSERT_EQ(scratch.levels()[k].at(I, J), m) << "block " << I << "," << J;
      }
    }
    EXPECT_GE(level.peak(), top / 255.0f);
    // The search reads the zero border without bounds checks.
    for (int J = -GridLevel::kPad; J < level.height() + GridLevel::kPad; ++J) {
      for (int I = -GridLevel::kPad; I < level.width() + GridLevel::kPad; ++I) {
        if (I >= 0 && J >= 0 && I < level.width() && J < level.height()) continue;
        ASSERT_EQ(*level.cell_ptr(I, J), 0) << "border " << I << "," << J;
      }
    }
  }
}

TEST_P(SubmapLevels, IncrementalLevelsEqualLevelsFromScratch) {
  const LevelsCase c = GetParam();
  const std::uint64_t seed = 1000 + 10 * static_cast<std::uint64_t>(c.pool_factor) +
                             static_cast<std::uint64_t>(c.cell_exponent);
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937_64 rng(seed);
  const OccupancyUpdateTable table(kGrid);
  Submap s(kGrid, match_with(c.pool_factor, c.cell_exponent), table);
  Submap map_only(kGrid, match_with(c.pool_factor, c.cell_exponent), table,
                  Submap::Levels::kMapOnly);
  // The largest power of two among the level factors below the pool factor: a growth whose
  // shift it does not divide takes the levels' other path (pooled again from level 0).
  int below = 1;
  while (2 * below < c.pool_factor) below *= 2;
  bool odd_shift = false;
  for (int n = 0; n < 40; ++n) {
    // Start in a corner, then anywhere in 20 m: growth to every side.
    const Scan scan =
        n < 2 ? random_scan(rng, 6.0, 7.0, 90, 1.5) : random_scan(rng, -10.0, 10.0, 90, 8.0);
    const Vector2d before = s.empty() ? Vector2d::Zero() : s.match_map().probabilities->origin();
    s.insert(scan.origin, scan.hits);
    map_only.insert(scan.origin, scan.hits);
    if (n > 0) {
      const Vector2d shift = (before - s.match_map().probabilities->origin()) / kGrid.resolution_m;
      odd_shift =
          odd_shift || std::lround(shift.x()) % below != 0 || std::lround(shift.y()) % below != 0;
    }
    if (n % 10 == 9 || n == 1) {
      SCOPED_TRACE("after scan " + std::to_string(n));
      expect_levels_from_scratch(s, c);
      if (::testing::Test::HasFatalFailure()) return;
    }
  }
  EXPECT_GE(s.growths(), 1);
  // A pool factor that is not a power of two did meet a shift one of its levels cannot paste.
  if ((c.pool_factor & (c.pool_factor - 1)) != 0) {
    EXPECT_TRUE(odd_shift);
  }
  // The map without levels is the same map.
  const ProbabilityGrid a = s.probability_grid(), b = map_only.probability_grid();
  ASSERT_EQ(a.width(), b.width());
  ASSERT_EQ(a.height(), b.height());
  EXPECT_EQ(a.origin(), b.origin());
  EXPECT_TRUE(std::equal(a.raw_cells().begin(), a.raw_cells().end(), b.raw_cells().begin()));
}

INSTANTIATE_TEST_SUITE_P(PoolFactorsAndExponents, SubmapLevels,
                         ::testing::Values(LevelsCase{4, 4.0}, LevelsCase{4, 2.0},
                                           LevelsCase{4, 1.0}, LevelsCase{2, 2.0},
                                           LevelsCase{8, 4.0}, LevelsCase{8, 1.0},
                                           LevelsCase{6, 2.0}, LevelsCase{6, 4.0},
                                           LevelsCase{3, 1.0}, LevelsCase{1, 2.0}),
                         [](const ::testing::TestParamInfo<LevelsCase>& tpi) {
                           return "pool" + std::to_string(tpi.param.pool_factor) + "_exponent" +
                                  std::to_string(static_cast<int>(tpi.param.cell_exponent));
                         });

}  // namespace
}  // namespace nlocsm::slam
