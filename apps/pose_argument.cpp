#include "pose_argument.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <string_view>
#include <vector>

namespace nlocsm::app {

Pose2D parse_pose_argument(const std::string& option, const std::string& text,
                           const std::string& meaning) {
  std::vector<double> v;
  bool ok = true;
  for (std::size_t at = 0; ok && at <= text.size();) {
    const std::size_t comma = std::min(text.find(',', at), text.size());
    std::string_view part(text.data() + at, comma - at);
    while (!part.empty() && part.front() == ' ') part.remove_prefix(1);
    while (!part.empty() && part.back() == ' ') part.remove_suffix(1);
    if (!part.empty() && part.front() == '+') part.remove_prefix(1);  // from_chars takes no '+'
    double x = 0.0;
    const auto r = std::from_chars(part.data(), part.data() + part.size(), x);
    ok = !part.empty() && r.ec == std::errc() && r.ptr == part.data() + part.size() &&
         std::isfinite(x);
    v.push_back(x);
    at = comma + 1;
  }
  if (!ok || v.size() != 3) {
    throw std::runtime_error(option + ": expected x,y,theta (three finite numbers: " + meaning +
                             "), got '" + text + "'");
  }
  return {v[0], v[1], v[2]};
}

}  // namespace nlocsm::app
