#include "nlocsm/slam/slam_back_end.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/LU>

namespace nlocsm::slam {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace

SlamBackEnd::SlamBackEnd(const SlamConfig& config, const Pose2D& laser_mount)
    : config_(validated(config)), laser_mount_(laser_mount), search_(config) {
  options_.robust_loss_scale = config_.pose_graph.robust_loss_scale;
  options_.max_iterations = config_.pose_graph.max_iterations;
  worker_ = std::thread([this] { run(); });
}

SlamBackEnd::~SlamBackEnd() {
  {
    std::lock_guard lock(mutex_);
    closing_ = true;
    abort_ = !finished_;  // destroyed without finish() (an error upstream): drop the queue
  }
  wake_.notify_all();
  if (worker_.joinable()) worker_.join();
}

void SlamBackEnd::add_scan(const ScanResult& r, const PointScan& sensor_points) {
  if (finished_) throw std::logic_error("SlamBackEnd::add_scan after finish()");
  Job job;
  job.pose = r.pose;
  job.robot_points.reserve(sensor_points.size());
  for (const auto& p : sensor_points) {
    if (p.allFinite()) job.robot_points.push_back(laser_mount_.transform(p));
  }
  job.submap_first = r.submap_first;
  job.submap_count = r.submap_count;
  job.finished = r.finished_submap;
  job.finished_id = r.finished_submap_id;
  {
    std::lock_guard lock(mutex_);
    queue_.push_back(std::move(job));
  }
  wake_.notify_one();
}

std::vector<Pose2D> SlamBackEnd::finish() {
  if (finished_) throw std::logic_error("SlamBackEnd::finish called twice");
  finished_ = true;
  const auto t0 = Clock::now();
  {
    std::lock_guard lock(mutex_);
    closing_ = true;
  }
  wake_.notify_all();
  worker_.join();
  if (!stats_.error.empty()) {
    stats_.wait_seconds = seconds_since(t0);
    return received_poses_;  // every scan at the front end's pose
  }
  optimise(true);
  stats_.wait_seconds = seconds_since(t0);
  for (const SubmapRecord& sub : submaps_) {
    for (const Candidate& c : sub.candidates) stats_.rejected += c.added ? 0 : 1;  // never confirmed
  }
  for (std::size_t e : loop_edges_) {
    if (graph_.robust_weight(e, options_) < 0.5) ++stats_.down_weighted;
  }
  stats_.nodes = graph_.node_count();
  stats_.edges = graph_.edge_count();
  std::vector<Pose2D> poses;
  poses.reserve(scan_nodes_.size());
  for (int node : scan_nodes_) poses.push_back(graph_.pose(node));
  return poses;
}

void SlamBackEnd::run() {
  for (;;) {
    Job job;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [this] { return closing_ || !queue_.empty(); });
      if (abort_ || queue_.empty()) return;  // abandoned, or closing and drained
      job = std::move(queue_.front());
      queue_.pop_front();
    }
    const auto t0 = Clock::now();
    received_poses_.push_back(job.pose);
    if (stats_.error.empty()) {
      try {
        process(job);
      } catch (const std::exception& e) {
        // The graph may be half updated: from here on the front end's poses are the answer.
        stats_.error = std::string("back end stopped at scan ") +
                       std::to_string(received_poses_.size() - 1) + ": " + e.what();
      }
    }
    stats_.worker_seconds += seconds_since(t0);
  }
}

Eigen::Matrix3d SlamBackEnd::diagonal_information(double t, double r) {
  return Eigen::Vector3d(1.0 / (t * t), 1.0 / (t * t), 1.0 / (r * r)).asDiagonal();
}

Eigen::Matrix3d SlamBackEnd::loop_information(const Eigen::Matrix3d& hessian) const {
  // Covariance sigma^2 H^-1 plus the floor, inverted: the floor caps the information of a
  // match that fits its submap very well.
  const PoseGraphConfig& pg = config_.pose_graph;
  const double ft = pg.loop_closure_min_translation_sigma_m;
  const double fr = pg.loop_closure_min_rotation_sigma_rad;
  const Eigen::Matrix3d cov = pg.loop_closure_sigma * pg.loop_closure_sigma * hessian.inverse() +
                              Eigen::Vector3d(ft * ft, ft * ft, fr * fr).asDiagonal().toDenseMatrix();
  Eigen::Matrix3d info = cov.inverse();
  return 0.5 * (info + info.transpose());
}

