// The Carmen reader on lines copied from the shared logs and on logs the tests write: the values
// of each field against the line text, the rules of ../shared/tools/common.py (FLASER layout,
// no-return code) and make_cases.py (odometry increments), and broken input: each bad line a
// problem naming FILE:LINE, every good line kept, never a crash.

#include "nlocsm/io/carmen_log.hpp"

#include <zlib.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace nlocsm::io {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = std::numbers::pi;

// Lines 1-4 and 172-199 of shared/datasets/intel-corrected.log.gz (the comment's trailing blank
// removed): FLASER scans at lines 175, 187 and 199 of the file (8, 20 and 32 here), each followed
// by the ODOM message that restarts the chain at the scan's pose, NEFF messages (ignored).
constexpr const char* kIntel = R"(# message formats defined: PARAM SYNC ODOM FLASER RLASER TRUEPOS
# PARAM param_name param_value
PARAM robot_frontlaser_offset 0.0 nohost 0
PARAM robot_rearlaser_offset 0.0 nohost 0
ODOM 0.697032 -0.0122867 -0.23353 0 0 0 32.6483 pippo 32.6483
ODOM 0.697032 -0.0122867 -0.34415 0 0 0 33.1085 pippo 33.1085
ODOM 0.698035 -0.0132843 -0.460915 0 0 0 32.9068 pippo 32.9068
FLASER 180 1.09 1.08 1.08 1.07 1.06 1.05 1.05 1.04 1.04 1.03 1.03 1.02 1.02 1.02 1.01 1.01 1.01 1 1 1 1 1 1 0.99 1 1 1 1 1 1 1 1 1.01 1.02 1.02 1.02 1.02 1.03 1.04 1.04 1.05 1.06 1.06 1.07 1.08 1.09 1.09 1.09 1.1 1.11 1.13 1.14 1.15 1.17 1.18 1.19 1.2 1.22 1.24 1.25 1.27 1.29 1.31 1.32 1.33 1.36 1.38 1.41 1.43 1.46 1.49 1.52 1.55 1.58 1.62 1.67 1.7 1.73 1.78 1.82 1.88 1.93 1.99 2.04 2.11 2.18 2.26 2.33 2.43 2.53 2.63 2.74 2.87 3.02 3.16 3.32 3.52 3.74 3.99 4.28 4.63 5.02 5.5 17.51 10.16 10.13 10.01 13.71 10.91 14.41 81.83 81.83 81.83 81.83 8.59 81.83 81.83 81.83 81.83 81.83 81.83 7.73 81.83 81.83 81.83 81.83 81.83 6.93 6.97 7.03 7.04 3.56 3.39 3.23 3.08 2.95 2.83 2.72 2.62 2.52 2.44 2.37 2.29 2.22 2.16 2.1 2.05 1.99 1.94 1.88 1.83 1.8 1.76 1.72 1.68 1.64 1.62 1.58 1.56 1.53 1.5 1.49 1.46 1.45 1.5 1.47 1.38 1.36 1.34 1.33 1.32 1.3 1.29 1.27 1.26 1.24 1.23 1.24 1.22 1.23 0.600266 -0.0320327 -0.354665 0.600266 -0.0320327 -0.354665 32.9068 pippo 32.9068
ODOM 0.600266 -0.0320327 -0.354665 0 0 0 0 pippo 0
NEFF 15
ODOM 0.600266 -0.0320327 -0.41612 0 0 0 33.1783 pippo 33.1783
ODOM 0.600266 -0.0320327 -0.471429 0 0 0 33.2282 pippo 33.2282
ODOM 0.600266 -0.0320327 -0.532885 0 0 0 33.5064 pippo 33.5064
ODOM 0.600266 -0.0320327 -0.606631 0 0 0 33.6278 pippo 33.6278
ODOM 0.600266 -0.0320327 -0.680378 0 0 0 33.867 pippo 33.867
ODOM 0.600266 -0.0320327 -0.735687 0 0 0 34.0795 pippo 34.0795
ODOM 0.601477 -0.0339124 -0.790997 0 0 0 34.2285 pippo 34.2285
ODOM 0.60258 -0.034798 -0.852452 0 0 0 34.4402 pippo 34.4402
ODOM 0.60258 -0.034798 -0.920053 0 0 0 35.1051 pippo 35.1051
FLASER 180 1.72 1.66 1.64 1.6 1.57 1.53 1.51 1.47 1.44 1.42 1.4 1.37 1.34 1.32 1.3 1.28 1.26 1.24 1.22 1.2 1.18 1.17 1.17 1.15 1.13 1.12 1.1 1.09 1.09 1.07 1.07 1.05 1.04 1.02 1.02 1.01 1.02 1.01 1 1 0.99 0.98 0.98 0.98 0.98 0.97 0.96 0.97 0.96 0.96 0.96 0.95 0.95 0.95 0.95 0.95 0.96 0.95 0.96 0.95 0.96 0.96 0.96 0.96 0.96 0.96 0.96 0.97 0.97 0.98 0.98 0.98 0.98 0.99 0.99 1 1.01 1.02 1.02 1.03 1.04 1.05 1.06 1.07 1.08 1.09 1.1 1.11 1.12 1.13 1.15 1.17 1.18 1.19 1.21 1.23 1.25 1.27 1.29 1.31 1.33 1.34 1.38 1.4 1.42 1.45 1.49 1.52 1.56 1.59 1.62 1.66 1.7 1.75 1.8 1.84 1.9 1.96 2.03 2.09 2.16 2.24 2.33 2.43 2.52 2.64 2.76 2.89 3.05 3.2 3.39 3.61 3.87 4.16 4.49 4.89 5.34 10.52 10.17 10.16 10.04 13.75 10.93 13.31 16.44 81.83 81.83 81.83 8.55 81.83 81.83 81.83 81.83 81.83 81.83 7.78 81.83 81.83 81.83 81.83 81.83 6.98 7.02 7.06 7.1 7.11 3.45 3.28 3.13 3 2.89 2.78 2.68 2.58 2.48 2.42 2.35 2.28 2.2 2.15 0.68231 -0.100086 -0.938803 0.68231 -0.100086 -0.938803 35.1051 pippo 35.1051
ODOM 0.68231 -0.100086 -0.938803 0 0 0 0 pippo 0
NEFF 14.8386
ODOM 0.681134 -0.098184 -0.987967 0 0 0 35.0084 pippo 35.0084
ODOM 0.681044 -0.097188 -1.02484 0 0 0 35.0869 pippo 35.0869
ODOM 0.679869 -0.095286 -1.08015 0 0 0 35.3923 pippo 35.3923
ODOM 0.678693 -0.0933839 -1.14775 0 0 0 35.4278 pippo 35.4278
ODOM 0.677518 -0.0914818 -1.21535 0 0 0 35.9047 pippo 35.9047
ODOM 0.677248 -0.0884939 -1.27681 0 0 0 35.9059 pippo 35.9059
ODOM 0.675983 -0.0855959 -1.35055 0 0 0 36.057 pippo 36.057
ODOM 0.675713 -0.082608 -1.41201 0 0 0 36.4589 pippo 36.4589
ODOM 0.675533 -0.0806161 -1.44274 0 0 0 36.46 pippo 36.46
FLASER 180 4.07 4 4.02 4.08 4.13 4.18 4.23 4.29 4.35 4.37 4.33 4.26 4.3 4.29 3.16 3.21 3.28 3.32 3.34 3.36 3.4 3.46 3.48 3.42 81.83 81.83 81.83 81.83 3.55 1.71 1.68 1.64 1.59 1.57 1.53 1.5 1.48 1.44 1.42 1.39 1.37 1.34 1.31 1.3 1.27 1.26 1.24 1.22 1.2 1.19 1.18 1.16 1.15 1.13 1.11 1.1 1.09 1.09 1.07 1.07 1.06 1.04 1.04 1.03 1.02 1.02 1.01 1 0.99 0.99 0.98 0.98 0.98 0.97 0.97 0.96 0.96 0.96 0.96 0.95 0.95 0.95 0.95 0.95 0.95 0.94 0.94 0.94 0.94 0.94 0.94 0.95 0.95 0.95 0.95 0.96 0.96 0.96 0.97 0.97 0.98 0.98 0.98 0.99 1 1 1.01 1.02 1.02 1.03 1.04 1.05 1.06 1.07 1.09 1.09 1.09 1.11 1.12 1.14 1.15 1.18 1.19 1.2 1.22 1.24 1.27 1.28 1.3 1.31 1.34 1.37 1.4 1.42 1.45 1.48 1.52 1.55 1.57 1.61 1.66 1.7 1.74 1.79 1.84 1.9 1.95 2.01 2.08 2.13 2.22 2.29 2.39 2.5 2.6 2.72 2.85 3 3.17 3.35 3.57 3.81 4.08 4.4 4.79 5.23 5.73 10.23 10.2 10.11 10.22 10.98 81.83 9.43 81.83 81.83 81.83 8.7 8.82 81.83 0.697411 -0.0946492 -1.44586 0.697411 -0.0946492 -1.44586 36.46 pippo 36.46
)";

