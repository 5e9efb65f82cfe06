// A Carmen log as a ScanSource: io::carmen_log_rules for the first pass, io::CarmenLogReader
// and io::CarmenOdometryPoses for the second, exactly as nlocsm slam and localize read logs
// before bags were added (the same scans, points and odometry).

#include <stdexcept>

#include "nlocsm/io/carmen_log.hpp"
#include "scan_source.hpp"

namespace nlocsm::app {
namespace {

class CarmenScanSource : public ScanSource {
 public:
  CarmenScanSource(const std::string& path, bool use_odometry)
      : use_odometry_(use_odometry), rules_(io::carmen_log_rules(path)) {
    if (rules_.scans == 0) throw std::runtime_error(path + ": no FLASER or ROBOTLASER1 scan");
    reader_ = std::make_unique<io::CarmenLogReader>(path);
    odometry_ = std::make_unique<io::CarmenOdometryPoses>(use_odometry, rules_.odometry_chain);
  }

  std::size_t scans() const override { return rules_.scans; }
  Pose2D laser_mount() const override { return rules_.laser_mount; }
  double first_stamp() const override { return rules_.first_stamp; }
  double last_stamp() const override { return rules_.last_stamp; }
  std::string odometry_source() const override {
    return use_odometry_ ? rules_.odometry_source : std::string("not used");
  }

  bool next(slam::SlamScan& in, const slam::RangeConfig& range) override {
    if (!reader_->next(scan_, odom_before_)) return false;
    in.stamp = scan_.ipc_timestamp;
    in.points = io::carmen_points(scan_, range.min_range_m, range.max_range_m, rules_.no_return);
    in.odometry = odometry_->pose(scan_, odom_before_);
    return true;
  }

  bool skip() override {
    if (!reader_->next(scan_, odom_before_)) return false;
    odometry_->pose(scan_, odom_before_);  // an ODOM chain runs on from the log's start
    return true;
  }

  void after(const Pose2D& pose) override { odometry_->after(pose); }

  void report_problems(const std::string& command, bool) const override {
    report_first_problems(command, reader_->problems(), reader_->problems().size(), "bad lines");
  }

  void describe(nlohmann::json& summary) const override {
    summary["input"] = "carmen_log";
    summary["odometry"] = odometry_source();
    summary["no_return_m"] = rules_.no_return;
    summary["bad_lines"] = reader_->problems().size();
  }

 private:
  bool use_odometry_;
  io::CarmenLogRules rules_;
  std::unique_ptr<io::CarmenLogReader> reader_;
  std::unique_ptr<io::CarmenOdometryPoses> odometry_;
  io::CarmenScan scan_;
  std::vector<Pose2D> odom_before_;
};

}  // namespace

std::unique_ptr<ScanSource> open_carmen_log(const std::string& path, bool use_odometry) {
  return std::make_unique<CarmenScanSource>(path, use_odometry);
}

}  // namespace nlocsm::app
