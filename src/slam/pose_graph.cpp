#include "nlocsm/slam/pose_graph.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>

#include <ceres/autodiff_cost_function.h>
#include <ceres/loss_function.h>
#include <ceres/problem.h>
#include <ceres/solver.h>
#include <ceres/types.h>
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

namespace nlocsm::slam {

const char* to_string(EdgeKind kind) {
  switch (kind) {
    case EdgeKind::kFrontEnd:
      return "front_end";
    case EdgeKind::kSubmap:
      return "submap";
    case EdgeKind::kLoopClosure:
      return "loop_closure";
  }
  return "unknown";
}

std::optional<std::string> validate(const PoseGraphOptions& o) {
  if (!(std::isfinite(o.robust_loss_scale) && o.robust_loss_scale > 0.0)) {
    return "robust_loss_scale must be finite and > 0";
  }
  if (o.max_iterations < 0) return "max_iterations must be >= 0";
  for (double t : {o.function_tolerance, o.gradient_tolerance, o.parameter_tolerance}) {
    if (!(std::isfinite(t) && t >= 0.0)) return "tolerances must be finite and >= 0";
  }
  return std::nullopt;
}

namespace {

/// Wraps to [-pi, pi) in a form autodiff can differentiate (as Ceres' slam/pose_graph_2d
/// example does): floor's derivative is 0, so the wrapped angle's is 1 everywhere but at the cut.
template <typename T>
T wrap_angle(const T& a) {
  using std::floor;  // ceres::floor for Jets, found by argument-dependent lookup
  constexpr double kPi = std::numbers::pi;
  const T two_pi(2.0 * kPi);
  return a - two_pi * floor((a + T(kPi)) / two_pi);
}

/// The whitened residual U * e of an edge, U the upper Cholesky factor of its information.
class EdgeResidual {
 public:
  EdgeResidual(const Pose2D& measured, const Eigen::Matrix3d& sqrt_information)
      : measured_(measured), sqrt_information_(sqrt_information) {}

  /// `from`, `to`: (x, y, theta) of the two nodes.
  template <typename T>
  bool operator()(const T* from, const T* to, T* residual) const {
    using std::cos;
    using std::sin;
    const T c = cos(from[2]), s = sin(from[2]);
    const T dx = to[0] - from[0], dy = to[1] - from[1];
    Eigen::Matrix<T, 3, 1> e;
    e(0) = c * dx + s * dy - T(measured_.x);
    e(1) = -s * dx + c * dy - T(measured_.y);
    e(2) = wrap_angle(to[2] - from[2] - T(measured_.theta));
    Eigen::Map<Eigen::Matrix<T, 3, 1>>{residual} = sqrt_information_.cast<T>() * e;
    return true;
  }

