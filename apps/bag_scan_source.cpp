// A ROS 1 bag as a ScanSource: bag::BagScanReader (nlocsm_rosbag), built only with ROS 1.

#include <algorithm>
#include <iostream>

#include "nlocsm/rosbag/bag_scan_reader.hpp"
#include "pose_argument.hpp"
#include "scan_source.hpp"

namespace nlocsm::app {
namespace {

bag::BagInputOptions bag_options(const InputOptions& o) {
  bag::BagInputOptions b;
  b.scan_topic = o.scan_topic;
  b.use_odometry = !o.no_odometry;
  b.odometry_topic = o.odom_topic;
  b.odom_frame = o.odom_frame;
  b.base_frame = o.base_frame;
  if (!o.laser_pose.empty()) {
    b.laser_pose = parse_pose_argument("--laser-pose", o.laser_pose,
                                       "metres, metres, radians in the base frame");
  }
  return b;
}

// "a 1, b 2" of the non-zero counts.
std::string nonzero(const std::map<std::string, std::size_t>& counts) {
  std::string out;
  for (const auto& [reason, n] : counts) {
    if (n == 0) continue;
    if (!out.empty()) out += ", ";
    out += reason + " " + std::to_string(n);
  }
  return out;
}

class BagScanSource : public ScanSource {
 public:
  BagScanSource(const std::string& path, const InputOptions& options)
      : path_(path), options_(bag_options(options)), reader_(path, options_) {}

  std::size_t scans() const override { return reader_.rules().scans; }
  Pose2D laser_mount() const override { return reader_.rules().laser_mount; }
  double first_stamp() const override { return reader_.rules().first_stamp; }
  double last_stamp() const override { return reader_.rules().last_stamp; }
  std::string odometry_source() const override { return reader_.rules().odometry_source; }

  bool next(slam::SlamScan& scan, const slam::RangeConfig& range) override {
    return reader_.next(scan, range);
  }

  void after(const Pose2D&) override {}  // odometry poses, nothing to bridge

  void report_problems(const std::string& command, bool quiet) const override {
    for (const std::string& p : reader_.problems()) std::cerr << command << ": " << p << "\n";
    const std::size_t n = reader_.problem_count();
    if (n > reader_.problems().size()) {
      std::cerr << command << ": ... and " << n - reader_.problems().size()
                << " more bad messages\n";
    }
    const bag::BagRules& r = reader_.rules();
    const bag::BagCounts& c = reader_.counts();
    if (!r.odometry_note.empty()) {
      std::cerr << command << ": " << path_ << ": " << r.odometry_note << "\n";
    } else if (c.without_odometry_total() > 0 && !quiet) {
      const std::size_t scans = c.without_odometry_total();
      std::cerr << command << ": " << path_ << ": " << scans << (scans == 1 ? " scan" : " scans")
                << " without odometry (" << nonzero(c.without_odometry)
                << "), predicted from the previous motion\n";
    }
  }

  void describe(nlohmann::json& summary) const override {
    const bag::BagRules& r = reader_.rules();
    const bag::BagCounts& c = reader_.counts();
    summary["input"] = "ros1_bag";
    summary["odometry"] = r.odometry_source;
    summary["bad_messages"] = c.bad_total();
    nlohmann::json topics = nlohmann::json::array();
    for (const bag::TopicInfo& t : r.topics) {
      topics.push_back({{"topic", t.name}, {"type", t.type}, {"messages", t.messages}});
    }
    const bool odometry_topic = options_.use_odometry && !options_.odometry_topic.empty();
    summary["bag"] = {
        {"scan_topic", r.scan_topic},
        {"scan_messages", r.scan_messages},
        {"good_scans", r.scans},
        {"odometry_topic", odometry_topic ? nlohmann::json(options_.odometry_topic) : nullptr},
        {"frames",
         {{"odom", options_.odom_frame}, {"base", options_.base_frame}, {"laser", r.laser_frame}}},
        {"laser_mount", {r.laser_mount.x, r.laser_mount.y, r.laser_mount.theta}},
        {"mount_source", r.mount_source},
        {"bad_messages", c.bad},
        {"scans_without_odometry", c.without_odometry},
        {"stamps_backwards", c.stamps_backwards},
        {"transforms", r.transforms},
        {"static_transforms", r.static_transforms},
        {"odometry_messages", r.odometry_messages},
        {"topics", topics}};
  }

 private:
  std::string path_;
  bag::BagInputOptions options_;
  bag::BagScanReader reader_;
};

}  // namespace

std::unique_ptr<ScanSource> open_ros1_bag(const std::string& path, const InputOptions& options) {
  return std::make_unique<BagScanSource>(path, options);
}

}  // namespace nlocsm::app
