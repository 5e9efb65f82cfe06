#pragma once
// Outcome of one match; the string form is the `status` word of results.jsonl.

#include <string_view>

namespace nlocsm {

enum class MatchStatus {
  kOk,            ///< pose found and fully observed
  kNoPoints,      ///< no valid point left after filtering
  kOutOfMap,      ///< no point of the scan falls on an occupied cell anywhere in the window
  kDegenerate,    ///< pose not fully observable (corridor, single point): unobserved directions
                  ///< were kept from the coarse pose
  kInvalidInput,  ///< non-finite initial pose or unusable parameters
};

std::string_view to_string(MatchStatus status);

}  // namespace nlocsm
