// nlocsm_node on the real middleware: a rosmaster of the test's own, the node and rosbag's player
// as processes, the checks through the test's own roscpp node. The data (ctest fixture
// ros_node_data, prepare_node_data.sh): the first minutes of ../shared's intel bag as a bag of
// their own, and nlocsm slam's result on it.
//
//   NodeSlam          the node on the excerpt played at 10x (run directly: its exit status)
//   NodeLaunch        slam_bag.launch (roslaunch finds the node by its package)
//   NodeLocalization  localization.launch on nlocsm slam's map: /initialpose, global fix
//
// No assertion on time: the waits only guard against a hang.

#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/LaserScan.h>
#include <std_srvs/Empty.h>
#include <std_srvs/Trigger.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2/utils.h>

#include "child_process.hpp"
#include "node_observer.hpp"
#include "ros_master.hpp"
#include "stamped_trajectory.hpp"

namespace nlocsm_test {
namespace {

std::string g_out;  // this run's folder (--out)
const std::string kData = NLOCSM_NODE_TEST_DATA;
const std::string kExcerpt = kData + "/excerpt.bag";
const std::string kReference = kData + "/reference";
const std::string kNode = NLOCSM_NODE_EXECUTABLE;
const std::string kCli = NLOCSM_CLI;

// Guards against a hang (wall seconds), generous: a slow machine is not a failure.
constexpr double kGuard = 300.0;

bool exists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

std::size_t count_scans(const std::string& bag_path) {
  rosbag::Bag bag(bag_path, rosbag::bagmode::Read);
  rosbag::View view(bag, rosbag::TopicQuery("/scan"));
  return view.size();
}

// The first and the last record time of the bag.
std::pair<double, double> bag_span(const std::string& bag_path) {
  rosbag::Bag bag(bag_path, rosbag::bagmode::Read);
  rosbag::View view(bag);
  return {view.getBeginTime().toSec(), view.getEndTime().toSec()};
}

// Every scan the node has seen is accounted for: processed, dropped or skipped, none waiting.
bool settled(const NodeObserver& o, std::size_t received) {
  return o.value("scans_received") == static_cast<double>(received) &&
         o.value("scans_waiting_for_transforms") == 0.0 &&
         o.value("scans_processed") + o.value("scans_dropped") + o.value("scans_skipped_bad") ==
             static_cast<double>(received);
}

// Settled with whatever the node has received, the count unchanged over two statuses.
bool settle(const NodeObserver& o) {
  double last = -1.0;
  std::size_t seen = 0;
  return wait_until(
      [&] {
        const double r = o.value("scans_received");
        if (o.statuses() == seen) return false;
        seen = o.statuses();
        const bool same = r == last;
        last = r;
        return same && r >= 0.0 && settled(o, static_cast<std::size_t>(r));
      },
      kGuard);
}

sensor_msgs::LaserScan good_scan(double stamp, const std::string& frame) {
  sensor_msgs::LaserScan s;
  s.header.stamp = ros::Time(stamp);
  s.header.frame_id = frame;
  s.angle_min = static_cast<float>(-M_PI / 2);
  s.angle_increment = static_cast<float>(M_PI / 180);
  s.angle_max = s.angle_min + 179 * s.angle_increment;
  s.range_min = 0.0f;
  s.range_max = 20.0f;
  s.ranges.assign(180, 3.0f);
  return s;
}

// Publishes on /scan once the node listens; the publisher is returned, to be kept until the
// node has them (a publisher that goes at once may take its queue with it).
ros::Publisher publish_scans(const std::vector<sensor_msgs::LaserScan>& scans) {
  ros::NodeHandle nh;
  ros::Publisher pub = nh.advertise<sensor_msgs::LaserScan>("/scan", 10);
  EXPECT_TRUE(wait_until([&] { return pub.getNumSubscribers() > 0; }, kGuard));
  for (const auto& s : scans) pub.publish(s);
  return pub;
}

// The three kinds of bad scan: readings of the wrong count, angle_increment 0, and a frame that
// no transform reaches.
std::vector<sensor_msgs::LaserScan> bad_scans(double stamp) {
  sensor_msgs::LaserScan wrong_length = good_scan(stamp, "base_link");
  wrong_length.ranges.resize(90);
  sensor_msgs::LaserScan no_increment = good_scan(stamp + 0.01, "base_link");
  no_increment.angle_increment = 0.0f;
  sensor_msgs::LaserScan no_transform = good_scan(stamp + 0.02, "nowhere");
  return {wrong_length, no_increment, no_transform};
}

struct LocalizedScan {
  std::string stamp_text;
  double x = 0.0, y = 0.0, yaw = 0.0;
  std::string state;
};

// nlocsm localize's scans.txt: `index stamp x y theta state ...`.
std::vector<LocalizedScan> read_localized(const std::string& path) {
  std::vector<LocalizedScan> out;
  std::ifstream in(path);
  std::string line, index;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    LocalizedScan l;
    s >> index >> l.stamp_text >> l.x >> l.y >> l.yaw >> l.state;
    if (s) out.push_back(l);
  }
  return out;
}

// How many of `poses` lie within the tolerances of the reference pose of the same stamp.
struct Agreement {
  std::size_t compared = 0, within = 0;
  double worst_m = 0.0;
};

// A localizer on the map the same scans built sees the same poses to about a cell (5 cm) and
// a degree: 3 cells and 3 degrees leave room for the map's own blur.
constexpr double kAgreeM = 0.15;
constexpr double kAgreeRad = 0.05;

Agreement agreement(const std::vector<StampedPose>& reference, double stamp, double x, double y,
                    double yaw, Agreement a) {
  const auto r = pose_at(reference, stamp);
  if (!r) return a;
  ++a.compared;
  const double d = std::hypot(x - r->x, y - r->y);
  a.worst_m = std::max(a.worst_m, d);
  if (d <= kAgreeM && std::abs(angle_difference(yaw, r->yaw)) <= kAgreeRad) ++a.within;
  return a;
}

// nlocsm localize on a map (or a saved session) from the first scan's pose, which both the node
// and nlocsm slam start at (0, 0, 0): the scans track, where nlocsm slam saw them.
void expect_cli_localizes_on(const std::vector<std::string>& map_args, const std::string& out) {
  std::vector<std::string> argv = {kCli, "localize"};
  argv.insert(argv.end(), map_args.begin(), map_args.end());
  argv.insert(argv.end(), {kExcerpt, "--initial", "0,0,0", "--out", out, "-q"});
  ChildProcess cli(argv, out + ".log");
  const auto status = cli.wait(kGuard);
  ASSERT_TRUE(status.has_value());
  ASSERT_EQ(*status, 0) << read_text(cli.log());
  const std::vector<LocalizedScan> scans = read_localized(out + "/scans.txt");
  const std::vector<StampedPose> reference =
      read_stamped_trajectory(kReference + "/trajectory-stamp.txt");
  ASSERT_FALSE(scans.empty());
  // Every scan keeps its pose: tracking, or uncertain (a loose fit in a corridor, a quarter of
  // the scans on nlocsm slam's own map too), never lost.
  std::size_t held = 0;
  Agreement a;
  for (const LocalizedScan& s : scans) {
    if (s.state == "tracking" || s.state == "uncertain") ++held;
    a = agreement(reference, std::stod(s.stamp_text), s.x, s.y, s.yaw, a);
  }
  EXPECT_EQ(scans.size(), reference.size());
  EXPECT_EQ(held, scans.size());
  EXPECT_GE(a.within, a.compared * 95 / 100)
      << "of " << a.compared << " within " << kAgreeM << " m; worst " << a.worst_m << " m";
}

bool trigger(const std::string& service, std::string& message) {
  std_srvs::Trigger t;
  if (!ros::service::waitForService(service, ros::Duration(kGuard))) return false;
  if (!ros::service::call(service, t)) return false;
  message = t.response.message;
  return t.response.success;
}

// ---------------------------------------------------------------------------------------------

class NodeSlam : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!exists(kExcerpt)) return;
    scans_ = count_scans(kExcerpt);
    observer_ = std::make_unique<NodeObserver>("/nlocsm");
    ros::param::set("/use_sim_time", true);
    node_ = std::make_unique<ChildProcess>(
        std::vector<std::string>{kNode, "__name:=nlocsm", "_map_update_interval:=1.0",
                                 "_trajectory_file:=" + g_out + "/node-trajectory.txt",
                                 "_scan_log_file:=" + g_out + "/node-scans.txt"},
        g_out + "/node.log");
    // The player starts once the node listens to /scan and /tf (its /odom is not played: no
    // one listens to it).
    ChildProcess player({"rosbag", "play", "-q", "--clock", "--wait-for-subscribers", "-r", "10",
                         kExcerpt, "--topics", "/scan", "/tf"},
                        g_out + "/player.log");
    // (A node that died leaves the player waiting for it: no need to wait for the guard.)
    wait_until([&] { return player.wait(0.0).has_value() || !node_->running(); }, kGuard);
    played_ = player.wait(0.0) == 0;
    settled_ = played_ && wait_until([] { return settled(*observer_, scans_); }, kGuard);
  }
  static void TearDownTestSuite() {
    node_.reset();  // stopped, if a test has not already
    observer_.reset();
  }
  void SetUp() override {
    if (!exists(kExcerpt)) GTEST_SKIP() << kExcerpt << " absent (../shared's intel bag)";
    ASSERT_TRUE(played_) << read_text(g_out + "/player.log");
    ASSERT_TRUE(settled_) << "the node did not account for every scan: " << read_text(node_->log());
  }

  static inline std::size_t scans_ = 0;
  static inline bool played_ = false, settled_ = false;
  static inline std::unique_ptr<NodeObserver> observer_;
  static inline std::unique_ptr<ChildProcess> node_;
};

