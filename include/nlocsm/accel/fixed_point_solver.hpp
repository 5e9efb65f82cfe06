#pragma once
// The whole-match unit's 3x3 solve H delta = K in fixed point, bit-accurate. Integer steps that
// hardware does in a few clocks each:
//   1. normalise: a power of two per pose axis (D = diag(2^-e_i)), so that D H D has entries
//      of solve_entry_bits (its diagonal 2^(bits - 3) .. 2^(bits - 1)) and D K entries of
//      solve_rhs_bits, both rounded half up and saturated (the axes' scales differ by the scan
//      radius squared: one common shift would leave the x, y entries a few bits);
//   2. the adjugate (six 2x2 cofactors) and the determinant, exact;
//   3. delta_n = adj(Hn) Kn / det: one division per axis, rounded half away from zero, straight
//      into the pose registers' formats (delta_i = delta_n,i 2^-e_i: the exponent is a shift
//      of the dividend), saturated symmetrically.
// det <= 0 (a direction H does not observe, or the rounded H not positive definite: the MAC
// rounds every product, so a tiny sum of squares can round to 0 beside a cross term that does
// not) solves each axis alone, delta_i = Kn_i / Hn_ii, an axis with Hn_ii <= 0 staying; only an
// H with no positive diagonal entry (no point on the map) is "not solved".

#include <array>
#include <cstdint>

#include "nlocsm/accel/accelerator_config.hpp"
#include "nlocsm/accel/fixed_point_datapath.hpp"

namespace nlocsm::accel {

/// Step 1: the normalised system.
struct NormalisedSystem {
  std::array<int, 3> exponent{};      ///< e_i
  std::array<std::int64_t, 6> h{};    ///< h00, h11, h22, h01, h02, h12 (solve_entry_bits)
  std::array<std::int64_t, 3> k{};    ///< solve_rhs_bits
};

/// Step 2: cofactors c00, c11, c22, c01, c02, c12, the determinant and adj(Hn) Kn.
struct AdjugateSolution {
  std::array<std::int64_t, 6> cofactor{};
  std::int64_t det = 0;
  std::array<std::int64_t, 3> numerator{};
};

struct FixedStep {
  bool solved = false;
  std::int64_t dx = 0, dy = 0;  ///< coordinate format (cells)
  std::int64_t dtheta = 0;      ///< angle format (radians)
  /// Whether a quotient saturated (a step beyond the pose registers' range).
  bool saturated = false;
  /// det <= 0: each axis was solved alone.
  bool diagonal = false;
};

NormalisedSystem normalise_system(const Accumulators& acc, const MatchUnitConfig& m);
AdjugateSolution adjugate_solution(const NormalisedSystem& s);
/// Step 3's operands: per axis the numerator and det, or, when det <= 0, K_i and H_ii (0 and 1
/// for an axis with H_ii <= 0). `solvable` false: no diagonal entry is positive.
struct AxisDivisions {
  bool solvable = false;
  bool diagonal = false;
  std::array<std::int64_t, 3> numerator{};
  std::array<std::int64_t, 3> divisor{};
};
AxisDivisions axis_divisions(const NormalisedSystem& s, const AdjugateSolution& a);
/// Step 3 for one axis: round(numerator 2^(frac - exponent) / det) in `out` (det > 0).
std::int64_t scaled_quotient(std::int64_t numerator, std::int64_t det, int frac, int exponent,
                             const FixedFormat& out, bool* saturated);
/// The three steps.
FixedStep solve_fixed_point(const Accumulators& acc, const DatapathConfig& d,
                            const MatchUnitConfig& m);

}  // namespace nlocsm::accel
