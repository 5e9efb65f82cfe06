// The accelerator's bus behaviour in RTL: handshake timing, random valid/ready stalls on both
// buses, the error bit (a map or scan larger than its memory, a start while busy, a write while
// busy), done and interrupt clearing, byte strobes and responses. The same on the gate-level
// netlists the build has.

#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "nlocsm/accel/accelerator_model.hpp"
#include "nlocsm/rtlsim/rtl_bus.hpp"
#include "nlocsm/rtlsim/rtl_configurations.hpp"
#include "rtl_test_support.hpp"

namespace nlocsm::rtlsim {
namespace {

namespace reg = accel::reg;
using accel::AcceleratorBus;
using accel::StreamChannel;
using rtltest::cycles;
using rtltest::results;

std::vector<std::uint8_t> scan_bytes(const std::vector<std::pair<int, int>>& cells, int frac) {
  std::vector<std::uint8_t> b;
  for (const auto& [x, y] : cells) {
    const std::int32_t xy[2] = {x * (1 << frac) + (1 << (frac - 1)),
                                y * (1 << frac) + (1 << (frac - 1))};
    const auto* p = reinterpret_cast<const std::uint8_t*>(xy);
    b.insert(b.end(), p, p + 8);
  }
  return b;
}

// A small valid call: a 16 x 16 map, a few points, pose and target set.
void load_call(AcceleratorBus& bus, const accel::AcceleratorConfig& c, int points = 5) {
  std::vector<std::uint8_t> cells(256);
  for (std::size_t k = 0; k < cells.size(); ++k) cells[k] = static_cast<std::uint8_t>(k * 7);
  bus.stream(StreamChannel::kMap, cells);
  bus.write_register(reg::kMapRowLen, 16);
  bus.write_register(reg::kMapRows, 16);
  std::vector<std::pair<int, int>> pts;
  for (int k = 0; k < points; ++k) pts.emplace_back(2 + k, 3 + 2 * k % 11);
  bus.stream(StreamChannel::kScan, scan_bytes(pts, c.datapath.coordinate_frac));
  bus.write_register(reg::kPoints, static_cast<std::uint32_t>(points));
  bus.write_register(reg::kPoseX, 3u << c.datapath.coordinate_frac);
  bus.write_register(reg::kPoseY, 1u << c.datapath.coordinate_frac);
  bus.write_register(reg::kPoseTheta, 12345);
  bus.write_register(reg::kTarget, 1u << c.datapath.value_frac);
}

class RtlBusProtocol : public ::testing::TestWithParam<rtltest::Model> {
 protected:
  const accel::AcceleratorConfig& config() const {
    return rtltest::configuration(GetParam().configuration).config;
  }
  RtlBusOptions options() const { return rtltest::options(GetParam().gate_level); }
};

// With a master that raises valid and ready at once, a register write and a read each take two
// clocks: the model's TimingConfig::bus_access_cycles is this figure.
TEST_P(RtlBusProtocol, RegisterAccessesTakeTheModelsClocks) {
  RtlBus bus(config(), options());
  bus.write_register(reg::kPoseX, 7);
  EXPECT_EQ(bus.last_access_clocks(),
            static_cast<std::uint64_t>(config().timing.bus_access_cycles));
  EXPECT_EQ(bus.read_register(reg::kPoseX), 7u);
  EXPECT_EQ(bus.last_access_clocks(),
            static_cast<std::uint64_t>(config().timing.bus_access_cycles));
  EXPECT_EQ(bus.last_response(), 0u);
  // A stream takes one clock per 32-bit beat, after the DMA engine's set-up.
  const std::vector<std::uint8_t> bytes(1001, 9);
  EXPECT_EQ(bus.stream(StreamChannel::kMap, bytes),
            config().timing.dma_setup_cycles + (bytes.size() + 3) / 4);
}

TEST_P(RtlBusProtocol, ResetStateReadsZero) {
  RtlBus bus(config(), options());
  for (std::uint32_t a = 0; a <= reg::kCyclesHi; a += 4) {
    if (a > reg::kScoreHi && a < reg::kResults) continue;
    EXPECT_EQ(bus.read_register(a), 0u) << "register 0x" << std::hex << a;
  }
  EXPECT_FALSE(bus.interrupt());
}

// Random stalls on both buses change how long transfers take, never what is computed, nor the
// clocks a call takes.
TEST_P(RtlBusProtocol, RandomStallsChangeNothingButTransferTime) {
  for (double p : {0.3, 0.7}) {
    const std::uint64_t seed = 77 + static_cast<std::uint64_t>(p * 10);
    std::printf("stall probability %.1f, seed %llu\n", p, static_cast<unsigned long long>(seed));
    RtlBusOptions o = options();
    o.stall_probability = p;
    o.stall_seed = seed;
    RtlBus rtl(config(), o);
    accel::AcceleratorModel model(config());
    // The stalls are real: accesses take longer than the two clocks of an eager master.
    std::uint64_t access_clocks = 0;
    for (int k = 0; k < 50; ++k) {
      rtl.write_register(reg::kTarget, 1);
      access_clocks += rtl.last_access_clocks();
    }
    EXPECT_GT(access_clocks, 50u * 2 + 25);
    std::mt19937_64 rng(seed);
    for (int call = 0; call < 40; ++call) {
      std::vector<std::uint8_t> cells(static_cast<std::size_t>(20 * 13));
      for (auto& c : cells) c = static_cast<std::uint8_t>(rng());
      std::vector<std::pair<int, int>> pts;
      const int n = 1 + static_cast<int>(rng() % 40);
      for (int k = 0; k < n; ++k) pts.emplace_back(rng() % 24 - 2, rng() % 17 - 2);
      const auto scan = scan_bytes(pts, config().datapath.coordinate_frac);
      const std::uint32_t theta = static_cast<std::uint32_t>(rng() % 400000) - 200000;
      const bool hessian = call % 3 != 0;
      std::uint64_t took[2];
      int side = 0;
      for (AcceleratorBus* bus :
           {static_cast<AcceleratorBus*>(&model), static_cast<AcceleratorBus*>(&rtl)}) {
        bus->stream(StreamChannel::kMap, cells);
        bus->write_register(reg::kMapRowLen, 20);
        bus->write_register(reg::kMapRows, 13);
        bus->stream(StreamChannel::kScan, scan);
        bus->write_register(reg::kPoints, static_cast<std::uint32_t>(n));
        bus->write_register(reg::kPoseTheta, theta);
        bus->write_register(reg::kTarget, 200);
        const std::uint64_t before = cycles(*bus);
        bus->write_register(reg::kCtrl, reg::kCtrlStart | (hessian ? reg::kCtrlModeHessian : 0));
        bus->wait_for_interrupt();
        took[side++] = cycles(*bus) - before;
        bus->write_register(reg::kStatus, reg::kStatusDone);
      }
      ASSERT_EQ(results(model), results(rtl))
          << "stall probability " << p << ", seed " << seed << ", call " << call;
      ASSERT_EQ(took[0], took[1]) << "call " << call;
    }
  }
}

TEST_P(RtlBusProtocol, OversizeTransfersSetTheErrorBitAndRefuseTheStart) {
  const accel::AcceleratorConfig& c = config();
  RtlBus bus(c, options());
  accel::AcceleratorModel model(c);
  for (AcceleratorBus* b :
       {static_cast<AcceleratorBus*>(&bus), static_cast<AcceleratorBus*>(&model)}) {
    load_call(*b, c);
    b->write_register(reg::kCtrl, reg::kCtrlStart | reg::kCtrlModeHessian);
    b->wait_for_interrupt();
    EXPECT_EQ(b->read_register(reg::kStatus), reg::kStatusDone);
    b->write_register(reg::kStatus, reg::kStatusDone);
    // A map one beat larger than the memory.
    b->stream(StreamChannel::kMap, std::vector<std::uint8_t>(c.memory.map_bytes + 4, 1));
    EXPECT_EQ(b->read_register(reg::kStatus), reg::kStatusError);
    const std::uint64_t before = cycles(*b);
    b->write_register(reg::kCtrl, reg::kCtrlStart);
    b->wait_for_interrupt();
    EXPECT_EQ(b->read_register(reg::kStatus), reg::kStatusDone | reg::kStatusError);
    EXPECT_EQ(cycles(*b), before);  // nothing ran
    for (std::uint32_t v : results(*b)) EXPECT_EQ(v, 0u);
    b->write_register(reg::kStatus, reg::kStatusDone | reg::kStatusError);
    EXPECT_EQ(b->read_register(reg::kStatus), 0u);
    // A new map transfer clears the overflow; a scan larger than the memory sets it again.
    load_call(*b, c);
    std::vector<std::pair<int, int>> many(c.memory.scan_points + 1, {1, 1});
    b->stream(StreamChannel::kScan, scan_bytes(many, c.datapath.coordinate_frac));
    EXPECT_EQ(b->read_register(reg::kStatus), reg::kStatusError);
    b->write_register(reg::kCtrl, reg::kCtrlStart);
    b->wait_for_interrupt();
    EXPECT_EQ(b->read_register(reg::kStatus), reg::kStatusDone | reg::kStatusError);
    b->write_register(reg::kStatus, reg::kStatusDone | reg::kStatusError);
    // The full memory is fine.
    many.pop_back();
    b->stream(StreamChannel::kScan, scan_bytes(many, c.datapath.coordinate_frac));
    b->write_register(reg::kPoints, c.memory.scan_points);
    b->write_register(reg::kCtrl, reg::kCtrlStart);
    b->wait_for_interrupt();
    EXPECT_EQ(b->read_register(reg::kStatus), reg::kStatusDone);
  }
}

// A start while busy is refused (error bit) and the running call finishes undisturbed; a write
// to a parameter register while busy is refused too.
TEST_P(RtlBusProtocol, StartAndWritesWhileBusyAreRefused) {
  const accel::AcceleratorConfig& c = config();
  accel::AcceleratorModel model(c);
  load_call(model, c, 60);
  model.write_register(reg::kCtrl, reg::kCtrlStart | reg::kCtrlModeHessian);
  const auto want = results(model);

  RtlBus bus(c, options());
  load_call(bus, c, 60);
  bus.start_without_waiting(true);
  EXPECT_EQ(bus.read_register(reg::kStatus), reg::kStatusBusy);
  bus.start_without_waiting(false);      // refused
  bus.write_register(reg::kPoseX, 999);  // refused
  EXPECT_EQ(bus.read_register(reg::kStatus), reg::kStatusBusy | reg::kStatusError);
  EXPECT_FALSE(bus.interrupt());
  bus.wait_for_interrupt();
  EXPECT_EQ(bus.read_register(reg::kStatus), reg::kStatusDone | reg::kStatusError);
  EXPECT_EQ(results(bus), want);
  EXPECT_EQ(cycles(bus), cycles(model));  // one call's clocks
  EXPECT_EQ(bus.read_register(reg::kPoseX), model.read_register(reg::kPoseX));
  // The stream waits while busy: TREADY is low, the transfer completes after the call.
  bus.start_without_waiting(true);
  const std::uint64_t t0 = bus.clocks();
  bus.stream(StreamChannel::kMap, std::vector<std::uint8_t>(256, 3));
  EXPECT_GT(bus.clocks() - t0, model.call_cycles(accel::CallMode::kHessian, 60) / 2);
}

TEST_P(RtlBusProtocol, DoneAndInterruptClearIndependentlyOfTheErrorBit) {
  const accel::AcceleratorConfig& c = config();
  RtlBus bus(c, options());
  load_call(bus, c);
  bus.write_register(reg::kCtrl, reg::kCtrlStart);
  bus.wait_for_interrupt();
  EXPECT_TRUE(bus.interrupt());
  bus.idle(10);
  EXPECT_TRUE(bus.interrupt());                         // a level: it stays until cleared
  bus.write_register(reg::kStatus, reg::kStatusError);  // the wrong bit: nothing changes
  EXPECT_TRUE(bus.interrupt());
  bus.write_register(reg::kStatus, reg::kStatusDone);
  EXPECT_FALSE(bus.interrupt());
  EXPECT_EQ(bus.read_register(reg::kStatus), 0u);
  // The next start clears done while it runs.
  bus.start_without_waiting(true);
  EXPECT_EQ(bus.read_register(reg::kStatus), reg::kStatusBusy);
  bus.wait_for_interrupt();
  EXPECT_EQ(bus.read_register(reg::kStatus), reg::kStatusDone);
}

TEST_P(RtlBusProtocol, ByteStrobesAndResponses) {
  const accel::AcceleratorConfig& c = config();
  RtlBus bus(c, options());
  EXPECT_EQ(bus.write_register_strobed(reg::kMapRowLen, 0x11223344, 0xF), 0u);
  EXPECT_EQ(bus.write_register_strobed(reg::kMapRowLen, 0xAABBCCDD, 0x5), 0u);
  EXPECT_EQ(bus.read_register(reg::kMapRowLen), 0x11BB33DDu);
  // The pose registers keep the coordinate format's bits and read back sign-extended.
  bus.write_register(reg::kPoseX, 0x7FFFFFFF);
  const int bits = c.datapath.coordinate().bits;
  EXPECT_EQ(bus.read_register(reg::kPoseX), 0xFFFFFFFFu);
  bus.write_register(reg::kPoseX, 1u << (bits - 2));
  EXPECT_EQ(bus.read_register(reg::kPoseX), 1u << (bits - 2));
  // Unmapped and read-only addresses answer SLVERR; reads of unmapped ones return 0.
  EXPECT_EQ(bus.write_register_strobed(0x38, 5, 0xF), 2u);
  EXPECT_EQ(bus.write_register_strobed(reg::kScoreLo, 5, 0xF), 2u);
  EXPECT_EQ(bus.write_register_strobed(reg::kBestOffset, 5, 0xF), 2u);
  EXPECT_EQ(bus.read_register(0x38), 0u);
  EXPECT_EQ(bus.last_response(), 2u);
  EXPECT_EQ(bus.read_register(reg::kResults + 2), 0u);  // unaligned
  EXPECT_EQ(bus.last_response(), 2u);
  EXPECT_THROW(bus.read_register(0x1000), std::out_of_range);
}

// Null beats (TKEEP 0) carry nothing: inside a transfer they are skipped, with TLAST they end it,
// and alone they are an empty transfer; a map that fills the memory exactly, ended by a null
// beat, is no overflow.
TEST_P(RtlBusProtocol, NullBeatsCarryNothing) {
  const accel::AcceleratorConfig& c = config();
  RtlBus bus(c, options());
  using Beat = RtlBus::StreamBeat;
  // 16 cells in four beats with null beats between and a null TLAST at the end.
  std::vector<Beat> beats;
  for (std::uint32_t b = 0; b < 4; ++b) {
    beats.push_back({0x04030201u * (b + 1), 0xF, false});
    beats.push_back({0xDEADBEEFu, 0x0, false});
  }
  beats.push_back({0, 0x0, true});
  bus.stream_beats(StreamChannel::kMap, beats);
  // A scan of two points with a null beat between x and y.
  const auto scan = scan_bytes({{1, 2}, {3, 3}}, c.datapath.coordinate_frac);
  std::vector<Beat> scan_beats = RtlBus::beats_of(scan);
  scan_beats.insert(scan_beats.begin() + 1, Beat{0x55555555u, 0x0, false});
  bus.stream_beats(StreamChannel::kScan, scan_beats);
  accel::AcceleratorModel model(c);
  std::vector<std::uint8_t> cells;
  for (std::uint32_t b = 0; b < 4; ++b) {
    for (std::uint32_t k = 0; k < 4; ++k)
      cells.push_back(static_cast<std::uint8_t>((k + 1) * (b + 1)));
  }
  model.stream(StreamChannel::kMap, cells);
  model.stream(StreamChannel::kScan, scan);
  for (AcceleratorBus* b :
       {static_cast<AcceleratorBus*>(&bus), static_cast<AcceleratorBus*>(&model)}) {
    b->write_register(reg::kMapRowLen, 4);
    b->write_register(reg::kMapRows, 4);
    b->write_register(reg::kPoints, 2);
    b->write_register(reg::kCtrl, reg::kCtrlStart);
    b->wait_for_interrupt();
    EXPECT_EQ(b->read_register(reg::kStatus), reg::kStatusDone);  // sizes agree: accepted
  }
  EXPECT_EQ(bus.read_register(reg::kScoreLo), model.read_register(reg::kScoreLo));
  EXPECT_GT(model.read_register(reg::kScoreLo), 0u);
  // An empty transfer: size 0, so a 4 x 4 map is refused.
  bus.write_register(reg::kStatus, reg::kStatusDone);
  const Beat empty{0, 0, true};
  bus.stream_beats(StreamChannel::kMap, {&empty, 1});
  bus.write_register(reg::kCtrl, reg::kCtrlStart);
  bus.wait_for_interrupt();
  EXPECT_EQ(bus.read_register(reg::kStatus), reg::kStatusDone | reg::kStatusError);
  bus.write_register(reg::kStatus, reg::kStatusDone | reg::kStatusError);
  // The whole memory, then a null TLAST beat: no overflow.
  std::vector<Beat> full(c.memory.map_bytes / 4 + 1, Beat{0x01010101u, 0xF, false});
  full.back() = Beat{0, 0, true};
  bus.stream_beats(StreamChannel::kMap, full);
  EXPECT_EQ(bus.read_register(reg::kStatus), 0u);
}

// A master that overlaps its transactions: the next write's address and data offered while the
// previous response waits, reads alongside. Every write lands, in order, and every read answers.
TEST_P(RtlBusProtocol, OverlappedTransactionsAllComplete) {
  for (double p : {0.0, 0.5}) {
    RtlBusOptions o = options();
    o.stall_probability = p;
    o.stall_seed = 5;
    RtlBus bus(config(), o);
    std::vector<RtlBus::RegisterWrite> writes;
    for (std::uint32_t k = 0; k < 40; ++k) {
      writes.push_back({reg::kMapRowLen, 1000 + k, 0xF});
      writes.push_back({reg::kPoints, 2000 + k, 0xF});
    }
    writes.push_back({0x38, 1, 0xF});  // unmapped: SLVERR, in its place
    const std::vector<std::uint32_t> reads(30, reg::kMapRows);
    const RtlBus::Responses r = bus.transact(writes, reads);
    ASSERT_EQ(r.write_responses.size(), writes.size());
    for (std::size_t k = 0; k + 1 < writes.size(); ++k) EXPECT_EQ(r.write_responses[k], 0u) << k;
    EXPECT_EQ(r.write_responses.back(), 2u);
    ASSERT_EQ(r.read_data.size(), reads.size());
    for (std::uint32_t v : r.read_data) EXPECT_EQ(v, 0u);  // MAP_ROWS was never written
    EXPECT_EQ(bus.read_register(reg::kMapRowLen), 1039u);
    EXPECT_EQ(bus.read_register(reg::kPoints), 2039u);
  }
}

// Search candidates near the end of the coordinate format saturate there, in both: the pose
// sits a few cells below the largest coordinate and the points far negative, so that they land
// on the map; candidates beyond the end all see the same saturated pose (a tie).
TEST_P(RtlBusProtocol, SearchSaturatesAtTheFormatsEnd) {
  const accel::AcceleratorConfig& c = config();
  RtlBus bus(c, options());
  accel::AcceleratorModel model(c);
  const int frac = c.datapath.coordinate_frac;
  const std::int64_t cell = std::int64_t{1} << frac;
  const std::int64_t max_cells = c.datapath.coordinate().max_raw() >> frac;  // 32767
  std::vector<std::pair<int, int>> pts;
  for (int k = 0; k < 9; ++k) pts.emplace_back(static_cast<int>(-max_cells + 5 + k % 4), 2 + k);
  std::vector<std::uint8_t> cells(256);
  for (std::size_t k = 0; k < cells.size(); ++k) cells[k] = static_cast<std::uint8_t>(k * 13);
  for (AcceleratorBus* b :
       {static_cast<AcceleratorBus*>(&bus), static_cast<AcceleratorBus*>(&model)}) {
    b->stream(StreamChannel::kMap, cells);
    b->write_register(reg::kMapRowLen, 16);
    b->write_register(reg::kMapRows, 16);
    b->stream(StreamChannel::kScan, scan_bytes(pts, frac));
    b->write_register(reg::kPoints, 9);
    b->write_register(reg::kPoseTheta, 0);
    b->write_register(reg::kPoseY, static_cast<std::uint32_t>(cell));
    b->write_register(reg::kSearchSteps, 6);
  }
  std::uint32_t nonzero = 0;
  for (std::int64_t below : {0, 1, 3, 5}) {
    for (AcceleratorBus* b :
         {static_cast<AcceleratorBus*>(&bus), static_cast<AcceleratorBus*>(&model)}) {
      b->write_register(reg::kPoseX, static_cast<std::uint32_t>((max_cells - below) * cell));
      b->write_register(reg::kCtrl, reg::kCtrlStart | reg::kCtrlModeSearch);
      b->wait_for_interrupt();
      b->write_register(reg::kStatus, reg::kStatusDone);
    }
    EXPECT_EQ(results(bus), results(model)) << below << " cells below the end";
    EXPECT_EQ(bus.read_register(reg::kBestOffset), model.read_register(reg::kBestOffset));
    EXPECT_EQ(cycles(bus), cycles(model));
    nonzero += model.read_register(reg::kScoreLo) > 0;
  }
  EXPECT_EQ(nonzero, 4u);  // the points do land on the map
}

// stream()'s beats: four bytes each, the last partial with TLAST, an empty transfer one null
// TLAST beat.
TEST(RtlBusStream, BeatsOf) {
  const std::vector<RtlBus::StreamBeat> none = RtlBus::beats_of({});
  ASSERT_EQ(none.size(), 1u);
  EXPECT_EQ(none[0].keep, 0u);
  EXPECT_TRUE(none[0].last);
  const std::vector<std::uint8_t> bytes{1, 2, 3, 4, 5, 6};
  const std::vector<RtlBus::StreamBeat> two = RtlBus::beats_of(bytes);
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(two[0].data, 0x04030201u);
  EXPECT_EQ(two[0].keep, 0xFu);
  EXPECT_FALSE(two[0].last);
  EXPECT_EQ(two[1].data, 0x0605u);
  EXPECT_EQ(two[1].keep, 0x3u);
  EXPECT_TRUE(two[1].last);
}

// A build without a read master has no slave memory on the master's port.
TEST(RtlBusStream, NoMemoryPortWithoutAReadMaster) {
  for (const RtlConfiguration& c : rtl_configurations()) {
    if (c.config.fetch.read_master) continue;
    RtlBus bus(c.config);
    EXPECT_THROW(bus.memory_port(), std::logic_error) << c.name;
  }
}

INSTANTIATE_TEST_SUITE_P(Configurations, RtlBusProtocol,
                         ::testing::ValuesIn(rtltest::models(false)), [](const auto& param_info) {
                           return rtltest::test_name(param_info.param.configuration);
                         });
// The same on the gate-level netlists this build has (ctest -L gate).
INSTANTIATE_TEST_SUITE_P(GateLevel, RtlBusProtocol, ::testing::ValuesIn(rtltest::models(true)),
                         [](const auto& param_info) {
                           return rtltest::test_name(param_info.param.configuration);
                         });

}  // namespace
}  // namespace nlocsm::rtlsim
