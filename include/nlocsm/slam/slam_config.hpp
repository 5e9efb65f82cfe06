#pragma once
// Every parameter of nlocsm slam in one plain struct, with the defaults used on the shared logs.
// io::read_slam_config reads the same names from YAML.

#include <optional>
#include <string>

#include "nlocsm/match_config.hpp"

namespace nlocsm::slam {

/// Readings and points.
struct RangeConfig {
  double min_range_m = 0.1;   ///< shorter readings are invalid (SICK near-field)
  double max_range_m = 30.0;  ///< longer ones are neither matched nor inserted
};

/// How far the correlative search looks around the predicted pose: a base plus terms that grow
/// with the predicted motion, since odometry errs more over longer and more turning increments;
/// capped.
struct WindowConfig {
  double linear_base_m = 0.10;
  double linear_per_m = 0.20;    ///< per metre of predicted translation
  double linear_per_rad = 0.10;  ///< per radian of predicted rotation
  double linear_max_m = 0.60;
  double angular_base_rad = 0.05;
  double angular_per_rad = 0.30;  ///< per radian of predicted rotation
  double angular_per_m = 0.05;    ///< per metre of predicted translation
  double angular_max_rad = 0.50;
  double angular_step_rad = 0.0175;
  /// Without odometry the prediction (the previous motion) is poorer: both windows grow by this.
  double no_odometry_factor = 2.0;
  /// Penalties on candidates far from the prediction (SearchWindow): without them a scan in a
  /// corridor slides back to where the map already is.
  double translation_penalty = 1.0;
  double rotation_penalty = 1.0;
  /// Also run Gauss-Newton from the prediction itself (no search) and keep the result that fits
  /// the map better (mean cell probability): the pooled search picks a translation only to its
  /// coarse cells (4 x 5 cm), and a pose one coarse cell off is often where Gauss-Newton, held by
  /// its prior, stays; with good odometry the prediction is the nearer start.
  bool refine_prediction = true;
  /// An odometry increment longer than this (or not finite) is a glitch of the log; the scan
  /// is predicted from the previous motion instead, and counted.
  double max_odometry_step_m = 10.0;
};

/// The occupancy grid: log-odds updates of hits and ray-cast misses, clamped (probabilities in
/// [0.001, 0.999]).
struct GridConfig {
  double resolution_m = 0.05;     ///< cell side
  double hit_probability = 0.7;   ///< the odds of a cell holding a return are multiplied by these
  double miss_probability = 0.4;  ///< and of a cell a beam crosses by these
  double min_probability = 0.1;   ///< clamp: free space can still become a wall in a few hits
  double max_probability = 0.97;  ///< clamp: a wall that moved clears in a few misses
};

/// Submaps in the manner of Cartographer: a new one every `scans_per_submap` scans; each takes
/// 2 x scans_per_submap scans, and scans are matched against the older of the two active
/// submaps, which then holds scans_per_submap to 2 x scans_per_submap - 1 of them (fewer only
/// during the first scans of the run).
struct SubmapConfig {
  int scans_per_submap = 30;
};

struct SlamConfig {
  RangeConfig range;
  WindowConfig window;
  GridConfig grid;
  SubmapConfig submaps;
  /// The scan matcher: NLO-CSM with the library's default profile, except: every reading of a
  /// scan (up to 180) rather than 90; cells squared rather than raised to the 4th (a submap's
  /// walls are young: a wall seen a few times must still count); a prior on the pooled levels
  /// (MatchConfig) against sliding along corridors. Its window is replaced per scan by the one
  /// above. Chosen on the shared logs (README, "SLAM").
  MatchConfig match = [] {
    MatchConfig m = default_profile();
    m.max_points = 180;
    m.cell_exponent = 2.0;
    m.refiner.coarse_prior_translation_weight = 5.0;
    m.refiner.coarse_prior_rotation_weight = 5.0;
    return m;
  }();
};

/// Empty when usable, else a message naming the bad parameter.
std::optional<std::string> validate(const SlamConfig& config);

}  // namespace nlocsm::slam
