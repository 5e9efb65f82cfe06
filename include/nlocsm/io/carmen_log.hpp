#pragma once
// Carmen logs (plain or gzip), as the shared benchmark tools read them (../shared/tools/common.py):
// FLASER and ROBOTLASER1 scans, ODOM, PARAM; other messages are ignored. The corrected poses a
// log may carry are not kept: nothing downstream can use them.

#include <cstddef>
#include <filesystem>
#include <cmath>
#include <istream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "nlocsm/point_scan.hpp"
#include "nlocsm/pose2d.hpp"

namespace nlocsm::io {

struct CarmenScan {
  std::vector<double> ranges;
  double angle_min = 0.0;  ///< of ranges[0], sensor frame
  double angle_increment = 0.0;
  double max_range = 0.0;             ///< ROBOTLASER1's; 0 for FLASER (unknown)
  Pose2D odometry;                    ///< FLASER odom fields, ROBOTLASER1 robot pose
  std::optional<Pose2D> laser_mount;  ///< ROBOTLASER1: laser pose in the robot frame
  double timestamp = 0.0;             ///< logger timestamp (the last time field)
  /// The ipc timestamp, the first of the three time fields: the benchmark relations' key.
  double ipc_timestamp = 0.0;
  int line = 0;                       ///< 1-based line of the file
};

struct CarmenLog {
  std::vector<CarmenScan> scans;
  /// ODOM poses logged after scan i - 1 and before scan i (file order), for each scan i.
  std::vector<std::vector<Pose2D>> odom_between;
  std::map<std::string, std::string> params;
  /// "FILE:LINE: what is wrong", one per skipped line.
  std::vector<std::string> problems;
  std::size_t lines = 0;
};

/// Throws std::runtime_error when the file cannot be opened or is not a readable (gzip) stream;
/// malformed lines are reported in `problems` and skipped.
CarmenLog read_carmen_log(const std::filesystem::path& path);

/// A Carmen log (plain or gzip) read a line at a time, for logs too long to hold: the same
/// messages, rules and problems as read_carmen_log, one scan at a time.
class CarmenLogReader {
 public:
  /// Throws std::runtime_error when the file cannot be opened.
  explicit CarmenLogReader(const std::filesystem::path& path);
  ~CarmenLogReader();
  CarmenLogReader(const CarmenLogReader&) = delete;
  CarmenLogReader& operator=(const CarmenLogReader&) = delete;

  /// The next scan and the ODOM poses logged after the previous scan (or the start) and before
  /// it; false at the end. Throws std::runtime_error when the stream cannot be read (not a cut:
  /// a gzip file cut short ends the log and is a problem).
  bool next(CarmenScan& scan, std::vector<Pose2D>& odom_before);
  /// The PARAM messages read so far.
  const std::map<std::string, std::string>& params() const { return params_; }
  /// "FILE:LINE: what is wrong", one per skipped line, so far.
  const std::vector<std::string>& problems() const { return problems_; }
  std::size_t lines() const { return static_cast<std::size_t>(line_no_); }

 private:
  /// The next complete line into `line`; false at the end.
  bool read_line(std::string& line);

  std::string path_;
  void* file_ = nullptr;  // gzFile
  std::string buffer_;
  std::size_t at_ = 0;
  bool eof_ = false;
  int line_no_ = 0;
  std::vector<Pose2D> pending_;
  std::map<std::string, std::string> params_;
  std::vector<std::string> problems_;
};

/// The no-return code (carmen_no_return_threshold's rule) from readings given one at a time.
class NoReturnDetector {
 public:
  void add(double reading);
  double threshold() const;

 private:
  double top_ = -INFINITY;
  std::map<double, int> counts_;  // millimetre bins within 2 % of the top
};

/// Which odometry a log has (carmen_odometry's rule), from its scans given in order with the
/// ODOM messages before each.
class CarmenOdometryRule {
 public:
  void add(const CarmenScan& scan, const std::vector<Pose2D>& odom_before);
  /// "ODOM chain", "scan odometry fields" or "none".
  std::string source() const;
  bool chain() const;
  /// In chain mode, scan's increment from the previous scan (whose odometry fields are given):
  /// between the first and the last ODOM before it when the first repeats those fields.
  static std::optional<Pose2D> chain_increment(const Pose2D& previous_fields,
                                               const std::vector<Pose2D>& odom_before);

