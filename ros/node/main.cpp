// nlocsm_node: the ROS 1 node (roscpp). Parameters, topics and services: docs/ros-node.md.

#include <malloc.h>

#include <csignal>
#include <cstdio>
#include <exception>

#include <ros/ros.h>

#include "nlocsm_node.hpp"
#include "node_parameters.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;

// SIGINT (Ctrl-C, roslaunch) and SIGTERM: stop spinning, but keep ROS up until finish() has
// logged (roscpp's own handler shuts ROS down at once, and what follows is never shown).
void request_stop(int) { g_stop = 1; }

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "nlocsm_node", ros::init_options::NoSigintHandler);
  // A line at a time: a log file (roslaunch's, a test's) shows each message as it comes.
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  std::signal(SIGINT, request_stop);
  std::signal(SIGTERM, request_stop);
  // Submaps are large and short-lived: keep freed ones in the heap (as nlocsm slam does; glibc).
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  int status = 0;
  {
    ros::NodeHandle nh, private_nh("~");
    try {
      nlocsm_ros1::NlocsmNode node(nh, private_nh, nlocsm_ros1::read_parameters(private_nh));
      node.spin([] { return g_stop != 0; });
      node.finish();
    } catch (const std::exception& e) {
      ROS_FATAL("nlocsm_node: %s", e.what());
      status = 1;
    }
  }
  ros::shutdown();
  return status;
}
