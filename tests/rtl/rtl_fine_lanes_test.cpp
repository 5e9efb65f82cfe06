// The fine lanes of the whole-match unit (rtl/fine_lanes.sv) against accel::MatchUnit::evaluate,
// and their map memory (rtl/map_memory_parity.sv, read through rtl/map_read_parity.sv) against
// accel::FixedPointDatapath::map_read_controller (MapMemory::read).
//
// - The memory: maps of several shapes (even row lengths, both residues mod 4, one row of the
//   whole memory, shapes whose even rows hold more than a quarter of the cells), each streamed
//   in the sink's beat format (a beat per clock with random idle clocks, a partial last beat)
//   after another map of another shape; then every lane reads a different random point each
//   clock (inside, around and far outside the map), every cell and pass-through compared at
//   the cycle model's six clocks.
// - The lanes, at FINE_LANES 1, 2 and 4: random maps, poses, targets and scans of 0 to 512
//   points; every output and the clocks from start to done against the model
//   (accel::evaluation_cycles less the CORDIC's). The paper's 41 integer bits do not saturate
//   with 512 points (512 x j3^2 < 2^49), so the same runs on models with narrow accumulators
//   (ACCUMULATOR_INT 12), where lanes saturate, some with the opposite signs: scans along a
//   wall whose sign pattern follows the point index (and so the lane) or the scan's halves. The
//   runs include ones whose result differs from one sequential saturating sum and from the
//   lanes joined left to right, so the per-lane saturation and the tree's order are checked.
// Every simulation starts with random registers and memories (`--x-initial unique`); seeds are
// printed.

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <numbers>
#include <random>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <verilated.h>

#ifdef NLOCSM_MATCH_UNIT_SWEEPS
#include "Vfine_lanes_p1.h"
#endif
#ifdef NLOCSM_MATCH_UNIT_SWEEPS
#include "Vfine_lanes_p1_narrow.h"
#endif
#include "Vfine_lanes_p2.h"
#include "Vfine_lanes_p2_narrow.h"
#ifdef NLOCSM_MATCH_UNIT_SWEEPS
#include "Vfine_lanes_p4.h"
#endif
#ifdef NLOCSM_MATCH_UNIT_SWEEPS
#include "Vfine_lanes_p4_narrow.h"
#endif
#include "Vmap_parity_harness.h"
#include "nlocsm/accel/fixed_point.hpp"
#include "nlocsm/accel/fixed_point_datapath.hpp"
#include "nlocsm/accel/match_unit.hpp"
#include "nlocsm/accel/pipeline_timing.hpp"