TEST_F(NodeSlam, LatchedMapArrives) {
  // A subscriber that comes after the run gets the last map: latched.
  const auto map = latched_map("/map", kGuard);
  ASSERT_TRUE(map.has_value());
  EXPECT_EQ(map->header.frame_id, "map");
  EXPECT_FLOAT_EQ(map->info.resolution, 0.05f);
  ASSERT_EQ(map->data.size(), static_cast<std::size_t>(map->info.width) * map->info.height);
  std::size_t unknown = 0, free = 0, occupied = 0;
  for (const std::int8_t c : map->data) {
    if (c < 0) {
      ++unknown;
    } else if (c < 20) {
      ++free;
    } else if (c > 65) {
      ++occupied;
    }
  }
  // Three minutes of a building: rooms and corridors (tens of m^2 free), walls around them.
  EXPECT_GT(free, 20000u);
  EXPECT_GT(occupied, 1000u);
  EXPECT_GT(unknown, 0u);
}

TEST_F(NodeSlam, EveryScanProcessedNoneDropped) {
  EXPECT_EQ(observer_->value("scans_received"), static_cast<double>(scans_));
  EXPECT_EQ(observer_->value("scans_processed"), static_cast<double>(scans_));
  EXPECT_EQ(observer_->value("scans_dropped"), 0.0);
  EXPECT_EQ(observer_->value("scans_skipped_bad"), 0.0);
  EXPECT_EQ(observer_->value("scans_without_odometry"), 0.0);
  EXPECT_GE(observer_->value("back_end_nodes_waiting"), 0.0);  // the lag is reported
  EXPECT_GE(observer_->value("back_end_seconds_behind"), 0.0);
  // Every scan's pose came through the transport, with a covariance.
  ASSERT_TRUE(wait_until([] { return observer_->poses().size() >= scans_; }, kGuard));
  const auto poses = observer_->poses();
  EXPECT_EQ(poses.size(), scans_);
  for (const auto& p : poses) {
    ASSERT_EQ(p.header.frame_id, "map");
    ASSERT_GT(p.pose.covariance[0], 0.0);
    ASSERT_GT(p.pose.covariance[7], 0.0);
    ASSERT_GT(p.pose.covariance[35], 0.0);
  }
}

