#pragma once
// A pose given on the command line as "x,y,theta" (--initial, --laser-pose).

#include <string>

#include "nlocsm/pose2d.hpp"

namespace nlocsm::app {

/// Three finite numbers separated by commas (spaces around them and a leading '+' allowed);
/// throws std::runtime_error "OPTION: expected x,y,theta (three finite numbers: MEANING), got
/// 'TEXT'" otherwise.
Pose2D parse_pose_argument(const std::string& option, const std::string& text,
                           const std::string& meaning);

}  // namespace nlocsm::app
