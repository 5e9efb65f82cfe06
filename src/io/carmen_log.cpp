#include "nlocsm/io/carmen_log.hpp"

#include "beam_angles.hpp"

#include <zlib.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string_view>

namespace nlocsm::io {
namespace {

// Whitespace-separated fields of a line, without copying.
std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

struct Bad {
  std::string what;
};

double number(std::string_view s, const char* what) {
  double v = 0.0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size() || !std::isfinite(v)) {
    throw Bad{std::string(what) + " is not a number: '" + std::string(s) + "'"};
  }
  return v;
}

int count(std::string_view s, const char* what) {
  int v = 0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size() || v < 0 || v > 100000) {
    throw Bad{std::string(what) + " is not a reading count: '" + std::string(s) + "'"};
  }
  return v;
}

Pose2D pose_at(const std::vector<std::string_view>& t, std::size_t k, const char* what) {
  return Pose2D{number(t[k], what), number(t[k + 1], what),
                normalize_angle(number(t[k + 2], what))};
}

void need(const std::vector<std::string_view>& t, std::size_t n, const char* message) {
  if (t.size() < n) {
    throw Bad{std::string(message) + ": " + std::to_string(t.size()) + " fields, " +
              std::to_string(n) + " needed (truncated?)"};
  }
}

// FLASER n r1 .. rn x y theta odom_x odom_y odom_theta ipc_timestamp host logger_timestamp
CarmenScan parse_flaser(const std::vector<std::string_view>& t) {
  need(t, 2, "FLASER");
  const int n = count(t[1], "FLASER reading count");
  need(t, static_cast<std::size_t>(n) + 9, "FLASER");
  CarmenScan s;
  s.ranges.reserve(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) s.ranges.push_back(number(t[2 + k], "FLASER range"));
  if (n == 1) throw Bad{"FLASER with a single reading has no angular layout"};
  if (n > 0) carmen_flaser_layout(n, s.angle_min, s.angle_increment);
  const std::size_t rest = 2 + static_cast<std::size_t>(n);
  // rest .. rest + 2: the corrected pose, never read (a log may hold "nan" there).
  s.odometry = pose_at(t, rest + 3, "FLASER odometry");
  s.timestamp = number(t.size() > rest + 8 ? t[rest + 8] : t[rest + 6], "FLASER timestamp");
  return s;
}

// ROBOTLASER1 type start_angle fov resolution max_range accuracy remission_mode n r1 .. rn
//   m e1 .. em laser_x laser_y laser_theta robot_x robot_y robot_theta tv rv forward side turn
//   timestamp host logger_timestamp
CarmenScan parse_robotlaser(const std::vector<std::string_view>& t) {
  need(t, 9, "ROBOTLASER1");
  CarmenScan s;
  s.angle_min = number(t[2], "ROBOTLASER1 start angle");
  s.angle_increment = number(t[4], "ROBOTLASER1 angular resolution");
  s.max_range = number(t[5], "ROBOTLASER1 maximum range");
  const int n = count(t[8], "ROBOTLASER1 reading count");
  if (!beam_angles_finite(s.angle_min, s.angle_increment, static_cast<std::size_t>(n))) {
    throw Bad{"ROBOTLASER1 angles overflow: start " + std::string(t[2]) + ", resolution " +
              std::string(t[4])};
  }
  need(t, 10 + static_cast<std::size_t>(n), "ROBOTLASER1");
  for (int k = 0; k < n; ++k) s.ranges.push_back(number(t[9 + k], "ROBOTLASER1 range"));
  const std::size_t m_at = 9 + static_cast<std::size_t>(n);
  const int m = count(t[m_at], "ROBOTLASER1 remission count");
  const std::size_t rest = m_at + 1 + static_cast<std::size_t>(m);
  need(t, rest + 12, "ROBOTLASER1");
  const Pose2D laser = pose_at(t, rest, "ROBOTLASER1 laser pose");
  s.odometry = pose_at(t, rest + 3, "ROBOTLASER1 robot pose");
  s.laser_mount = (s.odometry.inverse() * laser).normalized();
  s.timestamp = number(t.size() > rest + 13 ? t[rest + 13] : t[rest + 11], "ROBOTLASER1 timestamp");
  return s;
}

}  // namespace

void carmen_flaser_layout(int n, double& angle_min, double& angle_increment) {
  angle_min = -std::numbers::pi / 2.0;
  if (n < 2) {  // one beam has no spacing (the parser refuses such scans)
    angle_increment = 0.0;
    return;
  }
  angle_increment = n % 2 == 1 ? std::numbers::pi / (n - 1) : std::numbers::pi / n;
}

CarmenLog parse_carmen_log(std::istream& in, const std::string& name) {
  CarmenLog log;
  std::vector<Pose2D> pending;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const auto t = split(line);
    if (t.empty() || t[0].front() == '#') continue;
    try {
      if (t[0] == "FLASER" || t[0] == "ROBOTLASER1") {
        CarmenScan s = t[0] == "FLASER" ? parse_flaser(t) : parse_robotlaser(t);
        s.line = line_no;
        log.scans.push_back(std::move(s));
        log.odom_between.push_back(std::move(pending));
        pending.clear();
      } else if (t[0] == "ODOM") {
        need(t, 4, "ODOM");
        pending.push_back(pose_at(t, 1, "ODOM pose"));
      } else if (t[0] == "PARAM") {
        need(t, 3, "PARAM");
        log.params[std::string(t[1])] = std::string(t[2]);
      }
    } catch (const Bad& b) {
      log.problems.push_back(name + ":" + std::to_string(line_no) + ": " + b.what);
    }
  }
  log.lines = static_cast<std::size_t>(line_no);
  return log;
}

