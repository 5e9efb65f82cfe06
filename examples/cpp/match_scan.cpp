// Loads a map_server map, matches each scan of a scans.jsonl file from its initial pose and
// prints the matched pose.
//   match_scan MAP_YAML SCANS_JSONL

#include <cstdio>
#include <exception>
#include <fstream>
#include <string>

#include "nlocsm/io/map_io.hpp"
#include "nlocsm/io/match_batch_io.hpp"
#include "nlocsm/match_config.hpp"
#include "nlocsm/match_status.hpp"
#include "nlocsm/scan_matcher.hpp"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s MAP_YAML SCANS_JSONL\n", argv[0]);
    return 1;
  }
  try {
    nlocsm::ScanMatcher matcher(nlocsm::io::load_map(argv[1]), nlocsm::default_profile());
    std::ifstream scans(argv[2]);
    if (!scans) throw std::runtime_error(std::string(argv[2]) + ": cannot open");
    std::string line;
    while (std::getline(scans, line)) {
      if (line.empty()) continue;
      const nlocsm::io::ScanRecord scan = nlocsm::io::parse_scan_line(line);
      const nlocsm::MatchResult r = matcher.match(scan.points, scan.initial);
      std::printf("%s: x %.4f m  y %.4f m  theta %.5f rad  score %.3f  %s\n", scan.id.c_str(),
                  r.pose.x, r.pose.y, r.pose.theta, r.score,
                  std::string(nlocsm::to_string(r.status)).c_str());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "match_scan: %s\n", e.what());
    return 1;
  }
  return 0;
}
