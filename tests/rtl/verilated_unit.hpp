#pragma once
// A Verilated unit model driven clock by clock, with a random initial state (as the top's
// models), and the raw-bit helpers its ports need. Shared by the unit tests.

#include <cstdint>
#include <memory>

#include <verilated.h>

namespace nlocsm::rtlsim::testing {

template <class M>
struct VerilatedUnit {
  VerilatedContext context;
  std::unique_ptr<M> m;
  /// `seed` seeds the random initial state (--x-initial unique).
  explicit VerilatedUnit(std::uint64_t seed = 12) {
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

/// A port's raw bits as a signed value of `bits` bits.
inline std::int64_t sext(std::uint64_t raw, int bits) {
  const int unused = 64 - bits;
  return static_cast<std::int64_t>(raw << unused) >> unused;
}

/// The low `bits` bits of `v`, as a port carries them.
inline std::uint64_t bits_of(std::int64_t v, int bits) {
  return static_cast<std::uint64_t>(v) & (bits == 64 ? ~0ull : ((1ull << bits) - 1));
}

}  // namespace nlocsm::rtlsim::testing