TEST_F(NodeSlam, SaveMapWritesAPairTheCliReads) {
  const std::string prefix = g_out + "/saved-map";
  ros::param::set("/nlocsm/map_file_prefix", prefix);  // read at the call
  std::string message;
  ASSERT_TRUE(trigger("/nlocsm/save_map", message)) << message;
  EXPECT_TRUE(contains(message, prefix + ".yaml")) << message;
  ASSERT_TRUE(exists(prefix + ".yaml"));
  ASSERT_TRUE(exists(prefix + ".pgm"));
  expect_cli_localizes_on({prefix + ".yaml"}, g_out + "/localize-saved-map");
}

TEST_F(NodeSlam, SaveStateWritesASession) {
  const std::string path = g_out + "/session.state";
  ros::param::set("/nlocsm/state_file", path);
  std::string message;
  ASSERT_TRUE(trigger("/nlocsm/save_state", message)) << message;
  EXPECT_EQ(read_text(path).substr(0, 8), "NLOCSMST");
  expect_cli_localizes_on({"--state", path}, g_out + "/localize-saved-state");
}

TEST_F(NodeSlam, BadMessagesAreSkipped) {
  const ros::Publisher pub = publish_scans(bad_scans(bag_span(kExcerpt).second + 1.0));
  ASSERT_TRUE(wait_until(
      [] { return observer_->value("scans_received") == static_cast<double>(scans_ + 3); },
      kGuard));
  ASSERT_TRUE(wait_until([] { return settled(*observer_, scans_ + 3); }, kGuard));
  EXPECT_EQ(observer_->value("scans_skipped_bad"), 3.0);
  EXPECT_EQ(observer_->value("scans_processed"), static_cast<double>(scans_));
  EXPECT_EQ(observer_->value("scans_dropped"), 0.0);
  const std::string log = read_text(node_->log());
  // The count, and the count its angles give (179.999998: float32 fields).
  EXPECT_TRUE(contains(log, "skipped: 90 readings where angle_min -1.57079637")) << log;
  EXPECT_TRUE(contains(log, "and angle_increment 0.0174532924 give 179.999998;")) << log;
  EXPECT_TRUE(contains(log, "skipped: angle_increment is 0")) << log;
  EXPECT_TRUE(contains(log, "frame 'nowhere' is not the laser's")) << log;
  std::string message;
  EXPECT_TRUE(trigger("/nlocsm/save_map", message)) << "the node no longer answers: " << message;
}

