// The whole-match unit's search phase in RTL (rtl/match_search.sv) against the model
// (accel::MatchUnit::run with an empty fine map and no iterations: its search loop, and
// accel::search_phase_cycles for the clocks): random pooled maps (1 x 1 up to the whole memory,
// cell patterns with many ties), scans of 0 to 512 points (off the map, saturating), random
// poses, POOL_SHIFT 0..7, POOL_X / POOL_Y offsets, n 0 .. min(3, N_MAX), na 0..20 (and one call
// with na = 255), random angle steps. Every output and the exact clock count from the start
// pulse to done are compared, at the defaults (8 lanes, 8 banks) and at 3 and 16 lanes, 4
// banks, and 2 and 1 banks (bank words of several cells). Registers and memories start random
// (`--x-initial unique`); each test prints its seed.

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include <gtest/gtest.h>
#include <verilated.h>

#include "Vmatch_search.h"
#ifdef NLOCSM_MATCH_UNIT_SWEEPS
#include "Vmatch_search_banks1.h"
#endif
#include "Vmatch_search_banks2.h"
#ifdef NLOCSM_MATCH_UNIT_SWEEPS
#include "Vmatch_search_banks4.h"
#endif
#ifdef NLOCSM_MATCH_UNIT_SWEEPS
#include "Vmatch_search_lanes16.h"
#endif
#ifdef NLOCSM_MATCH_UNIT_SWEEPS
#include "Vmatch_search_lanes3.h"
#endif
#include "nlocsm/accel/match_unit.hpp"

namespace nlocsm::accel {
namespace {

std::int64_t sext(std::uint64_t raw, int bits) {
  const int unused = 64 - bits;
  return static_cast<std::int64_t>(raw << unused) >> unused;
}
std::uint64_t bits_of(std::int64_t v, int bits) {
  return static_cast<std::uint64_t>(v) & (bits == 64 ? ~0ull : ((1ull << bits) - 1));
}
// A port of the width Verilator gave it.
template <class P>
void put(P& port, std::uint64_t value) {
  port = static_cast<std::remove_reference_t<P>>(value);
}

// The RTL's parameters other than lanes and banks are match_search's defaults: the paper's
// datapath widths, 512 points, 64 KiB of pooled map.
AcceleratorConfig unit_config(int lanes, int banks) {
  AcceleratorConfig c;
  c.match_unit.enabled = true;
  c.match_unit.search_lanes = lanes;
  c.match_unit.search_banks = banks;
  c.match_unit.pooled_bytes = 64 * 1024;
  c.timing.initiation_interval = 1;  // the lanes' coordinate units: pipelined,
  c.timing.registered_products = true;  // registered products (4 clocks)
  return c;
}

struct Scenario {
  MapMemory pooled;
  bool reload = true;  // stream the map (else the memory holds it from the last scenario)
  std::vector<PointRegister> points;
  MatchRequest rq;
};

std::string describe(const Scenario& s) {
  std::ostringstream o;
  o << "map " << s.pooled.row_len << " x " << s.pooled.rows << ", " << s.points.size()
    << " points, pose (" << s.rq.x << ", " << s.rq.y << ", " << s.rq.theta << "), n "
    << s.rq.search_steps << ", na " << s.rq.angle_steps << ", angle step " << s.rq.angle_step
    << ", pool shift " << s.rq.pool_shift << ", pool offset (" << s.rq.pool_x << ", "
    << s.rq.pool_y << ")";
  return o.str();
}

struct Result {
  std::uint64_t score = 0;
  int a = 0, q = 0, r = 0;
  std::int64_t theta = 0;
  std::uint64_t clocks = 0;
};

template <class M>
class SearchRtl {
 public:
  explicit SearchRtl(unsigned seed) {
    context_.randReset(2);
    context_.randSeed(static_cast<int>(seed % 100000));
    m_ = std::make_unique<M>(&context_, "search");
    m_->rst = 1;
    m_->start = 0;
    m_->pool_wr_en = 0;
    m_->point_wr_en = 0;
    tick();
    tick();
    m_->rst = 0;
    tick();
  }

