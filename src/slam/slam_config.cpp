#include "nlocsm/slam/slam_config.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

#include "nlocsm/probability_grid.hpp"
#include "nlocsm/slam/occupancy_update_table.hpp"

namespace nlocsm::slam {
namespace {

bool positive(double v) {
  return std::isfinite(v) && v > 0.0;
}
bool non_negative(double v) {
  return std::isfinite(v) && v >= 0.0;
}

}  // namespace

std::optional<std::string> validate(const SlamConfig& c) {
  const RangeConfig& r = c.range;
  if (!non_negative(r.min_range_m) || !positive(r.max_range_m) || r.min_range_m >= r.max_range_m)
    return "range: need 0 <= min_range_m < max_range_m";
  // Bounds that keep a submap's grid to a size a computer holds (a reading of 1000 m at
  // 5 mm cells is already 400,000 cells a side).
  if (r.max_range_m > 1000.0) return "range: max_range_m must be <= 1000";
  const WindowConfig& w = c.window;
  for (double v : {w.linear_base_m, w.linear_per_m, w.linear_per_rad, w.angular_base_rad,
                   w.angular_per_rad, w.angular_per_m}) {
    if (!non_negative(v)) return "window: the base and per-motion terms must be >= 0";
  }
  if (!positive(w.linear_max_m) || !positive(w.angular_max_rad) || !positive(w.angular_step_rad))
    return "window: linear_max_m, angular_max_rad and angular_step_rad must be > 0";
  // The per-scan window never exceeds the caps: checking them here keeps a run from failing
  // thousands of scans in, when a turn first widens the window to them (MatchConfig's limits).
  if (w.linear_max_m > 10.0) return "window: linear_max_m must be <= 10";
  if (w.angular_max_rad > 3.2) return "window: angular_max_rad must be <= 3.2";
  if (w.angular_step_rad < 1e-5 || w.angular_step_rad > 3.2)
    return "window: angular_step_rad must be in [1e-5, 3.2]";
  if (w.angular_max_rad / w.angular_step_rad > 10000.0)
    return "window: angular_max_rad / angular_step_rad must be <= 10000";
  if (!positive(w.max_odometry_step_m) || w.max_odometry_step_m > 100.0)
    return "window: max_odometry_step_m must be in (0, 100]";
  for (double v : {w.prior_residual_sigma, w.odometry_translation_sigma_per_m,
                   w.odometry_rotation_sigma_per_rad}) {
    if (!non_negative(v) || v > 1e6) return "window: the prior's sigmas must be in [0, 1e6]";
  }
  if (!positive(w.odometry_translation_sigma_m) || !positive(w.odometry_rotation_sigma_rad) ||
      w.odometry_translation_sigma_m > 1e6 || w.odometry_rotation_sigma_rad > 1e6)
    return "window: odometry_translation_sigma_m and odometry_rotation_sigma_rad must be in (0, "
           "1e6]";
  if (!(w.unconstrained_ratio >= 0.0 && w.unconstrained_ratio <= 1.0))
    return "window: unconstrained_ratio must be in [0, 1]";
  if (!positive(w.unconstrained_match_sigma_m) || w.unconstrained_match_sigma_m > 1e6)
    return "window: unconstrained_match_sigma_m must be in (0, 1e6]";
  if (!(w.no_odometry_factor >= 1.0) || !std::isfinite(w.no_odometry_factor))
    return "window: no_odometry_factor must be >= 1";
  if (!(w.translation_penalty >= 0.0 && w.translation_penalty <= 1e6) ||
      !(w.rotation_penalty >= 0.0 && w.rotation_penalty <= 1e6))
    return "window: translation_penalty and rotation_penalty must be in [0, 1e6]";
  const GridConfig& g = c.grid;
  if (!(g.resolution_m >= 0.005 && g.resolution_m <= 10.0))
    return "grid: resolution_m must be in [0.005, 10]";
  auto prob = [](double p) { return std::isfinite(p) && p >= 0.001 && p <= 0.999; };
  for (const auto& [name, p] : {std::pair{"hit_probability", g.hit_probability},
                                {"miss_probability", g.miss_probability},
                                {"min_probability", g.min_probability},
                                {"max_probability", g.max_probability}}) {
    if (!prob(p)) return std::string("grid: ") + name + " must be in [0.001, 0.999]";
  }
  if (!(g.hit_probability > 0.5 && g.miss_probability < 0.5))
    return "grid: need hit_probability > 0.5 > miss_probability";
  if (!(g.min_probability < 0.5 && g.max_probability > 0.5))
    return "grid: need min_probability < 0.5 < max_probability";
  {
    // On 8-bit cells an update too close to 0.5 rounds to nothing at the clamps: walls that
    // never clear, free space that never fills.
    const OccupancyUpdateTable t(g);
    const auto top = probability_to_cell(g.max_probability);
    const auto bottom = probability_to_cell(g.min_probability);
    if (t.miss(top) >= top || t.hit(bottom) <= bottom)
      return "grid: hit_probability / miss_probability too close to 0.5: one update does not "
             "change an 8-bit cell at the clamps";
  }
  const NodeConfig& n = c.nodes;
  if (!non_negative(n.min_translation_m) || !non_negative(n.min_rotation_rad) ||
      !non_negative(n.max_interval_s))
    return "nodes: min_translation_m, min_rotation_rad and max_interval_s must be >= 0";
  if (n.sparse_window < 0 || n.sparse_window > 32) return "nodes: sparse_window must be in [0, 32]";
  if (c.submaps.nodes_per_submap < 1 || c.submaps.nodes_per_submap > 100000)
    return "submaps: nodes_per_submap must be in [1, 100000]";
  const TrimmingConfig& tr = c.trimming;
  if (!(tr.cell_m >= 0.05 && tr.cell_m <= 100.0)) return "trimming: cell_m must be in [0.05, 100]";
  if (tr.fresh_submaps < 1) return "trimming: fresh_submaps must be >= 1";
  if (tr.min_fresh_cells < 0) return "trimming: min_fresh_cells must be >= 0";
  if (tr.release_memory_every < 0) return "trimming: release_memory_every must be >= 0";
  if (c.back_end.queue_capacity < 1) return "back_end: queue_capacity must be >= 1";
  const CovarianceConfig& cv = c.covariance;
  for (double v : {cv.sigma, cv.min_translation_sigma_m, cv.min_rotation_sigma_rad,
                   cv.unobserved_sigma_m, cv.unobserved_sigma_rad}) {
    if (!positive(v) || v > 1e6) return "covariance: sigmas must be in (0, 1e6]";
  }
  const LoopClosureConfig& l = c.loop_closure;
  if (l.node_stride < 1) return "loop_closure: node_stride must be >= 1";
  if (l.min_node_separation < 0) return "loop_closure: min_node_separation must be >= 0";
  if (!non_negative(l.max_distance_m)) return "loop_closure: max_distance_m must be >= 0";
  if (!non_negative(l.linear_window_m) || l.linear_window_m > 50.0)
    return "loop_closure: linear_window_m must be in [0, 50]";
  if (!non_negative(l.angular_window_rad) || l.angular_window_rad > 3.2)
    return "loop_closure: angular_window_rad must be in [0, 3.2]";
  if (!non_negative(l.drift_translation_per_m) || !non_negative(l.drift_rotation_per_m))
    return "loop_closure: drift_translation_per_m and drift_rotation_per_m must be >= 0";
  if (!(l.max_linear_window_m >= l.linear_window_m && l.max_linear_window_m <= 50.0))
    return "loop_closure: max_linear_window_m must be in [linear_window_m, 50]";
  if (!(l.max_angular_window_rad >= l.angular_window_rad && l.max_angular_window_rad <= 3.2))
    return "loop_closure: max_angular_window_rad must be in [angular_window_rad, 3.2]";
  if (l.recent_closure_nodes < 0) return "loop_closure: recent_closure_nodes must be >= 0";
  if (!non_negative(l.recent_linear_window_m) || l.recent_linear_window_m > 50.0)
    return "loop_closure: recent_linear_window_m must be in [0, 50]";
  if (!non_negative(l.recent_angular_window_rad) || l.recent_angular_window_rad > 3.2)
    return "loop_closure: recent_angular_window_rad must be in [0, 3.2]";
  if (l.recent_angular_window_rad / l.angular_step_rad > 10000.0)
    return "loop_closure: recent_angular_window_rad / angular_step_rad must be <= 10000";
  if (!(l.angular_step_rad >= 1e-4 && l.angular_step_rad <= 3.2))
    return "loop_closure: angular_step_rad must be in [1e-4, 3.2]";
  if (l.max_angular_window_rad / l.angular_step_rad > 10000.0)
    return "loop_closure: max_angular_window_rad / angular_step_rad must be <= 10000";
  if (l.max_points < 3 || l.max_points > 100000) return "loop_closure: max_points must be in [3, 100000]";
  if (!(l.min_score >= 0.0 && l.min_score <= 1.0)) return "loop_closure: min_score must be in [0, 1]";
  if (!(l.min_search_score >= 0.0 && l.min_search_score <= 1.0))
    return "loop_closure: min_search_score must be in [0, 1]";
  if (l.consistency_nodes < 0) return "loop_closure: consistency_nodes must be >= 0";
  if (l.max_submaps_per_node < 0 || l.max_submaps_per_linked_node < 0 ||
      l.max_older_searches < 0 || l.max_older_searches_linked < 0)
    return "loop_closure: the search budgets must be >= 0";
  if (l.consistent_closures < 1 || l.consistent_closures > 100)
    return "loop_closure: consistent_closures must be in [1, 100]";
  if (!non_negative(l.consistency_translation_m) || !non_negative(l.consistency_rotation_rad) ||
      !non_negative(l.consistency_min_spread_m))
    return "loop_closure: consistency tolerances must be >= 0";
  if (!non_negative(l.max_refinement_cells))
    return "loop_closure: max_refinement_cells must be >= 0";
  if (!(l.max_ambiguity > 0.0 && l.max_ambiguity <= 1.0))
    return "loop_closure: max_ambiguity must be in (0, 1]";
  if (!non_negative(l.ambiguity_radius_m) || l.ambiguity_radius_m > 100.0 ||
      !non_negative(l.ambiguity_angle_rad) || l.ambiguity_angle_rad > 3.2)
    return "loop_closure: ambiguity_radius_m must be in [0, 100] and ambiguity_angle_rad in [0, 3.2]";
  const PoseGraphConfig& pg = c.pose_graph;
  if (pg.optimize_every_nodes < 1) return "pose_graph: optimize_every_nodes must be >= 1";
  if (pg.local_window_nodes < 1) return "pose_graph: local_window_nodes must be >= 1";
  if (!positive(pg.global_strain)) return "pose_graph: global_strain must be > 0";
  for (double v : {pg.front_end_translation_sigma_m, pg.front_end_min_translation_sigma_m,
                   pg.front_end_rotation_sigma_rad,
                   pg.submap_translation_sigma_m, pg.submap_rotation_sigma_rad,
                   pg.loop_closure_sigma, pg.loop_closure_min_translation_sigma_m,
                   pg.loop_closure_min_rotation_sigma_rad, pg.robust_loss_scale}) {
    if (!positive(v) || v > 1e6) return "pose_graph: sigmas and the loss scale must be in (0, 1e6]";
  }
  // Diagonal information 1/t^2, 1/t^2, 1/r^2: the graph refuses condition numbers past 1e12.
  for (const auto& [ts, rs] :
       {std::pair{pg.front_end_translation_sigma_m, pg.front_end_rotation_sigma_rad},
        std::pair{pg.front_end_min_translation_sigma_m, pg.front_end_rotation_sigma_rad},
        std::pair{pg.submap_translation_sigma_m, pg.submap_rotation_sigma_rad}}) {
    if (ts / rs > 1e5 || rs / ts > 1e5)
      return "pose_graph: a translation and rotation sigma more than 1e5 apart";
  }
  if (pg.front_end_min_translation_sigma_m > pg.front_end_translation_sigma_m)
    return "pose_graph: front_end_min_translation_sigma_m must be <= front_end_translation_sigma_m";
  if (pg.max_iterations < 1 || pg.max_iterations > 10000)
    return "pose_graph: max_iterations must be in [1, 10000]";
  if (c.match.search != SearchMethod::kBruteForce)
    return "match: the front end's matcher searches by brute force (search: brute)";
  if (auto err = validate(c.match)) return "match: " + *err;
  return std::nullopt;
}

const SlamConfig& validated(const SlamConfig& c) {
  if (auto err = validate(c)) throw std::invalid_argument("slam config: " + *err);
  return c;
}

}  // namespace nlocsm::slam
