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
  s.ipc_timestamp = number(t[rest + 6], "FLASER timestamp");
  s.timestamp = t.size() > rest + 8 ? number(t[rest + 8], "FLASER timestamp") : s.ipc_timestamp;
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
  s.ipc_timestamp = number(t[rest + 11], "ROBOTLASER1 timestamp");
  s.timestamp =
      t.size() > rest + 13 ? number(t[rest + 13], "ROBOTLASER1 timestamp") : s.ipc_timestamp;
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

namespace {

// What one line of a log holds.
enum class LineKind { kNothing, kScan, kOdom, kParam };

// Parses one line; throws Bad on a malformed message.
LineKind parse_line(std::string_view line, CarmenScan& scan, Pose2D& odom,
                    std::pair<std::string, std::string>& param) {
  const auto t = split(line);
  if (t.empty() || t[0].front() == '#') return LineKind::kNothing;
  if (t[0] == "FLASER" || t[0] == "ROBOTLASER1") {
    scan = t[0] == "FLASER" ? parse_flaser(t) : parse_robotlaser(t);
    return LineKind::kScan;
  }
  if (t[0] == "ODOM") {
    need(t, 4, "ODOM");
    odom = pose_at(t, 1, "ODOM pose");
    return LineKind::kOdom;
  }
  if (t[0] == "PARAM") {
    need(t, 3, "PARAM");
    param = {std::string(t[1]), std::string(t[2])};
    return LineKind::kParam;
  }
  return LineKind::kNothing;
}

// Feeds one line to the state both readers keep; true when it completed a scan.
bool take_line(std::string_view line, int line_no, const std::string& name, CarmenScan& scan,
               std::vector<Pose2D>& pending, std::map<std::string, std::string>& params,
               std::vector<std::string>& problems) {
  Pose2D odom;
  std::pair<std::string, std::string> param;
  try {
    switch (parse_line(line, scan, odom, param)) {
      case LineKind::kScan:
        scan.line = line_no;
        return true;
      case LineKind::kOdom:
        pending.push_back(odom);
        break;
      case LineKind::kParam:
        params[param.first] = param.second;
        break;
      case LineKind::kNothing:
        break;
    }
  } catch (const Bad& b) {
    problems.push_back(name + ":" + std::to_string(line_no) + ": " + b.what);
  }
  return false;
}

}  // namespace

CarmenLog parse_carmen_log(std::istream& in, const std::string& name) {
  CarmenLog log;
  std::vector<Pose2D> pending;
  std::string line;
  int line_no = 0;
  CarmenScan scan;
  while (std::getline(in, line)) {
    ++line_no;
    if (take_line(line, line_no, name, scan, pending, log.params, log.problems)) {
      log.scans.push_back(std::move(scan));
      log.odom_between.push_back(std::move(pending));
      pending.clear();
    }
  }
  log.lines = static_cast<std::size_t>(line_no);
  return log;
}

CarmenLogReader::CarmenLogReader(const std::filesystem::path& path) : path_(path.string()) {
  // zlib reads gzip and plain files alike.
  gzFile f = gzopen(path.c_str(), "rb");
  if (!f) throw std::runtime_error(path_ + ": cannot open");
  gzbuffer(f, 1 << 17);
  file_ = f;
}

CarmenLogReader::~CarmenLogReader() {
  if (file_) gzclose(static_cast<gzFile>(file_));
}

bool CarmenLogReader::read_line(std::string& line) {
  for (;;) {
    const std::size_t end = buffer_.find('\n', at_);
    if (end != std::string::npos) {
      line.assign(buffer_, at_, end - at_);
      at_ = end + 1;
      return true;
    }
    if (eof_) {
      if (at_ >= buffer_.size()) return false;
      line.assign(buffer_, at_, std::string::npos);  // a last line without its newline
      at_ = buffer_.size();
      return true;
    }
    buffer_.erase(0, at_);
    at_ = 0;
    char chunk[1 << 16];
    const int n = gzread(static_cast<gzFile>(file_), chunk, sizeof chunk);
    if (n > 0) {
      buffer_.append(chunk, static_cast<std::size_t>(n));
      continue;
    }
    int err = 0;
    const char* msg = gzerror(static_cast<gzFile>(file_), &err);
    const std::string message = msg ? msg : "";
    eof_ = true;
    // Z_BUF_ERROR: the gzip stream ends early (a file cut short). What came before is used, and
    // the cut is a problem like a bad line, so that a shortened log is never taken for complete.
    if (n < 0 || (err != Z_OK && err != Z_BUF_ERROR)) {
      throw std::runtime_error(path_ + ": cannot read: " + message);
    }
    if (err == Z_BUF_ERROR) {
      // The line the cut went through may still parse (a number cut short is a number): drop it.
      buffer_.clear();
      at_ = 0;
      problems_.push_back(path_ + ":" + std::to_string(line_no_ + 1) +
                          ": the gzip stream is cut short here (" + message +
                          "); the rest of the log is missing");
    }
  }
}

bool CarmenLogReader::next(CarmenScan& scan, std::vector<Pose2D>& odom_before) {
  std::string line;
  while (read_line(line)) {
    ++line_no_;
    if (take_line(line, line_no_, path_, scan, pending_, params_, problems_)) {
      odom_before = std::move(pending_);
      pending_.clear();
      return true;
    }
  }
  return false;
}

CarmenLog read_carmen_log(const std::filesystem::path& path) {
  CarmenLogReader reader(path);
  CarmenLog log;
  CarmenScan scan;
  std::vector<Pose2D> odom;
  while (reader.next(scan, odom)) {
    log.scans.push_back(std::move(scan));
    log.odom_between.push_back(std::move(odom));
  }
  log.params = reader.params();
  log.problems = reader.problems();
  log.lines = reader.lines();
  return log;
}