 private:
  std::size_t chains_ = 0, restarting_ = 0;
  bool moving_ = false;
  bool have_previous_ = false;
  Pose2D previous_;
};

/// The scans' odometry as robot poses in one odometry frame, for slam::SlamScan. The scans'
/// odometry fields are such poses. An ODOM chain that restarts at every scan (the corrected
/// logs) gives increments: they are chained, and a scan without one (a bad line) is bridged by
/// the front end's own motion (after()), so that the chain goes on.
class CarmenOdometryPoses {
 public:
  /// `use` false: no odometry at all; `chain`: CarmenLogRules::odometry_chain.
  CarmenOdometryPoses(bool use, bool chain) : use_(use), chain_(chain) {}
  /// The next scan's odometry pose, or nothing.
  std::optional<Pose2D> pose(const CarmenScan& scan, const std::vector<Pose2D>& odom_before);
  /// Then that scan's pose as the SLAM front end estimated it (SlamUpdate::local_pose).
  void after(const Pose2D& local_pose);

 private:
  bool use_, chain_;
  bool have_previous_ = false;
  Pose2D previous_fields_;
  Pose2D chained_;
  Pose2D last_local_;
  std::optional<Pose2D> pending_;
};

/// The log-wide rules of a Carmen file from one pass over it (for reading it as a stream):
/// scan count, no-return code, odometry source and laser mount, as read_carmen_log and the
/// functions below find them on the whole log.
struct CarmenLogRules {
  std::size_t scans = 0;
  double no_return = INFINITY;
  bool odometry_chain = false;  ///< ODOM chain mode (else the scans' odometry fields)
  std::string odometry_source;
  Pose2D laser_mount;
  double first_stamp = 0.0, last_stamp = 0.0;  ///< ipc timestamps of the first and last scan
};
CarmenLogRules carmen_log_rules(const std::filesystem::path& path);
/// The same from text; `name` prefixes the problems.
CarmenLog parse_carmen_log(std::istream& in, const std::string& name);

/// The angular layout of an n-reading FLASER: angle_min = -pi/2 over 180 degrees; 180 or 360
/// readings leave out the +90 degree beam, 181 or 361 include it.
void carmen_flaser_layout(int n, double& angle_min, double& angle_increment);

/// The smallest "no return" code of a log: among readings within 2 % of the largest, the values
/// (to 1 mm) that occur often (at least 5 times and 1 % as often as the most frequent); a
/// reading at or above it is no return. Largest + 1 when there is none.
double carmen_no_return_threshold(const CarmenLog& log);

/// Odometry increments: for each scan i >= 1 the robot's motion since scan i - 1, or nothing.
/// When the ODOM chain restarts at (at least 90 % of) the scans (its first message after scan
/// i - 1 repeats that scan's odometry fields, as in the shared corrected logs, whose odometry
/// fields are a copy of the corrected pose), the increment is between the first and the last
/// ODOM before scan i (none when the chain holds only the restart, or does not restart: a bad
/// line); otherwise it is between the scans' odometry fields. A log whose odometry fields never
/// change and that has no ODOM has no odometry.
struct CarmenOdometry {
  std::vector<std::optional<Pose2D>> increments;  ///< per scan; [0] is empty
  std::string source;  ///< "ODOM chain", "scan odometry fields" or "none"
};
CarmenOdometry carmen_odometry(const CarmenLog& log);

/// The front laser's pose in the robot frame from the PARAM messages robot_frontlaser_offset
/// (forward), robot_frontlaser_side_offset and robot_frontlaser_angular_offset; zero when absent.
Pose2D carmen_laser_mount(const CarmenLog& log);

/// A scan's valid readings as sensor-frame points: min_range <= r < min(no_return, max_range),
/// and below the scan's own maximum range when it states one; a reading whose angle overflows
/// (not from the parser, which refuses such scans) is skipped.
PointScan carmen_points(const CarmenScan& scan, double min_range, double max_range,
                        double no_return);

}  // namespace nlocsm::io
