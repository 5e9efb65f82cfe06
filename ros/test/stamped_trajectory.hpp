#pragma once
// nlocsm slam's trajectory-stamp.txt (`stamp x y theta` per line, stamps to the microsecond) as
// the tests read it: the node writes the same format (~trajectory_file).

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace nlocsm_test {

struct StampedPose {
  std::string stamp_text;  ///< as printed: the key two files share
  double stamp = 0.0;
  double x = 0.0, y = 0.0, yaw = 0.0;
};

/// Empty when the file cannot be read; throws std::runtime_error on a malformed line.
std::vector<StampedPose> read_stamped_trajectory(const std::string& path);

/// The pose whose stamp is nearest `stamp`, within `tolerance` seconds.
std::optional<StampedPose> pose_at(const std::vector<StampedPose>& poses, double stamp,
                                   double tolerance = 1e-5);

/// The angle a - b wrapped to [-pi, pi].
double angle_difference(double a, double b);

}  // namespace nlocsm_test
