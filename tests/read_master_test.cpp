// The read master's model side: system memory, the fetch's rules and bursts, the build
// registers and the driver's check of them, and a fetch that loads the memories exactly as a
// stream of the same bytes does (registers and results after calls).

#include "nlocsm/accel/read_master.hpp"

#include <array>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "matcher_comparison.hpp"
#include "nlocsm/accel/accelerator_model.hpp"
#include "nlocsm/accel/fixed_point_engine.hpp"
#include "nlocsm/scan_matcher.hpp"
#include "nlocsm/sim/scenes.hpp"
#include "test_support.hpp"

namespace nlocsm::accel {
namespace {

AcceleratorConfig with_master(int data_bits = 64, int max_burst = 256) {
  AcceleratorConfig c;
  c.fetch.read_master = true;
  c.fetch.data_bits = data_bits;
  c.fetch.max_burst = max_burst;
  return c;
}

TEST(SystemMemory, BytesResponsesAndLimits) {
  SystemMemory m(1 << 20);
  const std::vector<std::uint8_t> b{1, 2, 3};
  m.write(4094, b);  // across a page
  EXPECT_EQ(m.byte(4094), 1);
  EXPECT_EQ(m.byte(4096), 3);
  EXPECT_EQ(m.byte(5000), 0);
  EXPECT_EQ(m.response(0, 8), kRespOkay);
  EXPECT_EQ(m.response((1 << 20) - 4, 8), kRespDecErr);
  m.fail(100, 1);
  EXPECT_EQ(m.response(96, 8), kRespSlvErr);
  EXPECT_EQ(m.response(104, 8), kRespOkay);
  EXPECT_THROW(m.write((1 << 20) - 2, b), std::out_of_range);
  // Spans across pages and past the end: what byte() reads, 0 where nothing was written.
  std::vector<std::uint8_t> page_data(5000);
  for (std::size_t k = 0; k < page_data.size(); ++k)
    page_data[k] = static_cast<std::uint8_t>(k * 7 + 1);
  m.write(8190, page_data);
  m.write((1 << 20) - 3, b);
  for (const auto& [at, n] : {std::pair<std::uint64_t, std::size_t>{8180, 5030},
                              {4090, 10},
                              {(1 << 20) - 6, 12},
                              {1 << 20, 4},
                              {700000, 9000}}) {
    std::vector<std::uint8_t> got(n, 0xAA);
    m.read(at, got);
    for (std::size_t k = 0; k < n; ++k) {
      ASSERT_EQ(got[k], m.byte(at + k)) << at << " + " << k;
      const std::uint64_t a = at + k;
      const std::uint8_t want = a >= 8190 && a < 8190 + 5000          ? page_data[a - 8190]
                                : a >= (1 << 20) - 3 && a < (1 << 20) ? b[a - ((1 << 20) - 3)]
                                : a == 4094 || a == 4095 || a == 4096 ? b[a - 4094]
                                                                      : 0;
      ASSERT_EQ(got[k], want) << at << " + " << k;
    }
  }
}

TEST(ReadMaster, BurstsNeverCross4KiBNorExceedTheLimit) {
  const std::uint64_t seed = testing::test_seed(7);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  const std::pair<int, int> kinds[] = {{64, 256}, {32, 256}, {64, 16}, {32, 16}};
  for (const auto& [bits, burst] : kinds) {
    const AcceleratorConfig c = with_master(bits, burst);
    const std::uint64_t beat = static_cast<std::uint64_t>(bits / 8);
    for (int t = 0; t < 2000; ++t) {
      const std::uint64_t addr = 4 * std::uniform_int_distribution<std::uint64_t>(0, 5000)(rng);
      const std::uint64_t len = std::uniform_int_distribution<std::uint64_t>(0, 20000)(rng);
      const std::vector<Burst> v = fetch_bursts(c, addr, len);
      std::uint64_t next = addr / beat * beat;
      for (const Burst& b : v) {
        ASSERT_EQ(b.address, next) << "seed " << seed;
        ASSERT_GE(b.beats, 1);
        ASSERT_LE(b.beats, burst);
        ASSERT_EQ(b.address / 4096, (b.address + b.beats * beat - 1) / 4096);
        next += b.beats * beat;
      }
      if (len == 0) {
        ASSERT_TRUE(v.empty());
      } else {
        ASSERT_GE(next, addr + len);
        ASSERT_LT(next - beat, addr + len);  // no beat beyond the last byte's
      }
    }
  }
}

// Fields that describe no read master are refused where a configuration enters (the model, the
// driver) and by the fetch's rules, whether or not the build has a master: data_bits 0 used to
// divide by zero, max_burst 0 to plan bursts forever.
TEST(ReadMaster, FetchConfigIsValidated) {
  struct Bad {
    const char* field;
    void (*set)(FetchConfig&);
  };
  const Bad bad[] = {
      {"data_bits", [](FetchConfig& f) { f.data_bits = 0; }},
      {"data_bits", [](FetchConfig& f) { f.data_bits = 16; }},
      {"data_bits", [](FetchConfig& f) { f.data_bits = 128; }},
      {"max_burst", [](FetchConfig& f) { f.max_burst = 0; }},
      {"max_burst", [](FetchConfig& f) { f.max_burst = -4; }},
      {"max_burst", [](FetchConfig& f) { f.max_burst = 257; }},
      {"address_bits", [](FetchConfig& f) { f.address_bits = -1; }},
      {"address_bits", [](FetchConfig& f) { f.address_bits = 12; }},
      {"address_bits", [](FetchConfig& f) { f.address_bits = 65; }},
      {"memory_latency_cycles", [](FetchConfig& f) { f.memory_latency_cycles = -1; }},
  };
  AcceleratorModel good(with_master());
  for (const Bad& b : bad) {
    for (bool master : {true, false}) {
      AcceleratorConfig c = with_master();
      c.fetch.read_master = master;
      b.set(c.fetch);
      try {
        validate(c.fetch);
        ADD_FAILURE() << b.field << " accepted";
      } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find(b.field), std::string::npos) << e.what();
      }
      EXPECT_THROW(AcceleratorModel{c}, std::invalid_argument) << b.field;
      EXPECT_THROW(AcceleratorDriver(good, c), std::invalid_argument) << b.field;
      EXPECT_THROW(FixedPointEngine{c}, std::invalid_argument) << b.field;
      EXPECT_THROW(fetch_bursts(c, 0x1000, 100), std::invalid_argument) << b.field;
      EXPECT_THROW(estimated_fetch_cycles(c, 100), std::invalid_argument) << b.field;
    }
  }
  // The edges of the ranges are fine.
  for (const auto& [bits, burst, address_bits] :
       {std::array<int, 3>{32, 1, 13}, {64, 256, 64}, {32, 16, 32}, {64, 255, 40}}) {
    FetchConfig f;
    f.read_master = true;
    f.data_bits = bits;
    f.max_burst = burst;
    f.address_bits = address_bits;
    f.memory_latency_cycles = 0;
    EXPECT_NO_THROW(validate(f)) << bits << " " << burst << " " << address_bits;
  }
  EXPECT_NO_THROW(validate(FetchConfig{}));
}

