#include "nlocsm/io/match_batch_io.hpp"

#include "beam_angles.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace nlocsm::io {
namespace {

using nlohmann::json;

double finite_number(const json& v, const std::string& what) {
  if (!v.is_number()) throw std::runtime_error(what + " must be a number");
  const double d = v.get<double>();
  if (!std::isfinite(d)) throw std::runtime_error(what + " must be finite");
  return d;
}

// An integer that fits an int; nlohmann's get<int>() would cut a larger one silently.
int int_number(const json& v, const std::string& what) {
  const bool fits =
      v.is_number_unsigned()
          ? v.get<std::uint64_t>() <= static_cast<std::uint64_t>(std::numeric_limits<int>::max())
          : v.is_number_integer() && v.get<std::int64_t>() >= std::numeric_limits<int>::min() &&
                v.get<std::int64_t>() <= std::numeric_limits<int>::max();
  if (!fits) throw std::runtime_error(what + " must be an integer that fits an int");
  return static_cast<int>(v.get<std::int64_t>());
}

Pose2D read_pose(const json& v, const std::string& what) {
  if (!v.is_array() || v.size() != 3) throw std::runtime_error(what + " must be [x, y, theta]");
  return {finite_number(v[0], what + "[0]"), finite_number(v[1], what + "[1]"),
          finite_number(v[2], what + "[2]")};
}

json pose_json(const Pose2D& p) {
  return json::array({p.x, p.y, p.theta});
}

// One line of JSON whatever its strings hold: a message may quote the invalid UTF-8 of the line
// it is about (nlohmann's parse errors do), which dump() would refuse with an exception and end
// the batch; invalid bytes become U+FFFD instead.
std::string dump_line(const json& j) {
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

}  // namespace

CaseSettings parse_case_settings(const std::string& text, const std::string& name) {
  CaseSettings s;
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw std::runtime_error(name + ": invalid JSON: " + e.what());
  }
  if (!j.is_object()) throw std::runtime_error(name + ": expected a JSON object");
  try {
    if (j.contains("linear_window_m"))
      s.linear_window_m = finite_number(j["linear_window_m"], "linear_window_m");
    if (j.contains("angular_window_rad"))
      s.angular_window_rad = finite_number(j["angular_window_rad"], "angular_window_rad");
    if (j.contains("angular_step_rad"))
      s.angular_step_rad = finite_number(j["angular_step_rad"], "angular_step_rad");
    if (j.contains("pool_factor")) s.pool_factor = int_number(j["pool_factor"], "pool_factor");
    if (j.contains("max_points")) {
      if (!j["max_points"].is_number_unsigned())
        throw std::runtime_error("max_points must be a non-negative integer");
      s.max_points = j["max_points"].get<std::size_t>();
    }
  } catch (const std::exception& e) {
    throw std::runtime_error(name + ": " + e.what());
  }
  return s;
}

CaseSettings read_case_settings(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  std::ostringstream text;
  text << in.rdbuf();
  return parse_case_settings(text.str(), path.string());
}

void apply(const CaseSettings& s, MatchConfig& c) {
  if (s.linear_window_m) c.window.linear_window_m = *s.linear_window_m;
  if (s.angular_window_rad) c.window.angular_window_rad = *s.angular_window_rad;
  if (s.angular_step_rad) c.window.angular_step_rad = *s.angular_step_rad;
  if (s.pool_factor) c.pool_factor = *s.pool_factor;
  if (s.max_points) c.max_points = *s.max_points;
}