  void tick() {
    m_->clk = 0;
    m_->eval();
    m_->clk = 1;
    m_->eval();
  }

  // As the stream sink writes it: byte k of beat j is cell 4j + k, TKEEP the cells present.
  void load_pooled(const std::vector<std::uint8_t>& cells) {
    for (std::size_t j = 0; 4 * j < cells.size(); ++j) {
      std::uint32_t data = 0, keep = 0, kept_bytes = 0;
      for (std::size_t k = 0; k < 4 && 4 * j + k < cells.size(); ++k) {
        data |= std::uint32_t{cells[4 * j + k]} << (8 * k);
        keep |= 1u << k;
        kept_bytes |= 0xFFu << (8 * k);
      }
      // Bytes not kept carry junk: they must not be written.
      data |= ~kept_bytes & 0xA5C3E718u;
      m_->pool_wr_en = 1;
      put(m_->pool_wr_word, j);
      put(m_->pool_wr_data, data);
      put(m_->pool_wr_keep, keep);
      tick();
    }
    m_->pool_wr_en = 0;
  }

  void load_points(const std::vector<PointRegister>& points, const FixedFormat& cf) {
    for (std::size_t k = 0; k < points.size(); ++k) {
      m_->point_wr_en = 1;
      put(m_->point_wr_addr, k);
      m_->point_wr_data = (bits_of(points[k].x, cf.bits) << cf.bits) | bits_of(points[k].y, cf.bits);
      tick();
    }
    m_->point_wr_en = 0;
  }

  // One call: the start pulse in clock 0, then clocks until done.
  Result run(const Scenario& s, const DatapathConfig& d, std::uint64_t limit) {
    const FixedFormat cf = d.coordinate(), af = d.angle();
    put(m_->points, s.points.size());
    put(m_->pose_x, bits_of(s.rq.x, cf.bits));
    put(m_->pose_y, bits_of(s.rq.y, cf.bits));
    put(m_->pose_theta, bits_of(s.rq.theta, af.bits));
    put(m_->search_steps, s.rq.search_steps);
    put(m_->angle_steps, s.rq.angle_steps);
    put(m_->angle_step, bits_of(s.rq.angle_step, af.bits));
    put(m_->pool_shift, s.rq.pool_shift);
    put(m_->pool_x, bits_of(s.rq.pool_x, 16));
    put(m_->pool_y, bits_of(s.rq.pool_y, 16));
    put(m_->pool_row_len, s.pooled.row_len);
    put(m_->pool_rows, s.pooled.rows);
    Result r;
    EXPECT_FALSE(m_->busy);
    m_->start = 1;
    tick();
    m_->start = 0;
    r.clocks = 1;
    while (!m_->done && r.clocks < limit) {
      EXPECT_TRUE(m_->busy) << "clock " << r.clocks;
      tick();
      ++r.clocks;
    }
    EXPECT_FALSE(m_->busy) << "busy with done";
    r.score = m_->score;
    r.a = static_cast<int>(sext(m_->best_a, 9));
    r.q = static_cast<int>(sext(m_->best_q, 6));
    r.r = static_cast<int>(sext(m_->best_r, 6));
    r.theta = sext(m_->best_theta, af.bits);
    // done is one clock; the results hold.
    tick();
    EXPECT_FALSE(m_->done) << "done longer than a clock";
    EXPECT_EQ(m_->score, r.score);
    EXPECT_EQ(sext(m_->best_theta, af.bits), r.theta);
    return r;
  }

