#pragma once
// The input of nlocsm slam and nlocsm localize: a Carmen log or a ROS 1 bag (told apart by
// their content: a bag starts with "#ROSBAG V"), read in two passes: opening it finds what holds
// for the whole input (scan count, laser mount, odometry source), then next() gives one scan at
// a time as slam::SlamScan, as a robot would.

#include <CLI/CLI.hpp>

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "nlocsm/pose2d.hpp"
#include "nlocsm/rosbag/bag_input_options.hpp"
#include "nlocsm/slam/slam.hpp"
#include "nlocsm/slam/slam_config.hpp"

namespace nlocsm::app {

/// How to read the input: --no-odometry and the ROS bag options.
struct InputOptions {
  bool no_odometry = false;
  /// --scan-topic, --odom-topic, --odom-frame and --base-frame; a bag is opened with them,
  /// use_odometry from no_odometry and laser_pose from the one below.
  bag::BagInputOptions bag;
  std::string laser_pose;  ///< --laser-pose as given: "x,y,theta", or empty
  /// The bag options the user gave (a Carmen log refuses them).
  std::vector<const CLI::Option*> bag_options;
  std::vector<std::string> bag_options_given() const;
};

/// --scan-topic, --odom-topic, --odom-frame, --base-frame, --laser-pose into `options` (which
/// must outlive parsing).
void add_bag_options(CLI::App& cmd, InputOptions& options);

class ScanSource {
 public:
  virtual ~ScanSource() = default;
  /// The scans next() will give.
  virtual std::size_t scans() const = 0;
  virtual Pose2D laser_mount() const = 0;
  /// Stamps of the first and last scan.
  virtual double first_stamp() const = 0;
  virtual double last_stamp() const = 0;
  /// Which odometry the scans come with ("not used" under --no-odometry).
  virtual std::string odometry_source() const = 0;
  /// The next scan: stamp, points within `range`, odometry; false at the end.
  virtual bool next(slam::SlamScan& scan, const slam::RangeConfig& range) = 0;
  /// Passes the next scan by without building its points (a Carmen ODOM chain still chains
  /// its odometry, as next() would); false at the end.
  virtual bool skip() = 0;
  /// The pose the SLAM or the localizer gave the scan next() gave last (a Carmen ODOM chain
  /// bridges a bad line with it).
  virtual void after(const Pose2D& pose) = 0;
  /// The problems on standard error, "COMMAND: ...": the first 20, then how many more; `quiet`
  /// leaves out what is no problem (a bag's scans without odometry).
  virtual void report_problems(const std::string& command, bool quiet) const = 0;
  /// The input's fields of summary.json.
  virtual void describe(nlohmann::json& summary) const = 0;
};

/// How many problems report_problems shows before "... and N more".
inline constexpr std::size_t kProblemsShown = 20;

/// The first kProblemsShown of `problems` on standard error, "COMMAND: problem", then
/// "COMMAND: ... and N more WHAT" when there were `count` in all and N were not shown.
void report_first_problems(const std::string& command, const std::vector<std::string>& problems,
                           std::size_t count, const std::string& what);

/// Whether the file starts as a ROS bag does ("#ROSBAG V").
bool is_ros1_bag(const std::string& path);

/// Opens `path` and makes the first pass; throws std::runtime_error with a message for the user
/// (unreadable input, no scan, a bag option for a Carmen log, a bag in a build without ROS).
std::unique_ptr<ScanSource> open_scan_source(const std::string& path, const InputOptions& options);

/// The two kinds (carmen_scan_source.cpp, bag_scan_source.cpp).
std::unique_ptr<ScanSource> open_carmen_log(const std::string& path, bool use_odometry);
std::unique_ptr<ScanSource> open_ros1_bag(const std::string& path, const InputOptions& options);

}  // namespace nlocsm::app
