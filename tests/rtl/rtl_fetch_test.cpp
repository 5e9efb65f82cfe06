// The AXI4 read master in RTL (configurations with READ_MASTER = 1) against accel::AcceleratorModel
// and the AXI4 slave memory model of RtlBus (random latency, random ARREADY/RVALID back-pressure,
// seeds printed): fetched memories equal streamed ones (every register and CYCLES after calls),
// bursts exactly as fetch_bursts() plans them (never across 4 KiB, never beyond the limit),
// partial last beats, zero lengths, unaligned addresses and 4-mod-8 ones, RRESP errors (SLVERR,
// DECERR past the memory's end), refused fetches, AXI4-Lite and AXI4-Stream traffic during a
// fetch, and ScanMatcher over the fetching driver equal to --engine fixed.

#include <cstdio>
#include <random>
#include <span>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "axi_memory.hpp"
#include "matcher_comparison.hpp"
#include "nlocsm/accel/accelerator_model.hpp"
#include "nlocsm/accel/fixed_point_engine.hpp"
#include "nlocsm/accel/read_master.hpp"
#include "nlocsm/rtlsim/rtl_bus.hpp"
#include "nlocsm/rtlsim/rtl_configurations.hpp"
#include "nlocsm/scan_matcher.hpp"
#include "nlocsm/sim/scenes.hpp"
#include "rtl_test_support.hpp"
#include "test_support.hpp"