 private:
  VerilatedContext context_;
  std::unique_ptr<M> m_;
};

// Cell patterns, several with many equal cells (ties between candidates).
std::vector<std::uint8_t> random_cells(std::mt19937_64& rng, std::size_t count) {
  std::vector<std::uint8_t> cells(count);
  std::uniform_int_distribution<int> byte(0, 255);
  const int pattern = std::uniform_int_distribution<int>(0, 7)(rng);
  const int c = byte(rng);
  for (std::size_t i = 0; i < count; ++i) {
    switch (pattern) {
      case 0: cells[i] = static_cast<std::uint8_t>(byte(rng)); break;
      case 1: cells[i] = 0; break;
      case 2: cells[i] = 255; break;
      case 3: cells[i] = static_cast<std::uint8_t>(c); break;
      case 4: cells[i] = static_cast<std::uint8_t>(byte(rng) < 16 ? byte(rng) : 0); break;
      case 5: cells[i] = static_cast<std::uint8_t>(std::array<int, 3>{0, 128, 255}[i % 7 % 3]); break;
      case 6: cells[i] = static_cast<std::uint8_t>(byte(rng) < 128 ? 255 : 0); break;
      default: cells[i] = static_cast<std::uint8_t>(i % 2 ? c : 0); break;
    }
  }
  return cells;
}

std::int64_t uniform(std::mt19937_64& rng, std::int64_t lo, std::int64_t hi) {
  return std::uniform_int_distribution<std::int64_t>(lo, hi)(rng);
}

// A scenario: its map (new, or the last one kept), points aimed at it or anywhere, a window.
Scenario random_scenario(std::mt19937_64& rng, const AcceleratorConfig& config, const MapMemory* last,
                         int max_angle_steps) {
  const DatapathConfig& d = config.datapath;
  const FixedFormat cf = d.coordinate(), af = d.angle();
  const std::int64_t pool_bytes = config.match_unit.pooled_bytes;
  Scenario s;
  if (last != nullptr && uniform(rng, 0, 3) == 0) {
    s.pooled = *last;
    s.reload = false;
  } else {
    std::int64_t w = 1, h = 1;
    // Large maps take up to 16384 clocks to stream: one in seven or so.
    switch (uniform(rng, 0, 19)) {
      case 0: w = h = 1; break;
      case 1: case 2: case 3: w = uniform(rng, 1, 8), h = uniform(rng, 1, 8); break;
      case 4: w = pool_bytes / uniform(rng, 1, 4), h = 1; break;  // one row
      case 5: w = 1, h = pool_bytes / uniform(rng, 1, 4); break;  // one column
      case 6: w = h = 256; break;  // the whole memory
      case 7: w = uniform(rng, 64, 256), h = pool_bytes / w; break;
      default: w = uniform(rng, 1, 64), h = uniform(rng, 1, 64); break;
    }
    if (uniform(rng, 0, 15) == 0) {
      // No cells (the start check only wants POOL_ROW_LEN x POOL_ROWS stored): every cell
      // reads 0, whatever the other size.
      const std::int64_t other = uniform(rng, 0, 1) ? uniform(rng, 0, 300) : uniform(rng, 0, 0xFFFFFFFFll);
      if (uniform(rng, 0, 1)) w = 0, h = other;
      else w = other, h = 0;
    }
    s.pooled.row_len = w;
    s.pooled.rows = h;
    s.pooled.cells = random_cells(rng, static_cast<std::size_t>(w * h));
  }
  MatchRequest& rq = s.rq;
  const int n_max = std::min(3, config.match_unit.max_search_steps());
  rq.search_steps = static_cast<int>(uniform(rng, 0, n_max));
  rq.angle_steps = static_cast<int>(uniform(rng, 0, max_angle_steps));
  rq.pool_shift = static_cast<int>(uniform(rng, 0, 7));
  const bool far_offsets = uniform(rng, 0, 7) == 0;
  rq.pool_x = far_offsets ? uniform(rng, -32768, 32767) : uniform(rng, -12, 12);
  rq.pool_y = far_offsets ? uniform(rng, -32768, 32767) : uniform(rng, -12, 12);
  rq.theta = uniform(rng, 0, 3) == 0 ? uniform(rng, af.min_raw(), af.max_raw())
                                     : uniform(rng, -(std::int64_t{1} << (d.angle_bits() + 1)),
                                               std::int64_t{1} << (d.angle_bits() + 1));
  switch (uniform(rng, 0, 4)) {
    case 0: rq.angle_step = uniform(rng, af.min_raw(), af.max_raw()); break;  // saturating angles
    case 1: rq.angle_step = 0; break;
    default: rq.angle_step = uniform(rng, -(std::int64_t{1} << (d.angle_bits() - 3)),
                                     std::int64_t{1} << (d.angle_bits() - 3)); break;
  }
  // Aim the pose at a pooled cell of the map (or anywhere), the points within a radius of the
  // map's size in full cells (or anywhere in the format: saturating sums).
  const std::int64_t w = std::max<std::int64_t>(s.pooled.row_len, 1);
  const std::int64_t h = std::max<std::int64_t>(s.pooled.rows, 1);
  const std::int64_t one = std::int64_t{1} << cf.frac;
  if (uniform(rng, 0, 5) == 0) {
    rq.x = uniform(rng, cf.min_raw(), cf.max_raw());
    rq.y = uniform(rng, cf.min_raw(), cf.max_raw());
  } else {
    const std::int64_t cx = uniform(rng, -2, std::min<std::int64_t>(w + 1, 4000));
    const std::int64_t cy = uniform(rng, -2, std::min<std::int64_t>(h + 1, 4000));
    rq.x = std::clamp(((cx - rq.pool_x) << rq.pool_shift) * one + uniform(rng, -one, one),
                      cf.min_raw(), cf.max_raw());
    rq.y = std::clamp(((cy - rq.pool_y) << rq.pool_shift) * one + uniform(rng, -one, one),
                      cf.min_raw(), cf.max_raw());
  }
  std::int64_t count = 0;
  switch (uniform(rng, 0, 7)) {
    case 0: count = 0; break;
    case 1: count = uniform(rng, 1, 2 * config.match_unit.search_lanes + 1); break;
    case 2: count = 512; break;
    case 3: count = uniform(rng, 480, 512); break;
    default: count = uniform(rng, 1, 200); break;
  }
  const bool wild = uniform(rng, 0, 7) == 0;
  const std::int64_t radius =
      std::min<std::int64_t>((std::max(w, h) << rq.pool_shift) * one, cf.max_raw());
  for (std::int64_t k = 0; k < count; ++k) {
    PointRegister p;
    if (wild || uniform(rng, 0, 31) == 0) {
      p.x = uniform(rng, cf.min_raw(), cf.max_raw());
      p.y = uniform(rng, cf.min_raw(), cf.max_raw());
    } else {
      p.x = uniform(rng, -radius, radius);
      p.y = uniform(rng, -radius, radius);
    }
    s.points.push_back(p);
  }
  return s;
}

// Whether the model's choice had rivals of another angle with its score and rank (the search's
// rule then takes the smaller a, which the RTL, taking angles in the order 0, -1, +1, ..., must
// get from its key): the search loop of MatchUnit::run again, every candidate kept.
bool ties_across_angles(const Scenario& s, const AcceleratorConfig& config) {
  FixedPointDatapath dp(config.datapath);
  const FixedFormat cf = config.datapath.coordinate(), af = config.datapath.angle();
  const std::int64_t half = std::int64_t{1} << (cf.frac - 1);
  const int n = s.rq.search_steps, side = 2 * n + 1;
  struct Candidate {
    std::uint64_t score;
    long rank;
    int a;
  };
  std::vector<Candidate> all;
  for (int a = -s.rq.angle_steps; a <= s.rq.angle_steps; ++a) {
    PoseRegisters pose{saturate(s.rq.x + half, cf), saturate(s.rq.y + half, cf), {}};
    pose.trig = dp.cordic().compute(saturate(s.rq.theta + a * s.rq.angle_step, af));
    std::vector<std::uint64_t> scores(static_cast<std::size_t>(side * side), 0);
    for (const PointRegister& p : s.points) {
      const CoordinateOutput c = dp.coordinate_unit(p, pose);
      const std::int64_t x0 = ((c.sx >> cf.frac) >> s.rq.pool_shift) + s.rq.pool_x;
      const std::int64_t y0 = ((c.sy >> cf.frac) >> s.rq.pool_shift) + s.rq.pool_y;
      for (int r = -n; r <= n; ++r) {
        for (int q = -n; q <= n; ++q) {
          scores[static_cast<std::size_t>((r + n) * side + q + n)] += s.pooled.read(x0 + q, y0 + r);
        }
      }
    }
    for (int r = -n; r <= n; ++r) {
      for (int q = -n; q <= n; ++q) {
        all.push_back({scores[static_cast<std::size_t>((r + n) * side + q + n)],
                       static_cast<long>(q * q + r * r + a * a), a});
      }
    }
  }
  const auto best = std::min_element(all.begin(), all.end(), [](const Candidate& x, const Candidate& y) {
    return x.score != y.score ? x.score > y.score : x.rank < y.rank;
  });
  if (best == all.end() || best->score == 0) return false;
  return std::any_of(all.begin(), all.end(), [&](const Candidate& c) {
    return c.score == best->score && c.rank == best->rank && c.a != best->a;
  });
}

unsigned seed_for(const std::string& test) {
  const unsigned s = 4517u + static_cast<unsigned>(std::hash<std::string>{}(test) % 10000);
  std::printf("seed %u\n", s);
  return s;
}

// Runs `count` random scenarios (and the given extra ones first) on model M against the model.
template <class M>
void compare(int lanes, int banks, int count, int max_angle_steps, const std::string& name,
             std::vector<Scenario> extra = {}) {
  const unsigned seed = seed_for(name);
  std::mt19937_64 rng(seed);
  const AcceleratorConfig config = unit_config(lanes, banks);
  MatchUnit unit(config);
  SearchRtl<M> rtl(seed);
  const MapMemory fine;  // the search reads the pooled map only
  MapMemory loaded;
  bool have_map = false;
  int scored = 0, away = 0, angle_ties = 0;
  std::uint64_t clocks = 0;
  for (int i = 0; i < count + static_cast<int>(extra.size()); ++i) {
    Scenario s = i < static_cast<int>(extra.size())
                     ? extra[static_cast<std::size_t>(i)]
                     : random_scenario(rng, config, have_map ? &loaded : nullptr, max_angle_steps);
    if (s.reload || !have_map) {
      rtl.load_pooled(s.pooled.cells);
      loaded = s.pooled;
      have_map = true;
    }
    rtl.load_points(s.points, config.datapath.coordinate());
    s.rq.max_iterations = 0;
    const MatchOutcome want = unit.run(fine, s.pooled, s.points, s.rq);
    const std::uint64_t want_clocks = search_phase_cycles(
        config, static_cast<std::int64_t>(s.points.size()), s.rq.search_steps, s.rq.angle_steps);
    ASSERT_EQ(want.search_cycles, want_clocks);
    const Result got = rtl.run(s, config.datapath, want_clocks + 100);
    const std::string where = "seed " + std::to_string(seed) + ", scenario " + std::to_string(i) +
                              ": " + describe(s);
    if (std::getenv("NLOCSM_RTL_SEARCH_VERBOSE") != nullptr) {
      std::printf("%s: %llu clocks\n", where.c_str(), static_cast<unsigned long long>(got.clocks));
    }
    ASSERT_EQ(got.clocks, want_clocks) << where;
    ASSERT_EQ(got.score, want.raw_score) << where;
    ASSERT_EQ(got.a, want.best_a) << where;
    ASSERT_EQ(got.q, want.best_q) << where;
    ASSERT_EQ(got.r, want.best_r) << where;
    ASSERT_EQ(got.theta, want.coarse_theta) << where;
    clocks += got.clocks;
    if (want.raw_score > 0) ++scored;
    if (want.raw_score > 0 && (want.best_a != 0 || want.best_q != 0 || want.best_r != 0)) ++away;
    if (s.points.size() <= 64 && ties_across_angles(s, config)) ++angle_ties;
  }
  std::printf("%s: %d calls (%d scored, %d with the best other than (0, 0, 0), %d of up to 64 "
              "points with rivals of another angle), %llu clocks\n",
              name.c_str(), count + static_cast<int>(extra.size()), scored, away, angle_ties,
              static_cast<unsigned long long>(clocks));
  if (count > 0) {
    EXPECT_GT(scored, count / 4);
  }
}

// Directed calls first: a map of distinct cells and a few points, so that a wrong cell, row or
// lane shows in the score.
std::vector<Scenario> directed(const AcceleratorConfig& config) {
  std::vector<Scenario> v;
  const std::int64_t one = std::int64_t{1} << config.datapath.coordinate().frac;
  for (int points : {1, 2, 9, 17}) {
    for (int n = 0; n <= std::min(3, config.match_unit.max_search_steps()); ++n) {
      for (int shift : {0, 2}) {
        Scenario s;
        s.pooled.row_len = 23;
        s.pooled.rows = 19;
        for (std::int64_t i = 0; i < 23 * 19; ++i) {
          s.pooled.cells.push_back(static_cast<std::uint8_t>((i * 37) % 251 + 1));
        }
        s.rq.search_steps = n;
        s.rq.pool_shift = shift;
        s.rq.x = (11 << shift) * one;
        s.rq.y = (9 << shift) * one;
        for (int k = 0; k < points; ++k) {
          s.points.push_back({((k % 5) << shift) * one, ((k / 5) << shift) * one});
        }
        v.push_back(s);
      }
    }
  }
  return v;
}

TEST(RtlMatchSearch, EqualsTheModelOnDirectedCalls) {
  compare<Vmatch_search>(8, 8, 0, 0, "directed", directed(unit_config(8, 8)));
}

TEST(RtlMatchSearch, EqualsTheModelAtTheDefaults) {
  compare<Vmatch_search>(8, 8, 2000, 20, "defaults");
}

#ifdef NLOCSM_MATCH_UNIT_SWEEPS  // (the CMake option: parameters the top does not use)
TEST(RtlMatchSearch, EqualsTheModelWithThreeLanes) {
  compare<Vmatch_search_lanes3>(3, 8, 300, 20, "lanes3");
}
#endif

#ifdef NLOCSM_MATCH_UNIT_SWEEPS  // (the CMake option: parameters the top does not use)
TEST(RtlMatchSearch, EqualsTheModelWithSixteenLanes) {
  compare<Vmatch_search_lanes16>(16, 8, 300, 20, "lanes16");
}
#endif

#ifdef NLOCSM_MATCH_UNIT_SWEEPS  // (the CMake option: parameters the top does not use)
TEST(RtlMatchSearch, EqualsTheModelWithFourBanks) {
  compare<Vmatch_search_banks4>(8, 4, 300, 20, "banks4");
}
#endif

// Fewer banks than cells in a stream beat (n = 0 only): words of two cells (2 banks, 2 lanes:
// one replica, both ports) and of four (1 bank, 1 lane).
TEST(RtlMatchSearch, EqualsTheModelWithTwoBanks) {
  compare<Vmatch_search_banks2>(2, 2, 150, 20, "banks2");
}

#ifdef NLOCSM_MATCH_UNIT_SWEEPS  // (the CMake option: parameters the top does not use)
TEST(RtlMatchSearch, EqualsTheModelWithOneBank) {
  compare<Vmatch_search_banks1>(1, 1, 100, 20, "banks1");
}
#endif

// The largest window of angles, na = 255 (511 angles), with a full scan and n = 3, and with
// none: every period as long as the longest of the CORDIC, the slots and the comparison.
TEST(RtlMatchSearch, TheWidestAngleWindow) {
  const unsigned seed = seed_for("widest");
  std::mt19937_64 rng(seed);
  const AcceleratorConfig config = unit_config(8, 8);
  const std::int64_t one = std::int64_t{1} << config.datapath.coordinate().frac;
  std::vector<Scenario> extra;
  for (int points : {512, 0, 9}) {
    Scenario s;
    s.pooled.row_len = 64;
    s.pooled.rows = 48;
    s.pooled.cells = random_cells(rng, 64 * 48);
    s.rq.x = 32 * one;
    s.rq.y = 24 * one;
    s.rq.theta = uniform(rng, -100000, 100000);
    s.rq.angle_steps = 255;
    s.rq.angle_step = uniform(rng, 1, 4000);
    s.rq.search_steps = 3;
    for (int k = 0; k < points; ++k) {
      s.points.push_back({uniform(rng, -20 * one, 20 * one), uniform(rng, -20 * one, 20 * one)});
    }
    extra.push_back(s);
  }
  compare<Vmatch_search>(8, 8, 0, 0, "widest", extra);
}

}  // namespace
}  // namespace nlocsm::accel
