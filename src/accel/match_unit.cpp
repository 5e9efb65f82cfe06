#include "nlocsm/accel/match_unit.hpp"

#include <algorithm>
#include <bit>
#include <limits>
#include <stdexcept>

#include "nlocsm/accel/pipeline_timing.hpp"
#include "nlocsm/correlative_search.hpp"

namespace nlocsm::accel {
namespace {

std::int64_t ceil_div(std::int64_t a, std::int64_t b) {
  return (a + b - 1) / b;
}

// A halving of a clipped step: magnitudes shifted, so that the step reaches zero.
std::int64_t halve(std::int64_t v, int k) {
  return v < 0 ? -((-v) >> k) : v >> k;
}

void join(Accumulators& into, const Accumulators& other, const FixedFormat& acc) {
  auto add = [&acc](std::int64_t& a, std::int64_t b) { a = saturate(a + b, acc); };
  for (int q = 0; q < 3; ++q) {
    add(into.h_diag[q], other.h_diag[q]);
    add(into.h_off[q], other.h_off[q]);
    add(into.k[q], other.k[q]);
  }
  add(into.e, other.e);
}

}  // namespace

void validate(const MatchUnitConfig& m, const AcceleratorConfig& config) {
  if (!m.enabled) return;
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("match unit: " + what);
  };
  if (m.search_lanes < 1 || m.search_lanes > 64) fail("search_lanes must be in [1, 64]");
  if (m.search_banks < 1 || m.search_banks > 64 || !std::has_single_bit(unsigned(m.search_banks))) {
    fail("search_banks must be a power of two in [1, 64]");
  }
  if (m.fine_lanes < 1 || m.fine_lanes > 16) fail("fine_lanes must be in [1, 16]");
  if (m.pooled_bytes < 16 || m.pooled_bytes > (1u << 24)) {
    fail("pooled_bytes must be in [16, 2^24]");
  }
  // The determinant (3 entry bits) and the numerators (2 entry + rhs bits) within 63 bits.
  if (m.solve_entry_bits < 4 || 3 * m.solve_entry_bits > 63) {
    fail("solve_entry_bits must be in [4, 21]");
  }
  if (m.solve_rhs_bits < 4 || 2 * m.solve_entry_bits + m.solve_rhs_bits > 63) {
    fail("solve_rhs_bits must be at least 4 and 2 solve_entry_bits + solve_rhs_bits at most 63");
  }
  // The lanes are the pipelined datapath's, one point per clock each.
  if (effective_interval(config.timing) != 1) {
    fail("the lanes are pipelined: initiation_interval must be 1");
  }
}

MatchUnitTiming match_unit_timing(const AcceleratorConfig& config) {
  MatchUnitTiming t;
  const DatapathConfig& d = config.datapath;
  t.cordic = d.cordic_iterations + 2;
  // The coordinate unit, the registered bank address and read, the row's alignment, the lanes'
  // sum and the candidates' accumulators.
  t.search_lane_latency = stage_clocks(config.timing)[0] + 5;
  t.fine_latency = static_cast<int>(pipeline_cycles(config.timing, EngineMode::kHessian, 1));
  t.lane_tree = std::bit_width(static_cast<unsigned>(config.match_unit.fine_lanes - 1));
  // Two quotient bits per clock (radix 4) of the format's magnitude, its saturation bit and its
  // rounding bit.
  t.divide = (std::max(d.coordinate().bits, d.angle().bits) + 2) / 2;
  // Exponents and shifts 2, cofactors 2, determinant and numerators 2, the division, the step's
  // sign and saturation 1.
  t.solve = 6 + t.divide + 1;
  return t;
}

std::uint64_t search_phase_cycles(const AcceleratorConfig& config, std::int64_t points,
                                  int search_steps, int angle_steps) {
  const MatchUnitTiming t = match_unit_timing(config);
  const std::int64_t w = 2 * search_steps + 1;
  const std::int64_t slots = ceil_div(points, config.match_unit.search_lanes) * w;
  // The next angle's CORDIC runs while the lanes score this one; the candidates of an angle
  // are compared one per clock while the next angle accumulates in the other set.
  const std::int64_t period = std::max({slots, std::int64_t{t.cordic}, w * w});
  const std::int64_t angles = 2 * std::int64_t{angle_steps} + 1;
  return static_cast<std::uint64_t>(t.cordic + (angles - 1) * period + slots +
                                    t.search_lane_latency + w * w + 1);
}

