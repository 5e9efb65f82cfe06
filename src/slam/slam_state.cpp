#include "nlocsm/slam/slam_state.hpp"

#include <cmath>
#include <string>

namespace nlocsm::slam {

std::optional<std::string> validate(const SlamState& s) {
  if (auto err = validate(s.config)) return "config: " + *err;
  if (!s.laser_mount.is_finite() || !s.last_pose.is_finite())
    return "the laser mount or the last pose is not finite";
  // A mount on the robot, points within the sensor's range of it: what a session stores. Beyond
  // them a resumed session would grow its first submap without bound.
  const double reach = s.config.range.max_range_m + std::hypot(s.laser_mount.x, s.laser_mount.y);
  if (std::hypot(s.laser_mount.x, s.laser_mount.y) > 100.0)
    return "the laser mount is more than 100 m from the robot";
  for (std::size_t k = 0; k < s.nodes.size(); ++k) {
    const SlamState::Node& n = s.nodes[k];
    const std::string which = "node " + std::to_string(n.id);
    if (n.id < 0 || (k > 0 && n.id <= s.nodes[k - 1].id)) return which + ": ids not ascending";
    if (n.id >= s.next_node_id) return which + ": not below next_node_id";
    if (!n.pose.is_finite()) return which + ": pose not finite";
    for (const auto& p : n.robot_points) {
      if (!p.allFinite()) return which + ": a point is not finite";
      if (p.norm() > reach + 1.0) return which + ": a point beyond the sensor's range";
    }
    for (int sid : n.submaps) {
      if (sid < 0 || sid >= s.next_submap_id) return which + ": submap id out of range";
    }
  }
  for (std::size_t k = 0; k < s.submaps.size(); ++k) {
    const SlamState::Submap& m = s.submaps[k];
    const std::string which = "submap " + std::to_string(m.id);
    if (m.id < 0 || m.id >= s.next_submap_id || (k > 0 && m.id <= s.submaps[k - 1].id))
      return which + ": ids not ascending below next_submap_id";
    if (!m.pose.is_finite() || !m.anchor.is_finite() || !m.origin.allFinite())
      return which + ": pose, anchor or origin not finite";
    if (m.width < 1 || m.height < 1 || static_cast<double>(m.width) * m.height > 1073741824.0 ||
        m.cells.size() != static_cast<std::size_t>(m.width) * m.height)
      return which + ": cells do not match its size";
    if (m.scans < 0) return which + ": negative scan count";
  }
  const auto vertices = static_cast<long>(s.nodes.size() + s.submaps.size());
  for (const SlamState::Edge& e : s.edges) {
    if (e.from < 0 || e.to < 0 || e.from >= vertices || e.to >= vertices || e.from == e.to)
      return "an edge joins vertices " + std::to_string(e.from) + " and " +
             std::to_string(e.to) + " of " + std::to_string(vertices);
    if (!e.relative.is_finite() || !e.information.allFinite())
      return "an edge is not finite";
    const int kind = static_cast<int>(e.kind);
    if (kind < 0 || kind > static_cast<int>(EdgeKind::kLoopClosure)) return "unknown edge kind";
  }
  if (s.next_submap_id < 0 || s.next_node_id < 0) return "negative next ids";
  if (!std::isfinite(s.last_stamp)) return "the last stamp is not finite";
  return std::nullopt;
}

}  // namespace nlocsm::slam
