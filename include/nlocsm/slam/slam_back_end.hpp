#pragma once
// The SLAM back end: a pose graph of the front end's scans and submaps, loop closures searched
// in finished submaps, optimised with Ceres, all on one worker thread so that the front end
// never waits for it.
//
// Determinism: the front end only queues what it produced (its pose of each scan, the scan's
// points, the submaps it went into, a submap it finished); the worker takes the queue in order
// and every search and optimisation reads only the queued data and the worker's own state (the
// graph as the previous jobs left it). The result is therefore the same for a given log and
// config however the two threads are scheduled: nothing depends on how far the front end got
// while the worker was busy. The front end does not read the back end's corrections during the
// run (as Cartographer's local SLAM does not): its submaps stay rigid in its own frame.

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "nlocsm/point_scan.hpp"
#include "nlocsm/pose2d.hpp"
#include "nlocsm/slam/loop_closure_search.hpp"
#include "nlocsm/slam/pose_graph.hpp"
#include "nlocsm/slam/slam_config.hpp"
#include "nlocsm/slam/slam_front_end.hpp"

namespace nlocsm::slam {

struct BackEndStats {
  std::size_t searches = 0;  ///< scan-submap pairs searched
  std::size_t found = 0;     ///< searches whose refined pose reached the score threshold
  std::size_t accepted = 0;  ///< found, passed the checks and confirmed: loop-closure edges
  /// Found but refused: degenerate, Gauss-Newton moved far, never confirmed by two more
  /// closures that agree with it, or an information matrix the graph cannot take.
  std::size_t rejected = 0;
  /// Accepted closures that the robust loss weighs below 0.5 after the final optimisation.
  std::size_t down_weighted = 0;
  int optimisations = 0;  ///< periodic and final
  double optimisation_seconds = 0.0;  ///< all of them
  double final_optimisation_seconds = 0.0;
  double search_seconds = 0.0;  ///< loop-closure matching
  double worker_seconds = 0.0;  ///< the worker's busy time (graph building included)
  /// How long finish() waited for the worker's queue and the final optimisation.
  double wait_seconds = 0.0;
  std::size_t nodes = 0;
  std::size_t edges = 0;
  /// Empty, or why the worker stopped (an exception): the trajectory is then the front end's.
  std::string error;
};

class SlamBackEnd {
 public:
  /// `laser_mount` as the front end's. Throws std::invalid_argument on a bad config. Starts the
  /// worker.
  SlamBackEnd(const SlamConfig& config, const Pose2D& laser_mount);
  ~SlamBackEnd();
  SlamBackEnd(const SlamBackEnd&) = delete;
  SlamBackEnd& operator=(const SlamBackEnd&) = delete;

  /// Every scan, in order: the front end's result and the scan's points (sensor frame).
  void add_scan(const ScanResult& result, const PointScan& sensor_points);
  /// Waits for the queue, optimises a last time and returns the optimised robot pose of every
  /// scan. Call once.
  std::vector<Pose2D> finish();
  /// Complete after finish().
  const BackEndStats& stats() const { return stats_; }
  /// The graph (after finish(); for tests).
  const PoseGraph& graph() const { return graph_; }

 private:
  struct Job {  ///< one scan, as the front end gave it
    Pose2D pose;
    PointScan robot_points;
    int submap_first = -1, submap_count = 0;
    std::shared_ptr<const Submap> finished;
    int finished_id = -1;
  };
  /// A closure that passed the checks, waiting for a second one that agrees.
  struct Candidate {
    int scan = 0;
    int scan_node = 0;
    Pose2D pose;  ///< the scan's robot pose in the submap's frame
    Eigen::Matrix3d information = Eigen::Matrix3d::Identity();
    bool added = false;
  };
  struct SubmapRecord {
    int node = -1;
    Pose2D anchor;  ///< the front end's pose of its first scan: the submap's frame
    int first_scan = -1, last_scan = -1;
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();  ///< in the front end's frame
    std::unique_ptr<FrozenSubmap> frozen;
    std::vector<Candidate> candidates;  ///< of the last consistency_scans scans
    std::vector<int> scans;             ///< that went into it
  };

  void run();
  void process(Job& job);
  /// Closures of `scan` into every finished submap near it.
  void search_loops(int scan);
  /// Closures of the scans before a just finished submap into it.
  void search_older_scans(SubmapRecord& submap);
  void try_closure(SubmapRecord& submap, int scan);
  void add_closure(SubmapRecord& submap, Candidate& c);
  void optimise(bool final);
  static Eigen::Matrix3d diagonal_information(double translation_sigma, double rotation_sigma);
  Eigen::Matrix3d loop_information(const Eigen::Matrix3d& hessian) const;

  SlamConfig config_;
  Pose2D laser_mount_;
  PoseGraphOptions options_;
  // Worker state.
  PoseGraph graph_;
  LoopClosureSearch search_;
  std::vector<int> scan_nodes_;
  std::vector<Pose2D> front_end_poses_;
  std::vector<PointScan> robot_points_;  ///< every scan's, for closures into later submaps
  std::vector<SubmapRecord> submaps_;
  std::vector<std::size_t> loop_edges_;
  std::vector<Pose2D> received_poses_;  ///< the front end's, every scan (kept after an error)
  int last_closure_scan_ = -1;       ///< the newest scan with an accepted closure
  int corrected_closure_scan_ = -1;  ///< ... as of the last optimisation (in correction_)
  Pose2D correction_;  ///< corrected = correction_ * front end, from the last optimisation
  BackEndStats stats_;
  // The queue.
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Job> queue_;
  bool closing_ = false;
  bool abort_ = false;
  bool finished_ = false;
  std::thread worker_;
};

}  // namespace nlocsm::slam
