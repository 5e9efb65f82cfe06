#include "nlocsm/accel/fixed_point_solver.hpp"

#include <algorithm>
#include <bit>

namespace nlocsm::accel {
namespace {

// |numerator| 2^29 needs 92 bits: GCC's and Clang's 128-bit integer (the extension keyword keeps
// -Wpedantic quiet about it).
__extension__ typedef unsigned __int128 Wide;

// Shift right by s >= 0, rounding half up (the datapath's rounding).
std::int64_t round_shift(std::int64_t v, int s) {
  return s == 0 ? v : rescale(v, s, 0);
}

}  // namespace

NormalisedSystem normalise_system(const Accumulators& acc, const MatchUnitConfig& m) {
  NormalisedSystem s;
  const int magnitude = m.solve_entry_bits - 1;
  for (int i = 0; i < 3; ++i) {
    // H_ii is a sum of squares, >= 0 (saturated sums too).
    const int b = static_cast<int>(
        std::bit_width(static_cast<std::uint64_t>(std::max<std::int64_t>(0, acc.h_diag[i]))));
    s.exponent[i] = std::max(0, (b - magnitude + 1) / 2);
  }
  const FixedFormat entry{m.solve_entry_bits, 0};
  const FixedFormat rhs{m.solve_rhs_bits, 0};
  const auto& e = s.exponent;
  s.h[0] = saturate(round_shift(acc.h_diag[0], 2 * e[0]), entry);
  s.h[1] = saturate(round_shift(acc.h_diag[1], 2 * e[1]), entry);
  s.h[2] = saturate(round_shift(acc.h_diag[2], 2 * e[2]), entry);
  s.h[3] = saturate(round_shift(acc.h_off[0], e[0] + e[1]), entry);
  s.h[4] = saturate(round_shift(acc.h_off[1], e[0] + e[2]), entry);
  s.h[5] = saturate(round_shift(acc.h_off[2], e[1] + e[2]), entry);
  for (int i = 0; i < 3; ++i) s.k[i] = saturate(round_shift(acc.k[i], e[i]), rhs);
  return s;
}

AdjugateSolution adjugate_solution(const NormalisedSystem& s) {
  // With validate(MatchUnitConfig)'s widths (3 entry bits <= 63, 2 entry + rhs bits <= 63) the
  // determinant and the numerators fit 63 bits.
  const std::int64_t a = s.h[0], b = s.h[1], c = s.h[2], d = s.h[3], e = s.h[4], f = s.h[5];
  AdjugateSolution r;
  auto& cf = r.cofactor;
  cf[0] = b * c - f * f;  // c00
  cf[1] = a * c - e * e;  // c11
  cf[2] = a * b - d * d;  // c22
  cf[3] = e * f - d * c;  // c01
  cf[4] = d * f - e * b;  // c02
  cf[5] = d * e - a * f;  // c12
  r.det = a * cf[0] + d * cf[3] + e * cf[4];
  const auto& k = s.k;
  r.numerator[0] = cf[0] * k[0] + cf[3] * k[1] + cf[4] * k[2];
  r.numerator[1] = cf[3] * k[0] + cf[1] * k[1] + cf[5] * k[2];
  r.numerator[2] = cf[4] * k[0] + cf[5] * k[1] + cf[2] * k[2];
  return r;
}

std::int64_t scaled_quotient(std::int64_t numerator, std::int64_t det, int frac, int exponent,
                             const FixedFormat& out, bool* saturated) {
  // |numerator| 2^shift / det with shift = frac - exponent; a negative shift scales det up.
  const int shift = frac - exponent;
  // |INT64_MIN| fits the unsigned 64 bits.
  const std::uint64_t mag = numerator < 0 ? 0 - static_cast<std::uint64_t>(numerator)
                                          : static_cast<std::uint64_t>(numerator);
  Wide n = mag;
  Wide dv = static_cast<Wide>(det);
  if (shift >= 0) {
    n <<= shift;
  } else {
    dv <<= -shift;
  }
  // Half away from zero: floor((2n + d) / 2d).
  const Wide q = (2 * n + dv) / (2 * dv);
  const auto limit = static_cast<Wide>(out.max_raw());
  const bool sat = q > limit;
  if (sat && saturated) *saturated = true;
  const auto value = static_cast<std::int64_t>(sat ? limit : q);
  return numerator < 0 ? -value : value;
}

AxisDivisions axis_divisions(const NormalisedSystem& s, const AdjugateSolution& a) {
  AxisDivisions d;
  if (a.det > 0) {
    d.solvable = true;
    d.numerator = a.numerator;
    d.divisor = {a.det, a.det, a.det};
    return d;
  }
  // Each axis alone: an axis without curvature stays; none with any is singular.
  for (int i = 0; i < 3; ++i) {
    const bool curved = s.h[i] > 0;
    d.solvable = d.solvable || curved;
    d.numerator[i] = curved ? s.k[i] : 0;
    d.divisor[i] = curved ? s.h[i] : 1;
  }
  d.diagonal = d.solvable;
  return d;
}

FixedStep solve_fixed_point(const Accumulators& acc, const DatapathConfig& d,
                            const MatchUnitConfig& m) {
  FixedStep step;
  const NormalisedSystem s = normalise_system(acc, m);
  const AxisDivisions q = axis_divisions(s, adjugate_solution(s));
  if (!q.solvable) return step;
  step.solved = true;
  step.diagonal = q.diagonal;
  const int frac[3] = {d.coordinate_frac, d.coordinate_frac, d.angle_bits()};
  const FixedFormat out[3] = {d.coordinate(), d.coordinate(), d.angle()};
  std::int64_t* axis[3] = {&step.dx, &step.dy, &step.dtheta};
  for (int i = 0; i < 3; ++i) {
    *axis[i] = scaled_quotient(q.numerator[i], q.divisor[i], frac[i], s.exponent[i], out[i],
                               &step.saturated);
  }
  return step;
}

}  // namespace nlocsm::accel
