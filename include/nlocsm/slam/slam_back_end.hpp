#pragma once
// The SLAM back end: a pose graph of the front end's nodes and submaps, loop closures searched
// in finished submaps, optimised with Ceres, all on one worker thread so that the front end
// never waits for it. Its cost follows the area mapped: finished submaps that newer ones cover
// are trimmed with the nodes only they held (SubmapTrimmer), the searches have a budget, and the
// periodic optimisations free only the recent part of the graph.
//
// Determinism: the front end only queues what it produced (its pose of each node, the node's
// points, the submaps it went into, a submap it finished); the worker takes the queue in order
// and every search, trim and optimisation reads only the queued data and the worker's own state.
// The result is therefore the same for a given input and config however the two threads are
// scheduled, as long as the queue never fills (a full queue refuses nodes; stats say so).

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <unordered_map>
#include <vector>

#include "nlocsm/point_scan.hpp"
#include "nlocsm/pose2d.hpp"
#include "nlocsm/slam/loop_closure_search.hpp"
#include "nlocsm/slam/pose_graph.hpp"
#include "nlocsm/slam/slam_config.hpp"
#include "nlocsm/slam/slam_state.hpp"
#include "nlocsm/slam/submap.hpp"

namespace nlocsm::slam {

/// One graph node as the front end made it.
struct NodeJob {
  std::int64_t id = 0;  ///< 0, 1, ... in the order of the scans (a resumed run continues)
  double stamp = 0.0;
  Pose2D pose;  ///< the front end's robot pose
  std::shared_ptr<const PointScan> robot_points;
  /// The submaps it went into: ids submap_first .. submap_first + submap_count - 1.
  int submap_first = -1;
  int submap_count = 0;
  /// A submap it finished.
  std::shared_ptr<const Submap> finished;
  int finished_id = -1;
  /// The odometry's translation since the previous node (ScanResult::odometry_travel_m; 0 without
  /// odometry): a front-end edge shorter than a node's distance by it and by the poses is
  /// tightened.
  double odometry_travel_m = 0.0;
};

struct BackEndLag {
  std::size_t nodes_waiting = 0;  ///< queued, not yet processed
  double seconds_behind = 0.0;    ///< how long the oldest of them has waited (wall clock)
};

/// What the worker publishes after each optimisation.
struct BackEndSnapshot {
  /// corrected = correction * front end's pose, for the newest node processed (and after it).
  Pose2D correction;
  std::int64_t last_node = -1;  ///< the newest node processed when it was taken
  struct Node {
    std::int64_t id = 0;
    Pose2D pose;  ///< optimised
    std::shared_ptr<const PointScan> robot_points;
  };
  std::vector<Node> nodes;  ///< live nodes by id
};

struct BackEndStats {
  std::size_t nodes_received = 0;
  std::size_t nodes_refused = 0;  ///< the queue was full: left as tracked scans
  std::size_t searches = 0;       ///< node-submap pairs searched
  std::size_t search_evaluations = 0;  ///< bounds and scores the searches computed, all told
  std::size_t found = 0;          ///< searches whose refined pose reached the score threshold
  std::size_t accepted = 0;       ///< found, passed the checks and confirmed: loop-closure edges
  /// Found but refused: degenerate, Gauss-Newton moved far, never confirmed by two more
  /// closures that agree with it, or an information matrix the graph cannot take.
  std::size_t rejected = 0;
  std::size_t wide_searches = 0;  ///< searches in a window the drift had widened past the base
  std::size_t budget_skips = 0;   ///< pairs not searched: over a node's or a submap's budget
  /// Accepted closures that the robust loss weighs below 0.5 after the final optimisation.
  std::size_t down_weighted = 0;
  int optimisations = 0;         ///< all, the final one included
  int global_optimisations = 0;  ///< of them, with every node free
  int widened_optimisations = 0;  ///< local ones strained at their edge, solved again wider
  /// A loop's first closures solved without the robust loss bent the front end's chain past
  /// global_strain somewhere: undone, the robust solve alone kept.
  int trusted_solves_undone = 0;
  double optimisation_seconds = 0.0;
  double final_optimisation_seconds = 0.0;
  std::size_t largest_optimisation_nodes = 0;  ///< free nodes of the largest periodic one
  std::size_t optimised_nodes = 0;  ///< free nodes summed over the optimisations (their work)
  double search_seconds = 0.0;  ///< loop-closure matching
  double worker_seconds = 0.0;  ///< the worker's busy time (graph building included)
  /// How long finish() waited for the worker's queue and the final optimisation.
  double wait_seconds = 0.0;
  std::size_t trimmed_submaps = 0;
  std::size_t trimmed_nodes = 0;
  std::size_t max_nodes_waiting = 0;
  double max_seconds_behind = 0.0;
  std::size_t nodes = 0;    ///< graph nodes (scans and submaps) at the end
  std::size_t edges = 0;
  std::size_t submaps = 0;  ///< live submaps at the end
  /// Empty, or why the worker stopped (an exception): the trajectory is then the front end's
  /// with the last correction.
  std::string error;
};

class SlamBackEnd {
 public:
  /// Throws std::invalid_argument on a bad config. Starts the worker. `restored`: a saved
  /// graph to continue (its nodes, submaps and edges; the next node's id follows its last).
  explicit SlamBackEnd(const SlamConfig& config, const SlamState* restored = nullptr);
  ~SlamBackEnd();
  SlamBackEnd(const SlamBackEnd&) = delete;
  SlamBackEnd& operator=(const SlamBackEnd&) = delete;

