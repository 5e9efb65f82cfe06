#pragma once
// ROS map_server maps (YAML metadata + PGM image) read as probability grids.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "nlocsm/probability_grid.hpp"

namespace nlocsm::io {

/// A decoded PGM image (P5 binary or P2 ASCII); row 0 is the top row.
struct PgmImage {
  int width = 0;
  int height = 0;
  int maxval = 255;
  std::vector<std::uint16_t> pixels;  ///< row-major, width * height
};

/// Throws std::runtime_error naming the file and the problem (bad magic, truncated data, ...).
PgmImage read_pgm(const std::filesystem::path& path);
PgmImage parse_pgm(const std::string& bytes, const std::string& name = "PGM data");

/// What a map.yaml says: the image it names and where the grid lies.
struct MapYaml {
  std::string image;  ///< as written (load_map resolves a relative one against the YAML's folder)
  double resolution = 0.0;
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();
  bool negate = false;
};

/// Parses map.yaml text; throws std::runtime_error naming `name` and the key at fault.
MapYaml parse_map_yaml(const std::string& text, const std::string& name = "map YAML");
/// The grid of `image` placed as `yaml` says: p = (max - v) / max, or v / max with negate.
/// Throws std::runtime_error naming `name` when no grid can hold it.
ProbabilityGrid map_from_pgm(const MapYaml& yaml, const PgmImage& image,
                             const std::string& name = "map");

/// Reads map.yaml and the image it names (relative to the YAML's folder): parse_map_yaml, then
/// read_pgm and map_from_pgm. Throws std::runtime_error with the file and key at fault.
ProbabilityGrid load_map(const std::filesystem::path& yaml_path);

/// Writes `grid` as map.yaml + PGM (image named after the YAML, negate 0): load_map reads the
/// same cells back. Throws std::runtime_error when a file cannot be written.
void save_map(const ProbabilityGrid& grid, const std::filesystem::path& yaml_path);

}  // namespace nlocsm::io
