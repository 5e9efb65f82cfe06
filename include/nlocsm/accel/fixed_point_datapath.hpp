#pragma once
// The score / H-K calculation module of the accelerator (Figure 12), bit-accurate. All
// coordinates are in cells of the map in local memory (the host converts), which is why eq. (4)
// needs no 1/resolution here; the host scales H and K back to metres.
//
//   subtask 1  CoordinateUnit     S_i and dS_i/dtheta: 4 multipliers, 4 adders (Fig. 12a)
//   subtask 2  MapReadController  addresses of eqs. (5)-(8), the four cells (Fig. 12b)
//   subtask 3  GradientUnit       M (eq. 3), grad M (eq. 4), f = target - M (Fig. 12c)
//   subtask 4  MatrixMultiplier   j = grad M * dS/dL (eq. 9): 2 multipliers, 1 adder (Fig. 12d)
//   subtask 5  MatrixMac          H += j^T j, K += j^T f (eq. 10), serial (Fig. 12e)
// Coarse mode uses subtasks 1, 2 (one cell) and 5 (score += cell).
//
// Rounding: every product is rounded half up to the destination's fractional bits; every
// register saturates. Out of the map: a cell whose column or row lies outside the map reads 0,
// the same rule as the float engine.

#include <array>
#include <cstdint>
#include <vector>

#include "nlocsm/accel/accelerator_config.hpp"
#include "nlocsm/accel/cordic.hpp"

namespace nlocsm::accel {

/// Map memory: 8-bit cells, row-major, row 0 at the bottom; a cell byte c means c / 256.
struct MapMemory {
  std::int64_t row_len = 0;  // the registers' values: the check at start bounds them
  std::int64_t rows = 0;
  std::vector<std::uint8_t> cells;

  std::uint8_t read(std::int64_t x, std::int64_t y) const {
    if (x < 0 || y < 0 || x >= row_len || y >= rows) return 0;
    return cells[static_cast<std::size_t>(y * row_len + x)];
  }
};

struct PointRegister {
  std::int64_t x = 0;  ///< coordinate format, cells
  std::int64_t y = 0;
};

struct PoseRegisters {
  std::int64_t x = 0;  ///< coordinate format, cells, relative to the map's continuous origin
  std::int64_t y = 0;
  SinCos trig;  ///< from the CORDIC unit
};

struct CoordinateOutput {
  std::int64_t sx = 0, sy = 0;    ///< S_i
  std::int64_t dsx = 0, dsy = 0;  ///< dS_i/dtheta
};

struct MapReadOutput {
  std::int64_t x0 = 0, y0 = 0;          ///< integer parts of S_i
  std::array<std::int64_t, 4> address;  ///< P00, P10, P01, P11 (eqs. 5-8)
  std::array<std::uint8_t, 4> cells;    ///< M(P00), M(P10), M(P01), M(P11)
};

struct GradientOutput {
  std::int64_t value = 0;  ///< M, value format
  std::int64_t gx = 0;     ///< dM/dx per cell, gradient format
  std::int64_t gy = 0;
  std::int64_t f = 0;  ///< target - M, residual format
};

struct Jacobian {
  std::array<std::int64_t, 3> j{};  ///< jacobian format
};

/// H diagonal, H off-diagonal (01, 02, 12), K and sum f^2, in the accumulator format; the score.
struct Accumulators {
  std::array<std::int64_t, 3> h_diag{};
  std::array<std::int64_t, 3> h_off{};
  std::array<std::int64_t, 3> k{};
  std::int64_t e = 0;
  std::uint64_t score = 0;
};

class FixedPointDatapath {
 public:
  explicit FixedPointDatapath(const DatapathConfig& config);

  const DatapathConfig& config() const { return config_; }
  const Cordic& cordic() const { return cordic_; }

  CoordinateOutput coordinate_unit(const PointRegister& p, const PoseRegisters& pose);
  MapReadOutput map_read_controller(const CoordinateOutput& c, const MapMemory& map) const;
  GradientOutput gradient_unit(const CoordinateOutput& c, const MapReadOutput& m,
                               std::int64_t target);
  Jacobian matrix_multiplier(const GradientOutput& g, const CoordinateOutput& c);
  void matrix_mac(const Jacobian& j, std::int64_t f, Accumulators& acc);

  /// get_score over all points (coarse mode).
  std::uint64_t score(const std::vector<PointRegister>& points, const PoseRegisters& pose,
                      const MapMemory& map);
  /// get_HessianDerivs over all points (fine mode).
  Accumulators hessian_derivs(const std::vector<PointRegister>& points, const PoseRegisters& pose,
                              const MapMemory& map, std::int64_t target);

  /// Saturations seen since construction, over all registers.
  std::uint64_t saturations() const { return sat_.events; }

 private:
  DatapathConfig config_;
  Cordic cordic_;
  FixedFormat sincos_, coord_, weight_, value_, grad_, res_, jac_, acc_;
  SaturationCount sat_;
};

}  // namespace nlocsm::accel
