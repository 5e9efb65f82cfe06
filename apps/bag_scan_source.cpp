// A ROS 1 bag as a ScanSource: bag::BagScanReader (nlocsm_rosbag), built only with ROS 1.

#include <algorithm>
#include <iostream>

#include "nlocsm/rosbag/bag_scan_reader.hpp"
#include "pose_argument.hpp"
#include "scan_source.hpp"

namespace nlocsm::app {
namespace {

// The kept problems are all the ones shown.
static_assert(bag::kProblemsKept >= kProblemsShown);

bag::BagInputOptions bag_options(const InputOptions& o) {
  bag::BagInputOptions b = o.bag;
  b.use_odometry = !o.no_odometry;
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
      : reader_(path, bag_options(options)) {}

  std::size_t scans() const override { return reader_.rules().scans; }
  Pose2D laser_mount() const override { return reader_.rules().laser_mount; }
  double first_stamp() const override { return reader_.rules().first_stamp; }
  double last_stamp() const override { return reader_.rules().last_stamp; }
  std::string odometry_source() const override { return reader_.rules().odometry_source; }

  bool next(slam::SlamScan& scan, const slam::RangeConfig& range) override {
    return reader_.next(scan, range);
  }
  bool skip() override { return reader_.skip(); }

  void after(const Pose2D&) override {}  // odometry poses, nothing to bridge

  void report_problems(const std::string& command, bool quiet) const override {
    report_first_problems(command, reader_.problems(), reader_.problem_count(), "bad messages");
    const bag::BagRules& r = reader_.rules();
    const bag::BagCounts& c = reader_.counts();
    const std::string& path = reader_.path();
    if (!r.odometry_note.empty()) {
      std::cerr << command << ": " << path << ": " << r.odometry_note << "\n";
    } else if (c.without_odometry_total() > 0 && !quiet) {
      const std::size_t scans = c.without_odometry_total();
      std::cerr << command << ": " << path << ": " << scans << (scans == 1 ? " scan" : " scans")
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
    const bag::BagInputOptions& o = reader_.options();
    summary["bag"] = {
        {"scan_topic", r.scan_topic},
        {"scan_messages", r.scan_messages},
        {"good_scans", r.scans},
        {"odometry_topic", o.uses_odometry_topic() ? nlohmann::json(o.odometry_topic) : nullptr},
        {"frames", {{"odom", o.odom_frame}, {"base", o.base_frame}, {"laser", r.laser_frame}}},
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
  bag::BagScanReader reader_;
};

}  // namespace

std::unique_ptr<ScanSource> open_ros1_bag(const std::string& path, const InputOptions& options) {
  return std::make_unique<BagScanSource>(path, options);
}

}  // namespace nlocsm::app
