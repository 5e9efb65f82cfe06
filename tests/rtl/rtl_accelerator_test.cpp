// The whole accelerator in RTL against accel::AcceleratorModel, register for register and clock
// for clock: random maps (off-size and oversize ones included), scans from one point to the scan
// memory's limit (points off the map, saturating coordinates), random poses, angles, targets and
// both modes, on every configuration this build simulates. Score, H, K, sum f^2, STATUS and the
// CYCLES register must be equal after every call; CYCLES must also equal the cycle model's count.
// The same scenarios (fewer of them) also run on the gate-level netlists the build has.

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "nlocsm/accel/accelerator_model.hpp"
#include "nlocsm/accel/read_master.hpp"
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

// RtlBus's slave memory with a random latency and back-pressure when the build has a read
// master (the seed follows the scenario seed).
RtlBusOptions memory_options(const accel::AcceleratorConfig& c, std::uint64_t seed,
                             bool gate_level) {
  RtlBusOptions o = rtltest::options(gate_level);
  if (c.fetch.read_master) {
    o.memory.ar_stall_probability = o.memory.r_stall_probability = 0.3;
    o.memory.latency_min = 1;
    o.memory.latency_max = 40;
    o.memory.seed = seed;
  }
  return o;
}

// The same bus operations on the model and on the RTL.
struct Pair : rtltest::ModelAndRtl {
  std::mt19937_64* fetch_rng = nullptr;  // with a read master: half the transfers are fetches
  int fetches = 0;
  Pair(const accel::AcceleratorConfig& c, std::uint64_t seed, bool gate_level)
      : ModelAndRtl(c, memory_options(c, seed, gate_level)) {}
  void stream(StreamChannel ch, const std::vector<std::uint8_t>& bytes) {
    if (fetch_rng && (*fetch_rng)() % 2 == 0 && fetch(ch, bytes)) return;
    const std::uint64_t m = model.stream(ch, bytes), r = rtl.stream(ch, bytes);
    EXPECT_EQ(m, r) << "stream clocks, " << bytes.size() << " bytes";
  }
  // The bytes from system memory at a random address (a multiple of 4, often a 4 KiB page's
  // end); false (nothing done) when the fetch would be refused: longer than the memory.
  bool fetch(StreamChannel ch, const std::vector<std::uint8_t>& bytes) {
    std::mt19937_64& rng = *fetch_rng;
    const bool map = ch == StreamChannel::kMap;
    const std::uint64_t base = map ? 0x0100'0000 : 0x0200'0000;
    const std::uint64_t address =
        rng() % 2 ? base + 4096 * (rng() % 16) - 4 * (rng() % 8) : base + 4 * (rng() % 100000);
    if (!accel::fetch_refusal(model.config(), ch, address, bytes.size()).empty()) return false;
    put(address, bytes);
    write(reg::addr_lo(ch), static_cast<std::uint32_t>(address));
    write(reg::length(ch), static_cast<std::uint32_t>(bytes.size()));
    write(reg::kFetch, reg::fetch_bit(ch));
    rtl.wait_for_interrupt();
    const std::uint32_t status = model.read_register(reg::kStatus);
    EXPECT_EQ(status, rtl.read_register(reg::kStatus)) << "STATUS after a fetch";
    EXPECT_TRUE(status & reg::kStatusFetchDone);
    write(reg::kStatus, reg::kStatusFetchDone);
    ++fetches;
    return true;
  }
};

// The build registers (constants): compared once, after construction.
std::vector<std::pair<std::string, std::uint32_t>> build_registers(AcceleratorBus& bus) {
  std::vector<std::pair<std::string, std::uint32_t>> v;
  const std::pair<const char*, std::uint32_t> named[] = {{"ID", reg::kId},
                                                         {"VERSION", reg::kVersion},
                                                         {"PARAM0", reg::kParam0},
                                                         {"PARAM1", reg::kParam1},
                                                         {"PARAM2", reg::kParam2},
                                                         {"PARAM3", reg::kParam3},
                                                         {"MAP_BYTES", reg::kMapBytes},
                                                         {"SCAN_POINTS", reg::kScanPoints},
                                                         {"FEATURES", reg::kFeatures}};
  for (const auto& [name, a] : named) v.emplace_back(name, bus.read_register(a));
  return v;
}