// Lines 1-6 and 141-160 of shared/datasets/aces-corrected.log.gz: FLASER scans at lines 144, 153
// and 160 of the file (10, 19 and 26 here).
constexpr const char* kAces = R"(# message formats defined: PARAM SYNC ODOM FLASER RLASER TRUEPOS
# PARAM param_name param_value
PARAM robot_use_laser on nohost 0
PARAM simulator_num_readings 180 nohost 0
PARAM robot_frontlaser_offset 0.0 nohost 0
PARAM robot_rearlaser_offset 0.0 nohost 0
ODOM 0.803041 -0.106567 -0.164782 0 0 0 20.6999 pippo 20.6999
ODOM 0.869214 -0.120372 -0.284382 0 0 0 20.8603 pippo 20.8603
ODOM 0.909588 -0.135916 -0.475854 0 0 0 21.0199 pippo 21.0199
FLASER 180 6.66 6.86 7.16 7.46 7.81 8.16 9.84 10.06 10.61 11.21 12.66 12.71 12.91 12.91 12.86 13.11 13.66 50 50 50 50 50 50 50 50 50 50 50 50 9.71 7.86 6.66 5.81 5.06 4.51 4.16 3.76 3.46 3.21 3.01 2.76 2.61 2.46 2.36 2.21 2.11 2.01 1.91 1.84 1.79 1.69 1.64 1.59 1.54 1.49 1.44 1.39 1.39 1.29 1.29 1.24 1.24 1.19 1.14 1.14 1.11 1.11 1.06 1.04 1.06 1.11 1.11 1.14 1.19 1.14 1.19 1.24 1.24 1.29 1.29 1.34 1.34 1.44 1.49 1.49 1.54 1.64 1.69 1.69 1.79 1.84 1.89 1.96 2.06 2.11 2.26 2.36 2.46 2.61 2.71 2.91 3.11 3.36 3.61 3.96 4.36 4.56 4.91 4.91 4.91 4.96 5.01 5.06 5.01 5.06 5.11 5.11 5.16 5.21 5.26 5.26 5.31 5.36 5.36 5.46 5.56 5.56 5.61 4.96 4.51 4.11 3.86 3.61 3.51 3.56 3.56 3.91 3.96 3.96 4.06 50 50 50 50 4.31 4.26 2.04 1.99 1.94 1.84 1.79 1.74 1.74 1.69 1.64 1.64 1.54 1.49 1.54 1.44 1.44 1.44 1.39 1.34 1.39 1.34 1.34 1.29 1.29 1.24 1.24 1.29 1.29 1.34 1.39 1.39 1.44 1.49 1.54 1.64 0.89706 -0.180771 -0.454003 0.89706 -0.180771 -0.454003 21.0199 pippo 21.0199
ODOM 0.89706 -0.180771 -0.454003 0 0 0 0 pippo 0
NEFF 30
ODOM 0.894731 -0.179497 -0.517684 0 0 0 21.1417 pippo 21.1417
ODOM 0.891485 -0.177452 -0.595879 0 0 0 21.3814 pippo 21.3814
ODOM 0.881486 -0.170328 -0.676162 0 0 0 21.4999 pippo 21.4999
ODOM 0.877608 -0.166994 -0.766544 0 0 0 21.6319 pippo 21.6319
ODOM 0.880919 -0.170764 -0.900849 0 0 0 21.8599 pippo 21.8599
ODOM 0.88487 -0.176229 -1.00111 0 0 0 21.9802 pippo 21.9802
FLASER 180 3.24 3.29 3.34 3.39 3.39 3.49 3.49 3.56 3.61 3.66 3.76 3.81 3.86 3.91 4.01 4.11 4.16 4.26 4.31 4.41 4.56 4.66 4.76 4.91 5.06 5.21 5.31 5.46 5.71 5.86 6.06 6.26 6.56 6.81 7.01 7.31 7.66 8.06 9.81 9.81 10.46 11.11 12.67 12.61 12.91 13.11 12.91 13.11 13.46 21.91 21.91 21.91 50 39.66 50 43.46 12.26 12.21 12.01 12.01 12.06 10.46 8.56 7.26 6.26 5.51 4.96 4.46 4.06 3.76 3.46 3.21 3.01 2.86 2.66 2.51 2.36 2.26 2.16 2.06 1.99 1.94 1.89 1.79 1.74 1.69 1.64 1.54 1.54 1.49 1.44 1.34 1.34 1.34 1.29 1.24 1.24 1.24 1.19 1.19 1.17 1.15 1.1 1.12 1.15 1.15 1.14 1.19 1.19 1.24 1.29 1.29 1.34 1.39 1.39 1.44 1.49 1.54 1.59 1.64 1.64 1.74 1.79 1.89 1.91 1.96 2.11 2.21 2.31 2.41 2.56 2.66 2.91 3.06 3.31 3.56 3.86 4.16 4.66 5.21 5.81 6.66 7.66 9.36 11.86 18.71 23.76 23.81 29.46 29.41 29.46 16.06 13.01 10.66 9.26 8.11 7.06 6.31 5.71 5.26 4.86 4.46 4.16 3.91 3.66 3.59 3.59 3.96 3.96 3.96 4.01 4.26 50 50 50 4.51 4.36 2.09 2.04 1.94 0.829539 -0.206873 -1.00736 0.829539 -0.206873 -1.00736 21.9802 pippo 21.9802
ODOM 0.829539 -0.206873 -1.00736 0 0 0 0 pippo 0
NEFF 29.9086
ODOM 0.831985 -0.211253 -1.13242 0 0 0 22.2599 pippo 22.2599
ODOM 0.831729 -0.21026 -1.31822 0 0 0 22.4199 pippo 22.4199
ODOM 0.831265 -0.208103 -1.41007 0 0 0 22.5799 pippo 22.5799
ODOM 0.830999 -0.205497 -1.53092 0 0 0 22.74 pippo 22.74
FLASER 180 11.81 9.46 7.71 6.76 6.36 5.16 4.61 4.21 3.86 3.56 3.31 1.86 1.84 1.84 1.89 2.09 1.86 1.89 1.89 1.89 2.34 2.94 2.94 3.04 2.99 3.09 3.09 3.09 3.14 3.16 3.24 3.21 3.26 3.31 3.36 3.41 3.46 3.51 3.56 3.61 3.71 3.76 3.81 3.91 3.96 4.06 4.11 4.21 4.31 4.36 4.51 4.61 4.71 4.86 5.01 5.11 5.26 5.46 5.61 5.81 5.96 6.21 6.46 6.66 7.01 7.21 7.56 7.96 9.86 9.81 10.36 11.01 12.66 12.66 12.86 13.01 13.01 13.11 13.36 21.91 21.91 21.91 50 39.86 50 43.36 12.51 12.26 12.06 11.96 12.06 10.91 8.91 7.51 6.51 5.71 5.16 4.61 4.26 3.91 3.61 3.36 3.11 2.96 2.76 2.66 2.51 2.36 2.26 2.16 2.06 1.96 1.91 1.81 1.79 1.74 1.69 1.59 1.59 1.54 1.49 1.49 1.44 1.39 1.34 1.34 1.29 1.24 1.24 1.19 1.14 1.15 1.15 1.1 1.1 1.15 1.15 1.12 1.19 1.19 1.24 1.29 1.29 1.34 1.39 1.39 1.44 1.49 1.54 1.64 1.69 1.74 1.79 1.84 1.94 2.01 2.11 2.21 2.31 2.41 2.51 2.71 2.86 3.06 3.26 3.51 3.81 4.21 4.66 5.21 5.81 6.76 8.51 9.56 12.31 17.86 23.81 29.46 29.46 29.46 0.79387 -0.240524 -1.52936 0.79387 -0.240524 -1.52936 22.74 pippo 22.74
)";

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

