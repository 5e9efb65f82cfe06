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
  /// The prediction as a prior of the full-resolution refinement, with the odometry's error:
  /// sigma = base + per-motion terms (times no_odometry_factor without odometry), weighed
  /// against the matcher's residuals (prior_residual_sigma, in probability: the larger, the
  /// stronger the prior). Where the scan constrains the pose it barely moves it; along a
  /// corridor that looks the same everywhere it keeps the pose moving with the odometry, where a
  /// match alone would stick to the last scan inserted. 0: no prior. At 0.2 (16 times the
  /// weight) it pulled intel's keyframes toward an odometry that turns wrong; with none, aces
  /// lost its corridors (README, the keyframe logs).
  double prior_residual_sigma = 0.05;
  /// A scan whose wall normals spread less than this (the smaller eigenvalue of their scatter
  /// over the larger: a corridor) constrains no position along the thin direction: there the
  /// match's position is the map's hit pattern, good to about unconstrained_match_sigma_m, and
  /// is weighed against the prediction's (its odometry sigma above), and the outcome is
  /// degenerate (scan_geometry.hpp). Only for a scan that moved less than the node thresholds
  /// since the previous one (the sensor's rate, where a match locks onto the hit pattern of the
  /// last nodes seen from nearby); a scan a node's distance on (keyframe logs) keeps its
  /// match. 0: never.
  double unconstrained_ratio = 0.05;
  double unconstrained_match_sigma_m = 0.05;
  double odometry_translation_sigma_m = 0.01;
  double odometry_translation_sigma_per_m = 0.05;
  double odometry_rotation_sigma_rad = 0.005;
  double odometry_rotation_sigma_per_rad = 0.05;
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

/// Which scans become nodes: every scan is matched and gets a pose, but at the sensor's rate only
/// a scan that moved, turned or aged past these since the last node is inserted into the submaps
/// and becomes a node of the pose graph (a motion filter, as Cartographer's). A robot that stands
/// still or crawls then adds nothing, so that the map's cost follows the area, not the time. On a
/// sparse stream (the shared keyframe logs: scans 0.5-1 m or 0.3-0.6 rad apart) every scan is a
/// node.
struct NodeConfig {
  double min_translation_m = 0.3;
  double min_rotation_rad = 0.2;
  /// A scan this long after the last node becomes one too (the map refreshed where the robot
  /// waits); 0: never by time alone.
  double max_interval_s = 60.0;
  /// When at least half of the last `sparse_window` scans each moved past the thresholds from the
  /// scan before it, the stream is sparse (a keyframe log, a fast robot at a slow rate) and every
  /// scan becomes a node: scans that far apart are not redundant, and one that happens to have
  /// barely moved still refreshes the map. 0: off; at most 32.
  int sparse_window = 8;
};

/// Submaps in the manner of Cartographer: a new one every `nodes_per_submap` nodes; each takes
/// 2 x nodes_per_submap nodes, and scans are matched against the older of the two active
/// submaps, which then holds nodes_per_submap to 2 x nodes_per_submap - 1 of them (fewer only
/// during the first nodes of the run).
struct SubmapConfig {
  int nodes_per_submap = 30;
};

/// Lifelong mapping: a finished submap whose area newer submaps cover is dropped with the nodes
/// that only it held (as Cartographer's overlapping-submaps trimmer), so that driving the same
/// loop a hundred times keeps the map, the graph and the searches the size of one or a few
/// passes. Coverage is counted on a coarse grid of the corrected frame: each cell keeps the
/// `fresh_submaps` newest submaps that observed it; a submap that is among them in fewer than
/// `min_fresh_cells` cells is trimmed.
struct TrimmingConfig {
  bool enabled = true;
  double cell_m = 1.0;
  int fresh_submaps = 12;
  int min_fresh_cells = 20;
  /// After every this many trims that dropped a submap, the worker hands the heap's free pages
  /// back to the system (glibc's malloc_trim; nothing with another C library). The grids that
  /// trimming frees are of changing sizes, and the allocator would otherwise keep their memory
  /// (on the long synthetic run: resident 94-110 MB instead of 115-192 MB, the worker's time the
  /// same; every trim: +8 %). 0: never.
  int release_memory_every = 8;
};