CarmenLog read_carmen_log(const std::filesystem::path& path) {
  // zlib reads gzip and plain files alike.
  gzFile f = gzopen(path.c_str(), "rb");
  if (!f) throw std::runtime_error(path.string() + ": cannot open");
  gzbuffer(f, 1 << 17);
  std::string text;
  char buf[1 << 16];
  for (;;) {
    const int n = gzread(f, buf, sizeof buf);
    if (n < 0) {
      int err = 0;
      const std::string msg = gzerror(f, &err);
      gzclose(f);
      throw std::runtime_error(path.string() + ": cannot read: " + msg);
    }
    if (n == 0) break;
    text.append(buf, static_cast<std::size_t>(n));
  }
  int err = 0;
  const char* msg = gzerror(f, &err);
  const std::string message = msg ? msg : "";
  gzclose(f);
  // Z_BUF_ERROR: the gzip stream ends early (a file cut short). What came before is used, and
  // the cut is a problem like a bad line, so that a shortened log is never taken for complete.
  if (err != Z_OK && err != Z_BUF_ERROR) {
    throw std::runtime_error(path.string() + ": " + message);
  }
  if (err == Z_BUF_ERROR) {
    // The line the cut went through may still parse (a number cut short is a number): drop it.
    const std::size_t end = text.rfind('\n');
    text.resize(end == std::string::npos ? 0 : end + 1);
  }
  std::istringstream in(std::move(text));
  CarmenLog log = parse_carmen_log(in, path.string());
  if (err == Z_BUF_ERROR) {
    log.problems.push_back(path.string() + ":" + std::to_string(log.lines + 1) +
                           ": the gzip stream is cut short here (" + message +
                           "); the rest of the log is missing");
  }
  return log;
}

double carmen_no_return_threshold(const CarmenLog& log) {
  double top = -INFINITY;
  for (const auto& s : log.scans) {
    for (double r : s.ranges) top = std::max(top, r);
  }
  if (!std::isfinite(top)) return INFINITY;
  // Millimetre bins of the readings near the top (the rule of common.py).
  // Keys are whole millimetres as doubles: an integer key would overflow for absurd readings.
  std::map<double, int> counts;
  for (const auto& s : log.scans) {
    for (double r : s.ranges) {
      const double v = std::round(r * 1000.0);
      if (v / 1000.0 >= 0.98 * std::round(top * 1000.0) / 1000.0) ++counts[v];
    }
  }
  int most = 0;
  for (const auto& [v, c] : counts) most = std::max(most, c);
  const double need_count = std::max(5.0, 0.01 * most);
  for (const auto& [v, c] : counts) {
    if (c >= need_count) return v / 1000.0;
  }
  return top + 1.0;
}

CarmenOdometry carmen_odometry(const CarmenLog& log) {
  CarmenOdometry out;
  out.increments.resize(log.scans.size());
  const auto& scans = log.scans;
  auto same = [](const Pose2D& a, const Pose2D& b) {
    return std::abs(a.x - b.x) < 1e-6 && std::abs(a.y - b.y) < 1e-6 &&
           std::abs(normalize_angle(a.theta - b.theta)) < 1e-6;
  };
  // Restart mode when nearly every chain restarts (a bad ODOM line must not switch a corrected
  // log to its odometry fields, which are then the corrected poses); in it, a chain that does not
  // restart gives no increment.
  std::size_t chains = 0, restarting = 0;
  bool moving = false;
  for (std::size_t i = 1; i < scans.size(); ++i) {
    const auto& chain = log.odom_between[i];
    if (!chain.empty()) {
      ++chains;
      if (same(chain.front(), scans[i - 1].odometry)) ++restarting;
    }
    moving = moving || !same(scans[i].odometry, scans[i - 1].odometry);
  }
  if (chains > 0 && 10 * restarting >= 9 * chains) {
    out.source = "ODOM chain";
    for (std::size_t i = 1; i < scans.size(); ++i) {
      const auto& chain = log.odom_between[i];
      if (chain.size() >= 2 && same(chain.front(), scans[i - 1].odometry))
        out.increments[i] = (chain.front().inverse() * chain.back()).normalized();
    }
  } else if (moving) {
    out.source = "scan odometry fields";
    for (std::size_t i = 1; i < scans.size(); ++i) {
      out.increments[i] = (scans[i - 1].odometry.inverse() * scans[i].odometry).normalized();
    }
  } else {
    out.source = "none";
  }
  return out;
}

Pose2D carmen_laser_mount(const CarmenLog& log) {
  auto param = [&](const char* key) {
    const auto it = log.params.find(key);
    if (it == log.params.end()) return 0.0;
    double v = 0.0;
    const auto [p, ec] =
        std::from_chars(it->second.data(), it->second.data() + it->second.size(), v);
    return ec == std::errc() && std::isfinite(v) ? v : 0.0;
  };
  return {param("robot_frontlaser_offset"), param("robot_frontlaser_side_offset"),
          normalize_angle(param("robot_frontlaser_angular_offset"))};
}

PointScan carmen_points(const CarmenScan& scan, double min_range, double max_range,
                        double no_return) {
  double hi = std::min(no_return, max_range);
  if (scan.max_range > 0.0) hi = std::min(hi, scan.max_range);
  PointScan pts;
  pts.reserve(scan.ranges.size());
  for (std::size_t k = 0; k < scan.ranges.size(); ++k) {
    const double r = scan.ranges[k];
    if (!(r >= min_range && r < hi)) continue;
    const double a = scan.angle_min + scan.angle_increment * static_cast<double>(k);
    if (!std::isfinite(a)) continue;  // a scan not from the parser, whose angles overflow
    pts.emplace_back(r * std::cos(a), r * std::sin(a));
  }
  return pts;
}

}  // namespace nlocsm::io
