// The whole-match unit's fixed-point 3x3 solve in RTL (rtl/match_solver.sv) against the model
// (accel::solve_fixed_point), with its latency (accel::match_unit_timing: solve = 6 + divide + 1
// clocks), and its first two stages against theirs (solver_normalise: normalise_system;
// solver_adjugate: adjugate_solution), at the default widths and at a wide set (solve_entry_bits
// 21, solve_rhs_bits 21, accel::precise_datapath()). Systems: SPD systems from random Jacobian
// rows at random axis scales, and random, saturating, singular, zero, indefinite (negative
// determinant), diagonal (exact half quotients) and extreme accumulator values. Every model
// starts from random register contents (`--x-initial unique`); each test prints its seed
// (NLOCSM_SEED overrides it).

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <random>

#include <gtest/gtest.h>
#include <verilated.h>

#include "Vmatch_solver.h"
#ifdef NLOCSM_MATCH_UNIT_SWEEPS
#include "Vmatch_solver_wide.h"
#endif
#include "Vsolver_adjugate.h"
#ifdef NLOCSM_MATCH_UNIT_SWEEPS
#include "Vsolver_adjugate_wide.h"
#endif
#include "Vsolver_normalise.h"
#ifdef NLOCSM_MATCH_UNIT_SWEEPS
#include "Vsolver_normalise_wide.h"
#endif
#include "Vsolver_quotient_angle.h"
#ifdef NLOCSM_MATCH_UNIT_SWEEPS
#include "Vsolver_quotient_angle_wide.h"
#endif
#include "Vsolver_quotient_coord.h"
#ifdef NLOCSM_MATCH_UNIT_SWEEPS
#include "Vsolver_quotient_coord_wide.h"
#endif
#include "nlocsm/accel/fixed_point_solver.hpp"
#include "nlocsm/accel/match_unit.hpp"
#include "test_support.hpp"
#include "verilated_unit.hpp"