/// The back end's worker thread.
struct BackEndConfig {
  /// Nodes waiting for the worker at most. The front end never waits: when the queue is full, a
  /// scan that would become a node stays a tracked scan (inserted into the front end's submaps,
  /// not a graph node), and is counted, so that the final result no longer depends on the
  /// scans alone but on the worker's speed too.
  int queue_capacity = 4096;
};

/// The per-scan covariance that add_scan reports: sigma^2 H^-1 of the match (H of the matcher's
/// objective, in m and rad) plus a floor, in the map frame. Directions the scan does not observe
/// get unobserved_sigma_m / unobserved_sigma_rad.
struct CovarianceConfig {
  double sigma = 3.0;
  double min_translation_sigma_m = 0.01;
  double min_rotation_sigma_rad = 0.002;
  double unobserved_sigma_m = 10.0;
  double unobserved_sigma_rad = 3.0;
};

/// Loop closure: recent scans searched in finished submaps nearby with the exact
/// branch-and-bound search, each hit checked by Gauss-Newton.
struct LoopClosureConfig {
  bool enabled = true;
  /// Search every k-th node (nodes are 0.3-1 m apart: k = 2 links about every metre of a
  /// revisit).
  int node_stride = 2;
  /// A finished submap is searched when its centre, in the corrected frame, lies within this
  /// (plus the window) of the node, and its last node is at least min_node_separation nodes
  /// older (0: every finished submap, the recent ones too, which ties the trajectory densely).
  double max_distance_m = 12.0;
  int min_node_separation = 0;
  /// The window around the corrected pose: it must hold the drift since the last closure. It
  /// starts at these and grows with the front end's travel since the last accepted closure
  /// (drift_*_per_m per metre), up to the caps: a long loop's drift is found, not missed.
  double linear_window_m = 2.0;
  double angular_window_rad = 0.35;
  double drift_translation_per_m = 0.02;
  double drift_rotation_per_m = 0.002;
  double max_linear_window_m = 6.0;
  double max_angular_window_rad = 1.0;
  /// Within recent_closure_nodes nodes of an accepted closure the corrected pose is fresh: a
  /// smaller window then (4x to 10x fewer candidates; the search's cost follows).
  int recent_closure_nodes = 30;
  double recent_linear_window_m = 0.5;
  double recent_angular_window_rad = 0.15;
  double angular_step_rad = 0.0175;
  /// Points of the search (the refinement after it uses the matcher's, match.max_points).
  std::size_t max_points = 90;
  /// The search wants a pose whose mean searched cell (p^cell_exponent) reaches this; the
  /// branch and bound drops every block below it, so that a scan with no match is cheap.
  double min_search_score = 0.35;
  /// A closure is kept when the refined pose's mean cell probability reaches this ...
  double min_score = 0.50;
  /// ... the scan observes all three directions there, and Gauss-Newton moved the searched pose
  /// by at most this many cells (farther: the search's pose was not a basin of the map).
  double max_refinement_cells = 2.0;
  /// ... and it is the only place in the window that fits: no candidate farther than
  /// ambiguity_radius_m or ambiguity_angle_rad from it reaches max_ambiguity of its sum of
  /// cells (a second search, the first's neighbourhood left out). A corridor of identical doors
  /// fits a scan at several places, and consecutive scans agree on the wrong one as readily as
  /// on the right one; 1: no check.
  double max_ambiguity = 0.9;
  double ambiguity_radius_m = 0.5;
  double ambiguity_angle_rad = 0.1;
  /// ... and it and closures of nodes at most consistency_nodes before it into the same
  /// submap, consistent_closures in all, agree: their poses in the submap differ by the front
  /// end's motion between them within these tolerances. A repeated structure (the same door,
  /// the same room) can fool two scans alike, seldom three; the first closures of a loop cannot
  /// be checked against the graph, whose chain is still too loose to call them outliers.
  int consistent_closures = 3;
  int consistency_nodes = 20;
  double consistency_translation_m = 0.15;
  double consistency_rotation_rad = 0.05;
  /// ... and the farthest of the agreeing nodes lies at least this far from the new one (by the
  /// front end): a wrong match that shifts the submap does so alike for every node at one spot
  /// (a robot turning on the spot leaves a node every min_rotation_rad there), so agreeing there
  /// is no evidence.
  double consistency_min_spread_m = 0.3;
  /// The budget: a node searches at most this many finished submaps (those of earlier passes
  /// first, the nearest first), a node within recent_closure_nodes of an accepted closure (linked
  /// to the map already) at most max_submaps_per_linked_node, and a finished submap at most
  /// max_older_searches older nodes (the nearest first; max_older_searches_linked when its
  /// nodes were linked). Driving the same loop again and again then costs as much as the
  /// first passes. A linked node's searches are in the small window and cheap, and each closure
  /// keeps the next nodes linked: a smaller budget for them (4 was tried) closes fewer loops
  /// and leaves more nodes to the wide, costly searches; by default the two are equal.
  int max_submaps_per_node = 12;
  int max_submaps_per_linked_node = 12;
  int max_older_searches = 400;
  int max_older_searches_linked = 120;
};

