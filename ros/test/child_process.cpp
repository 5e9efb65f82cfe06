#include "child_process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace nlocsm_test {

ChildProcess::ChildProcess(const std::vector<std::string>& argv, const std::string& log)
    : log_(log) {
  if (argv.empty()) throw std::runtime_error("ChildProcess: no command");
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(log + ": " + std::strerror(errno));
  pid_ = ::fork();
  if (pid_ < 0) {
    ::close(fd);
    throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  }
  if (pid_ == 0) {
    ::setpgid(0, 0);
    // Should the test itself die (a crash, ctest's timeout), the child is told to end too:
    // SIGTERM, which roslaunch passes on to its nodes.
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    ::dup2(fd, STDOUT_FILENO);
    ::dup2(fd, STDERR_FILENO);
    ::execvp(args[0], args.data());
    std::fprintf(stderr, "exec %s: %s\n", args[0], std::strerror(errno));
    ::_exit(127);
  }
  ::setpgid(pid_, pid_);  // also here: no race with the first signal
  ::close(fd);
}

ChildProcess::~ChildProcess() {
  if (pid_ > 0 && !status_) stop(10.0);
}

bool ChildProcess::running() { return !wait(0.0); }

void ChildProcess::interrupt() {
  if (pid_ > 0 && !status_) ::kill(-pid_, SIGINT);
}

std::optional<int> ChildProcess::wait(double seconds) {
  if (status_) return status_;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  for (;;) {
    int st = 0;
    const pid_t r = ::waitpid(pid_, &st, WNOHANG);
    if (r == pid_) {
      status_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      return status_;
    }
    if (r < 0 && errno != EINTR) {
      status_ = -1;
      return status_;
    }
    if (std::chrono::steady_clock::now() >= deadline) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

int ChildProcess::stop(double grace) {
  interrupt();
  if (const auto st = wait(grace)) {
    ::kill(-pid_, SIGKILL);  // what the leader left of its group
    return *st;
  }
  ::kill(-pid_, SIGKILL);
  return wait(10.0).value_or(-1);
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace nlocsm_test