TEST_F(NodeSlam, ShutdownIsClean) {
  node_->interrupt();
  const auto status = node_->wait(kGuard);
  ASSERT_TRUE(status.has_value());
  EXPECT_EQ(*status, 0) << read_text(node_->log());
  const std::string log = read_text(node_->log());
  EXPECT_TRUE(contains(log, "wrote " + g_out + "/node-trajectory.txt")) << log;
}

TEST_F(NodeSlam, FinalTrajectoryEqualsTheCli) {
  ASSERT_TRUE(node_->wait(kGuard).has_value()) << "ShutdownIsClean first";
  const auto node = read_stamped_trajectory(g_out + "/node-trajectory.txt");
  const auto cli = read_stamped_trajectory(kReference + "/trajectory-stamp.txt");
  ASSERT_EQ(node.size(), scans_);
  ASSERT_EQ(cli.size(), scans_);
  // The same scans, odometry and mount in the same order give the same trajectory (the back
  // end is deterministic): equal to the printed micrometre and microradian.
  constexpr double kPrinted = 1.5e-6;
  std::size_t differ = 0, first = 0;
  double worst = 0.0;
  for (std::size_t k = 0; k < node.size(); ++k) {
    ASSERT_EQ(node[k].stamp_text, cli[k].stamp_text) << "scan " << k;
    const double d = std::max({std::abs(node[k].x - cli[k].x), std::abs(node[k].y - cli[k].y),
                               std::abs(angle_difference(node[k].yaw, cli[k].yaw))});
    if (d > kPrinted && differ++ == 0) first = k;
    worst = std::max(worst, d);
  }
  EXPECT_EQ(differ, 0u) << "from scan " << first << "; worst " << worst;
}

// ---------------------------------------------------------------------------------------------

class NodeLaunch : public testing::Test {};

TEST_F(NodeLaunch, SlamBagLaunchMapsAndStopsCleanly) {
  if (!exists(kExcerpt)) GTEST_SKIP() << kExcerpt << " absent";
  NodeObserver observer("/nlocsm");
  const std::string trajectory = g_out + "/launch-trajectory.txt";
  ChildProcess launch({"roslaunch", "nlocsm", "slam_bag.launch", "bag:=" + kExcerpt, "rate:=10",
                       "map_update_interval:=1.0", "trajectory_file:=" + trajectory},
                      g_out + "/slam-launch.log");
  const std::size_t scans = count_scans(kExcerpt);
  ASSERT_TRUE(wait_until([&] { return settled(observer, scans); }, kGuard))
      << read_text(launch.log());
  EXPECT_EQ(observer.value("scans_processed"), static_cast<double>(scans));
  EXPECT_TRUE(latched_map("/map", kGuard).has_value());
  EXPECT_EQ(launch.stop(kGuard), 0);
  const std::string log = read_text(launch.log());
  EXPECT_TRUE(contains(log, "wrote " + trajectory)) << log;
  EXPECT_FALSE(contains(log, "process has died")) << log;
  EXPECT_EQ(read_stamped_trajectory(trajectory).size(), scans);
}

// ---------------------------------------------------------------------------------------------