namespace nlocsm::accel {
namespace {

// The two width sets the models are built with (src/rtlsim/CMakeLists.txt).
struct Widths {
  DatapathConfig d;
  MatchUnitConfig m;
};
Widths default_widths() {
  Widths w;
  w.m.enabled = true;
  return w;
}
[[maybe_unused]] Widths wide_widths() {  // (NLOCSM_MATCH_UNIT_SWEEPS)
  Widths w;
  w.d = precise_datapath();
  w.m.enabled = true;
  w.m.solve_entry_bits = 21;
  w.m.solve_rhs_bits = 21;
  return w;
}

// The model's quotient arithmetic (|numerator| 2^29 needs 92 bits).
__extension__ typedef unsigned __int128 Wide;

using rtlsim::testing::sext;

// A field of a Verilated port: plain integers up to 64 bits, VlWide (32-bit words) beyond.
template <class P>
void put(P& port, int lsb, int width, std::int64_t value) {
  const std::uint64_t v = static_cast<std::uint64_t>(value);
  for (int b = 0; b < width; ++b) {
    const std::uint32_t bit = static_cast<std::uint32_t>((v >> std::min(b, 63)) & 1u);
    const int at = lsb + b;
    if constexpr (std::is_integral_v<P>) {
      port = static_cast<P>((port & ~(P{1} << at)) | (static_cast<P>(bit) << at));
    } else {
      port[at / 32] = (port[at / 32] & ~(1u << (at % 32))) | (bit << (at % 32));
    }
  }
}
template <class P>
std::int64_t get(const P& port, int lsb, int width) {
  std::uint64_t v = 0;
  for (int b = 0; b < width; ++b) {
    const int at = lsb + b;
    std::uint64_t bit;
    if constexpr (std::is_integral_v<P>) {
      bit = (static_cast<std::uint64_t>(port) >> at) & 1u;
    } else {
      bit = (port[at / 32] >> (at % 32)) & 1u;
    }
    v |= bit << b;
  }
  return sext(v, width);
}

template <class M>
using Unit = rtlsim::testing::VerilatedUnit<M>;

std::uint64_t seed_for(std::uint64_t fallback, const char* what) {
  const std::uint64_t s = testing::test_seed(fallback);
  std::printf("%s: seed %llu\n", what, static_cast<unsigned long long>(s));
  return s;
}

// H and K as the MAC sums them: sum over points of j j^T and j f, j from random Jacobian rows
// (x, y per cell; theta times the point's distance), each axis scaled by a random power of two
// so that the exponents spread over their range; the sums saturate to the accumulator format.
Accumulators jacobian_system(std::mt19937_64& rng, const FixedFormat& acc, int rank) {
  std::uniform_real_distribution<double> g(-1.0, 1.0), r(0.1, 1.0);
  std::uniform_int_distribution<int> pts(1, 400), scale_bits(-4, 16);
  const int points = pts(rng);
  const double radius = std::ldexp(1.0, std::uniform_int_distribution<int>(0, 12)(rng));
  const double sx = std::ldexp(1.0, scale_bits(rng)), sy = std::ldexp(1.0, scale_bits(rng)),
               st = std::ldexp(1.0, scale_bits(rng));
  const double fs = std::ldexp(1.0, std::uniform_int_distribution<int>(-8, 10)(rng));
  double h[3][3] = {}, k[3] = {};
  // rank < 3: rows from a fixed set of 1 or 2 directions (a singular H).
  std::array<std::array<double, 3>, 2> dirs{};
  for (auto& dv : dirs) dv = {g(rng), g(rng), g(rng)};
  for (int i = 0; i < points; ++i) {
    std::array<double, 3> j;
    if (rank >= 3) {
      const double gx = g(rng), gy = g(rng), dist = radius * r(rng);
      j = {gx * sx, gy * sy, dist * (gx * g(rng) + gy * g(rng)) * st};
    } else {
      const double c0 = g(rng), c1 = rank == 2 ? g(rng) : 0.0;
      for (int q = 0; q < 3; ++q) j[q] = (c0 * dirs[0][q] + c1 * dirs[1][q]) * sx * 64.0;
    }
    const double f = fs * g(rng);
    for (int a = 0; a < 3; ++a) {
      k[a] += j[a] * f;
      for (int b = 0; b < 3; ++b) h[a][b] += j[a] * j[b];
    }
  }
  auto raw = [&](double v) {
    const double s = std::ldexp(v, acc.frac);
    if (s >= static_cast<double>(acc.max_raw())) return acc.max_raw();
    if (s <= static_cast<double>(acc.min_raw())) return acc.min_raw();
    return static_cast<std::int64_t>(std::llround(s));
  };
  Accumulators out;
  out.h_diag = {raw(h[0][0]), raw(h[1][1]), raw(h[2][2])};
  out.h_off = {raw(h[0][1]), raw(h[0][2]), raw(h[1][2])};
  out.k = {raw(k[0]), raw(k[1]), raw(k[2])};
  return out;
}

// A value near a power of two (or a format end), where shifts round and saturate.
std::int64_t edge_value(std::mt19937_64& rng, const FixedFormat& acc) {
  const int b = std::uniform_int_distribution<int>(0, acc.bits - 2)(rng);
  const std::int64_t p = std::int64_t{1} << b;
  const int lo = std::uniform_int_distribution<int>(0, std::max(0, b - 1))(rng);
  std::int64_t v;
  switch (std::uniform_int_distribution<int>(0, 5)(rng)) {
    case 0:
      v = p;
      break;
    case 1:
      v = p - 1;
      break;  // all ones: rounds up to the next power
    case 2:
      v = p - (std::int64_t{1} << lo);
      break;  // ones from lo up
    case 3:
      v = p + (std::int64_t{1} << lo);
      break;
    case 4:
      v = acc.max_raw();
      break;
    default:
      v = p - (std::int64_t{1} << lo) - 1;
      break;
  }
  if (std::uniform_int_distribution<int>(0, 2)(rng) == 0) v = -v;
  return std::clamp(v, acc.min_raw(), acc.max_raw());
}

std::int64_t log_uniform(std::mt19937_64& rng, const FixedFormat& acc, bool non_negative) {
  const int b = std::uniform_int_distribution<int>(0, acc.bits - 1)(rng);
  const std::int64_t top = b == 0 ? 0 : (std::int64_t{1} << (b - 1));
  std::int64_t v =
      top == 0 ? 0 : std::uniform_int_distribution<std::int64_t>(top, 2 * top - 1)(rng);
  if (!non_negative && std::uniform_int_distribution<int>(0, 1)(rng)) v = -v;
  return std::clamp(v, acc.min_raw(), acc.max_raw());
}

// A diagonal H and a K whose steps land within a few LSBs of the pose registers' limits (the
// rounding and saturation edges of the quotients: T = 2^W - 2, 2^W - 1, 2^W).
Accumulators near_the_limit(std::mt19937_64& rng, const FixedFormat& acc, const DatapathConfig& d) {
  Accumulators a;
  const FixedFormat out[3] = {d.coordinate(), d.coordinate(), d.angle()};
  const int frac[3] = {d.coordinate_frac, d.coordinate_frac, d.angle_bits()};
  for (int i = 0; i < 3; ++i) {
    const auto u = static_cast<std::size_t>(i);
    a.h_diag[u] = std::uniform_int_distribution<std::int64_t>(1, std::int64_t{1} << 30)(rng);
    const double target = static_cast<double>(out[i].max_raw()) + 0.5 +
                          std::uniform_real_distribution<double>(-2.0, 2.0)(rng);
    double k = std::ldexp(target * static_cast<double>(a.h_diag[u]), -frac[i]);
    if (std::uniform_int_distribution<int>(0, 1)(rng)) k = -k;
    a.k[u] = std::clamp(static_cast<std::int64_t>(std::llround(k)), acc.min_raw(), acc.max_raw());
  }
  return a;
}

// One system of kind `kind` (0 .. kKinds - 1).
constexpr int kKinds = 10;
Accumulators random_system(std::mt19937_64& rng, const FixedFormat& acc, int kind,
                           const DatapathConfig& d) {
  auto uniform = [&] {
    return std::uniform_int_distribution<std::int64_t>(acc.min_raw(), acc.max_raw())(rng);
  };
  Accumulators a;
  switch (kind) {
    case 0:
    case 1:  // SPD from Jacobian rows (the realistic case), twice the weight of the others
      a = jacobian_system(rng, acc, 3);
      break;
    case 2:  // singular: rows of rank 1 or 2
      a = jacobian_system(rng, acc, std::uniform_int_distribution<int>(1, 2)(rng));
      break;
    case 3:  // the whole range, uniformly (diagonals negative too)
      for (auto* v : {&a.h_diag, &a.h_off, &a.k}) {
        for (auto& x : *v) x = uniform();
      }
      break;
    case 4:  // magnitudes spread over every bit width
      for (auto& x : a.h_diag) x = log_uniform(rng, acc, true);
      for (auto& x : a.h_off) x = log_uniform(rng, acc, false);
      for (auto& x : a.k) x = log_uniform(rng, acc, false);
      break;
    case 5:  // edges: powers of two, all-ones runs, the format's ends
      for (auto* v : {&a.h_diag, &a.h_off, &a.k}) {
        for (auto& x : *v) x = edge_value(rng, acc);
      }
      break;
    case 6: {  // indefinite: a large off-diagonal (negative determinant), or zeros
      a = jacobian_system(rng, acc, 3);
      const int which = std::uniform_int_distribution<int>(0, 2)(rng);
      const std::int64_t big = std::max({a.h_diag[0], a.h_diag[1], a.h_diag[2], std::int64_t{1}});
      a.h_off[which] = std::clamp(big * (which + 2), acc.min_raw(), acc.max_raw());
      if (std::uniform_int_distribution<int>(0, 3)(rng) == 0) a.h_off[which] = -a.h_off[which];
      if (std::uniform_int_distribution<int>(0, 4)(rng) == 0) a = Accumulators{};
      if (std::uniform_int_distribution<int>(0, 4)(rng) == 0) a.k = {};
      break;
    }
    case 7: {  // diagonal H of small powers of two: exact halves in the quotients
      for (int i = 0; i < 3; ++i) {
        a.h_diag[i] = std::int64_t{1} << std::uniform_int_distribution<int>(0, acc.bits - 2)(rng);
        a.k[i] = std::uniform_int_distribution<std::int64_t>(-4096, 4096)(rng)
                 << std::uniform_int_distribution<int>(0, 30)(rng);
        a.k[i] = std::clamp(a.k[i], acc.min_raw(), acc.max_raw());
      }
      break;
    }
    case 9:
      a = near_the_limit(rng, acc, d);
      break;
    default: {  // a tiny H and a large K (saturating steps), or the reverse
      a = jacobian_system(rng, acc, 3);
      const int s = std::uniform_int_distribution<int>(1, 40)(rng);
      const bool up = std::uniform_int_distribution<int>(0, 1)(rng);
      for (auto& x : a.k) {
        x = up ? std::clamp(x * (std::int64_t{1} << std::min(s, 20)), acc.min_raw(), acc.max_raw())
               : x >> s;
      }
      if (!up) {
        for (auto& x : a.h_diag) x = std::max<std::int64_t>(1, x >> s);
        for (auto& x : a.h_off) x >>= s;
      }
      break;
    }
  }
  return a;
}

template <class H, class K>
void put_accumulators(H& h, K& k, const Accumulators& a, int bits) {
  for (int i = 0; i < 3; ++i) {
    put(h, i * bits, bits, a.h_diag[i]);
    put(h, (3 + i) * bits, bits, a.h_off[i]);
  }
  for (int i = 0; i < 3; ++i) put(k, i * bits, bits, a.k[i]);
}

// The top: one solve at a time, each compared with solve_fixed_point, its latency with
// match_unit_timing. Between solves: idle clocks or a start in the clock of `valid`; starts
// while busy (ignored) and random inputs outside the start clock.
template <class M>
void run_solver(const Widths& w, std::uint64_t seed, int systems) {
  std::mt19937_64 rng(seed);
  AcceleratorConfig config;
  config.datapath = w.d;
  config.match_unit = w.m;
  config.timing.initiation_interval = 1;
  const int latency = match_unit_timing(config).solve;
  const FixedFormat acc = w.d.accumulator();
  const int cw = w.d.coordinate().bits, aw = w.d.angle().bits;
  Unit<M> u(seed);
  auto scramble = [&] {
    Accumulators junk;
    for (auto* v : {&junk.h_diag, &junk.h_off, &junk.k}) {
      for (auto& x : *v)
        x = std::uniform_int_distribution<std::int64_t>(acc.min_raw(), acc.max_raw())(rng);
    }
    put_accumulators(u.m->h, u.m->k, junk, acc.bits);
  };
  u.m->rst = 1;
  u.m->start = 0;
  u.tick();
  u.tick();
  u.m->rst = 0;
  ASSERT_EQ(u.m->valid, 0);
  ASSERT_EQ(u.m->busy, 0);
  std::array<int, kKinds> kind_solved{}, kind_saturated{};
  std::array<int, 3> at_edge{};  // quotients with T = 2^W - 2, 2^W - 1, 2^W
  int solved = 0, saturated = 0, unsolved = 0, diagonal = 0, ignored_starts = 0;
  FixedStep previous;  // what the step registers hold
  bool back_to_back = false;
  for (int t = 0; t < systems; ++t) {
    const int kind = t % kKinds;
    const Accumulators a = random_system(rng, acc, kind, w.d);
    const FixedStep want = solve_fixed_point(a, w.d, w.m);
    if (!back_to_back) {
      const int idle = std::uniform_int_distribution<int>(0, 2)(rng);
      for (int i = 0; i < idle; ++i) {
        scramble();
        u.tick();
        ASSERT_EQ(u.m->valid, 0);
      }
    }
    put_accumulators(u.m->h, u.m->k, a, acc.bits);
    u.m->start = 1;
    u.tick();
    int clocks = 1;
    for (;; ++clocks) {
      u.m->start = 0;
      scramble();
      if (u.m->valid) break;
      ASSERT_EQ(u.m->busy, 1) << "clock " << clocks;
      ASSERT_LT(clocks, latency + 5) << "no valid; system " << t << ", seed " << seed;
      // The step registers hold the previous result until this one.
      ASSERT_EQ(static_cast<bool>(u.m->solved), previous.solved);
      ASSERT_EQ(sext(u.m->dx, cw), previous.dx);
      if (std::uniform_int_distribution<int>(0, 7)(rng) == 0) {
        u.m->start = 1;  // ignored: busy
        ++ignored_starts;
      }
      u.tick();
    }
    ASSERT_EQ(clocks, latency) << "system " << t << ", seed " << seed;
    const FixedStep got{static_cast<bool>(u.m->solved),
                        sext(u.m->dx, cw),
                        sext(u.m->dy, cw),
                        sext(u.m->dtheta, aw),
                        static_cast<bool>(u.m->saturated),
                        static_cast<bool>(u.m->diagonal)};
    auto describe = [&] {
      std::string s = "seed " + std::to_string(seed) + ", system " + std::to_string(t) + ", kind " +
                      std::to_string(kind) + ": H diag";
      for (auto x : a.h_diag) s += " " + std::to_string(x);
      s += ", off";
      for (auto x : a.h_off) s += " " + std::to_string(x);
      s += ", K";
      for (auto x : a.k) s += " " + std::to_string(x);
      return s;
    };
    ASSERT_EQ(got.solved, want.solved) << describe();
    ASSERT_EQ(got.dx, want.dx) << describe();
    ASSERT_EQ(got.dy, want.dy) << describe();
    ASSERT_EQ(got.dtheta, want.dtheta) << describe();
    ASSERT_EQ(got.saturated, want.saturated) << describe();
    ASSERT_EQ(got.diagonal, want.diagonal) << describe();
    // Which side of the saturation edge each quotient fell on (T = floor(2 |n| 2^shift / det)).
    if (want.solved) {
      const NormalisedSystem n = normalise_system(a, w.m);
      const AxisDivisions div = axis_divisions(n, adjugate_solution(n));
      const int frac[3] = {w.d.coordinate_frac, w.d.coordinate_frac, w.d.angle_bits()};
      const int bits[3] = {cw, cw, aw};
      for (int i = 0; i < 3; ++i) {
        const auto q = static_cast<std::size_t>(i);
        const int shift = frac[i] - n.exponent[q];
        const std::int64_t num = div.numerator[q], den = div.divisor[q];
        Wide mag = static_cast<Wide>(num < 0 ? -num : num), dv = static_cast<Wide>(den);
        if (shift >= 0)
          mag <<= shift;
        else
          dv <<= -shift;
        const Wide t2 = 2 * mag / dv, edge = (Wide{1} << bits[i]) - 1;
        if (t2 + 1 >= edge && t2 <= edge + 1) ++at_edge[static_cast<std::size_t>(t2 + 1 - edge)];
      }
    }
    kind_solved[static_cast<std::size_t>(kind)] += want.solved;
    kind_saturated[static_cast<std::size_t>(kind)] += want.saturated;
    solved += want.solved;
    unsolved += !want.solved;
    diagonal += want.diagonal;
    saturated += want.saturated;
    previous = want;
    // Half of the next starts come in this clock (valid high, busy low).
    back_to_back = std::uniform_int_distribution<int>(0, 1)(rng) == 1;
    if (!back_to_back) {
      u.tick();
      ASSERT_EQ(u.m->valid, 0);
    }
  }
  std::printf(
      "%d systems (solved %d, of them %d each axis alone; not solved %d; saturated %d), "
      "%d ignored starts, latency %d\n",
      systems, solved, diagonal, unsolved, saturated, ignored_starts, latency);
  std::printf("per kind (of %d each), solved / saturated:", systems / kKinds);
  for (int q = 0; q < kKinds; ++q) {
    std::printf(" %d / %d", kind_solved[static_cast<std::size_t>(q)],
                kind_saturated[static_cast<std::size_t>(q)]);
  }
  std::printf("\n");
  std::printf("quotients at the saturation edge: T = 2^W - 2: %d, 2^W - 1: %d, 2^W: %d\n",
              at_edge[0], at_edge[1], at_edge[2]);
  // The wide set's normalised K (21 bits) rarely drives a step to its limit; solver_quotient's
  // own test covers the edges there.
  if (cw == 24) {
    for (int c : at_edge) EXPECT_GT(c, 20);
  }
  EXPECT_GT(unsolved, systems / 100);
  EXPECT_GT(diagonal, systems / 20);
  EXPECT_GT(saturated, systems / 50);
  EXPECT_GT(solved - saturated, systems / 3);
}

TEST(RtlMatchSolver, DefaultWidthsEqualTheModel) {
  run_solver<Vmatch_solver>(default_widths(), seed_for(41, "match_solver"), 24000);
}
#ifdef NLOCSM_MATCH_UNIT_SWEEPS  // (the CMake option: widths the top does not use)
TEST(RtlMatchSolver, WideWidthsEqualTheModel) {
  run_solver<Vmatch_solver_wide>(wide_widths(), seed_for(42, "match_solver wide"), 24000);
}
#endif

// solver_normalise, a new system every clock: hn, kn and the exponents two clocks later.
template <class M>
void run_normalise(const Widths& w, std::uint64_t seed, int systems) {
  std::mt19937_64 rng(seed);
  const FixedFormat acc = w.d.accumulator();
  const int eb = w.m.solve_entry_bits, rb = w.m.solve_rhs_bits;
  const int emax = (acc.bits + 1 - eb) / 2;
  int ew = 0;
  while ((1 << ew) < emax + 1) ++ew;
  Unit<M> u(seed);
  std::vector<Accumulators> in;
  int shifted = 0, carried_out = 0, saturated = 0;
  // Whether v 2^-s (s > 0) is the largest value of `bits` and the rounding carries it beyond.
  auto carries_out = [](std::int64_t v, int s, int bits) {
    return s > 0 && (v >> s) == (std::int64_t{1} << (bits - 1)) - 1 && ((v >> (s - 1)) & 1) != 0;
  };
  for (int t = 0; t < systems + 1; ++t) {
    in.push_back(random_system(rng, acc, t % kKinds, w.d));
    put_accumulators(u.m->h, u.m->k, in.back(), acc.bits);
    u.tick();
    if (t < 1) continue;
    // After this edge: the system put in the clock before (two clocks: registered, shifted).
    const NormalisedSystem want = normalise_system(in[static_cast<std::size_t>(t - 1)], w.m);
    for (int i = 0; i < 6; ++i) {
      ASSERT_EQ(get(u.m->hn, i * eb, eb), want.h[static_cast<std::size_t>(i)])
          << "h entry " << i << ", system " << t - 1 << ", seed " << seed;
    }
    for (int i = 0; i < 3; ++i) {
      ASSERT_EQ(get(u.m->kn, i * rb, rb), want.k[static_cast<std::size_t>(i)])
          << "k entry " << i << ", system " << t - 1 << ", seed " << seed;
      ASSERT_EQ(get(u.m->exponent, i * ew, ew) & ((1 << ew) - 1),
                want.exponent[static_cast<std::size_t>(i)])
          << "exponent " << i << ", system " << t - 1 << ", seed " << seed;
      shifted += want.exponent[static_cast<std::size_t>(i)] > 0;
    }
    const Accumulators& a = in[static_cast<std::size_t>(t - 1)];
    const auto& e = want.exponent;
    const std::int64_t raw[6] = {a.h_diag[0], a.h_diag[1], a.h_diag[2],
                                 a.h_off[0],  a.h_off[1],  a.h_off[2]};
    const int sh[6] = {2 * e[0], 2 * e[1], 2 * e[2], e[0] + e[1], e[0] + e[2], e[1] + e[2]};
    const FixedFormat entry{eb, 0};
    for (int i = 0; i < 6; ++i) {
      carried_out += carries_out(raw[i], sh[i], eb);
      saturated += want.h[static_cast<std::size_t>(i)] == entry.max_raw() ||
                   want.h[static_cast<std::size_t>(i)] == entry.min_raw();
    }
    for (int i = 0; i < 3; ++i)
      carried_out +=
          carries_out(a.k[static_cast<std::size_t>(i)], e[static_cast<std::size_t>(i)], rb);
  }
  std::printf("%d systems: %d shifted axes, %d entries at a format end, %d rounding carries out\n",
              systems, shifted, saturated, carried_out);
  EXPECT_GT(shifted, systems);
  EXPECT_GT(saturated, systems / 10);
  EXPECT_GT(carried_out, 20);
}

TEST(RtlSolverNormalise, DefaultWidthsEqualTheModel) {
  run_normalise<Vsolver_normalise>(default_widths(), seed_for(43, "solver_normalise"), 30000);
}
#ifdef NLOCSM_MATCH_UNIT_SWEEPS  // (the CMake option: widths the top does not use)
TEST(RtlSolverNormalise, WideWidthsEqualTheModel) {
  run_normalise<Vsolver_normalise_wide>(wide_widths(), seed_for(44, "solver_normalise wide"),
                                        30000);
}
#endif

// solver_adjugate, a new normalised system every clock: cofactors two clocks later, det and the
// numerators four. Entries over their whole range (the format's ends included) and from the
// normalisation of random systems.
template <class M>
void run_adjugate(const Widths& w, std::uint64_t seed, int systems) {
  std::mt19937_64 rng(seed);
  const FixedFormat acc = w.d.accumulator();
  const int eb = w.m.solve_entry_bits, rb = w.m.solve_rhs_bits;
  const FixedFormat entry{eb, 0}, rhs{rb, 0};
  const int cw = 2 * eb, dw = 3 * eb + 1, nw = 2 * eb + rb + 1;
  Unit<M> u(seed);
  std::vector<NormalisedSystem> in;
  auto pick = [&](const FixedFormat& f) {
    switch (std::uniform_int_distribution<int>(0, 5)(rng)) {
      case 0:
        return f.max_raw();
      case 1:
        return f.min_raw();
      default:
        return std::uniform_int_distribution<std::int64_t>(f.min_raw(), f.max_raw())(rng);
    }
  };
  for (int t = 0; t < systems + 4; ++t) {
    NormalisedSystem s;
    if (t % 2 == 0) {
      s = normalise_system(random_system(rng, acc, (t / 2) % kKinds, w.d), w.m);
    } else {
      for (auto& x : s.h) x = pick(entry);
      for (auto& x : s.k) x = pick(rhs);
    }
    in.push_back(s);
    for (int i = 0; i < 6; ++i) put(u.m->hn, i * eb, eb, s.h[static_cast<std::size_t>(i)]);
    for (int i = 0; i < 3; ++i) put(u.m->kn, i * rb, rb, s.k[static_cast<std::size_t>(i)]);
    u.tick();
    // After this edge: cofactors of the system 2 clocks back (read at t - 1, products at t - 1,
    // cofactors at t), det and numerators of the one 4 back.
    if (t >= 1) {
      const AdjugateSolution c = adjugate_solution(in[static_cast<std::size_t>(t - 1)]);
      for (int i = 0; i < 6; ++i) {
        ASSERT_EQ(get(u.m->cofactor, i * cw, cw), c.cofactor[static_cast<std::size_t>(i)])
            << "cofactor " << i << ", system " << t - 1 << ", seed " << seed;
      }
    }
    if (t >= 3) {
      const AdjugateSolution c = adjugate_solution(in[static_cast<std::size_t>(t - 3)]);
      ASSERT_EQ(get(u.m->det, 0, dw), c.det) << "system " << t - 3 << ", seed " << seed;
      const std::uint64_t magnitude_bits =
          static_cast<std::uint64_t>(c.det) & ((1ull << (dw - 1)) - 1);
      ASSERT_EQ(u.m->det_nonzero != 0, magnitude_bits != 0)
          << "system " << t - 3 << ", seed " << seed;
      for (int i = 0; i < 3; ++i) {
        ASSERT_EQ(get(u.m->numerator, i * nw, nw), c.numerator[static_cast<std::size_t>(i)])
            << "numerator " << i << ", system " << t - 3 << ", seed " << seed;
      }
    }
  }
}

TEST(RtlSolverAdjugate, DefaultWidthsEqualTheModel) {
  run_adjugate<Vsolver_adjugate>(default_widths(), seed_for(45, "solver_adjugate"), 30000);
}
#ifdef NLOCSM_MATCH_UNIT_SWEEPS  // (the CMake option: widths the top does not use)
TEST(RtlSolverAdjugate, WideWidthsEqualTheModel) {
  run_adjugate<Vsolver_adjugate_wide>(wide_widths(), seed_for(46, "solver_adjugate wide"), 30000);
}
#endif

// solver_quotient for one axis against scaled_quotient as solve_fixed_point calls it: with
// det > 0 (three quarters of the cases) numerators over their whole range (|n| < 2^(2 entry +
// rhs bits)) and positive determinants of every bit width; with det <= 0 the axis alone, k / h
// for a diagonal entry h > 0 and 0 for h <= 0. Every exponent; dividends aimed at
// T = floor(2 |n| 2^shift / d) = 0 .. 2 and 2^W - 2 .. 2^W (the rounding and saturation edges).
// The dividend, det and exponent in one clock (`load`), `first` in the next, solved held;
// step_next and sat_next read in the final clock.
template <class M>
void run_quotient(const Widths& w, int axis, std::uint64_t seed, int cases) {
  std::mt19937_64 rng(seed);
  const int eb = w.m.solve_entry_bits, rb = w.m.solve_rhs_bits;
  const int nw = 2 * eb + rb + 1, dw = 3 * eb + 1;
  const int emax = (w.d.accumulator().bits + 1 - eb) / 2;
  const FixedFormat out = axis == 2 ? w.d.angle() : w.d.coordinate();
  const FixedFormat entry{eb, 0}, rhs{rb, 0};
  const int frac = axis == 2 ? w.d.angle_bits() : w.d.coordinate_frac;
  const int divide = (std::max(w.d.coordinate().bits, w.d.angle().bits) + 2) / 2;
  auto mask = [](int bits) { return bits == 64 ? ~0ull : ((1ull << bits) - 1); };
  auto any = [&](int bits) {
    return static_cast<std::uint64_t>(std::uniform_int_distribution<std::int64_t>()(rng)) &
           mask(bits);
  };
  Unit<M> u(seed);
  std::array<int, 4> hits{};  // T = 2^W - 2, 2^W - 1, 2^W, <= 2
  int saturated = 0, alone = 0;
  for (int t = 0; t < cases; ++t) {
    const int e = std::uniform_int_distribution<int>(0, emax)(rng);
    const bool det_positive = t % 4 != 3;
    std::int64_t det, h = 0, den;
    Wide limit;  // |dividend| <= limit
    if (det_positive) {
      const int db = std::uniform_int_distribution<int>(1, dw - 1)(rng);
      det = std::uniform_int_distribution<std::int64_t>(
          std::int64_t{1} << (db - 1), static_cast<std::int64_t>((Wide{1} << db) - 1))(rng);
      den = det;
      limit = (Wide{1} << (nw - 1)) - 1;
    } else {
      det = std::uniform_int_distribution<int>(0, 1)(rng) ? 0
                                                          : -static_cast<std::int64_t>(any(dw - 1));
      const int hb = std::uniform_int_distribution<int>(1, eb - 1)(rng);
      h = std::uniform_int_distribution<std::int64_t>(std::int64_t{1} << (hb - 1),
                                                      (std::int64_t{1} << hb) - 1)(rng);
      if (std::uniform_int_distribution<int>(0, 7)(rng) == 0) {
        h = std::uniform_int_distribution<std::int64_t>(entry.min_raw(), 0)(rng);
      }
      den = h;
      limit = Wide{1} << (rb - 1);
    }
    Wide mag;
    const int aim = (t / 4) % 4;
    if (aim == 3 || den <= 0) {  // anywhere
      const int nb = std::uniform_int_distribution<int>(0, det_positive ? nw - 1 : rb)(rng);
      const std::uint64_t lo = nb == 0 ? 0 : std::uint64_t{1} << (nb - 1);
      mag = nb == 0 ? 0 : std::uniform_int_distribution<std::uint64_t>(lo, 2 * lo - 1)(rng);
    } else {
      const Wide target =
          aim == 2 ? static_cast<Wide>(std::uniform_int_distribution<int>(0, 2)(rng))
                   : (Wide{1} << out.bits) - 2 +
                         static_cast<Wide>(std::uniform_int_distribution<int>(0, 2)(rng));
      const int shift1 = frac - e + 1;  // |n| = T d 2^-(shift + 1)
      const Wide x = target * static_cast<Wide>(den);
      mag = shift1 >= 0 ? (x + (Wide{1} << shift1) - 1) >> shift1 : x << -shift1;
      mag += static_cast<Wide>(std::uniform_int_distribution<int>(0, 1)(rng));
      mag -= std::min<Wide>(mag, static_cast<Wide>(std::uniform_int_distribution<int>(0, 1)(rng)));
    }
    if (mag > limit) mag = limit;
    const bool negative = std::uniform_int_distribution<int>(0, 1)(rng);
    std::int64_t dividend =
        negative ? -static_cast<std::int64_t>(mag) : static_cast<std::int64_t>(mag);
    if (!det_positive && !negative && mag == limit) dividend = rhs.max_raw();  // k's range
    const bool solved = std::uniform_int_distribution<int>(0, 15)(rng) != 0;
    // What solve_fixed_point divides.
    const std::int64_t n = det_positive ? dividend : h > 0 ? dividend : 0;
    const std::int64_t d = det_positive ? det : h > 0 ? h : 1;
    bool want_sat = false;
    std::int64_t want = scaled_quotient(n, d, frac, e, out, &want_sat);
    if (!solved) want = 0, want_sat = false;
    {
      const int shift = frac - e;
      Wide m2 = static_cast<Wide>(n < 0 ? -n : n), dv = static_cast<Wide>(d);
      if (shift >= 0)
        m2 <<= shift;
      else
        dv <<= -shift;
      const Wide t2 = 2 * m2 / dv, edge = (Wide{1} << out.bits) - 1;
      if (t2 + 1 >= edge && t2 <= edge + 1) ++hits[static_cast<std::size_t>(t2 + 1 - edge)];
      if (t2 <= 2) ++hits[3];
    }
    alone += !det_positive;
    u.m->numerator = det_positive ? static_cast<std::uint64_t>(dividend) & mask(nw) : any(nw);
    u.m->rhs = static_cast<std::uint32_t>(
        det_positive ? any(rb) : static_cast<std::uint64_t>(dividend) & mask(rb));
    u.m->diagonal = static_cast<std::uint32_t>(
        det_positive ? any(eb) : static_cast<std::uint64_t>(h) & mask(eb));
    u.m->det = static_cast<std::uint64_t>(det) & mask(dw);
    u.m->det_positive = det_positive;
    u.m->exponent = static_cast<std::uint8_t>(e);
    u.m->load = 1;
    u.m->first = 0;
    u.tick();  // the dividend shifted and registered, the divisor held
    u.m->load = 0;
    u.m->first = 1;
    u.m->solved = solved;
    u.m->numerator = any(nw);
    u.m->rhs = static_cast<std::uint32_t>(any(rb));
    u.m->diagonal = static_cast<std::uint32_t>(any(eb));
    u.m->det = any(dw);
    u.m->det_positive = std::uniform_int_distribution<int>(0, 1)(rng);
    for (int c = 0; c < divide - 1; ++c) {
      u.tick();
      u.m->first = 0;
    }
    u.m->eval();  // the final clock
    ASSERT_EQ(sext(u.m->step_next, out.bits), want)
        << "n " << n << ", d " << d << ", e " << e << ", seed " << seed << ", case " << t;
    ASSERT_EQ(static_cast<bool>(u.m->sat_next), want_sat)
        << "n " << n << ", d " << d << ", e " << e << ", seed " << seed << ", case " << t;
    saturated += want_sat;
  }
  std::printf(
      "%d quotients (%d of an axis alone), %d saturated; T = 2^W - 2: %d, 2^W - 1: %d, "
      "2^W: %d, <= 2: %d\n",
      cases, alone, saturated, hits[0], hits[1], hits[2], hits[3]);
  for (int c : hits) EXPECT_GT(c, cases / 40);
}

TEST(RtlSolverQuotient, DefaultWidthsEqualTheModel) {
  run_quotient<Vsolver_quotient_coord>(default_widths(), 0, seed_for(47, "solver_quotient x"),
                                       20000);
  run_quotient<Vsolver_quotient_angle>(default_widths(), 2, seed_for(48, "solver_quotient theta"),
                                       20000);
}
#ifdef NLOCSM_MATCH_UNIT_SWEEPS  // (the CMake option: widths the top does not use)
TEST(RtlSolverQuotient, WideWidthsEqualTheModel) {
  run_quotient<Vsolver_quotient_coord_wide>(wide_widths(), 0,
                                            seed_for(49, "solver_quotient x wide"), 20000);
  run_quotient<Vsolver_quotient_angle_wide>(wide_widths(), 2,
                                            seed_for(50, "solver_quotient theta wide"), 20000);
}
#endif

}  // namespace
}  // namespace nlocsm::accel