std::uint64_t evaluation_cycles(const AcceleratorConfig& config, std::int64_t points) {
  const MatchUnitTiming t = match_unit_timing(config);
  const std::int64_t per_lane = ceil_div(points, config.match_unit.fine_lanes);
  return static_cast<std::uint64_t>(
      t.cordic + pipeline_cycles(config.timing, EngineMode::kHessian, per_lane) + t.lane_tree);
}

MatchUnit::MatchUnit(const AcceleratorConfig& config)
    : config_(config), datapath_(config.datapath), timing_(match_unit_timing(config)) {
  validate(config.match_unit, config);
}

Accumulators MatchUnit::evaluate(const std::vector<PointRegister>& points,
                                 const PoseRegisters& pose, const MapMemory& fine,
                                 std::int64_t target) {
  const std::size_t lanes = static_cast<std::size_t>(config_.match_unit.fine_lanes);
  lanes_.assign(lanes, Accumulators{});
  for (std::size_t i = 0; i < points.size(); ++i) {
    const CoordinateOutput c = datapath_.coordinate_unit(points[i], pose);
    const MapReadOutput m = datapath_.map_read_controller(c, fine);
    const GradientOutput g = datapath_.gradient_unit(c, m, target);
    datapath_.matrix_mac(datapath_.matrix_multiplier(g, c), g.f, lanes_[i % lanes]);
  }
  // The tree: at each level lane i takes lane i + stride.
  const FixedFormat acc = config_.datapath.accumulator();
  for (std::size_t stride = 1; stride < lanes; stride *= 2) {
    for (std::size_t i = 0; i + stride < lanes; i += 2 * stride) join(lanes_[i], lanes_[i + stride], acc);
  }
  return lanes_[0];
}

std::int64_t MatchUnit::step_length2(const FixedStep& s, std::int64_t length_scale) const {
  const DatapathConfig& d = config_.datapath;
  const std::int64_t turn = rescale(s.dtheta * length_scale, d.angle_bits(), 0);
  return std::max(s.dx * s.dx + s.dy * s.dy, turn * turn);
}