 private:
  Pose2D measured_;
  Eigen::Matrix3d sqrt_information_;
};

/// rho(s) and rho'(s) of the robust loss (Ceres' own, so that reports match what it minimised).
std::array<double, 2> cauchy(double squared_error, double scale) {
  const ceres::CauchyLoss loss(std::sqrt(scale));  // Ceres' a: rho(s) = a^2 log(1 + s / a^2)
  double rho[3];
  loss.Evaluate(squared_error, rho);
  return {rho[0], rho[1]};
}

void check_options(const PoseGraphOptions& options) {
  if (auto err = validate(options)) throw std::invalid_argument("pose graph options: " + *err);
}

void check_pose(const Pose2D& pose) {
  if (!pose.is_finite()) throw std::invalid_argument("pose graph: node pose is not finite");
}

/// The upper Cholesky factor of `information`; throws std::invalid_argument unless it is
/// finite, symmetric and positive definite.
Eigen::Matrix3d upper_cholesky(const Eigen::Matrix3d& information) {
  if (!information.allFinite()) {
    throw std::invalid_argument("pose graph edge: information is not finite");
  }
  const double largest = information.cwiseAbs().maxCoeff();
  if ((information - information.transpose()).cwiseAbs().maxCoeff() > 1e-9 * largest) {
    throw std::invalid_argument("pose graph edge: information is not symmetric");
  }
  const Eigen::Matrix3d symmetric = 0.5 * (information + information.transpose());
  // A condition number above 1e12 is singular for the purpose: its Cholesky factor is noise
  // in the weakest direction.
  const Eigen::Vector3d eigenvalues =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(symmetric, Eigen::EigenvaluesOnly)
          .eigenvalues();  // ascending
  if (!(eigenvalues(0) > 1e-12 * eigenvalues(2))) {
    throw std::invalid_argument(
        "pose graph edge: information is not positive definite (smallest eigenvalue " +
        std::to_string(eigenvalues(0)) + ", largest " + std::to_string(eigenvalues(2)) + ")");
  }
  const Eigen::LLT<Eigen::Matrix3d> llt(symmetric);
  if (llt.info() != Eigen::Success) {
    throw std::invalid_argument("pose graph edge: information has no Cholesky factor");
  }
  return llt.matrixU();
}

}  // namespace

int PoseGraph::add_node(const Pose2D& initial) {
  check_pose(initial);
  nodes_.push_back({initial.normalized(), false, {}});
  return static_cast<int>(nodes_.size()) - 1;
}

void PoseGraph::check_node(int node) const {
  if (node < 0 || static_cast<std::size_t>(node) >= nodes_.size()) {
    throw std::out_of_range("pose graph: node " + std::to_string(node) + " not in [0, " +
                            std::to_string(nodes_.size()) + ")");
  }
}

void PoseGraph::set_fixed(int node, bool fixed) {
  check_node(node);
  nodes_[node].fixed = fixed;
}

bool PoseGraph::is_fixed(int node) const {
  check_node(node);
  return nodes_[node].fixed;
}

const Pose2D& PoseGraph::pose(int node) const {
  check_node(node);
  return nodes_[node].pose;
}

void PoseGraph::set_pose(int node, const Pose2D& pose) {
  check_node(node);
  check_pose(pose);
  nodes_[node].pose = pose.normalized();
}

void PoseGraph::add_edge(const PoseGraphEdge& edge) {
  const auto n = static_cast<int>(nodes_.size());
  if (edge.from < 0 || edge.from >= n || edge.to < 0 || edge.to >= n) {
    throw std::invalid_argument("pose graph edge " + std::to_string(edge.from) + " -> " +
                                std::to_string(edge.to) + ": node index not in [0, " +
                                std::to_string(n) + ")");
  }
  if (edge.from == edge.to) {
    throw std::invalid_argument("pose graph edge " + std::to_string(edge.from) + " -> " +
                                std::to_string(edge.to) + ": joins a node to itself");
  }
  if (!edge.relative.is_finite()) {
    throw std::invalid_argument("pose graph edge: relative pose is not finite");
  }
  const Eigen::Matrix3d u = upper_cholesky(edge.information);  // throws before anything changes
  const int index = static_cast<int>(edges_.size());
  edges_.push_back(edge);
  sqrt_information_.push_back(u);
  nodes_[edge.from].edges.push_back(index);
  nodes_[edge.to].edges.push_back(index);
}

const std::vector<int>& PoseGraph::edges_of(int node) const {
  check_node(node);
  return nodes_[node].edges;
}

std::vector<int> PoseGraph::remove_nodes(std::span<const int> nodes) {
  for (int n : nodes) check_node(n);
  std::vector<char> gone(nodes_.size(), 0);
  for (int n : nodes) gone[n] = 1;
  std::vector<int> renumber(nodes_.size(), -1);
  std::vector<Node> kept;
  kept.reserve(nodes_.size());
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    if (gone[i]) continue;
    renumber[i] = static_cast<int>(kept.size());
    kept.push_back({nodes_[i].pose, nodes_[i].fixed, {}});
  }
  std::vector<PoseGraphEdge> edges;
  std::vector<Eigen::Matrix3d> roots;
  for (std::size_t e = 0; e < edges_.size(); ++e) {
    PoseGraphEdge edge = edges_[e];
    if (gone[edge.from] || gone[edge.to]) continue;
    edge.from = renumber[edge.from];
    edge.to = renumber[edge.to];
    const int index = static_cast<int>(edges.size());
    kept[edge.from].edges.push_back(index);
    kept[edge.to].edges.push_back(index);
    edges.push_back(edge);
    roots.push_back(sqrt_information_[e]);
  }
  nodes_ = std::move(kept);
  edges_ = std::move(edges);
  sqrt_information_ = std::move(roots);
  return renumber;
}

