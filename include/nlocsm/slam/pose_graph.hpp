#pragma once
// The SLAM back end: a 2D pose graph (scan poses and submap origins as nodes, the front end's
// matches and the loop closures as edges) optimised by nonlinear least squares with Ceres.
// Each call to optimise() builds the problem anew from the stored nodes and edges, so the graph
// can be edited freely between calls. No I/O; Ceres stays in the .cpp.

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "nlocsm/pose2d.hpp"

namespace nlocsm::slam {

/// Where an edge comes from (for reporting; the optimiser treats all kinds alike).
enum class EdgeKind { kFrontEnd, kSubmap, kLoopClosure };
const char* to_string(EdgeKind kind);

struct PoseGraphEdge {
  int from = 0;  ///< node index
  int to = 0;    ///< node index
  /// The measured pose of `to` in the frame of `from`: from^-1 * to.
  Pose2D relative;
  /// Inverse covariance of (x m, y m, theta rad) in the frame of `from`; symmetric positive
  /// definite.
  Eigen::Matrix3d information = Eigen::Matrix3d::Identity();
  EdgeKind kind = EdgeKind::kFrontEnd;
  /// Wrap the edge in the robust loss (for loop closures, which can be wrong).
  bool robust = false;
};

struct PoseGraphOptions {
  /// The Cauchy loss's scale c, in units of the whitened squared error s = e^T * Omega * e
  /// (chi^2 with 3 degrees of freedom for a correct edge): rho(s) = c * log(1 + s / c), weight
  /// rho'(s) = 1 / (1 + s / c). Cauchy rather than Huber because a wrong loop closure is a gross
  /// outlier: Huber keeps pulling with a constant force of sqrt(c) sigmas however wrong the
  /// edge is, Cauchy's pull falls off as c / sqrt(s) (in pose_graph_test's ring a loop closure
  /// 2 m off still moves the poses by 2 sigma under Huber, by 0.02 sigma under Cauchy). The
  /// price: a correct edge is down-weighted a little too (0.72 at s = 3, the mean of chi^2).
  /// The default is the 95% quantile of chi^2 with 3 dof: 95% of correct edges keep a weight
  /// above 0.5.
  double robust_loss_scale = 7.815;
  /// Levenberg-Marquardt iterations at most.
  int max_iterations = 50;
  /// Stop when the cost changes by less than this fraction in an iteration.
  double function_tolerance = 1e-6;
  /// Stop when the largest component of the cost's gradient is below this.
  double gradient_tolerance = 1e-10;
  /// Stop when a step changes the poses by less than this fraction of their size.
  double parameter_tolerance = 1e-8;
};

/// Why `options` are unusable, or nothing.
std::optional<std::string> validate(const PoseGraphOptions& options);

struct PoseGraphSolveSummary {
  /// Levenberg-Marquardt steps recorded (Ceres' "Iterations" less its initial evaluation; 0
  /// when the first step already changed the cost too little to be taken).
  int iterations = 0;
  /// Ceres' cost, 0.5 * sum of rho(s) over the edges (rho(s) = s for non-robust edges), at the
  /// poses before and after.
  double initial_cost = 0.0;
  double final_cost = 0.0;
  double seconds = 0.0;  ///< wall time of optimise(), building the problem included
  /// The poses were updated: Ceres reported a usable solution (converged or stopped at
  /// max_iterations) with a finite cost and poses, or there was nothing to optimise.
  bool usable = false;
  bool converged = false;  ///< a tolerance was reached (not max_iterations)
  std::string message;     ///< Ceres' brief report, or why nothing was solved or kept
};

/// Not thread-safe: to optimise on a worker thread, copy the graph or serialise the calls.
class PoseGraph {
 public:
  /// Returns the new node's index (0, 1, ...). Throws std::invalid_argument on a non-finite pose.
  int add_node(const Pose2D& initial);
  /// Fixed nodes keep their pose. Fix at least one node of each connected part of the graph
  /// (e.g. node 0) to remove the freedom to move it rigidly (the gauge); without one the
  /// solution is defined only up to a rigid motion (the damping keeps it near the start).
  /// Throws std::out_of_range on a bad index.
  void set_fixed(int node, bool fixed = true);
  bool is_fixed(int node) const;
  /// Throws std::invalid_argument on node indices out of range, from == to, a non-finite
  /// relative pose, or an information matrix that is not finite, symmetric and positive
  /// definite.
  void add_edge(const PoseGraphEdge& edge);