MatchOutcome MatchUnit::run(const MapMemory& fine, const MapMemory& pooled,
                            const std::vector<PointRegister>& points, const MatchRequest& rq) {
  const DatapathConfig& d = config_.datapath;
  const FixedFormat cf = d.coordinate();
  const FixedFormat af = d.angle();
  const std::int64_t half = std::int64_t{1} << (cf.frac - 1);
  MatchOutcome out;

  // The search: every angle, every point, every row of candidates; the best by the host's rule
  // (BestCandidate: score, then q^2 + r^2 + a^2, then the first in a, r, q order).
  const int n = rq.search_steps;
  const std::size_t side = static_cast<std::size_t>(2 * n + 1);
  const PoseRegisters centre{saturate(rq.x + half, cf), saturate(rq.y + half, cf), {}};
  BestCandidate best;
  for (int a = -rq.angle_steps; a <= rq.angle_steps; ++a) {
    const std::int64_t theta = saturate(rq.theta + a * rq.angle_step, af);
    PoseRegisters pose = centre;
    pose.trig = datapath_.cordic().compute(theta);
    scores_.assign(side * side, 0);
    for (const PointRegister& p : points) {
      const CoordinateOutput c = datapath_.coordinate_unit(p, pose);
      const std::int64_t x0 = ((c.sx >> cf.frac) >> rq.pool_shift) + rq.pool_x;
      const std::int64_t y0 = ((c.sy >> cf.frac) >> rq.pool_shift) + rq.pool_y;
      for (int r = -n; r <= n; ++r) {
        for (int q = -n; q <= n; ++q) {
          scores_[static_cast<std::size_t>(r + n) * side + static_cast<std::size_t>(q + n)] +=
              pooled.read(x0 + q, y0 + r);
        }
      }
    }
    for (int r = -n; r <= n; ++r) {
      for (int q = -n; q <= n; ++q) {
        const std::uint64_t s =
            scores_[static_cast<std::size_t>(r + n) * side + static_cast<std::size_t>(q + n)];
        if (best.offer(s, static_cast<long>(q * q + r * r + a * a))) {
          out.best_a = a, out.best_q = q, out.best_r = r;
          out.coarse_theta = theta;
        }
      }
    }
  }
  out.raw_score = best.raw;
  out.search_cycles = search_phase_cycles(config_, static_cast<std::int64_t>(points.size()), n,
                                          rq.angle_steps);
  out.cycles = out.search_cycles;
  const std::int64_t pooled_cell = std::int64_t{1} << (cf.frac + rq.pool_shift);
  out.coarse_x = saturate(rq.x + out.best_q * pooled_cell, cf);
  out.coarse_y = saturate(rq.y + out.best_r * pooled_cell, cf);
  out.x = out.coarse_x, out.y = out.coarse_y, out.theta = out.coarse_theta;
  if (rq.search_only) {
    out.x = out.coarse_x, out.y = out.coarse_y, out.theta = out.coarse_theta;
    out.out_of_map = out.raw_score == 0;
    out.cycles += MatchUnitTiming::kFinish;
    return out;
  }
  if (out.raw_score == 0) {
    out.out_of_map = true;
    out.x = rq.x, out.y = rq.y, out.theta = rq.theta;
    out.coarse_x = rq.x, out.coarse_y = rq.y, out.coarse_theta = rq.theta;
    out.cycles += MatchUnitTiming::kFinish;
    return out;
  }

  // Gauss-Newton on the full map.
  const std::uint64_t eval_clocks =
      evaluation_cycles(config_, static_cast<std::int64_t>(points.size()));
  auto evaluate_at = [&](std::int64_t x, std::int64_t y, std::int64_t theta) {
    out.evaluation_cycles += eval_clocks;
    out.cycles += eval_clocks;
    ++out.evaluations;
    return evaluate(points, {x, y, datapath_.cordic().compute(theta)}, fine, rq.target);
  };
  auto solve = [&](const Accumulators& acc) {
    out.solve_cycles += static_cast<std::uint64_t>(timing_.solve);
    out.cycles += static_cast<std::uint64_t>(timing_.solve);
    return solve_fixed_point(acc, d, config_.match_unit);
  };
  const std::int64_t tol2 = rq.tolerance * rq.tolerance;
  const bool capped = rq.max_step > 0;
  const std::int64_t max2 = rq.max_step * rq.max_step;
  std::int64_t radius2 = capped ? max2 : std::numeric_limits<std::int64_t>::max();
  Accumulators current = evaluate_at(out.x, out.y, out.theta);
  for (int it = 0; it < rq.max_iterations; ++it) {
    FixedStep step = solve(current);
    if (!step.solved) {
      out.singular = true;
      break;
    }
    if (step.dx == 0 && step.dy == 0 && step.dtheta == 0) {
      // Nothing would change: every later iteration would repeat this one.
      out.converged = true;
      break;
    }
    std::int64_t len2 = 0;
    if (rq.step_control || capped) {
      out.cycles += MatchUnitTiming::kLength;
      len2 = step_length2(step, rq.length_scale);
    }
    if (rq.step_control && len2 < tol2) {
      out.converged = true;
      break;
    }
    bool clipped = false;
    if (len2 > radius2) {
      clipped = true;
      const FixedStep full = step;
      for (int k = 1; k < 63 && len2 > radius2; ++k) {
        out.cycles += MatchUnitTiming::kHalving;
        step.dx = halve(full.dx, k);
        step.dy = halve(full.dy, k);
        step.dtheta = halve(full.dtheta, k);
        len2 = step_length2(step, rq.length_scale);
      }
      if (step.dx == 0 && step.dy == 0 && step.dtheta == 0) {
        out.converged = true;
        break;
      }
    }
    const std::int64_t tx = saturate(out.x + step.dx, cf);
    const std::int64_t ty = saturate(out.y + step.dy, cf);
    const std::int64_t tt = saturate(out.theta + step.dtheta, af);
    out.cycles += MatchUnitTiming::kUpdate;
    const Accumulators trial = evaluate_at(tx, ty, tt);
    if (!rq.step_control) {
      out.x = tx, out.y = ty, out.theta = tt;
      current = trial;
      ++out.iterations;
      continue;
    }
    out.cycles += MatchUnitTiming::kDecision;
    if (trial.e < current.e) {
      out.x = tx, out.y = ty, out.theta = tt;
      current = trial;
      ++out.iterations;
      if (clipped) {
        // Doubled (squared: times 4), up to the cap.
        const std::int64_t top = capped ? max2 : std::numeric_limits<std::int64_t>::max();
        radius2 = radius2 > top / 4 ? top : 4 * radius2;
      }
    } else {
      radius2 = len2 >> 2;
      if (radius2 < tol2) {
        out.converged = true;
        break;
      }
    }
  }
  out.at_pose = current;
  out.cycles += MatchUnitTiming::kFinish;
  return out;
}

}  // namespace nlocsm::accel
