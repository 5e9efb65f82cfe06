// The whole-match configuration (wide) in RTL against accel::AcceleratorModel, register for
// register and clock for clock: random full and pooled maps (blurred rectangles, noise, pooled
// from the full map or not, placed anywhere), scans of 0 to 512 points, random windows, angles,
// iterations, step control, caps, tolerances and search-only calls, H/K calls in the lanes, and
// starts the unit refuses (modes 0 and 2, odd or changed MAP_ROW_LEN, inconsistent or oversize
// pooled maps, SEARCH_STEPS beyond the banks). After every call STATUS, CYCLES, SCORE,
// BEST_OFFSET, the results and every match register must be equal; the same scenarios run again
// with random stalls on every bus channel.

#include <algorithm>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "nlocsm/accel/accelerator_model.hpp"
#include "nlocsm/accel/match_unit.hpp"
#include "nlocsm/rtlsim/rtl_bus.hpp"
#include "nlocsm/rtlsim/rtl_configurations.hpp"
#include "rtl_test_support.hpp"
#include "test_support.hpp"

namespace nlocsm::rtlsim {
namespace {

namespace reg = accel::reg;
using accel::AcceleratorBus;
using accel::StreamChannel;
using rtltest::cycles;

// The configurations of this build with the match unit.
std::vector<std::string> match_unit_configurations() {
  std::vector<std::string> v;
  for (const RtlConfiguration& c : rtl_configurations()) {
    if (c.config.match_unit.enabled) v.push_back(c.name);
  }
  return v;
}

// Every readable register, named.
std::vector<std::pair<std::string, std::uint32_t>> registers(AcceleratorBus& bus) {
  std::vector<std::pair<std::string, std::uint32_t>> v;
  const std::pair<const char*, std::uint32_t> named[] = {
      {"STATUS", reg::kStatus},       {"MAP_ROW_LEN", reg::kMapRowLen},
      {"MAP_ROWS", reg::kMapRows},    {"POINTS", reg::kPoints},
      {"POSE_X", reg::kPoseX},        {"POSE_Y", reg::kPoseY},
      {"POSE_THETA", reg::kPoseTheta}, {"TARGET", reg::kTarget},
      {"SCORE_LO", reg::kScoreLo},    {"SCORE_HI", reg::kScoreHi},
      {"SEARCH_STEPS", reg::kSearchSteps}, {"BEST_OFFSET", reg::kBestOffset},
      {"ID", reg::kId},               {"FEATURES", reg::kFeatures},
      {"PARAM0", reg::kParam0},       {"PARAM3", reg::kParam3}};
  for (const auto& [name, a] : named) v.emplace_back(name, bus.read_register(a));
  for (std::uint32_t a = reg::kResults; a < reg::kResults + 80; a += 4) {
    v.emplace_back("RESULTS+" + std::to_string(a - reg::kResults), bus.read_register(a));
  }
  for (std::uint32_t a = reg::kPoolRowLen; a <= reg::kPoolY; a += 4) {
    char name[16];
    std::snprintf(name, sizeof name, "0x%03x", a);
    v.emplace_back(name, bus.read_register(a));
  }
  return v;
}

std::string compare(rtltest::ModelAndRtl& p) {
  return rtltest::first_difference(registers(p.model), registers(p.rtl), p.model, p.rtl);
}

struct Maps {
  int width = 2, height = 1;
  std::vector<std::uint8_t> cells;
  int pool_width = 1, pool_height = 1;
  std::vector<std::uint8_t> pooled;
};

// Walls as blurred rectangles (gradients for Gauss-Newton), or noise; the pooled map the maximum
// of 2^shift x 2^shift blocks with a margin, or noise.
Maps random_maps(std::mt19937_64& rng, int shift) {
  auto uni = [&](long lo, long hi) { return std::uniform_int_distribution<long>(lo, hi)(rng); };
  Maps m;
  const long kind = uni(0, 99);
  m.width = kind < 2 ? 512 : static_cast<int>(2 * uni(1, 64));
  m.height = kind < 2 ? 512 : static_cast<int>(uni(1, 128));
  m.cells.assign(static_cast<std::size_t>(m.width) * m.height, 0);
  auto at = [&](int x, int y) -> std::uint8_t& {
    return m.cells[static_cast<std::size_t>(y) * m.width + x];
  };
  if (uni(0, 4) == 0) {
    for (auto& c : m.cells) c = static_cast<std::uint8_t>(uni(0, 255));
  } else {
    for (long r = uni(1, 6); r > 0; --r) {
      const int x0 = static_cast<int>(uni(0, m.width - 1)), y0 = static_cast<int>(uni(0, m.height - 1));
      const int x1 = static_cast<int>(uni(x0, m.width - 1)), y1 = static_cast<int>(uni(y0, m.height - 1));
      for (int x = x0; x <= x1; ++x) at(x, y0) = at(x, y1) = 255;
      for (int y = y0; y <= y1; ++y) at(x0, y) = at(x1, y) = 255;
    }
    for (long pass = uni(0, 3); pass > 0; --pass) {
      std::vector<std::uint8_t> b = m.cells;
      for (int y = 0; y < m.height; ++y) {
        for (int x = 0; x < m.width; ++x) {
          int sum = 0, n = 0;
          for (int dy = -1; dy <= 1; ++dy) {
            for (int dx = -1; dx <= 1; ++dx) {
              const int u = x + dx, v = y + dy;
              if (u < 0 || v < 0 || u >= m.width || v >= m.height) continue;
              sum += at(u, v), ++n;
            }
          }
          b[static_cast<std::size_t>(y) * m.width + x] = static_cast<std::uint8_t>(sum / n);
        }
      }
      m.cells = b;
    }
  }
  const int block = 1 << shift;
  const int margin = static_cast<int>(uni(0, 4));
  m.pool_width = (m.width + block - 1) / block + 2 * margin;
  m.pool_height = (m.height + block - 1) / block + 2 * margin;
  m.pooled.assign(static_cast<std::size_t>(m.pool_width) * m.pool_height, 0);
  const bool noise = uni(0, 9) == 0;
  for (int y = 0; y < m.height; ++y) {
    for (int x = 0; x < m.width; ++x) {
      std::uint8_t& p = m.pooled[static_cast<std::size_t>(y / block + margin) * m.pool_width +
                                 x / block + margin];
      p = std::max(p, at(x, y));
    }
  }
  if (noise) {
    for (auto& c : m.pooled) c = static_cast<std::uint8_t>(uni(0, 255));
  }
  return m;
}

struct Counts {
  int matches = 0, stepped = 0, searches_only = 0, hessian = 0, refused = 0, evaluations = 0;
  int singular = 0, converged = 0, out_of_map = 0, rejected = 0;
};

// `scenarios` random scenarios; stalls on every channel with probability `stall`.
void random_matches(const std::string& configuration, int scenarios, double stall) {
  const RtlConfiguration& conf = rtltest::configuration(configuration);
  const accel::AcceleratorConfig& config = conf.config;
  const std::uint64_t seed = testing::test_seed(20261224u + (stall > 0 ? 1u : 0u));
  std::printf("seed %llu (configuration %s, %d scenarios, stall probability %.2f)\n",
              static_cast<unsigned long long>(seed), configuration.c_str(), scenarios, stall);
  std::mt19937_64 rng(seed);
  auto uni = [&](long lo, long hi) { return std::uniform_int_distribution<long>(lo, hi)(rng); };
  RtlBusOptions o;
  o.stall_probability = stall;
  o.stall_seed = seed + 7;
  rtltest::ModelAndRtl p(config, o);
  const accel::DatapathConfig& d = config.datapath;
  const int frac = d.coordinate_frac;
  const long cell = 1L << frac;
  const long angle_one = 1L << d.angle_bits();  // one radian
  const int max_steps = config.match_unit.max_search_steps();
  Counts n;
  for (int scenario = 0; scenario < scenarios && !::testing::Test::HasFailure(); ++scenario) {
    const int shift = static_cast<int>(uni(0, 9) == 0 ? uni(4, 7) : uni(0, 3));
    const Maps m = random_maps(rng, shift);
    p.write(reg::kMapRowLen, static_cast<std::uint32_t>(m.width));
    p.write(reg::kMapRows, static_cast<std::uint32_t>(m.height));
    auto stream = [&](StreamChannel ch, const std::vector<std::uint8_t>& bytes) {
      const std::uint64_t a = p.model.stream(ch, bytes), b = p.rtl.stream(ch, bytes);
      if (stall == 0) {
        EXPECT_EQ(a, b) << "stream clocks";
      }
    };
    stream(StreamChannel::kMap, m.cells);
    // Pooled: consistent, or its sizes off, or larger than the memory.
    std::vector<std::uint8_t> pooled = m.pooled;
    std::uint32_t pool_row_len = static_cast<std::uint32_t>(m.pool_width);
    const long pk = uni(0, 49);
    if (pk == 0) pool_row_len += 1;
    if (pk == 1) pooled.resize(config.match_unit.pooled_bytes + 4, 7);
    stream(StreamChannel::kPooledMap, pooled);
    p.write(reg::kPoolRowLen, pool_row_len);
    p.write(reg::kPoolRows, static_cast<std::uint32_t>(m.pool_height));
    p.write(reg::kPoolShift, static_cast<std::uint32_t>(shift));
    p.write(reg::kPoolX, static_cast<std::uint32_t>(uni(-2, 5)));
    p.write(reg::kPoolY, static_cast<std::uint32_t>(uni(-2, 5)));
    // The scan: points about the map, now and then anywhere in the format.
    const long kind = uni(0, 19);
    const long points = kind == 0 ? 0 : kind < 14 ? uni(1, 120) : uni(1, config.memory.scan_points);
    std::vector<std::uint8_t> scan;
    for (long k = 0; k < points; ++k) {
      for (int q = 0; q < 2; ++q) {
        const long extent = (q == 0 ? m.width : m.height) * cell;
        const long v = uni(0, 49) == 0 ? uni(INT32_MIN, INT32_MAX) : uni(-extent / 2, extent / 2);
        const auto u = static_cast<std::uint32_t>(static_cast<std::int32_t>(v));
        for (int b = 0; b < 4; ++b) scan.push_back(static_cast<std::uint8_t>(u >> (8 * b)));
      }
    }
    stream(StreamChannel::kScan, scan);
    p.write(reg::kPoints, static_cast<std::uint32_t>(points));
    for (long call = uni(1, 3); call > 0 && !::testing::Test::HasFailure(); --call) {
      // The pose on the map, or anywhere in the format (the coarse and trial poses saturate).
      const long coord_max = (1L << (d.coordinate().bits - 1)) - 1;
      const bool anywhere = uni(0, 19) == 0;
      p.write(reg::kPoseX, static_cast<std::uint32_t>(anywhere ? uni(-coord_max - 1, coord_max)
                                                               : uni(0, m.width * cell)));
      p.write(reg::kPoseY, static_cast<std::uint32_t>(anywhere ? uni(-coord_max - 1, coord_max)
                                                               : uni(0, m.height * cell)));
      p.write(reg::kPoseTheta, static_cast<std::uint32_t>(uni(-4 * angle_one, 4 * angle_one - 1)));
      p.write(reg::kTarget, static_cast<std::uint32_t>(uni(0, 1L << d.value_frac)));
      p.write(reg::kSearchSteps,
              static_cast<std::uint32_t>(uni(0, 29) == 0 ? max_steps + 1 : uni(0, max_steps)));
      // Angles: more of them with fewer points.
      const long angles = points > 200 ? uni(0, 3) : uni(0, 12);
      p.write(reg::kAngleSteps, static_cast<std::uint32_t>(angles));
      p.write(reg::kAngleStep, static_cast<std::uint32_t>(uni(-angle_one / 8, angle_one / 8)));
      p.write(reg::kIterations, static_cast<std::uint32_t>(uni(0, 9) == 0 ? 0 : uni(1, 12)));
      const bool step_control = uni(0, 1) == 1;
      const bool search_only = uni(0, 9) == 0;
      p.write(reg::kMatchFlags, (step_control ? reg::kMatchStepControl : 0u) |
                                    (search_only ? reg::kMatchSearchOnly : 0u));
      const long tk = uni(0, 9);
      p.write(reg::kTolerance, static_cast<std::uint32_t>(tk < 3   ? 0
                                                          : tk < 8 ? uni(0, cell / 4)
                                                          : tk < 9 ? uni(-cell, 2 * cell)
                                                                   : uni(-coord_max - 1, coord_max)));
      const long mk = uni(0, 9);
      p.write(reg::kMaxStep, static_cast<std::uint32_t>(mk < 5   ? 0
                                                        : mk < 9 ? uni(-cell, 4 * cell)
                                                                 : uni(-64 * cell, 64 * cell)));
      p.write(reg::kLengthScale, static_cast<std::uint32_t>(uni(0, 9) == 0 ? uni(-8 * cell, 0)
                                                                           : uni(0, 8 * cell)));
      // A changed MAP_ROW_LEN spoils the map's layout until the next transfer, even where the
      // sizes still describe the memory (twice the rows' length, half the rows).
      const bool relayout = m.height % 2 == 0 && uni(0, 29) == 0;
      if (relayout) {
        p.write(reg::kMapRowLen, static_cast<std::uint32_t>(2 * m.width));
        p.write(reg::kMapRows, static_cast<std::uint32_t>(m.height / 2));
      }
      const long mode_pick = uni(0, 39);
      const std::uint32_t mode = mode_pick == 0 ? reg::kCtrlModeSearch
                                 : mode_pick == 1 ? 0u
                                 : mode_pick < 8  ? reg::kCtrlModeHessian
                                                  : reg::kCtrlModeMatch;
      // A dropped beat (an oversize pooled map) has set the error bit: cleared, so that STATUS
      // tells this start's refusal.
      p.write(reg::kStatus, reg::kStatusDone | reg::kStatusError);
      const std::uint64_t before = cycles(p.model);
      p.write(reg::kCtrl, reg::kCtrlStart | mode);
      p.rtl.wait_for_interrupt();
      const std::string diff = compare(p);
      ASSERT_EQ(diff, "") << "seed " << seed << ", scenario " << scenario << " (map " << m.width
                          << "x" << m.height << ", pooled " << m.pool_width << "x"
                          << m.pool_height << ", " << points << " points, mode " << (mode >> 1)
                          << ")";
      const bool accepted = (p.model.read_register(reg::kStatus) & reg::kStatusError) == 0;
      if (!accepted) {
        ASSERT_EQ(cycles(p.model), before);
        ++n.refused;
      } else if (mode == reg::kCtrlModeHessian) {
        ASSERT_EQ(cycles(p.model) - before,
                  accel::evaluation_cycles(config, static_cast<std::int64_t>(points)));
        ++n.hessian;
      } else {
        const std::uint32_t status = p.model.read_register(reg::kMatchStatus);
        const std::uint32_t counts = p.model.read_register(reg::kMatchCounts);
        ++n.matches;
        n.searches_only += search_only;
        n.stepped += step_control && !search_only;
        n.evaluations += static_cast<int>(counts >> 16);
        if (counts >> 16) n.rejected += static_cast<int>((counts >> 16) - 1 - (counts & 0xFFFFu));
        n.out_of_map += (status & reg::kMatchOutOfMap) != 0;
        n.singular += (status & reg::kMatchSingular) != 0;
        n.converged += (status & reg::kMatchConverged) != 0;
      }
      if (relayout) {
        ASSERT_FALSE(accepted) << "a start after MAP_ROW_LEN changed, seed " << seed;
        p.write(reg::kMapRowLen, static_cast<std::uint32_t>(m.width));
        p.write(reg::kMapRows, static_cast<std::uint32_t>(m.height));
      }
      p.write(reg::kStatus, reg::kStatusDone | reg::kStatusError);
      ASSERT_EQ(p.rtl.read_register(reg::kStatus), 0u);
    }
  }
  std::printf(
      "%d matches (%d with step control, %d search only; %d evaluations, %d rejected trials; %d "
      "out of map, %d singular, %d converged), %d H/K calls, %d refused starts, %llu clocks of "
      "the RTL\n",
      n.matches, n.stepped, n.searches_only, n.evaluations, n.rejected, n.out_of_map, n.singular,
      n.converged,
      n.hessian, n.refused, static_cast<unsigned long long>(p.rtl.clocks()));
  // The mix the scenarios are meant to have.
  EXPECT_GT(n.matches, scenarios);
  EXPECT_GT(n.stepped, scenarios / 3);
  EXPECT_GT(n.evaluations, 4 * scenarios);
  EXPECT_GT(n.converged, scenarios / 20);
  EXPECT_GT(n.rejected, scenarios / 20);
  EXPECT_GT(n.hessian, scenarios / 10);
  EXPECT_GT(n.refused, scenarios / 20);
}

class RtlMatchUnit : public ::testing::TestWithParam<std::string> {};

// What the random scenarios do not reach: a start right after reset, a stray null beat after
// MAP_ROW_LEN changed, beats to TDEST 3, writes while busy.
TEST_P(RtlMatchUnit, EdgesOfTheStreamAndTheBus) {
  const accel::AcceleratorConfig& c = rtltest::configuration(GetParam()).config;
  rtltest::ModelAndRtl p(c, RtlBusOptions{});
  // The first access a start: an H/K call on the empty memories, accepted by both.
  p.write(reg::kCtrl, reg::kCtrlStart | reg::kCtrlModeHessian);
  p.rtl.wait_for_interrupt();
  EXPECT_EQ(compare(p), "");
  EXPECT_EQ(p.rtl.read_register(reg::kStatus) & reg::kStatusError, 0u);
  // A 64 x 32 map; then 128 x 16 (the same cells, another layout) and a null beat without
  // TLAST, which is no transfer: both refuse the start.
  std::vector<std::uint8_t> cells(64 * 32);
  for (std::size_t k = 0; k < cells.size(); ++k) cells[k] = static_cast<std::uint8_t>(k * 7);
  p.write(reg::kMapRowLen, 64);
  p.write(reg::kMapRows, 32);
  p.model.stream(StreamChannel::kMap, cells);
  p.rtl.stream(StreamChannel::kMap, cells);
  p.write(reg::kMapRowLen, 128);
  p.write(reg::kMapRows, 16);
  const RtlBus::StreamBeat stray{0, 0, false};
  p.rtl.stream_beats(StreamChannel::kMap, {&stray, 1});
  p.write(reg::kStatus, reg::kStatusDone | reg::kStatusError);
  p.write(reg::kCtrl, reg::kCtrlStart | reg::kCtrlModeHessian);
  p.rtl.wait_for_interrupt();
  EXPECT_EQ(compare(p), "");
  EXPECT_NE(p.rtl.read_register(reg::kStatus) & reg::kStatusError, 0u) << "stale layout accepted";
  p.write(reg::kMapRowLen, 64);
  p.write(reg::kMapRows, 32);
  // TDEST 3: dropped, the error bit set, the memories untouched (the next call equals the
  // model's, which never saw the beats).
  p.write(reg::kStatus, reg::kStatusDone | reg::kStatusError);
  const RtlBus::StreamBeat nowhere[2] = {{0xFFFFFFFFu, 0xF, false}, {0xFFFFFFFFu, 0xF, true}};
  p.rtl.stream_beats(static_cast<StreamChannel>(3), nowhere);
  EXPECT_NE(p.rtl.read_register(reg::kStatus) & reg::kStatusError, 0u) << "TDEST 3 beat";
  p.write(reg::kStatus, reg::kStatusDone | reg::kStatusError);
  p.write(reg::kPoseX, 20 << c.datapath.coordinate_frac);
  p.write(reg::kPoseY, 10 << c.datapath.coordinate_frac);
  p.write(reg::kCtrl, reg::kCtrlStart | reg::kCtrlModeHessian);
  p.rtl.wait_for_interrupt();
  EXPECT_EQ(compare(p), "");
  // A write to the unit's registers while busy: refused, the error bit set.
  p.write(reg::kStatus, reg::kStatusDone | reg::kStatusError);
  const std::uint32_t shift = p.rtl.read_register(reg::kPoolShift);
  p.rtl.start_without_waiting(true);
  p.rtl.write_register(reg::kPoolShift, shift ^ 5u);
  p.rtl.wait_for_interrupt();
  EXPECT_EQ(p.rtl.read_register(reg::kPoolShift), shift);
  EXPECT_NE(p.rtl.read_register(reg::kStatus) & reg::kStatusError, 0u) << "write while busy";
}

TEST_P(RtlMatchUnit, EqualsTheModelOnRandomMatches) {
  random_matches(GetParam(), 1500, 0.0);
}

// Stalls change the transfers' clocks, never a result or CYCLES.
TEST_P(RtlMatchUnit, RandomStallsChangeNothingButTransferTime) {
  random_matches(GetParam(), 150, 0.3);
}

// The build registers: FEATURES bit 2 and the unit's parameters.
TEST_P(RtlMatchUnit, BuildRegistersDescribeTheUnit) {
  const accel::AcceleratorConfig& c = rtltest::configuration(GetParam()).config;
  RtlBus rtl(c);
  accel::AcceleratorModel model(c);
  EXPECT_TRUE(rtl.read_register(reg::kFeatures) & reg::kFeatureMatchUnit);
  for (std::uint32_t a : {reg::kFeatures, reg::kParam4, reg::kParam5, reg::kPoolBytes}) {
    EXPECT_EQ(rtl.read_register(a), model.read_register(a)) << std::hex << a;
  }
  EXPECT_EQ(rtl.read_register(reg::kParam4) & 0xFFu,
            static_cast<std::uint32_t>(c.match_unit.search_lanes));
  EXPECT_EQ(rtl.read_register(reg::kPoolBytes), c.match_unit.pooled_bytes);
}

GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(RtlMatchUnit);
INSTANTIATE_TEST_SUITE_P(Configurations, RtlMatchUnit,
                         ::testing::ValuesIn(match_unit_configurations()),
                         [](const auto& param_info) {
                           return rtltest::test_name(param_info.param);
                         });

}  // namespace
}  // namespace nlocsm::rtlsim