void NoReturnDetector::add(double r) {
  // Millimetre bins of the readings near the top (the rule of common.py). Keys are whole
  // millimetres as doubles: an integer key would overflow for absurd readings.
  if (r > top_) {
    top_ = r;
    const double floor = 0.98 * std::round(top_ * 1000.0) / 1000.0;
    while (!counts_.empty() && counts_.begin()->first / 1000.0 < floor) counts_.erase(counts_.begin());
  }
  const double v = std::round(r * 1000.0);
  if (v / 1000.0 >= 0.98 * std::round(top_ * 1000.0) / 1000.0) ++counts_[v];
}

double NoReturnDetector::threshold() const {
  if (!std::isfinite(top_)) return INFINITY;
  int most = 0;
  for (const auto& [v, c] : counts_) most = std::max(most, c);
  const double need_count = std::max(5.0, 0.01 * most);
  for (const auto& [v, c] : counts_) {
    if (c >= need_count) return v / 1000.0;
  }
  return top_ + 1.0;
}

namespace {

// Closer than 1e-6 (m and rad): near() takes the tolerance itself, so the largest double below.
const double kSamePose = std::nextafter(1e-6, 0.0);

bool same_pose(const Pose2D& a, const Pose2D& b) {
  return near(a, b, kSamePose);
}

}  // namespace

void CarmenOdometryRule::add(const CarmenScan& scan, const std::vector<Pose2D>& odom_before) {
  if (have_previous_) {
    if (!odom_before.empty()) {
      ++chains_;
      if (same_pose(odom_before.front(), previous_)) ++restarting_;
    }
    moving_ = moving_ || !same_pose(scan.odometry, previous_);
  }
  have_previous_ = true;
  previous_ = scan.odometry;
}

bool CarmenOdometryRule::chain() const {
  // Restart mode when nearly every chain restarts (a bad ODOM line must not switch a corrected
  // log to its odometry fields, which are then the corrected poses).
  return chains_ > 0 && 10 * restarting_ >= 9 * chains_;
}

std::string CarmenOdometryRule::source() const {
  if (chain()) return "ODOM chain";
  return moving_ ? "scan odometry fields" : "none";
}

std::optional<Pose2D> CarmenOdometryRule::chain_increment(const Pose2D& previous_fields,
                                                          const std::vector<Pose2D>& chain) {
  if (chain.size() >= 2 && same_pose(chain.front(), previous_fields))
    return (chain.front().inverse() * chain.back()).normalized();
  return std::nullopt;
}

std::optional<Pose2D> CarmenOdometryPoses::pose(const CarmenScan& scan,
                                                const std::vector<Pose2D>& odom_before) {
  if (!use_) return std::nullopt;
  if (!chain_) return scan.odometry;
  std::optional<Pose2D> out;
  if (!have_previous_) {
    out = chained_;  // the first scan: the chain's origin
  } else if (const auto inc = CarmenOdometryRule::chain_increment(previous_fields_, odom_before)) {
    out = (chained_ * *inc).normalized();
  }
  have_previous_ = true;
  previous_fields_ = scan.odometry;
  pending_ = out;
  return out;
}

void CarmenOdometryPoses::after(const Pose2D& local_pose) {
  if (!use_ || !chain_) return;
  chained_ = pending_ ? *pending_ : (chained_ * (last_local_.inverse() * local_pose)).normalized();
  last_local_ = local_pose;
}

CarmenLogRules carmen_log_rules(const std::filesystem::path& path) {
  CarmenLogReader reader(path);
  CarmenLogRules rules;
  NoReturnDetector no_return;
  CarmenOdometryRule odometry;
  CarmenScan scan;
  std::vector<Pose2D> odom;
  bool mount = false;
  while (reader.next(scan, odom)) {
    if (rules.scans == 0) rules.first_stamp = scan.ipc_timestamp;
    rules.last_stamp = scan.ipc_timestamp;
    ++rules.scans;
    for (double r : scan.ranges) no_return.add(r);
    odometry.add(scan, odom);
    if (!mount && scan.laser_mount) {
      // ROBOTLASER1 states its mount; the front end takes one for the whole log: the first.
      rules.laser_mount = *scan.laser_mount;
      mount = true;
    }
  }
  rules.no_return = no_return.threshold();
  rules.odometry_chain = odometry.chain();
  rules.odometry_source = odometry.source();
  if (!mount) {
    CarmenLog params_only;
    params_only.params = reader.params();
    rules.laser_mount = carmen_laser_mount(params_only);
  }
  return rules;
}

double carmen_no_return_threshold(const CarmenLog& log) {
  NoReturnDetector d;
  for (const auto& s : log.scans) {
    for (double r : s.ranges) d.add(r);
  }
  return d.threshold();
}

CarmenOdometry carmen_odometry(const CarmenLog& log) {
  CarmenOdometry out;
  out.increments.resize(log.scans.size());
  CarmenOdometryRule rule;
  for (std::size_t i = 0; i < log.scans.size(); ++i) rule.add(log.scans[i], log.odom_between[i]);
  out.source = rule.source();
  for (std::size_t i = 1; i < log.scans.size(); ++i) {
    if (rule.chain()) {
      out.increments[i] =
          CarmenOdometryRule::chain_increment(log.scans[i - 1].odometry, log.odom_between[i]);
    } else if (out.source != "none") {
      out.increments[i] =
          (log.scans[i - 1].odometry.inverse() * log.scans[i].odometry).normalized();
    }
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