double PoseGraph::squared_error(std::size_t edge) const {
  if (edge >= edges_.size()) {
    throw std::out_of_range("pose graph: edge " + std::to_string(edge) + " not in [0, " +
                            std::to_string(edges_.size()) + ")");
  }
  const PoseGraphEdge& e = edges_[edge];
  const Pose2D& a = nodes_[e.from].pose;
  const Pose2D& b = nodes_[e.to].pose;
  const double from[3] = {a.x, a.y, a.theta}, to[3] = {b.x, b.y, b.theta};
  double r[3];
  EdgeResidual(e.relative, sqrt_information_[edge])(from, to, r);
  return r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
}

double PoseGraph::robust_weight(std::size_t edge, const PoseGraphOptions& options) const {
  check_options(options);
  const double s = squared_error(edge);
  return edges_[edge].robust ? cauchy(s, options.robust_loss_scale)[1] : 1.0;
}

double PoseGraph::cost(const PoseGraphOptions& options) const {
  check_options(options);
  double sum = 0.0;
  for (std::size_t i = 0; i < edges_.size(); ++i) {
    const double s = squared_error(i);
    sum += edges_[i].robust ? cauchy(s, options.robust_loss_scale)[0] : s;
  }
  return 0.5 * sum;
}

PoseGraphSolveSummary PoseGraph::optimise(const PoseGraphOptions& options) {
  check_options(options);
  std::vector<int> all(edges_.size());
  for (std::size_t e = 0; e < edges_.size(); ++e) all[e] = static_cast<int>(e);
  std::vector<char> is_free(nodes_.size());
  for (std::size_t i = 0; i < nodes_.size(); ++i) is_free[i] = nodes_[i].fixed ? 0 : 1;
  return solve(options, all, is_free);
}

PoseGraphSolveSummary PoseGraph::optimise(const PoseGraphOptions& options,
                                          std::span<const int> free_nodes) {
  check_options(options);
  for (int n : free_nodes) check_node(n);
  std::vector<char> is_free(nodes_.size(), 0);
  for (int n : free_nodes) is_free[n] = nodes_[n].fixed ? 0 : 1;
  // Each edge that touches a free node, once.
  std::vector<int> edges;
  std::vector<char> taken(edges_.size(), 0);
  for (int n : free_nodes) {
    for (int e : nodes_[n].edges) {
      if (!taken[e]) {
        taken[e] = 1;
        edges.push_back(e);
      }
    }
  }
  std::sort(edges.begin(), edges.end());  // the problem in a fixed order: deterministic
  return solve(options, edges, is_free);
}

