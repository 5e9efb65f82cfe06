#pragma once
// Target "scan_line": one line of scans.jsonl. A line the reader refuses must still become a
// results line (nlocsm match writes one per input line and goes on with the batch); a line it
// accepts must hold only finite numbers.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "fuzz_checks.hpp"
#include "fuzz_input.hpp"
#include "nlocsm/io/match_batch_io.hpp"

namespace nlocsm::fuzz {

/// `line` must be one JSON object whose "id" is `id`.
inline void check_results_line(const std::string& line, const std::string& id) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(line);
  } catch (const nlohmann::json::exception& e) {
    finding(std::string("a results line is not JSON: ") + e.what());
  }
  check(j.is_object() && j.contains("id") && j["id"].is_string(),
        "a results line has no string id");
  check(j["id"].get<std::string>() == id, "a results line changed the scan's id");
}

inline int fuzz_scan_line(const std::uint8_t* data, std::size_t size) {
  const std::string line = as_text(data, size);
  std::string id = "line-1";  // what nlocsm match names a line without a readable id
  io::ScanRecord rec;
  if (const auto error = reader_error([&] { rec = io::parse_scan_line(line, &id); })) {
    std::string out;
    must_not_throw("format_error_line", [&] { out = io::format_error_line(id, *error); });
    check_results_line(out, id);
    return 0;
  }
  check(id == rec.id, "parse_scan_line: id_out differs from the record's id");
  check(rec.initial.is_finite(), "parse_scan_line accepted a non-finite initial pose");
  check(rec.points.size() <= rec.raw_readings, "parse_scan_line: more points than readings");
  for (const auto& p : rec.points) {
    check(p.allFinite(), "parse_scan_line returned a non-finite point");
  }
  MatchResult result;
  result.pose = result.coarse_pose = rec.initial;
  result.status = MatchStatus::kOutOfMap;
  result.message = "fuzz";
  std::string out;
  must_not_throw("format_result_line", [&] { out = io::format_result_line(rec.id, result, 1.0); });
  check_results_line(out, rec.id);
  return 0;
}

}  // namespace nlocsm::fuzz
