#pragma once
// sin and cos of the pose angle by CORDIC in rotation mode (the angle calculator of the
// preprocessing module): the angle is folded into [-pi/2, pi/2], then `iterations` shift-and-add
// micro-rotations by atan(2^-i) drive the residual angle to zero; the start vector (K, 0) with
// K = prod cos(atan(2^-i)) leaves cos and sin unscaled.

#include <cstdint>
#include <vector>

#include "nlocsm/accel/fixed_point.hpp"

namespace nlocsm::accel {

struct SinCos {
  std::int64_t sin = 0;  ///< in the output format
  std::int64_t cos = 0;
};

class Cordic {
 public:
  /// `out`: format of sin and cos (the paper: 15 bits; with no integer bit, 1 saturates to
  /// 1 - 2^-frac); the angle register has `angle_frac`
  /// fractional bits of radians; the internal x, y registers carry 2 guard bits.
  Cordic(const FixedFormat& out, int iterations, int angle_frac = 16);

  /// sin/cos of an angle given in radians with angle_frac fractional bits, any value in
  /// [-4, 4) (the host normalises to (-pi, pi]).
  SinCos compute(std::int64_t angle) const;
  /// Convenience: quantises `radians` (normalised first) to the angle register.
  SinCos compute_radians(double radians) const;

  const FixedFormat& output_format() const { return out_; }
  int iterations() const { return iterations_; }
  int angle_frac() const { return angle_frac_; }
  /// Worst-case |error| of sin or cos, from the formats: the residual angle after the last
  /// micro-rotation (atan 2^-(n-1)), the rounding of every step and of the output.
  double error_bound() const;
  /// Clock cycles per angle: one micro-rotation per clock plus fold and output registers.
  int latency_cycles() const { return iterations_ + 2; }

 private:
  FixedFormat out_;
  int iterations_;
  int angle_frac_;
  int internal_frac_;
  std::vector<std::int64_t> atan_table_;  ///< atan(2^-i), angle_frac bits
  std::int64_t gain_;                     ///< K, internal_frac bits
  std::int64_t half_pi_;
};

}  // namespace nlocsm::accel
