// nlocsm_bag_excerpt IN.bag OUT.bag SECONDS: the messages of IN's first SECONDS (by the bag's
// record time, from its first message) as a bag of their own, in IN's order, and the /tf
// messages of one second more: a robot publishes its odometry after the scan, and without them
// the last scans would have none. The node's tests play the excerpt and give the same file to
// nlocsm slam, so that both see the same scans and transforms.

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include <rosbag/bag.h>
#include <rosbag/view.h>

namespace {
constexpr double kTailSeconds = 1.0;  // of /tf past the end
}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: nlocsm_bag_excerpt IN.bag OUT.bag SECONDS\n");
    return 2;
  }
  char* number_end = nullptr;
  errno = 0;
  const double seconds = std::strtod(argv[3], &number_end);
  if (errno != 0 || *number_end != '\0' || !std::isfinite(seconds) || seconds <= 0.0) {
    std::fprintf(stderr, "nlocsm_bag_excerpt: SECONDS must be a positive number, got '%s'\n",
                 argv[3]);
    return 2;
  }
  try {
    rosbag::Bag in(argv[1], rosbag::bagmode::Read);
    rosbag::View all(in);
    const ros::Time end = all.getBeginTime() + ros::Duration(seconds);
    rosbag::View view(in, all.getBeginTime(), end + ros::Duration(kTailSeconds));
    rosbag::Bag out(argv[2], rosbag::bagmode::Write);
    std::size_t n = 0;
    for (const rosbag::MessageInstance& m : view) {
      if (m.getTime() > end && m.getTopic() != "/tf") continue;
      out.write(m.getTopic(), m.getTime(), m, m.getConnectionHeader());
      ++n;
    }
    out.close();
    std::fprintf(stderr, "nlocsm_bag_excerpt: %zu messages of %.1f s into %s\n", n, seconds,
                 argv[2]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "nlocsm_bag_excerpt: %s\n", e.what());
    return 1;
  }
  return 0;
}
