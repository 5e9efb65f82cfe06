#include "nlocsm/match_config.hpp"

#include <cmath>

namespace nlocsm {

MatchConfig default_profile() {
  return MatchConfig{};
}

MatchConfig paper_profile() {
  MatchConfig c;
  c.pool_factor = 4;
  c.max_points = 90;
  c.cell_exponent = 1.0;
  c.refiner.coarse_to_fine = false;
  c.refiner.step_control = false;
  c.refiner.max_iterations = 50;
  c.refiner.max_step_cells = 0.0;
  c.refiner.pseudo_inverse = false;
  c.refiner.pooled_residual_to_map_peak = false;
  return c;
}

MatchConfig full_grid_profile() {
  MatchConfig c;
  c.refiner.coarse_to_fine = false;
  c.refiner.pseudo_inverse = false;
  return c;
}

std::optional<MatchConfig> profile_by_name(std::string_view name) {
  if (name == "default") return default_profile();
  if (name == "full-grid") return full_grid_profile();
  if (name == "paper") return paper_profile();
  return std::nullopt;
}

std::optional<std::string> validate(const MatchConfig& c) {
  // Enums can hold any value of their type (a cast, a binding): name the ones that exist.
  if (c.algorithm != Algorithm::kNloCsm && c.algorithm != Algorithm::kCsm) {
    return "unknown algorithm " + std::to_string(static_cast<int>(c.algorithm));
  }
  if (c.search != SearchMethod::kBruteForce && c.search != SearchMethod::kBranchAndBound &&
      c.search != SearchMethod::kBranchAndBoundOnSearchLevel) {
    return "unknown search method " + std::to_string(static_cast<int>(c.search));
  }
  if (c.refiner.gradient != GradientFormula::kCorrected &&
      c.refiner.gradient != GradientFormula::kPaperLiteral) {
    return "unknown gradient formula " + std::to_string(static_cast<int>(c.refiner.gradient));
  }
  const SearchWindow& w = c.window;
  if (!std::isfinite(w.linear_window_m) || w.linear_window_m < 0.0 || w.linear_window_m > 50.0) {
    return "linear window must be in [0, 50] m, got " + std::to_string(w.linear_window_m);
  }
  if (!std::isfinite(w.angular_window_rad) || w.angular_window_rad < 0.0 ||
      w.angular_window_rad > 3.2) {
    return "angular window must be in [0, 3.2] rad, got " + std::to_string(w.angular_window_rad);
  }
  if (!std::isfinite(w.angular_step_rad) || w.angular_step_rad < 1e-5 || w.angular_step_rad > 3.2) {
    return "angular step must be in [1e-5, 3.2] rad, got " + std::to_string(w.angular_step_rad);
  }
  for (const double p : {w.translation_penalty, w.rotation_penalty}) {
    if (!std::isfinite(p) || p < 0.0 || p > 1e6) {
      return "search penalties must be in [0, 1e6], got " + std::to_string(p);
    }
  }
  if (c.search != SearchMethod::kBruteForce &&
      (w.translation_penalty > 0.0 || w.rotation_penalty > 0.0)) {
    return "the branch-and-bound search does not take a search penalty";
  }
  if (w.angular_window_rad / w.angular_step_rad > 10000.0) {
    return "angular window / step gives more than 20001 angles";
  }
  if (c.pool_factor < 1 || c.pool_factor > 64) {
    return "pool factor must be in [1, 64], got " + std::to_string(c.pool_factor);
  }
  if (!std::isfinite(c.cell_exponent) || c.cell_exponent < 0.1 || c.cell_exponent > 16.0) {
    return "cell exponent must be in [0.1, 16], got " + std::to_string(c.cell_exponent);
  }
  if (c.max_points > 1000000) return "max points must be at most 1000000 (0 keeps all)";
  if (!std::isfinite(c.max_point_range_m) || c.max_point_range_m <= 0.0) {
    return "max point range must be positive";
  }
  // Points go to float for the kernels: beyond this, rotated points and their Jacobians
  // (gradient x distance) can overflow float and the Hessian.
  if (c.max_point_range_m > 1e6) return "max point range must be at most 1e6 m";
  const RefinerConfig& r = c.refiner;
  if (r.max_iterations < 0 || r.max_iterations > 10000) {
    return "iterations must be in [0, 10000], got " + std::to_string(r.max_iterations);
  }
  if (!std::isfinite(r.convergence_cell_fraction) || r.convergence_cell_fraction < 0.0 ||
      !std::isfinite(r.pooled_convergence_cell_fraction) ||
      r.pooled_convergence_cell_fraction < 0.0) {
    return "convergence fraction must be >= 0";
  }
  if (!std::isfinite(r.max_step_cells) || r.max_step_cells < 0.0) {
    return "max step must be >= 0 cells";
  }
  if (!std::isfinite(r.degeneracy_ratio) || r.degeneracy_ratio < 0.0 || r.degeneracy_ratio >= 1.0) {
    return "degeneracy ratio must be in [0, 1)";
  }
  for (double weight : {r.coarse_prior_translation_weight, r.coarse_prior_rotation_weight}) {
    if (!std::isfinite(weight) || weight < 0.0 || weight > 1e6)
      return "prior weights must be in [0, 1e6]";
  }
  return std::nullopt;
}

}  // namespace nlocsm