void SlamBackEnd::process(Job& job) {
  const int scan = static_cast<int>(front_end_poses_.size());
  const int node = graph_.add_node((correction_ * job.pose).normalized());
  if (scan == 0) graph_.set_fixed(node);  // the gauge: the first scan stays where it is
  const PoseGraphConfig& pg = config_.pose_graph;
  const Eigen::Matrix3d info =
      diagonal_information(pg.front_end_translation_sigma_m, pg.front_end_rotation_sigma_rad);
  const Eigen::Matrix3d in_submap =
      diagonal_information(pg.submap_translation_sigma_m, pg.submap_rotation_sigma_rad);
  if (scan > 0) {
    graph_.add_edge({scan_nodes_.back(), node,
                     (front_end_poses_.back().inverse() * job.pose).normalized(), info,
                     EdgeKind::kFrontEnd, false});
  }
  scan_nodes_.push_back(node);
  front_end_poses_.push_back(job.pose);
  for (int id = job.submap_first; id >= 0 && id < job.submap_first + job.submap_count; ++id) {
    if (id >= static_cast<int>(submaps_.size())) submaps_.resize(static_cast<std::size_t>(id) + 1);
    SubmapRecord& s = submaps_[static_cast<std::size_t>(id)];
    if (s.node < 0) {
      s.anchor = job.pose;
      s.first_scan = scan;
      s.node = graph_.add_node((correction_ * job.pose).normalized());
    }
    s.last_scan = scan;
    s.scans.push_back(scan);
    graph_.add_edge({s.node, node, (s.anchor.inverse() * job.pose).normalized(), in_submap,
                     EdgeKind::kSubmap, false});
  }
  SubmapRecord* finished = nullptr;
  if (job.finished && job.finished_id >= 0 &&
      job.finished_id < static_cast<int>(submaps_.size())) {
    finished = &submaps_[static_cast<std::size_t>(job.finished_id)];
    finished->centre = job.finished->centre();
    finished->frozen = std::make_unique<FrozenSubmap>(std::move(job.finished));
  }
  robot_points_.push_back(std::move(job.robot_points));
  if (config_.loop_closure.enabled) {
    if (finished) search_older_scans(*finished);
    if (scan % config_.loop_closure.scan_stride == 0) search_loops(scan);
  }
  // Periodically; and at once when a loop's first closures arrive (far from those already in
  // the correction), so that the next searches, in the small window, start from the correction
  // they bring.
  const bool new_loop =
      last_closure_scan_ > corrected_closure_scan_ &&
      (corrected_closure_scan_ < 0 ||
       last_closure_scan_ - corrected_closure_scan_ > config_.loop_closure.recent_closure_scans);
  if (new_loop || (scan + 1) % config_.pose_graph.optimize_every_scans == 0) optimise(false);
}

void SlamBackEnd::search_loops(int scan) {
  const LoopClosureConfig& lc = config_.loop_closure;
  for (SubmapRecord& s : submaps_) {
    if (s.frozen && s.last_scan <= scan - lc.min_scan_separation) try_closure(s, scan);
  }
}

void SlamBackEnd::search_older_scans(SubmapRecord& s) {
  // A submap just finished: the scans before it that pass by it are closures too, in the other
  // direction in time (as Cartographer matches every finished submap against the old scans).
  const LoopClosureConfig& lc = config_.loop_closure;
  for (int scan = 0; scan <= s.first_scan - lc.min_scan_separation; scan += lc.scan_stride) {
    try_closure(s, scan);
  }
}

