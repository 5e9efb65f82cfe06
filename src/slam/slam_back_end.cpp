#include "nlocsm/slam/slam_back_end.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <limits>
#include <string>
#include <tuple>

#if defined(__GLIBC__)
#include <malloc.h>  // malloc_trim
#endif

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "nlocsm/slam/occupancy_update_table.hpp"
#include "nlocsm/slam/submap_trimmer.hpp"

namespace nlocsm::slam {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

double distance(const Pose2D& a, const Pose2D& b) { return std::hypot(a.x - b.x, a.y - b.y); }

}  // namespace

SlamBackEnd::SlamBackEnd(const SlamConfig& config, const SlamState* restored)
    : config_(validated(config)), search_(config) {
  options_.robust_loss_scale = config_.pose_graph.robust_loss_scale;
  options_.max_iterations = config_.pose_graph.max_iterations;
  published_ = std::make_shared<BackEndSnapshot>();
  if (restored) restore(*restored);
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

void SlamBackEnd::restore(const SlamState& state) {
  if (auto err = validate(state)) throw std::invalid_argument("slam state: " + *err);
  const OccupancyUpdateTable table(config_.grid);
  std::vector<int> vertex;  // state vertex -> graph index
  for (const SlamState::Node& n : state.nodes) {
    NodeRecord r;
    r.graph = graph_.add_node(n.pose);
    r.stamp = n.stamp;
    r.front_end = n.pose;  // the next session's front end starts in the map frame
    r.robot_points = std::make_shared<const PointScan>(n.robot_points);
    r.submaps = n.submaps;
    vertex.push_back(r.graph);
    nodes_.emplace(n.id, std::move(r));
  }
  for (const SlamState::Submap& s : state.submaps) {
    SubmapRecord r;
    r.graph = graph_.add_node(s.pose);
    r.anchor = s.anchor;
    r.first_node = s.first_node;
    r.last_node = s.last_node;
    auto grid = std::make_shared<Submap>(Submap::from_cells(config_.grid, config_.match, table,
                                                            s.origin, s.width, s.height, s.cells,
                                                            s.scans));
    r.centre = grid->centre();
    r.coverage = coverage_points(*grid, config_.trimming.cell_m);
    // The submap's levels read the update table only while scans are inserted; none will be.
    r.frozen = std::make_unique<FrozenSubmap>(std::move(grid));
    vertex.push_back(r.graph);
    submaps_.emplace(s.id, std::move(r));
  }
  for (const auto& [id, n] : nodes_) {
    for (int sid : n.submaps) {
      auto it = submaps_.find(sid);
      if (it != submaps_.end()) it->second.nodes.push_back(id);
    }
  }
  for (const SlamState::Edge& e : state.edges) {
    graph_.add_edge({vertex[static_cast<std::size_t>(e.from)],
                     vertex[static_cast<std::size_t>(e.to)], e.relative, e.information, e.kind,
                     e.robust});
  }
  if (!nodes_.empty()) {
    graph_.set_fixed(nodes_.begin()->second.graph);
    last_node_ = nodes_.rbegin()->first;
  }
  next_id_ = state.next_node_id;
  next_submap_id_ = state.next_submap_id;
  resumed_ = !nodes_.empty();
  publish();
}

bool SlamBackEnd::add_node(NodeJob job) {
  std::unique_lock lock(mutex_);
  if (finished_) throw std::logic_error("SlamBackEnd::add_node after finish()");
  if (job.id != next_id_) {
    throw std::invalid_argument("SlamBackEnd::add_node: node " + std::to_string(job.id) +
                                " out of order (next is " + std::to_string(next_id_) + ")");
  }
  const auto capacity = static_cast<std::size_t>(config_.back_end.queue_capacity);
  if (queue_.size() >= capacity && !job.finished) {
    ++refused_;
    return false;
  }
  ++next_id_;
  for (int id = job.submap_first; id >= 0 && id < job.submap_first + job.submap_count; ++id) {
    next_submap_id_ = std::max(next_submap_id_, id + 1);
  }
  queue_.push_back({std::move(job), Clock::now()});
  max_waiting_ = std::max(max_waiting_, queue_.size());
  lock.unlock();
  wake_.notify_one();
  return true;
}

void SlamBackEnd::finish() {
  {
    std::lock_guard lock(mutex_);
    if (finished_) throw std::logic_error("SlamBackEnd::finish called twice");
    finished_ = true;
    closing_ = true;
  }
  const auto t0 = Clock::now();
  wake_.notify_all();
  worker_.join();
  if (stats_.error.empty()) {
    try {
      closing_final_ = true;
      optimise(std::numeric_limits<std::int64_t>::min(), false);
    } catch (const std::exception& e) {
      stats_.error = std::string("final optimisation: ") + e.what();
    }
  }
  stats_.wait_seconds = seconds_since(t0);
  for (const auto& [id, s] : submaps_) {
    for (const Candidate& c : s.candidates) stats_.rejected += c.added ? 0 : 1;  // unconfirmed
  }
  for (std::size_t e = 0; e < graph_.edge_count(); ++e) {
    if (graph_.edges()[e].kind == EdgeKind::kLoopClosure &&
        graph_.robust_weight(e, options_) < 0.5)
      ++stats_.down_weighted;
  }
  count_graph();
  publish();
}

void SlamBackEnd::wait_idle() {
  std::unique_lock lock(mutex_);
  drained_.wait(lock, [this] { return (queue_.empty() && !busy_) || !worker_.joinable(); });
}

std::shared_ptr<const BackEndSnapshot> SlamBackEnd::snapshot() const {
  std::lock_guard lock(published_mutex_);
  return published_;
}

BackEndLag SlamBackEnd::lag() const {
  std::lock_guard lock(mutex_);
  BackEndLag lag;
  lag.nodes_waiting = queue_.size() + (busy_ ? 1 : 0);
  if (busy_) {
    lag.seconds_behind = seconds_since(busy_since_);
  } else if (!queue_.empty()) {
    lag.seconds_behind = seconds_since(queue_.front().at);
  }
  return lag;
}

std::optional<std::pair<std::int64_t, Pose2D>> SlamBackEnd::forward(std::int64_t node) const {
  std::lock_guard lock(published_mutex_);
  const auto it = forwards_.find(node);
  if (it == forwards_.end()) return std::nullopt;
  return it->second;
}

BackEndStats SlamBackEnd::stats() const {
  BackEndStats s;
  {
    std::lock_guard lock(published_mutex_);
    s = published_stats_;
  }
  std::lock_guard lock(mutex_);
  s.nodes_refused = refused_;
  s.max_nodes_waiting = max_waiting_;
  return s;
}

std::size_t SlamBackEnd::memory_bytes() const { return memory_bytes_.load(); }

void SlamBackEnd::run() {
  for (;;) {
    NodeJob job;
    {
      std::unique_lock lock(mutex_);
      drained_.notify_all();
      wake_.wait(lock, [this] { return closing_ || !queue_.empty(); });
      if (abort_ || queue_.empty()) {
        busy_ = false;
        drained_.notify_all();
        return;  // abandoned, or closing and drained
      }
      job = std::move(queue_.front().job);
      busy_since_ = queue_.front().at;
      queue_.pop_front();
      busy_ = true;
    }
    const auto t0 = Clock::now();
    const double behind = seconds_since(busy_since_);
    if (stats_.error.empty()) {
      try {
        process(job);
      } catch (const std::exception& e) {
        // The graph may be half updated: from here on the published poses stay as they were.
        stats_.error = "back end stopped at node " + std::to_string(job.id) + ": " + e.what();
      }
    }
    stats_.worker_seconds += seconds_since(t0);
    ++stats_.nodes_received;
    stats_.max_seconds_behind = std::max(stats_.max_seconds_behind, behind);
    {
      std::lock_guard lock(published_mutex_);
      published_stats_ = stats_;
    }
    {
      std::lock_guard lock(mutex_);
      busy_ = false;
    }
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

void SlamBackEnd::process(NodeJob& job) {
  const std::int64_t id = job.id;
  const PoseGraphConfig& pg = config_.pose_graph;
  NodeRecord rec;
  rec.stamp = job.stamp;
  rec.front_end = job.pose;
  rec.robot_points = job.robot_points ? std::move(job.robot_points)
                                      : std::make_shared<const PointScan>();
  rec.graph = graph_.add_node((correction_ * job.pose).normalized());
  if (nodes_.empty()) graph_.set_fixed(rec.graph);  // the gauge: the first node stays put
  const auto prev = nodes_.empty() ? nodes_.end() : std::prev(nodes_.end());
  if (prev != nodes_.end()) {
    // A hop shorter than a node's distance (a turn on the spot, a creep) is measured better; by
    // the odometry's travel too, which a match lagging in a corridor understates.
    const double hop =
        std::max(distance(prev->second.front_end, job.pose), job.odometry_travel_m);
    const double node_m = config_.nodes.min_translation_m;
    const double fe_sigma = std::max(
        pg.front_end_min_translation_sigma_m,
        pg.front_end_translation_sigma_m * (node_m > 0.0 ? std::min(1.0, hop / node_m) : 1.0));
    // The first edge of a resumed run ties it loosely to where the last run ended: the robot
    // may have been moved in between, and its closures into the old submaps will say where.
    const Eigen::Matrix3d info =
        resumed_ ? diagonal_information(pg.submap_translation_sigma_m, pg.submap_rotation_sigma_rad)
                 : diagonal_information(fe_sigma, pg.front_end_rotation_sigma_rad);
    graph_.add_edge({prev->second.graph, rec.graph,
                     (prev->second.front_end.inverse() * job.pose).normalized(), info,
                     EdgeKind::kFrontEnd, false});
    travel_since_closure_ += distance(prev->second.front_end, job.pose);
    resumed_ = false;
  }
  const Eigen::Matrix3d in_submap =
      diagonal_information(pg.submap_translation_sigma_m, pg.submap_rotation_sigma_rad);
  for (int sid = job.submap_first; sid >= 0 && sid < job.submap_first + job.submap_count; ++sid) {
    SubmapRecord& s = submaps_[sid];
    if (s.graph < 0) {
      s.anchor = job.pose;
      s.first_node = id;
      s.graph = graph_.add_node((correction_ * job.pose).normalized());
    }
    s.last_node = id;
    s.nodes.push_back(id);
    rec.submaps.push_back(sid);
    graph_.add_edge({s.graph, rec.graph, (s.anchor.inverse() * job.pose).normalized(), in_submap,
                     EdgeKind::kSubmap, false});
  }
  nodes_.emplace(id, std::move(rec));
  last_node_ = id;
  int finished = -1;
  if (job.finished) {
    auto it = submaps_.find(job.finished_id);
    if (it != submaps_.end() && !it->second.frozen) {
      it->second.centre = job.finished->centre();
      it->second.coverage = coverage_points(*job.finished, config_.trimming.cell_m);
      it->second.frozen = std::make_unique<FrozenSubmap>(std::move(job.finished));
      finished = job.finished_id;
    }
  }
  const LoopClosureConfig& lc = config_.loop_closure;
  if (lc.enabled) {
    if (finished >= 0) search_older_nodes(finished);
    if (id % lc.node_stride == 0) search_loops(id);
  }
  if (finished >= 0 && config_.trimming.enabled) trim();
  // Periodically; and at once when a loop's first closures arrive (far from those already in
  // the correction), so that the next searches, in the small window, start from the correction
  // they bring.
  ++nodes_since_optimisation_;
  const bool new_loop =
      last_closure_node_ > corrected_closure_node_ &&
      (corrected_closure_node_ < 0 ||
       last_closure_node_ - corrected_closure_node_ > lc.recent_closure_nodes);
  // A loop's first closures free the nodes since the last closure before them (the drift they
  // correct accrued there: a long loop, all of it); the periodic ones the recent window.
  const std::int64_t window_start = last_node_ - pg.local_window_nodes;
  if (new_loop) {
    optimise(std::min(window_start, corrected_closure_node_ < 0
                                        ? std::numeric_limits<std::int64_t>::min()
                                        : corrected_closure_node_ - pg.local_window_nodes),
             true);
  } else if (nodes_since_optimisation_ >= pg.optimize_every_nodes) {
    optimise(window_start, false);
  }
  std::size_t bytes = 0;
  for (const auto& [sid, s] : submaps_) {
    if (s.frozen) bytes += s.frozen->memory_bytes();
    bytes += s.coverage.capacity() * sizeof(Eigen::Vector2f) + s.nodes.capacity() * 8;
  }
  for (const auto& [nid, n] : nodes_) bytes += n.robot_points->capacity() * sizeof(Eigen::Vector2d);
  memory_bytes_.store(bytes);
  count_graph();
}

void SlamBackEnd::count_graph() {
  stats_.nodes = graph_.node_count();
  stats_.edges = graph_.edge_count();
  stats_.submaps = submaps_.size();
}

std::pair<double, double> SlamBackEnd::window() const {
  const LoopClosureConfig& lc = config_.loop_closure;
  return {std::min(lc.max_linear_window_m,
                   lc.linear_window_m + lc.drift_translation_per_m * travel_since_closure_),
          std::min(lc.max_angular_window_rad,
                   lc.angular_window_rad + lc.drift_rotation_per_m * travel_since_closure_)};
}

Pose2D SlamBackEnd::corrected_centre(const SubmapRecord& s) const {
  const Pose2D in_fe{s.centre.x(), s.centre.y(), 0.0};
  return graph_.pose(s.graph) * (s.anchor.inverse() * in_fe);
}

void SlamBackEnd::search_loops(std::int64_t node) {
  const LoopClosureConfig& lc = config_.loop_closure;
  const auto [linear, angular] = window();
  const Pose2D corrected = graph_.pose(nodes_.at(node).graph);
  // Over the budget, the submaps of earlier passes first, the nearest first: the recent ones are
  // tied to the node by the front end's chain already, the old ones only by closures.
  const std::int64_t recent = 2 * static_cast<std::int64_t>(config_.submaps.nodes_per_submap);
  std::vector<std::tuple<bool, double, int>> near;  // (recent, distance, submap)
  for (const auto& [sid, s] : submaps_) {
    if (!s.frozen || s.last_node > node - lc.min_node_separation) continue;
    if (s.first_node <= node && node <= s.last_node) continue;  // its own submap
    const Pose2D c = corrected_centre(s);
    const double d = distance(c, corrected);
    if (d > lc.max_distance_m + linear) continue;
    near.emplace_back(s.last_node > node - recent, d, sid);
  }
  std::sort(near.begin(), near.end());
  // A node soon after an accepted closure is linked to the map already and searches in the small
  // window; its budget may differ (by default it is the same: each such search is cheap).
  const bool linked = last_closure_node_ >= 0 && node - last_closure_node_ <= lc.recent_closure_nodes;
  const auto budget = static_cast<std::size_t>(linked ? lc.max_submaps_per_linked_node
                                                      : lc.max_submaps_per_node);
  if (near.size() > budget) {
    stats_.budget_skips += near.size() - budget;
    near.resize(budget);
  }
  for (const auto& [is_recent, d, sid] : near) try_closure(sid, node, linear, angular);
}

void SlamBackEnd::search_older_nodes(int submap) {
  // A submap just finished: the nodes before it that pass by it are closures too, in the other
  // direction in time (as Cartographer matches every finished submap against the old nodes).
  const LoopClosureConfig& lc = config_.loop_closure;
  const SubmapRecord& s = submaps_.at(submap);
  const auto [linear, angular] = window();
  const Pose2D centre = corrected_centre(s);
  std::vector<std::int64_t> near;
  for (const auto& [id, n] : nodes_) {
    if (id > s.first_node - lc.min_node_separation || id >= s.first_node) break;
    if (id % lc.node_stride != 0) continue;
    if (distance(graph_.pose(n.graph), centre) <= lc.max_distance_m + linear) near.push_back(id);
  }
  // Over the budget: the nearest first, the rest counted. A submap made while its nodes were
  // linked to the map (a closure among the last recent_closure_nodes) needs fewer links back.
  const bool linked =
      last_closure_node_ >= 0 && s.last_node - last_closure_node_ <= lc.recent_closure_nodes;
  const auto budget = static_cast<std::size_t>(linked ? lc.max_older_searches_linked
                                                      : lc.max_older_searches);
  if (near.size() > budget) {
    std::stable_sort(near.begin(), near.end(), [&](std::int64_t a, std::int64_t b) {
      return distance(graph_.pose(nodes_.at(a).graph), centre) <
             distance(graph_.pose(nodes_.at(b).graph), centre);
    });
    stats_.budget_skips += near.size() - budget;
    near.resize(budget);
    std::sort(near.begin(), near.end());  // in time order, so that agreeing closures meet
  }
  for (std::int64_t id : near) try_closure(submap, id, linear, angular);
}

void SlamBackEnd::try_closure(int sid, std::int64_t node, double linear, double angular) {
  const LoopClosureConfig& lc = config_.loop_closure;
  SubmapRecord& s = submaps_.at(sid);
  const NodeRecord& n = nodes_.at(node);
  if (n.robot_points->empty()) return;
  const Pose2D corrected = graph_.pose(n.graph);
  // The submap in the corrected frame: its node's pose stands for its anchor.
  const Pose2D to_submap_frame = s.anchor * graph_.pose(s.graph).inverse();
  const auto t0 = Clock::now();
  // The newer of the node and the submap soon after an accepted closure: the correction
  // between them is fresh, the small window holds the error.
  const std::int64_t newer = std::max(node, s.last_node);
  const bool recent = last_closure_node_ >= 0 && newer >= last_closure_node_ &&
                      newer - last_closure_node_ <= lc.recent_closure_nodes;
  if (recent) {
    linear = lc.recent_linear_window_m;
    angular = lc.recent_angular_window_rad;
  } else if (linear > lc.linear_window_m || angular > lc.angular_window_rad) {
    ++stats_.wide_searches;
  }
  const LoopClosureMatch m = search_.match(*s.frozen, *n.robot_points,
                                           (to_submap_frame * corrected).normalized(), linear,
                                           angular);
  stats_.search_seconds += seconds_since(t0);
  ++stats_.searches;
  stats_.search_evaluations += m.evaluated;
  if (m.verdict == LoopVerdict::kFailed || m.verdict == LoopVerdict::kLowScore) return;
  ++stats_.found;
  if (m.verdict != LoopVerdict::kAccepted) {
    ++stats_.rejected;
    return;
  }
  // Kept once recent closures into the same submap agree with it; one that leaves the window
  // unconfirmed is rejected.
  std::erase_if(s.candidates, [&](const Candidate& p) {
    const bool old = std::abs(p.node - node) > lc.consistency_nodes;
    if (old && !p.added) ++stats_.rejected;
    return old;
  });
  // The edge is in the anchor's frame: H (of the world-frame pose) rotated into it.
  const double ca = std::cos(s.anchor.theta), sa = std::sin(s.anchor.theta);
  Eigen::Matrix3d to_anchor = Eigen::Matrix3d::Identity();
  to_anchor.topLeftCorner<2, 2>() << ca, -sa, sa, ca;
  Candidate c{node, m.pose, to_anchor.transpose() * loop_information(m.hessian) * to_anchor,
              false};
  auto agrees = [&](const Candidate& p) {
    const Pose2D by_loops = p.pose.inverse() * c.pose;
    const Pose2D by_front_end = nodes_.at(p.node).front_end.inverse() * n.front_end;
    const Pose2D e = by_front_end.inverse() * by_loops;
    return std::hypot(e.x, e.y) <= lc.consistency_translation_m &&
           std::abs(normalize_angle(e.theta)) <= lc.consistency_rotation_rad;
  };
  int agreeing = 0;
  double spread = 0.0;  // the farthest agreeing node from this one, by the front end
  for (const Candidate& p : s.candidates) {
    if (!agrees(p)) continue;
    ++agreeing;
    const Pose2D& q = nodes_.at(p.node).front_end;
    spread = std::max(spread, std::hypot(q.x - n.front_end.x, q.y - n.front_end.y));
  }
  if (agreeing + 1 >= lc.consistent_closures &&
      (lc.consistent_closures <= 1 || spread >= lc.consistency_min_spread_m)) {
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
  try {
    graph_.add_edge({s.graph, nodes_.at(c.node).graph, (s.anchor.inverse() * c.pose).normalized(),
                     c.information, EdgeKind::kLoopClosure, true});
  } catch (const std::invalid_argument&) {
    ++stats_.rejected;  // e.g. a condition number past the graph's limit
    return;
  }
  ++stats_.accepted;
  last_closure_node_ = std::max(last_closure_node_, c.node);
  travel_since_closure_ = 0.0;
}

void SlamBackEnd::trim() {
  std::vector<TrimmerSubmap> finished;
  for (const auto& [sid, s] : submaps_) {
    if (!s.frozen) continue;
    finished.push_back({sid, (graph_.pose(s.graph) * s.anchor.inverse()).normalized(),
                        &s.coverage});
  }
  const std::vector<int> dead_submaps = submaps_to_trim(finished, config_.trimming);
  if (dead_submaps.empty()) return;
  std::vector<int> dead_vertices;
  for (int sid : dead_submaps) {
    dead_vertices.push_back(submaps_.at(sid).graph);
    submaps_.erase(sid);
  }
  // The nodes no live submap holds go with them. Each hangs from the live node nearest to it
  // in the map from now on, at the pose the graph gives it now: a newer pass through the same
  // place, which the graph keeps aligned with the map there (a neighbour in time may be a whole
  // loop away, and its small corrections would swing the trimmed scans far).
  std::vector<std::int64_t> dead_nodes;
  std::vector<std::int64_t> live;
  for (const auto& [id, n] : nodes_) {
    const bool held = std::any_of(n.submaps.begin(), n.submaps.end(),
                                  [&](int sid) { return submaps_.count(sid) > 0; });
    if (!held && id != last_node_) {
      dead_nodes.push_back(id);
    } else {
      live.push_back(id);
    }
  }
  std::vector<std::pair<std::int64_t, std::int64_t>> bridges;
  {
    std::lock_guard lock(published_mutex_);
    for (std::int64_t id : dead_nodes) {
      const Pose2D p = graph_.pose(nodes_.at(id).graph);
      std::int64_t best = live.front();
      double best_d = INFINITY;
      for (std::int64_t l : live) {
        const Pose2D q = graph_.pose(nodes_.at(l).graph);
        const double d = distance(p, q) + std::abs(normalize_angle(p.theta - q.theta));
        if (d < best_d) {
          best_d = d;
          best = l;
        }
      }
      forwards_[id] = {best, (graph_.pose(nodes_.at(best).graph).inverse() * p).normalized()};
    }
    // Runs of consecutive dead nodes between two live ones: bridged below.
    std::size_t k = 0;
    while (k < dead_nodes.size()) {
      std::size_t end = k;
      while (end + 1 < dead_nodes.size() &&
             std::next(nodes_.find(dead_nodes[end]))->first == dead_nodes[end + 1])
        ++end;
      const auto first = nodes_.find(dead_nodes[k]);
      const auto after = std::next(nodes_.find(dead_nodes[end]));
      if (first != nodes_.begin() && after != nodes_.end())
        bridges.emplace_back(std::prev(first)->first, after->first);
      k = end + 1;
    }
  }
  const PoseGraphConfig& pg = config_.pose_graph;
  // The front end's chain through a dead run becomes one edge at today's relative pose, its
  // covariance the run's.
  for (const auto& [a, b] : bridges) {
    const NodeRecord& na = nodes_.at(a);
    const NodeRecord& nb = nodes_.at(b);
    const double hops = static_cast<double>(b - a);
    graph_.add_edge({na.graph, nb.graph, graph_.pose(na.graph).inverse() * graph_.pose(nb.graph),
                     diagonal_information(pg.front_end_translation_sigma_m * std::sqrt(hops),
                                          pg.front_end_rotation_sigma_rad * std::sqrt(hops)),
                     EdgeKind::kFrontEnd, false});
  }
  for (std::int64_t id : dead_nodes) {
    dead_vertices.push_back(nodes_.at(id).graph);
    nodes_.erase(id);
  }
  const std::vector<int> renumber = graph_.remove_nodes(dead_vertices);
  for (auto& [id, n] : nodes_) n.graph = renumber[static_cast<std::size_t>(n.graph)];
  for (auto& [sid, s] : submaps_) {
    s.graph = renumber[static_cast<std::size_t>(s.graph)];
    std::erase_if(s.nodes, [&](std::int64_t id) { return nodes_.count(id) == 0; });
    std::erase_if(s.candidates, [&](const Candidate& c) { return nodes_.count(c.node) == 0; });
  }
  // The gauge: the oldest live node.
  if (!nodes_.empty()) graph_.set_fixed(nodes_.begin()->second.graph);
  stats_.trimmed_submaps += dead_submaps.size();
  stats_.trimmed_nodes += dead_nodes.size();
  const int every = config_.trimming.release_memory_every;
  if (every > 0 && ++trims_since_release_ >= every) {  // (a trim that dropped nothing returned)
    trims_since_release_ = 0;
#if defined(__GLIBC__)
    malloc_trim(0);
#endif
  }
}

void SlamBackEnd::optimise(std::int64_t from, bool loop) {
  const PoseGraphConfig& pg = config_.pose_graph;
  if (loop) {
    // A loop's first closures may be metres from where the drift put them: under the robust
    // loss they would barely pull (Cauchy's pull fades with the error). Checked as they are
    // (agreeing, unambiguous), they first pull as plain least squares, and the solve with the
    // loss after it weighs them where they fit. Unless that bends the front end's chain past
    // its sigmas somewhere (a drift spreads over the loop, a wrong closure breaks it at one
    // place): then the poses go back, and the robust solve alone decides.
    std::vector<Pose2D> before(graph_.node_count());
    for (std::size_t i = 0; i < before.size(); ++i) before[i] = graph_.pose(static_cast<int>(i));
    PoseGraphOptions trusting = options_;
    trusting.robust_loss_scale = 1e12;
    std::swap(options_, trusting);
    solve_from(from);
    std::swap(options_, trusting);
    bool broken = false;
    for (std::size_t e = 0; e < graph_.edge_count() && !broken; ++e) {
      const PoseGraphEdge& edge = graph_.edges()[e];
      broken = edge.kind == EdgeKind::kFrontEnd && graph_.squared_error(e) > pg.global_strain;
    }
    if (broken) {
      ++stats_.trusted_solves_undone;
      for (std::size_t i = 0; i < before.size(); ++i) graph_.set_pose(static_cast<int>(i), before[i]);
    }
  }
  solve_from(from);
  corrected_closure_node_ = last_closure_node_;  // now in the correction
  nodes_since_optimisation_ = 0;
  if (!nodes_.empty()) {
    const NodeRecord& last = nodes_.rbegin()->second;
    correction_ = (graph_.pose(last.graph) * last.front_end.inverse()).normalized();
  }
  publish();
}

void SlamBackEnd::solve_from(std::int64_t from) {
  const PoseGraphConfig& pg = config_.pose_graph;
  // The nodes after `from` and the submaps they are in are freed, the rest held. Where the freed
  // part meets the held one under strain, the correction wants to go further back: the part
  // freed doubles until it does not, or is the whole graph.
  for (;;) {
    if (nodes_.empty() || from < nodes_.begin()->first) {
      const PoseGraphSolveSummary summary = graph_.optimise(options_);
      ++stats_.optimisations;
      ++stats_.global_optimisations;
      stats_.optimised_nodes += graph_.node_count();
      stats_.optimisation_seconds += summary.seconds;
      if (closing_final_) stats_.final_optimisation_seconds = summary.seconds;
      break;
    }
    std::vector<int> free;
    std::vector<char> is_free(graph_.node_count(), 0);
    for (auto it = nodes_.upper_bound(from); it != nodes_.end(); ++it) {
      free.push_back(it->second.graph);
    }
    for (const auto& [sid, s] : submaps_) {
      if (s.last_node > from) free.push_back(s.graph);
    }
    for (int f : free) is_free[static_cast<std::size_t>(f)] = 1;
    const PoseGraphSolveSummary summary = graph_.optimise(options_, free);
    ++stats_.optimisations;
    stats_.optimisation_seconds += summary.seconds;
    stats_.largest_optimisation_nodes = std::max(stats_.largest_optimisation_nodes, free.size());
    stats_.optimised_nodes += free.size();
    bool strained = false;
    for (int f : free) {
      for (int e : graph_.edges_of(f)) {
        const PoseGraphEdge& edge = graph_.edges()[static_cast<std::size_t>(e)];
        const int other = edge.from == f ? edge.to : edge.from;
        if (edge.robust || is_free[static_cast<std::size_t>(other)]) continue;
        strained = strained || graph_.squared_error(static_cast<std::size_t>(e)) > pg.global_strain;
      }
    }
    if (!strained) break;
    ++stats_.widened_optimisations;
    from = last_node_ - 2 * (last_node_ - from);
  }
}

void SlamBackEnd::publish() {
  auto snap = std::make_shared<BackEndSnapshot>();
  snap->correction = correction_;
  snap->last_node = last_node_;
  snap->nodes.reserve(nodes_.size());
  for (const auto& [id, n] : nodes_) snap->nodes.push_back({id, graph_.pose(n.graph), n.robot_points});
  std::lock_guard lock(published_mutex_);
  published_ = std::move(snap);
  published_stats_ = stats_;
}

SlamState SlamBackEnd::state(
    const std::vector<std::pair<int, std::shared_ptr<const Submap>>>& active) {
  std::unique_lock lock(mutex_);
  drained_.wait(lock, [this] { return (queue_.empty() && !busy_) || !worker_.joinable(); });
  // The worker waits for the next job while this holds the lock: its state is ours to read.
  SlamState st;
  st.config = config_;
  std::vector<int> vertex_of(graph_.node_count(), -1);
  for (const auto& [id, n] : nodes_) {
    vertex_of[static_cast<std::size_t>(n.graph)] = static_cast<int>(st.nodes.size());
    st.nodes.push_back({id, n.stamp, graph_.pose(n.graph), *n.robot_points, n.submaps});
  }
  for (const auto& [sid, s] : submaps_) {
    std::shared_ptr<const Submap> grid;
    if (s.frozen) {
      grid = s.frozen->shared();
    } else {
      for (const auto& [aid, a] : active) {
        if (aid == sid) grid = a;
      }
    }
    if (!grid || grid->empty()) continue;
    vertex_of[static_cast<std::size_t>(s.graph)] =
        static_cast<int>(st.nodes.size() + st.submaps.size());
    SlamState::Submap out;
    out.id = sid;
    out.pose = graph_.pose(s.graph);
    out.anchor = s.anchor;
    out.first_node = s.first_node;
    out.last_node = s.last_node;
    out.scans = grid->scans();
    out.origin = grid->origin();
    out.width = grid->width();
    out.height = grid->height();
    out.cells = grid->cells();
    st.submaps.push_back(std::move(out));
  }
  for (const PoseGraphEdge& e : graph_.edges()) {
    const int a = vertex_of[static_cast<std::size_t>(e.from)];
    const int b = vertex_of[static_cast<std::size_t>(e.to)];
    if (a < 0 || b < 0) continue;  // an edge of an empty active submap
    st.edges.push_back({a, b, e.relative, e.information, e.kind, e.robust});
  }
  st.next_node_id = next_id_;
  st.next_submap_id = next_submap_id_;
  return st;
}

}  // namespace nlocsm::slam
