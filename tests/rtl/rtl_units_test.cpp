// Each RTL unit against the model's function for it (accel::Cordic, accel::FixedPointDatapath),
// in both datapath variants: shared (one point per slot of six clocks) and pipelined (a new
// input every clock, its latency the cycle model's stage clocks), each also with registered
// products (REGISTERED_PRODUCTS = 1) where that changes the unit. Inputs are random over the
// formats' whole ranges, so saturating values occur; the CORDIC is swept over its whole angle
// register plus the edges 0, +-pi/2, +-pi.

#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <verilated.h>

#include "Vcoordinate_unit_pipelined.h"
#include "Vcoordinate_unit_pipelined_registered.h"
#include "Vcoordinate_unit_shared.h"
#include "Vcoordinate_unit_shared_registered.h"
#include "Vcordic.h"
#include "Vcordic_precise.h"
#include "Vgradient_unit_pipelined.h"
#include "Vgradient_unit_pipelined_registered.h"
#include "Vgradient_unit_shared.h"
#include "Vmap_read_controller_pipelined.h"
#include "Vmap_read_controller_pipelined_registered.h"
#include "Vmap_read_controller_shared.h"
#include "Vmap_read_controller_shared_registered.h"
#include "Vmatrix_mac_pipelined.h"
#include "Vmatrix_mac_shared.h"
#include "Vmatrix_multiplier_pipelined.h"
#include "Vmatrix_multiplier_pipelined_registered.h"
#include "Vmatrix_multiplier_shared.h"
#include "Vmatrix_multiplier_shared_registered.h"
#include "nlocsm/accel/fixed_point_datapath.hpp"
#include "nlocsm/accel/pipeline_timing.hpp"
#include "verilated_unit.hpp"

