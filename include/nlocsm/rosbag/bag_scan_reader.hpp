#pragma once
// A ROS 1 bag as the input of nlocsm slam and nlocsm localize, in two passes like a Carmen log
// (io::carmen_log_rules, then io::CarmenLogReader). The first pass (the constructor) reads the
// scan topic, /tf, /tf_static and the odometry topic: it loads every transform into a
// tf2::BufferCore, counts the good scans and finds the laser's mount. The second (next())
// streams the scans in the bag's order as slam::SlamScan: header stamp, points, and the
// odometry looked up at the header stamp.
//
// Bad messages are skipped and counted by reason (BagCounts::bad): unreadable ones, scans that
// laser_scan_rules.hpp refuses (bad_geometry, wrong_length), scans whose frame has no mount
// (no_mount: no transform from the base frame; tilted_mount: the laser's z axis more than
// kMaxMountTilt off the base's; other_mount: a second laser frame with another mount), and
// transforms or odometry messages tf2 would refuse. A scan whose odometry cannot be looked up
// (before the first odometry, after the last, frames not connected) is kept without odometry
// and counted (BagCounts::without_odometry): the SLAM predicts it from the previous motion.

#include <cstddef>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "nlocsm/pose2d.hpp"
#include "nlocsm/rosbag/bag_file.hpp"
#include "nlocsm/rosbag/bag_input_options.hpp"
#include "nlocsm/rosbag/transform_buffer.hpp"
#include "nlocsm/slam/slam.hpp"
#include "nlocsm/slam/slam_config.hpp"

namespace nlocsm::bag {

inline constexpr double kMaxMountTilt = 0.1;  ///< rad between the laser's and the base's z axes
inline constexpr std::size_t kProblemsKept = 20;

/// What holds for the whole bag, from the first pass.
struct BagRules {
  std::vector<TopicInfo> topics;
  std::string scan_topic;
  std::size_t scan_messages = 0;  ///< on the scan topic
  std::size_t scans = 0;          ///< the good ones: those next() gives
  /// Header stamps of the first and last good scan, in the bag's order.
  double first_stamp = 0.0, last_stamp = 0.0;
  std::string laser_frame;  ///< the frame_id of the first good scan (its mount is the run's)
  Pose2D laser_mount;       ///< the laser in the base frame
  /// "--laser-pose", "identity" (the scans are in the base frame), "/tf_static" or "/tf".
  std::string mount_source;
  /// "/tf odom -> base_link", "/odom (nav_msgs/Odometry odom -> base_link)" or "not used".
  std::string odometry_source;
  /// Empty, or why no scan will have odometry (for standard error).
  std::string odometry_note;
  std::size_t transforms = 0;         ///< /tf transforms loaded
  std::size_t static_transforms = 0;  ///< /tf_static transforms loaded
  std::size_t odometry_messages = 0;  ///< Odometry messages loaded
};

/// The counters of a read, by reason.
struct BagCounts {
  /// Messages skipped (for /tf and /tf_static: transforms), by reason; every reason is listed.
  std::map<std::string, std::size_t> bad;
  /// Scans given without odometry (kept): before_odometry, after_odometry,
  /// no_odometry_transform (the frames are not connected), odometry_lookup_failed, zero_stamp
  /// (a header stamp of 0, which tf2 would read as "the latest").
  std::map<std::string, std::size_t> without_odometry;
  /// Scans given whose stamp is earlier than the scan's given before (kept, in the bag's order).
  std::size_t stamps_backwards = 0;
  std::size_t bad_total() const;
  std::size_t without_odometry_total() const;
};

class BagScanReader {
 public:
  /// The first pass. Throws std::runtime_error with a message for the user when the bag cannot
  /// be read, has no such topic (bag_topics.hpp), or no good scan with a mount.
  BagScanReader(const std::filesystem::path& path, const BagInputOptions& options);
  ~BagScanReader();
  BagScanReader(const BagScanReader&) = delete;
  BagScanReader& operator=(const BagScanReader&) = delete;

  /// The bag's path and the options it is read with.
  const std::string& path() const { return name_; }
  const BagInputOptions& options() const { return options_; }
  const BagRules& rules() const { return rules_; }
  /// The next good scan: points within `range` (laser_scan_rules.hpp) and the odometry when
  /// asked for; false at the end. Throws std::runtime_error when the bag cannot be read further.
  bool next(slam::SlamScan& scan, const slam::RangeConfig& range);
  /// Passes the next good scan by as next() would, without its points: the counts are the same
  /// (bad messages, scans without odometry, stamps backwards); false at the end.
  bool skip();
  const BagCounts& counts() const { return counts_; }
  /// The first kProblemsKept problems, "BAG: /scan message 12 at 976052857.337530: what", of
  /// both passes; problem_count() says how many there were.
  const std::vector<std::string>& problems() const { return problems_; }
  std::size_t problem_count() const { return problem_count_; }

 private:
  struct FrameMount {    // what a scan frame's mount is
    std::string reason;  // empty: usable with the run's mount
    std::string what;    // the problem's text
  };
  struct FrameTally;        // a scan frame's good scans in the first pass
  struct PendingTransform;  // read in the first pass, loaded at its end
  void first_pass();
  void load_transforms(const std::vector<PendingTransform>& pending);
  void find_mounts(const std::vector<FrameTally>& frames);
  void find_odometry();
  const LaserScanMessage* next_good();  // the next good scan's message, counted; null at the end
  std::optional<Pose2D> odometry_at(const Stamp& stamp);
  void passed(double stamp);  // a scan given or skipped at `stamp`
  void bad(const std::string& reason, const std::string& topic, std::size_t index,
           const Stamp* stamp, const std::string& what);

  std::string name_;
  BagInputOptions options_;
  BagFile file_;
  BagRules rules_;
  BagCounts counts_;
  std::vector<std::string> problems_;
  std::size_t problem_count_ = 0;
  std::unique_ptr<TransformBuffer> tf_;           // /tf and /tf_static
  std::unique_ptr<TransformBuffer> odometry_;     // the Odometry topic's poses
  std::string odometry_parent_, odometry_child_;  // frames looked up for the odometry
  std::optional<Stamp> odometry_latest_;          // the odometry's latest time
  std::map<std::string, FrameMount> frames_;
  std::unique_ptr<MessageReader> scans_;  // the second pass
  BagMessage message_;
  std::size_t scan_index_ = 0;
  bool have_stamp_ = false;
  double last_stamp_ = 0.0;
};

}  // namespace nlocsm::bag
