#pragma once
// slam::SlamConfig in YAML: the same names as the struct, nested by section (range, window,
// grid, submaps, match, match.refiner). Absent keys keep their defaults; an unknown key, a value
// of the wrong type or one validate() refuses is an error naming it.

#include <filesystem>
#include <string>

#include "nlocsm/slam/slam_config.hpp"

namespace nlocsm::io {

/// Throws std::runtime_error naming the file and the key.
slam::SlamConfig read_slam_config(const std::filesystem::path& path);
slam::SlamConfig parse_slam_config(const std::string& yaml, const std::string& name);
/// Every parameter as YAML (what read_slam_config reads back).
std::string dump_slam_config(const slam::SlamConfig& config);

}  // namespace nlocsm::io
