// nlocsm_map_png MAP.yaml OUT.png [PIXELS_PER_CELL]: a map_server map (what ~save_map writes) as
// a PNG, dark = occupied, north up: the picture of docs/ros-node.md.

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "nlocsm/io/map_io.hpp"
#include "nlocsm/io/png_writer.hpp"

int main(int argc, char** argv) {
  if (argc < 3 || argc > 4) {
    std::fprintf(stderr, "usage: nlocsm_map_png MAP.yaml OUT.png [PIXELS_PER_CELL]\n");
    return 2;
  }
  const int scale = argc == 4 ? std::atoi(argv[3]) : 1;
  if (scale < 1 || scale > 16) {
    std::fprintf(stderr, "nlocsm_map_png: PIXELS_PER_CELL must be 1 to 16\n");
    return 2;
  }
  try {
    const nlocsm::ProbabilityGrid map = nlocsm::io::load_map(argv[1]);
    nlocsm::io::write_png(argv[2], nlocsm::io::render_grid(map, scale));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "nlocsm_map_png: %s\n", e.what());
    return 1;
  }
  return 0;
}