TEST(ReadMaster, RefusalsStateTheRule) {
  const AcceleratorConfig c = with_master();
  EXPECT_EQ(fetch_refusal(c, StreamChannel::kMap, 0x1000, 100), "");
  EXPECT_NE(fetch_refusal(c, StreamChannel::kMap, 0x1002, 100).find("multiple of 4"),
            std::string::npos);
  EXPECT_NE(fetch_refusal(c, StreamChannel::kMap, 0, c.memory.map_bytes + 1).find("exceeds"),
            std::string::npos);
  EXPECT_EQ(fetch_refusal(c, StreamChannel::kScan, 0, 8 * 512), "");
  EXPECT_NE(fetch_refusal(c, StreamChannel::kScan, 0, 8 * 512 + 1), "");
  EXPECT_NE(fetch_refusal(c, StreamChannel::kMap, 0xFFFFFFF0u, 32).find("address space"),
            std::string::npos);
}

TEST(BuildRegisters, ModelAnswersItsConfigAndTheDriverChecksThem) {
  AcceleratorConfig c = with_master(32, 16);
  AcceleratorModel m(c);
  EXPECT_EQ(m.read_register(reg::kId), reg::kIdValue);
  EXPECT_EQ(m.read_register(reg::kVersion), reg::kVersionValue);
  EXPECT_EQ(m.read_register(reg::kParam0), 15u | 14u << 8 | 17u << 16 | 6u << 24);
  EXPECT_EQ(m.read_register(reg::kMapBytes), c.memory.map_bytes);
  EXPECT_EQ(m.read_register(reg::kScanPoints), c.memory.scan_points);
  EXPECT_EQ(m.read_register(reg::kFeatures), 1u | 32u << 8 | 32u << 16 | 15u << 24);
  EXPECT_EQ(AcceleratorModel(AcceleratorConfig{}).read_register(reg::kFeatures), 0u);
  EXPECT_NO_THROW(AcceleratorDriver(m, c));
  AcceleratorConfig other = c;
  other.datapath.coordinate_frac = 14;
  other.memory.scan_points = 256;
  try {
    AcceleratorDriver d(m, other);
    FAIL() << "a driver for another build was accepted";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("COORD_FRAC: the hardware has 8, the driver's configuration 14"),
              std::string::npos)
        << what;
    EXPECT_NE(what.find("SCAN_POINTS"), std::string::npos) << what;
  }
  other = c;
  other.fetch.read_master = false;
  EXPECT_THROW(AcceleratorDriver(m, other), std::runtime_error);
  // Not an accelerator at all.
  struct Empty final : AcceleratorBus {
    void write_register(std::uint32_t, std::uint32_t) override {}
    std::uint32_t read_register(std::uint32_t) override { return 0; }
    std::uint64_t stream(StreamChannel, std::span<const std::uint8_t>) override { return 0; }
    void wait_for_interrupt() override {}
  } empty;
  try {
    AcceleratorDriver d(empty, AcceleratorConfig{});
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("ID register"), std::string::npos) << e.what();
  }
}