namespace nlocsm::accel {
namespace {

using rtlsim::testing::bits_of;
using rtlsim::testing::sext;

// A unit whose registers start random (`--x-initial unique`): nothing may rely on zeros.
template <class M>
struct Unit : rtlsim::testing::VerilatedUnit<M> {
  using rtlsim::testing::VerilatedUnit<M>::m;
  using rtlsim::testing::VerilatedUnit<M>::tick;
  // One slot of the shared datapath: phases 0..5, outputs written at the last.
  void slot() {
    for (int ph = 0; ph < 6; ++ph) {
      m->ph = static_cast<std::uint8_t>(ph);
      if constexpr (requires { m->slot_end; }) m->slot_end = ph == 5;
      tick();
    }
  }
};

const DatapathConfig kPaper;  // the RTL units are built with the defaults

std::int64_t random_raw(std::mt19937_64& rng, const FixedFormat& f) {
  return std::uniform_int_distribution<std::int64_t>(f.min_raw(), f.max_raw())(rng);
}

// A pipelined unit's latency: its stage's clocks in the cycle model (stage 0..4 = subtask 1..5).
int pipelined_clocks(int stage, bool registered) {
  TimingConfig t;
  t.initiation_interval = 1;
  t.registered_products = registered;
  return stage_clocks(t)[static_cast<std::size_t>(stage)];
}

unsigned seed_for(const char* test) {
  const unsigned s = 1216u + static_cast<unsigned>(std::hash<std::string>{}(test) % 10000);
  std::printf("seed %u\n", s);
  return s;
}

// The CORDIC of `d`'s widths, every `step`-th value of its angle register and the edges.
template <class M>
void run_cordic(const DatapathConfig& d, std::int64_t step, int at_least) {
  const Cordic model(d.sincos(), d.cordic_iterations, d.angle_bits());
  const FixedFormat angle = d.angle();
  Unit<M> u;
  u.m->rst = 1;
  u.tick();
  u.tick();
  u.m->rst = 0;
  std::vector<std::int64_t> angles;
  const double scale = std::ldexp(1.0, d.angle_bits());
  for (double edge :
       {0.0, std::numbers::pi / 2, -std::numbers::pi / 2, std::numbers::pi, -std::numbers::pi}) {
    const auto raw = static_cast<std::int64_t>(std::llround(edge * scale));
    for (int k = -3; k <= 3; ++k) angles.push_back(raw + k);
  }
  // A prime step, so that every residue of the low bits occurs, and both ends.
  for (std::int64_t a = angle.min_raw(); a <= angle.max_raw(); a += step) angles.push_back(a);
  angles.push_back(angle.max_raw());
  int compared = 0;
  for (std::int64_t a : angles) {
    u.m->angle = static_cast<std::uint32_t>(bits_of(a, angle.bits));
    u.m->start = 1;
    u.tick();
    u.m->start = 0;
    int clocks = 1;
    while (!u.m->finishing) u.tick(), ++clocks;
    u.tick();
    ++clocks;
    ASSERT_EQ(clocks, model.latency_cycles());
    const SinCos want = model.compute(a);
    const std::int64_t s = sext(u.m->sin_out, d.sincos_bits), c = sext(u.m->cos_out, d.sincos_bits);
    const double rad = static_cast<double>(a) / scale;
    ASSERT_EQ(s, want.sin) << "angle raw " << a << " (" << rad << " rad)";
    ASSERT_EQ(c, want.cos) << "angle raw " << a << " (" << rad << " rad)";
    ++compared;
  }
  EXPECT_GT(compared, at_least);
}

TEST(RtlCordic, EqualsTheModelOverTheAngleRegister) {
  run_cordic<Vcordic>(kPaper, 37, 28000);
}
TEST(RtlCordic, PreciseWidthsEqualTheModel) {
  run_cordic<Vcordic_precise>(precise_datapath(), 1009, 33000);
}

// The coordinate unit: S_i and dS_i/dtheta from a point, the pose and sin/cos.
template <class M>
void run_coordinate(bool pipelined, const char* name, bool registered = false) {
  const unsigned seed = seed_for(name);
  std::mt19937_64 rng(seed);
  FixedPointDatapath dp(kPaper);
  const FixedFormat cf = kPaper.coordinate(), sf = kPaper.sincos();
  Unit<M> u;
  std::uniform_real_distribution<double> angle(-4.0, 4.0);
  int compared = 0;
  for (int batch = 0; batch < 400; ++batch) {
    // Pose and sin/cos are registers of the call: constant for a batch of points.
    PoseRegisters pose;
    const bool extreme = batch % 4 == 0;
    auto coord = [&] {
      return extreme ? random_raw(rng, cf)
                     : std::uniform_int_distribution<std::int64_t>(-(4000 << 8), 4000 << 8)(rng);
    };
    pose.x = coord();
    pose.y = coord();
    pose.trig = batch % 8 == 1 ? SinCos{random_raw(rng, sf), random_raw(rng, sf)}
                               : dp.cordic().compute_radians(angle(rng));
    u.m->pose_x = static_cast<std::uint32_t>(bits_of(pose.x, cf.bits));
    u.m->pose_y = static_cast<std::uint32_t>(bits_of(pose.y, cf.bits));
    u.m->sin_theta = static_cast<std::uint16_t>(bits_of(pose.trig.sin, sf.bits));
    u.m->cos_theta = static_cast<std::uint16_t>(bits_of(pose.trig.cos, sf.bits));
    std::vector<PointRegister> points(50);
    for (auto& p : points) p = {coord(), coord()};
    const int latency = pipelined ? pipelined_clocks(0, registered) : 0;
    for (std::size_t k = 0; k < points.size() + latency; ++k) {
      if (k < points.size()) {
        u.m->px = static_cast<std::uint32_t>(bits_of(points[k].x, cf.bits));
        u.m->py = static_cast<std::uint32_t>(bits_of(points[k].y, cf.bits));
      }
      pipelined ? u.tick() : u.slot();
      const long out = pipelined ? static_cast<long>(k) - latency + 1 : static_cast<long>(k);
      if (out < 0 || out >= static_cast<long>(points.size())) continue;
      const CoordinateOutput want = dp.coordinate_unit(points[out], pose);
      const std::int64_t got[4] = {sext(u.m->sx, cf.bits), sext(u.m->sy, cf.bits),
                                   sext(u.m->dsx, cf.bits), sext(u.m->dsy, cf.bits)};
      const std::int64_t exp[4] = {want.sx, want.sy, want.dsx, want.dsy};
      const char* names[4] = {"sx", "sy", "dsx", "dsy"};
      for (int q = 0; q < 4; ++q) {
        ASSERT_EQ(got[q], exp[q]) << names[q] << ", seed " << seed << ", batch " << batch
                                  << ", point " << out;
      }
      ++compared;
    }
  }
  EXPECT_EQ(compared, 400 * 50);
}

TEST(RtlCoordinateUnit, SharedEqualsTheModel) {
  run_coordinate<Vcoordinate_unit_shared>(false, "coordinate shared");
}
TEST(RtlCoordinateUnit, PipelinedEqualsTheModel) {
  run_coordinate<Vcoordinate_unit_pipelined>(true, "coordinate pipelined");
}
TEST(RtlCoordinateUnit, SharedRegisteredEqualsTheModel) {
  run_coordinate<Vcoordinate_unit_shared_registered>(false, "coordinate shared registered", true);
}
TEST(RtlCoordinateUnit, PipelinedRegisteredEqualsTheModel) {
  run_coordinate<Vcoordinate_unit_pipelined_registered>(true, "coordinate pipelined registered",
                                                        true);
}

// The gradient unit: M, grad M and f from four cells, the weights and the target.
template <class M>
void run_gradient(bool pipelined, const char* name, bool registered = false) {
  const unsigned seed = seed_for(name);
  std::mt19937_64 rng(seed);
  FixedPointDatapath dp(kPaper);
  const FixedFormat cf = kPaper.coordinate(), vf = kPaper.value(), gf = kPaper.gradient(),
                    rf = kPaper.residual();
  Unit<M> u;
  std::uniform_int_distribution<int> byte(0, 255), frac(0, (1 << kPaper.coordinate_frac) - 1);
  int compared = 0;
  for (int batch = 0; batch < 200; ++batch) {
    // The target is a register of the call; values outside [0, 1] make f saturate.
    const std::int64_t target =
        batch % 3 == 0 ? random_raw(rng, vf) : std::int64_t{1} << kPaper.value_frac;
    u.m->target = static_cast<std::uint16_t>(bits_of(target, vf.bits));
    struct In {
      CoordinateOutput c;
      MapReadOutput m;
    };
    std::vector<In> ins(100);
    for (auto& in : ins) {
      in.c.sx = frac(rng);  // x0 = y0 = 0: the weights are the fractional parts
      in.c.sy = frac(rng);
      in.c.dsx = random_raw(rng, cf);
      in.c.dsy = random_raw(rng, cf);
      const int style = byte(rng) % 4;  // flat, saturated, random
      for (auto& cell : in.m.cells)
        cell = static_cast<std::uint8_t>(style == 0 ? 0 : style == 1 ? 255 : byte(rng));
    }
    const int latency = pipelined ? pipelined_clocks(2, registered) : 0;
    for (std::size_t k = 0; k < ins.size() + latency; ++k) {
      if (k < ins.size()) {
        const In& in = ins[k];
        u.m->cell_00 = in.m.cells[0];
        u.m->cell_10 = in.m.cells[1];
        u.m->cell_01 = in.m.cells[2];
        u.m->cell_11 = in.m.cells[3];
        u.m->frac_x = static_cast<std::uint8_t>(in.c.sx);
        u.m->frac_y = static_cast<std::uint8_t>(in.c.sy);
        u.m->dsx = static_cast<std::uint32_t>(bits_of(in.c.dsx, cf.bits));
        u.m->dsy = static_cast<std::uint32_t>(bits_of(in.c.dsy, cf.bits));
      }
      pipelined ? u.tick() : u.slot();
      const long out = pipelined ? static_cast<long>(k) - latency + 1 : static_cast<long>(k);
      if (out < 0 || out >= static_cast<long>(ins.size())) continue;
      const GradientOutput want = dp.gradient_unit(ins[out].c, ins[out].m, target);
      const std::int64_t got[5] = {sext(u.m->gx, gf.bits), sext(u.m->gy, gf.bits),
                                   sext(u.m->f, rf.bits), sext(u.m->dsx_out, cf.bits),
                                   sext(u.m->dsy_out, cf.bits)};
      const std::int64_t exp[5] = {want.gx, want.gy, want.f, ins[out].c.dsx, ins[out].c.dsy};
      const char* names[5] = {"gx", "gy", "f", "dsx (passed on)", "dsy (passed on)"};
      for (int q = 0; q < 5; ++q) {
        ASSERT_EQ(got[q], exp[q]) << names[q] << ", seed " << seed << ", batch " << batch
                                  << ", input " << out;
      }
      ++compared;
    }
  }
  EXPECT_EQ(compared, 200 * 100);
}

TEST(RtlGradientUnit, SharedEqualsTheModel) {
  run_gradient<Vgradient_unit_shared>(false, "gradient shared");
}
TEST(RtlGradientUnit, PipelinedEqualsTheModel) {
  run_gradient<Vgradient_unit_pipelined>(true, "gradient pipelined");
}
TEST(RtlGradientUnit, PipelinedRegisteredEqualsTheModel) {
  run_gradient<Vgradient_unit_pipelined_registered>(true, "gradient pipelined registered", true);
}

// The matrix multiplier: j from the gradient and dS/dtheta; f passes through.
template <class M>
void run_multiplier(bool pipelined, const char* name, bool registered = false) {
  const unsigned seed = seed_for(name);
  std::mt19937_64 rng(seed);
  FixedPointDatapath dp(kPaper);
  const FixedFormat cf = kPaper.coordinate(), gf = kPaper.gradient(), rf = kPaper.residual(),
                    jf = kPaper.jacobian();
  Unit<M> u;
  struct In {
    GradientOutput g;
    CoordinateOutput c;
  };
  std::vector<In> ins(20000);
  for (std::size_t k = 0; k < ins.size(); ++k) {
    In& in = ins[k];
    in.g.gx = random_raw(rng, gf);
    in.g.gy = random_raw(rng, gf);
    in.g.f = random_raw(rng, rf);
    // Full-range dS saturates j3; small ones are the common case.
    const bool extreme = k % 3 == 0;
    auto coord = [&] {
      return extreme ? random_raw(rng, cf)
                     : std::uniform_int_distribution<std::int64_t>(-(300 << 8), 300 << 8)(rng);
    };
    in.c.dsx = coord();
    in.c.dsy = coord();
  }
  const int latency = pipelined ? pipelined_clocks(3, registered) : 0;
  int compared = 0;
  for (std::size_t k = 0; k < ins.size() + latency; ++k) {
    if (k < ins.size()) {
      u.m->gx = static_cast<std::uint16_t>(bits_of(ins[k].g.gx, gf.bits));
      u.m->gy = static_cast<std::uint16_t>(bits_of(ins[k].g.gy, gf.bits));
      u.m->f = static_cast<std::uint16_t>(bits_of(ins[k].g.f, rf.bits));
      u.m->dsx = static_cast<std::uint32_t>(bits_of(ins[k].c.dsx, cf.bits));
      u.m->dsy = static_cast<std::uint32_t>(bits_of(ins[k].c.dsy, cf.bits));
    }
    pipelined ? u.tick() : u.slot();
    const long out = pipelined ? static_cast<long>(k) - latency + 1 : static_cast<long>(k);
    if (out < 0 || out >= static_cast<long>(ins.size())) continue;
    const Jacobian want = dp.matrix_multiplier(ins[out].g, ins[out].c);
    const std::int64_t got[4] = {sext(u.m->j1, jf.bits), sext(u.m->j2, jf.bits),
                                 sext(u.m->j3, jf.bits), sext(u.m->f_out, rf.bits)};
    const std::int64_t exp[4] = {want.j[0], want.j[1], want.j[2], ins[out].g.f};
    const char* names[4] = {"j1", "j2", "j3", "f (passed on)"};
    for (int q = 0; q < 4; ++q) {
      ASSERT_EQ(got[q], exp[q]) << names[q] << ", seed " << seed << ", input " << out;
    }
    ++compared;
  }
  EXPECT_EQ(compared, 20000);
}

TEST(RtlMatrixMultiplier, SharedEqualsTheModel) {
  run_multiplier<Vmatrix_multiplier_shared>(false, "multiplier shared");
}
TEST(RtlMatrixMultiplier, PipelinedEqualsTheModel) {
  run_multiplier<Vmatrix_multiplier_pipelined>(true, "multiplier pipelined");
}
TEST(RtlMatrixMultiplier, SharedRegisteredEqualsTheModel) {
  run_multiplier<Vmatrix_multiplier_shared_registered>(false, "multiplier shared registered", true);
}
TEST(RtlMatrixMultiplier, PipelinedRegisteredEqualsTheModel) {
  run_multiplier<Vmatrix_multiplier_pipelined_registered>(true, "multiplier pipelined registered",
                                                          true);
}

// The map read controller with its memory: the four cells around S_i, masked outside the map,
// and the values passed on, on maps of random shapes (one row of the whole memory included)
// and points inside, around and far outside them.
template <class M>
void run_map_read(bool pipelined, const char* name, bool registered = false) {
  const unsigned seed = seed_for(name);
  std::mt19937_64 rng(seed);
  const FixedPointDatapath dp(kPaper);
  const FixedFormat cf = kPaper.coordinate();
  const std::uint32_t capacity = MemoryConfig{}.map_bytes;
  Unit<M> u;
  int compared = 0;
  const std::pair<std::int64_t, std::int64_t> shapes[] = {
      {37, 21}, {1, 1}, {200, 320}, {512, 512}, {capacity, 1}, {1, capacity}, {3, 1000}};
  for (const auto& [width, height] : shapes) {
    // Write the map through the stream port: random cells, a word per clock.
    MapMemory map;
    map.row_len = width;
    map.rows = height;
    map.cells.resize(static_cast<std::size_t>(width * height));
    for (auto& c : map.cells) c = static_cast<std::uint8_t>(rng());
    u.m->wr_en = 1;
    for (std::size_t w = 0; 4 * w < map.cells.size(); ++w) {
      std::uint32_t word = 0;
      for (std::size_t k = 0; k < 4 && 4 * w + k < map.cells.size(); ++k)
        word |= std::uint32_t{map.cells[4 * w + k]} << (8 * k);
      u.m->wr_word = static_cast<std::uint16_t>(w);
      u.m->wr_data = word;
      u.m->wr_keep = 0xF;
      u.tick();
    }
    u.m->wr_en = 0;
    u.m->row_len = static_cast<std::uint32_t>(width);
    u.m->rows = static_cast<std::uint32_t>(height);
    std::vector<CoordinateOutput> ins(4000);
    for (auto& c : ins) {
      auto coord = [&](std::int64_t extent) {
        const int pick = std::uniform_int_distribution<int>(0, 9)(rng);
        const std::int64_t lo = -(4 << 8), hi = (std::min<std::int64_t>(extent, 30000) + 4) << 8;
        return pick < 8 ? std::uniform_int_distribution<std::int64_t>(lo, hi)(rng)
                        : random_raw(rng, cf);
      };
      c.sx = coord(width);
      c.sy = coord(height);
      c.dsx = random_raw(rng, cf);
      c.dsy = random_raw(rng, cf);
    }
    const int latency = pipelined ? pipelined_clocks(1, registered) : 0;
    for (std::size_t k = 0; k < ins.size() + latency; ++k) {
      if (k < ins.size()) {
        u.m->sx = static_cast<std::uint32_t>(bits_of(ins[k].sx, cf.bits));
        u.m->sy = static_cast<std::uint32_t>(bits_of(ins[k].sy, cf.bits));
        u.m->dsx = static_cast<std::uint32_t>(bits_of(ins[k].dsx, cf.bits));
        u.m->dsy = static_cast<std::uint32_t>(bits_of(ins[k].dsy, cf.bits));
      }
      pipelined ? u.tick() : u.slot();
      const long out = pipelined ? static_cast<long>(k) - latency + 1 : static_cast<long>(k);
      if (out < 0 || out >= static_cast<long>(ins.size())) continue;
      const CoordinateOutput& c = ins[static_cast<std::size_t>(out)];
      const MapReadOutput want = dp.map_read_controller(c, map);
      const std::uint8_t got[4] = {u.m->cell_00, u.m->cell_10, u.m->cell_01, u.m->cell_11};
      for (int q = 0; q < 4; ++q) {
        ASSERT_EQ(got[q], want.cells[q])
            << "cell " << q << ", seed " << seed << ", map " << width << " x " << height << ", S ("
            << c.sx << ", " << c.sy << ") raw";
      }
      const std::int64_t mask = (std::int64_t{1} << kPaper.coordinate_frac) - 1;
      ASSERT_EQ(u.m->frac_x, static_cast<std::uint32_t>(c.sx & mask));
      ASSERT_EQ(u.m->frac_y, static_cast<std::uint32_t>(c.sy & mask));
      ASSERT_EQ(sext(u.m->dsx_out, cf.bits), c.dsx);
      ASSERT_EQ(sext(u.m->dsy_out, cf.bits), c.dsy);
      ++compared;
    }
  }
  EXPECT_EQ(compared, 7 * 4000);
}

TEST(RtlMapReadController, SharedEqualsTheModel) {
  run_map_read<Vmap_read_controller_shared>(false, "map read shared");
}
TEST(RtlMapReadController, PipelinedEqualsTheModel) {
  run_map_read<Vmap_read_controller_pipelined>(true, "map read pipelined");
}
TEST(RtlMapReadController, SharedRegisteredEqualsTheModel) {
  run_map_read<Vmap_read_controller_shared_registered>(false, "map read shared registered", true);
}
TEST(RtlMapReadController, PipelinedRegisteredEqualsTheModel) {
  run_map_read<Vmap_read_controller_pipelined_registered>(true, "map read pipelined registered",
                                                          true);
}

// The matrix MAC over runs of points, some long enough with full-range j to saturate the
// accumulators; and the score of coarse mode. Points without mac_en must not count.
template <class M>
void run_mac(bool pipelined, const char* name) {
  const unsigned seed = seed_for(name);
  std::mt19937_64 rng(seed);
  FixedPointDatapath dp(kPaper);
  const FixedFormat rf = kPaper.residual(), jf = kPaper.jacobian(), af = kPaper.accumulator();
  Unit<M> u;
  // Clocks from the operands to the accumulating clock.
  const int delay = pipelined ? pipelined_clocks(4, false) - 1 : 0;
  int saturated_runs = 0, saturated_low = 0;
  for (int run = 0; run < 60; ++run) {
    const bool extreme = run % 5 == 0;
    const int n = extreme ? 700 : std::uniform_int_distribution<int>(1, 512)(rng);
    const bool hessian = run % 4 != 3;
    struct In {
      Jacobian j;
      std::int64_t f;
      std::uint8_t cell;
      bool counts;
    };
    std::vector<In> ins(static_cast<std::size_t>(n));
    // Extreme runs: full-range j of random signs (H's diagonal saturates high), or j1, j3 at
    // the top and j2 at the bottom of the format (H01 and H12 saturate low).
    const bool opposite = extreme && run % 10 == 5;
    for (auto& in : ins) {
      for (auto& v : in.j.j) {
        v = extreme ? (std::uniform_int_distribution<int>(0, 1)(rng) ? jf.max_raw() : jf.min_raw())
                    : std::uniform_int_distribution<std::int64_t>(-(1 << 14), 1 << 14)(rng);
      }
      if (opposite) in.j.j = {jf.max_raw(), jf.min_raw(), jf.max_raw()};
      in.f = extreme ? rf.max_raw() : random_raw(rng, rf);
      in.cell = static_cast<std::uint8_t>(std::uniform_int_distribution<int>(0, 255)(rng));
      in.counts = std::uniform_int_distribution<int>(0, 9)(rng) != 0;
    }
    ins.back().counts = true;  // a score ends with its candidate's last point
    Accumulators want;
    for (const In& in : ins) {
      if (!in.counts) continue;
      if (hessian)
        dp.matrix_mac(in.j, in.f, want);
      else
        want.score += in.cell;
    }
    // Clear and start (one candidate: no search), then the points.
    u.m->rst = 0;
    u.m->clear = 1;
    u.m->start = 1;
    u.m->search = 0;
    u.m->mac_en = 0;
    u.m->score_en = 0;
    u.m->candidate_end = 0;
    pipelined ? u.tick() : u.slot();
    u.m->clear = 0;
    u.m->start = 0;
    for (std::size_t k = 0; k < ins.size() + delay; ++k) {
      if (k < ins.size()) {
        u.m->j1 = static_cast<std::uint32_t>(bits_of(ins[k].j.j[0], jf.bits));
        u.m->j2 = static_cast<std::uint32_t>(bits_of(ins[k].j.j[1], jf.bits));
        u.m->j3 = static_cast<std::uint32_t>(bits_of(ins[k].j.j[2], jf.bits));
        u.m->f = static_cast<std::uint16_t>(bits_of(ins[k].f, rf.bits));
        u.m->score_cell = ins[k].cell;
      }
      const long at = static_cast<long>(k) - delay;  // the point accumulating now
      const bool counts = at >= 0 && ins[static_cast<std::size_t>(at)].counts;
      u.m->mac_en = hessian && counts;
      u.m->score_en = !hessian && counts;
      u.m->candidate_end = at == static_cast<long>(ins.size()) - 1;
      pipelined ? u.tick() : u.slot();
    }
    const std::int64_t got[10] = {sext(u.m->h11, af.bits), sext(u.m->h22, af.bits),
                                  sext(u.m->h33, af.bits), sext(u.m->h12, af.bits),
                                  sext(u.m->h13, af.bits), sext(u.m->h23, af.bits),
                                  sext(u.m->k1, af.bits),  sext(u.m->k2, af.bits),
                                  sext(u.m->k3, af.bits),  sext(u.m->sum_f2, af.bits)};
    const std::int64_t exp[10] = {want.h_diag[0], want.h_diag[1], want.h_diag[2], want.h_off[0],
                                  want.h_off[1],  want.h_off[2],  want.k[0],      want.k[1],
                                  want.k[2],      want.e};
    const char* names[10] = {"H00", "H11", "H22", "H01", "H02", "H12", "K0", "K1", "K2", "sum f^2"};
    for (int q = 0; q < 10; ++q) {
      ASSERT_EQ(got[q], exp[q]) << names[q] << ", seed " << seed << ", run " << run;
    }
    ASSERT_EQ(u.m->score, want.score) << "score, seed " << seed << ", run " << run;
    saturated_runs += hessian && want.h_diag[0] == af.max_raw();
    saturated_low += hessian && want.h_off[0] == af.min_raw() && want.h_off[2] == af.min_raw();
  }
  // The saturating runs did saturate, both ways (K and sum f^2 cannot: 700 points of j f and f^2
  // stay far inside 41 integer bits).
  EXPECT_GT(saturated_runs, 0);
  EXPECT_GT(saturated_low, 0);
}

TEST(RtlMatrixMac, SharedEqualsTheModel) {
  run_mac<Vmatrix_mac_shared>(false, "mac shared");
}
TEST(RtlMatrixMac, PipelinedEqualsTheModel) {
  run_mac<Vmatrix_mac_pipelined>(true, "mac pipelined");
}

}  // namespace
}  // namespace nlocsm::accel
