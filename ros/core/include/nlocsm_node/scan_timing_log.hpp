#pragma once
// Per-scan timing of a node, kept in memory and written at shutdown for scripts/eval-node.sh:
// from entering the scan callback to the transform's publication, split at the moment the
// scan's transforms were there, and the back end's lag then.

#include <cstddef>
#include <string>
#include <vector>

#include "nlocsm_node/geometry.hpp"

namespace nlocsm_node {

struct ScanTiming {
  std::size_t index = 0;
  double stamp = 0.0;
  float wait_us = 0.0f;     ///< callback entry -> transforms available (odometry after the scan)
  float process_us = 0.0f;  ///< transforms available -> map -> odom published
  BackEndLag lag;
  bool node = false;       ///< SLAM: the scan was inserted (a node: the map's update)
  float match_us = 0.0f;   ///< of the scan matcher, within process_us
};

class ScanTimingLog {
 public:
  void add(const ScanTiming& t) { records_.push_back(t); }
  std::size_t size() const { return records_.size(); }
  /// `index stamp wait_us process_us total_us nodes_waiting seconds_behind node match_us` per
  /// line, a `#` header first. Throws std::runtime_error when the file cannot be written.
  void write(const std::string& path) const;

 private:
  std::vector<ScanTiming> records_;
};

}  // namespace nlocsm_node
