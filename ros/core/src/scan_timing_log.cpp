#include "nlocsm_node/scan_timing_log.hpp"

#include <cstdio>
#include <stdexcept>

namespace nlocsm_node {

void ScanTimingLog::write(const std::string& path) const {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error(path + ": cannot write");
  std::fprintf(f,
               "# index stamp wait_us process_us total_us nodes_waiting seconds_behind node "
               "match_us\n");
  for (const ScanTiming& t : records_) {
    std::fprintf(f, "%zu %.6f %.1f %.1f %.1f %zu %.4f %d %.1f\n", t.index, t.stamp,
                 static_cast<double>(t.wait_us), static_cast<double>(t.process_us),
                 static_cast<double>(t.wait_us + t.process_us), t.lag.nodes_waiting,
                 t.lag.seconds_behind, t.node ? 1 : 0, static_cast<double>(t.match_us));
  }
  if (std::fclose(f) != 0) throw std::runtime_error(path + ": writing failed");
}

}  // namespace nlocsm_node
