#pragma once
// Every parameter of a match, with the default profile's values, and the paper's profile.

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "nlocsm/bilinear_interpolator.hpp"

namespace nlocsm {

enum class Algorithm {
  kNloCsm,  ///< coarse correlative search on the pooled grid, then Gauss-Newton (Algorithm 2)
  kCsm,     ///< conventional brute-force correlative search at full resolution (Algorithm 1)
};

/// How the correlative step searches its window.
enum class SearchMethod {
  /// Every candidate of the window on the searched level (the pooled grid for NLO-CSM, the full
  /// grid for CSM), vectorised: the fastest for the small windows of tracking.
  kBruteForce,
  /// Branch and bound over max-pooled levels at full resolution: exactly the full-resolution
  /// brute force's pose, in a fraction of its work for wide windows (global localisation, loop
  /// closure). No search penalty.
  kBranchAndBound,
  /// The same branch and bound on the level the brute force searches (the pooled grid for
  /// NLO-CSM): exactly kBruteForce's pose, faster than it on wide windows.
  kBranchAndBoundOnSearchLevel,
};

/// The correlative search covers initial +- linear_window_m in x and y (in steps of the searched
/// level's cell size) and initial +- angular_window_rad in theta (in angular_step_rad steps).
struct SearchWindow {
  double linear_window_m = 0.25;
  double angular_window_rad = 0.12;
  double angular_step_rad = 0.0175;
  /// Candidates far from the initial pose lose score: points x 255 x (translation_penalty
  /// |dt|^2 [/m^2] + rotation_penalty dtheta^2 [/rad^2]) is taken off their sum of cells (as
  /// Cartographer's real-time matcher weighs its candidates). A SLAM front end uses it, since
  /// a map that only covers where the robot has been pulls scans back; 0: no penalty.
  double translation_penalty = 0.0;
  double rotation_penalty = 0.0;
};

struct RefinerConfig {
  /// Run Gauss-Newton on the pooled levels SR, SR/2, ..., 1 in turn (coarse to fine); false runs it
  /// on the full-resolution grid only, as Algorithm 2 does.
  bool coarse_to_fine = true;
  /// Accept only steps that lower the cost, within a trust radius that a rejected step halves,
  /// and stop on convergence; false takes every step for exactly max_iterations (Algorithm 2's
  /// lambda).
  bool step_control = true;
  /// H/K evaluations per level, rejected trial steps included (the paper's lambda = 50 with
  /// step_control off).
  int max_iterations = 30;
  /// Converged when a step moves less than this fraction of the level's cell size: on the full
  /// grid, and on the pooled levels before it (whose result the next level refines anyway).
  double convergence_cell_fraction = 5e-3;
  double pooled_convergence_cell_fraction = 0.05;
  /// Largest translation per step in cells (rotation scaled by the scan radius), the initial
  /// trust radius; 0: no limit.
  double max_step_cells = 1.0;
  /// Step only in the directions H observes: eigenvalues of the scale-normalised H below
  /// degeneracy_ratio * largest are dropped (pseudo-inverse). False: plain inverse, a singular H
  /// stops the refinement.
  bool pseudo_inverse = true;
  double degeneracy_ratio = 1e-3;
  GradientFormula gradient = GradientFormula::kCorrected;
  /// On the pooled levels, residual f = peak - M with the level's largest cell as peak instead
  /// of the paper's 1 - M: a point on the strongest walls then has zero residual at the wall and
  /// Gauss-Newton does not overshoot it (fewer H/K evaluations). The full grid keeps 1 - M, which
  /// measured more precise there (README).
  bool pooled_residual_to_map_peak = true;
  /// A prior that keeps Gauss-Newton on the pooled levels near the correlative search's pose:
  /// cost += n (w_t |t - t_c|^2 + w_r (theta - theta_c)^2) over n points (per m^2 and per rad^2).
  /// A direction the map observes only weakly (a long corridor) then cannot drift far; the full
  /// grid's iterations, which start close, run without it. 0 (the profiles): no prior.
  double coarse_prior_translation_weight = 0.0;
  double coarse_prior_rotation_weight = 0.0;
};

struct MatchConfig {
  Algorithm algorithm = Algorithm::kNloCsm;
  SearchMethod search = SearchMethod::kBruteForce;
  SearchWindow window;
  int pool_factor = 4;  ///< SR: max-pooling factor of the coarse grid
  /// Search and Gauss-Newton run on p^cell_exponent instead of p: it weights confident walls over
  /// half-known cells of real maps (measured: 4 beats 1 on the intel and aces cases, see README).
  double cell_exponent = 4.0;
  std::size_t max_points = 90;       ///< decimate to at most this many points (0: keep all)
  double max_point_range_m = 100.0;  ///< points farther from the sensor are dropped (<= 1e6)
  RefinerConfig refiner;
};

/// The project's best settings (the values above).
MatchConfig default_profile();
/// Algorithm 2 as the paper writes it: SR = 4, n = 90, lambda = 50 fixed undamped iterations on the
/// full grid with a plain 3x3 inverse. The gradient keeps the corrected sign and units (the
/// literal eq. 4 cannot converge; see GradientFormula::kPaperLiteral).
MatchConfig paper_profile();
/// The default profile with Gauss-Newton on the full grid only and a plain 3x3 inverse: what the
/// accelerator's match unit runs in one call (step control and the trust radius kept).
MatchConfig full_grid_profile();
/// "paper", "default" or "full-grid"; nullopt otherwise.
std::optional<MatchConfig> profile_by_name(std::string_view name);

/// Empty when usable, else a message naming the bad parameter.
std::optional<std::string> validate(const MatchConfig& config);

}  // namespace nlocsm
