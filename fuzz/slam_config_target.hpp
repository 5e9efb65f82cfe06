#pragma once
// Target "slam_config": the YAML of nlocsm slam --config. An accepted config is one validate()
// accepts, its dump reads back to the same values, and it builds the front end.

#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "fuzz_checks.hpp"
#include "fuzz_input.hpp"
#include "nlocsm/io/slam_config_io.hpp"
#include "nlocsm/slam/slam_front_end.hpp"

namespace nlocsm::fuzz {

/// The lines of `dump` that differ from those of `defaults` (dumps list the same keys in the
/// same order), under their section headers: a YAML of only what a config changed. Reading
/// it back checks the round trip at a fraction of the cost of the whole dump's.
inline std::string changed_lines(const std::string& dump, const std::string& defaults) {
  std::istringstream ours(dump), theirs(defaults);
  std::string line, default_line, out;
  std::vector<std::string> headers;  // the open section at each depth
  std::vector<bool> written;
  while (std::getline(ours, line) && std::getline(theirs, default_line)) {
    const std::size_t depth = line.find_first_not_of(' ') / 2;
    if (!line.empty() && line.back() == ':') {
      headers.resize(depth);
      written.resize(depth);
      headers.push_back(line);
      written.push_back(false);
      continue;
    }
    if (line == default_line) continue;
    for (std::size_t d = 0; d < depth && d < headers.size(); ++d) {
      if (!written[d]) out += headers[d] + "\n";
      written[d] = true;
    }
    out += line + "\n";
  }
  return out;
}

inline int fuzz_slam_config(const std::uint8_t* data, std::size_t size) {
  const std::string text = as_text(data, size);
  slam::SlamConfig config;
  if (reader_error([&] { config = io::parse_slam_config(text, "slam.yaml"); }, "slam.yaml")) {
    return 0;
  }
  if (const auto err = slam::validate(config)) {
    finding("parse_slam_config accepted a config validate() refuses: " + *err);
  }
  static const std::string defaults = io::dump_slam_config(slam::SlamConfig{});
  const std::string dumped = io::dump_slam_config(config);
  const std::string changed = changed_lines(dumped, defaults);
  slam::SlamConfig again;
  if (const auto err =
          reader_error([&] { again = io::parse_slam_config(changed, "dump"); }, "dump")) {
    finding("the dump of an accepted config does not read back: " + *err);
  }
  check(io::dump_slam_config(again) == dumped, "a config's dump reads back to other values");
  must_not_throw("SlamFrontEnd on a config validate() accepts",
                 [&] { slam::SlamFrontEnd front_end(config); });
  return 0;
}

}  // namespace nlocsm::fuzz