// Registers that a call leaves: everything readable.
std::vector<std::uint32_t> state(AcceleratorModel& m) {
  std::vector<std::uint32_t> v;
  for (std::uint32_t a = 0; a < 0x100; a += 4) v.push_back(m.read_register(a));
  return v;
}

TEST(ModelFetch, LoadsWhatTheStreamLoads) {
  const std::uint64_t seed = testing::test_seed(20261223u);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  auto uni = [&](long lo, long hi) { return std::uniform_int_distribution<long>(lo, hi)(rng); };
  const AcceleratorConfig c = with_master();
  AcceleratorModel fetching(c), streaming(c);
  int calls = 0;
  for (int t = 0; t < 200; ++t) {
    const int w = static_cast<int>(uni(1, 90)), h = static_cast<int>(uni(1, 90));
    std::vector<std::uint8_t> cells(static_cast<std::size_t>(w * h));
    for (auto& x : cells) x = static_cast<std::uint8_t>(uni(0, 255));
    const long n = uni(0, 40);
    std::vector<std::uint8_t> scan;
    for (long k = 0; k < 2 * n; ++k) {
      const auto v = static_cast<std::uint32_t>(uni(-(4L << 8), (100L << 8)));
      for (int b = 0; b < 4; ++b) scan.push_back(static_cast<std::uint8_t>(v >> (8 * b)));
    }
    if (uni(0, 4) == 0) scan.resize(scan.size() + static_cast<std::size_t>(uni(1, 7)));
    const std::uint64_t map_addr = 4 * static_cast<std::uint64_t>(uni(0, 1 << 20));
    const std::uint64_t scan_addr = 0x800000 + 4 * static_cast<std::uint64_t>(uni(0, 4096));
    fetching.write_system_memory(map_addr, cells);
    fetching.write_system_memory(scan_addr, scan);
    const auto points = static_cast<std::uint32_t>(uni(0, 9) == 0 ? n + 1 : n);
    for (AcceleratorModel* m : {&fetching, &streaming}) {
      m->write_register(reg::kMapRowLen, static_cast<std::uint32_t>(w));
      m->write_register(reg::kMapRows, static_cast<std::uint32_t>(h));
      m->write_register(reg::kPoints, points);
    }
    fetching.write_register(reg::kMapAddrLo, static_cast<std::uint32_t>(map_addr));
    fetching.write_register(reg::kMapLength, static_cast<std::uint32_t>(cells.size()));
    fetching.write_register(reg::kScanAddrLo, static_cast<std::uint32_t>(scan_addr));
    fetching.write_register(reg::kScanLength, static_cast<std::uint32_t>(scan.size()));
    fetching.write_register(reg::kFetch, reg::kFetchMap | reg::kFetchScan);
    ASSERT_EQ(fetching.read_register(reg::kStatus), reg::kStatusFetchDone);
    fetching.write_register(reg::kStatus, reg::kStatusFetchDone);
    streaming.stream(StreamChannel::kMap, cells);
    streaming.stream(StreamChannel::kScan, scan);
    for (int q = 0; q < 3; ++q) {
      const auto x = static_cast<std::uint32_t>(uni(0, w << 8)),
                 y = static_cast<std::uint32_t>(uni(0, h << 8));
      const auto th = static_cast<std::uint32_t>(uni(-400000, 400000));
      const std::uint32_t mode = static_cast<std::uint32_t>(uni(0, 2)) << 1;
      for (AcceleratorModel* m : {&fetching, &streaming}) {
        m->write_register(reg::kPoseX, x);
        m->write_register(reg::kPoseY, y);
        m->write_register(reg::kPoseTheta, th);
        m->write_register(reg::kTarget, 200);
        m->write_register(reg::kSearchSteps, 2);
        m->write_register(reg::kCtrl, reg::kCtrlStart | mode);
      }
      std::vector<std::uint32_t> a = state(fetching), b = state(streaming);
      // The fetch registers exist only on the fetching side.
      for (std::uint32_t r = reg::kMapAddrLo; r <= reg::kFetch; r += 4) a[r / 4] = b[r / 4] = 0;
      ASSERT_EQ(a, b) << "seed " << seed << ", round " << t;
      EXPECT_EQ(fetching.cycles(), streaming.cycles());
      for (AcceleratorModel* m : {&fetching, &streaming}) {
        m->write_register(reg::kStatus, reg::kStatusDone | reg::kStatusError);
      }
      ++calls;
    }
  }
  EXPECT_EQ(calls, 600);
}