  /// Moves the free nodes to minimise the cost (nodes on no edge stay where they are); angles
  /// are left in (-pi, pi]. Never throws for an empty graph, one without edges or with only
  /// fixed nodes (nothing to do: usable, poses unchanged). If Ceres fails or its cost or poses
  /// are not finite, the previous poses are kept (usable = false, message says why).
  /// Deterministic: the same graph gives bit-identical poses. Throws std::invalid_argument on
  /// options validate() refuses.
  PoseGraphSolveSummary optimise(const PoseGraphOptions& options);
  /// The same with only `free_nodes` free: every other node keeps its pose, and only the edges
  /// that touch a free node are in the problem, so that the cost follows the part freed, not
  /// the graph. Throws std::out_of_range on a bad index.
  PoseGraphSolveSummary optimise(const PoseGraphOptions& options, std::span<const int> free_nodes);

  /// Removes `nodes` and every edge that touches one; the other nodes are numbered again in
  /// their order. Returns each old index's new one (-1 for a removed node). Throws
  /// std::out_of_range on a bad index (nothing is removed then).
  std::vector<int> remove_nodes(std::span<const int> nodes);
  /// The edges that touch `node` (indices into edges()).
  const std::vector<int>& edges_of(int node) const;

  /// Throws std::out_of_range on a bad index.
  const Pose2D& pose(int node) const;
  /// Throws std::out_of_range on a bad index, std::invalid_argument on a non-finite pose.
  void set_pose(int node, const Pose2D& pose);
  std::size_t node_count() const { return nodes_.size(); }
  std::size_t edge_count() const { return edges_.size(); }
  const std::vector<PoseGraphEdge>& edges() const { return edges_; }

  /// The whitened squared error s = e^T * Omega * e of an edge at the current poses, with
  /// e = [R(theta_from)^T (t_to - t_from) - t_z; theta_to - theta_from - theta_z (wrapped)].
  /// Throws std::out_of_range on a bad index.
  double squared_error(std::size_t edge) const;
  /// The robust loss's weight rho'(s) of an edge at the current poses: 1 for a non-robust
  /// edge, 1 / (1 + s / c) for a robust one (near 1 if it fits, near 0 for an outlier).
  /// Throws std::out_of_range on a bad index, std::invalid_argument on bad options.
  double robust_weight(std::size_t edge, const PoseGraphOptions& options) const;
  /// Ceres' cost at the current poses: 0.5 * sum over the edges of rho(s). Throws
  /// std::invalid_argument on bad options.
  double cost(const PoseGraphOptions& options) const;

 private:
  struct Node {
    Pose2D pose;
    bool fixed = false;
    std::vector<int> edges;  ///< that touch it
  };

  void check_node(int node) const;
  /// The problem of `edges` (indices) with the nodes `is_free` marks free, solved.
  PoseGraphSolveSummary solve(const PoseGraphOptions& options, const std::vector<int>& edges,
                              const std::vector<char>& is_free);

  std::vector<Node> nodes_;
  std::vector<PoseGraphEdge> edges_;
  /// The upper Cholesky factor U of each edge's information (U^T * U = Omega): U * e is the
  /// whitened residual.
  std::vector<Eigen::Matrix3d> sqrt_information_;
};

}  // namespace nlocsm::slam
