#include "nlocsm/match_status.hpp"

namespace nlocsm {

std::string_view to_string(MatchStatus status) {
  switch (status) {
    case MatchStatus::kOk:
      return "ok";
    case MatchStatus::kNoPoints:
      return "no_points";
    case MatchStatus::kOutOfMap:
      return "out_of_map";
    case MatchStatus::kDegenerate:
      return "degenerate";
    case MatchStatus::kInvalidInput:
      return "invalid_input";
  }
  return "unknown";
}

}  // namespace nlocsm