std::vector<std::string> tokens_of(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream in(line);
  for (std::string t; in >> t;) out.push_back(t);
  return out;
}

std::string join(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

CarmenLog parse(const std::string& text, const std::string& name = "test.log") {
  std::istringstream in(text);
  return parse_carmen_log(in, name);
}

// The pose of an ODOM line, read with std::stod.
Pose2D odom_pose(const std::string& line) {
  const auto t = tokens_of(line);
  EXPECT_EQ(t.at(0), "ODOM");
  return {std::stod(t.at(1)), std::stod(t.at(2)), std::stod(t.at(3))};
}

// A FLASER line: the pose fields `pose`, the odometry fields `odom`, an IPC timestamp `ts` and
// the logger timestamp ts + 0.5 (so that the two can be told apart).
std::string flaser(const std::vector<double>& ranges, const Pose2D& pose, const Pose2D& odom,
                   double ts) {
  std::ostringstream out;
  out.precision(17);
  out << "FLASER " << ranges.size();
  for (double r : ranges) out << ' ' << r;
  out << ' ' << pose.x << ' ' << pose.y << ' ' << pose.theta << ' ' << odom.x << ' ' << odom.y
      << ' ' << odom.theta << ' ' << ts << " host " << ts + 0.5;
  return out.str();
}

std::string odom(const Pose2D& p, double ts) {
  std::ostringstream out;
  out.precision(17);
  out << "ODOM " << p.x << ' ' << p.y << ' ' << p.theta << " 0 0 0 " << ts << " host " << ts;
  return out.str();
}

// Every field of a FLASER line against the parsed scan.
void expect_flaser_matches(const CarmenScan& s, const std::string& line) {
  const auto t = tokens_of(line);
  ASSERT_EQ(t.at(0), "FLASER");
  const std::size_t n = std::stoul(t.at(1));
  ASSERT_EQ(s.ranges.size(), n);
  for (std::size_t k = 0; k < n; ++k) {
    EXPECT_DOUBLE_EQ(s.ranges[k], std::stod(t.at(2 + k))) << "reading " << k;
  }
  const std::size_t rest = 2 + n;  // x y theta odom_x odom_y odom_theta ipc_ts host logger_ts
  EXPECT_DOUBLE_EQ(s.odometry.x, std::stod(t.at(rest + 3)));
  EXPECT_DOUBLE_EQ(s.odometry.y, std::stod(t.at(rest + 4)));
  EXPECT_DOUBLE_EQ(s.odometry.theta, std::stod(t.at(rest + 5)));  // within (-pi, pi] already
  EXPECT_DOUBLE_EQ(s.timestamp, std::stod(t.at(rest + 8)));
  EXPECT_EQ(s.max_range, 0.0);  // a FLASER does not say
  EXPECT_FALSE(s.laser_mount.has_value());
}

// The ODOM poses between consecutive scans of `text`, read from the lines themselves.
std::vector<std::vector<Pose2D>> odom_chains(const std::string& text) {
  std::vector<std::vector<Pose2D>> out(1);
  for (const auto& l : lines_of(text)) {
    const auto t = tokens_of(l);
    if (t.empty()) continue;
    if (t[0] == "FLASER") out.emplace_back();
    if (t[0] == "ODOM") out.back().push_back(odom_pose(l));
  }
  out.pop_back();  // ODOM after the last scan belongs to no scan
  return out;
}

void expect_pose_eq(const Pose2D& got, const Pose2D& want, double tol) {
  EXPECT_NEAR(got.x, want.x, tol);
  EXPECT_NEAR(got.y, want.y, tol);
  EXPECT_NEAR(std::remainder(got.theta - want.theta, 2.0 * kPi), 0.0, tol);
}

std::string all_problems(const CarmenLog& log) {
  std::string out;
  for (const auto& p : log.problems) out += p + "\n";
  return out;
}

// ---------------------------------------------------------------- real lines

TEST(CarmenLog, IntelLinesKeepEveryField) {
  const CarmenLog log = parse(kIntel, "intel");
  const auto lines = lines_of(kIntel);
  EXPECT_TRUE(log.problems.empty()) << all_problems(log);
  EXPECT_EQ(log.lines, lines.size());
  ASSERT_EQ(log.scans.size(), 3u);
  const int at[] = {8, 20, 32};
  for (std::size_t i = 0; i < 3; ++i) {
    SCOPED_TRACE("scan at line " + std::to_string(at[i]));
    EXPECT_EQ(log.scans[i].line, at[i]);
    expect_flaser_matches(log.scans[i], lines[static_cast<std::size_t>(at[i] - 1)]);
    EXPECT_DOUBLE_EQ(log.scans[i].angle_min, -kPi / 2.0);
    EXPECT_DOUBLE_EQ(log.scans[i].angle_increment, kPi / 180.0);  // 180 readings
  }
  // A few values read off the lines by eye.
  EXPECT_EQ(log.scans[0].ranges.front(), 1.09);
  EXPECT_EQ(log.scans[0].ranges.back(), 1.23);
  EXPECT_EQ(log.scans[2].ranges.front(), 4.07);
  EXPECT_EQ(log.scans[2].ranges.back(), 81.83);
  EXPECT_EQ(log.scans[1].odometry.x, 0.68231);
  EXPECT_EQ(log.scans[1].odometry.y, -0.100086);
  EXPECT_EQ(log.scans[1].odometry.theta, -0.938803);
  EXPECT_EQ(log.scans[0].timestamp, 32.9068);
  EXPECT_EQ(log.scans[1].timestamp, 35.1051);
  EXPECT_EQ(log.scans[2].timestamp, 36.46);
  EXPECT_EQ(log.params.size(), 2u);
  EXPECT_EQ(log.params.at("robot_frontlaser_offset"), "0.0");
  EXPECT_EQ(log.params.at("robot_rearlaser_offset"), "0.0");
  // ODOM messages in file order, the NEFF lines between them ignored.
  const auto chains = odom_chains(kIntel);
  ASSERT_EQ(log.odom_between.size(), 3u);
  EXPECT_EQ(log.odom_between[0].size(), 3u);
  EXPECT_EQ(log.odom_between[1].size(), 10u);
  EXPECT_EQ(log.odom_between[2].size(), 10u);
  for (std::size_t i = 0; i < 3; ++i) {
    ASSERT_EQ(log.odom_between[i].size(), chains[i].size());
    for (std::size_t k = 0; k < chains[i].size(); ++k) {
      expect_pose_eq(log.odom_between[i][k], chains[i][k], 1e-15);
    }
  }
}

TEST(CarmenLog, AcesLinesKeepEveryField) {
  const CarmenLog log = parse(kAces, "aces");
  const auto lines = lines_of(kAces);
  EXPECT_TRUE(log.problems.empty()) << all_problems(log);
  EXPECT_EQ(log.lines, lines.size());
  ASSERT_EQ(log.scans.size(), 3u);
  const int at[] = {10, 19, 26};
  for (std::size_t i = 0; i < 3; ++i) {
    SCOPED_TRACE("scan at line " + std::to_string(at[i]));
    EXPECT_EQ(log.scans[i].line, at[i]);
    expect_flaser_matches(log.scans[i], lines[static_cast<std::size_t>(at[i] - 1)]);
  }
  EXPECT_EQ(log.scans[0].ranges.front(), 6.66);
  EXPECT_EQ(log.scans[2].ranges.back(), 29.46);
  EXPECT_EQ(log.scans[2].timestamp, 22.74);
  EXPECT_EQ(log.params.size(), 4u);
  EXPECT_EQ(log.params.at("robot_use_laser"), "on");
  EXPECT_EQ(log.params.at("simulator_num_readings"), "180");
  ASSERT_EQ(log.odom_between.size(), 3u);
  EXPECT_EQ(log.odom_between[1].size(), 7u);  // lines 11, 13-18
  EXPECT_EQ(log.odom_between[2].size(), 5u);  // lines 20, 22-25
  // The laser sits on the robot's centre in both logs.
  expect_pose_eq(carmen_laser_mount(log), Pose2D{}, 0.0);
}

TEST(CarmenLog, WindowsLineEndsReadTheSame) {
  std::string crlf;
  for (const auto& l : lines_of(kIntel)) crlf += l + "\r\n";
  const CarmenLog a = parse(kIntel), b = parse(crlf);
  EXPECT_TRUE(b.problems.empty()) << all_problems(b);
  ASSERT_EQ(b.scans.size(), a.scans.size());
  for (std::size_t i = 0; i < a.scans.size(); ++i) {
    EXPECT_EQ(b.scans[i].ranges, a.scans[i].ranges);
    EXPECT_EQ(b.scans[i].timestamp, a.scans[i].timestamp);
  }
}

TEST(CarmenLog, CorrectedLogOdometryComesFromTheOdomChain) {
  const CarmenLog log = parse(kIntel);
  const auto lines = lines_of(kIntel);
  const CarmenOdometry odo = carmen_odometry(log);
  EXPECT_EQ(odo.source, "ODOM chain");
  ASSERT_EQ(odo.increments.size(), 3u);
  EXPECT_FALSE(odo.increments[0].has_value());
  // between(first ODOM after scan i - 1, last ODOM before scan i): lines 9 -> 19, 21 -> 31.
  const int first[] = {9, 21}, last[] = {19, 31};
  for (std::size_t i = 1; i < 3; ++i) {
    SCOPED_TRACE("increment " + std::to_string(i));
    const Pose2D a = odom_pose(lines[static_cast<std::size_t>(first[i - 1] - 1)]);
    const Pose2D b = odom_pose(lines[static_cast<std::size_t>(last[i - 1] - 1)]);
    // The restart: the chain's first message repeats the previous scan's odometry fields.
    expect_pose_eq(a, log.scans[i - 1].odometry, 1e-12);
    ASSERT_TRUE(odo.increments[i].has_value());
    const Pose2D& inc = *odo.increments[i];
    // b's displacement in a's frame, by hand.
    const double dx = b.x - a.x, dy = b.y - a.y;
    EXPECT_NEAR(inc.x, std::cos(a.theta) * dx + std::sin(a.theta) * dy, 1e-12);
    EXPECT_NEAR(inc.y, -std::sin(a.theta) * dx + std::cos(a.theta) * dy, 1e-12);
    EXPECT_NEAR(inc.theta, b.theta - a.theta, 1e-12);  // no wrap on these lines
    // Not the motion between the scans' fields (the corrected poses): these differ by far more
    // than the tolerance, so the test tells the two rules apart.
    const Pose2D& p = log.scans[i - 1].odometry;
    const Pose2D& q = log.scans[i].odometry;
    EXPECT_GT(std::abs(std::hypot(q.x - p.x, q.y - p.y) - std::hypot(inc.x, inc.y)) +
                  std::abs(q.theta - p.theta - inc.theta),
              1e-3);
  }
}

TEST(CarmenLog, NoReturnCodeOfTheIntelLines) {
  // The largest reading of the lines is SICK's 81.83 code, repeated in the third scan.
  const CarmenLog log = parse(kIntel);
  double top = 0.0;
  int repeats = 0;
  for (const auto& l : lines_of(kIntel)) {
    const auto t = tokens_of(l);
    if (t.empty() || t[0] != "FLASER") continue;
    for (std::size_t k = 0; k < std::stoul(t[1]); ++k) {
      const double r = std::stod(t[2 + k]);
      if (r > top) {
        top = r;
        repeats = 0;
      }
      if (r == top) ++repeats;
    }
  }
  ASSERT_EQ(top, 81.83);
  ASSERT_GE(repeats, 5);  // the rule's minimum count
  EXPECT_DOUBLE_EQ(carmen_no_return_threshold(log), 81.83);
}

// ---------------------------------------------------------------- layout and points

TEST(CarmenLog, FlaserLayouts) {
  struct Case {
    int n;
    double increment, last_angle;
  };
  // 180 and 360 readings leave out the +90 degree beam, 181 and 361 hold it.
  for (const Case& c :
       {Case{180, kPi / 180.0, kPi / 2.0 - kPi / 180.0}, Case{181, kPi / 180.0, kPi / 2.0},
        Case{360, kPi / 360.0, kPi / 2.0 - kPi / 360.0}, Case{361, kPi / 360.0, kPi / 2.0}}) {
    SCOPED_TRACE(c.n);
    double angle_min = 0.0, increment = 0.0;
    carmen_flaser_layout(c.n, angle_min, increment);
    EXPECT_DOUBLE_EQ(angle_min, -kPi / 2.0);
    EXPECT_NEAR(increment, c.increment, 1e-15);
    EXPECT_NEAR(angle_min + (c.n - 1) * increment, c.last_angle, 1e-12);
    // A parsed line of n readings has the same layout.
    const CarmenLog log =
        parse(flaser(std::vector<double>(static_cast<std::size_t>(c.n), 1.0), {}, {}, 1.0));
    ASSERT_EQ(log.scans.size(), 1u);
    EXPECT_DOUBLE_EQ(log.scans[0].angle_min, angle_min);
    EXPECT_DOUBLE_EQ(log.scans[0].angle_increment, increment);
  }
}

// Regression: a 1-reading FLASER got angle_increment = pi / 0 = inf and a NaN point; the parser
// now refuses it as a problem, and the layout of one beam is finite.
TEST(CarmenLog, OneReadingFlaserGivesNoNanPoint) {
  const CarmenLog log = parse(flaser({2.0}, {}, {}, 1.0));
  EXPECT_EQ(log.problems.size(), 1u);
  double angle_min = 0.0, increment = 1.0;
  carmen_flaser_layout(1, angle_min, increment);
  EXPECT_TRUE(std::isfinite(angle_min) && std::isfinite(increment));
  for (const auto& s : log.scans) {
    EXPECT_TRUE(std::isfinite(s.angle_min) && std::isfinite(s.angle_increment))
        << "angle_min " << s.angle_min << " increment " << s.angle_increment;
    for (const auto& p : carmen_points(s, 0.1, 30.0, 81.83)) {
      EXPECT_TRUE(p.allFinite()) << p.transpose();
    }
  }
}

TEST(CarmenLog, PointsKeepOnlyValidReadings) {
  CarmenScan s;
  s.ranges.assign(180, 0.0);  // 0: below the minimum range, dropped
  carmen_flaser_layout(180, s.angle_min, s.angle_increment);
  const double min_range = 0.1, max_range = 30.0, no_return = 81.83;
  s.ranges[0] = 0.05;   // below min_range
  s.ranges[1] = 0.1;    // = min_range: kept
  s.ranges[2] = 5.0;    // kept
  s.ranges[3] = 29.99;  // kept
  s.ranges[4] = 30.0;   // = max_range: dropped
  s.ranges[5] = 81.83;  // the no-return code
  s.ranges[6] = 90.0;   // above it
  s.ranges[90] = 2.0;   // straight ahead
  s.ranges[179] = 3.0;  // the last beam, 1 degree short of +90
  const std::vector<std::size_t> kept = {1, 2, 3, 90, 179};
  const PointScan pts = carmen_points(s, min_range, max_range, no_return);
  ASSERT_EQ(pts.size(), kept.size());
  for (std::size_t q = 0; q < kept.size(); ++q) {
    const std::size_t k = kept[q];
    const double a = -kPi / 2.0 + static_cast<double>(k) * kPi / 180.0;
    EXPECT_NEAR(pts[q].x(), s.ranges[k] * std::cos(a), 1e-12) << "reading " << k;
    EXPECT_NEAR(pts[q].y(), s.ranges[k] * std::sin(a), 1e-12) << "reading " << k;
  }
  EXPECT_NEAR(pts[3].x(), 2.0, 1e-12);  // beam 90 is the x axis
  EXPECT_NEAR(pts[3].y(), 0.0, 1e-12);
  // A no-return code below max_range cuts there instead.
  EXPECT_EQ(carmen_points(s, min_range, max_range, 20.0).size(), kept.size() - 1);
  // A scan's own maximum range (ROBOTLASER1) cuts too.
  s.max_range = 4.0;
  EXPECT_EQ(carmen_points(s, min_range, max_range, no_return).size(), 3u);  // 0.1, 2, 3
}

// ---------------------------------------------------------------- no-return code

// A log of one scan: `fill` readings spread over [0.5, 20) m, then `codes` (value, count).
CarmenLog log_with(int fill, const std::vector<std::pair<double, int>>& codes) {
  CarmenLog log;
  log.scans.emplace_back();
  auto& r = log.scans.back().ranges;
  for (int k = 0; k < fill; ++k) r.push_back(0.5 + 19.5 * k / fill);
  for (const auto& [v, n] : codes) r.insert(r.end(), static_cast<std::size_t>(n), v);
  log.odom_between.emplace_back();
  return log;
}

TEST(CarmenLog, NoReturnThresholdIsTheSmallestFrequentTopValue) {
  // One code repeated: it.
  EXPECT_DOUBLE_EQ(carmen_no_return_threshold(log_with(500, {{81.83, 7}})), 81.83);
  // Two codes within 2 % of the top: the smaller; a single 81.5 is a reading, not a code.
  EXPECT_DOUBLE_EQ(carmen_no_return_threshold(log_with(500, {{81.91, 6}, {81.83, 6}, {81.5, 1}})),
                   81.83);
  // A value repeated far below the top is not a code (outside the 2 %).
  EXPECT_DOUBLE_EQ(carmen_no_return_threshold(log_with(500, {{50.0, 40}, {81.91, 6}})), 81.91);
  // "1 % as often as the most frequent": 6 < 1000 / 100, 10 is enough.
  EXPECT_DOUBLE_EQ(carmen_no_return_threshold(log_with(500, {{81.91, 1000}, {81.83, 6}})), 81.91);
  EXPECT_DOUBLE_EQ(carmen_no_return_threshold(log_with(500, {{81.91, 1000}, {81.83, 10}})), 81.83);
  // Readings are binned to 1 mm: 3 + 3 near 81.83 make one code of 6.
  EXPECT_DOUBLE_EQ(carmen_no_return_threshold(log_with(500, {{81.8304, 3}, {81.8296, 3}})), 81.83);
  // Fewer than 5 repeats: no code, the largest + 1.
  EXPECT_DOUBLE_EQ(carmen_no_return_threshold(log_with(500, {{81.83, 4}})), 82.83);
}

// ---------------------------------------------------------------- odometry rules

TEST(CarmenLog, GenuineOdometryFieldsGiveTheIncrements) {
  // Pose fields elsewhere (a corrected pose), odometry fields moving: forward 0.5 m, a quarter
  // turn on the spot, then 1 m forward along the new heading (world +y).
  const Pose2D odo[] = {{1.0, 2.0, 0.0}, {1.5, 2.0, 0.0}, {1.5, 2.0, kPi / 2}, {1.5, 3.0, kPi / 2}};
  const Pose2D want[] = {{}, {0.5, 0.0, 0.0}, {0.0, 0.0, kPi / 2}, {1.0, 0.0, 0.0}};
  std::vector<std::string> lines;
  for (int i = 0; i < 4; ++i) {
    lines.push_back(flaser({1.0, 2.0, 3.0}, {10.0 + i, 10.0, 0.3}, odo[i], i));
    // An ODOM stream that does not restart at the scans: its own, not used.
    lines.push_back(odom({100.0 + i, 0.0, 0.0}, i + 0.5));
  }
  const CarmenOdometry o = carmen_odometry(parse(join(lines)));
  EXPECT_EQ(o.source, "scan odometry fields");
  ASSERT_EQ(o.increments.size(), 4u);
  EXPECT_FALSE(o.increments[0].has_value());
  for (std::size_t i = 1; i < 4; ++i) {
    SCOPED_TRACE(i);
    ASSERT_TRUE(o.increments[i].has_value());
    expect_pose_eq(*o.increments[i], want[i], 1e-12);
  }
}

TEST(CarmenLog, OdomChainWithOnlyTheRestartGivesNoIncrement) {
  // Scan 0 at (2, 1) heading +y; its chain moves 0.5 m forward. Scan 1's chain is only the
  // restart copy: no odometry for scan 2.
  const Pose2D p0{2.0, 1.0, kPi / 2}, p1{5.0, 5.0, 0.0}, p2{6.0, 5.0, 0.0};
  const std::string text =
      join({flaser({1.0, 1.0}, p0, p0, 0.0), odom(p0, 0.1), odom({2.0, 1.5, kPi / 2}, 0.2),
            flaser({1.0, 1.0}, p1, p1, 1.0), odom(p1, 1.1), flaser({1.0, 1.0}, p2, p2, 2.0)});
  const CarmenOdometry o = carmen_odometry(parse(text));
  EXPECT_EQ(o.source, "ODOM chain");
  ASSERT_EQ(o.increments.size(), 3u);
  ASSERT_TRUE(o.increments[1].has_value());
  expect_pose_eq(*o.increments[1], {0.5, 0.0, 0.0}, 1e-12);
  EXPECT_FALSE(o.increments[2].has_value());
}

TEST(CarmenLog, NoOdometryAtAll) {
  // Odometry fields that never change and no ODOM.
  const std::string text =
      join({flaser({1.0, 1.0}, {1, 1, 0}, {}, 0.0), flaser({1.0, 1.0}, {2, 1, 0}, {}, 1.0),
            flaser({1.0, 1.0}, {3, 1, 0}, {}, 2.0)});
  const CarmenOdometry o = carmen_odometry(parse(text));
  EXPECT_EQ(o.source, "none");
  ASSERT_EQ(o.increments.size(), 3u);
  for (const auto& inc : o.increments) EXPECT_FALSE(inc.has_value());
}

// ---------------------------------------------------------------- ROBOTLASER1, laser mount

// ROBOTLASER1 type start fov resolution max_range accuracy remission_mode n r.. m e.. laser_pose
// robot_pose tv rv forward side turn timestamp [host logger_timestamp]
std::string robotlaser(const std::vector<double>& ranges, int remissions, const Pose2D& laser,
                       const Pose2D& robot, bool with_logger) {
  std::ostringstream out;
  out.precision(17);
  out << "ROBOTLASER1 0 -1.5 3.0 0.01 8.0 0.01 0 " << ranges.size();
  for (double r : ranges) out << ' ' << r;
  out << ' ' << remissions;
  for (int k = 0; k < remissions; ++k) out << " 0.5";
  out << ' ' << laser.x << ' ' << laser.y << ' ' << laser.theta << ' ' << robot.x << ' ' << robot.y
      << ' ' << robot.theta << " 0.3 0.1 0.55 0.375 1000000 100.25";
  if (with_logger) out << " host 101.5";
  return out.str();
}

TEST(CarmenLog, RobotLaser1) {
  const Pose2D robot{3.0, -1.0, 2.5}, mount{0.2, -0.05, 0.1};
  // The laser's world pose: robot (+) mount, by hand.
  const Pose2D laser{robot.x + std::cos(robot.theta) * mount.x - std::sin(robot.theta) * mount.y,
                     robot.y + std::sin(robot.theta) * mount.x + std::cos(robot.theta) * mount.y,
                     robot.theta + mount.theta};
  const std::vector<double> ranges = {1.5, 2.5, 8.0, 9.5};
  const CarmenLog log = parse(join(
      {robotlaser(ranges, 0, laser, robot, true), robotlaser(ranges, 2, laser, robot, false)}));
  EXPECT_TRUE(log.problems.empty()) << all_problems(log);
  ASSERT_EQ(log.scans.size(), 2u);
  for (const CarmenScan& s : log.scans) {
    SCOPED_TRACE("line " + std::to_string(s.line));
    EXPECT_EQ(s.ranges, ranges);
    EXPECT_EQ(s.angle_min, -1.5);
    EXPECT_EQ(s.angle_increment, 0.01);
    EXPECT_EQ(s.max_range, 8.0);
    expect_pose_eq(s.odometry, robot, 1e-15);
    ASSERT_TRUE(s.laser_mount.has_value());
    expect_pose_eq(*s.laser_mount, mount, 1e-12);
    // The scan's own 8 m maximum: 8.0 and 9.5 are no returns.
    const PointScan pts = carmen_points(s, 0.1, 30.0, 81.83);
    ASSERT_EQ(pts.size(), 2u);
    EXPECT_NEAR(pts[1].x(), 2.5 * std::cos(-1.49), 1e-12);
    EXPECT_NEAR(pts[1].y(), 2.5 * std::sin(-1.49), 1e-12);
  }
  EXPECT_EQ(log.scans[0].timestamp, 101.5);   // the logger's
  EXPECT_EQ(log.scans[1].timestamp, 100.25);  // no logger timestamp: the message's
  // The same robot pose twice and no ODOM: no odometry. A robot pose 0.4 m ahead: that.
  EXPECT_EQ(carmen_odometry(log).source, "none");
  const Pose2D ahead{robot.x + 0.4 * std::cos(robot.theta), robot.y + 0.4 * std::sin(robot.theta),
                     robot.theta};
  const CarmenOdometry o = carmen_odometry(parse(join(
      {robotlaser(ranges, 0, laser, robot, true), robotlaser(ranges, 0, laser, ahead, true)})));
  EXPECT_EQ(o.source, "scan odometry fields");
  ASSERT_EQ(o.increments.size(), 2u);
  ASSERT_TRUE(o.increments[1].has_value());
  expect_pose_eq(*o.increments[1], {0.4, 0.0, 0.0}, 1e-12);
}

TEST(CarmenLog, LaserMountFromParams) {
  const CarmenLog log = parse(
      "PARAM robot_frontlaser_offset 0.2 nohost 0\n"
      "PARAM robot_frontlaser_side_offset -0.05 nohost 0\n"
      "PARAM robot_frontlaser_angular_offset 0.1 nohost 0\n"
      "PARAM robot_rearlaser_offset 0.7 nohost 0\n");
  expect_pose_eq(carmen_laser_mount(log), {0.2, -0.05, 0.1}, 0.0);
  // Only the forward offset given: the rest is zero; an angle outside (-pi, pi] is wrapped.
  const CarmenLog forward = parse(
      "PARAM robot_frontlaser_offset 0.15 nohost 0\n"
      "PARAM robot_frontlaser_angular_offset 4.0 nohost 0\n");
  const Pose2D m = carmen_laser_mount(forward);
  EXPECT_EQ(m.x, 0.15);
  EXPECT_EQ(m.y, 0.0);
  EXPECT_NEAR(m.theta, 4.0 - 2.0 * kPi, 1e-12);
  expect_pose_eq(carmen_laser_mount(parse("")), Pose2D{}, 0.0);
}

// ---------------------------------------------------------------- broken lines

TEST(CarmenLog, BrokenLinesAreProblemsNamingTheirLine) {
  const Pose2D a{1.0, 2.0, 0.0}, b{1.5, 2.0, 0.25}, c{2.0, 2.5, 0.5};
  const std::vector<std::string> lines = {
      "PARAM robot_frontlaser_offset 0.1 nohost 0",     // 1
      flaser({1.0, 2.0, 3.0}, a, a, 1.0),               // 2
      "",                                               // 3: empty
      "FLASER 180 1.0 2.0 3.0",                         // 4: 3 of 180 readings
      "FLASER 3 1.0 abc 3.0 0 0 0 0 0 0 5 h 5",         // 5: non-numeric reading
      "FLASER -3 1 2 3 0 0 0 0 0 0 5 h 5",              // 6: negative count
      "FLASER 99999999999999 1 2 3 0 0 0 0 0 0 5 h 5",  // 7: huge count
      "FLASER 2.5 1 2 3 0 0 0 0 0 0 5 h 5",             // 8: not an integer
      "SYNC 1 2 3",                                     // 9: unknown, ignored
      "TRUEPOS 1 2 3 4 5 6 7 h 7",                      // 10: unknown, ignored
      "NEFF 15",                                        // 11: unknown, ignored
      "ODOM 1 2",                                       // 12: truncated
      "ODOM 1 nan 0 0 0 0 5 h 5",                       // 13: not finite
      odom(b, 5.5),                                     // 14
      flaser({1.0, 2.0, 3.0}, b, b, 6.0),               // 15
      "  \t ",                                          // 16: blank
      "# a comment",                                    // 17
      "FLASER 3 1 2 3 0 0 0 0 0 x 7 h 7",               // 18: non-numeric odometry
      "FLASER 3 1 inf 3 0 0 0 0 0 0 7 h 7",             // 19: infinite reading
      "FLASER 3 1 2 3 0 0 0 0 0",                       // 20: no timestamp
      "ROBOTLASER1 0 -1.5 3.0 0.01 8.0 0.01 0 4 1 2",   // 21: truncated
      "FLASER",                                         // 22: nothing
      flaser({1.0, 2.0, 3.0}, c, c, 8.0),               // 23
  };
  const std::vector<int> bad = {4, 5, 6, 7, 8, 12, 13, 18, 19, 20, 21, 22};
  const CarmenLog log = parse(join(lines), "bad.log");
  EXPECT_EQ(log.lines, lines.size());
  ASSERT_EQ(log.problems.size(), bad.size()) << all_problems(log);
  for (std::size_t k = 0; k < bad.size(); ++k) {
    const std::string prefix = "bad.log:" + std::to_string(bad[k]) + ": ";
    EXPECT_EQ(log.problems[k].rfind(prefix, 0), 0u)
        << log.problems[k] << " (want " << prefix << ")";
    EXPECT_GT(log.problems[k].size(), prefix.size());  // says what is wrong
  }
  // Every good record kept, with its own line number.
  ASSERT_EQ(log.scans.size(), 3u);
  EXPECT_EQ(log.scans[0].line, 2);
  EXPECT_EQ(log.scans[1].line, 15);
  EXPECT_EQ(log.scans[2].line, 23);
  expect_flaser_matches(log.scans[1], lines[14]);
  expect_flaser_matches(log.scans[2], lines[22]);
  EXPECT_EQ(log.params.at("robot_frontlaser_offset"), "0.1");
  // The good ODOM between the broken ones is the whole chain before scan 1.
  ASSERT_EQ(log.odom_between.size(), 3u);
  ASSERT_EQ(log.odom_between[1].size(), 1u);
  expect_pose_eq(log.odom_between[1][0], b, 1e-15);
  EXPECT_TRUE(log.odom_between[2].empty());
}

TEST(CarmenLog, EmptyInput) {
  const CarmenLog log = parse("");
  EXPECT_TRUE(log.scans.empty());
  EXPECT_TRUE(log.problems.empty());
  EXPECT_EQ(log.lines, 0u);
  EXPECT_EQ(carmen_odometry(log).source, "none");
}

// ---------------------------------------------------------------- files

class CarmenFiles : public ::testing::Test {
 protected:
  fs::path dir;
  void SetUp() override {
    dir = fs::temp_directory_path() /
          ("nlocsm_carmen_" +
           std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }

  // Writes `lines` gzip-compressed, the stream flushed after every line, so that the bytes up to
  // ends[k] decompress to exactly lines 1 .. k + 1.
  std::vector<long> write_gzip(const fs::path& p, const std::vector<std::string>& lines) {
    std::vector<long> ends;
    gzFile f = gzopen(p.c_str(), "wb");
    EXPECT_NE(f, nullptr);
    if (!f) return ends;
    for (const auto& l : lines) {
      const std::string s = l + "\n";
      EXPECT_EQ(gzwrite(f, s.data(), static_cast<unsigned>(s.size())), static_cast<int>(s.size()));
      EXPECT_EQ(gzflush(f, Z_SYNC_FLUSH), Z_OK);
      ends.push_back(static_cast<long>(gzoffset(f)));
    }
    EXPECT_EQ(gzclose(f), Z_OK);
    return ends;
  }
  static std::string bytes_of(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }
  static void write_bytes(const fs::path& p, const std::string& bytes) {
    std::ofstream(p, std::ios::binary) << bytes;
  }
};

void expect_same_scans(const CarmenLog& got, const CarmenLog& want) {
  ASSERT_EQ(got.scans.size(), want.scans.size());
  for (std::size_t i = 0; i < want.scans.size(); ++i) {
    EXPECT_EQ(got.scans[i].ranges, want.scans[i].ranges);
    EXPECT_EQ(got.scans[i].line, want.scans[i].line);
    EXPECT_EQ(got.scans[i].timestamp, want.scans[i].timestamp);
    expect_pose_eq(got.scans[i].odometry, want.scans[i].odometry, 0.0);
    EXPECT_EQ(got.odom_between[i].size(), want.odom_between[i].size());
  }
  EXPECT_EQ(got.params, want.params);
}

TEST_F(CarmenFiles, ReadsPlainAndGzipFiles) {
  // The intel lines and one broken line at the end (33).
  std::vector<std::string> lines = lines_of(kIntel);
  lines.push_back("FLASER 180 1 2 3");
  const CarmenLog want = parse(join(lines));
  const fs::path plain = dir / "intel.log", gz = dir / "intel.log.gz";
  std::ofstream(plain) << join(lines);
  write_gzip(gz, lines);
  for (const fs::path& p : {plain, gz}) {
    SCOPED_TRACE(p.string());
    const CarmenLog got = read_carmen_log(p);
    expect_same_scans(got, want);
    EXPECT_EQ(got.lines, lines.size());
    ASSERT_EQ(got.problems.size(), 1u);
    EXPECT_EQ(got.problems[0].rfind(p.string() + ":33: ", 0), 0u) << got.problems[0];
  }
}

TEST_F(CarmenFiles, MissingFileThrows) {
  const fs::path p = dir / "no-such.log.gz";
  try {
    read_carmen_log(p);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
  }
}

TEST_F(CarmenFiles, CorruptGzipThrows) {
  // The gzip magic and header, then bytes that are no deflate stream.
  const fs::path p = dir / "corrupt.log.gz";
  write_gzip(p, lines_of(kIntel));
  std::string bytes = bytes_of(p);
  for (std::size_t k = 10; k < bytes.size(); ++k) bytes[k] = static_cast<char>(0xff);
  write_bytes(p, bytes);
  EXPECT_THROW(read_carmen_log(p), std::runtime_error);
}

// A log cut short must say so: an exception, or problems with every complete line before the cut
// kept.
void expect_truncation_reported(const fs::path& p, const CarmenLog& complete_lines) {
  try {
    const CarmenLog got = read_carmen_log(p);
    EXPECT_FALSE(got.problems.empty()) << "a truncated gzip file read without any problem";
    expect_same_scans(got, complete_lines);
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
  }
}

TEST_F(CarmenFiles, GzipCutInTheMiddleOfALine) {
  const std::vector<std::string> lines = lines_of(kIntel);
  const fs::path p = dir / "cut.log.gz";
  const std::vector<long> ends = write_gzip(p, lines);
  ASSERT_EQ(ends.size(), lines.size());
  // Halfway through the compressed bytes of line 20 (the second FLASER).
  const long cut = (ends[18] + ends[19]) / 2;
  ASSERT_LT(ends[18], cut);
  write_bytes(p, bytes_of(p).substr(0, static_cast<std::size_t>(cut)));
  const CarmenLog complete =
      parse(join(std::vector<std::string>(lines.begin(), lines.begin() + 19)));
  ASSERT_EQ(complete.scans.size(), 1u);
  expect_truncation_reported(p, complete);
}

// Regression: zlib's Z_BUF_ERROR ("unexpected end of file") for a stream that ends early was
// accepted, so a gzip log cut at a line end read as a shorter, complete log.
TEST_F(CarmenFiles, GzipCutAtALineEndIsReported) {
  const std::vector<std::string> lines = lines_of(kIntel);
  const fs::path p = dir / "cut.log.gz";
  const std::vector<long> ends = write_gzip(p, lines);
  ASSERT_EQ(ends.size(), lines.size());
  // Right after line 19: lines 1-19 whole, the rest (FLASER lines 20 and 32) gone.
  write_bytes(p, bytes_of(p).substr(0, static_cast<std::size_t>(ends[18])));
  const CarmenLog complete =
      parse(join(std::vector<std::string>(lines.begin(), lines.begin() + 19)));
  expect_truncation_reported(p, complete);
}

TEST_F(CarmenFiles, GzipCutAtEveryFewBytesNeverCrashes) {
  // Cuts all over the file: an exception or a log, and what is kept is a prefix of the whole.
  const std::vector<std::string> lines = lines_of(kIntel);
  const fs::path whole = dir / "whole.log.gz", p = dir / "cut.log.gz";
  write_gzip(whole, lines);
  const std::string bytes = bytes_of(whole);
  const CarmenLog want = parse(kIntel);
  for (std::size_t cut = 0; cut < bytes.size(); cut += 97) {
    SCOPED_TRACE("cut at byte " + std::to_string(cut));
    write_bytes(p, bytes.substr(0, cut));
    try {
      const CarmenLog got = read_carmen_log(p);
      ASSERT_LE(got.scans.size(), want.scans.size());
      for (std::size_t i = 0; i < got.scans.size(); ++i) {
        EXPECT_EQ(got.scans[i].ranges, want.scans[i].ranges);
      }
    } catch (const std::runtime_error&) {
    }
  }
}

}  // namespace
}  // namespace nlocsm::io
