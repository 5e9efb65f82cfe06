#pragma once
// Target "slam_state": the bytes of a saved SLAM session (nlocsm slam --save-state, --resume),
// read by io::decode_slam_state. The reader refuses a file with a std::runtime_error that names
// it and says which of its kinds of failure it is; a state it accepts is one slam::validate
// accepts, and encodes and decodes back to the same state field for field. When it is small
// enough to be cheap it resumes a slam::Slam (which may refuse it only with
// std::invalid_argument) whose trajectory, map and state can be read.

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <typeinfo>

#include <Eigen/Core>

#include "fuzz_checks.hpp"
#include "nlocsm/io/slam_config_io.hpp"
#include "nlocsm/io/slam_state_io.hpp"
#include "nlocsm/slam/slam.hpp"
#include "nlocsm/slam/slam_state.hpp"

namespace nlocsm::fuzz {

/// The name the target gives its input, and so the start of every error of the reader.
inline constexpr std::string_view kSlamStateName = "state";

/// What the reader says a refused file is, after "NAME: " (the header's description).
inline constexpr std::array<std::string_view, 6> kSlamStateErrorKinds = {
    "not an nlocsm SLAM state file", "truncated: ", "written by a newer nlocsm (",
    "corrupted: ",                   "malformed: ", "inconsistent: "};

/// Whether a refusal of the reader reads "state: KIND...".
inline bool is_slam_state_error(std::string_view what) {
  const std::string prefix = std::string(kSlamStateName) + ": ";
  if (what.substr(0, prefix.size()) != prefix) return false;
  what.remove_prefix(prefix.size());
  return std::any_of(kSlamStateErrorKinds.begin(), kSlamStateErrorKinds.end(),
                     [&](std::string_view kind) { return what.substr(0, kind.size()) == kind; });
}

namespace state_detail {

inline bool same(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}
inline bool same(const Pose2D& a, const Pose2D& b) {
  return same(a.x, b.x) && same(a.y, b.y) && same(a.theta, b.theta);
}
template <class Derived>
bool same(const Eigen::MatrixBase<Derived>& a, const Eigen::MatrixBase<Derived>& b) {
  for (Eigen::Index r = 0; r < a.rows(); ++r) {
    for (Eigen::Index c = 0; c < a.cols(); ++c) {
      if (!same(a(r, c), b(r, c))) return false;
    }
  }
  return true;
}

}  // namespace state_detail

/// The first field in which two states differ (doubles bit for bit, the config by its YAML
/// dump), or nothing when they are the same.
inline std::optional<std::string> slam_state_difference(const slam::SlamState& a,
                                                        const slam::SlamState& b) {
  using state_detail::same;
  if (io::dump_slam_config(a.config) != io::dump_slam_config(b.config)) return "config";
  if (!same(a.laser_mount, b.laser_mount)) return "laser_mount";
  if (!same(a.last_pose, b.last_pose)) return "last_pose";
  if (!same(a.last_stamp, b.last_stamp)) return "last_stamp";
  if (a.scans != b.scans) return "scans";
  if (a.next_node_id != b.next_node_id) return "next_node_id";
  if (a.next_submap_id != b.next_submap_id) return "next_submap_id";
  if (a.nodes.size() != b.nodes.size()) return "nodes.size()";
  for (std::size_t k = 0; k < a.nodes.size(); ++k) {
    const auto &x = a.nodes[k], &y = b.nodes[k];
    const std::string at = "nodes[" + std::to_string(k) + "].";
    if (x.id != y.id) return at + "id";
    if (!same(x.stamp, y.stamp)) return at + "stamp";
    if (!same(x.pose, y.pose)) return at + "pose";
    if (x.robot_points.size() != y.robot_points.size()) return at + "robot_points.size()";
    for (std::size_t p = 0; p < x.robot_points.size(); ++p) {
      if (!same(x.robot_points[p], y.robot_points[p]))
        return at + "robot_points[" + std::to_string(p) + "]";
    }
    if (x.submaps != y.submaps) return at + "submaps";
  }
  if (a.submaps.size() != b.submaps.size()) return "submaps.size()";
  for (std::size_t k = 0; k < a.submaps.size(); ++k) {
    const auto &x = a.submaps[k], &y = b.submaps[k];
    const std::string at = "submaps[" + std::to_string(k) + "].";
    if (x.id != y.id) return at + "id";
    if (!same(x.pose, y.pose)) return at + "pose";
    if (!same(x.anchor, y.anchor)) return at + "anchor";
    if (x.first_node != y.first_node) return at + "first_node";
    if (x.last_node != y.last_node) return at + "last_node";
    if (x.scans != y.scans) return at + "scans";
    if (!same(x.origin, y.origin)) return at + "origin";
    if (x.width != y.width) return at + "width";
    if (x.height != y.height) return at + "height";
    if (x.cells != y.cells) return at + "cells";
  }
  if (a.edges.size() != b.edges.size()) return "edges.size()";
  for (std::size_t k = 0; k < a.edges.size(); ++k) {
    const auto &x = a.edges[k], &y = b.edges[k];
    const std::string at = "edges[" + std::to_string(k) + "].";
    if (x.from != y.from) return at + "from";
    if (x.to != y.to) return at + "to";
    if (!same(x.relative, y.relative)) return at + "relative";
    if (!same(x.information, y.information)) return at + "information";
    if (x.kind != y.kind) return at + "kind";
    if (x.robust != y.robust) return at + "robust";
  }
  return std::nullopt;
}

/// Decodes, and returns the reader's message when it refuses: exactly std::runtime_error, of
/// one of its kinds. Any other exception passes through (a finding).
inline std::optional<std::string> slam_state_error(std::string_view bytes, const std::string& name,
                                                   slam::SlamState& out) {
  try {
    out = io::decode_slam_state(bytes, name);
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    if (typeid(e) != typeid(std::runtime_error)) {
      finding("decode_slam_state let an exception of type " + type_name(typeid(e)) +
              " through: " + what);
    }
    if (name == kSlamStateName && !is_slam_state_error(what)) {
      finding("decode_slam_state's error is not 'state: <one of its kinds>': '" + what + "'");
    }
    return what;
  }
  return std::nullopt;
}

/// Past these a state is only decoded and round-tripped: a Slam builds the matcher's levels of
/// every submap and map() a grid of the whole extent, too slow for thousands of runs a second.
// A Slam costs 1-2 ms under ASan even when empty (its worker thread, the loop closure search),
// a few ms more per thousand cells or points.
inline constexpr std::size_t kSlamStateMaxResumeCells = std::size_t{1} << 13;
inline constexpr std::size_t kSlamStateMaxResumePoints = std::size_t{1} << 11;
inline constexpr std::size_t kSlamStateMaxResumeElements = 128;  // nodes, submaps, edges each
inline constexpr double kSlamStateMaxMapCells = 1 << 20;

/// The cells Slam::map() would allocate for the state's nodes (their points at their poses and
/// the sensor's origins, at the grid's resolution); infinity when the extent is not finite.
inline double slam_state_map_cells(const slam::SlamState& s) {
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(INFINITY), hi = -lo;
  bool any = false;
  for (const auto& n : s.nodes) {
    if (n.robot_points.empty()) continue;
    any = true;
    const Pose2D sensor = n.pose * s.laser_mount;
    lo = lo.cwiseMin(Eigen::Vector2d(sensor.x, sensor.y));
    hi = hi.cwiseMax(Eigen::Vector2d(sensor.x, sensor.y));
    for (const auto& p : n.robot_points) {
      const Eigen::Vector2d w = n.pose.transform(p);
      lo = lo.cwiseMin(w);
      hi = hi.cwiseMax(w);
    }
  }
  if (!any) return 0.0;
  // map() reserves the extent first, then its origin moves by up to a pool block (of at most
  // 64 cells) and its top edge by a cell.
  const double res = s.config.grid.resolution_m;
  const Eigen::Vector2d extent = (hi - lo).array() + 2.0 * 64 * res;
  const double cells = extent.x() / res * (extent.y() / res);
  return std::isfinite(cells) ? cells : INFINITY;
}

/// Whether a Slam from the state is cheap enough to build on every accepted input.
inline bool slam_state_cheap_to_resume(const slam::SlamState& s) {
  std::size_t cells = 0, points = 0;
  for (const auto& m : s.submaps) cells += m.cells.size();
  for (const auto& n : s.nodes) points += n.robot_points.size();
  return cells <= kSlamStateMaxResumeCells && points <= kSlamStateMaxResumePoints &&
         s.nodes.size() <= kSlamStateMaxResumeElements &&
         s.submaps.size() <= kSlamStateMaxResumeElements &&
         s.edges.size() <= kSlamStateMaxResumeElements;
}

inline int fuzz_slam_state(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes =
      size == 0 ? std::string_view() : std::string_view(reinterpret_cast<const char*>(data), size);
  const std::string name(kSlamStateName);
  slam::SlamState state;
  if (slam_state_error(bytes, name, state)) return 0;
  if (const auto err = slam::validate(state)) {
    finding("decode_slam_state accepted a state validate() refuses: " + *err);
  }

  // The round trip: the same state field for field.
  std::string encoded;
  must_not_throw("encode_slam_state of an accepted state",
                 [&] { encoded = io::encode_slam_state(state); });
  slam::SlamState again;
  if (const auto err = slam_state_error(encoded, "re-encoded", again)) {
    finding("the encoding of an accepted state does not decode: " + *err);
  }
  if (const auto diff = slam_state_difference(state, again)) {
    finding("an accepted state's encode -> decode round trip changes " + *diff);
  }

  if (!slam_state_cheap_to_resume(state)) return 0;
  // What --resume does; the Slam may refuse what validate() does not check (an information
  // matrix that is not positive definite) with std::invalid_argument, nothing else.
  std::unique_ptr<slam::Slam> slam;
  try {
    slam = std::make_unique<slam::Slam>(state);
  } catch (const std::invalid_argument& e) {
    check(std::string_view(e.what()).size() > 0, "Slam(state) refused with an empty message");
    return 0;
  } catch (const Finding&) {
    throw;
  } catch (const std::exception& e) {
    finding("Slam(state) threw " + type_name(typeid(e)) + ": " + e.what());
  }
  must_not_throw("Slam(state).trajectory()", [&] {
    for (const auto& t : slam->trajectory()) {
      check(t.pose.is_finite(), "a resumed Slam's trajectory has a non-finite pose");
    }
  });
  if (slam_state_map_cells(state) <= kSlamStateMaxMapCells) {
    must_not_throw("Slam(state).map()", [&] { (void)slam->map(); });
  }
  must_not_throw("Slam(state).state()", [&] {
    const slam::SlamState resumed = slam->state();
    if (const auto err = slam::validate(resumed)) {
      finding("a resumed Slam's state() is one validate() refuses: " + *err);
    }
  });
  return 0;
}

}  // namespace nlocsm::fuzz