void SlamBackEnd::try_closure(SubmapRecord& s, int scan) {
  const LoopClosureConfig& lc = config_.loop_closure;
  const PointScan& points = robot_points_[static_cast<std::size_t>(scan)];
  if (points.empty() || (s.first_scan <= scan && scan <= s.last_scan)) return;  // its own scans
  const int scan_node = scan_nodes_[static_cast<std::size_t>(scan)];
  const Pose2D corrected = graph_.pose(scan_node);
  // The submap in the corrected frame: its node's pose stands for its anchor.
  const Pose2D to_submap_frame = s.anchor * graph_.pose(s.node).inverse();
  const Pose2D in_fe{s.centre.x(), s.centre.y(), 0.0};
  const Pose2D centre = graph_.pose(s.node) * (s.anchor.inverse() * in_fe);
  if (std::hypot(centre.x - corrected.x, centre.y - corrected.y) > lc.max_distance_m) return;
  const auto t0 = Clock::now();
  // The newer of the scan and the submap soon after an accepted closure: the correction
  // between them is fresh, the small window holds the error.
  const int newer = std::max(scan, s.last_scan);
  const bool recent = last_closure_scan_ >= 0 && newer >= last_closure_scan_ &&
                      newer - last_closure_scan_ <= lc.recent_closure_scans;
  const LoopClosureMatch m =
      search_.match(*s.frozen, points, (to_submap_frame * corrected).normalized(), recent);
  stats_.search_seconds += seconds_since(t0);
  ++stats_.searches;
  if (m.verdict == LoopVerdict::kFailed || m.verdict == LoopVerdict::kLowScore) return;
  ++stats_.found;
  if (m.verdict != LoopVerdict::kAccepted) {
    ++stats_.rejected;
    return;
  }
  // Kept once recent closures into the same submap agree with it; one that leaves the window
  // unconfirmed is rejected.
  std::erase_if(s.candidates, [&](const Candidate& p) {
    const bool old = std::abs(p.scan - scan) > lc.consistency_scans;
    if (old && !p.added) ++stats_.rejected;
    return old;
  });
  // The edge is in the anchor's frame: H (of the world-frame pose) rotated into it.
  const double ca = std::cos(s.anchor.theta), sa = std::sin(s.anchor.theta);
  Eigen::Matrix3d to_anchor = Eigen::Matrix3d::Identity();
  to_anchor.topLeftCorner<2, 2>() << ca, -sa, sa, ca;
  Candidate c{scan, scan_node, m.pose,
              to_anchor.transpose() * loop_information(m.hessian) * to_anchor, false};
  auto agrees = [&](const Candidate& p) {
    const Pose2D by_loops = p.pose.inverse() * c.pose;
    const Pose2D by_front_end = front_end_poses_[static_cast<std::size_t>(p.scan)].inverse() *
                                front_end_poses_[static_cast<std::size_t>(scan)];
    const Pose2D e = by_front_end.inverse() * by_loops;
    return std::hypot(e.x, e.y) <= lc.consistency_translation_m &&
           std::abs(normalize_angle(e.theta)) <= lc.consistency_rotation_rad;
  };
  const auto agreeing =
      static_cast<int>(std::count_if(s.candidates.begin(), s.candidates.end(), agrees));
  if (agreeing + 1 >= lc.consistent_closures) {
    for (Candidate& p : s.candidates) {
      if (!p.added && agrees(p)) add_closure(s, p);
    }
    add_closure(s, c);
  }
  s.candidates.push_back(c);
}

void SlamBackEnd::add_closure(SubmapRecord& s, Candidate& c) {
  // An H the refinement called full rank can still be too ill-conditioned to invert usefully:
  // such a closure is left out rather than handed to the graph, which would refuse it.
  // Either way it leaves the candidates: it is counted (accepted or rejected) once.
  c.added = true;
  const Eigen::LLT<Eigen::Matrix3d> llt(c.information);
  if (!c.information.allFinite() || llt.info() != Eigen::Success) {
    ++stats_.rejected;
    return;
  }
  const std::size_t edge = graph_.edge_count();
  try {
    graph_.add_edge({s.node, c.scan_node, (s.anchor.inverse() * c.pose).normalized(),
                     c.information, EdgeKind::kLoopClosure, true});
  } catch (const std::invalid_argument&) {
    ++stats_.rejected;  // e.g. a condition number past the graph's limit
    return;
  }
  ++stats_.accepted;
  last_closure_scan_ = std::max(last_closure_scan_, c.scan);
  loop_edges_.push_back(edge);
}

void SlamBackEnd::optimise(bool final) {
  const PoseGraphSolveSummary summary = graph_.optimise(options_);
  ++stats_.optimisations;
  stats_.optimisation_seconds += summary.seconds;
  if (final) stats_.final_optimisation_seconds = summary.seconds;
  corrected_closure_scan_ = last_closure_scan_;  // now in the correction
  if (!scan_nodes_.empty()) {
    correction_ =
        (graph_.pose(scan_nodes_.back()) * front_end_poses_.back().inverse()).normalized();
  }
}

}  // namespace nlocsm::slam