  /// Queues a node; never waits. Returns false when the queue is full and the node was not
  /// taken (a node that finished a submap is always taken: the submap must reach the graph).
  bool add_node(NodeJob job);
  /// Waits for the queue, optimises every node a last time. Call once; add_node throws after.
  void finish();
  bool finished() const { return finished_; }

  /// Waits until every queued node has been processed.
  void wait_idle();
  /// The latest published poses and correction (never null).
  std::shared_ptr<const BackEndSnapshot> snapshot() const;
  BackEndLag lag() const;
  /// For a trimmed node: the neighbour its scans hang from now and its pose in that node's
  /// frame (the neighbour may have been trimmed in turn: follow again). Nothing for a node that
  /// was not trimmed. Thread-safe.
  std::optional<std::pair<std::int64_t, Pose2D>> forward(std::int64_t node) const;
  /// A copy of the stats so far (complete after finish()).
  BackEndStats stats() const;
  /// Waits for the queue, then copies the graph, the live nodes and the finished submaps.
  /// `active`: the front end's unfinished submaps (ids in order), saved as finished ones.
  SlamState state(const std::vector<std::pair<int, std::shared_ptr<const Submap>>>& active);
  /// Bytes of the worker's submaps, bounds and node points.
  std::size_t memory_bytes() const;
  /// The id the next node must have.
  std::int64_t next_node_id() const { return next_id_; }
  int next_submap_id() const { return next_submap_id_; }

 private:
  /// A closure that passed the checks, waiting for others that agree.
  struct Candidate {
    std::int64_t node = 0;
    Pose2D pose;  ///< the node's robot pose in the submap's frame
    Eigen::Matrix3d information = Eigen::Matrix3d::Identity();
    bool added = false;
  };
  struct NodeRecord {
    int graph = -1;  ///< index in graph_
    double stamp = 0.0;
    Pose2D front_end;  ///< the front end's pose
    std::shared_ptr<const PointScan> robot_points;
    std::vector<int> submaps;  ///< ids it went into
  };
  struct SubmapRecord {
    int graph = -1;
    Pose2D anchor;  ///< the front end's pose of its first node: the submap's frame
    std::int64_t first_node = -1, last_node = -1;
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();  ///< in the front end's frame
    std::unique_ptr<FrozenSubmap> frozen;
    std::vector<Candidate> candidates;  ///< of the last consistency_nodes nodes
    std::vector<std::int64_t> nodes;    ///< that went into it
    std::vector<Eigen::Vector2f> coverage;  ///< for the trimmer, once finished
  };

  void run();
  void process(NodeJob& job);
  void restore(const SlamState& state);
  /// The search window for a node: the base grown by the drift since the last closure.
  std::pair<double, double> window() const;
  /// Closures of `node` into the finished submaps near it.
  void search_loops(std::int64_t node);
  /// Closures of the nodes before a just finished submap into it.
  void search_older_nodes(int submap);
  void try_closure(int submap, std::int64_t node, double linear, double angular);
  void add_closure(SubmapRecord& submap, Candidate& c);
  Pose2D corrected_centre(const SubmapRecord& s) const;
  /// Trims the submaps newer ones cover and the nodes only they held.
  void trim();
  /// Frees the nodes after `from` (the lowest id: all of them), and more while strained;
  /// `loop`: a loop's first closures, solved without the robust loss first. Publishes.
  void optimise(std::int64_t from, bool loop);
  void solve_from(std::int64_t from);
  void publish();
  void count_graph();
  static Eigen::Matrix3d diagonal_information(double translation_sigma, double rotation_sigma);
  Eigen::Matrix3d loop_information(const Eigen::Matrix3d& hessian) const;

  SlamConfig config_;
  PoseGraphOptions options_;
  // Worker state.
  PoseGraph graph_;
  LoopClosureSearch search_;
  std::map<std::int64_t, NodeRecord> nodes_;  ///< live nodes by id
  std::map<int, SubmapRecord> submaps_;       ///< live submaps by id
  std::int64_t last_node_ = -1;               ///< the newest node processed
  std::int64_t nodes_since_optimisation_ = 0;
  int trims_since_release_ = 0;  // trims that dropped a submap since the heap was trimmed
  std::int64_t last_closure_node_ = -1;       ///< the newest node with an accepted closure
  std::int64_t corrected_closure_node_ = -1;  ///< ... as of the last optimisation
  double travel_since_closure_ = 0.0;  ///< front end's metres since the last accepted closure
  Pose2D correction_;  ///< corrected = correction_ * front end, from the last optimisation
  bool resumed_ = false;        ///< the next node is the first of a resumed run
  bool closing_final_ = false;  ///< the final optimisation is running
  std::atomic<std::size_t> memory_bytes_{0};
  // Shared with the caller's thread.
  mutable std::mutex published_mutex_;
  std::shared_ptr<const BackEndSnapshot> published_;
  std::unordered_map<std::int64_t, std::pair<std::int64_t, Pose2D>> forwards_;
  BackEndStats stats_;            ///< the worker's (and finish()'s once it has joined)
  BackEndStats published_stats_;  ///< a copy for stats(), under published_mutex_
  // The queue.
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable drained_;
  struct Queued {
    NodeJob job;
    std::chrono::steady_clock::time_point at;
  };
  std::deque<Queued> queue_;
  bool busy_ = false;  ///< the worker holds a job
  std::chrono::steady_clock::time_point busy_since_;  ///< when that job was queued
  std::size_t refused_ = 0;
  std::size_t max_waiting_ = 0;
  bool closing_ = false;
  bool abort_ = false;
  bool finished_ = false;
  std::int64_t next_id_ = 0;
  int next_submap_id_ = 0;
  std::thread worker_;
};

}  // namespace nlocsm::slam