namespace nlocsm::rtlsim {
namespace {

namespace reg = accel::reg;
using accel::StreamChannel;

std::vector<std::string> master_configurations() {
  std::vector<std::string> v;
  for (const RtlConfiguration& c : rtl_configurations()) {
    if (c.config.fetch.read_master) v.push_back(c.name);
  }
  return v;
}

RtlBusOptions memory(double stall, int latency_min, int latency_max, std::uint64_t seed) {
  RtlBusOptions o;
  o.memory.ar_stall_probability = o.memory.r_stall_probability = stall;
  o.memory.latency_min = latency_min;
  o.memory.latency_max = latency_max;
  o.memory.seed = seed;
  o.memory.size = std::uint64_t{1} << 26;  // 64 MiB: reads beyond answer DECERR
  return o;
}

// The model and the RTL side by side; every readable register compared.
struct Rig : rtltest::ModelAndRtl {
  using ModelAndRtl::ModelAndRtl;
  // FETCH on both; the RTL runs to its interrupt.
  void fetch(std::uint32_t what) {
    write(reg::kFetch, what);
    rtl.wait_for_interrupt();
  }
  std::string compare() {
    for (std::uint32_t a = 0; a < 0x100; a += 4) {
      const std::uint32_t m = model.read_register(a), r = rtl.read_register(a);
      if (m != r) {
        char buf[120];
        std::snprintf(buf, sizeof buf, "register 0x%02x: model 0x%08x, RTL 0x%08x", a, m, r);
        return buf;
      }
    }
    return "";
  }
  // A call on both, compared after it, then STATUS cleared.
  std::string call(std::uint32_t mode, std::uint32_t x, std::uint32_t y, std::uint32_t theta) {
    write(reg::kPoseX, x);
    write(reg::kPoseY, y);
    write(reg::kPoseTheta, theta);
    write(reg::kTarget, 180);
    write(reg::kSearchSteps, 1);
    write(reg::kCtrl, reg::kCtrlStart | mode << 1);
    rtl.wait_for_interrupt();
    const std::string diff = compare();
    write(reg::kStatus, 0x3F);
    return diff;
  }
};

std::vector<std::uint8_t> random_bytes(std::size_t n, std::mt19937_64& rng) {
  std::vector<std::uint8_t> v(n);
  for (auto& b : v) b = static_cast<std::uint8_t>(rng());
  return v;
}

// Points as the driver writes them: two int32 in cells, coordinate format.
std::vector<std::uint8_t> random_scan(std::size_t points, int w, int h, int frac,
                                      std::mt19937_64& rng) {
  std::vector<std::uint8_t> v;
  for (std::size_t k = 0; k < 2 * points; ++k) {
    const int extent = (k % 2 == 0 ? w : h) + 4;
    const auto c = static_cast<std::uint32_t>(static_cast<std::int32_t>(
        static_cast<long>(rng() % static_cast<unsigned>(extent << frac)) - (2L << frac)));
    for (int b = 0; b < 4; ++b) v.push_back(static_cast<std::uint8_t>(c >> (8 * b)));
  }
  return v;
}

// An address a multiple of 4: anywhere, at a 4 KiB page's end, or 4 mod 8.
std::uint64_t random_address(std::uint64_t base, std::mt19937_64& rng) {
  switch (rng() % 3) {
    case 0:
      return base + 4 * (rng() % 200000);
    case 1:
      return base + 4096 * (1 + rng() % 64) - 4 * (1 + rng() % 16);
    default:
      return base + 8 * (rng() % 100000) + 4;
  }
}

class RtlFetch : public ::testing::TestWithParam<std::string> {
 protected:
  const accel::AcceleratorConfig& config() const {
    return rtltest::configuration(GetParam()).config;
  }
  // Every burst since the last check equals the plan of fetch_bursts(), and no rule was broken.
  static void expect_bursts(Rig& r, const std::vector<accel::Burst>& plan) {
    const auto& seen = r.rtl.memory_port().bursts();
    ASSERT_EQ(seen.size(), plan.size());
    for (std::size_t k = 0; k < plan.size(); ++k) {
      EXPECT_EQ(seen[k].address, plan[k].address) << "burst " << k;
      EXPECT_EQ(seen[k].beats, plan[k].beats) << "burst " << k;
    }
    EXPECT_EQ(r.rtl.memory_port().violations(), std::vector<std::string>{});
    r.rtl.memory_port().clear_log();
  }
};

// The model streams what the RTL fetches from memory; every register and CYCLES then agree
// after calls, under three memory behaviours.
TEST_P(RtlFetch, FetchedMemoriesEqualStreamedOnes) {
  const accel::AcceleratorConfig& c = config();
  struct Behaviour {
    double stall;
    int lo, hi;
  };
  int rounds = 0, calls = 0;
  for (const Behaviour& b :
       {Behaviour{0.0, 1, 1}, Behaviour{0.3, 1, 60}, Behaviour{0.7, 20, 200}}) {
    const std::uint64_t seed = testing::test_seed(4242 + static_cast<std::uint64_t>(b.hi));
    std::printf("memory: stall %.1f, latency %d..%d, seed %llu\n", b.stall, b.lo, b.hi,
                static_cast<unsigned long long>(seed));
    Rig r(c, memory(b.stall, b.lo, b.hi, seed));
    std::mt19937_64 rng(seed);
    for (int t = 0; t < 12 && !HasFailure(); ++t, ++rounds) {
      int w = 1 + static_cast<int>(rng() % 120), h = 1 + static_cast<int>(rng() % 120);
      if (t == 0) w = 512, h = static_cast<int>(c.memory.map_bytes / 512);  // the whole memory
      if (t == 1) w = h = 0;                                                // empty
      const auto cells = random_bytes(static_cast<std::size_t>(w) * h, rng);
      std::size_t points = t == 2 ? c.memory.scan_points : rng() % 200;
      auto scan = random_scan(points, w, h, c.datapath.coordinate_frac, rng);
      if (rng() % 4 == 0 && points < c.memory.scan_points) {
        scan.resize(scan.size() + 1 + rng() % 7);  // a partial point
      }
      const std::uint64_t map_at = random_address(0x100000, rng);
      const std::uint64_t scan_at = random_address(0x2000000, rng);
      r.rtl.write_system_memory(map_at, cells);
      r.rtl.write_system_memory(scan_at, scan);
      r.set_buffer(StreamChannel::kMap, map_at, cells.size());
      r.set_buffer(StreamChannel::kScan, scan_at, scan.size());
      // The RTL fetches (both in one command, or one by one); the model streams.
      r.rtl.memory_port().clear_log();
      if (rng() % 2) {
        r.rtl.write_register(reg::kFetch, reg::kFetchMap | reg::kFetchScan);
        r.rtl.wait_for_interrupt();
      } else {
        r.rtl.write_register(reg::kFetch, reg::kFetchMap);
        r.rtl.wait_for_interrupt();
        r.rtl.write_register(reg::kFetch, reg::kFetchScan);
        r.rtl.wait_for_interrupt();
      }
      ASSERT_EQ(r.rtl.read_register(reg::kStatus), reg::kStatusFetchDone);
      r.rtl.write_register(reg::kStatus, reg::kStatusFetchDone);
      auto plan = accel::fetch_bursts(c, map_at, cells.size());
      const auto scan_plan = accel::fetch_bursts(c, scan_at, scan.size());
      plan.insert(plan.end(), scan_plan.begin(), scan_plan.end());
      expect_bursts(r, plan);
      r.model.stream(StreamChannel::kMap, cells);
      r.model.stream(StreamChannel::kScan, scan);
      r.write(reg::kMapRowLen, static_cast<std::uint32_t>(w));
      r.write(reg::kMapRows, static_cast<std::uint32_t>(h));
      r.write(reg::kPoints, static_cast<std::uint32_t>(points));
      for (int q = 0; q < 4; ++q, ++calls) {
        const std::uint32_t x = static_cast<std::uint32_t>(rng() % ((w + 1) << 8));
        const std::uint32_t y = static_cast<std::uint32_t>(rng() % ((h + 1) << 8));
        const std::uint32_t mode = static_cast<std::uint32_t>(q % 3);
        ASSERT_EQ(r.call(mode, x, y, static_cast<std::uint32_t>(rng() % 100000)), "")
            << "seed " << seed << ", round " << t << ", call " << q << ", map " << w << "x" << h
            << " at 0x" << std::hex << map_at << ", scan at 0x" << scan_at;
      }
    }
    std::printf("  most bursts in flight: %zu\n", r.rtl.memory_port().max_outstanding());
    if (b.hi > 1) {
      EXPECT_GT(r.rtl.memory_port().max_outstanding(), 1u);
    }
  }
  std::printf("%d rounds, %d calls\n", rounds, calls);
}

// Lengths and addresses at the edges: zero, partial last beats (1..3 bytes over a word), 4 mod
// 8 with a 64-bit bus, page ends, and more beats than one burst holds; the model fetches too.
TEST_P(RtlFetch, EdgeLengthsAndAddresses) {
  const accel::AcceleratorConfig& c = config();
  const std::uint64_t seed = testing::test_seed(99);
  std::printf("memory seed %llu\n", static_cast<unsigned long long>(seed));
  Rig r(c, memory(0.4, 1, 30, seed));
  std::mt19937_64 rng(seed);
  const auto data = random_bytes(3 * 4096 * 8, rng);
  r.put(0x40000, data);
  const std::uint64_t lengths[] = {0,
                                   1,
                                   2,
                                   3,
                                   4,
                                   5,
                                   6,
                                   7,
                                   8,
                                   9,
                                   12,
                                   13,
                                   255,
                                   4093,
                                   4096,
                                   4100,
                                   16 * 8 + 4,
                                   256 * 8 + 3,
                                   2 * 4096 * 8 + 1};
  const std::uint64_t addresses[] = {0x40000, 0x40004, 0x40ffc, 0x40ff8, 0x40ff4, 0x41000 - 256};
  int cases = 0;
  for (std::uint64_t a : addresses) {
    for (std::uint64_t n : lengths) {
      r.rtl.memory_port().clear_log();
      r.set_buffer(StreamChannel::kMap, a, n);
      r.fetch(reg::kFetchMap);
      expect_bursts(r, accel::fetch_bursts(c, a, n));
      r.write(reg::kStatus, 0x3F);
      r.write(reg::kMapRowLen, static_cast<std::uint32_t>(n));
      r.write(reg::kMapRows, n == 0 ? 0u : 1u);
      // A scan along the row, fetched too (its length not a multiple of 8 now and then).
      const auto scan =
          random_scan(1 + rng() % 30, static_cast<int>(n) + 1, 1, c.datapath.coordinate_frac, rng);
      const std::uint64_t scan_at = 0x80000 + 4 * (rng() % 2048);
      r.put(scan_at, scan);
      const std::uint64_t scan_len = scan.size() - (rng() % 3 == 0 ? 1 + rng() % 7 : 0);
      r.set_buffer(StreamChannel::kScan, scan_at, scan_len);
      r.fetch(reg::kFetchScan);
      r.rtl.memory_port().clear_log();
      r.write(reg::kPoints, static_cast<std::uint32_t>(scan_len / 8));
      ASSERT_EQ(r.compare(), "") << "seed " << seed << ", map at 0x" << std::hex << a << std::dec
                                 << ", " << n << " bytes";
      r.write(reg::kStatus, 0x3F);
      for (std::uint32_t mode = 0; mode < 3; ++mode) {
        ASSERT_EQ(r.call(mode, static_cast<std::uint32_t>(rng() % ((n + 1) << 8)), 0x80, 1234), "")
            << "seed " << seed << ", map at 0x" << std::hex << a << std::dec << ", " << n
            << " bytes, mode " << mode;
      }
      ++cases;
    }
  }
  EXPECT_EQ(cases, 6 * 19);
}

// A refused fetch reads nothing and changes nothing but STATUS (error and fetch done at once).
TEST_P(RtlFetch, RefusedFetchesReadNothing) {
  const accel::AcceleratorConfig& c = config();
  const std::uint64_t seed = testing::test_seed(5);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  Rig r(c, memory(0.0, 1, 1, seed));
  std::mt19937_64 rng(seed);
  const auto cells = random_bytes(40 * 30, rng);
  r.put(0x1000, cells);
  r.set_buffer(StreamChannel::kMap, 0x1000, cells.size());
  r.fetch(reg::kFetchMap);
  r.write(reg::kStatus, 0x3F);
  r.write(reg::kMapRowLen, 40);
  r.write(reg::kMapRows, 30);
  const auto scan = random_scan(20, 40, 30, c.datapath.coordinate_frac, rng);
  r.model.stream(StreamChannel::kScan, scan);
  r.rtl.stream(StreamChannel::kScan, scan);
  r.write(reg::kPoints, 20);
  ASSERT_EQ(r.call(1, 20 << 8, 15 << 8, 0), "");
  r.rtl.memory_port().clear_log();
  const std::uint64_t top =
      c.fetch.address_bits >= 64 ? ~std::uint64_t{0} : std::uint64_t{1} << c.fetch.address_bits;
  struct Bad {
    StreamChannel ch;
    std::uint64_t address, length;
  };
  const Bad bad[] = {{StreamChannel::kMap, 0x1001, 16},
                     {StreamChannel::kMap, 0x1002, 16},
                     {StreamChannel::kMap, 0x1003, 0},
                     {StreamChannel::kScan, 0x2006, 16},
                     {StreamChannel::kMap, 0x1000, c.memory.map_bytes + 4},
                     {StreamChannel::kScan, 0x1000, 8 * c.memory.scan_points + 1},
                     {StreamChannel::kMap, top - 8, 16}};
  for (const Bad& b : bad) {
    ASSERT_NE(accel::fetch_refusal(c, b.ch, b.address, b.length), "");
    r.set_buffer(b.ch, b.address, b.length);
    r.fetch(b.ch == StreamChannel::kMap ? reg::kFetchMap : reg::kFetchMap | reg::kFetchScan);
    EXPECT_EQ(r.rtl.read_register(reg::kStatus), reg::kStatusFetchDone | reg::kStatusError);
    ASSERT_EQ(r.compare(), "") << "0x" << std::hex << b.address << " + " << b.length;
    EXPECT_TRUE(r.rtl.memory_port().bursts().empty());
    r.write(reg::kStatus, 0x3F);
    // Restore the good buffers' registers; the memories still hold the first fetch.
    r.set_buffer(StreamChannel::kMap, 0x1000, cells.size());
    r.set_buffer(StreamChannel::kScan, 0x1000, 0);
    ASSERT_EQ(r.call(1, 20 << 8, 15 << 8, 0), "");
  }
  // The length registers keep the bits that hold their memories' sizes.
  r.write(reg::kMapLength, 0xFFFFFFFFu);
  r.write(reg::kScanLength, 0xFFFFFFFFu);
  EXPECT_EQ(r.compare(), "");
  EXPECT_LT(r.rtl.read_register(reg::kMapLength), 2 * c.memory.map_bytes);
}

// An RRESP error (SLVERR inside the buffer, DECERR past the memory's end) sets fetch error and
// error, and the memory it filled refuses the next start until a good transfer.
TEST_P(RtlFetch, ReadErrorsAreReported) {
  const accel::AcceleratorConfig& c = config();
  const std::uint64_t seed = testing::test_seed(17);
  std::printf("memory seed %llu\n", static_cast<unsigned long long>(seed));
  Rig r(c, memory(0.3, 1, 20, seed));
  std::mt19937_64 rng(seed);
  const auto cells = random_bytes(64 * 64, rng);
  const auto scan = random_scan(50, 64, 64, c.datapath.coordinate_frac, rng);
  r.put(0x10000, cells);
  r.put(0x20000, scan);
  r.write(reg::kMapRowLen, 64);
  r.write(reg::kMapRows, 64);
  r.write(reg::kPoints, 50);
  r.set_buffer(StreamChannel::kScan, 0x20000, scan.size());
  for (int k = 0; k < 3; ++k) {
    // k 0: SLVERR in one map beat; 1: SLVERR in the scan; 2: the map runs past the memory's end.
    for (accel::SystemMemory* m : {&r.rtl.system_memory(), &r.model.system_memory()}) {
      if (k == 0) m->fail(0x10000 + 1000, 1);
      if (k == 1) m->fail(0x20000 + 100, 3);
    }
    const std::uint64_t end = std::uint64_t{1} << 26;
    if (k == 2) {
      std::vector<std::uint8_t> tail(cells.begin(), cells.begin() + 2048);
      r.put(end - 2048, tail);
      r.set_buffer(StreamChannel::kMap, end - 2048, cells.size());
    } else {
      r.set_buffer(StreamChannel::kMap, 0x10000, cells.size());
    }
    r.fetch(reg::kFetchMap | reg::kFetchScan);
    EXPECT_EQ(r.rtl.read_register(reg::kStatus),
              reg::kStatusFetchDone | reg::kStatusFetchError | reg::kStatusError)
        << "case " << k;
    ASSERT_EQ(r.compare(), "") << "case " << k;
    r.write(reg::kStatus, 0x3F);
    // The start is refused: done and error at once, CYCLES unchanged.
    const std::uint64_t refused_at = r.model.cycles();
    ASSERT_EQ(r.call(1, 30 << 8, 30 << 8, 0), "") << "case " << k;
    EXPECT_EQ(r.model.cycles(), refused_at);
    r.rtl.system_memory().clear_failures();
    r.model.system_memory().clear_failures();
    r.set_buffer(StreamChannel::kMap, 0x10000, cells.size());
    r.fetch(reg::kFetchMap | reg::kFetchScan);
    r.write(reg::kStatus, 0x3F);
    const std::uint64_t before = r.model.cycles();
    ASSERT_EQ(r.call(1, 30 << 8, 30 << 8, 0), "") << "case " << k;
    EXPECT_GT(r.model.cycles(), before) << "case " << k;
  }
  // A zero-length fetch reads no beat (fetch_bursts plans none, the RTL issues none): no error at
  // a 4-mod-8 address over a failing beat, nor past the memory's end (the model used to count a
  // beat there on a 64-bit bus).
  const std::uint64_t end = std::uint64_t{1} << 26;
  for (accel::SystemMemory* m : {&r.rtl.system_memory(), &r.model.system_memory()}) {
    m->fail(0x10000 + 1000, 8);
  }
  for (const std::uint64_t at : {std::uint64_t{0x10000 + 1004}, end + 4}) {
    ASSERT_EQ(accel::fetch_refusal(c, StreamChannel::kMap, at, 0), "");
    r.rtl.memory_port().clear_log();
    r.set_buffer(StreamChannel::kMap, at, 0);
    r.fetch(reg::kFetchMap);
    EXPECT_EQ(r.rtl.read_register(reg::kStatus), reg::kStatusFetchDone)
        << "at 0x" << std::hex << at;
    ASSERT_EQ(r.compare(), "") << "at 0x" << std::hex << at;
    EXPECT_TRUE(r.rtl.memory_port().bursts().empty());
    r.write(reg::kStatus, 0x3F);
  }
}

// The driver's ledger counts estimated_fetch_cycles() for a fetch (the memory's latency once,
// a clock per burst, a clock per 32-bit word). With that latency and no back-pressure the RTL's
// fetch, from the FETCH write to the interrupt (RtlBus::last_wait_clocks()), takes at most a few
// clocks more, and no less than the estimate without its latency and burst clocks (the master
// keeps bursts in flight, so their clocks mostly hide; a zero-length fetch issues no burst).
TEST_P(RtlFetch, EstimatedFetchCyclesMatchTheRtl) {
  // The FETCH write's handshake, the refusal checks and the interrupt (measured: 4).
  constexpr std::uint64_t kFetchSlack = 8;
  const accel::AcceleratorConfig& c = config();
  const int latency = c.fetch.memory_latency_cycles;
  Rig r(c, memory(0.0, latency, latency, 1));
  std::mt19937_64 rng(1);
  const auto data = random_bytes(c.memory.map_bytes, rng);
  r.put(0x100000, data);
  for (const std::uint64_t n :
       {std::uint64_t{0}, std::uint64_t{4}, std::uint64_t{100}, std::uint64_t{4096},
        std::uint64_t{40000}, std::uint64_t{c.memory.map_bytes}}) {
    r.set_buffer(StreamChannel::kMap, 0x100000, n);
    r.fetch(reg::kFetchMap);
    ASSERT_EQ(r.rtl.read_register(reg::kStatus), reg::kStatusFetchDone);
    const std::uint64_t took = r.rtl.last_wait_clocks();
    const std::uint64_t estimate = accel::estimated_fetch_cycles(c, n);
    std::printf("%llu bytes: %llu clocks, estimated %llu\n", static_cast<unsigned long long>(n),
                static_cast<unsigned long long>(took), static_cast<unsigned long long>(estimate));
    const std::uint64_t hidden =
        static_cast<std::uint64_t>(latency) + accel::fetch_bursts(c, 0x100000, n).size();
    EXPECT_LE(took, estimate + kFetchSlack) << n << " bytes";
    EXPECT_GE(took + hidden, estimate) << n << " bytes";
    r.write(reg::kStatus, 0x3F);
  }
}

// AXI4-Lite and AXI4-Stream traffic while a fetch runs. Defined: register reads and writes of
// the call's parameters go on (OKAY); writes to the fetch's addresses and lengths, a second
// FETCH and a start are refused (error; the start also done, CYCLES unchanged); the stream
// waits (TREADY low) until the fetch ends, so the memory both write holds the later transfer;
// a fetch into a channel whose stream transfer is open is refused, into the other one it runs.
TEST_P(RtlFetch, TrafficDuringAFetch) {
  const accel::AcceleratorConfig& c = config();
  const int frac = c.datapath.coordinate_frac;
  for (double stall : {0.0, 0.5}) {
    const std::uint64_t seed = testing::test_seed(300 + static_cast<std::uint64_t>(stall * 10));
    std::printf("stalls %.1f on every bus, seed %llu\n", stall,
                static_cast<unsigned long long>(seed));
    RtlBusOptions o = memory(stall, 10, 80, seed);
    o.stall_probability = stall;
    o.stall_seed = seed;
    Rig r(c, o);
    std::mt19937_64 rng(seed);
    const auto cells = random_bytes(256 * 200, rng);
    const auto fetched_scan = random_scan(300, 256, 200, frac, rng);
    const auto streamed_scan = random_scan(120, 256, 200, frac, rng);
    r.put(0x300000, cells);
    r.put(0x400004, fetched_scan);
    r.set_buffer(StreamChannel::kMap, 0x300000, cells.size());
    r.set_buffer(StreamChannel::kScan, 0x400004, fetched_scan.size());
    r.write(reg::kMapRowLen, 256);
    r.write(reg::kMapRows, 200);
    r.write(reg::kPoints, 120);
    // The RTL's fetch starts; the model's runs at once.
    r.write(reg::kFetch, reg::kFetchMap | reg::kFetchScan);
    const std::vector<RtlBus::RegisterWrite> writes = {
        {reg::kPoseX, 100u << frac, 0xF},
        {reg::kTarget, 190, 0xF},
        {reg::kMapAddrLo, 0x500000, 0xF},  // refused during the fetch
        {reg::kFetch, reg::kFetchScan, 0xF}};
    const std::vector<std::uint32_t> reads = {reg::kStatus, reg::kId, reg::kMapLength};
    const RtlBus::Responses resp = r.rtl.transact(writes, reads);
    r.model.write_register(reg::kPoseX, 100u << frac);
    r.model.write_register(reg::kTarget, 190);
    EXPECT_EQ(resp.write_responses, (std::vector<std::uint32_t>{0, 0, 0, 0}));
    EXPECT_TRUE(resp.read_data[0] & reg::kStatusFetching);
    EXPECT_EQ(resp.read_data[1], reg::kIdValue);
    EXPECT_EQ(resp.read_data[2], cells.size());
    EXPECT_TRUE(r.rtl.read_register(reg::kStatus) & reg::kStatusError);
    const std::uint64_t cycles_before = rtltest::cycles(r.rtl);
    r.rtl.write_register(reg::kCtrl, reg::kCtrlStart | reg::kCtrlModeHessian);  // refused
    EXPECT_EQ(r.rtl.read_register(reg::kStatus) &
                  (reg::kStatusDone | reg::kStatusError | reg::kStatusFetching),
              reg::kStatusDone | reg::kStatusError | reg::kStatusFetching);
    EXPECT_EQ(rtltest::cycles(r.rtl), cycles_before);
    EXPECT_EQ(r.rtl.read_register(reg::kMapAddrLo), 0x300000u);
    r.rtl.write_register(reg::kStatus, reg::kStatusDone | reg::kStatusError);
    // The stream waits for the fetch, then replaces the fetched scan.
    ASSERT_TRUE(r.rtl.read_register(reg::kStatus) & reg::kStatusFetching);
    const std::uint64_t t0 = r.rtl.clocks();
    r.rtl.stream(StreamChannel::kScan, streamed_scan);
    const std::uint64_t took = r.rtl.clocks() - t0;
    EXPECT_GT(took, cells.size() / 4) << "the stream did not wait for the fetch";
    EXPECT_EQ(r.rtl.read_register(reg::kStatus), reg::kStatusFetchDone);
    r.model.stream(StreamChannel::kScan, streamed_scan);
    r.rtl.write_register(reg::kStatus, 0x3F);
    r.model.write_register(reg::kStatus, 0x3F);
    ASSERT_EQ(r.compare(), "");
    for (int q = 0; q < 4; ++q) {
      ASSERT_EQ(r.call(static_cast<std::uint32_t>(q % 3),
                       static_cast<std::uint32_t>((60 + 30 * q) << frac),
                       static_cast<std::uint32_t>((50 + 20 * q) << frac),
                       static_cast<std::uint32_t>(q * 7000)),
                "")
          << "call " << q;
    }
    // An open stream transfer on the scan channel: a scan fetch is refused, a map fetch runs.
    const std::vector<RtlBus::StreamBeat> beats = RtlBus::beats_of(streamed_scan);
    r.rtl.stream_beats(StreamChannel::kScan, std::span(beats).first(40));
    r.rtl.write_register(reg::kFetch, reg::kFetchScan);
    r.rtl.wait_for_interrupt();
    EXPECT_EQ(r.rtl.read_register(reg::kStatus), reg::kStatusFetchDone | reg::kStatusError);
    r.rtl.write_register(reg::kStatus, 0x3F);
    r.rtl.memory_port().clear_log();
    r.rtl.write_register(reg::kFetch, reg::kFetchMap);
    r.rtl.wait_for_interrupt();
    EXPECT_EQ(r.rtl.read_register(reg::kStatus), reg::kStatusFetchDone);
    EXPECT_FALSE(r.rtl.memory_port().bursts().empty());
    r.rtl.write_register(reg::kStatus, 0x3F);
    // The rest of the stream's transfer: the scan memory holds all of it.
    r.rtl.stream_beats(StreamChannel::kScan, std::span(beats).subspan(40));
    ASSERT_EQ(r.compare(), "");
    ASSERT_EQ(r.call(1, 90u << frac, 80u << frac, 3000), "");
    EXPECT_EQ(r.rtl.memory_port().violations(), std::vector<std::string>{});
  }
}

// The driver at the RTL: it refuses another build, and NLO-CSM over the fetching driver gives
// exactly what --engine fixed (the model, streaming) gives.
TEST_P(RtlFetch, ScanMatcherOverTheFetchingDriverEqualsFixed) {
  const accel::AcceleratorConfig& c = config();
  {
    RtlBus bus(c);
    accel::AcceleratorConfig other = c;
    other.fetch.max_burst = c.fetch.max_burst == 16 ? 256 : 16;
    try {
      accel::AcceleratorDriver d(bus, other);
      FAIL() << "the driver accepted another build";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("M_AXI_MAX_BURST"), std::string::npos) << e.what();
    }
  }
  accel::AcceleratorConfig fixed = c;
  fixed.fetch = {};
  const sim::Scene scene = sim::indoor_scene();
  MatchConfig mc = *profile_by_name("default");
  const std::uint64_t seed = testing::test_seed(8);
  std::printf("memory: stall 0.3, latency 1..50, seed %llu\n",
              static_cast<unsigned long long>(seed));
  RtlBusOptions o = memory(0.3, 1, 50, seed);
  o.memory.size = std::uint64_t{1} << 32;  // the driver's buffers (FetchConfig) lie at 256 MiB
  auto rtl_engine = std::make_unique<accel::FixedPointEngine>(std::make_unique<RtlBus>(c, o), c);
  accel::FixedPointEngine* fr = rtl_engine.get();
  ScanMatcher on_rtl(scene.grid, mc, std::move(rtl_engine));
  ScanMatcher on_model(scene.grid, mc, std::make_unique<accel::FixedPointEngine>(fixed));
  std::mt19937_64 rng(seed);
  testing::MatcherComparison cmp;
  cmp.scans = 2;
  cmp.what = "seed " + std::to_string(seed);
  testing::compare_matchers(scene, on_model, on_rtl, rng, cmp);
  // It did fetch: the slave memory saw the bursts.
  auto& bus = static_cast<RtlBus&>(fr->bus());
  EXPECT_FALSE(bus.memory_port().bursts().empty());
  EXPECT_EQ(bus.memory_port().violations(), std::vector<std::string>{});
}

GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(RtlFetch);
INSTANTIATE_TEST_SUITE_P(Configurations, RtlFetch, ::testing::ValuesIn(master_configurations()),
                         [](const auto& param_info) {
                           return rtltest::test_name(param_info.param);
                         });

}  // namespace
}  // namespace nlocsm::rtlsim