// Every other readable register, named, from one side.
std::vector<std::pair<std::string, std::uint32_t>> registers(AcceleratorBus& bus) {
  std::vector<std::pair<std::string, std::uint32_t>> v;
  const std::pair<const char*, std::uint32_t> named[] = {{"STATUS", reg::kStatus},
                                                         {"MAP_ROW_LEN", reg::kMapRowLen},
                                                         {"MAP_ROWS", reg::kMapRows},
                                                         {"POINTS", reg::kPoints},
                                                         {"POSE_X", reg::kPoseX},
                                                         {"POSE_Y", reg::kPoseY},
                                                         {"POSE_THETA", reg::kPoseTheta},
                                                         {"TARGET", reg::kTarget},
                                                         {"SCORE_LO", reg::kScoreLo},
                                                         {"SCORE_HI", reg::kScoreHi},
                                                         {"CTRL", reg::kCtrl},
                                                         {"SEARCH_STEPS", reg::kSearchSteps},
                                                         {"BEST_OFFSET", reg::kBestOffset},
                                                         {"MAP_ADDR_LO", reg::kMapAddrLo},
                                                         {"MAP_ADDR_HI", reg::kMapAddrHi},
                                                         {"MAP_LENGTH", reg::kMapLength},
                                                         {"SCAN_ADDR_LO", reg::kScanAddrLo},
                                                         {"SCAN_ADDR_HI", reg::kScanAddrHi},
                                                         {"SCAN_LENGTH", reg::kScanLength},
                                                         {"FETCH", reg::kFetch}};
  for (const auto& [name, a] : named) v.emplace_back(name, bus.read_register(a));
  const char* results[10] = {"H00", "H11", "H22", "H01", "H02", "H12", "K0", "K1", "K2", "SUM_F2"};
  for (int q = 0; q < 10; ++q) {
    v.emplace_back(std::string(results[q]) + ".lo", bus.read_register(reg::kResults + 8 * q));
    v.emplace_back(std::string(results[q]) + ".hi", bus.read_register(reg::kResults + 8 * q + 4));
  }
  return v;
}

// First difference, or empty.
std::string compare(Pair& p) {
  return rtltest::first_difference(registers(p.model), registers(p.rtl), p.model, p.rtl);
}

// Scenarios run on a gate-level netlist (the RTL runs 2,500).
constexpr int kGateLevelScenarios = 400;

struct Scenario {
  int width = 1, height = 1;
  std::vector<std::uint8_t> cells;
  std::vector<std::uint8_t> scan;  // two int32 per point
  std::uint32_t row_len = 1, rows = 1, points = 0;
};

Scenario random_scenario(const accel::AcceleratorConfig& c, std::mt19937_64& rng) {
  auto uni = [&](long lo, long hi) { return std::uniform_int_distribution<long>(lo, hi)(rng); };
  Scenario s;
  const long capacity = c.memory.map_bytes;
  const long kind = uni(0, 99);
  if (kind < 3) {  // the whole memory
    s.width = 512, s.height = static_cast<int>(capacity / 512);
  } else if (kind < 5) {  // larger than the memory
    s.width = 600, s.height = static_cast<int>(capacity / 600 + 3);
  } else {
    s.width = static_cast<int>(uni(1, 160)), s.height = static_cast<int>(uni(1, 160));
  }
  s.cells.resize(static_cast<std::size_t>(s.width) * s.height);
  const long style = uni(0, 3);
  for (auto& cell : s.cells) {
    const long r = uni(0, 99);
    cell = style == 0 ? static_cast<std::uint8_t>(uni(0, 255))
                      : static_cast<std::uint8_t>(r < 60   ? 0
                                                  : r < 80 ? 255
                                                           : uni(0, 255));
  }
  s.row_len = static_cast<std::uint32_t>(s.width);
  s.rows = static_cast<std::uint32_t>(s.height);
  if (uni(0, 49) == 0) s.row_len += static_cast<std::uint32_t>(uni(1, 3));  // inconsistent sizes
  if (uni(0, 99) == 0) s.row_len = 0;
  // Scan: 1 .. the memory's limit, sometimes more.
  const long cap = c.memory.scan_points;
  const long size_kind = uni(0, 29);
  const long n = size_kind < 12   ? uni(1, 24)
                 : size_kind < 21 ? uni(1, cap)
                 : size_kind < 29 ? cap
                                  : cap + uni(1, 8);
  const int frac = c.datapath.coordinate_frac;
  const long coord_max = (1L << (c.datapath.coordinate().bits - 1)) - 1;
  for (long k = 0; k < n; ++k) {
    long xy[2];
    for (int q = 0; q < 2; ++q) {
      const long extent = (q == 0 ? s.width : s.height) << frac;
      const long pick = uni(0, 99);
      xy[q] = pick < 85   ? uni(-extent / 2, extent + extent / 2)
              : pick < 95 ? uni(-coord_max - 1, coord_max)
                          : uni(INT32_MIN, INT32_MAX);  // bits above the format: dropped
    }
    for (long v : xy) {
      const auto u = static_cast<std::uint32_t>(static_cast<std::int32_t>(v));
      for (int b = 0; b < 4; ++b) s.scan.push_back(static_cast<std::uint8_t>(u >> (8 * b)));
    }
  }
  s.points = static_cast<std::uint32_t>(std::min(n, cap));
  if (uni(0, 49) == 0) s.points += 1;  // more points than stored: refused
  if (uni(0, 19) == 0) s.points = static_cast<std::uint32_t>(uni(0, std::min(n, cap)));
  return s;
}

