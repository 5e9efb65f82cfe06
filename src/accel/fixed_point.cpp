#include "nlocsm/accel/fixed_point.hpp"

#include <cmath>

namespace nlocsm::accel {

double FixedFormat::lsb() const {
  return std::ldexp(1.0, -frac);
}

std::string FixedFormat::name() const {
  std::string s = "s";  // built by appending: GCC 12 warns falsely on "s" + std::string
  s += std::to_string(bits - 1 - frac);
  s += '.';
  s += std::to_string(frac);
  return s;
}

std::int64_t wrap(std::int64_t raw, const FixedFormat& f) {
  const int unused = 64 - f.bits;
  return static_cast<std::int64_t>(static_cast<std::uint64_t>(raw) << unused) >> unused;
}

std::int64_t saturate(std::int64_t raw, const FixedFormat& f, SaturationCount* count) {
  if (raw > f.max_raw()) {
    if (count) ++count->events;
    return f.max_raw();
  }
  if (raw < f.min_raw()) {
    if (count) ++count->events;
    return f.min_raw();
  }
  return raw;
}

std::int64_t quantize(double v, const FixedFormat& f, SaturationCount* count) {
  if (std::isnan(v)) return 0;
  const double scaled = std::floor(std::ldexp(v, f.frac) + 0.5);
  if (scaled >= static_cast<double>(f.max_raw())) return saturate(f.max_raw() + 1, f, count);
  if (scaled <= static_cast<double>(f.min_raw())) {
    return scaled < static_cast<double>(f.min_raw()) ? saturate(f.min_raw() - 1, f, count)
                                                     : f.min_raw();
  }
  return static_cast<std::int64_t>(scaled);
}

double to_double(std::int64_t raw, const FixedFormat& f) {
  return std::ldexp(static_cast<double>(raw), -f.frac);
}

std::int64_t rescale(std::int64_t raw, int from_frac, int to_frac) {
  if (to_frac >= from_frac) return raw * (std::int64_t{1} << (to_frac - from_frac));
  const int shift = from_frac - to_frac;
  return (raw + (std::int64_t{1} << (shift - 1))) >> shift;  // arithmetic shift: half up
}

std::int64_t multiply(std::int64_t a, int a_frac, std::int64_t b, int b_frac,
                      const FixedFormat& out, SaturationCount* count) {
  // Operands are at most 31 bits wide in every format the model allows, so a * b fits 62 bits.
  return saturate(rescale(a * b, a_frac + b_frac, out.frac), out, count);
}

}  // namespace nlocsm::accel