class NodeLocalization : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!exists(kExcerpt)) return;
    reference_ = read_stamped_trajectory(kReference + "/trajectory-stamp.txt");
    start_ = bag_span(kExcerpt).first;
    observer_ = std::make_unique<NodeObserver>("/nlocsm");
    launch_ = std::make_unique<ChildProcess>(
        std::vector<std::string>{"roslaunch", "nlocsm", "localization.launch",
                                 "map_yaml:=" + kReference + "/map.yaml", "use_sim_time:=true"},
        g_out + "/localization-launch.log");
    up_ = wait_until([] { return observer_->statuses() > 0; }, kGuard);
  }
  static void TearDownTestSuite() {
    launch_.reset();
    observer_.reset();
  }
  void SetUp() override {
    if (!exists(kExcerpt)) GTEST_SKIP() << kExcerpt << " absent (../shared's intel bag)";
    ASSERT_TRUE(up_) << read_text(launch_->log());
  }
  // Plays the excerpt from `from` seconds for `seconds` at 4x; once the node has every scan.
  static void play(double from, double seconds) {
    ChildProcess player(
        {"rosbag", "play", "-q", "--clock", "--wait-for-subscribers", "-r", "4", "-s",
         std::to_string(from), "-u", std::to_string(seconds), kExcerpt, "--topics", "/scan", "/tf"},
        g_out + "/player.log");
    ASSERT_EQ(player.wait(kGuard), 0) << read_text(player.log());
    ASSERT_TRUE(settle(*observer_)) << read_text(launch_->log());
  }
  static std::vector<geometry_msgs::PoseWithCovarianceStamped> poses_since(std::size_t k) {
    auto all = observer_->poses();
    return {all.begin() + static_cast<std::ptrdiff_t>(std::min(k, all.size())), all.end()};
  }

  static inline std::vector<StampedPose> reference_;
  static inline double start_ = 0.0;
  static inline bool up_ = false;
  static inline std::unique_ptr<NodeObserver> observer_;
  static inline std::unique_ptr<ChildProcess> launch_;
};

TEST_F(NodeLocalization, FixedMapIsLatched) {
  const auto map = latched_map("/map", kGuard);
  ASSERT_TRUE(map.has_value());
  // The reference map.pgm's size: "P5\nW H\n".
  std::istringstream pgm(read_text(kReference + "/map.pgm"));
  std::string magic;
  unsigned width = 0, height = 0;
  pgm >> magic >> width >> height;
  EXPECT_EQ(map->info.width, width);
  EXPECT_EQ(map->info.height, height);
}

TEST_F(NodeLocalization, BadMessagesAreSkipped) {
  // Before any bag: no tf. The first two are refused at once; the third waits for a transform
  // that never comes and goes on its timeout (1 s).
  const ros::Publisher pub = publish_scans(bad_scans(start_ + 1.0));
  ASSERT_TRUE(wait_until([] { return observer_->value("scans_received") == 3.0; }, kGuard));
  ASSERT_TRUE(settle(*observer_));
  EXPECT_EQ(observer_->value("scans_skipped_bad"), 2.0);
  EXPECT_EQ(observer_->value("dropped_transform_timeout"), 1.0);
  const std::string log = read_text(launch_->log());
  // The count, and the count its angles give (179.999998: float32 fields).
  EXPECT_TRUE(contains(log, "skipped: 90 readings where angle_min -1.57079637")) << log;
  EXPECT_TRUE(contains(log, "and angle_increment 0.0174532924 give 179.999998;")) << log;
  EXPECT_TRUE(contains(log, "skipped: angle_increment is 0")) << log;
  EXPECT_TRUE(contains(log, "dropped: no transform within the timeout")) << log;
}

