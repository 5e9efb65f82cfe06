#pragma once
// Target "map": a map_server map in memory, the YAML text, a NUL byte, then the PGM bytes.
// Both readers run on their part whatever the other says; when both accept, the grid is built.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_checks.hpp"
#include "fuzz_input.hpp"
#include "nlocsm/io/map_io.hpp"

namespace nlocsm::fuzz {

inline int fuzz_map(const std::uint8_t* data, std::size_t size) {
  const std::string bytes = as_text(data, size);
  const std::size_t split = bytes.find('\0');
  const std::string yaml_text = bytes.substr(0, split);
  const std::string pgm_bytes =
      split == std::string::npos ? std::string() : bytes.substr(split + 1);

  io::MapYaml yaml;
  const bool yaml_ok =
      !reader_error([&] { yaml = io::parse_map_yaml(yaml_text, "map.yaml"); }, "map.yaml");
  if (yaml_ok) {
    check(std::isfinite(yaml.resolution) && yaml.resolution > 0.0,
          "parse_map_yaml accepted a resolution that is not positive");
    check(yaml.origin.allFinite(), "parse_map_yaml accepted a non-finite origin");
  }
  io::PgmImage image;
  const bool pgm_ok =
      !reader_error([&] { image = io::parse_pgm(pgm_bytes, "map.pgm"); }, "map.pgm");
  if (pgm_ok) {
    check(image.width > 0 && image.height > 0, "parse_pgm accepted an empty image");
    check(image.maxval >= 1 && image.maxval <= 65535, "parse_pgm accepted a maxval out of range");
    check(image.pixels.size() ==
              static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height),
          "parse_pgm: pixel count is not width x height");
    for (const std::uint16_t v : image.pixels) {
      check(v <= image.maxval, "parse_pgm accepted a pixel above maxval");
    }
  }
  if (!yaml_ok || !pgm_ok) return 0;

  ProbabilityGrid grid;
  if (reader_error([&] { grid = io::map_from_pgm(yaml, image, "map"); }, "map")) return 0;
  check(grid.width() == image.width && grid.height() == image.height,
        "map_from_pgm: the grid is not the image's size");
  check(grid.resolution() == yaml.resolution && grid.origin() == yaml.origin,
        "map_from_pgm: the grid is not placed as the YAML says");
  // Image row 0 is the map's top row: its first pixel is cell (0, height - 1).
  const double v = image.pixels.front(), m = image.maxval;
  const std::uint8_t expected = probability_to_cell(yaml.negate ? v / m : (m - v) / m);
  check(grid.raw({0, grid.height() - 1}) == expected,
        "map_from_pgm: the top-left pixel is not the top-left cell");
  return 0;
}

}  // namespace nlocsm::fuzz
