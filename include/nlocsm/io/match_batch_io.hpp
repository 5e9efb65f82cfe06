#pragma once
// The match-batch exchange format: case.json, scans.jsonl lines in, results.jsonl lines out.

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "nlocsm/match_config.hpp"
#include "nlocsm/point_scan.hpp"
#include "nlocsm/pose2d.hpp"
#include "nlocsm/scan_matcher.hpp"

namespace nlocsm::io {

/// The search settings a case was made for; absent keys stay nullopt.
struct CaseSettings {
  std::optional<double> linear_window_m;
  std::optional<double> angular_window_rad;
  std::optional<double> angular_step_rad;
  std::optional<int> pool_factor;
  std::optional<std::size_t> max_points;
};

/// Reads case.json; a missing file gives empty settings, a malformed one throws
/// std::runtime_error.
CaseSettings read_case_settings(const std::filesystem::path& case_json);
/// The same from the file's text; `name` prefixes the errors.
CaseSettings parse_case_settings(const std::string& json_text, const std::string& name);
/// Overwrites the config's values with those present in `settings`.
void apply(const CaseSettings& settings, MatchConfig& config);

struct ScanRecord {
  std::string id;
  PointScan points;  ///< sensor frame, from `points` or converted from `ranges`
  Pose2D initial;
  std::size_t raw_readings = 0;  ///< entries in `ranges` or `points`
};

/// Parses one scans.jsonl line; throws std::runtime_error saying what is wrong. `id_out` gets the
/// id whenever one could be read, even if the rest of the line is bad.
ScanRecord parse_scan_line(const std::string& line, std::string* id_out = nullptr);

/// One results.jsonl line (no trailing newline) for a match, with optional extra numeric keys.
std::string format_result_line(const std::string& id, const MatchResult& result, double time_us,
                               const std::vector<std::pair<std::string, double>>& extra = {});
/// A results line for a scan line that could not be read: pose null, status "bad_input".
std::string format_error_line(const std::string& id, const std::string& error);

}  // namespace nlocsm::io
