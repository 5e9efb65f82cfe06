// Streaming SLAM from your own program: a Carmen log read scan by scan (as a robot's driver
// would deliver them), each scan handed to nlocsm::slam::Slam with its odometry, the pose and
// the back end's lag printed as they come, the final trajectory and map written at the end.
//
//   slam_stream LOG [OUT_DIR]      e.g. slam_stream examples/cpp/data/office.log.gz out

#include <cstdio>
#include <filesystem>
#include <string>

#include "nlocsm/io/carmen_log.hpp"
#include "nlocsm/io/carmen_slam.hpp"
#include "nlocsm/io/map_io.hpp"
#include "nlocsm/slam/slam.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: slam_stream LOG [OUT_DIR]\n");
    return 2;
  }
  namespace io = nlocsm::io;
  namespace slam = nlocsm::slam;
  const std::filesystem::path out = argc > 2 ? argv[2] : "slam-stream-out";
  try {
    // One pass for what holds for the whole log (no-return code, odometry, laser mount) ...
    const io::CarmenLogRules rules = io::carmen_log_rules(argv[1]);
    slam::SlamConfig config;  // the documented defaults (slam_config.hpp)
    slam::Slam slam(config, rules.laser_mount);
    // ... then the scans one by one.
    io::CarmenLogReader reader(argv[1]);
    io::CarmenOdometryPoses odometry(true, rules.odometry_chain);
    io::CarmenScan scan;
    std::vector<nlocsm::Pose2D> odom_before;
    std::vector<double> stamps;
    while (reader.next(scan, odom_before)) {
      slam::SlamScan in;
      in.stamp = scan.ipc_timestamp;
      in.points = io::carmen_points(scan, config.range.min_range_m, config.range.max_range_m,
                                    rules.no_return);
      in.odometry = odometry.pose(scan, odom_before);
      const slam::SlamUpdate u = slam.add_scan(in);  // never waits for the back end
      odometry.after(u.local_pose);
      stamps.push_back(in.stamp);
      if (u.index % 200 == 0) {
        std::printf("scan %5zu  x %8.3f m  y %8.3f m  theta %7.4f rad  sigma_x %.3f m  %s%s  "
                    "back end %zu nodes behind\n",
                    u.index, u.pose.x, u.pose.y, u.pose.theta, std::sqrt(u.covariance(0, 0)),
                    slam::to_string(u.outcome), u.node ? ", node" : "", u.lag.nodes_waiting);
      }
    }
    for (const std::string& p : reader.problems()) std::fprintf(stderr, "%s\n", p.c_str());
    slam.finish();  // the final optimisation
    std::filesystem::create_directories(out);
    std::vector<nlocsm::Pose2D> poses;
    for (const slam::TrajectoryPose& p : slam.trajectory()) poses.push_back(p.pose);
    io::write_stamped_trajectory(out / "trajectory-stamp.txt", stamps, poses);
    const nlocsm::ProbabilityGrid map = slam.map();
    if (!map.empty()) io::save_map(map, out / "map.yaml");
    const slam::SlamStats st = slam.stats();
    std::printf("%zu scans, %zu nodes, %zu loop closures; trajectory and map in %s\n", st.scans,
                st.nodes, st.back_end.accepted, out.string().c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "slam_stream: %s\n", e.what());
    return 1;
  }
  return 0;
}
