#pragma once
// A ROS master of the test's own: rosmaster --core on a free port of 127.0.0.1, ROS_MASTER_URI
// (and ROS_IP, ROS_HOME, ROS_LOG_DIR) set in this process for it, so that the nodes and tools
// the test starts use it and no other; stopped with the object.

#include <memory>
#include <string>

#include "child_process.hpp"

namespace nlocsm_test {

class RosMaster {
 public:
  /// Starts the master with its log and ROS_HOME in `dir`; throws std::runtime_error when no
  /// master came up.
  explicit RosMaster(const std::string& dir);
  ~RosMaster();
  const std::string& uri() const { return uri_; }

 private:
  std::unique_ptr<ChildProcess> process_;
  std::string uri_;
};

}  // namespace nlocsm_test