ScanRecord parse_scan_line(const std::string& line, std::string* id_out) {
  json j;
  try {
    j = json::parse(line);
  } catch (const json::exception& e) {
    throw std::runtime_error(std::string("invalid JSON: ") + e.what());
  }
  if (!j.is_object()) throw std::runtime_error("expected a JSON object");
  ScanRecord rec;
  if (!j.contains("id")) throw std::runtime_error("missing 'id'");
  if (j["id"].is_string()) {
    rec.id = j["id"].get<std::string>();
  } else if (j["id"].is_number_integer()) {
    rec.id = j["id"].dump();
  } else {
    throw std::runtime_error("'id' must be a string");
  }
  if (id_out != nullptr) *id_out = rec.id;
  if (!j.contains("initial")) throw std::runtime_error("missing 'initial'");
  rec.initial = read_pose(j["initial"], "initial");
  const bool has_points = j.contains("points"), has_ranges = j.contains("ranges");
  if (has_points == has_ranges)
    throw std::runtime_error("needs exactly one of 'points' and 'ranges'");
  if (has_points) {
    const json& pts = j["points"];
    if (!pts.is_array()) throw std::runtime_error("'points' must be an array of [x, y]");
    rec.raw_readings = pts.size();
    rec.points.reserve(pts.size());
    for (std::size_t k = 0; k < pts.size(); ++k) {
      const json& p = pts[k];
      const std::string what = "points[" + std::to_string(k) + "]";
      if (!p.is_array() || p.size() != 2) throw std::runtime_error(what + " must be [x, y]");
      rec.points.emplace_back(finite_number(p[0], what), finite_number(p[1], what));
    }
  } else {
    const json& rs = j["ranges"];
    if (!rs.is_array()) throw std::runtime_error("'ranges' must be an array");
    LaserScanGeometry g;
    for (const char* key : {"angle_min", "angle_increment", "range_min", "range_max"}) {
      if (!j.contains(key)) throw std::runtime_error(std::string("'ranges' needs '") + key + "'");
    }
    g.angle_min = finite_number(j["angle_min"], "angle_min");
    g.angle_increment = finite_number(j["angle_increment"], "angle_increment");
    g.range_min = finite_number(j["range_min"], "range_min");
    g.range_max = finite_number(j["range_max"], "range_max");
    std::vector<std::optional<double>> ranges;
    ranges.reserve(rs.size());
    for (std::size_t k = 0; k < rs.size(); ++k) {
      if (rs[k].is_null()) {
        ranges.emplace_back(std::nullopt);
      } else if (rs[k].is_number()) {
        ranges.emplace_back(rs[k].get<double>());
      } else {
        throw std::runtime_error("ranges[" + std::to_string(k) + "] must be a number or null");
      }
    }
    if (!beam_angles_finite(g.angle_min, g.angle_increment, ranges.size())) {
      throw std::runtime_error("the beams' angles overflow: angle_min + i * angle_increment is not "
                               "finite for the last reading");
    }
    rec.raw_readings = ranges.size();
    rec.points = points_from_ranges(g, ranges);
  }
  return rec;
}

std::string format_result_line(const std::string& id, const MatchResult& r, double time_us,
                               const std::vector<std::pair<std::string, double>>& extra) {
  json j;
  j["id"] = id;
  j["pose"] = pose_json(r.pose);
  j["score"] = r.score;
  j["time_us"] = time_us;
  j["status"] = std::string(to_string(r.status));
  j["coarse_pose"] = pose_json(r.coarse_pose);
  j["coarse_score"] = r.coarse_score;
  j["iterations"] = r.iterations;
  j["evaluations"] = r.evaluations;
  j["points"] = r.points_used;
  j["rank"] = r.rank;
  json h = json::array();
  for (int a = 0; a < 3; ++a)
    h.push_back(json::array({r.hessian(a, 0), r.hessian(a, 1), r.hessian(a, 2)}));
  j["hessian"] = h;
  if (!r.message.empty()) j["message"] = r.message;
  for (const auto& [key, value] : extra) j[key] = value;
  return dump_line(j);
}

std::string format_error_line(const std::string& id, const std::string& error) {
  json j;
  j["id"] = id;
  j["pose"] = nullptr;
  j["score"] = 0.0;
  j["time_us"] = 0.0;
  j["status"] = "bad_input";
  j["message"] = error;
  return dump_line(j);
}

}  // namespace nlocsm::io
