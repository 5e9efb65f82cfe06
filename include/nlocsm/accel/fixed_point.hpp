#pragma once
// Two's complement fixed-point values as the accelerator holds them: an integer of `bits` bits
// (sign included) scaled by 2^-frac. Every operation rounds half up (add half an LSB, shift
// right arithmetically) and saturates to the format's range.

#include <cstdint>
#include <string>

namespace nlocsm::accel {

struct FixedFormat {
  int bits = 16;  ///< total width, sign included (2..62)
  int frac = 8;   ///< fractional bits

  std::int64_t max_raw() const { return (std::int64_t{1} << (bits - 1)) - 1; }
  std::int64_t min_raw() const { return -(std::int64_t{1} << (bits - 1)); }
  double lsb() const;
  /// "s15.8": sign, integer bits, fractional bits.
  std::string name() const;
};

/// Counts saturations so a report can say whether a format was wide enough.
struct SaturationCount {
  std::uint64_t events = 0;
};

/// What a register of the format's width holds when given `raw`: the low bits, sign-extended.
std::int64_t wrap(std::int64_t raw, const FixedFormat& f);
/// Clamps to the format's range.
std::int64_t saturate(std::int64_t raw, const FixedFormat& f, SaturationCount* count = nullptr);
/// Nearest representable value of `v` (half up), saturated; NaN gives 0.
std::int64_t quantize(double v, const FixedFormat& f, SaturationCount* count = nullptr);
double to_double(std::int64_t raw, const FixedFormat& f);
/// raw * 2^-from_frac re-expressed with to_frac bits (rounding half up when bits are dropped).
std::int64_t rescale(std::int64_t raw, int from_frac, int to_frac);
/// a (a_frac bits) * b (b_frac bits) -> `out`, rounded half up and saturated.
std::int64_t multiply(std::int64_t a, int a_frac, std::int64_t b, int b_frac,
                      const FixedFormat& out, SaturationCount* count = nullptr);

}  // namespace nlocsm::accel
