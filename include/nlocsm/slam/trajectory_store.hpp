#pragma once
// One record per scan a SLAM session was given: its stamp and its pose relative to the node it
// hangs from (the nearer in the front end's frame of the nodes before and after it), so that
// the optimised trajectory has a pose for every scan, whether it became a node or not. 24 bytes
// a scan, in chunks (no reallocation of the whole as it grows). No I/O, not thread-safe.

#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <optional>
#include <vector>

#include "nlocsm/pose2d.hpp"

namespace nlocsm::slam {

class TrajectoryStore {
 public:
  /// A scan at the front end's `pose`; `node`: the id it became, or nothing.
  void add(double stamp, const Pose2D& pose, std::optional<std::int64_t> node);
  std::size_t size() const { return records_.size(); }
  double stamp(std::size_t k) const { return records_[k].stamp; }
  /// The node scan k hangs from (-1: none yet, the pose is the front end's) and its pose in
  /// that node's front-end frame.
  std::int64_t anchor(std::size_t k) const { return records_[k].anchor; }
  Pose2D relative(std::size_t k) const;
  /// Every scan's pose, given each node's: `node_pose(id)` (never called with -1).
  std::vector<Pose2D> poses(const std::function<Pose2D(std::int64_t)>& node_pose) const;
  std::size_t memory_bytes() const { return records_.size() * sizeof(Record); }

 private:
  struct Record {
    double stamp;
    std::int32_t anchor;
    float x, y, theta;
  };
  struct Pending {  ///< a scan after the last node, which the next node may be nearer to
    std::size_t index;
    Pose2D pose;
  };
  static Record make(double stamp, std::int64_t anchor, const Pose2D& relative);

  std::deque<Record> records_;
  std::vector<Pending> pending_;
  bool have_node_ = false;
  std::int64_t node_ = -1;
  Pose2D node_pose_;
};

}  // namespace nlocsm::slam