// `scenarios` random scenarios on the RTL of a configuration, or on its gate-level netlist (the
// same scenarios: the first of the RTL's sequence, from the same seed).
void random_calls(const std::string& configuration, bool gate_level, int scenarios) {
  const RtlConfiguration* conf = &rtltest::configuration(configuration);
  const accel::AcceleratorConfig& config = conf->config;
  const std::uint64_t seed = testing::test_seed(
      20261216u + static_cast<unsigned>(std::hash<std::string>{}(configuration) % 1000));
  const char* what = gate_level ? "gate-level netlist" : "RTL";
  std::printf("seed %llu (configuration %s, %s, %d scenarios)\n",
              static_cast<unsigned long long>(seed), conf->name.c_str(), what, scenarios);
  std::mt19937_64 rng(seed);
  auto uni = [&](long lo, long hi) { return std::uniform_int_distribution<long>(lo, hi)(rng); };
  Pair p(config, seed, gate_level);
  std::mt19937_64 fetch_rng(seed + 1);
  if (config.fetch.read_master) p.fetch_rng = &fetch_rng;
  // The build registers are constants: equal once, equal always.
  ASSERT_EQ(build_registers(p.model), build_registers(p.rtl)) << what;
  const accel::DatapathConfig& d = config.datapath;
  const long coord_max = (1L << (d.coordinate().bits - 1)) - 1;
  const long angle_max = (1L << (d.angle().bits - 1)) - 1;
  const long value_max = (1L << (d.value().bits - 1)) - 1;
  int calls = 0, refused = 0, hessian_calls = 0, search_calls = 0;
  int compares = 0;
  for (int scenario = 0; scenario < scenarios && !::testing::Test::HasFailure(); ++scenario) {
    const Scenario s = random_scenario(config, rng);
    p.stream(StreamChannel::kMap, s.cells);
    p.write(reg::kMapRowLen, s.row_len);
    p.write(reg::kMapRows, s.rows);
    p.stream(StreamChannel::kScan, s.scan);
    p.write(reg::kPoints, s.points);
    const long n_calls = uni(1, 4);
    for (long q = 0; q < n_calls && !::testing::Test::HasFailure(); ++q) {
      const int frac = d.coordinate_frac;
      const long pick = uni(0, 9);
      auto pose = [&](int extent) {
        return pick < 8 ? uni(-(2L << frac), (static_cast<long>(extent) + 2) << frac)
                        : uni(-coord_max - 1, coord_max);
      };
      p.write(reg::kPoseX, static_cast<std::uint32_t>(pose(s.width)));
      p.write(reg::kPoseY, static_cast<std::uint32_t>(pose(s.height)));
      p.write(reg::kPoseTheta,
              static_cast<std::uint32_t>(uni(0, 9) == 0 ? uni(INT32_MIN, INT32_MAX)
                                                        : uni(-angle_max - 1, angle_max)));
      p.write(reg::kTarget,
              static_cast<std::uint32_t>(uni(0, 3) == 0 ? uni(-value_max - 1, value_max)
                                                        : uni(0, 1L << d.value_frac)));
      // Modes: H/K, score, search over a small window (a wide one with few points), and now and
      // then the invalid mode 3.
      const long m = uni(0, 19);
      const accel::CallMode mode = m < 10   ? accel::CallMode::kHessian
                                   : m < 14 ? accel::CallMode::kScore
                                            : accel::CallMode::kSearch;
      const bool hessian = mode == accel::CallMode::kHessian;
      // Windows up to about 1500 point evaluations (+-19 with a single point).
      const long widest = std::min<long>(
          accel::kSearchStepsMax,
          std::lround((std::sqrt(1500.0 / std::max<std::uint32_t>(s.points, 1)) - 1) / 2));
      const long steps = uni(0, widest);
      // Bits above the register's five are dropped.
      p.write(reg::kSearchSteps,
              static_cast<std::uint32_t>(steps | (uni(0, 9) == 0 ? uni(1, 99) << 5 : 0)));
      const std::uint32_t ctrl = m == 19 ? 3u << 1 : static_cast<std::uint32_t>(mode) << 1;
      const std::uint64_t before = cycles(p.model);
      p.write(reg::kCtrl, reg::kCtrlStart | ctrl);
      p.rtl.wait_for_interrupt();
      const std::string diff = compare(p);
      ++compares;
      ASSERT_EQ(diff, "") << what << ", seed " << seed << ", scenario " << scenario << ", call "
                          << q << " (mode " << (ctrl >> 1) << ", map " << s.width << "x" << s.height
                          << ", " << s.points << " points)";
      const std::uint64_t took = cycles(p.model) - before;
      const bool accepted = (p.model.read_register(reg::kStatus) & reg::kStatusError) == 0;
      if (accepted) {
        ASSERT_EQ(took,
                  p.model.call_cycles(mode, s.points,
                                      static_cast<int>(p.model.read_register(reg::kSearchSteps))))
            << "seed " << seed;
        ++calls;
        hessian_calls += hessian;
        search_calls += mode == accel::CallMode::kSearch;
      } else {
        ASSERT_EQ(took, 0u);
        ++refused;
      }
      p.write(reg::kStatus, reg::kStatusDone | reg::kStatusError);
      ASSERT_EQ(p.rtl.read_register(reg::kStatus), 0u);
      ASSERT_FALSE(p.rtl.interrupt());
    }
  }
  std::printf(
      "%d calls (%d H/K, %d search), %d refused starts, %d fetches, %d compares of every register "
      "and CYCLES, %llu clocks of the %s\n",
      calls, hessian_calls, search_calls, refused, p.fetches, compares,
      static_cast<unsigned long long>(p.rtl.clocks()), what);
  // The mix the scenarios are meant to have (2,500 give about 5,300 calls, 1,400 searches and
  // 900 refused starts; with a read master about half the transfers are fetches).
  if (config.fetch.read_master) {
    EXPECT_GT(p.fetches, scenarios * 4 / 5);
  }
  EXPECT_GT(search_calls, scenarios * 2 / 5);
  EXPECT_GT(calls, scenarios * 2);
  EXPECT_GT(refused, scenarios / 250);
}

// The RTL runs 2,500 scenarios, a gate-level netlist (ctest -L gate) 400: it simulates some 20
// times slower.
class RtlAccelerator : public ::testing::TestWithParam<rtltest::Model> {};

TEST_P(RtlAccelerator, EqualsTheModelOnRandomCalls) {
  const rtltest::Model& m = GetParam();
  random_calls(m.configuration, m.gate_level, m.gate_level ? kGateLevelScenarios : 2500);
}

INSTANTIATE_TEST_SUITE_P(Configurations, RtlAccelerator,
                         ::testing::ValuesIn(rtltest::models(false)), [](const auto& param_info) {
                           return rtltest::test_name(param_info.param.configuration);
                         });
INSTANTIATE_TEST_SUITE_P(GateLevel, RtlAccelerator, ::testing::ValuesIn(rtltest::models(true)),
                         [](const auto& param_info) {
                           return rtltest::test_name(param_info.param.configuration);
                         });

}  // namespace
}  // namespace nlocsm::rtlsim