TEST(ModelFetch, RefusalsAndErrors) {
  const AcceleratorConfig c = with_master();
  AcceleratorModel m(c);
  const std::vector<std::uint8_t> cells(64, 100);
  m.write_system_memory(0x1000, cells);
  m.write_register(reg::kMapRowLen, 8);
  m.write_register(reg::kMapRows, 8);
  m.write_register(reg::kMapAddrLo, 0x1002);  // not a multiple of 4
  m.write_register(reg::kMapLength, 64);
  m.write_register(reg::kFetch, reg::kFetchMap);
  EXPECT_EQ(m.read_register(reg::kStatus), reg::kStatusFetchDone | reg::kStatusError);
  m.write_register(reg::kStatus, 0x3F);
  m.write_register(reg::kMapAddrLo, 0x1000);
  m.system_memory().fail(0x1020, 1);
  m.write_register(reg::kFetch, reg::kFetchMap);
  EXPECT_EQ(m.read_register(reg::kStatus),
            reg::kStatusFetchDone | reg::kStatusFetchError | reg::kStatusError);
  m.write_register(reg::kStatus, 0x3F);
  m.write_register(reg::kCtrl, reg::kCtrlStart);  // the bad map refuses the start
  EXPECT_EQ(m.read_register(reg::kStatus), reg::kStatusDone | reg::kStatusError);
  m.write_register(reg::kStatus, 0x3F);
  m.system_memory().clear_failures();
  m.write_register(reg::kFetch, reg::kFetchMap);
  m.write_register(reg::kCtrl, reg::kCtrlStart);
  EXPECT_EQ(m.read_register(reg::kStatus), reg::kStatusFetchDone | reg::kStatusDone);
  m.write_register(reg::kStatus, 0x3F);
  // A zero-length fetch reads no beat (fetch_bursts plans none, as the RTL issues none): no
  // error at a 4-mod-8 address over a failing beat, nor past the memory's end, on a 64-bit bus.
  m.system_memory() = SystemMemory(1 << 20);
  m.system_memory().fail(0x2000, 8);
  for (const std::uint64_t at : {std::uint64_t{0x2004}, std::uint64_t{(1 << 20) + 4}}) {
    EXPECT_TRUE(fetch_bursts(c, at, 0).empty());
    EXPECT_FALSE(fetch_bytes(c, m.system_memory(), at, 0).error) << at;
    m.write_register(reg::kMapAddrLo, static_cast<std::uint32_t>(at));
    m.write_register(reg::kMapLength, 0);
    m.write_register(reg::kFetch, reg::kFetchMap);
    EXPECT_EQ(m.read_register(reg::kStatus), reg::kStatusFetchDone) << "at 0x" << std::hex << at;
    m.write_register(reg::kStatus, 0x3F);
    // One byte there does read the beat.
    m.write_register(reg::kMapLength, 1);
    m.write_register(reg::kFetch, reg::kFetchMap);
    EXPECT_EQ(m.read_register(reg::kStatus),
              reg::kStatusFetchDone | reg::kStatusFetchError | reg::kStatusError)
        << "at 0x" << std::hex << at;
    m.write_register(reg::kStatus, 0x3F);
  }
  // Without a master the registers are unmapped.
  AcceleratorModel plain{AcceleratorConfig{}};
  plain.write_register(reg::kMapLength, 5);
  EXPECT_EQ(plain.read_register(reg::kMapLength), 0u);
}

