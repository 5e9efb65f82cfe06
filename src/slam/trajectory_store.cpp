#include "nlocsm/slam/trajectory_store.hpp"

#include <cmath>

namespace nlocsm::slam {
namespace {

/// How far a pose is from a node, for choosing the nearer: a radian counts as a metre.
double separation(const Pose2D& node, const Pose2D& pose) {
  const Pose2D d = node.inverse() * pose;
  return std::hypot(d.x, d.y) + std::abs(normalize_angle(d.theta));
}

// A robot standing still for hours leaves no node behind it: its scans are nearer the last
// node anyway, so only this many wait to be compared with the next one.
constexpr std::size_t kMaxPending = 1024;

}  // namespace

TrajectoryStore::Record TrajectoryStore::make(double stamp, std::int64_t anchor,
                                              const Pose2D& relative) {
  return {stamp, static_cast<std::int32_t>(anchor), static_cast<float>(relative.x),
          static_cast<float>(relative.y), static_cast<float>(relative.theta)};
}

Pose2D TrajectoryStore::relative(std::size_t k) const {
  const Record& r = records_[k];
  return {r.x, r.y, r.theta};
}

void TrajectoryStore::add(double stamp, const Pose2D& pose, std::optional<std::int64_t> node) {
  if (!node) {
    records_.push_back(have_node_ ? make(stamp, node_, node_pose_.inverse() * pose)
                                  : make(stamp, -1, pose));
    if (pending_.size() == kMaxPending) pending_.erase(pending_.begin());
    pending_.push_back({records_.size() - 1, pose});
    return;
  }
  // The scans since the last node hang from whichever of the two is nearer.
  for (const Pending& p : pending_) {
    if (!have_node_ || separation(pose, p.pose) < separation(node_pose_, p.pose)) {
      records_[p.index] = make(records_[p.index].stamp, *node, pose.inverse() * p.pose);
    }
  }
  pending_.clear();
  records_.push_back(make(stamp, *node, Pose2D{}));
  have_node_ = true;
  node_ = *node;
  node_pose_ = pose;
}

std::vector<Pose2D> TrajectoryStore::poses(
    const std::function<Pose2D(std::int64_t)>& node_pose) const {
  std::vector<Pose2D> out;
  out.reserve(records_.size());
  std::int64_t cached = -2;
  Pose2D at;
  for (std::size_t k = 0; k < records_.size(); ++k) {
    const Record& r = records_[k];
    const Pose2D rel{r.x, r.y, r.theta};
    if (r.anchor < 0) {
      out.push_back(rel);
      continue;
    }
    if (r.anchor != cached) {
      cached = r.anchor;
      at = node_pose(r.anchor);
    }
    out.push_back((at * rel).normalized());
  }
  return out;
}

}  // namespace nlocsm::slam