namespace nlocsm::accel {
namespace {

std::int64_t sext(std::uint64_t raw, int bits) {
  const int unused = 64 - bits;
  return static_cast<std::int64_t>(raw << unused) >> unused;
}
std::uint64_t bits_of(std::int64_t v, int bits) {
  return static_cast<std::uint64_t>(v) & (bits == 64 ? ~0ull : ((1ull << bits) - 1));
}

// Bit fields of a Verilated port, narrow (an integer) or wide (VlWide).
template <class T>
void put(T& port, int lo, int width, std::uint64_t v) {
  if constexpr (std::is_integral_v<T>) {
    const T mask = static_cast<T>(width >= 64 ? ~0ull : (1ull << width) - 1);
    port = static_cast<T>((port & ~(mask << lo)) | ((static_cast<T>(v) & mask) << lo));
  } else {
    for (int b = 0; b < width; ++b) {
      const int at = lo + b;
      const std::uint32_t bit = 1u << (at % 32);
      if ((v >> b) & 1u)
        port[static_cast<std::size_t>(at / 32)] |= bit;
      else
        port[static_cast<std::size_t>(at / 32)] &= ~bit;
    }
  }
}
template <class T>
std::uint64_t get(const T& port, int lo, int width) {
  if constexpr (std::is_integral_v<T>) {
    const std::uint64_t v = static_cast<std::uint64_t>(port) >> lo;
    return width >= 64 ? v : v & ((1ull << width) - 1);
  } else {
    std::uint64_t v = 0;
    for (int b = 0; b < width; ++b) {
      const int at = lo + b;
      v |= std::uint64_t{(port[static_cast<std::size_t>(at / 32)] >> (at % 32)) & 1u} << b;
    }
    return v;
  }
}

// A model whose registers and memories start random (`--x-initial unique`).
template <class M>
struct Unit {
  VerilatedContext context;
  std::unique_ptr<M> m;
  explicit Unit(unsigned seed) {
    context.randReset(2);
    context.randSeed(static_cast<int>(seed % 100000));
    m = std::make_unique<M>(&context, "unit");
  }
  void tick() {
    m->clk = 0;
    m->eval();
    m->clk = 1;
    m->eval();
  }
};

const DatapathConfig kPaper;
const std::uint32_t kMapBytes = MemoryConfig{}.map_bytes;  // the models' MAP_BYTES

unsigned seed_for(const std::string& test) {
  const unsigned s = 4409u + static_cast<unsigned>(std::hash<std::string>{}(test) % 10000);
  std::printf("seed %u (%s)\n", s, test.c_str());
  return s;
}

std::int64_t uniform(std::mt19937_64& rng, std::int64_t lo, std::int64_t hi) {
  return std::uniform_int_distribution<std::int64_t>(lo, hi)(rng);
}
std::int64_t random_raw(std::mt19937_64& rng, const FixedFormat& f) {
  return uniform(rng, f.min_raw(), f.max_raw());
}

// Random cells in one of four patterns: uniform, flat, blocks, a few occupied cells; or
// (style 4) a wall: 255 from column width / 2 on, 0 before.
MapMemory random_map(std::mt19937_64& rng, std::int64_t width, std::int64_t height,
                     int style = -1) {
  MapMemory map;
  map.row_len = width;
  map.rows = height;
  map.cells.resize(static_cast<std::size_t>(width * height));
  if (style < 0) style = static_cast<int>(uniform(rng, 0, 3));
  const auto flat = static_cast<std::uint8_t>(uniform(rng, 0, 255));
  for (std::int64_t y = 0; y < height; ++y) {
    for (std::int64_t x = 0; x < width; ++x) {
      std::uint8_t c = 0;
      switch (style) {
        case 0:
          c = static_cast<std::uint8_t>(rng());
          break;
        case 1:
          c = flat;
          break;
        case 2:
          c = ((x / 7 + y / 5) % 3 == 0) ? 255 : static_cast<std::uint8_t>(rng() % 40);
          break;
        case 4:
          c = x >= width / 2 ? 255 : 0;
          break;
        default:
          c = uniform(rng, 0, 19) == 0 ? static_cast<std::uint8_t>(200 + rng() % 56) : 0;
          break;
      }
      map.cells[static_cast<std::size_t>(y * width + x)] = c;
    }
  }
  return map;
}

// Streams `map` in the sink's format: MAP_ROW_LEN set first, a beat (four cells, byte k of beat j
// is cell 4j + k) per clock with random idle clocks (junk on the port), a partial last beat.
template <class M>
void stream_map(Unit<M>& u, const MapMemory& map, std::mt19937_64& rng) {
  u.m->row_len = static_cast<std::uint32_t>(map.row_len);
  u.m->rows = static_cast<std::uint32_t>(map.rows);
  const std::size_t n = map.cells.size();
  for (std::size_t w = 0; 4 * w < n; ++w) {
    while (uniform(rng, 0, 9) == 0) {  // an idle clock
      u.m->wr_en = 0;
      u.m->wr_word = static_cast<std::remove_reference_t<decltype(u.m->wr_word)>>(rng());
      u.m->wr_data = static_cast<std::uint32_t>(rng());
      u.m->wr_keep = static_cast<std::uint8_t>(rng() & 0xF);
      u.tick();
    }
    std::uint32_t word = static_cast<std::uint32_t>(rng());
    std::uint8_t keep = 0;
    for (std::size_t k = 0; k < 4 && 4 * w + k < n; ++k) {
      word = (word & ~(0xFFu << (8 * k))) | (std::uint32_t{map.cells[4 * w + k]} << (8 * k));
      keep = static_cast<std::uint8_t>(keep | (1u << k));
    }
    u.m->wr_en = 1;
    u.m->wr_word = static_cast<std::remove_reference_t<decltype(u.m->wr_word)>>(w);
    u.m->wr_data = word;
    u.m->wr_keep = keep;
    u.tick();
  }
  u.m->wr_en = 0;
}

// Map shapes: even row lengths, row_len mod 4 = 0 and 2, one row of the whole memory, the whole
// memory, and shapes whose even rows hold more than a quarter of the cells (banks by column and
// row parity alone would overflow: 12 x 21845, 87380 x 3).
const std::pair<std::int64_t, std::int64_t> kShapes[] = {
    {38, 21},   {2, 1},      {512, 512}, {kMapBytes, 1}, {12, 21845}, {200, 320},
    {87380, 3}, {2, 131072}, {4, 9},     {6, 7},         {4096, 64},  {1000, 3}};

// Stage 2's clocks in the cycle model, registered products (the lanes').
int map_read_clocks() {
  TimingConfig t;
  t.initiation_interval = 1;
  t.registered_products = true;
  return stage_clocks(t)[1];
}

TEST(RtlMapMemoryParity, EveryLaneReadsTheModelsCells) {
  const unsigned seed = seed_for("map memory parity");
  std::mt19937_64 rng(seed);
  const FixedPointDatapath dp(kPaper);
  const FixedFormat cf = kPaper.coordinate();
  constexpr int kLanes = 4;  // the harness's: two copies, both ports of each
  const int cw = cf.bits, ff = kPaper.coordinate_frac;
  Unit<Vmap_parity_harness> u(seed);
  const int latency = map_read_clocks();
  ASSERT_EQ(latency, 6);
  int compared = 0;
  std::int64_t previous_width = 6;
  for (const auto& [width, height] : kShapes) {
    // Another map of another shape first: the transfer that follows starts afresh.
    const std::int64_t junk_width = previous_width;
    stream_map(u, random_map(rng, junk_width, std::min<std::int64_t>(kMapBytes / junk_width, 50)),
               rng);
    const MapMemory map = random_map(rng, width, height);
    stream_map(u, map, rng);
    previous_width = width;
    constexpr int kClocks = 3000;
    std::vector<std::array<CoordinateOutput, kLanes>> ins(kClocks);
    for (auto& lanes : ins) {
      for (auto& c : lanes) {
        auto coord = [&](std::int64_t extent) {
          const int pick = static_cast<int>(uniform(rng, 0, 9));
          const std::int64_t hi = (std::min<std::int64_t>(extent, 30000) + 4) << ff;
          return pick < 8 ? uniform(rng, -(4 << ff), hi) : random_raw(rng, cf);
        };
        c.sx = coord(width);
        c.sy = coord(height);
        c.dsx = random_raw(rng, cf);
        c.dsy = random_raw(rng, cf);
      }
    }
    for (int k = 0; k < kClocks + latency; ++k) {
      if (k < kClocks) {
        for (int l = 0; l < kLanes; ++l) {
          const CoordinateOutput& c = ins[static_cast<std::size_t>(k)][static_cast<std::size_t>(l)];
          put(u.m->sx, cw * l, cw, bits_of(c.sx, cw));
          put(u.m->sy, cw * l, cw, bits_of(c.sy, cw));
          put(u.m->dsx, cw * l, cw, bits_of(c.dsx, cw));
          put(u.m->dsy, cw * l, cw, bits_of(c.dsy, cw));
        }
      }
      u.tick();
      const int out = k - latency + 1;
      if (out < 0 || out >= kClocks) continue;
      for (int l = 0; l < kLanes; ++l) {
        const CoordinateOutput& c = ins[static_cast<std::size_t>(out)][static_cast<std::size_t>(l)];
        const MapReadOutput want = dp.map_read_controller(c, map);
        for (int q = 0; q < 4; ++q) {
          const auto got = static_cast<std::uint8_t>(get(u.m->cells, 32 * l + 8 * q, 8));
          ASSERT_EQ(got, want.cells[static_cast<std::size_t>(q)])
              << "cell " << q << ", lane " << l << ", seed " << seed << ", map " << width << " x "
              << height << ", S (" << c.sx << ", " << c.sy << ") raw, clock " << out;
        }
        const std::int64_t mask = (std::int64_t{1} << ff) - 1;
        ASSERT_EQ(get(u.m->frac_x, ff * l, ff), static_cast<std::uint64_t>(c.sx & mask));
        ASSERT_EQ(get(u.m->frac_y, ff * l, ff), static_cast<std::uint64_t>(c.sy & mask));
        ASSERT_EQ(sext(get(u.m->dsx_out, cw * l, cw), cw), c.dsx);
        ASSERT_EQ(sext(get(u.m->dsy_out, cw * l, cw), cw), c.dsy);
        ++compared;
      }
    }
  }
  EXPECT_EQ(compared, static_cast<int>(std::size(kShapes)) * 3000 * kLanes);
}

// The model of one model: FINE_LANES and the accumulators' integer bits.
AcceleratorConfig lanes_config(int lanes, int accumulator_int) {
  AcceleratorConfig c;
  c.datapath.accumulator_int = accumulator_int;
  c.timing.initiation_interval = 1;
  c.timing.registered_products = true;
  c.match_unit.enabled = true;
  c.match_unit.fine_lanes = lanes;
  return c;
}

std::array<std::int64_t, 10> flat(const Accumulators& a) {
  return {a.h_diag[0], a.h_diag[1], a.h_diag[2], a.h_off[0], a.h_off[1],
          a.h_off[2],  a.k[0],      a.k[1],      a.k[2],     a.e};
}

struct LaneStats {
  int calls = 0;
  int lane_saturated = 0;           // a lane's accumulator at the end of its format
  int differs_from_sequential = 0;  // the lanes' result is not one saturating sum of all points
  int differs_from_fold = 0;        // nor the lanes joined left to right
  int nonzero = 0;                  // H22 not 0
  std::int64_t largest = 0;         // of H22
};

template <class M>
void run_lanes(int lanes, int accumulator_int, const char* name, LaneStats& stats) {
  const unsigned seed = seed_for(name);
  std::mt19937_64 rng(seed);
  const AcceleratorConfig config = lanes_config(lanes, accumulator_int);
  const DatapathConfig& d = config.datapath;
  MatchUnit unit(config);
  FixedPointDatapath dp(d);
  const FixedFormat cf = d.coordinate(), sf = d.sincos(), vf = d.value(), af = d.accumulator();
  const int cw = cf.bits, ff = d.coordinate_frac;
  const int cordic = match_unit_timing(config).cordic;
  Unit<M> u(seed);
  u.m->rst = 1;
  u.m->start = 0;
  u.m->wr_en = 0;
  u.tick();
  u.tick();
  u.m->rst = 0;
  std::uniform_real_distribution<double> angle(-4.0, 4.0);
  constexpr int kMaps = 16, kCallsPerMap = 25;
  const std::int64_t fixed_counts[] = {0, 1, 2, 3, 4, 5, 511, 512};
  for (int mi = 0; mi < kMaps; ++mi) {
    const auto& [width, height] =
        kShapes[static_cast<std::size_t>((mi * 5 + seed) % std::size(kShapes))];
    const bool wall = mi % 2 == 1 && width >= 4;
    const MapMemory map = random_map(rng, width, height, wall ? 4 : -1);
    stream_map(u, map, rng);
    for (int call = 0; call < kCallsPerMap; ++call) {
      const int index = mi * kCallsPerMap + call;
      const std::int64_t n = index < static_cast<int>(std::size(fixed_counts)) ? fixed_counts[index]
                             : uniform(rng, 0, 3) == 0 ? uniform(rng, 480, 512)
                                                       : uniform(rng, 0, 512);
      // The pose inside or around the map; points within a random radius (a few cells to the
      // whole coordinate range), some at the format's ends.
      const std::int64_t wx = std::min<std::int64_t>(width, 30000),
                         wy = std::min<std::int64_t>(height, 30000);
      PoseRegisters pose;
      const bool extreme = call % 7 == 6;
      pose.x = extreme ? random_raw(rng, cf) : uniform(rng, -(8 << ff), (wx + 8) << ff);
      pose.y = extreme ? random_raw(rng, cf) : uniform(rng, -(8 << ff), (wy + 8) << ff);
      pose.trig = call % 9 == 4 ? SinCos{random_raw(rng, sf), random_raw(rng, sf)}
                                : dp.cordic().compute_radians(angle(rng));
      const double radius = std::exp(std::uniform_real_distribution<double>(
          std::log(2.0),
          std::log(std::max<double>(4.0, static_cast<double>(std::max(wx, wy)) * 1.5)))(rng));
      const auto r = static_cast<std::int64_t>(radius * 256.0);
      std::vector<PointRegister> points(static_cast<std::size_t>(n));
      for (auto& p : points) {
        if (uniform(rng, 0, 49) == 0) {
          p = {random_raw(rng, cf), random_raw(rng, cf)};
        } else {
          p = {std::clamp(uniform(rng, -r, r), cf.min_raw(), cf.max_raw()),
               std::clamp(uniform(rng, -r, r), cf.min_raw(), cf.max_raw())};
        }
      }
      if (wall && call % 2 == 0) {
        // Along the wall, facing it (theta 0): S in the column before it, where gx is about 1,
        // and j3 = -gx dSx's sign that of the point's y: by index (i mod 4 < 2, so by lane at
        // four lanes), by halves of the scan, or at random.
        pose.x = (width / 2) << ff;
        pose.y = uniform(rng, 0, wy) << ff;
        pose.trig = dp.cordic().compute_radians(0.0);
        const int pattern = static_cast<int>(uniform(rng, 0, 2));
        const std::int64_t reach = std::max<std::int64_t>(1, std::min<std::int64_t>(wy, 1000))
                                   << ff;
        for (std::size_t i = 0; i < points.size(); ++i) {
          const bool up = pattern == 0   ? i % 4 < 2
                          : pattern == 1 ? 2 * i < points.size()
                                         : uniform(rng, 0, 1) == 1;
          const std::int64_t dy = uniform(rng, reach / 4, reach);
          points[i] = {uniform(rng, -(1 << ff), -1), up ? dy : -dy};
        }
      }
      const std::int64_t target =
          uniform(rng, 0, 4) == 0 ? random_raw(rng, vf) : uniform(rng, 0, 1 << d.value_frac);
      const Accumulators want = unit.evaluate(points, pose, map, target);
      const std::int64_t clocks = static_cast<std::int64_t>(evaluation_cycles(config, n)) - cordic;
      ASSERT_EQ(clocks, n == 0 ? std::bit_width(static_cast<unsigned>(lanes - 1))
                               : (n + lanes - 1) / lanes - 1 + 26 +
                                     std::bit_width(static_cast<unsigned>(lanes - 1)));

      // The call: the registers held, start for one clock, the point banks read a clock after
      // their address.
      u.m->pose_x = static_cast<std::uint32_t>(bits_of(pose.x, cw));
      u.m->pose_y = static_cast<std::uint32_t>(bits_of(pose.y, cw));
      u.m->sin_theta = static_cast<std::uint16_t>(bits_of(pose.trig.sin, sf.bits));
      u.m->cos_theta = static_cast<std::uint16_t>(bits_of(pose.trig.cos, sf.bits));
      u.m->target = static_cast<std::uint16_t>(bits_of(target, vf.bits));
      u.m->points = static_cast<std::uint16_t>(n);
      std::int64_t done_at = -1;
      for (std::int64_t clock = 0; clock <= clocks + 2; ++clock) {
        u.m->start = clock == 0;
        u.m->clk = 0;
        u.m->eval();
        const bool rd_en = u.m->pt_rd_en;
        const std::int64_t rd_addr = static_cast<std::int64_t>(u.m->pt_rd_addr);
        if (u.m->done) {
          ASSERT_EQ(done_at, -1) << "a second done, seed " << seed << ", call " << index;
          done_at = clock;
        }
        u.m->clk = 1;
        u.m->eval();
        if (clock == done_at) {
          // The results, from the clock after done.
          const std::array<std::int64_t, 10> got = {
              sext(u.m->h11, af.bits),   sext(u.m->h22, af.bits), sext(u.m->h33, af.bits),
              sext(u.m->h12, af.bits),   sext(u.m->h13, af.bits), sext(u.m->h23, af.bits),
              sext(u.m->k1, af.bits),    sext(u.m->k2, af.bits),  sext(u.m->k3, af.bits),
              sext(u.m->sum_f2, af.bits)};
          const std::array<std::int64_t, 10> exp = flat(want);
          const char* names[10] = {"H00", "H11", "H22", "H01", "H02",
                                   "H12", "K0",  "K1",  "K2",  "sum f^2"};
          for (int q = 0; q < 10; ++q) {
            ASSERT_EQ(got[static_cast<std::size_t>(q)], exp[static_cast<std::size_t>(q)])
                << names[q] << ", seed " << seed << ", call " << index << ", " << n
                << " points, map " << width << " x " << height;
          }
        }
        if (rd_en) {
          for (int l = 0; l < lanes; ++l) {
            const std::int64_t i = l + lanes * rd_addr;
            PointRegister p{random_raw(rng, cf), random_raw(rng, cf)};  // past N: anything
            if (i < n) p = points[static_cast<std::size_t>(i)];
            put(u.m->pt_rd_data, 2 * cw * l + cw, cw, bits_of(p.x, cw));
            put(u.m->pt_rd_data, 2 * cw * l, cw, bits_of(p.y, cw));
          }
        }
      }
      ASSERT_EQ(done_at, clocks) << "clocks from start to done, seed " << seed << ", call " << index
                                 << ", " << n << " points";
      // A random number of idle clocks before the next call.
      for (std::int64_t k = uniform(rng, 0, 3); k > 0; --k) u.tick();

      // What the run exercised: lanes that saturated, and results that another order would give
      // differently.
      ++stats.calls;
      stats.nonzero += want.h_diag[2] != 0;
      stats.largest = std::max(stats.largest, want.h_diag[2]);
      std::vector<Accumulators> lane_sums(static_cast<std::size_t>(lanes));
      for (std::size_t i = 0; i < points.size(); ++i) {
        const CoordinateOutput c = dp.coordinate_unit(points[i], pose);
        const MapReadOutput m = dp.map_read_controller(c, map);
        const GradientOutput g = dp.gradient_unit(c, m, target);
        dp.matrix_mac(dp.matrix_multiplier(g, c), g.f,
                      lane_sums[i % static_cast<std::size_t>(lanes)]);
      }
      bool saturated = false;
      for (const Accumulators& a : lane_sums) {
        for (std::int64_t v : flat(a))
          saturated = saturated || v == af.max_raw() || v == af.min_raw();
      }
      stats.lane_saturated += saturated;
      const Accumulators sequential = dp.hessian_derivs(points, pose, map, target);
      stats.differs_from_sequential += flat(sequential) != flat(want);
      std::array<std::int64_t, 10> fold = flat(lane_sums[0]);
      for (std::size_t l = 1; l < lane_sums.size(); ++l) {
        const std::array<std::int64_t, 10> next = flat(lane_sums[l]);
        for (std::size_t q = 0; q < 10; ++q) fold[q] = saturate(fold[q] + next[q], af);
      }
      stats.differs_from_fold += fold != flat(want);
    }
  }
  std::printf(
      "%s: %d calls (%d with H22 > 0, the largest %lld), %d with a saturated lane, %d "
      "unlike one sequential sum, %d unlike a left-to-right join\n",
      name, stats.calls, stats.nonzero, static_cast<long long>(stats.largest), stats.lane_saturated,
      stats.differs_from_sequential, stats.differs_from_fold);
}

#ifdef NLOCSM_MATCH_UNIT_SWEEPS  // (the CMake option: parameters the top does not use)
TEST(RtlFineLanes, OneLaneEqualsTheModel) {
  LaneStats s;
  run_lanes<Vfine_lanes_p1>(1, 41, "fine lanes 1", s);
}
#endif
TEST(RtlFineLanes, TwoLanesEqualTheModel) {
  LaneStats s;
  run_lanes<Vfine_lanes_p2>(2, 41, "fine lanes 2", s);
}
#ifdef NLOCSM_MATCH_UNIT_SWEEPS  // (the CMake option: parameters the top does not use)
TEST(RtlFineLanes, FourLanesEqualTheModel) {
  LaneStats s;
  run_lanes<Vfine_lanes_p4>(4, 41, "fine lanes 4", s);
}
#endif
#ifdef NLOCSM_MATCH_UNIT_SWEEPS  // (the CMake option: parameters the top does not use)
TEST(RtlFineLanes, OneLaneSaturatingEqualsTheModel) {
  LaneStats s;
  run_lanes<Vfine_lanes_p1_narrow>(1, 12, "fine lanes 1 narrow", s);
  EXPECT_GT(s.lane_saturated, 0);
}
#endif
TEST(RtlFineLanes, TwoLanesSaturatingEqualTheModel) {
  LaneStats s;
  run_lanes<Vfine_lanes_p2_narrow>(2, 12, "fine lanes 2 narrow", s);
  EXPECT_GT(s.lane_saturated, 0);
  EXPECT_GT(s.differs_from_sequential, 0);
}
#ifdef NLOCSM_MATCH_UNIT_SWEEPS  // (the CMake option: parameters the top does not use)
TEST(RtlFineLanes, FourLanesSaturatingEqualTheModel) {
  LaneStats s;
  run_lanes<Vfine_lanes_p4_narrow>(4, 12, "fine lanes 4 narrow", s);
  EXPECT_GT(s.lane_saturated, 0);
  EXPECT_GT(s.differs_from_sequential, 0);
  EXPECT_GT(s.differs_from_fold, 0);
}
#endif

}  // namespace
}  // namespace nlocsm::accel