/// The pose graph: scan poses and submap origins, edges from the front end (consecutive scans,
/// each scan in its submaps) and from loop closure, optimised with Ceres.
struct PoseGraphConfig {
  /// Optimise every this many nodes (on the worker, after the searches before it) and at the end.
  /// These periodic optimisations free only the nodes of the last local_window_nodes and the
  /// submaps they are in, the rest held; a loop's first closures, a strain on the edges that
  /// tie the freed part to the held one (whitened squared error above global_strain), and the
  /// final optimisation free every node.
  int optimize_every_nodes = 30;
  int local_window_nodes = 400;
  double global_strain = 16.0;
  /// Standard deviations of the front end's relative pose of consecutive nodes.
  double front_end_translation_sigma_m = 0.05;
  /// A hop shorter than nodes.min_translation_m gets the translation sigma in proportion, down
  /// to this: the nodes of a turn on the spot are held together as the front end measured them.
  double front_end_min_translation_sigma_m = 0.01;
  double front_end_rotation_sigma_rad = 0.01;
  /// ... and of a node in each submap it went into. Looser: a submap spans 2 x nodes_per_submap
  /// nodes of travel and the front end's drift within it is real; these edges only tie the
  /// submap's frame to its scans as a whole, so that a loop closure bends the trajectory rather
  /// than moving rigid submaps.
  double submap_translation_sigma_m = 1.0;
  double submap_rotation_sigma_rad = 0.1;
  /// A loop closure's covariance is sigma^2 H^-1 (H of its match), floored at these standard
  /// deviations so that a nearly perfect fit does not become an absolute.
  double loop_closure_sigma = 2.0;
  double loop_closure_min_translation_sigma_m = 0.02;
  double loop_closure_min_rotation_sigma_rad = 0.005;
  /// The Cauchy loss's scale on loop closures, in squared sigmas (chi^2 of 3 dof).
  double robust_loss_scale = 7.815;
  int max_iterations = 30;
};

struct SlamConfig {
  RangeConfig range;
  WindowConfig window;
  GridConfig grid;
  NodeConfig nodes;
  SubmapConfig submaps;
  TrimmingConfig trimming;
  LoopClosureConfig loop_closure;
  PoseGraphConfig pose_graph;
  BackEndConfig back_end;
  CovarianceConfig covariance;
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
/// `config` itself; throws std::invalid_argument ("slam config: ...") when validate() refuses it.
const SlamConfig& validated(const SlamConfig& config);

}  // namespace nlocsm::slam
