#pragma once
// Bilinear interpolation of a grid level and its gradient (the paper's eqs. 3 and 4).
//
// Interpolation nodes are the cell centres: the continuous cell coordinate of world x is
// u = (x - ox) / cell - 0.5, so an integer u lies on a centre and the interpolated map equals the
// cell value there (no half-cell bias against walls that lie on cell centres).

#include <cmath>
#include <cstdint>

#include "nlocsm/grid_pyramid.hpp"

namespace nlocsm {

enum class GradientFormula {
  kCorrected,     ///< d/dy uses M(P11) - M(P10), gradient scaled by 1/cell to world units
  kPaperLiteral,  ///< eq. (4) read with "+" for the "±" and no 1/cell factor (kept to test it)
};

struct BilinearSample {
  float value = 0.0f;  ///< interpolated probability M(P_m) in [0, 1]
  float dx = 0.0f;     ///< dM/dx (per metre for kCorrected)
  float dy = 0.0f;     ///< dM/dy
};

/// Samples `level` at continuous cell coordinates (u, v). Outside the padded level everything is
/// zero, the same as the zero cells around the map.
inline BilinearSample sample_bilinear(const GridLevel& level, float u, float v,
                                      GradientFormula formula = GradientFormula::kCorrected) {
  constexpr float kInv255 = 1.0f / 255.0f;
  constexpr float kPad = static_cast<float>(GridLevel::kPad);
  // The float compare also rejects NaN and values too large for int.
  if (!(u >= -kPad && v >= -kPad && u < static_cast<float>(level.width() + GridLevel::kPad - 1) &&
        v < static_cast<float>(level.height() + GridLevel::kPad - 1))) {
    return {};
  }
  // u + kPad >= 0, so truncation is floor (std::floor is a library call without SSE4.1).
  const int i0 = static_cast<int>(u + kPad) - GridLevel::kPad;
  const int j0 = static_cast<int>(v + kPad) - GridLevel::kPad;
  const float ax = u - static_cast<float>(i0);  // (x - x0) / (x1 - x0)
  const float ay = v - static_cast<float>(j0);
  const std::uint8_t* row0 = level.cell_ptr(i0, j0);
  const std::uint8_t* row1 = row0 + level.stride();
  const float m00 = row0[0] * kInv255, m10 = row0[1] * kInv255;
  const float m01 = row1[0] * kInv255, m11 = row1[1] * kInv255;
  BilinearSample s;
  s.value = ay * (ax * m11 + (1.0f - ax) * m01) + (1.0f - ay) * (ax * m10 + (1.0f - ax) * m00);
  const float gx = ay * (m11 - m01) + (1.0f - ay) * (m10 - m00);
  if (formula == GradientFormula::kCorrected) {
    const float gy = ax * (m11 - m10) + (1.0f - ax) * (m01 - m00);
    const float inv_cell = static_cast<float>(level.inv_cell_size());
    s.dx = gx * inv_cell;
    s.dy = gy * inv_cell;
  } else {
    s.dx = gx;
    s.dy = ax * (m11 + m10) + (1.0f - ax) * (m01 - m00);
  }
  return s;
}

/// World point to continuous cell coordinates of `level`.
inline void world_to_continuous(const GridLevel& level, double x, double y, float& u, float& v) {
  u = static_cast<float>((x - level.origin().x()) * level.inv_cell_size() - 0.5);
  v = static_cast<float>((y - level.origin().y()) * level.inv_cell_size() - 0.5);
}

}  // namespace nlocsm