TEST_F(NodeLocalization, InitialPoseIsFollowed) {
  constexpr double kFrom = 30.0, kSeconds = 40.0;
  // The robot's pose (nlocsm slam's) at the first scan played.
  std::optional<StampedPose> told;
  for (const StampedPose& p : reference_) {
    if (p.stamp >= start_ + kFrom) {
      told = p;
      break;
    }
  }
  ASSERT_TRUE(told.has_value());
  ros::NodeHandle nh;
  ros::Publisher pub = nh.advertise<geometry_msgs::PoseWithCovarianceStamped>("/initialpose", 1);
  ASSERT_TRUE(wait_until([&] { return pub.getNumSubscribers() > 0; }, kGuard));
  geometry_msgs::PoseWithCovarianceStamped initial;  // as RViz's 2D Pose Estimate sends it
  initial.header.frame_id = "map";
  initial.pose.pose.position.x = told->x;
  initial.pose.pose.position.y = told->y;
  tf2::Quaternion q;
  q.setRPY(0, 0, told->yaw);
  initial.pose.pose.orientation.x = q.x();
  initial.pose.pose.orientation.y = q.y();
  initial.pose.pose.orientation.z = q.z();
  initial.pose.pose.orientation.w = q.w();
  initial.pose.covariance[0] = initial.pose.covariance[7] = 0.25;
  initial.pose.covariance[35] = 0.07;
  const std::size_t before = observer_->poses().size();
  pub.publish(initial);
  ASSERT_TRUE(wait_until([&] { return observer_->poses().size() > before; }, kGuard));
  play(kFrom, kSeconds);

  // The pose started where it was told and followed the robot.
  const auto poses = poses_since(before + 1);  // after the echo of the initial pose
  const double scans = observer_->value("scans_processed");
  ASSERT_GE(poses.size(), static_cast<std::size_t>(0.9 * scans)) << "of " << scans << " scans";
  const auto& first = poses.front().pose.pose;
  EXPECT_LT(std::hypot(first.position.x - told->x, first.position.y - told->y), 0.3);
  Agreement a;
  for (const auto& p : poses) {
    a = agreement(reference_, p.header.stamp.toSec(), p.pose.pose.position.x,
                  p.pose.pose.position.y, tf2::getYaw(p.pose.pose.orientation), a);
  }
  EXPECT_GE(a.compared, poses.size() * 95 / 100);
  EXPECT_GE(a.within, a.compared * 95 / 100)
      << "of " << a.compared << " within " << kAgreeM << " m; worst " << a.worst_m << " m";
}

TEST_F(NodeLocalization, GlobalLocalizationFindsTheFix) {
  std_srvs::Empty e;
  ASSERT_TRUE(ros::service::waitForService("/nlocsm/global_localization", ros::Duration(kGuard)));
  ASSERT_TRUE(ros::service::call("/nlocsm/global_localization", e));
  const std::size_t before = observer_->poses().size();
  play(75.0, 60.0);
  const std::string log = read_text(launch_->log());
  EXPECT_TRUE(contains(log, "global localization from the next scan")) << log;
  const std::string state = observer_->status()["state"];
  EXPECT_TRUE(state == "tracking" || state == "uncertain") << state;
  // Found the robot: the poses of the second half of the run are nlocsm slam's.
  const auto poses = poses_since(before);
  ASSERT_FALSE(poses.empty()) << "no fix: " << log;
  Agreement a;
  for (std::size_t k = poses.size() / 2; k < poses.size(); ++k) {
    const auto& p = poses[k];
    a = agreement(reference_, p.header.stamp.toSec(), p.pose.pose.position.x,
                  p.pose.pose.position.y, tf2::getYaw(p.pose.pose.orientation), a);
  }
  EXPECT_GT(a.compared, 0u);
  EXPECT_GE(a.within, a.compared * 95 / 100)
      << "of " << a.compared << " within " << kAgreeM << " m; worst " << a.worst_m << " m";
}

TEST_F(NodeLocalization, ShutdownIsClean) {
  EXPECT_EQ(launch_->stop(kGuard), 0);
  const std::string log = read_text(launch_->log());
  EXPECT_FALSE(contains(log, "process has died")) << log;
  EXPECT_TRUE(contains(log, "scans received")) << log;  // finish()'s summary
}

}  // namespace
}  // namespace nlocsm_test

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a.rfind("--out=", 0) == 0) nlocsm_test::g_out = a.substr(6);
  }
  if (nlocsm_test::g_out.empty()) {
    std::fprintf(stderr, "nlocsm_node_test: --out=DIR is needed\n");
    return 2;
  }
  std::system(("mkdir -p '" + nlocsm_test::g_out + "'").c_str());
  // The package folder: roslaunch finds nlocsm_node there.
  const char* path = std::getenv("ROS_PACKAGE_PATH");
  const std::string packages =
      std::string(NLOCSM_ROS_PACKAGE_PARENT) + (path && *path ? ":" + std::string(path) : "");
  ::setenv("ROS_PACKAGE_PATH", packages.c_str(), 1);
  int status = 1;
  {
    nlocsm_test::RosMaster master(nlocsm_test::g_out);
    int ros_argc = 1;
    ros::init(ros_argc, argv, "nlocsm_node_test",
              ros::init_options::AnonymousName | ros::init_options::NoSigintHandler);
    {
      ros::AsyncSpinner spinner(2);
      spinner.start();
      status = RUN_ALL_TESTS();
      spinner.stop();
    }
    ros::shutdown();
  }
  return status;
}
