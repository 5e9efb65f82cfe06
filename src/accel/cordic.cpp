#include "nlocsm/accel/cordic.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "nlocsm/pose2d.hpp"

namespace nlocsm::accel {

Cordic::Cordic(const FixedFormat& out, int iterations, int angle_frac)
    : out_(out), iterations_(iterations), angle_frac_(angle_frac), internal_frac_(out.frac + 2) {
  if (iterations < 1 || iterations > 40)
    throw std::invalid_argument("CORDIC iterations must be in [1, 40]");
  if (out.bits < 4 || out.bits > 31 || out.frac < 1 || out.frac > out.bits - 1) {
    throw std::invalid_argument("CORDIC output format must have 4..31 bits");
  }
  if (angle_frac < 4 || angle_frac > 40)
    throw std::invalid_argument("CORDIC angle bits out of range");
  // A later micro-rotation's angle rounds to half an angle LSB or less: it adds nothing, and its
  // table entry would depend on how exactly atan is evaluated.
  if (iterations > angle_frac + 1)
    throw std::invalid_argument("CORDIC iterations must not exceed the angle bits + 1");
  double k = 1.0;
  for (int i = 0; i < iterations; ++i) {
    atan_table_.push_back(static_cast<std::int64_t>(
        std::llround(std::ldexp(std::atan(std::ldexp(1.0, -i)), angle_frac))));
    k *= std::cos(std::atan(std::ldexp(1.0, -i)));
  }
  gain_ = std::llround(std::ldexp(k, internal_frac_));
  half_pi_ = std::llround(std::ldexp(std::numbers::pi / 2.0, angle_frac));
}

SinCos Cordic::compute(std::int64_t angle) const {
  // Fold into [-pi/2, pi/2]: sin(a -+ pi) = -sin(a), cos(a -+ pi) = -cos(a).
  bool negate = false;
  if (angle > half_pi_) {
    angle -= 2 * half_pi_;
    negate = true;
  } else if (angle < -half_pi_) {
    angle += 2 * half_pi_;
    negate = true;
  }
  std::int64_t x = gain_, y = 0, z = angle;
  for (int i = 0; i < iterations_; ++i) {
    const std::int64_t dx = x >> i, dy = y >> i;
    if (z >= 0) {
      x -= dy;
      y += dx;
      z -= atan_table_[i];
    } else {
      x += dy;
      y -= dx;
      z += atan_table_[i];
    }
  }
  // Undo the fold before saturating, so that the result always fits the output format.
  if (negate) {
    x = -x;
    y = -y;
  }
  SinCos r;
  r.cos = saturate(rescale(x, internal_frac_, out_.frac), out_);
  r.sin = saturate(rescale(y, internal_frac_, out_.frac), out_);
  return r;
}

SinCos Cordic::compute_radians(double radians) const {
  const double a = normalize_angle(std::isfinite(radians) ? radians : 0.0);
  return compute(std::llround(std::ldexp(a, angle_frac_)));
}

double Cordic::error_bound() const {
  // Residual angle after n rotations <= atan(2^-(n-1)); each step truncates x, y by < 1 internal
  // LSB (n steps, gain <= 1.65); angle table rounding n/2 angle LSBs; output rounding 1/2 LSB.
  const double residual = std::atan(std::ldexp(1.0, -(iterations_ - 1)));
  const double steps = 1.65 * iterations_ * std::ldexp(1.0, -internal_frac_);
  const double table = 0.5 * iterations_ * std::ldexp(1.0, -angle_frac_);
  return residual + steps + table + 0.5 * out_.lsb() + std::ldexp(1.0, -internal_frac_);
}

}  // namespace nlocsm::accel
