#include "nlocsm/gauss_newton_refiner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "nlocsm/bilinear_interpolator.hpp"
#include "nlocsm/matching_engine.hpp"

namespace nlocsm {
namespace {

// Points are processed in blocks: (1) coordinates and cell addresses, vectorisable; (2) the four
// cell reads, scalar; (3) interpolation, J, f and the sums in kLanes independent lanes, which the
// compiler vectorises without reassociating float additions. Sums go to double per block.
constexpr std::size_t kBlock = 64;
// One SIMD register of floats: 11 running sums then fit the register file without spills.
#if defined(__AVX__)
constexpr std::size_t kLanes = 8;
#else
constexpr std::size_t kLanes = 4;
#endif

struct Block {
  alignas(32) float rx[kBlock];
  alignas(32) float ry[kBlock];
  alignas(32) float ax[kBlock];
  alignas(32) float ay[kBlock];
  alignas(32) float w[kBlock];  // 1 for a point, 0 for the padding of the last block
  alignas(32) std::int32_t addr[kBlock];
  alignas(32) float m00[kBlock];
  alignas(32) float m10[kBlock];
  alignas(32) float m01[kBlock];
  alignas(32) float m11[kBlock];
};

}  // namespace

HessianDerivs compute_hessian_derivs(const GridLevel& level, const PointBuffer& points,
                                     const Pose2D& pose, GradientFormula formula, float target) {
  const double ic = level.inv_cell_size();
  const float c = static_cast<float>(std::cos(pose.theta));
  const float s = static_cast<float>(std::sin(pose.theta));
  const float icf = static_cast<float>(ic);
  constexpr float kPad = static_cast<float>(GridLevel::kPad);
  // Continuous coordinates shifted by the border, so that every valid one is >= 0.
  const float tu = static_cast<float>((pose.x - level.origin().x()) * ic - 0.5) + kPad;
  const float tv = static_cast<float>((pose.y - level.origin().y()) * ic - 0.5) + kPad;
  const float u_hi = static_cast<float>(level.width() + 2 * GridLevel::kPad) - 1.5f;
  const float v_hi = static_cast<float>(level.height() + 2 * GridLevel::kPad) - 1.5f;
  const std::int32_t stride = level.stride();
  const std::uint8_t* cells = level.cell_ptr(-GridLevel::kPad, -GridLevel::kPad);
  const bool literal = formula == GradientFormula::kPaperLiteral;
  const float literal_extra = literal ? 2.0f : 0.0f;
  // Gradient per metre (kCorrected) or per cell (eq. 4 as printed), from cell values / 255.
  const float gscale = (literal ? 1.0f : icf) / ProbabilityGrid::kCellScale;
  const float vscale = 1.0f / ProbabilityGrid::kCellScale;

  Block b;
  double acc[11] = {};
  for (std::size_t k0 = 0; k0 < points.size(); k0 += kBlock) {
    const std::size_t n = std::min(kBlock, points.size() - k0);
    const std::size_t n_pad = (n + kLanes - 1) / kLanes * kLanes;
    // (1) S_i = R s_i + t in cell units.
    for (std::size_t k = 0; k < n; ++k) {
      const float x = points.x[k0 + k], y = points.y[k0 + k];
      const float rx = c * x - s * y, ry = s * x + c * y;
      // Clamping keeps u, v on the level; a point beyond the map lands in the zero border, so
      // it reads zeros as the out-of-map rule says. min/max compile to branch-free code, and
      // max(0, NaN) is 0.
      const float u = std::min(u_hi, std::max(0.0f, rx * icf + tu));
      const float v = std::min(v_hi, std::max(0.0f, ry * icf + tv));
      const auto i0 = static_cast<std::int32_t>(u), j0 = static_cast<std::int32_t>(v);  // floor
      b.rx[k] = rx;
      b.ry[k] = ry;
      b.ax[k] = u - static_cast<float>(i0);
      b.ay[k] = v - static_cast<float>(j0);
      b.addr[k] = j0 * stride + i0;
      b.w[k] = 1.0f;
    }
    for (std::size_t k = n; k < n_pad; ++k) {
      b.rx[k] = b.ry[k] = b.ax[k] = b.ay[k] = b.w[k] = 0.0f;
      b.addr[k] = 0;
    }
    // (2) The four neighbours P00, P10, P01, P11 (eqs. 5-8).
    for (std::size_t k = 0; k < n_pad; ++k) {
      const std::uint8_t* p = cells + b.addr[k];
      b.m00[k] = p[0];
      b.m10[k] = p[1];
      b.m01[k] = p[stride];
      b.m11[k] = p[stride + 1];
    }
    // (3) Bilinear value and gradient (eqs. 3-4), J (line 26, eq. 9), H and K (eq. 10).
    float sum[11][kLanes] = {};
    for (std::size_t k = 0; k < n_pad; k += kLanes) {
      for (std::size_t l = 0; l < kLanes; ++l) {
        const std::size_t q = k + l;
        const float ax = b.ax[q], ay = b.ay[q];
        const float m00 = b.m00[q], m10 = b.m10[q], m01 = b.m01[q], m11 = b.m11[q];
        // Eqs. 3-4 regrouped: M = m00 + ax*a + ay*b + ax*ay*c, dM/du = a + ay*c, dM/dv = b + ax*c.
        const float ea = m10 - m00, eb = m01 - m00, ec = m11 - m10 - m01 + m00;
        const float value = (m00 + ax * ea + ay * (eb + ax * ec)) * vscale;
        const float dx = (ea + ay * ec) * gscale;
        // The literal eq. 4 has M(P11) + M(P10) where the gradient has M(P11) - M(P10).
        const float dy = (eb + ax * ec + literal_extra * ax * m10) * gscale;
        // dS/dtheta = (-sin*sx - cos*sy, cos*sx - sin*sy) = (-ry, rx)
        const float j0 = dx, j1 = dy, j2 = dy * b.rx[q] - dx * b.ry[q];
        const float f = (target - value) * b.w[q];
        sum[0][l] += j0 * j0;
        sum[1][l] += j0 * j1;
        sum[2][l] += j0 * j2;
        sum[3][l] += j1 * j1;
        sum[4][l] += j1 * j2;
        sum[5][l] += j2 * j2;
        sum[6][l] += j0 * f;
        sum[7][l] += j1 * f;
        sum[8][l] += j2 * f;
        sum[9][l] += f * f;
        sum[10][l] += value * b.w[q];
      }
    }
    for (int q = 0; q < 11; ++q) {
      for (std::size_t l = 0; l < kLanes; ++l) acc[q] += sum[q][l];
    }
  }
  HessianDerivs out;
  out.H << acc[0], acc[1], acc[2], acc[1], acc[3], acc[4], acc[2], acc[4], acc[5];
  out.K << acc[6], acc[7], acc[8];
  out.cost = acc[9];
  out.value_sum = acc[10];
  return out;
}

StepSolution solve_step(const Eigen::Matrix3d& H, const Eigen::Vector3d& K, double length_scale,
                        bool pseudo_inverse, double degeneracy_ratio, double noise_floor) {
  StepSolution sol;
  if (!H.allFinite() || !K.allFinite()) return sol;
  if (!pseudo_inverse) {
    Eigen::FullPivLU<Eigen::Matrix3d> lu(H);
    if (!lu.isInvertible()) return sol;
    sol.delta = lu.solve(K);
    sol.rank = 3;
    sol.solved = sol.delta.allFinite();
    if (!sol.solved) sol.delta.setZero();
    return sol;
  }
  // Normalise theta by the scan radius so eigenvalues of H compare like with like.
  const double r = std::max(length_scale, 1e-3);
  const Eigen::Vector3d d(1.0, 1.0, 1.0 / r);
  const Eigen::Matrix3d Hn = d.asDiagonal() * H * d.asDiagonal();
  const Eigen::Vector3d Kn = d.asDiagonal() * K;
  // Closed-form 3x3 eigenvalues first: a well-conditioned H (the common case) is solved by
  // Cholesky; only a degenerate one needs the eigenvectors.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(Hn, Eigen::EigenvaluesOnly);
  if (eig.info() != Eigen::Success || !eig.eigenvalues().allFinite()) return sol;
  Eigen::Vector3d lambda = eig.eigenvalues();  // ascending
  const double top = lambda(2);
  if (!(top > 0.0)) return sol;
  // Normalising scales entries of H by up to max(1, 1/r^2), and so its noise.
  const double floor_n = 3.0 * noise_floor * std::max(1.0, 1.0 / (r * r));
  const double keep = std::max(degeneracy_ratio * top, floor_n);
  if (lambda(0) > keep) {
    const Eigen::LLT<Eigen::Matrix3d> llt(Hn);
    if (llt.info() == Eigen::Success) {
      sol.delta = d.asDiagonal() * llt.solve(Kn);
      sol.rank = 3;
      sol.solved = sol.delta.allFinite();
      if (!sol.solved) sol.delta.setZero();
      return sol;
    }
  }
  eig.computeDirect(Hn);
  if (eig.info() != Eigen::Success || !eig.eigenvalues().allFinite()) return sol;
  lambda = eig.eigenvalues();
  Eigen::Vector3d step_n = Eigen::Vector3d::Zero();
  for (int q = 0; q < 3; ++q) {
    if (lambda(q) > keep) {
      const Eigen::Vector3d v = eig.eigenvectors().col(q);
      step_n += v * (v.dot(Kn) / lambda(q));
      ++sol.rank;
    }
  }
  sol.delta = d.asDiagonal() * step_n;
  sol.solved = sol.delta.allFinite();
  if (!sol.solved) sol.delta.setZero();
  return sol;
}

namespace {

// Length of a step: translation, or rotation times the scan radius, whichever is larger.
double step_length(const Eigen::Vector3d& delta, double scale) {
  return std::max(delta.head<2>().norm(), std::abs(delta(2)) * scale);
}

Pose2D stepped(const Pose2D& p, const Eigen::Vector3d& delta) {
  return {p.x + delta(0), p.y + delta(1), p.theta + delta(2)};
}

}  // namespace

RefinementResult GaussNewtonRefiner::refine(const GridLevel& level, const PointBuffer& points,
                                            const Pose2D& start, const RefinerConfig& cfg,
                                            double length_scale) const {
  FloatEngine engine(cfg.gradient);
  engine.set_scan(points);
  return refine(engine, level, start, cfg, length_scale);
}

RefinementResult GaussNewtonRefiner::refine(MatchingEngine& engine, const GridLevel& level,
                                            const Pose2D& start, const RefinerConfig& cfg,
                                            double length_scale, const PosePrior* prior) const {
  engine.set_map(level);
  RefinementResult res;
  res.pose = start;
  const float target = cfg.pooled_residual_to_map_peak && level.factor() > 1 ? level.peak() : 1.0f;
  // The map's H, K and cost, with the prior's terms added: what the steps minimise.
  auto with_prior = [prior](HessianDerivs hd, const Pose2D& pose) {
    if (!prior) return hd;
    const Eigen::Vector3d w(prior->translation_weight, prior->translation_weight,
                            prior->rotation_weight);
    const Eigen::Vector3d d(pose.x - prior->pose.x, pose.y - prior->pose.y,
                            normalize_angle(pose.theta - prior->pose.theta));
    hd.H += w.asDiagonal();
    hd.K -= w.cwiseProduct(d);
    hd.cost += d.dot(w.cwiseProduct(d));
    return hd;
  };
  res.at_pose = engine.hessian_derivs(res.pose, target);
  HessianDerivs current = with_prior(res.at_pose, res.pose);
  res.evaluations = 1;
  const double tol = cfg.convergence_cell_fraction * level.cell_size();
  const double max_step = cfg.max_step_cells > 0.0 ? cfg.max_step_cells * level.cell_size()
                                                   : std::numeric_limits<double>::infinity();
  const double scale = std::max(length_scale, 1e-3);
  // Trust radius of the step control: a rejected step shrinks it, an accepted clipped one doubles
  // it. Needed because the bilinear map peaks in a kink below 1 at a wall: Gauss-Newton
  // extrapolates the residual to zero and overshoots the peak, then oscillates around it.
  double radius = max_step;
  for (int it = 0; it < cfg.max_iterations; ++it) {
    StepSolution sol = solve_step(current.H, current.K, scale, cfg.pseudo_inverse,
                                  cfg.degeneracy_ratio, current.h_noise);
    if (!sol.solved) break;  // singular or zero H: nothing observed to step in
    Eigen::Vector3d delta = sol.delta;
    double len = step_length(delta, scale);
    if (!cfg.step_control) {
      // Algorithm 2 as written: take every step, whatever it does to the cost.
      if (len > max_step) delta *= max_step / len;
      const Pose2D next = stepped(res.pose, delta);
      if (!next.is_finite()) break;
      res.pose = next;
      res.at_pose = engine.hessian_derivs(res.pose, target);
      current = with_prior(res.at_pose, res.pose);
      ++res.evaluations;
      ++res.iterations;
      continue;
    }
    if (len < tol) {  // the step would not change the result
      res.converged = true;
      break;
    }
    const bool clipped = len > radius;
    if (clipped) {
      delta *= radius / len;
      len = radius;
    }
    const Pose2D trial = stepped(res.pose, delta);
    const HessianDerivs map_hd = engine.hessian_derivs(trial, target);
    const HessianDerivs hd = with_prior(map_hd, trial);
    ++res.evaluations;
    if (hd.cost < current.cost) {
      res.pose = trial;
      res.at_pose = map_hd;
      current = hd;
      ++res.iterations;
      if (clipped) radius = std::min(2.0 * radius, max_step);
    } else {
      // Shrink to the minimum of the parabola through the cost at 0 and 1 along the step with
      // the slope -2 K.delta at 0, kept within [0.1, 0.5] of the rejected step.
      const double slope = -2.0 * current.K.dot(delta);
      const double curv = hd.cost - current.cost - slope;
      double shrink = 0.5;
      if (slope < 0.0 && curv > 0.0) shrink = std::clamp(-slope / (2.0 * curv), 0.1, 0.5);
      radius = shrink * len;
      if (radius < tol) {  // no lower cost within tol: a minimum at this level's resolution
        res.converged = true;
        break;
      }
    }
  }
  res.pose.theta = normalize_angle(res.pose.theta);
  return res;
}

}  // namespace nlocsm