PoseGraphSolveSummary PoseGraph::solve(const PoseGraphOptions& options,
                                       const std::vector<int>& edge_list,
                                       const std::vector<char>& is_free) {
  const auto start = std::chrono::steady_clock::now();
  const auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  PoseGraphSolveSummary result;
  // The cost of the edges in the problem.
  const auto problem_cost = [&] {
    double sum = 0.0;
    for (int e : edge_list) {
      const double sq = squared_error(static_cast<std::size_t>(e));
      sum += edges_[e].robust ? cauchy(sq, options.robust_loss_scale)[0] : sq;
    }
    return 0.5 * sum;
  };
  const auto nothing_to_do = [&](const char* why) {
    result.initial_cost = result.final_cost = problem_cost();
    result.usable = result.converged = true;
    result.message = std::string("nothing to optimise: ") + why;
    result.seconds = elapsed();
    return result;
  };
  if (edge_list.empty()) return nothing_to_do("no edges");

  std::vector<std::array<double, 3>> parameters(nodes_.size());
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    parameters[i] = {nodes_[i].pose.x, nodes_[i].pose.y, nodes_[i].pose.theta};
  }
  // One loss for all robust edges, declared before the problem so that it outlives it.
  ceres::CauchyLoss loss(std::sqrt(options.robust_loss_scale));
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  for (int i : edge_list) {
    const PoseGraphEdge& e = edges_[i];
    auto* residual = new ceres::AutoDiffCostFunction<EdgeResidual, 3, 3, 3>(
        new EdgeResidual(e.relative, sqrt_information_[i]));  // owned by the problem
    problem.AddResidualBlock(residual, e.robust ? &loss : nullptr, parameters[e.from].data(),
                             parameters[e.to].data());
  }
  // Only nodes on an edge are in the problem (Ceres aborts on unknown blocks).
  bool any_free = false;
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    if (!problem.HasParameterBlock(parameters[i].data())) continue;
    if (!is_free[i]) {
      problem.SetParameterBlockConstant(parameters[i].data());
    } else {
      any_free = true;
    }
  }
  if (!any_free) return nothing_to_do("every node on an edge is fixed");
  ceres::Solver::Options solver_options;
  solver_options.minimizer_type = ceres::TRUST_REGION;
  solver_options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  // The poses come from the front end or the previous optimisation, near the optimum, where
  // Gauss-Newton steps are good: a wide first trust region (little damping) takes them at once
  // (3 iterations instead of 6 on a 3000-node graph started from dead reckoning); a rejected
  // step shrinks it quickly.
  solver_options.initial_trust_region_radius = 1e6;
  // The normal equations of a pose graph are sparse (a 3x3 block per edge) and small enough to
  // factor directly; SuiteSparse's CHOLMOD was the fastest of the three sparse libraries
  // (on pose_graph_test's 3000-node graph: 0.50 s of factoring, Eigen 0.62 s, CXSparse 0.60 s).
  solver_options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  if (ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE)) {
    solver_options.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  } else if (ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::EIGEN_SPARSE)) {
    solver_options.sparse_linear_algebra_library_type = ceres::EIGEN_SPARSE;
  } else {
    solver_options.linear_solver_type = ceres::DENSE_QR;
  }
  // One thread, so that the same graph gives bit-identical poses: with more, Ceres' evaluator
  // sums the cost and gradient over the residual blocks in an order that depends on the
  // scheduling, and the last bits decide steps and termination. The caller runs optimise() on
  // a worker thread of its own anyway.
  solver_options.num_threads = 1;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.function_tolerance = options.function_tolerance;
  solver_options.gradient_tolerance = options.gradient_tolerance;
  solver_options.parameter_tolerance = options.parameter_tolerance;
  // Quiet: no progress lines, no glog output during normal use.
  solver_options.minimizer_progress_to_stdout = false;
  solver_options.logging_type = ceres::SILENT;
  std::string invalid;
  if (!solver_options.IsValid(&invalid)) {
    result.initial_cost = result.final_cost = problem_cost();
    result.message = "Ceres refused the options, poses kept: " + invalid;
    result.seconds = elapsed();
    return result;
  }

  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  result.iterations = std::max(0, static_cast<int>(summary.iterations.size()) - 1);
  result.initial_cost = summary.initial_cost;
  result.message = summary.BriefReport();
  // Ceres reports CONVERGENCE for a cost that is infinite from the start (a residual whose
  // square overflows): not a solution.
  bool finite = std::isfinite(summary.initial_cost) && std::isfinite(summary.final_cost);
  for (const auto& p : parameters) {
    finite = finite && std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
  }
  if (summary.IsSolutionUsable() && finite) {
    for (std::size_t i = 0; i < nodes_.size(); ++i) {
      if (!is_free[i]) continue;
      const auto& p = parameters[i];
      nodes_[i].pose = {p[0], p[1], normalize_angle(p[2])};
    }
    result.final_cost = summary.final_cost;
    result.usable = true;
    result.converged = summary.termination_type == ceres::CONVERGENCE;
  } else {
    result.final_cost = summary.initial_cost;
    result.message = std::string(finite ? "Ceres failed" : "not finite (cost or poses)") +
                     ", poses kept: " + result.message;
  }
  result.seconds = elapsed();
  return result;
}

}  // namespace nlocsm::slam
