#include "nlocsm/accel/fixed_point_datapath.hpp"

#include <stdexcept>

namespace nlocsm::accel {

FixedPointDatapath::FixedPointDatapath(const DatapathConfig& c)
    : config_(c),
      cordic_(c.sincos(), c.cordic_iterations, c.angle_bits()),
      sincos_(c.sincos()),
      coord_(c.coordinate()),
      weight_(c.weight()),
      value_(c.value()),
      grad_(c.gradient()),
      res_(c.residual()),
      jac_(c.jacobian()),
      acc_(c.accumulator()) {
  // 14 keeps every multiplier operand within 31 bits, so products fit 62.
  for (int f : {c.coordinate_frac, c.weight_frac, c.value_frac, c.gradient_frac, c.residual_frac,
                c.jacobian_frac, c.accumulator_frac}) {
    if (f < 2 || f > 14) throw std::invalid_argument("fractional bits must be in [2, 14]");
  }
}

CoordinateOutput FixedPointDatapath::coordinate_unit(const PointRegister& p,
                                                     const PoseRegisters& pose) {
  const int sf = sincos_.frac, cf = coord_.frac;
  // The four multipliers.
  const std::int64_t s_px = multiply(pose.trig.sin, sf, p.x, cf, coord_, &sat_);
  const std::int64_t c_py = multiply(pose.trig.cos, sf, p.y, cf, coord_, &sat_);
  const std::int64_t c_px = multiply(pose.trig.cos, sf, p.x, cf, coord_, &sat_);
  const std::int64_t s_py = multiply(pose.trig.sin, sf, p.y, cf, coord_, &sat_);
  // The four adders: the rotated point, then the translation; dS/dtheta is the rotated point
  // turned by 90 degrees (line 26 of Algorithm 2).
  const std::int64_t rx = saturate(c_px - s_py, coord_, &sat_);
  const std::int64_t ry = saturate(s_px + c_py, coord_, &sat_);
  CoordinateOutput out;
  out.sx = saturate(rx + pose.x, coord_, &sat_);
  out.sy = saturate(ry + pose.y, coord_, &sat_);
  out.dsx = saturate(-ry, coord_, &sat_);
  out.dsy = rx;
  return out;
}

MapReadOutput FixedPointDatapath::map_read_controller(const CoordinateOutput& c,
                                                      const MapMemory& map) const {
  MapReadOutput m;
  m.x0 = c.sx >> coord_.frac;  // arithmetic shift: floor
  m.y0 = c.sy >> coord_.frac;
  const std::int64_t row = map.row_len;
  m.address = {m.y0 * row + m.x0, m.y0 * row + m.x0 + 1, m.y0 * row + m.x0 + row,
               m.y0 * row + m.x0 + row + 1};
  m.cells = {map.read(m.x0, m.y0), map.read(m.x0 + 1, m.y0), map.read(m.x0, m.y0 + 1),
             map.read(m.x0 + 1, m.y0 + 1)};
  return m;
}

GradientOutput FixedPointDatapath::gradient_unit(const CoordinateOutput& c, const MapReadOutput& m,
                                                 std::int64_t target) {
  const int wf = weight_.frac, vf = value_.frac, cf = coord_.frac;
  const std::int64_t one = std::int64_t{1} << wf;
  // Interpolation weights: the fractional parts of S_i (x - x0, y - y0).
  const std::int64_t ax = rescale(c.sx - (m.x0 << cf), cf, wf);
  const std::int64_t ay = rescale(c.sy - (m.y0 << cf), cf, wf);
  // Cells are c / 256: 8 fractional bits re-expressed in the value format.
  const std::int64_t m00 = rescale(m.cells[0], 8, vf), m10 = rescale(m.cells[1], 8, vf);
  const std::int64_t m01 = rescale(m.cells[2], 8, vf), m11 = rescale(m.cells[3], 8, vf);
  // weight x value products, rounded into the destination's format.
  auto mul = [&](std::int64_t w, std::int64_t v, const FixedFormat& out) {
    return multiply(w, wf, v, vf, out, &sat_);
  };
  // Eq. (3): the x interpolation of the top and bottom rows, then y.
  const std::int64_t top =
      saturate(mul(ax, m11, value_) + mul(one - ax, m01, value_), value_, &sat_);
  const std::int64_t bottom =
      saturate(mul(ax, m10, value_) + mul(one - ax, m00, value_), value_, &sat_);
  GradientOutput g;
  g.value = saturate(mul(ay, top, value_) + mul(one - ay, bottom, value_), value_, &sat_);
  // Eq. (4) with the corrected sign, per cell.
  g.gx = saturate(mul(ay, m11 - m01, grad_) + mul(one - ay, m10 - m00, grad_), grad_, &sat_);
  g.gy = saturate(mul(ax, m11 - m10, grad_) + mul(one - ax, m01 - m00, grad_), grad_, &sat_);
  g.f = saturate(rescale(target - g.value, vf, res_.frac), res_, &sat_);
  return g;
}

Jacobian FixedPointDatapath::matrix_multiplier(const GradientOutput& g, const CoordinateOutput& c) {
  // Eq. (9): the identity part of dS/dL passes the gradient through; j3 takes two multipliers
  // and one adder.
  const int gf = grad_.frac;
  Jacobian j;
  j.j[0] = saturate(rescale(g.gx, gf, jac_.frac), jac_, &sat_);
  j.j[1] = saturate(rescale(g.gy, gf, jac_.frac), jac_, &sat_);
  j.j[2] = saturate(multiply(g.gx, gf, c.dsx, coord_.frac, jac_, &sat_) +
                        multiply(g.gy, gf, c.dsy, coord_.frac, jac_, &sat_),
                    jac_, &sat_);
  return j;
}

void FixedPointDatapath::matrix_mac(const Jacobian& jac, std::int64_t f, Accumulators& acc) {
  const int jf = jac_.frac, rf = res_.frac;
  auto mac = [&](std::int64_t& reg, std::int64_t a, int af, std::int64_t b, int bf) {
    reg = saturate(reg + multiply(a, af, b, bf, acc_, &sat_), acc_, &sat_);
  };
  const auto& j = jac.j;
  mac(acc.h_diag[0], j[0], jf, j[0], jf);
  mac(acc.h_diag[1], j[1], jf, j[1], jf);
  mac(acc.h_diag[2], j[2], jf, j[2], jf);
  mac(acc.h_off[0], j[0], jf, j[1], jf);
  mac(acc.h_off[1], j[0], jf, j[2], jf);
  mac(acc.h_off[2], j[1], jf, j[2], jf);
  for (int q = 0; q < 3; ++q) mac(acc.k[q], j[q], jf, f, rf);
  mac(acc.e, f, rf, f, rf);
}

std::uint64_t FixedPointDatapath::score(const std::vector<PointRegister>& points,
                                        const PoseRegisters& pose, const MapMemory& map) {
  std::uint64_t total = 0;
  for (const PointRegister& p : points) {
    const CoordinateOutput c = coordinate_unit(p, pose);
    total += map.read(c.sx >> coord_.frac, c.sy >> coord_.frac);
  }
  return total;
}

Accumulators FixedPointDatapath::hessian_derivs(const std::vector<PointRegister>& points,
                                                const PoseRegisters& pose, const MapMemory& map,
                                                std::int64_t target) {
  Accumulators acc;
  for (const PointRegister& p : points) {
    const CoordinateOutput c = coordinate_unit(p, pose);
    const MapReadOutput m = map_read_controller(c, map);
    const GradientOutput g = gradient_unit(c, m, target);
    matrix_mac(matrix_multiplier(g, c), g.f, acc);
  }
  return acc;
}

}  // namespace nlocsm::accel
