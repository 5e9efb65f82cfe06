#pragma once
// A process a test starts and always stops: in a process group of its own (roslaunch's nodes
// and rosbag's player go with it), output to a log file; the destructor stops whatever still
// runs (SIGINT, then SIGKILL), so that a failing test leaves nothing behind.

#include <sys/types.h>

#include <optional>
#include <string>
#include <vector>

namespace nlocsm_test {

class ChildProcess {
 public:
  /// Starts argv[0] (searched on PATH) with the test's environment; stdout and stderr to `log`.
  /// Throws std::runtime_error when it cannot.
  ChildProcess(const std::vector<std::string>& argv, const std::string& log);
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  bool running();
  /// SIGINT to the group (as Ctrl-C).
  void interrupt();
  /// The exit status (the code, or 128 + the signal), once it has ended within `seconds`;
  /// nothing when it still runs.
  std::optional<int> wait(double seconds);
  /// interrupt(), wait `grace` seconds, then SIGKILL the group; the status.
  int stop(double grace = 20.0);
  const std::string& log() const { return log_; }

 private:
  pid_t pid_ = -1;
  std::optional<int> status_;
  std::string log_;
};

/// The whole file (empty when it cannot be read).
std::string read_text(const std::string& path);

}  // namespace nlocsm_test