// End to end: the driver that fetches matches exactly as the one that streams.
TEST(ModelFetch, ScanMatcherOverTheFetchingDriverEqualsStreaming) {
  const sim::Scene scene = sim::indoor_scene();
  AcceleratorConfig fetching = with_master();
  MatchConfig mc = *profile_by_name("default");
  ScanMatcher a(scene.grid, mc, std::make_unique<FixedPointEngine>(fetching));
  ScanMatcher b(scene.grid, mc, std::make_unique<FixedPointEngine>(AcceleratorConfig{}));
  const std::uint64_t seed = testing::test_seed(5);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  testing::MatcherComparison cmp;
  cmp.offset = {0.1, -0.07, 0.04};
  cmp.what = "seed " + std::to_string(seed);
  testing::compare_matchers(scene, a, b, rng, cmp);
}

// A build with a read master whose driver streams anyway (FetchConfig::driver_fetches false):
// it matches and counts its transfers as the streaming driver of a build without one does, and
// the read master's registers stay untouched.
TEST(ModelFetch, DriverThatDoesNotFetchStreams) {
  const sim::Scene scene = sim::indoor_scene();
  AcceleratorConfig master = with_master();
  master.fetch.driver_fetches = false;
  MatchConfig mc = *profile_by_name("default");
  auto streaming = std::make_unique<FixedPointEngine>(master);
  auto plain = std::make_unique<FixedPointEngine>(AcceleratorConfig{});
  FixedPointEngine* fs = streaming.get();
  FixedPointEngine* fp = plain.get();
  ScanMatcher a(scene.grid, mc, std::move(streaming));
  ScanMatcher b(scene.grid, mc, std::move(plain));
  const std::uint64_t seed = testing::test_seed(6);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  testing::MatcherComparison c;
  c.scans = 2;
  c.what = "seed " + std::to_string(seed);
  c.before = [&] {
    fs->driver().reset_ledger();
    fp->driver().reset_ledger();
  };
  c.after = [&](const Pose2D&, const MatchResult&, const MatchResult&, int t) {
    const CycleLedger &ls = fs->driver().ledger(), &lp = fp->driver().ledger();
    EXPECT_GT(ls.map_transfers, 0u) << "scan " << t;
    EXPECT_EQ(ls.map_transfers, lp.map_transfers) << "scan " << t;
    EXPECT_EQ(ls.map_transfer_cycles, lp.map_transfer_cycles) << "scan " << t;
    EXPECT_EQ(ls.scan_transfer_cycles, lp.scan_transfer_cycles) << "scan " << t;
    EXPECT_EQ(ls.total(), lp.total()) << "scan " << t;
  };
  testing::compare_matchers(scene, a, b, rng, c);
  for (std::uint32_t r = reg::kMapAddrLo; r <= reg::kScanLength; r += 4) {
    EXPECT_EQ(fs->bus().read_register(r), 0u) << "register 0x" << std::hex << r;
  }
}

}  // namespace
}  // namespace nlocsm::accel
