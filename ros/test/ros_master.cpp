#include "ros_master.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <thread>

namespace nlocsm_test {
namespace {

// A port the kernel says is free now (another process may take it before the master: retried).
int free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) throw std::runtime_error("socket");
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof a;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    ::close(fd);
    throw std::runtime_error("no free port on 127.0.0.1");
  }
  ::close(fd);
  return ntohs(a.sin_port);
}

bool accepts(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return false;
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  const bool ok = ::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  ::close(fd);
  return ok;
}

}  // namespace

RosMaster::RosMaster(const std::string& dir) {
  ::setenv("ROS_HOME", dir.c_str(), 1);
  ::setenv("ROS_LOG_DIR", (dir + "/log").c_str(), 1);
  ::setenv("ROS_IP", "127.0.0.1", 1);
  ::unsetenv("ROS_HOSTNAME");
  for (int attempt = 0; attempt < 5; ++attempt) {
    const int port = free_port();
    process_ = std::make_unique<ChildProcess>(
        std::vector<std::string>{"rosmaster", "--core", "-p", std::to_string(port)},
        dir + "/rosmaster.log");
    // Up when it accepts connections; gone when the port was taken after all.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (std::chrono::steady_clock::now() < deadline && process_->running() && !accepts(port)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    if (process_->running() && accepts(port)) {
      uri_ = "http://127.0.0.1:" + std::to_string(port);
      ::setenv("ROS_MASTER_URI", uri_.c_str(), 1);
      return;
    }
    process_.reset();
  }
  throw std::runtime_error("rosmaster did not start (see " + dir + "/rosmaster.log)");
}

RosMaster::~RosMaster() = default;  // the process stops with process_

}  // namespace nlocsm_test
