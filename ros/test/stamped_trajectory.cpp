#include "stamped_trajectory.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace nlocsm_test {

std::vector<StampedPose> read_stamped_trajectory(const std::string& path) {
  std::vector<StampedPose> out;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    StampedPose p;
    if (!(s >> p.stamp_text >> p.x >> p.y >> p.yaw)) {
      throw std::runtime_error(path + ": bad line '" + line + "'");
    }
    p.stamp = std::stod(p.stamp_text);
    out.push_back(p);
  }
  return out;
}

std::optional<StampedPose> pose_at(const std::vector<StampedPose>& poses, double stamp,
                                   double tolerance) {
  std::optional<StampedPose> best;
  for (const StampedPose& p : poses) {
    if (std::abs(p.stamp - stamp) <= tolerance &&
        (!best || std::abs(p.stamp - stamp) < std::abs(best->stamp - stamp))) {
      best = p;
    }
  }
  return best;
}

double angle_difference(double a, double b) { return std::remainder(a - b, 2.0 * M_PI); }

}  // namespace nlocsm_test
